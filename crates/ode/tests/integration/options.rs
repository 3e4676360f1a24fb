//! The solver's option checks and its choice of sums, against the rules
//! their documentation states: tolerances in (0, 1) and > 0, and `auto`
//! sums that are the fast fully discrete ones exactly when every bin is an
//! integer mass of a capped grid and the kernel is separable.

use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid};
use smolsed_ode::{DenseLu, Problem, Scheme, Sectional, SolverOptions, SumMethod};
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
/// kernel, to the scaled tables on a hybrid grid with a homogeneous kernel
/// (galerkin scheme), and to the pair tables otherwise.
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
        (hybrid(), separable.clone(), SumMethod::Scaled),
        (hybrid(), other.clone(), SumMethod::Tables),
        // a cap inside a cell truncates the top one: not a geometric grid
        (grid(16, Some(1000.0)), separable.clone(), SumMethod::Tables),
    ];
    for (g, k, want) in cases {
        let name = k.name().to_string();
        assert_eq!(
            Sectional::check_sums(&g, k.as_ref(), SumMethod::Auto, Scheme::Galerkin).unwrap(),
            want,
            "{name}"
        );
        let fixed = Sectional::check_sums(&g, k.as_ref(), SumMethod::Auto, Scheme::FixedPivot);
        let want_fixed = if want == SumMethod::Scaled {
            SumMethod::Tables
        } else {
            want
        };
        assert_eq!(fixed.unwrap(), want_fixed, "{name}, fixed pivot");
        let sys = Sectional::with_sums(g, k, Scheme::Galerkin, SumMethod::Auto).unwrap();
        assert_eq!(sys.sums(), want, "{name}");
    }
}

/// The scaled sums asked for where they do not apply are refused with the
/// reason: a kernel without a degree of homogeneity, a top cell truncated
/// by the cap, the fixed-pivot scheme.
#[test]
fn scaled_sums_where_they_do_not_apply_are_refused() {
    let sum: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Sum);
    let other: Arc<dyn Kernel> = Arc::new(NotSeparable);
    let msg = |g: MassGrid, k: &Arc<dyn Kernel>, scheme| {
        Sectional::check_sums(&g, k.as_ref(), SumMethod::Scaled, scheme)
            .unwrap_err()
            .to_string()
    };
    let m = msg(grid(16, None), &other, Scheme::Galerkin);
    assert!(m.contains("homogeneity") && m.contains("has none"), "{m}");
    let m = msg(grid(16, Some(1000.0)), &sum, Scheme::Galerkin);
    assert!(m.contains("capped inside a cell"), "{m}");
    let m = msg(grid(16, None), &sum, Scheme::FixedPivot);
    assert!(m.contains("galerkin"), "{m}");
    assert_eq!(
        Sectional::check_sums(
            &grid(16, None),
            sum.as_ref(),
            SumMethod::Scaled,
            Scheme::Galerkin
        )
        .unwrap(),
        SumMethod::Scaled
    );
}

/// The LU workspace reports its dimension, also in its debug form.
#[test]
fn lu_workspace_debug_names_its_dimension() {
    let lu = DenseLu::new(3);
    assert_eq!(lu.dim(), 3);
    assert_eq!(format!("{lu:?}"), "DenseLu { n: 3 }");
}

/// An uncapped grid starts one decade above its integer masses: K integer
/// bins, then B cells from K + ½ to 10(K + ½) (here K = 16, B = 100; with
/// 100 cells per decade a top 3% lower would hold 98 cells).
#[test]
fn an_uncapped_grid_starts_one_decade_above_its_integer_masses() {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 100,
        max_mass: None,
    };
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Constant);
    let sol = smolsed_ode::solve_from_init(
        &Problem {
            spec,
            kernel,
            scheme: Scheme::Galerkin,
            init: smolsed_ode::Init::Monodisperse,
            n0: 1.0,
        },
        &smolsed_ode::Outputs::SValues(vec![1.0]),
        &SolverOptions::defaults(1.0),
        |_, _| {},
    )
    .unwrap();
    // s0 = 1 is reached at once, on the initial grid
    assert_eq!(sol.snapshots.len(), 1);
    assert_eq!((sol.snapshots[0].t, sol.snapshots[0].n_bins), (0.0, 116));
    let top = sol.system.grid().top();
    assert!((top / 165.0 - 1.0).abs() < 1e-12, "top {top}");
}

