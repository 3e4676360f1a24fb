//! The fully discrete rate equations: every integer mass `1..=N` its own
//! bin, no pair tables.
//!
//! ```text
//! dn_k/dt = g_k − n_k L_k,   g_k = Σ_{i<j, i+j=k} K_ij n_i n_j + [k even] ½ K_hh n_h²  (h = k/2),
//!                            L_k = Σ_{j=1..N} K_kj n_j,
//! ```
//!
//! (paper eq. 6 with its factor ½, the loss over all j including j = k).
//! Products heavier than N go to the sink: its number and mass rates are
//! the sums over the pairs with `i + j > N` (zero when nothing can leave).
//! Number and mass are conserved to rounding with the direct sums, and to
//! the gains' accuracy with the fft sums (below [`FFT_RELATIVE_BOUND`] of
//! each and a floor, or in a run [`FFT_TOLERANCE_FRACTION`] of the
//! tolerances; the mass drift is checked by the driver every step).
//!
//! Two ways to evaluate the sums ([`SumMethod`]):
//!
//! * **direct** — every pair: N²/4 pairs for the gains, N² for the losses.
//!   The reference.
//! * **fft** — for a kernel with a separable form on i ≤ j,
//!   `K_ij = Σ_r c_r i^{p_r} j^{q_r}` ([`smolsed_kernel::SeparableForm`]):
//!   the losses in O(N r) from prefix and suffix sums of `j^e n_j`; the gains
//!   as a half-convolution, the triangle i < j split recursively into
//!   squares `[lo, mid) × [mid, hi)` (all i < j), each a full convolution of
//!   `c_r i^{p_r} n_i` with `j^{q_r} n_j` done by one real FFT per distinct
//!   exponent and side and one inverse, and direct sums on squares and
//!   triangles below [`DIRECT_BLOCK`]: O(N log² N).
//!
//! # Keeping each g_k's relative accuracy
//!
//! The FFT's rounding is absolute: an output many decades below the largest
//! of its square would lose every digit. Two measures keep each g_k to
//! relative accuracy:
//!
//! 1. the inputs of a square are tilted by `e^{γ(m − m0)}`, γ the smaller
//!    of the mean logarithmic decay rates of n over its two sides, and
//!    scaled to a largest value of 1 (a convolution commutes with the tilt,
//!    so the output is untilted exactly); an exponential tail becomes flat;
//! 2. every square adds to each of its outputs an estimate of its FFT
//!    rounding, [`FFT_ESTIMATE_MARGIN`] × `ε √log₂L Σ_r |c_r| ‖x_r‖₂‖y_r‖₂`
//!    (the rms size of a length-L FFT convolution's rounding, untilted), and
//!    every g_k whose summed estimate exceeds the accuracy it is kept to
//!    ([`FFT_RELATIVE_BOUND`] × |g_k| plus a floor, or in a run
//!    [`FFT_TOLERANCE_FRACTION`] of the tolerances) is summed again from scratch: pass `s = 1 … MAX_SPLIT` splits every
//!    square `s` more times (each side into 2^s parts, each part with its
//!    own tilt, so a front whose logarithm curves over a square is flat
//!    enough over its parts) and adds only the failing outputs; the bins
//!    that still fail are summed directly (counted in
//!    `Stats::direct_fallback_bins`).
//!
//! The estimate is calibrated, not a worst-case bound. Measured against
//! the pairwise sum from the kernel's `rate` (compensated, every term
//! positive) on the states of the 2048-mass run at t = 1, 3, 5 and on
//! exponential, Gaussian-front and cut-off power-law profiles (the example
//! `fft_error`), the FFT's error never exceeded 1.8 times the rms size,
//! including bins where the FFT had lost every digit; the margin of 100 is
//! 55 times that, and the largest error of a gain kept from the FFT was
//! 1.4e-14 relative. The rms size is used rather than the worst-case bound
//! `4 ε log₂L Σ_r |c_r| (‖x_r‖₂‖y_r‖₁ + ‖x_r‖₁‖y_r‖₂)` (kept in the
//! diagnostic, [`FftDiagnostic::bound`]): the bound is at least 115 times
//! the measured error (1400 times on the t = 5 state) and would send 1255
//! of 2048 bins of the t = 5 state to the direct sum, where the rms
//! estimate sends none.
//!
//! The tests compare the fft sums with the direct ones bin by bin, far tail
//! included (`crates/ode/tests/integration/discrete.rs`).

use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use smolsed_kernel::{Kernel, SeparableForm};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// How the sums of the fully discrete equations are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SumMethod {
    /// `fft` on a fully discrete grid when the kernel has a separable form,
    /// `scaled` on a hybrid grid when it is homogeneous (galerkin scheme),
    /// `tables` otherwise.
    #[default]
    Auto,
    /// Every pair of masses, no tables (fully discrete grids only).
    Direct,
    /// Prefix-sum losses and FFT gains (fully discrete grids, separable kernels).
    Fft,
    /// The Galerkin pair tables of [`crate::Sectional`] (every grid, at most
    /// [`smolsed_kernel::MAX_BINS`] bins).
    Tables,
    /// The same Galerkin tables held once per cell offset and scaled along
    /// the geometric grid by `r^λ` (kernels homogeneous of degree λ, grids
    /// of whole geometric cells; see `scaled.rs`): O(bins) to build, and a
    /// right-hand side of contiguous loops.
    Scaled,
}

impl SumMethod {
    /// Parses `auto`, `direct`, `fft`, `tables` or `scaled`.
    pub fn from_name(name: &str) -> Result<Self, crate::OdeError> {
        match name {
            "auto" => Ok(Self::Auto),
            "direct" => Ok(Self::Direct),
            "fft" => Ok(Self::Fft),
            "tables" => Ok(Self::Tables),
            "scaled" => Ok(Self::Scaled),
            other => Err(crate::OdeError::InvalidOption(format!(
                "unknown sum method '{other}' (expected auto, direct, fft, tables or scaled)"
            ))),
        }
    }

    /// Canonical name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Direct => "direct",
            Self::Fft => "fft",
            Self::Tables => "tables",
            Self::Scaled => "scaled",
        }
    }
}

