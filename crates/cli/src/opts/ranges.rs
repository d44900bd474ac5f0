//! The valid range of every option, one constant each.

use super::parsers::{Count, Real, RealList};
use magfix::simulate::{self as sim, MAX_ROWS};

// ---------------------------------------------------------------------------
// The ranges. Keep `Valid: <range>` in each option's help and the table in
// README.md ("Options and their valid ranges") in step.
// ---------------------------------------------------------------------------

/// `--threads`.
///
/// ```
/// use magfix_cli::opts::THREADS;
/// assert_eq!(THREADS.to_string(), "[1, 256]");
/// assert_eq!(THREADS.parse("1"), Ok(1));
/// assert_eq!(THREADS.parse("256"), Ok(256));
/// assert!(THREADS.parse("0").is_err());
/// assert!(THREADS.parse("257").is_err());
/// ```
pub const THREADS: Count<u16> = Count::new(1, 256, "");
/// `--batch-bytes` (hidden, tuning and tests): up to 1 GiB.
///
/// ```
/// use magfix_cli::opts::BATCH_BYTES;
/// assert_eq!(BATCH_BYTES.to_string(), "[1, 1073741824] bytes");
/// assert_eq!(BATCH_BYTES.parse("1"), Ok(1));
/// assert_eq!(BATCH_BYTES.parse("1073741824"), Ok(1073741824));
/// assert!(BATCH_BYTES.parse("0").is_err());
/// assert!(BATCH_BYTES.parse("1073741825").is_err());
/// ```
pub const BATCH_BYTES: Count<usize> = Count::new(1, 1 << 30, "bytes");

/// `--field-nt`: total field of the reference, what the Earth's main field
/// can be (22 000 to 67 000 nT at the surface) with a wide margin.
///
/// ```
/// use magfix_cli::opts::FIELD_NT;
/// assert_eq!(FIELD_NT.to_string(), "[1000, 100000] nT");
/// assert_eq!(FIELD_NT.parse("1000"), Ok(1000.0));
/// assert!(FIELD_NT.parse("500").is_err());
/// assert_eq!(FIELD_NT.parse("100000"), Ok(100000.0));
/// assert!(FIELD_NT.parse("100990").is_err());
/// ```
pub const FIELD_NT: Real = Real::closed(
    magfix::core::Reference::EARTH_TOTAL_NT.0,
    magfix::core::Reference::EARTH_TOTAL_NT.1,
    "nT",
);
/// `--dip-deg`.
///
/// ```
/// use magfix_cli::opts::DIP_DEG;
/// assert_eq!(DIP_DEG.to_string(), "[-90, 90] degrees");
/// assert_eq!(DIP_DEG.parse("-90"), Ok(-90.0));
/// assert!(DIP_DEG.parse("-91.8").is_err());
/// assert_eq!(DIP_DEG.parse("90"), Ok(90.0));
/// assert!(DIP_DEG.parse("91.8").is_err());
/// ```
pub const DIP_DEG: Real = Real::closed(-90.0, 90.0, "degrees");
/// `--declination-deg`.
///
/// ```
/// use magfix_cli::opts::DECLINATION_DEG;
/// assert_eq!(DECLINATION_DEG.to_string(), "[-180, 180] degrees");
/// assert_eq!(DECLINATION_DEG.parse("-180"), Ok(-180.0));
/// assert!(DECLINATION_DEG.parse("-183.6").is_err());
/// assert_eq!(DECLINATION_DEG.parse("180"), Ok(180.0));
/// assert!(DECLINATION_DEG.parse("183.6").is_err());
/// ```
pub const DECLINATION_DEG: Real = Real::closed(-180.0, 180.0, "degrees");
/// `--grid-convergence-deg`.
///
/// ```
/// use magfix_cli::opts::GRID_CONVERGENCE_DEG;
/// assert_eq!(GRID_CONVERGENCE_DEG.to_string(), "[-180, 180] degrees");
/// assert_eq!(GRID_CONVERGENCE_DEG.parse("-180"), Ok(-180.0));
/// assert!(GRID_CONVERGENCE_DEG.parse("-183.6").is_err());
/// assert_eq!(GRID_CONVERGENCE_DEG.parse("180"), Ok(180.0));
/// assert!(GRID_CONVERGENCE_DEG.parse("183.6").is_err());
/// ```
pub const GRID_CONVERGENCE_DEG: Real = Real::closed(-180.0, 180.0, "degrees");
/// `--lat`.
///
/// ```
/// use magfix_cli::opts::LAT_DEG;
/// assert_eq!(LAT_DEG.to_string(), "[-90, 90] degrees");
/// assert_eq!(LAT_DEG.parse("-90"), Ok(-90.0));
/// assert!(LAT_DEG.parse("-91.8").is_err());
/// assert_eq!(LAT_DEG.parse("90"), Ok(90.0));
/// assert!(LAT_DEG.parse("91.8").is_err());
/// ```
pub const LAT_DEG: Real = Real::closed(-90.0, 90.0, "degrees");
/// `--lon`.
///
/// ```
/// use magfix_cli::opts::LON_DEG;
/// assert_eq!(LON_DEG.to_string(), "[-180, 180] degrees");
/// assert_eq!(LON_DEG.parse("-180"), Ok(-180.0));
/// assert!(LON_DEG.parse("-183.6").is_err());
/// assert_eq!(LON_DEG.parse("180"), Ok(180.0));
/// assert!(LON_DEG.parse("183.6").is_err());
/// ```
pub const LON_DEG: Real = Real::closed(-180.0, 180.0, "degrees");
/// `--altitude-m`: the heights the geomagnetic models accept.
///
/// ```
/// use magfix_cli::opts::ALTITUDE_M;
/// assert_eq!(ALTITUDE_M.to_string(), "[-10000, 1000000] m");
/// assert_eq!(ALTITUDE_M.parse("-10000"), Ok(-10000.0));
/// assert!(ALTITUDE_M.parse("-20100").is_err());
/// assert_eq!(ALTITUDE_M.parse("1000000"), Ok(1000000.0));
/// assert!(ALTITUDE_M.parse("1010100").is_err());
/// ```
pub const ALTITUDE_M: Real = Real::closed(
    magfix::geomag::MIN_HEIGHT_M,
    magfix::geomag::MAX_HEIGHT_M,
    "m",
);

