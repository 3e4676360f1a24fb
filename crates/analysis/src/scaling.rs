//! Fits to the scaling function: τ at small x, the shape there, the tail,
//! and the collapse of several times.

use crate::{AnalysisError, ScalingPoint, fit_line};
use serde::{Deserialize, Serialize};

/// A closed interval of x = m/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Window {
    fn contains(&self, x: f64) -> bool {
        x >= self.lo && x <= self.hi
    }
}

pub(crate) fn in_window<'a>(
    points: &'a [ScalingPoint],
    w: Window,
) -> impl Iterator<Item = &'a ScalingPoint> + 'a {
    points
        .iter()
        .filter(move |p| w.contains(p.x) && p.phi > 0.0)
}

/// The small-x power law `φ ~ x^{−τ}` fitted over a window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TauFit {
    /// τ = −d ln φ / d ln x (least squares).
    pub tau: f64,
    /// Standard error of τ from the residuals.
    pub tau_err: f64,
    /// The window fitted.
    pub window: Window,
    /// Number of bins in it.
    pub n: usize,
}

/// Least-squares slope of `ln φ` against `ln x` over `window` (at least 3 bins).
pub fn fit_tau(points: &[ScalingPoint], window: Window) -> Result<TauFit, AnalysisError> {
    let pts: Vec<(f64, f64)> = in_window(points, window)
        .map(|p| (p.x.ln(), p.phi.ln()))
        .collect();
    let too_few = || AnalysisError::TooFewPoints {
        what: "tau fit",
        axis: "x",
        found: pts.len(),
        needed: 3,
        lo: window.lo,
        hi: window.hi,
    };
    if pts.len() < 3 {
        return Err(too_few());
    }
    let f = fit_line(&pts).ok_or_else(too_few)?;
    Ok(TauFit {
        tau: -f.slope,
        tau_err: f.slope_err,
        window,
        n: pts.len(),
    })
}

/// The local exponent `−d ln φ / d ln x` between neighbouring bins, at the
/// geometric mean of their x.
pub fn local_slopes(points: &[ScalingPoint]) -> Vec<(f64, f64)> {
    points
        .windows(2)
        .filter(|w| w[0].phi > 0.0 && w[1].phi > 0.0)
        .map(|w| {
            let x = (w[0].x * w[1].x).sqrt();
            let slope = -(w[1].phi.ln() - w[0].phi.ln()) / (w[1].x.ln() - w[0].x.ln());
            (x, slope)
        })
        .collect()
}

/// The shape of φ at small x (paper §IV).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "kebab-case")]
pub enum SmallXShape {
    /// φ grows without bound as x → 0 (μ = 0): a divergent power law.
    PowerLaw,
    /// φ rises from zero to a maximum at `x_max`, then decays (μ < 0).
    Bell {
        /// Position of the maximum.
        x_max: f64,
    },
}

impl SmallXShape {
    /// `"power-law"` or `"bell"`.
    pub fn name(&self) -> &'static str {
        match self {
            SmallXShape::PowerLaw => "power-law",
            SmallXShape::Bell { .. } => "bell",
        }
    }
}

/// Classifies φ over `window` (small x): bell-shaped if its maximum there
/// lies inside the window, with φ at the window's low end at least 5% below
/// it; a divergent power law if φ keeps rising towards the low end.
pub fn small_x_shape(
    points: &[ScalingPoint],
    window: Window,
) -> Result<SmallXShape, AnalysisError> {
    let pts: Vec<&ScalingPoint> = in_window(points, window).collect();
    if pts.len() < 3 {
        return Err(AnalysisError::TooFewPoints {
            what: "small-x shape",
            axis: "x",
            found: pts.len(),
            needed: 3,
            lo: window.lo,
            hi: window.hi,
        });
    }
    let (imax, pmax) = pts
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.phi.total_cmp(&b.1.phi))
        .unwrap();
    if imax > 0 && pts[0].phi < 0.95 * pmax.phi {
        Ok(SmallXShape::Bell { x_max: pmax.x })
    } else {
        Ok(SmallXShape::PowerLaw)
    }
}

/// The large-x tail `φ ~ x^{−θ} e^{−δx}` (paper eq. 14).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TailFit {
    /// θ.
    pub theta: f64,
    /// δ.
    pub delta: f64,
    /// Standard error of θ.
    pub theta_err: f64,
    /// Standard error of δ.
    pub delta_err: f64,
    /// The window fitted.
    pub window: Window,
    /// Number of bins in it.
    pub n: usize,
}

