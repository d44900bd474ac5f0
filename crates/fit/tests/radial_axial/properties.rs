//! Properties over random geometry: centre and axial recovery where observable.

use super::*;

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
