//! The integrator as a state and its steps, in the manner of SUNDIALS: a
//! [`State`] (t, y, f = f(y), the next step size and the controller's
//! memory), one adaptive step ([`Integrator::step`]: attempts until one is
//! accepted), the location of an s-value inside an accepted step as a root
//! of `s(t) − s*` checked to its tolerance ([`Integrator::locate`], after
//! CVODE's root finding), the acceptance ([`Integrator::commit`]) and the
//! grid's growth as a resize of the state ([`Integrator::resize`], after
//! ARKODE's resize). The driver (`driver.rs`) decides when to call which.

use crate::controller::{PiController, error_norm};
use crate::explicit::ExplicitRk;
use crate::rosenbrock::Rosenbrock;
use crate::system::{Stats, TrialStep};
use crate::tableau::{DORMAND_PRINCE_54, RODAS4};
use crate::{Method, OdeError, Sectional, SolverOptions};
use smolsed_kernel::MassGrid;
use std::time::Instant;

/// A step that would end within this fraction of the next output time
/// before it (or past it) is cut to end exactly there: a step ending just
/// short would leave a last step of round-off size (dimensionless).
pub(crate) const TIME_SNAP_FRACTION: f64 = 1e-13;

/// A rejected step shrunk below `MIN_STEP_FRACTION · max(t, MIN_STEP_TIME)`
/// ends the run: about 50 ulps of t, below which a step no longer moves t
/// by a reliable amount (dimensionless).
pub(crate) const MIN_STEP_FRACTION: f64 = 1e-14;

/// The time scale of the smallest step near t = 0, where t itself gives
/// none (in the kernel's time unit; the limit there is 1e-17), for a start
/// whose own time scale Σ|y|/Σ|f| is at least 1; a faster start (a large
/// total number: the rates grow as its square) scales it down with its
/// time scale, so that n0 = 10¹⁶ runs as n0 = 1 does, in its own time.
pub(crate) const MIN_STEP_TIME: f64 = 1e-3;

/// The first step makes `h·|f|` this fraction of `|y|` in the weighted
/// norm of the tolerances (Hairer, Nørsett & Wanner, §II.4): small enough
/// for the controller to grow it rather than reject it.
const INITIAL_STEP_FRACTION: f64 = 0.01;

/// The first step's range (in the kernel's time unit): at least 1e-10,
/// at most 1 (the time on which n0 = 1 clusters collide once).
const INITIAL_STEP_RANGE: (f64, f64) = (1e-10, 1.0);

/// A derivative whose weighted norm is below this is zero to the first
/// step, which then takes [`STATIC_INITIAL_STEP`].
const NEGLIGIBLE_DERIVATIVE: f64 = 1e-300;

/// The first step of a state that does not move (in the kernel's time unit).
const STATIC_INITIAL_STEP: f64 = 1e-6;

/// The secant on `s(step(h)) − s*` stops when `|s − s*| ≤ S_ROOT_TOLERANCE
/// · s*`: a few hundred times the rounding of s = M2/M1 over hundreds of
/// bins, so that it ends in one or two steps past the accuracy claimed.
const S_ROOT_TOLERANCE: f64 = 1e-12;

/// An output at an s-value is located to `|s − s*| ≤ S_VALUE_TOLERANCE ·
/// s*` (the accuracy the README states), or the run fails with
/// [`OdeError::SValueNotLocated`].
pub const S_VALUE_TOLERANCE: f64 = 1e-9;

/// Steps the secant may take to locate one s-value before the run fails
/// (it converges superlinearly: measured on the default run, the sum
/// kernel to s = 10⁴, α = 0.45–0.66 and 2048 masses, two or three steps
/// each, ending within 1e-12 of the s-value).
pub const MAX_ROOT_STEPS: usize = 30;

/// The crossing on the step's cubic Hermite interpolant (the secant's
/// start) is located to `|s − s*| ≤ CROSSING_TOLERANCE · s*` or a bracket
/// narrower than this fraction of the step.
const CROSSING_TOLERANCE: f64 = 1e-14;

/// Illinois iterations on the interpolant before its bracket's midpoint is
/// taken as the secant's start (it is refined with real steps after).
const CROSSING_ITERATIONS: usize = 60;

