use thiserror::Error;

/// Data that cannot support the requested fit, with the numbers that say why.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnalysisError {
    /// Too few usable points inside a fit window.
    #[error(
        "{what}: only {found} usable bins in the window x ∈ [{lo:.3e}, {hi:.3e}] (need at least {needed})"
    )]
    TooFewPoints {
        what: &'static str,
        found: usize,
        needed: usize,
        lo: f64,
        hi: f64,
    },
    /// A fit that needs several output times got fewer.
    #[error("{what} needs at least {needed} output times, got {found}")]
    TooFewTimes {
        what: &'static str,
        found: usize,
        needed: usize,
    },
    /// An empty or non-positive distribution.
    #[error("the distribution at t = {t} has no mass")]
    Empty { t: f64 },
}
