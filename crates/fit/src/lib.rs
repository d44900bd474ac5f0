//! # magfix-fit
//!
//! Fitting methods of magfix: ellipse (radial) fit, single-axis and Brooks
//! multi-station analysis, short-collar correction, and the small
//! Levenberg–Marquardt solver they share ([`lm`]).
#![warn(unreachable_pub)]
#![warn(missing_docs)]

pub mod axial;
pub mod ellipse;
mod error;
pub mod joint;
pub mod lm;
pub mod msa;
pub mod owsg;
pub mod robust;
pub mod shared;
pub mod short_collar;

pub use error::FitError;
