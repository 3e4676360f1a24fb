//! The paper's 3-D simulation (§II–III), first layer: rods of zero
//! thickness, rigid clusters of rods with their mass, centre of mass,
//! radius of gyration and enclosing radius, fall speed v = m^α / R_g, and
//! the collision test along one random close-approach trajectory.
//!
//! (The event loop, the Γ_ij sampler and the command come next; see the
//! particle issue.)

mod cluster;
mod collision;
mod fenwick;
mod geometry;
mod projection;
mod simulation;

pub use cluster::{Cluster, Rod};
pub use collision::{Contact, trial};
pub use fenwick::Fenwick;
pub use geometry::{Rotation, Vec3};
pub use projection::projected_dimensions;
pub use simulation::{ClusterRecord, Counters, Monomer, ParticleError, Simulation};
