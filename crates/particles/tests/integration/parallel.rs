//! One run on many threads is the run on one: proposals computed ahead in
//! parallel batches commit exactly the sequence of one proposal after the
//! other, so the whole serialised state (clusters, records, counters, time,
//! random streams) is the same to the last byte for 1, 2 and 3 threads, for
//! batches cut short by a stop condition, and for a run saved on one
//! number of threads and continued on another.

use rand::SeedableRng;
use smolsed_particles::{BatchStats, Config, FallSpeed, Monomer, Simulation, Stop};

fn system(monomer: Monomer, monomers: usize, alpha: f64) -> Simulation {
    let config = Config {
        monomer,
        monomers,
        fall: FallSpeed::power_law(alpha),
        n0: 1.0,
    };
    Simulation::new(&config, rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(21))
}

fn bytes(sim: &Simulation) -> Vec<u8> {
    postcard::to_allocvec(sim).unwrap()
}

fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The states a run passes through: after 30 000 proposals, at the first
/// join that brings s to 40 (the batch is cut there), and 40 000 proposals
/// later; with the batch statistics.
fn milestones(monomer: Monomer, threads: usize) -> (Vec<Vec<u8>>, BatchStats) {
    on_threads(threads, || {
        let mut sim = system(monomer, 40_000, 0.6);
        let mut stats = BatchStats::default();
        let mut out = Vec::new();
        assert_eq!(
            sim.run_counted(30_000, |_| false, &mut stats),
            Stop::Proposals
        );
        out.push(bytes(&sim));
        assert_eq!(
            sim.run_counted(u64::MAX, |s| s.s() >= 40.0, &mut stats),
            Stop::Condition
        );
        out.push(bytes(&sim));
        let until = sim.counters().proposals + 40_000;
        assert_eq!(
            sim.run_counted(until, |_| false, &mut stats),
            Stop::Proposals
        );
        out.push(bytes(&sim));
        (out, stats)
    })
}

#[test]
fn any_number_of_threads_commits_the_sequential_run() {
    for monomer in [Monomer::Rods, Monomer::Rosettes] {
        // one proposal after the other, by step()
        let mut sim = system(monomer, 40_000, 0.6);
        while sim.counters().proposals < 30_000 {
            sim.step();
        }
        let first = bytes(&sim);
        while sim.s() < 40.0 {
            sim.step();
        }
        let second = bytes(&sim);
        let until = sim.counters().proposals + 40_000;
        while sim.counters().proposals < until {
            sim.step();
        }
        let sequential = vec![first, second, bytes(&sim)];
        for threads in [1, 2, 3] {
            let (got, stats) = milestones(monomer, threads);
            eprintln!("{monomer:?}, {threads} threads: {stats:?}");
            for (k, (a, b)) in got.iter().zip(&sequential).enumerate() {
                assert!(
                    a == b,
                    "{monomer:?}: state {k} differs on {threads} threads"
                );
            }
            if threads > 1 {
                // the parallel path was taken, and drew again after joins
                assert!(stats.batches * 2 < stats.committed, "{stats:?}");
                assert!(stats.redrawn > 0 && stats.retried > 0, "{stats:?}");
            }
        }
    }
}

/// Saved after 2 threads, continued on 3, then on 1: the state of the run
/// that was never stopped.
#[test]
fn a_run_continued_on_other_threads_is_the_same_run() {
    let straight = on_threads(1, || {
        let mut sim = system(Monomer::Rods, 30_000, 0.55);
        sim.run(200_000, |_| false);
        bytes(&sim)
    });
    let saved = on_threads(2, || {
        let mut sim = system(Monomer::Rods, 30_000, 0.55);
        sim.run(70_000, |_| false);
        bytes(&sim)
    });
    let saved = on_threads(3, || {
        let mut sim: Simulation = postcard::from_bytes(&saved).unwrap();
        sim.run(130_000, |_| false);
        bytes(&sim)
    });
    let resumed = on_threads(1, || {
        let mut sim: Simulation = postcard::from_bytes(&saved).unwrap();
        sim.run(200_000, |_| false);
        bytes(&sim)
    });
    assert!(resumed == straight, "the resumed state differs");
}

/// A system that runs out of pairs ends the run instead of spinning: two
/// clusters join and leave one.
#[test]
fn a_run_ends_when_no_pair_can_approach() {
    for threads in [1, 2] {
        on_threads(threads, || {
            let mut sim = system(Monomer::Rods, 2, 0.6);
            assert_eq!(sim.run(u64::MAX, |_| false), Stop::Exhausted);
            assert_eq!(sim.clusters(), 1);
            assert_eq!(sim.counters().collisions, 1);
        });
    }
}

/// Called from a thread outside any pool with 2 threads set (as a one-run
/// ensemble calls it: rayon runs a one-item parallel loop on the caller),
/// the loop moves onto a worker of the global pool, and commits the run of
/// one thread.
#[test]
fn a_run_called_from_outside_the_pool_runs_on_a_worker() {
    let one = on_threads(1, || {
        let mut sim = system(Monomer::Rods, 20_000, 0.6);
        sim.run(50_000, |_| false);
        bytes(&sim)
    });
    assert!(rayon::current_thread_index().is_none());
    let mut sim = system(Monomer::Rods, 20_000, 0.6);
    sim.set_threads(2);
    let on_worker = std::sync::atomic::AtomicBool::new(true);
    let mut stats = BatchStats::default();
    sim.run_counted(
        50_000,
        |_| {
            let here = rayon::current_thread_index().is_some();
            on_worker.fetch_and(here, std::sync::atomic::Ordering::Relaxed);
            false
        },
        &mut stats,
    );
    assert!(stats.batches * 2 < stats.committed, "{stats:?}");
    assert!(on_worker.into_inner(), "a stop test ran outside the pool");
    assert!(bytes(&sim) == one, "the state differs from one thread's");
}
