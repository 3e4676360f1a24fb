//! The analysis of a run: scaling function, τ, small-x shape, tail, growth
//! law, collapse, and for particle runs the fractal dimension and the
//! aspect ratio — from a [`RunData`] to [`Analysis`] (what `exponents.json`
//! and the analysis tables hold).

use crate::error::{Result, usage};
use crate::run_dir::{RunData, write_atomic, write_json};
use serde::{Deserialize, Serialize};
use smolsed_analysis::{
    AnalysisError, DfFit, Distribution, LocalDf, ScalingPoint, SmallXShape, Window, bin_by_mass,
    collapse_spread, cumulative_tail, fit_df, fit_growth, fit_tail, fit_tau, linear_size_collapse,
    local_df, local_slopes, predicted_tau, scaling_moment, small_x_shape,
};
use std::path::Path;

/// Projections with a maximum dimension at least this (2.5 × the longest
/// rod) enter the large-D aspect ratio (paper fig. 6 levels off there).
pub const ASPECT_D_MIN: f64 = 5.0;
/// Bootstrap resamples of whole runs for the error of d_f.
pub const DF_RESAMPLES: usize = 200;

/// The fit windows; `None` takes the default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Windows {
    /// x = m/s for τ [3/s to 10⁻², the paper's x ≤ 10⁻² without the initial
    /// masses 1 and 2; 3/s to 30/s when that leaves less than a decade].
    pub tau: Option<Window>,
    /// x for the tail φ ~ x^−θ e^−δx [1 to 5].
    pub tail: Option<Window>,
    /// x where the collapse of the outputs is measured [0.1 to 3].
    pub collapse: Option<Window>,
    /// Mass window of the fractal dimension [10 to a tenth of the largest mass].
    pub df: Option<Window>,
}

/// Checks a window: finite, 0 < lo < hi; `param` names it in the error.
pub fn check_window(param: &'static str, w: Window) -> Result<Window> {
    if w.lo.is_finite() && w.hi.is_finite() && w.lo > 0.0 && w.hi > w.lo {
        Ok(w)
    } else {
        Err(crate::error::invalid(
            param,
            format!("must be lo:hi with 0 < lo < hi, got {}:{}", w.lo, w.hi),
        ))
    }
}

impl Windows {
    /// Checks every window given.
    pub fn check(&self) -> Result<()> {
        for (name, w) in [
            ("tau_window", self.tau),
            ("tail_window", self.tail),
            ("collapse_window", self.collapse),
            ("df_window", self.df),
        ] {
            if let Some(w) = w {
                check_window(name, w)?;
            }
        }
        Ok(())
    }
}

/// `exponents.json`: every fitted number of a run with the windows used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Exponents {
    /// The engine of the run.
    pub engine: String,
    /// Time of the last output (the fits use it).
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub t: f64,
    /// s at the last output.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub s: f64,
    /// τ of φ ~ x^−τ, least squares over `tau_window`.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub tau: f64,
    /// Its standard error from the residuals.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub tau_err: f64,
    /// `[lo, hi]` in x.
    pub tau_window: [f64; 2],
    /// Bins in the window.
    pub tau_bins: usize,
    /// `power-law` or `bell`.
    pub small_x_shape: String,
    /// Position of the maximum of a bell-shaped φ.
    pub x_max: Option<f64>,
    /// θ of the tail φ ~ x^−θ e^−δx (paper eq. 14).
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub theta: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub theta_err: f64,
    /// δ of the tail.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub delta: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub delta_err: f64,
    /// `[lo, hi]` in x.
    pub tail_window: [f64; 2],
    /// λ of ds/dt = w s^λ from successive outputs.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub lambda_growth: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub lambda_growth_err: f64,
    /// w of the growth law.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub w: f64,
    /// p_λ = ∫ x^λ φ dx at the last output.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub p_lambda: f64,
    /// μ of the run's kernel.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub mu: f64,
    /// 2 − p_λ/w (μ = 0) or 2 + p_λ/w (μ < 0), paper §IV.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub tau_predicted: f64,
    /// RMS spread of ln φ between the outputs over `collapse_window`.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub collapse_spread: f64,
    /// `[lo, hi]` in x.
    pub collapse_window: [f64; 2],
    /// Grid points of x where at least two outputs were compared.
    pub collapse_grid_points: usize,
    /// Outputs in the run.
    pub output_times: usize,
    /// d_f from R_g against m (particles).
    pub df: Option<f64>,
    /// Its error (bootstrap over runs, or regression).
    pub df_err: Option<f64>,
    /// The mass window fitted.
    pub df_window: Option<[f64; 2]>,
    /// Factor-2 mass bins in it.
    pub df_bins: Option<usize>,
    /// Runs the records came from.
    pub df_runs: Option<usize>,
    /// Whether `df_err` is a bootstrap over runs.
    pub df_error_is_bootstrap: Option<bool>,
    /// d_f used for the linear-size distribution (measured, else the kernel's).
    pub linear_size_df: Option<f64>,
    /// Mean D_w/D of the projections with D ≥ `aspect_ratio_d_min`.
    pub aspect_ratio: Option<f64>,
    /// Its standard error.
    pub aspect_ratio_err: Option<f64>,
    /// The smallest D averaged.
    pub aspect_ratio_d_min: Option<f64>,
    /// Projections averaged.
    pub aspect_ratio_clusters: Option<usize>,
}

