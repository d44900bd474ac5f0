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

/// 300 stations every 10 m building 3°/30 m from 5° to 88°, holding
/// magnetic azimuth 85° (near east–west horizontal).
pub fn well_east(offset: FieldOffset, scale: [f64; 2]) -> WellSpec {
    WellSpec {
        stations: 300,
        md_step_m: 10.0,
        start_inc_deg: 5.0,
        build_deg_per_30m: 3.0,
        max_inc_deg: 88.0,
        start_azi_deg: 85.0,
        turn_deg_per_30m: 0.0,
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
        ("88° near east, exact", well_east(off(0.0, 0.0), [1.0, 1.0])),
        (
            "88° near east, +150 +0.15",
            well_east(off(150.0, 0.15), [1.0, 1.0]),
        ),
        ("300, 2 % si, exact", well_300(off(0.0, 0.0), [1.02, 0.98])),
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

/// Per-seed accuracy figures of `auto` on a well.
struct Outcome {
    ratio: f64,
    /// (value, σ) of ΔF and ΔD.
    delta_f: (f64, f64),
    delta_d: (f64, f64),
    /// Station azimuth errors (corrected − true) over σ, clean stations.
    z: Vec<f64>,
    chosen: String,
    summary: magfix::GroupSummary,
}

fn auto(spec: &WellSpec, seed: u64) -> Outcome {
    let sim = simulate_well(spec, seed).unwrap();
    let (recs, truth) = group(&sim, 0);
    let out = run_terms(&recs, Method::Auto, spec.reference, None);
    let mut s = Score::default();
    s.add(&out, &truth);
    let msa = out.summary.msa.as_ref().expect("auto on a well runs MSA");
    let rc = msa
        .reference_correction
        .as_ref()
        .expect("reference corrected");
    let est = |e: &magfix::ReferenceEstimate| (e.value, e.sigma.unwrap());
    let z = msa
        .stations
        .iter()
        .zip(&truth)
        .filter(|(st, _)| !st.excluded)
        .filter_map(|(st, t)| {
            let e = crate::util::angle_diff(st.azi_deg?, t.attitude.azi_deg);
            Some(e / st.azi_sigma_deg?)
        })
        .collect();
    Outcome {
        ratio: s.ratio(),
        delta_f: est(&rc.delta_total_nt),
        delta_d: est(&rc.delta_dip_deg),
        z,
        chosen: msa
            .model_selection
            .as_ref()
            .map(|m| m.chosen.clone())
            .unwrap_or_default(),
        summary: out.summary.clone(),
    }
}

/// The mean of `auto`'s ratio over seeds 1..=n.
fn mean_ratio(spec: &WellSpec, n: u64) -> f64 {
    (1..=n).map(|s| auto(spec, s).ratio).sum::<f64>() / n as f64
}

/// Issue 14 §1: a standard-model reference error (true field +150 nT, dip
/// +0.15°) on 300 stations with ordinary BHA bias. Before: `auto` 22.6×
/// (scales trading off against bz), biases alone 4.8×.
///
/// Bound 1.1×: with the reference correction the model is the exact one;
/// 3 biases and 2 reference terms from 300 stations add ≈ √(5/300) ≈ 13 %
/// of the noise in quadrature on the worst-determined stations, ~1 % in
/// RMS; 1.1 is the issue's target. The estimated ΔF, ΔD: every seed within
/// 3σ (20 checks, P(|z| > 3) = 0.27 % each) and at least 8 of 10 seeds
/// within 2σ (Binomial(10, 0.954): P(< 8) ≈ 1 %).
#[test]
fn reference_error_on_300_stations_is_estimated() {
    let spec = well_300(off(150.0, 0.15), [1.0, 1.0]);
    let (mut within2_f, mut within2_d) = (0, 0);
    for seed in 1..=10 {
        let o = auto(&spec, seed);
        assert!(o.ratio <= 1.1, "seed {seed}: {:.3}× floor", o.ratio);
        let zf = (o.delta_f.0 - 150.0) / o.delta_f.1;
        let zd = (o.delta_d.0 - 0.15) / o.delta_d.1;
        assert!(
            zf.abs() <= 3.0 && zd.abs() <= 3.0,
            "seed {seed}: ΔF {:?}, ΔD {:?}",
            o.delta_f,
            o.delta_d
        );
        within2_f += usize::from(zf.abs() <= 2.0);
        within2_d += usize::from(zd.abs() <= 2.0);
        // The correction is stated in the summary.
        assert!(
            o.summary
                .method_detail
                .contains("reference corrected by ΔF"),
            "{}",
            o.summary.method_detail
        );
    }
    assert!(
        within2_f >= 8 && within2_d >= 8,
        "within 2σ: ΔF {within2_f}/10, ΔD {within2_d}/10"
    );
}

/// Issue 14 §1 with soft iron: −100 nT, +0.10°, 1 % x–y soft iron on 300
/// stations. Before: `auto` 15.2×. The scale model is needed and chosen.
#[test]
fn reference_error_with_soft_iron_on_300_stations() {
    let spec = well_300(off(-100.0, 0.10), [1.01, 0.99]);
    for seed in 1..=3 {
        let o = auto(&spec, seed);
        assert!(o.ratio <= 1.1, "seed {seed}: {:.3}×", o.ratio);
        assert!(
            o.chosen.contains("scale"),
            "seed {seed}: chose {}",
            o.chosen
        );
    }
}

/// Issue 14 §1 on 40 stations: +90 nT, −0.14°, with and without 1 % soft
/// iron. Before: `auto` 11.5× and 12.1×. Bound: the mean over 6 seeds
/// ≤ 1.1× (5–6 terms and 2 reference terms from 40 stations add
/// ≈ √(8/40) ≈ 45 % of the noise in quadrature at the worst-determined
/// stations, so single seeds spread by ±0.1; the mean is the issue's
/// figure).
#[test]
fn reference_error_on_40_stations() {
    for scale in [[1.0, 1.0], [1.01, 0.99]] {
        let spec = well_40(off(90.0, -0.14), scale);
        let r = mean_ratio(&spec, 6);
        assert!(r <= 1.1, "soft iron {scale:?}: mean {r:.3}×");
    }
}

/// Issue 14 §2: near east–west at 88° without soft iron the biases-only
/// model wins (before: `auto` took biases + scales + cross, 1.16×); with 2 %
/// soft iron the scale model wins. Bound 1.05× (the issue's): mean of 3
/// seeds. The summary states the criterion and every candidate's ΔBIC.
#[test]
fn model_is_chosen_by_bic() {
    let east = well_east(off(0.0, 0.0), [1.0, 1.0]);
    let soft = well_300(off(0.0, 0.0), [1.02, 0.98]);
    for (spec, want_scales) in [(&east, false), (&soft, true)] {
        let mut sum = 0.0;
        for seed in 1..=3 {
            let o = auto(spec, seed);
            sum += o.ratio;
            assert_eq!(
                o.chosen.contains("scale"),
                want_scales,
                "seed {seed}: {}",
                o.summary.method_detail
            );
            let sel = o
                .summary
                .msa
                .as_ref()
                .unwrap()
                .model_selection
                .as_ref()
                .unwrap();
            assert!(sel.criterion.starts_with("BIC"));
            assert!(
                o.summary.method_detail.contains("ΔBIC"),
                "{}",
                o.summary.method_detail
            );
            // The chosen model has the smallest BIC among those compared.
            let best = sel
                .candidates
                .iter()
                .filter_map(|c| c.bic)
                .fold(f64::INFINITY, f64::min);
            let chosen = sel
                .candidates
                .iter()
                .find(|c| c.name == sel.chosen)
                .unwrap();
            assert_eq!(chosen.bic, Some(best));
        }
        let mean = sum / 3.0;
        assert!(mean <= 1.05, "scales {want_scales}: mean {mean:.3}×");
    }
}

/// Issue 14 §4: the stated azimuth σ covers the error — ≥ 99 % of clean
/// stations within 3σ over seeds and wells (exact and inexact references,
/// with and without soft iron, 40 and 300 stations). For a Gaussian error
/// with the right σ, 99.73 % lie within 3σ; the RMS of z is near 1 (σ not
/// inflated: within [0.8, 1.2] over ~2000 stations, whose own sampling
/// spread is ~2 %, the rest model approximations).
#[test]
fn station_azimuth_sigma_covers_the_error() {
    let specs = [
        well_300(off(150.0, 0.15), [1.0, 1.0]),
        well_300(off(-100.0, 0.10), [1.01, 0.99]),
        well_40(off(90.0, -0.14), [1.0, 1.0]),
        well_40(off(0.0, 0.0), [1.01, 0.99]),
    ];
    let mut z = Vec::new();
    for spec in &specs {
        for seed in 1..=4 {
            z.extend(auto(spec, seed).z);
        }
    }
    let within = z.iter().filter(|v| v.abs() <= 3.0).count() as f64 / z.len() as f64;
    let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
    eprintln!(
        "{} stations: {:.2} % within 3σ, RMS z {rms:.3}",
        z.len(),
        100.0 * within
    );
    assert!(z.len() > 1000);
    assert!(within >= 0.99, "{:.2} % within 3σ", 100.0 * within);
    assert!((0.8..1.2).contains(&rms), "RMS z {rms:.3}");
}

/// Issue 14 §4: a sliding run (toolface 0 ± 10°) cannot separate the x–y
/// bias (120/−90 nT here) from the earth field: the radial terms are held,
/// and their OWSG prior (70 nT) must show in every station's σ. Before:
/// 4.6× the floor with `azimuth_sigma_deg: null`.
#[test]
fn sliding_run_sigma_covers_the_held_radial_bias() {
    use magfix::simulate::Toolface;
    let spec = WellSpec {
        toolface: Toolface::Sliding {
            centre_deg: 0.0,
            spread_deg: 10.0,
        },
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([120.0, -90.0, 700.0]),
            ..errors([1.0, 1.0])
        },
        ..well_300(off(0.0, 0.0), [1.0, 1.0])
    };
    let mut z = Vec::new();
    for seed in 1..=4 {
        let o = auto(&spec, seed);
        assert!(o.summary.azimuth_sigma_deg.is_some());
        assert!(
            o.summary
                .warnings
                .iter()
                .any(|w| w.to_string().contains("not separable"))
        );
        z.extend(o.z);
    }
    let within = z.iter().filter(|v| v.abs() <= 3.0).count() as f64 / z.len() as f64;
    eprintln!(
        "sliding: {} stations, {:.2} % within 3σ",
        z.len(),
        100.0 * within
    );
    assert!(within >= 0.99, "{:.2} % within 3σ", 100.0 * within);
}

/// A 300-station well with BHA bias (80, −60, 400) nT, the axial bias
/// changing to `bz_after` at each of `changes` (station indices), and a
/// reference error of +150 nT, +0.15° (`inexact`) or none.
fn bha_runs(changes: &[(usize, f64)], inexact: bool) -> WellSpec {
    use magfix::simulate::BhaChange;
    let mut spec = WellSpec {
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([80.0, -60.0, 400.0]),
            ..errors([1.0, 1.0])
        },
        ..well_300(
            if inexact {
                off(150.0, 0.15)
            } else {
                off(0.0, 0.0)
            },
            [1.0, 1.0],
        )
    };
    if let Some(&(station, bz)) = changes.first() {
        spec.bha_change = Some(BhaChange {
            station,
            hard_iron_nt: [80.0, -60.0, bz],
        });
    }
    spec
}

