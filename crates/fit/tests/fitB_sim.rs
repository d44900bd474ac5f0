//! Simulated wells for the MSA / short-collar tests and benches (fitB).
//! Included by `tests/msa.rs` and `benches/fit_b.rs` with `#[path]`; as a
//! test target of its own it only checks the simulator.
#![allow(dead_code)]

use magfix_core::{G_STANDARD, Interference, Reference, Sample, TrueAttitude, Vector3, forward};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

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

/// Build-and-turn path: inclination and azimuth change linearly from
/// (inc0, azi0) to (inc1, azi0 + turn), one survey per station, toolface
/// uniform random.
pub fn build_and_turn(
    n: usize,
    inc0: f64,
    inc1: f64,
    azi0: f64,
    turn: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<TrueAttitude> {
    (0..n)
        .map(|i| {
            let t = if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            TrueAttitude {
                inc_deg: inc0 + (inc1 - inc0) * t,
                azi_deg: magfix_core::wrap_deg(azi0 + turn * t),
                gtf_deg: rng.random_range(0.0..360.0),
            }
        })
        .collect()
}

/// Tool-frame image of an earth-frame (NED, nT) vector at attitude `att`
/// (the simulator's rotation, `magfix_sim::earth_to_tool`).
pub fn ned_to_tool(att: &TrueAttitude, ned: &Vector3<f64>) -> Vector3<f64> {
    magfix_sim::earth_to_tool(att) * ned
}

/// Readings of `truth` in `reference` with Gaussian magnetometer noise
/// `noise_nt` per component (gravity noise-free, in m/s²), interference
/// `interf` and earth-frame disturbances `(station, NED vector)`.
pub fn simulate(
    truth: Vec<TrueAttitude>,
    reference: &Reference,
    interf: &Interference,
    noise_nt: f64,
    disturbances: &[(usize, Vector3<f64>)],
    rng: &mut ChaCha8Rng,
) -> Well {
    let normal = Normal::new(0.0, noise_nt).expect("valid sigma");
    let mut clean = Vec::with_capacity(truth.len());
    let mut meas = Vec::with_capacity(truth.len());
    for (i, att) in truth.iter().enumerate() {
        let s = forward(att, reference, G_STANDARD);
        let noise = Vector3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng));
        let mut b_true = s.b;
        for (k, ned) in disturbances {
            if *k == i {
                b_true += ned_to_tool(att, ned);
            }
        }
        clean.push(Sample::new(s.g, s.b + noise));
        meas.push(Sample::new(s.g, interf.apply(&b_true) + noise));
    }
    Well {
        truth,
        clean,
        meas,
        disturbed: disturbances.iter().map(|d| d.0).collect(),
    }
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Signed azimuth difference wrapped to (−180, 180].
pub fn dazi(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

#[test]
fn ned_rotation_matches_forward_model() {
    // The field itself, (Bh, 0, Bv) in NED, must map to forward()'s B.
    let r = Reference::new(50_000.0, 72.0).unwrap();
    let att = TrueAttitude {
        inc_deg: 60.0,
        azi_deg: 79.0,
        gtf_deg: 30.0,
    };
    let b = ned_to_tool(&att, &Vector3::new(r.bh_nt(), 0.0, r.bv_nt()));
    // 1e-8 nT: double-precision rounding of 5e4 nT products.
    assert!((b - forward(&att, &r, 1.0).b).norm() < 1e-8);
    // An east field seen by a tool heading east is the north field seen by a
    // tool heading north.
    let e = ned_to_tool(
        &TrueAttitude {
            azi_deg: 90.0,
            ..att
        },
        &Vector3::new(0.0, 1.0, 0.0),
    );
    let n = ned_to_tool(
        &TrueAttitude {
            azi_deg: 0.0,
            ..att
        },
        &Vector3::new(1.0, 0.0, 0.0),
    );
    assert!((e - n).norm() < 1e-12);
}
