//! `magfix survey` without its files: reads stations (a station CSV, a
//! `magfix correct` output, a WITSML trajectory), asks `magfix::survey`
//! for the positions (and, under an error model, the uncertainty) and
//! makes one row per station and the summary ([`survey`]). The command
//! writes them to files; the Python binding (`magfix.survey`) hands them
//! back as columns. No numerics here: every number comes from the library;
//! this reads, checks, converts units and formats.
//!
//! Errors are [`SurveyRunError`]s, with the input's places as data; a
//! combination of options that is not valid is
//! [`SurveyRunError::Usage`] (exit status 2 for the command, `ValueError`
//! in Python).

use super::csv_in::{CorrectedGroup, CsvColumns, StationGroup, SurveyCsv, read_survey_csv};
use super::error::{CorrectSummaryError, StationColumn, SurveyRunError, usage};
use super::frame_in::{SurveyFrame, SurveyFrameError, read_survey_frame};
use super::model::{ErrorModelChoice, UNCERTAINTY_COLUMNS, environment};
use super::place::Place;
use super::types::{
    AziRef, Correction, CorrectionUnknown, GroupIn, MdUnit, StationFlag, SurveyFile, SurveyOptions,
    TextSource, ToolCodeArg, ToolCodeOut, UnusableOut,
};
use super::witsml::{WitsmlTrajectory, read_witsml};
use crate::num::{push_angle, push_fixed};
use magfix::core::{Reference, wrap_deg};
use magfix::survey::{
    self as sv, LengthUnit, Reading, Station, SurveyError, TieOn, minimum_curvature,
    reduce_stations,
};
use serde::Serialize;

/// One column of the output, before formatting.
///
/// ```
/// use magfix_cli::survey::{ColumnValues, SurveyOptions, TextSource, survey};
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n100,0,0\n".into() };
/// let out = survey(&SurveyOptions::default(), &input)?;
/// // A vertical well: the TVD is the md.
/// let tvd = out.columns.iter().find(|(n, _)| n == "tvd").map(|(_, v)| v);
/// assert_eq!(tvd, Some(&ColumnValues::Numbers(vec![0.0, 100.0])));
/// # Ok::<(), anyhow::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnValues {
    /// Numbers (lengths in the survey's unit, angles in degrees).
    Numbers(Vec<f64>),
    /// Texts (`group`, `tool_code`, `qc`).
    Texts(Vec<String>),
}

/// What [`survey`] makes: the CSV the command writes, the same table as
/// columns before formatting, and the per-group summary.
///
/// ```
/// use magfix_cli::survey::{SurveyOptions, TextSource, survey};
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n100,10,45\n".into() };
/// let out = survey(&SurveyOptions::default(), &input)?;
/// // One CSV line per station after the header, one column per CSV field.
/// let csv = String::from_utf8(out.csv)?;
/// assert_eq!(csv.lines().count(), 3);
/// assert_eq!(csv.lines().next().unwrap().split(',').count(), out.columns.len());
/// assert_eq!(out.summaries.len(), 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct SurveyOutput {
    /// The output CSV.
    pub csv: Vec<u8>,
    /// The CSV's columns, by name in order, with their values.
    pub columns: Vec<(String, ColumnValues)>,
    /// The summaries (`--summary`).
    pub summaries: Vec<GroupSummaryOut>,
}

/// Decimals of lengths (md, TVD, north, east, σ, ellipse axes): 0.1 mm.
const LEN_DECIMALS: usize = 4;
/// Decimals of angles and dogleg severity.
const DEG_DECIMALS: usize = 6;

/// Where the input came from (the summary's `source`).
///
/// ```
/// use magfix_cli::survey::{SurveyOptions, TextSource, survey};
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n100,10,45\n".into() };
/// let out = survey(&SurveyOptions::default(), &input)?;
/// assert_eq!(serde_json::to_value(&out.summaries[0])?["source"], "stations");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum SourceKind {
    /// A station CSV.
    Stations,
    /// The output of `magfix correct`.
    CorrectOutput,
    /// A WITSML 1.4.1 trajectory.
    Witsml,
}

/// The input azimuths' reference turned into true azimuths: what is added
/// to an input azimuth (the declination, or the grid convergence), known
/// once the reference is checked.
enum North {
    /// The azimuths are true already.
    True,
    /// Degrees added to make them true.
    Add(f64),
}

