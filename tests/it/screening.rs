//! Samples wrongly screened out (issue 10): over seeds and scenarios, the
//! default method flags at most 0.2 % of clean samples and catches every
//! outlier it caught before re-admission existed. The simulator knows which
//! samples are outliers.

use crate::util::{Score, group, run};
use magfix::Method;
use magfix::simulate::{ErrorSpec, HardIronSpec, RotationSpec, simulate_rotation};

/// The scenarios the rotation tests generate, and the bursty one.
fn scenarios() -> Vec<(&'static str, RotationSpec)> {
    let fixture_like = RotationSpec {
        inc_deg: 20.0,
        azimuths_deg: vec![60.0, 150.0, 240.0, 330.0],
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([420.0, -310.0, 1150.0]),
            soft_iron_scale: [1.03, 1.015],
            soft_iron_cross: 0.006,
            noise_nt: 20.0,
            spike_fraction: 0.02,
            bursts: 2,
            burst_len: 8,
            ..ErrorSpec::default()
        },
        ..RotationSpec::default()
    };
    let bursty = RotationSpec {
        samples_per_station: 8,
        errors: ErrorSpec {
            bursts: 6,
            burst_len: 8,
            ..fixture_like.errors
        },
        ..fixture_like.clone()
    };
    // The issue-3 worst case of rotation.rs.
    let hard = crate::rotation::hard_case();
    vec![
        ("bursty (bursts of 8 at stations of 8)", bursty),
        ("fixture-like", fixture_like),
        ("hard case", hard),
        ("default spec", RotationSpec::default()),
    ]
}

#[test]
fn clean_samples_flagged_at_most_0_2_percent_and_every_outlier_caught() {
    for (name, spec) in scenarios() {
        let mut total = Score::default();
        let (mut readmitted, mut clean_dbscan) = (0, 0);
        for seed in 1..=4u64 {
            let sim = simulate_rotation(&spec, 1000 + seed).unwrap();
            for g in 0..sim.groups.len() {
                let (recs, truth) = group(&sim, g);
                let out = run(&recs, Method::Auto, Some(spec.reference));
                let mut s = Score::default();
                s.add(&out, &truth);
                readmitted += out.summary.screening.as_ref().unwrap().n_readmitted;
                clean_dbscan += out
                    .rows
                    .iter()
                    .zip(&truth)
                    .filter(|(r, t)| {
                        t.kind == magfix::simulate::OutlierKind::None
                            && r.noise_kind == Some(magfix::NoiseKind::Dbscan)
                    })
                    .count();
                total.n_clean += s.n_clean;
                total.n_clean_flagged += s.n_clean_flagged;
                total.n_outliers += s.n_outliers;
                total.n_caught += s.n_caught;
            }
        }
        eprintln!(
            "{name}: clean flagged {} of {} ({:.3} %; {clean_dbscan} by DBSCAN), outliers caught {} of {} ({:.2} %), re-admitted {readmitted}",
            total.n_clean_flagged,
            total.n_clean,
            100.0 * total.false_rate(),
            total.n_caught,
            total.n_outliers,
            100.0 * total.caught()
        );
        // Before re-admission (DBSCAN noise stayed noise): bursty 0.49 %,
        // fixture-like 0.18 %, hard 0.26 %, default 0.08 % over these
        // seeds, every outlier caught. What is left is the residual test's
        // own tail, P(χ₂ > 4) + P(|z| > 4) ≈ 0.04 % (crates/fit robust.rs):
        // 0.2 % is 5× that, and ~7σ of its Poisson count at 13 000 samples.
        assert!(
            total.false_rate() <= 0.002,
            "{name}: clean flagged {:.4}",
            total.false_rate()
        );
        assert_eq!(
            total.n_caught, total.n_outliers,
            "{name}: an outlier was re-admitted"
        );
        assert_eq!(clean_dbscan, 0, "{name}: clean DBSCAN noise left");
        assert!(readmitted > 0, "{name}");
    }
}
