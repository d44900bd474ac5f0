//! The report's input: groups of typed records with their station labels and
//! the truth columns (from the survey itself or a joined truth file), and
//! the options of the report ([`ReportInput`]).

use super::error::ReportError;
use crate::input::{Batch, Header, ReadOptions, read_survey};
use crate::run::InputSource;
use magfix::{CorrectOptions, Method};
use magfix_core::SurveyRecord;
use std::collections::HashMap;

/// Column names read as the true magnetic azimuth of a row, degrees (first
/// match wins, case-insensitive). `azi_true_deg` is *not* among them: in a
/// magfix output it is the corrected azimuth referred to true north.
///
/// ```
/// use magfix_cli::report::{read_report_input, AZI_TRUTH_COLUMNS};
/// use magfix_cli::run::InputSource;
/// assert!(!AZI_TRUTH_COLUMNS.contains(&"azi_true_deg"));
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("in.csv");
/// // Matched case-insensitively; an empty cell is an unknown truth.
/// std::fs::write(&path, "gx,gy,gz,bx,by,bz,True_Azi_Deg\n0,0,1,1,0,1,45\n0,0,1,1,0,1,\n")?;
/// let input = read_report_input(&InputSource::Path(path), Default::default(), None)?;
/// let (column, azi) = input.groups[0].truth.azi_deg.clone().expect("truth azimuths");
/// assert_eq!(column, "True_Azi_Deg");
/// assert_eq!(azi, [Some(45.0), None]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const AZI_TRUTH_COLUMNS: [&str; 6] = [
    "true_azi_deg",
    "azi_true_truth",
    "truth_azi_deg",
    "azi_truth_deg",
    "true_azimuth_deg",
    "truth_azimuth_deg",
];

/// Column names read as the true outlier kind of a row (empty, `none`,
/// `clean`, `inlier`, `0` or `false` = not an outlier).
///
/// ```
/// use magfix_cli::report::{read_report_input, OUTLIER_KIND_COLUMNS};
/// use magfix_cli::run::InputSource;
/// assert_eq!(OUTLIER_KIND_COLUMNS[0], "outlier_kind");
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("in.csv");
/// std::fs::write(&path, "gx,gy,gz,bx,by,bz,outlier_kind\n0,0,1,1,0,1,none\n0,0,1,1,0,1,spike\n")?;
/// let input = read_report_input(&InputSource::Path(path), Default::default(), None)?;
/// let (column, kinds) = input.groups[0].truth.outlier_kind.clone().expect("kinds");
/// assert_eq!(column, "outlier_kind");
/// assert_eq!(kinds.per_record, [None, Some(0)]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const OUTLIER_KIND_COLUMNS: [&str; 3] =
    ["outlier_kind", "truth_outlier_kind", "true_outlier_kind"];

/// Columns of a `--truth` file read as the true magnetic azimuth: the
/// `azi_deg` of `magfix simulate --truth`, then [`AZI_TRUTH_COLUMNS`]. (In
/// the survey itself `azi_deg` would be a corrected azimuth, so it is only
/// taken from a truth file.)
///
/// ```
/// use magfix_cli::report::{read_report_input, AZI_TRUTH_COLUMNS, TRUTH_FILE_AZI_COLUMNS};
/// use magfix_cli::run::InputSource;
/// assert_eq!(TRUTH_FILE_AZI_COLUMNS[0], "azi_deg");
/// assert_eq!(TRUTH_FILE_AZI_COLUMNS[1..], AZI_TRUTH_COLUMNS);
/// let dir = tempfile::tempdir()?;
/// let (survey, truth) = (dir.path().join("in.csv"), dir.path().join("truth.csv"));
/// std::fs::write(&survey, "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n")?;
/// std::fs::write(&truth, "azi_deg\n12.5\n")?;
/// let input = read_report_input(&InputSource::Path(survey), Default::default(), Some(&truth))?;
/// assert_eq!(input.groups[0].truth.azi_deg, Some(("azi_deg".to_string(), vec![Some(12.5)])));
/// assert!(input.truth_source.is_some());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const TRUTH_FILE_AZI_COLUMNS: [&str; 7] = [
    "azi_deg",
    "true_azi_deg",
    "azi_true_truth",
    "truth_azi_deg",
    "azi_truth_deg",
    "true_azimuth_deg",
    "truth_azimuth_deg",
];

