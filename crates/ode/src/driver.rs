//! The driver loop: output times and s-values, stop conditions, grid
//! growth, conservation checks and statistics. The integrator
//! (`integrator.rs`) steps; the methods only take one step.

use crate::integrator::{Accepted, Integrator};
use crate::system::Stats;
use crate::{Init, initial_state};
use crate::{Method, OdeError, Scheme, Sectional, SolverOptions};
use smolsed_kernel::{GridSpec, Kernel, MassGrid, Outputs};
use std::sync::Arc;
use std::time::Instant;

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
    /// Mass past the grid's top at this output (per unit volume): the
    /// sink's mass, never negative (a step's round-off below zero is 0).
    pub lost_mass: f64,
    /// `lost_mass` as a fraction of the initial total mass; a front end
    /// warns past [`LOST_MASS_WARNING`].
    pub lost_fraction: f64,
}

/// The fraction of the mass past the grid's top beyond which a run's
/// outputs describe a remnant rather than the whole system, and a front
/// end should say so: a thousandth, a few times the hybrid grid's own
/// error in the moments (M2 within 3·10⁻⁴ of the exact solutions on the
/// default grid, validation/README.md), so that a loss below it moves no
/// moment by much more than the discretisation already does
/// (dimensionless).
pub const LOST_MASS_WARNING: f64 = 1e-3;

/// The smallest fraction of the initial mass a grid must hold for an
/// output: the mass bookkeeping is exact to the mass tolerance (1e-9 of
/// the total by default), so the held mass, and s = M2/M1 from it, keep
/// three digits at this level. Below it a capped grid has lost its mass
/// past the top and its moments are what rounding leaves (a negative M1
/// among them); a run with an output still due ends with
/// [`OdeError::GridDrained`] (dimensionless).
pub const MIN_HELD_MASS_FRACTION: f64 = 1e-6;

/// The grid's growth counts as the moments' blow-up (gelation) when each
/// of the last [`GELATION_INTERVALS`] intervals between growths is at most
/// this fraction of the one before: the top then runs to infinity at a
/// finite time (for K = xy each decade takes 10^{−1/2} of the last; for a
/// kernel that does not gel the intervals stay equal, K = x + y, or grow).
pub const GELATION_RATIO: f64 = 0.5;

/// The number of successive shrinking intervals between growths that
/// make a blow-up ([`GELATION_RATIO`]).
pub const GELATION_INTERVALS: usize = 3;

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

/// `u` on `from` bins extended with empty bins to `to` bins, its two sink
/// entries moved past the new top.
pub(crate) fn extend_state(u: &[f64], from: usize, to: usize) -> Vec<f64> {
    let mut v = vec![0.0; 2 * (to + 1)];
    v[..2 * from].copy_from_slice(&u[..2 * from]);
    v[2 * to] = u[2 * from];
    v[2 * to + 1] = u[2 * from + 1];
    v
}

/// Accepted steps after which an s that has not risen past its peak on a
/// capped grid ends a run aimed at an s-value ([`OdeError::SPeaked`]).
pub const STALL_STEPS: usize = 1000;

/// An uncapped grid never grows past this mass (kernel values would overflow).
const MAX_GRID_TOP: f64 = 1e15;

/// An uncapped grid starts this factor above its integer masses and the
/// initial masses, and grows by this factor (a decade) at a time.
const GROWTH_FACTOR: f64 = 10.0;

/// An s-value counts as reached when s is within this fraction below it:
/// the located step ends within [`crate::S_VALUE_TOLERANCE`] on either
/// side, and one just below must not wait for the next crossing
/// (dimensionless).
const S_REACHED_FRACTION: f64 = 1e-10;

/// Mass leaving an uncapped grid's top since it last grew triggers growth
/// when it passes this fraction of the growth threshold (times the mass):
/// the grid grows before the lost mass approaches the threshold the top
/// half-decade is held to (dimensionless).
const LOSS_GROWTH_FRACTION: f64 = 1e-3;

/// `s = M2/M1` of a state.
pub fn weight_average(sys: &Sectional, u: &[f64]) -> f64 {
    let m = sys.moments012(u);
    m[2] / m[1]
}

/// A run's rate equations and start: the grid's layout, the kernel, the
/// birth-term scheme and the initial distribution with its total number.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The grid's layout (integer masses, bins per decade, largest mass).
    pub spec: GridSpec,
    /// The collision kernel K(x, y).
    pub kernel: Arc<dyn Kernel>,
    /// The birth-term discretisation.
    pub scheme: Scheme,
    /// The initial cluster populations.
    pub init: Init,
    /// Total initial number per unit volume.
    pub n0: f64,
}

