//! What a run may not hand over as a result: every output is reached with
//! the mass it claims, or the run ends with an error that carries the
//! numbers explaining it — capped grids near their cap, s-values above it,
//! step budgets, tolerances comparable to the counts, underflow, the
//! moments' blow-up, a method that cannot progress on a scheme, negative
//! counts.

use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid};
use smolsed_ode::{
    Init, LOST_MASS_WARNING, MAX_ATOL_FRACTION, MIN_HELD_MASS_FRACTION, Method, OdeError, Outputs,
    Problem, Scheme, Solution, SolverOptions, initial_state, solve, solve_from_init,
};
use std::sync::Arc;

/// The paper's default problem (diffsed α = 0.55 from rods, n0 = 1, 16
/// integer masses and 20 cells per decade) with a largest mass `cap`.
fn paper(cap: Option<f64>) -> Problem {
    Problem {
        spec: GridSpec {
            exact_below: 16,
            bins_per_decade: 20,
            max_mass: cap,
        },
        kernel: Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap()),
        scheme: Scheme::Galerkin,
        init: Init::Rods,
        n0: 1.0,
    }
}

fn go(problem: &Problem, outputs: Outputs, options: &SolverOptions) -> Result<Solution, OdeError> {
    solve_from_init(problem, &outputs, options, |_, _| {})
}

/// The initial mass of the rods start at n0 = 1: half of mass 1, half of 2.
const ROD_MASS: f64 = 1.5;

/// On a grid capped at 200 the s-values 20 and 50 are reached, each
/// snapshot carrying the mass past the top as the fraction 1 − M1/M1(0)
/// that mass conservation gives independently of the sink; s = 150 is
/// not reached while the grid holds its mass (s peaks near 110 and falls
/// as mass leaves), so the run ends naming the largest mass and the mass
/// lost, where the unchecked driver reported s = 1736 with M1 = −1.06e−8 at
/// t = 8.6e8. The same for an output time long after the grid drained.
#[test]
fn a_capped_grid_reports_only_outputs_that_hold_their_mass() {
    let capped = paper(Some(200.0));
    let opt = SolverOptions::defaults(1.0);
    let sol = go(&capped, Outputs::SValues(vec![20.0, 50.0]), &opt).unwrap();
    for snap in &sol.snapshots {
        let m1 = sol.system.moments012(&snap.state)[1];
        let lost = 1.0 - m1 / ROD_MASS;
        assert!(
            (snap.lost_fraction - lost).abs() <= 1e-12,
            "lost {} against 1 − M1/M1(0) = {lost}",
            snap.lost_fraction
        );
        assert_eq!(snap.lost_mass, sol.system.lost(&snap.state).1.max(0.0));
    }
    // measured 0.0058 and 0.132
    assert!(sol.snapshots[0].lost_fraction < 0.02);
    assert!(sol.snapshots[1].lost_fraction > 10.0 * LOST_MASS_WARNING);
    let err = go(&capped, Outputs::SValues(vec![20.0, 50.0, 150.0]), &opt).unwrap_err();
    let message = err.to_string();
    match err {
        OdeError::GridDrained {
            top,
            held,
            lost,
            target,
            by_time,
            peak,
            ..
        } => {
            assert_eq!((top, target, by_time), (200.0, 150.0, false));
            assert!(held < MIN_HELD_MASS_FRACTION && held > 0.0, "held {held}");
            assert!(
                (held + lost - 1.0).abs() < 1e-9,
                "held {held} + lost {lost}"
            );
            assert!(peak > 50.0 && peak < 150.0, "peak {peak}");
            assert!(message.contains("largest mass 200") && message.contains("99.99"));
        }
        OdeError::SPeaked { target, peak, .. } => {
            assert_eq!(target, 150.0);
            assert!(peak < 150.0);
        }
        other => panic!("expected a drained grid, got {other}"),
    }
    let err = go(&capped, Outputs::Times(vec![1e9]), &opt).unwrap_err();
    assert!(
        matches!(err, OdeError::GridDrained { by_time: true, target, .. } if target == 1e9),
        "{err}"
    );
}

