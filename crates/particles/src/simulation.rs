//! The event loop of the paper's simulation (§III): close approaches
//! sampled at rate Γ_ij / V, Γ_ij = π (r_i + r_j)² |v_i − v_j| (eq. 1), by
//! thinning against the speed-class majorant of [`crate::speed_classes`],
//! one trajectory per approach, rigid sticking on a hit.
//!
//! Proposal n (the n-th proposal of the run, counting from 0) is a pure
//! function of the system as the proposals before it left it and of n: it
//! draws from its own random streams ([`crate::streams`]). A run is the
//! sequence of proposals committed in order; [`Simulation::run`] computes
//! upcoming ones ahead, in parallel, and commits exactly what one proposal
//! after the other would ([`crate::speculation`]).

use crate::cluster::Joined;
use crate::speed_classes::SpeedClasses;
use crate::streams::Streams;
use crate::{Cluster, FallSpeed, Rod, Rotation, Vec3, Workspace, touch_in};
use rand::RngExt;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The primary particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Monomer {
    /// Single rods; half of length (mass) 1, half of length 2.
    Rods,
    /// Three rods crossing at right angles through a common centre (bullet
    /// rosettes); half with rods of length 1, half of length 2.
    Rosettes,
    /// Half single rods of length (mass) 1, half bullet rosettes of arm
    /// length ⅔ (mass 2): the 1 : 2 mass mixture of the rods, of members
    /// that fall at different speeds for every α in [0, 1]. A rod of length
    /// L has R_g = L/√12, a rosette of arm length a (three rods of length a
    /// through their common centre) R_g = a/√12 and mass 3a, so with
    /// v = m^α / R_g the rod falls at √12 and the rosette at 3·2^{α−1}·√12,
    /// 1.5 to 3 times faster from α = 0 to 1 (single rods of lengths 1 and 2
    /// fall at one speed at α = 1, rosettes of arms 1 and 2 too).
    Mixed,
}

impl Monomer {
    /// A monomer of rod length `length`, in its own frame: a rod of that
    /// length, or a rosette of that arm length (both for [`Monomer::Mixed`]:
    /// its primaries are made by [`Monomer::primary`]).
    pub fn cluster(&self, length: f64) -> Cluster {
        match self {
            Monomer::Rods => rosette_arms(length, 1),
            Monomer::Rosettes | Monomer::Mixed => rosette_arms(length, 3),
        }
    }

    /// Primary `k` of a system, in its own frame, and its exact mass (the
    /// total length of its rods, an integer): even `k` the lighter kind
    /// (mass 1), odd `k` the heavier (mass 2 in the 1 : 2 mixture of rods
    /// and of the mixed monomer, 3 and 6 for rosettes).
    pub fn primary(&self, k: usize) -> (Cluster, f64) {
        let heavy = k % 2 == 1;
        match (self, heavy) {
            (Monomer::Rods, _) | (Monomer::Rosettes, _) => {
                let length = if heavy { 2.0 } else { 1.0 };
                let arms = self.rods_of(k) as f64;
                (self.cluster(length), arms * length)
            }
            (Monomer::Mixed, false) => (rosette_arms(1.0, 1), 1.0),
            (Monomer::Mixed, true) => (rosette_arms(2.0 / 3.0, 3), 2.0),
        }
    }

    /// Rods of primary `k`.
    pub fn rods_of(&self, k: usize) -> usize {
        match self {
            Monomer::Rods => 1,
            Monomer::Rosettes => 3,
            Monomer::Mixed => 1 + 2 * (k % 2),
        }
    }

    /// Rods of `monomers` primaries.
    pub fn rods(&self, monomers: usize) -> usize {
        match self {
            Monomer::Rods => monomers,
            Monomer::Rosettes => 3 * monomers,
            Monomer::Mixed => monomers + 2 * (monomers / 2),
        }
    }

    /// Primaries of a single rod among `monomers` (they need no list of
    /// rods until they join).
    pub fn single_rods(&self, monomers: usize) -> usize {
        match self {
            Monomer::Rods => monomers,
            Monomer::Rosettes => 0,
            Monomer::Mixed => monomers.div_ceil(2),
        }
    }
}