/// Squares and triangles with at most this many pairs are summed directly.
pub const DIRECT_BLOCK: usize = 96 * 96;

/// A g_k whose accumulated FFT rounding estimate exceeds this fraction of
/// |g_k| is recomputed by the direct sum: the relative accuracy every gain
/// is kept to (dimensionless).
pub const FFT_RELATIVE_BOUND: f64 = 1e-11;

/// Gains need no relative accuracy below a floor: an FFT gain is kept
/// when its rounding estimate is within [`FFT_RELATIVE_BOUND`] of
/// `|g_k| + FFT_NUMBER_FLOOR · M0 · L_k`, `M0 = Σ n_m` and `L_k` the
/// loss rate of mass k (dimensionless). A gain error `δ` moves `n_k` by
/// about `δ / L_k` before the loss relaxes it, so a bin's absolute error
/// from the floor is at most about `FFT_RELATIVE_BOUND · FFT_NUMBER_FLOOR · M0`
/// (1e-51 of the total number): every `n_k` above `1e-30 M0` keeps its
/// relative accuracy, and the bins ahead of a steep front, whose gains
/// are many decades below anything the solver controls, are not summed
/// again pair by pair.
pub const FFT_NUMBER_FLOOR: f64 = 1e-40;

/// In a run, the gains are kept to this fraction of what the step
/// controller accepts: an FFT gain is kept when its rounding estimate is
/// within `FFT_TOLERANCE_FRACTION · (rtol |g_k| + atol L_k)`, each term no
/// tighter than the bounds without tolerances above. A gain error `δ ≤ f·atol·L_k`
/// moves `n_k` by at most about `f·atol` however long it acts (the loss
/// relaxes it on the time `1/L_k`), so the sums' error stays a thousandth
/// of the local error the solver allows in every bin; bins below `atol`
/// are not controlled by the solver at all (their counts are the step's
/// rounding), and summing their gains pair by pair would buy nothing
/// (dimensionless).
pub const FFT_TOLERANCE_FRACTION: f64 = 1e-3;

/// The FFT rounding estimate is this multiple of the rms size
/// `ε √log₂L Σ_r |c_r| ‖x_r‖₂‖y_r‖₂` of a length-L convolution's rounding;
/// the largest measured ratio of error to rms size was 1.8 (module docs).
pub const FFT_ESTIMATE_MARGIN: f64 = 100.0;

/// What the fft sums did on one state, per mass `0..=N` (number per unit
/// volume per unit time, except where said): the diagnostic of
/// [`crate::Sectional::fft_gain_diagnostic`].
#[derive(Debug, Clone)]
pub struct FftDiagnostic {
    /// Gains of the first pass (FFT squares and direct blocks).
    pub first: Vec<f64>,
    /// Worst-case bound of the first pass's FFT rounding,
    /// `4ε log₂L Σ|c_r|(‖x‖₂‖y‖₁ + ‖x‖₁‖y‖₂)` summed over the squares.
    pub bound: Vec<f64>,
    /// The rms size of that rounding, `ε √log₂L Σ|c_r| ‖x‖₂‖y‖₂`.
    pub rms: Vec<f64>,
    /// Final gains, after the refinement passes and the direct sums.
    pub gains: Vec<f64>,
    /// Bins summed again by each refinement pass, then directly (counts).
    pub passes: Vec<u64>,
    /// Loss rates `L_k = Σ_j K_kj n_j` (per unit time).
    pub loss: Vec<f64>,
    /// `(rel, abs)`: a gain was kept from the FFT when its rounding
    /// estimate was below `rel |g_k| + abs L_k` (`abs` a number per unit
    /// volume; without a run's tolerances `rel = FFT_RELATIVE_BOUND`,
    /// `abs = FFT_RELATIVE_BOUND · FFT_NUMBER_FLOOR · M0`).
    pub accuracy: (f64, f64),
}

/// Passes that sum the gains failing the rounding estimate again on squares
/// split once more each, before the direct sum takes the rest.
pub const MAX_SPLIT: u32 = 4;

/// The outputs a refinement pass sums: `mask[k]`, and `prefix[k]` the
/// number selected below k.
#[derive(Debug, Default)]
struct Selection {
    mask: Vec<bool>,
    prefix: Vec<u32>,
}

impl Selection {
    /// Whether any output in `a..=b` is selected.
    fn any(&self, a: usize, b: usize) -> bool {
        a <= b && self.prefix[b + 1] > self.prefix[a]
    }
}

/// The separable form with its powers tabulated: `pow[e][m] = m^{exps[e]}`.
#[derive(Debug, Clone)]
struct Form {
    /// `(c_r, index of p_r, index of q_r)`.
    terms: Vec<(f64, usize, usize)>,
    pow: Vec<Vec<f64>>,
}

/// The fully discrete equations on masses `1..=n`.
#[derive(Debug)]
pub(crate) struct Discrete {
    n: usize,
    fft: bool,
    form: Option<Form>,
    /// Dense K(i, j), `(n + 1)²`, for a kernel without a separable form.
    table: Option<Vec<f64>>,
    /// K(m, m) from the kernel itself (the diffsed form cancels to rounding there).
    diag: Vec<f64>,
    work: Mutex<Work>,
    fallbacks: AtomicU64,
    /// The run's `(rtol, atol)`, when the gains may be as loose as
    /// [`FFT_TOLERANCE_FRACTION`] of them.
    tolerance: Option<(f64, f64)>,
    /// Masses `1..=active` are integrated (see `advance_active`).
    active: usize,
    /// With an active range: the sink number it may lose per doubling and
    /// the sink's number when it last grew.
    active_growth: Option<(f64, f64)>,
}

/// The smallest active range of the fft sums (masses).
pub const ACTIVE_MIN: usize = 64;

/// The active range doubles when the number that left it since it last
/// grew exceeds this fraction of atol (dimensionless): what it leaves out
/// is a thousandth of what the solver's error control ignores in a single
/// bin. The sink holds that number and counts it as past the top. The
/// range's top bins are then less accurate than the others: measured
/// against the direct sums (256 masses from rods to t = 4, atol 1e-32),
/// bins of 1e-30 near the top differed by up to 3e-7 relative; at atol
/// 1e-35 by 1.6e-10. With the lost number or the number in the
/// range's top half above 1e-6 atol as the test, the range grew to the
/// whole grid at once on 16 384 masses (below atol the top half holds the
/// solver's noise).
pub const ACTIVE_FRACTION: f64 = 1e-3;

