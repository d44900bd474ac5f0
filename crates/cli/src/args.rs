//! Command-line arguments (clap derive) shared by the subcommands.

use clap::{Args, Parser, Subcommand, ValueEnum};
use magfix::core::{AxisMap, BUnit, DEFAULT_MIN_INC_DEG, GUnit};
use magfix::{EpsChoice, Method, MsaTermsChoice};
use magfix_cli::opts::{self, Date, ReferenceKindChoice, parse_reference_kind};
use std::path::PathBuf;

const AFTER_HELP: &str = "\
Files: CSV with a header row; column names are case-insensitive. Required columns gx, gy, gz \
(g or m/s^2) and bx, by, bz (nT); optional station, group, md; all other columns are carried \
through unchanged. '-' reads standard input. Errors name the line as an editor shows it \
(the header is line 1) and the column.

Frames (conventions.md): tool z axis downhole, y to the high side at toolface 0; earth frame \
north-east-down. Angles are degrees; azimuths clockwise from north in [0, 360).

Option values: each numeric option states its valid range in its help ('Valid: [a, b]' \
includes both ends, '(a, b]' excludes a); negative values are given as '--opt -2.5' or \
'--opt=-2.5'.

Exit status: 0 success; 1 bad input data (named by file, line and column), a refused \
correction or an I/O error, with no output file left behind; 2 a usage error: an unknown \
option, or an option value, range or combination that is not valid (checked before any \
file is read); 3 'magfix qc --fail-on-qc' found rows failing QC.";

/// The exit status part of [`AFTER_HELP`], for the commands that read no survey.
const EXIT_HELP: &str = "\
Option values: each numeric option states its valid range in its help ('Valid: [a, b]' \
includes both ends, '(a, b]' excludes a).

Exit status: 0 success; 1 an I/O error or a refusal; 2 a usage error: an unknown option, or \
an option value, range or combination that is not valid.";

/// magfix — magnetic interference correction for MWD surveys.
#[derive(Debug, Parser)]
#[command(name = "magfix", version, about = "magfix: magnetic interference correction for MWD surveys", long_about = None, after_help = AFTER_HELP)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Correct the magnetometer readings of a survey file and add attitude and QC columns.
    ///
    /// Writes every input row, in order, with its input columns unchanged, followed by
    /// inc_deg, azi_raw_deg, azi_deg, azi_true_deg, azi_grid_deg, gtf_deg, bx_corr, by_corr,
    /// bz_corr, g_total, b_total, dip_deg, noise, cluster, qc. Each group (--group-by) is
    /// corrected on its own.
    #[command(after_help = AFTER_HELP)]
    Correct(CorrectArgs),
    /// Per-group QC table: G-total, B-total and dip checks before and after correction.
    #[command(after_help = AFTER_HELP)]
    Qc(QcArgs),
    /// Print the reference geomagnetic field (IGRF-14 or WMM2025) at a place and date.
    #[command(after_help = EXIT_HELP)]
    Reference(ReferenceCmdArgs),
    /// Generate a synthetic survey with known truth (rotation bench test or a well).
    #[command(subcommand, after_help = EXIT_HELP)]
    Simulate(SimulateCommand),
    /// Write a self-contained HTML report (inline SVG figures, no script, no network) of the
    /// correction of each group: DBSCAN parameters, screening, radial and axial corrections,
    /// azimuth and QC against the reference, comparing methods.
    #[command(after_help = AFTER_HELP)]
    Report(ReportCmdArgs),
    /// The definitive survey: position (TVD, north, east), dogleg severity and, under an
    /// ISCWSA/OWSG error model, the positional uncertainty of every station.
    ///
    /// IN is a station CSV (md, inc, azi), the output of `magfix correct` (recognised by its
    /// columns: the readings of each station are reduced to one station, and positions are
    /// computed from the corrected and from the raw azimuth), or a WITSML 1.4.1 trajectory
    /// (XML). Writes one row per station, in md order, per group.
    #[command(after_help = SURVEY_HELP)]
    Survey(SurveyArgs),
}

const SURVEY_HELP: &str = "\
Files: a station CSV with a header row (md, inc, azi in degrees; inc_deg/azi_deg accepted; \
column names case-insensitive), a `magfix correct` output, or a WITSML 1.4.1 `trajectorys` XML \
file (read when the file starts with '<'; md in m or ft, angles in rad or dega). '-' reads \
standard input. Errors name the line (the header is line 1) and the column, or the XML line, \
column and element.

Output columns: md, inc_deg, azi_deg (true azimuth), tvd, north, east, dls_deg_30m \
(dls_deg_100ft with --md-unit ft), vs (with --vs-azimuth-deg); with an error model cov_nn, \
cov_ee, cov_vv, cov_ne, cov_nv, cov_ev (length unit squared), sigma_h, sigma_l, sigma_a (1 sigma), \
ellipse_major, ellipse_minor, ellipse_azi_deg (horizontal, at --sigma), tool_code, qc; from a \
`correct` output also tvd_raw, north_raw, east_raw, shift.

Option values: each numeric option states its valid range in its help ('Valid: [a, b]' \
includes both ends, '(a, b]' excludes a).

Exit status: 0 success; 1 bad input data (named by file, line and column or XML element), a \
refusal or an I/O error, with no output file left behind; 2 a usage error: an unknown option, \
tool code or an option value, range or combination that is not valid.";

pub use magfix_cli::survey::{ReferenceQuality, ToolCodeArg, parse_tool_code};

/// `magfix survey`.
#[derive(Debug, Clone, Args)]
pub struct SurveyArgs {
    /// Survey file: station CSV, `magfix correct` output or WITSML XML; '-' for standard input.
    #[arg(value_name = "IN", required_unless_present = "list_tool_codes")]
    pub input: Option<PathBuf>,

    /// Print every built-in tool code with its long name, and exit.
    #[arg(long, exclusive = true)]
    pub list_tool_codes: bool,

