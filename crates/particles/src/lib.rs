//! The paper's 3-D simulation (§II–III), first layer: rods of zero
//! thickness, rigid clusters of rods with their mass, centre of mass,
//! radius of gyration and enclosing radius, fall speed v = m^α / R_g, and
//! the collision test along one random close-approach trajectory.
//! The event loop samples close approaches ∝ Γ_ij (paper eq. 1) by
//! thinning against a factorised majorant, and joins clusters rigidly at
//! the first contact.

mod cluster;
mod collision;
mod fenwick;
mod geometry;
mod projection;
mod simulation;

pub use cluster::{Cluster, Rod};
pub use collision::{
    Contact, FirstContact, Workspace, first_contact, first_contact_exhaustive, trial, trial_in,
};
pub use fenwick::Fenwick;
pub use geometry::{Rotation, Vec3};
pub use projection::projected_dimensions;
pub use simulation::{ClusterRecord, Counters, Monomer, ParticleError, Simulation};