impl Clone for Discrete {
    fn clone(&self) -> Self {
        Discrete {
            n: self.n,
            fft: self.fft,
            form: self.form.clone(),
            table: self.table.clone(),
            diag: self.diag.clone(),
            work: Mutex::new(Work::default()),
            fallbacks: AtomicU64::new(self.fallbacks.load(Ordering::Relaxed)),
            tolerance: self.tolerance,
            active: self.active,
            active_growth: self.active_growth,
        }
    }
}

#[derive(Default)]
struct Work {
    /// The masses of this evaluation, `1..=n` (the active top).
    n: usize,
    nn: Vec<f64>,
    /// `f[e][m] = m^{e} n_m`.
    f: Vec<Vec<f64>>,
    /// `r[e][t] = f[e][n − t]` (the larger mass read forwards).
    r: Vec<Vec<f64>>,
    /// Suffix sums of `m^e n_m` and `m^{e+1} n_m` for the sink.
    suf1: Vec<Vec<f64>>,
    suf2: Vec<Vec<f64>>,
    loss: Vec<f64>,
    gain: Vec<f64>,
    /// Bins summed again per refinement pass, then directly (diagnostic).
    passes: Vec<u64>,
    /// Flops of the sums so far in this right-hand side (a count from the
    /// loop lengths, for the choice between refinement and direct sums).
    flops: f64,
    /// The worst-case bound of the FFT squares' rounding per bin (diagnostic).
    err: Vec<f64>,
    /// The rms size of the FFT squares' rounding per bin (the fallback test).
    err_rms: Vec<f64>,
    planner: Option<RealFftPlanner<f64>>,
    tilt: Vec<f64>,
    xin: Vec<f64>,
    spec_x: Vec<Vec<Complex<f64>>>,
    spec_y: Vec<Vec<Complex<f64>>>,
    acc: Vec<Complex<f64>>,
    out: Vec<f64>,
    scratch: Vec<Complex<f64>>,
}

impl std::fmt::Debug for Work {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Work")
    }
}

/// `Σ a_i b_i` with eight independent partial sums (vectorised).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

impl Discrete {
    /// The equations on masses `1..=n` for `kernel`; `fft` asks for the fast
    /// sums (the caller checked that the kernel is separable). A
    /// non-separable kernel is tabulated densely (the caller bounds `n`).
    pub(crate) fn new(n: usize, kernel: &dyn Kernel, fft: bool) -> Self {
        let form = kernel.separable().map(|f| tabulate(&f, n));
        assert!(
            !fft || form.is_some(),
            "the fft sums need a separable kernel"
        );
        let table = if form.is_none() {
            // every pair i ≤ j in one batch (one call for a user kernel)
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for i in 1..=n {
                for j in i..=n {
                    x.push(i as f64);
                    y.push(j as f64);
                }
            }
            let mut k = vec![0.0; x.len()];
            kernel.rates(&x, &y, &mut k);
            let mut t = vec![0.0; (n + 1) * (n + 1)];
            for ((&i, &j), &k) in x.iter().zip(&y).zip(&k) {
                let (i, j) = (i as usize, j as usize);
                t[i * (n + 1) + j] = k;
                t[j * (n + 1) + i] = k;
            }
            Some(t)
        } else {
            None
        };
        let diag = (0..=n)
            .map(|m| {
                if m == 0 {
                    0.0
                } else {
                    kernel.rate(m as f64, m as f64)
                }
            })
            .collect();
        Discrete {
            n,
            fft,
            form,
            table,
            diag,
            work: Mutex::new(Work::default()),
            fallbacks: AtomicU64::new(0),
            tolerance: None,
            active: n,
            active_growth: None,
        }
    }

    /// Lets the fft gains be as loose as [`FFT_TOLERANCE_FRACTION`] of the
    /// run's tolerances `rtol` (relative) and `atol` (number per unit volume).
    pub(crate) fn set_tolerance(&mut self, rtol: f64, atol: f64) {
        self.tolerance = Some((rtol, atol));
    }

    /// The accuracy the fft gains are kept to, `(rel, abs)`: a gain is kept
    /// when its rounding estimate is below `rel |g_k| + abs L_k`. `m0` is
    /// the state's total number.
    fn gain_accuracy(&self, m0: f64) -> (f64, f64) {
        let floor = FFT_RELATIVE_BOUND * FFT_NUMBER_FLOOR * m0;
        match self.tolerance {
            None => (FFT_RELATIVE_BOUND, floor),
            Some((rtol, atol)) => (
                FFT_RELATIVE_BOUND.max(FFT_TOLERANCE_FRACTION * rtol),
                floor.max(FFT_TOLERANCE_FRACTION * atol),
            ),
        }
    }

    /// Number of masses.
    pub(crate) fn len(&self) -> usize {
        self.n
    }

    /// Whether the fft sums are in use.
    pub(crate) fn uses_fft(&self) -> bool {
        self.fft
    }

    /// Gains recomputed by the direct sum so far (FFT bound too large).
    pub(crate) fn fallbacks(&self) -> u64 {
        self.fallbacks.load(Ordering::Relaxed)
    }

    /// K(i, j) for masses i, j ≥ 1.
    #[inline]
    fn k(&self, i: usize, j: usize) -> f64 {
        if i == j {
            return self.diag[i];
        }
        match (&self.form, &self.table) {
            (Some(f), _) => {
                let (x, y) = if i < j { (i, j) } else { (j, i) };
                f.terms
                    .iter()
                    .map(|&(c, p, q)| c * f.pow[p][x] * f.pow[q][y])
                    .sum()
            }
            (None, Some(t)) => t[i * (self.n + 1) + j],
            (None, None) => unreachable!("a kernel is either separable or tabulated"),
        }
    }

