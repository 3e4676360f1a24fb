//! Independent references for what the other tests leave out: the
//! fixed-pivot scheme against the exact solutions and the conservation
//! laws, the Galerkin hybrid grid against the exact distributions bin by
//! bin (not only through moments), and the Rosenbrock method on a stiff
//! problem with a known solution, with its error estimate against the true
//! error of the embedded solution.

use crate::common::*;
use smolsed_kernel::{BinKind, GridSpec, Kernel};
use smolsed_ode::tableau::{DORMAND_PRINCE_54, RODAS4};
use smolsed_ode::{
    ExplicitRk, Init, Method, OdeSystem, Outputs, Problem, Rosenbrock, Scheme, Solution,
    SolverOptions, Stats, TrialStep, solve_from_init,
};
use std::sync::Arc;

fn hybrid(b: u64) -> GridSpec {
    GridSpec {
        exact_below: 16,
        bins_per_decade: b,
        max_mass: None,
    }
}

fn solve(exact: Exact, scheme: Scheme, spec: GridSpec, outputs: Outputs) -> Solution {
    let kern: Arc<dyn Kernel> = Arc::new(exact.kernel());
    let mut opt = SolverOptions::defaults(1.0);
    opt.method = Method::Rodas4;
    opt.rtol = 1e-8;
    opt.atol = 1e-16;
    solve_from_init(
        &Problem {
            spec,
            kernel: kern,
            scheme,
            init: Init::Monodisperse,
            n0: 1.0,
        },
        &outputs,
        &opt,
        |_, _| {},
    )
    .unwrap()
}

