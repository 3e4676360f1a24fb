//! The Monte Carlo against the exact solutions of the sum and constant
//! kernels, its pair statistics against enumerated rates, and its
//! reproducibility.

use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid, Outputs};
use smolsed_mc::{EnsembleOptions, Process, run_ensemble};
use std::sync::Arc;

fn grid(top: f64) -> MassGrid {
    MassGrid::new(
        GridSpec {
            exact_below: 16,
            bins_per_decade: 20,
            max_mass: None,
        },
        top,
    )
    .unwrap()
}

fn options(particles: usize, runs: usize, seed: u64) -> EnsembleOptions {
    EnsembleOptions {
        particles,
        runs,
        seed,
        n0: 1.0,
        min_clusters: 100,
        gel_check: false,
    }
}

/// M0 and M2 within 4 standard errors of exact at three times, for 10⁵
/// particles × 8 runs; and the standard error shrinks as 1/√(N·R).
#[test]
fn sum_and_constant_kernels_match_exact_moments() {
    #[allow(clippy::type_complexity)]
    let cases: [(BuiltinKernel, [f64; 3], fn(f64) -> (f64, f64)); 2] = [
        (BuiltinKernel::Sum, [0.5, 1.0, 2.0], |t| {
            ((-t).exp(), (2.0 * t).exp())
        }),
        (BuiltinKernel::Constant, [1.0, 10.0, 100.0], |t| {
            (1.0 / (1.0 + t / 2.0), 1.0 + t)
        }),
    ];
    for (kernel, times, exact) in cases {
        let k: Arc<dyn Kernel> = Arc::new(kernel);
        let g = grid(2e5);
        let outputs = Outputs::Times(times.to_vec());
        let big = run_ensemble(
            k.clone(),
            &[(1, 1.0)],
            &outputs,
            &g,
            &options(100_000, 8, 1),
            &|_, _| {},
        )
        .unwrap();
        let small = run_ensemble(
            k.clone(),
            &[(1, 1.0)],
            &outputs,
            &g,
            &options(25_000, 8, 2),
            &|_, _| {},
        )
        .unwrap();
        assert_eq!(big.outputs.len(), 3);
        for (o, &t) in big.outputs.iter().zip(&times) {
            let (m0, m2) = exact(t);
            let (a0, e0) = o.moments[0];
            let (a2, e2) = o.moments[2];
            assert!(
                (a0 - m0).abs() <= 4.0 * e0,
                "{kernel:?} t={t}: M0 {a0} ± {e0} vs {m0}"
            );
            assert!(
                (a2 - m2).abs() <= 4.0 * e2,
                "{kernel:?} t={t}: M2 {a2} ± {e2} vs {m2}"
            );
        }
        // 4× the particles: standard error halves (within the scatter of
        // an 8-run estimate of it)
        let ratio = small.outputs[2].moments[2].1 / big.outputs[2].moments[2].1;
        assert!(
            ratio > 1.2 && ratio < 3.3,
            "{kernel:?}: SE ratio {ratio}, expected ≈ 2"
        );
    }
}

/// The accepted pairs of a small system follow the exact rates: with masses
/// {1, 1, 2, 3, 5, 40} and the diffsed kernel, the first merger is pair
/// (i, j) with probability K_ij / Σ K.
#[test]
fn accepted_pairs_follow_the_exact_rates() {
    let kernel = BuiltinKernel::diffsed(0.55, None).unwrap();
    let masses = [1u64, 1, 2, 3, 5, 40];
    let mut pairs = Vec::new();
    for i in 0..masses.len() {
        for j in i + 1..masses.len() {
            pairs.push((
                masses[i].min(masses[j]),
                masses[i].max(masses[j]),
                kernel.rate(masses[i] as f64, masses[j] as f64),
            ));
        }
    }
    // merge identical mass pairs
    let mut rates: std::collections::BTreeMap<(u64, u64), f64> = Default::default();
    for (a, b, k) in pairs {
        *rates.entry((a, b)).or_default() += k;
    }
    let total: f64 = rates.values().sum();
    let k: Arc<dyn Kernel> = Arc::new(kernel);
    let trials = 200_000;
    let mut seen: std::collections::BTreeMap<(u64, u64), usize> = Default::default();
    use rand::SeedableRng;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(42);
    for _ in 0..trials {
        rng.jump();
        let mut p = Process::new(k.clone(), &masses, 1.0, rng.clone());
        loop {
            let t = p.next_proposal_time().unwrap();
            if p.attempt(t).unwrap() {
                break;
            }
        }
        // the partners: the initial masses less one copy of each mass now
        // present (the merged mass, if it matches an initial one, removes
        // that copy instead, which leaves the same pair)
        let now: Vec<u64> = p.masses().collect();
        let mut before = masses.to_vec();
        for m in &now {
            if let Some(pos) = before.iter().position(|x| x == m) {
                before.remove(pos);
            }
        }
        // `before` now holds the two partners (those not in `now`)
        before.sort_unstable();
        *seen.entry((before[0], before[1])).or_default() += 1;
    }
    for (key, rate) in &rates {
        let p = rate / total;
        let count = *seen.get(key).unwrap_or(&0) as f64;
        let se = (trials as f64 * p * (1.0 - p)).sqrt();
        assert!(
            (count - trials as f64 * p).abs() <= 4.0 * se.max(1.0),
            "{key:?}: {count} vs {}",
            trials as f64 * p
        );
    }
}

/// Same seed, same numbers whatever the thread count; another seed differs.
#[test]
fn results_do_not_depend_on_threads() {
    let k: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    let g = grid(1e5);
    let outputs = Outputs::SValues(vec![20.0, 50.0]);
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            run_ensemble(
                k.clone(),
                &[(1, 0.5), (2, 0.5)],
                &outputs,
                &g,
                &options(20_000, 4, seed),
                &|_, _| {},
            )
            .unwrap()
        })
    };
    let (a, b, c) = (run(1, 7), run(2, 7), run(2, 8));
    assert_eq!(a.outputs, b.outputs);
    assert_ne!(a.outputs, c.outputs);
}

/// The total number n0 sets the volume of N particles (N/n0): the same
/// seed at n0 = 4 makes the same events with every rate ×4, so t·n0 and
/// M_k/n0 equal the n0 = 1 run's to rounding, on the constant kernel
/// (the moments against the exact solution: the test above).
#[test]
fn the_total_number_is_the_scale_of_time_and_moments() {
    let k: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Constant);
    let g = grid(1e5);
    let at = |n0: f64| {
        let o = EnsembleOptions {
            n0,
            ..options(20_000, 2, 7)
        };
        run_ensemble(
            k.clone(),
            &[(1, 1.0)],
            &Outputs::Times(vec![1.0 / n0, 10.0 / n0]),
            &g,
            &o,
            &|_, _| {},
        )
        .unwrap()
    };
    let (one, four) = (at(1.0), at(4.0));
    for (a, b) in one.outputs.iter().zip(&four.outputs) {
        assert!(
            (b.t.0 * 4.0 / a.t.0 - 1.0).abs() < 1e-12,
            "t {} against {}",
            b.t.0,
            a.t.0
        );
        for k in 0..3 {
            let (x, y) = (a.moments[k].0, b.moments[k].0 / 4.0);
            assert!((y / x - 1.0).abs() < 1e-12, "M{k}: {y} against {x}");
        }
    }
}
