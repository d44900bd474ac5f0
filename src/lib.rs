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

// The crates whose whole API is the facade's, deliberately: the vocabulary
// every function takes (`core`) and the two services offered beside the
// correction (`geomag`, `survey`); `simulate` below, with its feature. The
// stages' crates (magfix-cluster, magfix-fit) are not re-exported: only the
// types of theirs that the facade's options, results and errors hold are,
// by name, below.
pub use magfix_core as core;
pub use magfix_geomag as geomag;
pub use magfix_survey as survey;

mod earth_frame;
mod error;
mod finish;
mod interference;
mod methods;
mod msa_term;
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

pub use error::{PipelineError, Stage};
pub use interference::{InterferenceEstimate, SharedAgreement, SharedInterferenceSummary};
pub use msa_term::MsaTerm;
pub use options::{
    CorrectOptions, DEFAULT_XY_SCALE_SIGMA, EpsChoice, Method, MsaTermsChoice, OptionsError,
    ReferenceUncertainty, Tolerance,
};
pub use pipeline::{correct_group, correct_groups};
pub use row::{NoiseKind, RowNotes, RowQc, RowResult};
pub use screen::{Screened, screen};
pub use shared::{SHARED_AGREEMENT_ALPHA, add_cross_group_warnings, agreement_of_estimates};
pub use summary::{
    AxialSummary, CandidateSummary, EllipseSummary, EstimateSummary, ExcludedStation, GroupOutcome,
    GroupSummary, ModelSelectionSummary, MsaSummary, QcCounts, RadialSummary,
    ReferenceCorrectionSummary, ReferenceEstimate, ReferenceSource, ScreenSummary, ShortCollarRow,
    ShortCollarSummary, StationResidual,
};
pub use warning::{FRAME_DIP_LIMIT_DEG, OptionName, Warning, WarningText};

// The stages' types that the facade's options, results and errors hold.
pub use magfix_cluster::{ClusterError, Clustering};
pub use magfix_fit::FitError;
pub use magfix_fit::lm::Termination;
pub use magfix_fit::msa::{Estimability, ReferenceTerm, Rejection};
pub use magfix_fit::owsg::{ReferenceKind, ReferencePrior};
pub use magfix_fit::shared::GroupTerm;
