use smolsed_kernel::*;
use smolsed_ode::*;
use std::sync::Arc;

fn run(
    kernel: BuiltinKernel,
    k: u64,
    b: u64,
    init: Init,
    out: Outputs,
    method: Method,
    scheme: Scheme,
) -> Solution {
    let grid = MassGrid::new(
        GridSpec {
            exact_below: k,
            bins_per_decade: b,
            max_mass: None,
        },
        100.0 * (k as f64 + 0.5),
    )
    .unwrap();
    let kern: Arc<dyn Kernel> = Arc::new(kernel);
    let sys = Sectional::new(grid.clone(), kern.clone(), scheme);
    let u0 = initial_state(&sys, init, 1.0);
    let mut opt = SolverOptions::defaults(1.0);
    opt.method = method;
    solve(grid, kern, scheme, u0, &out, &opt, |_, _| {}).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let b: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(20);
    let scheme = if args.get(2).map(|s| s == "fp").unwrap_or(false) {
        Scheme::FixedPivot
    } else {
        Scheme::Galerkin
    };
    // sum kernel to s = 1e4
    for method in [Method::Rodas4] {
        let sol = run(
            BuiltinKernel::Sum,
            16,
            b,
            Init::Monodisperse,
            Outputs::SValues(vec![1e2, 1e4]),
            method,
            scheme,
        );
        for snap in &sol.snapshots {
            let u = sol.state_on_final_grid(snap);
            let m = sol.system.moments012(&u);
            let t = snap.t;
            let m2 = (2.0 * t).exp();
            let m0 = (-t).exp();
            println!(
                "sum {:?} t={t:.6} s={:.4} M0 err {:.2e} M2 err {:.3e} M1 {:.3e} bins {}",
                method,
                m[2] / m[1],
                m[0] / m0 - 1.0,
                m[2] / m2 - 1.0,
                m[1] - 1.0,
                snap.n_bins
            );
        }
        println!("{:?} {:?}", sol.stats, sol.max_mass_drift);
        let sol = run(
            BuiltinKernel::Constant,
            16,
            b,
            Init::Monodisperse,
            Outputs::Times(vec![198.0]),
            method,
            scheme,
        );
        for snap in &sol.snapshots {
            let u = sol.state_on_final_grid(snap);
            let m = sol.system.moments012(&u);
            let t = snap.t;
            println!(
                "const t={t} M0 err {:.2e} M2 err {:.3e}",
                m[0] * (1.0 + t / 2.0) - 1.0,
                m[2] / (1.0 + t) - 1.0
            );
        }
        println!("{:?}", sol.stats);
        let sol = run(
            BuiltinKernel::Product,
            16,
            b,
            Init::Monodisperse,
            Outputs::Times(vec![0.8]),
            method,
            scheme,
        );
        for snap in &sol.snapshots {
            let u = sol.state_on_final_grid(snap);
            let m = sol.system.moments012(&u);
            let t = snap.t;
            println!(
                "prod t={t} M0 err {:.2e} M2 err {:.3e}",
                m[0] / (1.0 - t / 2.0) - 1.0,
                m[2] * (1.0 - t) - 1.0
            );
        }
        println!("{:?}", sol.stats);
        let k = BuiltinKernel::diffsed(0.55, None).unwrap();
        let sol = run(
            k,
            16,
            b,
            Init::Rods,
            Outputs::SValues(vec![1e2, 1e3, 1e4]),
            method,
            scheme,
        );
        for snap in &sol.snapshots {
            let u = sol.state_on_final_grid(snap);
            let m = sol.system.moments012(&u);
            println!(
                "diffsed t={:.5} s={:.3} M0={:.6e}",
                snap.t,
                m[2] / m[1],
                m[0]
            );
        }
        println!("{:?}", sol.stats);
    }
}