/// Builds the grid for `problem.spec` (up to its cap, or a decade above K
/// and the initial masses), projects the initial distribution on it and
/// calls [`solve`]. The one entry point the CLI, tests and benchmarks
/// share.
pub fn solve_from_init(
    problem: &Problem,
    outputs: &Outputs,
    options: &SolverOptions,
    progress: impl FnMut(f64, f64),
) -> Result<Solution, OdeError> {
    let Problem {
        spec,
        ref kernel,
        scheme,
        ref init,
        n0,
    } = *problem;
    let top = spec
        .max_mass
        .unwrap_or_else(|| GROWTH_FACTOR * (spec.exact_below as f64 + 0.5).max(init.max_mass()));
    let grid = MassGrid::new(spec, top).map_err(|e| OdeError::InvalidOption(e.to_string()))?;
    // the sums asked for must suit the grid (check_sums also refuses a
    // grid past the tables' bins limit) before any state is made
    Sectional::check_sums(&grid, kernel.as_ref(), options.sums, scheme)?;
    let u0 = initial_state(&grid, scheme, init, n0);
    solve(grid, kernel.clone(), scheme, u0, outputs, options, progress)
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
    check_outputs(&grid, outputs)?;
    let start = Instant::now();
    let mut run = start_run(grid, kernel, scheme, u0, options)?;
    let mut schedule = Schedule::new(outputs);
    let mut watch = Watch::new(&run);
    schedule.record_initial(&mut run, watch.mass0)?;
    while schedule.pending() {
        let accepted = run.step(schedule.next_time())?;
        let s = schedule.locate(&mut run)?;
        run.commit();
        watch.check(&run, &schedule, s)?;
        progress(run.state.t, s);
        schedule.record(&run, accepted, s, watch.mass0);
        if !schedule.pending() {
            break;
        }
        run.propose(accepted.err_norm);
        watch.grow_if_needed(&mut run, &schedule, s)?;
    }
    let mut sys = run.sys;
    let mut stats = run.stats;
    stats.wall_seconds = start.elapsed().as_secs_f64();
    stats.direct_fallback_bins = sys.direct_fallback_bins();
    sys.end_active_range();
    Ok(Solution {
        snapshots: schedule.snapshots,
        system: sys,
        stats,
        stop_reason: if schedule.by_time {
            StopReason::ReachedTime
        } else {
            StopReason::ReachedS
        },
        max_mass_drift: watch.max_drift,
    })
}

/// Refuses s-values a grid with a largest mass cannot reach: s = M2/M1 of
/// the clusters on the grid never exceeds its largest mass.
fn check_outputs(grid: &MassGrid, outputs: &Outputs) -> Result<(), OdeError> {
    if let (Outputs::SValues(s), Some(top)) = (outputs, grid.spec().max_mass)
        && let Some(&target) = s.last()
        && target >= top
    {
        return Err(OdeError::SAboveTop { target, top });
    }
    Ok(())
}

/// The equations built for `grid` (their build timed), checked against the
/// method's limits, and the integration started from `u0`.
fn start_run<'a>(
    grid: MassGrid,
    kernel: Arc<dyn Kernel>,
    scheme: Scheme,
    u0: Vec<f64>,
    options: &'a SolverOptions,
) -> Result<Integrator<'a>, OdeError> {
    let mut stats = Stats::default();
    let table_start = Instant::now();
    let mut sys = Sectional::with_sums(grid, kernel, scheme, options.sums)?
        .with_gain_tolerance(options.rtol, options.atol);
    stats.table_seconds += table_start.elapsed().as_secs_f64();
    assert_eq!(u0.len(), sys.dim(), "initial state does not match the grid");
    check_dense_size(options.method, sys.dim())?;
    check_method(options.method, &sys)?;
    check_atol(options.atol, &sys, &u0)?;
    if options.method == Method::Dopri54 {
        sys.start_active_range(&u0, options.atol);
    }
    Ok(Integrator::new(sys, u0, options, stats))
}

/// The outputs asked for, the next one due and the snapshots taken.
struct Schedule {
    targets: Vec<f64>,
    by_time: bool,
    next: usize,
    snapshots: Vec<Snapshot>,
}