    /// Output CSV; written only when the run succeeds. Default: standard output.
    #[arg(help_heading = "Output", short, long, value_name = "OUT.csv")]
    pub output: Option<PathBuf>,

    /// Write the per-group summary (stations, units, tie-on, tool code and why, the position at
    /// the last station, the bottom-hole shift, the ellipses there, flagged stations) as JSON.
    #[arg(help_heading = "Output", long, value_name = "S.json")]
    pub summary: Option<PathBuf>,

    /// Length unit of md (and of TVD, north, east, the tie-on; covariances in its square).
    /// Default: m, or the WITSML file's unit.
    #[arg(help_heading = "Input", long, value_name = "m|ft")]
    pub md_unit: Option<magfix_cli::survey::MdUnit>,

    /// Which north the input azimuths are measured from: true, grid (needs
    /// --grid-convergence-deg) or magnetic (needs a declination). Default: true, or the WITSML
    /// file's aziRef. A `magfix correct` output is magnetic.
    #[arg(help_heading = "Input", long, value_name = "REF")]
    pub azi_ref: Option<magfix_cli::survey::AziRef>,

    /// Column of the measured depth. Default: md.
    #[arg(help_heading = "Input", long, value_name = "C")]
    pub md_column: Option<String>,

    /// Column of the inclination, degrees. Default: inc or inc_deg.
    #[arg(help_heading = "Input", long, value_name = "C")]
    pub inc_column: Option<String>,

    /// Column of the azimuth, degrees. Default: azi or azi_deg.
    #[arg(help_heading = "Input", long, value_name = "C")]
    pub azi_column: Option<String>,

    /// Column whose values define the groups (wells or runs surveyed on their own). Default:
    /// the 'group' column when present.
    #[arg(help_heading = "Input", long, value_name = "C")]
    pub group_by: Option<String>,

    /// Field delimiter of a CSV input: one ASCII character, or 'tab'.
    #[arg(help_heading = "Input", long, value_name = "CHAR", default_value = ",", value_parser = parse_delimiter)]
    pub delimiter: u8,

    /// The `magfix correct --summary` JSON of the input, for --tool-code auto: which correction
    /// each group had.
    #[arg(help_heading = "Input", long, value_name = "S.json")]
    pub correct_summary: Option<PathBuf>,

    /// OWSG tool code of the error model (see --list-tool-codes), auto (the code that matches
    /// what was done: nothing -> MWD+SRGM, an axial correction -> +AX, Brooks MSA -> +MS) or
    /// none (positions only). Default: auto with a reference field, none without.
    #[arg(help_heading = "Error model", long, value_name = "CODE|auto|none", value_parser = parse_tool_code)]
    pub tool_code: Option<ToolCodeArg>,

    /// An error model of your own, in the OWSG terms CSV layout (tool_code, weighting_function,
    /// magnitude, units, propagation, ...); --tool-code picks one of its codes.
    #[arg(help_heading = "Error model", long, value_name = "FILE.csv")]
    pub error_model: Option<PathBuf>,

    /// The geomagnetic reference's quality, for --tool-code auto: srgm (a global model), ifr1,
    /// ifr2. Default: srgm.
    #[arg(help_heading = "Error model", long, value_enum, value_name = "Q")]
    pub reference_quality: Option<ReferenceQuality>,

    /// Gravity, m/s^2, for the weighting functions. Default: 9.80665. Valid: [9.7, 9.9] m/s^2.
    #[arg(help_heading = "Error model", long, value_name = "G", allow_negative_numbers = true,
          value_parser = opts::GRAVITY_MPS2)]
    pub gravity_mps2: Option<f64>,

    /// Number of standard deviations of the ellipse columns. Default: 2. Valid: (0, 10].
    #[arg(help_heading = "Error model", long, value_name = "K", allow_negative_numbers = true,
          value_parser = opts::SIGMA, default_value_t = magfix_cli::survey::DEFAULT_SIGMA)]
    pub sigma: f64,

    /// The tie-on point md,tvd,north,east in the survey's length unit. Default: 0,0,0,0 (the
    /// first station then lies below it, reached from a vertical hole at md 0). Valid: 4
    /// numbers, each [-1000000, 1000000] (survey length unit).
    #[arg(help_heading = "Trajectory", long, value_name = "MD,TVD,N,E", allow_hyphen_values = true,
          value_parser = opts::TIE_ON)]
    pub tie_on: Option<[f64; 4]>,

    /// Add the vertical section `vs` along this azimuth (true), degrees. Valid: [0, 360)
    /// degrees.
    #[arg(help_heading = "Trajectory", long, value_name = "A", allow_negative_numbers = true,
          value_parser = opts::VS_AZIMUTH_DEG)]
    pub vs_azimuth_deg: Option<f64>,

    #[command(flatten)]
    pub reference: ReferenceArgs,
}

/// Options of reading a survey file.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Input")]
pub struct InputArgs {
    /// Survey CSV file; '-' for standard input.
    #[arg(value_name = "IN.csv")]
    pub input: PathBuf,

    /// Column whose values define the correction groups (one BHA run, one rotation test).
    /// Default: the 'group' column when present, else the whole file is one group.
    #[arg(long, value_name = "COLUMN")]
    pub group_by: Option<String>,

    /// Unit of the gx, gy, gz columns: g, mps2 (m/s^2) or mg (milli-g). Default: detected
    /// per group from the median |G| (g 0.8-1.2, m/s^2 7.85-11.8, mg 800-1200).
    #[arg(long, value_name = "UNIT", value_parser = parse_g_unit)]
    pub g_unit: Option<GUnit>,

    /// Unit of the bx, by, bz columns: nt, ut (microtesla) or gauss. Readings are converted
    /// to nT: every nT figure of the output (the _corr columns, b_total, the summary) is nT.
    /// Default: detected per group from the median |B| (nT 5000-200000, uT 5-200, gauss
    /// 0.05-2: the Earth's 20000-70000 nT with a margin); a group in none is refused.
    #[arg(long, value_name = "UNIT", value_parser = parse_b_unit)]
    pub b_unit: Option<BUnit>,

