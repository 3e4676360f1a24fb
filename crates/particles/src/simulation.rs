//! The event loop of the paper's simulation (§III): close approaches
//! sampled at rate Γ_ij / V, Γ_ij = π (r_i + r_j)² |v_i − v_j| (eq. 1), by
//! thinning against the speed-class majorant of [`crate::speed_classes`],
//! one trajectory per approach, rigid sticking on a hit.

use crate::speed_classes::SpeedClasses;
use crate::{Cluster, Rod, Rotation, Vec3, Workspace, trial_in};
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
}

impl Monomer {
    /// A monomer of rod length `length`, in its own frame.
    pub fn cluster(&self, length: f64) -> Cluster {
        let h = 0.5 * length;
        let axis = |k: usize| {
            let mut a = [0.0; 3];
            a[k] = h;
            Rod {
                a: Vec3(a).scale(-1.0),
                b: Vec3(a),
            }
        };
        match self {
            Monomer::Rods => Cluster::new(vec![axis(2)]),
            Monomer::Rosettes => Cluster::new(vec![axis(0), axis(1), axis(2)]),
        }
    }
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
    /// Rods rotated and moved into place by the trials (the rods of the
    /// blocks a trial searches, and every rod of both clusters on a hit).
    pub rods_placed: u64,
}

/// Errors of the simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParticleError {
    /// All clusters fall at the same speed: no close approach can happen.
    #[error(
        "every cluster falls at the same speed, so no collision can happen (use a mixture of sizes)"
    )]
    NoRelativeMotion,
}

/// One system of clusters in a volume V = N0/n0. Serialises whole — the
/// random stream and the speed classes' running sums with their rounding
/// included — so that a restored system continues bit for bit.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    alpha: f64,
    volume: f64,
    slots: Vec<Option<Cluster>>,
    alive: Vec<u32>,
    position: Vec<u32>,
    classes: SpeedClasses,
    t: f64,
    mass: f64,
    mass2: f64,
    rng: Xoshiro256PlusPlus,
    counters: Counters,
    records: Vec<ClusterRecord>,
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

impl Simulation {
    /// `monomers` primaries (half of length 1, half of length 2), each with
    /// a random orientation, at total number density `n0`.
    pub fn new(
        monomer: Monomer,
        monomers: usize,
        alpha: f64,
        n0: f64,
        mut rng: Xoshiro256PlusPlus,
    ) -> Self {
        let clusters: Vec<Cluster> = (0..monomers)
            .map(|k| {
                let length = if k % 2 == 0 { 1.0 } else { 2.0 };
                let c = monomer.cluster(length);
                let rot = Rotation::random(&mut rng);
                Cluster::with_mass(c.placed(&rot, Vec3::default()), c.mass)
            })
            .collect();
        Self::from_clusters(clusters, alpha, monomers as f64 / n0, rng)
    }

    /// A system of the given clusters in volume `volume`.
    pub fn from_clusters(
        clusters: Vec<Cluster>,
        alpha: f64,
        volume: f64,
        rng: Xoshiro256PlusPlus,
    ) -> Self {
        let n = clusters.len();
        assert!(n < u32::MAX as usize, "{n} clusters: slots are 32-bit");
        let (mass, mass2) = clusters
            .iter()
            .fold((0.0, 0.0), |(m, m2), c| (m + c.mass, m2 + c.mass * c.mass));
        // in place: the clusters' buffer becomes the slots'
        let slots: Vec<Option<Cluster>> = clusters.into_iter().map(Some).collect();
        let mut classes = SpeedClasses::new(n);
        for (i, c) in slots.iter().enumerate() {
            let c = c.as_ref().unwrap();
            classes.insert(i, c.r_enc, c.fall_speed(alpha));
        }
        Simulation {
            alpha,
            volume,
            slots,
            alive: (0..n as u32).collect(),
            position: (0..n as u32).collect(),
            classes,
            t: 0.0,
            mass,
            mass2,
            rng,
            counters: Counters::default(),
            // at most n − 1 joins: no reallocation, pages touched as used
            records: Vec::with_capacity(n.saturating_sub(1)),
            workspace: Workspace::default(),
        }
    }

    fn put(&mut self, i: usize, c: Cluster) {
        self.classes.insert(i, c.r_enc, c.fall_speed(self.alpha));
        self.slots[i] = Some(c);
    }

