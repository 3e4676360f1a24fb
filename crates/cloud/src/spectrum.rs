//! Size spectra: number concentrations per unit size (in D, m) or per unit
//! mass (in m, kg), as starting points of a run and as data to compare, with
//! their partial moments in closed form so that a projection on a mass grid
//! conserves number and mass to rounding.
//!
//! | spectrum | n(x) (m⁻³ per unit of x) |
//! |---|---|
//! | exponential | N λ e^{−λx} |
//! | gamma | N λ^{μ+1} x^μ e^{−λx}/Γ(μ+1) |
//! | log-normal | N/(x s √(2π)) exp(−(ln x − ln x_g)²/(2s²)), s = ln σ_g |
//! | table | linear between the rows (x_k, n_k), zero outside |
//!
//! with the partial moments ∫_lo^hi x^k n dx (real k ≥ 0):
//! gamma N Γ(μ+k+1)/(Γ(μ+1) λ^k) [P(μ+k+1, λx)]_lo^hi with the regularised
//! incomplete gamma P (its complement Q in the upper tail, so a far tail
//! keeps its digits); log-normal N x_g^k e^{k²s²/2} [Φ((ln x − ln x_g)/s − ks)]_lo^hi
//! (Φ from erfc on the side of the tail); the table exactly per row interval
//! for k = 0 and by 8-point Gauss–Legendre on pieces of ratio ≤ 1.5 (error
//! below 10⁻¹⁵ relative, x^k being analytic at distance > 2.5 half-widths).

use crate::mass_dimension::MassDimension;
use crate::{CloudError, RowProblem, Units};
use pxfm::{f_erfc, f_gamma_p, f_gamma_q, f_lgamma};

/// The size variable of a spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variable {
    /// Maximum dimension D, m (n in m⁻⁴).
    Diameter,
    /// Mass m, kg (n in m⁻³ kg⁻¹).
    Mass,
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Gamma { shape: f64, slope: f64 },
    LogNormal { median: f64, sigma: f64 },
    Table { x: Vec<f64>, n: Vec<f64> },
}

/// A size spectrum in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    variable: Variable,
    total: f64,
    shape: Shape,
}

fn positive(parameter: &'static str, value: f64) -> Result<f64, CloudError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CloudError::InvalidParameter {
            parameter,
            value,
            expected: "a finite positive number",
        })
    }
}

/// Φ(b) − Φ(a) for a ≤ b (standard normal), from erfc on the side of the
/// tail so that both far tails keep their digits.
fn normal_interval(a: f64, b: f64) -> f64 {
    let r = std::f64::consts::FRAC_1_SQRT_2;
    if a >= 0.0 {
        0.5 * (f_erfc(a * r) - f_erfc(b * r))
    } else if b <= 0.0 {
        0.5 * (f_erfc(-b * r) - f_erfc(-a * r))
    } else {
        1.0 - 0.5 * (f_erfc(-a * r) + f_erfc(b * r))
    }
}

/// P(a, hi) − P(a, lo), from Q in the upper tail.
fn gamma_interval(a: f64, lo: f64, hi: f64) -> f64 {
    if lo >= a {
        f_gamma_q(a, lo)
            - if hi.is_finite() {
                f_gamma_q(a, hi)
            } else {
                0.0
            }
    } else {
        let p_hi = if hi.is_finite() {
            f_gamma_p(a, hi)
        } else {
            1.0
        };
        p_hi - if lo > 0.0 { f_gamma_p(a, lo) } else { 0.0 }
    }
}

/// Nodes and weights of 8-point Gauss–Legendre on [−1, 1] (positive half).
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_3),
];

/// ∫_a^b x^k (c0 + c1 x) dx for 0 < a ≤ b, Gauss–Legendre on pieces of
/// ratio ≤ 1.5.
fn linear_moment(k: f64, a: f64, b: f64, c0: f64, c1: f64) -> f64 {
    let pieces = ((b / a).ln() / 1.5f64.ln()).ceil().max(1.0) as usize;
    let ratio = (b / a).powf(1.0 / pieces as f64);
    let mut sum = 0.0;
    let mut lo = a;
    for p in 0..pieces {
        let hi = if p + 1 == pieces { b } else { lo * ratio };
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        for &(t, w) in &GL8 {
            for x in [mid - half * t, mid + half * t] {
                sum += w * half * x.powf(k) * (c0 + c1 * x);
            }
        }
        lo = hi;
    }
    sum
}

impl Spectrum {
    /// The exponential spectrum N λ e^{−λx}: N in m⁻³, λ in 1/(unit of x).
    pub fn exponential(variable: Variable, total: f64, slope: f64) -> Result<Self, CloudError> {
        Self::gamma(variable, total, 0.0, slope)
    }

