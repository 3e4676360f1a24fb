use thiserror::Error;

/// Failures of the Monte Carlo and invalid settings, with their numbers.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum McError {
    /// A kernel value exceeded its declared bound (the majorant), which
    /// would bias the sampling.
    #[error(
        "kernel value {value:.6e} at masses ({x}, {y}) exceeds its bound {bound:.6e}: the majorant misses a peak of the kernel (for a kernel of your own it is 1.5 × the largest value on a 9 × 9 grid of each mass-class box, which a peak narrower than the grid escapes; a built-in's bound() is exact), and sampling under it would be biased"
    )]
    BoundViolated {
        x: f64,
        y: f64,
        value: f64,
        bound: f64,
    },
    /// One cluster separated from the rest, holding a finite share of the
    /// mass (a gel: the mean-field moments M2 and above diverge at a finite
    /// time, and the finite system's largest cluster takes the excess).
    #[error(
        "the kernel gels: by t = {t:.6} one cluster holds {share:.1}% of the mass (mass {largest}, against a weight-average s = {sol_s:.4e} of the rest), before the output {target}; the mean-field moments diverge at a finite time there (as for K = xy, whose M2 diverges at t = 1/M2(0)), so the outputs past it describe the finite system's gel, not the rate equations: ask for earlier outputs"
    )]
    Gelation {
        t: f64,
        share: f64,
        largest: u64,
        sol_s: f64,
        target: f64,
    },
    /// Invalid settings.
    #[error("{0}")]
    Invalid(String),
}
