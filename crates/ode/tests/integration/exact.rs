//! The rate equations against the exact solutions of the constant, sum and
//! product kernels (ARCHITECTURE.md), on the fully discrete grid and on hybrid grids.

use crate::common::*;
use smolsed_kernel::GridSpec;
use smolsed_ode::{Init, Method, Outputs};

fn discrete(m: u64) -> GridSpec {
    GridSpec {
        exact_below: m,
        bins_per_decade: 10,
        max_mass: Some(m as f64),
    }
}

/// On the fully discrete grid every n_k above 1e-12·n0 is within 10×rtol of
/// the exact value, for both integrators.
#[test]
fn fully_discrete_grid_matches_exact_densities() {
    let rtol = 1e-8;
    let lnf = ln_factorials(1000);
    // the explicit method on larger systems, the implicit one on smaller
    // (its dense LU grows as M³)
    let explicit = vec![
        (Exact::Constant, 200, vec![2.0, 10.0], 1.0),
        (Exact::Sum, 300, vec![0.5, 1.0], 1.0),
        (Exact::Product, 200, vec![0.25, 0.5], 1.0),
        (Exact::Constant, 200, vec![5.0], 2.0),
        (Exact::Sum, 300, vec![0.5], 2.0),
    ];
    let implicit = vec![
        (Exact::Constant, 120, vec![1.0, 5.0], 1.0),
        (Exact::Sum, 120, vec![0.25, 0.5], 1.0),
        (Exact::Product, 120, vec![0.1, 0.25], 1.0),
        (Exact::Sum, 120, vec![0.25], 2.0),
    ];
    for (method, cases) in [(Method::Dopri54, explicit), (Method::Rodas4, implicit)] {
        for (exact, m, times, n0) in &cases {
            let sol = run(
                exact.kernel(),
                discrete(*m),
                Init::Monodisperse,
                *n0,
                Outputs::Times(times.clone()),
                Solver(method, rtol, 1e-20),
            );
            assert!(
                sol.max_mass_drift <= 1e-10,
                "{exact:?} drift {}",
                sol.max_mass_drift
            );
            for snap in &sol.snapshots {
                let mut worst: f64 = 0.0;
                for k in 1..=(*m as usize) {
                    let e = exact.density(k, snap.t, *n0, &lnf);
                    if e > 1e-12 * n0 {
                        let got = snap.state[2 * (k - 1)];
                        worst = worst.max((got / e - 1.0).abs());
                    }
                }
                assert!(
                    worst <= 10.0 * rtol,
                    "{exact:?} {method:?} n0={n0} t={}: worst relative error {worst:.3e}",
                    snap.t
                );
            }
        }
    }
}

fn hybrid(b: u64) -> GridSpec {
    GridSpec {
        exact_below: 16,
        bins_per_decade: b,
        max_mass: None,
    }
}

/// The default hybrid grid layout (K = 16) against the exact solutions,
/// with bounds at 5× the measured M2 errors (rtol 1e-7): sum kernel at
/// s = 10⁴ −3.0·10⁻⁴ (B = 20) and +1.2·10⁻⁴ (B = 40); constant kernel at
/// 100× mean growth −4.1·10⁻⁶; product kernel at t = 0.8/n0 +7.3·10⁻⁵ (the
/// solver issue's targets were 1%, 0.3%, 0.2% and 1.5%). M0 is exact for
/// these kernels in a number-conserving scheme: measured ≤ 1.3·10⁻¹⁰,
/// bound 10⁻⁹.
#[test]
fn hybrid_grid_meets_accuracy_targets() {
    let rtol = 1e-7;
    // (model, B, outputs, M2 bound)
    let cases = [
        (Exact::Sum, 20, Outputs::SValues(vec![1e4]), 1.5e-3),
        (Exact::Sum, 40, Outputs::SValues(vec![1e4]), 6e-4),
        (Exact::Constant, 20, Outputs::Times(vec![198.0]), 2e-5),
        (Exact::Product, 20, Outputs::Times(vec![0.8]), 3.7e-4),
    ];
    for (exact, b, outputs, bound) in cases {
        let sol = run(
            exact.kernel(),
            hybrid(b),
            Init::Monodisperse,
            1.0,
            outputs,
            Solver(Method::Rodas4, rtol, 1e-14),
        );
        assert!(sol.max_mass_drift <= 1e-10);
        for (t, e0, e2) in moment_errors(&sol, exact, 1.0) {
            eprintln!("{exact:?} B={b} t={t}: M0 {e0:+.2e}, M2 {e2:+.2e}");
            assert!(
                e2.abs() <= bound,
                "{exact:?} B={b} t={t}: M2 error {e2:.3e} > {bound}"
            );
            assert!(e0.abs() <= 1e-9, "{exact:?} B={b} t={t}: M0 error {e0:.3e}");
        }
    }
}

