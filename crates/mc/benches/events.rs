//! Coagulation events per second as a function of N, sum and diffsed
//! kernels, one core: each iteration runs one system until s = 100.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::SeedableRng;
use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid, Outputs};
use smolsed_mc::Process;
use std::sync::Arc;

fn events(c: &mut Criterion) {
    let mut group = c.benchmark_group("mc_events");
    group.sample_size(10);
    let cases: [(&str, BuiltinKernel, &[u64]); 2] = [
        ("sum", BuiltinKernel::Sum, &[1]),
        (
            "diffsed",
            BuiltinKernel::diffsed(0.55, None).unwrap(),
            &[1, 2],
        ),
    ];
    for (name, kernel, init) in cases {
        let k: Arc<dyn Kernel> = Arc::new(kernel);
        for n in [10_000usize, 100_000, 1_000_000] {
            let masses: Vec<u64> = (0..n).map(|i| init[i % init.len()]).collect();
            let grid = MassGrid::new(
                GridSpec {
                    exact_below: 16,
                    bins_per_decade: 20,
                    max_mass: None,
                },
                2.0 * n as f64,
            )
            .unwrap();
            // events to s = 100 are close to N(1 − 1/…): count them once
            let rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
            let mut probe = Process::new(k.clone(), &masses, n as f64, rng.clone());
            probe
                .run(&Outputs::SValues(vec![100.0]), &grid, 2, |_| {})
                .unwrap();
            group.throughput(Throughput::Elements(probe.counters().events));
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    let mut p = Process::new(k.clone(), &masses, n as f64, rng.clone());
                    p.run(&Outputs::SValues(vec![100.0]), &grid, 2, |_| {})
                        .unwrap();
                    p.counters().events
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, events);
criterion_main!(benches);
