//! The solver's option checks and its choice of sums, against the rules
//! their documentation states: tolerances in (0, 1) and > 0, and `auto`
//! sums that are the fast fully discrete ones exactly when every bin is an
//! integer mass of a capped grid and the kernel is separable.

use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid};
use smolsed_ode::{DenseLu, Scheme, Sectional, SolverOptions, SumMethod};
use std::sync::Arc;

/// rtol must lie in (0, 1) and atol be positive, both finite.
#[test]
fn tolerances_outside_their_ranges_are_refused() {
    let ok = SolverOptions::defaults(1.0);
    assert!(ok.validate().is_ok());
    for rtol in [0.0, -1e-6, 1.0, f64::NAN, f64::INFINITY] {
        let o = SolverOptions { rtol, ..ok.clone() };
        assert!(o.validate().is_err(), "rtol {rtol} accepted");
    }
    for atol in [0.0, -1e-12, f64::NAN, f64::INFINITY] {
        let o = SolverOptions { atol, ..ok.clone() };
        assert!(o.validate().is_err(), "atol {atol} accepted");
    }
    for rtol in [1e-12, 0.5, 0.999] {
        let o = SolverOptions { rtol, ..ok.clone() };
        assert!(o.validate().is_ok(), "rtol {rtol} refused");
    }
}

/// K = 1 + x y / (x + y): smooth, symmetric, with no separable form.
#[derive(Debug)]
struct NotSeparable;

impl Kernel for NotSeparable {
    fn rate(&self, x: f64, y: f64) -> f64 {
        1.0 + x * y / (x + y)
    }
    fn name(&self) -> &str {
        "not-separable"
    }
}

fn grid(exact_below: u64, max_mass: Option<f64>) -> MassGrid {
    let spec = GridSpec {
        exact_below,
        bins_per_decade: 10,
        max_mass,
    };
    MassGrid::new(spec, max_mass.unwrap_or(1000.0)).unwrap()
}

/// `auto` resolves to the fft sums on a fully discrete grid with a separable
/// kernel, and to the pair tables when either condition fails.
#[test]
fn auto_sums_follow_the_grid_and_the_kernel() {
    let separable: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Sum);
    let other: Arc<dyn Kernel> = Arc::new(NotSeparable);
    let discrete = || grid(64, Some(64.0));
    let hybrid = || grid(16, None);
    assert!(Sectional::is_fully_discrete(&discrete()));
    assert!(!Sectional::is_fully_discrete(&hybrid()));
    let cases = [
        (discrete(), separable.clone(), SumMethod::Fft),
        (discrete(), other.clone(), SumMethod::Tables),
        (hybrid(), separable.clone(), SumMethod::Tables),
        (hybrid(), other.clone(), SumMethod::Tables),
    ];
    for (g, k, want) in cases {
        let name = k.name().to_string();
        assert_eq!(
            Sectional::check_sums(&g, k.as_ref(), SumMethod::Auto).unwrap(),
            want,
            "{name}"
        );
        let sys = Sectional::with_sums(g, k, Scheme::Galerkin, SumMethod::Auto).unwrap();
        assert_eq!(sys.sums(), want, "{name}");
    }
}

/// The LU workspace reports its dimension, also in its debug form.
#[test]
fn lu_workspace_debug_names_its_dimension() {
    let lu = DenseLu::new(3);
    assert_eq!(lu.dim(), 3);
    assert_eq!(format!("{lu:?}"), "DenseLu { n: 3 }");
}
