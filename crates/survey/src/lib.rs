//! # magfix-survey
//!
//! The definitive survey, with no I/O: positions by minimum curvature
//! ([`minimum_curvature`], [`Trajectory`]), station reduction of repeated
//! readings ([`reduce_stations`]), and the ISCWSA / OWSG positional
//! uncertainty of every station ([`ErrorModel`], [`propagate`]): NEV
//! covariance, σH/σL/σA and the horizontal ellipse, with the stations where
//! a model does not apply flagged ([`StationQc`]).
//!
//! Lengths are in the survey's [`LengthUnit`] (metres or feet), angles in
//! degrees, positions north/east/down from the tie-on's frame.
//!
//! ```
//! use magfix_survey::{minimum_curvature, LengthUnit, Station, TieOn};
//! let stations = [
//!     Station::new(0.0, 0.0, 0.0),
//!     Station::new(500.0, 0.0, 0.0),
//!     Station::new(1000.0, 30.0, 45.0),
//! ];
//! let t = minimum_curvature(&stations, &TieOn::default(), LengthUnit::Metre)?;
//! let bottom = t.points.last().unwrap();
//! assert!(bottom.tvd < 1000.0 && bottom.north > 0.0 && bottom.east > 0.0);
//! assert!((bottom.dls - 30.0 / 500.0 * 30.0).abs() < 1e-9);
//!
//! // ISCWSA MWD Rev 5.11 (= OWSG MWD+SRGM) at the ISCWSA #1 field.
//! let model = magfix_survey::ErrorModel::builtin("MWD+SRGM")?;
//! let env = magfix_survey::Environment::new(50_000.0, 72.0, -4.0);
//! let u = magfix_survey::propagate(&t, &model, &env)?;
//! let ellipse = u.stations[2].ellipse(2.0); // 2σ horizontal ellipse
//! assert!(ellipse.semi_major >= ellipse.semi_minor && ellipse.semi_minor > 0.0);
//! # Ok::<(), magfix_survey::SurveyError>(())
//! ```
#![warn(unreachable_pub)]
#![warn(missing_docs)]

mod choice;
mod error;
mod mincurv;
mod model;
mod outline;
mod propagate;
mod reduce;
mod shift;

pub use choice::{MagneticCorrection, ReferenceQuality, Substitution, ToolChoice, owsg_mwd_code};
pub use error::{EnvironmentField, StationField, SurveyError};
pub use mincurv::{
    LengthUnit, Station, SurveyPoint, TieOn, Trajectory, minimum_curvature, ratio_factor,
    validate_stations,
};
pub use model::{
    ErrorModel, OWSG_XCL_TORTUOSITY_RAD_PER_M, Propagation, Term, ToolCode, WeightingFunction,
    tool_codes,
};
pub use propagate::{
    AzimuthReference, Cov3, Ellipse, Environment, StationQc, StationUncertainty, TermCovariance,
    Uncertainty, propagate, propagate_terms,
};
pub use reduce::{Reading, ReducedStation, StationReduction, UnusableStation, reduce_stations};
pub use shift::{horizontal_shift, horizontal_shifts};
