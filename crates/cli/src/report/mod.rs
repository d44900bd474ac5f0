//! `magfix report`: one self-contained HTML file (inline SVG, no script, no
//! network) showing, for every correction group, what each stage of the
//! pipeline did and how the methods compare.
//!
//! Per group the report holds a summary table (parameters ± σ, counts,
//! warnings), a method comparison, and six figures:
//!
//! 1. the DBSCAN k-distance curve with the chosen eps;
//! 2. the raw (Bx, By) samples with the screened-out samples highlighted by
//!    kind (and the truth kinds when the input carries an `outlier_kind`
//!    column);
//! 3. the radial correction: raw samples with the fitted ellipse, and the
//!    corrected (Bx, By);
//! 4. the variance curve V(ΔBz) with its minimum and ±σ;
//! 5. azimuth against toolface (a rotation test) or measured depth (a well),
//!    raw, corrected by every method that ran, and the truth when known;
//! 6. B-total and dip against the reference and its tolerance band;
//! 7. for a well (not a rotation test): the trajectory, plan view and
//!    vertical section of the raw and the corrected survey (positions by
//!    `magfix::survey`);
//! 8. for a well: the per-station MSA residuals of B-total and dip before
//!    and after, the stations the solve excluded marked.
//!
//! Every number comes from [`magfix::correct_group`] (the report runs the
//! requested method, `none`, and by default also `paper` and `auto`); a
//! method that refuses a group is listed with its reason. Point clouds are
//! decimated deterministically so that a million-row input gives a report of
//! a few megabytes; each caption says how many points were drawn. However
//! many groups there are, the report stays bounded: the first
//! [`ReportInput::figure_groups`] are drawn in full, the others get a row of
//! the summary table (the first [`ReportInput::max_table_groups`]) or are
//! counted, and the header says so. Axis ranges are finite and within
//! ±1e300; where the data reach beyond, the caption says so.
//!
//! The pure entry point is [`render_report`]; [`run_report`] adds reading
//! the files, progress on a terminal and the atomic write.
//!
//! ```
//! use magfix::core::{forward, Reference, TrueAttitude};
//! use magfix_cli::report::{render_report, GroupData, ReportInput};
//! let reference = Reference::new(50_000.0, 60.0)?;
//! let records = (0..36)
//!     .map(|i| magfix::core::SurveyRecord {
//!         row: i,
//!         station: None,
//!         md: None,
//!         sample: forward(&TrueAttitude { inc_deg: 30.0, azi_deg: 45.0, gtf_deg: 10.0 * i as f64 }, &reference, 1.0),
//!     })
//!     .collect();
//! let mut input = ReportInput::new("example <1>.csv", vec![GroupData::new("rot", records)]);
//! input.options.reference = Some(reference);
//! let html = render_report(&input)?;
//! assert!(html.starts_with("<!DOCTYPE html>"));
//! assert!(html.contains("example &lt;1&gt;.csv"));
//! assert!(html.contains("<svg"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod data;
mod extract;
mod html;
mod svg;
mod track;

pub use data::{
    AZI_TRUTH_COLUMNS, GroupData, GroupTruth, NOISE_FLOOR_COLUMN, OUTLIER_KIND_COLUMNS,
    TRUTH_FILE_AZI_COLUMNS, TRUTH_FILE_KIND_COLUMNS, TruthKinds, read_report_input,
};
pub use html::escape;

use crate::input::{InputError, ReadOptions};
use crate::run::InputSource;
use magfix::{CorrectOptions, Method, PipelineError};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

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

/// Default number of standard deviations of the horizontal ellipses of
/// uncertainty drawn along a well's plan view (`--sigma`).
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

/// Everything [`render_report`] needs: the groups and the options of the run.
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
        full * self.methods().len() + (self.groups.len() - full) * self.table_methods().len()
    }
}

