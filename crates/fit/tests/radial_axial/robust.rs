//! The robust joint loop: few clean samples flagged, bursts that survive screening removed.

use super::*;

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
