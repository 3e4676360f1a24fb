//! Each integrator's order of convergence on a smooth problem, and the
//! driver's stop conditions, grid growth and work counters.

mod common;
use common::*;
use smolsed_kernel::{BuiltinKernel, GridSpec};
use smolsed_ode::tableau::{DORMAND_PRINCE_54, RODAS4};
use smolsed_ode::{
    ExplicitRk, Init, Method, OdeSystem, Outputs, Rosenbrock, Stats, weight_average,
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
    let (mut y1, mut err, mut f0, mut f1) =
        (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    let mut stats = Stats::default();
    let mut rk = ExplicitRk::new(&DORMAND_PRINCE_54, 2);
    let mut ros = Rosenbrock::new(&RODAS4, 2);
    sys.rhs(&y, &mut f0);
    for _ in 0..n {
        if implicit {
            ros.new_point();
            ros.step(&sys, &y, &f0, h, &mut y1, &mut err, &mut stats);
            sys.rhs(&y1, &mut f1);
        } else {
            rk.step(&sys, &y, &f0, h, &mut y1, &mut err, &mut f1, &mut stats);
        }
        std::mem::swap(&mut y, &mut y1);
        std::mem::swap(&mut f0, &mut f1);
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
        Method::Rodas4,
        1e-6,
        1e-12,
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
        Method::Rodas4,
        1e-8,
        1e-14,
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
        Method::Rodas4,
        1e-8,
        1e-14,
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
        Method::Rodas4,
        1e-8,
        1e-14,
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
        Method::Rodas4,
        1e-7,
        1e-14,
    );
    let u = &sol.snapshots[0].state;
    let (lost_n, lost_m) = sol.system.lost(u);
    assert!(lost_m > 0.01 && lost_n > 0.0, "lost mass {lost_m}");
    assert!(sol.max_mass_drift < 1e-10);
}

/// The work counters of a fixed case, pinned so that a change in behaviour
/// shows in review (ARCHITECTURE.md, "Conventions").
#[test]
fn work_counters_are_pinned() {
    let sol = run(
        BuiltinKernel::diffsed(0.55, None).unwrap(),
        hybrid(20),
        Init::Rods,
        1.0,
        Outputs::SValues(vec![20.0, 50.0, 150.0, 400.0, 1000.0]),
        Method::Rodas4,
        1e-6,
        1e-12,
    );
    let s = sol.stats;
    let counters = (
        s.steps,
        s.rejected_steps,
        s.rhs_evals,
        s.jacobian_evals,
        s.lu_factorisations,
        s.grid_growths,
    );
    assert_eq!(
        counters,
        (345, 0, 2165, 345, 360, 4),
        "update the pinned counters if the change is intended"
    );
}
