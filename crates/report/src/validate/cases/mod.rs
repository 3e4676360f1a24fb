//! One file per claim: each case runs what it needs (through [`super::work`]),
//! judges it and draws the figures behind its verdicts.

pub(crate) mod alpha_above;
pub(crate) mod alpha_below;
pub(crate) mod appendix;
pub(crate) mod aspect;
pub(crate) mod asymptote;
pub(crate) mod bell;
pub(crate) mod convergence;
pub(crate) mod df_alpha;
pub(crate) mod exact;
pub(crate) mod finite_size;
pub(crate) mod ode_vs_mc;
pub(crate) mod phi_shape;
pub(crate) mod rods_rosettes;
pub(crate) mod tau_alpha;
pub(crate) mod tau_s;