    /// Tool-frame convention of the file, for G and B: for magfix's x, y, z in turn, the
    /// file's axis it is, with a sign, e.g. -y,x,z (magfix x = -file y, y = file x, z = file
    /// z). magfix's frame: z downhole, y to the high side at toolface 0, right-handed. A
    /// mirrored convention mirrors the azimuth and no QC can see it: check yours against
    /// the test vector (README). The _corr columns are in magfix's frame. Default: x,y,z.
    #[arg(long, value_name = "MAP", value_parser = parse_axes, allow_hyphen_values = true,
          conflicts_with_all = ["g_axes", "b_axes"])]
    pub axes: Option<AxisMap>,

    /// Like --axes, for the gx, gy, gz columns only.
    #[arg(long, value_name = "MAP", value_parser = parse_axes, allow_hyphen_values = true)]
    pub g_axes: Option<AxisMap>,

    /// Like --axes, for the bx, by, bz columns only.
    #[arg(long, value_name = "MAP", value_parser = parse_axes, allow_hyphen_values = true)]
    pub b_axes: Option<AxisMap>,

    /// Field delimiter: one ASCII character, or 'tab'.
    #[arg(long, value_name = "CHAR", default_value = ",", value_parser = parse_delimiter)]
    pub delimiter: u8,

    /// Worker threads (groups are corrected in parallel; the output does not depend on this).
    /// With more than one, reading and writing also run on threads of their own, overlapping
    /// the correction; with 1, everything runs in turn on one thread. Default: one per core.
    /// Valid: [1, 256].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = opts::THREADS)]
    pub threads: Option<u16>,

    /// Input bytes per streaming batch (tuning and tests). Valid: [1, 1073741824] bytes.
    #[arg(long, hide = true, value_name = "BYTES", allow_negative_numbers = true, value_parser = opts::BATCH_BYTES)]
    pub batch_bytes: Option<usize>,
}

/// The reference field: given, or from a geomagnetic model.
#[derive(Debug, Clone, Default, Args)]
#[command(
    next_help_heading = "Reference field (either --field-nt/--dip-deg, or --lat/--lon/--date)"
)]
pub struct ReferenceArgs {
    /// Total field F of the reference, nT. Valid: [1000, 100000] nT.
    #[arg(long, value_name = "F", allow_negative_numbers = true, value_parser = opts::FIELD_NT,
          requires = "dip_deg", conflicts_with_all = ["lat", "lon", "date"])]
    pub field_nt: Option<f64>,

    /// Dip (inclination of the field) D of the reference, degrees, positive down.
    /// Valid: [-90, 90] degrees.
    #[arg(long, value_name = "D", allow_negative_numbers = true, value_parser = opts::DIP_DEG,
          requires = "field_nt")]
    pub dip_deg: Option<f64>,

    /// Declination, degrees, positive east: true azimuth = magnetic + declination. With
    /// --lat/--lon/--date it replaces the model's value. Valid: [-180, 180] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::DECLINATION_DEG)]
    pub declination_deg: Option<f64>,

    /// Grid convergence, degrees: grid azimuth = true azimuth - convergence (fills
    /// azi_grid_deg). Valid: [-180, 180] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::GRID_CONVERGENCE_DEG)]
    pub grid_convergence_deg: Option<f64>,

    /// Latitude of the well, degrees north (WGS84). Valid: [-90, 90] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::LAT_DEG,
          requires_all = ["lon", "date"])]
    pub lat: Option<f64>,

    /// Longitude of the well, degrees east. Valid: [-180, 180] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::LON_DEG,
          requires_all = ["lat", "date"])]
    pub lon: Option<f64>,

    /// Survey date, YYYY-MM-DD. Valid: 1900-01-01 to 2030-01-01 (IGRF-14; WMM2025 from
    /// 2025-01-01).
    #[arg(long, value_name = "YYYY-MM-DD", value_parser = opts::DATE, requires_all = ["lat", "lon"])]
    pub date: Option<Date>,

    /// Height above the WGS84 ellipsoid, m (within ~100 m of height above sea level). Default 0.
    /// Valid: [-10000, 1000000] m.
    #[arg(long, value_name = "M", allow_negative_numbers = true, value_parser = opts::ALTITUDE_M,
          requires = "lat")]
    pub altitude_m: Option<f64>,

    /// Geomagnetic model. Default: wmm2025 for dates 2025-2029, else igrf14.
    #[arg(long, value_enum, value_name = "MODEL", requires = "lat")]
    pub model: Option<ModelArg>,
}

/// Geomagnetic models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// International Geomagnetic Reference Field, 14th generation (1900-2030).
    Igrf14,
    /// World Magnetic Model 2025 (2025-2030).
    Wmm2025,
}

/// Correction and QC options.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Correction")]
pub struct MethodArgs {
    /// Correction method: auto (magfix's best for the data), paper (DBSCAN, ellipse fit,
    /// single-axis MSA as published), msa (Brooks multi-station analysis), short-collar
    /// (single-station axial), none (attitude and QC only). Default: auto. msa and
    /// short-collar need a reference field (correct and qc refuse them without one, status 2).
    #[arg(long, value_name = "M")]
    pub method: Option<Method>,

    /// DBSCAN neighbourhood radius in the Bx-By plane, nT, or 'auto' (data-driven).
    /// Valid: 'auto' or [0.001, 100000] nT.
    #[arg(long, value_name = "E|auto", allow_negative_numbers = true, value_parser = opts::EPS_NT)]
    pub eps_nt: Option<EpsChoice>,