/// diffsed has no exact solution: at early times (t = 1, 2, 3, s ≤ 5.4)
/// the hybrid default grid must agree with the fully discrete system
/// (every integer its own bin, up to a mass that holds all but a
/// negligible tail): M0 within 1e-6 (measured 2.7e-7 at t = 3) and M2
/// within 2e-4 (measured 6.5e-5).
#[test]
fn diffsed_hybrid_grid_matches_the_discrete_system_early() {
    let kernel = smolsed_kernel::BuiltinKernel::diffsed(0.55, None).unwrap();
    let times = vec![1.0, 2.0, 3.0];
    let discrete_run = run(
        kernel,
        discrete(500),
        Init::Rods,
        1.0,
        Outputs::Times(times.clone()),
        Solver(Method::Dopri54, 1e-9, 1e-18),
    );
    let hybrid_run = run(
        kernel,
        hybrid(20),
        Init::Rods,
        1.0,
        Outputs::Times(times),
        Solver(Method::Dopri54, 1e-9, 1e-18),
    );
    for (d, h) in discrete_run.snapshots.iter().zip(&hybrid_run.snapshots) {
        let md = discrete_run.system.moments012(&d.state);
        let mh = hybrid_run
            .system
            .moments012(&hybrid_run.state_on_final_grid(h));
        let (lost_n, _) = discrete_run.system.lost(&d.state);
        assert!(lost_n < 1e-12, "discrete grid too small: {lost_n:e} lost");
        let e0 = mh[0] / md[0] - 1.0;
        let e2 = mh[2] / md[2] - 1.0;
        eprintln!(
            "t = {}: s = {:.3}, M0 {e0:+.2e}, M2 {e2:+.2e}",
            d.t,
            md[2] / md[1]
        );
        assert!(
            e0.abs() < 1e-6 && e2.abs() < 2e-4,
            "t = {}: M0 {e0:e}, M2 {e2:e}",
            d.t
        );
    }
}

/// How far the hybrid default grid is from the fully discrete system at
/// one s-value: relative differences of t, M0 and M2, and the largest
/// relative difference of the binned counts over the bins holding at least
/// 1e-3 and 1e-6 of the largest count.
#[derive(Debug, Clone, Copy)]
struct Difference {
    s: f64,
    t: f64,
    m0: f64,
    m2: f64,
    counts_3: f64,
    counts_6: f64,
}

/// The counts of a fully discrete state (masses 1..=N) on the hybrid
/// grid's bins: every integer mass m over its unit interval [m − ½, m + ½],
/// as the integer bins hold it and the cells receive the births of two
/// integer masses.
fn binned(state: &[f64], n: usize, grid: &smolsed_kernel::MassGrid) -> Vec<f64> {
    grid.bins()
        .iter()
        .map(|bin| {
            let first = (bin.lo - 0.5).floor().max(1.0) as usize;
            let last = ((bin.hi + 0.5).ceil() as usize).min(n);
            (first..=last)
                .map(|m| {
                    let (a, b) = (m as f64 - 0.5, m as f64 + 0.5);
                    state[2 * (m - 1)] * (b.min(bin.hi) - a.max(bin.lo)).max(0.0)
                })
                .sum()
        })
        .collect()
}

/// diffsed at `alpha` from rods: the default hybrid grid (K = 16, B = 20)
/// at the default tolerances against the fully discrete system on `n`
/// masses (fft sums, rtol 1e-8), at each of `s_values`.
fn hybrid_against_discrete(alpha: f64, n: u64, s_values: &[f64]) -> Vec<Difference> {
    let kernel = smolsed_kernel::BuiltinKernel::diffsed(alpha, None).unwrap();
    let outputs = Outputs::SValues(s_values.to_vec());
    let hybrid = run(
        kernel,
        hybrid(20),
        Init::Rods,
        1.0,
        outputs.clone(),
        Solver(Method::Dopri54, 1e-6, 1e-12),
    );
    let spec = GridSpec {
        bins_per_decade: 20,
        ..discrete(n)
    };
    let exact = run(
        kernel,
        spec,
        Init::Rods,
        1.0,
        outputs,
        Solver(Method::Dopri54, 1e-8, 1e-12),
    );
    let grid = hybrid.system.grid();
    hybrid
        .snapshots
        .iter()
        .zip(&exact.snapshots)
        .zip(s_values)
        .map(|((h, d), &s)| {
            assert!(
                d.lost_fraction < 1e-5,
                "s = {s}: the discrete grid lost {:e}",
                d.lost_fraction
            );
            let u = hybrid.state_on_final_grid(h);
            let (mh, md) = (
                hybrid.system.moments012(&u),
                exact.system.moments012(&d.state),
            );
            let counts = binned(&d.state, n as usize, grid);
            let peak = (0..grid.len()).map(|b| u[2 * b]).fold(0.0, f64::max);
            let worst = |floor: f64| {
                (0..grid.len())
                    .filter(|&b| u[2 * b] >= floor * peak)
                    .map(|b| (u[2 * b] / counts[b] - 1.0).abs())
                    .fold(0.0, f64::max)
            };
            let diff = Difference {
                s,
                t: h.t / d.t - 1.0,
                m0: mh[0] / md[0] - 1.0,
                m2: mh[2] / md[2] - 1.0,
                counts_3: worst(1e-3),
                counts_6: worst(1e-6),
            };
            eprintln!("alpha = {alpha}, {n} masses: {diff:?}");
            diff
        })
        .collect()
}

