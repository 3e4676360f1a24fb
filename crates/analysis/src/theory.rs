//! Kernel exponents and the self-consistent fractal dimension
//! (paper eqs. 8–11).

use serde::Serialize;

/// The exponents of a kernel: homogeneity λ (`K(ci, cj) = c^λ K(i, j)`) and
/// μ, ν of `K(i, j) ~ i^μ j^ν` for `1 ≪ i ≪ j` (paper eq. 8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Exponents {
    /// λ = μ + ν for the kernels here.
    pub lambda: f64,
    /// μ.
    pub mu: f64,
    /// ν.
    pub nu: f64,
}

/// The exponents measured numerically from any kernel: λ from a scaling by
/// c = 10 at (3, 7); μ and ν as logarithmic derivatives at i = 10,
/// j = 10^{200}, where corrections of relative order (i/j)^{|μ|} are gone
/// unless |μ| < 0.01.
pub fn numerical_exponents(kernel: impl Fn(f64, f64) -> f64) -> Exponents {
    let c = 10f64;
    let lambda = (kernel(3.0 * c, 7.0 * c) / kernel(3.0, 7.0)).ln() / c.ln();
    let (i, j) = (10.0, 1e200);
    let k0 = kernel(i, j);
    let mu = (kernel(i * c, j) / k0).ln() / c.ln();
    let nu = (kernel(i, j * c) / k0).ln() / c.ln();
    Exponents { lambda, mu, nu }
}

/// The closed forms for the differential-sedimentation kernel:
/// μ = min(0, α − 1/d_f) (eq. 9), ν = max(α + 1/d_f, 2/d_f) (eq. 10),
/// λ = α + 1/d_f.
pub fn diffsed_exponents(alpha: f64, df: f64) -> Exponents {
    Exponents {
        lambda: alpha + 1.0 / df,
        mu: (alpha - 1.0 / df).min(0.0),
        nu: (alpha + 1.0 / df).max(2.0 / df),
    }
}

/// Where ν sits relative to 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// ν < 1: a relatively monodisperse distribution.
    NuBelowOne,
    /// ν = 1: the self-organised state of the paper.
    NuEqualsOne,
    /// ν > 1: the mean-field equations gel instantly (Van Dongen 1987).
    NuAboveOne,
}

impl Regime {
    /// The regime of a given ν (|ν − 1| ≤ 1e-9 counts as ν = 1).
    pub fn of(nu: f64) -> Self {
        if (nu - 1.0).abs() <= 1e-9 {
            Regime::NuEqualsOne
        } else if nu < 1.0 {
            Regime::NuBelowOne
        } else {
            Regime::NuAboveOne
        }
    }
}

/// The fractal dimension that makes ν(α, d_f) = 1, found by bisection on
/// d_f ∈ [1, 3] (ν decreases with d_f); 3 when even d_f = 3 leaves ν > 1
/// (α > ⅔). Paper eq. 11 gives it in closed form, max[2, 1/(1 − α)]; this
/// solves the condition instead, and the tests compare the two.
pub fn self_consistent_df(alpha: f64) -> f64 {
    let g = |d: f64| diffsed_exponents(alpha, d).nu - 1.0;
    if g(3.0) > 0.0 {
        return 3.0;
    }
    let (mut lo, mut hi) = (1.0, 3.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    // the largest d with ν = 1 would be ambiguous only where ν is flat; ν is
    // strictly decreasing, so the root is unique
    hi
}

/// The small-x shape the theory expects (paper §IV): bell-shaped for μ < 0,
/// a divergent power law for μ = 0 and ν ≤ 1; none for ν > 1.
pub fn expected_shape(e: &Exponents) -> &'static str {
    if e.nu > 1.0 + 1e-9 {
        "instant-gelation"
    } else if e.mu < 0.0 {
        "bell"
    } else {
        "power-law"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diffsed(alpha: f64, df: f64) -> impl Fn(f64, f64) -> f64 {
        move |x: f64, y: f64| {
            let a = alpha - 1.0 / df;
            let s = x.powf(1.0 / df) + y.powf(1.0 / df);
            (x.powf(a) - y.powf(a)).abs() * s * s
        }
    }

    #[test]
    fn numerical_exponents_match_the_closed_forms() {
        for alpha in [0.3f64, 0.4, 0.55, 0.6, 0.65, 0.8] {
            for df in [1.8f64, 2.0, 2.5, 3.0] {
                if (alpha - 1.0 / df).abs() < 0.05 {
                    continue; // μ ≈ 0⁻: corrections (i/j)^{|μ|} decay too slowly
                }
                let n = numerical_exponents(diffsed(alpha, df));
                let c = diffsed_exponents(alpha, df);
                for (a, b, what) in [
                    (n.lambda, c.lambda, "λ"),
                    (n.mu, c.mu, "μ"),
                    (n.nu, c.nu, "ν"),
                ] {
                    assert!(
                        (a - b).abs() < 1e-6,
                        "α={alpha} d_f={df}: {what} {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn numerical_exponents_of_the_exact_kernels() {
        #[allow(clippy::type_complexity)]
        let cases: [(fn(f64, f64) -> f64, [f64; 3]); 3] = [
            (|_, _| 1.0, [0.0, 0.0, 0.0]),
            (|x, y| x + y, [1.0, 0.0, 1.0]),
            (|x, y| x * y, [2.0, 1.0, 1.0]),
        ];
        for (k, [l, m, n]) in cases {
            let e = numerical_exponents(k);
            assert!(
                (e.lambda - l).abs() < 1e-9 && (e.mu - m).abs() < 1e-9 && (e.nu - n).abs() < 1e-9
            );
        }
    }

    #[test]
    fn self_consistent_df_solves_nu_equal_one() {
        for k in 0..=70 {
            let alpha = 0.01 * k as f64;
            let df = self_consistent_df(alpha);
            let closed = if alpha <= 2.0 / 3.0 {
                (1.0 / (1.0 - alpha)).max(2.0)
            } else {
                3.0
            };
            assert!((df - closed).abs() < 1e-12, "α = {alpha}: {df} vs {closed}");
            let regime = Regime::of(diffsed_exponents(alpha, df).nu);
            let want = if alpha > 2.0 / 3.0 + 1e-12 {
                Regime::NuAboveOne
            } else {
                Regime::NuEqualsOne
            };
            assert_eq!(regime, want, "α = {alpha}");
        }
    }

    #[test]
    fn expected_shapes_follow_mu() {
        // α < ½ with d_f = 2: μ = α − ½ < 0, bell; α > ½: μ = 0, power law
        assert_eq!(expected_shape(&diffsed_exponents(0.4, 2.0)), "bell");
        assert_eq!(
            expected_shape(&diffsed_exponents(0.55, 1.0 / 0.45)),
            "power-law"
        );
        assert_eq!(
            expected_shape(&diffsed_exponents(0.8, 3.0)),
            "instant-gelation"
        );
    }
}