/// `--min-samples`.
///
/// ```
/// use magfix_cli::opts::MIN_SAMPLES;
/// assert_eq!(MIN_SAMPLES.to_string(), "[1, 100000]");
/// assert_eq!(MIN_SAMPLES.parse("1"), Ok(1));
/// assert_eq!(MIN_SAMPLES.parse("100000"), Ok(100000));
/// assert!(MIN_SAMPLES.parse("0").is_err());
/// assert!(MIN_SAMPLES.parse("100001").is_err());
/// ```
pub const MIN_SAMPLES: Count<usize> = Count::new(1, 100_000, "");
/// `--min-inc-deg`.
///
/// ```
/// use magfix_cli::opts::MIN_INC_DEG;
/// assert_eq!(MIN_INC_DEG.to_string(), "[0, 90) degrees");
/// assert_eq!(MIN_INC_DEG.parse("0"), Ok(0.0));
/// assert!(MIN_INC_DEG.parse("-0.9").is_err());
/// assert!(MIN_INC_DEG.parse("90").is_err());
/// ```
pub const MIN_INC_DEG: Real = Real::closed_open(0.0, 90.0, "degrees");
/// `--tol-g-mg`: up to 1 g.
///
/// ```
/// use magfix_cli::opts::TOL_G_MG;
/// assert_eq!(TOL_G_MG.to_string(), "(0, 1000] mg");
/// assert!(TOL_G_MG.parse("0").is_err());
/// assert_eq!(TOL_G_MG.parse("1000"), Ok(1000.0));
/// assert!(TOL_G_MG.parse("1010").is_err());
/// ```
pub const TOL_G_MG: Real = Real::open_closed(0.0, 1_000.0, "mg");
/// `--tol-b-nt`.
///
/// ```
/// use magfix_cli::opts::TOL_B_NT;
/// assert_eq!(TOL_B_NT.to_string(), "(0, 100000] nT");
/// assert!(TOL_B_NT.parse("0").is_err());
/// assert_eq!(TOL_B_NT.parse("100000"), Ok(100000.0));
/// assert!(TOL_B_NT.parse("101000").is_err());
/// ```
pub const TOL_B_NT: Real = Real::open_closed(0.0, 100_000.0, "nT");
/// `--tol-dip-deg`.
///
/// ```
/// use magfix_cli::opts::TOL_DIP_DEG;
/// assert_eq!(TOL_DIP_DEG.to_string(), "(0, 90] degrees");
/// assert!(TOL_DIP_DEG.parse("0").is_err());
/// assert_eq!(TOL_DIP_DEG.parse("90"), Ok(90.0));
/// assert!(TOL_DIP_DEG.parse("90.9").is_err());
/// ```
pub const TOL_DIP_DEG: Real = Real::open_closed(0.0, 90.0, "degrees");
/// `--xy-scale-sigma` (a fraction; the library checks the same range,
/// [`magfix::CorrectOptions::validate`]).
///
/// ```
/// use magfix_cli::opts::XY_SCALE_SIGMA;
/// assert_eq!(XY_SCALE_SIGMA.to_string(), "(0, 0.5]");
/// assert!(XY_SCALE_SIGMA.parse("0").is_err());
/// assert_eq!(XY_SCALE_SIGMA.parse("0.5"), Ok(0.5));
/// assert!(XY_SCALE_SIGMA.parse("0.505").is_err());
/// ```
pub const XY_SCALE_SIGMA: Real = Real::open_closed(0.0, 0.5, "");