impl North {
    /// The conversion for `azi_ref`, or the usage error saying which part of
    /// the reference is missing (`what` starts the message).
    fn new(
        azi_ref: AziRef,
        reference: Option<&Reference>,
        what: &str,
    ) -> Result<Self, SurveyRunError> {
        match azi_ref {
            AziRef::True => Ok(North::True),
            AziRef::Magnetic => reference
                .and_then(|r| r.declination_deg())
                .map(North::Add)
                .ok_or_else(|| {
                    usage(format!(
                        "{what} magnetic azimuths: give the declination (--field-nt F --dip-deg D \
                 --declination-deg δ, or --lat --lon --date) to turn them into true azimuths"
                    ))
                }),
            AziRef::Grid => reference
                .and_then(|r| r.grid_convergence_deg())
                .map(North::Add)
                .ok_or_else(|| {
                    usage(format!(
                        "{what} grid azimuths: give --grid-convergence-deg (with the reference \
                 field) to turn them into true azimuths"
                    ))
                }),
        }
    }

    fn to_true(&self, azi: f64) -> f64 {
        match *self {
            North::True => wrap_deg(azi),
            North::Add(d) => wrap_deg(azi + d),
        }
    }
}

fn length_unit(u: MdUnit) -> LengthUnit {
    match u {
        MdUnit::Metre => LengthUnit::Metre,
        MdUnit::Foot => LengthUnit::Foot,
    }
}

fn is_xml(text: &str) -> bool {
    text.trim_start_matches('\u{feff}')
        .trim_start()
        .starts_with('<')
}

fn witsml_groups(
    file: &str,
    trajectories: Vec<WitsmlTrajectory>,
    a: &SurveyOptions,
    reference: Option<&Reference>,
) -> Result<(Vec<GroupIn>, MdUnit), SurveyRunError> {
    let file_unit = trajectories[0].stations[0].md_unit;
    let unit = a.md_unit.unwrap_or(file_unit);
    let mut out = Vec::new();
    for t in trajectories {
        let azi_ref = match (t.azi_ref, a.azi_ref) {
            (Some(f), Some(g)) if f != g => {
                return Err(SurveyRunError::AziRefConflict {
                    file: file.to_string(),
                    place: t.azi_ref_place,
                    in_file: f,
                    given: g,
                });
            }
            (Some(f), _) => f,
            (None, g) => g.unwrap_or_default(),
        };
        let north = North::new(azi_ref, reference, &format!("trajectory '{}' has", t.name))?;
        let scale = |u: MdUnit| u.metres() / unit.metres();
        let mut g = GroupIn {
            name: t.name.clone(),
            stations: Vec::new(),
            places: Vec::new(),
            raw: None,
            flags: Vec::new(),
            correction: Ok(Correction::Nothing),
            tie_on: None,
            readings: t.stations.len(),
            readings_excluded: 0,
            unusable: Vec::new(),
        };
        let mut magnetic = false;
        let mut axial = false;
        let mut msa = false;
        let mut not_mwd: Option<String> = None;
        for s in &t.stations {
            let k = scale(s.md_unit);
            if g.stations.is_empty()
                && s.kind.as_deref() == Some("tie in point")
                && a.tie_on.is_none()
            {
                if let (Some(tvd), Some(n), Some(e)) = (s.tvd, s.north, s.east) {
                    g.tie_on = Some(TieOn {
                        md: s.md * k,
                        tvd: tvd * k,
                        north: n * k,
                        east: e * k,
                        inc_deg: s.inc_deg,
                        azi_deg: north.to_true(s.azi_deg),
                    });
                }
            }
            g.stations
                .push(Station::new(s.md * k, s.inc_deg, north.to_true(s.azi_deg)));
            g.places.push(Place::Xml(s.place.clone()));
            g.flags.push(Vec::new());
            if s.kind.as_deref() != Some("tie in point") {
                match s.tool.as_deref().map(str::to_ascii_lowercase) {
                    Some(tool) if tool.contains("magnetic") || tool.contains("mwd") => {
                        magnetic = true
                    }
                    Some(tool) => not_mwd = Some(tool),
                    None => {}
                }
                axial |= s.axial_correction == Some(true);
                msa |= s.drillstring_correction == Some(true);
            }
        }
        g.correction = match not_mwd.filter(|_| !magnetic) {
            Some(tool) => Err(CorrectionUnknown::NotMwd(tool)),
            None if msa => Ok(Correction::Msa),
            None if axial => Ok(Correction::Axial),
            None => Ok(Correction::Nothing),
        };
        out.push(g);
    }
    Ok((out, unit))
}