    /// Right-hand side on the state layout of [`crate::Sectional`]
    /// (`u[2(m−1)] = n_m`, odd slots zero, then sink number and mass).
    pub(crate) fn rhs(&self, u: &[f64], du: &mut [f64]) {
        let full = self.n;
        assert_eq!(u.len(), 2 * (full + 1));
        assert_eq!(du.len(), 2 * (full + 1));
        // masses above the active top are left out (their counts are zero
        // to the solver's accuracy; see `advance_active`)
        let n = self.active();
        let mut guard = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let w = &mut *guard;
        w.n = n;
        w.nn.resize(n + 1, 0.0);
        w.nn[0] = 0.0;
        for m in 1..=n {
            w.nn[m] = u[2 * (m - 1)];
        }
        w.loss.clear();
        w.loss.resize(n + 1, 0.0);
        w.gain.clear();
        w.gain.resize(n + 1, 0.0);
        if let Some(form) = &self.form {
            self.fill_weighted(form, w);
            if self.fft {
                self.loss_prefix(form, w);
                self.gain_fft(form, w);
            } else {
                self.loss_direct(w);
                self.gain_direct_form(form, w);
            }
        } else {
            self.loss_direct(w);
            for k in 2..=n {
                w.gain[k] = self.gain_table(&w.nn, k);
            }
        }
        for m in 1..=n {
            du[2 * (m - 1)] = w.gain[m] - w.nn[m] * w.loss[m];
            du[2 * (m - 1) + 1] = 0.0;
        }
        du[2 * n..2 * full].fill(0.0);
        let (sink_n, sink_m) = match (&self.form, self.fft) {
            (Some(form), true) => self.sink_suffix(form, w),
            _ => self.sink_direct(&w.nn),
        };
        du[2 * full] = sink_n;
        du[2 * full + 1] = sink_m;
    }

    /// The active top: masses `1..=active()` are integrated, the rest held
    /// at zero (`n` unless [`Discrete::set_active_range`] was called).
    pub(crate) fn active(&self) -> usize {
        self.active
    }

    /// Starts the active range at the smallest power of two, at least
    /// [`ACTIVE_MIN`], holding twice the heaviest occupied mass of `u`
    /// (at most n): the masses above are integrated only once products
    /// reach them ([`Discrete::advance_active`]). For the explicit
    /// methods only: the Jacobian is always that of the whole grid.
    pub(crate) fn set_active_range(&mut self, u: &[f64], atol: f64) {
        let top = (1..=self.n)
            .rev()
            .find(|&m| u[2 * (m - 1)] != 0.0)
            .unwrap_or(1);
        let start = (2 * top).next_power_of_two().max(ACTIVE_MIN).min(self.n);
        self.active = start;
        self.active_growth = Some((ACTIVE_FRACTION * atol, u[2 * self.n]));
    }

    /// Ends the active range: every mass is integrated again (the
    /// equations a finished run hands back are those of the whole grid).
    pub(crate) fn end_active_range(&mut self) {
        self.active = self.n;
        self.active_growth = None;
    }

    /// After an accepted step to `u`: doubles the active range (up to n)
    /// when the number that left it since it last grew exceeds
    /// [`ACTIVE_FRACTION`] × atol. Until the range covers every
    /// mass, the sink holds what the masses above it would have held (about
    /// that number per doubling: the test runs after each accepted step,
    /// and one step may send more); the right-hand side changes when this
    /// returns true.
    pub(crate) fn advance_active(&mut self, u: &[f64]) -> bool {
        let n = self.n;
        let active = self.active();
        match self.active_growth {
            Some((limit, at)) if active < n && u[2 * n] - at > limit => {
                self.active = (2 * active).min(n);
                self.active_growth = Some((limit, u[2 * n]));
                true
            }
            _ => false,
        }
    }

    /// Number and mass rates into the sink, pair by pair: `i ≤ j`, `i + j > n`.
    fn sink_direct(&self, nn: &[f64]) -> (f64, f64) {
        let n = nn.len() - 1;
        let (mut sn, mut sm) = (0.0, 0.0);
        for i in 1..=n {
            for j in i.max(n + 1 - i)..=n {
                let w = if i == j { 0.5 } else { 1.0 };
                let r = w * self.k(i, j) * nn[i] * nn[j];
                sn += r;
                sm += (i + j) as f64 * r;
            }
        }
        (sn, sm)
    }

    /// The same from suffix sums `S_e(m) = Σ_{j≥m} j^e n_j` and
    /// `T_e(m) = Σ_{j≥m} j^{e+1} n_j`: each i's partners are `j ≥ max(i + 1, n + 1 − i)`
    /// plus the diagonal pair when `2i > n`. Computed directly (not as the
    /// collisions less the births) so that it is exactly zero when nothing
    /// can leave and never carries the others' rounding.
    fn sink_suffix(&self, form: &Form, w: &mut Work) -> (f64, f64) {
        let n = w.n;
        let ne = form.pow.len();
        // suffix sums s1[e][m], s2[e][m], m = 1..=n+1 (buffers kept in `w`)
        let (mut s1, mut s2) = (std::mem::take(&mut w.suf1), std::mem::take(&mut w.suf2));
        s1.resize_with(ne, Vec::new);
        s2.resize_with(ne, Vec::new);
        for e in 0..ne {
            s1[e].resize(n + 2, 0.0);
            s2[e].resize(n + 2, 0.0);
            s1[e][n + 1] = 0.0;
            s2[e][n + 1] = 0.0;
            for m in (1..=n).rev() {
                s1[e][m] = s1[e][m + 1] + w.f[e][m];
                s2[e][m] = s2[e][m + 1] + m as f64 * w.f[e][m];
            }
        }
        let (mut sn, mut sm) = (0.0, 0.0);
        for i in 1..=n {
            let start = (i + 1).max(n + 1 - i);
            if start <= n {
                let (mut a, mut b) = (0.0, 0.0);
                for &(c, p, q) in &form.terms {
                    a += c * w.f[p][i] * s1[q][start];
                    b += c * w.f[p][i] * s2[q][start];
                }
                sn += a;
                sm += i as f64 * a + b;
            }
            if 2 * i > n {
                let r = 0.5 * self.diag[i] * w.nn[i] * w.nn[i];
                sn += r;
                sm += 2.0 * i as f64 * r;
            }
        }
        (w.suf1, w.suf2) = (s1, s2);
        (sn, sm)
    }