    /// The gamma spectrum N λ^{μ+1} x^μ e^{−λx}/Γ(μ+1), μ > −1.
    pub fn gamma(
        variable: Variable,
        total: f64,
        shape: f64,
        slope: f64,
    ) -> Result<Self, CloudError> {
        let total = positive("the spectrum's total number", total)?;
        let slope = positive("the spectrum's slope", slope)?;
        if !(shape.is_finite() && shape > -1.0) {
            return Err(CloudError::InvalidParameter {
                parameter: "the gamma spectrum's shape",
                value: shape,
                expected: "a finite number above -1",
            });
        }
        Ok(Spectrum {
            variable,
            total,
            shape: Shape::Gamma { shape, slope },
        })
    }

    /// The log-normal spectrum of total N, median x_g (unit of x) and
    /// geometric standard deviation σ_g > 1.
    pub fn log_normal(
        variable: Variable,
        total: f64,
        median: f64,
        sigma: f64,
    ) -> Result<Self, CloudError> {
        let total = positive("the spectrum's total number", total)?;
        let median = positive("the log-normal spectrum's median", median)?;
        if !(sigma.is_finite() && sigma > 1.0) {
            return Err(CloudError::InvalidParameter {
                parameter: "the log-normal spectrum's geometric standard deviation",
                value: sigma,
                expected: "a finite number above 1",
            });
        }
        Ok(Spectrum {
            variable,
            total,
            shape: Shape::LogNormal { median, sigma },
        })
    }

    /// A tabulated spectrum from rows (x_k increasing, n_k ≥ 0), SI units;
    /// checked as [`Spectrum::from_csv`] checks a file's.
    pub fn table(variable: Variable, rows: &[(f64, f64)]) -> Result<Self, CloudError> {
        let mut x = Vec::with_capacity(rows.len());
        let mut n = Vec::with_capacity(rows.len());
        for (i, &(a, b)) in rows.iter().enumerate() {
            crate::table::check_row(variable, i + 1, a, b, x.last().copied())?;
            x.push(a);
            n.push(b);
        }
        let s = Spectrum {
            variable,
            total: 0.0,
            shape: Shape::Table { x, n },
        };
        let total = s.partial_moment(0.0, 0.0, f64::INFINITY);
        if rows.len() < 2 || total.is_nan() || total <= 0.0 {
            return Err(CloudError::TableEmpty {
                rows: rows.len(),
                total,
            });
        }
        Ok(Spectrum { total, ..s })
    }

    /// The size variable.
    pub fn variable(&self) -> Variable {
        self.variable
    }

    /// The total number concentration N, m⁻³.
    pub fn total_number(&self) -> f64 {
        self.total
    }

    /// The sizes (or masses) outside which the spectrum is zero, SI: a
    /// table's first and last rows, (0, ∞) for the closed forms.
    pub fn support(&self) -> (f64, f64) {
        match &self.shape {
            Shape::Table { x, .. } => (x[0], x[x.len() - 1]),
            _ => (0.0, f64::INFINITY),
        }
    }

    /// n(x), m⁻³ per unit of x.
    pub fn density(&self, x: f64) -> f64 {
        match &self.shape {
            Shape::Gamma { shape, slope } => {
                if x <= 0.0 {
                    return if *shape == 0.0 && x == 0.0 {
                        self.total * slope
                    } else {
                        0.0
                    };
                }
                let ln =
                    (shape + 1.0) * slope.ln() + shape * x.ln() - slope * x - f_lgamma(shape + 1.0);
                self.total * ln.exp()
            }
            Shape::LogNormal { median, sigma } => {
                if x <= 0.0 {
                    return 0.0;
                }
                let s = sigma.ln();
                let z = (x / median).ln() / s;
                self.total * (-0.5 * z * z).exp() / (x * s * (2.0 * std::f64::consts::PI).sqrt())
            }
            Shape::Table { x: xs, n } => {
                if x < xs[0] || x > xs[xs.len() - 1] {
                    return 0.0;
                }
                let i = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
                let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
                n[i - 1] + t * (n[i] - n[i - 1])
            }
        }
    }

    /// ∫_lo^hi x^k n(x) dx (SI), for k ≥ 0 and 0 ≤ lo ≤ hi ≤ ∞.
    pub fn partial_moment(&self, k: f64, lo: f64, hi: f64) -> f64 {
        assert!(
            k >= 0.0 && lo >= 0.0 && hi >= lo,
            "partial moment of order {k} over [{lo}, {hi}]"
        );
        match &self.shape {
            Shape::Gamma { shape, slope } => {
                let a = shape + k + 1.0;
                let coef = (f_lgamma(a) - f_lgamma(shape + 1.0) - k * slope.ln()).exp();
                self.total * coef * gamma_interval(a, slope * lo, slope * hi)
            }
            Shape::LogNormal { median, sigma } => {
                let s = sigma.ln();
                let z = |x: f64| (x / median).ln() / s - k * s;
                let coef = (k * median.ln() + 0.5 * k * k * s * s).exp();
                self.total * coef * normal_interval(z(lo), z(hi))
            }
            Shape::Table { x, n } => table_moment(x, n, k, lo, hi),
        }
    }

    /// ∫_lo^hi n(x) dx, the number in [lo, hi], m⁻³.
    pub fn number_between(&self, lo: f64, hi: f64) -> f64 {
        self.partial_moment(0.0, lo, hi)
    }

