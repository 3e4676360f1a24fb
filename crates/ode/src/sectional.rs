//! The sectional rate equations (paper eq. 6) on a hybrid mass grid.
//!
//! # The scheme: a discontinuous-Galerkin (P1) discretisation
//!
//! Each geometric cell `[l, r]` (centre `c`, half-width `h`) carries two
//! unknowns: its number `N = ∫ n dx` and normalised first moment
//! `S = ∫ ξ n dx`, `ξ = (x − c)/h`. Inside the cell the density is the
//! linear profile with those moments, `n(x) = (N + 3 S ξ)/(2h)`, so the cell
//! mass is `c N + h S` and the cell mean moves with the content. An integer
//! bin `k` holds clusters of exactly mass `k` (`S ≡ 0`).
//!
//! The rate equations are projected on the test functions 1 and ξ of every
//! cell (a Galerkin method): for a pair of cells `(i, j)` and a target cell
//! `t`,
//!
//! ```text
//! dN_t/dt ⊃ w ∫∫ K(x,y) n_i(x) n_j(y) 1_t(x+y) dx dy
//! dS_t/dt ⊃ w ∫∫ K(x,y) n_i(x) n_j(y) ξ_t(x+y) 1_t(x+y) dx dy
//! dN_i/dt ⊃ −w ∫∫ K n_i n_j,   dS_i/dt ⊃ −w ∫∫ K n_i n_j ξ_i(x)
//! ```
//!
//! with `w = ½` for `i = j` and 1 otherwise (the factor ½ of eq. 6 and the
//! loss sum over all `j`, including `j = i`). Because the profiles are
//! linear in `(N, S)`, every term is a bilinear form in the unknowns of
//! the two cells: the coefficients depend only on grid and kernel and are
//! computed once, by Gauss–Legendre quadrature split at every target edge
//! (and at the diagonal, where `diffsed` has a kink). One right-hand side
//! is then a flat pass over cell pairs — four products and a few dot
//! products of length four — with no allocation and no kernel evaluation.
//!
//! Number and mass are conserved exactly: each collision integral is added
//! once to the births and subtracted once from each partner, and the mass
//! of the births, `c_t N_t + h_t S_t`, equals the integral of `(x + y)`.
//!
//! # Why this scheme
//!
//! With a number-only fixed-pivot state, exact mass conservation forces the
//! flux of clusters that grow by accreting small ones to be first-order
//! upwind, which spreads the distribution (ARCHITECTURE.md, "Why the Galerkin scheme": the cell average
//! technique of Kumar et al. 2006 needs 80 bins per decade for 1% on the
//! differential-sedimentation kernel at large s). Carrying the first
//! moment lets the mass of a cell move inside it without diffusion and
//! makes the flux across an edge use the reconstructed edge density. The
//! measured figures are in `validation/README.md`. [`Scheme::FixedPivot`]
//! (Kumar & Ramkrishna 1996) is kept on the same tables as a cross-check.

use crate::discrete::{Discrete, SumMethod};
use crate::quadrature::gauss_legendre;
use crate::scaled::Scaled;
use rayon::prelude::*;
use smolsed_kernel::{BinKind, Kernel, MassGrid};
use std::sync::Arc;

/// The birth-term discretisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Number and first moment per geometric cell, linear profiles (default).
    Galerkin,
    /// Number per bin at its pivot, products split between the two
    /// neighbouring pivots (Kumar & Ramkrishna 1996).
    FixedPivot,
}

/// Whether a bin's clusters sit at one mass (its pivot), so that its first
/// moment `S` is identically zero: integer bins always, every bin under
/// fixed pivot.
pub fn holds_a_point_mass(bin: &smolsed_kernel::Bin, scheme: Scheme) -> bool {
    bin.kind == BinKind::Exact || scheme == Scheme::FixedPivot
}

/// Number of unknowns per bin (`N`, `S`).
pub const DOF: usize = 2;

/// The rate equations on one grid, with every grid- and kernel-dependent
/// coefficient precomputed.
///
/// State layout: `u[2b] = N_b`, `u[2b + 1] = S_b` for bins `b = 0..n`, then
/// two sink entries past the top, `u[2n]` = number and `u[2n + 1]` = mass of
/// the clusters formed above the grid's top edge (zero unless the grid is
/// capped or has to grow).
#[derive(Debug, Clone)]
pub struct Sectional {
    grid: MassGrid,
    kernel: Arc<dyn Kernel>,
    scheme: Scheme,
    centre: Vec<f64>,
    half: Vec<f64>,
    exact: Vec<bool>,
    pairs: Vec<Pair>,
    births: Vec<Birth>,
    /// The fully discrete sums, used instead of the tables when set.
    discrete: Option<Discrete>,
    /// The tables held once per cell offset (homogeneous kernels), used
    /// instead of `pairs` and `births` when set.
    scaled: Option<Scaled>,
    /// Scratch for the limited state (no allocation per call).
    limited_state: Scratch,
}

