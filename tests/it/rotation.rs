//! Issue 3's acceptance: the paper's method and magfix's default on rotation
//! tests with known truth.

use crate::util::{Score, group, run};
use magfix::simulate::{ErrorSpec, HardIronSpec, RotationSpec, simulate_rotation};
use magfix::{CorrectOptions, Method, PipelineError, correct_group};

/// The worst case: hard iron up to ±800 nT radial and ±1500 nT axial,
/// 3 % x–y soft iron with cross-coupling, 20 nT noise, 3 % spikes and bursts.
pub(crate) fn hard_case() -> RotationSpec {
    RotationSpec {
        inc_deg: 35.0,
        azimuths_deg: vec![30.0, 120.0, 210.0, 300.0],
        samples_per_station: 12,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Random {
                radial_max_nt: 800.0,
                axial_min_nt: -1500.0,
                axial_max_nt: 1500.0,
            },
            soft_iron_scale: [1.03, 0.975],
            soft_iron_cross: 0.01,
            noise_nt: 20.0,
            noise_g: 0.0005,
            spike_fraction: 0.03,
            spike_nt: [300.0, 3000.0],
            bursts: 3,
            burst_len: 10,
            burst_nt: [400.0, 2000.0],
        },
        ..RotationSpec::default()
    }
}

#[test]
fn default_reaches_the_noise_floor_and_paper_beats_no_correction() {
    let spec = hard_case();
    let sim = simulate_rotation(&spec, 20261212).unwrap();
    let reference = Some(spec.reference);
    let (mut none, mut paper, mut auto) = (Score::default(), Score::default(), Score::default());
    for g in 0..sim.groups.len() {
        let (recs, truth) = group(&sim, g);
        none.add(&run(&recs, Method::None, reference), &truth);
        paper.add(&run(&recs, Method::Paper, reference), &truth);
        auto.add(&run(&recs, Method::Auto, reference), &truth);
    }
    eprintln!(
        "floor {:.4}°; none {:.2}× paper {:.2}× auto {:.3}×; caught {:.1} %, clean flagged {:.2} %",
        auto.floor(),
        none.ratio(),
        paper.ratio(),
        auto.ratio(),
        100.0 * auto.caught(),
        100.0 * auto.false_rate()
    );
    // The thresholds. 1.15× leaves room for the estimation error of
    // ~7 parameters from ~3400 samples per group (≈ √(7/3400) ≈ 5 % of the
    // noise) plus the residual outliers' pull.
    assert!(
        auto.ratio() <= 1.15,
        "default {:.3}× the floor",
        auto.ratio()
    );
    assert!(auto.caught() >= 0.95, "caught {:.3}", auto.caught());
    assert!(
        auto.false_rate() <= 0.005,
        "clean flagged {:.4}",
        auto.false_rate()
    );
    assert!(
        paper.rms() < none.rms(),
        "paper {:.4}° vs none {:.4}°",
        paper.rms(),
        none.rms()
    );
    // And the default measurably better than the paper (soft iron biases it).
    assert!(
        auto.rms() < 0.8 * paper.rms(),
        "auto {:.4}° vs paper {:.4}°",
        auto.rms(),
        paper.rms()
    );
}

#[test]
fn fixed_attitude_without_reference_is_refused() {
    let spec = RotationSpec {
        azimuths_deg: vec![60.0],
        ..RotationSpec::default()
    };
    let sim = simulate_rotation(&spec, 5).unwrap();
    let (recs, _) = group(&sim, 0);
    for method in [Method::Paper, Method::Auto] {
        let opts = CorrectOptions {
            method,
            ..CorrectOptions::default()
        };
        // The default method asks for a reference before fitting; the
        // paper's single-axis MSA finds ΔBz unobservable (a typed fit error).
        match correct_group("bench", &recs, &opts) {
            Err(e @ PipelineError::NeedsReference { .. }) if method == Method::Auto => {
                assert!(e.needs_reference(), "{method}: {e}");
            }
            Err(
                e @ PipelineError::Fit {
                    stage: magfix::Stage::AxialCorrection,
                    source: magfix::FitError::Unobservable { .. },
                    ..
                },
            ) if method == Method::Paper => {
                assert!(e.needs_reference(), "{method}: {e}");
            }
            other => panic!("{method}: expected a refusal, got {other:?}"),
        }
    }
}

#[test]
fn summary_reports_the_stages() {
    let spec = RotationSpec {
        azimuths_deg: vec![150.0],
        ..RotationSpec::default()
    };
    let sim = simulate_rotation(&spec, 9).unwrap();
    let (recs, _) = group(&sim, 0);
    let p = sim.params.groups[0].hard_iron_nt;
    let paper_bias = paper_delta_bz_bias(&spec, 150.0, &sim.params.groups[0].soft_iron);
    for method in [Method::Paper, Method::Auto] {
        let out = run(&recs, method, Some(spec.reference));
        let s = &out.summary;
        let scr = s.screening.as_ref().expect("screening summary");
        assert_eq!(
            scr.n_clusters, 72,
            "{method}: one cluster per toolface station"
        );
        assert!(s.ellipse.is_some() && s.radial.is_some());
        let ax = s.axial.as_ref().expect("axial summary");
        // ΔBz within 4σ of the injected axial bias (σ stated by the method,
        // plus 1 nT for the x–y/z coupling the paper's chain ignores). The
        // paper's ΔBz also carries the bias of the x–y scale it leaves
        // (`paper_delta_bz_bias`: +0.12 nT at this mild soft iron); the
        // default fits the scale.
        let expected = match method {
            Method::Paper => p[2] + paper_bias,
            _ => p[2],
        };
        assert!(
            (ax.delta_bz_nt - expected).abs() <= 4.0 * ax.sigma_nt + 1.0,
            "{method}: ΔBz {} ± {} vs {expected}",
            ax.delta_bz_nt,
            ax.sigma_nt,
        );
        assert!(s.qc_before.is_some() && s.qc_after.is_some());
        assert!(s.qc_after.unwrap().n_fail <= s.qc_before.unwrap().n_fail);
    }
}