/// Columns of a `--truth` file read as the outlier kind: the `kind` of
/// `magfix simulate --truth`, then [`OUTLIER_KIND_COLUMNS`].
///
/// ```
/// use magfix_cli::report::{read_report_input, OUTLIER_KIND_COLUMNS, TRUTH_FILE_KIND_COLUMNS};
/// use magfix_cli::run::InputSource;
/// assert_eq!(TRUTH_FILE_KIND_COLUMNS[1..], OUTLIER_KIND_COLUMNS);
/// let dir = tempfile::tempdir()?;
/// let (survey, truth) = (dir.path().join("in.csv"), dir.path().join("truth.csv"));
/// std::fs::write(&survey, "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n0,0,1,1,0,1\n")?;
/// std::fs::write(&truth, "kind\nclean\nburst\n")?;
/// let input = read_report_input(&InputSource::Path(survey), Default::default(), Some(&truth))?;
/// let (column, kinds) = input.groups[0].truth.outlier_kind.clone().expect("kinds");
/// assert_eq!((column.as_str(), kinds.names), ("kind", vec!["burst".to_string()]));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const TRUTH_FILE_KIND_COLUMNS: [&str; 4] = [
    "kind",
    "outlier_kind",
    "truth_outlier_kind",
    "true_outlier_kind",
];

/// Column of a `--truth` file with the noise-floor azimuth (see
/// [`GroupTruth::azi_noise_only_deg`]).
///
/// ```
/// use magfix_cli::report::{read_report_input, NOISE_FLOOR_COLUMN};
/// use magfix_cli::run::InputSource;
/// let dir = tempfile::tempdir()?;
/// let (survey, truth) = (dir.path().join("in.csv"), dir.path().join("truth.csv"));
/// std::fs::write(&survey, "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n")?;
/// std::fs::write(&truth, format!("azi_deg,{NOISE_FLOOR_COLUMN}\n10,10.2\n"))?;
/// let input = read_report_input(&InputSource::Path(survey), Default::default(), Some(&truth))?;
/// let floor = input.groups[0].truth.azi_noise_only_deg.clone().expect("noise floor");
/// assert_eq!(floor, (NOISE_FLOOR_COLUMN.to_string(), vec![Some(10.2)]));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const NOISE_FLOOR_COLUMN: &str = "azi_noise_only_deg";

/// Cell values meaning "not an outlier" in an outlier-kind column.
const CLEAN_KINDS: [&str; 6] = ["", "none", "clean", "inlier", "0", "false"];

/// Interned outlier kinds of a group's rows.
///
/// ```
/// use magfix_cli::report::TruthKinds;
/// let k = TruthKinds::from_cells(["", "spike", "burst", "spike", "none"]);
/// assert_eq!(k.names, vec!["spike", "burst"]);
/// assert_eq!(k.per_record, vec![None, Some(0), Some(1), Some(0), None]);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct TruthKinds {
    /// Distinct kinds, in order of first appearance.
    pub names: Vec<String>,
    /// Per record: index into `names`, `None` for a clean record.
    pub per_record: Vec<Option<u16>>,
}

impl TruthKinds {
    /// Interns the cells of an outlier-kind column (trimmed,
    /// case-insensitive; clean values map to `None`). More than 65 535
    /// distinct kinds are folded into the last one.
    ///
    /// ```
    /// # use magfix_cli::report::TruthKinds;
    /// let k = TruthKinds::from_cells([" Spike ", "SPIKE", "0", "false", "Clean"]);
    /// assert_eq!(k.names, ["spike"]);
    /// assert_eq!(k.per_record, [Some(0), Some(0), None, None, None]);
    /// ```
    pub fn from_cells<S: AsRef<str>>(cells: impl IntoIterator<Item = S>) -> Self {
        let mut out = TruthKinds::default();
        let mut ids: HashMap<String, u16> = HashMap::new();
        for c in cells {
            let c = c.as_ref().trim().to_ascii_lowercase();
            if CLEAN_KINDS.contains(&c.as_str()) {
                out.per_record.push(None);
                continue;
            }
            let id = match ids.get(&c) {
                Some(&id) => id,
                None if out.names.len() < usize::from(u16::MAX) => {
                    let id = out.names.len() as u16;
                    out.names.push(c.clone());
                    ids.insert(c, id);
                    id
                }
                None => u16::MAX - 1,
            };
            out.per_record.push(Some(id));
        }
        out
    }

    /// Records that are outliers.
    ///
    /// ```
    /// # use magfix_cli::report::TruthKinds;
    /// let k = TruthKinds::from_cells(["spike", "", "burst", "inlier"]);
    /// assert_eq!(k.n_outliers(), 2);
    /// assert_eq!(TruthKinds::default().n_outliers(), 0);
    /// ```
    pub fn n_outliers(&self) -> usize {
        self.per_record.iter().filter(|k| k.is_some()).count()
    }
}