    /// `f[e][m] = m^e n_m` and its reverse `r[e][t] = f[e][n − t]`.
    fn fill_weighted(&self, form: &Form, w: &mut Work) {
        let n = w.n;
        let ne = form.pow.len();
        w.f.resize_with(ne, Vec::new);
        w.r.resize_with(ne, Vec::new);
        for e in 0..ne {
            let (f, r) = (&mut w.f[e], &mut w.r[e]);
            f.resize(n + 1, 0.0);
            r.resize(n + 1, 0.0);
            for m in 0..=n {
                f[m] = form.pow[e][m] * w.nn[m];
            }
            for t in 0..=n {
                r[t] = f[n - t];
            }
        }
    }

    fn loss_direct(&self, w: &mut Work) {
        for k in 1..=w.n {
            let mut s = 0.0;
            for j in 1..=w.n {
                s += self.k(k, j) * w.nn[j];
            }
            w.loss[k] = s;
        }
    }

    /// `L_k` from prefix sums `A_e(k) = Σ_{j<k} j^e n_j` and suffix sums
    /// `B_e(k) = Σ_{j>k} j^e n_j`, each accumulated in its own direction.
    fn loss_prefix(&self, form: &Form, w: &mut Work) {
        let n = w.n;
        let ne = form.pow.len();
        let mut acc = vec![0.0; ne];
        for k in 1..=n {
            let mut s = 0.0;
            for &(c, p, q) in &form.terms {
                // j < k: j is the smaller mass
                s += c * form.pow[q][k] * acc[p];
            }
            w.loss[k] = s;
            for e in 0..ne {
                acc[e] += w.f[e][k];
            }
        }
        acc.iter_mut().for_each(|a| *a = 0.0);
        for k in (1..=n).rev() {
            let mut s = 0.0;
            for &(c, p, q) in &form.terms {
                s += c * form.pow[p][k] * acc[q];
            }
            w.loss[k] += s + self.diag[k] * w.nn[k];
            for e in 0..ne {
                acc[e] += w.f[e][k];
            }
        }
    }

    /// Σ over pairs `i0 ≤ i < i1`, `j = k − i`, `i < j`, of the separable
    /// products, plus the diagonal term when `k` is even and `k/2` is in range.
    #[inline]
    fn antidiagonal(&self, form: &Form, w: &Work, k: usize, i0: usize, i1: usize) -> f64 {
        // i < j ⇔ i < k/2 ⇔ i ≤ (k − 1)/2
        let hi = i1.min(k.div_ceil(2));
        if hi <= i0 {
            return 0.0;
        }
        let n = w.n;
        // j = k − i ⇒ r index n − k + i
        let (a, b) = (i0, hi);
        let mut s = 0.0;
        for &(c, p, q) in &form.terms {
            s += c * dot(&w.f[p][a..b], &w.r[q][n + a - k..n + b - k]);
        }
        s
    }

    fn diagonal_gain(&self, w: &Work, k: usize) -> f64 {
        if k.is_multiple_of(2) {
            let h = k / 2;
            0.5 * self.diag[h] * w.nn[h] * w.nn[h]
        } else {
            0.0
        }
    }

    fn gain_direct_form(&self, form: &Form, w: &mut Work) {
        for k in 2..=w.n {
            let g = self.antidiagonal(form, w, k, 1, k) + self.diagonal_gain(w, k);
            w.gain[k] = g;
        }
    }

    fn gain_table(&self, nn: &[f64], k: usize) -> f64 {
        let mut s = 0.0;
        for i in 1..k.div_ceil(2) {
            s += self.k(i, k - i) * nn[i] * nn[k - i];
        }
        if k.is_multiple_of(2) {
            let h = k / 2;
            s += 0.5 * self.diag[h] * nn[h] * nn[h];
        }
        s
    }

    fn gain_fft(&self, form: &Form, w: &mut Work) {
        let n = w.n;
        w.err.clear();
        w.err.resize(n + 1, 0.0);
        w.err_rms.clear();
        w.err_rms.resize(n + 1, 0.0);
        if w.planner.is_none() {
            w.planner = Some(RealFftPlanner::new());
        }
        w.flops = 0.0;
        self.triangle(form, w, 1, n + 1, None);
        let first_pass = w.flops;
        for k in 2..=n {
            w.gain[k] += self.diagonal_gain(w, k);
        }
        // above twice the largest occupied mass no pair lands: those gains
        // are exactly zero (the FFT leaves its rounding there)
        let top = (1..=n).rev().find(|&m| w.nn[m] != 0.0).unwrap_or(0);
        for k in (2 * top + 1).max(2)..=n {
            w.gain[k] = 0.0;
            w.err_rms[k] = 0.0;
        }
        // bins whose estimate fails are summed again from scratch on squares
        // split `split` more times (each side into 2^split parts, each part
        // with its own tilt), then, after MAX_SPLIT passes, directly
        let mut sel = Selection::default();
        w.passes.clear();
        let (rel, abs) = self.gain_accuracy(w.nn.iter().sum::<f64>());
        for split in 1..=MAX_SPLIT + 1 {
            sel.mask.clear();
            sel.mask.extend((0..=n).map(|k| {
                k >= 2
                    && FFT_ESTIMATE_MARGIN * w.err_rms[k] > rel * w.gain[k].abs() + abs * w.loss[k]
            }));
            let count = sel.mask.iter().filter(|&&b| b).count();
            w.passes.push(count as u64);
            if count == 0 {
                return;
            }
            // a pass on 4^split times as many squares, each 2^split times
            // smaller, costs about 2^split first passes; the direct sums of
            // the failing bins cost 2 r k/2 flops each
            let r = form.terms.len() as f64;
            let direct: f64 = (0..=n).filter(|&k| sel.mask[k]).map(|k| r * k as f64).sum();
            if split > MAX_SPLIT || direct <= first_pass * 2f64.powi(split as i32) {
                break;
            }
            sel.prefix.clear();
            sel.prefix.push(0);
            for &b in &sel.mask {
                let last = *sel.prefix.last().expect("starts with 0");
                sel.prefix.push(last + u32::from(b));
            }
            for k in 0..=n {
                if sel.mask[k] {
                    w.gain[k] = 0.0;
                    w.err_rms[k] = 0.0;
                }
            }
            self.triangle(form, w, 1, n + 1, Some((&sel, split)));
            for k in 2..=n {
                if sel.mask[k] {
                    w.gain[k] += self.diagonal_gain(w, k);
                }
            }
        }
        let mut fallbacks = 0;
        for k in 2..=n {
            if sel.mask[k] {
                w.gain[k] = self.antidiagonal(form, w, k, 1, k) + self.diagonal_gain(w, k);
                fallbacks += 1;
            }
        }
        self.fallbacks.fetch_add(fallbacks, Ordering::Relaxed);
    }