/// The axial-change warnings of a correction: (first data row, md, bz
/// before, bz after).
fn changes_warned(s: &magfix::GroupSummary) -> Vec<(usize, Option<f64>, (f64, f64), (f64, f64))> {
    s.warnings
        .iter()
        .filter_map(|w| match w {
            magfix::Warning::AxialChange {
                first_data_row,
                md,
                bz_before_nt,
                bz_after_nt,
                ..
            } => Some((*first_data_row, *md, *bz_before_nt, *bz_after_nt)),
            _ => None,
        })
        .collect()
}

/// Issue 14 §3: one group, two BHA runs (axial bias 400 → 1300 nT at
/// station 150 of 300). Before: located 0, 6 and 9 stations off on seeds
/// 1–3 (a scan of the one-run fit's residuals, whose bz and reference
/// correction absorb part of the step). Now a two-part refit: within 3
/// stations (the issue's "a few") on every seed, change position (60, 150,
/// 240: at 240 the one-run fit excludes the stations after the change as
/// outliers) and magnitude (+900, +150 nT, −600 nT), with an exact and an
/// inexact reference. The evidence: md, and the two axial estimates within
/// 4σ of the truth (σ from the two-part fit; 4σ, not 3, over 36 checks with
/// the reference correction trading with bz at the 1σ level).
fn located_over(cases: &[(usize, f64, bool)], seeds: &[u64]) {
    for &(at, bz, inexact) in cases {
        for &seed in seeds {
            let spec = bha_runs(&[(at, bz)], inexact);
            let o = auto(&spec, seed);
            let sim = simulate_well(&spec, seed).unwrap();
            let w = changes_warned(&o.summary);
            assert_eq!(
                w.len(),
                1,
                "change at {at} to {bz}, seed {seed}: {:?}",
                o.summary.warnings
            );
            let (row, md, before, after) = w[0];
            assert!(
                row.abs_diff(at) <= 3,
                "change at {at} to {bz}, seed {seed}: located at row {row}"
            );
            assert_eq!(md, sim.rows[row].md, "md of row {row}");
            for (est, truth) in [(before, 400.0), (after, bz)] {
                assert!(
                    (est.0 - truth).abs() <= 4.0 * est.1 && est.1 > 0.0 && est.1 < 50.0,
                    "change at {at} to {bz}, seed {seed}: bz {est:?} against {truth}"
                );
            }
            let text = o
                .summary
                .warnings
                .iter()
                .find(|w| matches!(w, magfix::Warning::AxialChange { .. }))
                .unwrap()
                .to_string();
            assert!(
                text.contains("--split-runs") && text.contains("√F"),
                "{text}"
            );
        }
    }
}