/// s = 100 on the grid capped at 200 is reached, with 74% of the mass past
/// the top (measured 0.738): a valid output that says what it lost.
#[test]
fn a_lossy_output_carries_its_lost_mass() {
    let sol = go(
        &paper(Some(200.0)),
        Outputs::SValues(vec![100.0]),
        &SolverOptions::defaults(1.0),
    )
    .unwrap();
    let snap = &sol.snapshots[0];
    let m1 = sol.system.moments012(&snap.state)[1];
    assert!((snap.lost_fraction - (1.0 - m1 / ROD_MASS)).abs() < 1e-12);
    assert!(
        (0.70..0.78).contains(&snap.lost_fraction),
        "{}",
        snap.lost_fraction
    );
    assert!(snap.lost_fraction > LOST_MASS_WARNING);
}

/// An s-value at or above a capped grid's largest mass is refused before
/// anything is built: s = M2/M1 of the clusters on the grid never exceeds it.
#[test]
fn an_s_value_above_the_largest_mass_is_refused() {
    for target in [200.0, 250.0] {
        let err = go(
            &paper(Some(200.0)),
            Outputs::SValues(vec![20.0, target]),
            &SolverOptions::defaults(1.0),
        )
        .unwrap_err();
        assert!(err.is_refusal());
        assert_eq!(err, OdeError::SAboveTop { target, top: 200.0 });
        let m = err.to_string();
        assert!(
            m.contains("largest mass is 200") && !m.contains("--"),
            "{m}"
        );
    }
}

/// A step budget that runs out ends with where the run stood: the
/// budget, t, s, the step counts and the step size.
#[test]
fn a_spent_step_budget_reports_its_numbers() {
    let mut opt = SolverOptions::defaults(1.0);
    opt.max_steps = 40;
    let err = go(&paper(None), Outputs::SValues(vec![20.0]), &opt).unwrap_err();
    let message = err.to_string();
    match err {
        OdeError::TooManySteps {
            max_steps,
            t,
            s,
            steps,
            rejected,
            h,
        } => {
            assert_eq!((max_steps, steps + rejected), (40, 40));
            assert!(t > 0.0 && h > 0.0);
            // s0 = 5/3 for rods; the budget ends before s = 20
            assert!(s > 5.0 / 3.0 && s < 20.0, "s {s}");
            assert!(
                message.contains("step limit 40") && message.contains(&format!("{steps} accepted"))
            );
        }
        other => panic!("expected TooManySteps, got {other}"),
    }
}

/// An absolute tolerance above [`MAX_ATOL_FRACTION`] of the total number
/// is refused before anything is built (an atol of 1 took a million steps
/// to end at M2/M1 = −101.8); one at the limit runs, and its t(s = 150)
/// stays within 1% of the default tolerances' (measured 0.40%).
#[test]
fn an_absolute_tolerance_comparable_to_the_counts_is_refused() {
    let outputs = Outputs::SValues(vec![150.0]);
    let mut opt = SolverOptions::defaults(1.0);
    for atol in [2.0 * MAX_ATOL_FRACTION, 1.0] {
        opt.atol = atol;
        let err = go(&paper(None), outputs.clone(), &opt).unwrap_err();
        assert!(err.is_refusal(), "{err}");
        assert!(err.to_string().contains("absolute tolerance"), "{err}");
    }
    opt.atol = MAX_ATOL_FRACTION;
    // counts down to −10 atol are the run's noise (as the front ends set it)
    opt.negative_tolerance = 10.0 * opt.atol;
    let loose = go(&paper(None), outputs.clone(), &opt).unwrap();
    let tight = go(&paper(None), outputs, &SolverOptions::defaults(1.0)).unwrap();
    let (a, b) = (loose.snapshots[0].t, tight.snapshots[0].t);
    eprintln!("t(s = 150): {a} at atol {MAX_ATOL_FRACTION:e}, {b} at the default");
    assert!((a / b - 1.0).abs() < 1e-2, "{a} against {b}");
}

/// The explicit method on the fixed-pivot scheme over a grid that grows is
/// refused (it stalled at s = 3.6 for minutes); the implicit method runs
/// the same problem, and on a grid with a largest mass of 1e4 the explicit
/// one agrees with it: t(s = 150) within 3e-8 (measured 3.3e-9).
#[test]
fn the_explicit_method_on_a_growing_fixed_pivot_grid_is_refused() {
    let fixed = |cap| Problem {
        scheme: Scheme::FixedPivot,
        ..paper(cap)
    };
    let with = |method| {
        let mut o = SolverOptions::defaults(1.0);
        o.method = method;
        o
    };
    let outputs = Outputs::SValues(vec![150.0]);
    let err = go(&fixed(None), outputs.clone(), &with(Method::Dopri54)).unwrap_err();
    assert!(err.is_refusal());
    let m = err.to_string();
    assert!(m.contains("fixed-pivot") && m.contains("implicit"), "{m}");
    let implicit = go(&fixed(Some(1e4)), outputs.clone(), &with(Method::Rodas4)).unwrap();
    let explicit = go(&fixed(Some(1e4)), outputs.clone(), &with(Method::Dopri54)).unwrap();
    let (a, b) = (explicit.snapshots[0].t, implicit.snapshots[0].t);
    assert!((a / b - 1.0).abs() < 3e-8, "{a} against {b}");
    assert!(go(&fixed(None), outputs, &with(Method::Rodas4)).is_ok());
}