/// A reusable buffer behind a lock, so that `rhs(&self)` needs no
/// allocation and the tables stay shareable between threads. A clone
/// starts with an empty buffer.
#[derive(Debug, Default)]
struct Scratch(std::sync::Mutex<Vec<f64>>);

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Scratch::default()
    }
}

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Pair {
    pub(crate) i: u32,
    pub(crate) j: u32,
    /// First index into `births`; the pair's births run to `birth_end`.
    pub(crate) birth_start: u32,
    pub(crate) birth_end: u32,
    /// Coefficients of the collision rate, applied to
    /// `q = [N_i N_j, N_i S_j, S_i N_j, S_i S_j]`.
    pub(crate) coll: [f64; 4],
    /// Loss of `S_i` (test function ξ_i(x)).
    pub(crate) loss_si: [f64; 4],
    /// Loss of `S_j` (test function ξ_j(y)).
    pub(crate) loss_sj: [f64; 4],
}

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Birth {
    pub(crate) target: u32,
    /// Gain of `N_t` (or sink number).
    pub(crate) n: [f64; 4],
    /// Gain of `S_t` (or, for the sink, mass).
    pub(crate) s: [f64; 4],
}

#[inline(always)]
fn dot4(a: &[f64; 4], q: &[f64; 4]) -> f64 {
    a[0] * q[0] + a[1] * q[1] + a[2] * q[2] + a[3] * q[3]
}

impl Sectional {
    /// Builds the equations for `grid` and `kernel` with the sums of
    /// [`SumMethod::Auto`]: the fully discrete fast sums when every bin is
    /// an integer mass (capped grid) and the kernel is separable, the
    /// scaled tables when the kernel is homogeneous (Galerkin scheme), the
    /// pair tables (cell pairs in parallel) otherwise.
    pub fn new(grid: MassGrid, kernel: Arc<dyn Kernel>, scheme: Scheme) -> Self {
        let sums = Self::resolve(&grid, kernel.as_ref(), SumMethod::Auto, scheme);
        Self::build(grid, kernel, scheme, sums, None)
    }

    /// Whether `grid` is fully discrete: every bin an integer mass and the
    /// grid capped, so it never grows.
    pub fn is_fully_discrete(grid: &MassGrid) -> bool {
        grid.n_exact() == grid.len() && grid.is_capped()
    }

    /// The sums `requested` resolves to on `grid` for `kernel` and
    /// `scheme` (never `Auto`), or why they cannot be used.
    pub fn check_sums(
        grid: &MassGrid,
        kernel: &dyn Kernel,
        requested: SumMethod,
        scheme: Scheme,
    ) -> Result<SumMethod, crate::OdeError> {
        let discrete = Self::is_fully_discrete(grid);
        let separable = kernel.separable().is_some();
        let bad = |m: String| Err(crate::OdeError::InvalidOption(m));
        match requested {
            SumMethod::Direct | SumMethod::Fft if !discrete => bad(format!(
                "the {} sums need a fully discrete grid (every mass up to the largest its own bin: integer masses K at least the largest mass); this grid has {} integer bins of {}",
                requested.name(),
                grid.n_exact(),
                grid.len()
            )),
            SumMethod::Fft if !separable => bad(format!(
                "the fft sums need a kernel with a separable form; kernel '{}' has none",
                kernel.name()
            )),
            SumMethod::Scaled if scheme != Scheme::Galerkin => bad(
                "the scaled sums hold the tables of the galerkin scheme; use --scheme galerkin or the tables".into(),
            ),
            SumMethod::Scaled if !Scaled::applies(grid, kernel) => bad(format!(
                "the scaled sums need a kernel with a degree of homogeneity (kernel '{}'{}) and a grid of whole geometric cells above its integer masses (this one has {} cells{})",
                kernel.name(),
                if kernel.homogeneity_degree().is_some() { " has one" } else { " has none" },
                grid.len() - grid.n_exact(),
                if grid.is_capped() { ", capped inside a cell or below the first" } else { "" }
            )),
            SumMethod::Direct if !separable && grid.len() > smolsed_kernel::MAX_BINS => {
                bad(format!(
                    "the direct sums of kernel '{}' (no separable form) tabulate K for every pair: {} masses is more than the limit of {}",
                    kernel.name(),
                    grid.len(),
                    smolsed_kernel::MAX_BINS
                ))
            }
            _ => {
                let sums = Self::resolve(grid, kernel, requested, scheme);
                if matches!(sums, SumMethod::Tables | SumMethod::Scaled)
                    && grid.len() > smolsed_kernel::MAX_BINS
                {
                    return bad(format!(
                        "the grid would have {} bins, more than the limit of {} for the pair tables (they grow as bins², the scaled ones as integer masses × cells; a fully discrete grid with a separable kernel needs none)",
                        grid.len(),
                        smolsed_kernel::MAX_BINS
                    ));
                }
                Ok(sums)
            }
        }
    }

    fn resolve(
        grid: &MassGrid,
        kernel: &dyn Kernel,
        requested: SumMethod,
        scheme: Scheme,
    ) -> SumMethod {
        match requested {
            SumMethod::Auto if Self::is_fully_discrete(grid) && kernel.separable().is_some() => {
                SumMethod::Fft
            }
            SumMethod::Auto if scheme == Scheme::Galerkin && Scaled::applies(grid, kernel) => {
                SumMethod::Scaled
            }
            SumMethod::Auto => SumMethod::Tables,
            other => other,
        }
    }