/// Errors of building a report.
///
/// ```
/// use magfix_cli::input::InputError;
/// use magfix_cli::report::{read_report_input, ReportError};
/// use magfix_cli::run::InputSource;
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("in.csv");
/// std::fs::write(&path, "gx,gy,gz,bx,by\n")?;
/// let err = read_report_input(&InputSource::Path(path.clone()), Default::default(), None).unwrap_err();
/// assert!(matches!(err, ReportError::Input { source: InputError::MissingColumn { .. }, .. }));
/// // The message names the file; the cause is the source, said once.
/// assert_eq!(err.to_string(), path.display().to_string());
/// let cause = std::error::Error::source(&err).map(|c| c.to_string()).unwrap_or_default();
/// assert!(cause.contains("no column 'bz'"), "{cause}");
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Reading or parsing the survey. Displays the file name; what went
    /// wrong is the [`source`](std::error::Error::source) (an error
    /// reporter such as anyhow's `{:#}` prints "name: what").
    #[error("{name}")]
    Input {
        /// File name.
        name: String,
        /// What went wrong.
        source: InputError,
    },
    /// Reading the truth file, or joining it to the survey.
    #[error("truth file {name}: {why}")]
    Truth {
        /// File name.
        name: String,
        /// What went wrong.
        why: String,
    },
    /// A group cannot be shown at all: even the uncorrected attitude (`none`)
    /// failed (a bad record, an unknown G unit). The message names the group
    /// and the data row.
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// The pipeline returned a different number of rows than records (a
    /// broken contract of [`magfix::correct_group`]).
    #[error(
        "internal error: group '{group}' has {records} records but the correction returned {rows} rows"
    )]
    RowCount {
        /// Group label.
        group: String,
        /// Records in.
        records: usize,
        /// Rows out.
        rows: usize,
    },
    /// Drawing a figure failed (a plotters error).
    #[error("cannot draw figure '{figure}': {why}")]
    Plot {
        /// Figure name.
        figure: String,
        /// The backend's message.
        why: String,
    },
    /// Writing the report.
    #[error("cannot write the report")]
    Write(#[source] std::io::Error),
}

/// The options of `magfix report` that are its own. The subcommand
/// flattens them next to the shared input, method and reference options of
/// the other commands; those arrive in [`run_report`] as a [`ReadOptions`]
/// and a resolved [`CorrectOptions`].
///
/// ```
/// use clap::Parser;
/// #[derive(Parser)]
/// struct Cli {
///     #[command(flatten)]
///     args: magfix_cli::report::ReportArgs,
/// }
/// let cli = Cli::parse_from(["magfix", "-o", "r.html", "--compare", "paper,msa", "--x-axis", "md"]);
/// assert_eq!(cli.args.output.as_deref(), Some(std::path::Path::new("r.html")));
/// assert_eq!(cli.args.compare, vec![magfix::Method::Paper, magfix::Method::Msa]);
/// assert_eq!(cli.args.x_axis, magfix_cli::report::XAxis::Md);
/// let cli = Cli::parse_from(["magfix"]);
/// assert_eq!(cli.args.compare, vec![magfix::Method::Paper, magfix::Method::Auto]);
/// ```
#[derive(Debug, Clone, clap::Args)]
#[command(next_help_heading = "Report")]
pub struct ReportArgs {
    /// Output HTML file; written only when the report succeeds. Default: standard output.
    #[arg(short = 'o', long, value_name = "OUT.html")]
    pub output: Option<PathBuf>,
    /// Methods run besides the requested one and none, for comparison (comma-separated).
    #[arg(
        long,
        value_name = "M,...",
        value_delimiter = ',',
        default_value = "paper,auto"
    )]
    pub compare: Vec<Method>,
    /// Run only the requested method and none.
    #[arg(long)]
    pub no_compare: bool,
    /// Truth CSV with the same data rows as the input, joined row by row (e.g. from `magfix
    /// simulate --truth`): its true magnetic azimuths (column azi_deg or true_azi_deg) and
    /// outlier kinds (kind or outlier_kind) are drawn and compared. Without it, the columns
    /// true_azi_deg and outlier_kind of the input itself are used when present.
    #[arg(long, value_name = "TRUTH.csv")]
    pub truth: Option<PathBuf>,
    /// x axis of the azimuth and QC figures: auto (toolface for a rotation test, md or row
    /// order for a well), toolface, md or row.
    #[arg(long, value_name = "AXIS", default_value = "auto")]
    pub x_axis: XAxis,
    /// Largest number of points drawn per scatter layer (decimated evenly, deterministic).
    /// Valid: [100, 1000000].
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = crate::opts::MAX_POINTS, default_value_t = DEFAULT_MAX_POINTS)]
    pub max_points: usize,
    /// Groups drawn in full (tables and figures), in file order; the other groups are run with
    /// the requested method and none only and get one row of the summary table (the first
    /// 10,000 groups are listed, the rest counted). Keeps the report's size bounded.
    /// Valid: [0, 10000].
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = crate::opts::FIGURE_GROUPS, default_value_t = DEFAULT_FIGURE_GROUPS)]
    pub figure_groups: usize,
    /// Standard deviations of the horizontal ellipses of uncertainty drawn along a well's plan
    /// view (ISCWSA/OWSG model of the raw and the corrected survey's tool codes). Valid: (0, 10].
    #[arg(long, value_name = "K", allow_negative_numbers = true,
          value_parser = crate::opts::SIGMA, default_value_t = DEFAULT_SIGMA)]
    pub sigma: f64,
}

/// Progress of a report: one tick per method run on a group.
pub(crate) trait Progress: Sync {
    fn tick(&self, msg: &str);
}

struct NoProgress;
impl Progress for NoProgress {
    fn tick(&self, _: &str) {}
}

impl Progress for indicatif::ProgressBar {
    fn tick(&self, msg: &str) {
        self.set_message(msg.to_string());
        self.inc(1);
    }
}

