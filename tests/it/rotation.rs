//! Issue 3's acceptance: the paper's method and magfix's default on rotation
//! tests with known truth.

use crate::util::{Score, group, run};
use magfix::simulate::{ErrorSpec, HardIronSpec, RotationSpec, simulate_rotation};
use magfix::{CorrectOptions, Method, PipelineError, correct_group};

/// The worst case: hard iron up to ±800 nT radial and ±1500 nT axial,
/// 3 % x–y soft iron with cross-coupling, 20 nT noise, 3 % spikes and bursts.
fn hard_case() -> RotationSpec {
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
                    source: magfix::fit::FitError::Unobservable { .. },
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
        // plus 1 nT for the x–y/z coupling the paper's chain ignores).
        assert!(
            (ax.delta_bz_nt - p[2]).abs() <= 4.0 * ax.sigma_nt + 1.0 || method == Method::Paper,
            "{method}: ΔBz {} ± {} vs {}",
            ax.delta_bz_nt,
            ax.sigma_nt,
            p[2]
        );
        assert!(s.qc_before.is_some() && s.qc_after.is_some());
        assert!(s.qc_after.unwrap().n_fail <= s.qc_before.unwrap().n_fail);
    }
}