fn station_groups(
    groups: Vec<StationGroup>,
    a: &SurveyOptions,
    reference: Option<&Reference>,
) -> Result<Vec<GroupIn>, SurveyRunError> {
    let north = North::new(a.azi_ref.unwrap_or_default(), reference, "the input has")?;
    Ok(groups
        .into_iter()
        .map(|g| GroupIn {
            readings: g.stations.len(),
            places: g.stations.iter().map(|s| Place::Line(s.line)).collect(),
            flags: vec![Vec::new(); g.stations.len()],
            stations: g
                .stations
                .iter()
                .map(|s| Station::new(s.md, s.inc_deg, north.to_true(s.azi_deg)))
                .collect(),
            name: g.name,
            raw: None,
            correction: Ok(Correction::Nothing),
            tie_on: None,
            readings_excluded: 0,
            unusable: Vec::new(),
        })
        .collect())
}

/// What `magfix correct --summary` says was done to each group.
fn corrections_from_summary(
    src: &TextSource,
) -> Result<Vec<(String, Correction)>, CorrectSummaryError> {
    let name = src.name();
    let text = src.read_text(SurveyFile::CorrectSummary(name.clone()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|error| CorrectSummaryError::NotJson {
            name: name.clone(),
            error,
        })?;
    let groups = v
        .as_array()
        .ok_or_else(|| CorrectSummaryError::NotList { name: name.clone() })?;
    groups
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let group = g.get("group").and_then(|x| x.as_str()).ok_or_else(|| {
                CorrectSummaryError::NoGroupName {
                    name: name.clone(),
                    index: i,
                }
            })?;
            let present = |k: &str| g.get(k).is_some_and(|x| !x.is_null());
            let c = if present("msa") {
                Correction::Msa
            } else if present("short_collar") || present("axial") || present("radial") {
                Correction::Axial
            } else {
                Correction::Nothing
            };
            Ok((group.to_string(), c))
        })
        .collect()
}

fn corrected_groups(
    file: &str,
    groups: Vec<CorrectedGroup>,
    a: &SurveyOptions,
    reference: Option<&Reference>,
) -> Result<Vec<GroupIn>, SurveyRunError> {
    if let Some(r) = a.azi_ref.filter(|r| *r != AziRef::Magnetic) {
        return Err(usage(format!(
            "the input is a `magfix correct` output, whose azimuths are magnetic: --azi-ref {r} does not apply"
        )));
    }
    let north = North::new(
        AziRef::Magnetic,
        reference,
        "the input is a `magfix correct` output, with",
    )?;
    let summary = a
        .correct_summary
        .as_ref()
        .map(corrections_from_summary)
        .transpose()
        .map_err(|error| SurveyRunError::CorrectSummary {
            file: file.to_string(),
            error,
        })?;
    let mut out = Vec::new();
    for g in groups {
        let key = |s: &super::csv_in::CorrectedSample| {
            s.station.clone().unwrap_or_else(|| format!("md {}", s.md))
        };
        let readings = |raw: bool| -> Vec<Reading<String>> {
            g.samples
                .iter()
                .map(|s| Reading {
                    station: key(s),
                    md: s.md,
                    inc_deg: s.inc_deg,
                    azi_deg: if raw { s.azi_raw_deg } else { s.azi_deg }.map(|x| north.to_true(x)),
                    excluded: s.noise,
                })
                .collect()
        };
        let group_err = |error: SurveyError| SurveyRunError::Reduce {
            file: file.to_string(),
            group: g.name.clone(),
            error,
        };
        let corr = reduce_stations(&readings(false)).map_err(group_err)?;
        let raw = reduce_stations(&readings(true)).map_err(group_err)?;
        let line_of = |i: usize| g.samples[i].line;
        let mut flags = Vec::with_capacity(corr.stations.len());
        for s in &corr.stations {
            let mut f = Vec::new();
            if s.azi_deg.is_none() {
                f.push(StationFlag::AzimuthUndefined);
            }
            if s.excluded > 0 {
                f.push(StationFlag::ReadingsExcluded);
            }
            flags.push(f);
        }
        let any_corrected = g
            .samples
            .iter()
            .any(|s| !s.noise && s.azi_deg != s.azi_raw_deg);
        let correction = match &summary {
            Some(list) => match list.iter().find(|(n, _)| *n == g.name) {
                Some((_, c)) => Ok(c.clone()),
                None => Err(CorrectionUnknown::NoSummaryGroup(g.name.clone())),
            },
            None if !any_corrected => Ok(Correction::Nothing),
            None => Err(CorrectionUnknown::NoSummary),
        };
        out.push(GroupIn {
            readings: g.samples.len(),
            readings_excluded: g.samples.iter().filter(|s| s.noise).count(),
            places: corr
                .stations
                .iter()
                .map(|s| Place::Reading {
                    line: line_of(s.first_reading),
                    station: s.station.clone(),
                })
                .collect(),
            stations: corr.stations.iter().map(|s| s.station()).collect(),
            raw: Some(raw.stations.iter().map(|s| s.station()).collect()),
            flags,
            correction,
            tie_on: None,
            unusable: corr
                .unusable
                .iter()
                .map(|u| UnusableOut {
                    station: u.station.clone(),
                    line: line_of(u.first_reading),
                    readings: u.readings,
                    why: "every reading screened out as noise",
                })
                .collect(),
            name: g.name,
        });
    }
    Ok(out)
}