    /// DBSCAN minimum samples per core point. Default: from the samples per station.
    /// Valid: [1, 100000].
    #[arg(long, value_name = "K", allow_negative_numbers = true, value_parser = opts::MIN_SAMPLES)]
    pub min_samples: Option<usize>,

    /// Inclination below which (and above 180 minus which) the azimuth is undefined and
    /// left empty, degrees. Valid: [0, 90) degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::MIN_INC_DEG,
          default_value_t = DEFAULT_MIN_INC_DEG)]
    pub min_inc_deg: f64,

    /// QC tolerance on |G - 1 g|, milli-g. Valid: (0, 1000] mg.
    #[arg(long, value_name = "MG", allow_negative_numbers = true, value_parser = opts::TOL_G_MG,
          default_value_t = 2.5)]
    pub tol_g_mg: f64,

    /// QC tolerance on |B - F|, nT. Valid: (0, 100000] nT.
    #[arg(long, value_name = "NT", allow_negative_numbers = true, value_parser = opts::TOL_B_NT,
          default_value_t = 300.0)]
    pub tol_b_nt: f64,

    /// QC tolerance on |dip - D|, degrees. Valid: (0, 90] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::TOL_DIP_DEG,
          default_value_t = 0.45)]
    pub tol_dip_deg: f64,

    /// Terms Brooks MSA estimates: biases, biases+scales, or biases+scales+cross (adds the symmetric x-y cross-coupling).
    #[arg(long, value_name = "TERMS", value_parser = parse_msa_terms)]
    pub msa_terms: Option<MsaTermsChoice>,

    /// 1-sigma prior on the isotropic x-y soft-iron scale, as a fraction, used where a rotation
    /// test's attitude leaves that scale unobservable (propagated into azimuth_sigma_deg).
    /// Valid: (0, 0.5].
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true, value_parser = opts::XY_SCALE_SIGMA,
          default_value_t = magfix::DEFAULT_XY_SCALE_SIGMA)]
    pub xy_scale_sigma: f64,
    /// What the reference field is, which sets the 1σ of its own error that MSA estimates
    /// as a reference correction (OWSG magnitudes): standard-model (IGRF, WMM or a field
    /// given without further information: 88 nT, 0.14°), ifr1 (30 nT, 0.067°), ifr2
    /// (30 nT, 0.054°), or exact (no reference correction). Default: standard-model.
    #[arg(long, value_name = "KIND", value_parser = parse_reference_kind)]
    pub reference_kind: Option<ReferenceKindChoice>,

    /// 1σ of the reference total field's own error, nT (replaces the kind's).
    /// Valid: (0, 10000] nT.
    #[arg(long, value_name = "NT", allow_negative_numbers = true, value_parser = opts::REFERENCE_SIGMA_NT)]
    pub reference_sigma_nt: Option<f64>,

    /// 1σ of the reference dip's own error, degrees (replaces the kind's).
    /// Valid: (0, 10] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::REFERENCE_SIGMA_DIP_DEG)]
    pub reference_dip_sigma_deg: Option<f64>,

    /// Split a group where MSA finds a change of the axial interference (a BHA change
    /// inside one run) and correct each part as its own group, labelled GROUP#1, GROUP#2, ...
    /// in the summary (parts with a change of their own are split again).
    #[arg(long)]
    pub split_runs: bool,
    /// One tool at several bearings: fit ONE hard-iron vector and ONE x-y soft-iron block
    /// across all groups of the file (rotation tests, default method), each group keeping its
    /// own attitude, screening and QC; the summary reports the shared fit and a chi-squared
    /// test that the groups' own estimates agree with it. The file is read whole. Not with
    /// --method other than auto, nor on data that are not rotation tests (status 2).
    #[arg(long)]
    pub shared_interference: bool,
}

/// `magfix correct`.
#[derive(Debug, Clone, Args)]
pub struct CorrectArgs {
    #[command(flatten)]
    pub input: InputArgs,

    /// Output CSV; written only when the run succeeds. Default: standard output.
    #[arg(help_heading = "Output", short, long, value_name = "OUT.csv")]
    pub output: Option<PathBuf>,

    /// Write the per-group summaries (method, noise counts, reference, QC before/after,
    /// warnings) as JSON.
    #[arg(help_heading = "Output", long, value_name = "S.json")]
    pub summary: Option<PathBuf>,

    /// Leave the rows screened out as noise out of the output (default: kept and flagged).
    #[arg(help_heading = "Output", long)]
    pub drop_noise: bool,

    #[command(flatten)]
    pub method: MethodArgs,

    #[command(flatten)]
    pub reference: ReferenceArgs,
}

/// `magfix report`.
#[derive(Debug, Clone, Args)]
pub struct ReportCmdArgs {
    #[command(flatten)]
    pub input: InputArgs,

    #[command(flatten)]
    pub report: magfix_cli::report::ReportArgs,

    #[command(flatten)]
    pub method: MethodArgs,

    #[command(flatten)]
    pub reference: ReferenceArgs,
}

/// `magfix qc`.
#[derive(Debug, Clone, Args)]
pub struct QcArgs {
    #[command(flatten)]
    pub input: InputArgs,

    /// Exit with status 3 when any row fails a QC check after correction (needs a reference).
    #[arg(help_heading = "Output", long)]
    pub fail_on_qc: bool,

    /// Output format.
    #[arg(help_heading = "Output", long, value_enum, default_value_t = QcFormat::Text)]
    pub format: QcFormat,

    #[command(flatten)]
    pub method: MethodArgs,

    #[command(flatten)]
    pub reference: ReferenceArgs,
}

/// Formats of `magfix qc`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum QcFormat {
    /// A table.
    Text,
    /// The group summaries as JSON.
    Json,
}

/// `magfix reference`.
#[derive(Debug, Clone, Args)]
pub struct ReferenceCmdArgs {
    /// Latitude, degrees north (WGS84). Valid: [-90, 90] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::LAT_DEG)]
    pub lat: f64,

