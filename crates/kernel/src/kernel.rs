//! Collision kernels K(x, y) and their values on a grid.

use crate::{KernelError, MassGrid};
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};
use std::fmt::Debug;

/// A symmetric coagulation kernel: the rate constant K(x, y) ≥ 0 for a
/// collision of clusters of masses x and y (monomer units), in units of
/// the kernel's prefactor. Implement this trait to add a kernel; the
/// solver needs nothing else.
pub trait Kernel: Debug + Send + Sync {
    /// K(x, y); must be symmetric, non-negative and finite for x, y ≥ ½.
    fn rate(&self, x: f64, y: f64) -> f64;

    /// Short name written to `run.json`.
    fn name(&self) -> &str;

    /// An upper bound of K over the box `[x_lo, x_hi] × [y_lo, y_hi]`, used
    /// as the majorant of acceptance–rejection sampling (the Monte Carlo
    /// checks every proposal against it and fails loudly if it is not a
    /// bound). The default, 1.5 × the largest value on a 9 × 9 grid of the
    /// box, suits smooth kernels; the built-in kernels give exact bounds.
    fn bound(&self, x: (f64, f64), y: (f64, f64)) -> f64 {
        let mut xs = Vec::with_capacity(81);
        let mut ys = Vec::with_capacity(81);
        for a in 0..9 {
            for b in 0..9 {
                xs.push(x.0 + (x.1 - x.0) * a as f64 / 8.0);
                ys.push(y.0 + (y.1 - y.0) * b as f64 / 8.0);
            }
        }
        let mut k = vec![0.0; xs.len()];
        self.rates(&xs, &ys, &mut k);
        1.5 * k.iter().fold(0.0f64, |m, &v| m.max(v))
    }

    /// K at many points at once: `out[n] = K(x[n], y[n])` (the three
    /// slices have one length). The default calls [`Kernel::rate`] for each;
    /// a kernel with a costly call (one defined in Python) evaluates the
    /// whole batch in one call.
    fn rates(&self, x: &[f64], y: &[f64], out: &mut [f64]) {
        for ((o, &a), &b) in out.iter_mut().zip(x).zip(y) {
            *o = self.rate(a, b);
        }
    }

    /// K at one `x` and many `y`: `out[n] = K(x, ys[n])` (the same numbers
    /// as [`Kernel::rate`]; a kernel may compute its `x` factors once). The
    /// default calls [`Kernel::rate`] for each.
    fn rates_from(&self, x: f64, ys: &[f64], out: &mut [f64]) {
        for (o, &y) in out.iter_mut().zip(ys) {
            *o = self.rate(x, y);
        }
    }

    /// True when one call of [`Kernel::rates`] over many points is much
    /// cheaper than a call of [`Kernel::rate`] per point. Table builders
    /// (the ODE's pair tables) then collect the points of a build first and
    /// evaluate them in one batch (see [`Tabulated`]).
    fn batched(&self) -> bool {
        false
    }

    /// The kernel as a finite sum of products, if it has one: on x ≤ y,
    /// `K(x, y) = Σ_r c_r x^{p_r} y^{q_r}` exactly (see [`SeparableForm`]).
    /// The fully discrete solver uses it for prefix-sum losses and FFT
    /// gains; a kernel without one (the default) keeps the direct sums.
    fn separable(&self) -> Option<SeparableForm> {
        None
    }

    /// The degree λ of homogeneity, if the kernel has one:
    /// `K(cx, cy) = c^λ K(x, y)` for every `c > 0` exactly. The hybrid
    /// grid's tables then hold one cell pair per offset (the pairs of a
    /// geometric grid are copies of each other scaled by `r^λ`); a kernel
    /// without one (the default) keeps a table entry per pair.
    fn homogeneity_degree(&self) -> Option<f64> {
        None
    }
}

/// A kernel that records the points it is asked for and answers 1: the
/// first pass of a batched table build, which learns where a kernel will
/// be evaluated without evaluating it.
#[derive(Debug, Default)]
pub struct Recorder {
    points: std::sync::Mutex<Vec<(f64, f64)>>,
}