/// Moments of one geometric cell holding the linear profile
/// `n(ξ) = (N + 3Sξ)/2` on `x = c + hξ`, integrated by hand:
/// M0 = N, M1 = cN + hS, M2 = N(c² + h²/3) + 2chS,
/// M3 = N(c³ + ch²) + S(3c²h + 3h³/5).
#[test]
fn moments_of_a_linear_cell_profile_by_hand() {
    let grid = MassGrid::new(
        GridSpec {
            exact_below: 4,
            bins_per_decade: 5,
            max_mass: None,
        },
        100.0,
    )
    .unwrap();
    let b = 6;
    let bin = grid.bins()[b];
    assert_eq!(bin.kind, smolsed_kernel::BinKind::Cell);
    let (c, h) = (0.5 * (bin.lo + bin.hi), 0.5 * (bin.hi - bin.lo));
    let sys = Sectional::new(grid, Arc::new(BuiltinKernel::Constant), Scheme::Galerkin);
    let (n, s) = (2.0, 0.3);
    let mut u = vec![0.0; sys.dim()];
    u[2 * b] = n;
    u[2 * b + 1] = s;
    let want = [
        n,
        c * n + h * s,
        n * (c * c + h * h / 3.0) + 2.0 * c * h * s,
        n * (c * c * c + c * h * h) + s * (3.0 * c * c * h + 0.6 * h * h * h),
    ];
    let m012 = sys.moments012(&u);
    for p in 0..4 {
        let got = sys.moment(&u, p as f64);
        assert!(
            (got / want[p] - 1.0).abs() < 1e-13,
            "M{p} = {got} against {}",
            want[p]
        );
        if p < 3 {
            assert!((m012[p] / want[p] - 1.0).abs() < 1e-13, "moments012[{p}]");
        }
    }
    assert!((sys.bin_mass(&u, b) / want[1] - 1.0).abs() < 1e-14);
}

/// A whole run on the scaled tables and on the full pair tables (the
/// paper's case, diffsed α = 0.55 from rods, 10 bins per decade, to
/// t = 4.7 and 6.9 at rtol 1e-10, both growing the grid three times): the
/// same grids, and every bin's number within 1e-6 wherever it exceeds 1e-9
/// of the largest. Measured 1.05e-7, in the steep front, which is the
/// runs' own integration error there (the tables at rtol 1e-10 against
/// 1e-11 differ by 1.2e-7 in the same bin): the two step sequences part at
/// rounding; the right-hand sides agree to rounding
/// (`scaled_tables_equal_the_full_tables` in properties.rs).
#[test]
fn a_run_on_the_scaled_tables_matches_the_full_tables() {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 10,
        max_mass: None,
    };
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    let run = |sums| {
        let mut options = SolverOptions::defaults(1.0);
        options.method = smolsed_ode::Method::Dopri54;
        options.sums = sums;
        (options.rtol, options.atol) = (1e-10, 1e-18);
        smolsed_ode::solve_from_init(
            &Problem {
                spec,
                kernel: kernel.clone(),
                scheme: Scheme::Galerkin,
                init: smolsed_ode::Init::Rods,
                n0: 1.0,
            },
            &smolsed_ode::Outputs::Times(vec![4.7, 6.9]),
            &options,
            |_, _| {},
        )
        .unwrap()
    };
    let (scaled, tables) = (run(SumMethod::Auto), run(SumMethod::Tables));
    assert_eq!(scaled.system.sums(), SumMethod::Scaled);
    assert_eq!(tables.system.sums(), SumMethod::Tables);
    assert_eq!(scaled.stats.grid_growths, 3);
    assert_eq!(tables.stats.grid_growths, 3);
    let mut worst = 0.0f64;
    for (a, b) in scaled.snapshots.iter().zip(&tables.snapshots) {
        assert_eq!((a.t, a.n_bins), (b.t, b.n_bins));
        let peak = (0..b.n_bins).map(|k| b.state[2 * k]).fold(0.0, f64::max);
        for k in 0..b.n_bins {
            if b.state[2 * k] > 1e-9 * peak {
                worst = worst.max((a.state[2 * k] / b.state[2 * k] - 1.0).abs());
            }
        }
    }
    assert!(worst <= 1e-6, "{worst:e}");
}

/// Every name a method and a sum strategy answer to, their canonical names
/// (what `run.json` records) and the refusal of an unknown name.
#[test]
fn names_round_trip_and_unknown_names_are_refused() {
    use smolsed_ode::Method;
    for (names, method) in [
        (&["rodas4", "implicit", "rosenbrock"][..], Method::Rodas4),
        (
            &["dopri54", "explicit", "rk45", "dopri5"][..],
            Method::Dopri54,
        ),
    ] {
        for name in names {
            assert_eq!(Method::from_name(name).unwrap(), method);
        }
        assert_eq!(Method::from_name(method.name()).unwrap(), method);
        assert_eq!(method.name(), names[0]);
    }
    let m = Method::from_name("euler").unwrap_err().to_string();
    assert!(
        m.contains("euler") && m.contains("rodas4") && m.contains("dopri54"),
        "{m}"
    );
    let all = [
        SumMethod::Auto,
        SumMethod::Direct,
        SumMethod::Fft,
        SumMethod::Tables,
        SumMethod::Scaled,
    ];
    let names = ["auto", "direct", "fft", "tables", "scaled"];
    for (sums, name) in all.into_iter().zip(names) {
        assert_eq!(sums.name(), name);
        assert_eq!(SumMethod::from_name(name).unwrap(), sums);
    }
    assert!(SumMethod::from_name("fast").is_err());
    assert_eq!(SumMethod::default(), SumMethod::Auto);
}

