//! The event loop of the paper's simulation (§III): close approaches
//! sampled ∝ Γ_ij = π (r_i + r_j)² |v_i − v_j| (eq. 1) by thinning against
//! the factorised majorant 2π (r_i² + r_j²)(v_i + v_j) ≥ Γ_ij, one trajectory
//! per approach, rigid sticking on a hit.

use crate::fenwick::Fenwick;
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
}

/// Errors of the simulation.
#[derive(Debug, Clone, PartialEq)]
pub enum ParticleError {
    /// All clusters fall at the same speed: no close approach can happen.
    NoRelativeMotion,
}

impl std::fmt::Display for ParticleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParticleError::NoRelativeMotion => write!(
                f,
                "every cluster falls at the same speed, so no collision can happen (use a mixture of sizes)"
            ),
        }
    }
}

impl std::error::Error for ParticleError {}

/// One system of clusters in a volume V = N0/n0. Serialises whole — the
/// random stream and the trees' rounding history included — so that a
/// restored system continues bit for bit.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    alpha: f64,
    volume: f64,
    slots: Vec<Option<Cluster>>,
    alive: Vec<usize>,
    position: Vec<usize>,
    r2: Fenwick,
    v: Fenwick,
    r2v: Fenwick,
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
        let mut s = Simulation {
            alpha,
            volume,
            slots: Vec::with_capacity(n),
            alive: (0..n).collect(),
            position: (0..n).collect(),
            r2: Fenwick::new(n),
            v: Fenwick::new(n),
            r2v: Fenwick::new(n),
            t: 0.0,
            mass: clusters.iter().map(|c| c.mass).sum(),
            mass2: clusters.iter().map(|c| c.mass * c.mass).sum(),
            rng,
            counters: Counters::default(),
            records: Vec::new(),
            workspace: Workspace::default(),
        };
        for (i, c) in clusters.into_iter().enumerate() {
            s.slots.push(None);
            s.put(i, c);
        }
        s
    }

    fn put(&mut self, i: usize, c: Cluster) {
        let (r2, v) = (c.r_enc * c.r_enc, c.fall_speed(self.alpha));
        self.r2.set(i, r2);
        self.v.set(i, v);
        self.r2v.set(i, r2 * v);
        self.slots[i] = Some(c);
    }

    fn take(&mut self, i: usize) -> Cluster {
        self.r2.set(i, 0.0);
        self.v.set(i, 0.0);
        self.r2v.set(i, 0.0);
        let p = self.position[i];
        let last = *self.alive.last().unwrap();
        self.alive.swap_remove(p);
        if last != i {
            self.position[last] = p;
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

    /// The live clusters.
    pub fn live(&self) -> impl Iterator<Item = &Cluster> {
        self.alive.iter().map(|&i| self.slots[i].as_ref().unwrap())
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
        let speeds = self.alive.iter().map(|&i| self.v.get(i));
        let (lo, hi) = speeds.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
        if hi - lo <= 1e-12 * hi {
            Err(ParticleError::NoRelativeMotion)
        } else {
            Ok(())
        }
    }

    /// A pair `(i, j)`, `i ≠ j`, drawn with probability ∝
    /// `(r_i² + r_j²)(v_i + v_j)`, plus the majorant total rate; `None` for
    /// a fictitious diagonal proposal (rejected, but its time counts).
    pub fn propose_pair(&mut self) -> (Option<(usize, usize)>, f64) {
        let n = self.alive.len() as f64;
        let (sa, sb, sab) = (self.r2.total(), self.v.total(), self.r2v.total());
        let w1 = sab * (n - 1.0);
        let w3 = sa * sb;
        let rate = 2.0 * std::f64::consts::PI * (w1 + w3) / self.volume;
        let u: f64 = self.rng.random();
        let pair = if u * (w1 + w3) < w1 {
            let i = self.r2v.sample(self.rng.random::<f64>() * sab);
            loop {
                let j = self.alive[self.rng.random_range(0..self.alive.len())];
                if j != i {
                    break Some((i, j));
                }
            }
        } else {
            let i = self.r2.sample(self.rng.random::<f64>() * sa);
            let j = self.v.sample(self.rng.random::<f64>() * sb);
            (i != j).then_some((i, j))
        };
        (pair, rate)
    }

    /// One proposal from the majorant: advances time and returns the pair if
    /// it is accepted as a close approach (probability Γ_ij / majorant), so
    /// that approaches occur at rate Γ_ij / V exactly.
    pub fn approach(&mut self) -> Option<(usize, usize)> {
        let (pair, rate) = self.propose_pair();
        let u: f64 = self.rng.random();
        self.t -= (1.0 - u).ln() / rate;
        self.counters.proposals += 1;
        let (i, j) = pair?;
        // the cached r² and v of the trees: no pow, no pointer chase
        let (ri2, rj2, vi, vj) = (self.r2.get(i), self.r2.get(j), self.v.get(i), self.v.get(j));
        let majorant = 2.0 * (ri2 + rj2) * (vi + vj);
        let r = ri2.sqrt() + rj2.sqrt();
        let gamma = r * r * (vi - vj).abs();
        (self.rng.random::<f64>() * majorant < gamma).then_some((i, j))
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
        self.try_join(i, j)
    }

    /// One trajectory for the pair (i, j); joins them on a hit.
    fn try_join(&mut self, i: usize, j: usize) -> bool {
        let (a, b) = (
            self.slots[i].as_ref().unwrap(),
            self.slots[j].as_ref().unwrap(),
        );
        self.counters.approaches += 1;
        self.workspace.tests = 0;
        let found = trial_in(a, b, &mut self.rng, &mut self.workspace);
        self.counters.segment_tests += self.workspace.tests;
        let Some(contact) = found else {
            return false;
        };
        let (ma, mb) = (a.mass, b.mass);
        let joined = Cluster::with_mass(contact.rods, ma + mb);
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
        self.position[i] = self.alive.len();
        self.alive.push(i);
        self.put(i, joined);
        self.mass2 += 2.0 * ma * mb;
        self.counters.collisions += 1;
        true
    }
}
