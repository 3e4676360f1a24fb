//! One Marcus–Lushnikov process on cases whose outcome is known without the
//! code under test: two monomers must merge, an s-value already reached is
//! recorded at t = 0, every proposal of the constant kernel is accepted (its
//! majorant is exact), and the progress callback fires once per 65 536
//! proposals.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid, Outputs};
use smolsed_mc::{McError, Process, StopReason};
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

/// The largest cluster over the weight-average mass s' of the others, and
/// the largest's share of the mass.
fn separation(p: &Process) -> (f64, f64) {
    let masses: Vec<f64> = p.masses().map(|m| m as f64).collect();
    let largest = masses.iter().copied().fold(0.0, f64::max);
    let (m1, m2) = masses
        .iter()
        .fold((0.0, 0.0), |(a, b), m| (a + m, b + m * m));
    let rest = (m2 - largest * largest) / (m1 - largest);
    (largest / rest, largest / m1)
}

/// K = xy gels at t = 1/n0 = 1 (Ziff & Stell 1980: the gel's share g
/// solves g = 1 − e^{−t g}, 0.18 at t = 1.1, 0.58 at t = 1.5): asked for
/// t = 3, a run of 20 000 monomers stops with the gel error a little after
/// t = 1, where one cluster holds more than 10% of the mass, and reports the
/// numbers that make it a gel.
#[test]
fn a_gelling_kernel_stops_with_the_time_of_the_gel() {
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Product);
    for seed in 1..=3 {
        let rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut p = Process::new(kernel.clone(), &vec![1; 20_000], 20_000.0, rng);
        p.check_gelation(true);
        let err = p
            .run(&Outputs::Times(vec![0.5, 3.0]), &grid(), 0, |_| {})
            .unwrap_err();
        let McError::Gelation {
            t,
            share,
            largest,
            sol_s,
            target,
        } = err
        else {
            panic!("not a gel error: {err}");
        };
        eprintln!("seed {seed}: t {t:.4}, share {share:.2}%, largest {largest}, s' {sol_s:.2}");
        // g(t) > 0.1 needs t > −ln(0.9)/0.1 = 1.054; fluctuations of a
        // system of 20 000 shift it by a few hundredths
        assert!(t > 1.0 && t < 1.15, "t = {t}");
        assert!(share > 10.0 && largest > 2000 && sol_s * 10.0 < largest as f64);
        assert_eq!(target, 3.0);
        assert!(err_message_names_the_time(&McError::Gelation {
            t,
            share,
            largest,
            sol_s,
            target
        }));
    }
}

fn err_message_names_the_time(e: &McError) -> bool {
    let text = e.to_string();
    text.contains("gels") && text.contains("by t = 1.")
}

/// Without a gel the check never fires: the constant kernel runs from
/// 20 000 monomers down to 30 clusters (s-values far past any output a
/// user would ask), and while at least 1000 remain no state comes within
/// half of both gel thresholds at once (the smaller of share / GEL_SHARE
/// and separation / GEL_SEPARATION, the worst of 20 runs, printed: 0.11).
/// The sum kernel, of degree 1, is not checked ([`sampled_degree`]): its
/// heavy tail gives one cluster 10% of the mass beside 1000 others in a
/// system of 20 000 (one run in 20 at t = 2.84), a finite-size effect and
/// no gel.
#[test]
fn a_kernel_that_does_not_gel_runs_down_to_few_clusters() {
    let kernels: [(&str, Arc<dyn Kernel>); 1] = [("constant", Arc::new(BuiltinKernel::Constant))];
    for (name, kernel) in kernels {
        let (mut worst, mut share_max): (f64, f64) = (0.0, 0.0);
        for seed in 1..=20 {
            let rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut p = Process::new(kernel.clone(), &vec![1; 20_000], 20_000.0, rng);
            p.check_gelation(true);
            // the run's own check, to its stop at 30 clusters
            let (_, stop) = p
                .run(&Outputs::SValues(vec![1e9]), &grid(), 30, |_| {})
                .unwrap_or_else(|e| panic!("{name}, seed {seed}: {e}"));
            assert_eq!(stop, StopReason::TooFewClusters);
            // and the separation measured along a second run
            let rng = Xoshiro256PlusPlus::seed_from_u64(100 + seed);
            let mut p = Process::new(kernel.clone(), &vec![1; 20_000], 20_000.0, rng);
            while p.clusters() > smolsed_mc::GEL_MIN_SOL {
                let t = p.next_proposal_time().unwrap();
                if p.attempt(t).unwrap() {
                    // how near both conditions of a gel come at once
                    let (ratio, share) = separation(&p);
                    let score =
                        (ratio / smolsed_mc::GEL_SEPARATION).min(share / smolsed_mc::GEL_SHARE);
                    if score > worst {
                        (worst, share_max) = (score, share);
                    }
                }
            }
        }
        eprintln!("{name}: nearest to a gel {worst:.3} of the thresholds (share {share_max:.4})");
        assert!(worst > 0.01 && worst < 0.5, "{name}: {worst}");
    }
}