#[derive(Serialize)]
struct Position {
    tvd: f64,
    north: f64,
    east: f64,
}

#[derive(Serialize)]
struct BottomHole {
    md: f64,
    corrected: Position,
    #[serde(skip_serializing_if = "Option::is_none")]
    raw: Option<Position>,
    /// Horizontal distance between the corrected and the raw position.
    #[serde(skip_serializing_if = "Option::is_none")]
    shift: Option<f64>,
}

#[derive(Serialize)]
struct Units {
    length: MdUnit,
    dls: &'static str,
    covariance: &'static str,
    azimuth: &'static str,
    input_azimuth: AziRef,
}

#[derive(Serialize)]
struct FlaggedOut {
    md: f64,
    place: String,
    flags: Vec<StationFlag>,
}

/// One group's summary (`--summary`): stations, units, tie-on, tool code
/// and why, the position at the last station, the bottom-hole shift, the
/// ellipses there, flagged and unusable stations.
///
/// ```
/// use magfix_cli::survey::{SurveyOptions, TextSource, survey};
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n100,10,45\n".into() };
/// let out = survey(&SurveyOptions::default(), &input)?;
/// let json = serde_json::to_value(&out.summaries[0])?;
/// assert_eq!(json["stations"], 2);
/// assert_eq!(json["source"], "stations");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Serialize)]
pub struct GroupSummaryOut {
    group: String,
    source: SourceKind,
    stations: usize,
    readings: usize,
    readings_excluded: usize,
    units: Units,
    tie_on: TieOn,
    tool_code: Option<ToolCodeOut>,
    bottom_hole: BottomHole,
    #[serde(skip_serializing_if = "Option::is_none")]
    ellipse: Option<super::model::BottomEllipses>,
    flagged: Vec<FlaggedOut>,
    unusable_stations: Vec<UnusableOut>,
}

/// Maps a library error about station `index` to the file's place.
fn station_error(error: SurveyError, file: &str, g: &GroupIn) -> SurveyRunError {
    let index = match &error {
        SurveyError::NotFinite { index, .. }
        | SurveyError::DuplicateMd { index, .. }
        | SurveyError::MdNotIncreasing { index, .. }
        | SurveyError::InclinationOutOfRange { index, .. } => Some(*index),
        SurveyError::AboveTieOn { .. } => Some(0),
        _ => None,
    };
    let place = index.and_then(|i| g.places.get(i)).cloned();
    let column = match &error {
        SurveyError::InclinationOutOfRange { .. } => Some(StationColumn::Inc),
        SurveyError::DuplicateMd { .. }
        | SurveyError::MdNotIncreasing { .. }
        | SurveyError::AboveTieOn { .. } => Some(StationColumn::Md),
        _ => None,
    };
    SurveyRunError::Station {
        file: file.to_string(),
        column: column.filter(|_| place.is_some()),
        place,
        group: g.name.clone(),
        error,
    }
}

