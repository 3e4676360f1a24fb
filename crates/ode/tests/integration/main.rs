//! The integration tests of this crate, one module per file, linked into one
//! binary so that their tests share the cores (`cargo test --test integration MODULE::`).

mod batched;
mod common;
mod discrete;
mod exact;
mod failures;
mod integrators;
mod options;
mod properties;
mod schemes;
