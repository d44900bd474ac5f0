//! # magfix-fit
//!
//! Fitting methods of magfix: ellipse (radial) fit, single-axis and Brooks
//! multi-station analysis, short-collar correction, and the small
//! Levenberg–Marquardt solver they share ([`lm`]).
#![warn(missing_docs)]

mod error;
pub mod lm;

pub use error::FitError;
