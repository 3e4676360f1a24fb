//! The driver loop: tolerances, output times and s-values, stop conditions,
//! grid growth, conservation checks and statistics. The methods only step.

use crate::controller::{PiController, error_norm};
use crate::explicit::ExplicitRk;
use crate::rosenbrock::Rosenbrock;
use crate::system::Stats;
use crate::tableau::{DORMAND_PRINCE_54, RODAS4};
use crate::{Init, initial_state};
use crate::{OdeError, Scheme, Sectional, SumMethod};
use smolsed_kernel::{GridSpec, Kernel, MassGrid, Outputs};
use std::sync::Arc;
use std::time::Instant;

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// RODAS4: linearly implicit, L-stable, order 4(3), analytic Jacobian.
    Rodas4,
    /// Dormand–Prince 5(4): explicit, for non-stiff problems and as a cross-check.
    Dopri54,
}

impl Method {
    /// Parses a method name (`rodas4`, `dopri54`; `implicit`, `explicit` as aliases).
    pub fn from_name(name: &str) -> Result<Self, OdeError> {
        match name {
            "rodas4" | "implicit" | "rosenbrock" => Ok(Method::Rodas4),
            "dopri54" | "explicit" | "rk45" | "dopri5" => Ok(Method::Dopri54),
            other => Err(OdeError::InvalidOption(format!(
                "unknown method '{other}' (expected rodas4 or dopri54)"
            ))),
        }
    }

    /// Canonical name.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Rodas4 => RODAS4.name,
            Method::Dopri54 => DORMAND_PRINCE_54.name,
        }
    }
}

/// Solver settings, validated by [`SolverOptions::validate`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolverOptions {
    /// Time integrator.
    pub method: Method,
    /// Relative tolerance of the local error.
    pub rtol: f64,
    /// Absolute tolerance of the local error (number per unit volume).
    pub atol: f64,
    /// Step budget.
    pub max_steps: usize,
    /// Bin counts below `−negative_tolerance` are an error.
    pub negative_tolerance: f64,
    /// Relative mass drift (grid plus sink) that is an error.
    pub mass_tolerance: f64,
    /// The grid grows by a decade when the mass in its top half-decade
    /// exceeds this fraction of the total.
    pub grow_threshold: f64,
    /// How the collision sums are evaluated ([`SumMethod`]).
    #[serde(default)]
    pub sums: SumMethod,
}

impl SolverOptions {
    /// Defaults for a run with total initial number `n0`. The explicit method
    /// is the default because it was measured faster on every validation
    /// case (validation/README.md): the grid grows only as the distribution
    /// does, so its top bins never make the system stiff.
    pub fn defaults(n0: f64) -> Self {
        SolverOptions {
            method: Method::Dopri54,
            rtol: 1e-6,
            atol: 1e-12 * n0,
            max_steps: 1_000_000,
            negative_tolerance: 1e-9 * n0,
            mass_tolerance: 1e-9,
            grow_threshold: 1e-12,
            sums: SumMethod::Auto,
        }
    }

    /// Checks that tolerances are finite and positive.
    pub fn validate(&self) -> Result<(), OdeError> {
        if !(self.rtol.is_finite() && self.rtol > 0.0 && self.rtol < 1.0) {
            return Err(OdeError::InvalidOption(format!(
                "rtol must be a finite number in (0, 1), got {}",
                self.rtol
            )));
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return Err(OdeError::InvalidOption(format!(
                "atol must be a finite positive number, got {}",
                self.atol
            )));
        }
        Ok(())
    }
}

/// Why a run ended normally.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The last output time was reached.
    ReachedTime,
    /// The last s-value was reached.
    ReachedS,
}

/// The state at one output: the grid is a prefix of the final grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Time.
    pub t: f64,
    /// Number of bins of the grid at that time.
    pub n_bins: usize,
    /// `(N_b, S_b)` per bin, then sink number and mass.
    pub state: Vec<f64>,
}