/// The ΔBz bias the paper's chain must show, to first order in its x–y scale
/// error. Mapping the ellipse to the circle of equal area leaves the x–y
/// readings scaled by s = √det S_xy (S symmetric: M S = s I). With unit
/// gravity ĝ and unit horizontal field ĥ in the tool frame, g_z = cos I and
/// h_z = sin I cos A at every toolface; a tool-frame error
/// e = ((s − 1)Bx, (s − 1)By, δ) moves Bv by e·ĝ and Bh by e·ĥ. Minimising
/// Σ(e·ĝ)² + (e·ĥ)² over δ (B_tool = Bv ĝ + Bh ĥ, ĝ·ĥ = 0) gives
/// δ = −(s − 1) Bz (1 − c²)/c², c² = g_z² + h_z² (the axial conditioning),
/// Bz = Bv cos I + Bh sin I cos A; the estimated ΔBz is the truth − δ.
/// (On `fixtures/rotation.csv`, s − 1 = 2.2 %, this gives the README's
/// 17–98 nT over its four bearings.)
fn paper_delta_bz_bias(spec: &RotationSpec, azi_deg: f64, s: &[[f64; 3]; 3]) -> f64 {
    let scale = (s[0][0] * s[1][1] - s[0][1] * s[1][0]).sqrt();
    let (i, a, d) = (
        spec.inc_deg.to_radians(),
        azi_deg.to_radians(),
        spec.reference.dip_deg().to_radians(),
    );
    let (bh, bv) = (
        spec.reference.total_nt() * d.cos(),
        spec.reference.total_nt() * d.sin(),
    );
    let (gz, hz) = (i.cos(), i.sin() * a.cos());
    let c2 = gz * gz + hz * hz;
    let bz = bv * gz + bh * hz;
    (scale - 1.0) * bz * (1.0 - c2) / c2
}

/// The paper's ΔBz is biased by exactly the x–y scale error it leaves
/// (`paper_delta_bz_bias`), at the fixture's soft iron (s − 1 = 2.2 %) on
/// four bearings and two inclinations; the default, which fits the scale,
/// is not. The bias is 25–530 nT here; where it exceeds twice the
/// tolerance the paper must also miss the truth, so a paper chain that
/// fitted the scale, or a default that did not, fails here.
#[test]
fn paper_delta_bz_carries_its_scale_error_and_the_default_does_not() {
    let mut resolved = 0;
    for (inc, seed) in [(20.0, 31), (45.0, 32)] {
        let spec = RotationSpec {
            inc_deg: inc,
            azimuths_deg: vec![60.0, 150.0, 240.0, 330.0],
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Fixed([420.0, -310.0, 1150.0]),
                soft_iron_scale: [1.03, 1.015],
                soft_iron_cross: 0.006,
                noise_nt: 20.0,
                spike_fraction: 0.0,
                bursts: 0,
                ..ErrorSpec::default()
            },
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&spec, seed).unwrap();
        for (g, &azi) in spec.azimuths_deg.iter().enumerate() {
            let (recs, _) = group(&sim, g);
            let gp = &sim.params.groups[g];
            let truth = gp.hard_iron_nt[2];
            let bias = paper_delta_bz_bias(&spec, azi, &gp.soft_iron);
            assert!(
                bias > 10.0,
                "I {inc} A {azi}: bias {bias} too small to test"
            );
            for (method, expected) in [(Method::Paper, truth + bias), (Method::Auto, truth)] {
                let out = run(&recs, method, Some(spec.reference));
                let ax = out.summary.axial.as_ref().expect("axial summary");
                // 4σ + 1 nT as above, plus the first-order model's own error:
                // terms of relative size (s − 1) ≈ 2.2 % of the bias.
                let tol = 4.0 * ax.sigma_nt + 1.0 + 0.03 * bias;
                assert!(
                    (ax.delta_bz_nt - expected).abs() <= tol,
                    "{method} I {inc} A {azi}: ΔBz {:.2} ± {:.2}, expected {expected:.2} (bias {bias:.2}), tol {tol:.2}",
                    ax.delta_bz_nt,
                    ax.sigma_nt,
                );
                // Where the bias exceeds twice the tolerance, the paper must
                // also be measurably off the truth (an unbiased paper chain
                // fails here).
                if method == Method::Paper && bias > 2.0 * tol {
                    assert!(
                        (ax.delta_bz_nt - truth).abs() > tol,
                        "paper I {inc} A {azi}: ΔBz {:.2} not off the truth {truth} by its bias {bias:.2}",
                        ax.delta_bz_nt
                    );
                    resolved += 1;
                }
            }
        }
    }
    // The paper's σ is large on some bearings (up to 29 nT here); the bias
    // is resolved on 4 of the 8.
    assert!(resolved >= 3, "bias resolved on {resolved} groups only");
}
