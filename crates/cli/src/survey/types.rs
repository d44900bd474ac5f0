//! The types the files of `survey/` share: the options of `magfix survey`
//! ([`SurveyOptions`] and its parts), the units and azimuth references of
//! the inputs, a group of stations ready for the library and its flags.
//! This file imports only `place.rs` from `survey/`, so the others import it and
//! not each other in a cycle (`command.rs` → `model.rs` → `types.rs`,
//! `witsml.rs` → `types.rs`).

use super::place::Place;
use magfix::core::Reference;
use magfix::survey::{Station, TieOn};
use serde::Serialize;
use std::io::Read;
use std::path::PathBuf;

/// `--tool-code`: an OWSG code, `auto` or `none`.
///
/// ```
/// use magfix_cli::survey::{ToolCodeArg, parse_tool_code};
/// assert_eq!(parse_tool_code(" AUTO "), Ok(ToolCodeArg::Auto));
/// assert_eq!(parse_tool_code("MWD+SRGM"), Ok(ToolCodeArg::Code("MWD+SRGM".into())));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ToolCodeArg {
    /// The code that matches what was done (see `magfix survey --help`).
    Auto,
    /// Positions only.
    None,
    /// A named code (checked against the model when the run starts).
    Code(String),
}

/// Parses `--tool-code`: a code, `auto` or `none` (case-insensitive).
///
/// ```
/// use magfix_cli::survey::{ToolCodeArg, parse_tool_code};
/// assert_eq!(parse_tool_code("None"), Ok(ToolCodeArg::None));
/// // A code keeps its spelling; whether it exists is checked when the run starts.
/// assert_eq!(parse_tool_code(" MWD+IFR1 "), Ok(ToolCodeArg::Code("MWD+IFR1".into())));
/// assert!(parse_tool_code("  ").is_err());
/// ```
pub fn parse_tool_code(s: &str) -> Result<ToolCodeArg, String> {
    let t = s.trim();
    if t.is_empty() {
        return Err("an empty tool code (give a code, auto or none)".into());
    }
    Ok(match t.to_ascii_lowercase().as_str() {
        "auto" => ToolCodeArg::Auto,
        "none" => ToolCodeArg::None,
        _ => ToolCodeArg::Code(t.to_string()),
    })
}

/// `--reference-quality`: the geomagnetic reference the survey was computed against.
///
/// ```
/// use magfix_cli::survey::ReferenceQuality;
/// assert_eq!(" IFR2 ".parse::<ReferenceQuality>(), Ok(ReferenceQuality::Ifr2));
/// assert!("wmm".parse::<ReferenceQuality>().unwrap_err().contains("srgm, ifr1 or ifr2"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReferenceQuality {
    /// A standard-resolution global model (BGGM, MVSD, IGRF, WMM).
    Srgm,
    /// In-field referencing, IFR1.
    Ifr1,
    /// In-field referencing with interpolation, IFR2.
    Ifr2,
}

impl std::str::FromStr for ReferenceQuality {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "srgm" => Ok(ReferenceQuality::Srgm),
            "ifr1" => Ok(ReferenceQuality::Ifr1),
            "ifr2" => Ok(ReferenceQuality::Ifr2),
            o => Err(format!(
                "unknown reference quality '{o}' (expected srgm, ifr1 or ifr2)"
            )),
        }
    }
}

/// A text the run reads: a file (`-` is standard input), or text in
/// memory with the name its messages give it.
///
/// ```
/// use magfix_cli::survey::TextSource;
/// let t = TextSource::Text { name: "model.csv".into(), text: String::new() };
/// assert_eq!(t.name(), "model.csv");
/// assert_eq!(TextSource::File("-".into()).name(), "standard input");
/// ```
#[derive(Debug, Clone)]
pub enum TextSource {
    /// A file; `-` reads standard input.
    File(PathBuf),
    /// Text in memory.
    Text {
        /// The name messages give it.
        name: String,
        /// The text.
        text: String,
    },
}

