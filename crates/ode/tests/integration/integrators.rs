//! Each integrator's order of convergence on a smooth problem, and the
//! driver's stop conditions, grid growth and work counters.

use crate::common::*;
use smolsed_kernel::{BuiltinKernel, GridSpec, MassGrid};
use smolsed_ode::tableau::{DORMAND_PRINCE_54, RODAS4};
use smolsed_ode::{
    ExplicitRk, Init, MAX_ROOT_STEPS, Method, OdeSystem, Outputs, Rosenbrock, Solution,
    SolverOptions, Stats, TrialStep, weight_average,
};

/// Lotka–Volterra, `y1' = y1 (1 − y2)`, `y2' = y2 (y1 − 1)`: smooth and nonlinear.
struct LotkaVolterra;

impl OdeSystem for LotkaVolterra {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, u: &[f64], du: &mut [f64]) {
        du[0] = u[0] * (1.0 - u[1]);
        du[1] = u[1] * (u[0] - 1.0);
    }
    fn jacobian(&self, u: &[f64], jac: &mut [f64]) {
        // column-major
        jac[0] = 1.0 - u[1];
        jac[1] = u[1];
        jac[2] = -u[0];
        jac[3] = u[0] - 1.0;
    }
}

/// State after `n` steps of size `h` from (2, 1).
fn solution_with_steps(n: usize, h: f64, implicit: bool) -> Vec<f64> {
    let sys = LotkaVolterra;
    let mut y = vec![2.0, 1.0];
    let mut f0 = vec![0.0; 2];
    let mut end = TrialStep::new(2);
    let mut stats = Stats::default();
    let mut rk = ExplicitRk::new(&DORMAND_PRINCE_54, 2);
    let mut ros = Rosenbrock::new(&RODAS4, 2);
    sys.rhs(&y, &mut f0);
    for _ in 0..n {
        if implicit {
            ros.new_point();
            ros.step(&sys, &y, &f0, h, &mut end, &mut stats);
        } else {
            rk.step(&sys, &y, &f0, h, &mut end, &mut stats);
        }
        std::mem::swap(&mut y, &mut end.y);
        std::mem::swap(&mut f0, &mut end.f);
    }
    y
}

/// Local error of one step of size `h` against 2000 small explicit steps.
fn local_error(h: f64, implicit: bool) -> f64 {
    let reference = solution_with_steps(2000, h / 2000.0, false);
    let y = solution_with_steps(1, h, implicit);
    (y[0] - reference[0]).abs().max((y[1] - reference[1]).abs())
}

/// The local error of a method of order p shrinks as h^{p+1}.
#[test]
fn observed_orders_match_the_tableaus() {
    for (implicit, order) in [(false, DORMAND_PRINCE_54.order), (true, RODAS4.order)] {
        let e1 = local_error(0.1, implicit);
        let e2 = local_error(0.05, implicit);
        let observed = (e1 / e2).log2() - 1.0;
        assert!(
            (observed - order as f64).abs() < 0.5,
            "implicit={implicit}: observed order {observed:.2}, expected {order} (errors {e1:.2e}, {e2:.2e})"
        );
    }
}

fn hybrid(b: u64) -> GridSpec {
    GridSpec {
        exact_below: 16,
        bins_per_decade: b,
        max_mass: None,
    }
}

/// Outputs at s-values are located at the crossing, not at the next step.
#[test]
fn s_values_are_located_accurately() {
    let targets = vec![5.0, 37.0, 1000.0];
    let sol = run(
        BuiltinKernel::diffsed(0.55, None).unwrap(),
        hybrid(20),
        Init::Rods,
        1.0,
        Outputs::SValues(targets.clone()),
        Solver(Method::Rodas4, 1e-6, 1e-12),
    );
    assert_eq!(sol.snapshots.len(), 3);
    for (snap, target) in sol.snapshots.iter().zip(&targets) {
        let u = sol.state_on_final_grid(snap);
        let s = weight_average(&sol.system, &u);
        assert!(
            (s / target - 1.0).abs() < 1e-9,
            "s = {s} for target {target}"
        );
    }
    // the sum kernel gives the exact crossing time: s = e^{2t} for n0 = 1
    let sol = run(
        BuiltinKernel::Sum,
        hybrid(20),
        Init::Monodisperse,
        1.0,
        Outputs::SValues(vec![100.0]),
        Solver(Method::Rodas4, 1e-8, 1e-14),
    );
    let t = sol.snapshots[0].t;
    assert!((t - 100f64.ln() / 2.0).abs() < 1e-4, "t(s=100) = {t}");
}

