//! The error bars of the fractal-dimension fits against the scatter over
//! many independent synthetic data sets of known d_f: the bootstrap error
//! of `fit_df` must cover the true d_f in about 68% of the data sets at one
//! error and 95% at two, and the local d_f of `local_df` must scatter as its
//! stated error says. An error bar inflated or shrunk by a factor 1.5 fails.

use crate::common::Rng;
use smolsed_analysis::{ClusterRecord, bin_by_mass, fit_df, local_df};

const DF: f64 = 2.2;
/// Scatter of ln R_g about the power law of each cluster.
const NOISE: f64 = 0.15;
/// Scatter of each run's own prefactor (runs are not alike: what the
/// bootstrap over whole runs must see).
const RUN_NOISE: f64 = 0.03;

/// One synthetic data set: `runs` runs of 40 clusters each with masses
/// log-uniform on [8, 4096] and ln R_g = ln m / d_f + run offset + noise.
fn data_set(rng: &mut Rng, runs: usize) -> Vec<ClusterRecord> {
    let mut out = Vec::new();
    for run in 0..runs {
        let offset = RUN_NOISE * rng.normal();
        for _ in 0..40 {
            let mass = (8f64.ln() + rng.uniform() * 512f64.ln()).exp().round();
            let rg = (mass.ln() / DF + offset + NOISE * rng.normal()).exp();
            out.push(ClusterRecord { run, mass, rg });
        }
    }
    out
}

/// 300 data sets of 16 runs: the share of |d_f − 2.2| ≤ k·err must be
/// 68.3% (k = 1) within ±8% (about 3 binomial standard errors of 2.7%) and
/// 95.4% (k = 2) within ±4%; and the scatter of the fitted d_f over the
/// data sets over the root-mean-square bootstrap error within 1 ± 0.2. An
/// error bar twice too large covers 95% at k = 1; one half as large, 38%.
#[test]
fn bootstrap_error_covers_the_true_dimension() {
    let mut rng = Rng(0x2004_0821);
    let sets = 300;
    let (mut within1, mut within2) = (0usize, 0usize);
    let (mut values, mut errs2) = (Vec::new(), 0.0);
    for _ in 0..sets {
        let recs = data_set(&mut rng, 16);
        let fit = fit_df(&recs, (10.0, 3000.0), 200).unwrap();
        assert!(fit.bootstrap && fit.runs == 16);
        let d = (fit.df - DF).abs();
        within1 += usize::from(d <= fit.df_err);
        within2 += usize::from(d <= 2.0 * fit.df_err);
        values.push(fit.df);
        errs2 += fit.df_err * fit.df_err;
    }
    let n = sets as f64;
    let mean = values.iter().sum::<f64>() / n;
    let scatter = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let rms_err = (errs2 / n).sqrt();
    let (c1, c2) = (within1 as f64 / n, within2 as f64 / n);
    eprintln!(
        "d_f over {sets} data sets: mean {mean:.4}, scatter {scatter:.4}, RMS bootstrap error {rms_err:.4}; coverage {c1:.3} at 1σ, {c2:.3} at 2σ"
    );
    assert!(
        (mean - DF).abs() < 3.0 * scatter / n.sqrt() + 0.01,
        "mean d_f {mean}"
    );
    assert!((c1 - 0.683).abs() <= 0.08, "coverage at one error {c1}");
    assert!((c2 - 0.954).abs() <= 0.04, "coverage at two errors {c2}");
    assert!(
        (scatter / rms_err - 1.0).abs() <= 0.2,
        "scatter {scatter} against RMS error {rms_err}"
    );
}

/// The local d_f between two neighbouring factor-2 bins, and its error,
/// against the scatter over 300 data sets: the mean local d_f is 2.2
/// within its standard error (plus the bias of a ratio, 1%) and the
/// scatter over the RMS stated error is 1 ± 0.2.
#[test]
fn local_dimension_scatters_as_its_error_says() {
    let mut rng = Rng(0x5eed);
    let sets = 300;
    let (mut values, mut errs2) = (Vec::new(), 0.0);
    for _ in 0..sets {
        // many clusters: a bin pair holds ~150 of them
        let recs = data_set(&mut rng, 64);
        let bins = bin_by_mass(&recs, 2.0);
        let local = local_df(&bins);
        // the pair of bins around m ≈ 90
        let l = local
            .iter()
            .min_by(|a, b| {
                (a.m.ln() - 90f64.ln())
                    .abs()
                    .total_cmp(&(b.m.ln() - 90f64.ln()).abs())
            })
            .unwrap();
        values.push(l.df);
        errs2 += l.df_err * l.df_err;
    }
    let n = sets as f64;
    let mean = values.iter().sum::<f64>() / n;
    let scatter = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let rms_err = (errs2 / n).sqrt();
    eprintln!("local d_f at m ≈ 90: mean {mean:.4}, scatter {scatter:.4}, RMS error {rms_err:.4}");
    assert!(
        (mean - DF).abs() <= 3.0 * scatter / n.sqrt() + 0.01 * DF,
        "mean local d_f {mean}"
    );
    assert!(
        (scatter / rms_err - 1.0).abs() <= 0.2,
        "scatter {scatter} against RMS error {rms_err}"
    );
}

/// Records with no mass or no radius are left out of every fit: the
/// result is the same with and without them.
#[test]
fn records_without_size_are_left_out() {
    let mut rng = Rng(7);
    let recs = data_set(&mut rng, 4);
    let mut dirty = recs.clone();
    for (run, mass, rg) in [(0, 0.0, 1.0), (1, 5.0, 0.0), (2, -3.0, 1.0), (3, 9.0, -1.0)] {
        dirty.push(ClusterRecord { run, mass, rg });
    }
    assert_eq!(bin_by_mass(&recs, 2.0), bin_by_mass(&dirty, 2.0));
    let (a, b) = (
        fit_df(&recs, (10.0, 3000.0), 100).unwrap(),
        fit_df(&dirty, (10.0, 3000.0), 100).unwrap(),
    );
    assert_eq!(a, b);
}
