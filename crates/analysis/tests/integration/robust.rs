//! The window-robust estimators against constructed inputs whose answers
//! are known by hand: τ of an exact power law with and without a comb at
//! its smallest masses, the paper's pooled fit, the d_f window at the
//! large-mass end of a dimension that crosses over, its shift error, the
//! run-bootstrap error of the local d_f against the scatter of
//! independent data sets, and the largest cluster's share.

use crate::common::Rng;
use smolsed_analysis::{
    ClusterRecord, DF_MIN_BIN_CLUSTERS, DF_WINDOW_BINS, ScalingPoint, Window, asymptotic_df_window,
    bin_by_mass, fit_df_asymptotic, fit_tau_pooled, largest_fraction, local_df, local_df_bootstrap,
    tau_sensitivity,
};

/// φ = A x^{−τ} at the integer masses 1 … 400 of s = 400 (unit bins).
fn power_law(tau: f64, amplitude: f64) -> Vec<ScalingPoint> {
    let s = 400.0;
    (1..=400)
        .map(|m| {
            let x = m as f64 / s;
            ScalingPoint {
                x,
                phi: amplitude * x.powf(-tau),
                x_lo: (m as f64 - 0.5) / s,
                dx: 1.0 / s,
            }
        })
        .collect()
}

#[test]
fn an_exact_power_law_has_no_window_error() {
    let pts = power_law(1.6, 3.0);
    let w = Window {
        lo: 6.0 / 400.0,
        hi: 60.0 / 400.0,
    };
    let (fit, sens) = tau_sensitivity(&pts, w).unwrap();
    assert!((fit.tau - 1.6).abs() < 1e-12, "{}", fit.tau);
    // 3 × 3 windows, every one inside the data
    assert_eq!(sens.family.len(), 9);
    for f in &sens.family {
        assert!((f.tau - 1.6).abs() < 1e-12, "{f:?}");
    }
    assert!(sens.sys < 1e-12 && sens.max_bin_shift < 1e-12, "{sens:?}");
}

/// A comb at masses 4 and 5 (×0.5, ×1.5, as the 1 : 2 start leaves): a
/// window that holds them is moved, and the single-bin test names the
/// bin; the family measures the move.
#[test]
fn one_bin_of_a_comb_is_found_and_measured() {
    let mut pts = power_law(1.6, 1.0);
    pts[3].phi *= 0.5; // m = 4
    pts[4].phi *= 1.5; // m = 5
    let s = 400.0;
    let w = Window {
        lo: 3.0 / s,
        hi: 30.0 / s,
    };
    let (fit, sens) = tau_sensitivity(&pts, w).unwrap();
    assert!(
        (fit.tau - 1.6).abs() > 0.02,
        "the comb moves τ: {}",
        fit.tau
    );
    // leaving out m = 4 moves τ most (its log-deviation ln 2 beats ln 1.5,
    // and it lies closer to the window's end than m = 5)
    assert!((sens.max_bin_x - 4.0 / s).abs() < 1e-12, "{sens:?}");
    // the family's windows starting at 2 × 3 = 6 leave the comb out and
    // give the true τ, so the family's error covers the whole shift of the
    // base window (those starting at 3√2 ≈ 4.2 keep only the excess at 5
    // and move τ further: sys is larger still)
    let shift = (fit.tau - 1.6).abs();
    let clean = sens
        .family
        .iter()
        .filter(|f| (f.window.lo - 6.0 / s).abs() < 1e-12)
        .count();
    assert_eq!(clean, 3);
    for f in sens.family.iter().filter(|f| f.window.lo > 5.5 / s) {
        assert!((f.tau - 1.6).abs() < 1e-12, "{f:?}");
    }
    assert!(
        sens.sys >= shift - 1e-12,
        "sys {} against shift {shift}",
        sens.sys
    );
    // the default window of the analysis (from m = 6) is clean
    let clean = Window {
        lo: 6.0 / s,
        hi: 60.0 / s,
    };
    let (fit, _) = tau_sensitivity(&pts, clean).unwrap();
    assert!((fit.tau - 1.6).abs() < 1e-12);
}