impl Recorder {
    /// The points asked for so far, in no particular order, repeats included.
    pub fn into_points(self) -> Vec<(f64, f64)> {
        self.points.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

impl Kernel for Recorder {
    fn rate(&self, x: f64, y: f64) -> f64 {
        self.points
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((x, y));
        1.0
    }

    fn name(&self) -> &str {
        "recorder"
    }
}

/// A kernel's values at a set of points, evaluated in one batch, looked up
/// by the points' exact bits; a point outside the set is passed to the
/// kernel itself. The second pass of a batched table build: it returns
/// exactly what the kernel returns, so tables built through it are those
/// built with the kernel directly.
#[derive(Debug)]
pub struct Tabulated<'a> {
    kernel: &'a dyn Kernel,
    values: FxHashMap<(u64, u64), f64>,
}

impl<'a> Tabulated<'a> {
    /// Evaluates `kernel` at `points` with one call of [`Kernel::rates`]
    /// (each distinct point once).
    pub fn new(kernel: &'a dyn Kernel, points: Vec<(f64, f64)>) -> Self {
        let mut values: FxHashMap<(u64, u64), f64> =
            FxHashMap::with_capacity_and_hasher(points.len() / 2, Default::default());
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for (a, b) in points {
            if let std::collections::hash_map::Entry::Vacant(e) =
                values.entry((a.to_bits(), b.to_bits()))
            {
                e.insert(0.0);
                x.push(a);
                y.push(b);
            }
        }
        let mut k = vec![0.0; x.len()];
        if !x.is_empty() {
            kernel.rates(&x, &y, &mut k);
        }
        for ((a, b), v) in x.iter().zip(&y).zip(k) {
            values.insert((a.to_bits(), b.to_bits()), v);
        }
        Tabulated { kernel, values }
    }

    /// Number of distinct points held.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True when no point is held.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

impl Kernel for Tabulated<'_> {
    fn rate(&self, x: f64, y: f64) -> f64 {
        match self.values.get(&(x.to_bits(), y.to_bits())) {
            Some(&v) => v,
            None => self.kernel.rate(x, y),
        }
    }

    fn name(&self) -> &str {
        self.kernel.name()
    }
}

/// One product `c · x^p · y^q` of a [`SeparableForm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeparableTerm {
    /// Coefficient c.
    pub coef: f64,
    /// Exponent p of the smaller mass x.
    pub p: f64,
    /// Exponent q of the larger mass y.
    pub q: f64,
}

/// A kernel written on the triangle x ≤ y as a sum of r products,
/// `K(x, y) = Σ_r c_r x^{p_r} y^{q_r}` (and `K(y, x) = K(x, y)` by symmetry).
/// For diffsed (paper eq. 7, a = α − 1/d_f, b = 1/d_f) it is
/// `sgn(a) (y^a − x^a)(x^{2b} + 2 x^b y^b + y^{2b})`, six products; the
/// constant, sum and product kernels have one, two and one.
#[derive(Debug, Clone, PartialEq)]
pub struct SeparableForm {
    /// The products.
    pub terms: Vec<SeparableTerm>,
}

impl SeparableForm {
    /// The form's value at `(x, y)`, ordered so that the first mass is the smaller.
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let (x, y) = if x <= y { (x, y) } else { (y, x) };
        self.terms
            .iter()
            .map(|t| t.coef * x.powf(t.p) * y.powf(t.q))
            .sum()
    }

    /// The distinct exponents of both sides, in first-seen order.
    pub fn exponents(&self) -> Vec<f64> {
        let mut e: Vec<f64> = Vec::new();
        for t in &self.terms {
            for v in [t.p, t.q] {
                if !e.contains(&v) {
                    e.push(v);
                }
            }
        }
        e
    }
}