/// One method's workspace.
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

    /// One step; fills `end` (state, error estimate, derivative).
    fn step(
        &mut self,
        sys: &Sectional,
        state: &State,
        h: f64,
        end: &mut TrialStep,
        stats: &mut Stats,
    ) {
        match self {
            Stepper::Implicit(r) => r.step(sys, &state.y, &state.f, h, end, stats),
            Stepper::Explicit(e) => e.step(sys, &state.y, &state.f, h, end, stats),
        }
    }

    fn new_point(&mut self) {
        if let Stepper::Implicit(r) = self {
            r.new_point();
        }
    }
}

/// Where the integration stands: the time, the state and its derivative,
/// the step size to try next and the step controller's memory.
#[derive(Debug, Clone)]
pub(crate) struct State {
    /// Time (in the kernel's time unit).
    pub(crate) t: f64,
    /// The state, in the layout of [`Sectional`].
    pub(crate) y: Vec<f64>,
    /// `f(y)`.
    pub(crate) f: Vec<f64>,
    /// The step size to try next.
    pub(crate) h: f64,
    /// The controller and its memory of the last accepted error.
    pub(crate) controller: PiController,
}

/// An accepted step (not yet committed): its error norm and whether it
/// ends on the output time it was cut to.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Accepted {
    pub(crate) err_norm: f64,
    pub(crate) hit_time: bool,
}

/// The equations, the state and the method's workspace of one run.
pub(crate) struct Integrator<'a> {
    pub(crate) sys: Sectional,
    pub(crate) state: State,
    /// The step being tried or accepted, and its size.
    trial: TrialStep,
    trial_h: f64,
    stepper: Stepper,
    pub(crate) stats: Stats,
    pub(crate) options: &'a SolverOptions,
    /// The time below which t gives the smallest step no scale
    /// ([`MIN_STEP_TIME`] × the start's time scale, at most 1).
    time_floor: f64,
}

impl<'a> Integrator<'a> {
    /// The integration of `sys` from `u0` at t = 0: `f(u0)` evaluated and
    /// the first step size chosen from it.
    pub(crate) fn new(
        sys: Sectional,
        u0: Vec<f64>,
        options: &'a SolverOptions,
        stats: Stats,
    ) -> Self {
        let dim = sys.dim();
        let mut stats = stats;
        let mut f = vec![0.0; dim];
        sys.rhs(&u0, &mut f);
        stats.rhs_evals += 1;
        let stepper = Stepper::new(options.method, dim);
        let controller = PiController::new(stepper.embedded_order());
        let h = initial_step(&u0, &f, options);
        let norm = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
        let scale = norm(&u0) / norm(&f);
        let time_floor = if scale.is_finite() && scale > 0.0 {
            MIN_STEP_TIME * scale.min(1.0)
        } else {
            MIN_STEP_TIME
        };
        Integrator {
            sys,
            state: State {
                t: 0.0,
                y: u0,
                f,
                h,
                controller,
            },
            trial: TrialStep::new(dim),
            trial_h: 0.0,
            stepper,
            stats,
            options,
            time_floor,
        }
    }

    /// The state at the end of the accepted step.
    pub(crate) fn trial_state(&self) -> &[f64] {
        &self.trial.y
    }

