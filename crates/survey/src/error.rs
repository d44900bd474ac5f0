//! The one error type of the crate.

use thiserror::Error;

/// Which value of a station (or of the tie-on) an error is about.
///
/// ```
/// use magfix_survey::StationField;
/// assert_eq!(StationField::Inclination.to_string(), "inclination");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum StationField {
    /// Measured depth.
    Md,
    /// Inclination (degrees).
    Inclination,
    /// Azimuth (degrees).
    Azimuth,
    /// True vertical depth (tie-on).
    Tvd,
    /// North coordinate (tie-on).
    North,
    /// East coordinate (tie-on).
    East,
}

impl std::fmt::Display for StationField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StationField::Md => "md",
            StationField::Inclination => "inclination",
            StationField::Azimuth => "azimuth",
            StationField::Tvd => "tvd",
            StationField::North => "north",
            StationField::East => "east",
        })
    }
}

/// Everything that can go wrong in this crate. Station indices are 0-based
/// positions in the slice that was passed in; the caller maps them to lines.
///
/// ```
/// use magfix_survey::{minimum_curvature, LengthUnit, Station, SurveyError, TieOn};
/// let s = [Station::new(0.0, 0.0, 0.0), Station::new(0.0, 1.0, 0.0)];
/// let e = minimum_curvature(&s, &TieOn::default(), LengthUnit::Metre).unwrap_err();
/// assert_eq!(e, SurveyError::DuplicateMd { index: 1, md: 0.0 });
/// assert_eq!(e.to_string(), "station 1: md 0 repeats the previous station's md");
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SurveyError {
    /// No station at all.
    #[error("the survey has no stations")]
    Empty,
    /// A station value is NaN or infinite.
    #[error("station {index}: {field} is not finite")]
    NotFinite {
        /// Station index.
        index: usize,
        /// The offending value.
        field: StationField,
    },
    /// A tie-on value is NaN or infinite.
    #[error("tie-on: {field} is not finite")]
    TieOnNotFinite {
        /// The offending value.
        field: StationField,
    },
    /// A station's md equals the previous one's.
    #[error("station {index}: md {md} repeats the previous station's md")]
    DuplicateMd {
        /// Station index.
        index: usize,
        /// The repeated md.
        md: f64,
    },
    /// A station's md is smaller than the previous one's.
    #[error("station {index}: md {md} is less than the previous station's md {previous}")]
    MdNotIncreasing {
        /// Station index.
        index: usize,
        /// Its md.
        md: f64,
        /// The previous station's md.
        previous: f64,
    },
    /// Inclination outside [0, 180] degrees.
    #[error("station {index}: inclination {inc_deg}° is outside 0–180°")]
    InclinationOutOfRange {
        /// Station index.
        index: usize,
        /// The value given.
        inc_deg: f64,
    },
    /// The first station lies above the tie-on.
    #[error("station 0: md {md} is above the tie-on md {tie_on_md}")]
    AboveTieOn {
        /// First station's md.
        md: f64,
        /// The tie-on md.
        tie_on_md: f64,
    },
    /// An md asked for lies outside the surveyed interval.
    #[error("md {md} is outside the survey ({first} to {last})")]
    MdOutOfRange {
        /// The md asked for.
        md: f64,
        /// First station md.
        first: f64,
        /// Last station md.
        last: f64,
    },
}