/// `--reference-sigma-nt`: up to a fifth of the weakest field.
///
/// ```
/// use magfix_cli::opts::REFERENCE_SIGMA_NT;
/// assert_eq!(REFERENCE_SIGMA_NT.to_string(), "(0, 10000] nT");
/// assert!(REFERENCE_SIGMA_NT.parse("0").is_err());
/// assert_eq!(REFERENCE_SIGMA_NT.parse("10000"), Ok(10000.0));
/// assert!(REFERENCE_SIGMA_NT.parse("10100").is_err());
/// ```
pub const REFERENCE_SIGMA_NT: Real = Real::open_closed(0.0, 10_000.0, "nT");
/// `--reference-dip-sigma-deg`.
///
/// ```
/// use magfix_cli::opts::REFERENCE_SIGMA_DIP_DEG;
/// assert_eq!(REFERENCE_SIGMA_DIP_DEG.to_string(), "(0, 10] degrees");
/// assert!(REFERENCE_SIGMA_DIP_DEG.parse("0").is_err());
/// assert_eq!(REFERENCE_SIGMA_DIP_DEG.parse("10"), Ok(10.0));
/// assert!(REFERENCE_SIGMA_DIP_DEG.parse("10.1").is_err());
/// ```
pub const REFERENCE_SIGMA_DIP_DEG: Real = Real::open_closed(0.0, 10.0, "degrees");

/// `report --max-points`.
///
/// ```
/// use magfix_cli::opts::MAX_POINTS;
/// assert_eq!(MAX_POINTS.to_string(), "[100, 1000000]");
/// assert_eq!(MAX_POINTS.parse("100"), Ok(100));
/// assert_eq!(MAX_POINTS.parse("1000000"), Ok(1000000));
/// assert!(MAX_POINTS.parse("99").is_err());
/// assert!(MAX_POINTS.parse("1000001").is_err());
/// ```
pub const MAX_POINTS: Count<usize> = Count::new(100, 1_000_000, "");
/// `report --figure-groups`: at most the groups the summary table lists.
///
/// ```
/// use magfix_cli::opts::FIGURE_GROUPS;
/// assert_eq!(FIGURE_GROUPS.to_string(), "[0, 10000]");
/// assert_eq!(FIGURE_GROUPS.parse("0"), Ok(0));
/// assert_eq!(FIGURE_GROUPS.parse("10000"), Ok(10000));
/// assert!(FIGURE_GROUPS.parse("10001").is_err());
/// ```
pub const FIGURE_GROUPS: Count<usize> = Count::new(0, 10_000, "");