impl TextSource {
    /// The name messages give it (`standard input` for `-`).
    ///
    /// ```
    /// use magfix_cli::survey::TextSource;
    /// assert_eq!(TextSource::File("runs/s.csv".into()).name(), "runs/s.csv");
    /// ```
    pub fn name(&self) -> String {
        match self {
            TextSource::File(p) if p.as_os_str() == "-" => "standard input".to_string(),
            TextSource::File(p) => p.display().to_string(),
            TextSource::Text { name, .. } => name.clone(),
        }
    }

    /// The whole text (a survey is small); errors name it `what`.
    pub(crate) fn read_text(&self, what: SurveyFile) -> Result<String, ReadError> {
        match self {
            TextSource::File(p) => read_input(p, what),
            TextSource::Text { text, .. } => Ok(text.clone()),
        }
    }
}

/// The options of `magfix survey` that are not about its output files.
/// Every value is in its range already (`magfix_cli::opts`).
///
/// ```
/// use magfix_cli::survey::{DEFAULT_SIGMA, SurveyOptions, TextSource, survey};
/// let o = SurveyOptions { md_column: Some("depth".into()), ..SurveyOptions::default() };
/// assert_eq!((o.delimiter, o.sigma), (b',', DEFAULT_SIGMA));
/// let input = TextSource::Text { name: "s.csv".into(), text: "depth,inc,azi\n0,0,0\n100,5,90\n".into() };
/// assert_eq!(survey(&o, &input)?.summaries.len(), 1);
/// # Ok::<(), anyhow::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct SurveyOptions {
    /// `--md-unit` (default: m, or the WITSML file's unit).
    pub md_unit: Option<MdUnit>,
    /// `--azi-ref` (default: true, or the WITSML file's aziRef).
    pub azi_ref: Option<AziRef>,
    /// `--md-column`.
    pub md_column: Option<String>,
    /// `--inc-column`.
    pub inc_column: Option<String>,
    /// `--azi-column`.
    pub azi_column: Option<String>,
    /// `--group-by`.
    pub group_by: Option<String>,
    /// `--delimiter` of a CSV input.
    pub delimiter: u8,
    /// `--correct-summary`: the `magfix correct --summary` JSON.
    pub correct_summary: Option<TextSource>,
    /// `--tool-code` (default: auto with a declination, none without).
    pub tool_code: Option<ToolCodeArg>,
    /// `--error-model`: an OWSG terms CSV.
    pub error_model: Option<TextSource>,
    /// `--reference-quality` (default: srgm).
    pub reference_quality: Option<ReferenceQuality>,
    /// `--gravity-mps2` (default 9.80665).
    pub gravity_mps2: Option<f64>,
    /// `--sigma`: standard deviations of the ellipse columns.
    pub sigma: f64,
    /// `--tie-on` md, tvd, north, east.
    pub tie_on: Option<[f64; 4]>,
    /// `--vs-azimuth-deg`.
    pub vs_azimuth_deg: Option<f64>,
    /// The reference field, resolved.
    pub reference: Option<Reference>,
}

impl Default for SurveyOptions {
    fn default() -> Self {
        Self {
            md_unit: None,
            azi_ref: None,
            md_column: None,
            inc_column: None,
            azi_column: None,
            group_by: None,
            delimiter: b',',
            correct_summary: None,
            tool_code: None,
            error_model: None,
            reference_quality: None,
            gravity_mps2: None,
            sigma: DEFAULT_SIGMA,
            tie_on: None,
            vs_azimuth_deg: None,
            reference: None,
        }
    }
}

/// `--sigma`'s default.
///
/// ```
/// use magfix_cli::survey::{DEFAULT_SIGMA, SurveyOptions};
/// assert_eq!(DEFAULT_SIGMA, 2.0);
/// assert_eq!(SurveyOptions::default().sigma, DEFAULT_SIGMA);
/// ```
pub const DEFAULT_SIGMA: f64 = 2.0;

/// What was done to a group's azimuths, as far as the input says.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Correction {
    /// No correction (a plain station survey, or `--method none`).
    Nothing,
    /// An axial (short-collar) or rotation-test correction.
    Axial,
    /// Brooks multi-station analysis.
    Msa,
}

impl std::fmt::Display for Correction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Correction::Nothing => "no magnetic correction",
            Correction::Axial => "an axial magnetic correction",
            Correction::Msa => "Brooks multi-station analysis",
        })
    }
}

