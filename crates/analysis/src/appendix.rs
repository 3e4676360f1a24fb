//! The linear-size distribution of the paper's appendix: with m ~ D^{d_f},
//! `[M(2)]⁻¹ dN/dD (D*)³` against `D/D*`, `D* = M(3)/M(2)`, collapses onto
//! one curve ψ when the mass distribution scales.

use crate::Distribution;
use serde::Serialize;

/// The linear-size distribution of one output, collapsed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearSizeCollapse {
    /// `M(2) = ∫ dN/dD D² dD`.
    pub m2: f64,
    /// `D* = M(3)/M(2)`.
    pub d_star: f64,
    /// `(D/D*, [M(2)]⁻¹ dN/dD (D*)³)` per bin with clusters.
    pub points: Vec<(f64, f64)>,
}

/// Converts mass bins to linear size `D = m^{1/d_f}` (bin edges likewise)
/// and collapses the distribution as the appendix prescribes.
pub fn linear_size_collapse(dist: &Distribution, df: f64) -> LinearSizeCollapse {
    let size = |m: f64| m.powf(1.0 / df);
    let moment = |b: i32| -> f64 {
        dist.bins
            .iter()
            .map(|bin| bin.count * size(bin.m).powi(b))
            .sum()
    };
    let (m2, m3) = (moment(2), moment(3));
    let d_star = m3 / m2;
    let points = dist
        .bins
        .iter()
        .filter(|b| b.count > 0.0)
        .map(|b| {
            let dn_dd = b.count / (size(b.hi) - size(b.lo));
            (size(b.m) / d_star, dn_dd * d_star.powi(3) / m2)
        })
        .collect();
    LinearSizeCollapse { m2, d_star, points }
}