    /// Pairs `lo ≤ i < j < hi` with `i + j ≤ n`; with `sel`, only the
    /// selected outputs, the squares split `sel.1` more times.
    fn triangle(
        &self,
        form: &Form,
        w: &mut Work,
        lo: usize,
        hi: usize,
        sel: Option<(&Selection, u32)>,
    ) {
        let n = w.n;
        if hi <= lo + 1 || 2 * lo + 1 > n {
            return;
        }
        let kmax = (2 * hi - 3).min(n);
        if let Some((s, _)) = sel
            && !s.any(2 * lo + 1, kmax)
        {
            return;
        }
        let len = hi - lo;
        if len * len / 2 <= DIRECT_BLOCK {
            for k in (2 * lo + 1)..=kmax {
                if sel.is_some_and(|(s, _)| !s.mask[k]) {
                    continue;
                }
                // i ≥ lo and j = k − i < hi ⇒ i > k − hi
                let i0 = lo.max((k + 1).saturating_sub(hi));
                w.gain[k] += self.antidiagonal(form, w, k, i0, hi);
                w.flops += (2 * form.terms.len() * hi.min(k.div_ceil(2)).saturating_sub(i0)) as f64;
            }
            return;
        }
        let mid = lo + len / 2;
        self.square(
            form,
            w,
            Block {
                i0: lo,
                i1: mid,
                j0: mid,
                j1: hi,
            },
            sel,
        );
        self.triangle(form, w, lo, mid, sel);
        self.triangle(form, w, mid, hi, sel);
    }

    /// Pairs `i ∈ [i0, i1)`, `j ∈ [j0, j1)` of `block` (every i < j) with
    /// `i + j ≤ n`; with `sel`, only the selected outputs, the square split
    /// into `4^sel.1` squares first.
    fn square(&self, form: &Form, w: &mut Work, block: Block, sel: Option<(&Selection, u32)>) {
        let n = w.n;
        let Block { i0, j0, j1, .. } = block;
        if i0 + j0 > n {
            return;
        }
        let block = Block {
            j1: j1.min(n + 1 - i0),
            ..block
        };
        let (k0, kmax) = block.outputs(n);
        if let Some((s, _)) = sel
            && !s.any(k0, kmax)
        {
            return;
        }
        let direct = Self::direct_is_cheaper(form, block, k0, kmax, sel);
        if let Some((s, split)) = sel
            && split > 0
            && !direct
        {
            let sub = Some((s, split - 1));
            for quarter in block.quarters() {
                self.square(form, w, quarter, sub);
            }
            return;
        }
        if direct {
            self.square_direct(form, w, block, sel);
        } else {
            self.square_fft(form, w, block, sel);
        }
    }

    /// Whether the square `block` with outputs `k0..=kmax` is summed pair by
    /// pair: always for a small or thin square; with `sel`, when the direct
    /// sums of the selected outputs (at most min(li, lj) pairs each) cost
    /// fewer flops than the FFTs of the 4^split parts.
    fn direct_is_cheaper(
        form: &Form,
        block: Block,
        k0: usize,
        kmax: usize,
        sel: Option<(&Selection, u32)>,
    ) -> bool {
        let (li, lj) = (block.i1 - block.i0, block.j1 - block.j0);
        let direct = li * lj <= DIRECT_BLOCK || li.min(lj) < MIN_FFT_SIDE;
        match sel {
            Some((s, split)) if !direct => {
                let cnt = (s.prefix[kmax + 1] - s.prefix[k0]) as f64;
                let r = form.terms.len() as f64;
                let direct_flops = 2.0 * r * cnt * li.min(lj) as f64;
                let parts = 4f64.powi(split as i32);
                let l =
                    ((li + lj - 1).next_power_of_two() as f64 / 2f64.powi(split as i32)).max(2.0);
                let ffts = (2 * form.pow.len() + 1) as f64;
                let fft_flops = parts * ffts * (2.5 * l * l.log2() + 10.0 * l);
                direct_flops <= fft_flops
            }
            _ => direct,
        }
    }

    /// The square's gains pair by pair.
    fn square_direct(
        &self,
        form: &Form,
        w: &mut Work,
        block: Block,
        sel: Option<(&Selection, u32)>,
    ) {
        let n = w.n;
        let Block { i0, i1, j0, j1 } = block;
        let (k0, kmax) = block.outputs(n);
        for k in k0..=kmax {
            if !sel.is_none_or(|(s, _)| s.mask[k]) {
                continue;
            }
            let a = i0.max((k + 1).saturating_sub(j1));
            let b = i1.min(k + 1 - j0);
            if b > a {
                let mut s = 0.0;
                for &(c, p, q) in &form.terms {
                    s += c * dot(&w.f[p][a..b], &w.r[q][n + a - k..n + b - k]);
                }
                w.gain[k] += s;
                w.flops += (2 * form.terms.len() * (b - a)) as f64;
            }
        }
    }