/// `magfix survey` on `input` without its output files: the CSV, its
/// columns and the summaries ([`Survey::new`], then [`Survey::run`]).
///
/// ```
/// use magfix_cli::survey::{ColumnValues, SurveyOptions, TextSource, survey};
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n100,10,45\n".into() };
/// let out = survey(&SurveyOptions::default(), &input)?;
/// assert!(String::from_utf8(out.csv)?.starts_with("md,inc_deg,azi_deg,tvd,north,east,dls_deg_30m\n"));
/// let (name, ColumnValues::Numbers(tvd)) = &out.columns[3] else { panic!() };
/// assert_eq!(name, "tvd");
/// assert!((tvd[1] - 99.49).abs() < 0.01);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn survey(a: &SurveyOptions, input: &TextSource) -> Result<SurveyOutput, SurveyRunError> {
    Survey::new(a)?.run(input)
}

/// A survey run whose options were checked: [`Survey::new`] refuses the
/// combinations that are not valid ([`SurveyRunError::Usage`]) before any
/// file is touched, so the command can check its files in between;
/// [`Survey::run`] reads the error model, the input and the correct summary.
///
/// ```
/// use magfix_cli::survey::{Survey, SurveyOptions, SurveyRunError, TextSource, ToolCodeArg};
/// // A tool code without a reference field: refused before reading.
/// let o = SurveyOptions { tool_code: Some(ToolCodeArg::Code("MWD+SRGM".into())), ..SurveyOptions::default() };
/// assert!(matches!(Survey::new(&o), Err(SurveyRunError::Usage(_))));
/// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n".into() };
/// assert_eq!(Survey::new(&SurveyOptions::default())?.run(&input)?.summaries.len(), 1);
/// # Ok::<(), SurveyRunError>(())
/// ```
pub struct Survey<'a> {
    a: &'a SurveyOptions,
    model: Option<ErrorModelChoice>,
}

impl<'a> Survey<'a> {
    /// Checks the options' combinations.
    ///
    /// ```
    /// use magfix_cli::survey::{Survey, SurveyOptions, SurveyRunError};
    /// let o = SurveyOptions { reference_quality: Some(magfix_cli::survey::ReferenceQuality::Ifr1), ..SurveyOptions::default() };
    /// // A reference quality without an error model (no reference: positions only).
    /// let Err(SurveyRunError::Usage(u)) = Survey::new(&o) else { panic!() };
    /// assert!(u.0.contains("--reference-quality"));
    /// ```
    pub fn new(a: &'a SurveyOptions) -> Result<Self, SurveyRunError> {
        let tool = match &a.tool_code {
            Some(t) => t.clone(),
            None if a
                .reference
                .as_ref()
                .is_some_and(|r| r.declination_deg().is_some()) =>
            {
                ToolCodeArg::Auto
            }
            None => ToolCodeArg::None,
        };
        if tool != ToolCodeArg::None {
            match &a.reference {
                None => {
                    return Err(usage(
                        "--tool-code needs the reference field (the weighting functions use the field, \
                         dip and declination): give --field-nt F --dip-deg D --declination-deg δ, or \
                         --lat --lon --date; or --tool-code none for positions only",
                    ));
                }
                Some(r) if r.declination_deg().is_none() => {
                    return Err(usage(
                        "--tool-code needs the declination (the weighting functions use the magnetic \
                         azimuth): give --declination-deg δ, or --lat --lon --date",
                    ));
                }
                Some(_) => {}
            }
        }
        if tool == ToolCodeArg::None && (a.error_model.is_some() || a.reference_quality.is_some()) {
            return Err(usage(
                "--error-model and --reference-quality need an error model: not with --tool-code none",
            ));
        }
        Ok(Self {
            a,
            model: ErrorModelChoice::new(&tool, a)?,
        })
    }

