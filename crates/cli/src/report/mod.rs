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
mod error;
mod extract;
mod html;
mod svg;
mod text;
mod track;

pub use data::{
    AZI_TRUTH_COLUMNS, DEFAULT_FIGURE_GROUPS, DEFAULT_MAX_POINTS, DEFAULT_SIGMA,
    DEFAULT_TABLE_GROUPS, GroupData, GroupTruth, NOISE_FLOOR_COLUMN, OUTLIER_KIND_COLUMNS,
    ReportInput, SourcePlaces, TRUTH_FILE_AZI_COLUMNS, TRUTH_FILE_KIND_COLUMNS, TruthKinds, XAxis,
    read_report_input,
};
pub use error::ReportError;
pub use text::{escape, user_text};

use crate::input::ReadOptions;
use crate::run::InputSource;
use extract::{NoProgress, Progress};
use magfix::{CorrectOptions, Method};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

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
    render_with(input, &NoProgress).map_err(|e| input.locate(e))
}

/// With [`CorrectOptions::split_runs`]: every group the requested method
/// splits into runs (see [`magfix::GroupOutcome::runs`]) is replaced by its
/// runs, each a group of its own labelled as the correction labels it
/// (`<group>#1`, `<group>#2`, …) with its records and truth, so that every
/// figure and table of the report shows one run. A group that is not split
/// stays as it is; so does one whose correction fails or whose truth
/// columns are shorter than its records, with a note
/// ([`GroupData::notes`]) its section shows saying why. The runs are final segments of the split, so each run's
/// own correction is the one the split made.
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix_cli::report::{split_runs, GroupData, ReportInput};
/// let mut input = ReportInput::new("x", vec![GroupData::new("g", Vec::new())]);
/// input.options = CorrectOptions { method: Method::None, split_runs: true, ..Default::default() };
/// // Nothing to split: the groups are unchanged.
/// assert_eq!(split_runs(&input)?.groups, input.groups);
/// # Ok::<(), magfix_cli::report::ReportError>(())
/// ```
pub fn split_runs(input: &ReportInput) -> Result<ReportInput, ReportError> {
    use rayon::prelude::*;
    let split: Vec<Vec<GroupData>> = input
        .groups
        .par_iter()
        .map(|g| split_group(g, &input.options))
        .collect::<Result<_, _>>()?;
    Ok(ReportInput {
        groups: split.into_iter().flatten().collect(),
        ..input.clone()
    })
}

/// One group as its runs (itself when it is not split). A group the
/// method could not correct stays whole with a note saying so; so does
/// one whose truth columns are shorter than its records (which rows a
/// run's truth would be cannot be told).
fn split_group(g: &GroupData, options: &CorrectOptions) -> Result<Vec<GroupData>, ReportError> {
    let unsplit = |note: String| {
        let mut whole = g.clone();
        whole.notes.push(note);
        vec![whole]
    };
    let out = match magfix::correct_group(&g.label, &g.records, options) {
        Ok(out) => out,
        Err(e) => {
            return Ok(unsplit(text::with_user_label(
                format!(
                    "--split-runs: not split into runs, the {} correction failed ({e}); the group is shown whole",
                    options.method
                ),
                &g.label,
            )));
        }
    };
    if out.runs.is_empty() {
        return Ok(vec![g.clone()]);
    }
    let total: usize = out.runs.iter().map(|r| r.n_samples).sum();
    if total != g.records.len() {
        return Err(ReportError::RowCount {
            group: g.label.clone(),
            records: g.records.len(),
            rows: total,
        });
    }
    let n = g.records.len();
    let short = [
        g.truth.azi_deg.as_ref().map(|(c, v)| (c, v.len())),
        g.truth
            .outlier_kind
            .as_ref()
            .map(|(c, k)| (c, k.per_record.len())),
        g.truth
            .azi_noise_only_deg
            .as_ref()
            .map(|(c, v)| (c, v.len())),
    ]
    .into_iter()
    .flatten()
    .find(|(_, len)| *len < n);
    if let Some((col, len)) = short {
        return Ok(unsplit(format!(
            "--split-runs: not split into its {} runs, the truth column '{}' has {len} values for {n} records \
             (which values belong to which run cannot be told); the group is shown whole",
            out.runs.len(),
            user_text(col)
        )));
    }
    let mut start = 0;
    let mut parts = Vec::with_capacity(out.runs.len());
    for run in &out.runs {
        let range = start..start + run.n_samples;
        start = range.end;
        let slice_opt = |v: &Option<(String, Vec<Option<f64>>)>| {
            v.as_ref()
                .map(|(c, v)| (c.clone(), v.get(range.clone()).unwrap_or_default().to_vec()))
        };
        let truth = GroupTruth {
            azi_deg: slice_opt(&g.truth.azi_deg),
            outlier_kind: g.truth.outlier_kind.as_ref().map(|(c, k)| {
                (
                    c.clone(),
                    TruthKinds {
                        names: k.names.clone(),
                        per_record: k.per_record.get(range.clone()).unwrap_or_default().to_vec(),
                    },
                )
            }),
            azi_noise_only_deg: slice_opt(&g.truth.azi_noise_only_deg),
        };
        parts.push(GroupData {
            label: run.group.clone(),
            records: g.records[range].to_vec(),
            stations: g.stations.clone(),
            truth,
            notes: g.notes.clone(),
        });
    }
    Ok(parts)
}