    /// The size below which a fraction `u` ∈ (0, 1) of the number lies
    /// (for drawing monomers), by bisection of the cumulative number to
    /// the last bit.
    pub fn quantile(&self, u: f64) -> f64 {
        assert!(u > 0.0 && u < 1.0, "quantile of {u}");
        let target = u * self.total;
        let (mut lo, mut hi) = match &self.shape {
            Shape::Gamma { slope, .. } => (0.0, 1e3 / slope),
            Shape::LogNormal { median, sigma } => (0.0, median * sigma.powi(40)),
            Shape::Table { x, .. } => (x[0], x[x.len() - 1]),
        };
        for _ in 0..2000 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.number_between(0.0, mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// This spectrum in a run's units, for the projection on its mass grid.
    /// A spectrum in D needs the mass–dimension relation that maps sizes to
    /// masses (for monomers drawn from it, [`crate::Crystal::mass_dimension`]).
    pub fn in_model_units(
        &self,
        relation: Option<MassDimension>,
        units: &Units,
    ) -> Result<ModelSpectrum<'_>, CloudError> {
        if self.variable == Variable::Diameter && relation.is_none() {
            return Err(CloudError::Missing {
                quantity: "a mass-dimension relation",
                alternative: "a spectrum in mass",
            });
        }
        Ok(ModelSpectrum {
            spectrum: self,
            relation,
            mass_kg: units.mass_kg,
            number_per_m3: units.number_per_m3,
        })
    }
}

/// The partial moment of a table (linear between rows, zero outside).
fn table_moment(x: &[f64], n: &[f64], k: f64, lo: f64, hi: f64) -> f64 {
    let mut sum = 0.0;
    for i in 1..x.len() {
        let (a, b) = (x[i - 1].max(lo), x[i].min(hi));
        if a >= b {
            continue;
        }
        let c1 = (n[i] - n[i - 1]) / (x[i] - x[i - 1]);
        let at = |v: f64| n[i - 1] + c1 * (v - x[i - 1]);
        sum += if k == 0.0 {
            0.5 * (at(a) + at(b)) * (b - a)
        } else {
            linear_moment(k, a, b, n[i - 1] - c1 * x[i - 1], c1)
        };
    }
    sum
}

/// A spectrum in a run's units: masses in units of `mass_kg`, numbers per
/// unit volume in units of `number_per_m3`.
#[derive(Debug, Clone, Copy)]
pub struct ModelSpectrum<'a> {
    spectrum: &'a Spectrum,
    relation: Option<MassDimension>,
    mass_kg: f64,
    number_per_m3: f64,
}

impl ModelSpectrum<'_> {
    /// The size-variable bounds of the model masses [m_lo, m_hi].
    fn bounds(&self, m_lo: f64, m_hi: f64) -> (f64, f64) {
        let kg = |m: f64| m * self.mass_kg;
        match (self.spectrum.variable, self.relation) {
            (Variable::Diameter, Some(r)) => (r.diameter(kg(m_lo)), r.diameter(kg(m_hi))),
            _ => (kg(m_lo), kg(m_hi)),
        }
    }

    /// The number per unit volume with masses in [m_lo, m_hi] (model units).
    pub fn number_in(&self, m_lo: f64, m_hi: f64) -> f64 {
        let (a, b) = self.bounds(m_lo, m_hi);
        self.spectrum.number_between(a, b) / self.number_per_m3
    }

    /// The mass per unit volume in [m_lo, m_hi] (model units): for a
    /// spectrum in D, a ∫ D^b n dD.
    pub fn mass_in(&self, m_lo: f64, m_hi: f64) -> f64 {
        let (a, b) = self.bounds(m_lo, m_hi);
        let kg = match (self.spectrum.variable, self.relation) {
            (Variable::Diameter, Some(r)) => r.a * self.spectrum.partial_moment(r.b, a, b),
            _ => self.spectrum.partial_moment(1.0, a, b),
        };
        kg / (self.mass_kg * self.number_per_m3)
    }

    /// The number per unit volume and unit mass at the model mass m.
    pub fn density(&self, m: f64) -> f64 {
        let kg = m * self.mass_kg;
        let per_kg = match (self.spectrum.variable, self.relation) {
            (Variable::Diameter, Some(r)) => {
                let d = r.diameter(kg);
                self.spectrum.density(d) * d / (r.b * kg)
            }
            _ => self.spectrum.density(kg),
        };
        per_kg * self.mass_kg / self.number_per_m3
    }

    /// The total number per unit volume (model units).
    pub fn total_number(&self) -> f64 {
        self.spectrum.total / self.number_per_m3
    }

    /// The total mass per unit volume (model units).
    pub fn total_mass(&self) -> f64 {
        self.mass_in(0.0, f64::INFINITY)
    }
}

/// The number check of a table row, shared with the CSV reader.
pub(crate) fn row_error(
    row: usize,
    column: &'static str,
    value: f64,
    problem: RowProblem,
) -> CloudError {
    CloudError::TableRow {
        row,
        column,
        given: format!("{value}"),
        problem,
    }
}
