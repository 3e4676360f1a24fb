//! Benchmarks: one right-hand side and one Jacobian as a function of the
//! number of bins, the sum kernel to s = 10⁴, the default paper run and the
//! crossover kernel's run to the same s-values, one
//! fully discrete right-hand side (direct and fft sums) for N = 512 …
//! 65 536 masses, one hybrid right-hand side at 10 … 160 bins per decade,
//! and the fully discrete 2048- and 16 384-mass runs.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use smolsed_kernel::{
    BuiltinKernel, CrossoverKernel, DragCurve, FallSpeed, GridSpec, Kernel, MassGrid,
};
use smolsed_ode::{
    Init, Method, Outputs, Problem, Scheme, Sectional, SolverOptions, SumMethod, solve_from_init,
};
use std::hint::black_box;
use std::sync::Arc;

/// A diffsed system with `n` bins (K = 16, B = 20) and a smooth positive state.
fn system(n: usize) -> (Sectional, Vec<f64>) {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 20,
        max_mass: None,
    };
    let mut grid = MassGrid::new(spec, 100.0).unwrap();
    while grid.len() < n {
        grid.grow_to(grid.top() * 1.01);
    }
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    let sys = Sectional::new(grid, kernel, Scheme::Galerkin);
    let mut u = vec![0.0; sys.dim()];
    for b in 0..sys.n_bins() {
        u[2 * b] = (-(b as f64) / 30.0).exp();
        if !sys.is_point(b) {
            u[2 * b + 1] = -0.1 * u[2 * b];
        }
    }
    (sys, u)
}