/// `arms` rods of length `length` along the first `arms` axes through the
/// origin (one rod along z, or a rosette along x, y, z).
fn rosette_arms(length: f64, arms: usize) -> Cluster {
    let h = 0.5 * length;
    let axis = |k: usize| {
        let mut a = [0.0; 3];
        a[k] = h;
        Rod {
            a: Vec3(a).scale(-1.0),
            b: Vec3(a),
        }
    };
    match arms {
        1 => Cluster::new(vec![axis(2)]),
        _ => Cluster::new((0..arms).map(axis).collect()),
    }
}

/// A system to start: its primaries, how clusters fall, and the number
/// density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// The kind of primary particle.
    pub monomer: Monomer,
    /// How many (alternately the lighter and the heavier kind,
    /// [`Monomer::primary`]).
    pub monomers: usize,
    /// The fall speed of a cluster from its mass and R_g.
    pub fall: FallSpeed,
    /// Number density of the primaries (the volume is `monomers / n0`).
    pub n0: f64,
}

/// A cluster formed by a collision.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClusterRecord {
    /// Time of the collision.
    pub t: f64,
    /// Mass (total rod length).
    pub mass: f64,
    /// Number of rods.
    pub rods: usize,
    /// Radius of gyration.
    pub rg: f64,
    /// Enclosing radius.
    pub r_enc: f64,
    /// The two parents' masses.
    pub parents: (f64, f64),
}

/// Work counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Counters {
    /// Pairs proposed from the majorant.
    pub proposals: u64,
    /// Close approaches (proposals accepted with probability Γ/majorant).
    pub approaches: u64,
    /// Approaches that hit and joined.
    pub collisions: u64,
    /// Rod-pair crossings tested.
    pub segment_tests: u64,
    /// Rods rotated and moved into place by the trials: the rods of the
    /// blocks a trial searches and, on a hit, the rods of the parent moved
    /// into the other's frame (every rod when the joined cluster's index is
    /// rebuilt).
    pub rods_placed: u64,
}

/// Errors of the simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParticleError {
    /// All clusters fall at the same speed: no close approach can happen.
    #[error(
        "every cluster falls at the same speed {speed:.6}, so no collision can happen: a mixture of clusters that fall at different speeds is needed (with v = m^alpha / R_g at alpha = 1 a rod of any length falls at sqrt(12) = 3.4641 and a rosette of any arm length at 3 sqrt(12); the mixed monomer's rods and rosettes differ for every alpha)"
    )]
    NoRelativeMotion {
        /// The one speed.
        speed: f64,
    },
}

/// Why [`Simulation::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// A join made the stop condition hold.
    Condition,
    /// The proposal count reached the limit given.
    Proposals,
    /// No pair can approach any more (fewer than two clusters, or all at
    /// one speed).
    Exhausted,
}

/// The clusters formed so far, column by column (a joined mass is the sum
/// of its parents', as the join computes it, so it is not stored): 44
/// bytes a cluster.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Records {
    /// Time of the collision that formed each.
    pub t: Vec<f64>,
    /// Radius of gyration.
    pub rg: Vec<f64>,
    /// Enclosing radius.
    pub r_enc: Vec<f64>,
    /// The two parents' masses (their sum is the cluster's mass).
    pub parents: Vec<[f64; 2]>,
    /// Number of rods.
    pub rods: Vec<u32>,
}

impl Records {
    fn with_capacity(n: usize) -> Self {
        Records {
            t: Vec::with_capacity(n),
            rg: Vec::with_capacity(n),
            r_enc: Vec::with_capacity(n),
            parents: Vec::with_capacity(n),
            rods: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, r: &ClusterRecord) {
        self.t.push(r.t);
        self.rg.push(r.rg);
        self.r_enc.push(r.r_enc);
        self.parents.push([r.parents.0, r.parents.1]);
        self.rods.push(r.rods as u32);
    }

    /// Number of clusters recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True with none.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Record `k`.
    pub fn get(&self, k: usize) -> ClusterRecord {
        let [pa, pb] = self.parents[k];
        ClusterRecord {
            t: self.t[k],
            mass: pa + pb,
            rods: self.rods[k] as usize,
            rg: self.rg[k],
            r_enc: self.r_enc[k],
            parents: (pa, pb),
        }
    }
}

/// What a system leaves when its run is over: the records of every join,
/// the counters, the time and s = M2/M1 it ended at; the clusters and the
/// sampler are gone (a finished run of N rods keeps 44 bytes a join, not
/// the ~100 a rod of its clusters).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Finished {
    /// Time at the end.
    pub t: f64,
    /// s = M2/M1 at the end (rod-length units).
    pub s: f64,
    /// Live clusters at the end.
    pub clusters: usize,
    /// Work counters.
    pub counters: Counters,
    /// Every cluster formed, in the order of the joins.
    pub records: Records,
}