/// A run whose grid grew equals one on a grid built large from the start.
#[test]
fn grown_grid_matches_a_large_grid() {
    let kernel = BuiltinKernel::diffsed(0.55, None).unwrap();
    let outputs = Outputs::SValues(vec![300.0]);
    let grown = run(
        kernel,
        hybrid(10),
        Init::Rods,
        1.0,
        outputs.clone(),
        Solver(Method::Rodas4, 1e-8, 1e-14),
    );
    assert!(grown.stats.grid_growths >= 2);
    let spec = GridSpec {
        max_mass: Some(grown.system.grid().top()),
        ..hybrid(10)
    };
    let big = run(
        kernel,
        spec,
        Init::Rods,
        1.0,
        outputs,
        Solver(Method::Rodas4, 1e-8, 1e-14),
    );
    assert_eq!(big.stats.grid_growths, 0);
    let (a, b) = (&grown.snapshots[0], &big.snapshots[0]);
    assert!((a.t / b.t - 1.0).abs() < 1e-6, "t {} vs {}", a.t, b.t);
    let ua = grown.state_on_final_grid(a);
    let m_a = grown.system.moments012(&ua);
    let m_b = big.system.moments012(&b.state);
    assert!((m_a[0] / m_b[0] - 1.0).abs() < 1e-6);
}

/// A capped grid counts the mass formed above its top.
#[test]
fn capped_grid_reports_mass_past_the_top() {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 20,
        max_mass: Some(200.0),
    };
    let sol = run(
        BuiltinKernel::Sum,
        spec,
        Init::Monodisperse,
        1.0,
        Outputs::Times(vec![2.0]),
        Solver(Method::Rodas4, 1e-7, 1e-14),
    );
    let u = &sol.snapshots[0].state;
    let (lost_n, lost_m) = sol.system.lost(u);
    assert!(lost_m > 0.01 && lost_n > 0.0, "lost mass {lost_m}");
    assert!(sol.max_mass_drift < 1e-10);
}

/// Right-hand-side evaluations per call of either stepper: RODAS4 evaluates
/// f at its five later stages and once at the new point;
/// Dormand–Prince evaluates its six later stages, the last one being f at the
/// new point (first same as last).
const RHS_PER_STEP_CALL: usize = 6;

