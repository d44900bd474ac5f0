//! The parameters of `magfix simulate` that the command and the Python
//! binding (`magfix.simulate`) share: the defaults that are the command's
//! own (every other default is the simulator's: [`RotationSpec::default`](magfix::simulate::RotationSpec::default),
//! [`WellSpec::default`](magfix::simulate::WellSpec::default)), the hard iron the options describe, the
//! combinations refused, and the words of a refusal. No numerics: the
//! simulation is `magfix::simulate`.
//!
//! ```
//! use magfix::simulate::{HardIronSpec, RotationSpec};
//! use magfix_cli::sim_spec::{self, DEFAULT_HARD_IRON_RADIAL_MAX_NT};
//! let h = sim_spec::hard_iron(true, [0.0; 3], DEFAULT_HARD_IRON_RADIAL_MAX_NT,
//!     sim_spec::DEFAULT_HARD_IRON_AXIAL_RANGE_NT);
//! assert!(matches!(h, HardIronSpec::Random { radial_max_nt: 300.0, .. }));
//! assert_eq!(RotationSpec::default().samples_per_station, 10);
//! ```

use crate::opts::{UsageError, Words};
use magfix::simulate::{HardIronSpec, SimError, Simulation};

/// `--seed`'s default.
///
/// ```
/// assert_eq!(magfix_cli::sim_spec::DEFAULT_SEED, 1);
/// ```
pub const DEFAULT_SEED: u64 = 1;
/// `--hard-iron-radial-max-nt`'s default, nT.
///
/// ```
/// assert_eq!(magfix_cli::sim_spec::DEFAULT_HARD_IRON_RADIAL_MAX_NT, 300.0);
/// ```
pub const DEFAULT_HARD_IRON_RADIAL_MAX_NT: f64 = 300.0;
/// `--hard-iron-axial-range-nt`'s default, nT.
///
/// ```
/// let [lo, hi] = magfix_cli::sim_spec::DEFAULT_HARD_IRON_AXIAL_RANGE_NT;
/// assert!(lo < 0.0 && hi > 0.0);
/// ```
pub const DEFAULT_HARD_IRON_AXIAL_RANGE_NT: [f64; 2] = [-1500.0, 1500.0];
/// `--disturbed-ned-nt`'s default (north, east, down), nT: used only with
/// `--disturbed-stations`.
///
/// ```
/// assert_eq!(magfix_cli::sim_spec::DEFAULT_DISTURBED_NED_NT[2], 450.0);
/// ```
pub const DEFAULT_DISTURBED_NED_NT: [f64; 3] = [300.0, -200.0, 450.0];

/// The hard iron of the options: `fixed`, or drawn per group with
/// `random` (radial components in `[-radial_max_nt, radial_max_nt]`, axial
/// in `axial_range_nt`).
///
/// ```
/// use magfix::simulate::HardIronSpec;
/// let h = magfix_cli::sim_spec::hard_iron(false, [1.0, 2.0, 3.0], 300.0, [-1.0, 1.0]);
/// assert_eq!(h, HardIronSpec::Fixed([1.0, 2.0, 3.0]));
/// ```
pub fn hard_iron(
    random: bool,
    fixed: [f64; 3],
    radial_max_nt: f64,
    axial_range_nt: [f64; 2],
) -> HardIronSpec {
    if random {
        HardIronSpec::Random {
            radial_max_nt,
            axial_min_nt: axial_range_nt[0],
            axial_max_nt: axial_range_nt[1],
        }
    } else {
        HardIronSpec::Fixed(fixed)
    }
}

/// The combinations of a well's options that the simulator would refuse,
/// named as options: more runs than stations, disturbed stations beyond
/// the last.
///
/// ```
/// use magfix_cli::opts::Words;
/// use magfix_cli::sim_spec::check_well;
/// assert!(check_well(10, 2, 0, 0, Words::Cli).is_ok());
/// assert_eq!(check_well(10, 11, 0, 0, Words::Python).unwrap_err().0,
///     "runs 11 exceeds stations 10: each run needs a station");
/// assert!(check_well(10, 1, 8, 3, Words::Cli).unwrap_err().0.starts_with("--disturbed-start 8"));
/// ```
pub fn check_well(
    stations: usize,
    runs: usize,
    disturbed_start: usize,
    disturbed_stations: usize,
    words: Words,
) -> Result<(), UsageError> {
    let n = |f: &str| words.name(f);
    if runs > stations {
        return Err(UsageError(format!(
            "{} {runs} exceeds {} {stations}: each run needs a station",
            n("--runs"),
            n("--stations")
        )));
    }
    if disturbed_stations > 0 && disturbed_start.saturating_add(disturbed_stations) > stations {
        return Err(UsageError(format!(
            "{} {disturbed_start} + {} {disturbed_stations} exceed {} {stations}",
            n("--disturbed-start"),
            n("--disturbed-stations"),
            n("--stations")
        )));
    }
    Ok(())
}

