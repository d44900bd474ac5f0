//! Issue 14: Brooks MSA where field work lives — an inexact reference, the
//! model choice, a BHA change inside a group, σ for every station.

use crate::util::{Score, group};
use magfix::Method;
use magfix::core::Reference;
use magfix::simulate::{ErrorSpec, FieldOffset, HardIronSpec, WellSpec, simulate_well};
use magfix::{CorrectOptions, GroupOutcome, MsaTermsChoice, correct_group};

/// Ordinary BHA interference: hard iron (80, −60, 700) nT, soft iron
/// `scale` (x, y), 30 nT noise, no outliers.
fn errors(scale: [f64; 2]) -> ErrorSpec {
    ErrorSpec {
        hard_iron: HardIronSpec::Fixed([80.0, -60.0, 700.0]),
        soft_iron_scale: scale,
        soft_iron_cross: 0.0,
        noise_nt: 30.0,
        spike_fraction: 0.0,
        bursts: 0,
        ..ErrorSpec::default()
    }
}

/// 300 stations every 10 m building 1°/30 m from 5° to 75° while turning
/// 0.5°/30 m from 20°.
pub fn well_300(offset: FieldOffset, scale: [f64; 2]) -> WellSpec {
    WellSpec {
        stations: 300,
        md_step_m: 10.0,
        start_inc_deg: 5.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        start_azi_deg: 20.0,
        turn_deg_per_30m: 0.5,
        true_field_offset: offset,
        errors: errors(scale),
        ..WellSpec::default()
    }
}

/// 40 stations every 30 m building 1.5°/30 m from 10° while turning 2°/30 m
/// from 40°.
pub fn well_40(offset: FieldOffset, scale: [f64; 2]) -> WellSpec {
    WellSpec {
        stations: 40,
        md_step_m: 30.0,
        start_inc_deg: 10.0,
        build_deg_per_30m: 1.5,
        max_inc_deg: 80.0,
        start_azi_deg: 40.0,
        turn_deg_per_30m: 2.0,
        true_field_offset: offset,
        errors: errors(scale),
        ..WellSpec::default()
    }
}

pub fn off(total_nt: f64, dip_deg: f64) -> FieldOffset {
    FieldOffset { total_nt, dip_deg }
}

pub fn run_terms(
    recs: &[magfix::core::SurveyRecord],
    method: Method,
    reference: Reference,
    terms: Option<MsaTermsChoice>,
) -> GroupOutcome {
    let opts = CorrectOptions {
        method,
        reference: Some(reference),
        msa_terms: terms.unwrap_or_default(),
        ..CorrectOptions::default()
    };
    correct_group("test", recs, &opts).unwrap_or_else(|e| panic!("{method}: {e}"))
}

/// Azimuth RMS ÷ floor of `method` on `spec` with `seed`.
pub fn ratio(spec: &WellSpec, seed: u64, method: Method, terms: Option<MsaTermsChoice>) -> f64 {
    let sim = simulate_well(spec, seed).unwrap();
    let (recs, truth) = group(&sim, 0);
    let out = run_terms(&recs, method, spec.reference, terms);
    let mut s = Score::default();
    s.add(&out, &truth);
    s.ratio()
}

/// The issue's table, re-measured (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn issue_14_table() {
    let cases: Vec<(&str, WellSpec)> = vec![
        ("300, exact", well_300(off(0.0, 0.0), [1.0, 1.0])),
        (
            "300, +150 nT +0.15°",
            well_300(off(150.0, 0.15), [1.0, 1.0]),
        ),
        (
            "300, −100 nT +0.10° 1 % si",
            well_300(off(-100.0, 0.10), [1.01, 0.99]),
        ),
        ("40, exact", well_40(off(0.0, 0.0), [1.0, 1.0])),
        ("40, +90 nT −0.14°", well_40(off(90.0, -0.14), [1.0, 1.0])),
        (
            "40, +90 nT −0.14° 1 % si",
            well_40(off(90.0, -0.14), [1.01, 0.99]),
        ),
    ];
    for (name, spec) in &cases {
        let mut line = format!("{name:30}");
        for (m, t) in [
            (Method::None, None),
            (Method::Auto, None),
            (Method::Msa, Some(MsaTermsChoice::Biases)),
            (Method::Msa, Some(MsaTermsChoice::BiasesScalesCross)),
        ] {
            let r: Vec<f64> = (1..=5).map(|seed| ratio(spec, seed, m, t)).collect();
            let mean = r.iter().sum::<f64>() / r.len() as f64;
            let max = r.iter().cloned().fold(0.0, f64::max);
            line += &format!(" | {m} {mean:.3} (max {max:.3})");
        }
        eprintln!("{line}");
    }
}