    /// The equations with the sums `sums` (checked by [`Sectional::check_sums`]).
    pub fn with_sums(
        grid: MassGrid,
        kernel: Arc<dyn Kernel>,
        scheme: Scheme,
        sums: SumMethod,
    ) -> Result<Self, crate::OdeError> {
        let sums = Self::check_sums(&grid, kernel.as_ref(), sums, scheme)?;
        Ok(Self::build(grid, kernel, scheme, sums, None))
    }

    /// The same equations with the fft gains kept to
    /// [`crate::discrete::FFT_TOLERANCE_FRACTION`] of a run's tolerances
    /// `rtol` and `atol` (number per unit volume) rather than to
    /// [`crate::discrete::FFT_RELATIVE_BOUND`] everywhere; no effect on the
    /// other sums. The driver sets it from its [`crate::SolverOptions`].
    pub fn with_gain_tolerance(mut self, rtol: f64, atol: f64) -> Self {
        if let Some(d) = &mut self.discrete {
            d.set_tolerance(rtol, atol);
        }
        self
    }

    /// With the fft sums: integrates only the masses up to an active top
    /// that starts at twice the heaviest occupied mass of `u` (at least
    /// [`crate::discrete::ACTIVE_MIN`]) and doubles whenever the number
    /// that left it exceeds [`crate::discrete::ACTIVE_FRACTION`] × `atol`
    /// ([`Sectional::advance_active`]). The empty heavy masses'
    /// loss rates, the largest of the grid, then do not limit an explicit
    /// method's step before products reach them. The Jacobian stays that
    /// of the whole grid: for the explicit methods only. No effect on the
    /// other sums.
    pub fn start_active_range(&mut self, u: &[f64], atol: f64) {
        if let Some(d) = &mut self.discrete
            && d.uses_fft()
        {
            d.set_active_range(u, atol);
        }
    }

    /// After an accepted step to `u`: grows the active range if products
    /// left it; true when it grew (the right-hand side is then a new
    /// function and `f(u)` must be evaluated again).
    pub fn advance_active(&mut self, u: &[f64]) -> bool {
        self.discrete.as_mut().is_some_and(|d| d.advance_active(u))
    }

    /// Ends the active range: the right-hand side is again that of every
    /// mass (the driver calls it when a run ends).
    pub fn end_active_range(&mut self) {
        if let Some(d) = &mut self.discrete {
            d.end_active_range();
        }
    }

    /// Masses the fully discrete sums integrate now (`n_bins` without an
    /// active range; 0 for the tables).
    pub fn active_masses(&self) -> usize {
        self.discrete.as_ref().map_or(0, |d| d.active())
    }

    /// The sums in use: `Tables`, `Scaled`, `Direct` or `Fft`.
    pub fn sums(&self) -> SumMethod {
        match &self.discrete {
            None if self.scaled.is_some() => SumMethod::Scaled,
            None => SumMethod::Tables,
            Some(d) if d.uses_fft() => SumMethod::Fft,
            Some(_) => SumMethod::Direct,
        }
    }

    /// Gains the fft sums recomputed directly because the FFT's rounding
    /// estimate exceeded the accuracy they are kept to (summed over every
    /// right-hand side so far).
    pub fn direct_fallback_bins(&self) -> u64 {
        self.discrete.as_ref().map_or(0, |d| d.fallbacks())
    }

    /// Diagnostic of the fft sums on state `u`: the first pass's gains with
    /// the bound and rms size of their rounding, the final gains, the bins
    /// each refinement pass and the direct sum took, the loss rates.
    /// `None` unless the fft sums are in use.
    #[doc(hidden)]
    pub fn fft_gain_diagnostic(&self, u: &[f64]) -> Option<crate::FftDiagnostic> {
        self.discrete
            .as_ref()
            .filter(|d| d.uses_fft())
            .map(|d| d.fft_gain_diagnostic(u))
    }

    /// The same equations on `grid`, a grown copy of this one's grid (its
    /// bins are a prefix). Only the pairs that involve new bins, or that
    /// formed clusters past the old top, are recomputed; the result is
    /// identical to [`Sectional::new`] on `grid`.
    pub fn grown(&self, grid: MassGrid) -> Self {
        let n_old = self.n_bins();
        assert!(
            grid.len() >= n_old && grid.bins()[..n_old] == self.grid.bins()[..],
            "the new grid must extend the old one"
        );
        if let Some(sc) = &self.scaled
            && Scaled::applies(&grid, self.kernel.as_ref())
        {
            let scaled = sc.grown(&grid, self.kernel.as_ref());
            return Self::without_tables(
                grid,
                self.kernel.clone(),
                self.scheme,
                None,
                Some(scaled),
            );
        }
        let sums = match self.sums() {
            SumMethod::Tables => SumMethod::Tables,
            SumMethod::Scaled => SumMethod::Tables,
            _ => Self::resolve(&grid, self.kernel.as_ref(), SumMethod::Auto, self.scheme),
        };
        Self::build(grid, self.kernel.clone(), self.scheme, sums, Some(self))
    }