/// [`located_over`], the cheap slice: the issue's case, a change near the
/// end, a small change with an inexact reference; one seed each.
#[test]
fn bha_change_inside_a_group_is_located() {
    located_over(&[(150, 1300.0, false)], &[1]);
    located_over(&[(240, 1300.0, false)], &[2]);
    located_over(&[(150, 550.0, true)], &[3]);
}

/// [`located_over`], the sweep: 6 cases × 8 seeds.
#[test]
#[ignore]
fn bha_change_location_sweep() {
    located_over(
        &[
            (150, 1300.0, false),
            (150, 1300.0, true),
            (60, 1300.0, true),
            (240, 1300.0, false),
            (150, 550.0, true),
            (200, -200.0, false),
        ],
        &[1, 2, 3, 4, 5, 6, 7, 8],
    );
}

/// A well without a change is never split nor warned: seeds × 2 wells
/// (exact and inexact reference, with 1 % soft iron on the second). The
/// threshold is a Bonferroni bound over the 300 splits at 1 % family-wise
/// (floored at 5σ), so one false alarm in these files would be a defect.
fn no_split_over(seeds: std::ops::RangeInclusive<u64>) {
    let plain = bha_runs(&[], false);
    let soft = well_300(off(150.0, 0.15), [1.01, 0.99]);
    for seed in seeds {
        for spec in [&plain, &soft] {
            let sim = simulate_well(spec, seed).unwrap();
            let (recs, _) = group(&sim, 0);
            let opts = CorrectOptions {
                reference: Some(spec.reference),
                split_runs: true,
                ..CorrectOptions::default()
            };
            let o = correct_group("w", &recs, &opts).unwrap();
            assert!(
                o.runs.is_empty(),
                "seed {seed}: split into {}",
                o.runs.len()
            );
            assert!(
                changes_warned(&o.summary).is_empty(),
                "seed {seed}: {:?}",
                o.summary.warnings
            );
        }
    }
}