/// Checks the work counters of a run against what the driver's algorithm
/// implies, for `n_targets` s-values each crossed inside its own step:
///
/// - every call of the stepper costs [`RHS_PER_STEP_CALL`] evaluations, plus
///   one at the start and one after each grid growth, so
///   `rhs_evals − 1 − grid_growths` is a whole number of calls;
/// - the calls are the accepted and rejected steps plus the secant
///   refinements of each crossing, between one and [`MAX_ROOT_STEPS`] per
///   target (two or three measured);
/// - RODAS4 evaluates the Jacobian once per step start (a rejected step is
///   retried with the same Jacobian), so once per accepted step, and
///   factorises once per new step size: at least once per attempted step, at
///   most once per call;
/// - the grid's top is the initial top grown by a decade per growth, and each
///   growth was earned: coagulation only moves mass upwards, so the mass
///   above the half-decade edge that triggered the last growth is still above
///   the threshold at the end, while the top half-decade of the final grid
///   holds little (the growth check ran one step before the end).
fn check_counters(sol: &Solution, implicit: bool, n_targets: usize, initial_top: f64) {
    let s = sol.stats;
    let msg = format!("{s:?}");
    assert!(s.steps > 0, "{msg}");
    let evals = s.rhs_evals - 1 - s.grid_growths;
    assert_eq!(evals % RHS_PER_STEP_CALL, 0, "{msg}");
    let calls = evals / RHS_PER_STEP_CALL;
    let attempts = s.steps + s.rejected_steps;
    assert!(calls >= attempts + n_targets, "{calls} calls: {msg}");
    assert!(
        calls <= attempts + MAX_ROOT_STEPS * n_targets,
        "{calls} calls: {msg}"
    );
    if implicit {
        assert_eq!(s.jacobian_evals, s.steps, "{msg}");
        assert!(s.lu_factorisations >= attempts, "{msg}");
        assert!(s.lu_factorisations <= calls, "{msg}");
    } else {
        assert_eq!((s.jacobian_evals, s.lu_factorisations), (0, 0), "{msg}");
    }
    // a working controller rejects few steps (PI control with safety 0.9)
    assert!(5 * s.rejected_steps <= s.steps, "{msg}");

    let grid = sol.system.grid();
    let top = grid.top();
    let decades = (top / initial_top).log10();
    assert!(
        (decades - s.grid_growths as f64).abs() < 1e-9,
        "top {top} from {initial_top}: {decades} decades for {} growths",
        s.grid_growths
    );
    let last = sol.snapshots.last().unwrap();
    let u = sol.state_on_final_grid(last);
    let total = sol.system.moments012(&u)[1];
    let mass_above = |edge: f64| -> f64 {
        let m: f64 = (0..grid.len())
            .filter(|&b| grid.bins()[b].lo >= edge)
            .map(|b| sol.system.bin_mass(&u, b))
            .sum();
        m / total
    };
    let threshold = SolverOptions::defaults(1.0).grow_threshold;
    if s.grid_growths > 0 {
        let edge = top / 10.0 / 10f64.sqrt();
        assert!(
            mass_above(edge) > threshold,
            "the last growth (at the edge {edge}) was not needed: mass fraction {:e} above it",
            mass_above(edge)
        );
    }
    let edge = top / 10f64.sqrt();
    assert!(
        mass_above(edge) < 100.0 * threshold,
        "the grid did not grow enough: mass fraction {:e} in its top half-decade",
        mass_above(edge)
    );
    // an uncapped grid grows as soon as mass leaves its top: the sink holds
    // rounding only: no gain above the growth trigger (10⁻³ of the
    // threshold), and far below the mass tolerance (10⁻⁹) either way
    let lost = sol.system.lost(&u).1 / total;
    assert!(
        lost < 1e-3 * threshold && lost.abs() < 1e-11,
        "mass lost past the top: {lost:e}"
    );
}

/// The top of the grid `solve_from_init` starts on for `spec` and `init`.
fn initial_top(spec: GridSpec, init: Init) -> f64 {
    let top = 10.0 * (spec.exact_below as f64 + 0.5).max(init.max_mass());
    MassGrid::new(spec, top).unwrap().top()
}

/// The work counters obey the relations the driver's algorithm implies
/// (see [`check_counters`]), on the diffsed kernel with both methods and on
/// the sum kernel, where the crossing times are also checked against the
/// exact `s(t) = e^{2t}` (n0 = 1).
#[test]
fn work_counters_follow_from_the_algorithm() {
    let targets = vec![20.0, 50.0, 150.0, 400.0, 1000.0];
    for method in [Method::Rodas4, Method::Dopri54] {
        let sol = run(
            BuiltinKernel::diffsed(0.55, None).unwrap(),
            hybrid(20),
            Init::Rods,
            1.0,
            Outputs::SValues(targets.clone()),
            Solver(method, 1e-6, 1e-12),
        );
        assert!(sol.stats.grid_growths >= 1);
        check_counters(
            &sol,
            method == Method::Rodas4,
            targets.len(),
            initial_top(hybrid(20), Init::Rods),
        );
        // the implicit method's counters are those of its tolerance: a step
        // count off by 3x from the 345 measured (2026-12-18) is a regression
        if method == Method::Rodas4 {
            assert!((115..=1035).contains(&sol.stats.steps), "{:?}", sol.stats);
        }
    }
    let sol = run(
        BuiltinKernel::Sum,
        hybrid(20),
        Init::Monodisperse,
        1.0,
        Outputs::SValues(targets.clone()),
        Solver(Method::Rodas4, 1e-8, 1e-14),
    );
    check_counters(
        &sol,
        true,
        targets.len(),
        initial_top(hybrid(20), Init::Monodisperse),
    );
    for (snap, target) in sol.snapshots.iter().zip(&targets) {
        let exact = target.ln() / 2.0;
        let err = snap.t / exact - 1.0;
        println!("sum kernel: t(s = {target}) relative error {err:.2e}");
        assert!(
            err.abs() < 1e-4,
            "t(s = {target}) = {} against {exact}",
            snap.t
        );
    }
}
