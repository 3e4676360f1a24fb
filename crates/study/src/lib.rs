//! The library under every smolsed front end (the CLI, the Python package,
//! the tests and the validation).
//!
//! The data flow, from what a user asks to a run directory:
//!
//! 1. [`RunOptions`] — the options as given (flags, a config file, Python
//!    keywords), every one optional;
//! 2. a validated problem — [`OdeProblem`], [`McProblem`],
//!    [`ParticleProblem`] — with every default applied, or a
//!    [`StudyError`] naming the quantity at fault;
//! 3. an engine call — [`run_ode`], [`run_mc`], [`run_particles`] — that
//!    returns a [`RunData`] in memory: [`RunMeta`] (`run.json`), the
//!    [`Moments`] and [`DistributionTable`], and for the particles their
//!    cluster records, projections and samples;
//! 4. [`RunData::save`] writes the run directory, [`RunData::load`] reads
//!    one back, and [`analyze`] turns a run into [`Analysis`]
//!    (`exponents.json` and the analysis tables);
//! 5. [`scan`] runs one engine over a grid of parameters and summarises
//!    every point.
//!
//! The figures and the validation of the paper's claims are applications
//! on top of this library (the `smolsed-report` crate).
//!
//! No function here parses a command line; the front ends turn their own
//! input into [`RunOptions`] and map [`StudyError`] to their conventions.

pub mod engines;
mod error;
pub mod named_start;
pub mod options;
pub mod physical;
pub mod pipeline;
pub mod problem;
pub mod run_dir;
pub mod scan;
pub mod spectra;
pub mod theory;
pub mod trust;

pub use engines::{run_mc, run_ode, run_particles};
pub use error::{IoContext, Result, StudyError, invalid, usage};
pub use options::{Engine, OPTIONS, OptionSpec, RunOptions};
pub use pipeline::{Analysis, Exponents, Windows, analyze, analyze_dir};
pub use problem::{McProblem, OdeProblem, ParticleProblem};
pub use run_dir::{DistributionTable, Moments, RunData, RunMeta};
pub use smolsed_analysis::Window;

/// The program version recorded in every `run.json` and checkpoint.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