    /// Longitude, degrees east. Valid: [-180, 180] degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = opts::LON_DEG)]
    pub lon: f64,

    /// Date, YYYY-MM-DD. Valid: 1900-01-01 to 2030-01-01 (IGRF-14; WMM2025 from 2025-01-01).
    #[arg(long, value_name = "YYYY-MM-DD", value_parser = opts::DATE)]
    pub date: Date,

    /// Height above the WGS84 ellipsoid, m. Valid: [-10000, 1000000] m.
    #[arg(long, value_name = "M", allow_negative_numbers = true, value_parser = opts::ALTITUDE_M,
          default_value_t = 0.0)]
    pub altitude_m: f64,

    /// Geomagnetic model. Default: wmm2025 for dates 2025-2029, else igrf14.
    #[arg(long, value_enum, value_name = "MODEL")]
    pub model: Option<ModelArg>,

    /// Output format.
    #[arg(long, value_enum, default_value_t = RefFormat::Text)]
    pub format: RefFormat,
}

/// Formats of `magfix reference`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RefFormat {
    /// Aligned text.
    Text,
    /// One JSON object.
    Json,
}

/// `magfix simulate` geometries.
#[derive(Debug, Clone, Subcommand)]
pub enum SimulateCommand {
    /// A rotation bench test (the source paper's experiment): fixed inclination, one group per
    /// azimuth, the toolface swept in steps, several samples per toolface station.
    #[command(after_help = EXIT_HELP)]
    Rotation(SimRotationArgs),
    /// A well: one survey per station along a build-and-turn path, random toolface, groups
    /// are BHA runs.
    #[command(after_help = EXIT_HELP)]
    Well(SimWellArgs),
}

/// Options common to both geometries.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Output and field")]
pub struct SimCommonArgs {
    /// Readings CSV to write; default standard output.
    #[arg(short, long, value_name = "OUT.csv")]
    pub output: Option<PathBuf>,

    /// Also write the truth, row by row: true inc/azi/toolface, outlier flag and kind, and the
    /// azimuth from the same noisy readings without interference (the noise floor).
    #[arg(long, value_name = "FILE.csv")]
    pub truth: Option<PathBuf>,

    /// Also write every injected parameter as JSON.
    #[arg(long, value_name = "FILE.json")]
    pub params: Option<PathBuf>,

    /// Random seed; the same seed and options give byte-identical files.
    /// Valid: [0, 18446744073709551615].
    #[arg(long, allow_negative_numbers = true, value_parser = opts::SEED,
          default_value_t = magfix_cli::sim_spec::DEFAULT_SEED)]
    pub seed: u64,

    /// The earth's total field F, nT. Valid: [1000, 100000] nT.
    #[arg(long, value_name = "F", allow_negative_numbers = true, value_parser = opts::SIM_FIELD_NT,
          default_value_t = 50_000.0)]
    pub field_nt: f64,

    /// The earth's field dip D, degrees, positive down. Valid: [-90, 90] degrees.
    #[arg(long, value_name = "D", allow_negative_numbers = true, value_parser = opts::SIM_DIP_DEG,
          default_value_t = 65.0)]
    pub dip_deg: f64,

    /// Unit of the gx, gy, gz columns written: g or mps2.
    #[arg(long, value_name = "UNIT", value_parser = parse_g_unit, default_value = "g")]
    pub g_unit: GUnit,

    #[command(flatten)]
    pub errors: SimErrorArgs,
}

/// Injected interference, noise and outliers.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Injected errors")]
pub struct SimErrorArgs {
    /// Hard iron (tool frame) x,y,z, nT: x, y radial, z axial (drill-string magnetisation).
    /// Valid: 3 numbers, each [-100000, 100000] nT.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = opts::HARD_IRON_NT,
          default_value = "120,-80,650", conflicts_with = "hard_iron_random")]
    pub hard_iron_nt: [f64; 3],

    /// Draw the hard iron at random per group instead: radial components uniform in
    /// [-R, R] (--hard-iron-radial-max-nt), axial uniform in --hard-iron-axial-range-nt.
    #[arg(long)]
    pub hard_iron_random: bool,

    /// Largest |x|, |y| hard iron drawn with --hard-iron-random, nT. Valid: [0, 100000] nT.
    #[arg(long, value_name = "R", allow_negative_numbers = true,
          value_parser = opts::HARD_IRON_RADIAL_MAX_NT,
          default_value_t = magfix_cli::sim_spec::DEFAULT_HARD_IRON_RADIAL_MAX_NT)]
    pub hard_iron_radial_max_nt: f64,

    /// Range of the axial hard iron drawn with --hard-iron-random, nT.
    /// Valid: 2 numbers, each [-100000, 100000] nT, MIN <= MAX.
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true,
          value_parser = opts::HARD_IRON_AXIAL_RANGE_NT, default_value = "-1500,1500")]
    pub hard_iron_axial_range_nt: [f64; 2],

    /// Soft iron x-y scale factors sx,sy (1 = none): turns the Bx-By circle into an ellipse.
    /// Valid: 2 numbers, each [0.5, 2].
    #[arg(long, value_name = "SX,SY", allow_hyphen_values = true, value_parser = opts::SOFT_IRON_SCALE,
          default_value = "1.01,0.99")]
    pub soft_iron_scale: [f64; 2],

    /// Soft iron x-y cross-coupling (symmetric off-diagonal term of S), with sx*sy > C^2.
    /// Valid: [-0.5, 0.5].
    #[arg(long, value_name = "C", allow_negative_numbers = true, value_parser = opts::SOFT_IRON_CROSS,
          default_value_t = 0.004)]
    pub soft_iron_cross: f64,

    /// Magnetometer noise, standard deviation per axis, nT. Valid: [0, 10000] nT.
    #[arg(long, value_name = "SIGMA", allow_negative_numbers = true, value_parser = opts::NOISE_NT,
          default_value_t = 25.0)]
    pub noise_nt: f64,

    /// Accelerometer noise, standard deviation per axis, in g (converted with --g-unit mps2).
    /// Valid: [0, 0.1] g.
    #[arg(long, value_name = "SIGMA", allow_negative_numbers = true, value_parser = opts::NOISE_G,
          default_value_t = 0.0005)]
    pub noise_g: f64,

    /// Fraction of samples hit by a spike (an isolated outlier added to B). Default: 0.006
    /// for rotation (about the 17 in 2880 of the paper), 0 for well. Valid: [0, 1].
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true, value_parser = opts::SPIKE_FRACTION)]
    pub spike_fraction: Option<f64>,

    /// Spike magnitude range, nT (random direction). Valid: 2 numbers, each [0, 100000] nT,
    /// MIN <= MAX.
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true, value_parser = opts::SPIKE_NT,
          default_value = "800,4000")]
    pub spike_nt: [f64; 2],

    /// Number of bursts: runs of consecutive bad samples sharing one offset, with bursts
    /// times --burst-len at most the rows. Default: 1 for rotation, 0 for well.
    /// Valid: [0, 2000000].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = opts::BURSTS)]
    pub bursts: Option<usize>,

    /// Samples per burst (at most the rows of a group). Valid: [1, 2000000] samples.
    #[arg(long, value_name = "L", allow_negative_numbers = true, value_parser = opts::BURST_LEN,
          default_value_t = 6)]
    pub burst_len: usize,

    /// Burst magnitude range, nT. Valid: 2 numbers, each [0, 100000] nT, MIN <= MAX.
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true, value_parser = opts::BURST_NT,
          default_value = "500,2500")]
    pub burst_nt: [f64; 2],
}