/// The built-in kernels of ARCHITECTURE.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "name", rename_all = "lowercase")]
pub enum BuiltinKernel {
    /// K = 1.
    Constant,
    /// K = x + y.
    Sum,
    /// K = x y (gels at t = 1/n0).
    Product,
    /// Differential sedimentation (paper eq. 7):
    /// K = |x^a − y^a| (x^{1/d_f} + y^{1/d_f})², a = α − 1/d_f.
    Diffsed {
        /// Fall-speed exponent α of paper eq. 4 (½ inertial, 1 viscous).
        alpha: f64,
        /// Fractal dimension d_f.
        df: f64,
    },
}

/// The self-consistent fractal dimension of paper eq. 11:
/// d_f = max[2, 1/(1 − α)] for α ≤ ⅔, and 3 above.
pub fn self_consistent_df(alpha: f64) -> f64 {
    if alpha <= 2.0 / 3.0 {
        (1.0 / (1.0 - alpha)).max(2.0)
    } else {
        3.0
    }
}

impl BuiltinKernel {
    /// Parses a kernel by name; `alpha` and `df` are used by `diffsed` only,
    /// with `df` defaulting to [`self_consistent_df`] of `alpha`.
    pub fn from_name(name: &str, alpha: f64, df: Option<f64>) -> Result<Self, KernelError> {
        match name {
            "constant" => Ok(Self::Constant),
            "sum" => Ok(Self::Sum),
            "product" => Ok(Self::Product),
            "diffsed" => Self::diffsed(alpha, df),
            other => Err(KernelError::UnknownKernel(other.to_string())),
        }
    }

    /// The diffsed kernel, validated: α ∈ (0, 1], d_f ∈ (1, 3]
    /// (default: the self-consistent d_f of paper eq. 11).
    pub fn diffsed(alpha: f64, df: Option<f64>) -> Result<Self, KernelError> {
        if !(alpha.is_finite() && alpha > 0.0 && alpha <= 1.0) {
            return Err(KernelError::InvalidAlpha(alpha));
        }
        let df = df.unwrap_or_else(|| self_consistent_df(alpha));
        if !(df.is_finite() && df > 1.0 && df <= 3.0) {
            return Err(KernelError::InvalidFractalDimension(df));
        }
        Ok(Self::Diffsed { alpha, df })
    }

    /// Homogeneity degree λ: K(cx, cy) = c^λ K(x, y). For diffsed,
    /// λ = α + 1/d_f (paper, below eq. 10).
    pub fn homogeneity(&self) -> f64 {
        match *self {
            Self::Constant => 0.0,
            Self::Sum => 1.0,
            Self::Product => 2.0,
            Self::Diffsed { alpha, df } => alpha + 1.0 / df,
        }
    }

    /// The exponent ν of K(i, j) ~ i^μ j^ν for 1 ≪ i ≪ j. For diffsed,
    /// ν = max(α + 1/d_f, 2/d_f) (paper eq. 10). With ν > 1 the
    /// mean-field equations gel instantly (Van Dongen 1987).
    pub fn nu(&self) -> f64 {
        match *self {
            Self::Constant => 0.0,
            Self::Sum => 1.0,
            Self::Product => 1.0,
            Self::Diffsed { alpha, df } => (alpha + 1.0 / df).max(2.0 / df),
        }
    }
}

impl Kernel for BuiltinKernel {
    #[inline]
    fn rate(&self, x: f64, y: f64) -> f64 {
        match *self {
            Self::Constant => 1.0,
            Self::Sum => x + y,
            Self::Product => x * y,
            Self::Diffsed { alpha, df } => {
                let a = alpha - 1.0 / df;
                let r = 1.0 / df;
                let s = x.powf(r) + y.powf(r);
                (x.powf(a) - y.powf(a)).abs() * s * s
            }
        }
    }

