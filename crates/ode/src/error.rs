use thiserror::Error;

/// Numerical failures of the solver, each with the numbers that explain it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum OdeError {
    /// The step size fell below the round-off limit of the current time.
    #[error("step size underflow at t = {t:.6e}: h = {h:.3e} (error norm {err_norm:.3e})")]
    StepSizeTooSmall { t: f64, h: f64, err_norm: f64 },
    /// A bin count went negative beyond the tolerance.
    #[error(
        "negative density in bin {bin} (mass {mass:.4e}) at t = {t:.6e}: count {value:.3e} < -{tolerance:.1e}"
    )]
    NegativeDensity {
        bin: usize,
        mass: f64,
        value: f64,
        t: f64,
        tolerance: f64,
    },
    /// Total mass (on the grid plus past its top) drifted from its initial value.
    #[error(
        "mass not conserved at t = {t:.6e}: relative drift {drift:.3e} exceeds {tolerance:.1e}"
    )]
    MassNotConserved { t: f64, drift: f64, tolerance: f64 },
    /// The solution became non-finite (for example a singular iteration matrix).
    #[error("non-finite solution at t = {t:.6e} with step h = {h:.3e}")]
    NonFinite { t: f64, h: f64 },
    /// The step budget ran out before the stop condition: where the run
    /// stood and how it got there.
    #[error(
        "step limit {max_steps} reached at t = {t:.6e} with a step size of {h:.3e} ({steps} accepted and {rejected} rejected steps): {s_text}",
        s_text = describe_s(*s)
    )]
    TooManySteps {
        max_steps: usize,
        t: f64,
        s: f64,
        steps: usize,
        rejected: usize,
        h: f64,
    },
    /// The grid kept growing without the run reaching its stop condition
    /// (a numerically diffusive tail, or an instantly gelling kernel).
    #[error(
        "grid reached {bins} bins (top {top:.3e}) at t = {t:.6e} (s = {s:.4e}) without reaching the stop condition; a largest mass for the grid, or fewer bins per decade, keeps it smaller"
    )]
    GridTooLarge {
        bins: usize,
        top: f64,
        t: f64,
        s: f64,
    },
    /// The right-hand side vanishes on the initial state, so s never grows
    /// (diffsed with α = 1/d_f: every cluster falls at the same speed).
    #[error(
        "the collision rate is zero for the initial distribution (s = {s0:.4}): s-value {target} can never be reached"
    )]
    NoEvolution { s0: f64, target: f64 },
    /// On a capped grid s peaked below the next s-value and has fallen
    /// since, for [`crate::STALL_STEPS`] accepted steps: the mass
    /// that could raise it is leaving past the top.
    #[error(
        "s-value {target} cannot be reached on this capped grid: s peaked at {peak:.4e} (t = {t_peak:.4e}) and has fallen since, to {s:.4e} at t = {t:.4e}, as mass leaves past the top; a larger largest mass, or a smaller s-value, is needed"
    )]
    SPeaked {
        target: f64,
        peak: f64,
        t_peak: f64,
        s: f64,
        t: f64,
    },
    /// The secant on `s(step(h)) − s*` ended further from the s-value than
    /// [`crate::S_VALUE_TOLERANCE`] (it stagnated or used up
    /// [`crate::MAX_ROOT_STEPS`] steps).
    #[error(
        "s-value {target} not located: the step of {h:.3e} to t = {t:.6e} ends at s = {s:.10e} (relative miss {miss:.2e}, tolerance {tol:.0e}) after {steps} secant steps",
        miss = (s - target) / target,
        tol = crate::S_VALUE_TOLERANCE
    )]
    SValueNotLocated {
        target: f64,
        s: f64,
        t: f64,
        h: f64,
        steps: usize,
    },
    /// An s-value at or above the largest mass of a capped grid: s = M2/M1
    /// of the clusters on the grid never exceeds its largest mass.
    #[error(
        "s-value {target} cannot be reached on a grid whose largest mass is {top}: s = M2/M1 of the clusters on the grid never exceeds its largest mass; the largest mass must be above {target} (by a decade or more for a run that keeps its mass)"
    )]
    SAboveTop { target: f64, top: f64 },
    /// A capped grid lost so much of its mass past the top that it no
    /// longer holds what an output needs ([`crate::MIN_HELD_MASS_FRACTION`]),
    /// with an output still due.
    #[error(
        "the grid with largest mass {top} has lost {lost_pct:.4}% of the mass past its top by t = {t:.4e}: it holds {held:.2e} of the initial mass, too little for the {what} {target} to be read from it (s of what is left {s:.4e}; s peaked at {peak:.4e} at t = {t_peak:.4e}); a larger largest mass keeps the mass an output needs",
        lost_pct = 100.0 * lost,
        what = if *by_time { "output time" } else { "s-value" }
    )]
    GridDrained {
        top: f64,
        held: f64,
        lost: f64,
        t: f64,
        s: f64,
        peak: f64,
        t_peak: f64,
        target: f64,
        by_time: bool,
    },
    /// The collision rates of the start underflow the floating-point range:
    /// at the total number `m0` they are `unit_rate · m0²` (the rates are
    /// quadratic in the counts; `unit_rate` is the largest at unit total
    /// number), below the smallest normal double.
    #[error(
        "the collision rates underflow: with a total number of {m0:.3e} they are about 1e{exponent:.0} ({unit_rate:.3e} times the total number squared), below the smallest normal double ({min:.1e}), so the run would see zero or digit-poor rates; the equations are the same at any total number up to the time unit (n -> c n, t -> t / c), so a total number near 1 gives the same run",
        exponent = unit_rate.log10() + 2.0 * m0.log10(),
        min = f64::MIN_POSITIVE
    )]
    Underflow { m0: f64, unit_rate: f64 },
    /// The collision rates of the start overflow the floating-point range
    /// (they are quadratic in the counts: `unit_rate · m0²`).
    #[error(
        "the collision rates overflow: with a total number of {m0:.3e} they are about 1e{exponent:.0} ({unit_rate:.3e} times the total number squared), past the largest double ({max:.1e}); the equations are the same at any total number up to the time unit (n -> c n, t -> t / c), so a total number near 1 gives the same run (`n0`)",
        exponent = unit_rate.log10() + 2.0 * m0.log10(),
        max = f64::MAX
    )]
    Overflow { m0: f64, unit_rate: f64 },
    /// The grid's top ran to infinity at a finite time: the moments blow
    /// up (a gelling kernel), before the next output time.
    #[error(
        "the moments blow up at t = {t_gel:.6}: the grid's top grew by a decade in ever shorter times up to {top:.3e} at t = {t:.6} (s = {s:.4e}), as for a gelling kernel, whose M2 diverges at a finite time; the output time {target} lies past it, where a grid without a largest mass has no solution (with one, the mass past it is counted as lost)"
    )]
    Gelation {
        t_gel: f64,
        t: f64,
        s: f64,
        top: f64,
        target: f64,
    },
    /// Invalid solver options.
    #[error("{0}")]
    InvalidOption(String),
}

impl OdeError {
    /// Whether the error refuses what was asked for before or instead of a
    /// run (invalid options, an s-value no run can reach, a start that
    /// cannot evolve or underflows), rather than reporting a run that
    /// failed numerically.
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            OdeError::InvalidOption(_)
                | OdeError::NoEvolution { .. }
                | OdeError::SAboveTop { .. }
                | OdeError::Underflow { .. }
                | OdeError::Overflow { .. }
        )
    }
}

/// `s = {s}`, or why the value is not one s can take (M2/M1 of
/// non-negative counts is at least the smallest mass).
fn describe_s(s: f64) -> String {
    if s.is_finite() && s > 0.0 {
        format!("s = {s:.4e}")
    } else {
        format!(
            "M2/M1 = {s:.4e}, not a value s can take: the counts have left the range the tolerances control"
        )
    }
}