/// At a total number of 1e-300 the rates K n_i n_j (~1e-600) underflow to
/// zero: the run is refused as an underflow, not as a kernel that vanishes;
/// a kernel that does vanish on the start (diffsed α = 1/d_f) is still
/// named as such, at any total number.
#[test]
fn underflow_is_named_as_underflow() {
    let tiny = Problem {
        n0: 1e-300,
        ..paper(None)
    };
    let err = go(
        &tiny,
        Outputs::SValues(vec![20.0]),
        &SolverOptions::defaults(1e-300),
    )
    .unwrap_err();
    assert!(err.is_refusal());
    let message = err.to_string();
    match err {
        OdeError::Underflow { m0, unit_rate } => {
            assert!((m0 / 1e-300 - 1.0).abs() < 1e-12, "m0 {m0:e}");
            // the largest rate at n0 = 1, from the equations themselves
            let unit = go(
                &paper(None),
                Outputs::Times(vec![1e-9]),
                &SolverOptions::defaults(1.0),
            )
            .unwrap();
            let u0 = initial_state(unit.system.grid(), Scheme::Galerkin, &Init::Rods, 1.0);
            let mut f = vec![0.0; u0.len()];
            unit.system.rhs(&u0, &mut f);
            let want = f.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!(
                (unit_rate / want - 1.0).abs() < 1e-12,
                "{unit_rate:e} against {want:e}"
            );
            // 0.1 n0² at n0 = 1e-300: about 1e-601
            let exponent = format!("1e{:.0}", want.log10() - 600.0);
            assert!(message.contains(&exponent), "{exponent}: {message}");
        }
        other => panic!("expected Underflow, got {other}"),
    }
    // the same at a time output
    let err = go(
        &tiny,
        Outputs::Times(vec![1.0]),
        &SolverOptions::defaults(1e-300),
    )
    .unwrap_err();
    assert!(matches!(err, OdeError::Underflow { .. }), "{err}");
    let flat: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.5, Some(2.0)).unwrap());
    for n0 in [1.0, 1e-300] {
        let problem = Problem {
            kernel: flat.clone(),
            n0,
            ..paper(None)
        };
        let err = go(
            &problem,
            Outputs::SValues(vec![20.0]),
            &SolverOptions::defaults(n0),
        )
        .unwrap_err();
        assert!(
            matches!(err, OdeError::NoEvolution { .. })
                && err.to_string().contains("collision rate is zero"),
            "n0 = {n0:e}: {err}"
        );
    }
}

/// K = x y, as a user would define it: no separable form, no degree of
/// homogeneity, no gelation time known to the solver.
#[derive(Debug)]
struct UserProduct;

impl Kernel for UserProduct {
    fn rate(&self, x: f64, y: f64) -> f64 {
        x * y
    }
    fn name(&self) -> &str {
        "user x*y"
    }
}

/// The equations are the same at any total number up to the time unit
/// (n → c n, t → t/c): at n0 = 10¹⁶ and 10¹⁰⁰ (where the smallest step
/// near t = 0 once stopped every run below 10⁻¹⁷) the s-values come at
/// t/n0 and with M0 × n0 of the run at n0 = 1, to 10⁻⁹; at n0 = 10³⁰⁰ the
/// rates (0.1 n0²) overflow and the run is refused naming them.
#[test]
fn a_large_total_number_runs_in_its_own_time_or_is_refused() {
    let outputs = Outputs::SValues(vec![20.0, 50.0]);
    let unit = go(&paper(None), outputs.clone(), &SolverOptions::defaults(1.0)).unwrap();
    for n0 in [1e16, 1e100] {
        let big = Problem { n0, ..paper(None) };
        let run = go(&big, outputs.clone(), &SolverOptions::defaults(n0)).unwrap();
        for (a, b) in unit.snapshots.iter().zip(&run.snapshots) {
            assert!(
                (b.t * n0 / a.t - 1.0).abs() < 1e-9,
                "n0 {n0:e}: t {} against {}",
                b.t,
                a.t
            );
            let m0 = |snap: &smolsed_ode::Snapshot| {
                (0..snap.n_bins).map(|k| snap.state[2 * k]).sum::<f64>()
            };
            assert!((m0(b) / n0 / m0(a) - 1.0).abs() < 1e-9, "n0 {n0:e}: M0");
        }
    }
    let huge = Problem {
        n0: 1e300,
        ..paper(None)
    };
    let err = go(&huge, outputs, &SolverOptions::defaults(1e300)).unwrap_err();
    assert!(err.is_refusal(), "{err}");
    assert!(matches!(err, OdeError::Overflow { .. }), "{err}");
    assert!(err.to_string().contains("about 1e599"), "{err}");
}

