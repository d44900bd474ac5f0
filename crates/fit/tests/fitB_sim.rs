//! Simulated wells for the MSA / short-collar tests and benches (fitB), made
//! by magfix-sim ([`magfix_sim::simulate_stations`]): this file only threads
//! the tests' seeded generator into it and names the results. Included by
//! `tests/msa.rs` and `benches/fit_b.rs` with `#[path]`.
//!
//! `MAGFIX_TEST_SEED=k` (an integer, default 0) is mixed into every seed
//! given to [`rng`] (splitmix64 of both; the seed itself when 0), to rerun
//! the tests on other draws and check that their tolerances are not tuned
//! to one. Not XORed: a loop over `base ^ k`, `k < 16`, would then draw
//! the same 16 seeds for every offset differing only in its low four bits.
#![allow(dead_code)]

use magfix_core::{GUnit, Interference, Reference, Sample, TrueAttitude, Vector3};
use magfix_sim::{StationDisturbance, StationSpec, simulate_stations};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A simulated well: truth, readings with noise only, and readings with
/// noise, tool-frame interference and earth-frame disturbances.
pub struct Well {
    pub truth: Vec<TrueAttitude>,
    /// Noisy readings without interference (the same noise as `meas`).
    pub clean: Vec<Sample>,
    /// Noisy readings with interference and disturbances.
    pub meas: Vec<Sample>,
    /// Indices of the stations with an earth-frame disturbance.
    pub disturbed: Vec<usize>,
}

/// [`magfix_sim::build_and_turn`] seeded from `rng`: inclination and azimuth
/// change linearly from (inc0, azi0) to (inc1, azi0 + turn), one survey per
/// station, toolface uniform random.
pub fn build_and_turn(
    n: usize,
    inc0: f64,
    inc1: f64,
    azi0: f64,
    turn: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<TrueAttitude> {
    magfix_sim::build_and_turn(n, inc0, inc1, azi0, turn, rng.random())
}

/// Tool-frame image of an earth-frame (NED, nT) vector at attitude `att`.
pub fn ned_to_tool(att: &TrueAttitude, ned: &Vector3<f64>) -> Vector3<f64> {
    magfix_sim::earth_to_tool(att) * ned
}

/// [`simulate_stations`] of `truth` in `reference`, seeded from `rng`:
/// Gaussian magnetometer noise `noise_nt` per component (gravity
/// noise-free, in m/s²), interference `interf` and earth-frame disturbances
/// `(station, NED vector)`.
pub fn simulate(
    truth: Vec<TrueAttitude>,
    reference: &Reference,
    interf: &Interference,
    noise_nt: f64,
    disturbances: &[(usize, Vector3<f64>)],
    rng: &mut ChaCha8Rng,
) -> Well {
    let spec = StationSpec {
        g_unit: GUnit::Mps2,
        interference: *interf,
        noise_nt,
        disturbances: disturbances
            .iter()
            .map(|(station, d)| StationDisturbance {
                station: *station,
                ned_nt: (*d).into(),
            })
            .collect(),
        ..StationSpec::new(*reference)
    };
    let sim = simulate_stations(&truth, &spec, rng.random()).expect("a valid simulation");
    Well {
        truth,
        clean: sim.clean,
        meas: sim.meas,
        disturbed: disturbances.iter().map(|d| d.0).collect(),
    }
}

/// The tests' generator for `seed` (mixed with `MAGFIX_TEST_SEED`).
pub fn rng(seed: u64) -> ChaCha8Rng {
    let offset = std::env::var("MAGFIX_TEST_SEED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(0);
    ChaCha8Rng::seed_from_u64(mix_seed(seed, offset))
}

#[path = "common/seed.rs"]
mod seed;
pub use seed::mix_seed;

/// Signed azimuth difference wrapped to (−180, 180].
pub fn dazi(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}
