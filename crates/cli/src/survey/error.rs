//! The errors of [`survey`](super::survey) ([`SurveyRunError`]): typed, with
//! the input's name, the line and the column (or the WITSML element) as
//! data where the problem has them. The command prints them as the chain
//! of messages (`anyhow`'s `{:#}`); the Python binding raises them with
//! their line and column as attributes ([`SurveyRunError::input_location`]).
//! This file imports `place.rs`, `types.rs`, `csv_in.rs`, `frame_in.rs`
//! and `witsml.rs`, and none imports it back.

use super::csv_in::SurveyCsvError;
use super::frame_in::FrameShapeError;
use super::place::{Place, XmlPlace};
use super::types::{AziRef, CorrectionUnknown, ReadError, SurveyFile};
use super::witsml::WitsmlError;
use crate::opts::UsageError;
use magfix::survey::SurveyError;

/// A [`UsageError`] of the survey.
pub(crate) fn usage(msg: impl Into<String>) -> SurveyRunError {
    SurveyRunError::Usage(UsageError(msg.into()))
}

/// The value of a station an error of the library is about, as the
/// station CSV's default column names it.
///
/// ```
/// use magfix_cli::survey::StationColumn;
/// assert_eq!(StationColumn::Inc.as_str(), "inc");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StationColumn {
    /// Measured depth.
    Md,
    /// Inclination.
    Inc,
}

impl StationColumn {
    /// `md` or `inc`.
    ///
    /// ```
    /// use magfix_cli::survey::StationColumn;
    /// assert_eq!(StationColumn::Md.as_str(), "md");
    /// assert_eq!(StationColumn::Inc.as_str(), "inc");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            StationColumn::Md => "md",
            StationColumn::Inc => "inc",
        }
    }
}

/// What is wrong with the `magfix correct --summary` JSON
/// (`--correct-summary`).
///
/// ```
/// use magfix_cli::survey::{CorrectSummaryError, SurveyOptions, SurveyRunError, TextSource, survey};
/// let head = format!("md,gx,gy,gz,bx,by,bz,{}", magfix_cli::output::ADDED_COLUMNS.join(","));
/// let row = "0,0,0,1,1,1,1,0.000000,45,45,,,0,1,1,1,1,1,1,false,,pass,";
/// let o = SurveyOptions {
///     correct_summary: Some(TextSource::Text { name: "s.json".into(), text: "{}".into() }),
///     // A correct output's azimuths are magnetic: the declination makes them true.
///     reference: Some(magfix::core::Reference::new(50_000.0, 65.0)?.with_declination(1.0)?),
///     ..SurveyOptions::default()
/// };
/// let input = TextSource::Text { name: "c.csv".into(), text: format!("{head}\n{row}\n") };
/// let e = survey(&o, &input).err().unwrap();
/// assert!(matches!(e, SurveyRunError::CorrectSummary { error: CorrectSummaryError::NotList { .. }, .. }), "{e:?}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CorrectSummaryError {
    /// It cannot be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// It is not JSON.
    #[error("--correct-summary {name}: not JSON")]
    NotJson {
        /// The file's name.
        name: String,
        /// The parser's error.
        #[source]
        error: serde_json::Error,
    },
    /// It is not a list.
    #[error(
        "--correct-summary {name}: not a `magfix correct --summary` file (not a list of groups)"
    )]
    NotList {
        /// The file's name.
        name: String,
    },
    /// A group without its name.
    #[error("--correct-summary {name}: group {index} has no 'group' name")]
    NoGroupName {
        /// The file's name.
        name: String,
        /// The group's 0-based position in the list.
        index: usize,
    },
}

/// What went wrong propagating a group's error model.
///
/// ```
/// use magfix_cli::survey::{CorrectionUnknown, ModelError};
/// let e = ModelError::AutoCannotChoose(CorrectionUnknown::NoSummaryGroup("r".into()));
/// assert_eq!(e.to_string(), "--tool-code auto cannot choose a code: --correct-summary has no group 'r'");
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// `--tool-code auto` and what was done is not known.
    #[error("--tool-code auto cannot choose a code: {0}")]
    AutoCannotChoose(CorrectionUnknown),
    /// A tool code the built-in set lacks.
    #[error(transparent)]
    Builtin(SurveyError),
    /// The propagation refused the trajectory.
    #[error("error model {code}")]
    Propagate {
        /// The tool code.
        code: String,
        /// The library's error.
        #[source]
        error: SurveyError,
    },
}

