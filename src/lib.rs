//! # magfix
//!
//! The library facade of magfix: the correction pipeline that passes typed
//! survey records from stage to stage — raw → screened → radially corrected →
//! corrected — each stage a pure function returning its result *and* its
//! diagnostics, plus the survey simulator.
//!
//! ```
//! use magfix::{correct_group, CorrectOptions, Method};
//! use magfix::core::{forward, Reference, Sample, SurveyRecord, TrueAttitude};
//!
//! let reference = Reference::new(50_000.0, 72.0)?;
//! let records: Vec<SurveyRecord> = (0..4)
//!     .map(|i| SurveyRecord {
//!         row: i,
//!         station: None,
//!         md: None,
//!         sample: forward(&TrueAttitude { inc_deg: 60.0, azi_deg: 79.0, gtf_deg: 90.0 * i as f64 }, &reference, 1.0),
//!     })
//!     .collect();
//! let opts = CorrectOptions { method: Method::None, reference: Some(reference), ..CorrectOptions::default() };
//! let out = correct_group("well-1", &records, &opts)?;
//! assert_eq!(out.rows.len(), 4);
//! assert!((out.rows[0].azi_deg.unwrap() - 79.0).abs() < 1e-9);
//! assert!(out.rows[0].qc.to_string() == "pass");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub use magfix_cluster as cluster;
pub use magfix_core as core;
pub use magfix_fit as fit;
pub use magfix_geomag as geomag;
pub use magfix_survey as survey;

mod earth_frame;
mod error;
mod finish;
mod methods;
mod options;
mod pipeline;
mod prepare;
mod row;
mod scatter;
mod screen;
mod shared;
mod stage;
mod summary;
mod warning;

/// The seeded survey simulator (the `magfix-sim` crate), with the
/// `simulate` feature.
///
/// ```
/// use magfix::simulate::{simulate_rotation, RotationSpec};
/// let sim = simulate_rotation(&RotationSpec::default(), 7)?;
/// assert!(!sim.rows.is_empty());
/// # Ok::<(), magfix::simulate::SimError>(())
/// ```
#[cfg(feature = "simulate")]
pub use magfix_sim as simulate;

/// The setups the doc examples share (hidden: not part of the API).
#[cfg(feature = "simulate")]
#[doc(hidden)]
pub mod doc_setup;

pub use error::*;
pub use options::*;
pub use pipeline::*;
pub use row::*;
pub use screen::{Screened, screen};
pub use shared::{
    InterferenceEstimate, SHARED_AGREEMENT_ALPHA, SharedAgreement, SharedInterferenceSummary,
    add_cross_group_warnings, agreement_of_estimates,
};
pub use summary::*;
pub use warning::*;
