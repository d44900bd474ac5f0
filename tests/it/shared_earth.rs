//! Issue 15 §3(3): with shared interference (`--shared-interference`), a
//! group disturbed by a field fixed in the earth frame — the paper's casing
//! on a stand next to one bearing — is flagged, left out of the shared fit
//! when the other groups agree without it, and its σ widened.

use crate::util::{Score, angle_diff, group};
use magfix::core::{Reference, SurveyRecord};
use magfix::simulate::{
    EarthField, EarthFrame, ErrorSpec, HardIronSpec, RotationSpec, TruthRow, simulate_rotation,
};
use magfix::{CorrectOptions, GroupOutcome, Method, Warning, correct_group, correct_groups};

type Groups = Vec<(String, Vec<SurveyRecord>, Vec<TruthRow>)>;

fn groups_of(spec: &RotationSpec, seed: u64) -> Groups {
    let sim = simulate_rotation(spec, seed).unwrap();
    (0..sim.groups.len())
        .map(|g| {
            let (r, t) = group(&sim, g);
            (sim.groups[g].clone(), r, t)
        })
        .collect()
}

/// Mean signed azimuth error against the true bearing over the group's
/// unflagged rows, degrees.
fn mean_error(out: &GroupOutcome, truth: &[TruthRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (row, t) in out.rows.iter().zip(truth) {
        if let (false, Some(a)) = (row.noise, row.azi_deg) {
            s += angle_diff(a, t.attitude.azi_deg);
            n += 1;
        }
    }
    s / n as f64
}

fn shared(gs: &Groups, reference: Reference) -> Vec<GroupOutcome> {
    let input: Vec<(&str, &[SurveyRecord])> = gs
        .iter()
        .map(|(n, r, _)| (n.as_str(), r.as_slice()))
        .collect();
    let opts = CorrectOptions {
        reference: Some(reference),
        shared_interference: true,
        ..CorrectOptions::default()
    };
    correct_groups(&input, &opts).unwrap()
}

fn paper_error(name: &str, recs: &[SurveyRecord], truth: &[TruthRow], r: Reference) -> f64 {
    let opts = CorrectOptions {
        method: Method::Paper,
        reference: Some(r),
        ..CorrectOptions::default()
    };
    mean_error(&correct_group(name, recs, &opts).unwrap(), truth)
}

fn external(o: &GroupOutcome) -> Option<(bool, f64, f64)> {
    o.summary.warnings.iter().find_map(|w| match w {
        Warning::ExternalDisturbance {
            excluded,
            misfit_nt,
            sigma_deg,
            ..
        } => Some((*excluded, *misfit_nt, *sigma_deg)),
        _ => None,
    })
}

/// The shared-iron bench (the paper's eight bearings and the two on the
/// singular curve, one tool's iron) with one more group rotated next to a
/// casing. Before issue 15 §3(3) the casing group's data pulled the shared
/// fit: every clean bearing erred 0.13–0.39° (σ 0.007°), the casing group
/// −1.12° with σ 0.008° (145σ), nothing named it, and every group was
/// reported disagreeing (measured, seeds 5 and 6: casing 1 500 nT along the
/// bearing at 150°; seeds 7 and 8, a (400, 300, 300) nT NED field at 240°:
/// clean bearings to 0.11°, the casing group −0.44° with σ 0.003°).
#[test]
fn a_casing_next_to_one_bearing_is_flagged_and_left_out() {
    let bench = RotationSpec::shared_iron_bench();
    for (seed, azi, field) in [
        (
            5u64,
            150.0,
            EarthField {
                nt: [1500.0, 0.0, 0.0],
                frame: EarthFrame::Bearing,
            },
        ),
        (
            7,
            240.0,
            EarthField {
                nt: [400.0, 300.0, 300.0],
                frame: EarthFrame::Ned,
            },
        ),
    ] {
        let mut gs = groups_of(&bench, seed);
        let mut one = bench.clone();
        one.azimuths_deg = vec![azi];
        one.earth_field = Some(field);
        let mut d = groups_of(&one, seed + 1);
        d[0].0 = format!("casing{azi}");
        gs.extend(d);
        let out = shared(&gs, bench.reference);
        let last = gs.len() - 1;
        for (k, (name, recs, truth)) in gs.iter().enumerate() {
            let o = &out[k];
            let s = o.summary.shared_interference.as_ref().unwrap();
            let e = mean_error(o, truth);
            let sa = o.summary.azimuth_sigma_deg.unwrap();
            let mut score = Score::default();
            score.add(o, truth);
            eprintln!(
                "seed {seed} {name}: error {e:+.4}° σ {sa:.4}° ({:.3}× floor), paper {:+.4}°, {:?}",
                score.ratio(),
                paper_error(name, recs, truth, bench.reference),
                external(o)
            );
            assert_eq!(
                s.agreement.excluded,
                [gs[last].0.clone()],
                "{:?}",
                s.agreement
            );
            assert!(s.agreement.agree, "{:?}", s.agreement);
            let noted = o.rows.iter().filter(|r| r.qc.notes.external_disturbance);
            if k == last {
                // Named, left out, its σ covering its error.
                assert!(s.excluded && s.disagrees);
                let (excluded, misfit, share) = external(o).expect("flagged");
                assert!(excluded && misfit > 100.0, "{misfit}");
                assert!(share > 0.0 && share <= sa);
                assert!(e.abs() <= 3.0 * sa, "{name}: {e:+.4}° > 3σ ({sa:.4}°)");
                assert!(sa <= 20.0 * e.abs(), "{name}: σ {sa}° for {e}°");
                assert_eq!(noted.count(), o.rows.len());
                assert!(
                    o.rows
                        .iter()
                        .all(|r| r.qc.to_string().contains("external_disturbance"))
                );
            } else {
                // The other bearings are corrected as if it were not there:
                // at the noise floor, the two singular ones included.
                assert!(!s.excluded && external(o).is_none(), "{name}");
                assert_eq!(noted.count(), 0);
                assert!(score.ratio() <= 1.05, "{name}: {:.3}×", score.ratio());
            }
        }
    }
}

/// The issue's case: a casing of 1 500 nT along each group's bearing,
/// inclination 70°, four bearings, no tool iron (F 50 050 nT, dip 45.2°),
/// and the southern hemisphere. Every group carries a field the shared
/// model cannot explain and no two agree without it: all are flagged and
/// their σ covers the error, which is no larger than the paper method's.
/// Before: errors 0.18–0.37° with σ 0.008–0.010° (20–40σ), no group flagged.
#[test]
fn the_issue_case_every_bearing_disturbed() {
    for (seed, dip, azimuths) in [
        (41u64, 45.2, vec![30.0, 120.0, 210.0, 330.0]),
        (42, -45.2, vec![60.0, 150.0, 240.0, 330.0]),
    ] {
        let reference = Reference::new(50_050.0, dip).unwrap();
        let spec = RotationSpec {
            reference,
            inc_deg: 70.0,
            azimuths_deg: azimuths,
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Fixed([0.0; 3]),
                soft_iron_scale: [1.0, 1.0],
                soft_iron_cross: 0.0,
                spike_fraction: 0.0,
                bursts: 0,
                ..ErrorSpec::default()
            },
            earth_field: Some(EarthField {
                nt: [1500.0, 0.0, 0.0],
                frame: EarthFrame::Bearing,
            }),
            ..RotationSpec::default()
        };
        let gs = groups_of(&spec, seed);
        let out = shared(&gs, reference);
        let (mut worst, mut worst_paper) = (0.0f64, 0.0f64);
        for (k, (name, recs, truth)) in gs.iter().enumerate() {
            let o = &out[k];
            let e = mean_error(o, truth);
            let sa = o.summary.azimuth_sigma_deg.unwrap();
            let p = paper_error(name, recs, truth, reference);
            eprintln!(
                "D {dip} {name}: error {e:+.4}° σ {sa:.4}°, paper {p:+.4}°, {:?} {:?}",
                external(o),
                o.summary
                    .shared_interference
                    .as_ref()
                    .unwrap()
                    .agreement
                    .excluded
            );
            assert!(external(o).is_some(), "{name}: {:?}", o.summary.warnings);
            assert!(o.rows.iter().all(|r| r.qc.notes.external_disturbance));
            assert!(e.abs() <= 3.0 * sa, "{name}: {e:+.4}° > 3σ ({sa:.4}°)");
            assert!(sa <= 20.0 * e.abs().max(0.05), "{name}: σ {sa}° for {e}°");
            worst = worst.max(e.abs());
            worst_paper = worst_paper.max(p.abs());
        }
        assert!(
            worst <= worst_paper,
            "D {dip}: {worst}° vs paper {worst_paper}°"
        );
    }
}

