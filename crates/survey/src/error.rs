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
    #[error("station {index}: md {} repeats the previous station's md", magfix_core::Compact(*md))]
    DuplicateMd {
        /// Station index.
        index: usize,
        /// The repeated md.
        md: f64,
    },
    /// A station's md is smaller than the previous one's.
    #[error("station {index}: md {} is less than the previous station's md {}", magfix_core::Compact(*md), magfix_core::Compact(*previous))]
    MdNotIncreasing {
        /// Station index.
        index: usize,
        /// Its md.
        md: f64,
        /// The previous station's md.
        previous: f64,
    },
    /// Inclination outside [0, 180] degrees.
    #[error("station {index}: inclination {}° is outside 0–180°", magfix_core::Compact(*inc_deg))]
    InclinationOutOfRange {
        /// Station index.
        index: usize,
        /// The value given.
        inc_deg: f64,
    },
    /// The first station lies above the tie-on.
    #[error("station 0: md {} is above the tie-on md {}", magfix_core::Compact(*md), magfix_core::Compact(*tie_on_md))]
    AboveTieOn {
        /// First station's md.
        md: f64,
        /// The tie-on md.
        tie_on_md: f64,
    },
    /// An md asked for lies outside the surveyed interval.
    #[error("md {} is outside the survey ({} to {})", magfix_core::Compact(*md), magfix_core::Compact(*first), magfix_core::Compact(*last))]
    MdOutOfRange {
        /// The md asked for.
        md: f64,
        /// First station md.
        first: f64,
        /// Last station md.
        last: f64,
    },
    /// An error-model CSV is not valid CSV at a line.
    #[error("error model, line {line}: {message}")]
    ModelCsv {
        /// 1-based line.
        line: usize,
        /// What the CSV reader said.
        message: String,
    },
    /// An error-model CSV lacks a required column.
    #[error("error model: no column '{column}'")]
    ModelColumnMissing {
        /// The missing column.
        column: String,
    },
    /// A term names a weighting function magfix does not know.
    #[error("error model, line {line}: unknown weighting function '{name}'")]
    UnknownWeightingFunction {
        /// 1-based line.
        line: usize,
        /// The name given.
        name: String,
    },
    /// A magnitude is not a non-negative number.
    #[error("error model, line {line}: magnitude '{text}' is not a non-negative number")]
    ModelBadMagnitude {
        /// 1-based line.
        line: usize,
        /// The text given.
        text: String,
    },
    /// A propagation is not R, S, W or G.
    #[error("error model, line {line}: propagation '{text}' is not R, S, W or G")]
    ModelBadPropagation {
        /// 1-based line.
        line: usize,
        /// The text given.
        text: String,
    },
    /// A unit magfix does not know.
    #[error("error model, line {line}: unknown unit '{unit}'")]
    ModelUnknownUnit {
        /// 1-based line.
        line: usize,
        /// The unit given.
        unit: String,
    },
    /// A term without a code.
    #[error("error model, line {line}: empty term code")]
    ModelEmptyTermCode {
        /// 1-based line.
        line: usize,
    },
    /// An error-model file without terms.
    #[error("error model: no terms")]
    EmptyModel,
    /// An error-model file with several tool codes where one was expected.
    #[error("error model: several tool codes ({}); expected one", codes.join(", "))]
    SeveralToolCodes {
        /// The codes found.
        codes: Vec<String>,
    },
    /// A tool code that is not built in.
    #[error("unknown tool code '{code}'; valid: {}", valid.join(", "))]
    UnknownToolCode {
        /// The code asked for.
        code: String,
        /// The built-in codes.
        valid: Vec<String>,
    },
    /// An environment value outside its physical range.
    #[error("environment: {field} = {} is outside its valid range", magfix_core::Compact(*value))]
    InvalidEnvironment {
        /// Which value.
        field: EnvironmentField,
        /// The value given.
        value: f64,
    },
    /// The error model's covariance at a station overflows: the survey's
    /// lengths are beyond what its squares can hold (e.g. md of 1e150).
    #[error("station {index} (md {}): the positional covariance is not finite (the survey's lengths are too large for the error model)", magfix_core::Compact(*md))]
    CovarianceNotFinite {
        /// Station index.
        index: usize,
        /// Its md.
        md: f64,
    },
    /// A station inside the model's exclusion band and no fallback model.
    #[error("station {index} (md {}) is inside the {}° east/west exclusion band of {code}, which has no fallback model", magfix_core::Compact(*md), magfix_core::Compact(*band_deg))]
    InsideExclusionBand {
        /// Station index.
        index: usize,
        /// Its md.
        md: f64,
        /// The model's code.
        code: String,
        /// The band's half-width, degrees.
        band_deg: f64,
    },
}

/// Which environment value an error is about.
///
/// ```
/// assert_eq!(magfix_survey::EnvironmentField::FieldNt.to_string(), "field_nt");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum EnvironmentField {
    /// Total field, nT.
    FieldNt,
    /// Dip, degrees.
    DipDeg,
    /// Declination, degrees.
    DeclinationDeg,
    /// Grid convergence, degrees.
    GridConvergenceDeg,
    /// Gravity, m/s².
    GravityMps2,
}

impl std::fmt::Display for EnvironmentField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EnvironmentField::FieldNt => "field_nt",
            EnvironmentField::DipDeg => "dip_deg",
            EnvironmentField::DeclinationDeg => "declination_deg",
            EnvironmentField::GridConvergenceDeg => "grid_convergence_deg",
            EnvironmentField::GravityMps2 => "gravity_mps2",
        })
    }
}
