//! Many proposals at once, the same run: upcoming proposals and their
//! close-approach trials are computed ahead, in parallel, from the system
//! as it stands, then committed in order.
//!
//! Proposal n is a pure function of the system left by proposals 0 … n−1
//! and of n (it draws from its own streams), and so is its trial. A batch
//! of proposals n₀ … n₀+B−1 is computed from the system at n₀ on every
//! thread; they are committed one after the other. Until the first join of
//! the batch the system is the one they were computed from, so each is
//! exactly what one proposal after the other would give. After a join, each
//! later proposal is drawn again from the changed system with its own
//! numbers (cheap: the same memory was just read); if it gives the same
//! pair and the same acceptance, and neither cluster of the pair took part
//! in a join of this batch, its trial — a pure function of the two
//! clusters and its numbers — is the one computed ahead and is committed;
//! otherwise the trial is made again for the pair drawn. The committed
//! sequence is therefore the sequential one for any batch size and any
//! number of threads: the files are byte-identical.

use crate::simulation::{Drawn, Stop, Trial};
use crate::{Simulation, Workspace};
use rayon::prelude::*;
use std::cell::RefCell;

/// Proposals per thread in a batch (computed in one run of
/// `Simulation::speculate_run`, whose reads of the clusters overlap).
pub const BATCH_PER_THREAD: usize = 8;

thread_local! {
    /// Each worker thread's trial buffers.
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::default());
}

/// Work of the batches (for the speed-up estimate; not part of the state).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BatchStats {
    /// Batches computed.
    pub batches: u64,
    /// Proposals computed ahead.
    pub computed: u64,
    /// Proposals committed.
    pub committed: u64,
    /// Committed proposals drawn again after a join of their batch.
    pub redrawn: u64,
    /// Trials made again in the commit (their pair or a cluster changed).
    pub retried: u64,
    /// Trials computed ahead and never committed (past the batch's end).
    pub discarded_trials: u64,
    /// Trials computed ahead.
    pub trials: u64,
}

impl Simulation {
    /// Commits proposals in order until a join makes `stop` hold, the
    /// proposal count reaches `until`, or no pair can approach; returns
    /// which. With more than one thread ([`Simulation::set_threads`]) the
    /// proposals are computed ahead in parallel batches; the committed
    /// sequence, and so every later state, is that of one [`Simulation::step`]
    /// after the other.
    pub fn run(&mut self, until: u64, stop: impl Fn(&Simulation) -> bool + Sync) -> Stop {
        self.run_counted(until, stop, &mut BatchStats::default())
    }

    /// [`Simulation::run`], adding the work of its batches to `stats`.
    ///
    /// Called from a thread outside the rayon pool with more than one
    /// thread, the loop moves onto a worker of the pool for its duration:
    /// a batch computed from outside would hand the whole batch to the pool
    /// and sleep until it is done, two thread wake-ups a batch (measured on
    /// 10⁶ rods: 1.9·10⁶ context switches and 15 s of system time against
    /// 5·10⁴ and 4 s from a worker).
    pub fn run_counted(
        &mut self,
        until: u64,
        stop: impl Fn(&Simulation) -> bool + Sync,
        stats: &mut BatchStats,
    ) -> Stop {
        if self.threads() > 1 && rayon::current_thread_index().is_none() {
            return rayon::scope(|_| self.run_batches(until, &stop, stats));
        }
        self.run_batches(until, &stop, stats)
    }

    /// The loop of [`Simulation::run_counted`] on the calling thread.
    fn run_batches(
        &mut self,
        until: u64,
        stop: &(impl Fn(&Simulation) -> bool + Sync),
        stats: &mut BatchStats,
    ) -> Stop {
        let threads = self.threads();
        let width = threads * BATCH_PER_THREAD;
        let mut ahead: Vec<(Drawn, Trial)> = Vec::with_capacity(width);
        loop {
            let n0 = self.counters().proposals;
            if n0 >= until {
                return Stop::Proposals;
            }
            let b = width.min((until - n0) as usize);
            ahead.clear();
            if threads == 1 {
                WORKSPACE.with_borrow_mut(|ws| self.speculate_run(n0, b, ws, &mut ahead));
            } else {
                let sim = &*self;
                let chunks: Vec<Vec<(Drawn, Trial)>> = (0..b.div_ceil(BATCH_PER_THREAD))
                    .into_par_iter()
                    .map(|c| {
                        let from = c * BATCH_PER_THREAD;
                        let len = BATCH_PER_THREAD.min(b - from);
                        let mut out = Vec::with_capacity(len);
                        WORKSPACE.with_borrow_mut(|ws| {
                            sim.speculate_run(n0 + from as u64, len, ws, &mut out)
                        });
                        out
                    })
                    .collect();
                ahead.extend(chunks.into_iter().flatten());
            }
            stats.batches += 1;
            stats.computed += b as u64;
            stats.trials += ahead.iter().filter(|o| o.0.accepted).count() as u64;
            if let Some(end) = self.commit_batch(n0, &mut ahead, stop, stats) {
                return end;
            }
        }
    }

    /// Commits the proposals computed ahead from `n0` on, drawing again
    /// after the first join; `Some` when the run must end.
    fn commit_batch(
        &mut self,
        n0: u64,
        ahead: &mut Vec<(Drawn, Trial)>,
        stop: &impl Fn(&Simulation) -> bool,
        stats: &mut BatchStats,
    ) -> Option<Stop> {
        // the slots of the clusters joined in this batch
        let mut touched: Vec<u32> = Vec::new();
        let total = ahead.len();
        for (k, (drawn, trial)) in ahead.drain(..).enumerate() {
            let n = n0 + k as u64;
            let (drawn, trial) = if touched.is_empty() {
                (drawn, trial)
            } else {
                stats.redrawn += 1;
                self.confirm(n, drawn, trial, &touched, stats)
            };
            if drawn.rate <= 0.0 {
                return Some(Stop::Exhausted);
            }
            let pair = drawn.pair;
            stats.committed += 1;
            if self.commit(&drawn, trial) {
                let (i, j) = pair.expect("a join has a pair");
                touched.extend([i, j]);
                if stop(self) {
                    stats.discarded_trials += (total - k - 1) as u64;
                    return Some(Stop::Condition);
                }
            }
        }
        None
    }

    /// Proposal `n` drawn again from the system as it is now, with the
    /// trial computed ahead if it still applies, else made again.
    fn confirm(
        &self,
        n: u64,
        ahead: Drawn,
        trial: Trial,
        touched: &[u32],
        stats: &mut BatchStats,
    ) -> (Drawn, Trial) {
        let drawn = self.draw(n);
        let pair = match drawn.pair {
            Some(pair) if drawn.accepted => pair,
            _ => return (drawn, Trial::Skipped),
        };
        let same = ahead.pair == drawn.pair && ahead.accepted;
        let intact = !touched.contains(&pair.0) && !touched.contains(&pair.1);
        if same && intact {
            return (drawn, trial);
        }
        stats.retried += 1;
        let trial = WORKSPACE.with_borrow_mut(|ws| self.trial(n, pair, ws));
        (drawn, trial)
    }
}
