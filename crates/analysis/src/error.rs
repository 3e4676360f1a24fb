use thiserror::Error;

/// Data that cannot support the requested fit, with the numbers that say why.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnalysisError {
    /// Too few usable points inside a fit window; `axis` names the
    /// window's variable (`x` = m/s for the scaling function, `m` for the
    /// mass window of the fractal dimension).
    #[error(
        "{what}: only {found} usable bins in the window {axis} ∈ [{lo:.3e}, {hi:.3e}] (need at least {needed})"
    )]
    TooFewPoints {
        what: &'static str,
        axis: &'static str,
        found: usize,
        needed: usize,
        lo: f64,
        hi: f64,
    },
    /// A window that misses the data: none of its points falls where the
    /// data are (`data_lo..data_hi` on the same axis).
    #[error(
        "{what}: the window {axis} ∈ [{lo:.3e}, {hi:.3e}] misses the data, which span {axis} ∈ [{data_lo:.3e}, {data_hi:.3e}]{hint}"
    )]
    WindowMissesData {
        what: &'static str,
        axis: &'static str,
        lo: f64,
        hi: f64,
        data_lo: f64,
        data_hi: f64,
        hint: &'static str,
    },
    /// A fit whose data contradict its model, with the reason.
    #[error("{what}: {reason}")]
    Degenerate { what: &'static str, reason: String },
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
