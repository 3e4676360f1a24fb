//! The fractal dimension from cluster records (mass, radius of gyration),
//! as in paper fig. 3: factor-2 bins in mass, the mean of ln R_g per bin,
//! the local slope d ln m / d ln R_g, and a fit over a window with errors
//! from a bootstrap over independent runs.

use crate::{AnalysisError, fit_line};
use serde::Serialize;

/// One cluster: the run it came from, its mass and radius of gyration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterRecord {
    /// Index of the independent run.
    pub run: usize,
    /// Mass (monomer units).
    pub mass: f64,
    /// Radius of gyration.
    pub rg: f64,
}

/// Clusters with masses in `[m_lo, m_hi)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MassBin {
    /// Lower edge.
    pub m_lo: f64,
    /// Upper edge.
    pub m_hi: f64,
    /// Mean of ln m over the bin's clusters.
    pub ln_m: f64,
    /// Mean of ln R_g.
    pub ln_rg: f64,
    /// Standard error of that mean (NaN for one cluster).
    pub ln_rg_err: f64,
    /// Number of clusters.
    pub n: usize,
}

/// Per-bin sums (Σ ln m, Σ ln R_g, Σ ln² R_g, n) keyed by the bin index
/// ⌊log_factor(m/m0)⌋.
type BinSums = std::collections::BTreeMap<i64, (f64, f64, f64, usize)>;

fn valid(r: &ClusterRecord) -> bool {
    r.mass > 0.0 && r.rg > 0.0
}

fn bin_sums<'a>(records: impl Iterator<Item = &'a ClusterRecord>, m0: f64, factor: f64) -> BinSums {
    let mut sums = BinSums::new();
    let ln_factor = factor.ln();
    for r in records.filter(|r| valid(r)) {
        let k = ((r.mass / m0).ln() / ln_factor + 1e-9).floor() as i64;
        let e = sums.entry(k).or_insert((0.0, 0.0, 0.0, 0));
        let lr = r.rg.ln();
        e.0 += r.mass.ln();
        e.1 += lr;
        e.2 += lr * lr;
        e.3 += 1;
    }
    sums
}

fn bins_from(sums: &BinSums, m0: f64, factor: f64) -> Vec<MassBin> {
    sums.iter()
        .map(|(&k, &(sm, s1, s2, n))| {
            let (ln_rg, ln_rg_err) = crate::mean_se(s1, s2, n);
            MassBin {
                m_lo: m0 * factor.powi(k as i32),
                m_hi: m0 * factor.powi(k as i32 + 1),
                ln_m: sm / n as f64,
                ln_rg,
                ln_rg_err,
                n,
            }
        })
        .collect()
}

fn smallest_mass(records: &[ClusterRecord]) -> Option<f64> {
    records
        .iter()
        .filter(|r| valid(r))
        .map(|r| r.mass)
        .reduce(f64::min)
}

/// Bins records by mass in factor-`factor` bins starting at the smallest
/// mass (empty bins are left out).
pub fn bin_by_mass(records: &[ClusterRecord], factor: f64) -> Vec<MassBin> {
    assert!(factor > 1.0);
    let Some(m0) = smallest_mass(records) else {
        return Vec::new();
    };
    bins_from(&bin_sums(records.iter(), m0, factor), m0, factor)
}

/// The local fractal dimension between neighbouring mass bins.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocalDf {
    /// Geometric mean mass of the two bins.
    pub m: f64,
    /// d ln m / d ln R_g.
    pub df: f64,
    /// Its standard error from the bins' errors of ln R_g.
    pub df_err: f64,
}

/// `d_f = Δ ln m / Δ ln R_g` between successive bins (paper fig. 3, right).
pub fn local_df(bins: &[MassBin]) -> Vec<LocalDf> {
    bins.windows(2)
        .filter_map(|w| {
            let dlr = w[1].ln_rg - w[0].ln_rg;
            if dlr <= 0.0 {
                return None;
            }
            let dlm = w[1].ln_m - w[0].ln_m;
            let df = dlm / dlr;
            let err = (w[0].ln_rg_err.powi(2) + w[1].ln_rg_err.powi(2)).sqrt();
            Some(LocalDf {
                m: (0.5 * (w[0].ln_m + w[1].ln_m)).exp(),
                df,
                df_err: df * err / dlr,
            })
        })
        .collect()
}

