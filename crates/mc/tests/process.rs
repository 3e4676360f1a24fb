//! One Marcus–Lushnikov process on cases whose outcome is known without the
//! code under test: two monomers must merge, an s-value already reached is
//! recorded at t = 0, every proposal of the constant kernel is accepted (its
//! majorant is exact), and the progress callback fires once per 65 536
//! proposals.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid, Outputs};
use smolsed_mc::{Process, StopReason};
use std::sync::Arc;

fn grid() -> MassGrid {
    MassGrid::new(
        GridSpec {
            exact_below: 16,
            bins_per_decade: 10,
            max_mass: None,
        },
        1e6,
    )
    .unwrap()
}

fn constant() -> Arc<dyn Kernel> {
    Arc::new(BuiltinKernel::Constant)
}

/// Two monomers in unit volume merge at rate 1: by t = 50 they have merged
/// (probability 1 − e⁻⁵⁰), after which nothing can change, so every later
/// output holds the single dimer.
#[test]
fn two_monomers_merge_and_the_dimer_holds_for_ever() {
    let rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut p = Process::new(constant(), &[1, 1], 1.0, rng);
    let (out, stop) = p
        .run(&Outputs::Times(vec![50.0, 100.0, 1e9]), &grid(), 0, |_| {})
        .unwrap();
    assert_eq!(stop, StopReason::ReachedTime);
    assert_eq!(out.len(), 3);
    for (o, t) in out.iter().zip([50.0, 100.0, 1e9]) {
        assert_eq!(o.t, t);
        assert_eq!(o.clusters, 1);
        assert_eq!(o.moments, [1.0, 2.0, 4.0]);
    }
    assert_eq!(p.counters().events, 1);
    assert!(p.t() > 0.0 && p.t() < 50.0, "merged at {}", p.t());
    assert_eq!(p.masses().collect::<Vec<_>>(), vec![2]);
}

/// Monodisperse start: s = 1 is reached at t = 0 and recorded with the
/// initial state; s = 1.5 later (mean field: s = 1 + t for n0 = 1, so near
/// t = 0.5), at the time the process reports.
#[test]
fn an_s_value_already_reached_is_recorded_at_time_zero() {
    let n = 1000;
    let rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let mut p = Process::new(constant(), &vec![1; n], n as f64, rng);
    let (out, stop) = p
        .run(&Outputs::SValues(vec![1.0, 1.5]), &grid(), 0, |_| {})
        .unwrap();
    assert_eq!(stop, StopReason::ReachedS);
    assert_eq!(out.len(), 2);
    assert_eq!((out[0].t, out[0].clusters), (0.0, n));
    assert!(
        out[1].t > 0.3 && out[1].t < 0.7,
        "t(s = 1.5) = {}",
        out[1].t
    );
    assert_eq!(p.t(), out[1].t);
    assert!(p.s() >= 1.5);
}

/// The constant kernel's majorant equals the kernel (K̂ = K = 1, integer row
/// sums without round-off), so thinning accepts every proposal; the progress
/// callback is called once per 65 536 proposals.
#[test]
fn constant_kernel_accepts_every_proposal_and_progress_is_periodic() {
    let n = 1 << 18;
    let rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let mut p = Process::new(constant(), &vec![1; n], n as f64, rng);
    let mut calls = 0u64;
    let (out, _) = p
        .run(&Outputs::Times(vec![2.0]), &grid(), 0, |_| calls += 1)
        .unwrap();
    let c = p.counters();
    // M0 = n/(1 + t/2) = n/2 at t = 2: about n/2 events
    assert!(
        (c.events as f64 / (n / 2) as f64 - 1.0).abs() < 0.01,
        "{c:?}"
    );
    assert_eq!(c.proposals, c.events);
    assert_eq!(out[0].clusters as u64, n as u64 - c.events);
    assert_eq!(calls, c.proposals / 65_536);
    assert!(calls >= 1);
}
