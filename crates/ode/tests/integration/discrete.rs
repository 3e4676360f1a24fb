//! The fully discrete sums (direct and fft) against references computed
//! here from the kernel's own `rate`: the right-hand side bin by bin on
//! states spanning hundreds of decades, whole runs against the exact
//! solutions of the constant, sum and product kernels (far tail included),
//! the fft run against the direct run and the pair tables, the Jacobian
//! against finite differences, and the size guards.

use crate::common::*;
use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid};
use smolsed_ode::{
    ACTIVE_MIN, FFT_ESTIMATE_MARGIN, FFT_NUMBER_FLOOR, FFT_RELATIVE_BOUND, FFT_TOLERANCE_FRACTION,
    Init, Method, OdeError, Outputs, Problem, Scheme, Sectional, Solution, SolverOptions,
    SumMethod, solve_from_init,
};
use std::sync::Arc;

fn discrete(m: u64) -> GridSpec {
    GridSpec {
        exact_below: m,
        bins_per_decade: 10,
        max_mass: Some(m as f64),
    }
}

fn kernels() -> Vec<BuiltinKernel> {
    vec![
        BuiltinKernel::Constant,
        BuiltinKernel::Sum,
        BuiltinKernel::Product,
        BuiltinKernel::diffsed(0.55, None).unwrap(),
        BuiltinKernel::diffsed(0.3, Some(2.5)).unwrap(),
    ]
}

/// Gains, losses and the sinks' rates summed pair by pair from `rate`.
fn reference(kernel: &dyn Kernel, nn: &[f64]) -> (Vec<f64>, Vec<f64>, f64, f64) {
    let n = nn.len() - 1;
    let (mut gain, mut loss) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let (mut sink_n, mut sink_m) = (0.0, 0.0);
    for i in 1..=n {
        for j in i..=n {
            let w = if i == j { 0.5 } else { 1.0 };
            let r = w * kernel.rate(i as f64, j as f64) * nn[i] * nn[j];
            if i + j <= n {
                gain[i + j] += r;
            } else {
                sink_n += r;
                sink_m += (i + j) as f64 * r;
            }
            loss[i] += kernel.rate(i as f64, j as f64) * nn[j];
            if i != j {
                loss[j] += kernel.rate(i as f64, j as f64) * nn[i];
            }
        }
    }
    (gain, loss, sink_n, sink_m)
}

/// A state from `n(m)` on masses 1..=n in the solver's layout.
fn state(n: usize, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let mut u = vec![0.0; 2 * (n + 1)];
    let mut nn = vec![0.0; n + 1];
    for m in 1..=n {
        nn[m] = f(m as f64);
        u[2 * (m - 1)] = nn[m];
    }
    (u, nn)
}

