//! The analysis of a run: scaling function, τ, small-x shape, tail, growth
//! law, collapse, and for particle runs the fractal dimension and the
//! aspect ratio — from a [`RunData`] to [`Analysis`] (what `exponents.json`
//! and the analysis tables hold): one function per fit in `fits.rs`, the
//! fields of `exponents.json` in `exponents.rs`, the files in `write.rs`.

mod exponents;
mod fits;
pub mod write;

pub use exponents::*;

use crate::error::{Result, usage};
use crate::run_dir::{EngineMeta, RunData};
use crate::trust::{NoiseFloor, TauRegime, Trust};
use fits::*;
use serde::{Deserialize, Serialize};
use smolsed_analysis::{
    Distribution, GrowthFit, LocalDf, ScalingPoint, SmallXShape, TailFit, TauFit, TauSensitivity,
    Window, fit_tau, fit_tau_pooled, largest_fraction, linear_size_collapse,
};
use std::path::Path;

/// Projections with a maximum dimension at least this (2.5 × the longest
/// rod) enter the large-D aspect ratio (paper fig. 6 levels off there).
pub const ASPECT_D_MIN: f64 = 5.0;

/// Bootstrap resamples of whole runs for the error of d_f.
pub const DF_RESAMPLES: usize = 200;

/// The default τ window in mass, `[TAU_MASS_LO, 10 TAU_MASS_LO]` (x = m/s;
/// its top end is raised to x = 10⁻² once s passes 6000). Measured on
/// 4 × 250 000 rods at α = 0.55: masses below 6 still hold the comb of
/// the 1 : 2 start (mass 4 under, 5 over the trend), and a window starting
/// at 3, 4 or 5 gives τ = 1.75, 1.63, 1.68 at s = 400, against 1.61 and
/// 1.59 starting at 6 or 8 (validation/README.md, "τ and d_f on equal
/// terms").
pub const TAU_MASS_LO: f64 = 6.0;

/// The largest d_f systematic error (window shifted by one factor-2 bin)
/// of a trusted d_f: the paper's own ±0.1.
pub const DF_SYS_MAX: f64 = 0.1;

/// The fit windows; `None` takes the default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Windows {
    /// x = m/s for τ [6/s to max(10⁻², 60/s): a decade of mass from 6, past
    /// the comb the 1 : 2 start leaves at the smallest masses, up to the
    /// paper's x ≤ 10⁻² once s ≥ 6000].
    pub tau: Option<Window>,
    /// x for the tail φ ~ x^−θ e^−δx [1 to 5].
    pub tail: Option<Window>,
    /// x where the collapse of the outputs is measured [0.1 to 3].
    pub collapse: Option<Window>,
    /// Mass window of the fractal dimension [five factor-2 bins at the
    /// large-mass end with 1000 clusters each and the local d_f known to
    /// ±0.1, from m = 10 up: `smolsed_analysis::asymptotic_df_window`].
    pub df: Option<Window>,
}

/// The names of the analysis windows, as errors and the front ends spell
/// them.
pub const WINDOW_NAMES: [&str; 4] = ["tau_window", "tail_window", "collapse_window", "df_window"];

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
        for (name, w) in WINDOW_NAMES
            .into_iter()
            .zip([self.tau, self.tail, self.collapse, self.df])
        {
            if let Some(w) = w {
                check_window(name, w)?;
            }
        }
        Ok(())
    }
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
    /// τ of every output over the same mass window (`tau_s.csv`).
    pub tau_s: Vec<TauAtS>,
    /// The largest cluster's mass fraction at every output
    /// (`largest.csv`, particles).
    pub largest: Option<Vec<LargestAt>>,
}

/// τ of one output over the mass window `[TAU_MASS_LO, 10 TAU_MASS_LO]`
/// (x from 6/s to 60/s): τ(s) at fixed mass, the form in which runs of
/// both engines and any sizes compare on equal terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TauAtS {
    /// Time.
    pub t: f64,
    /// s.
    pub s: f64,
    /// τ (NaN where the output has fewer than 3 bins there).
    pub tau: f64,
    /// Its standard error.
    pub tau_err: f64,
    /// Bins fitted.
    pub bins: usize,
}

