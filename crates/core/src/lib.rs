//! # magfix-core
//!
//! Attitude maths, typed survey records, QC quantities and the forward and
//! interference models of magfix. This crate does **no I/O**: it turns sensor
//! vectors into angles and back, nothing else.
//!
//! Frames and formulas follow `conventions.md` of the project (tool frame: z
//! downhole, y to the high side at toolface 0; earth frame NED):
//!
//! ```
//! use magfix_core::{attitude, forward, Reference, TrueAttitude, G_STANDARD};
//!
//! let reference = Reference::new(50_000.0, 72.0)?;
//! let truth = TrueAttitude { inc_deg: 60.0, azi_deg: 79.0, gtf_deg: 30.0 };
//! let sample = forward(&truth, &reference, G_STANDARD);
//! let att = attitude(&sample.g, &sample.b)?;
//! assert!((att.inc_deg - 60.0).abs() < 1e-9);
//! assert!((att.azi_deg.unwrap() - 79.0).abs() < 1e-9);
//! assert!((att.gtf_deg - 30.0).abs() < 1e-9);
//! # Ok::<(), magfix_core::CoreError>(())
//! ```
#![warn(unreachable_pub)]
#![warn(missing_docs)]

mod attitude;
mod axes;
mod error;
mod model;
mod number;
mod qc;
mod record;
mod reference;
pub mod stats;
mod units;

pub use attitude::{
    Attitude, DEFAULT_MIN_INC_DEG, FieldComponents, attitude, attitude_with, azimuth_defined,
    azimuth_deg, field_components, tilt, wrap_deg,
};
pub use axes::{AxisMap, AxisMapError};
pub use error::{Column, CoreError};
pub use model::{Interference, TrueAttitude, forward};
pub use number::Compact;
pub use qc::{QcFlags, QcTolerances};
pub use record::{Sample, SurveyRecord};
pub use reference::Reference;
pub use units::{BUnit, G_STANDARD, GUnit};

/// Re-export of the vector and matrix types used throughout magfix.
pub use nalgebra::{Matrix3, Vector3};