    /// Reads the error model and `input` and makes the survey.
    ///
    /// ```
    /// use magfix_cli::survey::{Survey, SurveyOptions, TextSource};
    /// let o = SurveyOptions::default();
    /// let input = TextSource::Text { name: "s.csv".into(), text: "md,inc,azi\n0,0,0\n100,0,0\n".into() };
    /// let out = Survey::new(&o)?.run(&input)?;
    /// assert!(String::from_utf8(out.csv)?.ends_with("100.0000,0.000000,0.000000,100.0000,0.0000,0.0000,0.000000\n"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn run(mut self, input: &TextSource) -> Result<SurveyOutput, SurveyRunError> {
        if let Some(m) = self.model.as_mut() {
            m.load_file(self.a)?;
        }
        let name = input.name();
        let text = input.read_text(SurveyFile::Input(name.clone()))?;
        let a = self.a;
        if !is_xml(&text) {
            let read = read_survey_csv(text.as_bytes(), &columns(a)).map_err(|error| {
                SurveyRunError::Csv {
                    file: name.clone(),
                    error,
                }
            })?;
            return self.table(&name, read);
        }
        let t = read_witsml(text.trim_start_matches('\u{feff}')).map_err(|error| {
            SurveyRunError::Witsml {
                file: name.clone(),
                error,
            }
        })?;
        let many = t.len() > 1;
        let (groups, unit) = witsml_groups(&name, t, a, a.reference.as_ref())?;
        make(
            a,
            &self.model,
            &name,
            groups,
            unit,
            SourceKind::Witsml,
            many,
        )
    }

    /// Reads the error model and the survey table `frame` (a data frame's
    /// columns, named `name` in messages; see [`read_survey_frame`]) and
    /// makes the survey: the same as [`run`](Self::run) on the frame's CSV.
    ///
    /// ```
    /// use magfix_cli::frame::NumberColumn;
    /// use magfix_cli::survey::{Survey, SurveyFrame, SurveyOptions};
    /// let names = ["md".to_string(), "inc".into(), "azi".into()];
    /// let (md, inc, azi) = ([0.0, 100.0], [0.0, 10.0], [0.0, 45.0]);
    /// let frame = SurveyFrame {
    ///     names: &names,
    ///     rows: 2,
    ///     columns: vec![(0, NumberColumn::Floats(&md)), (1, NumberColumn::Floats(&inc)), (2, NumberColumn::Floats(&azi))],
    /// };
    /// let out = Survey::new(&SurveyOptions::default())?.run_frame("data", &frame)?;
    /// assert_eq!(out.summaries.len(), 1);
    /// # Ok::<(), magfix_cli::survey::SurveyRunError>(())
    /// ```
    pub fn run_frame(
        mut self,
        name: &str,
        frame: &SurveyFrame<'_>,
    ) -> Result<SurveyOutput, SurveyRunError> {
        if let Some(m) = self.model.as_mut() {
            m.load_file(self.a)?;
        }
        let read = read_survey_frame(frame, &columns(self.a)).map_err(|e| match e {
            SurveyFrameError::Data(error) => SurveyRunError::Csv {
                file: name.to_string(),
                error,
            },
            SurveyFrameError::Shape(e) => SurveyRunError::Frame(e),
        })?;
        self.table(name, read)
    }

    /// The survey of a station table or `correct` output read from `name`.
    fn table(self, name: &str, read: SurveyCsv) -> Result<SurveyOutput, SurveyRunError> {
        let a = self.a;
        let reference = a.reference;
        let grouped = match &read {
            SurveyCsv::Stations(g) => g.len() > 1 || g.iter().any(|g| !g.name.is_empty()),
            SurveyCsv::Corrected(g) => g.len() > 1 || g.iter().any(|g| !g.name.is_empty()),
        };
        let (groups, source) = match read {
            SurveyCsv::Stations(g) => (
                station_groups(g, a, reference.as_ref())?,
                SourceKind::Stations,
            ),
            SurveyCsv::Corrected(g) => (
                corrected_groups(name, g, a, reference.as_ref())?,
                SourceKind::CorrectOutput,
            ),
        };
        let unit = a.md_unit.unwrap_or_default();
        make(a, &self.model, name, groups, unit, source, grouped)
    }
}

/// The column options of a station table.
fn columns(a: &SurveyOptions) -> CsvColumns {
    CsvColumns {
        md: a.md_column.clone(),
        inc: a.inc_column.clone(),
        azi: a.azi_column.clone(),
        group_by: a.group_by.clone(),
        delimiter: Some(a.delimiter),
    }
}

