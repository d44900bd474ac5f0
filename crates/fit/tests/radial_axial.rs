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
    let sim = simulate_stations(
        &rotation_attitudes(inc, azi, stations),
        &spec,
        seed ^ seed_offset(),
    )
    .expect("a valid simulation");
    Data {
        meas: sim.meas,
        clean: sim.clean,
    }
}

/// `MAGFIX_TEST_SEED=k` (default 0) XORed into the simulations' seeds: the
/// tests rerun on other draws.
fn seed_offset() -> u64 {
    std::env::var("MAGFIX_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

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

// ───────────────────────────── ellipse ─────────────────────────────

#[test]
fn ellipse_recovers_known_centre_axes_angle() {
    let (c, a, b, t) = ([350.0, -420.0], 21_000.0, 20_200.0, 25f64.to_radians());
    let n = 720;
    let pts = ellipse_points(c, a, b, t, &full_turn(n), SIGMA_B, 11);
    let f = fit_ellipse(&pts).unwrap();
    let nf = n as f64;
    // Linearised geometric fit of a near-circle with uniform coverage: the
    // distance residual is r(φ) − (R + α cos2φ + β sin2φ + cx cosφ + cy sinφ)
    // with orthogonal basis functions, so σ(cx) = σ(cy) = σ√(2/n),
    // σ(a) = σ(b) = σ√(3/n) (radius σ√(1/n) plus half-difference σ√(2/n)),
    // σ(angle) = ½ σ√(2/n) / ((a − b)/2).
    let s_c = SIGMA_B * (2.0 / nf).sqrt();
    let s_ax = SIGMA_B * (3.0 / nf).sqrt();
    let s_t = 0.5 * SIGMA_B * (2.0 / nf).sqrt() / (0.5 * (a - b));
    // 4σ: a fixed seed either passes or not; 4σ keeps a change of seed from
    // failing with more than ~6e-5 probability per quantity.
    assert!((f.centre[0] - c[0]).abs() < 4.0 * s_c, "{f}");
    assert!((f.centre[1] - c[1]).abs() < 4.0 * s_c, "{f}");
    assert!((f.semi_major_nt - a).abs() < 4.0 * s_ax, "{f}");
    assert!((f.semi_minor_nt - b).abs() < 4.0 * s_ax, "{f}");
    assert!(
        (f.angle_rad - t).abs() < 4.0 * s_t,
        "{} vs {}",
        f.angle_rad,
        t
    );
    // The stated centre σ comes from the fit's own covariance: it must match
    // the closed form up to the residual's sampling error (rms has relative
    // s.e. 1/√(2n) = 2.6 %; 4 of those ≈ 11 %, rounded up to 12 %).
    for k in 0..2 {
        assert!(
            (f.centre_sigma_nt[k] / s_c - 1.0).abs() < 0.12,
            "{:?} vs {s_c}",
            f.centre_sigma_nt
        );
    }
    // RMS geometric residual ≈ σ (the normal component of isotropic noise),
    // within 4 × 1/√(2n).
    assert!(
        (f.rms_residual_nt / SIGMA_B - 1.0).abs() < 4.0 / (2.0 * nf).sqrt(),
        "{}",
        f.rms_residual_nt
    );
    assert_eq!(f.n, n);
    assert_eq!(f.gap_source, GapSource::Centre);
    // 0.5° spacing: every 1° bin is occupied, so the binned gap is only
    // guaranteed < 2° (exact from 2° up, see largest_toolface_gap_deg).
    assert!(f.largest_gap_deg < 2.0, "{}", f.largest_gap_deg);
}

#[test]
fn ellipse_partial_coverage_raises_sigma_and_still_covers_truth() {
    // 270° of toolface (largest gap 90°, accepted by the 100° default).
    let (c, a, b, t) = ([-600.0, 250.0], 18_500.0, 18_000.0, -40f64.to_radians());
    let u: Vec<f64> = (0..540).map(|k| k as f64 * 0.5).collect();
    let tf: Vec<f64> = u.clone();
    let pts = ellipse_points(c, a, b, t, &u, SIGMA_B, 12);
    let f = fit_ellipse_checked(&pts, Some(&tf), &EllipseChecks::default()).unwrap();
    assert_eq!(f.gap_source, GapSource::Gravity);
    assert!((f.largest_gap_deg - 90.5).abs() < 1e-9);
    // With a gap, the centre couples to the radius along the gap's
    // direction (here ≈ −y): that σ exceeds the full-turn value σ√(2/n) for
    // the same n (by ~1.9×; 1.5× asserted), the other stays near it.
    let full = SIGMA_B * (2.0 / pts.len() as f64).sqrt();
    let (s_lo, s_hi) = (
        f.centre_sigma_nt[0].min(f.centre_sigma_nt[1]),
        f.centre_sigma_nt[0].max(f.centre_sigma_nt[1]),
    );
    assert!(
        s_hi > 1.5 * full && s_lo > 0.8 * full,
        "{:?} vs {full}",
        f.centre_sigma_nt
    );
    // The truth lies within 4 stated σ (stated σ reflects the coverage).
    for k in 0..2 {
        assert!(
            (f.centre[k] - c[k]).abs() < 4.0 * f.centre_sigma_nt[k],
            "{f}"
        );
    }
}

#[test]
fn ellipse_rejection_reasons() {
    let checks = EllipseChecks::default();
    let err = |r: Result<_, FitError>| match r {
        Err(FitError::Ellipse(e)) => e,
        other => panic!("expected an ellipse rejection, got {other:?}"),
    };
    // Too few: 5 points determine a conic exactly, 6 are the minimum.
    let five = ellipse_points([0.0, 0.0], 2e4, 2e4, 0.0, &full_turn(5), 0.0, 1);
    assert_eq!(
        err(fit_ellipse(&five)),
        EllipseRejection::TooFewPoints { n: 5, min: 6 }
    );
    let six = ellipse_points([0.0, 0.0], 2e4, 2e4, 0.0, &full_turn(6), 0.0, 1);
    assert!(fit_ellipse(&six).is_ok());
    let strict = EllipseChecks {
        min_points: 10,
        ..checks
    };
    assert_eq!(
        err(fit_ellipse_checked(&six, None, &strict)),
        EllipseRejection::TooFewPoints { n: 6, min: 10 }
    );

    // Coverage: points over 0–250° only (gap 110° > 100°), judged by
    // gravity toolface, and by the positions about the centre without it.
    let u: Vec<f64> = (0..=50).map(|k| k as f64 * 5.0).collect();
    let arc = ellipse_points([100.0, 100.0], 2e4, 2e4, 0.0, &u, SIGMA_B, 2);
    match err(fit_ellipse_checked(&arc, Some(&u), &checks)) {
        EllipseRejection::ToolfaceCoverage {
            largest_gap_deg,
            max_gap_deg,
            gap_source,
        } => {
            assert!((largest_gap_deg - 110.0).abs() < 1e-9);
            assert_eq!((max_gap_deg, gap_source), (100.0, GapSource::Gravity));
        }
        other => panic!("{other:?}"),
    }
    match err(fit_ellipse_checked(&arc, None, &checks)) {
        // About the fitted centre the gap is 110° up to the centre error
        // (a few nT on 20 000 nT: ≪ 1°).
        EllipseRejection::ToolfaceCoverage {
            largest_gap_deg,
            gap_source,
            ..
        } => {
            assert!((largest_gap_deg - 110.0).abs() < 1.0, "{largest_gap_deg}");
            assert_eq!(gap_source, GapSource::Centre);
        }
        other => panic!("{other:?}"),
    }

    // Not an ellipse: collinear points.
    let line: Vec<[f64; 2]> = (0..20)
        .map(|k| [100.0 * k as f64, -50.0 * k as f64 + 3.0])
        .collect();
    assert!(matches!(
        err(fit_ellipse(&line)),
        EllipseRejection::NotAnEllipse { .. }
    ));
    // Nor coincident points.
    assert!(matches!(
        err(fit_ellipse(&[[5.0, 5.0]; 10])),
        EllipseRejection::NotAnEllipse { .. }
    ));

    // Axis ratio 1.5 > 1.2.
    let flat = ellipse_points([0.0, 0.0], 3e4, 2e4, 0.3, &full_turn(72), SIGMA_B, 3);
    match err(fit_ellipse_checked(&flat, None, &checks)) {
        EllipseRejection::AxisRatio { ratio, max } => {
            // σ(ratio) ≈ √2 σ√(3/n)/b ≈ 2e-4: 0.01 is ≫ that.
            assert!((ratio - 1.5).abs() < 0.01, "{ratio}");
            assert_eq!(max, 1.2);
        }
        other => panic!("{other:?}"),
    }

    // Radius: never plausible above 100 000 nT …
    let huge = ellipse_points([0.0, 0.0], 1.5e5, 1.5e5, 0.0, &full_turn(72), SIGMA_B, 4);
    assert!(matches!(
        err(fit_ellipse_checked(&huge, None, &checks)),
        EllipseRejection::Radius { allowed_max_nt, .. } if allowed_max_nt == 100_000.0
    ));
    // … nor below 500 nT …
    let tiny = ellipse_points([0.0, 0.0], 300.0, 300.0, 0.0, &full_turn(72), 1.0, 5);
    assert!(matches!(
        err(fit_ellipse_checked(&tiny, None, &checks)),
        EllipseRejection::Radius { .. }
    ));
    // … and 20 000 nT is not within 10 % of an expected 30 000 nT.
    let ok = ellipse_points([0.0, 0.0], 2e4, 2e4, 0.0, &full_turn(72), SIGMA_B, 6);
    let expect = EllipseChecks {
        expected_radius_nt: Some(30_000.0),
        ..checks
    };
    match err(fit_ellipse_checked(&ok, None, &expect)) {
        EllipseRejection::Radius {
            allowed_min_nt,
            allowed_max_nt,
            ..
        } => {
            assert!(
                (allowed_min_nt - 27_000.0).abs() < 1e-6
                    && (allowed_max_nt - 33_000.0).abs() < 1e-6
            );
        }
        other => panic!("{other:?}"),
    }
    // The same data pass with the right expectation.
    let right = EllipseChecks {
        expected_radius_nt: Some(20_000.0),
        ..checks
    };
    assert!(fit_ellipse_checked(&ok, None, &right).is_ok());
}

#[test]
fn radial_correction_leaves_the_sqrt_det_scale() {
    // Noise-free: the ellipse→circle map recovers the shape exactly but
    // the x–y scale only as √det S — the paper's known weakness.
    let r = Reference::new(48_000.0, 65.0).unwrap();
    let s = sym_soft(1.03, 0.012, 1.02);
    let interf = Interference::new(Vector3::new(700.0, -500.0, 1000.0), s);
    let noiseless: Vec<Sample> = (0..72)
        .map(|k| {
            let t = TrueAttitude {
                inc_deg: 55.0,
                azi_deg: 40.0,
                gtf_deg: 5.0 * k as f64,
            };
            let x = forward(&t, &r, 1.0);
            Sample::new(x.g, interf.apply(&x.b))
        })
        .collect();
    let e = fit_ellipse_samples(&noiseless, None, &EllipseChecks::default()).unwrap();
    let rc = RadialCorrection::from_ellipse(&e, RadialTarget::GeometricMean).unwrap();
    let det = (s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)]).sqrt();
    let x = forward(
        &TrueAttitude {
            inc_deg: 55.0,
            azi_deg: 40.0,
            gtf_deg: 0.0,
        },
        &r,
        1.0,
    );
    let r_true = (x.b.x * x.b.x + x.b.y * x.b.y).sqrt();
    for s in &noiseless {
        let [cx, cy] = rc.apply([s.b.x, s.b.y]);
        let rad = (cx * cx + cy * cy).sqrt();
        // Exact data: only rounding (~1e-12 relative after the scaled fit).
        assert!(
            (rad / r_true - det).abs() < 1e-9,
            "{} vs {det}",
            rad / r_true
        );
    }
    assert!(det - 1.0 > 0.02, "the case must have a real scale error");
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x5eed_0001),
        failure_persistence: None,
        source_file: Some("crates/fit/tests/radial_axial.rs"),
        ..ProptestConfig::default()
    })]

    /// The one-pass binned gap equals the sorted brute force whenever the
    /// gap is ≥ 2° (the documented exactness condition).
    #[test]
    fn toolface_gap_matches_brute_force(angles in prop::collection::vec(-720.0f64..720.0, 2..60)) {
        let mut w: Vec<f64> = angles.iter().map(|a| a.rem_euclid(360.0)).collect();
        w.sort_by(f64::total_cmp);
        let mut brute = w[0] + 360.0 - w[w.len() - 1];
        for p in w.windows(2) {
            brute = brute.max(p[1] - p[0]);
        }
        let g = largest_toolface_gap_deg(&angles);
        if brute >= 2.0 {
            prop_assert!((g - brute).abs() < 1e-9, "{} vs {}", g, brute);
        } else {
            prop_assert!(g <= brute + 1e-9);
        }
        // The same from positions on a circle about its centre.
        let pts: Vec<[f64; 2]> = angles.iter().map(|a| [10.0 + a.to_radians().cos(), a.to_radians().sin()]).collect();
        let g2 = largest_angular_gap_about_deg(&pts, [10.0, 0.0]);
        if brute >= 2.0 {
            prop_assert!((g2 - brute).abs() < 1e-6, "{} vs {}", g2, brute);
        }
    }
}