    fn build(
        grid: MassGrid,
        kernel: Arc<dyn Kernel>,
        scheme: Scheme,
        sums: SumMethod,
        previous: Option<&Sectional>,
    ) -> Self {
        if matches!(sums, SumMethod::Direct | SumMethod::Fft) {
            let discrete = Discrete::new(grid.len(), kernel.as_ref(), sums == SumMethod::Fft);
            return Self::without_tables(grid, kernel, scheme, Some(discrete), None);
        }
        if sums == SumMethod::Scaled {
            let scaled = Scaled::new(&grid, kernel.as_ref());
            return Self::without_tables(grid, kernel, scheme, None, Some(scaled));
        }
        let bins = grid.bins();
        let n = bins.len();
        let centre: Vec<f64> = bins.iter().map(|b| b.pivot).collect();
        let half: Vec<f64> = bins.iter().map(|b| 0.5 * b.width()).collect();
        let exact: Vec<bool> = bins.iter().map(|b| holds_a_point_mass(b, scheme)).collect();
        let previous = previous.filter(|p| p.sums() == SumMethod::Tables);
        let edges = split_edges(&grid);
        // pairs are stored row by row (j, then i ≤ j): an old row is a
        // contiguous run of the old table
        let old_rows = previous.map(|old| old.rows()).unwrap_or_default();
        // a kernel that prefers batches is evaluated in one call: a first
        // pass records the points the tables need, a second builds them
        // from the batch's values (the same numbers as a direct build)
        let tabulated;
        let builder_kernel: &dyn Kernel = if kernel.batched() {
            let points: Vec<(f64, f64)> = (0..n)
                .into_par_iter()
                .flat_map_iter(|j| {
                    let recorder = smolsed_kernel::Recorder::default();
                    let probe = TableBuilder {
                        grid: &grid,
                        kernel: &recorder,
                        scheme,
                        centre: &centre,
                        half: &half,
                        exact: &exact,
                        edges: &edges,
                    };
                    match (previous, old_rows.get(j)) {
                        (Some(old), Some(range)) => probe.row_from(old, range.clone()),
                        _ => probe.row(j),
                    };
                    recorder.into_points()
                })
                .collect();
            tabulated = smolsed_kernel::Tabulated::new(kernel.as_ref(), points);
            &tabulated
        } else {
            kernel.as_ref()
        };
        let builder = TableBuilder {
            grid: &grid,
            kernel: builder_kernel,
            scheme,
            centre: &centre,
            half: &half,
            exact: &exact,
            edges: &edges,
        };
        let rows: Vec<(Vec<Pair>, Vec<Birth>)> = (0..n)
            .into_par_iter()
            .map(|j| match (previous, old_rows.get(j)) {
                (Some(old), Some(range)) => builder.row_from(old, range.clone()),
                _ => builder.row(j),
            })
            .collect();
        let mut pairs = Vec::with_capacity(n * (n + 1) / 2);
        let mut births = Vec::new();
        for (row_pairs, row_births) in rows {
            let offset = births.len() as u32;
            pairs.extend(row_pairs.into_iter().map(|mut p| {
                p.birth_start += offset;
                p.birth_end += offset;
                p
            }));
            births.extend(row_births);
        }
        Sectional {
            grid,
            kernel,
            scheme,
            centre,
            half,
            exact,
            pairs,
            births,
            discrete: None,
            scaled: None,
            limited_state: Scratch::default(),
        }
    }

    /// The equations on `grid` with sums that need no pair tables (the
    /// fully discrete or the scaled ones).
    fn without_tables(
        grid: MassGrid,
        kernel: Arc<dyn Kernel>,
        scheme: Scheme,
        discrete: Option<Discrete>,
        scaled: Option<Scaled>,
    ) -> Self {
        let bins = grid.bins();
        Sectional {
            centre: bins.iter().map(|b| b.pivot).collect(),
            half: bins.iter().map(|b| 0.5 * b.width()).collect(),
            exact: bins.iter().map(|b| holds_a_point_mass(b, scheme)).collect(),
            grid,
            kernel,
            scheme,
            pairs: Vec::new(),
            births: Vec::new(),
            discrete,
            scaled,
            limited_state: Scratch::default(),
        }
    }

    /// The range of `pairs` that holds each row j (the pairs (i, j), i ≤ j).
    fn rows(&self) -> Vec<std::ops::Range<usize>> {
        (0..self.n_bins())
            .map(|j| {
                let start = self.pairs.partition_point(|p| (p.j as usize) < j);
                let end = self.pairs.partition_point(|p| (p.j as usize) <= j);
                start..end
            })
            .collect()
    }

    /// The grid the tables were built for.
    pub fn grid(&self) -> &MassGrid {
        &self.grid
    }

    /// The birth-term discretisation.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// Number of bins.
    pub fn n_bins(&self) -> usize {
        self.centre.len()
    }

    /// Length of the state vector: two unknowns per bin plus the two sinks.
    pub fn dim(&self) -> usize {
        DOF * (self.n_bins() + 1)
    }

    /// Number of cell pairs in the pair tables (0 with the fully discrete
    /// sums; with the scaled tables, the number the full tables would hold).
    pub fn n_pairs(&self) -> usize {
        match &self.scaled {
            Some(sc) => sc.n_pairs(),
            None => self.pairs.len(),
        }
    }