/// Truth known for a group's records (all vectors have one entry per record).
///
/// ```
/// use magfix_cli::report::{read_report_input, GroupTruth};
/// use magfix_cli::run::InputSource;
/// assert_eq!(GroupTruth::default().azi_deg, None);
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("in.csv");
/// std::fs::write(&path, "gx,gy,gz,bx,by,bz,true_azi_deg,outlier_kind\n0,0,1,1,0,1,30,spike\n")?;
/// let input = read_report_input(&InputSource::Path(path), Default::default(), None)?;
/// let t = &input.groups[0].truth;
/// assert_eq!(t.azi_deg.as_ref().map(|(_, v)| v.clone()), Some(vec![Some(30.0)]));
/// assert_eq!(t.outlier_kind.as_ref().map(|(_, k)| k.n_outliers()), Some(1));
/// assert_eq!(t.azi_noise_only_deg, None); // only a truth file has it
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroupTruth {
    /// True magnetic azimuth, degrees, and the column it came from. A value
    /// that is not a finite number counts as none (as a truth file's cell
    /// that is not one does).
    pub azi_deg: Option<(String, Vec<Option<f64>>)>,
    /// True outlier kinds, and the column they came from.
    pub outlier_kind: Option<(String, TruthKinds)>,
    /// The azimuth from the same noisy readings without interference or
    /// outliers (`azi_noise_only_deg` of `magfix simulate --truth`): the
    /// floor a perfect correction reaches. Not finite: none, as above.
    pub azi_noise_only_deg: Option<(String, Vec<Option<f64>>)>,
}

/// One correction group: its records in input order, station labels and
/// truth.
///
/// ```
/// let g = magfix_cli::report::GroupData::new("A", Vec::new());
/// assert!(g.stations.is_empty() && g.truth.azi_deg.is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GroupData {
    /// Group label.
    pub label: String,
    /// Records, in input order.
    pub records: Vec<SurveyRecord>,
    /// Station labels by station id.
    pub stations: Vec<String>,
    /// Truth columns.
    pub truth: GroupTruth,
    /// What the report says about this group before any method's
    /// warnings: why `--split-runs` left it unsplit, a truth shorter than
    /// its records (see [`split_runs`](crate::report::split_runs)).
    pub notes: Vec<String>,
}

impl GroupData {
    /// A group without stations or truth.
    ///
    /// ```
    /// use magfix::core::{Sample, SurveyRecord, Vector3};
    /// use magfix_cli::report::GroupData;
    /// let rec = SurveyRecord {
    ///     row: 0,
    ///     station: None,
    ///     md: Some(100.0),
    ///     sample: Sample::new(Vector3::new(0.0, 0.0, 1.0), Vector3::new(20_000.0, 0.0, 40_000.0)),
    /// };
    /// let g = GroupData::new(String::from("well-1"), vec![rec]);
    /// assert_eq!(g.label, "well-1");
    /// assert_eq!(g.records.len(), 1);
    /// assert!(g.truth.outlier_kind.is_none());
    /// ```
    pub fn new(label: impl Into<String>, records: Vec<SurveyRecord>) -> Self {
        Self {
            label: label.into(),
            records,
            stations: Vec::new(),
            truth: GroupTruth::default(),
            notes: Vec::new(),
        }
    }
}

/// Default cap on the points of one scatter layer (the clean samples of the
/// (Bx, By) figures). Screened-out samples are kept in addition, up to
/// [`DEFAULT_MAX_POINTS`] / 2.
///
/// ```
/// use magfix_cli::report::{ReportInput, DEFAULT_MAX_POINTS};
/// assert_eq!(DEFAULT_MAX_POINTS, 4000);
/// assert_eq!(ReportInput::new("x.csv", Vec::new()).max_points, DEFAULT_MAX_POINTS);
/// ```
pub const DEFAULT_MAX_POINTS: usize = 4000;

/// Default number of groups drawn in full (tables and six figures), in file
/// order; the others get one row of the summary table. Bounds the report's
/// size and memory: 30,000 one-row groups gave a 1.8 GB page when every
/// group was drawn.
///
/// ```
/// use magfix_cli::report::{ReportInput, DEFAULT_FIGURE_GROUPS};
/// assert_eq!(DEFAULT_FIGURE_GROUPS, 50);
/// assert_eq!(ReportInput::new("x.csv", Vec::new()).figure_groups, DEFAULT_FIGURE_GROUPS);
/// ```
pub const DEFAULT_FIGURE_GROUPS: usize = 50;

/// Default number of groups listed in the summary table; the groups after
/// them are counted in one closing row (samples, refusals, warnings).
///
/// ```
/// use magfix_cli::report::{ReportInput, DEFAULT_TABLE_GROUPS};
/// assert_eq!(DEFAULT_TABLE_GROUPS, 10_000);
/// assert_eq!(ReportInput::new("x.csv", Vec::new()).max_table_groups, DEFAULT_TABLE_GROUPS);
/// ```
pub const DEFAULT_TABLE_GROUPS: usize = 10_000;

/// Default number of standard deviations of the ellipses of uncertainty
/// drawn along a well's trajectory (`--sigma`).
///
/// ```
/// use magfix_cli::report::{ReportInput, DEFAULT_SIGMA};
/// assert_eq!(DEFAULT_SIGMA, 2.0);
/// assert_eq!(ReportInput::new("x.csv", Vec::new()).sigma, DEFAULT_SIGMA);
/// ```
pub const DEFAULT_SIGMA: f64 = 2.0;

