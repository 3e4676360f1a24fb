//! Benchmarks: one right-hand side and one Jacobian as a function of the
//! number of bins, the sum kernel to s = 10⁴, and the default paper run.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid};
use smolsed_ode::{Init, Method, Outputs, Scheme, Sectional, SolverOptions, solve_from_init};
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

fn run_case(kernel: BuiltinKernel, init: Init, outputs: &Outputs, method: Method) -> f64 {
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 20,
        max_mass: None,
    };
    let kern: Arc<dyn Kernel> = Arc::new(kernel);
    let mut opt = SolverOptions::defaults(1.0);
    opt.method = method;
    let sol = solve_from_init(
        spec,
        kern,
        Scheme::Galerkin,
        init,
        1.0,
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
        group.bench_function(format!("sum_to_s1e4_B20/{}", method.name()), |b| {
            b.iter(|| run_case(BuiltinKernel::Sum, Init::Monodisperse, &sum, method))
        });
        group.bench_function(format!("default_paper_run/{}", method.name()), |b| {
            b.iter(|| run_case(diffsed, Init::Rods, &paper, method))
        });
    }
    group.finish();
}

criterion_group!(benches, rhs_and_jacobian, whole_runs);
criterion_main!(benches);
