//! Gauss–Legendre quadrature on sub-intervals, used to build the pair tables.

/// 4-point Gauss–Legendre nodes on [−1, 1] (exact for polynomials of degree ≤ 7).
const NODES: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const WEIGHTS: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// Calls `f(x, w)` for the Gauss–Legendre nodes and weights on `[a, b]`.
#[inline]
pub fn gauss_legendre(a: f64, b: f64, mut f: impl FnMut(f64, f64)) {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    for (x, w) in NODES.iter().zip(WEIGHTS.iter()) {
        f(mid + half * x, half * w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_degree_seven() {
        let mut s = 0.0;
        gauss_legendre(1.0, 3.0, |x, w| s += w * x.powi(7));
        assert!((s - (3f64.powi(8) - 1.0) / 8.0).abs() < 1e-11);
    }
}