fn render_with(input: &ReportInput, progress: &dyn Progress) -> Result<String, ReportError> {
    let expanded;
    let input = if input.options.split_runs {
        expanded = split_runs(input)?;
        &expanded
    } else {
        input
    };
    render_split(input, progress)
}

fn render_split(input: &ReportInput, progress: &dyn Progress) -> Result<String, ReportError> {
    use rayon::prelude::*;
    let methods = input.methods();
    let table_methods = input.table_methods();
    let listed = input.max_table_groups.max(input.figure_groups);
    // Each group is rendered (section and table row) and its outcomes
    // dropped in the worker: what is kept is bounded by the figure and
    // table caps, not by the number of groups.
    // With shared interference the default method's outcomes need every
    // group at once: they are computed first (and held, as the groups are)
    // and each group's `auto` run is taken from them.
    let shared = if input.options.shared_interference {
        let groups: Vec<(&str, &[magfix::core::SurveyRecord])> = input
            .groups
            .iter()
            .map(|g| (g.label.as_str(), g.records.as_slice()))
            .collect();
        let out = magfix::correct_groups(&groups, &input.options)?;
        progress.tick("shared interference");
        Some(out)
    } else {
        None
    };
    let items: Vec<html::GroupItem> = input
        .groups
        .par_iter()
        .enumerate()
        .map(|(i, g)| {
            let full = i < input.figure_groups;
            let m = if full { &methods } else { &table_methods };
            let pre = shared.as_ref().and_then(|s| s.get(i));
            let report = extract::prepare(g, input, m, pre, progress)?;
            html::GroupItem::new(input, i, &report, full, i < listed)
        })
        .collect::<Result<_, _>>()?;
    let page = html::page(input, &methods, &items);
    // No output shows `NaN` or `inf`: refused, whatever printed it. Only
    // the user's text is kept from this guard ([`user_text`]).
    match crate::output::find_non_finite_text(&page) {
        Some(t) => Err(ReportError::NonFiniteText(t)),
        None => Ok(page),
    }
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
    if input.options.split_runs {
        input = split_runs(&input)?;
    }
    let steps = input.method_runs() as u64;
    let html = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "report {bar:30} {pos}/{len} method runs  {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        let out = render_split(&input, &bar);
        bar.finish_and_clear();
        out
    } else {
        render_split(&input, &NoProgress)
    }
    .map_err(|e| input.locate(e))?;
    let out = args.output.as_deref().filter(|p| p.as_os_str() != "-");
    let mut sink = crate::output::Sink::create(out).map_err(ReportError::Write)?;
    sink.write_all(html.as_bytes())
        .map_err(ReportError::Write)?;
    sink.finish().map_err(ReportError::Write)?;
    Ok(())
}