    /// One adaptive step from the state: attempts of size `state.h`, shrunk
    /// after each rejection by the controller, until one is accepted; an
    /// attempt that would pass `until` (an output time) is cut to end there.
    /// Fails when the step budget is spent or the step size falls below
    /// the round-off limit of t.
    pub(crate) fn step(&mut self, until: Option<f64>) -> Result<Accepted, OdeError> {
        let opt = self.options;
        loop {
            if self.stats.steps + self.stats.rejected_steps >= opt.max_steps {
                return Err(OdeError::TooManySteps {
                    max_steps: opt.max_steps,
                    t: self.state.t,
                    s: crate::weight_average(&self.sys, &self.state.y),
                    steps: self.stats.steps,
                    rejected: self.stats.rejected_steps,
                    h: self.state.h,
                });
            }
            let state = &mut self.state;
            let mut hit_time = false;
            if let Some(t_out) = until
                && state.t + state.h >= t_out * (1.0 - TIME_SNAP_FRACTION)
            {
                state.h = t_out - state.t;
                hit_time = true;
            }
            self.stepper
                .step(&self.sys, state, state.h, &mut self.trial, &mut self.stats);
            let finite = self.trial.y.iter().all(|v| v.is_finite());
            let en = if finite {
                error_norm(&self.trial.err, &state.y, &self.trial.y, opt.rtol, opt.atol)
            } else {
                f64::INFINITY
            };
            if en.is_nan() || en > 1.0 {
                self.stats.rejected_steps += 1;
                state.h *= state.controller.reject(en);
                let (t, h) = (state.t, state.h);
                if h < MIN_STEP_FRACTION * t.max(self.time_floor) {
                    if !finite {
                        return Err(OdeError::NonFinite { t, h });
                    }
                    return Err(OdeError::StepSizeTooSmall { t, h, err_norm: en });
                }
                continue;
            }
            self.trial_h = state.h;
            return Ok(Accepted {
                err_norm: en,
                hit_time,
            });
        }
    }

    /// Shortens the accepted step to end where `s = M2/M1` reaches
    /// `target` (s at the step's end is at least `target`): the crossing
    /// on the step's cubic Hermite interpolant starts a secant on
    /// `s(step(h)) − target` over real steps from the same state, which
    /// stops within [`S_ROOT_TOLERANCE`] (or when it stagnates); the step
    /// it ends on must be within [`S_VALUE_TOLERANCE`] of `target`, or
    /// the run fails with the numbers.
    pub(crate) fn locate(&mut self, target: f64) -> Result<(), OdeError> {
        let h = self.trial_h;
        let s1 = crate::weight_average(&self.sys, &self.trial.y);
        let theta = locate_crossing(&self.sys, &self.state, &self.trial, h, target);
        let mut h_star = theta * h;
        let (mut ha, mut ga) = (h, s1 - target);
        let mut steps = 0;
        let g = loop {
            self.stepper.step(
                &self.sys,
                &self.state,
                h_star,
                &mut self.trial,
                &mut self.stats,
            );
            steps += 1;
            let g = crate::weight_average(&self.sys, &self.trial.y) - target;
            if g.abs() <= S_ROOT_TOLERANCE * target || ga == g || steps == MAX_ROOT_STEPS {
                break g;
            }
            let h_new = h_star - g * (h_star - ha) / (g - ga);
            ha = h_star;
            ga = g;
            h_star = h_new.clamp(0.0, h);
        };
        self.trial_h = h_star;
        if g.abs() > S_VALUE_TOLERANCE * target {
            return Err(OdeError::SValueNotLocated {
                target,
                s: g + target,
                t: self.state.t + h_star,
                h: h_star,
                steps,
            });
        }
        Ok(())
    }

    /// Accepts the step: t, y and f move to its end. With the fft sums'
    /// active range, f is evaluated again if the range grew.
    pub(crate) fn commit(&mut self) {
        self.stats.steps += 1;
        let state = &mut self.state;
        state.t += self.trial_h;
        std::mem::swap(&mut state.y, &mut self.trial.y);
        std::mem::swap(&mut state.f, &mut self.trial.f);
        self.stepper.new_point();
        if self.sys.advance_active(&state.y) {
            self.sys.rhs(&state.y, &mut state.f);
            self.stats.rhs_evals += 1;
        }
    }

    /// The next step size from the committed step's error norm.
    pub(crate) fn propose(&mut self, err_norm: f64) {
        self.state.h = self.trial_h * self.state.controller.accept(err_norm);
    }