/// `magfix simulate rotation`: at most 2000000 rows (azimuths × stations × samples).
#[derive(Debug, Clone, Args)]
pub struct SimRotationArgs {
    #[command(flatten)]
    pub common: SimCommonArgs,

    /// Fixed inclination of the bench, degrees. Valid: (0, 180) degrees.
    #[arg(help_heading = "Rotation test", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::SIM_INC_DEG, default_value_t = 30.0)]
    pub inc_deg: f64,

    /// Magnetic azimuths, one group each, degrees. Valid: each [0, 360) degrees.
    #[arg(help_heading = "Rotation test", long, value_name = "A,B,...", value_delimiter = ',',
          allow_negative_numbers = true, value_parser = opts::SIM_AZIMUTH_DEG,
          default_value = "30,60,120,150,210,240,300,330")]
    pub azimuths_deg: Vec<f64>,

    /// Toolface step between stations, degrees (72 stations for 5); the rows (azimuths ×
    /// stations × samples) are at most 2000000. Valid: (0, 360] degrees.
    #[arg(help_heading = "Rotation test", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::TOOLFACE_STEP_DEG, default_value_t = 5.0)]
    pub toolface_step_deg: f64,

    /// Toolface of the first station, degrees. Valid: [-360, 360] degrees.
    #[arg(help_heading = "Rotation test", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::TOOLFACE_START_DEG, default_value_t = 0.0)]
    pub toolface_start_deg: f64,

    /// Repeated samples per toolface station. Valid: [1, 2000000].
    #[arg(help_heading = "Rotation test", long, value_name = "N", allow_negative_numbers = true,
          value_parser = opts::SAMPLES_PER_STATION, default_value_t = 10)]
    pub samples_per_station: usize,

    /// A disturbance fixed in the earth frame (a casing on a stand next to the sensor), added to
    /// every group's true field, nT: it does not turn with the tool. Its three components are in
    /// --earth-field-frame. Valid: 3 numbers, each [-100000, 100000] nT.
    #[arg(help_heading = "Rotation test", long, value_name = "A,B,C", allow_hyphen_values = true,
          value_parser = opts::EARTH_FIELD_NT)]
    pub earth_field_nt: Option<[f64; 3]>,

    /// Frame of --earth-field-nt: `bearing` (along each group's bearing, to its right, down:
    /// the same placement at every bearing) or `ned` (north, east, down: one vector for all).
    #[arg(help_heading = "Rotation test", long, value_enum, default_value_t = EarthFrameChoice::Bearing,
          requires = "earth_field_nt")]
    pub earth_field_frame: EarthFrameChoice,
}

/// `simulate rotation --earth-field-frame`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EarthFrameChoice {
    /// Along the group's bearing (horizontal), to its right (horizontal), down.
    Bearing,
    /// Magnetic north, east, down.
    Ned,
}

/// `magfix simulate well`.
#[derive(Debug, Clone, Args)]
pub struct SimWellArgs {
    #[command(flatten)]
    pub common: SimCommonArgs,