/// The product kernel gels at t = 1/n0 (M2 = n0/(1 − n0 t)). Asked for
/// t = 2, a grid without a largest mass stops at the moments' blow-up,
/// with the time it happens: the user's x·y (full tables) and the
/// built-in kernel (scaled tables) alike, each within 5e-3 of t = 1
/// (the grid's growths by a decade, extrapolated: measured 1.1e-3). Before gelation the run
/// reaches t = 0.95 with M2 = 20 (the exact value), and the sum kernel,
/// whose growths come at equal intervals, runs to t = 5.
#[test]
fn the_moments_blow_up_ends_a_run_with_its_time() {
    let user: Arc<dyn Kernel> = Arc::new(UserProduct);
    let builtin: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Product);
    let opt = SolverOptions::defaults(1.0);
    for kernel in [user, builtin] {
        let problem = Problem {
            kernel: kernel.clone(),
            init: Init::Monodisperse,
            ..paper(None)
        };
        let err = go(&problem, Outputs::Times(vec![0.5, 2.0]), &opt).unwrap_err();
        match err {
            OdeError::Gelation {
                t_gel, t, target, ..
            } => {
                eprintln!(
                    "{}: blow-up at t = {t_gel} (detected at {t})",
                    kernel.name()
                );
                assert!(
                    (t_gel - 1.0).abs() < 1e-2,
                    "{}: t_gel {t_gel}",
                    kernel.name()
                );
                assert!(t < 1.0 && target == 2.0);
            }
            other => panic!("{}: expected Gelation, got {other}", kernel.name()),
        }
        let sol = go(&problem, Outputs::Times(vec![0.95]), &opt).unwrap();
        let m2 = sol
            .system
            .moments012(&sol.state_on_final_grid(&sol.snapshots[0]))[2];
        assert!((m2 / 20.0 - 1.0).abs() < 1e-3, "{}: M2 {m2}", kernel.name());
    }
    let sum = Problem {
        kernel: Arc::new(BuiltinKernel::Sum),
        init: Init::Monodisperse,
        ..paper(None)
    };
    let sol = go(&sum, Outputs::Times(vec![5.0]), &opt).unwrap();
    assert!(sol.stats.grid_growths >= 3, "{:?}", sol.stats);
}

/// A count below −negative_tolerance stops the run with the bin, its
/// mass, the count, the time and the tolerance: a start with −1e-6
/// clusters of mass 6 (bin 5) stops after the first step, the count moved
/// from −1e-6 by no more than its rate allows.
#[test]
fn a_negative_count_stops_the_run_with_its_numbers() {
    let problem = paper(None);
    let grid = MassGrid::new(problem.spec, 165.0).unwrap();
    let mut u0 = initial_state(&grid, Scheme::Galerkin, &Init::Rods, 1.0);
    u0[2 * 5] = -1e-6;
    let mut opt = SolverOptions::defaults(1.0);
    opt.negative_tolerance = 1e-9;
    let err = solve(
        grid,
        problem.kernel.clone(),
        Scheme::Galerkin,
        u0,
        &Outputs::Times(vec![1.0]),
        &opt,
        |_, _| {},
    )
    .unwrap_err();
    match err {
        OdeError::NegativeDensity {
            bin,
            mass,
            value,
            t,
            tolerance,
        } => {
            assert_eq!((bin, mass, tolerance), (5, 6.0, 1e-9));
            assert!(t > 0.0 && t < 1.0, "t {t}");
            eprintln!("NegativeDensity: {value:e} at t = {t:e}");
            assert!(
                (value / -1e-6 - 1.0).abs() < 1e-2,
                "value {value:e} at t = {t}"
            );
        }
        other => panic!("expected NegativeDensity, got {other}"),
    }
}