    /// Floating-point operations of one right-hand side with the pair
    /// tables, counted from the loop in [`Sectional::rhs`]: per cell pair
    /// 4 products of the moments, 3 four-term dot products with their
    /// updates (the collision rate twice, the two first-moment losses:
    /// 7 + 2, 8, 8) and 16 per birth (two dot products and their
    /// updates): `29 P + 16 B` (0 with the fully discrete sums, whose
    /// FFTs have no fixed count). With the scaled tables the count of their
    /// loops: the same per cell pair, fewer for pairs of an integer mass,
    /// whose `S` is zero.
    pub fn table_flops(&self) -> usize {
        match &self.scaled {
            Some(sc) => sc.flops(),
            None => 29 * self.pairs.len() + 16 * self.births.len(),
        }
    }

    /// Pairs of integer masses `i ≤ j` with `i + j ≤ N` a fully discrete
    /// right-hand side couples (the gains' pairs; 0 with the tables).
    pub fn mass_pairs(&self) -> usize {
        self.discrete.as_ref().map_or(0, |d| {
            let n = d.len();
            (2..=n).map(|k| k / 2).sum()
        })
    }

    /// Whether bin `b` holds a single mass (its `S` is identically zero).
    pub fn is_point(&self, b: usize) -> bool {
        self.exact[b]
    }

    /// The limited first moments `S̃_b = clamp(S_b, −N_b/3, N_b/3)` (zero for
    /// `N_b ≤ 0`) used in every collision integral, with their derivatives
    /// `(∂S̃/∂N, ∂S̃/∂S)`. The clamp keeps each linear profile non-negative
    /// (the positivity limiter of Zhang & Shu 2010 in moment form), so
    /// births are never negative; it is inactive wherever the density is
    /// smooth on the scale of a cell. Births and losses use the same S̃, so
    /// number and mass stay exactly conserved.
    #[inline]
    fn limited(n: f64, s: f64) -> (f64, f64, f64) {
        if n <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if 3.0 * s > n {
            (n / 3.0, 1.0 / 3.0, 0.0)
        } else if -3.0 * s > n {
            (-n / 3.0, -1.0 / 3.0, 0.0)
        } else {
            (s, 0.0, 1.0)
        }
    }