    /// Survey stations (one row each). Valid: [1, 2000000].
    #[arg(help_heading = "Well path", long, value_name = "N", allow_negative_numbers = true,
          value_parser = opts::STATIONS, default_value_t = 150)]
    pub stations: usize,

    /// BHA runs (groups), splitting the stations into equal consecutive parts; at most the
    /// stations. Valid: [1, 2000000].
    #[arg(help_heading = "Well path", long, value_name = "N", allow_negative_numbers = true,
          value_parser = opts::RUNS, default_value_t = 1)]
    pub runs: usize,

    /// Measured depth of the first station, m. Valid: [0, 100000] m.
    #[arg(help_heading = "Well path", long, value_name = "M", allow_negative_numbers = true,
          value_parser = opts::MD_START_M, default_value_t = 300.0)]
    pub md_start_m: f64,

    /// Measured depth between stations, m. Valid: (0, 1000] m.
    #[arg(help_heading = "Well path", long, value_name = "M", allow_negative_numbers = true,
          value_parser = opts::MD_STEP_M, default_value_t = 30.0)]
    pub md_step_m: f64,

    /// Inclination at the first station, degrees. Valid: [0, 180] degrees.
    #[arg(help_heading = "Well path", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::WELL_INC_DEG, default_value_t = 2.0)]
    pub start_inc_deg: f64,

    /// Build rate, degrees per 30 m. Valid: [-30, 30] degrees per 30 m.
    #[arg(help_heading = "Well path", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::RATE_DEG_PER_30M, default_value_t = 1.5)]
    pub build_deg_per_30m: f64,

    /// Largest inclination (hold angle), degrees. Valid: [0, 180] degrees.
    #[arg(help_heading = "Well path", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::WELL_INC_DEG, default_value_t = 70.0)]
    pub max_inc_deg: f64,

    /// Magnetic azimuth at the first station, degrees. Valid: [0, 360) degrees.
    #[arg(help_heading = "Well path", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::WELL_AZIMUTH_DEG, default_value_t = 40.0)]
    pub start_azi_deg: f64,

    /// Turn rate, degrees per 30 m. Valid: [-30, 30] degrees per 30 m.
    #[arg(help_heading = "Well path", long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = opts::RATE_DEG_PER_30M, default_value_t = 0.5)]
    pub turn_deg_per_30m: f64,

    /// Stations with an earth-frame disturbance (as near casing): a fixed north,east,down
    /// vector added to the true field. Counted from --disturbed-start, within the stations.
    /// Valid: [0, 2000000].
    #[arg(help_heading = "Well path", long, value_name = "N", allow_negative_numbers = true,
          value_parser = opts::DISTURBED_STATIONS, default_value_t = 0)]
    pub disturbed_stations: usize,

    /// First disturbed station (0-based). Valid: [0, 2000000].
    #[arg(help_heading = "Well path", long, value_name = "I", allow_negative_numbers = true,
          value_parser = opts::DISTURBED_STATIONS, default_value_t = 0)]
    pub disturbed_start: usize,

    /// The earth-frame disturbance north,east,down, nT. Valid: 3 numbers, each
    /// [-100000, 100000] nT.
    #[arg(help_heading = "Well path", long, value_name = "N,E,D", allow_hyphen_values = true,
          value_parser = opts::DISTURBED_NED_NT, default_value = "300,-200,450")]
    pub disturbed_ned_nt: [f64; 3],
}

fn parse_g_unit(s: &str) -> Result<GUnit, String> {
    s.parse()
}

fn parse_b_unit(s: &str) -> Result<BUnit, String> {
    s.parse()
}

fn parse_axes(s: &str) -> Result<AxisMap, String> {
    s.parse()
        .map_err(|e: magfix::core::AxisMapError| e.to_string())
}

impl InputArgs {
    /// The axis maps of G and B (`--axes`, or `--g-axes` / `--b-axes`).
    pub fn axis_maps(&self) -> (AxisMap, AxisMap) {
        (
            self.axes.or(self.g_axes).unwrap_or_default(),
            self.axes.or(self.b_axes).unwrap_or_default(),
        )
    }
}

fn parse_delimiter(s: &str) -> Result<u8, String> {
    match s {
        "tab" | "\\t" | "\t" => Ok(b'\t'),
        _ if s.len() == 1 && s.is_ascii() && s != "\"" && s != "\n" && s != "\r" => {
            Ok(s.as_bytes()[0])
        }
        _ => Err(format!(
            "'{s}' is not a single ASCII delimiter character (or 'tab')"
        )),
    }
}

