//! The three engines from a validated problem to a [`RunData`](crate::RunData)
//! in memory: [`run_ode`] (the rate equations), [`run_mc`] (the Monte
//! Carlo of the same kernel) and [`run_particles`] (the rod-cluster
//! simulation, with checkpoints).

mod mc;
mod ode;
pub mod particle_memory;
pub mod particles;

pub use mc::{ensemble_tables, run_mc};
pub use ode::{check_startable, run_ode};
pub use particles::run_particles;