    /// The state moved to `grid`, a grown copy of the equations' grid: the
    /// equations extended (only the new pairs built), the state extended
    /// with empty bins and its sinks carried over, f evaluated again and
    /// the method's workspace made for the new dimension. t, h and the
    /// controller's memory carry over.
    pub(crate) fn resize(&mut self, grid: MassGrid) {
        let old_n = self.sys.n_bins();
        let table_start = Instant::now();
        self.sys = self.sys.grown(grid);
        self.stats.table_seconds += table_start.elapsed().as_secs_f64();
        self.stats.grid_growths += 1;
        let dim = self.sys.dim();
        let state = &mut self.state;
        state.y = crate::driver::extend_state(&state.y, old_n, self.sys.n_bins());
        state.f = vec![0.0; dim];
        self.sys.rhs(&state.y, &mut state.f);
        self.stats.rhs_evals += 1;
        self.stepper = Stepper::new(self.options.method, dim);
        self.trial = TrialStep::new(dim);
    }
}

/// A first step from the size of the derivative (Hairer, Nørsett & Wanner,
/// §II.4, simplified): `h = 0.01 ‖y‖/‖f‖` in the tolerances' weighted max
/// norm, within [`INITIAL_STEP_RANGE`].
fn initial_step(y: &[f64], f: &[f64], options: &SolverOptions) -> f64 {
    let mut d0 = 0.0f64;
    let mut d1 = 0.0f64;
    for (yv, fv) in y.iter().zip(f) {
        let sc = options.atol + options.rtol * yv.abs();
        d0 = d0.max(yv.abs() / sc);
        d1 = d1.max(fv.abs() / sc);
    }
    if d1 <= NEGLIGIBLE_DERIVATIVE {
        return STATIC_INITIAL_STEP;
    }
    (INITIAL_STEP_FRACTION * d0 / d1).clamp(INITIAL_STEP_RANGE.0, INITIAL_STEP_RANGE.1)
}

/// Cubic Hermite interpolation between `(y0, f0)` and `(y1, f1)` over a step
/// `h`, at fraction `theta`.
fn hermite(start: &State, end: &TrialStep, h: f64, theta: f64, out: &mut [f64]) {
    let (y0, f0, y1, f1) = (&start.y, &start.f, &end.y, &end.f);
    let t = theta;
    let h00 = (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t);
    let h10 = t * (1.0 - t) * (1.0 - t);
    let h01 = t * t * (3.0 - 2.0 * t);
    let h11 = t * t * (t - 1.0);
    for i in 0..out.len() {
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
}

/// Fraction θ of the step where the interpolated s crosses `target`
/// (Illinois method on the cubic Hermite interpolant).
fn locate_crossing(sys: &Sectional, start: &State, end: &TrialStep, h: f64, target: f64) -> f64 {
    let mut buf = vec![0.0; start.y.len()];
    let mut g = |theta: f64| {
        hermite(start, end, h, theta, &mut buf);
        crate::weight_average(sys, &buf) - target
    };
    let (mut a, mut b) = (0.0, 1.0);
    let (mut ga, mut gb) = (g(a), g(b));
    if ga >= 0.0 {
        return 0.0;
    }
    let mut side = 0i32;
    for _ in 0..CROSSING_ITERATIONS {
        let c = (a * gb - b * ga) / (gb - ga);
        let gc = g(c);
        if gc.abs() <= CROSSING_TOLERANCE * target || (b - a) < CROSSING_TOLERANCE {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The cubic Hermite interpolant is exact on a cubic: y = t³ − 2t² + 3
    /// (y′ = 3t² − 4t) from t = 1 to t = 3, at every fraction θ of the step.
    #[test]
    fn hermite_interpolation_is_exact_on_a_cubic() {
        let y = |t: f64| t * t * t - 2.0 * t * t + 3.0;
        let dy = |t: f64| 3.0 * t * t - 4.0 * t;
        let (t0, h) = (1.0, 2.0);
        let start = State {
            t: t0,
            y: vec![y(t0)],
            f: vec![dy(t0)],
            h,
            controller: crate::controller::PiController::new(4),
        };
        let mut end = TrialStep::new(1);
        end.y[0] = y(t0 + h);
        end.f[0] = dy(t0 + h);
        let mut out = [0.0];
        for theta in [0.0, 0.1, 0.25, 0.5, 0.9, 1.0] {
            hermite(&start, &end, h, theta, &mut out);
            let want = y(t0 + theta * h);
            assert!(
                (out[0] - want).abs() < 1e-13,
                "θ = {theta}: {} against {want}",
                out[0]
            );
        }
    }
}