/// `simulate --seed`: any 64-bit value.
///
/// ```
/// use magfix_cli::opts::SEED;
/// assert_eq!(SEED.to_string(), "[0, 18446744073709551615]");
/// assert_eq!(SEED.parse("0"), Ok(0));
/// assert_eq!(SEED.parse("18446744073709551615"), Ok(18446744073709551615));
/// assert!(SEED.parse("18446744073709551616").is_err());
/// ```
pub const SEED: Count<u64> = Count::new(0, u64::MAX, "");
/// `simulate --field-nt`.
///
/// ```
/// use magfix_cli::opts::SIM_FIELD_NT;
/// assert_eq!(SIM_FIELD_NT.to_string(), "[1000, 100000] nT");
/// assert_eq!(SIM_FIELD_NT.parse("1000"), Ok(1000.0));
/// assert!(SIM_FIELD_NT.parse("500").is_err());
/// assert_eq!(SIM_FIELD_NT.parse("100000"), Ok(100000.0));
/// assert!(SIM_FIELD_NT.parse("100990").is_err());
/// ```
pub const SIM_FIELD_NT: Real = Real::closed(sim::FIELD_NT.0, sim::FIELD_NT.1, "nT");
/// `simulate --dip-deg`.
///
/// ```
/// use magfix_cli::opts::SIM_DIP_DEG;
/// assert_eq!(SIM_DIP_DEG.to_string(), "[-90, 90] degrees");
/// assert_eq!(SIM_DIP_DEG.parse("-90"), Ok(-90.0));
/// assert!(SIM_DIP_DEG.parse("-91.8").is_err());
/// assert_eq!(SIM_DIP_DEG.parse("90"), Ok(90.0));
/// assert!(SIM_DIP_DEG.parse("91.8").is_err());
/// ```
pub const SIM_DIP_DEG: Real = Real::closed(-90.0, 90.0, "degrees");
/// `--hard-iron-nt`, `--disturbed-ned-nt`: each component.
///
/// ```
/// use magfix_cli::opts::HARD_IRON_NT;
/// assert_eq!(HARD_IRON_NT.to_string(), "3 numbers, each [-100000, 100000] nT");
/// assert_eq!(HARD_IRON_NT.parse("-100000,-100000,-100000"), Ok([-100000.0; 3]));
/// assert!(HARD_IRON_NT.parse("-100000,-100000,102000").is_err());
/// ```
pub const HARD_IRON_NT: RealList<3> = RealList {
    each: Real::closed(-sim::MAX_OFFSET_NT, sim::MAX_OFFSET_NT, "nT"),
    ordered: false,
};
/// `--disturbed-ned-nt`.
///
/// ```
/// use magfix_cli::opts::DISTURBED_NED_NT;
/// assert_eq!(DISTURBED_NED_NT.to_string(), "3 numbers, each [-100000, 100000] nT");
/// assert_eq!(DISTURBED_NED_NT.parse("-100000,-100000,-100000"), Ok([-100000.0; 3]));
/// assert!(DISTURBED_NED_NT.parse("-100000,-100000,102000").is_err());
/// ```
pub const DISTURBED_NED_NT: RealList<3> = HARD_IRON_NT;
/// `simulate rotation --earth-field-nt`.
///
/// ```
/// use magfix_cli::opts::EARTH_FIELD_NT;
/// assert_eq!(EARTH_FIELD_NT.to_string(), "3 numbers, each [-100000, 100000] nT");
/// assert_eq!(EARTH_FIELD_NT.parse("-100000,-100000,-100000"), Ok([-100000.0; 3]));
/// assert!(EARTH_FIELD_NT.parse("-100000,-100000,102000").is_err());
/// ```
pub const EARTH_FIELD_NT: RealList<3> = HARD_IRON_NT;
/// `--hard-iron-radial-max-nt`.
///
/// ```
/// use magfix_cli::opts::HARD_IRON_RADIAL_MAX_NT;
/// assert_eq!(HARD_IRON_RADIAL_MAX_NT.to_string(), "[0, 100000] nT");
/// assert_eq!(HARD_IRON_RADIAL_MAX_NT.parse("0"), Ok(0.0));
/// assert!(HARD_IRON_RADIAL_MAX_NT.parse("-1000").is_err());
/// assert_eq!(HARD_IRON_RADIAL_MAX_NT.parse("100000"), Ok(100000.0));
/// assert!(HARD_IRON_RADIAL_MAX_NT.parse("101000").is_err());
/// ```
pub const HARD_IRON_RADIAL_MAX_NT: Real = Real::closed(0.0, sim::MAX_OFFSET_NT, "nT");
/// `--hard-iron-axial-range-nt`.
///
/// ```
/// use magfix_cli::opts::HARD_IRON_AXIAL_RANGE_NT;
/// assert_eq!(HARD_IRON_AXIAL_RANGE_NT.to_string(), "2 numbers, each [-100000, 100000] nT, MIN <= MAX");
/// assert_eq!(HARD_IRON_AXIAL_RANGE_NT.parse("-100000,-100000"), Ok([-100000.0; 2]));
/// assert!(HARD_IRON_AXIAL_RANGE_NT.parse("-100000,102000").is_err());
/// ```
pub const HARD_IRON_AXIAL_RANGE_NT: RealList<2> = RealList {
    each: Real::closed(-sim::MAX_OFFSET_NT, sim::MAX_OFFSET_NT, "nT"),
    ordered: true,
};
/// `--soft-iron-scale`.
///
/// ```
/// use magfix_cli::opts::SOFT_IRON_SCALE;
/// assert_eq!(SOFT_IRON_SCALE.to_string(), "2 numbers, each [0.5, 2]");
/// assert_eq!(SOFT_IRON_SCALE.parse("0.5,0.5"), Ok([0.5; 2]));
/// assert!(SOFT_IRON_SCALE.parse("0.5,2.015").is_err());
/// ```
pub const SOFT_IRON_SCALE: RealList<2> = RealList {
    each: Real::closed(sim::SOFT_IRON_SCALE.0, sim::SOFT_IRON_SCALE.1, ""),
    ordered: false,
};
/// `--soft-iron-cross`.
///
/// ```
/// use magfix_cli::opts::SOFT_IRON_CROSS;
/// assert_eq!(SOFT_IRON_CROSS.to_string(), "[-0.5, 0.5]");
/// assert_eq!(SOFT_IRON_CROSS.parse("-0.5"), Ok(-0.5));
/// assert!(SOFT_IRON_CROSS.parse("-0.51").is_err());
/// assert_eq!(SOFT_IRON_CROSS.parse("0.5"), Ok(0.5));
/// assert!(SOFT_IRON_CROSS.parse("0.51").is_err());
/// ```
pub const SOFT_IRON_CROSS: Real =
    Real::closed(-sim::MAX_SOFT_IRON_CROSS, sim::MAX_SOFT_IRON_CROSS, "");
