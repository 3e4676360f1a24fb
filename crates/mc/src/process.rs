//! One realisation of the Marcus–Lushnikov process.

use crate::McError;
use crate::classes::MassClasses;
use rand::RngExt;
use rand_xoshiro::Xoshiro256PlusPlus;
use smolsed_kernel::{Kernel, MassGrid, Outputs};
use std::sync::Arc;

/// Work counters of one run.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Counters {
    /// Proposed pairs.
    pub proposals: u64,
    /// Accepted pairs (coagulation events).
    pub events: u64,
}

/// The state of one run at one output.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunOutput {
    /// Time.
    pub t: f64,
    /// Number of clusters.
    pub clusters: usize,
    /// `[M0, M1, M2]` per unit volume.
    pub moments: [f64; 3],
    /// Clusters per unit volume in each bin of the output grid.
    pub counts: Vec<f64>,
}

/// The share of the total mass past which one cluster may be a gel
/// ([`Process::run`]'s check).
pub const GEL_SHARE: f64 = 0.1;

/// How many times the weight-average mass of the other clusters the largest
/// must be to count as a gel ([`Process::run`]'s check).
pub const GEL_SEPARATION: f64 = 10.0;

/// The fewest other clusters (the sol) beside a gel ([`Process::run`]'s
/// check): with fewer, one cluster holding much of the mass is the end of
/// any finite system, gel or not.
pub const GEL_MIN_SOL: usize = 1000;

/// One Marcus–Lushnikov system: clusters by mass class, the majorants and
/// their row sums, time and counters.
pub struct Process {
    kernel: Arc<dyn Kernel>,
    volume: f64,
    members: Vec<Vec<u64>>,
    /// Majorant `K̂_cd`, row-major `C × C`.
    bound: Vec<f64>,
    /// `R_c = Σ_d K̂_cd (n_d − δ_cd)`.
    row: Vec<f64>,
    n_classes: usize,
    top_class: usize,
    t: f64,
    clusters: usize,
    mass: f64,
    mass2: f64,
    rng: Xoshiro256PlusPlus,
    counters: Counters,
    /// The majorant total rate computed by the last `next_proposal_time`.
    rate: f64,
    /// Whether [`Process::run`] errors when the system gels.
    gel_check: bool,
}

impl std::fmt::Debug for Process {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Process")
            .field("t", &self.t)
            .field("clusters", &self.clusters)
            .finish()
    }
}

impl Process {
    /// A system of the given integer masses in volume `volume`.
    pub fn new(
        kernel: Arc<dyn Kernel>,
        masses: &[u64],
        volume: f64,
        rng: Xoshiro256PlusPlus,
    ) -> Self {
        let total: u64 = masses.iter().sum();
        let n_classes = MassClasses::count_for(total);
        let mut members = vec![Vec::new(); n_classes];
        for &m in masses {
            members[MassClasses::of(m)].push(m);
        }
        let mut bound = vec![0.0; n_classes * n_classes];
        for c in 0..n_classes {
            for d in 0..n_classes {
                bound[c * n_classes + d] =
                    kernel.bound(MassClasses::range(c), MassClasses::range(d));
            }
        }
        let top_class = (0..n_classes)
            .rev()
            .find(|&c| !members[c].is_empty())
            .unwrap_or(0);
        let mass = masses.iter().map(|&m| m as f64).sum();
        let mass2 = masses.iter().map(|&m| (m as f64).powi(2)).sum();
        let mut p = Process {
            kernel,
            volume,
            members,
            bound,
            row: vec![0.0; n_classes],
            n_classes,
            top_class,
            t: 0.0,
            clusters: masses.len(),
            mass,
            mass2,
            rng,
            counters: Counters::default(),
            rate: 0.0,
            gel_check: false,
        };
        p.recompute_rows();
        p
    }

    fn recompute_rows(&mut self) {
        for c in 0..self.n_classes {
            let b = &self.bound[c * self.n_classes..(c + 1) * self.n_classes];
            self.row[c] = (0..=self.top_class)
                .map(|d| b[d] * self.members[d].len() as f64)
                .sum::<f64>()
                - if self.members[c].is_empty() {
                    0.0
                } else {
                    b[c]
                };
        }
    }

