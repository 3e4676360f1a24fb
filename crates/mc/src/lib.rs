//! An exact stochastic simulation of coagulation (the Marcus–Lushnikov
//! process): N clusters in a volume V = N/n0, every unordered pair (i, j)
//! merging at rate K(m_i, m_j)/V, masses exact and unbinned, any kernel of
//! `smolsed-kernel`. It answers the question of the rate equations with
//! none of their approximations, so the two engines check each other.
//!
//! # Sampling
//!
//! Clusters are kept in mass classes: one class per mass 1..=16, then
//! factor-2 classes (16·2^g, 16·2^{g+1}]. The majorant of the rate of a pair
//! in classes (c, d) is `K̂_cd = kernel.bound(class c, class d)`. A proposal
//! picks an ordered pair of classes with probability ∝ `K̂_cd n_c (n_d − δ_cd)`
//! (a class, then a partner class, from per-class row sums updated in O(C)
//! per event, C ≈ 40 classes), two distinct members uniformly, and accepts
//! with probability `K(m_i, m_j)/K̂_cd`. Time advances by an exponential
//! waiting time on the majorant total rate for every proposal, accepted or
//! not (thinning), which makes the sampled process exact. Each event costs
//! O(C), independent of N.

mod classes;
mod ensemble;
mod error;
mod process;

pub use classes::MassClasses;
pub use ensemble::{
    Ensemble, EnsembleOptions, OutputStats, StopReason, initial_counts, initial_masses,
    run_ensemble, sampled_degree, summarise,
};
pub use error::McError;
pub use process::{Counters, GEL_MIN_SOL, GEL_SEPARATION, GEL_SHARE, Process, RunOutput};