    /// The powers of `x` once, then two per `y` for diffsed (the same
    /// expression as [`Kernel::rate`], so the same numbers).
    fn rates_from(&self, x: f64, ys: &[f64], out: &mut [f64]) {
        match *self {
            Self::Diffsed { alpha, df } => {
                let a = alpha - 1.0 / df;
                let r = 1.0 / df;
                let (xr, xa) = (x.powf(r), x.powf(a));
                for (o, &y) in out.iter_mut().zip(ys) {
                    let s = xr + y.powf(r);
                    *o = (xa - y.powf(a)).abs() * s * s;
                }
            }
            _ => {
                for (o, &y) in out.iter_mut().zip(ys) {
                    *o = self.rate(x, y);
                }
            }
        }
    }

    /// Exact bounds: every built-in kernel is monotone in each factor, so its
    /// maximum over a box is at a corner or a product of corner maxima.
    fn bound(&self, x: (f64, f64), y: (f64, f64)) -> f64 {
        match *self {
            Self::Constant => 1.0,
            Self::Sum => x.1 + y.1,
            Self::Product => x.1 * y.1,
            Self::Diffsed { alpha, df } => {
                // |x^a − y^a| is largest at one of the two off corners;
                // (x^{1/d} + y^{1/d})² at the upper corner
                let a = alpha - 1.0 / df;
                let f = |v: f64| v.powf(a);
                let diff = (f(x.0) - f(y.1)).abs().max((f(x.1) - f(y.0)).abs());
                let s = x.1.powf(1.0 / df) + y.1.powf(1.0 / df);
                diff * s * s
            }
        }
    }

    fn homogeneity_degree(&self) -> Option<f64> {
        Some(self.homogeneity())
    }

    fn separable(&self) -> Option<SeparableForm> {
        let t = |coef: f64, p: f64, q: f64| SeparableTerm { coef, p, q };
        let terms = match *self {
            Self::Constant => vec![t(1.0, 0.0, 0.0)],
            Self::Sum => vec![t(1.0, 1.0, 0.0), t(1.0, 0.0, 1.0)],
            Self::Product => vec![t(1.0, 1.0, 1.0)],
            Self::Diffsed { alpha, df } => {
                // on x ≤ y: |x^a − y^a| = sgn(a)(y^a − x^a)
                let (a, b) = (alpha - 1.0 / df, 1.0 / df);
                let s = if a < 0.0 { -1.0 } else { 1.0 };
                vec![
                    t(s, 2.0 * b, a),
                    t(2.0 * s, b, a + b),
                    t(s, 0.0, a + 2.0 * b),
                    t(-s, a + 2.0 * b, 0.0),
                    t(-2.0 * s, a + b, b),
                    t(-s, a, 2.0 * b),
                ]
            }
        };
        Some(SeparableForm { terms })
    }

    fn name(&self) -> &str {
        match self {
            Self::Constant => "constant",
            Self::Sum => "sum",
            Self::Product => "product",
            Self::Diffsed { .. } => "diffsed",
        }
    }
}

/// Kernel values at the pivots of a grid, `K(x_i, x_j)` for all bin pairs,
/// stored densely (row-major, symmetric). Rows are filled in parallel-safe
/// independent chunks by the caller's thread pool if it chooses to.
#[derive(Debug, Clone)]
pub struct KernelMatrix {
    n: usize,
    values: Vec<f64>,
}

impl KernelMatrix {
    /// Evaluates `kernel` at every pair of pivots of `grid`.
    pub fn at_pivots(kernel: &dyn Kernel, grid: &MassGrid) -> Self {
        let n = grid.len();
        let mut values = vec![0.0; n * n];
        for (i, bi) in grid.bins().iter().enumerate() {
            for (j, bj) in grid.bins().iter().enumerate().skip(i) {
                let k = kernel.rate(bi.pivot, bj.pivot);
                values[i * n + j] = k;
                values[j * n + i] = k;
            }
        }
        KernelMatrix { n, values }
    }

    /// K(x_i, x_j).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[i * self.n + j]
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn self_consistent_df_matches_paper_eq_11() {
        assert_eq!(self_consistent_df(0.3), 2.0);
        assert_eq!(self_consistent_df(0.5), 2.0);
        assert!((self_consistent_df(0.55) - 1.0 / 0.45).abs() < 1e-15);
        assert!((self_consistent_df(2.0 / 3.0) - 3.0).abs() < 1e-12);
        assert_eq!(self_consistent_df(0.8), 3.0);
    }