/// A slot that holds no cluster.
const EMPTY: u32 = u32::MAX;

/// Cache lines of a cluster read ahead of its trial.
const WARM_LINES: usize = 16;

/// One system of clusters in a volume V = N0/n0. Serialises whole — the
/// random streams and the speed classes' running sums with their rounding
/// included — so that a restored system continues bit for bit.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    pub(crate) fall: FallSpeed,
    volume: f64,
    /// The live clusters; `alive[k]` is the slot of `clusters[k]`.
    clusters: Vec<Cluster>,
    alive: Vec<u32>,
    /// Per slot: the index of its cluster in `clusters`, or [`EMPTY`].
    position: Vec<u32>,
    pub(crate) classes: SpeedClasses,
    t: f64,
    mass: f64,
    mass2: f64,
    /// The initial orientations, the projections' rotations and the
    /// uniform-pair limit draw from this stream; proposals from `streams`.
    rng: Xoshiro256PlusPlus,
    streams: Streams,
    counters: Counters,
    records: Records,
    /// Threads a run may spread its proposals over (not part of the state:
    /// the results do not depend on it).
    #[serde(skip)]
    threads: Option<usize>,
    #[serde(skip)]
    workspace: Workspace,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("t", &self.t)
            .field("clusters", &self.alive.len())
            .finish()
    }
}

/// A proposal drawn from the system: the pair (`None` if no pair can
/// approach), the majorant's total rate, the waiting time's uniform, and
/// whether the pair is accepted as a close approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Drawn {
    pub pair: Option<(u32, u32)>,
    pub rate: f64,
    pub u_time: f64,
    pub accepted: bool,
}

/// What the close-approach trial of a proposal found.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Trial {
    /// No trial: the proposal was not accepted.
    Skipped,
    /// The trajectory missed.
    Miss { tests: u64, placed: u64 },
    /// The pair touched; the join prepared.
    Hit {
        tests: u64,
        placed: u64,
        joined: Joined,
    },
}

impl Simulation {
    /// The primaries of `config`, each with a uniformly random orientation
    /// from `rng`, at number density `n0`.
    pub fn new(config: &Config, mut rng: Xoshiro256PlusPlus) -> Self {
        let clusters: Vec<Cluster> = (0..config.monomers)
            .map(|k| {
                let (c, mass) = config.monomer.primary(k);
                let rot = Rotation::random(&mut rng);
                Cluster::with_mass(c.placed(&rot, Vec3::default()), mass)
            })
            .collect();
        let volume = config.monomers as f64 / config.n0;
        Self::from_clusters(clusters, config.fall, volume, rng)
    }

    /// A system of primaries of the given lengths, in order: a rod of that
    /// length, or a rosette of that arm length ([`Monomer::cluster`]), of
    /// mass its rods × the length, each with a uniformly random orientation
    /// from `rng`, at number density `n0` (the volume is their number over
    /// `n0`): the start from a size spectrum, a primary of k monomer
    /// lengths per draw. For [`Monomer::Mixed`] every primary is a rosette
    /// (the mixture's two kinds come only from [`Simulation::new`]).
    pub fn of_lengths(
        monomer: Monomer,
        lengths: &[f64],
        fall: FallSpeed,
        n0: f64,
        mut rng: Xoshiro256PlusPlus,
    ) -> Self {
        let clusters: Vec<Cluster> = lengths
            .iter()
            .map(|&length| {
                let c = monomer.cluster(length);
                let mass = c.rods().len() as f64 * length;
                let rot = Rotation::random(&mut rng);
                Cluster::with_mass(c.placed(&rot, Vec3::default()), mass)
            })
            .collect();
        let volume = lengths.len() as f64 / n0;
        Self::from_clusters(clusters, fall, volume, rng)
    }