#[test]
fn the_pooled_fit_goes_through_every_curve() {
    // two outputs of the same law, the second with an amplitude e^{0.1}:
    // one line through both has slope −τ exactly when both have the same
    // x range (the offsets cancel in the centred sums)
    let a = power_law(1.5, 1.0);
    let b = power_law(1.5, 0.1f64.exp());
    let w = Window { lo: 0.0, hi: 0.05 };
    let fit = fit_tau_pooled(&[&a, &b], w).unwrap();
    assert_eq!(fit.n, 40);
    assert!((fit.tau - 1.5).abs() < 1e-12, "{}", fit.tau);
    // with nothing in the window the fit is refused, not NaN
    assert!(fit_tau_pooled(&[&a], Window { lo: 0.0, hi: 1e-3 }).is_err());
}

/// Clusters of a run per factor-√2 in mass from 4 to 2¹⁴, 160 each, with
/// R_g = m^{1/3} below m = 64 and m^{1/2} (times the continuity factor)
/// above: d_f = 3 crossing over to 2. Deterministic, no noise but a
/// per-record jitter of ±1% on R_g so that every bin has an error.
fn crossover(runs: usize) -> Vec<ClusterRecord> {
    let mut out = Vec::new();
    for run in 0..runs {
        for k in 0..=48 {
            let m = 4.0 * 2f64.powf(k as f64 / 4.0);
            for j in 0..160 {
                let jitter = 1.0 + 0.01 * ((j as f64 * 0.7 + run as f64 * 1.3).sin());
                let rg = if m < 64.0 {
                    m.powf(1.0 / 3.0)
                } else {
                    64f64.powf(1.0 / 3.0) * (m / 64.0).sqrt()
                };
                out.push(ClusterRecord {
                    run,
                    mass: m,
                    rg: rg * jitter,
                });
            }
        }
    }
    out
}

#[test]
fn the_d_f_window_sits_at_the_large_mass_end() {
    let recs = crossover(4);
    let bins = bin_by_mass(&recs, 2.0);
    let local = local_df(&bins);
    let (lo, hi) = asymptotic_df_window(&bins, &local).unwrap();
    let inside: Vec<f64> = bins
        .iter()
        .map(|b| b.ln_m.exp())
        .filter(|&m| m >= lo && m <= hi)
        .collect();
    assert_eq!(inside.len(), DF_WINDOW_BINS);
    // the top bin is the largest that holds DF_MIN_BIN_CLUSTERS clusters
    // (the very last, m = 2¹⁴ alone, holds 640)
    let full: Vec<f64> = bins
        .iter()
        .filter(|b| b.n >= DF_MIN_BIN_CLUSTERS)
        .map(|b| b.ln_m.exp())
        .collect();
    assert!(bins.last().unwrap().n < DF_MIN_BIN_CLUSTERS);
    assert_eq!(inside.last(), full.last());
    let (asym, _) = fit_df_asymptotic(&recs, None, 50).unwrap();
    // above m = 64 R_g ∝ m^{1/2} exactly (up to the ±1% jitter)
    assert!((asym.fit.df - 2.0).abs() < 0.01, "{asym:?}");
    assert!(asym.sys < 0.01, "{asym:?}");
    // the window [10, m_max/10] straddles the crossover and
    // says otherwise: the shift error exposes such a window
    let (wide, _) = fit_df_asymptotic(&recs, Some((10.0, 2000.0)), 50).unwrap();
    assert!(wide.fit.df > 2.15, "{wide:?}");
    let (low, _) = fit_df_asymptotic(&recs, Some((20.0, 300.0)), 50).unwrap();
    assert!(low.sys > 0.1, "a window across the crossover: {low:?}");
}

/// Runs whose clusters share their run's fluctuation: each run has its own
/// offset of ln R_g per factor-2 mass bin (a lineage: a large cluster and
/// its parents), so clusters within a run are correlated and only whole
/// runs are independent. The bins' own errors then understate the scatter
/// of the local d_f; the bootstrap over runs must not.
fn correlated(rng: &mut Rng, runs: usize) -> Vec<ClusterRecord> {
    let mut out = Vec::new();
    for run in 0..runs {
        let offsets: Vec<f64> = (0..12).map(|_| 0.05 * rng.normal()).collect();
        for _ in 0..200 {
            let mass = (3f64.ln() + rng.uniform() * 1024f64.ln()).exp().round();
            let bin = ((mass / 3.0).log2().floor() as usize).min(11);
            let rg = (mass.ln() / 2.2 + offsets[bin] + 0.05 * rng.normal()).exp();
            out.push(ClusterRecord { run, mass, rg });
        }
    }
    out
}