#[test]
fn a_well_without_a_change_is_never_split() {
    no_split_over(1..=2);
}

/// Issue 14 §3 with `--split-runs`: the group is corrected as two runs,
/// `test#1` and `test#2`, each as good as split by hand at the true change
/// (within 0.01 of its ratio) and at ≤ 1.1× its own noise floor in the mean
/// over the seeds (before: one run, 2.3×; single seeds ≤ 1.2: a 150-station
/// half in the hold section determines the reference correction less well,
/// by hand as well).
fn split_runs_over(cases: &[(usize, bool)], n_seeds: u64) {
    for &(at, inexact) in cases {
        let mut sum = [0.0; 2];
        for seed in 1..=n_seeds {
            let spec = bha_runs(&[(at, 1300.0)], inexact);
            let sim = simulate_well(&spec, seed).unwrap();
            let (recs, truth) = group(&sim, 0);
            let opts = CorrectOptions {
                reference: Some(spec.reference),
                split_runs: true,
                ..CorrectOptions::default()
            };
            let plain = CorrectOptions {
                split_runs: false,
                ..opts.clone()
            };
            let o = correct_group("test", &recs, &opts).unwrap();
            let labels: Vec<&str> = o.runs.iter().map(|r| r.group.as_str()).collect();
            assert_eq!(labels, ["test#1", "test#2"], "seed {seed}");
            assert_eq!(o.rows.len(), recs.len());
            assert!(o.runs[1].warnings.iter().any(|w| matches!(
                w,
                magfix::Warning::SplitRun {
                    run: 2,
                    of: 2,
                    change: Some(_),
                    ..
                }
            )));
            let n1 = o.runs[0].n_samples;
            for (part, range) in [(0, 0..n1), (1, n1..recs.len())] {
                let mut s = Score::default();
                let sub = GroupOutcome {
                    rows: o.rows[range.clone()].to_vec(),
                    summary: o.runs[part].clone(),
                    runs: Vec::new(),
                };
                s.add(&sub, &truth[range]);
                let hand_range = if part == 0 { 0..at } else { at..recs.len() };
                let hand = correct_group("h", &recs[hand_range.clone()], &plain).unwrap();
                let mut h = Score::default();
                h.add(&hand, &truth[hand_range]);
                assert!(
                    (s.ratio() - h.ratio()).abs() <= 0.01 && s.ratio() <= 1.2,
                    "change at {at}, seed {seed}, run {}: {:.3}× (by hand {:.3}×)",
                    part + 1,
                    s.ratio(),
                    h.ratio()
                );
                sum[part] += s.ratio();
            }
            // The one-run correction is far off the floor.
            let mut s = Score::default();
            s.add(&correct_group("test", &recs, &plain).unwrap(), &truth);
            assert!(s.ratio() > 1.5, "seed {seed}: one run {:.3}×", s.ratio());
        }
        for (part, v) in sum.iter().enumerate() {
            assert!(
                v / 4.0 <= 1.1,
                "change at {at}, run {}: mean {:.3}×",
                part + 1,
                v / 4.0
            );
        }
    }
}

