//! Synthetic surveys with known truth (see `magfix simulate`).
//!
//! Two geometries:
//! - [`simulate_rotation`]: the source paper's bench experiment — a fixed
//!   inclination, one group per magnetic azimuth, the toolface swept through
//!   360° in steps, several samples at each toolface station;
//! - [`simulate_well`]: one survey per station along a build-and-turn path
//!   with random toolface, the stations split into BHA runs (groups).
//!
//! Every reading is built from the forward model of `conventions.md`
//! ([`magfix_core::forward`]) and the tool-frame interference model
//! `B = S (B_true + b) + n` ([`magfix_core::Interference`]), with Gaussian
//! sensor noise on G and B, spike outliers (isolated samples), bursts
//! (consecutive bad samples sharing one offset) and earth-frame disturbances
//! (a fixed vector added to the true field, as near casing): for wells at
//! chosen stations ([`Disturbance`]), for rotation tests in every group
//! ([`RotationSpec::earth_field`], the paper's casing on a stand).
//!
//! Deterministic: the same spec and seed give the same numbers. The random
//! draws come from `ChaCha8Rng` seeded with the seed, one ChaCha *stream* per
//! purpose (interference, toolfaces, noise, spikes, bursts), so changing, say,
//! the spike fraction does not change the noise of the other samples.
//!
//! ```
//! use magfix_sim::{simulate_rotation, OutlierKind, RotationSpec};
//! let spec = RotationSpec { azimuths_deg: vec![30.0, 120.0], ..RotationSpec::default() };
//! let sim = simulate_rotation(&spec, 7)?;
//! assert_eq!(sim.rows.len(), 2 * 72 * 10);
//! assert_eq!(sim.groups, ["azi030", "azi120"]);
//! // 0.6 % of 1440 samples drawn as spikes (a burst sample drawn as a spike
//! // too counts as burst) and one burst of 6 samples.
//! let overwritten = sim.truth.iter().filter(|t| t.was_spike).count();
//! assert_eq!(sim.params.n_spikes + overwritten, 9);
//! assert_eq!(sim.params.n_burst_samples, 6);
//! assert!(sim.truth.iter().any(|t| t.kind == OutlierKind::Spike));
//! assert_eq!(simulate_rotation(&spec, 7)?, sim);
//! # Ok::<(), magfix_sim::SimError>(())
//! ```

#![warn(unreachable_pub)]
#![warn(missing_docs)]

/// A [`magfix_core::Reference`] of literal total field (nT) and dip
/// (degrees), checked when compiled: an inline `const` of
/// [`magfix_core::Reference::new_const`], so a value out of range is a
/// compile error and nothing is unwrapped at run time.
macro_rules! const_reference {
    ($total_nt:expr, $dip_deg:expr) => {
        const {
            match magfix_core::Reference::new_const($total_nt, $dip_deg) {
                Some(r) => r,
                None => panic!("reference field out of range"),
            }
        }
    };
}

mod error;
mod generate;
mod limits;
mod output;
mod rotation;
mod sensor;
mod simulate;
mod stations;
#[cfg(test)]
mod tests;
mod well;

pub use error::SimError;
pub use generate::earth_to_tool;
pub use limits::{
    FIELD_NT, MAX_MD_M, MAX_MD_STEP_M, MAX_NOISE_G, MAX_NOISE_NT, MAX_OFFSET_NT,
    MAX_RATE_DEG_PER_30M, MAX_ROWS, MAX_SOFT_IRON_CROSS, SOFT_IRON_SCALE,
};
pub use output::{GroupParams, OutlierKind, SimParams, SimRow, SimSpec, Simulation, TruthRow};
pub use rotation::{EarthField, EarthFrame, RotationSpec, SHARED_IRON_BENCH_AZIMUTHS_DEG};
pub use sensor::{ErrorSpec, HardIronSpec};
pub use simulate::{simulate_rotation, simulate_well};
pub use stations::{
    StationDisturbance, StationReadings, StationSpec, build_and_turn, rotation_attitudes,
    simulate_stations,
};
pub use well::{BhaChange, Disturbance, FieldOffset, Toolface, WellSpec};