/// A fitted fractal dimension.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DfFit {
    /// d_f = 1 / (d ln R_g / d ln m).
    pub df: f64,
    /// Standard error: the spread over bootstrap resamples of the runs when
    /// there are several runs, else from the regression residuals.
    pub df_err: f64,
    /// Mass window `[lo, hi]` of the bins used.
    pub window: (f64, f64),
    /// Bins in the window.
    pub bins: usize,
    /// Independent runs.
    pub runs: usize,
    /// Whether `df_err` is a bootstrap over runs.
    pub bootstrap: bool,
}

/// `(ln m, ln R_g)` of the bins whose mean mass lies in `window`.
fn window_points(bins: &[MassBin], window: (f64, f64)) -> Vec<(f64, f64)> {
    bins.iter()
        .filter(|b| b.ln_m.exp() >= window.0 && b.ln_m.exp() <= window.1)
        .map(|b| (b.ln_m, b.ln_rg))
        .collect()
}

pub(crate) fn fit_bins(bins: &[MassBin], window: (f64, f64)) -> Option<(f64, f64, usize)> {
    let pts = window_points(bins, window);
    let f = fit_line(&pts)?;
    (f.slope > 0.0).then(|| (1.0 / f.slope, f.slope_err / (f.slope * f.slope), pts.len()))
}

/// Fits `ln R_g = c + ln m / d_f` over the factor-2 bins whose mean mass lies
/// in `window`. With [`BOOTSTRAP_MIN_RUNS`] runs or more the error is the
/// standard deviation of d_f over `resamples` bootstrap resamples of whole
/// runs (seeded, so reproducible); with fewer it comes from the residuals.
pub fn fit_df(
    records: &[ClusterRecord],
    window: (f64, f64),
    resamples: usize,
) -> Result<DfFit, AnalysisError> {
    let bins = bin_by_mass(records, 2.0);
    let what = "fractal dimension fit";
    let n = window_points(&bins, window).len();
    if n < 3 {
        let data_lo = bins.first().map_or(f64::NAN, |b| b.ln_m.exp());
        let data_hi = bins.last().map_or(f64::NAN, |b| b.ln_m.exp());
        if n == 0 && !bins.is_empty() && (window.1 < data_lo || window.0 > data_hi) {
            return Err(AnalysisError::WindowMissesData {
                what,
                axis: "m",
                lo: window.0,
                hi: window.1,
                data_lo,
                data_hi,
                hint: " (mean masses of the factor-2 bins of the clusters)",
            });
        }
        return Err(AnalysisError::TooFewPoints {
            what,
            axis: "m",
            found: n,
            needed: 3,
            lo: window.0,
            hi: window.1,
        });
    }
    let (df, err, n) = fit_bins(&bins, window).ok_or_else(|| AnalysisError::Degenerate {
        what,
        reason: format!(
            "R_g does not grow with m over m ∈ [{:.3e}, {:.3e}] (a slope ≤ 0 gives no d_f)",
            window.0, window.1
        ),
    })?;
    let mut runs: Vec<usize> = records.iter().map(|r| r.run).collect();
    runs.sort_unstable();
    runs.dedup();
    if runs.len() < BOOTSTRAP_MIN_RUNS || resamples == 0 {
        return Ok(DfFit {
            df,
            df_err: err,
            window,
            bins: n,
            runs: runs.len(),
            bootstrap: false,
        });
    }
    let sd = bootstrap_sd(records, &runs, window, resamples);
    Ok(DfFit {
        df,
        df_err: sd,
        window,
        bins: n,
        runs: runs.len(),
        bootstrap: true,
    })
}

/// The standard deviation of d_f over `resamples` bootstrap resamples of
/// whole runs (seeded, so reproducible).
fn bootstrap_sd(
    records: &[ClusterRecord],
    runs: &[usize],
    window: (f64, f64),
    resamples: usize,
) -> f64 {
    let values: Vec<f64> = resampled_bins(records, runs, resamples)
        .iter()
        .filter_map(|bins| fit_bins(bins, window).map(|f| f.0))
        .collect();
    sample_sd(&values)
}

/// The sample standard deviation (n − 1).
fn sample_sd(values: &[f64]) -> f64 {
    let k = values.len() as f64;
    let mean = values.iter().sum::<f64>() / k;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt()
}