/// The errors of [`survey`](super::survey). `file` is the input's name as
/// messages give it (`standard input` for `-`).
///
/// ```
/// use magfix_cli::survey::{SurveyOptions, SurveyRunError, TextSource, survey};
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n100,190,0\n".into() };
/// let e = survey(&SurveyOptions::default(), &input).err().unwrap();
/// assert!(matches!(e, SurveyRunError::Csv { .. }));
/// let at = e.input_location().unwrap();
/// assert_eq!((at.line, at.column.as_deref()), (3, Some("inc")));
/// assert_eq!(format!("{:#}", anyhow::Error::from(e)), "s.csv: line 3, column 'inc': 190 is outside [0, 180] degrees");
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SurveyRunError {
    /// A combination of options that is not valid (exit status 2 for the
    /// command, `ValueError` in Python).
    #[error(transparent)]
    Usage(#[from] UsageError),
    /// A text could not be read (the input, `--correct-summary` or
    /// `--error-model`).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The input is XML but not a WITSML trajectory the reader can use.
    #[error("{file}")]
    Witsml {
        /// The input.
        file: String,
        /// What is wrong, and where.
        #[source]
        error: WitsmlError,
    },
    /// A WITSML trajectory's `aziRef` is not the one `--azi-ref` gives.
    #[error(
        "{file}: {}: the trajectory's aziRef is {in_file} north, but --azi-ref {given} was given",
        place.as_ref().map(ToString::to_string).unwrap_or_default()
    )]
    AziRefConflict {
        /// The input.
        file: String,
        /// The `aziRef` element.
        place: Option<XmlPlace>,
        /// The file's reference.
        in_file: AziRef,
        /// The option's.
        given: AziRef,
    },
    /// A station CSV or `correct` output that cannot be read.
    #[error("{file}")]
    Csv {
        /// The input.
        file: String,
        /// What is wrong, with its line and column.
        #[source]
        error: SurveyCsvError,
    },
    /// A frame whose columns do not fit its names (the caller's error).
    #[error(transparent)]
    Frame(#[from] FrameShapeError),
    /// The `--correct-summary` JSON of a `correct` output.
    #[error("{file}")]
    CorrectSummary {
        /// The input.
        file: String,
        /// What is wrong with the summary.
        #[source]
        error: CorrectSummaryError,
    },
    /// The readings of a `correct` output's group cannot be reduced to
    /// stations.
    #[error("{file}: group '{group}': reducing the readings to stations")]
    Reduce {
        /// The input.
        file: String,
        /// The group.
        group: String,
        /// The library's error.
        #[source]
        error: SurveyError,
    },
    /// Every reading of a group was screened out.
    #[error(
        "{file}: group '{group}': no usable station (every reading screened out): an empty survey"
    )]
    EmptyGroup {
        /// The input.
        file: String,
        /// The group.
        group: String,
    },
    /// A station the library refuses (md not increasing, an inclination
    /// out of range, above the tie-on).
    #[error("{file}{}", station_prefix(place.as_ref(), *column, group))]
    Station {
        /// The input.
        file: String,
        /// The station's place, when the error names a station.
        place: Option<Place>,
        /// The value concerned, when one is.
        column: Option<StationColumn>,
        /// The group (empty: the input has one).
        group: String,
        /// The library's error.
        #[source]
        error: SurveyError,
    },
    /// `--error-model`'s terms cannot be read.
    #[error("{file}")]
    ModelFile {
        /// The file.
        file: SurveyFile,
        /// The library's error (with the file's line).
        #[source]
        error: SurveyError,
    },
    /// `--error-model` lacks `--tool-code`'s code.
    #[error("{file}: no tool code '{code}'; the file has: {}", available.join(", "))]
    NoToolCode {
        /// The file.
        file: SurveyFile,
        /// The code asked for.
        code: String,
        /// The file's codes.
        available: Vec<String>,
    },
    /// A group's error model cannot be propagated.
    #[error("{file}: group '{group}'")]
    Model {
        /// The input.
        file: String,
        /// The group.
        group: String,
        /// What went wrong.
        #[source]
        error: ModelError,
    },
    /// A number of the output that is not finite (a bug: nothing is written).
    #[error(
        "internal error: {file}: {place}: column '{column}' would be {value}, not a finite number; nothing is written (please report this input)"
    )]
    NotFinite {
        /// The input.
        file: String,
        /// The station.
        place: Place,
        /// The output column.
        column: String,
        /// The value.
        value: f64,
    },
}