fn parse_msa_terms(s: &str) -> Result<MsaTermsChoice, String> {
    opts::parse_msa_terms(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_consistent() {
        Cli::command().debug_assert();
    }

    /// Every option whose value is a number (or numbers, or a date) takes a
    /// range parser of `magfix_cli::opts`, accepts a leading '-' as a value,
    /// and states the same range in its help and in README.md. A new
    /// numeric option without one fails here.
    #[test]
    fn every_numeric_option_has_a_range_in_its_help_and_the_readme() {
        use std::any::TypeId;
        let readme = include_str!("../../../README.md");
        fn walk(cmd: &clap::Command, out: &mut Vec<(clap::Command, clap::Arg)>) {
            for a in cmd.get_arguments() {
                out.push((cmd.clone(), a.clone()));
            }
            for sub in cmd.get_subcommands() {
                walk(sub, out);
            }
        }
        let mut cmd = Cli::command();
        cmd.build();
        let mut args = Vec::new();
        walk(&cmd, &mut args);
        let mut checked = 0;
        for (cmd, arg) in &args {
            let vp = arg.get_value_parser();
            let t = vp.type_id();
            let probes: &[&str] = if t == TypeId::of::<f64>() || t == TypeId::of::<EpsChoice>() {
                &["1e300", "-1e300", "nan", "inf"]
            } else if t == TypeId::of::<[f64; 2]>() {
                &["1e300,1e300", "nan,nan"]
            } else if t == TypeId::of::<[f64; 3]>() {
                &["1e300,1e300,1e300", "nan,nan,nan"]
            } else if t == TypeId::of::<[f64; 4]>() {
                &["1e300,1e300,1e300,1e300", "nan,nan,nan,nan"]
            } else if [
                TypeId::of::<u16>(),
                TypeId::of::<u32>(),
                TypeId::of::<u64>(),
                TypeId::of::<usize>(),
                TypeId::of::<i32>(),
                TypeId::of::<i64>(),
            ]
            .iter()
            .any(|&x| t == x)
            {
                &["99999999999999999999999", "-1e300"]
            } else if t == TypeId::of::<Date>() {
                &["9999-01-01"]
            } else {
                continue;
            };
            let name = format!("--{}", arg.get_long().unwrap_or_default());
            let help = arg
                .get_long_help()
                .or(arg.get_help())
                .map(|h| h.to_string().replace('\n', " "))
                .unwrap_or_default();
            assert!(
                t == TypeId::of::<Date>()
                    || arg.is_allow_negative_numbers_set()
                    || arg.is_allow_hyphen_values_set(),
                "{name} of '{}': a negative value must be taken as a value",
                cmd.get_name()
            );
            for probe in probes.iter() {
                // Values are parsed before required options are checked: a
                // value error comes first.
                let opt = format!("{name}={probe}");
                let err = match cmd.clone().try_get_matches_from(["magfix", opt.as_str()]) {
                    Err(e) if e.kind() == clap::error::ErrorKind::ValueValidation => e.to_string(),
                    Ok(_) | Err(_) => panic!("{name} of '{}' accepts {probe}", cmd.get_name()),
                };
                let range = err
                    .split("valid: ")
                    .nth(1)
                    .and_then(|r| r.lines().next())
                    .unwrap_or_else(|| {
                        panic!("{name}: the error names no range (not an opts parser?): {err}")
                    });
                assert!(
                    help.contains("Valid: ") && help.contains(range),
                    "{name} of '{}': the help must state 'Valid: {range}', it reads: {help}",
                    cmd.get_name()
                );
                if !arg.is_hide_set() {
                    assert!(
                        readme
                            .lines()
                            .any(|l| l.contains(&format!("`{name}`")) && l.contains(range)),
                        "README.md has no line with `{name}` and {range}"
                    );
                }
            }
            checked += 1;
        }
        // correct, qc, report, reference, simulate rotation and well.
        assert!(checked > 60, "{checked} numeric options");
    }

    /// Every command's help states the exit statuses.
    #[test]
    fn every_command_documents_the_exit_status() {
        fn walk(cmd: &clap::Command, path: &str) {
            let help = cmd
                .get_after_help()
                .map(|h| h.to_string())
                .unwrap_or_default();
            assert!(
                help.contains("Exit status: 0 success") && help.contains("2 a usage error"),
                "'{path}' --help states no exit status"
            );
            for sub in cmd.get_subcommands() {
                if sub.get_name() != "help" {
                    walk(sub, &format!("{path} {}", sub.get_name()));
                }
            }
        }
        walk(&Cli::command(), "magfix");
    }

    /// The ranges at their ends: the boundary values are accepted, the next
    /// value out is refused.
    #[test]
    fn boundary_values() {
        let ok = |args: &[&str]| {
            Cli::try_parse_from(args).unwrap_or_else(|e| panic!("{args:?}: {e}"));
        };
        let bad = |args: &[&str]| {
            let e = Cli::try_parse_from(args)
                .err()
                .unwrap_or_else(|| panic!("{args:?} accepted"));
            assert_eq!(e.exit_code(), 2, "{args:?}");
        };
        let c = |extra: &[&'static str]| -> Vec<&'static str> {
            let mut v = vec!["magfix", "correct", "in.csv"];
            v.extend_from_slice(extra);
            v
        };
        for (good, out) in [
            (["--field-nt", "1000"], ["--field-nt", "999.9"]),
            (["--field-nt", "100000"], ["--field-nt", "100000.1"]),
        ] {
            let mut g = c(&good);
            g.extend(["--dip-deg", "-90"]);
            ok(&g);
            let mut b = c(&out);
            b.extend(["--dip-deg", "90"]);
            bad(&b);
        }
        for (good, out) in [
            (["--min-inc-deg", "0"], ["--min-inc-deg", "90"]),
            (["--tol-g-mg", "1000"], ["--tol-g-mg", "0"]),
            (["--tol-b-nt", "1e-9"], ["--tol-b-nt", "-300"]),
            (["--tol-dip-deg", "90"], ["--tol-dip-deg", "90.001"]),
            (["--xy-scale-sigma", "0.5"], ["--xy-scale-sigma", "0"]),
            (["--xy-scale-sigma", "1e-6"], ["--xy-scale-sigma", "0.51"]),
            (["--threads", "256"], ["--threads", "257"]),
            (["--threads", "1"], ["--threads", "0"]),
            (["--min-samples", "1"], ["--min-samples", "0"]),
            (["--eps-nt", "100000"], ["--eps-nt", "0"]),
        ] {
            ok(&c(&good));
            bad(&c(&out));
        }
        ok(&[
            "magfix",
            "reference",
            "--lat",
            "-90",
            "--lon",
            "180",
            "--date",
            "1900-01-01",
        ]);
        ok(&[
            "magfix",
            "reference",
            "--lat",
            "90",
            "--lon",
            "-180",
            "--date",
            "2030-01-01",
        ]);
        bad(&[
            "magfix",
            "reference",
            "--lat",
            "90.5",
            "--lon",
            "0",
            "--date",
            "2025-01-01",
        ]);
        bad(&[
            "magfix",
            "reference",
            "--lat",
            "0",
            "--lon",
            "0",
            "--date",
            "2030-01-02",
        ]);
        bad(&[
            "magfix",
            "reference",
            "--lat",
            "0",
            "--lon",
            "0",
            "--date",
            "1899-12-31",
        ]);
        ok(&["magfix", "report", "in.csv", "--max-points", "100"]);
        bad(&["magfix", "report", "in.csv", "--max-points", "99"]);
        ok(&[
            "magfix",
            "simulate",
            "rotation",
            "--inc-deg",
            "179.9",
            "--azimuths-deg",
            "0,359.9",
        ]);
        bad(&["magfix", "simulate", "rotation", "--azimuths-deg", "0,360"]);
        bad(&["magfix", "simulate", "rotation", "--spike-nt", "10,5"]);
        ok(&[
            "magfix",
            "simulate",
            "rotation",
            "--hard-iron-axial-range-nt",
            "-100000,100000",
        ]);
    }

    #[test]
    fn value_parsers() {
        assert_eq!(parse_delimiter("tab"), Ok(b'\t'));
        assert_eq!(parse_delimiter(";"), Ok(b';'));
        assert!(parse_delimiter("ab").is_err());
        assert_eq!(
            parse_msa_terms("biases+scales"),
            Ok(MsaTermsChoice::BiasesAndScales)
        );
    }
}
