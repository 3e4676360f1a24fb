//! The growth law `ds/dt = w s^λ` (paper, below eq. 10) and the τ it predicts.

use crate::{AnalysisError, fit_line};
use serde::Serialize;

/// `ds/dt = w s^λ` fitted from `s(t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GrowthFit {
    /// λ.
    pub lambda: f64,
    /// Standard error of λ (NaN from two intervals).
    pub lambda_err: f64,
    /// w.
    pub w: f64,
    /// Number of time intervals used.
    pub n: usize,
}

/// Fits `ln(d ln s/dt) = ln w + (λ − 1) ln s` over successive outputs, with
/// `d ln s/dt ≈ Δln s/Δt` taken at the logarithmic mean `Δs/Δln s` of each
/// interval: exact for both s ∝ e^{wt} (λ = 1) and s = s0 + wt (λ = 0),
/// however far apart the outputs are.
pub fn fit_growth(ts: &[(f64, f64)]) -> Result<GrowthFit, AnalysisError> {
    let pts: Vec<(f64, f64)> = ts
        .windows(2)
        .filter(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1 && w[0].1 > 0.0)
        .map(|w| {
            let dl = w[1].1.ln() - w[0].1.ln();
            let s_lm = (w[1].1 - w[0].1) / dl;
            (s_lm.ln(), (dl / (w[1].0 - w[0].0)).ln())
        })
        .collect();
    if pts.len() < 2 {
        return Err(AnalysisError::TooFewTimes {
            what: "growth fit",
            found: ts.len(),
            needed: 3,
        });
    }
    let f = fit_line(&pts).expect("distinct s values");
    Ok(GrowthFit {
        lambda: f.slope + 1.0,
        lambda_err: f.slope_err,
        w: f.intercept.exp(),
        n: pts.len(),
    })
}

/// τ predicted by the scaling theory (paper §IV): `2 − p_λ/w` for μ = 0,
/// `2 + p_λ/w` for μ < 0.
pub fn predicted_tau(p_lambda: f64, w: f64, mu: f64) -> f64 {
    if mu < 0.0 {
        2.0 + p_lambda / w
    } else {
        2.0 - p_lambda / w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_exponential_and_linear_growth() {
        let exp: Vec<(f64, f64)> = [0.0f64, 1.0, 2.5, 4.0]
            .iter()
            .map(|&t| (t, (2.0 * t).exp()))
            .collect();
        let g = fit_growth(&exp).unwrap();
        assert!((g.lambda - 1.0).abs() < 1e-12 && (g.w - 2.0).abs() < 1e-12);
        let lin: Vec<(f64, f64)> = [0.0f64, 10.0, 50.0, 200.0]
            .iter()
            .map(|&t| (t, 1.0 + 0.5 * t))
            .collect();
        let g = fit_growth(&lin).unwrap();
        assert!(g.lambda.abs() < 1e-12 && (g.w - 0.5).abs() < 1e-12);
    }

    #[test]
    fn power_law_growth_is_recovered() {
        // ds/dt = w s^λ with λ = 0.6: s^{0.4} = 1 + 0.4 w t
        let (w, lambda) = (1.5, 0.6);
        let ts: Vec<(f64, f64)> = (0..8)
            .map(|k| {
                let t = 10f64.powf(k as f64 * 0.5);
                (t, (1.0 + (1.0 - lambda) * w * t).powf(1.0 / (1.0 - lambda)))
            })
            .collect();
        let g = fit_growth(&ts[3..]).unwrap();
        assert!((g.lambda - lambda).abs() < 0.01, "{}", g.lambda);
    }
}
