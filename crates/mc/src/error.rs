use thiserror::Error;

/// Failures of the Monte Carlo and invalid settings, with their numbers.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum McError {
    /// A kernel value exceeded its declared bound (the majorant), which
    /// would bias the sampling.
    #[error(
        "kernel value {value:.6e} at masses ({x}, {y}) exceeds its bound {bound:.6e}: the kernel's bound() is wrong"
    )]
    BoundViolated {
        x: f64,
        y: f64,
        value: f64,
        bound: f64,
    },
    /// Invalid settings.
    #[error("{0}")]
    Invalid(String),
}