fn rhs_and_jacobian(c: &mut Criterion) {
    let mut group = c.benchmark_group("rhs");
    for n in [50usize, 100, 200, 400, 800] {
        let (sys, u) = system(n);
        let mut du = vec![0.0; sys.dim()];
        group.throughput(Throughput::Elements(sys.n_pairs() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(sys.n_bins()), &n, |b, _| {
            b.iter(|| sys.rhs(black_box(&u), &mut du))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("jacobian");
    for n in [50usize, 100, 200, 400] {
        let (sys, u) = system(n);
        let mut jac = vec![0.0; sys.dim() * sys.dim()];
        group.throughput(Throughput::Elements(sys.n_pairs() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(sys.n_bins()), &n, |b, _| {
            b.iter(|| sys.jacobian(black_box(&u), &mut jac))
        });
    }
    group.finish();
}

/// The hybrid grid of the `hybrid_*` cases (K = 16, B per decade, to mass
/// 10⁶) and the diffsed kernel at α = 0.55.
fn hybrid_case(bpd: u64) -> (MassGrid, Arc<dyn Kernel>) {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: bpd,
        max_mass: None,
    };
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    (MassGrid::new(spec, 1e6).unwrap(), kernel)
}

/// One right-hand side of the hybrid grid (K = 16, B bins per decade to
/// mass 10⁶, diffsed α = 0.55) at B = 10 … 160; throughput in cell pairs.
/// The flops per call ([`Sectional::table_flops`]) are printed, for ns per
/// flop.
fn hybrid_rhs(c: &mut Criterion) {
    let mut group = c.benchmark_group("hybrid_rhs");
    for bpd in [10u64, 20, 40, 80, 160] {
        for sums in [SumMethod::Scaled, SumMethod::Tables] {
            let (grid, kernel) = hybrid_case(bpd);
            let sys = Sectional::with_sums(grid, kernel, Scheme::Galerkin, sums).unwrap();
            let mut u = vec![0.0; sys.dim()];
            for b in 0..sys.n_bins() {
                u[2 * b] = (-(b as f64) / (3 * bpd) as f64).exp();
                if !sys.is_point(b) {
                    u[2 * b + 1] = -0.1 * u[2 * b];
                }
            }
            eprintln!(
                "hybrid_rhs {} B = {bpd}: {} bins, {} cell pairs, {} flops a right-hand side",
                sums.name(),
                sys.n_bins(),
                sys.n_pairs(),
                sys.table_flops()
            );
            let mut du = vec![0.0; sys.dim()];
            group.throughput(Throughput::Elements(sys.n_pairs() as u64));
            group.bench_with_input(BenchmarkId::new(sums.name(), bpd), &bpd, |b, _| {
                b.iter(|| sys.rhs(black_box(&u), &mut du))
            });
        }
    }
    group.finish();
    // building the equations of the same grids (both sums build in parallel)
    let mut group = c.benchmark_group("hybrid_tables");
    group.sample_size(10);
    for bpd in [20u64, 80] {
        for sums in [SumMethod::Scaled, SumMethod::Tables] {
            let (grid, kernel) = hybrid_case(bpd);
            group.bench_with_input(BenchmarkId::new(sums.name(), bpd), &bpd, |b, _| {
                b.iter(|| {
                    Sectional::with_sums(grid.clone(), kernel.clone(), Scheme::Galerkin, sums)
                        .unwrap()
                        .n_pairs()
                })
            });
        }
    }
    group.finish();
}

/// A fully discrete diffsed system on masses 1..=n with an exponential
/// distribution (the shape of a late-time tail, decaying over n/8).
fn discrete_system(n: usize, sums: SumMethod) -> (Sectional, Vec<f64>) {
    let spec = GridSpec {
        exact_below: n as u64,
        bins_per_decade: 20,
        max_mass: Some(n as f64),
    };
    let grid = MassGrid::new(spec, n as f64).unwrap();
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    let sys = Sectional::with_sums(grid, kernel, Scheme::Galerkin, sums).unwrap();
    let mut u = vec![0.0; sys.dim()];
    for m in 1..=n {
        u[2 * (m - 1)] = (-8.0 * m as f64 / n as f64).exp() / n as f64;
    }
    (sys, u)
}

/// One fully discrete right-hand side, N = 512 … 65 536 masses; throughput
/// in mass pairs of the gains (N²/4).
fn discrete_rhs(c: &mut Criterion) {
    let mut group = c.benchmark_group("discrete_rhs");
    for n in [512usize, 2048, 8192, 16384, 65536] {
        let mut sums = vec![SumMethod::Fft];
        if n <= 2048 {
            sums.push(SumMethod::Direct);
        }
        for s in sums {
            let (sys, u) = discrete_system(n, s);
            let mut du = vec![0.0; sys.dim()];
            group.throughput(Throughput::Elements(sys.mass_pairs() as u64));
            group.bench_with_input(BenchmarkId::new(s.name(), n), &n, |b, _| {
                b.iter(|| sys.rhs(black_box(&u), &mut du))
            });
        }
    }
    group.finish();
}

/// A fully discrete run: diffsed α = 0.55 from rods on masses 1..=n
/// (dopri54, fft sums); returns the right-hand sides it took.
fn discrete_run(n: u64, outputs: &Outputs, opt: &SolverOptions) -> usize {
    let spec = GridSpec {
        exact_below: n,
        bins_per_decade: 20,
        max_mass: Some(n as f64),
    };
    let kern: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(0.55, None).unwrap());
    solve_from_init(
        &Problem {
            spec,
            kernel: kern,
            scheme: Scheme::Galerkin,
            init: Init::Rods,
            n0: 1.0,
        },
        outputs,
        opt,
        |_, _| {},
    )
    .unwrap()
    .stats
    .rhs_evals
}

/// The fully discrete runs: 2048 masses to t = 5 at rtol 1e-8, and
/// (with SMOLSED_BENCH_LARGE set: about a minute a run, ten samples)
/// 16 384 masses to s = 1000 at the default tolerances.
fn discrete_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("discrete_runs");
    group.sample_size(10);
    let mut opt = SolverOptions::defaults(1.0);
    opt.rtol = 1e-8;
    let times = Outputs::Times(vec![1.0, 2.0, 3.0, 4.0, 5.0]);
    group.bench_function("diffsed_2048_to_t5_rtol1e-8", |b| {
        b.iter(|| discrete_run(2048, &times, &opt))
    });
    if std::env::var_os("SMOLSED_BENCH_LARGE").is_some() {
        let paper = Outputs::SValues(vec![20.0, 50.0, 150.0, 400.0, 1000.0]);
        let defaults = SolverOptions::defaults(1.0);
        group.bench_function("diffsed_16384_to_s1000", |b| {
            b.iter(|| discrete_run(16384, &paper, &defaults))
        });
    }
    group.finish();
}

fn run_case(
    kernel: BuiltinKernel,
    init: Init,
    outputs: &Outputs,
    method: Method,
    sums: SumMethod,
) -> f64 {
    run_kernel(Arc::new(kernel), init, outputs, method, sums)
}

fn run_kernel(
    kern: Arc<dyn Kernel>,
    init: Init,
    outputs: &Outputs,
    method: Method,
    sums: SumMethod,
) -> f64 {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 20,
        max_mass: None,
    };
    let mut opt = SolverOptions::defaults(1.0);
    opt.method = method;
    opt.sums = sums;
    let sol = solve_from_init(
        &Problem {
            spec,
            kernel: kern,
            scheme: Scheme::Galerkin,
            init,
            n0: 1.0,
        },
        outputs,
        &opt,
        |_, _| {},
    )
    .unwrap();
    sol.snapshots.last().unwrap().t
}

fn whole_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("runs");
    group.sample_size(10);
    let sum = Outputs::SValues(vec![1e4]);
    let paper = Outputs::SValues(vec![20.0, 50.0, 150.0, 400.0, 1000.0]);
    let diffsed = BuiltinKernel::diffsed(0.55, None).unwrap();
    for method in [Method::Dopri54, Method::Rodas4] {
        // the scaled tables (auto), and the full pair tables beside them
        for sums in [SumMethod::Auto, SumMethod::Tables] {
            let tag = match sums {
                SumMethod::Auto => String::new(),
                other => format!("/{}", other.name()),
            };
            group.bench_function(format!("sum_to_s1e4_B20/{}{tag}", method.name()), |b| {
                b.iter(|| run_case(BuiltinKernel::Sum, Init::Monodisperse, &sum, method, sums))
            });
            group.bench_function(format!("default_paper_run/{}{tag}", method.name()), |b| {
                b.iter(|| run_case(diffsed, Init::Rods, &paper, method, sums))
            });
        }
    }
    // the crossover kernel (not homogeneous: the general pair tables), the
    // cirrus guide's rosettes (X₁ = 40.3, Böhm's curve, d_f = 2), from rods
    // to the default s-values
    let crossover: Arc<dyn Kernel> = Arc::new(
        CrossoverKernel::new(FallSpeed::crossover(40.3, DragCurve::Boehm).unwrap(), 2.0).unwrap(),
    );
    group.bench_function("crossover_default_run/dopri54", |b| {
        b.iter(|| {
            run_kernel(
                crossover.clone(),
                Init::Rods,
                &paper,
                Method::Dopri54,
                SumMethod::Auto,
            )
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    rhs_and_jacobian,
    hybrid_rhs,
    whole_runs,
    discrete_rhs,
    discrete_runs
);
criterion_main!(benches);