    /// Right-hand side `du = f(u)` of the sectional equations. `du` also
    /// serves as scratch for the limited moments before it is filled.
    pub fn rhs(&self, u: &[f64], du: &mut [f64]) {
        assert_eq!(u.len(), self.dim());
        assert_eq!(du.len(), self.dim());
        if let Some(d) = &self.discrete {
            d.rhs(u, du);
            return;
        }
        if let Some(sc) = &self.scaled {
            sc.rhs(u, du, |n, s| Self::limited(n, s).0, true);
            return;
        }
        // the limited state, written into the odd slots of a local copy-free
        // view: v[2b] = N_b, v[2b+1] = S̃_b
        let mut v = self
            .limited_state
            .0
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        v.resize(u.len(), 0.0);
        for b in 0..self.n_bins() {
            v[2 * b] = u[2 * b];
            v[2 * b + 1] = Self::limited(u[2 * b], u[2 * b + 1]).0;
        }
        du.fill(0.0);
        for p in &self.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let (ni, si, nj, sj) = (v[2 * i], v[2 * i + 1], v[2 * j], v[2 * j + 1]);
            let q = [ni * nj, ni * sj, si * nj, si * sj];
            let c = dot4(&p.coll, &q);
            du[2 * i] -= c;
            du[2 * j] -= c;
            du[2 * i + 1] -= dot4(&p.loss_si, &q);
            du[2 * j + 1] -= dot4(&p.loss_sj, &q);
            for b in &self.births[p.birth_start as usize..p.birth_end as usize] {
                let t = b.target as usize;
                du[2 * t] += dot4(&b.n, &q);
                du[2 * t + 1] += dot4(&b.s, &q);
            }
        }
    }

    /// [`Sectional::rhs`] without the AVX2 copy of the scaled tables' sums
    /// (the portable build's code path; the same numbers bit for bit, which
    /// a test checks). Identical to `rhs` for the other sums.
    #[doc(hidden)]
    pub fn rhs_portable(&self, u: &[f64], du: &mut [f64]) {
        match &self.scaled {
            Some(sc) => {
                assert_eq!(u.len(), self.dim());
                assert_eq!(du.len(), self.dim());
                sc.rhs(u, du, |n, s| Self::limited(n, s).0, false)
            }
            None => self.rhs(u, du),
        }
    }

    /// Analytic Jacobian `∂f/∂u`, written column-major into `jac`
    /// (`dim × dim`, entry `(r, c)` at `jac[c·dim + r]`), including the
    /// derivative of the slope limiter.
    pub fn jacobian(&self, u: &[f64], jac: &mut [f64]) {
        let d = self.dim();
        assert_eq!(u.len(), d);
        assert_eq!(jac.len(), d * d);
        if let Some(disc) = &self.discrete {
            disc.jacobian(u, jac);
            return;
        }
        let (pairs, births) = match &self.scaled {
            Some(sc) => {
                let (p, b) = sc.expanded();
                (&p[..], &b[..])
            }
            None => (&self.pairs[..], &self.births[..]),
        };
        let nb = self.n_bins();
        let lim: Vec<(f64, f64, f64)> = (0..nb)
            .map(|b| Self::limited(u[2 * b], u[2 * b + 1]))
            .collect();
        jac.fill(0.0);
        for p in pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let (ni, nj) = (u[2 * i], u[2 * j]);
            let (si, dsi_dn, dsi_ds) = lim[i];
            let (sj, dsj_dn, dsj_ds) = lim[j];
            let cols = [2 * i, 2 * i + 1, 2 * j, 2 * j + 1];
            // ∂(a·q)/∂(N_i, S_i, N_j, S_j) through the limited moments
            let grad = |a: &[f64; 4]| {
                let g_ni = a[0] * nj + a[1] * sj;
                let g_si = a[2] * nj + a[3] * sj;
                let g_nj = a[0] * ni + a[2] * si;
                let g_sj = a[1] * ni + a[3] * si;
                [
                    g_ni + g_si * dsi_dn,
                    g_si * dsi_ds,
                    g_nj + g_sj * dsj_dn,
                    g_sj * dsj_ds,
                ]
            };
            let mut add = |row: usize, a: &[f64; 4], sign: f64| {
                let g = grad(a);
                for (col, gk) in cols.iter().zip(g) {
                    jac[col * d + row] += sign * gk;
                }
            };
            add(2 * i, &p.coll, -1.0);
            add(2 * j, &p.coll, -1.0);
            add(2 * i + 1, &p.loss_si, -1.0);
            add(2 * j + 1, &p.loss_sj, -1.0);
            for b in &births[p.birth_start as usize..p.birth_end as usize] {
                let t = b.target as usize;
                add(2 * t, &b.n, 1.0);
                add(2 * t + 1, &b.s, 1.0);
            }
        }
    }

    /// Mass of bin `b` in state `u`: `c N + h S` (the sink entry `b = n`
    /// holds its mass directly).
    #[inline]
    pub fn bin_mass(&self, u: &[f64], b: usize) -> f64 {
        if b == self.n_bins() {
            return u[2 * b + 1];
        }
        self.centre[b] * u[2 * b] + self.half[b] * u[2 * b + 1]
    }

    /// Moment `M_p = ∫ x^p n(x) dx` of the state on the grid (sinks excluded),
    /// integrating each cell's linear profile exactly for integer `p ≤ 6`.
    pub fn moment(&self, u: &[f64], p: f64) -> f64 {
        let mut total = 0.0;
        for b in 0..self.n_bins() {
            let (nb, sb) = (u[2 * b], u[2 * b + 1]);
            if self.exact[b] {
                total += nb * self.centre[b].powf(p);
            } else {
                let (c, h) = (self.centre[b], self.half[b]);
                gauss_legendre(-1.0, 1.0, |xi, w| {
                    total += w * 0.5 * (nb + 3.0 * sb * xi) * (c + h * xi).powf(p);
                });
            }
        }
        total
    }

    /// Integer moments `(M0, M1, M2)` in one pass.
    pub fn moments012(&self, u: &[f64]) -> [f64; 3] {
        let mut m = [0.0; 3];
        for b in 0..self.n_bins() {
            let (nb, sb) = (u[2 * b], u[2 * b + 1]);
            let (c, h) = (self.centre[b], self.half[b]);
            m[0] += nb;
            m[1] += c * nb + h * sb;
            m[2] += if self.exact[b] {
                c * c * nb
            } else {
                nb * (c * c + h * h / 3.0) + 2.0 * c * h * sb
            };
        }
        m
    }

    /// Number and mass that left the top of the grid (the sink entries).
    pub fn lost(&self, u: &[f64]) -> (f64, f64) {
        let n = self.n_bins();
        (u[2 * n], u[2 * n + 1])
    }
}

/// Builds the coefficients of cell pairs by quadrature.
pub(crate) struct TableBuilder<'a> {
    pub(crate) grid: &'a MassGrid,
    pub(crate) kernel: &'a dyn Kernel,
    pub(crate) scheme: Scheme,
    pub(crate) centre: &'a [f64],
    pub(crate) half: &'a [f64],
    pub(crate) exact: &'a [bool],
    /// Where the integrals are split: every bin edge, then the geometric
    /// edges past the top (see [`split_edges`]).
    pub(crate) edges: &'a [f64],
}

/// The edges the pair integrals are split at: every bin edge of `grid` and,
/// past its top, the geometric edges the grid would have up to twice its
/// top (the heaviest product), so that births into the sink are
/// integrated piece by piece exactly as on a larger grid (the scaled tables
/// fold those pieces into the sink; both agree to rounding).
pub(crate) fn split_edges(grid: &MassGrid) -> Vec<f64> {
    let top = grid.top();
    let mut edges: Vec<f64> = grid
        .bins()
        .iter()
        .map(|b| b.lo)
        .chain(std::iter::once(top))
        .collect();
    let k = grid.n_exact();
    if grid.len() > k {
        let spec = grid.spec();
        let mut g = grid.len() - k;
        loop {
            let e = spec.geometric_edge(g);
            if e > top {
                edges.push(e);
            }
            if e > 2.0 * top {
                break;
            }
            g += 1;
        }
    }
    edges
}