/// One output's scaling curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Time.
    pub t: f64,
    /// s = M2/M1 (the engine's own).
    pub s: f64,
    /// φ(x) at the bins with clusters.
    pub points: Vec<ScalingPoint>,
}

/// The aspect ratio in factor-2 bins of D: `(mean D, mean D_w/D, its
/// standard error, projections)`.
pub type AspectBin = (f64, f64, f64, usize);

/// One output's collapsed linear-size distribution (paper appendix).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSize {
    /// Time.
    pub t: f64,
    /// s.
    pub s: f64,
    /// D* = M(3)/M(2).
    pub d_star: f64,
    /// M(2).
    pub m2: f64,
    /// `(D/D*, ψ)`.
    pub points: Vec<(f64, f64)>,
}

/// Everything `analyze` computes.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// `exponents.json`.
    pub exponents: Exponents,
    /// φ(x) of every output (`scaling.csv`).
    pub curves: Vec<Curve>,
    /// The local d_f against m (`fractal.csv`, particles).
    pub local_df: Option<Vec<LocalDf>>,
    /// D_w/D against D (`aspect.csv`, particles).
    pub aspect: Option<Vec<AspectBin>>,
    /// The linear-size collapse (`linear_size.csv`) when a d_f is known.
    pub linear_size: Option<Vec<LinearSize>>,
}

fn fit_failure(e: AnalysisError) -> crate::StudyError {
    usage(e.to_string())
}