/// φ at bin centres: a bin average `φ̄` over a bin of width Δx where φ falls
/// locally as `e^{−g x}` equals `φ(x_c)·sinh(u)/u`, `u = gΔx/2`; `g` comes from
/// the neighbouring bins. Without this, the steep tail of wide geometric
/// bins (gΔx ~ 2 at x ~ 8 for the constant kernel) biases θ by ~0.05.
fn centred(points: &[ScalingPoint]) -> Vec<(f64, f64)> {
    let good: Vec<&ScalingPoint> = points.iter().filter(|p| p.phi > 0.0).collect();
    (0..good.len())
        .map(|k| {
            let p = good[k];
            let xc = p.x_lo + 0.5 * p.dx;
            let (a, b) = (good[k.saturating_sub(1)], good[(k + 1).min(good.len() - 1)]);
            let span = (b.x_lo + 0.5 * b.dx) - (a.x_lo + 0.5 * a.dx);
            let g = if span > 0.0 {
                -(b.phi.ln() - a.phi.ln()) / span
            } else {
                0.0
            };
            let u = 0.5 * g * p.dx;
            let factor = if u.abs() > 1e-8 { u / u.sinh() } else { 1.0 };
            (xc, p.phi * factor)
        })
        .collect()
}

/// Fits `ln φ = c − θ ln x − δ x` by linear least squares over `window`
/// (at least 4 bins), with φ taken at bin centres (`centred`): the
/// integrated form of `−d ln φ/dx = δ + θ/x`, which does not amplify noise
/// by differencing.
pub fn fit_tail(points: &[ScalingPoint], window: Window) -> Result<TailFit, AnalysisError> {
    let pts: Vec<(f64, f64)> = centred(points)
        .into_iter()
        .filter(|&(x, _)| window.contains(x))
        .map(|(x, phi)| (x, phi.ln()))
        .collect();
    let n = pts.len();
    let too_few = AnalysisError::TooFewPoints {
        what: "tail fit",
        axis: "x",
        found: n,
        needed: 4,
        lo: window.lo,
        hi: window.hi,
    };
    if n < 4 {
        return Err(too_few);
    }
    // regressors [1, −ln x, −x]
    let rows: Vec<[f64; 3]> = pts.iter().map(|&(x, _)| [1.0, -x.ln(), -x]).collect();
    let mut ata = [[0.0; 3]; 3];
    let mut aty = [0.0; 3];
    for (r, &(_, y)) in rows.iter().zip(&pts) {
        for a in 0..3 {
            aty[a] += r[a] * y;
            for b in 0..3 {
                ata[a][b] += r[a] * r[b];
            }
        }
    }
    let Some(inv) = invert3(ata) else {
        return Err(too_few);
    };
    let beta: [f64; 3] = std::array::from_fn(|a| (0..3).map(|b| inv[a][b] * aty[b]).sum());
    let rss: f64 = rows
        .iter()
        .zip(&pts)
        .map(|(r, &(_, y))| (y - (0..3).map(|a| r[a] * beta[a]).sum::<f64>()).powi(2))
        .sum();
    let sigma2 = if n > 3 {
        rss / (n as f64 - 3.0)
    } else {
        f64::NAN
    };
    Ok(TailFit {
        theta: beta[1],
        delta: beta[2],
        theta_err: (sigma2 * inv[1][1]).sqrt(),
        delta_err: (sigma2 * inv[2][2]).sqrt(),
        window,
        n,
    })
}

fn invert3(m: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c = |r: usize, k: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        m[r1][k1] * m[r2][k2] - m[r1][k2] * m[r2][k1]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // inverse = adjugate / det, adj[a][b] = cofactor(b, a)
    Some(std::array::from_fn(|a| {
        std::array::from_fn(|b| c(b, a) / det)
    }))
}

/// `∫_x^∞ φ dx'` at each bin's lower edge in x (paper fig. 2, right).
pub fn cumulative_tail(points: &[ScalingPoint]) -> Vec<(f64, f64)> {
    let mut acc = 0.0;
    let mut out: Vec<(f64, f64)> = points
        .iter()
        .rev()
        .map(|p| {
            acc += p.phi * p.dx;
            (p.x - 0.5 * p.dx, acc)
        })
        .collect();
    out.reverse();
    out
}