/// Checks a difference against its bounds `[t, M0, M2, counts ≥ 1e-3 of
/// the peak, counts ≥ 1e-6]`.
fn within(d: &Difference, alpha: f64, bounds: [f64; 5]) {
    let got = [d.t, d.m0, d.m2, d.counts_3, d.counts_6];
    let names = ["t", "M0", "M2", "counts (1e-3)", "counts (1e-6)"];
    for ((g, b), name) in got.iter().zip(bounds).zip(names) {
        assert!(
            g.abs() <= b,
            "alpha = {alpha}, s = {}: {name} differs by {g:.3e} (bound {b:.1e})",
            d.s
        );
    }
}

/// The hybrid default grid against the fully discrete system (every mass
/// its own bin, 4096 of them: the mass past them at s = 100 is 8e-7 of the
/// total) at s = 100 for α = 0.55 and 0.65, the two runs in parallel (about
/// 6 s). Measured (α = 0.55; 0.65): t +8.1e-5; +4.4e-5, M0 −2.7e-4;
/// −1.4e-4, counts within 2.4e-3; 2.4e-3 where they hold 1e-3 of the peak
/// (the worst in the first cell above the integer masses) and 4.4e-2;
/// 2.8e-2 where they hold 1e-6 (the far tail); M2 = s M1 at an s-value, so
/// its difference is the reference's lost mass, 8.0e-7; 3.1e-8. The bounds
/// are 3–5 times these. The full comparison, to s = 400 on 16 384 masses:
/// `cargo test --profile ci -p smolsed-ode --test integration exact:: -- --ignored`.
#[test]
fn diffsed_hybrid_grid_matches_the_discrete_system_at_s_100() {
    use rayon::prelude::*;
    let cases = [
        (0.55, [3e-4, 1e-3, 3e-6, 1e-2, 0.15]),
        (0.65, [2e-4, 6e-4, 1.5e-7, 1e-2, 0.1]),
    ];
    cases.par_iter().for_each(|&(alpha, bounds)| {
        let d = hybrid_against_discrete(alpha, 4096, &[100.0]);
        within(&d[0], alpha, bounds);
    });
}

/// The same at s = 100 and 400 on 16 384 masses (the mass past them at
/// s = 400 is 8.4e-7 of the total; about a minute per α). Measured at
/// s = 100 (α = 0.55; 0.65): t +8.7e-5; +4.5e-5, M0 −2.9e-4; −1.5e-4,
/// counts 2.4e-3; 2.4e-3 (1e-3 of the peak) and 4.4e-2; 2.8e-2 (1e-6), M2
/// 1.3e-11; 6.5e-12; at s = 400: t +2.2e-4; +1.3e-4, M0 −1.0e-3;
/// −5.6e-4, counts 2.4e-3; 2.1e-3 and 4.1e-2; 3.2e-2, M2 8.4e-7; 3.1e-8.
/// The bounds are 3–5 times these.
#[test]
#[ignore = "minutes: cargo test --profile ci -p smolsed-ode --test integration exact:: -- --ignored"]
fn diffsed_hybrid_grid_matches_the_discrete_system_to_s_400() {
    use rayon::prelude::*;
    let cases = [
        (
            0.55,
            [
                [3e-4, 1e-3, 6e-11, 1e-2, 0.15],
                [8e-4, 4e-3, 4e-6, 1e-2, 0.15],
            ],
        ),
        (
            0.65,
            [
                [2e-4, 6e-4, 3e-11, 1e-2, 0.1],
                [5e-4, 2e-3, 1.5e-7, 1e-2, 0.12],
            ],
        ),
    ];
    cases.par_iter().for_each(|&(alpha, bounds)| {
        let d = hybrid_against_discrete(alpha, 16384, &[100.0, 400.0]);
        for (d, b) in d.iter().zip(bounds) {
            within(d, alpha, b);
        }
    });
}
