//! # magfix-survey
//!
//! The definitive survey, with no I/O: positions by minimum curvature
//! ([`minimum_curvature`], [`Trajectory`]), station reduction of repeated
//! readings ([`reduce_stations`]), and — in the error-model modules — the
//! ISCWSA / OWSG positional uncertainty of every station.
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
//! # Ok::<(), magfix_survey::SurveyError>(())
//! ```
#![warn(missing_docs)]

mod error;
mod mincurv;
mod reduce;

pub use error::{StationField, SurveyError};
pub use mincurv::{
    LengthUnit, Station, SurveyPoint, TieOn, Trajectory, minimum_curvature, ratio_factor,
    validate_stations,
};
pub use reduce::{Reading, ReducedStation, StationReduction, UnusableStation, reduce_stations};
