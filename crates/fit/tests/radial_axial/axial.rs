//! The axial (single-axis MSA) fit: external and self reference, σ calibration, refusals.

use super::*;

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
    let mut rng = ChaCha8Rng::seed_from_u64(seeded(41));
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
    let samples = simulate_stations(&att, &spec, seeded(41)).unwrap().meas;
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