impl Schedule {
    fn new(outputs: &Outputs) -> Self {
        let targets: Vec<f64> = match outputs {
            Outputs::Times(v) | Outputs::SValues(v) => v.clone(),
        };
        Schedule {
            snapshots: Vec::with_capacity(targets.len()),
            by_time: matches!(outputs, Outputs::Times(_)),
            targets,
            next: 0,
        }
    }

    fn pending(&self) -> bool {
        self.next < self.targets.len()
    }

    /// The output time the next step must not pass (none for s-values).
    fn next_time(&self) -> Option<f64> {
        self.by_time.then(|| self.targets[self.next])
    }

    /// The s-value due next (none for output times or when all are taken).
    fn next_s(&self) -> Option<f64> {
        (!self.by_time && self.pending()).then(|| self.targets[self.next])
    }

    /// Records the s-values the initial state already reached (s0 itself)
    /// at t = 0, refuses a run whose rates underflow, and a run aimed at a
    /// larger s-value whose right-hand side vanishes.
    fn record_initial(&mut self, run: &mut Integrator<'_>, mass0: f64) -> Result<(), OdeError> {
        while let Some(target) = self.next_s()
            && weight_average(&run.sys, &run.state.y) >= target
        {
            self.snapshots
                .push(snapshot(&run.sys, run.state.t, &run.state.y, mass0));
            self.next += 1;
        }
        check_rate_range(run)?;
        let (sys, y) = (&run.sys, &run.state.y);
        if let Some(target) = self.next_s()
            && run.state.f.iter().all(|&v| v == 0.0)
        {
            return Err(OdeError::NoEvolution {
                s0: weight_average(sys, y),
                target,
            });
        }
        Ok(())
    }

    /// s at the end of the accepted step, which is first shortened to end
    /// on the next s-value if it crossed it.
    fn locate(&self, run: &mut Integrator<'_>) -> Result<f64, OdeError> {
        let s1 = weight_average(&run.sys, run.trial_state());
        match self.next_s() {
            Some(target) if s1 >= target => {
                run.locate(target)?;
                Ok(weight_average(&run.sys, run.trial_state()))
            }
            _ => Ok(s1),
        }
    }

    /// After a committed step at s: the snapshots of the outputs it reached.
    fn record(&mut self, run: &Integrator<'_>, accepted: Accepted, s: f64, mass0: f64) {
        let (sys, t, y) = (&run.sys, run.state.t, &run.state.y);
        if self.by_time {
            if accepted.hit_time {
                self.snapshots.push(snapshot(sys, t, y, mass0));
                self.next += 1;
            }
            return;
        }
        while self.pending() && s >= self.targets[self.next] * (1.0 - S_REACHED_FRACTION) {
            self.snapshots.push(snapshot(sys, t, y, mass0));
            self.next += 1;
        }
    }

    /// The output due next, `(target, by_time)` (none when all are taken).
    fn due(&self) -> Option<(f64, bool)> {
        self.pending()
            .then(|| (self.targets[self.next], self.by_time))
    }
}

/// What the driver watches over a run: mass conservation, the peak of s on
/// a capped grid, and the mass past the top when the grid last grew.
struct Watch {
    mass0: f64,
    max_drift: f64,
    /// Mass past the top when the grid last grew: growth answers new
    /// losses only.
    lost_at_growth: f64,
    /// The largest s so far, its time and step (a capped grid's s can peak).
    peak: (f64, f64, usize),
    /// The times the grid grew.
    growths: Vec<f64>,
}

impl Watch {
    fn new(run: &Integrator<'_>) -> Self {
        let (sys, y) = (&run.sys, &run.state.y);
        Watch {
            mass0: sys.moments012(y)[1],
            max_drift: 0.0,
            lost_at_growth: sys.lost(y).1,
            peak: (weight_average(sys, y), 0.0, 0),
            growths: Vec::new(),
        }
    }

