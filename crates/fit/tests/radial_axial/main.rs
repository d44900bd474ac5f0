//! Tests of the radial (ellipse), axial (single-axis MSA), joint and robust
//! fits on synthetic rotation tests made with magfix-core's forward model.
//!
//! Every rotation test is simulated by magfix-sim
//! ([`magfix_sim::simulate_stations`]): a tool at fixed inclination and
//! azimuth rotated through 72 toolface stations 5° apart, several samples per
//! station, `B = S (B_true + b) + n` with Gaussian noise `n` on B (nT) and G
//! (g). The "clean" twin of each dataset has the *same* noise but no
//! interference: its azimuth error is the noise floor a perfect correction
//! could reach. The ellipse tests take points of a given ellipse
//! (`ellipse_points`): the fitter's input in its own terms.

#![allow(clippy::needless_range_loop)] // index loops over x/y/z read clearer here

use magfix_core::{
    Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3, azimuth_deg, forward,
};
use magfix_fit::FitError;
use magfix_fit::axial::{AxialFit, AxialOptions, FieldReference, fit_axial};
use magfix_fit::ellipse::{
    EllipseChecks, EllipseRejection, GapSource, RadialCorrection, RadialTarget, fit_ellipse,
    fit_ellipse_checked, fit_ellipse_samples, largest_angular_gap_about_deg,
    largest_toolface_gap_deg,
};
use magfix_fit::joint::{JointFit, JointOptions, ScaleMode, fit_joint};
use magfix_fit::robust::{RejectReason, RobustOptions, RobustTermination, robust_joint};
use magfix_sim::{StationSpec, rotation_attitudes, simulate_stations};
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Noise of the magnetometers, nT per axis (the task's ~20 nT).
const SIGMA_B: f64 = 20.0;
/// Noise of the accelerometers, g per axis (0.2 mg: a good MWD package).
const SIGMA_G: f64 = 2e-4;

struct Data {
    meas: Vec<Sample>,
    clean: Vec<Sample>,
}

/// A rotation test from magfix-sim: `stations` toolfaces 360°/stations
/// apart, `per` samples each, at (inc, azi), noise [`SIGMA_B`] and
/// [`SIGMA_G`].
fn rotation(
    inc: f64,
    azi: f64,
    r: &Reference,
    interf: &Interference,
    per: usize,
    stations: usize,
    seed: u64,
) -> Data {
    let spec = StationSpec {
        interference: *interf,
        noise_nt: SIGMA_B,
        noise_g: SIGMA_G,
        samples_per_station: per,
        ..StationSpec::new(*r)
    };
    let sim = simulate_stations(&rotation_attitudes(inc, azi, stations), &spec, seeded(seed))
        .expect("a valid simulation");
    Data {
        meas: sim.meas,
        clean: sim.clean,
    }
}

/// `MAGFIX_TEST_SEED=k` (default 0): the tests rerun on other draws.
fn seed_offset() -> u64 {
    std::env::var("MAGFIX_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

/// The seed a simulation uses for the test's `seed` under
/// [`seed_offset`]: `seed` itself without an offset (the documented
/// draws), otherwise [`mix_seed`] of both. Not `seed ^ offset`: a test
/// looping over `base ^ k`, `k < 16`, would draw the same 16 seeds for
/// every offset differing only in its low four bits.
fn seeded(seed: u64) -> u64 {
    mix_seed(seed, seed_offset())
}

#[path = "../common/seed.rs"]
mod seed;
use seed::mix_seed;

/// RMS azimuth error (degrees) of corrected samples against the truth.
fn az_rms(samples: &[Sample], correct: impl Fn(&Sample) -> Vector3<f64>, azi: f64) -> f64 {
    let mut acc = 0.0;
    for s in samples {
        let a = azimuth_deg(&s.g, &correct(s)).unwrap();
        let d = (a - azi + 180.0).rem_euclid(360.0) - 180.0;
        acc += d * d;
    }
    (acc / samples.len() as f64).sqrt()
}

fn sym_soft(sxx: f64, sxy: f64, syy: f64) -> Matrix3<f64> {
    Matrix3::new(sxx, sxy, 0.0, sxy, syy, 0.0, 0.0, 0.0, 1.0)
}

/// The paper's chain: ellipse → circle of radius √(ab), then ΔBz against
/// the external reference.
fn paper_chain(meas: &[Sample], r: &Reference) -> Result<(RadialCorrection, AxialFit), FitError> {
    let e = fit_ellipse_samples(meas, None, &EllipseChecks::default())?;
    let rc = RadialCorrection::from_ellipse(&e, RadialTarget::GeometricMean)?;
    let ax = fit_axial(
        meas,
        None,
        Some(&rc),
        &FieldReference::External(*r),
        &AxialOptions::default(),
    )?;
    Ok((rc, ax))
}

fn paper_correct(rc: &RadialCorrection, ax: &AxialFit, b: &Vector3<f64>) -> Vector3<f64> {
    let [x, y] = rc.apply([b.x, b.y]);
    Vector3::new(x, y, b.z - ax.delta_bz_nt)
}

/// Points of an ellipse (centre c, semi-axes a, b, angle t) at parameter
/// angles `u_deg`, plus isotropic Gaussian noise σ.
fn ellipse_points(
    c: [f64; 2],
    a: f64,
    b: f64,
    t: f64,
    u_deg: &[f64],
    sigma: f64,
    seed: u64,
) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nd = Normal::new(0.0, sigma.max(1e-300)).unwrap();
    u_deg
        .iter()
        .map(|u| {
            let u = u.to_radians();
            let (x, y) = (a * u.cos(), b * u.sin());
            let (nx, ny) = if sigma > 0.0 {
                (nd.sample(&mut rng), nd.sample(&mut rng))
            } else {
                (0.0, 0.0)
            };
            [
                c[0] + x * t.cos() - y * t.sin() + nx,
                c[1] + x * t.sin() + y * t.cos() + ny,
            ]
        })
        .collect()
}

fn full_turn(n: usize) -> Vec<f64> {
    (0..n).map(|k| 360.0 * k as f64 / n as f64).collect()
}

fn task_interference() -> Interference {
    // Soft iron 3 % (x scale), 2 % (y) with 1.2 % cross-coupling; hard iron
    // ±800 nT radial, 1500 nT axial (the task's ranges).
    Interference::new(
        Vector3::new(780.0, -640.0, 1500.0),
        sym_soft(1.03, 0.012, 1.02),
    )
}

/// `|cos I cos D − sin I cos A sin D|`: distance of the tool axis from the
/// plane of the field and magnetic east (joint fit's singular set).
fn joint_singularity(inc: f64, azi: f64, dip: f64) -> f64 {
    let (i, a, d) = (inc.to_radians(), azi.to_radians(), dip.to_radians());
    (i.cos() * d.cos() - i.sin() * a.cos() * d.sin()).abs()
}

/// `√(cos²I + sin²I cos²A)`: the axial fit's conditioning.
fn axial_conditioning(inc: f64, azi: f64) -> f64 {
    let (i, a) = (inc.to_radians(), azi.to_radians());
    (i.cos().powi(2) + (i.sin() * a.cos()).powi(2)).sqrt()
}

// One test binary, a module per fit.
mod axial;
mod ellipse;
mod joint;
mod properties;
mod robust;