    /// Time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Number of clusters.
    pub fn clusters(&self) -> usize {
        self.clusters
    }

    /// `s = M2/M1`.
    pub fn s(&self) -> f64 {
        self.mass2 / self.mass
    }

    /// Work counters so far.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Every cluster's mass.
    pub fn masses(&self) -> impl Iterator<Item = u64> + '_ {
        self.members.iter().flatten().copied()
    }

    /// Updates the row sums of the occupied classes (and of `class`) for a
    /// change of `delta` members of `class`; rows above the top class are
    /// rebuilt when the top class rises.
    fn change_count(&mut self, class: usize, delta: f64) {
        let n = self.n_classes;
        for c in 0..=self.top_class.max(class) {
            self.row[c] += self.bound[c * n + class] * delta;
        }
    }

    /// `R_c` from scratch over the occupied classes.
    fn row_of(&self, c: usize) -> f64 {
        let b = &self.bound[c * self.n_classes..(c + 1) * self.n_classes];
        (0..=self.top_class)
            .map(|d| b[d] * self.members[d].len() as f64)
            .sum::<f64>()
            - if self.members[c].is_empty() {
                0.0
            } else {
                b[c]
            }
    }

    fn add(&mut self, m: u64) {
        let c = MassClasses::of(m);
        if c > self.top_class {
            // classes above the old top were not kept up to date
            self.members[c].push(m);
            let old_top = self.top_class;
            self.top_class = c;
            for k in old_top + 1..=c {
                self.row[k] = self.row_of(k);
            }
            // and the occupied classes gain the new member's terms
            let n = self.n_classes;
            for k in 0..=old_top {
                self.row[k] += self.bound[k * n + c];
            }
            return;
        }
        // the −K̂_cc of R_c applies once the class has a member
        if self.members[c].is_empty() {
            self.row[c] -= self.bound[c * self.n_classes + c];
        }
        self.members[c].push(m);
        self.change_count(c, 1.0);
    }

    fn remove(&mut self, c: usize, k: usize) -> u64 {
        let m = self.members[c].swap_remove(k);
        self.change_count(c, -1.0);
        if self.members[c].is_empty() {
            self.row[c] += self.bound[c * self.n_classes + c];
            while self.top_class > 0 && self.members[self.top_class].is_empty() {
                self.top_class -= 1;
            }
        }
        m
    }

    /// The majorant total rate of unordered pairs, `Σ_c n_c R_c / (2V)`.
    fn majorant_rate(&self) -> f64 {
        (0..=self.top_class)
            .map(|c| self.members[c].len() as f64 * self.row[c])
            .sum::<f64>()
            / (2.0 * self.volume)
    }

    /// The time of the next proposal (an exponential waiting time on the
    /// majorant total rate), or `None` if no pair can ever merge.
    pub fn next_proposal_time(&mut self) -> Option<f64> {
        let rate = self.majorant_rate();
        if rate.is_nan() || rate <= 0.0 || self.clusters < 2 {
            return None;
        }
        self.rate = rate;
        let u: f64 = self.rng.random();
        Some(self.t - (1.0 - u).ln() / rate)
    }

    /// Proposes one pair at time `t_new` (from [`next_proposal_time`]),
    /// moves time there and merges the pair if it is accepted.
    ///
    /// [`next_proposal_time`]: Process::next_proposal_time
    pub fn attempt(&mut self, t_new: f64) -> Result<bool, McError> {
        let rate = self.rate;
        self.counters.proposals += 1;
        // class c ∝ n_c R_c, then d ∝ K̂_cd (n_d − δ_cd)
        let target = self.rng.random::<f64>() * rate * 2.0 * self.volume;
        let mut acc = 0.0;
        let mut c = self.top_class;
        for k in 0..=self.top_class {
            acc += self.members[k].len() as f64 * self.row[k];
            if acc > target {
                c = k;
                break;
            }
        }
        let b = &self.bound[c * self.n_classes..(c + 1) * self.n_classes];
        let target = self.rng.random::<f64>() * self.row[c];
        let mut acc = 0.0;
        let mut d = self.top_class;
        for k in 0..=self.top_class {
            let n = self.members[k].len() as f64 - if k == c { 1.0 } else { 0.0 };
            acc += b[k] * n;
            if acc > target {
                d = k;
                break;
            }
        }
        let (nc, nd) = (self.members[c].len(), self.members[d].len());
        let nd_avail = if c == d { nd - 1 } else { nd };
        if nc == 0 || nd_avail == 0 {
            // round-off in the row sums pointed at an empty class: resync
            self.recompute_rows();
            self.t = t_new;
            return Ok(false);
        }
        let i = self.rng.random_range(0..nc);
        let mut j = self.rng.random_range(0..nd_avail);
        if c == d && j >= i {
            j += 1;
        }
        let (mi, mj) = (self.members[c][i], self.members[d][j]);
        let k = self.kernel.rate(mi as f64, mj as f64);
        let bound = b[d];
        if k > bound * (1.0 + 1e-12) {
            return Err(McError::BoundViolated {
                x: mi as f64,
                y: mj as f64,
                value: k,
                bound,
            });
        }
        self.t = t_new;
        if self.rng.random::<f64>() * bound >= k {
            return Ok(false);
        }
        // merge: remove the later index first when both are in one class
        if c == d {
            let (hi, lo) = if i > j { (i, j) } else { (j, i) };
            self.remove(c, hi);
            self.remove(c, lo);
        } else {
            self.remove(c, i);
            self.remove(d, j);
        }
        let m = mi + mj;
        self.add(m);
        self.clusters -= 1;
        self.mass2 += 2.0 * mi as f64 * mj as f64;
        self.counters.events += 1;
        if self.counters.events.is_multiple_of(4096) {
            self.recompute_rows();
        }
        Ok(true)
    }

    /// The current state as an output on `grid` (counts per unit volume).
    pub fn snapshot(&self, t: f64, grid: &MassGrid) -> RunOutput {
        let mut counts = vec![0.0; grid.len()];
        for m in self.masses() {
            grid.deposit(m as f64, 1.0, &mut counts);
        }
        let v = self.volume;
        counts.iter_mut().for_each(|c| *c /= v);
        RunOutput {
            t,
            clusters: self.clusters,
            moments: [self.clusters as f64 / v, self.mass / v, self.mass2 / v],
            counts,
        }
    }

    /// Makes [`Process::run`] error when the system gels (off by default:
    /// the built-in kernels are refused past their gel time, or warned
    /// about, before a run starts).
    pub fn check_gelation(&mut self, on: bool) {
        self.gel_check = on;
    }

    /// Errors once the system has gelled: the largest cluster holds more
    /// than [`GEL_SHARE`] of the mass, is more than [`GEL_SEPARATION`] times
    /// the weight-average mass s' of the others, and they number at least
    /// [`GEL_MIN_SOL`]. Without a gel the separation stays far below: the
    /// largest of n clusters of a scaling distribution is about ln n times
    /// the mean (measured on the constant and sum kernels from 5000
    /// monomers down to 100 clusters, 20 runs each: at most 3–4 s', see
    /// the mc crate's process tests). O(1) until M2 passes `GEL_SHARE²` M1²,
    /// then one scan of the top class (≤ 2/`GEL_SHARE`² members).
    fn check_gel(&self, target: f64) -> Result<(), McError> {
        if self.mass2 < GEL_SHARE * GEL_SHARE * self.mass * self.mass {
            return Ok(());
        }
        let largest = self.members[self.top_class]
            .iter()
            .copied()
            .max()
            .unwrap_or(0);
        let m = largest as f64;
        let rest = self.mass - m;
        let sol_s = if rest > 0.0 {
            (self.mass2 - m * m) / rest
        } else {
            0.0
        };
        let sol = self.clusters - 1;
        if sol >= GEL_MIN_SOL && m > GEL_SHARE * self.mass && m > GEL_SEPARATION * sol_s {
            return Err(McError::Gelation {
                t: self.t,
                share: 100.0 * m / self.mass,
                largest,
                sol_s,
                target,
            });
        }
        Ok(())
    }

    /// Runs to every output in `outputs`, or until fewer than
    /// `min_clusters` clusters remain, or no pair can merge; with
    /// [`Process::check_gelation`] an error when the system gels before the
    /// last output ([`McError::Gelation`]).
    pub fn run(
        &mut self,
        outputs: &Outputs,
        grid: &MassGrid,
        min_clusters: usize,
        mut progress: impl FnMut(&Process),
    ) -> Result<(Vec<RunOutput>, crate::StopReason), McError> {
        let (targets, by_time) = match outputs {
            Outputs::Times(v) => (v.clone(), true),
            Outputs::SValues(v) => (v.clone(), false),
        };
        let mut out = Vec::with_capacity(targets.len());
        let mut next = 0;
        while !by_time && next < targets.len() && self.s() >= targets[next] {
            out.push(self.snapshot(self.t, grid));
            next += 1;
        }
        let mut since = 0u64;
        while next < targets.len() {
            if self.clusters < min_clusters {
                return Ok((out, crate::StopReason::TooFewClusters));
            }
            let Some(t_new) = self.next_proposal_time() else {
                if by_time {
                    // nothing can change any more: the state holds for ever
                    while next < targets.len() {
                        out.push(self.snapshot(targets[next], grid));
                        next += 1;
                    }
                    break;
                }
                return Ok((out, crate::StopReason::NoEvolution));
            };
            if by_time {
                // the state is constant until the proposal at t_new
                while next < targets.len() && targets[next] < t_new {
                    out.push(self.snapshot(targets[next], grid));
                    next += 1;
                }
                if next == targets.len() {
                    break;
                }
            }
            let merged = self.attempt(t_new)?;
            if merged && self.gel_check {
                self.check_gel(targets[next])?;
            }
            if !by_time && merged {
                while next < targets.len() && self.s() >= targets[next] {
                    out.push(self.snapshot(self.t, grid));
                    next += 1;
                }
            }
            since += 1;
            if since.is_multiple_of(65_536) {
                progress(self);
            }
        }
        Ok((
            out,
            if by_time {
                crate::StopReason::ReachedTime
            } else {
                crate::StopReason::ReachedS
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use smolsed_kernel::BuiltinKernel;

    /// The row sums kept up to date event by event equal the row sums
    /// computed from scratch, `R_c = Σ_d K̂_cd (n_d − δ_cd)`, after every
    /// proposal (before the periodic resync at 4096 events could hide a
    /// wrong update). One cluster of mass 4096 among the rods puts the top
    /// class high from the start, so merges land in empty classes below it
    /// as well as empty classes (both updates exercised); on the fall-speed
    /// kernel and on the sum kernel, whose K̂_cc > 0 for every class (the
    /// fall-speed kernel vanishes for equal masses, so its single-mass
    /// classes have K̂_cc = 0 and would not show a wrong −K̂_cc).
    #[test]
    fn incremental_row_sums_equal_the_row_sums_from_scratch() {
        let kernels: [Arc<dyn Kernel>; 2] = [
            Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap()),
            Arc::new(BuiltinKernel::Sum),
        ];
        for kernel in kernels {
            let mut masses: Vec<u64> = (0..8000).map(|i| 1 + (i % 2)).collect();
            masses.push(4096);
            let rng = Xoshiro256PlusPlus::seed_from_u64(7);
            let mut p = Process::new(kernel, &masses, 8000.0, rng);
            let (mut emptied, mut filled_below_top) = (0, 0);
            while p.counters.events < 4000 {
                let t = p.next_proposal_time().unwrap();
                let occupied = p.members.iter().filter(|m| !m.is_empty()).count();
                let top = p.top_class;
                p.attempt(t).unwrap();
                let now = p.members.iter().filter(|m| !m.is_empty()).count();
                if now < occupied {
                    emptied += 1;
                }
                if now > occupied && p.top_class == top {
                    filled_below_top += 1;
                }
                for c in 0..=p.top_class {
                    let scale: f64 = (0..=p.top_class)
                        .map(|d| p.bound[c * p.n_classes + d] * p.members[d].len() as f64)
                        .sum::<f64>()
                        .max(1.0);
                    let (kept, fresh) = (p.row[c], p.row_of(c));
                    assert!(
                        (kept - fresh).abs() <= 1e-9 * scale,
                        "event {}: class {c} row {kept} against {fresh}",
                        p.counters.events
                    );
                }
            }
            // classes did empty on the way and empty classes below the top
            // did fill, so both updates were exercised
            assert!(
                emptied > 0 && filled_below_top > 0,
                "{emptied} {filled_below_top}"
            );
        }
    }
}