    fn take(&mut self, i: usize) -> Cluster {
        self.classes.remove(i);
        let p = self.position[i] as usize;
        let last = *self.alive.last().unwrap();
        self.alive.swap_remove(p);
        if last as usize != i {
            self.position[last as usize] = p as u32;
        }
        self.slots[i].take().expect("a live cluster")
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

    /// Every cluster formed so far.
    pub fn records(&self) -> &[ClusterRecord] {
        &self.records
    }

    /// The cluster in slot `i`, `None` for a slot a join emptied; slots
    /// are the indices that [`Simulation::approach`] and
    /// [`Simulation::propose_pair`] return.
    pub fn cluster(&self, i: usize) -> Option<&Cluster> {
        self.slots[i].as_ref()
    }

    /// Number of slots, live or emptied (the initial number of clusters).
    pub fn slots(&self) -> usize {
        self.slots.len()
    }

    /// The live clusters.
    pub fn live(&self) -> impl Iterator<Item = &Cluster> {
        self.alive
            .iter()
            .map(|&i| self.slots[i as usize].as_ref().unwrap())
    }

    /// A uniformly random rotation from the run's own stream.
    pub fn random_rotation(&mut self) -> Rotation {
        Rotation::random(&mut self.rng)
    }

    /// Volume.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Close-approach rate of a pair, paper eq. 1: π (r_i + r_j)² |v_i − v_j|.
    pub fn gamma(&self, a: &Cluster, b: &Cluster) -> f64 {
        let r = a.r_enc + b.r_enc;
        std::f64::consts::PI * r * r * (a.fall_speed(self.alpha) - b.fall_speed(self.alpha)).abs()
    }

    /// Errors if all clusters fall at the same speed.
    pub fn check_motion(&self) -> Result<(), ParticleError> {
        let speeds = self.classes.speeds();
        let (lo, hi) = speeds.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
        if hi - lo <= 1e-12 * hi {
            Err(ParticleError::NoRelativeMotion)
        } else {
            Ok(())
        }
    }

    /// A pair `(i, j)` of cluster slots, `i ≠ j`, drawn from the majorant
    /// M_ij = π (r_i + r_j)² D_ab / V of [`crate::speed_classes`] (D_ab the
    /// speed bound of the pair's speed classes), with the majorant's total
    /// rate Σ M_ij (per unit time). `(None, 0.0)` when no pair can approach.
    pub fn propose_pair(&mut self) -> (Option<(usize, usize)>, f64) {
        let p = self.classes.propose(&mut self.rng);
        let pair = p.pair.map(|((i, _), (j, _))| (i, j));
        (pair, std::f64::consts::PI * p.total / self.volume)
    }

    /// One proposal from the majorant: advances time by an exponential
    /// waiting time of the majorant's total rate and returns the pair if it
    /// is accepted as a close approach (probability Γ_ij / M_ij =
    /// |v_i − v_j| / D_ab), so that approaches occur at rate Γ_ij / V
    /// exactly. `None` without advancing time when no pair can approach
    /// (fewer than two clusters, or all at one speed).
    pub fn approach(&mut self) -> Option<(usize, usize)> {
        let p = self.classes.propose(&mut self.rng);
        if p.total <= 0.0 {
            return None;
        }
        let rate = std::f64::consts::PI * p.total / self.volume;
        let u: f64 = self.rng.random();
        self.t -= (1.0 - u).ln() / rate;
        self.counters.proposals += 1;
        let ((i, vi), (j, vj)) = p.pair?;
        // the cached speeds: no pow, no pointer chase
        let dv = (vi - vj).abs();
        (self.rng.random::<f64>() * p.bound < dv).then_some((i, j))
    }

    /// One proposal: advances time, tests a close approach, and joins the
    /// pair on a hit. Returns whether a collision happened.
    pub fn step(&mut self) -> bool {
        match self.approach() {
            Some((i, j)) => self.try_join(i, j),
            None => false,
        }
    }

    /// The ballistic cluster–cluster limit (all close-approach rates
    /// equal): a uniformly chosen pair gets one trajectory. Time does not
    /// advance. Returns whether it joined.
    pub fn step_uniform(&mut self) -> bool {
        let n = self.alive.len();
        let i = self.alive[self.rng.random_range(0..n)];
        let j = loop {
            let j = self.alive[self.rng.random_range(0..n)];
            if j != i {
                break j;
            }
        };
        self.try_join(i as usize, j as usize)
    }

    /// One trajectory for the pair (i, j); joins them on a hit.
    fn try_join(&mut self, i: usize, j: usize) -> bool {
        let (a, b) = (
            self.slots[i].as_ref().unwrap(),
            self.slots[j].as_ref().unwrap(),
        );
        self.counters.approaches += 1;
        self.workspace.tests = 0;
        self.workspace.placed = 0;
        let found = trial_in(a, b, &mut self.rng, &mut self.workspace);
        self.counters.segment_tests += self.workspace.tests;
        self.counters.rods_placed += self.workspace.placed;
        let Some(contact) = found else {
            return false;
        };
        let (ma, mb) = (a.mass, b.mass);
        let joined = Cluster::from_contact(contact, ma + mb);
        self.records.push(ClusterRecord {
            t: self.t,
            mass: joined.mass,
            rods: joined.rods.len(),
            rg: joined.rg,
            r_enc: joined.r_enc,
            parents: (ma, mb),
        });
        self.take(j);
        self.take(i);
        // i keeps its slot and re-enters the live list
        self.position[i] = self.alive.len() as u32;
        self.alive.push(i as u32);
        self.put(i, joined);
        self.mass2 += 2.0 * ma * mb;
        self.counters.collisions += 1;
        true
    }
}