/// The largest cluster at one output (particles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LargestAt {
    /// Time.
    pub t: f64,
    /// s.
    pub s: f64,
    /// Its mass over a run's mass, mean over runs.
    pub fraction: f64,
    /// Standard error over runs (NaN for one run).
    pub fraction_se: f64,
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

/// The fit windows in effect at the last output's s (the defaults where
/// `windows` gives none): `(tau, tail, collapse)`.
fn resolved_windows(windows: &Windows, s_last: f64) -> (Window, Window, Window) {
    // a decade of mass past the initial masses' comb, or the paper's
    // x ≤ 10⁻² from there when s is large enough
    let tau = windows.tau.unwrap_or(Window {
        lo: TAU_MASS_LO / s_last,
        hi: 1e-2f64.max(10.0 * TAU_MASS_LO / s_last),
    });
    let tail = windows.tail.unwrap_or(Window { lo: 1.0, hi: 5.0 });
    let collapse = windows.collapse.unwrap_or(Window { lo: 0.1, hi: 3.0 });
    (tau, tail, collapse)
}

/// The collapsed linear-size distribution of every output with d_f `df`.
fn linear_sizes(dists: &[Distribution], curves: &[Curve], df: f64) -> Vec<LinearSize> {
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
}

/// Why a capped run's fits of the distribution are doubtful: more than
/// [`smolsed_ode::LOST_MASS_WARNING`] of the initial mass had left the grid
/// past its largest mass by the last output (the `lost_mass` column of an
/// ODE run), so φ, its tail and the growth law are those of a truncated
/// system (`--max-mass 200 --s-values 20,50,100` loses 74%: θ 0.65 where
/// the uncapped run gives 1.90). `None` for a run that kept its mass.
fn lost_mass_doubt(run: &RunData) -> Option<String> {
    let lost = run.moments.lost_mass.as_ref()?;
    let m1 = &run.moments.m1;
    let (k, fraction) = lost
        .iter()
        .zip(m1)
        .map(|(l, m)| l / (l + m))
        .enumerate()
        .filter(|(_, f)| f.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    (fraction > smolsed_ode::LOST_MASS_WARNING).then(|| {
        format!(
            "{:.1}% of the mass had left the grid past its largest mass by t = {:.4} (`max_mass`): the distribution is that of a truncated system; raise the cap",
            100.0 * fraction,
            run.moments.t[k]
        )
    })
}

/// Analyses a run: τ, shape, tail, growth law, collapse, and the cluster
/// geometry when the run has it. Data that cannot be the run's (a
/// truncated distribution.csv, fewer than two outputs) are a usage error;
/// a fit the data cannot support is not: its values are `None` (null in
/// `exponents.json`) and its [`Trust`] says why, beside the fits that
/// could be made.
pub fn analyze(run: &RunData, windows: &Windows) -> Result<Analysis> {
    windows.check()?;
    run.check()?;
    let (dists, curves) = curves(run)?;
    if dists.len() < 2 {
        return Err(usage(format!(
            "the run has {} output time(s): the analysis needs at least 2 (and 3 for the growth law)",
            dists.len()
        )));
    }
    let last = curves.last().unwrap();
    let m1 = *run.moments.m1.last().unwrap();
    let (tau_w, tail_w, coll_w) = resolved_windows(windows, last.s);
    let floor = NoiseFloor::of(&run.meta);
    let regime = match &run.meta.engine {
        EngineMeta::Ode(m) => TauRegime::of(run.meta.mu(), m.kernel.nu),
        EngineMeta::Mc(m) => TauRegime::of(run.meta.mu(), m.kernel.nu),
        EngineMeta::Particles(_) => TauRegime::MuZero,
    };
    let (shape, x_max) = shape_result(last, windows);
    let tau_fit = tau_part(last, m1, tau_w, floor, regime, x_max, windows.tau.is_none());
    let tail = tail_part(last, m1, tail_w, floor);
    let (growth, growth_trust) = growth_part(run);
    let predicted = predicted_result(run, last, growth.as_ref(), &growth_trust, regime);
    let (collapse, collapse_trust) = collapse_part(&curves, coll_w);
    let geo = geometry(run, windows.df);
    // d_f for the linear-size distribution: measured, else the kernel's
    let size_df = geo
        .fractal
        .as_ref()
        .map(|f| f.fit.df)
        .or_else(|| run.meta.kernel_df());
    let largest = largest_part(run, &curves);
    let mut exponents = Exponents {
        engine: run.meta.engine_name().into(),
        t: finite(last.t),
        s: finite(last.s),
        tau: tau_result(tau_w, tau_fit),
        paper_recipe: paper_recipe(&curves),
        shape,
        tail: tail_result(tail_w, tail),
        growth: growth_result(growth, growth_trust),
        predicted,
        collapse: CollapseResult {
            spread: collapse.and_then(|c| finite(c.0)),
            window: [coll_w.lo, coll_w.hi],
            grid_points: collapse.map_or(0, |c| c.1),
            trust: collapse_trust,
        },
        output_times: curves.len(),
        df: df_result(&geo),
        largest_fraction: largest
            .as_ref()
            .and_then(|l| l.last())
            .and_then(|l| finite(l.fraction)),
        linear_size_df: size_df,
        aspect: AspectResult {
            value: geo.aspect.and_then(|a| finite(a.0)),
            err: geo.aspect.and_then(|a| finite(a.1)),
            d_min: geo.aspect.map(|_| ASPECT_D_MIN),
            clusters: geo.aspect.map(|a| a.2),
            trust: geo.aspect_trust.clone(),
        },
        mass_dimension: mass_dimension_part(run),
        analysed: None,
    };
    if let Some(why) = lost_mass_doubt(run) {
        for trust in [
            &mut exponents.tau.trust,
            &mut exponents.shape.trust,
            &mut exponents.tail.trust,
            &mut exponents.growth.trust,
            &mut exponents.predicted.trust,
            &mut exponents.collapse.trust,
        ] {
            trust.doubt(why.clone());
        }
    }
    Ok(Analysis {
        exponents,
        linear_size: size_df.map(|df| linear_sizes(&dists, &curves, df)),
        tau_s: tau_at_s(&curves),
        curves,
        local_df: geo.local,
        aspect: geo.aspect_table,
        largest,
    })
}

/// The small-x shape, told over x from 3/s to max(10⁻², 30/s) (from
/// mass 3: the comb the 1 : 2 start leaves at masses 4 and 5 cannot turn
/// into a maximum there) unless a τ window is given; and the bell's
/// maximum.
fn shape_result(last: &Curve, windows: &Windows) -> (ShapeResult, Option<f64>) {
    let shape_w = windows.tau.unwrap_or(Window {
        lo: 3.0 / last.s,
        hi: 1e-2f64.max(30.0 / last.s),
    });
    let (shape, trust) = shape_part(last, shape_w);
    let x_max = match shape {
        Some(SmallXShape::Bell { x_max }) => Some(x_max),
        _ => None,
    };
    let name = shape.map_or("unknown", |s| s.name()).into();
    (ShapeResult { name, x_max, trust }, x_max)
}

/// τ's fields from its fit and sensitivity over the window `w`.
fn tau_result(w: Window, (fit, trust): (Option<(TauFit, TauSensitivity)>, Trust)) -> TauResult {
    let (tau, sens) = (fit.as_ref().map(|t| t.0), fit.as_ref().map(|t| &t.1));
    TauResult {
        value: tau.and_then(|f| finite(f.tau)),
        err: tau.and_then(|f| finite(f.tau_err)),
        window: [w.lo, w.hi],
        bins: tau.map_or(0, |f| f.n),
        trust,
        sys: sens.and_then(|s| finite(s.sys)),
        windows: sens.map_or(Vec::new(), |s| {
            s.family
                .iter()
                .map(|f| [f.window.lo, f.window.hi, f.tau, f.tau_err, f.n as f64])
                .collect()
        }),
        max_bin_shift: sens.and_then(|s| finite(s.max_bin_shift)),
        max_bin_x: sens.and_then(|s| finite(s.max_bin_x)),
    }
}

/// The paper's recipe: one fit to the overlaid φ of every output, x ≤ 10⁻².
fn paper_recipe(curves: &[Curve]) -> PaperRecipe {
    let point_sets: Vec<&[ScalingPoint]> = curves.iter().map(|c| c.points.as_slice()).collect();
    let recipe = fit_tau_pooled(&point_sets, Window { lo: 0.0, hi: 1e-2 }).ok();
    PaperRecipe {
        value: recipe.and_then(|f| finite(f.tau)),
        err: recipe.and_then(|f| finite(f.tau_err)),
        bins: recipe.map_or(0, |f| f.n),
    }
}

/// The tail's fields from its fit over the window `w`.
fn tail_result(w: Window, (tail, trust): (Option<TailFit>, Trust)) -> TailResult {
    TailResult {
        theta: tail.and_then(|f| finite(f.theta)),
        theta_err: tail.and_then(|f| finite(f.theta_err)),
        delta: tail.and_then(|f| finite(f.delta)),
        delta_err: tail.and_then(|f| finite(f.delta_err)),
        window: [w.lo, w.hi],
        bins: tail.map_or(0, |f| f.n),
        trust,
    }
}

/// The growth law's fields.
fn growth_result(growth: Option<GrowthFit>, trust: Trust) -> GrowthResult {
    GrowthResult {
        lambda: growth.and_then(|g| finite(g.lambda)),
        lambda_err: growth.and_then(|g| finite(g.lambda_err)),
        w: growth.and_then(|g| finite(g.w)),
        intervals: growth.map_or(0, |g| g.n),
        trust,
    }
}

/// τ predicted from the growth law, its regime, and for μ < 0 the bell's
/// predicted maximum.
fn predicted_result(
    run: &RunData,
    last: &Curve,
    growth: Option<&GrowthFit>,
    growth_trust: &Trust,
    regime: TauRegime,
) -> PredictedTau {
    let (p_lambda, tau_pred, trust) = predicted_part(run, last, growth, growth_trust, regime);
    let bell = bell_part(run, last, growth, tau_pred, regime);
    PredictedTau {
        p_lambda: finite(p_lambda),
        mu: finite(run.meta.mu()),
        value: finite(tau_pred),
        regime: regime.name().into(),
        applies: regime.applies().into(),
        trust,
        p_nu: bell.map(|b| b.0),
        x_m_predicted: bell.map(|b| b.1),
    }
}

/// d_f's fields from the cluster geometry (all `None` without clusters).
fn df_result(geo: &Geometry) -> DfResult {
    let fractal = geo.fractal.as_ref().map(|a| a.fit);
    DfResult {
        value: fractal.map(|f| f.df),
        err: fractal.map(|f| f.df_err),
        window: fractal.map(|f| [f.window.0, f.window.1]),
        bins: fractal.map(|f| f.bins),
        runs: fractal.map(|f| f.runs),
        error_is_bootstrap: fractal.map(|f| f.bootstrap),
        sys: geo.fractal.as_ref().map(|a| a.sys),
        shifted: geo
            .fractal
            .as_ref()
            .map(|a| a.shifted.iter().map(|&((lo, hi), d)| [lo, hi, d]).collect()),
        local_chi2: geo.fractal.as_ref().map(|a| a.local_chi2),
        trust: geo.df_trust.clone(),
    }
}

/// τ of every output over the mass window `[TAU_MASS_LO, 10 TAU_MASS_LO]`.
fn tau_at_s(curves: &[Curve]) -> Vec<TauAtS> {
    curves
        .iter()
        .map(|c| {
            let w = Window {
                lo: TAU_MASS_LO / c.s,
                hi: 10.0 * TAU_MASS_LO / c.s,
            };
            let f = fit_tau(&c.points, w).ok();
            TauAtS {
                t: c.t,
                s: c.s,
                tau: f.map_or(f64::NAN, |f| f.tau),
                tau_err: f.map_or(f64::NAN, |f| f.tau_err),
                bins: f.map_or(0, |f| f.n),
            }
        })
        .collect()
}

/// The largest cluster's mass fraction at every output of a particle run
/// (from clusters.csv: a cluster's mass in rod length, the run's mass
/// its total mass in monomer units × the mass unit).
fn largest_part(run: &RunData, curves: &[Curve]) -> Option<Vec<LargestAt>> {
    let p = run
        .particles
        .as_ref()
        .filter(|p| !p.lacks("clusters.csv"))?;
    let EngineMeta::Particles(m) = &run.meta.engine else {
        return None;
    };
    let c = &p.clusters;
    let records: Vec<(usize, f64, f64)> = (0..c.run.len())
        .map(|k| (c.run[k], c.t[k], c.mass[k]))
        .collect();
    let total = m.parameters.total_mass() * m.parameters.mass_unit();
    let times: Vec<f64> = curves.iter().map(|c| c.t).collect();
    let f = largest_fraction(&records, m.parameters.runs, &times, total);
    Some(
        curves
            .iter()
            .zip(f)
            .map(|(c, (fraction, fraction_se))| LargestAt {
                t: c.t,
                s: c.s,
                fraction,
                fraction_se,
            })
            .collect(),
    )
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

/// Reads a run directory, analyses it and writes the analysis into it.
pub fn analyze_dir(dir: &Path, windows: &Windows) -> Result<Analysis> {
    let run = RunData::load(dir)?;
    let a = analyze(&run, windows).map_err(|e| e.context(dir.display()))?;
    a.write(dir)?;
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// φ(x) = x^−θ e^−δx at 40 log-spaced bins over x ∈ [0.5, 8].
    fn curve(theta: f64, delta: f64) -> Curve {
        let edges: Vec<f64> = (0..=40)
            .map(|k| 0.5 * 16f64.powf(k as f64 / 40.0))
            .collect();
        let points = edges
            .windows(2)
            .map(|e| {
                let x = 0.5 * (e[0] + e[1]);
                ScalingPoint {
                    x,
                    phi: x.powf(-theta) * (-delta * x).exp(),
                    x_lo: e[0],
                    dx: e[1] - e[0],
                }
            })
            .collect();
        Curve {
            t: 1.0,
            s: 100.0,
            points,
        }
    }

    const NO_FLOOR: NoiseFloor = NoiseFloor {
        count: 0.0,
        what: "none",
    };

    #[test]
    fn a_tail_without_a_cut_off_is_doubted() {
        let w = Window { lo: 1.0, hi: 5.0 };
        let (fit, trust) = tail_part(&curve(1.5, 0.5), 1.0, w, NO_FLOOR);
        assert!((fit.unwrap().delta - 0.5).abs() < 0.02);
        assert!(trust.ok, "{trust:?}");
        // δ = −0.74, as in a particle scan's summary.csv
        let (fit, trust) = tail_part(&curve(1.5, -0.74), 1.0, w, NO_FLOOR);
        assert!((fit.unwrap().delta + 0.74).abs() < 0.02);
        assert!(!trust.ok && trust.fitted);
        assert!(
            trust.reasons[0].contains("≤ 0: the tail must be cut off"),
            "{trust:?}"
        );
    }

    #[test]
    fn bins_below_the_noise_floor_are_doubted() {
        let c = curve(1.5, 0.5);
        let w = Window { lo: 1.0, hi: 5.0 };
        // count = φ M1 Δx / s: with M1 = 1, s = 100 every bin lies below 1
        let floor = NoiseFloor {
            count: 1.0,
            what: "atol",
        };
        let (_, trust) = tail_part(&c, 1.0, w, floor);
        assert!(!trust.ok);
        assert!(trust.reasons.iter().any(|r| r.contains("noise floor")));
    }

    #[test]
    fn the_regime_of_the_prediction_follows_mu_and_nu() {
        assert_eq!(TauRegime::of(0.0, 1.0), TauRegime::MuZero);
        assert_eq!(TauRegime::of(-0.1, 1.0), TauRegime::MuNegative);
        assert_eq!(TauRegime::of(0.0, 1.33), TauRegime::Gelling);
        assert_eq!(TauRegime::of(1.0, 1.0), TauRegime::MuPositive);
    }
}