/// `--noise-nt`.
///
/// ```
/// use magfix_cli::opts::NOISE_NT;
/// assert_eq!(NOISE_NT.to_string(), "[0, 10000] nT");
/// assert_eq!(NOISE_NT.parse("0"), Ok(0.0));
/// assert!(NOISE_NT.parse("-100").is_err());
/// assert_eq!(NOISE_NT.parse("10000"), Ok(10000.0));
/// assert!(NOISE_NT.parse("10100").is_err());
/// ```
pub const NOISE_NT: Real = Real::closed(0.0, sim::MAX_NOISE_NT, "nT");
/// `--noise-g`.
///
/// ```
/// use magfix_cli::opts::NOISE_G;
/// assert_eq!(NOISE_G.to_string(), "[0, 0.1] g");
/// assert_eq!(NOISE_G.parse("0"), Ok(0.0));
/// assert!(NOISE_G.parse("-0.001").is_err());
/// assert_eq!(NOISE_G.parse("0.1"), Ok(0.1));
/// assert!(NOISE_G.parse("0.101").is_err());
/// ```
pub const NOISE_G: Real = Real::closed(0.0, sim::MAX_NOISE_G, "g");
/// `--spike-fraction`.
///
/// ```
/// use magfix_cli::opts::SPIKE_FRACTION;
/// assert_eq!(SPIKE_FRACTION.to_string(), "[0, 1]");
/// assert_eq!(SPIKE_FRACTION.parse("0"), Ok(0.0));
/// assert!(SPIKE_FRACTION.parse("-0.01").is_err());
/// assert_eq!(SPIKE_FRACTION.parse("1"), Ok(1.0));
/// assert!(SPIKE_FRACTION.parse("1.01").is_err());
/// ```
pub const SPIKE_FRACTION: Real = Real::closed(0.0, 1.0, "");
/// `--spike-nt`, `--burst-nt`.
///
/// ```
/// use magfix_cli::opts::SPIKE_NT;
/// assert_eq!(SPIKE_NT.to_string(), "2 numbers, each [0, 100000] nT, MIN <= MAX");
/// assert_eq!(SPIKE_NT.parse("0,0"), Ok([0.0; 2]));
/// assert!(SPIKE_NT.parse("0,101000").is_err());
/// ```
pub const SPIKE_NT: RealList<2> = RealList {
    each: Real::closed(0.0, sim::MAX_OFFSET_NT, "nT"),
    ordered: true,
};
/// `--burst-nt`.
///
/// ```
/// use magfix_cli::opts::BURST_NT;
/// assert_eq!(BURST_NT.to_string(), "2 numbers, each [0, 100000] nT, MIN <= MAX");
/// assert_eq!(BURST_NT.parse("0,0"), Ok([0.0; 2]));
/// assert!(BURST_NT.parse("0,101000").is_err());
/// ```
pub const BURST_NT: RealList<2> = SPIKE_NT;
/// `--bursts` (and bursts × burst length at most the rows).
///
/// ```
/// use magfix_cli::opts::BURSTS;
/// assert_eq!(BURSTS.to_string(), "[0, 2000000]");
/// assert_eq!(BURSTS.parse("0"), Ok(0));
/// assert_eq!(BURSTS.parse("2000000"), Ok(2000000));
/// assert!(BURSTS.parse("2000001").is_err());
/// ```
pub const BURSTS: Count<usize> = Count::new(0, MAX_ROWS as u64, "");
/// `--burst-len`.
///
/// ```
/// use magfix_cli::opts::BURST_LEN;
/// assert_eq!(BURST_LEN.to_string(), "[1, 2000000] samples");
/// assert_eq!(BURST_LEN.parse("1"), Ok(1));
/// assert_eq!(BURST_LEN.parse("2000000"), Ok(2000000));
/// assert!(BURST_LEN.parse("0").is_err());
/// assert!(BURST_LEN.parse("2000001").is_err());
/// ```
pub const BURST_LEN: Count<usize> = Count::new(1, MAX_ROWS as u64, "samples");
/// `rotation --inc-deg`.
///
/// ```
/// use magfix_cli::opts::SIM_INC_DEG;
/// assert_eq!(SIM_INC_DEG.to_string(), "(0, 180) degrees");
/// assert!(SIM_INC_DEG.parse("0").is_err());
/// assert!(SIM_INC_DEG.parse("180").is_err());
/// ```
pub const SIM_INC_DEG: Real = Real::open(0.0, 180.0, "degrees");
/// `rotation --azimuths-deg`, each.
///
/// ```
/// use magfix_cli::opts::SIM_AZIMUTH_DEG;
/// assert_eq!(SIM_AZIMUTH_DEG.to_string(), "[0, 360) degrees");
/// assert_eq!(SIM_AZIMUTH_DEG.parse("0"), Ok(0.0));
/// assert!(SIM_AZIMUTH_DEG.parse("-3.6").is_err());
/// assert!(SIM_AZIMUTH_DEG.parse("360").is_err());
/// ```
pub const SIM_AZIMUTH_DEG: Real = Real::closed_open(0.0, 360.0, "degrees");
/// `rotation --toolface-step-deg` (and the rows at most [`MAX_ROWS`]).
///
/// ```
/// use magfix_cli::opts::TOOLFACE_STEP_DEG;
/// assert_eq!(TOOLFACE_STEP_DEG.to_string(), "(0, 360] degrees");
/// assert!(TOOLFACE_STEP_DEG.parse("0").is_err());
/// assert_eq!(TOOLFACE_STEP_DEG.parse("360"), Ok(360.0));
/// assert!(TOOLFACE_STEP_DEG.parse("363.6").is_err());
/// ```
pub const TOOLFACE_STEP_DEG: Real = Real::open_closed(0.0, 360.0, "degrees");
/// `rotation --toolface-start-deg`.
///
/// ```
/// use magfix_cli::opts::TOOLFACE_START_DEG;
/// assert_eq!(TOOLFACE_START_DEG.to_string(), "[-360, 360] degrees");
/// assert_eq!(TOOLFACE_START_DEG.parse("-360"), Ok(-360.0));
/// assert!(TOOLFACE_START_DEG.parse("-367.2").is_err());
/// assert_eq!(TOOLFACE_START_DEG.parse("360"), Ok(360.0));
/// assert!(TOOLFACE_START_DEG.parse("367.2").is_err());
/// ```
pub const TOOLFACE_START_DEG: Real = Real::closed(-360.0, 360.0, "degrees");
/// `rotation --samples-per-station`.
///
/// ```
/// use magfix_cli::opts::SAMPLES_PER_STATION;
/// assert_eq!(SAMPLES_PER_STATION.to_string(), "[1, 2000000]");
/// assert_eq!(SAMPLES_PER_STATION.parse("1"), Ok(1));
/// assert_eq!(SAMPLES_PER_STATION.parse("2000000"), Ok(2000000));
/// assert!(SAMPLES_PER_STATION.parse("0").is_err());
/// assert!(SAMPLES_PER_STATION.parse("2000001").is_err());
/// ```
pub const SAMPLES_PER_STATION: Count<usize> = Count::new(1, MAX_ROWS as u64, "");
/// `well --stations`.
///
/// ```
/// use magfix_cli::opts::STATIONS;
/// assert_eq!(STATIONS.to_string(), "[1, 2000000]");
/// assert_eq!(STATIONS.parse("1"), Ok(1));
/// assert_eq!(STATIONS.parse("2000000"), Ok(2000000));
/// assert!(STATIONS.parse("0").is_err());
/// assert!(STATIONS.parse("2000001").is_err());
/// ```
pub const STATIONS: Count<usize> = Count::new(1, MAX_ROWS as u64, "");
/// `well --runs` (and at most the stations).
///
/// ```
/// use magfix_cli::opts::RUNS;
/// assert_eq!(RUNS.to_string(), "[1, 2000000]");
/// assert_eq!(RUNS.parse("1"), Ok(1));
/// assert_eq!(RUNS.parse("2000000"), Ok(2000000));
/// assert!(RUNS.parse("0").is_err());
/// assert!(RUNS.parse("2000001").is_err());
/// ```
pub const RUNS: Count<usize> = Count::new(1, MAX_ROWS as u64, "");
/// `well --md-start-m`.
///
/// ```
/// use magfix_cli::opts::MD_START_M;
/// assert_eq!(MD_START_M.to_string(), "[0, 100000] m");
/// assert_eq!(MD_START_M.parse("0"), Ok(0.0));
/// assert!(MD_START_M.parse("-1000").is_err());
/// assert_eq!(MD_START_M.parse("100000"), Ok(100000.0));
/// assert!(MD_START_M.parse("101000").is_err());
/// ```
pub const MD_START_M: Real = Real::closed(0.0, sim::MAX_MD_M, "m");
/// `well --md-step-m`.
///
/// ```
/// use magfix_cli::opts::MD_STEP_M;
/// assert_eq!(MD_STEP_M.to_string(), "(0, 1000] m");
/// assert!(MD_STEP_M.parse("0").is_err());
/// assert_eq!(MD_STEP_M.parse("1000"), Ok(1000.0));
/// assert!(MD_STEP_M.parse("1010").is_err());
/// ```
pub const MD_STEP_M: Real = Real::open_closed(0.0, sim::MAX_MD_STEP_M, "m");
/// `well --start-inc-deg`, `--max-inc-deg`.
///
/// ```
/// use magfix_cli::opts::WELL_INC_DEG;
/// assert_eq!(WELL_INC_DEG.to_string(), "[0, 180] degrees");
/// assert_eq!(WELL_INC_DEG.parse("0"), Ok(0.0));
/// assert!(WELL_INC_DEG.parse("-1.8").is_err());
/// assert_eq!(WELL_INC_DEG.parse("180"), Ok(180.0));
/// assert!(WELL_INC_DEG.parse("181.8").is_err());
/// ```
pub const WELL_INC_DEG: Real = Real::closed(0.0, 180.0, "degrees");
/// `well --build-deg-per-30m`, `--turn-deg-per-30m`.
///
/// ```
/// use magfix_cli::opts::RATE_DEG_PER_30M;
/// assert_eq!(RATE_DEG_PER_30M.to_string(), "[-30, 30] degrees per 30 m");
/// assert_eq!(RATE_DEG_PER_30M.parse("-30"), Ok(-30.0));
/// assert!(RATE_DEG_PER_30M.parse("-30.6").is_err());
/// assert_eq!(RATE_DEG_PER_30M.parse("30"), Ok(30.0));
/// assert!(RATE_DEG_PER_30M.parse("30.6").is_err());
/// ```
pub const RATE_DEG_PER_30M: Real = Real::closed(
    -sim::MAX_RATE_DEG_PER_30M,
    sim::MAX_RATE_DEG_PER_30M,
    "degrees per 30 m",
);
/// `well --start-azi-deg`.
///
/// ```
/// use magfix_cli::opts::WELL_AZIMUTH_DEG;
/// assert_eq!(WELL_AZIMUTH_DEG.to_string(), "[0, 360) degrees");
/// assert_eq!(WELL_AZIMUTH_DEG.parse("0"), Ok(0.0));
/// assert!(WELL_AZIMUTH_DEG.parse("-3.6").is_err());
/// assert!(WELL_AZIMUTH_DEG.parse("360").is_err());
/// ```
pub const WELL_AZIMUTH_DEG: Real = Real::closed_open(0.0, 360.0, "degrees");
/// `well --disturbed-stations`, `--disturbed-start` (within the stations).
///
/// ```
/// use magfix_cli::opts::DISTURBED_STATIONS;
/// assert_eq!(DISTURBED_STATIONS.to_string(), "[0, 2000000]");
/// assert_eq!(DISTURBED_STATIONS.parse("0"), Ok(0));
/// assert_eq!(DISTURBED_STATIONS.parse("2000000"), Ok(2000000));
/// assert!(DISTURBED_STATIONS.parse("2000001").is_err());
/// ```
pub const DISTURBED_STATIONS: Count<usize> = Count::new(0, MAX_ROWS as u64, "");