// ───────────────────────────── axial ─────────────────────────────

#[test]
fn axial_recovers_injected_dbz_with_external_reference() {
    let r = Reference::new(51_000.0, 63.0).unwrap();
    // Hard iron only (S = I): the paper's chain is then unbiased.
    let interf = Interference::new(Vector3::new(-450.0, 620.0, 1234.0), Matrix3::identity());
    let (inc, azi) = (50.0, 130.0);
    let d = rotation(inc, azi, &r, &interf, 10, 72, 21);
    let (_, ax) = paper_chain(&d.meas, &r).unwrap();
    assert!(ax.observable && !ax.self_referenced);
    // Within 3 stated σ (one comparison; seeded).
    assert!(
        (ax.delta_bz_nt - 1234.0).abs() < 3.0 * ax.sigma_nt,
        "{} ± {}",
        ax.delta_bz_nt,
        ax.sigma_nt
    );
    // The conditioning is the documented closed form √(cos²I + sin²I cos²A)
    // (to the noise in the sensitivities, ~σ/F ≈ 4e-4).
    let (i, a) = (inc.to_radians(), azi.to_radians());
    let c = (i.cos().powi(2) + (i.sin() * a.cos()).powi(2)).sqrt();
    assert!(
        (ax.conditioning - c).abs() < 2e-3,
        "{} vs {c}",
        ax.conditioning
    );
    // … and σ the closed form s/(c √n) with s² the per-component residual
    // variance, here σ_B² + F²σ_G²/2 (see v_noise below), up to the
    // sampling error of s (relative s.e. 1/√(2·2n) ≈ 1.9 %; 8 %).
    let n = d.meas.len() as f64;
    let s_res = (SIGMA_B * SIGMA_B + 0.5 * (r.total_nt() * SIGMA_G).powi(2)).sqrt();
    let expect = s_res / (c * n.sqrt());
    assert!(
        (ax.sigma_nt / expect - 1.0).abs() < 0.08,
        "{} vs {expect}",
        ax.sigma_nt
    );
    // V fell from the raw level to the noise level: 2σ_B² from the
    // magnetometers plus F²σ_G² from the accelerometers (a gravity error
    // δθ moves Bv by Bh δθ and Bh by −Bv δθ), within 4 × its relative s.e.
    // 1/√n.
    let v_noise = 2.0 * SIGMA_B * SIGMA_B + (r.total_nt() * SIGMA_G).powi(2);
    assert!(
        ax.v_before > 1e5 && (ax.v_after / v_noise - 1.0).abs() < 4.0 / n.sqrt(),
        "{}",
        ax.v_after
    );
    assert_eq!(ax.curve.len(), AxialOptions::default().curve_points);
    let vmin = ax.curve.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert!(
        vmin >= ax.v_after * (1.0 - 1e-12),
        "the curve's minimum is the fit's"
    );
}

