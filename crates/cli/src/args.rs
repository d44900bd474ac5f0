//! Command-line arguments (clap derive) shared by the subcommands.

use clap::{Args, Parser, Subcommand, ValueEnum};
use magfix::core::{AxisMap, BUnit, DEFAULT_MIN_INC_DEG, GUnit};
use magfix::{EpsChoice, Method, MsaTermsChoice};
use std::path::PathBuf;

const AFTER_HELP: &str = "\
Files: CSV with a header row; column names are case-insensitive. Required columns gx, gy, gz \
(g or m/s^2) and bx, by, bz (nT); optional station, group, md; all other columns are carried \
through unchanged. '-' reads standard input. Errors name the line as an editor shows it \
(the header is line 1) and the column.

Frames (conventions.md): tool z axis downhole, y to the high side at toolface 0; earth frame \
north-east-down. Angles are degrees; azimuths clockwise from north in [0, 360).";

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
    Reference(ReferenceCmdArgs),
    /// Generate a synthetic survey with known truth (rotation bench test or a well).
    #[command(subcommand)]
    Simulate(SimulateCommand),
    /// Write a self-contained HTML report (inline SVG figures, no script, no network) of the
    /// correction of each group: DBSCAN parameters, screening, radial and axial corrections,
    /// azimuth and QC against the reference, comparing methods.
    #[command(after_help = AFTER_HELP)]
    Report(ReportCmdArgs),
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
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,

    /// Input bytes per streaming batch (tuning and tests).
    #[arg(long, hide = true, value_name = "BYTES")]
    pub batch_bytes: Option<usize>,
}

/// The reference field: given, or from a geomagnetic model.
#[derive(Debug, Clone, Default, Args)]
#[command(
    next_help_heading = "Reference field (either --field-nt/--dip-deg, or --lat/--lon/--date)"
)]
pub struct ReferenceArgs {
    /// Total field F of the reference, nT.
    #[arg(long, value_name = "F", allow_negative_numbers = true, requires = "dip_deg", conflicts_with_all = ["lat", "lon", "date"])]
    pub field_nt: Option<f64>,

