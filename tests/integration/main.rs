//! The integration tests of this crate, one module per file, linked into one
//! binary so that their tests share the cores (`cargo test --test integration MODULE::`).

mod analyze;
mod cirrus;
mod cli;
mod common;
mod damaged;
mod mc;
mod particles;
mod plot;
mod scan;
mod trust;
mod validate;