/// The degrees of the kernels whose degree is known: xy 2, x + y 1, 1 0,
/// and the paper's kernel α + 1/d_f (0.6 + 1/2.5 = 1 at α = 0.6, d_f 2.5;
/// its sampled value is the smallest over pairs, all equal for a
/// homogeneous kernel).
#[test]
fn sampled_degrees_are_the_kernels_degrees() {
    use smolsed_mc::sampled_degree;
    let cases: [(BuiltinKernel, f64); 4] = [
        (BuiltinKernel::Product, 2.0),
        (BuiltinKernel::Sum, 1.0),
        (BuiltinKernel::Constant, 0.0),
        (
            BuiltinKernel::diffsed(0.55, Some(2.2)).unwrap(),
            0.55 + 1.0 / 2.2,
        ),
    ];
    for (k, degree) in cases {
        let got = sampled_degree(&k).unwrap();
        assert!(
            (got - degree).abs() < 1e-12,
            "{}: {got} against {degree}",
            k.name()
        );
    }
}

/// A kernel of 1 with a plateau of 101 on the whole masses 34–63: the
/// default majorant samples each class box on a 9 × 9 grid (for (32, 64]
/// the masses 33, 36.875, …, 64, whole only at the ends), so it bounds the
/// kernel at 1.5 there; the run must stop with `BoundViolated` the first
/// time such a pair is proposed, not sample a biased process.
#[derive(Debug)]
struct Plateau;

impl Kernel for Plateau {
    fn rate(&self, x: f64, y: f64) -> f64 {
        let inside = |m: f64| m.fract() == 0.0 && (34.0..=63.0).contains(&m);
        if inside(x) && inside(y) { 101.0 } else { 1.0 }
    }
    fn name(&self) -> &str {
        "plateau"
    }
}

#[test]
fn a_peak_the_default_majorant_misses_stops_the_run_naming_it() {
    let kernel: Arc<dyn Kernel> = Arc::new(Plateau);
    assert_eq!(kernel.bound((33.0, 64.0), (33.0, 64.0)), 1.5);
    let rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut p = Process::new(kernel, &vec![1; 20_000], 20_000.0, rng);
    let err = p
        .run(&Outputs::Times(vec![20.0, 60.0]), &grid(), 100, |_| {})
        .unwrap_err();
    match &err {
        McError::BoundViolated { x, y, value, bound } => {
            assert!(
                (34.0..=63.0).contains(x) && (34.0..=63.0).contains(y),
                "{err}"
            );
            assert_eq!((*value, *bound), (101.0, 1.5));
        }
        other => panic!("not a bound violation: {other}"),
    }
    assert!(err.to_string().contains("misses a peak"), "{err}");
}

/// The initial masses: N exactly, each component within one particle of
/// its share N·f; the rods start of an odd N as every earlier run had it
/// (the mass-2 half rounded up: 10 001 of 20 001); a start of many small
/// components keeps them instead of piling the rest on the first.
#[test]
fn initial_masses_keep_every_share_within_one() {
    use smolsed_mc::initial_masses;
    let rods = initial_masses(&[(1, 0.5), (2, 0.5)], 20_001);
    assert_eq!(rods.len(), 20_001);
    assert_eq!(rods.iter().filter(|&&m| m == 2).count(), 10_001);
    // a geometric spectrum over 400 masses, most shares below one particle
    let q: f64 = 0.99;
    let comps: Vec<(u64, f64)> = (0..400)
        .map(|k| (k as u64 + 1, q.powi(k) * (1.0 - q) / (1.0 - q.powi(400))))
        .collect();
    let n = 1000;
    let masses = initial_masses(&comps, n);
    assert_eq!(masses.len(), n);
    for &(m, f) in &comps {
        let got = masses.iter().filter(|&&x| x == m).count() as f64;
        assert!(
            (got - f * n as f64).abs() < 1.0,
            "mass {m}: {got} against {}",
            f * n as f64
        );
    }
}