    /// Dip (inclination of the field) D of the reference, degrees, positive down.
    #[arg(
        long,
        value_name = "D",
        allow_negative_numbers = true,
        requires = "field_nt"
    )]
    pub dip_deg: Option<f64>,

    /// Declination, degrees, positive east: true azimuth = magnetic + declination. With
    /// --lat/--lon/--date it replaces the model's value.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub declination_deg: Option<f64>,

    /// Grid convergence, degrees: grid azimuth = true azimuth - convergence (fills azi_grid_deg).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub grid_convergence_deg: Option<f64>,

    /// Latitude of the well, degrees north (WGS84).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, requires_all = ["lon", "date"])]
    pub lat: Option<f64>,

    /// Longitude of the well, degrees east.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, requires_all = ["lat", "date"])]
    pub lon: Option<f64>,

    /// Survey date, YYYY-MM-DD.
    #[arg(long, value_name = "YYYY-MM-DD", requires_all = ["lat", "lon"])]
    pub date: Option<String>,

    /// Height above the WGS84 ellipsoid, m (within ~100 m of height above sea level). Default 0.
    #[arg(
        long,
        value_name = "M",
        allow_negative_numbers = true,
        requires = "lat"
    )]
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
    /// (single-station axial), none (attitude and QC only). Default: auto.
    #[arg(long, value_name = "M")]
    pub method: Option<Method>,

    /// DBSCAN neighbourhood radius in the Bx-By plane, nT, or 'auto' (data-driven).
    #[arg(long, value_name = "E|auto", value_parser = parse_eps)]
    pub eps_nt: Option<EpsChoice>,

    /// DBSCAN minimum samples per core point. Default: from the samples per station.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(usize))]
    pub min_samples: Option<usize>,

    /// Inclination below which (and above 180 minus which) the azimuth is undefined and
    /// left empty, degrees.
    #[arg(long, value_name = "DEG", default_value_t = DEFAULT_MIN_INC_DEG)]
    pub min_inc_deg: f64,

    /// QC tolerance on |G - 1 g|, milli-g.
    #[arg(long, value_name = "MG", default_value_t = 2.5)]
    pub tol_g_mg: f64,

    /// QC tolerance on |B - F|, nT.
    #[arg(long, value_name = "NT", default_value_t = 300.0)]
    pub tol_b_nt: f64,

    /// QC tolerance on |dip - D|, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 0.45)]
    pub tol_dip_deg: f64,

    /// Terms Brooks MSA estimates: biases, biases+scales, or biases+scales+cross (adds the symmetric x-y cross-coupling).
    #[arg(long, value_name = "TERMS", value_parser = parse_msa_terms)]
    pub msa_terms: Option<MsaTermsChoice>,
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
    /// Latitude, degrees north (WGS84).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub lat: f64,

    /// Longitude, degrees east.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub lon: f64,

    /// Date, YYYY-MM-DD.
    #[arg(long, value_name = "YYYY-MM-DD")]
    pub date: String,

    /// Height above the WGS84 ellipsoid, m.
    #[arg(
        long,
        value_name = "M",
        allow_negative_numbers = true,
        default_value_t = 0.0
    )]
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
    Rotation(SimRotationArgs),
    /// A well: one survey per station along a build-and-turn path, random toolface, groups
    /// are BHA runs.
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
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// The earth's total field F, nT.
    #[arg(long, value_name = "F", default_value_t = 50_000.0)]
    pub field_nt: f64,

    /// The earth's field dip D, degrees, positive down.
    #[arg(
        long,
        value_name = "D",
        allow_negative_numbers = true,
        default_value_t = 65.0
    )]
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
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3,
          default_value = "120,-80,650", conflicts_with = "hard_iron_random")]
    pub hard_iron_nt: [f64; 3],

    /// Draw the hard iron at random per group instead: radial components uniform in
    /// [-R, R] (--hard-iron-radial-max-nt), axial uniform in --hard-iron-axial-range-nt.
    #[arg(long)]
    pub hard_iron_random: bool,

    /// Largest |x|, |y| hard iron drawn with --hard-iron-random, nT.
    #[arg(long, value_name = "R", default_value_t = 300.0)]
    pub hard_iron_radial_max_nt: f64,

    /// Range of the axial hard iron drawn with --hard-iron-random, nT.
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true, value_parser = parse_vec2,
          default_value = "-1500,1500")]
    pub hard_iron_axial_range_nt: [f64; 2],

    /// Soft iron x-y scale factors sx,sy (1 = none): turns the Bx-By circle into an ellipse.
    #[arg(long, value_name = "SX,SY", value_parser = parse_vec2, default_value = "1.01,0.99")]
    pub soft_iron_scale: [f64; 2],

    /// Soft iron x-y cross-coupling (symmetric off-diagonal term of S).
    #[arg(
        long,
        value_name = "C",
        allow_negative_numbers = true,
        default_value_t = 0.004
    )]
    pub soft_iron_cross: f64,

    /// Magnetometer noise, standard deviation per axis, nT.
    #[arg(long, value_name = "SIGMA", default_value_t = 25.0)]
    pub noise_nt: f64,

    /// Accelerometer noise, standard deviation per axis, in g (converted with --g-unit mps2).
    #[arg(long, value_name = "SIGMA", default_value_t = 0.0005)]
    pub noise_g: f64,

    /// Fraction of samples hit by a spike (an isolated outlier added to B). Default: 0.006
    /// for rotation (about the 17 in 2880 of the paper), 0 for well.
    #[arg(long, value_name = "FRACTION")]
    pub spike_fraction: Option<f64>,

    /// Spike magnitude range, nT (random direction).
    #[arg(long, value_name = "MIN,MAX", value_parser = parse_vec2, default_value = "800,4000")]
    pub spike_nt: [f64; 2],

    /// Number of bursts: runs of consecutive bad samples sharing one offset. Default: 1 for
    /// rotation, 0 for well.
    #[arg(long, value_name = "N")]
    pub bursts: Option<usize>,

    /// Samples per burst.
    #[arg(long, value_name = "L", default_value_t = 6)]
    pub burst_len: usize,

    /// Burst magnitude range, nT.
    #[arg(long, value_name = "MIN,MAX", value_parser = parse_vec2, default_value = "500,2500")]
    pub burst_nt: [f64; 2],
}

/// `magfix simulate rotation`.
#[derive(Debug, Clone, Args)]
pub struct SimRotationArgs {
    #[command(flatten)]
    pub common: SimCommonArgs,

