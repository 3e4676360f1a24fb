//! Shared test models: analytic problems returning `(problem, exact solution)`
//! (ARCHITECTURE.md, "Conventions"). Exact solutions from monodisperse data of total number n0,
//! evaluated in log space (ARCHITECTURE.md, "Exact solutions").
#![allow(dead_code)]

use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel};
use smolsed_ode::{
    Init, Method, Outputs, Problem, Scheme, Solution, SolverOptions, solve_from_init,
};
use std::sync::Arc;

/// ln k! for k = 0..=n.
pub fn ln_factorials(n: usize) -> Vec<f64> {
    let mut v = vec![0.0; n + 1];
    for k in 1..=n {
        v[k] = v[k - 1] + (k as f64).ln();
    }
    v
}

/// An analytic model: the kernel and its exact solution.
#[derive(Debug, Clone, Copy)]
pub enum Exact {
    Constant,
    Sum,
    Product,
}

impl Exact {
    pub fn kernel(&self) -> BuiltinKernel {
        match self {
            Exact::Constant => BuiltinKernel::Constant,
            Exact::Sum => BuiltinKernel::Sum,
            Exact::Product => BuiltinKernel::Product,
        }
    }

    /// n_k(t) for the monodisperse start with total number n0.
    pub fn density(&self, k: usize, t: f64, n0: f64, lnf: &[f64]) -> f64 {
        let kf = k as f64;
        match self {
            Exact::Constant => {
                let tt = n0 * t / 2.0;
                (n0.ln() + (kf - 1.0) * tt.ln() - (kf + 1.0) * (1.0 + tt).ln()).exp()
            }
            Exact::Sum => {
                let tt = 1.0 - (-n0 * t).exp();
                (n0.ln() + (1.0 - tt).ln() + (kf - 1.0) * (kf * tt).ln() - kf * tt - lnf[k]).exp()
            }
            Exact::Product => {
                let tau = n0 * t;
                (n0.ln() + (kf - 2.0) * kf.ln() + (kf - 1.0) * tau.ln() - kf * tau - lnf[k]).exp()
            }
        }
    }

    /// (M0, M2) at time t.
    pub fn moments(&self, t: f64, n0: f64) -> (f64, f64) {
        match self {
            Exact::Constant => (n0 / (1.0 + n0 * t / 2.0), n0 + n0 * n0 * t),
            Exact::Sum => (n0 * (-n0 * t).exp(), n0 * (2.0 * n0 * t).exp()),
            Exact::Product => (n0 - n0 * n0 * t / 2.0, n0 / (1.0 - n0 * t)),
        }
    }
}

/// A method with its relative and absolute tolerances.
#[derive(Debug, Clone, Copy)]
pub struct Solver(pub Method, pub f64, pub f64);

/// Runs `kernel` from `init` on a grid (K, B, cap) with the given method.
pub fn run(
    kernel: BuiltinKernel,
    spec: GridSpec,
    init: Init,
    n0: f64,
    outputs: Outputs,
    Solver(method, rtol, atol): Solver,
) -> Solution {
    let kern: Arc<dyn Kernel> = Arc::new(kernel);
    let mut opt = SolverOptions::defaults(n0);
    opt.method = method;
    opt.rtol = rtol;
    opt.atol = atol;
    solve_from_init(
        &Problem {
            spec,
            kernel: kern,
            scheme: Scheme::Galerkin,
            init,
            n0,
        },
        &outputs,
        &opt,
        |_, _| {},
    )
    .unwrap()
}

/// Relative error of the moments (M0, M2) of every snapshot against `exact`.
pub fn moment_errors(sol: &Solution, exact: Exact, n0: f64) -> Vec<(f64, f64, f64)> {
    sol.snapshots
        .iter()
        .map(|snap| {
            let u = sol.state_on_final_grid(snap);
            let m = sol.system.moments012(&u);
            let (m0, m2) = exact.moments(snap.t, n0);
            (snap.t, m[0] / m0 - 1.0, m[2] / m2 - 1.0)
        })
        .collect()
}