    /// The square's gains as one FFT convolution per term of the separable
    /// form, its inputs tilted and scaled (module docs), with the estimate
    /// of its rounding added to every output's.
    fn square_fft(&self, form: &Form, w: &mut Work, block: Block, sel: Option<(&Selection, u32)>) {
        let Block { i0, i1, j0, j1 } = block;
        // skip a square with nothing on one side
        if w.nn[i0..i1].iter().all(|&v| v == 0.0) || w.nn[j0..j1].iter().all(|&v| v == 0.0) {
            return;
        }
        let len = (i1 - i0 + j1 - j0 - 1).next_power_of_two();
        let Some((sx, sy)) = tilt(w, block, len) else {
            return;
        };
        let ne = form.pow.len();
        let lf = len as f64;
        w.flops += (2 * ne + 1) as f64 * (2.5 * lf * lf.log2() + 10.0 * lf);
        let planner = w.planner.as_mut().expect("planner made in gain_fft");
        let plans = (planner.plan_fft_forward(len), planner.plan_fft_inverse(len));
        let (bound, rms) = convolve(form, w, block, &plans, (sx, sy));
        let (k0, kmax) = block.outputs(w.n);
        let norm = sx * sy / len as f64;
        let bound_scale = sx * sy;
        for k in k0..=kmax {
            if !sel.is_none_or(|(s, _)| s.mask[k]) {
                continue;
            }
            let s = k - k0;
            let untilt = 1.0 / w.tilt[s];
            w.gain[k] += w.out[s] * norm * untilt;
            w.err[k] += bound * bound_scale * untilt;
            w.err_rms[k] += rms * bound_scale * untilt;
        }
    }

    /// The fft gains of the first pass with the worst-case bound and the
    /// rms size of their rounding, per bin `0..=n`; the final gains; the
    /// bins summed again by each refinement pass and directly; the loss
    /// rates `L_k` (diagnostic).
    pub(crate) fn fft_gain_diagnostic(&self, u: &[f64]) -> FftDiagnostic {
        let n = self.n;
        let form = self
            .form
            .as_ref()
            .expect("the fft sums need a separable form");
        let mut w = Work {
            n,
            ..Work::default()
        };
        w.nn.resize(n + 1, 0.0);
        for m in 1..=n {
            w.nn[m] = u[2 * (m - 1)];
        }
        w.gain.resize(n + 1, 0.0);
        w.err.resize(n + 1, 0.0);
        w.err_rms.resize(n + 1, 0.0);
        w.planner = Some(RealFftPlanner::new());
        w.loss.resize(n + 1, 0.0);
        self.fill_weighted(form, &mut w);
        self.loss_prefix(form, &mut w);
        self.triangle(form, &mut w, 1, n + 1, None);
        for k in 2..=n {
            w.gain[k] += self.diagonal_gain(&w, k);
        }
        let (first, bound, rms) = (w.gain.clone(), w.err.clone(), w.err_rms.clone());
        w.gain.iter_mut().for_each(|g| *g = 0.0);
        self.gain_fft(form, &mut w);
        FftDiagnostic {
            first,
            bound,
            rms,
            gains: w.gain,
            passes: w.passes,
            accuracy: self.gain_accuracy(w.nn.iter().sum::<f64>()),
            loss: w.loss,
        }
    }

    /// Dense Jacobian, column-major over the whole state (`dim = 2(n + 1)`).
    pub(crate) fn jacobian(&self, u: &[f64], jac: &mut [f64]) {
        let n = self.n;
        let d = 2 * (n + 1);
        assert_eq!(jac.len(), d * d);
        jac.fill(0.0);
        let nn: Vec<f64> = (0..=n)
            .map(|m| if m == 0 { 0.0 } else { u[2 * (m - 1)] })
            .collect();
        let mut krow = vec![0.0; n + 1];
        for l in 1..=n {
            for m in 1..=n {
                krow[m] = self.k(l, m);
            }
            let col = 2 * (l - 1) * d;
            let loss: f64 = (1..=n).map(|m| krow[m] * nn[m]).sum();
            // gain of k = l + m from partner m: ∂g_k/∂n_l = K_lm n_m
            for m in 1..=(n - l) {
                jac[col + 2 * (l + m - 1)] += krow[m] * nn[m];
            }
            // loss: −δ_kl L_l − n_k K_kl
            jac[col + 2 * (l - 1)] -= loss;
            for k in 1..=n {
                jac[col + 2 * (k - 1)] -= nn[k] * krow[k];
            }
            // the sink: partners m with l + m > n
            let (mut sn, mut sm) = (0.0, 0.0);
            for m in (n + 1 - l).max(1)..=n {
                let r = krow[m] * nn[m];
                sn += r;
                sm += (l + m) as f64 * r;
            }
            jac[col + 2 * n] = sn;
            jac[col + 2 * n + 1] = sm;
        }
    }
}

/// A square of mass pairs, `i ∈ [i0, i1)`, `j ∈ [j0, j1)`.
#[derive(Debug, Clone, Copy)]
struct Block {
    i0: usize,
    i1: usize,
    j0: usize,
    j1: usize,
}

impl Block {
    /// The first and last output mass of the block on masses `1..=n`.
    fn outputs(&self, n: usize) -> (usize, usize) {
        (self.i0 + self.j0, (self.i1 + self.j1 - 2).min(n))
    }

    /// The block split in four at the middle of each side.
    fn quarters(&self) -> [Block; 4] {
        let Block { i0, i1, j0, j1 } = *self;
        let (im, jm) = (i0 + (i1 - i0) / 2, j0 + (j1 - j0) / 2);
        [
            Block {
                i0,
                i1: im,
                j0,
                j1: jm,
            },
            Block {
                i0,
                i1: im,
                j0: jm,
                j1,
            },
            Block {
                i0: im,
                i1,
                j0,
                j1: jm,
            },
            Block {
                i0: im,
                i1,
                j0: jm,
                j1,
            },
        ]
    }
}

/// Squares with a side shorter than this are summed pair by pair: an FFT
/// of a thin square costs more than its direct sums.
const MIN_FFT_SIDE: usize = 16;

/// The largest tilt exponent over a transform, `γ L ≤ TILT_EXPONENT_LIMIT`:
/// `e^{γL}` stays below the largest double (e^709).
const TILT_EXPONENT_LIMIT: f64 = 650.0;

/// The tilt `e^{γs}` is computed afresh every this many entries and by
/// products in between (the products' rounding stays below 32 ε).
const TILT_RESTART: usize = 32;