/// How figure 5 and 6 place the stations along the x axis.
///
/// ```
/// use magfix_cli::report::XAxis;
/// assert_eq!("toolface".parse::<XAxis>(), Ok(XAxis::Toolface));
/// assert_eq!(XAxis::default(), XAxis::Auto);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum XAxis {
    /// Toolface for a rotation test (few inclinations, many toolfaces),
    /// measured depth (or row order) for a well.
    #[default]
    Auto,
    /// Gravity toolface.
    Toolface,
    /// Measured depth (`md` column; row order where it is missing).
    Md,
    /// Order of the rows in the file.
    Row,
}

impl std::str::FromStr for XAxis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(XAxis::Auto),
            "toolface" | "gtf" => Ok(XAxis::Toolface),
            "md" | "depth" => Ok(XAxis::Md),
            "row" => Ok(XAxis::Row),
            other => Err(format!(
                "unknown x axis '{other}' (expected auto, toolface, md or row)"
            )),
        }
    }
}

/// Everything [`render_report`](super::render_report) needs: the groups and the options of the run.
///
/// ```
/// use magfix_cli::report::ReportInput;
/// let input = ReportInput::new("survey.csv", Vec::new());
/// assert_eq!(input.options.method, magfix::Method::Auto);
/// assert_eq!(input.compare, vec![magfix::Method::Paper, magfix::Method::Auto]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ReportInput {
    /// Name of the input shown in the report (file name or "standard input").
    pub source_name: String,
    /// The groups, in file order.
    pub groups: Vec<GroupData>,
    /// Options of the requested run (its method is the report's main method).
    pub options: CorrectOptions,
    /// Methods run in addition to the requested one and `none` (duplicates
    /// are ignored).
    pub compare: Vec<Method>,
    /// The x axis of figures 5 and 6.
    pub x_axis: XAxis,
    /// Cap on the points of one scatter layer (at least 100 is used).
    pub max_points: usize,
    /// Groups drawn in full, in file order ([`DEFAULT_FIGURE_GROUPS`]); the
    /// others are run with the requested method and `none` only and get a
    /// row of the summary table. The report says so.
    pub figure_groups: usize,
    /// Groups listed in the summary table ([`DEFAULT_TABLE_GROUPS`], at
    /// least `figure_groups` are); the rest are counted in one row.
    pub max_table_groups: usize,
    /// Where the reference came from, for the report's header (e.g.
    /// "--field-nt/--dip-deg" or "WMM2025 at 60°N 5°E, 2025-06-01").
    pub reference_note: String,
    /// The truth file joined to the input, when one was.
    pub truth_source: Option<String>,
    /// Standard deviations of a well's trajectory ellipses
    /// ([`DEFAULT_SIGMA`]).
    pub sigma: f64,
    /// Where the records are in the file, for the errors about one
    /// ([`read_report_input`] sets it; `None` for records a caller built,
    /// whose errors name the data row).
    pub places: Option<std::sync::Arc<SourcePlaces>>,
}

impl ReportInput {
    /// An error about one record named by its line and column, as `magfix
    /// correct`'s are, when the places are known ([`ReportError::Record`]);
    /// any other error as it is.
    pub(crate) fn locate(&self, e: ReportError) -> ReportError {
        match (e, &self.places) {
            (ReportError::Pipeline(error), Some(p)) if error.row().is_some() => {
                ReportError::Record(Box::new(crate::run::RunError::Pipeline {
                    line: error.row().and_then(|r| p.line_of_row(r)),
                    column: error.column().and_then(|c| p.sensor_column(c)),
                    hint: crate::run::hint(&error, self.options.reference.is_some()),
                    error,
                }))
            }
            (e, _) => e,
        }
    }
}

/// Where a survey's records are in its file: the line of each data row and
/// the names of the sensor columns, so that an error about a record names
/// the line and column as `magfix correct`'s do.
///
/// ```
/// use magfix_cli::run::InputSource;
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("in.csv");
/// std::fs::write(&path, "id,gx,gy,gz,bx,by,bz\n1,0,0,1,2e4,0,4e4\n\n2,0,0,1,2e4,0,4e4\n")?;
/// let input = magfix_cli::report::read_report_input(&InputSource::Path(path), Default::default(), None)?;
/// let p = input.places.unwrap();
/// assert_eq!((p.line_of_row(1), p.line_of_row(2)), (Some(4), None));
/// assert_eq!(p.sensor_column(magfix::core::Column::Bx), Some(("bx".to_string(), 5)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SourcePlaces {
    /// The file's 0-based data row index of the first record.
    pub first_row: usize,
    /// The line (editor numbering, header = 1) of each data row from
    /// `first_row` on.
    pub lines: Vec<u64>,
    /// The header's column names.
    pub names: Vec<String>,
    /// The fields (0-based) of `gx, gy, gz, bx, by, bz`.
    pub required: [usize; 6],
}

