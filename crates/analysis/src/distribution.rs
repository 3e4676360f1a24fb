//! A binned cluster-mass distribution at one time, its moments and its
//! scaling function.

use crate::AnalysisError;

/// One bin: edges, representative mass and number per unit volume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinCount {
    /// Lower edge (monomer masses).
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Mean mass of the clusters in the bin (the pivot if unknown).
    pub m: f64,
    /// Number per unit volume in the bin.
    pub count: f64,
}

/// The distribution at time `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution {
    /// Time.
    pub t: f64,
    /// Bins, lowest mass first.
    pub bins: Vec<BinCount>,
}

/// One point of the scaling function: `x = m/s`, `φ = s² n_m / M1` (the
/// bin's average), and the bin's lower edge and width in x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingPoint {
    /// Scaled mass m/s.
    pub x: f64,
    /// φ(x).
    pub phi: f64,
    /// Lower edge of the bin in x, m_lo/s.
    pub x_lo: f64,
    /// Width of the bin in x, (m_hi − m_lo)/s.
    pub dx: f64,
}

impl Distribution {
    /// `M_p = Σ_b m_b^p N_b`.
    pub fn moment(&self, p: f64) -> f64 {
        self.bins.iter().map(|b| b.count * b.m.powf(p)).sum()
    }

    /// `s = M2/M1`, the weight-average mass (paper, below eq. 5).
    pub fn s(&self) -> Result<f64, AnalysisError> {
        let m1 = self.moment(1.0);
        if m1 > 0.0 {
            Ok(self.moment(2.0) / m1)
        } else {
            Err(AnalysisError::Empty { t: self.t })
        }
    }

    /// The scaling function `φ(x) = s² n_m / M1` at `x = m/s` for every bin
    /// with a positive count (ARCHITECTURE.md, "Units and conventions"; `∫ x φ dx = 1` when `m`
    /// is the bins' mean mass and `m1 = Σ m N`). `s` and `m1` are passed in
    /// so that an engine's exact moments can be used.
    pub fn scaling(&self, s: f64, m1: f64) -> Vec<ScalingPoint> {
        self.bins
            .iter()
            .filter(|b| b.count > 0.0)
            .map(|b| {
                let width = b.hi - b.lo;
                ScalingPoint {
                    x: b.m / s,
                    phi: s * s * (b.count / width) / m1,
                    x_lo: b.lo / s,
                    dx: width / s,
                }
            })
            .collect()
    }
}

/// `p_λ = ∫ x^λ φ dx` over a scaling curve (paper §IV).
pub fn scaling_moment(points: &[ScalingPoint], lambda: f64) -> f64 {
    points.iter().map(|p| p.x.powf(lambda) * p.phi * p.dx).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_function_is_normalised() {
        let bins: Vec<BinCount> = (1..200)
            .map(|k| BinCount {
                lo: k as f64 - 0.5,
                hi: k as f64 + 0.5,
                m: k as f64,
                count: (-(k as f64) / 20.0).exp(),
            })
            .collect();
        let d = Distribution { t: 1.0, bins };
        let s = d.s().unwrap();
        let pts = d.scaling(s, d.moment(1.0));
        assert!((scaling_moment(&pts, 1.0) - 1.0).abs() < 1e-12);
    }
}