    /// A system of the given clusters in volume `volume`; the proposals'
    /// streams take their key from `rng`.
    pub fn from_clusters(
        clusters: Vec<Cluster>,
        fall: FallSpeed,
        volume: f64,
        mut rng: Xoshiro256PlusPlus,
    ) -> Self {
        let n = clusters.len();
        assert!(n < u32::MAX as usize, "{n} clusters: slots are 32-bit");
        let (mass, mass2) = clusters
            .iter()
            .fold((0.0, 0.0), |(m, m2), c| (m + c.mass, m2 + c.mass * c.mass));
        let mut classes = SpeedClasses::new(n);
        for (i, c) in clusters.iter().enumerate() {
            classes.insert(i, c.r_enc, fall.speed(c.mass, c.rg));
        }
        classes.settle();
        let streams = Streams::new(rng.random());
        Simulation {
            fall,
            volume,
            clusters,
            alive: (0..n as u32).collect(),
            position: (0..n as u32).collect(),
            classes,
            t: 0.0,
            mass,
            mass2,
            rng,
            streams,
            counters: Counters::default(),
            // at most n − 1 joins: no reallocation, pages touched as used
            records: Records::with_capacity(n.saturating_sub(1)),
            threads: None,
            workspace: Workspace::default(),
        }
    }

    /// Time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// `s = M2/M1`.
    pub fn s(&self) -> f64 {
        self.mass2 / self.mass
    }

    /// Number of clusters.
    pub fn clusters(&self) -> usize {
        self.alive.len()
    }