impl SourcePlaces {
    /// The line of the file's data row `row` (0-based), when it is known.
    ///
    /// ```
    /// let p = magfix_cli::report::SourcePlaces { first_row: 0, lines: vec![2, 4], ..Default::default() };
    /// assert_eq!(p.line_of_row(1), Some(4));
    /// ```
    pub fn line_of_row(&self, row: usize) -> Option<u64> {
        self.lines.get(row.checked_sub(self.first_row)?).copied()
    }

    /// A sensor column's name and 1-based field number.
    ///
    /// ```
    /// let p = magfix_cli::report::SourcePlaces { names: vec!["GX".into()], required: [0; 6], ..Default::default() };
    /// assert_eq!(p.sensor_column(magfix::core::Column::Gx), Some(("GX".to_string(), 1)));
    /// ```
    pub fn sensor_column(&self, c: magfix::core::Column) -> Option<(String, usize)> {
        let i = *self.required.get(c.index())?;
        Some((self.names.get(i)?.clone(), i + 1))
    }
}

impl ReportInput {
    /// An input with the default options: method `auto`, compared with
    /// `paper` and `auto`, x axis chosen per group, [`DEFAULT_MAX_POINTS`].
    ///
    /// ```
    /// use magfix_cli::report::{ReportInput, XAxis, DEFAULT_MAX_POINTS};
    /// let input = ReportInput::new("survey.csv", Vec::new());
    /// assert_eq!(input.source_name, "survey.csv");
    /// assert_eq!(input.x_axis, XAxis::Auto);
    /// assert_eq!(input.max_points, DEFAULT_MAX_POINTS);
    /// assert!(input.groups.is_empty() && input.truth_source.is_none());
    /// ```
    pub fn new(source_name: impl Into<String>, groups: Vec<GroupData>) -> Self {
        Self {
            source_name: source_name.into(),
            groups,
            options: CorrectOptions::default(),
            compare: vec![Method::Paper, Method::Auto],
            x_axis: XAxis::Auto,
            max_points: DEFAULT_MAX_POINTS,
            figure_groups: DEFAULT_FIGURE_GROUPS,
            max_table_groups: DEFAULT_TABLE_GROUPS,
            reference_note: String::new(),
            truth_source: None,
            sigma: DEFAULT_SIGMA,
            places: None,
        }
    }

    /// The methods run, in the order the report lists them: `none` (the raw
    /// data), the requested method, then the compared ones.
    ///
    /// ```
    /// use magfix::Method;
    /// let mut input = magfix_cli::report::ReportInput::new("x", Vec::new());
    /// input.options.method = Method::Msa;
    /// assert_eq!(input.methods(), vec![Method::None, Method::Msa, Method::Paper, Method::Auto]);
    /// ```
    pub fn methods(&self) -> Vec<Method> {
        let mut out = vec![Method::None];
        for m in std::iter::once(self.options.method).chain(self.compare.iter().copied()) {
            if !out.contains(&m) {
                out.push(m);
            }
        }
        out
    }

    /// The methods run on a group that is not drawn in full (see
    /// [`ReportInput::figure_groups`]): `none` and the requested method.
    ///
    /// ```
    /// use magfix::Method;
    /// let mut input = magfix_cli::report::ReportInput::new("x", Vec::new());
    /// input.options.method = Method::Paper;
    /// assert_eq!(input.table_methods(), vec![Method::None, Method::Paper]);
    /// ```
    pub fn table_methods(&self) -> Vec<Method> {
        let mut out = vec![Method::None];
        if self.options.method != Method::None {
            out.push(self.options.method);
        }
        out
    }

    /// Method runs the report makes (for a progress bar).
    ///
    /// ```
    /// use magfix_cli::report::{GroupData, ReportInput};
    /// let groups = (0..3).map(|i| GroupData::new(i.to_string(), Vec::new())).collect();
    /// let mut input = ReportInput::new("x", groups);
    /// input.figure_groups = 1;
    /// // none, auto and paper in full; none and auto for the other two.
    /// assert_eq!(input.method_runs(), 3 + 2 * 2);
    /// ```
    pub fn method_runs(&self) -> usize {
        let full = self.figure_groups.min(self.groups.len());
        full * self.methods().len()
            + (self.groups.len() - full) * self.table_methods().len()
            + usize::from(self.options.shared_interference)
    }
}

/// Splits one raw CSV row into fields with a reusable `csv_core` reader.
struct RowSplitter {
    core: csv_core::Reader,
    out: Vec<u8>,
    ends: Vec<usize>,
    n: usize,
}