/// Renders the report of `input` as one HTML document.
///
/// Runs every method of [`ReportInput::methods`] on every group with
/// [`magfix::correct_group`]; refusals are shown, not returned. Errors only
/// when a group cannot be shown at all ([`ReportError::Pipeline`]) or a
/// figure cannot be drawn.
///
/// ```
/// use magfix::core::{forward, Reference, TrueAttitude};
/// use magfix::{Method, core::SurveyRecord};
/// use magfix_cli::report::{render_report, GroupData, ReportInput};
/// let reference = Reference::new(50_000.0, 60.0)?;
/// let records = (0..8)
///     .map(|i| SurveyRecord {
///         row: i,
///         station: None,
///         md: None,
///         sample: forward(&TrueAttitude { inc_deg: 20.0, azi_deg: 90.0, gtf_deg: 45.0 * i as f64 }, &reference, 1.0),
///     })
///     .collect();
/// let mut input = ReportInput::new("rot.csv", vec![GroupData::new("rotation test", records)]);
/// // Only `none` and the requested method: quick.
/// input.options.method = Method::None;
/// input.compare.clear();
/// let html = render_report(&input)?;
/// assert!(html.contains("rotation test"));
/// assert!(html.trim_end().ends_with("</html>"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn render_report(input: &ReportInput) -> Result<String, ReportError> {
    render_with(input, &NoProgress)
}

fn render_with(input: &ReportInput, progress: &dyn Progress) -> Result<String, ReportError> {
    use rayon::prelude::*;
    let methods = input.methods();
    let table_methods = input.table_methods();
    let listed = input.max_table_groups.max(input.figure_groups);
    // Each group is rendered (section and table row) and its outcomes
    // dropped in the worker: what is kept is bounded by the figure and
    // table caps, not by the number of groups.
    let items: Vec<html::GroupItem> = input
        .groups
        .par_iter()
        .enumerate()
        .map(|(i, g)| {
            let full = i < input.figure_groups;
            let m = if full { &methods } else { &table_methods };
            let report = extract::prepare(g, input, m, progress)?;
            html::GroupItem::new(input, i, &report, full, i < listed)
        })
        .collect::<Result<_, _>>()?;
    Ok(html::page(input, &methods, &items))
}

/// `magfix report`: reads the survey (and the `--truth` file), renders the
/// report with `options` (the requested method, reference, screening and QC
/// options) and writes it atomically to `-o` (or standard output).
/// `reference_note` says where the reference came from, for the header.
/// Shows a progress bar on standard error when it is a terminal, nothing
/// otherwise.
///
/// ```
/// use magfix_cli::report::{run_report, ReportArgs};
/// use magfix_cli::run::InputSource;
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("in.csv");
/// std::fs::write(&input, "gx,gy,gz,bx,by,bz\n0,-0.5,0.8660254,20000,0,40000\n")?;
/// let out = dir.path().join("r.html");
/// let args = ReportArgs { output: Some(out.clone()), compare: Vec::new(), no_compare: true, truth: None,
///                         x_axis: Default::default(), max_points: 4000, figure_groups: 50, sigma: 2.0 };
/// let opts = magfix::CorrectOptions { method: magfix::Method::None, ..Default::default() };
/// run_report(&InputSource::Path(input), Default::default(), &args, opts, "")?;
/// assert!(std::fs::read_to_string(&out)?.contains("</html>"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run_report(
    source: &InputSource,
    read: ReadOptions,
    args: &ReportArgs,
    options: CorrectOptions,
    reference_note: &str,
) -> Result<(), ReportError> {
    let mut input = read_report_input(source, read, args.truth.as_deref())?;
    input.options = options;
    input.reference_note = reference_note.to_string();
    input.compare = if args.no_compare {
        Vec::new()
    } else {
        args.compare.clone()
    };
    input.x_axis = args.x_axis;
    input.max_points = args.max_points;
    input.figure_groups = args.figure_groups;
    input.sigma = args.sigma;
    let steps = input.method_runs() as u64;
    let html = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "report {bar:30} {pos}/{len} method runs  {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        let out = render_with(&input, &bar);
        bar.finish_and_clear();
        out?
    } else {
        render_with(&input, &NoProgress)?
    };
    // No output shows `NaN` or `inf`: refused, whatever printed it.
    if let Some(t) = crate::output::find_non_finite_text(&html) {
        return Err(ReportError::Write(std::io::Error::other(format!(
            "internal error: the report would show {t}; nothing is written (please report this input)"
        ))));
    }
    let out = args.output.as_deref().filter(|p| p.as_os_str() != "-");
    let mut sink = crate::output::Sink::create(out).map_err(ReportError::Write)?;
    sink.write_all(html.as_bytes())
        .map_err(ReportError::Write)?;
    sink.finish().map_err(ReportError::Write)?;
    Ok(())
}