    /// Work counters.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Every cluster formed so far, in the order of the joins.
    pub fn records(&self) -> impl ExactSizeIterator<Item = ClusterRecord> + '_ {
        (0..self.records.len()).map(|k| self.records.get(k))
    }

    /// Ends the run: the records, counters, time and s, the clusters and
    /// the sampler dropped.
    pub fn finish(self) -> Finished {
        Finished {
            t: self.t,
            s: self.s(),
            clusters: self.alive.len(),
            counters: self.counters,
            records: self.records,
        }
    }

    /// The cluster in slot `i`, `None` for a slot a join emptied; slots
    /// are the indices that [`Simulation::approach`] returns.
    pub fn cluster(&self, i: usize) -> Option<&Cluster> {
        match self.position[i] {
            EMPTY => None,
            k => Some(&self.clusters[k as usize]),
        }
    }

    fn get(&self, slot: u32) -> &Cluster {
        &self.clusters[self.position[slot as usize] as usize]
    }

    /// Number of slots, live or emptied (the initial number of clusters).
    pub fn slots(&self) -> usize {
        self.position.len()
    }

    /// The live clusters.
    pub fn live(&self) -> impl Iterator<Item = &Cluster> {
        self.clusters.iter()
    }

    /// A uniformly random rotation from the run's own stream.
    pub fn random_rotation(&mut self) -> Rotation {
        Rotation::random(&mut self.rng)
    }

    /// Volume.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// How clusters fall.
    pub fn fall_speed(&self) -> FallSpeed {
        self.fall
    }

    /// Close-approach rate of a pair, paper eq. 1: π (r_i + r_j)² |v_i − v_j|.
    pub fn gamma(&self, a: &Cluster, b: &Cluster) -> f64 {
        let r = a.r_enc + b.r_enc;
        let (va, vb) = (self.fall.speed(a.mass, a.rg), self.fall.speed(b.mass, b.rg));
        std::f64::consts::PI * r * r * (va - vb).abs()
    }

    /// Errors if all clusters fall at the same speed.
    pub fn check_motion(&self) -> Result<(), ParticleError> {
        let speeds = self.classes.speeds();
        let (lo, hi) = speeds.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
        if hi - lo <= 1e-12 * hi {
            Err(ParticleError::NoRelativeMotion { speed: hi })
        } else {
            Ok(())
        }
    }

    /// The number of threads [`Simulation::run`] may spread its proposals
    /// over (by default those of the current rayon pool). The results do not
    /// depend on it.
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = Some(threads.max(1));
    }

    pub(crate) fn threads(&self) -> usize {
        self.threads.unwrap_or_else(rayon::current_num_threads)
    }

    /// Proposal `n` drawn from the system as it is: a pair from the majorant
    /// M_ij = π (r_i + r_j)² D_ab / V of [`crate::speed_classes`] (D_ab the
    /// speed bound of the pair's speed classes) with the majorant's total
    /// rate Σ M_ij, accepted with probability |v_i − v_j| / D_ab = Γ_ij / M_ij.
    pub(crate) fn draw(&self, n: u64) -> Drawn {
        let mut rng = self.streams.proposal(n);
        let u_time: f64 = rng.random();
        let u_accept: f64 = rng.random();
        let p = self.classes.propose(&mut rng);
        let rate = std::f64::consts::PI * p.total / self.volume;
        let (pair, accepted) = match p.pair {
            // the cached speeds: no pow, no pointer chase
            Some(((i, vi), (j, vj))) => (
                Some((i as u32, j as u32)),
                u_accept * p.bound < (vi - vj).abs(),
            ),
            None => (None, false),
        };
        Drawn {
            pair,
            rate,
            u_time,
            accepted,
        }
    }

    /// The close-approach trial of proposal `n` for the pair `(i, j)`: one
    /// trajectory from the proposal's trial stream and, on a hit, the join
    /// prepared. Changes nothing.
    pub(crate) fn trial(&self, n: u64, (i, j): (u32, u32), ws: &mut Workspace) -> Trial {
        let mut rng = self.streams.trial(n);
        self.trial_with(i, j, &mut rng, ws)
    }

    fn trial_with(&self, i: u32, j: u32, rng: &mut impl rand::Rng, ws: &mut Workspace) -> Trial {
        let (a, b) = (self.get(i), self.get(j));
        ws.tests = 0;
        ws.placed = 0;
        match touch_in(a, b, rng, ws) {
            None => Trial::Miss {
                tests: ws.tests,
                placed: ws.placed,
            },
            Some(touch) => {
                let joined = Cluster::join(a, b, &touch, a.mass + b.mass);
                Trial::Hit {
                    tests: ws.tests,
                    placed: ws.placed + joined.placed(),
                    joined,
                }
            }
        }
    }

    /// Proposal `n` and its trial, computed from the system as it is.
    pub(crate) fn speculate(&self, n: u64, ws: &mut Workspace) -> (Drawn, Trial) {
        let drawn = self.draw(n);
        let trial = match drawn.pair {
            Some(pair) if drawn.accepted => self.trial(n, pair, ws),
            _ => Trial::Skipped,
        };
        (drawn, trial)
    }

    /// Proposals `n0 … n0 + len − 1` and their trials, computed from the
    /// system as it is, appended to `out`: every draw first, then one pass
    /// that reads the two clusters of each accepted pair and the first
    /// lines of what their trial reads (loads independent of each other,
    /// which the processor overlaps instead of waiting for each in turn),
    /// then the trials, which find them in cache. The same as
    /// [`Simulation::speculate`] of each.
    pub(crate) fn speculate_run(
        &self,
        n0: u64,
        len: usize,
        ws: &mut Workspace,
        out: &mut Vec<(Drawn, Trial)>,
    ) {
        let start = out.len();
        out.extend((n0..n0 + len as u64).map(|n| (self.draw(n), Trial::Skipped)));
        let accepted = |d: &Drawn| d.pair.filter(|_| d.accepted);
        let warm = out[start..]
            .iter()
            .filter_map(|(d, _)| accepted(d))
            .fold(0.0, |acc, (i, j)| {
                acc + self.first_lines(i) + self.first_lines(j)
            });
        std::hint::black_box(warm);
        for (k, (d, trial)) in out[start..].iter_mut().enumerate() {
            if let Some(pair) = accepted(d) {
                *trial = self.trial(n0 + k as u64, pair, ws);
            }
        }
    }

    /// A number read from the cluster in `slot` and from each cache line of
    /// what a trial reads first: the rods of a cluster without blocks, the
    /// blocks of one with blocks (up to [`WARM_LINES`] lines; longer arrays
    /// are read in sequence, which the processor prefetches by itself).
    fn first_lines(&self, slot: u32) -> f64 {
        let c = self.get(slot);
        let mut x = c.r_enc;
        if c.blocks().is_empty() {
            // a rod is 48 bytes: every fourth rod end starts a new line
            for r in c.rods().iter().step_by(4).take(WARM_LINES) {
                x += r.a.0[0] + r.b.0[2];
            }
        } else {
            for b in c.blocks().iter().step_by(2).take(WARM_LINES) {
                x += b.radius;
            }
        }
        x
    }

    /// Commits the next proposal: advances time by its exponential waiting
    /// time, counts it, and applies its trial. Returns whether it joined.
    pub(crate) fn commit(&mut self, drawn: &Drawn, trial: Trial) -> bool {
        debug_assert!(drawn.rate > 0.0);
        self.t -= (1.0 - drawn.u_time).ln() / drawn.rate;
        self.counters.proposals += 1;
        match drawn.pair {
            Some(pair) => self.apply(pair, trial),
            None => false,
        }
    }

    /// Counts a trial of the pair `(i, j)` and joins them on a hit.
    fn apply(&mut self, (i, j): (u32, u32), trial: Trial) -> bool {
        let (tests, placed) = match &trial {
            Trial::Skipped => return false,
            Trial::Miss { tests, placed } | Trial::Hit { tests, placed, .. } => (*tests, *placed),
        };
        self.counters.approaches += 1;
        self.counters.segment_tests += tests;
        self.counters.rods_placed += placed;
        let Trial::Hit { joined, .. } = trial else {
            return false;
        };
        let (ma, mb) = (self.get(i).mass, self.get(j).mass);
        let (host, guest) = if joined.host_is_a { (i, j) } else { (j, i) };
        drop(self.take(guest as usize));
        self.classes.remove(host as usize);
        let k = self.position[host as usize] as usize;
        let c = &mut self.clusters[k];
        joined.apply(c);
        let v = self.fall.speed(c.mass, c.rg);
        self.classes.insert(host as usize, c.r_enc, v);
        self.classes.refresh();
        let c = &self.clusters[k];
        self.records.push(&ClusterRecord {
            t: self.t,
            mass: c.mass,
            rods: c.rods().len(),
            rg: c.rg,
            r_enc: c.r_enc,
            parents: (ma, mb),
        });
        self.mass2 += 2.0 * ma * mb;
        self.counters.collisions += 1;
        true
    }

    /// Takes the cluster out of slot `i` (the last live one moves into its
    /// place in the dense list, which gives its room back as it shrinks).
    fn take(&mut self, i: usize) -> Cluster {
        self.classes.remove(i);
        let p = self.position[i] as usize;
        self.position[i] = EMPTY;
        let c = self.clusters.swap_remove(p);
        self.alive.swap_remove(p);
        if let Some(&moved) = self.alive.get(p) {
            self.position[moved as usize] = p as u32;
        }
        // an eighth empty: give it back (the allocator moves the pages of a
        // large buffer without copying them)
        let cap = self.clusters.capacity();
        if cap > 64 && self.clusters.len() < cap - cap / 8 {
            self.clusters.shrink_to_fit();
            self.alive.shrink_to_fit();
        }
        c
    }

    /// One proposal from the majorant: advances time by an exponential
    /// waiting time of the majorant's total rate and returns the pair if it
    /// is accepted as a close approach (probability Γ_ij / M_ij =
    /// |v_i − v_j| / D_ab), so that approaches occur at rate Γ_ij / V
    /// exactly; no trial is made. `None` without advancing time when no
    /// pair can approach (fewer than two clusters, or all at one speed).
    pub fn approach(&mut self) -> Option<(usize, usize)> {
        let d = self.draw(self.counters.proposals);
        if d.rate <= 0.0 {
            return None;
        }
        self.commit(&d, Trial::Skipped);
        d.pair
            .filter(|_| d.accepted)
            .map(|(i, j)| (i as usize, j as usize))
    }

    /// One proposal: advances time, tests a close approach, and joins the
    /// pair on a hit. Returns whether a collision happened (`false` without
    /// advancing when no pair can approach). The same as
    /// [`Simulation::run`] for one proposal.
    pub fn step(&mut self) -> bool {
        let mut ws = std::mem::take(&mut self.workspace);
        let (drawn, trial) = self.speculate(self.counters.proposals, &mut ws);
        self.workspace = ws;
        drawn.rate > 0.0 && self.commit(&drawn, trial)
    }

    /// The ballistic cluster–cluster limit (all close-approach rates
    /// equal): a uniformly chosen pair gets one trajectory, from the run's
    /// own stream. Time does not advance. Returns whether it joined.
    pub fn step_uniform(&mut self) -> bool {
        let n = self.alive.len();
        let i = self.alive[self.rng.random_range(0..n)];
        let j = loop {
            let j = self.alive[self.rng.random_range(0..n)];
            if j != i {
                break j;
            }
        };
        let mut ws = std::mem::take(&mut self.workspace);
        let mut rng = self.rng.clone();
        let trial = self.trial_with(i, j, &mut rng, &mut ws);
        self.rng = rng;
        self.workspace = ws;
        self.apply((i, j), trial)
    }
}