/// The defaults scale with the total number n0 where they are counts
/// (atol, the negative-count tolerance) and not where they are fractions.
#[test]
fn defaults_scale_with_the_total_number() {
    let (a, b) = (SolverOptions::defaults(1.0), SolverOptions::defaults(1e6));
    assert_eq!(a.method, smolsed_ode::Method::Dopri54);
    assert_eq!((a.rtol, b.rtol), (1e-6, 1e-6));
    assert_eq!((a.atol, b.atol), (1e-12, 1e-12 * 1e6));
    assert_eq!(
        (a.negative_tolerance, b.negative_tolerance),
        (1e-9, 1e-9 * 1e6)
    );
    assert_eq!((a.mass_tolerance, b.mass_tolerance), (1e-9, 1e-9));
    assert_eq!(a.grow_threshold, b.grow_threshold);
    assert_eq!(a.sums, SumMethod::Auto);
}

/// The initial conditions by hand: rods are half mass 1, half mass 2
/// (M1 = 1.5 n0, M2 = 2.5 n0, s0 = 5/3), monodisperse all mass 1; their
/// states on a grid have these moments, and a point added inside a cell
/// keeps its number and its mass exactly.
#[test]
fn initial_conditions_have_their_stated_moments() {
    use smolsed_ode::{Init, add_point, initial_state};
    assert_eq!(Init::Rods.components(), &[(1.0, 0.5), (2.0, 0.5)]);
    assert_eq!(
        (Init::Rods.max_mass(), Init::Monodisperse.max_mass()),
        (2.0, 1.0)
    );
    assert!((Init::Rods.s0() - 5.0 / 3.0).abs() < 1e-15);
    assert_eq!(Init::Monodisperse.s0(), 1.0);
    let g = grid(4, None);
    let sys = Sectional::new(
        g.clone(),
        Arc::new(BuiltinKernel::Constant),
        Scheme::Galerkin,
    );
    let n0 = 3.0;
    let u = initial_state(&g, Scheme::Galerkin, &Init::Rods, n0);
    let m = sys.moments012(&u);
    assert_eq!(m, [n0, 1.5 * n0, 2.5 * n0]);
    assert!((smolsed_ode::weight_average(&sys, &u) - 5.0 / 3.0).abs() < 1e-15);
    // a point of mass 37.3 in a cell: N and the cell's mass c N + h S exact
    let mut v = vec![0.0; sys.dim()];
    for scheme in [Scheme::Galerkin, Scheme::FixedPivot] {
        v.fill(0.0);
        add_point(&g, scheme, &mut v, 37.3, 2.0);
        let b = g.locate(37.3).unwrap();
        assert_eq!(v[2 * b], 2.0);
        if scheme == Scheme::Galerkin {
            assert!((sys.bin_mass(&v, b) / (2.0 * 37.3) - 1.0).abs() < 1e-15);
        } else {
            // a fixed-pivot bin holds its clusters at its pivot
            assert_eq!(v[2 * b + 1], 0.0);
        }
    }
}

/// The sizes a run reports, counted here independently: the unknowns
/// (two per bin and two sinks), the cell pairs of the full tables (every
/// pair i ≤ j of a kernel that vanishes nowhere) and the mass pairs of
/// the fully discrete sums (i ≤ j with i + j ≤ N).
#[test]
fn sizes_are_the_counts_of_the_grid() {
    let constant: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Constant);
    let g = grid(8, None);
    let tables = Sectional::with_sums(
        g.clone(),
        constant.clone(),
        Scheme::Galerkin,
        SumMethod::Tables,
    )
    .unwrap();
    let n = g.len();
    assert_eq!(tables.dim(), 2 * (n + 1));
    assert_eq!(tables.n_pairs(), n * (n + 1) / 2);
    assert_eq!(tables.mass_pairs(), 0);
    for (m, sums) in [(50usize, SumMethod::Direct), (51, SumMethod::Fft)] {
        let sys = Sectional::with_sums(
            grid(m as u64, Some(m as f64)),
            constant.clone(),
            Scheme::Galerkin,
            sums,
        )
        .unwrap();
        let pairs = (1..=m)
            .flat_map(|i| (i..=m).map(move |j| (i, j)))
            .filter(|&(i, j)| i + j <= m)
            .count();
        assert_eq!(
            (sys.mass_pairs(), sys.n_pairs(), sys.sums()),
            (pairs, 0, sums)
        );
    }
}

