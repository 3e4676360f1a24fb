//! The paper's 3-D simulation (§II–III), first layer: rods of zero
//! thickness, rigid clusters of rods with their mass, centre of mass,
//! radius of gyration and enclosing radius, fall speed v = m^α / R_g, and
//! the collision test along one random close-approach trajectory.
//! The event loop samples close approaches at rate Γ_ij / V (paper eq. 1)
//! by thinning against a majorant by speed class, exact in the radii, and
//! joins clusters rigidly at the first contact.

mod cluster;
mod collision;
mod fenwick;
mod geometry;
mod projection;
mod simulation;
pub mod speed_classes;

pub use cluster::{BLOCK_RODS, Cluster, Rod};
pub use collision::{
    Contact, FirstContact, Workspace, first_contact, first_contact_exhaustive, trial, trial_in,
};
pub use fenwick::Fenwick;
pub use geometry::{Rotation, Vec3};
pub use projection::projected_dimensions;
pub use simulation::{ClusterRecord, Counters, Monomer, ParticleError, Simulation};