impl RowSplitter {
    fn new(delimiter: u8) -> Self {
        Self {
            core: csv_core::ReaderBuilder::new().delimiter(delimiter).build(),
            out: vec![0; 1024],
            ends: vec![0; 64],
            n: 0,
        }
    }

    fn split(&mut self, raw: &[u8]) {
        self.core.reset();
        let (mut input, mut no, mut ne) = (raw, 0usize, 0usize);
        loop {
            let (res, nin, o, e) =
                self.core
                    .read_record(input, &mut self.out[no..], &mut self.ends[ne..]);
            input = &input[nin..];
            no += o;
            ne += e;
            match res {
                csv_core::ReadRecordResult::InputEmpty => {}
                csv_core::ReadRecordResult::OutputFull => {
                    let n = self.out.len() * 2;
                    self.out.resize(n, 0);
                }
                csv_core::ReadRecordResult::OutputEndsFull => {
                    let n = self.ends.len() * 2;
                    self.ends.resize(n, 0);
                }
                csv_core::ReadRecordResult::Record | csv_core::ReadRecordResult::End => break,
            }
        }
        self.n = ne;
    }

    fn field(&self, i: usize) -> &str {
        if i >= self.n {
            return "";
        }
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        std::str::from_utf8(&self.out[start..self.ends[i]])
            .unwrap_or("")
            .trim()
    }
}

/// Truth columns for every data row of a file (indexed by data row).
#[derive(Debug, Default)]
struct FileTruth {
    azi: Option<(String, Vec<Option<f64>>)>,
    kind: Option<(String, Vec<String>)>,
    floor: Option<(String, Vec<Option<f64>>)>,
    /// The `group` column of a truth file, to check the join.
    groups: Option<Vec<String>>,
}

fn find_any(names: &[String], wanted: &[&str]) -> Option<(usize, String)> {
    wanted.iter().find_map(|w| {
        names
            .iter()
            .position(|n| n.trim().eq_ignore_ascii_case(w))
            .map(|i| (i, names[i].trim().to_string()))
    })
}