/// A finished run: outputs, the final tables and the work counters.
#[derive(Debug, Clone)]
pub struct Solution {
    /// One snapshot per requested output.
    pub snapshots: Vec<Snapshot>,
    /// The rate equations on the final grid.
    pub system: Sectional,
    /// Work counters.
    pub stats: Stats,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// Largest relative mass drift seen, `|M1 + sink − M1(0)| / M1(0)`.
    pub max_mass_drift: f64,
}

impl Solution {
    /// A snapshot's state extended with zeros to the final grid.
    pub fn state_on_final_grid(&self, snap: &Snapshot) -> Vec<f64> {
        extend_state(&snap.state, snap.n_bins, self.system.n_bins())
    }
}

fn extend_state(u: &[f64], from: usize, to: usize) -> Vec<f64> {
    let mut v = vec![0.0; 2 * (to + 1)];
    v[..2 * from].copy_from_slice(&u[..2 * from]);
    v[2 * to] = u[2 * from];
    v[2 * to + 1] = u[2 * from + 1];
    v
}

enum Stepper {
    Implicit(Rosenbrock),
    Explicit(ExplicitRk),
}

impl Stepper {
    fn new(method: Method, dim: usize) -> Self {
        match method {
            Method::Rodas4 => Stepper::Implicit(Rosenbrock::new(&RODAS4, dim)),
            Method::Dopri54 => Stepper::Explicit(ExplicitRk::new(&DORMAND_PRINCE_54, dim)),
        }
    }

    fn embedded_order(&self) -> usize {
        match self {
            Stepper::Implicit(r) => r.tableau().embedded_order,
            Stepper::Explicit(e) => e.tableau().embedded_order,
        }
    }

    /// One step; returns with `f_new = f(y_new)` filled.
    fn step(
        &mut self,
        sys: &Sectional,
        y: &[f64],
        f0: &[f64],
        h: f64,
        y_new: &mut [f64],
        err: &mut [f64],
        f_new: &mut [f64],
        stats: &mut Stats,
    ) {
        match self {
            Stepper::Implicit(r) => {
                r.step(sys, y, f0, h, y_new, err, stats);
                sys.rhs(y_new, f_new);
                stats.rhs_evals += 1;
            }
            Stepper::Explicit(e) => e.step(sys, y, f0, h, y_new, err, f_new, stats),
        }
    }

    fn new_point(&mut self) {
        if let Stepper::Implicit(r) = self {
            r.new_point();
        }
    }
}

/// Accepted steps after which an s that has not risen past its peak on a
/// capped grid ends a run aimed at an s-value ([`OdeError::SPeaked`]).
pub const STALL_STEPS: usize = 1000;

/// An uncapped grid never grows past this mass (kernel values would overflow).
const MAX_GRID_TOP: f64 = 1e15;

/// `s = M2/M1` of a state.
pub fn weight_average(sys: &Sectional, u: &[f64]) -> f64 {
    let m = sys.moments012(u);
    m[2] / m[1]
}

