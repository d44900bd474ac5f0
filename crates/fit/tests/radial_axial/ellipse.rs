//! The ellipse (radial) fit: recovery, partial coverage, rejections, the radial correction, the toolface gap.

use super::*;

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