/// Appends a pair and its non-zero births to a row, unless the pair is
/// empty (the kernel vanishes on it, as diffsed does for equal masses).
fn push_pair(row: &mut (Vec<Pair>, Vec<Birth>), acc: PairAccumulator) {
    let (pairs, births) = row;
    let mut pair = acc.pair;
    pair.birth_start = births.len() as u32;
    births.extend(
        acc.births
            .into_iter()
            .filter(|b| b.n.iter().chain(b.s.iter()).any(|&v| v != 0.0)),
    );
    pair.birth_end = births.len() as u32;
    let empty = pair.coll.iter().all(|&v| v == 0.0)
        && pair.birth_start == pair.birth_end
        && pair
            .loss_si
            .iter()
            .chain(pair.loss_sj.iter())
            .all(|&v| v == 0.0);
    if !empty {
        pairs.push(pair);
    }
}

/// Accumulates the bilinear coefficients of one cell pair.
pub(crate) struct PairAccumulator {
    pub(crate) pair: Pair,
    pub(crate) births: Vec<Birth>,
}

impl PairAccumulator {
    fn birth(&mut self, target: u32) -> &mut Birth {
        if let Some(k) = self.births.iter().position(|b| b.target == target) {
            &mut self.births[k]
        } else {
            self.births.push(Birth {
                target,
                ..Default::default()
            });
            self.births.last_mut().unwrap()
        }
    }
}