/// A station's flags (the `qc` column and the summary).
///
/// ```
/// use magfix::core::Reference;
/// use magfix_cli::survey::{ColumnValues, SurveyOptions, TextSource, ToolCodeArg, survey};
/// // Horizontal, due magnetic east: inside the +AX exclusion band.
/// let text = "md,inc,azi\n0,0,0\n500,0,0\n1500,90,90\n2000,90,90\n".to_string();
/// let input = TextSource::Text { name: "h.csv".into(), text };
/// let o = SurveyOptions {
///     tool_code: Some(ToolCodeArg::Code("MWD+SRGM+AX".into())),
///     reference: Some(Reference::new(50_000.0, 70.0)?.with_declination(0.0)?),
///     ..SurveyOptions::default()
/// };
/// let out = survey(&o, &input)?;
/// let qc = out.columns.iter().find(|(n, _)| n == "qc").map(|(_, v)| v);
/// let Some(ColumnValues::Texts(qc)) = qc else { panic!("{qc:?}") };
/// assert_eq!(qc.last().map(String::as_str), Some("ax_exclusion_band"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum StationFlag {
    /// No usable reading had an azimuth (vertical): 0° was used, which
    /// does not move the position at zero inclination.
    AzimuthUndefined,
    /// Some of the station's readings were screened out as noise.
    ReadingsExcluded,
    /// Inside the exclusion band of an axial-correction (+AX) code.
    AxExclusionBand,
}

impl StationFlag {
    /// The flag as the `qc` column writes it (and the summary's `flags`).
    ///
    /// ```
    /// use magfix::core::Reference;
    /// use magfix_cli::survey::{SurveyOptions, TextSource, ToolCodeArg, survey};
    /// let text = "md,inc,azi\n0,0,0\n500,0,0\n1500,90,90\n2000,90,90\n".to_string();
    /// let input = TextSource::Text { name: "h.csv".into(), text };
    /// let o = SurveyOptions {
    ///     tool_code: Some(ToolCodeArg::Code("MWD+SRGM+AX".into())),
    ///     reference: Some(Reference::new(50_000.0, 70.0)?.with_declination(0.0)?),
    ///     ..SurveyOptions::default()
    /// };
    /// let j = serde_json::to_value(&survey(&o, &input)?.summaries[0])?;
    /// assert_eq!(j["flagged"][0]["flags"][0], "ax_exclusion_band");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            StationFlag::AzimuthUndefined => "azimuth_undefined",
            StationFlag::ReadingsExcluded => "readings_excluded",
            StationFlag::AxExclusionBand => "ax_exclusion_band",
        }
    }
}

/// One group of stations, ready for the library: md in the output unit,
/// azimuths true.
pub(crate) struct GroupIn {
    pub(super) name: String,
    pub(super) stations: Vec<Station>,
    /// Where each station is in the file.
    pub(super) places: Vec<Place>,
    /// The uncorrected azimuths' stations (a `correct` output).
    pub(super) raw: Option<Vec<Station>>,
    pub(super) flags: Vec<Vec<StationFlag>>,
    /// What was done, or why the input cannot tell (for the error of
    /// `--tool-code auto`).
    pub(crate) correction: Result<Correction, CorrectionUnknown>,
    pub(super) tie_on: Option<TieOn>,
    pub(super) readings: usize,
    pub(super) readings_excluded: usize,
    pub(super) unusable: Vec<UnusableOut>,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct UnusableOut {
    pub(super) station: String,
    pub(super) line: u64,
    pub(super) readings: usize,
    pub(super) why: &'static str,
}

/// A group as the error model sees it.
pub(crate) type GroupView = GroupIn;

/// Why `--tool-code auto` cannot tell what was done to a group.
///
/// ```
/// use magfix_cli::survey::CorrectionUnknown;
/// let w = CorrectionUnknown::NoSummaryGroup("run1".into());
/// assert_eq!(w.to_string(), "--correct-summary has no group 'run1'");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum CorrectionUnknown {
    /// A WITSML trajectory surveyed with a tool that is not a magnetic MWD
    /// tool (its `typeSurveyTool`).
    NotMwd(String),
    /// The `magfix correct --summary` JSON has no such group.
    NoSummaryGroup(String),
    /// A `correct` output whose azimuths were corrected, without its summary.
    NoSummary,
}