#[test]
fn axial_sigma_is_calibrated_over_seeds() {
    // The stated σ must describe the scatter of ΔBz over independent
    // datasets: the RMS of the z-scores of m = 24 runs follows
    // √(χ²₂₄/24), whose 99.9 % interval is about [0.58, 1.49].
    let r = Reference::new(50_000.0, -58.0).unwrap();
    let interf = Interference::new(Vector3::new(300.0, 200.0, -900.0), Matrix3::identity());
    let m = 24;
    let mut z2 = 0.0;
    for seed in 0..m {
        let d = rotation(35.0, 250.0, &r, &interf, 2, 72, 100 + seed);
        let (_, ax) = paper_chain(&d.meas, &r).unwrap();
        z2 += ((ax.delta_bz_nt + 900.0) / ax.sigma_nt).powi(2);
    }
    let rms_z = (z2 / m as f64).sqrt();
    assert!((0.58..1.49).contains(&rms_z), "RMS z-score {rms_z}");
}

#[test]
fn axial_self_reference_is_refused_at_fixed_attitude() {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let interf = Interference::new(Vector3::new(0.0, 0.0, 800.0), Matrix3::identity());
    let d = rotation(40.0, 30.0, &r, &interf, 5, 72, 31);
    let e = fit_axial(
        &d.meas,
        None,
        None,
        &FieldReference::SelfMean,
        &AxialOptions::default(),
    );
    match e {
        Err(FitError::Unobservable { reason }) => {
            assert!(reason.contains("external reference"), "{reason}")
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    // When asked not to refuse: flagged unobservable, and V is flat. With
    // an external reference V would rise by c²Δ² over Δ = ±500 nT (c² =
    // cos²I + sin²I cos²A ≈ 0.8 here: 2e5 nT²); self-referenced it moves
    // only through the noise in the sensitivities (G noise correlates ĝz
    // with Bv: a few nT²). Asserted: < 1e-4 of the observable rise.
    let opts = AxialOptions {
        refuse_unobservable: false,
        curve_half_width_nt: Some(500.0),
        ..AxialOptions::default()
    };
    let ax = fit_axial(&d.meas, None, None, &FieldReference::SelfMean, &opts).unwrap();
    assert!(!ax.observable && ax.self_referenced);
    assert!(ax.conditioning < 2e-3, "{}", ax.conditioning);
    let (lo, hi) = ax.curve.iter().fold((f64::INFINITY, 0.0f64), |(l, h), p| {
        (l.min(p.1), h.max(p.1))
    });
    let c2 = axial_conditioning(40.0, 30.0).powi(2);
    assert!(hi - lo < 1e-4 * c2 * 500.0 * 500.0, "V range {lo}..{hi}");
}

#[test]
fn axial_self_reference_works_with_varied_attitudes() {
    // Brooks-style survey: 12 stations at different inclinations and
    // azimuths, 20 samples each, axial interference only.
    let r = Reference::new(49_000.0, 66.0).unwrap();
    let interf = Interference::new(Vector3::new(0.0, 0.0, 900.0), Matrix3::identity());
    let mut rng = ChaCha8Rng::seed_from_u64(41 ^ seed_offset());
    let att: Vec<TrueAttitude> = (0..12)
        .map(|k| TrueAttitude {
            inc_deg: 15.0 + 6.0 * k as f64,
            azi_deg: 30.0 * k as f64 + 7.0,
            gtf_deg: rng.random_range(0.0..360.0),
        })
        .collect();
    let spec = StationSpec {
        interference: interf,
        noise_nt: SIGMA_B,
        samples_per_station: 20,
        ..StationSpec::new(r)
    };
    let samples = simulate_stations(&att, &spec, 41 ^ seed_offset())
        .unwrap()
        .meas;
    let ax = fit_axial(
        &samples,
        None,
        None,
        &FieldReference::SelfMean,
        &AxialOptions::default(),
    )
    .unwrap();
    assert!(ax.self_referenced && ax.observable);
    assert!(ax.conditioning > 0.1, "{}", ax.conditioning);
    assert!(
        (ax.delta_bz_nt - 900.0).abs() < 3.0 * ax.sigma_nt,
        "{} ± {}",
        ax.delta_bz_nt,
        ax.sigma_nt
    );
    // The self-reference converges to the true components (the mean of
    // n = 240 samples: σ/√n ≈ 1.3 nT each, plus the ΔBz error projected;
    // 3σ ≈ 4 nT plus 3σ_ΔBz).
    let (bv, bh) = ax.reference_bv_bh_nt;
    let tol = 3.0 * (SIGMA_B / (samples.len() as f64).sqrt() + ax.sigma_nt);
    assert!(
        (bv - r.bv_nt()).abs() < tol && (bh - r.bh_nt()).abs() < tol,
        "{bv} {bh}"
    );
}

#[test]
fn axial_east_west_horizontal_is_refused_even_with_reference() {
    // c² = cos²I + sin²I cos²A = 0 at I = 90°, A = 90°.
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let interf = Interference::new(Vector3::new(0.0, 0.0, 800.0), Matrix3::identity());
    let d = rotation(90.0, 90.0, &r, &interf, 2, 72, 51);
    let e = fit_axial(
        &d.meas,
        None,
        None,
        &FieldReference::External(r),
        &AxialOptions::default(),
    );
    assert!(matches!(e, Err(FitError::Unobservable { .. })), "{e:?}");
}

// ───────────────────────────── joint ─────────────────────────────

/// Expected RMS of the joint fit's Bv and Bh residuals, nT, for a fit whose
/// x–y correction is `c` (the inverse of the x–y soft iron): the corrected
/// magnetometer noise `C n` along ĝ and ĥ, `σ_B |C ĝ|` and `σ_B |C ĥ|`, and
/// the accelerometer noise, which tilts ĝ by `σ_G` rad per axis and moves
/// Bv by `Bh (ĥ·δĝ)` and Bh by `−Bv (ĥ·δĝ)`: `σ_G Bh` and `σ_G Bv` (about
/// 4.7 and 8.8 nT against 20 nT at dip 62°).
fn expected_rms_bv_bh(c: &nalgebra::Matrix2<f64>, d: &Data, r: &Reference) -> (f64, f64) {
    let mut c3 = Matrix3::identity();
    c3.fixed_view_mut::<2, 2>(0, 0).copy_from(c);
    let (mut sv, mut sh) = (0.0, 0.0);
    for s in &d.clean {
        let g = s.g / s.g.norm();
        let hv = s.b - g.dot(&s.b) * g;
        let h = hv / hv.norm();
        sv += (SIGMA_B * (c3 * g).norm()).powi(2) + (SIGMA_G * r.bh_nt()).powi(2);
        sh += (SIGMA_B * (c3 * h).norm()).powi(2) + (SIGMA_G * r.bv_nt()).powi(2);
    }
    let n = d.clean.len() as f64;
    ((sv / n).sqrt(), (sh / n).sqrt())
}

fn task_interference() -> Interference {
    // Soft iron 3 % (x scale), 2 % (y) with 1.2 % cross-coupling; hard iron
    // ±800 nT radial, 1500 nT axial (the task's ranges).
    Interference::new(
        Vector3::new(780.0, -640.0, 1500.0),
        sym_soft(1.03, 0.012, 1.02),
    )
}

#[test]
fn joint_reaches_noise_floor_and_beats_paper_chain() {
    // The paper's bearings, one per quadrant, at a fixed inclination.
    let r = Reference::new(50_000.0, 62.0).unwrap();
    let interf = task_interference();
    let (mut sum_paper, mut sum_joint) = (0.0, 0.0);
    for (k, azi) in [30.0, 120.0, 210.0, 300.0].into_iter().enumerate() {
        let inc = 60.0;
        let d = rotation(inc, azi, &r, &interf, 10, 72, 60 + k as u64);
        let floor = az_rms(&d.clean, |s| s.b, azi);
        let raw = az_rms(&d.meas, |s| s.b, azi);
        let j = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
        assert!(!j.scale_fixed && j.termination.is_converged());
        let joint = az_rms(&d.meas, |s| j.correct(&s.b), azi);
        let (rc, ax) = paper_chain(&d.meas, &r).unwrap();
        let paper = az_rms(&d.meas, |s| paper_correct(&rc, &ax, &s.b), azi);
        eprintln!(
            "I={inc} A={azi}: floor {floor:.4}°, raw {raw:.3}°, paper {paper:.4}° ({:.1}×), joint {joint:.4}° ({:.3}×)",
            paper / floor,
            joint / floor
        );
        // The task's acceptance: within 15 % of the noise floor. (The
        // parameter errors, ~1 nT, add ≪ 1 % to a 20 nT per-sample noise.)
        assert!(joint <= 1.15 * floor, "joint {joint} vs floor {floor}");
        // The paper's chain keeps the √det S ≈ 2.5 % scale error; how much
        // of it reaches the azimuth depends on the bearing, but it is never
        // better than the joint fit (which is at the floor).
        assert!(paper > joint, "paper {paper} vs joint {joint}");
        sum_paper += paper * paper;
        sum_joint += joint * joint;
    }
    // Over the four bearings the paper's error is many times the joint
    // fit's (measured ~17×; 5× asserted).
    assert!(
        sum_paper.sqrt() > 5.0 * sum_joint.sqrt(),
        "{sum_paper} vs {sum_joint}"
    );
}

#[test]
fn joint_recovers_parameters_within_3_sigma() {
    let r = Reference::new(50_000.0, 62.0).unwrap();
    let interf = task_interference();
    let d = rotation(60.0, 30.0, &r, &interf, 10, 72, 70);
    let j = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
    for k in 0..3 {
        let e = j.hard_iron[k] - interf.hard_iron[k];
        assert!(
            e.abs() < 3.0 * j.sigma_hard_iron_nt[k],
            "b[{k}] err {e} σ {}",
            j.sigma_hard_iron_nt[k]
        );
    }
    let c_true = interf
        .soft_iron
        .fixed_view::<2, 2>(0, 0)
        .into_owned()
        .try_inverse()
        .unwrap();
    for (k, (a, b)) in [(0, 0), (0, 1), (1, 1)].into_iter().enumerate() {
        let e = j.correction_xy[(a, b)] - c_true[(a, b)];
        assert!(
            e.abs() < 3.0 * j.sigma_correction_xy[k],
            "C[{a}{b}] err {e} σ {}",
            j.sigma_correction_xy[k]
        );
    }
    // Residuals at the noise level ([`expected_rms_bv_bh`]), within 4 × the
    // rms's relative s.e. 1/√(2n).
    let tol = 4.0 / (2.0 * d.meas.len() as f64).sqrt();
    let (ev, eh) = expected_rms_bv_bh(&c_true, &d, &r);
    assert!(
        (j.rms_bv_nt / ev - 1.0).abs() < tol && (j.rms_bh_nt / eh - 1.0).abs() < tol,
        "rms {} {} against {ev} {eh}",
        j.rms_bv_nt,
        j.rms_bh_nt
    );
    assert!(j.v_after < 1e-3 * j.v_before);
    // Correlation matrix: unit diagonal, entries in [−1, 1].
    for a in 0..6 {
        assert!((j.correlation[(a, a)] - 1.0).abs() < 1e-12);
        for b in 0..6 {
            assert!(j.correlation[(a, b)].abs() <= 1.0 + 1e-12);
        }
    }
}

#[test]
fn joint_sees_an_isotropic_scale_the_ellipse_cannot() {
    // S = 1.03 I: the ellipse is a circle — the paper's chain has no way to
    // see the 3 % scale; F and dip do.
    let r = Reference::new(52_000.0, -55.0).unwrap();
    let interf = Interference::new(
        Vector3::new(-300.0, 500.0, -1100.0),
        sym_soft(1.03, 0.0, 1.03),
    );
    let d = rotation(70.0, 150.0, &r, &interf, 10, 72, 80);
    let e = fit_ellipse_samples(&d.meas, None, &EllipseChecks::default()).unwrap();
    // Circle to ~σ(a − b) = 2σ√(3/n)/R-relative: ratio − 1 < 1e-3.
    assert!(e.axis_ratio() - 1.0 < 1e-3);
    let j = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
    for (k, (a, b)) in [(0, 0), (1, 1)].into_iter().enumerate() {
        let err = j.soft_xy[(a, b)] - 1.03;
        // σ(S) ≈ σ(C) near identity.
        assert!(
            err.abs() < 3.0 * j.sigma_correction_xy[2 * k],
            "{err} vs {:?}",
            j.sigma_correction_xy
        );
    }
    let floor = az_rms(&d.clean, |s| s.b, 150.0);
    assert!(az_rms(&d.meas, |s| j.correct(&s.b), 150.0) <= 1.15 * floor);
}

#[test]
fn joint_singular_curve_falls_back_to_fixed_scale() {
    // D = 60°, I = 60°: cos I cos D = sin I cos A sin D at A = 70.53° — the
    // tool axis lies in the plane of the field and magnetic east, where bz
    // and the isotropic scale trade off.
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let azi = (1.0f64 / 3.0).acos().to_degrees();
    let interf = Interference::new(
        Vector3::new(400.0, 300.0, 1200.0),
        sym_soft(1.01, 0.005, 0.99),
    );
    let d = rotation(60.0, azi, &r, &interf, 10, 72, 90);
    let free = fit_joint(
        &d.meas,
        None,
        &r,
        &JointOptions {
            scale_mode: ScaleMode::Free,
            ..JointOptions::default()
        },
    );
    match free {
        Err(FitError::Unobservable { reason }) => assert!(reason.contains("bz_nt"), "{reason}"),
        other => panic!("expected a refusal, got {other:?}"),
    }
    let auto = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
    assert!(auto.scale_fixed);
    // det S = 0.99997: the fixed (area-preserving) scale is right here, so
    // the fallback recovers bz and reaches the floor.
    assert!(
        (auto.hard_iron.z - 1200.0).abs() < 3.0 * auto.sigma_hard_iron_nt.z,
        "{}",
        auto.hard_iron.z
    );
    let floor = az_rms(&d.clean, |s| s.b, azi);
    assert!(az_rms(&d.meas, |s| auto.correct(&s.b), azi) <= 1.15 * floor);
}

#[test]
fn joint_east_west_horizontal_is_refused() {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let d = rotation(90.0, 270.0, &r, &task_interference(), 5, 72, 95);
    match fit_joint(&d.meas, None, &r, &JointOptions::default()) {
        Err(FitError::Unobservable { reason }) => {
            assert!(reason.contains("scale fixed as well"), "{reason}")
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn joint_cannot_see_a_rotation_of_the_magnetometer_about_the_tool_axis() {
    // S = Rot(0.5°) about z (antisymmetric x–y part, e.g. half of a 1°
    // non-orthogonality). It keeps the circle a centred circle and F, dip
    // constant over toolface: the joint fit explains the data to the noise
    // (a symmetric S and a shifted bz absorb it) yet the azimuth stays wrong.
    // Documented limitation: needs a calibration or several attitudes.
    let r = Reference::new(50_000.0, 62.0).unwrap();
    let th = 0.5f64.to_radians();
    let rot = Matrix3::new(
        th.cos(),
        -th.sin(),
        0.0,
        th.sin(),
        th.cos(),
        0.0,
        0.0,
        0.0,
        1.0,
    );
    let d = rotation(
        60.0,
        30.0,
        &r,
        &Interference::new(Vector3::new(200.0, 100.0, 600.0), rot),
        10,
        72,
        97,
    );
    let j = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
    // The residuals are at the noise level of a rotation-free tool (S⁻¹ is
    // orthogonal: C = I), within 4 × the rms's relative s.e. 1/√(2n).
    let tol = 4.0 / (2.0 * d.meas.len() as f64).sqrt();
    let (ev, eh) = expected_rms_bv_bh(&nalgebra::Matrix2::identity(), &d, &r);
    assert!(
        (j.rms_bv_nt / ev - 1.0).abs() < tol && (j.rms_bh_nt / eh - 1.0).abs() < tol,
        "rms {} {} against {ev} {eh}",
        j.rms_bv_nt,
        j.rms_bh_nt
    );
    let floor = az_rms(&d.clean, |s| s.b, 30.0);
    let az = az_rms(&d.meas, |s| j.correct(&s.b), 30.0);
    assert!(
        az > 3.0 * floor,
        "rotation unexpectedly observable: {az} vs floor {floor}"
    );
}

// ───────────────────────────── robust ─────────────────────────────

#[test]
fn robust_flags_few_clean_samples() {
    // ~10⁴ clean samples: the default k = 4 flags ≤ 0.04 % in expectation
    // (≈ 4); the budget is 0.5 % (50).
    let r = Reference::new(50_000.0, 62.0).unwrap();
    let d = rotation(60.0, 120.0, &r, &task_interference(), 139, 72, 110);
    let rep = robust_joint(
        &d.meas,
        None,
        &r,
        &JointOptions::default(),
        &RobustOptions::default(),
    )
    .unwrap();
    let frac = rep.rejected.len() as f64 / d.meas.len() as f64;
    assert!(
        frac <= 0.005,
        "{} of {} flagged",
        rep.rejected.len(),
        d.meas.len()
    );
    assert_eq!(rep.termination, RobustTermination::Converged);
    // The robust σ estimates the noise: ellipse σ ≈ 20 nT (the ellipse
    // residual is in the measured x–y plane); |B| σ is that of the corrected
    // noise S⁻¹n along the field, σ_B |S⁻¹ B̂| (≈ 0.98 σ_B here: the x–y
    // scales of 1.02–1.03 shrink the noise's cross-axial part). Within 4 ×
    // the MAD's relative s.e. 1.17/√n (≈ 4.6 %).
    let tol = 4.0 * 1.17 / (d.meas.len() as f64).sqrt();
    assert!(
        (rep.scale.ellipse_nt / SIGMA_B - 1.0).abs() < tol,
        "{:?}",
        rep.scale
    );
    let s_inv = task_interference().soft_iron.try_inverse().unwrap();
    let k2 = d
        .clean
        .iter()
        .map(|s| (s_inv * s.b.normalize()).norm_squared())
        .sum::<f64>()
        / d.clean.len() as f64;
    let sigma_b_total = SIGMA_B * k2.sqrt();
    assert!(
        (rep.scale.b_total_nt.unwrap() / sigma_b_total - 1.0).abs() < tol,
        "{:?} against {sigma_b_total}",
        rep.scale
    );
}

#[test]
fn robust_removes_bursts_that_survive_screening() {
    let r = Reference::new(50_000.0, 62.0).unwrap();
    let (inc, azi) = (60.0, 210.0);
    let mut d = rotation(inc, azi, &r, &task_interference(), 10, 72, 120);
    // An x–y burst (+300 nT on By, 20 consecutive samples) and an axial
    // burst (+250 nT on Bz, 30 samples: three whole stations) — dense enough
    // to pass DBSCAN as clusters of their own — and three spikes.
    let xy_burst = 100..120;
    let z_burst = 400..430;
    for i in xy_burst.clone() {
        d.meas[i].b.y += 300.0;
    }
    for i in z_burst.clone() {
        d.meas[i].b.z += 250.0;
    }
    for i in [5, 333, 600] {
        d.meas[i].b.x -= 2000.0;
    }
    let plain = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
    let rep = robust_joint(
        &d.meas,
        None,
        &r,
        &JointOptions::default(),
        &RobustOptions::default(),
    )
    .unwrap();
    assert_eq!(rep.termination, RobustTermination::Converged);
    for i in xy_burst.clone().chain(z_burst.clone()).chain([5, 333, 600]) {
        assert!(!rep.inliers[i], "sample {i} kept");
    }
    // The axial burst is invisible to the ellipse: field residual.
    for x in rep.rejected.iter().filter(|x| z_burst.contains(&x.index)) {
        assert!(
            matches!(x.reason, RejectReason::FieldResidual { .. }),
            "{x:?}"
        );
    }
    // Few clean samples lost: 53 bad + ≤ 0.5 % of 667 clean (≈ 3).
    assert!(rep.rejected.len() <= 53 + 4, "{}", rep.rejected.len());
    // Azimuth on the clean samples: robust reaches the floor; the plain fit
    // is pulled by the bursts.
    let keep: Vec<usize> = (0..d.meas.len())
        .filter(|i| !xy_burst.contains(i) && !z_burst.contains(i) && ![5, 333, 600].contains(i))
        .collect();
    let meas: Vec<Sample> = keep.iter().map(|&i| d.meas[i]).collect();
    let clean: Vec<Sample> = keep.iter().map(|&i| d.clean[i]).collect();
    let floor = az_rms(&clean, |s| s.b, azi);
    let robust = az_rms(&meas, |s| rep.fit.correct(&s.b), azi);
    let plain_az = az_rms(&meas, |s| plain.correct(&s.b), azi);
    eprintln!("bursts: floor {floor:.4}°, plain joint {plain_az:.4}°, robust joint {robust:.4}°");
    assert!(robust <= 1.15 * floor, "{robust} vs {floor}");
    assert!(plain_az > robust, "{plain_az} vs {robust}");
    // The axial burst biases the plain fit's bz (≈ 250 nT × 30/720 ≈ 10 nT
    // for a lone bz; ~6 nT here, shared with the scale) beyond 3σ of the
    // clean-data uncertainty (the robust fit's σ ≈ 1 nT; the plain fit's own
    // σ is inflated by the outliers); the robust fit is back within 3σ.
    let bz = task_interference().hard_iron.z;
    assert!(
        (plain.hard_iron.z - bz).abs() > 3.0 * rep.fit.sigma_hard_iron_nt.z,
        "{} vs σ {}",
        plain.hard_iron.z,
        rep.fit.sigma_hard_iron_nt.z
    );
    assert!(
        (rep.fit.hard_iron.z - bz).abs() < 3.0 * rep.fit.sigma_hard_iron_nt.z,
        "{}",
        rep.fit.hard_iron.z
    );
}

// ───────────────────────────── properties ─────────────────────────────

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

fn check_joint(
    j: &Result<JointFit, FitError>,
    interf: &Interference,
    sing: f64,
    ax_c: f64,
) -> Result<(), TestCaseError> {
    match j {
        Ok(j) if !j.scale_fixed => {
            // 4σ: 32 cases × 4 quantities; 4σ keeps the family-wise false
            // alarm ≈ 128 × 6.3e-5 ≈ 0.8 % (3σ would be 30 %).
            for k in 0..3 {
                let e = j.hard_iron[k] - interf.hard_iron[k];
                prop_assert!(
                    e.abs() < 4.0 * j.sigma_hard_iron_nt[k],
                    "b[{}] err {} σ {}",
                    k,
                    e,
                    j.sigma_hard_iron_nt[k]
                );
            }
            let sxx = interf.soft_iron[(0, 0)];
            prop_assert!((j.soft_xy[(0, 0)] - sxx).abs() < 4.0 * j.sigma_correction_xy[0] + 1e-9);
        }
        // The fallback only where the geometry is near-singular
        // (conditioning ≈ this distance, threshold 0.01; 0.03 with margin
        // for the noise in the measured conditioning).
        Ok(_) => prop_assert!(sing < 0.03, "fixed scale at singularity distance {}", sing),
        Err(FitError::Unobservable { .. }) => {
            prop_assert!(ax_c < 0.05 || sing < 0.03, "refused at {} / {}", sing, ax_c)
        }
        Err(e) => prop_assert!(false, "joint failed: {e}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x5eed_0002),
        failure_persistence: None,
        source_file: Some("crates/fit/tests/radial_axial.rs"),
        ..ProptestConfig::default()
    })]

    /// Random interference and geometry: the ellipse centre (= S_xy b_xy)
    /// within 4σ; ΔBz of the paper's chain on hard-iron-only data within
    /// 4σ; the joint fit's b and S within 4σ under soft iron.
    #[test]
    fn random_geometry_recovers_centre_and_axial(
        inc in 20.0f64..90.0,
        azi in 0.0f64..360.0,
        dip_abs in 50.0f64..75.0,
        south in any::<bool>(),
        total in 25_000.0f64..65_000.0,
        bx in -800.0f64..800.0,
        by in -800.0f64..800.0,
        bz in -1500.0f64..1500.0,
        sxx in 0.97f64..1.03,
        syy in 0.97f64..1.03,
        sxy in -0.015f64..0.015,
        seed in 0u64..1_000_000,
    ) {
        let dip = if south { -dip_abs } else { dip_abs };
        let r = Reference::new(total, dip).unwrap();
        // Cross-axial field radius: skip tools within ~2.3° of the field
        // direction (R < 2000 nT at 50 000 nT), where the ellipse checks
        // rightly refuse or the shape is noise-dominated.
        let x = forward(&TrueAttitude { inc_deg: inc, azi_deg: azi, gtf_deg: 0.0 }, &r, 1.0);
        let radius = (x.b.x * x.b.x + x.b.y * x.b.y).sqrt();
        prop_assume!(radius > 2000.0);

        let soft = sym_soft(sxx, sxy, syy);
        let interf = Interference::new(Vector3::new(bx, by, bz), soft);
        let d = rotation(inc, azi, &r, &interf, 4, 72, seed);
        let e = fit_ellipse_samples(&d.meas, None, &EllipseChecks::default());
        prop_assert!(e.is_ok(), "{:?}", e);
        let e = e.unwrap();
        let c_true = [sxx * bx + sxy * by, sxy * bx + syy * by];
        for k in 0..2 {
            prop_assert!((e.centre[k] - c_true[k]).abs() < 4.0 * e.centre_sigma_nt[k],
                "centre[{}] {} vs {} (σ {})", k, e.centre[k], c_true[k], e.centre_sigma_nt[k]);
        }

        // Paper chain on hard iron only.
        let hard = Interference::new(Vector3::new(bx, by, bz), Matrix3::identity());
        let dh = rotation(inc, azi, &r, &hard, 4, 72, seed ^ 0xabc);
        let ax_c = axial_conditioning(inc, azi);
        match paper_chain(&dh.meas, &r) {
            Ok((_, ax)) => prop_assert!((ax.delta_bz_nt - bz).abs() < 4.0 * ax.sigma_nt,
                "ΔBz {} ± {} vs {}", ax.delta_bz_nt, ax.sigma_nt, bz),
            // Refused only where the documented conditioning is small
            // (threshold 0.02, measured to ~1e-3).
            Err(FitError::Unobservable { .. }) => prop_assert!(ax_c < 0.03, "refused at c = {}", ax_c),
            Err(err) => prop_assert!(false, "paper chain failed: {err}"),
        }

        let j = fit_joint(&d.meas, None, &r, &JointOptions::default());
        check_joint(&j, &interf, joint_singularity(inc, azi, dip), ax_c)?;
    }
}
