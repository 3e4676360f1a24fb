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

/// One bin of a size spectrum: maximum dimensions `[lo, hi]` around `d`
/// and the number per unit volume per unit size `dndd` (any consistent
/// units: the collapse is scale free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeBin {
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// The bin's size.
    pub d: f64,
    /// dN/dD in the bin.
    pub dndd: f64,
}

/// A measured size spectrum collapsed as the paper's appendix prescribes:
/// M(k) = Σ dN/dD D^k ΔD over the bins, D* = M(3)/M(2), and the points
/// `(D/D*, [M(2)]⁻¹ dN/dD (D*)³)` of the bins with clusters. For spectra
/// that scale, dN/dD = M(2) D*⁻³ ψ(D/D*), every level falls on one ψ.
pub fn spectrum_collapse(bins: &[SizeBin]) -> LinearSizeCollapse {
    let moment = |k: i32| -> f64 {
        bins.iter()
            .map(|b| b.dndd * b.d.powi(k) * (b.hi - b.lo))
            .sum()
    };
    let (m2, m3) = (moment(2), moment(3));
    let d_star = m3 / m2;
    let points = bins
        .iter()
        .filter(|b| b.dndd > 0.0)
        .map(|b| (b.d / d_star, b.dndd * d_star.powi(3) / m2))
        .collect();
    LinearSizeCollapse { m2, d_star, points }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exponential spectra A e^{−D/λ} scale exactly: M(2) = 2Aλ³, M(3) =
    /// 6Aλ⁴, D* = 3λ, ψ(y) = 13.5 e^{−3y} whatever A and λ. On 400 log bins
    /// over [10⁻³ λ, 40 λ] (midpoint sums) D* is 3λ to 1e-9 and ψ within
    /// 3e-4 of 13.5 e^{−3y} below y = 5 (measured 1.7e-10 and 5.8e-5).
    #[test]
    fn exponential_spectra_collapse_onto_the_exact_psi() {
        for (a, lambda) in [(1e8, 1e-4_f64), (3e5, 2.5e-3)] {
            let n = 400;
            let (l0, l1) = ((1e-3 * lambda).ln(), (40.0 * lambda).ln());
            let bins: Vec<SizeBin> = (0..n)
                .map(|k| {
                    let lo = (l0 + (l1 - l0) * k as f64 / n as f64).exp();
                    let hi = (l0 + (l1 - l0) * (k + 1) as f64 / n as f64).exp();
                    let d = 0.5 * (lo + hi);
                    SizeBin {
                        lo,
                        hi,
                        d,
                        dndd: a * (-d / lambda).exp(),
                    }
                })
                .collect();
            let c = spectrum_collapse(&bins);
            assert!(
                (c.d_star / (3.0 * lambda) - 1.0).abs() < 1e-9,
                "{}",
                c.d_star
            );
            for (y, psi) in c.points.iter().filter(|p| p.0 < 5.0) {
                let exact = 13.5 * (-3.0 * y).exp();
                assert!(
                    (psi / exact - 1.0).abs() < 3e-4,
                    "y = {y}: {psi} against {exact}"
                );
            }
        }
    }
}