/// A spec the simulator refuses, as a refusal of the options: every
/// parameter comes from one. `rows_from` names the options that set the
/// number of rows (as `Words::Cli` flags).
///
/// ```
/// use magfix::simulate::SimError;
/// use magfix_cli::opts::Words;
/// use magfix_cli::sim_spec::refused;
/// let e = SimError::TooManyBursts { bursts: 9, burst_len: 9, rows: 10 };
/// assert!(refused(e, "--stations", Words::Python).0.starts_with("bursts, burst_len: "));
/// ```
pub fn refused(e: SimError, rows_from: &str, words: Words) -> UsageError {
    UsageError(match e {
        SimError::TooManyRows { .. } => {
            let names: Vec<String> = rows_from
                .split(' ')
                .map(|w| {
                    if w.starts_with("--") {
                        words.name(w)
                    } else {
                        w.to_string()
                    }
                })
                .collect();
            format!("{}: {e}", names.join(" "))
        }
        SimError::TooManyBursts { .. } => format!(
            "{}, {}: {e}",
            words.name("--bursts"),
            words.name("--burst-len")
        ),
        _ => e.to_string(),
    })
}

/// The options setting the rows of a rotation test.
///
/// ```
/// use magfix::simulate::{SimError, MAX_ROWS};
/// use magfix_cli::opts::Words;
/// use magfix_cli::sim_spec::{refused, ROTATION_ROWS_FROM};
/// let e = || SimError::TooManyRows { requested: 3_000_000, max: MAX_ROWS };
/// let cli = refused(e(), ROTATION_ROWS_FROM, Words::Cli).0;
/// assert!(cli.starts_with("--azimuths-deg × the stations of --toolface-step-deg × --samples-per-station: "));
/// // Each flag in the caller's words.
/// let py = refused(e(), ROTATION_ROWS_FROM, Words::Python).0;
/// assert!(py.starts_with("azimuths_deg × the stations of toolface_step_deg × samples_per_station: "));
/// ```
pub const ROTATION_ROWS_FROM: &str =
    "--azimuths-deg × the stations of --toolface-step-deg × --samples-per-station";
/// The option setting the rows of a well.
///
/// ```
/// use magfix::simulate::{SimError, MAX_ROWS};
/// use magfix_cli::opts::Words;
/// use magfix_cli::sim_spec::{refused, WELL_ROWS_FROM};
/// let e = SimError::TooManyRows { requested: 3_000_000, max: MAX_ROWS };
/// assert_eq!(refused(e, WELL_ROWS_FROM, Words::Python).0,
///     "stations: the simulation would have 3000000 rows, more than the limit of 2000000");
/// ```
pub const WELL_ROWS_FROM: &str = "--stations";

/// A value of a simulation that is not a finite number: where it is. The
/// command's files refuse one through their formatter ([`crate::num`]);
/// the Python binding's arrays, which are not formatted, refuse one with
/// [`non_finite`]. The simulator gives none for the parameters it accepts.
///
/// ```
/// let e = magfix_cli::sim_spec::NonFiniteSim { table: "readings", row: 4, column: "bx", value: f64::NAN };
/// assert_eq!(e.to_string(), "internal error: the simulated readings' bx on data row 4 (0-based) would be NaN, not a finite number");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "internal error: the simulated {table}' {column} on data row {row} (0-based) would be {value}, not a finite number"
)]
pub struct NonFiniteSim {
    /// `readings` or `truth`.
    pub table: &'static str,
    /// 0-based data row.
    pub row: usize,
    /// The column, as the command's files name it.
    pub column: &'static str,
    /// The value.
    pub value: f64,
}

/// The first value of `sim` that is not a finite number, in the order of
/// the command's files (readings row by row, then truth row by row); an
/// absent md or noise-only azimuth (an empty cell) is no value.
///
/// ```
/// use magfix::simulate::{simulate_rotation, RotationSpec};
/// let mut sim = simulate_rotation(&RotationSpec { azimuths_deg: vec![30.0], samples_per_station: 1, ..Default::default() }, 1)?;
/// assert_eq!(magfix_cli::sim_spec::non_finite(&sim), None);
/// sim.truth[3].offset_nt[2] = f64::INFINITY;
/// let e = magfix_cli::sim_spec::non_finite(&sim).unwrap();
/// assert_eq!((e.table, e.row, e.column), ("truth", 3, "offset_z_nt"));
/// # Ok::<(), magfix::simulate::SimError>(())
/// ```
pub fn non_finite(sim: &Simulation) -> Option<NonFiniteSim> {
    fn first(
        table: &'static str,
        row: usize,
        cells: impl IntoIterator<Item = (&'static str, Option<f64>)>,
    ) -> Option<NonFiniteSim> {
        cells.into_iter().find_map(|(column, v)| {
            v.filter(|v| !v.is_finite()).map(|value| NonFiniteSim {
                table,
                row,
                column,
                value,
            })
        })
    }
    let readings = sim.rows.iter().enumerate().find_map(|(i, r)| {
        let (g, b) = (r.reading.g, r.reading.b);
        first(
            "readings",
            i,
            [
                ("md", r.md),
                ("gx", Some(g.x)),
                ("gy", Some(g.y)),
                ("gz", Some(g.z)),
                ("bx", Some(b.x)),
                ("by", Some(b.y)),
                ("bz", Some(b.z)),
            ],
        )
    });
    readings.or_else(|| {
        sim.truth.iter().enumerate().find_map(|(i, t)| {
            first(
                "truth",
                i,
                [
                    ("inc_deg", Some(t.attitude.inc_deg)),
                    ("azi_deg", Some(t.attitude.azi_deg)),
                    ("gtf_deg", Some(t.attitude.gtf_deg)),
                    ("azi_noise_only_deg", t.azi_noise_only_deg),
                    ("offset_x_nt", Some(t.offset_nt[0])),
                    ("offset_y_nt", Some(t.offset_nt[1])),
                    ("offset_z_nt", Some(t.offset_nt[2])),
                ],
            )
        })
    })
}