/// [`split_runs_over`], the cheap slice: the issue's case with an inexact
/// reference, 2 seeds.
#[test]
fn split_runs_corrects_each_run_at_the_floor() {
    split_runs_over(&[(150, true)], 2);
}

/// [`split_runs_over`], the sweep: 4 seeds, also an exact reference and an
/// earlier change.
#[test]
#[ignore]
fn split_runs_sweep() {
    split_runs_over(&[(150, true), (150, false), (100, true)], 4);
}

/// Two BHA changes in one group (400 → 1300 at station 90, → 700 at 180):
/// binary segmentation splits it into three runs, at ≤ 3 stations of each
/// change.
#[test]
fn split_runs_finds_two_changes() {
    for seed in [1] {
        let spec = bha_runs(&[(90, 1300.0)], true);
        let mut sim = simulate_well(&spec, seed).unwrap();
        // The second change: the readings of stations ≥ 180 lose 600 nT
        // of axial bias (the simulator has one change; a second is the
        // same step applied to its readings, the truth unchanged).
        for r in sim.rows.iter_mut() {
            if r.station >= 180 {
                r.reading.b.z -= 600.0;
            }
        }
        let (recs, truth) = group(&sim, 0);
        let opts = CorrectOptions {
            reference: Some(spec.reference),
            split_runs: true,
            ..CorrectOptions::default()
        };
        let o = correct_group("w", &recs, &opts).unwrap();
        assert_eq!(
            o.runs.len(),
            3,
            "seed {seed}: {:?}",
            o.runs.iter().map(|r| &r.warnings).collect::<Vec<_>>()
        );
        let mut start = 0usize;
        for (k, want) in [(0usize, 0usize), (1, 90), (2, 180)] {
            assert!(
                start.abs_diff(want) <= 3,
                "seed {seed}: run {} starts at {start}",
                k + 1
            );
            start += o.runs[k].n_samples;
        }
        // As good as split by hand at the true changes (100-station runs:
        // ≤ 1.2× their floor on these seeds).
        let mut s = Score::default();
        s.add(&o, &truth);
        let mut h = Score::default();
        let plain = CorrectOptions {
            split_runs: false,
            ..opts.clone()
        };
        for r in [0..90, 90..180, 180..recs.len()] {
            h.add(
                &correct_group("h", &recs[r.clone()], &plain).unwrap(),
                &truth[r],
            );
        }
        assert!(
            (s.ratio() - h.ratio()).abs() <= 0.01 && s.ratio() <= 1.2,
            "seed {seed}: {:.3}× (by hand {:.3}×)",
            s.ratio(),
            h.ratio()
        );
    }
}