/// 150 data sets of 16 correlated runs: the local d_f near m = 90 scatters
/// over the data sets as the run-bootstrap error says (ratio within
/// 1 ± 0.3), while the bins' own errors fall short by a factor ≥ 2.
#[test]
fn the_run_bootstrap_sees_correlations_within_runs() {
    let mut rng = Rng(0x2004_0821);
    let sets = 150;
    let (mut values, mut boot2, mut naive2) = (Vec::new(), 0.0, 0.0);
    for _ in 0..sets {
        let recs = correlated(&mut rng, 16);
        let near = |l: &[smolsed_analysis::LocalDf]| {
            *l.iter()
                .min_by(|a, b| {
                    (a.m.ln() - 90f64.ln())
                        .abs()
                        .total_cmp(&(b.m.ln() - 90f64.ln()).abs())
                })
                .unwrap()
        };
        let naive = near(&local_df(&bin_by_mass(&recs, 2.0)));
        let boot = near(&local_df_bootstrap(&recs, 100));
        assert_eq!(naive.df, boot.df, "same estimate, other error");
        values.push(boot.df);
        boot2 += boot.df_err * boot.df_err;
        naive2 += naive.df_err * naive.df_err;
    }
    let n = sets as f64;
    let mean = values.iter().sum::<f64>() / n;
    let scatter = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let (boot, naive) = ((boot2 / n).sqrt(), (naive2 / n).sqrt());
    eprintln!("local d_f scatter {scatter:.4}, bootstrap error {boot:.4}, bins' error {naive:.4}");
    assert!(
        (scatter / boot - 1.0).abs() <= 0.3,
        "scatter {scatter} against bootstrap {boot}"
    );
    assert!(scatter / naive >= 2.0, "scatter {scatter}, naive {naive}");
}

#[test]
fn the_largest_cluster_is_the_largest_made_so_far() {
    // (run, t, mass): run 0 makes 5 at t = 1 and 9 at t = 3; run 1 makes 7
    // at t = 2; a run's mass is 20
    let recs = [(0, 1.0, 5.0), (1, 2.0, 7.0), (0, 3.0, 9.0)];
    let f = largest_fraction(&recs, 2, &[0.5, 1.5, 2.5, 3.5], 20.0);
    let expect = [(0.0, 0.0), (0.125, 0.125), (0.3, 0.05), (0.4, 0.05)];
    for ((m, se), (em, ese)) in f.iter().zip(expect) {
        assert!((m - em).abs() < 1e-15 && (se - ese).abs() < 1e-15, "{f:?}");
    }
}

/// The window-shift systematic by hand: one cluster per factor-2 bin at
/// m = 1.5·2^k, ln R_g = ln m / 2 + 0.02 (ln m)² (so the slope drifts),
/// a window over the bins k = 5 … 8: the shifted windows are 6 … 8, 5 … 7
/// and 4 … 7, and d_f over each is 1 / the least-squares slope of ln R_g on
/// ln m over its bins; the systematic is the largest change.
#[test]
fn the_window_shift_systematic_by_hand() {
    let m = |k: i32| 1.5 * 2f64.powi(k);
    let ln_rg = |lm: f64| 0.5 * lm + 0.02 * lm * lm;
    let recs: Vec<ClusterRecord> = (0..10)
        .map(|k| ClusterRecord {
            run: 0,
            mass: m(k),
            rg: ln_rg(m(k).ln()).exp(),
        })
        .collect();
    let df_over = |a: i32, b: i32| {
        let pts: Vec<(f64, f64)> = (a..=b).map(|k| (m(k).ln(), ln_rg(m(k).ln()))).collect();
        let n = pts.len() as f64;
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        sxx / sxy
    };
    let (a, _) = fit_df_asymptotic(&recs, Some((40.0, 450.0)), 0).unwrap();
    let base = df_over(5, 8);
    assert!(
        (a.fit.df - base).abs() < 1e-12,
        "{} against {base}",
        a.fit.df
    );
    let want = [df_over(6, 8), df_over(5, 7), df_over(4, 7)]
        .iter()
        .map(|d| (d - base).abs())
        .fold(0.0, f64::max);
    assert_eq!(a.shifted.len(), 3, "{:?}", a.shifted);
    assert!(
        want > 0.01 && (a.sys - want).abs() < 1e-12,
        "{} against {want}",
        a.sys
    );
}