/// How far apart the curves of several times lie: the RMS over a
/// log-spaced x grid in `window` of the standard deviation of `ln φ`
/// between curves (each interpolated linearly in `ln x`). Returns
/// `(spread, grid points used)`.
pub fn collapse_spread(
    curves: &[Vec<ScalingPoint>],
    window: Window,
) -> Result<(f64, usize), AnalysisError> {
    if curves.len() < 2 {
        return Err(AnalysisError::TooFewTimes {
            what: "collapse spread",
            found: curves.len(),
            needed: 2,
        });
    }
    let n_grid = 24;
    let (l0, l1) = (window.lo.ln(), window.hi.ln());
    let mut sum = 0.0;
    let mut used = 0;
    for g in 0..n_grid {
        let lx = l0 + (l1 - l0) * g as f64 / (n_grid - 1) as f64;
        let values: Vec<f64> = curves.iter().filter_map(|c| interp_log(c, lx)).collect();
        if values.len() >= 2 {
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let var =
                values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64;
            sum += var;
            used += 1;
        }
    }
    if used == 0 {
        // where at least two curves overlap: the second-widest low end to
        // the second-widest high end
        let mut los: Vec<f64> = curves.iter().filter_map(|c| first_x(c)).collect();
        let mut his: Vec<f64> = curves.iter().filter_map(|c| last_x(c)).collect();
        los.sort_by(f64::total_cmp);
        his.sort_by(|a, b| b.total_cmp(a));
        return Err(AnalysisError::WindowMissesData {
            what: "collapse spread",
            axis: "x",
            lo: window.lo,
            hi: window.hi,
            data_lo: los.get(1).copied().unwrap_or(f64::NAN),
            data_hi: his.get(1).copied().unwrap_or(f64::NAN),
            hint: " where two outputs overlap: none of the 24 log-spaced points of the window falls there; give a window inside that range",
        });
    }
    Ok(((sum / used as f64).sqrt(), used))
}

/// The smallest x with φ > 0 of a curve.
fn first_x(curve: &[ScalingPoint]) -> Option<f64> {
    curve.iter().find(|p| p.phi > 0.0).map(|p| p.x)
}

/// The largest x with φ > 0 of a curve.
fn last_x(curve: &[ScalingPoint]) -> Option<f64> {
    curve.iter().rev().find(|p| p.phi > 0.0).map(|p| p.x)
}

/// ln φ at ln x by linear interpolation in (ln x, ln φ); None outside the curve.
fn interp_log(curve: &[ScalingPoint], lx: f64) -> Option<f64> {
    let pts: Vec<(f64, f64)> = curve
        .iter()
        .filter(|p| p.phi > 0.0)
        .map(|p| (p.x.ln(), p.phi.ln()))
        .collect();
    let k = pts.partition_point(|p| p.0 < lx);
    if k == 0 || k == pts.len() {
        return (k < pts.len() && pts[k].0 == lx).then(|| pts[k].1);
    }
    let (a, b) = (pts[k - 1], pts[k]);
    Some(a.1 + (b.1 - a.1) * (lx - a.0) / (b.0 - a.0))
}

#[cfg(test)]
mod tests {
    use super::{ScalingPoint, interp_log};

    fn point(x: f64, phi: f64) -> ScalingPoint {
        ScalingPoint {
            x,
            phi,
            x_lo: 0.9 * x,
            dx: 0.2 * x,
        }
    }

    /// ln φ interpolated linearly in (ln x, ln φ): φ = 1/x through x = 1, 2,
    /// 4 gives ln φ = −ln x at every x of [1, 4], its two ends included, and
    /// nothing outside.
    #[test]
    fn interpolation_holds_at_the_ends_of_the_curve() {
        let curve = [point(1.0, 1.0), point(2.0, 0.5), point(4.0, 0.25)];
        for x in [1.0f64, 1.5, 2.0, 3.0, 4.0] {
            let got = interp_log(&curve, x.ln()).unwrap();
            assert!((got + x.ln()).abs() < 1e-12, "x = {x}: {got}");
        }
        assert_eq!(interp_log(&curve, 0.5f64.ln()), None);
        assert_eq!(interp_log(&curve, 5.0f64.ln()), None);
    }
}