/// The factor-2 mass bins of `resamples` bootstrap resamples of whole runs
/// (seeded, so reproducible): a resample draws `runs.len()` runs with
/// replacement and bins their clusters together.
fn resampled_bins(
    records: &[ClusterRecord],
    runs: &[usize],
    resamples: usize,
) -> Vec<Vec<MassBin>> {
    // each run's bin sums once; a resample adds the sums of the runs it
    // draws (binned from the smallest mass of the resample, as bin_by_mass
    // would, which is the smallest overall unless no drawn run holds it)
    let per_run: Vec<(f64, Vec<ClusterRecord>)> = runs
        .iter()
        .map(|&run| {
            let own: Vec<ClusterRecord> =
                records.iter().filter(|r| r.run == run).cloned().collect();
            (smallest_mass(&own).unwrap_or(f64::INFINITY), own)
        })
        .collect();
    let m0 = smallest_mass(records).unwrap_or(1.0);
    let sums: Vec<BinSums> = per_run
        .iter()
        .map(|(_, own)| bin_sums(own.iter(), m0, 2.0))
        .collect();
    let mut rng = SplitMix64(0x5eed_d1f5);
    (0..resamples)
        .map(|_| {
            let picks: Vec<usize> = (0..runs.len())
                .map(|_| (rng.next() % runs.len() as u64) as usize)
                .collect();
            let sample_m0 = picks
                .iter()
                .map(|&p| per_run[p].0)
                .fold(f64::INFINITY, f64::min);
            if sample_m0 == m0 {
                let mut total = BinSums::new();
                for &p in &picks {
                    for (&k, &(a, b, c, n)) in &sums[p] {
                        let e = total.entry(k).or_insert((0.0, 0.0, 0.0, 0));
                        e.0 += a;
                        e.1 += b;
                        e.2 += c;
                        e.3 += n;
                    }
                }
                bins_from(&total, m0, 2.0)
            } else {
                let sample: Vec<ClusterRecord> = picks
                    .iter()
                    .flat_map(|&p| per_run[p].1.iter().cloned())
                    .collect();
                bin_by_mass(&sample, 2.0)
            }
        })
        .collect()
}

/// Runs needed for a bootstrap over runs ([`fit_df`],
/// [`local_df_bootstrap`]): two runs give three distinct resamples, three
/// give ten, too few for an error; with fewer runs the errors come from
/// the residuals or the bins.
pub const BOOTSTRAP_MIN_RUNS: usize = 4;

/// The local d_f of [`local_df`] with errors from a bootstrap over whole
/// runs (`resamples` resamples) instead of the bins' standard errors.
/// Clusters of one run are not independent — a large cluster's parents
/// and their parents are records too — so the bins' errors understate the
/// scatter of the local d_f; runs are independent. With fewer than
/// [`BOOTSTRAP_MIN_RUNS`] runs it is [`local_df`] (two runs give
/// three distinct resamples, three give ten: too few for an error).
pub fn local_df_bootstrap(records: &[ClusterRecord], resamples: usize) -> Vec<LocalDf> {
    let base = local_df(&bin_by_mass(records, 2.0));
    let mut runs: Vec<usize> = records.iter().map(|r| r.run).collect();
    runs.sort_unstable();
    runs.dedup();
    if runs.len() < BOOTSTRAP_MIN_RUNS || resamples < 2 {
        return base;
    }
    let mut draws: Vec<Vec<f64>> = vec![Vec::new(); base.len()];
    for bins in resampled_bins(records, &runs, resamples) {
        for l in local_df(&bins) {
            // the same pair of bins: geometric means of their masses agree
            // to within the resample's shift of the bins' mean masses
            if let Some(k) = base
                .iter()
                .position(|b| (b.m.ln() - l.m.ln()).abs() < 0.5 * std::f64::consts::LN_2)
            {
                draws[k].push(l.df);
            }
        }
    }
    base.iter()
        .zip(draws)
        .map(|(b, d)| LocalDf {
            df_err: if d.len() >= 2 {
                sample_sd(&d)
            } else {
                f64::NAN
            },
            ..*b
        })
        .collect()
}

/// A small, portable PRNG for the bootstrap (Steele et al. 2014).
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    /// The bootstrap's generator is SplitMix64 (Steele, Lea & Flood 2014):
    /// from state 0 its first outputs are the reference implementation's
    /// 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f.
    #[test]
    fn splitmix64_gives_the_reference_sequence() {
        let mut r = SplitMix64(0);
        assert_eq!(
            [r.next(), r.next(), r.next()],
            [0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f]
        );
    }
}
