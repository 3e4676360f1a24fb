//! The fits against the exact scaling functions (ARCHITECTURE.md): constant
//! kernel φ → 4 e^{−2x} (τ = 0, θ = 0, δ = 2); sum kernel
//! φ → x^{−3/2} e^{−x/2}/√(2π) (τ = θ = 3/2, δ = ½), from the exact
//! distributions at s = 10⁴ binned on a hybrid grid.

use smolsed_analysis::*;

/// Integer bins 1..16, then 20 geometric bins per decade up to `top`.
fn edges(top: f64) -> Vec<f64> {
    let mut e: Vec<f64> = (0..=16).map(|k| k as f64 + 0.5).collect();
    let mut i = 1;
    while *e.last().unwrap() < top {
        e.push(16.5 * 10f64.powf(i as f64 / 20.0));
        i += 1;
    }
    e
}

/// Bins `n(k)` (k = 1, 2, …) with each integer mass spread over [k − ½, k + ½].
fn binned(n: impl Fn(usize) -> f64, top: f64) -> Distribution {
    let e = edges(top);
    let mut count = vec![0.0; e.len() - 1];
    let mut mass = vec![0.0; e.len() - 1];
    let mut b = 0;
    for k in 1..(top as usize) {
        let nk = n(k);
        let (lo, hi) = (k as f64 - 0.5, k as f64 + 0.5);
        while b + 1 < count.len() && lo >= e[b + 1] {
            b += 1;
        }
        let mut c = b;
        while c < count.len() && e[c] < hi {
            let f = hi.min(e[c + 1]) - lo.max(e[c]);
            if f > 0.0 {
                count[c] += nk * f;
                mass[c] += nk * f * k as f64;
            }
            c += 1;
        }
    }
    let bins = (0..count.len())
        .map(|c| BinCount {
            lo: e[c],
            hi: e[c + 1],
            m: if count[c] > 0.0 {
                mass[c] / count[c]
            } else {
                0.5 * (e[c] + e[c + 1])
            },
            count: count[c],
        })
        .collect();
    Distribution { t: 0.0, bins }
}

fn check(d: &Distribution, tau: f64, theta: f64, delta: f64, tail: Window) {
    let s = d.s().unwrap();
    let pts = d.scaling(s, d.moment(1.0));
    let t = fit_tau(
        &pts,
        Window {
            lo: 3.0 / s,
            hi: 1e-2,
        },
    )
    .unwrap();
    assert!((t.tau - tau).abs() < 0.02, "tau {} vs {tau}", t.tau);
    let f = fit_tail(&pts, tail).unwrap();
    assert!(
        (f.theta - theta).abs() < 0.02,
        "theta {} vs {theta}",
        f.theta
    );
    assert!(
        (f.delta - delta).abs() < 0.02,
        "delta {} vs {delta}",
        f.delta
    );
    assert_eq!(
        small_x_shape(
            &pts,
            Window {
                lo: 3.0 / s,
                hi: 0.1
            }
        )
        .unwrap(),
        SmallXShape::PowerLaw
    );
}

#[test]
fn constant_kernel_scaling_function() {
    // s = 1 + t for n0 = 1
    let t: f64 = 1e4 - 1.0;
    let tt = t / 2.0;
    let lnr = tt.ln() - (1.0 + tt).ln();
    let d = binned(
        |k| ((k as f64 - 1.0) * lnr - 2.0 * (1.0 + tt).ln()).exp(),
        2e5,
    );
    check(&d, 0.0, 0.0, 2.0, Window { lo: 1.0, hi: 8.0 });
}

#[test]
fn sum_kernel_scaling_function() {
    // s = e^{2t}
    let t = 1e4f64.ln() / 2.0;
    let tt = 1.0 - (-t).exp();
    // ln k!
    let mut lnf = vec![0.0f64; 600_001];
    for k in 1..lnf.len() {
        lnf[k] = lnf[k - 1] + (k as f64).ln();
    }
    let d = binned(
        |k| {
            let kf = k as f64;
            ((1.0 - tt).ln() + (kf - 1.0) * (kf * tt).ln() - kf * tt - lnf[k]).exp()
        },
        6e5,
    );
    check(&d, 1.5, 1.5, 0.5, Window { lo: 2.0, hi: 12.0 });
}

/// The appendix collapse: the sum kernel's exact distributions at s = 10⁴
/// and 10⁵, converted to linear size with d_f = 2, lie on one curve (up to
/// the finite-s correction of M(2), of relative order s^{−1/2} here).
#[test]
fn linear_size_distributions_collapse() {
    let mut lnf = vec![0.0f64; 6_000_001];
    for k in 1..lnf.len() {
        lnf[k] = lnf[k - 1] + (k as f64).ln();
    }
    let curve = |s: f64| {
        let t = s.ln() / 2.0;
        let tt = 1.0 - (-t).exp();
        let d = binned(
            |k| {
                let kf = k as f64;
                ((1.0 - tt).ln() + (kf - 1.0) * (kf * tt).ln() - kf * tt - lnf[k]).exp()
            },
            60.0 * s,
        );
        linear_size_collapse(&d, 2.0).points
    };
    let (a, b) = (curve(1e4), curve(1e5));
    // compare ln ψ at the points of the coarser curve with y in [0.3, 2]
    let mut worst: f64 = 0.0;
    for &(y, v) in a.iter().filter(|p| p.0 > 0.3 && p.0 < 2.0) {
        let k = b.partition_point(|p| p.0 < y);
        let (p, q) = (b[k - 1], b[k]);
        let lv = p.1.ln() + (q.1.ln() - p.1.ln()) * (y.ln() - p.0.ln()) / (q.0.ln() - p.0.ln());
        worst = worst.max((v.ln() - lv).abs());
    }
    assert!(worst < 0.015, "collapse off by {worst} in ln ψ");
}
