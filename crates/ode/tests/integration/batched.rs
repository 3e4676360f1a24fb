//! A kernel that prefers batches (a Python callable, say) gets the same
//! tables, hence the same solution bit for bit, as the kernel evaluated
//! point by point, with one batch per table build and no single calls.

use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, Outputs};
use smolsed_ode::{Init, Method, Problem, Scheme, Solution, SolverOptions, solve_from_init};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A built-in kernel that says it prefers batches and counts its calls.
#[derive(Debug)]
struct Counted {
    kernel: BuiltinKernel,
    batched: bool,
    single: AtomicUsize,
    batches: AtomicUsize,
}

impl Kernel for Counted {
    fn rate(&self, x: f64, y: f64) -> f64 {
        self.single.fetch_add(1, Ordering::Relaxed);
        self.kernel.rate(x, y)
    }
    fn rates(&self, x: &[f64], y: &[f64], out: &mut [f64]) {
        self.batches.fetch_add(1, Ordering::Relaxed);
        for k in 0..x.len() {
            out[k] = self.kernel.rate(x[k], y[k]);
        }
    }
    fn batched(&self) -> bool {
        self.batched
    }
    fn name(&self) -> &str {
        "counted"
    }
}

/// The run with the default options, the implicit method for the
/// fixed-pivot scheme (the explicit one is refused on a growing grid).
fn solve(kernel: Arc<Counted>, scheme: Scheme, init: Init, outputs: Outputs) -> Solution {
    let mut options = SolverOptions::defaults(1.0);
    if scheme == Scheme::FixedPivot {
        options.method = Method::Rodas4;
    }
    solve_from_init(
        &Problem {
            spec: GridSpec {
                exact_below: 16,
                bins_per_decade: 20,
                max_mass: None,
            },
            kernel,
            scheme,
            init,
            n0: 1.0,
        },
        &outputs,
        &options,
        |_, _| {},
    )
    .unwrap()
}

#[test]
fn batched_tables_give_the_direct_solution_bit_for_bit() {
    let cases = [
        (
            BuiltinKernel::diffsed(0.55, None).unwrap(),
            Scheme::Galerkin,
            Init::Rods,
            Outputs::SValues(vec![20.0, 150.0]),
        ),
        (
            BuiltinKernel::Sum,
            Scheme::FixedPivot,
            Init::Monodisperse,
            Outputs::Times(vec![0.5, 2.0]),
        ),
    ];
    for (kernel, scheme, init, outputs) in cases {
        let make = |batched| {
            Arc::new(Counted {
                kernel,
                batched,
                single: AtomicUsize::new(0),
                batches: AtomicUsize::new(0),
            })
        };
        let (direct, batched) = (make(false), make(true));
        let a = solve(direct.clone(), scheme, init.clone(), outputs.clone());
        let b = solve(batched.clone(), scheme, init, outputs.clone());
        assert!(
            a.stats.grid_growths > 0,
            "the case must exercise grid growth"
        );
        assert_eq!(a.snapshots.len(), b.snapshots.len());
        for (x, y) in a.snapshots.iter().zip(&b.snapshots) {
            assert_eq!(x.t.to_bits(), y.t.to_bits());
            assert_eq!(x.state.len(), y.state.len());
            for (u, v) in x.state.iter().zip(&y.state) {
                assert_eq!(u.to_bits(), v.to_bits(), "{kernel:?}");
            }
        }
        // every build of the batched kernel is one call, and no point is
        // asked for singly
        assert_eq!(batched.single.load(Ordering::Relaxed), 0);
        assert_eq!(
            batched.batches.load(Ordering::Relaxed),
            b.stats.grid_growths + 1
        );
        assert_eq!(direct.batches.load(Ordering::Relaxed), 0);
    }
}