impl std::fmt::Display for CorrectionUnknown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CorrectionUnknown::NotMwd(tool) => write!(
                f,
                "the stations were surveyed with '{tool}' (typeSurveyTool), not a magnetic MWD tool: no MWD tool code applies"
            ),
            CorrectionUnknown::NoSummaryGroup(g) => {
                write!(f, "--correct-summary has no group '{g}'")
            }
            CorrectionUnknown::NoSummary => f.write_str(
                "the azimuths were corrected, but the file does not say by which method: give --correct-summary (the `magfix correct --summary` JSON) or --tool-code",
            ),
        }
    }
}

/// Which text a [`ReadError`] is about, with its name: the survey input,
/// or the file an option names.
///
/// ```
/// use magfix_cli::survey::SurveyFile;
/// assert_eq!(SurveyFile::Input("s.csv".into()).to_string(), "s.csv");
/// assert_eq!(SurveyFile::ErrorModel("m.csv".into()).to_string(), "--error-model m.csv");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SurveyFile {
    /// The survey (IN).
    Input(String),
    /// `--correct-summary`.
    CorrectSummary(String),
    /// `--error-model`.
    ErrorModel(String),
}

impl std::fmt::Display for SurveyFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SurveyFile::Input(n) => f.write_str(n),
            SurveyFile::CorrectSummary(n) => write!(f, "--correct-summary {n}"),
            SurveyFile::ErrorModel(n) => write!(f, "--error-model {n}"),
        }
    }
}

/// A text that cannot be read whole.
///
/// ```
/// use magfix_cli::survey::{ReadError, SurveyFile};
/// let e = ReadError::NotUtf8 { what: SurveyFile::Input("s.csv".into()), line: 3 };
/// assert_eq!(e.to_string(), "s.csv: line 3: not valid UTF-8 text (the whole file must be UTF-8)");
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file cannot be opened or read.
    #[error("cannot read {what}")]
    Io {
        /// The text.
        what: SurveyFile,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Bytes that are not UTF-8.
    #[error("{what}: line {line}: not valid UTF-8 text (the whole file must be UTF-8)")]
    NotUtf8 {
        /// The text.
        what: SurveyFile,
        /// The 1-based line of the first bad byte.
        line: u64,
    },
}

/// Reads the whole input (a survey is small); errors name it.
fn read_input(path: &std::path::Path, what: SurveyFile) -> Result<String, ReadError> {
    let mut bytes = Vec::new();
    let read = if path.as_os_str() == "-" {
        std::io::stdin().lock().read_to_end(&mut bytes)
    } else {
        std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes))
    };
    if let Err(source) = read {
        return Err(ReadError::Io { what, source });
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let b = e.as_bytes();
        let line = 1 + b[..at].iter().filter(|&&c| c == b'\n').count() as u64;
        ReadError::NotUtf8 { what, line }
    })
}

#[derive(Serialize)]
pub(crate) struct ToolCodeOut {
    pub code: String,
    pub correction: Option<Correction>,
    pub why: String,
}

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
    ///
    /// ```
    /// use magfix_cli::survey::MdUnit;
    /// assert_eq!(MdUnit::Metre.metres(), 1.0);
    /// assert_eq!(MdUnit::Foot.metres(), 0.3048);
    /// assert_eq!(1000.0 * MdUnit::Foot.metres(), 304.8);
    /// ```
    pub fn metres(self) -> f64 {
        match self {
            MdUnit::Metre => 1.0,
            MdUnit::Foot => 0.3048,
        }
    }

    /// The unit's symbol, as WITSML writes it.
    ///
    /// ```
    /// use magfix_cli::survey::MdUnit;
    /// assert_eq!(MdUnit::Metre.as_str(), "m");
    /// assert_eq!(MdUnit::Foot.as_str(), "ft");
    /// assert_eq!("ft".parse::<MdUnit>(), Ok(MdUnit::Foot));
    /// ```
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