impl TableBuilder<'_> {
    /// All pairs `(i, j)` with `i ≤ j` for one `j`.
    fn row(&self, j: usize) -> (Vec<Pair>, Vec<Birth>) {
        let mut out = (Vec::with_capacity(j + 1), Vec::new());
        for i in 0..=j {
            push_pair(&mut out, self.pair(i, j));
        }
        out
    }

    /// Row `range` of `old`'s table on the grown grid: a pair keeps its
    /// coefficients unless some of its products lay past the old top (its
    /// births into the old sink), which now land on new bins.
    fn row_from(&self, old: &Sectional, range: std::ops::Range<usize>) -> (Vec<Pair>, Vec<Birth>) {
        let old_sink = old.n_bins() as u32;
        let mut out = (Vec::with_capacity(range.len()), Vec::new());
        for p in &old.pairs[range] {
            let old_births = &old.births[p.birth_start as usize..p.birth_end as usize];
            if old_births.iter().any(|b| b.target == old_sink) {
                push_pair(&mut out, self.pair(p.i as usize, p.j as usize));
            } else {
                push_pair(
                    &mut out,
                    PairAccumulator {
                        pair: *p,
                        births: old_births.to_vec(),
                    },
                );
            }
        }
        out
    }

    /// Basis values `(φ_N, φ_S)` of bin `b` at mass `x` (for a cell; a point
    /// bin is handled by its delta weight).
    #[inline]
    fn basis(&self, b: usize, x: f64) -> [f64; 2] {
        if self.exact[b] {
            [1.0, 0.0]
        } else {
            let h = self.half[b];
            let xi = (x - self.centre[b]) / h;
            [0.5 / h, 1.5 * xi / h]
        }
    }

    #[inline]
    fn xi(&self, b: usize, x: f64) -> f64 {
        if self.exact[b] {
            0.0
        } else {
            (x - self.centre[b]) / self.half[b]
        }
    }

    /// Target bin of a product of mass `z`; `n` (the sink) above the top.
    fn target(&self, z: f64) -> usize {
        self.grid.locate(z).unwrap_or(self.centre.len())
    }

    /// Points of quadrature over bin `b` split at `breaks`: calls `f(x, w)`.
    fn integrate_bin(&self, b: usize, breaks: &[f64], mut f: impl FnMut(f64, f64)) {
        if self.exact[b] {
            f(self.centre[b], 1.0);
            return;
        }
        let (lo, hi) = (self.centre[b] - self.half[b], self.centre[b] + self.half[b]);
        let mut pts: Vec<f64> = breaks
            .iter()
            .copied()
            .filter(|&x| x > lo && x < hi)
            .collect();
        pts.push(lo);
        pts.push(hi);
        pts.sort_by(f64::total_cmp);
        pts.dedup();
        for w in pts.windows(2) {
            if w[1] - w[0] > 1e-14 * hi {
                gauss_legendre(w[0], w[1], &mut f);
            }
        }
    }

    /// Edges strictly inside `(a, b)`.
    fn edges_in(&self, a: f64, b: f64) -> &[f64] {
        let s = self.edges.partition_point(|&e| e <= a);
        let t = self.edges.partition_point(|&e| e < b);
        &self.edges[s..t.max(s)]
    }

    /// The coefficients of the cell pair `(i, j)`, `i ≤ j`.
    pub(crate) fn pair(&self, i: usize, j: usize) -> PairAccumulator {
        let mut acc = PairAccumulator {
            pair: Pair {
                i: i as u32,
                j: j as u32,
                ..Default::default()
            },
            births: Vec::with_capacity(4),
        };
        let w = if i == j { 0.5 } else { 1.0 };
        if self.scheme == Scheme::FixedPivot {
            self.fixed_pivot_pair(i, j, w, &mut acc);
            return acc;
        }
        let (li, hi_i) = (self.centre[i] - self.half[i], self.centre[i] + self.half[i]);
        let (lj, hj) = (self.centre[j] - self.half[j], self.centre[j] + self.half[j]);
        // Breakpoints of the outer (x) integral: where a target edge e meets
        // a corner of cell j, x = e − l_j or x = e − h_j.
        let (xlo, xhi) = if self.exact[i] {
            (self.centre[i], self.centre[i])
        } else {
            (li, hi_i)
        };
        let (ylo, yhi) = if self.exact[j] {
            (self.centre[j], self.centre[j])
        } else {
            (lj, hj)
        };
        let outer_breaks: Vec<f64> = self
            .edges_in(xlo + ylo - 1e-12, xhi + yhi + 1e-12)
            .iter()
            .flat_map(|&e| [e - ylo, e - yhi])
            .collect();
        let mut inner_breaks: Vec<f64> = Vec::with_capacity(8);
        let (mut ys, mut ws, mut ks) = (Vec::new(), Vec::new(), Vec::new());
        self.integrate_bin(i, &outer_breaks, |x, wx| {
            let phi_i = self.basis(i, x);
            let xi_i = self.xi(i, x);
            inner_breaks.clear();
            inner_breaks.extend(self.edges_in(x + ylo, x + yhi).iter().map(|&e| e - x));
            inner_breaks.push(x); // kink of |x^a − y^a| on the diagonal
            // inner integral, one target per sub-interval; the kernel at
            // all its points in one call
            ys.clear();
            ws.clear();
            self.integrate_bin(j, &inner_breaks, |y, wy| {
                ys.push(y);
                ws.push(wy);
            });
            ks.resize(ys.len(), 0.0);
            self.kernel.rates_from(x, &ys, &mut ks);
            for ((&y, &wy), &k) in ys.iter().zip(&ws).zip(&ks) {
                if k == 0.0 {
                    continue;
                }
                let phi_j = self.basis(j, y);
                let z = x + y;
                let f = w * wx * wy * k;
                let q = [
                    f * phi_i[0] * phi_j[0],
                    f * phi_i[0] * phi_j[1],
                    f * phi_i[1] * phi_j[0],
                    f * phi_i[1] * phi_j[1],
                ];
                let xi_j = self.xi(j, y);
                for m in 0..4 {
                    acc.pair.coll[m] += q[m];
                    acc.pair.loss_si[m] += q[m] * xi_i;
                    acc.pair.loss_sj[m] += q[m] * xi_j;
                }
                let t = self.target(z);
                let sink = t == self.centre.len();
                if self.exact[i] && self.exact[j] && !sink && !self.exact[t] {
                    // an integer product landing in a cell: the mass k + l
                    // stands for the unit interval [k + l − ½, k + l + ½],
                    // as the integer bins do, so that cells are filled
                    // smoothly rather than as a comb of one to three masses
                    self.deposit_unit_interval(z, q, &mut acc);
                    continue;
                }
                let second = if sink { z } else { self.xi(t, z) };
                let b = acc.birth(t as u32);
                for m in 0..4 {
                    b.n[m] += q[m];
                    b.s[m] += q[m] * second;
                }
            }
        });
        acc
    }

    /// Births `q` spread uniformly over `[z − ½, z + ½]` (split at edges);
    /// number and mass are those of a point at `z`.
    fn deposit_unit_interval(&self, z: f64, q: [f64; 4], acc: &mut PairAccumulator) {
        let (a, b) = (z - 0.5, z + 0.5);
        let mut pts: Vec<f64> = std::iter::once(a)
            .chain(self.edges_in(a, b).iter().copied())
            .chain(std::iter::once(b))
            .collect();
        pts.dedup();
        for w in pts.windows(2) {
            let t = self.target(0.5 * (w[0] + w[1]));
            let sink = t == self.centre.len();
            gauss_legendre(w[0], w[1], |zz, wz| {
                let second = if sink { zz } else { self.xi(t, zz) };
                let birth = acc.birth(t as u32);
                for m in 0..4 {
                    birth.n[m] += q[m] * wz;
                    birth.s[m] += q[m] * wz * second;
                }
            });
        }
    }

    /// Fixed pivot: a product `x_i + x_j` between pivots `x_t ≤ z < x_{t+1}`
    /// is shared so that number and mass are conserved.
    fn fixed_pivot_pair(&self, i: usize, j: usize, w: f64, acc: &mut PairAccumulator) {
        let (xi, xj) = (self.centre[i], self.centre[j]);
        let k = w * self.kernel.rate(xi, xj);
        acc.pair.coll[0] = k;
        let z = xi + xj;
        let n = self.centre.len();
        let t = self.centre.partition_point(|&c| c <= z);
        if t == 0 {
            unreachable!("products are heavier than the lightest pivot");
        }
        let lower = t - 1;
        if self.centre[lower] == z {
            acc.birth(lower as u32).n[0] += k;
        } else if t < n {
            let (a, b) = (self.centre[lower], self.centre[t]);
            let frac = (b - z) / (b - a);
            acc.birth(lower as u32).n[0] += frac * k;
            acc.birth(t as u32).n[0] += (1.0 - frac) * k;
        } else {
            let sink = acc.birth(n as u32);
            sink.n[0] += k;
            sink.s[0] += k * z;
        }
    }
}