/// Cubic Hermite interpolation between `(y0, f0)` and `(y1, f1)` over a step
/// `h`, at fraction `theta`.
fn hermite(y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64], h: f64, theta: f64, out: &mut [f64]) {
    let t = theta;
    let h00 = (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t);
    let h10 = t * (1.0 - t) * (1.0 - t);
    let h01 = t * t * (3.0 - 2.0 * t);
    let h11 = t * t * (t - 1.0);
    for i in 0..out.len() {
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
}

/// Builds the grid for `spec` (up to its cap, or a decade above K and the
/// initial masses), projects `init` with total number `n0` on it and calls
/// [`solve`]. The one entry point the CLI, tests and benchmarks share.
pub fn solve_from_init(
    spec: GridSpec,
    kernel: Arc<dyn Kernel>,
    scheme: Scheme,
    init: Init,
    n0: f64,
    outputs: &Outputs,
    options: &SolverOptions,
    progress: impl FnMut(f64, f64),
) -> Result<Solution, OdeError> {
    let top = spec
        .max_mass
        .unwrap_or_else(|| 10.0 * (spec.exact_below as f64 + 0.5).max(init.max_mass()));
    let grid = MassGrid::new(spec, top).map_err(|e| OdeError::InvalidOption(e.to_string()))?;
    // the sums asked for must suit the grid (check_sums also refuses a
    // grid past the tables' bins limit) before any state is made
    Sectional::check_sums(&grid, kernel.as_ref(), options.sums, scheme)?;
    let u0 = initial_state(&grid, scheme, init, n0);
    solve(grid, kernel, scheme, u0, outputs, options, progress)
}

/// Integrates the rate equations from `u0` on `grid` and records the state
/// at every requested output. The grid grows by a decade whenever mass
/// reaches its top half-decade, unless it is capped.
pub fn solve(
    grid: MassGrid,
    kernel: Arc<dyn Kernel>,
    scheme: Scheme,
    u0: Vec<f64>,
    outputs: &Outputs,
    options: &SolverOptions,
    mut progress: impl FnMut(f64, f64),
) -> Result<Solution, OdeError> {
    options.validate()?;
    let start = Instant::now();
    let mut stats = Stats::default();
    let table_start = Instant::now();
    let mut sys = Sectional::with_sums(grid, kernel.clone(), scheme, options.sums)?
        .with_gain_tolerance(options.rtol, options.atol);
    stats.table_seconds += table_start.elapsed().as_secs_f64();
    assert_eq!(u0.len(), sys.dim(), "initial state does not match the grid");
    check_dense_size(options.method, sys.dim())?;

    let targets: Vec<f64> = match outputs {
        Outputs::Times(v) | Outputs::SValues(v) => v.clone(),
    };
    let by_time = matches!(outputs, Outputs::Times(_));
    let mut next = 0usize;

    if options.method == Method::Dopri54 {
        sys.start_active_range(&u0, options.atol);
    }
    let mass0 = sys.moments012(&u0)[1];
    let mut y = u0;
    let mut t = 0.0f64;
    let mut dim = sys.dim();
    let mut f0 = vec![0.0; dim];
    sys.rhs(&y, &mut f0);
    stats.rhs_evals += 1;
    let mut stepper = Stepper::new(options.method, dim);
    let mut controller = PiController::new(stepper.embedded_order());
    let (mut y1, mut f1, mut err) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
    let mut h = initial_step(&y, &f0, options);
    let mut snapshots = Vec::with_capacity(targets.len());
    let mut max_drift = 0.0f64;
    // mass past the top when the grid last grew: growth answers new losses only
    let mut lost_at_growth = sys.lost(&y).1;
    // the largest s so far, its time and step (a capped grid's s can peak)
    let mut peak = (weight_average(&sys, &y), 0.0, 0usize);

    // initial s-values already reached (s0 itself) are recorded at t = 0
    while !by_time && next < targets.len() && weight_average(&sys, &y) >= targets[next] {
        snapshots.push(snapshot(&sys, t, &y));
        next += 1;
    }

    if !by_time && next < targets.len() && f0.iter().all(|&v| v == 0.0) {
        return Err(OdeError::NoEvolution {
            s0: weight_average(&sys, &y),
            target: targets[next],
        });
    }

    while next < targets.len() {
        if stats.steps + stats.rejected_steps >= options.max_steps {
            return Err(OdeError::TooManySteps {
                max_steps: options.max_steps,
                t,
                s: weight_average(&sys, &y),
            });
        }
        let mut hit_time = false;
        if by_time && t + h >= targets[next] * (1.0 - 1e-13) {
            h = targets[next] - t;
            hit_time = true;
        }
        stepper.step(&sys, &y, &f0, h, &mut y1, &mut err, &mut f1, &mut stats);
        let finite = y1.iter().all(|v| v.is_finite());
        let en = if finite {
            error_norm(&err, &y, &y1, options.rtol, options.atol)
        } else {
            f64::INFINITY
        };
        if en.is_nan() || en > 1.0 {
            stats.rejected_steps += 1;
            h *= controller.reject(en);
            if h < 1e-14 * t.max(1e-3) {
                if !finite {
                    return Err(OdeError::NonFinite { t, h });
                }
                return Err(OdeError::StepSizeTooSmall { t, h, err_norm: en });
            }
            continue;
        }

        // accepted: locate an s-value crossing inside the step
        let mut s1 = weight_average(&sys, &y1);
        if !by_time && s1 >= targets[next] {
            let target = targets[next];
            let theta = locate_crossing(&sys, &y, &f0, &y1, &f1, h, target);
            let mut h_star = theta * h;
            // refine with real steps (secant on s(step(h')) − target)
            let (mut ha, mut ga) = (h, s1 - target);
            for _ in 0..6 {
                stepper.step(
                    &sys, &y, &f0, h_star, &mut y1, &mut err, &mut f1, &mut stats,
                );
                s1 = weight_average(&sys, &y1);
                let g = s1 - target;
                if g.abs() <= 1e-12 * target || ga == g {
                    break;
                }
                let h_new = h_star - g * (h_star - ha) / (g - ga);
                ha = h_star;
                ga = g;
                h_star = h_new.clamp(0.0, h);
            }
            h = h_star;
        }
        stats.steps += 1;
        t += h;
        std::mem::swap(&mut y, &mut y1);
        std::mem::swap(&mut f0, &mut f1);
        stepper.new_point();
        if sys.advance_active(&y) {
            sys.rhs(&y, &mut f0);
            stats.rhs_evals += 1;
        }

        check_state(&sys, &y, t, mass0, options, &mut max_drift)?;
        let s_now = s1;
        if s_now > peak.0 {
            peak = (s_now, t, stats.steps);
        } else if !by_time && sys.grid().is_capped() && stats.steps - peak.2 >= STALL_STEPS {
            return Err(OdeError::SPeaked {
                target: targets[next],
                peak: peak.0,
                t_peak: peak.1,
                s: s_now,
                t,
            });
        }
        progress(t, s_now);
        if by_time {
            if hit_time {
                snapshots.push(snapshot(&sys, t, &y));
                next += 1;
            }
        } else {
            while next < targets.len() && s_now >= targets[next] * (1.0 - 1e-10) {
                snapshots.push(snapshot(&sys, t, &y));
                next += 1;
            }
        }
        if next == targets.len() {
            break;
        }
        let h_next = h * controller.accept(en);

        if needs_growth(&sys, &y, options.grow_threshold, lost_at_growth) {
            let mut grid = sys.grid().clone();
            let added = grid.grow_to(grid.top() * 10.0);
            if grid.top() > MAX_GRID_TOP || grid.len() > smolsed_kernel::MAX_BINS {
                return Err(OdeError::GridTooLarge {
                    bins: grid.len(),
                    top: grid.top(),
                    t,
                    s: s_now,
                });
            }
            let old_n = sys.n_bins();
            if added > 0 {
                let table_start = Instant::now();
                sys = sys.grown(grid);
                stats.table_seconds += table_start.elapsed().as_secs_f64();
                stats.grid_growths += 1;
                y = extend_state(&y, old_n, sys.n_bins());
                lost_at_growth = sys.lost(&y).1;
                dim = sys.dim();
                f0 = vec![0.0; dim];
                sys.rhs(&y, &mut f0);
                stats.rhs_evals += 1;
                stepper = Stepper::new(options.method, dim);
                y1 = vec![0.0; dim];
                f1 = vec![0.0; dim];
                err = vec![0.0; dim];
            }
        }
        h = h_next;
    }
    stats.wall_seconds = start.elapsed().as_secs_f64();
    stats.direct_fallback_bins = sys.direct_fallback_bins();
    sys.end_active_range();
    Ok(Solution {
        snapshots,
        system: sys,
        stats,
        stop_reason: if by_time {
            StopReason::ReachedTime
        } else {
            StopReason::ReachedS
        },
        max_mass_drift: max_drift,
    })
}

/// The implicit method's largest system: it holds the Jacobian and its LU
/// as two dense `dim × dim` matrices (2 × 512 MiB at this size).
pub const MAX_DENSE_UNKNOWNS: usize = 8192;

/// Refuses an implicit run whose dense matrices would not fit.
fn check_dense_size(method: Method, dim: usize) -> Result<(), OdeError> {
    if method == Method::Rodas4 && dim > MAX_DENSE_UNKNOWNS {
        let gib = 2.0 * (dim as f64).powi(2) * 8.0 / (1u64 << 30) as f64;
        return Err(OdeError::InvalidOption(format!(
            "the implicit method would hold two dense {dim} × {dim} matrices ({gib:.1} GiB) for {dim} unknowns, more than the limit of {MAX_DENSE_UNKNOWNS}; the explicit method needs none"
        )));
    }
    Ok(())
}

fn snapshot(sys: &Sectional, t: f64, y: &[f64]) -> Snapshot {
    Snapshot {
        t,
        n_bins: sys.n_bins(),
        state: y.to_vec(),
    }
}

/// A first step from the size of the derivative (Hairer et al., §II.4, simplified).
fn initial_step(y: &[f64], f: &[f64], options: &SolverOptions) -> f64 {
    let mut d0 = 0.0f64;
    let mut d1 = 0.0f64;
    for (yv, fv) in y.iter().zip(f) {
        let sc = options.atol + options.rtol * yv.abs();
        d0 = d0.max(yv.abs() / sc);
        d1 = d1.max(fv.abs() / sc);
    }
    if d1 <= 1e-300 {
        return 1e-6;
    }
    (0.01 * d0 / d1).clamp(1e-10, 1.0)
}

/// Fraction θ of the step where the interpolated s crosses `target`
/// (Illinois method on the cubic Hermite interpolant).
fn locate_crossing(
    sys: &Sectional,
    y0: &[f64],
    f0: &[f64],
    y1: &[f64],
    f1: &[f64],
    h: f64,
    target: f64,
) -> f64 {
    let mut buf = vec![0.0; y0.len()];
    let mut g = |theta: f64| {
        hermite(y0, f0, y1, f1, h, theta, &mut buf);
        weight_average(sys, &buf) - target
    };
    let (mut a, mut b) = (0.0, 1.0);
    let (mut ga, mut gb) = (g(a), g(b));
    if ga >= 0.0 {
        return 0.0;
    }
    let mut side = 0i32;
    for _ in 0..60 {
        let c = (a * gb - b * ga) / (gb - ga);
        let gc = g(c);
        if gc.abs() <= 1e-14 * target || (b - a) < 1e-14 {
            return c;
        }
        if gc < 0.0 {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (a + b)
}

fn check_state(
    sys: &Sectional,
    y: &[f64],
    t: f64,
    mass0: f64,
    options: &SolverOptions,
    max_drift: &mut f64,
) -> Result<(), OdeError> {
    let n = sys.n_bins();
    for b in 0..n {
        if y[2 * b] < -options.negative_tolerance {
            return Err(OdeError::NegativeDensity {
                bin: b,
                mass: sys.grid().bins()[b].pivot,
                value: y[2 * b],
                t,
                tolerance: options.negative_tolerance,
            });
        }
    }
    let m1 = sys.moments012(y)[1] + sys.lost(y).1;
    let drift = ((m1 - mass0) / mass0).abs();
    *max_drift = max_drift.max(drift);
    if drift > options.mass_tolerance {
        return Err(OdeError::MassNotConserved {
            t,
            drift,
            tolerance: options.mass_tolerance,
        });
    }
    Ok(())
}

/// True if the mass in the top half-decade of an uncapped grid exceeds
/// `threshold` of the total, or mass has left its top since it last grew
/// (`lost_before`).
fn needs_growth(sys: &Sectional, y: &[f64], threshold: f64, lost_before: f64) -> bool {
    let grid = sys.grid();
    if grid.is_capped() {
        return false;
    }
    let edge = grid.top() / 10f64.sqrt();
    let mut top = 0.0;
    let mut total = 0.0;
    for (b, bin) in grid.bins().iter().enumerate() {
        let m = sys.bin_mass(y, b);
        total += m;
        if bin.lo >= edge {
            top += m.abs();
        }
    }
    top > threshold * total || sys.lost(y).1 - lost_before > 1e-3 * threshold * total
}