/// A named state `n(m)`.
type Profile = (&'static str, Box<dyn Fn(f64) -> f64>);

/// A named state `n(m)` as a plain function (shareable between threads).
type Shape = (&'static str, fn(f64) -> f64);

/// K = 1 + x y / (x + y): smooth, symmetric, with no separable form, so
/// the fully discrete direct sums tabulate it.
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

/// Masses of the right-hand-side comparisons: large enough for the fft
/// sums to use several levels of squares.
const N_REFERENCE: usize = 1500;

/// The largest ratio of the fft squares' worst-case rounding bound to their
/// rms size that `fft_gains_keep_their_relative_accuracy_through_the_far_tail`
/// allows: about 5× the measured 825 (exponential profile; 207 and 455
/// for the other two), the worst case's √L ‖x‖₁/‖x‖₂-like excess.
const BOUND_OVER_RMS: f64 = 4000.0;

/// One state of [`N_REFERENCE`] masses and its rates summed pair by pair
/// from the kernel's `rate`.
struct Reference {
    kernel: Arc<dyn Kernel>,
    separable: bool,
    profile: &'static str,
    u: Vec<f64>,
    nn: Vec<f64>,
    gain: Vec<f64>,
    loss: Vec<f64>,
    sink: (f64, f64),
}

/// The pairwise references of every kernel (the built-in ones and one
/// without a separable form) on three states whose counts fall through
/// 100–300 decades (an exponential tail, a steep Gaussian front, a power
/// law with a cut-off): O(N²) each, computed once (in parallel) and shared
/// by the tests of both sums.
fn references() -> &'static [Reference] {
    use rayon::prelude::*;
    static REFERENCES: std::sync::OnceLock<Vec<Reference>> = std::sync::OnceLock::new();
    REFERENCES.get_or_init(|| {
        let profiles: [Shape; 3] = [
            ("exponential", |m| 0.3 * (-0.4 * m).exp()),
            ("steep front", |m| (-(m / 40.0).powi(2) - 0.05 * m).exp()),
            ("power law, cut off", |m| {
                1e-2 * m.powf(-1.5) * (-m / 300.0).exp()
            }),
        ];
        let mut kernels: Vec<(Arc<dyn Kernel>, bool)> = kernels()
            .into_iter()
            .map(|k| (Arc::new(k) as Arc<dyn Kernel>, true))
            .collect();
        kernels.push((Arc::new(NotSeparable), false));
        let cases: Vec<_> = kernels
            .iter()
            .flat_map(|k| profiles.iter().map(move |p| (k.clone(), *p)))
            .collect();
        cases
            .into_par_iter()
            .map(|((kernel, separable), (profile, f))| {
                let (u, nn) = state(N_REFERENCE, f);
                let (gain, loss, sink_n, sink_m) = reference(kernel.as_ref(), &nn);
                Reference {
                    kernel,
                    separable,
                    profile,
                    u,
                    nn,
                    gain,
                    loss,
                    sink: (sink_n, sink_m),
                }
            })
            .collect()
    })
}

/// The largest difference of `sums`' rates from the reference, bin by bin
/// relative to the bin's gain and loss scale (or the gain floor
/// `FFT_NUMBER_FLOOR · M0 · L_k`), and of the sink's number and mass rates
/// relative to the total loss of number and mass.
fn worst_against_reference(r: &Reference, sums: SumMethod) -> (f64, f64) {
    let n = N_REFERENCE;
    let grid = MassGrid::new(discrete(n as u64), n as f64).unwrap();
    let sys = Sectional::with_sums(grid, r.kernel.clone(), Scheme::Galerkin, sums).unwrap();
    assert_eq!(sys.sums(), sums);
    let mut du = vec![0.0; r.u.len()];
    sys.rhs(&r.u, &mut du);
    let (nn, gain, loss) = (&r.nn, &r.gain, &r.loss);
    let mut worst = 0.0f64;
    // below the floor a gain is kept to an absolute accuracy
    let floor = FFT_NUMBER_FLOOR * nn.iter().sum::<f64>();
    for k in 1..=n {
        let scale = gain[k].abs() + (nn[k] * loss[k]).abs() + floor * loss[k];
        if scale < 1e-300 {
            continue;
        }
        let want = gain[k] - nn[k] * loss[k];
        worst = worst.max((du[2 * (k - 1)] - want).abs() / scale);
    }
    let total: f64 = (1..=n).map(|k| nn[k] * loss[k]).sum();
    let mass: f64 = (1..=n).map(|k| k as f64 * nn[k] * loss[k]).sum();
    let sink = ((du[2 * n] - r.sink.0).abs() / total).max((du[2 * n + 1] - r.sink.1).abs() / mass);
    (worst, sink)
}

/// The direct sums, every kernel (the non-separable one from its dense
/// table of K), against the pairwise reference: every bin's rate within
/// 1e-13 of its scale (measured 2.0e-14, the rounding of sums over up to
/// 1500 terms; 0 for the non-separable kernel, whose table is summed in
/// the reference's order), the sinks' rates within 1e-18 of the total
/// loss (measured 1.1e-19).
#[test]
fn direct_sums_match_the_pairwise_reference_bin_by_bin() {
    let mut measured = (0.0f64, 0.0f64);
    for r in references() {
        let (worst, sink) = worst_against_reference(r, SumMethod::Direct);
        eprintln!(
            "direct {} {}: {worst:.2e}, sink {sink:.2e}",
            r.kernel.name(),
            r.profile
        );
        measured = (measured.0.max(worst), measured.1.max(sink));
    }
    eprintln!("direct: worst {:.2e}, sink {:.2e}", measured.0, measured.1);
    assert!(measured.0 <= 1e-13, "direct sums: worst {:.2e}", measured.0);
    assert!(measured.1 <= 1e-18, "direct sums: sink {:.2e}", measured.1);
}

/// The fft sums, every separable kernel, against the pairwise reference:
/// every bin's rate within 1e-13 of its scale (measured 2.3e-14: the
/// gains are kept to FFT_RELATIVE_BOUND = 1e-11 and in fact come out at
/// rounding), the sinks' rates within 5e-15 of the total loss (measured
/// 1.1e-15).
#[test]
fn fft_sums_match_the_pairwise_reference_bin_by_bin() {
    let mut measured = (0.0f64, 0.0f64);
    for r in references().iter().filter(|r| r.separable) {
        let (worst, sink) = worst_against_reference(r, SumMethod::Fft);
        eprintln!(
            "fft {} {}: {worst:.2e}, sink {sink:.2e}",
            r.kernel.name(),
            r.profile
        );
        measured = (measured.0.max(worst), measured.1.max(sink));
    }
    eprintln!("fft: worst {:.2e}, sink {:.2e}", measured.0, measured.1);
    assert!(measured.0 <= 1e-13, "fft sums: worst {:.2e}", measured.0);
    assert!(measured.1 <= 5e-15, "fft sums: sink {:.2e}", measured.1);
}

/// The fft sums need a separable form: asked for with a kernel that has
/// none, they are refused with its name, and `auto` takes the pair
/// tables, which hold any kernel.
#[test]
fn fft_sums_are_refused_for_a_kernel_without_a_separable_form() {
    let grid = MassGrid::new(discrete(64), 64.0).unwrap();
    let kernel: Arc<dyn Kernel> = Arc::new(NotSeparable);
    let err = Sectional::with_sums(
        grid.clone(),
        kernel.clone(),
        Scheme::Galerkin,
        SumMethod::Fft,
    )
    .unwrap_err();
    let m = err.to_string();
    assert!(
        m.contains("separable") && m.contains("not-separable"),
        "{m}"
    );
    let sys = Sectional::with_sums(grid, kernel, Scheme::Galerkin, SumMethod::Auto).unwrap();
    assert_eq!(sys.sums(), SumMethod::Tables);
}

fn run_with(
    kernel: BuiltinKernel,
    m: u64,
    init: Init,
    outputs: Outputs,
    sums: SumMethod,
    Solver(method, rtol, atol): Solver,
) -> Solution {
    let kern: Arc<dyn Kernel> = Arc::new(kernel);
    let mut opt = SolverOptions::defaults(1.0);
    opt.method = method;
    opt.rtol = rtol;
    opt.atol = atol;
    opt.sums = sums;
    solve_from_init(
        &Problem {
            spec: discrete(m),
            kernel: kern,
            scheme: Scheme::Galerkin,
            init,
            n0: 1.0,
        },
        &outputs,
        &opt,
        |_, _| {},
    )
    .unwrap()
}

/// The fft sums on 1024 masses against the exact discrete solutions, bin by
/// bin down to n_k = 1e-30 (25–30 decades below the peak), at times when
/// the mass past 1024 is below 1e-30 (so the cap does not matter), at
/// rtol 1e-10: every bin within 1e-10 relative (measured 1.2e-11 for the
/// sum kernel at t = 1, 8.5e-12 product, 1.0e-12 constant).
#[test]
fn fft_sums_match_the_exact_solutions_through_the_far_tail() {
    let n = 1024usize;
    let lnf = ln_factorials(n);
    let rtol = 1e-10;
    for (exact, times) in [
        (Exact::Constant, vec![1.0, 4.0]),
        (Exact::Sum, vec![0.5, 1.0]),
        (Exact::Product, vec![0.2, 0.4]),
    ] {
        let sol = run_with(
            exact.kernel(),
            n as u64,
            Init::Monodisperse,
            Outputs::Times(times),
            SumMethod::Fft,
            Solver(Method::Dopri54, rtol, 1e-45),
        );
        assert_eq!(sol.system.sums(), SumMethod::Fft);
        // the equations handed back are those of every mass
        assert_eq!(sol.system.active_masses(), n);
        assert!(
            sol.max_mass_drift <= 1e-12,
            "{exact:?} drift {}",
            sol.max_mass_drift
        );
        for snap in &sol.snapshots {
            let (mut worst, mut bins, mut smallest) = (0.0f64, 0, f64::INFINITY);
            for k in 1..=n {
                let e = exact.density(k, snap.t, 1.0, &lnf);
                if e > 1e-30 {
                    let got = snap.state[2 * (k - 1)];
                    worst = worst.max((got / e - 1.0).abs());
                    bins += 1;
                    smallest = smallest.min(e);
                }
            }
            eprintln!(
                "{exact:?} t = {}: {bins} bins down to {smallest:.1e}, worst relative error {worst:.2e}",
                snap.t
            );
            assert!(bins > 50);
            assert!(
                worst <= 1e-10,
                "{exact:?} t = {}: worst relative error {worst:.3e} over {bins} bins",
                snap.t
            );
        }
    }
}

/// diffsed α = 0.55 from rods on 128 masses to t = 3 (mass past the top
/// well above rounding) at atol 1e-35, the three runs in parallel: the
/// fft run (its active range growing from 64 masses) against the direct run bin by bin within 1e-9
/// for every n_k > 1e-30 (measured 1.6e-10, at t = 1 in the front), and
/// the direct run against the pair tables (the Galerkin tables, built from
/// `rate` by quadrature) on the same grid within 2e-11 (measured 3.4e-12).
#[test]
fn fft_run_matches_the_direct_run_and_the_tables() {
    use rayon::prelude::*;
    const N: usize = 128;
    let kernel = BuiltinKernel::diffsed(0.55, None).unwrap();
    let outputs = Outputs::Times(vec![1.0, 2.0, 3.0]);
    let runs: Vec<Solution> = [SumMethod::Fft, SumMethod::Direct, SumMethod::Tables]
        .into_par_iter()
        .map(|sums| {
            run_with(
                kernel,
                N as u64,
                Init::Rods,
                outputs.clone(),
                sums,
                Solver(Method::Dopri54, 1e-9, 1e-35),
            )
        })
        .collect();
    for r in &runs {
        assert!(r.max_mass_drift <= 1e-12, "drift {}", r.max_mass_drift);
    }
    let compare = |a: &Solution, b: &Solution, what: &str, bound: f64| {
        for (sa, sb) in a.snapshots.iter().zip(&b.snapshots) {
            let (mut worst, mut bins) = (0.0f64, 0);
            for k in 0..N {
                let (x, y) = (sa.state[2 * k], sb.state[2 * k]);
                if y > 1e-30 {
                    worst = worst.max((x / y - 1.0).abs());
                    bins += 1;
                }
            }
            eprintln!("{what} t = {}: {bins} bins, worst {worst:.2e}", sa.t);
            assert!(worst <= bound, "{what} t = {}: {worst:.3e}", sa.t);
        }
    };
    // the fft run started with masses 1..64 and ended with all 128
    // (products reached them); the direct run had every mass throughout
    let mut sys = runs[0].system.clone();
    let rods = runs[1].snapshots[0]
        .state
        .iter()
        .map(|_| 0.0)
        .collect::<Vec<f64>>();
    let mut u0 = rods;
    (u0[0], u0[2]) = (0.5, 0.5);
    sys.start_active_range(&u0, 1e-35);
    assert_eq!(sys.active_masses(), ACTIVE_MIN);
    sys.end_active_range();
    assert_eq!(sys.active_masses(), N);
    assert_eq!(runs[0].system.active_masses(), N);
    assert_eq!(runs[1].system.active_masses(), N);
    compare(&runs[0], &runs[1], "fft against direct", 1e-12);
    compare(&runs[1], &runs[2], "direct against tables", 1e-12);
    let lost = runs[0].system.lost(&runs[0].snapshots[2].state).1;
    assert!(lost > 1e-9, "the cap must matter in this test: {lost:e}");
}

/// The discrete Jacobian against central differences of the right-hand
/// side (exact for the quadratic rates but for rounding), every kernel and
/// both sums on 40 masses: every entry within 2e-11 of the largest
/// (measured 5.2e-12).
#[test]
fn discrete_jacobian_matches_finite_differences() {
    let n = 40;
    let mut measured = 0.0f64;
    for kernel in kernels() {
        let kern: Arc<dyn Kernel> = Arc::new(kernel);
        let grid = MassGrid::new(discrete(n as u64), n as f64).unwrap();
        for sums in [SumMethod::Direct, SumMethod::Fft] {
            let sys =
                Sectional::with_sums(grid.clone(), kern.clone(), Scheme::Galerkin, sums).unwrap();
            let (u, _) = state(n, |m| 0.2 * (-0.15 * m).exp());
            let d = sys.dim();
            let mut jac = vec![0.0; d * d];
            sys.jacobian(&u, &mut jac);
            let scale = jac.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let (mut fp, mut fm) = (vec![0.0; d], vec![0.0; d]);
            let mut worst = 0.0f64;
            for c in (0..d).step_by(2) {
                let h = 1e-3 * u[c].abs().max(1e-8);
                let (mut up, mut um) = (u.clone(), u.clone());
                up[c] += h;
                um[c] -= h;
                sys.rhs(&up, &mut fp);
                sys.rhs(&um, &mut fm);
                for r in 0..d {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    worst = worst.max((fd - jac[c * d + r]).abs() / scale);
                }
            }
            eprintln!("{kernel:?} {sums:?}: {worst:.2e}");
            measured = measured.max(worst);
        }
    }
    eprintln!("discrete Jacobian: worst {measured:.2e}");
    assert!(
        measured <= 2e-11,
        "worst {measured:.3e} of the largest entry"
    );
}

/// What cannot be done is refused before anything large is allocated.
#[test]
fn discrete_size_guards() {
    let kern: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    let opt = |method, sums| {
        let mut o = SolverOptions::defaults(1.0);
        o.method = method;
        o.sums = sums;
        o
    };
    let go = |spec: GridSpec, o: SolverOptions| {
        solve_from_init(
            &Problem {
                spec,
                kernel: kern.clone(),
                scheme: Scheme::Galerkin,
                init: Init::Rods,
                n0: 1.0,
            },
            &Outputs::Times(vec![1e-3]),
            &o,
            |_, _| {},
        )
    };
    let msg = |r: Result<Solution, OdeError>| match r {
        Err(OdeError::InvalidOption(m)) => m,
        other => panic!("expected a refusal, got {:?}", other.map(|s| s.stats)),
    };
    let m = msg(go(discrete(5000), opt(Method::Rodas4, SumMethod::Auto)));
    assert!(m.contains("dense") && m.contains("10002"), "{m}");
    let m = msg(go(discrete(5000), opt(Method::Dopri54, SumMethod::Tables)));
    assert!(m.contains("pair tables"), "{m}");
    let hybrid = GridSpec {
        exact_below: 16,
        bins_per_decade: 20,
        max_mass: None,
    };
    let m = msg(go(hybrid, opt(Method::Dopri54, SumMethod::Fft)));
    assert!(m.contains("fully discrete"), "{m}");
    // 5000 masses without tables is fine with the explicit method
    let sol = go(discrete(5000), opt(Method::Dopri54, SumMethod::Auto)).unwrap();
    assert_eq!(sol.system.sums(), SumMethod::Fft);
    assert_eq!(sol.system.n_pairs(), 0);
}

/// The fft gains after refinement and direct fallback against the
/// pairwise sum from `rate` (compensated, every term positive), bin by bin
/// on 2048 masses: within [`FFT_RELATIVE_BOUND`] of `|g| + FFT_NUMBER_FLOOR ·
/// M0 · L_k` wherever g ≥ 1e-290 (subnormal numbers hold fewer digits than
/// any sum needs) — or, with a run's tolerances, within
/// `FFT_TOLERANCE_FRACTION · (rtol |g| + atol L_k)` — and the
/// first-pass error within a tenth of the margin times the FFT's rms size
/// (the calibration of the estimate holds with a factor 10 to spare).
#[test]
fn fft_gains_keep_their_relative_accuracy_through_the_far_tail() {
    let n = 2048usize;
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    let grid = MassGrid::new(discrete(n as u64), n as f64).unwrap();
    let strict =
        Sectional::with_sums(grid, kernel.clone(), Scheme::Galerkin, SumMethod::Fft).unwrap();
    // as in a run at rtol 1e-6, atol 1e-12: gains to 1e-9 |g| + 1e-15 L_k
    let tolerant = strict.clone().with_gain_tolerance(1e-6, 1e-12);
    let profiles: Vec<Profile> = vec![
        ("exponential", Box::new(|m: f64| 0.3 * (-0.1 * m).exp())),
        (
            "steep front",
            Box::new(|m: f64| (-(m / 60.0).powi(2) - 0.02 * m).exp()),
        ),
        (
            "power law, cut off",
            Box::new(|m: f64| 1e-2 * m.powf(-1.5) * (-m / 300.0).exp()),
        ),
    ];
    for ((name, f), sys) in profiles.iter().flat_map(|p| [(p, &strict), (p, &tolerant)]) {
        let (u, nn) = state(n, f);
        let d = sys.fft_gain_diagnostic(&u).unwrap();
        let (first, rms, last) = (&d.first, &d.rms, &d.gains);
        let mut floored = 0;
        let mut worst_ratio = 0.0f64;
        for k in 2..=n {
            let (mut s, mut c) = (0.0f64, 0.0f64);
            for i in 1..=k / 2 {
                let w = if 2 * i == k { 0.5 } else { 1.0 };
                let x = w * kernel.rate(i as f64, (k - i) as f64) * nn[i] * nn[k - i];
                let t = s + x;
                c += if s.abs() >= x.abs() {
                    (s - t) + x
                } else {
                    (x - t) + s
                };
                s = t;
            }
            let want = s + c;
            let (rel, abs) = d.accuracy;
            if std::ptr::eq(sys, &strict) {
                assert_eq!((rel, abs), (FFT_RELATIVE_BOUND, abs));
            } else {
                assert_eq!(
                    (rel, abs),
                    (
                        FFT_TOLERANCE_FRACTION * 1e-6,
                        FFT_TOLERANCE_FRACTION * 1e-12
                    )
                );
            }
            let floor = abs * d.loss[k];
            assert!(floor > 0.0, "{name} k = {k}: floor {floor:.2e}");
            let e = (last[k] - want).abs();
            if want >= 1e-290 {
                assert!(
                    e <= rel * want + floor,
                    "{name} k = {k}: {e:.2e} for g = {want:.2e}, floor {floor:.2e}"
                );
                floored += usize::from(rel * want < floor);
            }
            assert!(
                // (plus the direct blocks' rounding, 1e-13 of g)
                (first[k] - want).abs()
                    <= 0.1 * FFT_ESTIMATE_MARGIN * rms[k] + 1e-13 * want + 1e-300,
                "{name} k = {k}: first-pass error {:.2e}, rms size {:.2e}",
                (first[k] - want).abs(),
                rms[k]
            );
            // the worst-case bound holds the first pass's error, and is no
            // looser than its formula makes it against the rms size
            let bound = d.bound[k];
            assert!(
                (first[k] - want).abs() <= bound + 1e-13 * want + 1e-300,
                "{name} k = {k}: first-pass error {:.2e} past its bound {bound:.2e}",
                (first[k] - want).abs()
            );
            if rms[k] > 0.0 {
                worst_ratio = worst_ratio.max(bound / rms[k]);
            }
        }
        eprintln!("{name}: worst bound / rms size {worst_ratio:.1}");
        assert!(
            worst_ratio <= BOUND_OVER_RMS,
            "{name}: bound {worst_ratio:.1} × the rms size"
        );
        // the front's far side lies below the floor: that branch is tested
        if *name == "steep front" {
            assert!(floored > 100, "{name}: {floored} bins below the floor");
        }
    }
}

/// An s-value a capped grid cannot reach: on 64 masses s peaks near 43.6
/// and falls as mass leaves past the top; a run aimed at s = 60 ends,
/// once the grid no longer holds a millionth of the mass, with an error
/// naming the largest mass, the peak and the mass lost, instead of
/// stepping on for ever or reporting the drained grid's rounding.
#[test]
fn an_s_value_past_the_capped_peak_is_an_error() {
    let mut opt = SolverOptions::defaults(1.0);
    opt.sums = SumMethod::Fft;
    let kern: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    let err = solve_from_init(
        &Problem {
            spec: discrete(64),
            kernel: kern,
            scheme: Scheme::Galerkin,
            init: Init::Rods,
            n0: 1.0,
        },
        &Outputs::SValues(vec![20.0, 60.0]),
        &opt,
        |_, _| {},
    )
    .unwrap_err();
    match err {
        OdeError::GridDrained {
            target,
            peak,
            s,
            top,
            held,
            lost,
            ..
        } => {
            assert_eq!((target, top), (60.0, 64.5));
            assert!(peak > 40.0 && peak < 60.0, "peak {peak}");
            assert!(s < peak);
            assert!(held < smolsed_ode::MIN_HELD_MASS_FRACTION);
            assert!((held + lost - 1.0).abs() < 1e-9);
        }
        other => panic!("expected GridDrained, got {other}"),
    }
}