fn parse_angle(s: &str) -> Option<f64> {
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Truth columns of the survey itself, read from the raw rows.
fn truth_from_batch(header: &Header, batch: &Batch, delimiter: u8) -> FileTruth {
    let azi_col = find_any(&header.names, &AZI_TRUTH_COLUMNS);
    let kind_col = find_any(&header.names, &OUTLIER_KIND_COLUMNS);
    if azi_col.is_none() && kind_col.is_none() {
        return FileTruth::default();
    }
    let mut sp = RowSplitter::new(delimiter);
    let mut azi = azi_col.as_ref().map(|_| Vec::with_capacity(batch.len()));
    let mut kind = kind_col.as_ref().map(|_| Vec::with_capacity(batch.len()));
    for i in 0..batch.len() {
        sp.split(batch.raw_row(i));
        if let (Some(v), Some((c, _))) = (azi.as_mut(), &azi_col) {
            v.push(parse_angle(sp.field(*c)));
        }
        if let (Some(v), Some((c, _))) = (kind.as_mut(), &kind_col) {
            v.push(sp.field(*c).to_string());
        }
    }
    FileTruth {
        azi: azi_col.map(|(_, n)| n).zip(azi),
        kind: kind_col.map(|(_, n)| n).zip(kind),
        floor: None,
        groups: None,
    }
}

/// Reads a truth CSV (header row; the columns of [`AZI_TRUTH_COLUMNS`] and
/// [`OUTLIER_KIND_COLUMNS`]) that must have `n_rows` data rows.
fn truth_from_file(
    path: &std::path::Path,
    n_rows: usize,
    delimiter: u8,
) -> Result<FileTruth, ReportError> {
    let name = path.display().to_string();
    let err = |why: String| ReportError::Truth {
        name: name.clone(),
        why,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .flexible(false)
        .from_path(path)
        .map_err(|e| err(e.to_string()))?;
    let names: Vec<String> = rdr
        .headers()
        .map_err(|e| err(e.to_string()))?
        .iter()
        .map(|h| h.trim_start_matches('\u{feff}').to_string())
        .collect();
    let azi_col = find_any(&names, &TRUTH_FILE_AZI_COLUMNS);
    let kind_col = find_any(&names, &TRUTH_FILE_KIND_COLUMNS);
    if azi_col.is_none() && kind_col.is_none() {
        return Err(err(format!(
            "none of the truth columns ({} or {}) is in its header: {}",
            TRUTH_FILE_AZI_COLUMNS.join(", "),
            TRUTH_FILE_KIND_COLUMNS.join(", "),
            names.join(", ")
        )));
    }
    let group_col = find_any(&names, &["group"]).map(|(i, _)| i);
    let floor_col = find_any(&names, &[NOISE_FLOOR_COLUMN]);
    let mut floor = floor_col.as_ref().map(|_| Vec::with_capacity(n_rows));
    let mut azi = azi_col.as_ref().map(|_| Vec::with_capacity(n_rows));
    let mut kind = kind_col.as_ref().map(|_| Vec::with_capacity(n_rows));
    let mut rec = csv::StringRecord::new();
    let mut count = 0usize;
    let mut groups = group_col.map(|_| Vec::with_capacity(n_rows));
    while rdr.read_record(&mut rec).map_err(|e| err(e.to_string()))? {
        count += 1;
        if let (Some(v), Some(c)) = (groups.as_mut(), group_col) {
            v.push(rec.get(c).unwrap_or("").trim().to_string());
        }
        if let (Some(v), Some((c, col))) = (azi.as_mut(), &azi_col) {
            let cell = rec.get(*c).unwrap_or("").trim();
            let a = parse_angle(cell);
            if a.is_none() && !cell.is_empty() {
                return Err(err(format!(
                    "data row {count}, column '{col}': '{cell}' is not a number"
                )));
            }
            v.push(a);
        }
        if let (Some(v), Some((c, _))) = (kind.as_mut(), &kind_col) {
            v.push(rec.get(*c).unwrap_or("").trim().to_string());
        }
        if let (Some(v), Some((c, _))) = (floor.as_mut(), &floor_col) {
            v.push(parse_angle(rec.get(*c).unwrap_or("").trim()));
        }
    }
    if count != n_rows {
        return Err(err(format!(
            "it has {count} data rows but the survey has {n_rows}; the files are joined row by row"
        )));
    }
    Ok(FileTruth {
        azi: azi_col.map(|(_, n)| n).zip(azi),
        kind: kind_col.map(|(_, n)| n).zip(kind),
        floor: floor_col.map(|(_, n)| n).zip(floor),
        groups,
    })
}

/// Reads the survey (groups, stations, truth columns) and joins the truth
/// file, row by row, into a [`ReportInput`] with default options (the
/// caller sets them). The read is whole-file (groups may be interleaved).
///
/// ```
/// use magfix_cli::report::{read_report_input, ReportError};
/// use magfix_cli::run::InputSource;
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("in.csv");
/// std::fs::write(
///     &path,
///     "group,station,gx,gy,gz,bx,by,bz\nA,s1,0,0,1,1,0,1\nB,s1,0,0,1,1,0,1\nA,s2,0,0,1,1,0,1\n",
/// )?;
/// let input = read_report_input(&InputSource::Path(path.clone()), Default::default(), None)?;
/// assert_eq!(input.source_name, path.display().to_string());
/// assert_eq!(input.groups.iter().map(|g| g.label.as_str()).collect::<Vec<_>>(), ["A", "B"]);
/// assert_eq!(input.groups[0].stations, ["s1", "s2"]);
/// // A truth file is joined row by row: its row count must match.
/// let truth = dir.path().join("truth.csv");
/// std::fs::write(&truth, "azi_deg\n1\n2\n")?;
/// let err = read_report_input(&InputSource::Path(path), Default::default(), Some(&truth));
/// assert!(matches!(err, Err(ReportError::Truth { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_report_input(
    source: &InputSource,
    read: ReadOptions,
    truth_file: Option<&std::path::Path>,
) -> Result<ReportInput, ReportError> {
    let name = source.name();
    let delimiter = read.delimiter;
    let by_group_column = read
        .group_by
        .as_deref()
        .is_none_or(|c| c.trim().eq_ignore_ascii_case("group"));
    let src = source.open().map_err(|e| ReportError::Input {
        name: name.clone(),
        source: e.into(),
    })?;
    let survey = read_survey(src, read).map_err(|e| ReportError::Input {
        name: name.clone(),
        source: e,
    })?;
    let mut truth = truth_from_batch(&survey.header, &survey.batch, delimiter);
    let mut truth_source = None;
    if let Some(p) = truth_file {
        let t = truth_from_file(p, survey.batch.len(), delimiter)?;
        // Joined row by row: where both files name the group, they must agree.
        if let (Some(tg), true, Some(_)) = (&t.groups, by_group_column, survey.header.columns.group)
        {
            for i in 0..survey.batch.len() {
                let (gi, _) = survey.batch.row_group(i);
                let label = &survey.batch.groups[gi].label;
                if tg.get(i).is_some_and(|t| t != label) {
                    return Err(ReportError::Truth {
                        name: p.display().to_string(),
                        why: format!(
                            "data row {} has group '{}' but the survey's row {} (line {}) has group '{label}'; the files are joined row by row",
                            i + 1,
                            tg[i],
                            i + 1,
                            survey.batch.line(i)
                        ),
                    });
                }
            }
        }
        if t.azi.is_some() {
            truth.azi = t.azi;
        }
        if t.kind.is_some() {
            truth.kind = t.kind;
        }
        truth.floor = t.floor;
        truth_source = Some(p.display().to_string());
    }
    let first = survey.batch.first_row;
    let places = SourcePlaces {
        first_row: first,
        lines: (0..survey.batch.len())
            .map(|i| survey.batch.line(i))
            .collect(),
        names: survey.header.names.clone(),
        required: survey.header.columns.required,
    };
    let groups = survey
        .batch
        .groups
        .into_iter()
        .map(|g| {
            let idx = |r: &SurveyRecord| r.row.checked_sub(first).unwrap_or(usize::MAX);
            let angles = |col: &Option<(String, Vec<Option<f64>>)>| {
                col.as_ref().map(|(c, v)| {
                    let vals = g
                        .records
                        .iter()
                        .map(|r| v.get(idx(r)).copied().flatten())
                        .collect();
                    (c.clone(), vals)
                })
            };
            let azi = angles(&truth.azi);
            let floor = angles(&truth.floor);
            let kind = truth.kind.as_ref().map(|(c, v)| {
                let cells = g
                    .records
                    .iter()
                    .map(|r| v.get(idx(r)).map(String::as_str).unwrap_or(""));
                (c.clone(), TruthKinds::from_cells(cells))
            });
            GroupData {
                label: g.label,
                records: g.records,
                stations: g.stations,
                truth: GroupTruth {
                    azi_deg: azi,
                    outlier_kind: kind,
                    azi_noise_only_deg: floor,
                },
                notes: Vec::new(),
            }
        })
        .collect();
    let mut input = ReportInput::new(name, groups);
    input.truth_source = truth_source;
    input.places = Some(std::sync::Arc::new(places));
    Ok(input)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An error about one record names its line (and column) when the file
    /// is known, as `correct`'s do; the data row otherwise.
    #[test]
    fn an_error_about_a_record_names_its_line() {
        let e = || {
            ReportError::Pipeline(magfix::PipelineError::BadRecord {
                group: "g".into(),
                row: 1,
                source: magfix_core::CoreError::ZeroGravity,
            })
        };
        let mut input = ReportInput::new("x.csv", Vec::new());
        assert!(matches!(input.locate(e()), ReportError::Pipeline(_)));
        assert!(e().to_string().contains("data row 1"));
        input.places = Some(std::sync::Arc::new(SourcePlaces {
            first_row: 0,
            lines: vec![2, 5],
            ..Default::default()
        }));
        let located = input.locate(e());
        assert!(matches!(located, ReportError::Record(_)));
        assert_eq!(
            located.to_string(),
            "line 5 (group 'g'): gravity vector has zero length"
        );
    }

    #[test]
    fn splitter_handles_quotes_and_missing_fields() {
        let mut sp = RowSplitter::new(b',');
        sp.split(b"a,\"b, c\",  7.5 ,");
        assert_eq!(sp.field(1), "b, c");
        assert_eq!(sp.field(2), "7.5");
        assert_eq!(sp.field(3), "");
        assert_eq!(sp.field(9), "");
        sp.split(b"x");
        assert_eq!(sp.field(0), "x");
        assert_eq!(sp.field(1), "");
    }

    #[test]
    fn truth_columns_from_the_survey() {
        let csv = "gx,gy,gz,bx,by,bz,True_Azi_Deg,outlier_kind\n\
                   0,0,1,1,1,1,12.5,\n0,0,1,1,1,1,,spike\n";
        let s = read_survey(csv.as_bytes(), ReadOptions::default()).unwrap();
        let t = truth_from_batch(&s.header, &s.batch, b',');
        assert_eq!(
            t.azi,
            Some(("True_Azi_Deg".to_string(), vec![Some(12.5), None]))
        );
        assert_eq!(t.kind.unwrap().1, vec!["".to_string(), "spike".to_string()]);
    }

    #[test]
    fn truth_file_row_count_must_match() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, "true_azi_deg\n1\n2\n").unwrap();
        assert!(truth_from_file(&p, 2, b',').is_ok());
        let e = truth_from_file(&p, 3, b',').unwrap_err().to_string();
        assert!(e.contains("2 data rows") && e.contains("3"), "{e}");
        std::fs::write(&p, "foo\n1\n").unwrap();
        assert!(
            truth_from_file(&p, 1, b',')
                .unwrap_err()
                .to_string()
                .contains("none of the truth columns")
        );
        std::fs::write(&p, "kind,azi_deg\nspike,1\n").unwrap();
        let t = truth_from_file(&p, 1, b',').unwrap();
        assert_eq!(t.azi.unwrap().0, "azi_deg");
        assert_eq!(t.kind.unwrap().1, vec!["spike".to_string()]);
        std::fs::write(&p, "true_azi_deg\nabc\n").unwrap();
        assert!(
            truth_from_file(&p, 1, b',')
                .unwrap_err()
                .to_string()
                .contains("not a number")
        );
    }
}