    #[test]
    fn diffsed_vanishes_for_equal_masses() {
        let k = BuiltinKernel::diffsed(0.55, None).unwrap();
        assert_eq!(k.rate(7.0, 7.0), 0.0);
        assert!(k.rate(1.0, 2.0) > 0.0);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(BuiltinKernel::diffsed(f64::NAN, None).is_err());
        assert!(BuiltinKernel::diffsed(-0.1, None).is_err());
        assert!(BuiltinKernel::diffsed(0.5, Some(1.0)).is_err());
        assert!(BuiltinKernel::diffsed(0.5, Some(f64::NAN)).is_err());
        assert!(BuiltinKernel::from_name("brownian", 0.5, None).is_err());
    }

    proptest! {
        // a fixed seed: every run draws the same cases (a failure is
        // written to proptest-regressions/, to be committed)
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_4e41),
            ..ProptestConfig::default()
        })]

        #[test]
        fn bounds_bound_the_kernels(
            x0 in 1.0f64..1e4, dx in 0.0f64..1e4, y0 in 1.0f64..1e4, dy in 0.0f64..1e4,
            u in 0.0f64..1.0, v in 0.0f64..1.0, alpha in 0.05f64..1.0, df in 1.5f64..3.0,
        ) {
            for k in [BuiltinKernel::Constant, BuiltinKernel::Sum, BuiltinKernel::Product,
                      BuiltinKernel::diffsed(alpha, Some(df)).unwrap()] {
                let b = k.bound((x0, x0 + dx), (y0, y0 + dy));
                let val = k.rate(x0 + u * dx, y0 + v * dy);
                prop_assert!(val <= b * (1.0 + 1e-12), "{k:?}: {val} > {b}");
            }
        }

        #[test]
        fn separable_forms_equal_the_kernels(
            x in 1.0f64..1e5, y in 1.0f64..1e5, alpha in 0.05f64..1.0, df in 1.5f64..3.0,
        ) {
            for k in [BuiltinKernel::Constant, BuiltinKernel::Sum, BuiltinKernel::Product,
                      BuiltinKernel::diffsed(alpha, Some(df)).unwrap()] {
                let form = k.separable().unwrap();
                let exact = k.rate(x, y);
                // the six diffsed products cancel to |x^a − y^a|: the
                // rounding is relative to the largest product, y^{a+2b}
                let scale = form.terms.iter().map(|t| {
                    let (lo, hi) = (x.min(y), x.max(y));
                    (t.coef * lo.powf(t.p) * hi.powf(t.q)).abs()
                }).fold(0.0, f64::max);
                let got = form.eval(x, y);
                prop_assert!((got - exact).abs() <= 1e-13 * scale, "{k:?} ({x}, {y}): {got} against {exact}");
                prop_assert_eq!(form.eval(x, y), form.eval(y, x));
            }
        }

        #[test]
        fn kernels_are_symmetric_and_homogeneous(
            x in 1.0f64..1e6, y in 1.0f64..1e6, c in 0.1f64..100.0,
            alpha in 0.05f64..1.0, df in 1.5f64..3.0,
        ) {
            for k in [BuiltinKernel::Constant, BuiltinKernel::Sum, BuiltinKernel::Product,
                      BuiltinKernel::diffsed(alpha, Some(df)).unwrap()] {
                let kxy = k.rate(x, y);
                prop_assert!((kxy - k.rate(y, x)).abs() <= 1e-12 * kxy.abs());
                prop_assert!(kxy >= 0.0);
                let scaled = k.rate(c * x, c * y);
                let expect = c.powf(k.homogeneity()) * kxy;
                prop_assert!((scaled - expect).abs() <= 1e-9 * expect.abs() + 1e-300);
            }
        }
    }
}
