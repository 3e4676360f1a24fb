//! The fft gains' rounding against the pairwise sum, bin by bin.
//!
//! ```text
//! cargo run --release -p smolsed-ode --example fft_error -- RUN/distribution.csv T [ALPHA]
//! ```
//!
//! reads the counts at time `T` of a fully discrete run (its masses
//! `1..=N`), evaluates the fft gains before any direct fallback, and
//! compares each with the gain summed pair by pair from the kernel's `rate`
//! (every term positive, compensated summation: its own rounding is a few
//! ε). Prints, over the bins with a positive gain, the largest measured
//! relative error, the largest ratio of the measured error to the
//! a-priori bound and to the rms estimate, and how many bins each would
//! send to the direct sum at a threshold of 1e-11. Without a file it does
//! the same for synthetic profiles on 2048 masses.

use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid};
use smolsed_ode::{Scheme, Sectional, SumMethod};
use std::sync::Arc;

/// Neumaier-compensated sum of the pairs `i ≤ j`, `i + j = k`.
fn reference(kernel: &dyn Kernel, nn: &[f64]) -> Vec<f64> {
    let n = nn.len() - 1;
    let mut g = vec![0.0; n + 1];
    for (k, gk) in g.iter_mut().enumerate().skip(2) {
        let (mut s, mut c) = (0.0f64, 0.0f64);
        for i in 1..=k / 2 {
            let j = k - i;
            let w = if i == j { 0.5 } else { 1.0 };
            let x = w * kernel.rate(i as f64, j as f64) * nn[i] * nn[j];
            let t = s + x;
            c += if s.abs() >= x.abs() {
                (s - t) + x
            } else {
                (x - t) + s
            };
            s = t;
        }
        *gk = s + c;
    }
    g
}

fn report(name: &str, kernel: Arc<dyn Kernel>, nn: &[f64]) {
    let n = nn.len() - 1;
    let spec = GridSpec {
        exact_below: n as u64,
        bins_per_decade: 20,
        max_mass: Some(n as f64),
    };
    let grid = MassGrid::new(spec, n as f64).unwrap();
    let sys = Sectional::with_sums(grid, kernel.clone(), Scheme::Galerkin, SumMethod::Fft).unwrap();
    let mut u = vec![0.0; sys.dim()];
    for m in 1..=n {
        u[2 * (m - 1)] = nn[m];
    }
    let d = sys.fft_gain_diagnostic(&u).unwrap();
    let (fft, apriori, rms, last, passes) = (&d.first, &d.bound, &d.rms, &d.gains, &d.passes);
    let want = reference(kernel.as_ref(), nn);
    let (mut worst, mut worst_k, mut r_apriori, mut r_rms) = (0.0f64, 0, 0.0f64, 0.0f64);
    let (mut fb_apriori, mut bins) = (0, 0);
    let mut fb_rms = [0usize; 4];
    let mut r_rms_kept = [0.0f64; 4];
    let mut worst_over_1e30 = 0.0f64;
    for k in 2..=n {
        if want[k] <= 0.0 {
            continue;
        }
        bins += 1;
        let e = (fft[k] - want[k]).abs();
        let rel = e / want[k];
        if rel > worst {
            worst = rel;
            worst_k = k;
        }
        if nn[k] > 1e-30 {
            worst_over_1e30 = worst_over_1e30.max(rel);
        }
        if apriori[k] > 0.0 {
            r_apriori = r_apriori.max(e / apriori[k]);
        }
        if rms[k] > 0.0 {
            r_rms = r_rms.max(e / rms[k]);
        }
        fb_apriori += usize::from(apriori[k] > 1e-11 * want[k]);
        for (i, margin) in [1.0, 10.0, 100.0, 1000.0].into_iter().enumerate() {
            if margin * rms[k] > 1e-11 * want[k] {
                fb_rms[i] += 1;
            } else {
                r_rms_kept[i] = r_rms_kept[i].max(rel);
            }
        }
    }
    let (mut worst_final, mut at, mut normal) = (0.0f64, 0, 0.0f64);
    for k in 2..=n {
        if want[k] > 0.0 {
            let e = (last[k] - want[k]).abs() / want[k];
            if e > worst_final {
                (worst_final, at) = (e, k);
            }
            if want[k] * d.accuracy.0 >= d.accuracy.1 * d.loss[k] {
                normal = normal.max(e);
            }
        }
    }
    println!(
        "  final gains: worst relative error {worst_final:.2e} at k = {at} (g = {:.1e}), {normal:.2e} where g is above the floor (FFT_NUMBER_FLOOR · M0 · L_k); bins failing the estimate before refinement pass 1, 2, …, then summed directly: {passes:?}",
        want[at]
    );
    let smallest = want[2..]
        .iter()
        .copied()
        .filter(|&g| g > 0.0)
        .fold(f64::INFINITY, f64::min);
    println!(
        "{name}: N = {n}, {bins} bins with g > 0 (smallest {smallest:.1e}); worst relative error {worst:.2e} at k = {worst_k} ({worst_over_1e30:.2e} where n_k > 1e-30); max error/a-priori {r_apriori:.2e}, max error/rms {r_rms:.2e}; bins over 1e-11: a-priori {fb_apriori}, rms × 1, 10, 100, 1000: {fb_rms:?} (worst kept relative error {:.1e} {:.1e} {:.1e} {:.1e})",
        r_rms_kept[0], r_rms_kept[1], r_rms_kept[2], r_rms_kept[3]
    );
}

/// A named state `n(m)`.
type Profile = (&'static str, Box<dyn Fn(f64) -> f64>);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let alpha: f64 = args.get(3).map_or(0.55, |a| a.parse().unwrap());
    let kernel: Arc<dyn Kernel> = Arc::new(BuiltinKernel::diffsed(alpha, None).unwrap());
    if args.len() >= 3 {
        let t: f64 = args[2].parse().unwrap();
        let text = std::fs::read_to_string(&args[1]).unwrap();
        let mut counts = Vec::new();
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let tt: f64 = f[0].parse().unwrap();
            if (tt - t).abs() <= 1e-9 * t.abs().max(1.0) {
                counts.push(f[5].parse::<f64>().unwrap().max(0.0));
            }
        }
        let mut nn = vec![0.0];
        nn.extend(counts);
        report(&format!("{} t = {t}", args[1]), kernel, &nn);
        return;
    }
    let n = 2048usize;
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
    for (name, f) in profiles {
        let nn: Vec<f64> = (0..=n)
            .map(|m| if m == 0 { 0.0 } else { f(m as f64) })
            .collect();
        report(name, kernel.clone(), &nn);
    }
}