/// Fills `w.tilt` for the square `block` over a transform of length `len`
/// and returns the scales `(sx, sy)` that give each side's tilted `n` a
/// largest value of 1, or `None` if a side is zero. The tilt is the
/// smaller of the two sides' mean logarithmic decay rates (that side
/// becomes flat, the other still decays: every output is then as large as
/// the FFT's rounding scale allows).
fn tilt(w: &mut Work, block: Block, len: usize) -> Option<(f64, f64)> {
    let Block { i0, i1, j0, j1 } = block;
    let decay = |a: usize, b: usize| -> f64 {
        let first = (a..b).find(|&m| w.nn[m] > 0.0);
        let last = (a..b).rev().find(|&m| w.nn[m] > 0.0);
        match (first, last) {
            (Some(x), Some(y)) if y > x => (w.nn[x].ln() - w.nn[y].ln()) / (y - x) as f64,
            _ => 0.0,
        }
    };
    let mut gamma = decay(i0, i1).min(decay(j0, j1));
    gamma = gamma.clamp(0.0, TILT_EXPONENT_LIMIT / len as f64);
    w.tilt.resize(len, 0.0);
    let step = gamma.exp();
    let mut t = 1.0;
    for (s, v) in w.tilt.iter_mut().enumerate() {
        if s % TILT_RESTART == 0 {
            t = (gamma * s as f64).exp();
        }
        *v = t;
        t *= step;
    }
    let scale = |lo: usize, hi: usize| {
        w.nn[lo..hi]
            .iter()
            .zip(&w.tilt)
            .map(|(v, t)| (v * t).abs())
            .fold(0.0, f64::max)
    };
    let (sx, sy) = (scale(i0, i1), scale(j0, j1));
    (sx != 0.0 && sy != 0.0).then_some((sx, sy))
}

/// The forward and inverse real FFT plans of one length.
type Plans = (
    std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
);

/// The convolution of the square's tilted, scaled sides (`scales`) summed
/// over the form's terms into `w.out`, with the worst-case bound and the
/// rms size of its rounding per unit of `sx sy` (module docs).
fn convolve(
    form: &Form,
    w: &mut Work,
    block: Block,
    plans: &Plans,
    scales: (f64, f64),
) -> (f64, f64) {
    let (fwd, inv) = plans;
    let len = w.tilt.len();
    let half = len / 2 + 1;
    let ne = form.pow.len();
    w.spec_x.resize_with(ne, Vec::new);
    w.spec_y.resize_with(ne, Vec::new);
    w.xin.resize(len, 0.0);
    w.scratch.resize(
        fwd.get_scratch_len().max(inv.get_scratch_len()),
        Complex::default(),
    );
    let (norm_x, norm_y) = transform_sides(form, w, block, fwd.as_ref(), scales);
    w.acc.clear();
    w.acc.resize(half, Complex::default());
    let mut bound = 0.0;
    let mut rms = 0.0;
    for &(c, p, q) in &form.terms {
        let (x, y) = (&w.spec_x[p], &w.spec_y[q]);
        for ((a, xv), yv) in w.acc.iter_mut().zip(x).zip(y) {
            *a += c * xv * yv;
        }
        bound += c.abs() * (norm_x[p].1 * norm_y[q].0 + norm_x[p].0 * norm_y[q].1);
        rms += c.abs() * norm_x[p].1 * norm_y[q].1;
    }
    w.acc[0].im = 0.0;
    w.acc[half - 1].im = 0.0;
    w.out.resize(len, 0.0);
    inv.process_with_scratch(&mut w.acc, &mut w.out, &mut w.scratch)
        .expect("buffer lengths match the plan");
    let bound = 4.0 * f64::EPSILON * (len as f64).log2().max(1.0) * bound;
    let rms = f64::EPSILON * (len as f64).log2().max(1.0).sqrt() * rms;
    (bound, rms)
}

/// The norms `(‖·‖₁, ‖·‖₂)` of one side's inputs, per exponent.
type Norms = Vec<(f64, f64)>;

/// The spectra of the tilted, scaled inputs of both sides, one per
/// exponent the form uses on that side, into `w.spec_x` and `w.spec_y`;
/// returns their norms `(‖·‖₁, ‖·‖₂)` per exponent and side.
fn transform_sides(
    form: &Form,
    w: &mut Work,
    block: Block,
    fwd: &dyn realfft::RealToComplex<f64>,
    (sx, sy): (f64, f64),
) -> (Norms, Norms) {
    let len = w.tilt.len();
    let half = len / 2 + 1;
    let ne = form.pow.len();
    let mut norm_x = vec![(0.0, 0.0); ne];
    let mut norm_y = vec![(0.0, 0.0); ne];
    let mut used_x = vec![false; ne];
    let mut used_y = vec![false; ne];
    for &(_, p, q) in &form.terms {
        used_x[p] = true;
        used_y[q] = true;
    }
    let sides = [
        (block.i0, block.i1 - block.i0, sx),
        (block.j0, block.j1 - block.j0, sy),
    ];
    for (side, (start, count, scale)) in sides.into_iter().enumerate() {
        for e in 0..ne {
            if !(if side == 0 { used_x[e] } else { used_y[e] }) {
                continue;
            }
            let (mut l1, mut l2) = (0.0, 0.0);
            for s in 0..len {
                let v = if s < count {
                    w.f[e][start + s] * w.tilt[s] / scale
                } else {
                    0.0
                };
                l1 += v.abs();
                l2 += v * v;
                w.xin[s] = v;
            }
            let spec = if side == 0 {
                &mut w.spec_x[e]
            } else {
                &mut w.spec_y[e]
            };
            spec.resize(half, Complex::default());
            fwd.process_with_scratch(&mut w.xin, spec, &mut w.scratch)
                .expect("buffer lengths match the plan");
            if side == 0 {
                norm_x[e] = (l1, l2.sqrt());
            } else {
                norm_y[e] = (l1, l2.sqrt());
            }
        }
    }
    (norm_x, norm_y)
}

fn tabulate(form: &SeparableForm, n: usize) -> Form {
    let exps = form.exponents();
    let pow = exps
        .iter()
        .map(|&e| {
            (0..=n)
                .map(|m| {
                    if m == 0 {
                        0.0
                    } else if e == 0.0 {
                        1.0
                    } else if e == 1.0 {
                        m as f64
                    } else {
                        (m as f64).powf(e)
                    }
                })
                .collect()
        })
        .collect();
    let idx = |v: f64| exps.iter().position(|&e| e == v).expect("exponent listed");
    Form {
        terms: form
            .terms
            .iter()
            .map(|t| (t.coef, idx(t.p), idx(t.q)))
            .collect(),
        pow,
    }
}
