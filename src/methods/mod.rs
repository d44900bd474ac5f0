//! The methods: each turns a group's records into corrected B vectors plus
//! diagnostics (a [`crate::stage::Corrected`]); the shared final stage
//! (`finish::finish_rows`) then computes the rows. One file per method;
//! `common` holds what they share.

mod auto;
pub(crate) mod common;
mod msa;
mod paper;
mod short_collar;

pub(crate) use auto::{
    NEAR_SINGULAR_CONDITIONING, is_rotation_like, joint_azimuth_sigma, joint_variance_curve,
    material_earth_warning, poor_conditioning_warning, readmit, run_auto,
};
pub(crate) use common::n_residual;
pub(crate) use msa::run_msa;
pub(crate) use paper::run_paper;
pub(crate) use short_collar::run_short_collar;