/// 100 stations every 30 m building 1.5°/30 m from `inc` to `inc + 3`°, then
/// holding while turning 0.5°/30 m from `azi` (about 50° over the hold), with
/// random toolface: one inclination, but not one attitude.
fn hold(inc: f64, azi: f64, offset: FieldOffset) -> WellSpec {
    WellSpec {
        stations: 100,
        md_step_m: 30.0,
        start_inc_deg: inc,
        build_deg_per_30m: 1.5,
        max_inc_deg: inc + 3.0,
        start_azi_deg: azi,
        turn_deg_per_30m: 0.5,
        true_field_offset: offset,
        errors: errors([1.0, 1.0]),
        ..WellSpec::default()
    }
}

/// A hold at 72–75° with random toolface spans < 3° of inclination and the
/// whole toolface circle, as a rotation test does. Taken for one (one
/// attitude, fitted as an ellipse against the reference taken as exact),
/// a standard-model reference error (+150 nT, +0.15°) costs 2.7–4.2× the
/// floor at 72° and 1.8–2.0× at 45° (the cases below), where MSA, which
/// estimates the reference correction, gives 1.01–1.27×. The
/// tool axis turns ~50° in azimuth along the hold, which no toolface
/// harmonic of the interference explains: it is a well, and `auto` runs
/// MSA. Bound 1.5×: at one inclination the reference correction is partly
/// prior-determined (ΔF's σ ≈ 54 of the prior's 88 nT), which costs up to
/// ~25 % over the noise on these seeds.
#[test]
fn a_hold_with_random_toolface_is_not_a_rotation_test() {
    for (inc, azi) in [(72.0, 20.0), (72.0, 200.0), (45.0, 120.0)] {
        for seed in 1..=2 {
            let o = auto(&hold(inc, azi, off(150.0, 0.15)), seed);
            eprintln!(
                "hold {inc}° from {azi}°, seed {seed}: {:.2}× ({})",
                o.ratio, o.chosen
            );
            assert!(
                o.summary.method_detail.starts_with("well"),
                "{}",
                o.summary.method_detail
            );
            assert!(
                o.ratio <= 1.5,
                "hold {inc}° {azi}° seed {seed}: {:.2}×",
                o.ratio
            );
        }
    }
}

/// The same hold with the simulator's default soft iron (x–y scales 1.01 /
/// 0.99, cross-coupling 0.004): the scale and cross-coupling model is
/// needed, and must not be rejected for leaving ΔF prior-dominated (at one
/// inclination its σ is 72–86 nT of the prior's 88 nT, where biases alone
/// determine it): the azimuth σ carries the prior and stays within its
/// limit. Biases alone: 5.3× (exact reference) and 5.6× (+150 nT, +0.15°);
/// the full model, chosen by BIC: 1.03–1.17× and 1.16–1.44× on seeds 1, 2. Bound 1.5×: the fit's σ predicts 1.09× for a
/// reference error of the prior's size; +150 nT is 1.7 prior σ, and ΔF,
/// prior-dominated here, passes it into the azimuth nearly whole, so the
/// correction's error is ~5 of its σ² (q, measured 4.97 on seed 1):
/// √(1 + 5 (1.09² − 1)) ≈ 1.39.
#[test]
fn a_soft_iron_hold_gets_the_scale_model() {
    for offset in [off(0.0, 0.0), off(150.0, 0.15)] {
        for seed in 1..=2 {
            let spec = WellSpec {
                errors: ErrorSpec {
                    soft_iron_scale: [1.01, 0.99],
                    soft_iron_cross: 0.004,
                    ..errors([1.0, 1.0])
                },
                ..hold(72.0, 40.0, offset)
            };
            let o = auto(&spec, seed);
            let fc = floor_check(&spec, seed);
            eprintln!(
                "soft-iron hold {offset:?}, seed {seed}: {:.2}× ({}), expected {:.3}, q {:.2}",
                o.ratio, o.chosen, fc.expected, fc.q
            );
            assert!(o.chosen.contains("cross"), "{}", o.summary.method_detail);
            assert!(o.ratio <= 1.5, "{offset:?} seed {seed}: {:.2}×", o.ratio);
        }
    }
}

