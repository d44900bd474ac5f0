//! Units and frames through the library (issue 10): a service calling
//! `correct_group` gets the same conversion and refusals as the binary.

use crate::util::group;
use magfix::core::{AxisMap, BUnit, Sample, SurveyRecord};
use magfix::simulate::{RotationSpec, simulate_rotation};
use magfix::{CorrectOptions, PipelineError, correct_group};

fn records() -> (Vec<SurveyRecord>, RotationSpec) {
    let spec = RotationSpec {
        azimuths_deg: vec![130.0],
        ..RotationSpec::default()
    };
    let sim = simulate_rotation(&spec, 77).unwrap();
    (group(&sim, 0).0, spec)
}

fn scaled(recs: &[SurveyRecord], k: f64) -> Vec<SurveyRecord> {
    recs.iter()
        .map(|r| SurveyRecord {
            sample: Sample::new(r.sample.g, r.sample.b * k),
            ..*r
        })
        .collect()
}

#[test]
fn b_in_microtesla_or_gauss_gives_the_nt_result_in_nt() {
    let (recs, spec) = records();
    let opts = CorrectOptions {
        reference: Some(spec.reference),
        ..CorrectOptions::default()
    };
    let want = correct_group("g", &recs, &opts).unwrap();
    assert_eq!(want.summary.b_unit, BUnit::Nt);
    for (unit, k) in [(BUnit::Ut, 1e-3), (BUnit::Gauss, 1e-5)] {
        let input = scaled(&recs, k);
        for given in [None, Some(unit)] {
            let o = CorrectOptions {
                b_unit: given,
                ..opts.clone()
            };
            let got = correct_group("g", &input, &o).unwrap();
            assert_eq!(got.summary.b_unit, unit);
            assert_eq!(got.summary.n_noise, want.summary.n_noise, "{unit}");
            for (g, w) in got.rows.iter().zip(&want.rows) {
                // ×k then ÷k is not always the same double: rounding only.
                assert!(
                    (g.b_corr - w.b_corr).norm() <= 1e-9 * w.b_corr.norm(),
                    "{unit}"
                );
                assert!(
                    (g.azi_deg.unwrap() - w.azi_deg.unwrap()).abs() < 1e-9,
                    "{unit}"
                );
                assert_eq!((g.noise, g.qc), (w.noise, w.qc), "{unit}");
            }
        }
    }
}

#[test]
fn b_in_no_window_is_a_typed_refusal_naming_the_median() {
    let (recs, spec) = records();
    let input = scaled(&recs, 1.0 / 50.0); // |B| ≈ 1000: neither µT nor nT
    let opts = CorrectOptions {
        reference: Some(spec.reference),
        ..CorrectOptions::default()
    };
    match correct_group("g", &input, &opts) {
        Err(PipelineError::UnknownBUnit { group, median }) => {
            assert_eq!(group, "g");
            assert!((median - 1000.0).abs() < 20.0, "{median}");
        }
        other => panic!("expected UnknownBUnit, got {other:?}"),
    }
}

#[test]
fn records_mapped_back_with_the_axis_map_give_the_original_result() {
    let (recs, spec) = records();
    let opts = CorrectOptions {
        reference: Some(spec.reference),
        ..CorrectOptions::default()
    };
    let want = correct_group("g", &recs, &opts).unwrap();
    // A vendor frame: the file holds (magfix y, −magfix x, −magfix z).
    let to_file: AxisMap = "y,-x,-z".parse().unwrap();
    let back = to_file.inverse();
    assert_eq!(back.to_string(), "-y,x,-z");
    let mapped: Vec<SurveyRecord> = recs
        .iter()
        .map(|r| {
            let file = Sample::new(to_file.apply(&r.sample.g), to_file.apply(&r.sample.b));
            SurveyRecord {
                sample: Sample::new(back.apply(&file.g), back.apply(&file.b)),
                ..*r
            }
        })
        .collect();
    assert_eq!(correct_group("g", &mapped, &opts).unwrap(), want);
}