/// A snapshot taken on a grid that later grew, extended to the final grid:
/// its bins unchanged, the new bins empty, the sinks carried past the new
/// top — so its moments and lost mass are those of the snapshot's own
/// state summed by hand.
#[test]
fn a_snapshot_extends_to_the_final_grid_with_its_sinks() {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 10,
        max_mass: None,
    };
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::Sum);
    let sol = smolsed_ode::solve_from_init(
        &Problem {
            spec,
            kernel,
            scheme: Scheme::Galerkin,
            init: smolsed_ode::Init::Monodisperse,
            n0: 1.0,
        },
        &smolsed_ode::Outputs::SValues(vec![2.0, 1e3]),
        &SolverOptions::defaults(1.0),
        |_, _| {},
    )
    .unwrap();
    assert_eq!(sol.stop_reason, smolsed_ode::StopReason::ReachedS);
    let (first, last) = (&sol.snapshots[0], &sol.snapshots[1]);
    let n_final = sol.system.n_bins();
    assert!(
        first.n_bins < n_final,
        "the grid must grow between the outputs"
    );
    assert_eq!(last.n_bins, n_final);
    let u = sol.state_on_final_grid(first);
    let k = first.n_bins;
    assert_eq!(&u[..2 * k], &first.state[..2 * k]);
    assert!(u[2 * k..2 * n_final].iter().all(|&v| v == 0.0));
    assert_eq!(&u[2 * n_final..], &first.state[2 * k..]);
    let m0: f64 = (0..k).map(|b| first.state[2 * b]).sum();
    assert!((sol.system.moments012(&u)[0] - m0).abs() <= 1e-15 * m0);
    assert_eq!(
        sol.system.lost(&u),
        (first.state[2 * k], first.state[2 * k + 1])
    );
    assert_eq!(sol.state_on_final_grid(last), last.state);
}

/// The moments' blow-up from the times of the grid's growths: a geometric
/// sequence of intervals (ratio 0.3) is summed to its limit; equal or
/// growing intervals, or too few growths, are no blow-up.
#[test]
fn gelation_time_is_the_limit_of_shrinking_growth_intervals() {
    use smolsed_ode::{GELATION_INTERVALS, gelation_time};
    let geometric: Vec<f64> = (0..6).map(|k| 1.0 - 0.3f64.powi(k)).collect();
    let t = gelation_time(&geometric).unwrap();
    assert!((t - 1.0).abs() < 1e-12, "limit {t}");
    let equal: Vec<f64> = (0..8).map(|k| k as f64).collect();
    assert_eq!(gelation_time(&equal), None);
    let growing: Vec<f64> = (0..8).map(|k| (k * k) as f64).collect();
    assert_eq!(gelation_time(&growing), None);
    assert_eq!(gelation_time(&geometric[..GELATION_INTERVALS + 1]), None);
}

/// An uncapped grid grows when mass leaves its top, not only when its top
/// half-decade fills: with a loose fill threshold (grow_threshold 0.05)
/// the product kernel near its gel time t = 1 carries mass past the top
/// before the top half-decade holds 5% of it, and the loss trigger
/// (10⁻³ of the threshold, 5·10⁻⁵ of the mass) keeps what has left near
/// that: measured 5.73·10⁻⁵ of the mass at t = 0.8 and 0.9, bound 2·10⁻⁴;
/// with the trigger made unreachable (`… · threshold + total`, a mutant
/// that survived the earlier tests) 1.5·10⁻⁴ and 5.9·10⁻³.
#[test]
fn an_uncapped_grid_grows_on_the_mass_leaving_its_top() {
    use smolsed_ode::{Init, Outputs, solve_from_init};
    let mut opt = SolverOptions::defaults(1.0);
    opt.grow_threshold = 0.05;
    let sol = solve_from_init(
        &Problem {
            spec: GridSpec {
                exact_below: 16,
                bins_per_decade: 20,
                max_mass: None,
            },
            kernel: Arc::new(BuiltinKernel::Product),
            scheme: Scheme::Galerkin,
            init: Init::Monodisperse,
            n0: 1.0,
        },
        &Outputs::Times(vec![0.5, 0.8, 0.9]),
        &opt,
        |_, _| {},
    )
    .unwrap();
    let lost: Vec<f64> = sol.snapshots.iter().map(|s| s.lost_fraction).collect();
    assert!(lost.iter().all(|&f| f <= 2e-4), "lost fractions {lost:?}");
}