/// The other side of the rule: rotation tests stay rotation tests, at low
/// and high inclination, with a large cross-axial bias and 2 % soft iron
/// (which swing the raw azimuth with the toolface by up to tens of degrees
/// near vertical).
#[test]
fn rotation_tests_stay_rotation_tests_whatever_their_interference() {
    use magfix::simulate::{RotationSpec, simulate_rotation};
    for inc in [3.0, 20.0, 60.0, 88.0] {
        let spec = RotationSpec {
            inc_deg: inc,
            azimuths_deg: vec![30.0, 100.0, 250.0],
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Fixed([900.0, -700.0, 1200.0]),
                soft_iron_scale: [1.02, 0.98],
                soft_iron_cross: 0.01,
                ..ErrorSpec::default()
            },
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&spec, 7).unwrap();
        for g in 0..sim.groups.len() {
            let (recs, _) = group(&sim, g);
            let out = run_terms(&recs, Method::Auto, spec.reference, None);
            assert!(
                out.summary.method_detail.starts_with("rotation test"),
                "inc {inc}, group {g}: {}",
                out.summary.method_detail
            );
        }
    }
}

/// One seed of a well under `auto`'s model choice: the measured azimuth
/// RMS ÷ floor, the ratio the stated σ predicts, and how large the
/// correction's realised error was against its σ.
///
/// Each clean station's σ splits into the correction's share `p` and the
/// noise share `n` (σ² = p² + n²). A correct σ predicts the RMS ÷ floor
/// `√(Σ(p² + n²)/Σn²)` on average over noise draws (the Cramér–Rao
/// expectation of the linearised fit); the correction's realised error at a
/// station is the corrected azimuth minus the noise-only one, and
/// `q = Σ(e − f)²/Σp²` says how many of its σ² this draw took (mean 1).
struct FloorCheck {
    measured: f64,
    expected: f64,
    q: f64,
    chosen: String,
}

fn floor_check(spec: &WellSpec, seed: u64) -> FloorCheck {
    use magfix_fit::msa::{
        ModelCandidate, MsaOptions, MsaTerms, msa_select, stations_from_records,
    };
    let sim = simulate_well(spec, seed).unwrap();
    let (recs, truth) = group(&sim, 0);
    let out = run_terms(&recs, Method::Auto, spec.reference, None);
    let mut score = Score::default();
    score.add(&out, &truth);
    let stations = stations_from_records(&recs).unwrap();
    let mopts = MsaOptions {
        terms: MsaTerms::Biases,
        reference_prior: magfix::ReferenceUncertainty::default().prior(),
        ..MsaOptions::default()
    };
    let (rep, sel) = msa_select(
        &stations,
        &spec.reference,
        &mopts,
        &ModelCandidate::ladder(),
    )
    .unwrap();
    let (mut p2, mut n2, mut d2) = (0.0, 0.0, 0.0);
    for (st, t) in rep.stations.iter().zip(&truth) {
        if st.excluded.is_some() || t.kind != magfix::simulate::OutlierKind::None {
            continue;
        }
        let (Some(tot), Some(p), Some(a), Some(f)) = (
            st.azi_sigma_deg,
            st.azi_sigma_param_deg,
            st.azi_deg,
            t.azi_noise_only_deg,
        ) else {
            continue;
        };
        p2 += p * p;
        n2 += (tot * tot - p * p).max(0.0);
        d2 += crate::util::angle_diff(a, f).powi(2);
    }
    FloorCheck {
        measured: score.ratio(),
        expected: ((p2 + n2) / n2).sqrt(),
        q: d2 / p2,
        chosen: sel.candidates[sel.chosen].name.to_string(),
    }
}

/// Over `n` seeds of the 40-station well with 1 % soft iron and a
/// +90 nT/−0.14° reference error: the RMS of the measured ratios, of the
/// σ-predicted ones, the mean q, and the per-seed extremes. Each bound is
/// 3 standard errors of its own spread over the seeds.
fn soft_iron_40_over(n: u64) {
    let spec = well_40(off(90.0, -0.14), [1.01, 0.99]);
    let checks: Vec<FloorCheck> = (1..=n).map(|seed| floor_check(&spec, seed)).collect();
    let nf = n as f64;
    let mean = |f: &dyn Fn(&FloorCheck) -> f64| checks.iter().map(f).sum::<f64>() / nf;
    let se = |f: &dyn Fn(&FloorCheck) -> f64| {
        let m = mean(f);
        (checks.iter().map(|c| (f(c) - m).powi(2)).sum::<f64>() / (nf - 1.0) / nf).sqrt()
    };
    for (seed, c) in checks.iter().enumerate() {
        eprintln!(
            "seed {}: measured {:.3}, expected {:.3}, q {:.2}, {}",
            seed + 1,
            c.measured,
            c.expected,
            c.q,
            c.chosen
        );
    }
    let m2 = mean(&|c| c.measured.powi(2));
    let e2 = mean(&|c| c.expected.powi(2));
    let d = mean(&|c| c.measured.powi(2) - c.expected.powi(2));
    let d_se = se(&|c| c.measured.powi(2) - c.expected.powi(2));
    let q = mean(&|c| c.q);
    let q_se = se(&|c| c.q);
    eprintln!(
        "RMS over {n} seeds: measured {:.3}, expected {:.3}; mean q {q:.2} ± {q_se:.2}",
        m2.sqrt(),
        e2.sqrt()
    );
    // The issue's target holds on average; single seeds spread about it.
    assert!(m2.sqrt() <= 1.1, "RMS {:.3}", m2.sqrt());
    // What the σ predicts is what is measured: no excess a better estimator
    // could remove.
    assert!(
        d.abs() <= 3.0 * d_se,
        "measured² − expected² = {d:.4} ± {d_se:.4}"
    );
    // The correction's realised error is its σ's size on average.
    assert!((q - 1.0).abs() <= 3.0 * q_se, "q {q:.2} ± {q_se:.2}");
}