    /// Fixed inclination of the bench, degrees.
    #[arg(
        help_heading = "Rotation test",
        long,
        value_name = "DEG",
        default_value_t = 30.0
    )]
    pub inc_deg: f64,

    /// Magnetic azimuths, one group each, degrees.
    #[arg(
        help_heading = "Rotation test",
        long,
        value_name = "A,B,...",
        value_delimiter = ',',
        default_value = "30,60,120,150,210,240,300,330"
    )]
    pub azimuths_deg: Vec<f64>,

    /// Toolface step between stations, degrees (72 stations for 5).
    #[arg(
        help_heading = "Rotation test",
        long,
        value_name = "DEG",
        default_value_t = 5.0
    )]
    pub toolface_step_deg: f64,

    /// Toolface of the first station, degrees.
    #[arg(
        help_heading = "Rotation test",
        long,
        value_name = "DEG",
        default_value_t = 0.0
    )]
    pub toolface_start_deg: f64,

    /// Repeated samples per toolface station.
    #[arg(
        help_heading = "Rotation test",
        long,
        value_name = "N",
        default_value_t = 10
    )]
    pub samples_per_station: usize,
}

/// `magfix simulate well`.
#[derive(Debug, Clone, Args)]
pub struct SimWellArgs {
    #[command(flatten)]
    pub common: SimCommonArgs,

    /// Survey stations.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "N",
        default_value_t = 150
    )]
    pub stations: usize,

    /// BHA runs (groups), splitting the stations into equal consecutive parts.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "N",
        default_value_t = 1
    )]
    pub runs: usize,

    /// Measured depth of the first station, m.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "M",
        default_value_t = 300.0
    )]
    pub md_start_m: f64,

    /// Measured depth between stations, m.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "M",
        default_value_t = 30.0
    )]
    pub md_step_m: f64,

    /// Inclination at the first station, degrees.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "DEG",
        default_value_t = 2.0
    )]
    pub start_inc_deg: f64,

    /// Build rate, degrees per 30 m.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        default_value_t = 1.5
    )]
    pub build_deg_per_30m: f64,

    /// Largest inclination (hold angle), degrees.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "DEG",
        default_value_t = 70.0
    )]
    pub max_inc_deg: f64,

    /// Magnetic azimuth at the first station, degrees.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "DEG",
        default_value_t = 40.0
    )]
    pub start_azi_deg: f64,

    /// Turn rate, degrees per 30 m.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        default_value_t = 0.5
    )]
    pub turn_deg_per_30m: f64,

    /// Stations with an earth-frame disturbance (as near casing): a fixed north,east,down
    /// vector added to the true field. Counted from --disturbed-start.
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "N",
        default_value_t = 0
    )]
    pub disturbed_stations: usize,

    /// First disturbed station (0-based).
    #[arg(
        help_heading = "Well path",
        long,
        value_name = "I",
        default_value_t = 0
    )]
    pub disturbed_start: usize,

    /// The earth-frame disturbance north,east,down, nT.
    #[arg(help_heading = "Well path", long, value_name = "N,E,D", allow_hyphen_values = true, value_parser = parse_vec3,
          default_value = "300,-200,450")]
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

fn parse_eps(s: &str) -> Result<EpsChoice, String> {
    if s.trim().eq_ignore_ascii_case("auto") {
        return Ok(EpsChoice::Auto);
    }
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(EpsChoice::Fixed(v)),
        _ => Err(format!(
            "'{s}' is neither 'auto' nor a positive number of nT"
        )),
    }
}

fn parse_msa_terms(s: &str) -> Result<MsaTermsChoice, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "biases" => Ok(MsaTermsChoice::Biases),
        "biases+scales" | "biases-and-scales" => Ok(MsaTermsChoice::BiasesAndScales),
        "biases+scales+cross" => Ok(MsaTermsChoice::BiasesScalesCross),
        other => Err(format!(
            "unknown MSA terms '{other}' (expected biases, biases+scales or biases+scales+cross)"
        )),
    }
}

fn parse_list<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!("expected {N} comma-separated numbers, got '{s}'"));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("'{p}' is not a finite number"))?;
    }
    Ok(out)
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    parse_list::<3>(s)
}

fn parse_vec2(s: &str) -> Result<[f64; 2], String> {
    parse_list::<2>(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn value_parsers() {
        assert_eq!(parse_delimiter("tab"), Ok(b'\t'));
        assert_eq!(parse_delimiter(";"), Ok(b';'));
        assert!(parse_delimiter("ab").is_err());
        assert_eq!(parse_eps("auto"), Ok(EpsChoice::Auto));
        assert_eq!(parse_eps("40"), Ok(EpsChoice::Fixed(40.0)));
        assert!(parse_eps("-1").is_err());
        assert_eq!(parse_vec3("-1, 2,3"), Ok([-1.0, 2.0, 3.0]));
        assert!(parse_vec3("1,2").is_err());
        assert_eq!(
            parse_msa_terms("biases+scales"),
            Ok(MsaTermsChoice::BiasesAndScales)
        );
    }
}
