//! The joint fit: noise floor against the paper chain, parameter recovery, the isotropic scale, the singular curve, refusals, a rotation about the tool axis.

use super::*;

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
    // Six checks at 1e-3 family-wise (|z| ≤ 3.8 each): 3σ each failed 1.6 %
    // of draws by design (two of 40 `MAGFIX_TEST_SEED` offsets, at 3.3σ and
    // 3.0σ).
    let bound = z_bound(1e-3, 6);
    for k in 0..3 {
        let e = j.hard_iron[k] - interf.hard_iron[k];
        assert!(
            e.abs() < bound * j.sigma_hard_iron_nt[k],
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
            e.abs() < bound * j.sigma_correction_xy[k],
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

/// The isotropic-scale rotation test drawn from `seed`: S = 1.03 I, the
/// ellipse a circle. Returns the fit and the normalised errors of the two
/// diagonal entries of `C = S⁻¹` against the truth `1/1.03`, each in its
/// own stated σ (`sigma_correction_xy` is the σ of C; S's entries have
/// σ(S) ≈ S² σ(C), 6 % more, so C is compared, not S).
fn isotropic_scale_draw(seed: u64) -> (Data, JointFit, [f64; 2]) {
    let r = Reference::new(52_000.0, -55.0).unwrap();
    let interf = Interference::new(
        Vector3::new(-300.0, 500.0, -1100.0),
        sym_soft(1.03, 0.0, 1.03),
    );
    let d = rotation(70.0, 150.0, &r, &interf, 10, 72, seed);
    let j = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
    // σ is given for (Cxx, Cxy, Cyy).
    let z = [(0, 0), (1, 2)]
        .map(|(a, k)| (j.correction_xy[(a, a)] - 1.0 / 1.03) / j.sigma_correction_xy[k]);
    (d, j, z)
}

/// `|z|` bound for `m` normal checks together at family-wise false alarm
/// `alpha` (Bonferroni: `alpha/m` each, two-sided).
fn z_bound(alpha: f64, m: usize) -> f64 {
    magfix_core::stats::chi_threshold(alpha / m as f64, 1)
}

#[test]
fn joint_sees_an_isotropic_scale_the_ellipse_cannot() {
    // S = 1.03 I: the ellipse is a circle — the paper's chain has no way to
    // see the 3 % scale; F and dip do.
    let (d, j, z) = isotropic_scale_draw(80);
    let e = fit_ellipse_samples(&d.meas, None, &EllipseChecks::default()).unwrap();
    // Circle to ~σ(a − b) = 2σ√(3/n)/R-relative: ratio − 1 < 1e-3.
    assert!(e.axis_ratio() - 1.0 < 1e-3);
    assert!(!j.scale_fixed);
    // The scale is seen: Cxx and Cyy within their σ of 1/1.03, two checks
    // at 1e-3 family-wise (|z| ≤ 3.29 each; a sweep of `MAGFIX_TEST_SEED`
    // over N seeds may see N/1000 failures). Whether the σ is the right
    // size is held over draws (`isotropic_scale_sigma_over`).
    let bound = z_bound(1e-3, 2);
    assert!(
        z.iter().all(|z| z.abs() <= bound),
        "z {z:?} (bound {bound:.2}), C {:?} σ {:?}",
        j.correction_xy,
        j.sigma_correction_xy
    );
    // ~740 σ from 1 (0.029 against σ ≈ 4e-5): the 3 % scale is resolved,
    // not merely consistent.
    assert!(
        (j.correction_xy[(0, 0)] - 1.0).abs() > 10.0 * j.sigma_correction_xy[0],
        "{:?}",
        j.sigma_correction_xy
    );
    let floor = az_rms(&d.clean, |s| s.b, 150.0);
    assert!(az_rms(&d.meas, |s| j.correct(&s.b), 150.0) <= 1.15 * floor);
}

/// The stated σ of the isotropic scale over `n` draws (seed 80 XOR k·256):
/// Σ z² of the 2n values (Cxx and Cyy, correlation 0.02 over 2 000 draws,
/// so independent to the test's precision) is χ²(2n) for a calibrated σ,
/// held at a two-sided p ≥ 1e-3, and every |z| within the Bonferroni bound
/// of 2n checks at 1e-3 family-wise: a sweep of `MAGFIX_TEST_SEED` over N
/// seeds may see ~N/500 failures.
///
/// The single-draw test (S against 1.03 with σ(C), three sigma each) once
/// failed at 3.4σ on one seed. Over 2 000 draws the mean z² is 0.976 with
/// kurtosis 3.06 (a normal's 3): the σ is right; a 3σ check of two terms
/// fails 0.54 % of draws by design (and σ(C) understated S's σ by 6 %).
/// At 80 draws (measured mean z² 1.11) σ × 1.5 gives 0.49 and σ × 0.7
/// gives 2.27: both fail (p 2e-8 and 2e-17).
fn isotropic_scale_sigma_over(n: u64) {
    use magfix_core::stats::chi2_survival;
    let zs: Vec<f64> = (0..n)
        .flat_map(|k| isotropic_scale_draw(80 ^ (k << 8)).2)
        .collect();
    let m = zs.len();
    let sum_z2 = zs.iter().map(|z| z * z).sum::<f64>();
    let upper = chi2_survival(sum_z2, m);
    let p = 2.0 * upper.min(1.0 - upper);
    let zmax = zs.iter().fold(0.0f64, |a, z| a.max(z.abs()));
    eprintln!(
        "over {n} draws: mean z² {:.3} (χ²({m}) two-sided p {p:.3}), largest |z| {zmax:.2}",
        sum_z2 / m as f64
    );
    assert!(p >= 1e-3, "mean z² {:.3}: p {p:.2e}", sum_z2 / m as f64);
    let bound = z_bound(1e-3, m);
    assert!(zmax <= bound, "largest |z| {zmax:.2} > {bound:.2}");
}

#[test]
fn joint_isotropic_scale_sigma_is_calibrated() {
    isotropic_scale_sigma_over(80);
}

#[test]
#[ignore = "400 draws"]
fn joint_isotropic_scale_sigma_sweep() {
    isotropic_scale_sigma_over(400);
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
    // det S = 0.999875: the fixed (area-preserving) scale is off by 6e-5,
    // which moves bz by ~3.6 nT (∂bz/∂scale ≈ 60 000 nT here) — beyond the
    // fit's own σ (~1.4 nT) but well within the scale prior's share.
    assert!(
        (auto.hard_iron.z - 1200.0).abs() < 3.0 * auto.sigma_hard_iron_nt.z,
        "{}",
        auto.hard_iron.z
    );
    // The prior's share is the bz–scale trade-off the free fit refused:
    // ±3 % of scale moves the held bz by +1797 / −1647 nT (two refits), so
    // the linearised share lies between.
    let share = auto.held_scale_share[2].abs();
    assert!((1600.0..1850.0).contains(&share), "{share}");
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

/// Just above the conditioning threshold the free-scale fit's linearised σ
/// is several times too small: the estimate wanders along the bz–scale
/// valley of the singular curve to where the curvature is larger (over
/// these 16 draws its conditioning spans 0.004–0.011, its bz error grows
/// with it; on the draw at 0.0106 it returned bz 877 ± 47 nT for a true
/// 1200, 6.9σ). Checked against the held-scale fit, the σ is widened until
/// the held fit lies within it, and the widened conditioning is below the
/// threshold on every draw: the scale is held on all of them.
#[test]
fn joint_singular_curve_holds_the_scale_on_every_draw() {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let azi = (1.0f64 / 3.0).acos().to_degrees();
    let interf = Interference::new(
        Vector3::new(400.0, 300.0, 1200.0),
        sym_soft(1.01, 0.005, 0.99),
    );
    for seed in 0..16u64 {
        let d = rotation(60.0, azi, &r, &interf, 10, 72, 90 ^ seed);
        let auto = fit_joint(&d.meas, None, &r, &JointOptions::default()).unwrap();
        assert!(
            auto.scale_fixed,
            "draw {seed}: free scale, conditioning {:.4}, bz {:.0} ± {:.0}",
            auto.conditioning, auto.hard_iron.z, auto.sigma_hard_iron_nt.z
        );
    }
}

/// Horizontal east–west: bz is undetermined (Bz = 0). On 2 of these 16
/// draws the free fit's conditioning landed at 0.0107–0.0109, just above
/// the 0.01 threshold where the others give ~0.001, and it returned bz
/// 1188 ± 103 nT for a true 1500 (3.0σ, σ taken where the valley is
/// steepest). Probed 3σ along its weakest combination, the cost rises by
/// Δχ² ≈ 3 rather than 9, and the σ is widened by 3/√Δχ²: every draw is
/// refused or states a σ that covers the truth (3σ), and most are refused.
#[test]
fn joint_east_west_horizontal_is_refused_or_states_its_sigma() {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let truth = task_interference().hard_iron.z;
    let mut refused = 0;
    for seed in 0..16u64 {
        let d = rotation(90.0, 270.0, &r, &task_interference(), 5, 72, 95 ^ seed);
        match fit_joint(&d.meas, None, &r, &JointOptions::default()) {
            Err(FitError::Unobservable { reason }) => {
                assert!(reason.contains("scale fixed as well"), "{reason}");
                refused += 1;
            }
            Ok(f) => assert!(
                (f.hard_iron.z - truth).abs() <= 3.0 * f.sigma_hard_iron_nt.z,
                "draw {seed}: conditioning {:.4}, bz {:.0} ± {:.0} for {truth}",
                f.conditioning,
                f.hard_iron.z,
                f.sigma_hard_iron_nt.z
            ),
            Err(e) => panic!("draw {seed}: {e}"),
        }
    }
    assert!(refused >= 12, "{refused} of 16 refused");
}

/// Held-scale fits on the singular curve of
/// [`joint_singular_curve_falls_back_to_fixed_scale`] with the soft iron's
/// isotropic x–y part drawn from the scale prior (N(0, 3 %)), the scale
/// held ([`ScaleMode::Fixed`]; off the exact curve [`ScaleMode::Auto`] may
/// fit it): bz's error
/// over its σ (which includes the prior's share) for each seed, and the
/// draw. `seed` also draws the noise.
fn held_bz_z(seed: u64) -> (f64, f64) {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let azi = (1.0f64 / 3.0).acos().to_degrees();
    let mut rng = ChaCha8Rng::seed_from_u64(seeded(seed));
    let eps =
        magfix_fit::joint::DEFAULT_SCALE_SIGMA * Normal::new(0.0, 1.0).unwrap().sample(&mut rng);
    let s = 1.0 + eps;
    let interf = Interference::new(
        Vector3::new(400.0, 300.0, 1200.0),
        sym_soft(1.01 * s, 0.005 * s, 0.99 * s),
    );
    let d = rotation(60.0, azi, &r, &interf, 10, 72, 300 + seed);
    let held = JointOptions {
        scale_mode: ScaleMode::Fixed,
        ..JointOptions::default()
    };
    let fit = fit_joint(&d.meas, None, &r, &held).unwrap();
    assert!(fit.scale_fixed);
    ((fit.hard_iron.z - 1200.0) / fit.sigma_hard_iron_nt.z, eps)
}

/// Each |z| within the Bonferroni bound of the draws at 1e-3 family-wise:
/// z follows the prior's draw, and a 3σ bound on each failed whenever the
/// draw was near 3σ of the prior (scale −8.8 %, −9.2 %: z −3.25, −3.43).
fn check_held_bz(seeds: std::ops::Range<u64>) -> Vec<f64> {
    let bound = z_bound(1e-3, seeds.clone().count());
    seeds
        .map(|k| {
            let (z, eps) = held_bz_z(k);
            assert!(
                z.abs() < bound,
                "seed {k}: scale draw {eps:+.4}, bz off by {z:+.2}σ"
            );
            z
        })
        .collect()
}

#[test]
fn joint_held_scale_sigma_covers_the_scale_prior() {
    check_held_bz(0..3);
}

#[test]
#[ignore = "16 seeds; the default run has 3"]
fn joint_held_scale_sigma_covers_the_scale_prior_sweep() {
    let z = check_held_bz(0..16);
    // 16 draws of N(0, 1): Σz² is χ²₁₆, within [6.91, 28.85] at 95 %, so
    // the RMS of z within [0.66, 1.34] unless the σ is inflated or short.
    let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
    println!("RMS z {rms:.3}: {z:.2?}");
    assert!((0.66..1.34).contains(&rms), "RMS z {rms}: {z:?}");
}

/// One draw near the singular curve of
/// [`joint_singular_curve_falls_back_to_fixed_scale`] (D = I = 60°, the
/// curve at A = 70.53°) or near horizontal east–west (D = 60°), the soft
/// iron's isotropic x–y part drawn from the scale prior (N(0, 3 %)):
/// `(conditioning, bz error / σ_bz, scale held)` of the fit in `mode` at
/// attitude `att`, or `None` when the fit refuses.
fn near_threshold_draw(att: usize, mode: ScaleMode, seed: u64) -> Option<(f64, f64, bool)> {
    // (inc, azi, samples per station): on the curve, 0.5°–2° off it on
    // both sides, and horizontal east–west and 2° off it.
    const ATT: [(f64, f64, usize); 8] = [
        (60.0, 70.528_779, 10),
        (60.0, 71.0, 10),
        (60.0, 70.0, 10),
        (60.0, 72.5, 10),
        (60.0, 68.5, 10),
        (90.0, 270.0, 5),
        (88.0, 270.0, 5),
        (90.0, 268.0, 5),
    ];
    let (inc, azi, per) = ATT[att];
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seeded(seed ^ 0x5ca1e));
    let s = 1.0
        + magfix_fit::joint::DEFAULT_SCALE_SIGMA * Normal::new(0.0, 1.0).unwrap().sample(&mut rng);
    let interf = Interference::new(
        Vector3::new(400.0, 300.0, 1200.0),
        sym_soft(1.01 * s, 0.005 * s, 0.99 * s),
    );
    let d = rotation(inc, azi, &r, &interf, per, 72, seed);
    let opts = JointOptions {
        scale_mode: mode,
        ..JointOptions::default()
    };
    let f = fit_joint(&d.meas, None, &r, &opts).ok()?;
    Some((
        f.conditioning,
        (f.hard_iron.z - 1200.0) / f.sigma_hard_iron_nt.z,
        f.scale_fixed,
    ))
}

/// What [`near_threshold_sweep`] saw in one scale mode.
#[derive(Default)]
struct Coverage {
    refused: usize,
    /// `(attitude, |z|)` of the fits returned.
    z: Vec<(usize, f64)>,
}

/// bz's stated σ near the conditioning threshold over `n` draws at each of
/// the attitudes of [`near_threshold_draw`], with the scale free and
/// automatic.
fn near_threshold_sweep(n: u64) -> [Coverage; 2] {
    [ScaleMode::Free, ScaleMode::Auto].map(|mode| {
        let mut c = Coverage::default();
        for att in 0..8 {
            for k in 0..n {
                match near_threshold_draw(att, mode, 7000 + 1000 * att as u64 + k) {
                    None => c.refused += 1,
                    Some((_, z, _)) => c.z.push((att, z.abs())),
                }
            }
        }
        let worst = c.z.iter().fold(0.0f64, |a, z| a.max(z.1));
        let beyond = c.z.iter().filter(|z| z.1 > 3.0).count();
        eprintln!(
            "{mode:?}: {} refused, {} returned, {beyond} beyond 3σ, largest |z| {worst:.2}",
            c.refused,
            c.z.len()
        );
        c
    })
}

/// Fails before the two-solution check: 2° off the singular curve the free
/// fit returned the other solution of F and dip on every draw (bz −207 ±
/// 21 nT for a true 1200, z ≈ −67), and near horizontal east–west the
/// axial field's sign flipped (z ≈ −47). Over 4 draws at each of the eight
/// attitudes, every fit returned lies within the Bonferroni bound of all
/// of them at 1 % family-wise (3.9σ for 64).
#[test]
fn joint_near_threshold_states_an_honest_sigma() {
    let [free, auto] = near_threshold_sweep(4);
    let m = free.z.len() + auto.z.len();
    let bound = z_bound(0.01, m.max(1));
    for (name, c) in [("free", &free), ("auto", &auto)] {
        for (att, z) in &c.z {
            assert!(
                *z <= bound,
                "{name}, attitude {att}: |z| {z:.2} > {bound:.2}"
            );
        }
    }
    // Automatic mode corrects every draw but the horizontal east–west ones
    // (bz undetermined whatever the scale).
    assert!(auto.z.len() >= 6 * 4, "{} of 32 corrected", auto.z.len());
}

/// [`joint_near_threshold_states_an_honest_sigma`] over 100 draws per
/// attitude (1600 fits). Measured: free scale refuses all 800 (both
/// solutions within Δχ² 9, or the valley reaching the other); automatic
/// corrects 660 (refusing the 100 exactly east–west and 40 of those 2° off
/// it), 2 beyond 3σ (99.7 % covered; largest 3.54σ, I = 88°), RMS z 0.982
/// over the 500 held fits at I = 60°. Before the
/// two-solution check: free 1, 9, 16, 100, 100, 6, 100, 100 returned per
/// attitude with RMS z up to 47; automatic 50 %, 97 % and 100 % beyond 3σ
/// at three of them.
#[test]
#[ignore = "1600 fits"]
fn joint_near_threshold_sigma_sweep() {
    let [free, auto] = near_threshold_sweep(100);
    for (name, c) in [("free", &free), ("auto", &auto)] {
        let beyond = c.z.iter().filter(|z| z.1 > 3.0).count();
        assert!(
            beyond as f64 <= 0.01 * c.z.len() as f64,
            "{name}: {beyond} of {} beyond 3σ",
            c.z.len()
        );
    }
    // Attitudes 0–4 (I = 60°, held scale): z is the prior's draw through
    // the held fit, N(0, 1) where the stated σ is right. 500 draws: the RMS
    // within 1 ± 3/√1000.
    let z: Vec<f64> = auto.z.iter().filter(|z| z.0 < 5).map(|z| z.1).collect();
    let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
    let tol = 3.0 / (2.0 * z.len() as f64).sqrt();
    eprintln!("RMS z {rms:.3} over {} (±{tol:.3})", z.len());
    assert!((rms - 1.0).abs() <= tol, "RMS z {rms:.3} over {}", z.len());
}

/// The free-scale draw of [`joint_singular_curve_falls_back_to_fixed_scale`]
/// that a sweep of `MAGFIX_TEST_SEED` found confidently wrong (seed 92:
/// conditioning 0.01065, just above the threshold, bz 877 ± 47 nT for a
/// true 1200, 6.9σ): refused now.
#[test]
fn joint_singular_curve_free_scale_refuses_the_confident_draw() {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let azi = (1.0f64 / 3.0).acos().to_degrees();
    let interf = Interference::new(
        Vector3::new(400.0, 300.0, 1200.0),
        sym_soft(1.01, 0.005, 0.99),
    );
    let d = rotation(60.0, azi, &r, &interf, 10, 72, 92);
    let free = JointOptions {
        scale_mode: ScaleMode::Free,
        ..JointOptions::default()
    };
    match fit_joint(&d.meas, None, &r, &free) {
        Err(FitError::Unobservable { .. }) => {}
        Ok(f) => panic!(
            "conditioning {:.5}, bz {:.0} ± {:.0} for 1200",
            f.conditioning, f.hard_iron.z, f.sigma_hard_iron_nt.z
        ),
        Err(e) => panic!("{e}"),
    }
}

/// Horizontal east–west, the draw (seed 114) that gave bz 1107 ± 115 nT for
/// a true 1500 (3.4σ): refused, or a σ that covers.
#[test]
fn joint_east_west_horizontal_states_its_sigma_on_the_draw_that_missed() {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let truth = task_interference().hard_iron.z;
    let d = rotation(90.0, 270.0, &r, &task_interference(), 5, 72, 114);
    match fit_joint(&d.meas, None, &r, &JointOptions::default()) {
        Err(FitError::Unobservable { .. }) => {}
        Ok(f) => assert!(
            (f.hard_iron.z - truth).abs() <= 3.0 * f.sigma_hard_iron_nt.z,
            "conditioning {:.4}, bz {:.0} ± {:.0} for {truth}",
            f.conditioning,
            f.hard_iron.z,
            f.sigma_hard_iron_nt.z
        ),
        Err(e) => panic!("{e}"),
    }
}
