//! The integration tests of this crate, one module per file, linked into one
//! binary so that their tests share the cores (`cargo test --test integration MODULE::`).

mod checkpoint;
mod hits;
mod limits;
mod mixed;
mod parallel;
mod reference;
mod sampler;
mod search;
