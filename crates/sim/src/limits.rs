//! The limits of a simulation: sizes and parameter ranges a spec must keep
//! to.

use magfix_core::Reference;

/// Largest number of rows a simulation may produce: the simulation is built
/// in memory (about 280 bytes a row with the CLI's CSV buffer: 560 MB peak
/// measured for `magfix simulate rotation` at the limit, with `--truth`). Larger
/// requests are refused with [`SimError::TooManyRows`](super::SimError::TooManyRows) before anything is
/// allocated.
///
/// ```
/// use magfix_sim::{simulate_rotation, RotationSpec, SimError, MAX_ROWS};
/// // 8 groups × 72 stations × MAX_ROWS samples: refused before allocating.
/// let spec = RotationSpec { samples_per_station: MAX_ROWS, ..RotationSpec::default() };
/// assert!(matches!(simulate_rotation(&spec, 1), Err(SimError::TooManyRows { .. })));
/// ```
pub const MAX_ROWS: usize = 2_000_000;

/// Range of the reference's total field, nT: what the Earth's main field can
/// be (about 22 000 to 67 000 nT at the surface) with a wide margin.
///
/// ```
/// use magfix_sim::{simulate_well, WellSpec, FIELD_NT};
/// # use magfix_core::Reference;
/// let mut spec = WellSpec::default();
/// spec.reference = Reference::new(FIELD_NT.1 * 2.0, 65.0)?;
/// assert!(simulate_well(&spec, 1).is_err());
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
pub const FIELD_NT: (f64, f64) = Reference::EARTH_TOTAL_NT;

/// Largest magnitude of any injected offset, nT: each hard-iron component,
/// spike and burst magnitudes, each component of an earth-frame disturbance.
///
/// ```
/// use magfix_sim::{simulate_rotation, ErrorSpec, HardIronSpec, RotationSpec, MAX_OFFSET_NT};
/// let errors = ErrorSpec { hard_iron: HardIronSpec::Fixed([0.0, 0.0, 2.0 * MAX_OFFSET_NT]), ..ErrorSpec::none() };
/// assert!(simulate_rotation(&RotationSpec { errors, ..Default::default() }, 1).is_err());
/// ```
pub const MAX_OFFSET_NT: f64 = 100_000.0;

/// Range of each soft-iron scale factor.
///
/// ```
/// assert_eq!(magfix_sim::SOFT_IRON_SCALE, (0.5, 2.0));
/// ```
pub const SOFT_IRON_SCALE: (f64, f64) = (0.5, 2.0);

/// Largest |soft-iron cross-coupling|.
///
/// ```
/// assert_eq!(magfix_sim::MAX_SOFT_IRON_CROSS, 0.5);
/// ```
pub const MAX_SOFT_IRON_CROSS: f64 = 0.5;

/// Largest magnetometer noise σ, nT.
///
/// ```
/// assert_eq!(magfix_sim::MAX_NOISE_NT, 10_000.0);
/// ```
pub const MAX_NOISE_NT: f64 = 10_000.0;

/// Largest accelerometer noise σ, g.
///
/// ```
/// assert_eq!(magfix_sim::MAX_NOISE_G, 0.1);
/// ```
pub const MAX_NOISE_G: f64 = 0.1;

/// Largest measured depth of the first station of a well, m.
///
/// ```
/// assert_eq!(magfix_sim::MAX_MD_M, 100_000.0);
/// ```
pub const MAX_MD_M: f64 = 100_000.0;

/// Largest measured depth between well stations, m.
///
/// ```
/// assert_eq!(magfix_sim::MAX_MD_STEP_M, 1_000.0);
/// ```
pub const MAX_MD_STEP_M: f64 = 1_000.0;

/// Largest |build| and |turn| rate of a well, degrees per 30 m.
///
/// ```
/// assert_eq!(magfix_sim::MAX_RATE_DEG_PER_30M, 30.0);
/// ```
pub const MAX_RATE_DEG_PER_30M: f64 = 30.0;