/// Fixed pivot (Kumar & Ramkrishna 1996) conserves number of collisions
/// and mass by construction: M1 stays 1 to round-off and, for the constant
/// kernel, M0 follows 1/(1 + t/2) to the integrator's tolerance. M2 on the
/// hybrid grid (B = 20) against the exact solutions, measured errors:
/// constant +1.4·10⁻³ (t = 10), +6.3·10⁻³ (t = 198); sum +0.148 at
/// s = 10⁴ (t = 4.54: fixed pivot is far less accurate than the default
/// Galerkin scheme's −3·10⁻⁴ there); product +9.9·10⁻⁶ (t = 0.4),
/// +8.2·10⁻³ (t = 0.8). Bounds at 2× the worst of each kernel.
#[test]
fn fixed_pivot_matches_exact_moments_and_conserves() {
    let cases = [
        (Exact::Constant, Outputs::Times(vec![10.0, 198.0]), 0.013),
        (Exact::Sum, Outputs::SValues(vec![1e4]), 0.30),
        (Exact::Product, Outputs::Times(vec![0.4, 0.8]), 0.017),
    ];
    let mut failed = Vec::new();
    for (exact, outputs, bound) in cases {
        let sol = solve(exact, Scheme::FixedPivot, hybrid(20), outputs);
        assert!(
            sol.max_mass_drift <= 1e-12,
            "{exact:?}: mass drift {}",
            sol.max_mass_drift
        );
        for snap in &sol.snapshots {
            let u = sol.state_on_final_grid(snap);
            let m = sol.system.moments012(&u);
            let (m0, m2) = exact.moments(snap.t, 1.0);
            let (e0, e2) = (m[0] / m0 - 1.0, m[2] / m2 - 1.0);
            eprintln!(
                "fixed pivot {exact:?} t = {:.4}: M0 {e0:+.2e}, M1 − 1 {:+.2e}, M2 {e2:+.2e}",
                snap.t,
                m[1] - 1.0
            );
            if (m[1] - 1.0).abs() > 1e-10 {
                failed.push(format!("{exact:?}: M1 = {}", m[1]));
            }
            if e2.abs() > bound {
                failed.push(format!(
                    "{exact:?} t = {}: M2 error {e2:.3e} > {bound}",
                    snap.t
                ));
            }
            if matches!(exact, Exact::Constant) && e0.abs() > 1e-6 {
                failed.push(format!("{exact:?} t = {}: M0 error {e0:.3e}", snap.t));
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// The Galerkin hybrid grid (K = 16, B = 20) against the exact n_k bin by
/// bin: every integer bin's count, and every cell's number (the exact n_k
/// spread over [k − ½, k + ½] and summed over the cell), where the exact
/// count is above 10⁻⁶ of the total. Measured worst relative errors:
/// integer bins 1.4·10⁻¹¹ (constant, t = 198) and 7.4·10⁻¹² (sum, t = 2),
/// bound 1.5·10⁻¹⁰ (10×); cells 5.2·10⁻³ and 9.4·10⁻³, bounds 2×.
#[test]
fn hybrid_grid_distributions_match_exact_bin_by_bin() {
    let lnf = ln_factorials(200_000);
    let cases = [
        (Exact::Constant, 198.0, 1.5e-10, 0.011),
        (Exact::Sum, 2.0, 1.5e-10, 0.019),
    ];
    let mut failed = Vec::new();
    for (exact, t, exact_bound, cell_bound) in cases {
        let sol = solve(exact, Scheme::Galerkin, hybrid(20), Outputs::Times(vec![t]));
        let snap = &sol.snapshots[0];
        let u = sol.state_on_final_grid(snap);
        let bins = sol.system.grid().bins().to_vec();
        let total: f64 = exact.moments(t, 1.0).0;
        let (mut worst_exact, mut worst_cell, mut cells) = (0.0f64, 0.0f64, 0);
        for (i, b) in bins.iter().enumerate() {
            // each integer mass k occupies [k − ½, k + ½], shared between
            // the bins it overlaps (the scheme's convention, README.md)
            let (lo, hi) = (
                b.lo.floor() as usize,
                (b.hi.ceil() as usize).min(lnf.len() - 1),
            );
            let want: f64 = (lo.max(1)..=hi)
                .map(|k| {
                    let kf = k as f64;
                    let overlap = ((kf + 0.5).min(b.hi) - (kf - 0.5).max(b.lo)).max(0.0);
                    overlap * exact.density(k, t, 1.0, &lnf)
                })
                .sum();
            if want < 1e-6 * total {
                continue;
            }
            let e = (u[2 * i] / want - 1.0).abs();
            match b.kind {
                BinKind::Exact => worst_exact = worst_exact.max(e),
                BinKind::Cell => {
                    worst_cell = worst_cell.max(e);
                    cells += 1;
                }
            }
        }
        eprintln!(
            "Galerkin {exact:?} t = {t}: worst relative error integer bins {worst_exact:.2e}, {cells} cells {worst_cell:.2e}"
        );
        if cells < 10 {
            failed.push(format!("{exact:?}: only {cells} cells judged"));
        }
        if worst_exact > exact_bound {
            failed.push(format!(
                "{exact:?}: integer bins {worst_exact:.3e} > {exact_bound}"
            ));
        }
        if worst_cell > cell_bound {
            failed.push(format!("{exact:?}: cells {worst_cell:.3e} > {cell_bound}"));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// `y' = −λ (y − cos t) − sin t`, made autonomous with `t' = 1`: from
/// y(0) = 1 the solution is cos t for every λ, while the eigenvalue −λ
/// makes explicit steps with hλ > 3.3 unstable.
struct Stiff(f64);

impl OdeSystem for Stiff {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, u: &[f64], du: &mut [f64]) {
        du[0] = -self.0 * (u[0] - u[1].cos()) - u[1].sin();
        du[1] = 1.0;
    }
    fn jacobian(&self, u: &[f64], jac: &mut [f64]) {
        // column-major: ∂f/∂y, then ∂f/∂t
        jac[0] = -self.0;
        jac[1] = 0.0;
        jac[2] = -self.0 * u[1].sin() - u[1].cos();
        jac[3] = 0.0;
    }
}

/// `n` fixed steps of size `h` from (1, 0); returns the state.
fn fixed_steps(sys: &Stiff, n: usize, h: f64, implicit: bool) -> Vec<f64> {
    let mut y = vec![1.0, 0.0];
    let mut f0 = vec![0.0; 2];
    let mut end = TrialStep::new(2);
    let mut stats = Stats::default();
    let mut rk = ExplicitRk::new(&DORMAND_PRINCE_54, 2);
    let mut ros = Rosenbrock::new(&RODAS4, 2);
    sys.rhs(&y, &mut f0);
    for _ in 0..n {
        if implicit {
            ros.new_point();
            ros.step(sys, &y, &f0, h, &mut end, &mut stats);
        } else {
            rk.step(sys, &y, &f0, h, &mut end, &mut stats);
        }
        std::mem::swap(&mut y, &mut end.y);
        std::mem::swap(&mut f0, &mut end.f);
    }
    y
}

/// RODAS4 on the stiff problem with λ = 10⁶ and h = 0.05 (hλ = 5·10⁴):
/// 40 steps to t = 2 stay on cos t to 3·10⁻⁹ (measured 6.0·10⁻¹⁰: the
/// stiffly accurate method follows the slow manifold), where Dormand–Prince
/// with the same steps blows up.
#[test]
fn rodas4_is_accurate_on_a_stiff_problem() {
    let sys = Stiff(1e6);
    let y = fixed_steps(&sys, 40, 0.05, true);
    let e = (y[0] - 2f64.cos()).abs();
    eprintln!("RODAS4, λ = 1e6, h = 0.05: |y(2) − cos 2| = {e:.2e}");
    assert!((y[1] - 2.0).abs() < 1e-12);
    assert!(e <= 3e-9, "RODAS4 error {e:e}");
    let y = fixed_steps(&sys, 40, 0.05, false);
    assert!(
        y[0].is_nan() || y[0].abs() >= 10.0,
        "explicit steps stayed bounded: {}",
        y[0]
    );
}

/// The Rosenbrock error estimate is the difference between the solution and
/// its embedded third-order companion: on a smooth problem (λ = 1) one
/// step's estimate must equal the true error of the embedded solution
/// y_new − err (against a reference of 4000 tiny steps) within 10%, and
/// shrink as h⁴. An estimate scaled or built from the wrong stages fails.
#[test]
fn rodas4_error_estimate_is_the_embedded_error() {
    let sys = Stiff(1.0);
    // a state off the slow manifold, so the solution has a transient
    let y0 = vec![1.5, 0.3];
    let mut f0 = vec![0.0; 2];
    sys.rhs(&y0, &mut f0);
    let reference = |h: f64| {
        let mut y = y0.clone();
        let mut rk = ExplicitRk::new(&DORMAND_PRINCE_54, 2);
        let mut f = f0.clone();
        let mut end = TrialStep::new(2);
        let mut stats = Stats::default();
        let n = 4000;
        for _ in 0..n {
            rk.step(&sys, &y, &f, h / n as f64, &mut end, &mut stats);
            std::mem::swap(&mut y, &mut end.y);
            std::mem::swap(&mut f, &mut end.f);
        }
        y[0]
    };
    let mut estimates = Vec::new();
    for h in [0.02, 0.01] {
        let mut ros = Rosenbrock::new(&RODAS4, 2);
        let mut end = TrialStep::new(2);
        let mut stats = Stats::default();
        ros.step(&sys, &y0, &f0, h, &mut end, &mut stats);
        let (y1, err) = (&end.y, &end.err);
        let truth = reference(h);
        let embedded_error = (y1[0] - err[0] - truth).abs();
        let ratio = err[0].abs() / embedded_error;
        eprintln!(
            "h = {h}: estimate {:.3e}, embedded error {embedded_error:.3e}, error of y_new {:.3e}",
            err[0].abs(),
            (y1[0] - truth).abs()
        );
        assert!(
            (ratio - 1.0).abs() <= 0.1,
            "h = {h}: estimate / embedded error = {ratio}"
        );
        assert!(
            (y1[0] - truth).abs() < 0.2 * err[0].abs(),
            "the solution is the more accurate one"
        );
        estimates.push(err[0].abs());
    }
    let order = (estimates[0] / estimates[1]).log2();
    assert!((order - 4.0).abs() < 0.5, "estimate shrinks as h^{order}");
}