/// Issue 14 §1: single seeds of the 40-station soft-iron well reach 1.17×
/// (seed 2) and more (seed 11: 1.22×, seed 37: 1.34× of 40), above the
/// 1.1× target. Not a defect: it is the floor of that information content.
/// The fit's own σ predicts 1.06–1.09× per seed (the Cramér–Rao
/// expectation of the linearised fit: 5–6 terms and 2 reference terms from
/// 40 stations), and over 40 seeds the RMS measured is 1.078× against 1.075×
/// predicted; the correction's realised error is 1.0 of its σ² on average
/// (q), and a single seed's ratio of two 40-station RMS spreads by ~±0.1
/// about the expectation (noise-only floor and correction error both drawn
/// once). 20 seeds here; 40 in the ignored sweep.
#[test]
fn soft_iron_40_is_at_its_information_floor() {
    soft_iron_40_over(20);
}

#[test]
#[ignore = "40 seeds"]
fn soft_iron_40_floor_sweep() {
    soft_iron_40_over(40);
}

/// Issue 14 §4, short-collar: the stated σ holds the priors' errors; soft
/// iron, which they do not hold, shows in the residuals against the
/// reference (variance factor > 1) and scales the σ up. Within the priors
/// (50/−40 nT x–y bias, no soft iron, exact reference) the factor stays
/// below 1 (measured 0.2: the reference prior of 88 nT/0.14° is not drawn
/// here) and is not applied; with 2 % x–y soft iron it is 11.0 and the
/// rows' errors are within 3σ for ≥ 95 % of them (measured 100 %; 43 %
/// without the factor: the scaled σ errs on the safe side, the soft iron
/// moving the residual and the azimuth differently; one well, its rows
/// share one soft iron, so no binomial bound applies).
#[test]
fn short_collar_variance_factor_sees_soft_iron() {
    for (scale, soft) in [([1.0, 1.0], false), ([1.02, 0.98], true)] {
        let spec = WellSpec {
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Fixed([50.0, -40.0, 600.0]),
                ..errors(scale)
            },
            ..well_300(off(0.0, 0.0), scale)
        };
        let sim = simulate_well(&spec, 3).unwrap();
        let (recs, truth) = group(&sim, 0);
        let out = run_terms(&recs, Method::ShortCollar, spec.reference, None);
        let vf = out
            .summary
            .short_collar
            .as_ref()
            .unwrap()
            .variance_factor
            .unwrap();
        let (mut n, mut within, mut within_unscaled) = (0, 0, 0);
        for (r, t) in out.rows.iter().zip(&truth) {
            if let (Some(a), Some(s)) = (r.azi_deg, r.azi_sigma_deg) {
                n += 1;
                let e = crate::util::angle_diff(a, t.attitude.azi_deg).abs();
                within += usize::from(e <= 3.0 * s);
                within_unscaled += usize::from(e <= 3.0 * s / vf.max(1.0).sqrt());
            }
        }
        let frac = within as f64 / n as f64;
        eprintln!(
            "soft iron {soft}: variance factor {vf:.2}, {:.1} % of {n} within 3σ ({:.1} % unscaled)",
            100.0 * frac,
            100.0 * within_unscaled as f64 / n as f64
        );
        if soft {
            assert!(vf > 2.0, "{vf}");
        } else {
            assert!(vf < 1.0, "{vf}");
        }
        assert!(frac >= 0.95, "soft iron {soft}: {:.1} %", 100.0 * frac);
    }
}
