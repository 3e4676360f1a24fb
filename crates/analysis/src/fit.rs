//! Ordinary least squares for a straight line, with standard errors.

/// `y = intercept + slope·x` fitted by least squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineFit {
    /// Slope.
    pub slope: f64,
    /// Intercept.
    pub intercept: f64,
    /// Standard error of the slope from the residuals (0 for an exact fit,
    /// NaN with two points).
    pub slope_err: f64,
    /// Standard error of the intercept.
    pub intercept_err: f64,
    /// Number of points.
    pub n: usize,
}

/// Mean and standard error of the mean from `Σx`, `Σx²` and the count
/// (sample variance with n − 1; the error is NaN for a single value).
pub fn mean_se(sum: f64, sum2: f64, n: usize) -> (f64, f64) {
    let nf = n as f64;
    let mean = sum / nf;
    let var = if n > 1 {
        (sum2 - nf * mean * mean).max(0.0) / (nf - 1.0)
    } else {
        f64::NAN
    };
    (mean, (var / nf).sqrt())
}

/// Least-squares line through `(x, y)`; `None` with fewer than two distinct x.
pub fn fit_line(points: &[(f64, f64)]) -> Option<LineFit> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let rss: f64 = points
        .iter()
        .map(|p| (p.1 - intercept - slope * p.0).powi(2))
        .sum();
    let sigma2 = if n > 2 { rss / (nf - 2.0) } else { f64::NAN };
    Some(LineFit {
        slope,
        intercept,
        slope_err: (sigma2 / sxx).sqrt(),
        intercept_err: (sigma2 * (1.0 / nf + mx * mx / sxx)).sqrt(),
        n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_line() {
        let pts: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, 3.0 - 0.5 * i as f64)).collect();
        let f = fit_line(&pts).unwrap();
        assert!((f.slope + 0.5).abs() < 1e-14 && (f.intercept - 3.0).abs() < 1e-13);
        assert!(f.slope_err < 1e-12);
    }

    #[test]
    fn slope_error_matches_the_scatter() {
        // alternating residuals ±e around a line: the standard error is
        // σ/√Sxx with σ² = RSS/(n − 2)
        let e = 0.1;
        let pts: Vec<(f64, f64)> = (0..20)
            .map(|i| (i as f64, 2.0 * i as f64 + if i % 2 == 0 { e } else { -e }))
            .collect();
        let f = fit_line(&pts).unwrap();
        let sxx: f64 = (0..20).map(|i| (i as f64 - 9.5).powi(2)).sum();
        let rss: f64 = pts
            .iter()
            .map(|p| (p.1 - f.intercept - f.slope * p.0).powi(2))
            .sum();
        assert!((f.slope_err - (rss / 18.0 / sxx).sqrt()).abs() < 1e-15);
        assert!(f.slope_err > 0.0);
    }
}