/// The scaling curves of every output, with the engine's own moments.
pub fn curves(run: &RunData) -> Result<(Vec<Distribution>, Vec<Curve>)> {
    let dists = run.distribution.by_output();
    let m = &run.moments;
    let curves = dists
        .iter()
        .map(|d| {
            let k = (0..m.len())
                .find(|&k| (m.t[k] - d.t).abs() <= 1e-12 * d.t.abs().max(1e-300))
                .ok_or_else(|| usage(format!("moments.csv has no row for t = {}", d.t)))?;
            Ok(Curve {
                t: d.t,
                s: m.s[k],
                points: d.scaling(m.s[k], m.m1[k]),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((dists, curves))
}

/// Analyses a run: τ, shape, tail, growth law, collapse, and the cluster
/// geometry when the run has it. A fit the data cannot support is a
/// usage error naming the fit and its window.
pub fn analyze(run: &RunData, windows: &Windows) -> Result<Analysis> {
    windows.check()?;
    let (dists, curves) = curves(run)?;
    if dists.len() < 2 || run.moments.len() < 2 {
        return Err(usage(format!(
            "the run has {} output time(s): the analysis needs at least 2 (and 3 for the growth law)",
            dists.len().min(run.moments.len())
        )));
    }
    let last = curves.last().unwrap();
    let (t_last, s_last) = (last.t, last.s);
    // the paper's x ≤ 10⁻² without the initial masses 1 and 2, widened to a
    // decade of mass when s is too small for that
    let tau_w = windows.tau.unwrap_or(Window {
        lo: 3.0 / s_last,
        hi: 1e-2f64.max(30.0 / s_last),
    });
    let tail_w = windows.tail.unwrap_or(Window { lo: 1.0, hi: 5.0 });
    let coll_w = windows.collapse.unwrap_or(Window { lo: 0.1, hi: 3.0 });

    let tau = fit_tau(&last.points, tau_w).map_err(fit_failure)?;
    let shape = small_x_shape(
        &last.points,
        Window {
            lo: tau_w.lo,
            hi: 0.1f64.max(tau_w.hi),
        },
    )
    .map_err(fit_failure)?;
    let tail = fit_tail(&last.points, tail_w).map_err(fit_failure)?;
    let ts: Vec<(f64, f64)> = (0..run.moments.len())
        .map(|k| (run.moments.t[k], run.moments.s[k]))
        .collect();
    let growth = fit_growth(&ts).map_err(fit_failure)?;
    let p_lambda = scaling_moment(&last.points, growth.lambda);
    let mu = run.meta.mu();
    let tau_pred = predicted_tau(p_lambda, growth.w, mu);
    let curve_points: Vec<Vec<ScalingPoint>> = curves.iter().map(|c| c.points.clone()).collect();
    let (spread, spread_n) = collapse_spread(&curve_points, coll_w).map_err(fit_failure)?;

    let (fractal, local) = match &run.particles {
        Some(p) => {
            let (fit, local) = fractal_dimension(&p.clusters.records(), windows.df)?;
            (Some(fit), Some(local))
        }
        None => (None, None),
    };
    let (aspect_table, aspect) = match &run.particles {
        Some(p) if !p.projections.is_empty() => {
            let (table, large) = aspect_ratio(&p.projections.d_max, &p.projections.aspect);
            (Some(table), large)
        }
        _ => (None, None),
    };
    // d_f for the linear-size distribution: measured, else the kernel's
    let size_df = fractal.map(|f| f.df).or_else(|| run.meta.kernel_df());
    let linear_size = size_df.map(|df| {
        dists
            .iter()
            .map(|d| {
                let c = linear_size_collapse(d, df);
                let s = curves.iter().find(|c| c.t == d.t).map_or(f64::NAN, |c| c.s);
                LinearSize {
                    t: d.t,
                    s,
                    d_star: c.d_star,
                    m2: c.m2,
                    points: c.points,
                }
            })
            .collect()
    });
    let x_max = match shape {
        SmallXShape::Bell { x_max } => Some(x_max),
        SmallXShape::PowerLaw => None,
    };
    let exponents = Exponents {
        engine: run.meta.engine_name().into(),
        t: t_last,
        s: s_last,
        tau: tau.tau,
        tau_err: tau.tau_err,
        tau_window: [tau.window.lo, tau.window.hi],
        tau_bins: tau.n,
        small_x_shape: shape.name().into(),
        x_max,
        theta: tail.theta,
        theta_err: tail.theta_err,
        delta: tail.delta,
        delta_err: tail.delta_err,
        tail_window: [tail.window.lo, tail.window.hi],
        lambda_growth: growth.lambda,
        lambda_growth_err: growth.lambda_err,
        w: growth.w,
        p_lambda,
        mu,
        tau_predicted: tau_pred,
        collapse_spread: spread,
        collapse_window: [coll_w.lo, coll_w.hi],
        collapse_grid_points: spread_n,
        output_times: curves.len(),
        df: fractal.map(|f| f.df),
        df_err: fractal.map(|f| f.df_err),
        df_window: fractal.map(|f| [f.window.0, f.window.1]),
        df_bins: fractal.map(|f| f.bins),
        df_runs: fractal.map(|f| f.runs),
        df_error_is_bootstrap: fractal.map(|f| f.bootstrap),
        linear_size_df: size_df,
        aspect_ratio: aspect.map(|a| a.0),
        aspect_ratio_err: aspect.map(|a| a.1),
        aspect_ratio_d_min: aspect.map(|_| ASPECT_D_MIN),
        aspect_ratio_clusters: aspect.map(|a| a.2),
    };
    Ok(Analysis {
        exponents,
        curves,
        local_df: local,
        aspect: aspect_table,
        linear_size,
    })
}

/// d_f fitted over `window` (default 10 to a tenth of the largest mass)
/// with bootstrap errors over runs, and the local d_f in factor-2 bins.
fn fractal_dimension(
    records: &[smolsed_analysis::ClusterRecord],
    window: Option<Window>,
) -> Result<(DfFit, Vec<LocalDf>)> {
    let m_max = records.iter().map(|r| r.mass).fold(0.0, f64::max);
    let w = window.unwrap_or(Window {
        lo: 10.0,
        hi: (m_max / 10.0).max(20.0),
    });
    let fit = fit_df(records, (w.lo, w.hi), DF_RESAMPLES).map_err(fit_failure)?;
    let local = local_df(&bin_by_mass(records, 2.0));
    Ok((fit, local))
}

/// D_w/D in factor-2 bins of D, and the large-D mean `(mean, se, n)` over
/// the projections with D ≥ [`ASPECT_D_MIN`] (none below two).
fn aspect_ratio(d_max: &[f64], aspect: &[f64]) -> (Vec<AspectBin>, Option<(f64, f64, usize)>) {
    let mut bins: std::collections::BTreeMap<i32, (f64, f64, f64, usize)> = Default::default();
    for (&d, &a) in d_max.iter().zip(aspect).filter(|(d, _)| **d > 0.0) {
        let e = bins.entry(d.log2().floor() as i32).or_default();
        e.0 += d;
        e.1 += a;
        e.2 += a * a;
        e.3 += 1;
    }
    // a bin needs two projections for a standard error
    let table: Vec<AspectBin> = bins
        .values()
        .filter(|b| b.3 >= 2)
        .map(|&(d, a, a2, n)| {
            let (mean, se) = smolsed_analysis::mean_se(a, a2, n);
            (d / n as f64, mean, se, n)
        })
        .collect();
    let large: Vec<f64> = d_max
        .iter()
        .zip(aspect)
        .filter(|(d, _)| **d >= ASPECT_D_MIN)
        .map(|(_, a)| *a)
        .collect();
    let n = large.len() as f64;
    let mean = large.iter().sum::<f64>() / n;
    let se = (large.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    (table, (n >= 2.0).then_some((mean, se, large.len())))
}

impl Analysis {
    /// Writes `fractal.csv`, `aspect.csv`, `local_slope.csv`,
    /// `cumulative.csv`, `linear_size.csv`, `scaling.csv` (whichever apply)
    /// and `exponents.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        if let Some(local) = &self.local_df {
            write_atomic(dir, "fractal.csv", |out| {
                writeln!(out, "m,df,df_err")?;
                for l in local {
                    writeln!(out, "{:.6e},{:.6e},{:.6e}", l.m, l.df, l.df_err)?;
                }
                Ok(())
            })?;
        }
        if let Some(table) = &self.aspect {
            write_atomic(dir, "aspect.csv", |w| {
                writeln!(w, "d,aspect,aspect_se,clusters")?;
                for (d, a, se, n) in table {
                    writeln!(w, "{d:.6e},{a:.6e},{se:.6e},{n}")?;
                }
                Ok(())
            })?;
        }
        write_atomic(dir, "local_slope.csv", |w| {
            writeln!(w, "t,s,x,slope")?;
            for c in &self.curves {
                for (x, slope) in local_slopes(&c.points) {
                    writeln!(w, "{:.12e},{:.12e},{x:.12e},{slope:.12e}", c.t, c.s)?;
                }
            }
            Ok(())
        })?;
        write_atomic(dir, "cumulative.csv", |w| {
            writeln!(w, "t,s,x,integral")?;
            for c in &self.curves {
                for (x, v) in cumulative_tail(&c.points) {
                    writeln!(w, "{:.12e},{:.12e},{x:.12e},{v:.12e}", c.t, c.s)?;
                }
            }
            Ok(())
        })?;
        if let Some(ls) = &self.linear_size {
            write_atomic(dir, "linear_size.csv", |w| {
                writeln!(w, "t,s,d_star,m2,y,psi")?;
                for l in ls {
                    for (y, psi) in &l.points {
                        writeln!(
                            w,
                            "{:.12e},{:.12e},{:.12e},{:.12e},{y:.12e},{psi:.12e}",
                            l.t, l.s, l.d_star, l.m2
                        )?;
                    }
                }
                Ok(())
            })?;
        }
        write_atomic(dir, "scaling.csv", |w| {
            writeln!(w, "t,s,x,phi")?;
            for c in &self.curves {
                for p in &c.points {
                    writeln!(w, "{:.12e},{:.12e},{:.12e},{:.12e}", c.t, c.s, p.x, p.phi)?;
                }
            }
            Ok(())
        })?;
        write_json(dir, "exponents.json", &self.exponents)
    }

    /// The names of the files [`write`](Self::write) writes, in order.
    pub fn files(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        if self.local_df.is_some() {
            v.push("fractal.csv");
        }
        if self.aspect.is_some() {
            v.push("aspect.csv");
        }
        v.extend(["local_slope.csv", "cumulative.csv"]);
        if self.linear_size.is_some() {
            v.push("linear_size.csv");
        }
        v.extend(["scaling.csv", "exponents.json"]);
        v
    }
}

/// Reads a run directory, analyses it and writes the analysis into it.
pub fn analyze_dir(dir: &Path, windows: &Windows) -> Result<Analysis> {
    let run = RunData::load(dir)?;
    let a = analyze(&run, windows).map_err(|e| e.context(dir.display()))?;
    a.write(dir)?;
    Ok(a)
}
