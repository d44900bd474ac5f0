//! The methods: each turns a group's records into corrected B vectors plus
//! diagnostics (a [`crate::stage::Corrected`]); the shared final stage
//! (`finish::finish_rows`) then computes the rows. One file per method;
//! `common` holds what they share, `rotation_test` the detection of a
//! rotation test and `rotation_fit` what the default method and shared
//! interference derive from a rotation test's joint fit.

mod auto;
pub(crate) mod common;
mod msa;
mod paper;
mod rotation_fit;
mod rotation_test;
mod short_collar;

pub(crate) use auto::run_auto;
pub(crate) use common::n_residual;
pub(crate) use msa::run_msa;
pub(crate) use paper::run_paper;
pub(crate) use rotation_fit::{
    NEAR_SINGULAR_CONDITIONING, joint_azimuth_sigma, joint_mean_azimuth_sigma,
    joint_variance_curve, readmit,
};
pub(crate) use rotation_test::is_rotation_like;
pub(crate) use short_collar::run_short_collar;