    /// After a committed step at s: the state's counts and mass checked; on
    /// a capped grid with an output due, the run stopped when the grid no
    /// longer holds the mass an output needs, or (aimed at an s-value)
    /// when s has not risen past its peak for [`STALL_STEPS`] steps.
    fn check(&mut self, run: &Integrator<'_>, schedule: &Schedule, s: f64) -> Result<(), OdeError> {
        let (sys, t, steps) = (&run.sys, run.state.t, run.stats.steps);
        let y = &run.state.y;
        check_state(sys, y, t, self.mass0, run.options, &mut self.max_drift)?;
        if s > self.peak.0 {
            self.peak = (s, t, steps);
        }
        let Some((target, by_time)) = schedule.due() else {
            return Ok(());
        };
        if !sys.grid().is_capped() {
            return Ok(());
        }
        let held = sys.moments012(y)[1] / self.mass0;
        if held < MIN_HELD_MASS_FRACTION {
            return Err(OdeError::GridDrained {
                top: sys.grid().top(),
                held,
                lost: sys.lost(y).1 / self.mass0,
                t,
                s,
                peak: self.peak.0,
                t_peak: self.peak.1,
                target,
                by_time,
            });
        }
        if !by_time && steps - self.peak.2 >= STALL_STEPS {
            return Err(OdeError::SPeaked {
                target,
                peak: self.peak.0,
                t_peak: self.peak.1,
                s,
                t,
            });
        }
        Ok(())
    }

    /// Grows an uncapped grid by a decade when mass reached its top
    /// half-decade or left past it ([`needs_growth`]), up to the largest
    /// grid allowed; stops a run with an output time still due when the
    /// growths show the moments' blow-up before it ([`gelation_time`]).
    fn grow_if_needed(
        &mut self,
        run: &mut Integrator<'_>,
        schedule: &Schedule,
        s: f64,
    ) -> Result<(), OdeError> {
        let threshold = run.options.grow_threshold;
        if !needs_growth(&run.sys, &run.state.y, threshold, self.lost_at_growth) {
            return Ok(());
        }
        let mut grid = run.sys.grid().clone();
        let added = grid.grow_to(grid.top() * GROWTH_FACTOR);
        let t = run.state.t;
        if grid.top() > MAX_GRID_TOP || grid.len() > smolsed_kernel::MAX_BINS {
            return Err(OdeError::GridTooLarge {
                bins: grid.len(),
                top: grid.top(),
                t,
                s,
            });
        }
        if added == 0 {
            return Ok(());
        }
        run.resize(grid);
        self.lost_at_growth = run.sys.lost(&run.state.y).1;
        self.growths.push(t);
        if let Some(target) = schedule.next_time()
            && let Some(t_gel) = gelation_time(&self.growths)
            && t_gel < target
        {
            return Err(OdeError::Gelation {
                t_gel,
                t,
                s,
                top: run.sys.grid().top(),
                target,
            });
        }
        Ok(())
    }
}

/// The time at which the grid's top would reach infinity, from the times
/// of its growths by a decade: when each of the last
/// [`GELATION_INTERVALS`] intervals is at most [`GELATION_RATIO`] of the
/// one before, the intervals' geometric series summed from the last
/// growth, `t_n + d_n r/(1 − r)` with `r = d_n/d_{n−1}`.
pub fn gelation_time(growths: &[f64]) -> Option<f64> {
    let n = growths.len();
    if n < GELATION_INTERVALS + 2 {
        return None;
    }
    let d: Vec<f64> = growths[n - GELATION_INTERVALS - 2..]
        .windows(2)
        .map(|w| w[1] - w[0])
        .collect();
    let shrinking = d.windows(2).all(|w| w[1] <= GELATION_RATIO * w[0]);
    if !shrinking {
        return None;
    }
    let (prev, last) = (d[d.len() - 2], d[d.len() - 1]);
    let r = last / prev;
    Some(growths[n - 1] + last * r / (1.0 - r))
}

/// An absolute tolerance above this fraction of the initial total number
/// is refused: the solver would leave uncontrolled the counts that carry
/// the late distribution. Measured on the paper's default problem (diffsed
/// α = 0.55 from rods, s = 20, 150, 1000): atol = 1e-5 n0 moves t(s = 1000)
/// by 0.13% and M0 by 0.4% from the default atol's run, 1e-4 n0 by 1.4%
/// and 6.7%, and at 1e-3 n0 s = 1000 is not located at all.
pub const MAX_ATOL_FRACTION: f64 = 1e-5;

/// Refuses an absolute tolerance comparable to the counts
/// ([`MAX_ATOL_FRACTION`] of the total number of the start `u0`).
fn check_atol(atol: f64, sys: &Sectional, u0: &[f64]) -> Result<(), OdeError> {
    let m0: f64 = (0..sys.n_bins()).map(|b| u0[2 * b]).sum();
    if atol > MAX_ATOL_FRACTION * m0 {
        return Err(OdeError::InvalidOption(format!(
            "the absolute tolerance {atol:e} is {:.2e} of the total initial number {m0:e}: every count below it would go uncontrolled; it must stay below {MAX_ATOL_FRACTION:e} of the total number",
            atol / m0
        )));
    }
    Ok(())
}