/// The casing next to a bearing on the singular curve (68.8°): that group's
/// own fit holds its scale, so the agreement test cannot test it; the test
/// of its mean residual can. Before (with the agreement test alone) it was
/// kept in the fit and pulled it: every other bearing was then flagged as
/// disturbed, and the casing group erred −2.22° with σ 0.07° (32σ), its QC
/// after failing 719 of 720 rows. Now it is the one left out and every other
/// bearing is at the floor. Its σ (0.65°) does not cover its error (2.23°,
/// 3.4σ): the field lies mostly along magnetic east there (1 398 of its
/// 1 500 nT), which the unseen share takes as large as the seen part over √2
/// — the isotropic assumption's limit, stated in the README.
#[test]
fn a_casing_next_to_a_singular_bearing_is_left_out() {
    let bench = RotationSpec::shared_iron_bench();
    let mut gs = groups_of(&bench, 5);
    let mut one = bench.clone();
    one.azimuths_deg = vec![68.8];
    one.earth_field = Some(EarthField {
        nt: [1500.0, 0.0, 0.0],
        frame: EarthFrame::Bearing,
    });
    let mut d = groups_of(&one, 6);
    d[0].0 = "casing68.8".into();
    gs.extend(d);
    let out = shared(&gs, bench.reference);
    let last = gs.len() - 1;
    for (k, (name, _, truth)) in gs.iter().enumerate() {
        let o = &out[k];
        let s = o.summary.shared_interference.as_ref().unwrap();
        let e = mean_error(o, truth);
        let sa = o.summary.azimuth_sigma_deg.unwrap();
        eprintln!("{name}: error {e:+.4}° σ {sa:.4}° {:?}", external(o));
        assert_eq!(s.agreement.excluded, ["casing68.8"], "{:?}", s.agreement);
        assert!(s.agreement.agree);
        if k == last {
            assert!(s.term.is_none() && s.excluded && s.disagrees);
            let t = s.mean_residual_term.expect("tested by its mean residual");
            assert!(t.dof == 2 && t.p_value < 1e-12, "{t:?}");
            let (excluded, misfit, _) = external(o).expect("flagged");
            assert!(excluded && misfit > 100.0);
            assert!(o.rows.iter().all(|r| r.qc.notes.external_disturbance));
        } else {
            let mut score = Score::default();
            score.add(o, truth);
            assert!(
                !s.excluded && !s.disagrees && external(o).is_none(),
                "{name}"
            );
            assert!(score.ratio() <= 1.05, "{name}: {:.3}×", score.ratio());
            if let Some(t) = s.mean_residual_term {
                // The bench's own singular bearings: untested, and their
                // mean residual agrees.
                assert!(t.p_value >= magfix::SHARED_AGREEMENT_ALPHA, "{name}: {t:?}");
            }
        }
    }
}