fn station_prefix(place: Option<&Place>, column: Option<StationColumn>, group: &str) -> String {
    let column = column.map_or(String::new(), |c| format!(", column {}", c.as_str()));
    let group = if group.is_empty() {
        String::new()
    } else {
        format!(" (group '{group}')")
    };
    match place {
        Some(p) => format!(": {p}{column}{group}"),
        None => group,
    }
}

/// Where in the survey input an error is: its line (1-based, the header
/// or the XML declaration on line 1) and the column (a CSV column's name
/// as the header has it, or the WITSML element).
///
/// ```
/// use magfix_cli::survey::{InputLocation, SurveyOptions, TextSource, survey};
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n1,2,x\n".into() };
/// let e = survey(&SurveyOptions::default(), &input).err().unwrap();
/// assert_eq!(e.input_location(), Some(InputLocation { line: 3, column: Some("azi".into()) }));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputLocation {
    /// The line.
    pub line: u64,
    /// The column or element, when there is one.
    pub column: Option<String>,
}

impl SurveyRunError {
    /// Where in the survey input (not in `--correct-summary` or
    /// `--error-model`) the error is, when it names a place there.
    ///
    /// ```
    /// use magfix_cli::survey::{SurveyOptions, TextSource, survey};
    /// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n".into() };
    /// let o = SurveyOptions { tie_on: Some([10.0, 0.0, 0.0, 0.0]), ..SurveyOptions::default() };
    /// let e = survey(&o, &input).err().unwrap();
    /// let at = e.input_location().unwrap();
    /// assert_eq!((at.line, at.column.as_deref()), (2, Some("md")));
    /// ```
    pub fn input_location(&self) -> Option<InputLocation> {
        let at = |line: u64, column: Option<&str>| {
            Some(InputLocation {
                line,
                column: column.map(str::to_string),
            })
        };
        let xml = |p: &XmlPlace| at(u64::from(p.line), Some(&p.element));
        match self {
            SurveyRunError::Read(ReadError::NotUtf8 {
                what: SurveyFile::Input(_),
                line,
            }) => at(*line, None),
            SurveyRunError::Witsml { error, .. } => match error {
                WitsmlError::Xml(_) => None,
                WitsmlError::NotTrajectory { place }
                | WitsmlError::Missing { place, .. }
                | WitsmlError::NotNumber { place, .. }
                | WitsmlError::UnknownUnit { place, .. }
                | WitsmlError::MixedUnits { place, .. }
                | WitsmlError::UnknownAziRef { place, .. } => xml(place),
                WitsmlError::Empty(place) => xml(place),
            },
            SurveyRunError::AziRefConflict { place, .. } => place.as_ref().and_then(xml),
            SurveyRunError::Csv { error, .. } => match error {
                SurveyCsvError::Io(_) | SurveyCsvError::Empty => None,
                SurveyCsvError::NoStations | SurveyCsvError::MissingColumn { .. } => at(1, None),
                SurveyCsvError::DuplicateColumn(name) => at(1, Some(name)),
                SurveyCsvError::Syntax { line, .. } => at(*line, None),
                SurveyCsvError::NotNumber { line, column, .. }
                | SurveyCsvError::OutOfRange { line, column, .. }
                | SurveyCsvError::DuplicateMd { line, column, .. }
                | SurveyCsvError::MdNotIncreasing { line, column, .. }
                | SurveyCsvError::StationMd { line, column, .. } => at(*line, Some(column)),
                SurveyCsvError::NotBool { line, .. } => at(*line, Some("noise")),
            },
            SurveyRunError::Station {
                place: Some(p),
                column,
                ..
            } => match (p, column) {
                (_, Some(c)) => at(p.line(), Some(c.as_str())),
                (Place::Xml(x), None) => xml(x),
                (_, None) => at(p.line(), None),
            },
            SurveyRunError::NotFinite { place, .. } => at(place.line(), None),
            _ => None,
        }
    }
}
