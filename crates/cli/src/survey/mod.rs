//! `magfix survey` without its files ([`survey`], shared by the command
//! and the Python binding) and its inputs: a station CSV (`md`, `inc`,
//! `azi`), the output of `magfix correct` (recognised by its columns), or
//! a WITSML 1.4.1 trajectory ([`witsml`]). Reading, checking and
//! formatting only: positions, uncertainty and station reduction come
//! from `magfix::survey`.
//!
//! ```
//! use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
//! let text = "MD,Inc_deg,Azi_deg\n100,0,0\n200,10.5,45\n";
//! let SurveyCsv::Stations(groups) = read_survey_csv(text.as_bytes(), &CsvColumns::default())? else { panic!() };
//! assert_eq!(groups[0].stations[1].inc_deg, 10.5);
//! assert_eq!(groups[0].stations[1].line, 3);
//! # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
//! ```

pub mod witsml;

mod command;
mod csv_in;
mod model;

pub use command::{
    ColumnValues, DEFAULT_SIGMA, GroupSummaryOut, ReferenceQuality, SurveyOptions, SurveyOutput,
    TextSource, ToolCodeArg, parse_tool_code, survey,
};
pub use model::tool_code_list;

pub use csv_in::{
    CorrectedGroup, CorrectedSample, CsvColumns, InStation, StationGroup, SurveyCsv,
    SurveyCsvError, is_correct_output, read_survey_csv,
};

/// Which north an azimuth is measured from.
///
/// ```
/// use magfix_cli::survey::AziRef;
/// assert_eq!("grid".parse::<AziRef>(), Ok(AziRef::Grid));
/// assert_eq!(AziRef::Magnetic.to_string(), "magnetic");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AziRef {
    /// True (geographic) north.
    #[default]
    True,
    /// Grid north (true azimuth − grid convergence).
    Grid,
    /// Magnetic north (true azimuth − declination).
    Magnetic,
}

impl std::str::FromStr for AziRef {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "true" => Ok(AziRef::True),
            "grid" => Ok(AziRef::Grid),
            "magnetic" => Ok(AziRef::Magnetic),
            o => Err(format!(
                "unknown azimuth reference '{o}' (expected true, grid or magnetic)"
            )),
        }
    }
}

impl std::fmt::Display for AziRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            AziRef::True => "true",
            AziRef::Grid => "grid",
            AziRef::Magnetic => "magnetic",
        })
    }
}

/// The length unit of md (and of TVD, north, east, the covariances'
/// square root) in a file.
///
/// ```
/// use magfix_cli::survey::MdUnit;
/// assert_eq!("ft".parse::<MdUnit>(), Ok(MdUnit::Foot));
/// assert_eq!(MdUnit::Foot.metres(), 0.3048);
/// assert_eq!(MdUnit::Metre.as_str(), "m");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub enum MdUnit {
    /// Metres.
    #[default]
    #[serde(rename = "m")]
    Metre,
    /// International feet (0.3048 m).
    #[serde(rename = "ft")]
    Foot,
}

impl MdUnit {
    /// Metres in one unit (the international foot is exactly 0.3048 m).
    pub fn metres(self) -> f64 {
        match self {
            MdUnit::Metre => 1.0,
            MdUnit::Foot => 0.3048,
        }
    }

    /// The unit's symbol, as WITSML writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            MdUnit::Metre => "m",
            MdUnit::Foot => "ft",
        }
    }
}

impl std::str::FromStr for MdUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "m" => Ok(MdUnit::Metre),
            "ft" => Ok(MdUnit::Foot),
            o => Err(format!("unknown length unit '{o}' (expected m or ft)")),
        }
    }
}

impl std::fmt::Display for MdUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