// `magfix survey`.

/// `survey --gravity-mps2`: the Earth's gravity anywhere a well is drilled
/// (9.78 at the equator to 9.83 m/s² at the poles), with a margin.
///
/// ```
/// use magfix_cli::opts::GRAVITY_MPS2;
/// assert_eq!(GRAVITY_MPS2.to_string(), "[9.7, 9.9] m/s^2");
/// assert_eq!(GRAVITY_MPS2.parse("9.7"), Ok(9.7));
/// assert!(GRAVITY_MPS2.parse("4.85").is_err());
/// assert_eq!(GRAVITY_MPS2.parse("9.9"), Ok(9.9));
/// assert!(GRAVITY_MPS2.parse("9.902").is_err());
/// ```
pub const GRAVITY_MPS2: Real = Real::closed(9.7, 9.9, "m/s^2");
/// `survey --tie-on MD,TVD,N,E`, each, in the survey's length unit.
///
/// ```
/// use magfix_cli::opts::TIE_ON;
/// assert_eq!(TIE_ON.to_string(), "4 numbers, each [-1000000, 1000000] (survey length unit)");
/// assert_eq!(TIE_ON.parse("-1000000,-1000000,-1000000,-1000000"), Ok([-1000000.0; 4]));
/// assert!(TIE_ON.parse("-1000000,-1000000,-1000000,1020000").is_err());
/// ```
pub const TIE_ON: RealList<4> = RealList {
    each: Real::closed(-1.0e6, 1.0e6, "(survey length unit)"),
    ordered: false,
};
/// `survey --vs-azimuth-deg`.
///
/// ```
/// use magfix_cli::opts::VS_AZIMUTH_DEG;
/// assert_eq!(VS_AZIMUTH_DEG.to_string(), "[0, 360) degrees");
/// assert_eq!(VS_AZIMUTH_DEG.parse("0"), Ok(0.0));
/// assert!(VS_AZIMUTH_DEG.parse("-3.6").is_err());
/// assert!(VS_AZIMUTH_DEG.parse("360").is_err());
/// ```
pub const VS_AZIMUTH_DEG: Real = Real::closed_open(0.0, 360.0, "degrees");
/// `survey --sigma` and `report --sigma`: the ellipses' number of standard deviations.
///
/// ```
/// use magfix_cli::opts::SIGMA;
/// assert_eq!(SIGMA.to_string(), "(0, 10]");
/// assert!(SIGMA.parse("0").is_err());
/// assert_eq!(SIGMA.parse("10"), Ok(10.0));
/// assert!(SIGMA.parse("10.1").is_err());
/// ```
pub const SIGMA: Real = Real::open_closed(0.0, 10.0, "");