/// The rows and summaries of the groups read from the input `name`.
fn make(
    a: &SurveyOptions,
    model: &Option<ErrorModelChoice>,
    name: &str,
    groups: Vec<GroupIn>,
    unit: MdUnit,
    source: SourceKind,
    grouped: bool,
) -> Result<SurveyOutput, SurveyRunError> {
    let reference = a.reference;
    let lu = length_unit(unit);
    let has_raw = groups.iter().any(|g| g.raw.is_some());
    // A model implies a tool code, which the checks above gave a reference.
    let env = match (model, reference.as_ref()) {
        (Some(_), Some(r)) => Some(environment(r, a)),
        _ => None,
    };
    // Header.
    let mut cols: Vec<&str> = Vec::new();
    if grouped {
        cols.push("group");
    }
    cols.extend(["md", "inc_deg", "azi_deg", "tvd", "north", "east"]);
    cols.push(match unit {
        MdUnit::Metre => "dls_deg_30m",
        MdUnit::Foot => "dls_deg_100ft",
    });
    if a.vs_azimuth_deg.is_some() {
        cols.push("vs");
    }
    if model.is_some() {
        cols.extend(UNCERTAINTY_COLUMNS);
    }
    if has_raw {
        cols.extend(["tvd_raw", "north_raw", "east_raw", "shift"]);
    }
    let mut out: Vec<u8> = cols.join(",").into_bytes();
    out.push(b'\n');
    // The same cells before formatting, column by column.
    let mut values: Vec<Vec<Cell>> = vec![Vec::new(); cols.len()];
    let mut summaries = Vec::new();
    for g in &groups {
        if g.stations.is_empty() {
            return Err(SurveyRunError::EmptyGroup {
                file: name.to_string(),
                group: g.name.clone(),
            });
        }
        let tie_on = match a.tie_on {
            Some([md, tvd, north, east]) => TieOn {
                md,
                tvd,
                north,
                east,
                ..TieOn::default()
            },
            None => g.tie_on.unwrap_or_default(),
        };
        let traj =
            minimum_curvature(&g.stations, &tie_on, lu).map_err(|e| station_error(e, name, g))?;
        let raw = match &g.raw {
            Some(r) => {
                Some(minimum_curvature(r, &tie_on, lu).map_err(|e| station_error(e, name, g))?)
            }
            None => None,
        };
        let shifts = raw.as_ref().map(|r| sv::horizontal_shifts(&traj, r));
        let vs = a.vs_azimuth_deg.map(|v| traj.vertical_section(v));
        let unc = match (model, &env) {
            (Some(m), Some(env)) => {
                Some(m.run(g, &traj, raw.as_ref(), env, a).map_err(|error| {
                    SurveyRunError::Model {
                        file: name.to_string(),
                        group: g.name.clone(),
                        error,
                    }
                })?)
            }
            _ => None,
        };
        for (i, p) in traj.points.iter().enumerate() {
            let mut row = Vec::with_capacity(256);
            let mut cells: Vec<Cell> = Vec::with_capacity(cols.len());
            let mut cell = |row: &mut Vec<u8>,
                            column: &str,
                            v: f64,
                            decimals: usize,
                            angle: bool|
             -> Result<(), SurveyRunError> {
                if !row.is_empty() {
                    row.push(b',');
                }
                cells.push(Cell::Number(v));
                let r = if angle {
                    push_angle(row, v, decimals)
                } else {
                    push_fixed(row, v, decimals)
                };
                r.map_err(|_| SurveyRunError::NotFinite {
                    file: name.to_string(),
                    place: g.places[i].clone(),
                    column: column.to_string(),
                    value: v,
                })
            };
            let group_cell = grouped.then(|| {
                push_text(&mut row, &g.name);
                Cell::Text(g.name.clone())
            });
            cell(&mut row, "md", p.md, LEN_DECIMALS, false)?;
            cell(&mut row, "inc_deg", p.inc_deg, DEG_DECIMALS, false)?;
            cell(&mut row, "azi_deg", p.azi_deg, DEG_DECIMALS, true)?;
            cell(&mut row, "tvd", p.tvd, LEN_DECIMALS, false)?;
            cell(&mut row, "north", p.north, LEN_DECIMALS, false)?;
            cell(&mut row, "east", p.east, LEN_DECIMALS, false)?;
            cell(&mut row, "dls", p.dls, DEG_DECIMALS, false)?;
            if let Some(vs) = &vs {
                cell(&mut row, "vs", vs[i], LEN_DECIMALS, false)?;
            }
            let texts = match &unc {
                Some(u) => Some(u.push_cells(&mut row, i, &g.flags[i], &mut |row, c, v, d| {
                    cell(row, c, v, d, false)
                })?),
                None => None,
            };
            if let (Some(r), Some(s)) = (&raw, &shifts) {
                let q = &r.points[i];
                cell(&mut row, "tvd_raw", q.tvd, LEN_DECIMALS, false)?;
                cell(&mut row, "north_raw", q.north, LEN_DECIMALS, false)?;
                cell(&mut row, "east_raw", q.east, LEN_DECIMALS, false)?;
                cell(&mut row, "shift", s[i], LEN_DECIMALS, false)?;
            }
            row.push(b'\n');
            out.extend_from_slice(&row);
            // In the header's order: group, the numbers up to the model's
            // two texts (tool_code, qc), the raw trajectory's numbers.
            let mut ordered: Vec<Cell> = group_cell.into_iter().collect();
            let mut numbers = cells.into_iter();
            let before_texts = values.len() - ordered.len() - if has_raw { 4 } else { 0 };
            let n_before = before_texts - if texts.is_some() { 2 } else { 0 };
            ordered.extend(numbers.by_ref().take(n_before));
            if let Some([code, qc]) = texts {
                ordered.push(Cell::Text(code));
                ordered.push(Cell::Text(qc));
            }
            ordered.extend(numbers);
            for (col, c) in values.iter_mut().zip(ordered) {
                col.push(c);
            }
        }
        let last = traj.points.len() - 1;
        let p = &traj.points[last];
        let mut flagged: Vec<FlaggedOut> = Vec::new();
        for (i, f) in g.flags.iter().enumerate() {
            let mut f = f.clone();
            if let Some(u) = &unc {
                f.extend(u.flags(i));
            }
            if !f.is_empty() {
                flagged.push(FlaggedOut {
                    md: traj.points[i].md,
                    place: g.places[i].to_string(),
                    flags: f,
                });
            }
        }
        summaries.push(GroupSummaryOut {
            group: g.name.clone(),
            source,
            stations: g.stations.len(),
            readings: g.readings,
            readings_excluded: g.readings_excluded,
            units: Units {
                length: unit,
                dls: match unit {
                    MdUnit::Metre => "deg/30m",
                    MdUnit::Foot => "deg/100ft",
                },
                covariance: match unit {
                    MdUnit::Metre => "m2",
                    MdUnit::Foot => "ft2",
                },
                azimuth: "true",
                input_azimuth: match source {
                    SourceKind::CorrectOutput => AziRef::Magnetic,
                    _ => a.azi_ref.unwrap_or_default(),
                },
            },
            tie_on,
            tool_code: unc.as_ref().map(|u| u.tool_code()),
            bottom_hole: BottomHole {
                md: p.md,
                corrected: Position {
                    tvd: p.tvd,
                    north: p.north,
                    east: p.east,
                },
                raw: raw.as_ref().map(|r| {
                    let q = &r.points[last];
                    Position {
                        tvd: q.tvd,
                        north: q.north,
                        east: q.east,
                    }
                }),
                shift: shifts.as_ref().map(|s| s[last]),
            },
            ellipse: unc.as_ref().and_then(|u| u.bottom_ellipses()),
            flagged,
            unusable_stations: g.unusable.clone(),
        });
    }
    let columns = cols
        .iter()
        .zip(values)
        .map(|(name, v)| (name.to_string(), Cell::column(v)))
        .collect();
    Ok(SurveyOutput {
        csv: out,
        columns,
        summaries,
    })
}

/// A cell before formatting.
#[derive(Clone)]
enum Cell {
    Number(f64),
    Text(String),
}

impl Cell {
    /// A column of cells of one kind.
    fn column(v: Vec<Cell>) -> ColumnValues {
        if v.iter().all(|c| matches!(c, Cell::Number(_))) {
            ColumnValues::Numbers(
                v.into_iter()
                    .map(|c| match c {
                        Cell::Number(x) => x,
                        Cell::Text(_) => f64::NAN,
                    })
                    .collect(),
            )
        } else {
            ColumnValues::Texts(
                v.into_iter()
                    .map(|c| match c {
                        Cell::Number(x) => x.to_string(),
                        Cell::Text(t) => t,
                    })
                    .collect(),
            )
        }
    }
}

/// A text cell, quoted when it must be.
fn push_text(row: &mut Vec<u8>, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        row.push(b'"');
        row.extend_from_slice(s.replace('"', "\"\"").as_bytes());
        row.push(b'"');
    } else {
        row.extend_from_slice(s.as_bytes());
    }
}