/// Refuses the explicit method on the fixed-pivot scheme over a grid that
/// grows. The fixed-pivot counts have no positivity limiter: the explicit
/// steps leave round-off negatives (1e-19) in the empty heavy bins above
/// the front, the grid grows after their magnitude, and the loss rates of
/// the ever heavier bins can hold the step near 3e-9. Measured on the
/// paper's default problem: s = 3.55 at t = 2.2993 after 30 000 steps and
/// six growths to mass 1.6e8, where the implicit method reaches s = 150 in
/// 275 steps; on a grid with a largest mass (1e4) the explicit method gets
/// there, in 6265 steps against 314. Whether it stalls depends on the
/// kernel (the sum kernel's run to t = 2 does not), so the pair is refused
/// on every growing grid rather than left to stall on some.
fn check_method(method: Method, sys: &Sectional) -> Result<(), OdeError> {
    let grid = sys.grid();
    if method == Method::Dopri54
        && sys.scheme() == Scheme::FixedPivot
        && grid.len() > grid.n_exact()
        && !grid.is_capped()
    {
        return Err(OdeError::InvalidOption(
            "the explicit method (dopri54) cannot progress on the fixed-pivot scheme over a grid that grows: the round-off negatives it leaves above the front make the grid grow to masses whose loss rates hold its step near 1e-9 (the paper's default problem stalls at s = 3.6); the implicit method (rodas4) integrates it, and the explicit one does on a grid with a largest mass".into(),
        ));
    }
    Ok(())
}

/// Refuses a start whose collision rates underflow or overflow: the largest
/// rate is not finite while the same distribution at unit total number
/// has finite rates ([`OdeError::Overflow`]), or the largest rate
/// `|f|` is below the smallest normal double (zero or subnormal, so with
/// too few digits) while the same distribution scaled to unit total number
/// has non-zero rates (the rates are quadratic in the counts, so they
/// scale as M0²). A zero rate at unit scale is a kernel that vanishes on
/// the start ([`OdeError::NoEvolution`] if an s-value is asked for).
fn check_rate_range(run: &mut Integrator<'_>) -> Result<(), OdeError> {
    let largest = |f: &[f64]| f.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let top = largest(&run.state.f);
    let overflow = !top.is_finite() || run.state.f.iter().any(|v| !v.is_finite());
    if top >= f64::MIN_POSITIVE && !overflow {
        return Ok(());
    }
    let n = run.sys.n_bins();
    let m0: f64 = (0..n).map(|b| run.state.y[2 * b]).sum();
    if m0.is_nan() || m0 <= 0.0 {
        return Ok(());
    }
    let unit: Vec<f64> = run.state.y.iter().map(|v| v / m0).collect();
    let mut f = vec![0.0; unit.len()];
    run.sys.rhs(&unit, &mut f);
    run.stats.rhs_evals += 1;
    let unit_rate = largest(&f);
    if overflow && unit_rate.is_finite() {
        return Err(OdeError::Overflow { m0, unit_rate });
    }
    if unit_rate > 0.0 && !overflow {
        return Err(OdeError::Underflow { m0, unit_rate });
    }
    Ok(())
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

fn snapshot(sys: &Sectional, t: f64, y: &[f64], mass0: f64) -> Snapshot {
    let lost_mass = sys.lost(y).1.max(0.0);
    Snapshot {
        t,
        n_bins: sys.n_bins(),
        state: y.to_vec(),
        lost_mass,
        lost_fraction: lost_mass / mass0,
    }
}

/// Fails on a count below `−negative_tolerance` or a relative drift of
/// the mass (grid plus sink) from `mass0` beyond `mass_tolerance`; keeps
/// the largest drift in `max_drift`.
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
/// (`lost_before`) by more than [`LOSS_GROWTH_FRACTION`] of that.
fn needs_growth(sys: &Sectional, y: &[f64], threshold: f64, lost_before: f64) -> bool {
    let grid = sys.grid();
    if grid.is_capped() {
        return false;
    }
    let edge = grid.top() / GROWTH_FACTOR.sqrt();
    let mut top = 0.0;
    let mut total = 0.0;
    for (b, bin) in grid.bins().iter().enumerate() {
        let m = sys.bin_mass(y, b);
        total += m;
        if bin.lo >= edge {
            top += m.abs();
        }
    }
    top > threshold * total
        || sys.lost(y).1 - lost_before > LOSS_GROWTH_FRACTION * threshold * total
}
