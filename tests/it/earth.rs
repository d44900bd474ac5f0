//! Issue 15 §3: a disturbance fixed in the earth frame on a rotation test
//! (the paper's casing on a stand): the simulator's `earth_field`, and the
//! azimuth σ that says what one attitude cannot tell apart.

use crate::util::Score;
use crate::util::{angle_diff, group, run};
use magfix::core::Reference;
use magfix::simulate::{
    EarthField, EarthFrame, ErrorSpec, HardIronSpec, RotationSpec, simulate_rotation,
};
use magfix::{GroupOutcome, Method, Warning};

/// Mean signed azimuth error over the group's unflagged rows, degrees.
fn mean_error(out: &GroupOutcome, truth: &[magfix::simulate::TruthRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (row, t) in out.rows.iter().zip(truth) {
        if !row.noise {
            if let Some(a) = row.azi_deg {
                s += angle_diff(a, t.attitude.azi_deg);
                n += 1;
            }
        }
    }
    s / n as f64
}

/// A bench test with no tool iron, 25 nT noise, no outliers, and a field
/// fixed in the earth frame.
fn casing_spec(reference: Reference, azimuths: Vec<f64>, field: EarthField) -> RotationSpec {
    RotationSpec {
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
        earth_field: Some(field),
        ..RotationSpec::default()
    }
}

/// The case (casing 1 500 nT at the group's bearing, I = 70°, four
/// bearings, no tool iron) and a vertical 1 500 nT field: before issue 15 §3
/// the default stated σ 0.003–0.006° for errors of 0.4–2.3° (70–450σ), with
/// QC after passing on every row. The stated σ must cover the error
/// (|mean error| ≤ 3σ), and a free-scale group must carry the warning.
#[test]
fn the_sigma_covers_a_casing_field() {
    let casing = EarthField {
        nt: [1500.0, 0.0, 0.0],
        frame: EarthFrame::Bearing,
    };
    let down = EarthField {
        nt: [0.0, 0.0, 1500.0],
        frame: EarthFrame::Ned,
    };
    let cases = [
        (
            Reference::new(50_050.0, 45.2).unwrap(),
            casing,
            vec![30.0, 120.0, 210.0, 330.0],
        ),
        (
            Reference::new(50_000.0, 65.0).unwrap(),
            casing,
            vec![60.0, 150.0, 240.0, 330.0],
        ),
        (
            Reference::new(50_000.0, 65.0).unwrap(),
            down,
            vec![30.0, 120.0, 210.0, 300.0],
        ),
    ];
    let mut large = 0;
    for (k, (reference, field, azimuths)) in cases.into_iter().enumerate() {
        let sp = casing_spec(reference, azimuths, field);
        let sim = simulate_rotation(&sp, 40 + k as u64).unwrap();
        for (g, azi) in sp.azimuths_deg.iter().enumerate() {
            let (recs, truth) = group(&sim, g);
            let out = run(&recs, Method::Auto, Some(reference));
            let e = mean_error(&out, &truth);
            let sa = out.summary.azimuth_sigma_deg.expect("a σ is stated");
            eprintln!("case {k} A {azi}: error {e:+.3}° σ {sa:.3}°");
            assert!(
                e.abs() <= 3.0 * sa,
                "case {k} A {azi}: error {e:+.3}° > 3σ ({sa:.4}°)"
            );
            // Not a σ that covers anything: within a factor 20 of the error
            // where the error is large.
            if e.abs() > 0.3 {
                large += 1;
                assert!(
                    sa <= 20.0 * e.abs(),
                    "case {k} A {azi}: σ {sa}° vs error {e}°"
                );
            }
            let held = out
                .summary
                .warnings
                .iter()
                .any(|w| matches!(w, Warning::ScaleNotObservable { .. }));
            let warned = out.summary.warnings.iter().any(|w| {
                matches!(w, Warning::EarthFrameDisturbancePossible { misfit_nt, .. } if *misfit_nt > 100.0)
            });
            assert!(
                held || warned,
                "case {k} A {azi}: {:?}",
                out.summary.warnings
            );
            if warned {
                let text = out
                    .summary
                    .warnings
                    .iter()
                    .map(|w| w.to_string())
                    .collect::<Vec<_>>()
                    .join("\n");
                assert!(text.contains("earth-frame"), "{text}");
            }
        }
    }
    assert!(large >= 6, "only {large} groups with errors above 0.3°");
}

/// Clean rotation tests (no external field; hard iron, soft iron whose
/// isotropic x–y part is below 0.01 %, 20 nT noise, outliers) at ordinary
/// attitudes: no earth-frame warning, the σ stays a small fraction of the
/// per-sample noise (as without the earth-frame share, the properties test's
/// bound), and the accuracy is the noise floor's.
#[test]
fn clean_data_keep_their_sigma() {
    let mut score = Score::default();
    let mut n = 0;
    for (k, (inc, azimuths)) in [
        (20.0, vec![15.0, 100.0, 200.0, 290.0]),
        (45.0, vec![40.0, 135.0, 250.0]),
        (70.0, vec![10.0, 160.0, 200.0, 350.0]),
        (110.0, vec![30.0, 210.0]),
    ]
    .into_iter()
    .enumerate()
    {
        let sp = RotationSpec {
            inc_deg: inc,
            azimuths_deg: azimuths,
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Random {
                    radial_max_nt: 800.0,
                    axial_min_nt: -1500.0,
                    axial_max_nt: 1500.0,
                },
                // √det S − 1 = 6e-5: anisotropic only.
                soft_iron_scale: [1.03, 1.0 / 1.03],
                soft_iron_cross: 0.0,
                noise_nt: 20.0,
                ..ErrorSpec::default()
            },
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&sp, 70 + k as u64).unwrap();
        for g in 0..sp.azimuths_deg.len() {
            let (recs, truth) = group(&sim, g);
            let out = run(&recs, Method::Auto, Some(sp.reference));
            let mut s = Score::default();
            s.add(&out, &truth);
            score.add(&out, &truth);
            let sa = out.summary.azimuth_sigma_deg.expect("σ");
            eprintln!(
                "I {inc} A {}: σ {sa:.4}° floor {:.4}° ratio {:.3}",
                sp.azimuths_deg[g],
                s.floor(),
                s.ratio()
            );
            assert!(
                !out.summary
                    .warnings
                    .iter()
                    .any(|w| matches!(w, Warning::EarthFrameDisturbancePossible { .. })),
                "I {inc}: {:?}",
                out.summary.warnings
            );
            assert!(
                sa <= 0.25 * s.floor(),
                "I {inc} A {}: σ {sa}° vs floor {}°",
                sp.azimuths_deg[g],
                s.floor()
            );
            n += 1;
        }
    }
    eprintln!("{n} groups: {:.3}× the floor", score.ratio());
    assert!(score.ratio() <= 1.02, "{:.3}×", score.ratio());
}

/// The default on one group next to a casing of random direction (the
/// README's "Not covered"): over `n` draws (isotropic Gaussian, 900 nT per
/// component, or 500–3 000 nT along a uniformly random direction; random
/// bearings, I = 50–85°, both hemispheres), without tool iron or with hard
/// iron and ±2 % soft iron. Returns (groups, within 3σ, warned, Σ σ, Σ e²).
fn random_casing_coverage(n: usize, tool: bool) -> (usize, usize, usize, f64, f64) {
    let mut rng = crate::shared_earth::Draws(0x00ab_cdef_1234_5u64);
    let (mut tot, mut cov, mut warned, mut sig, mut e2) = (0, 0, 0, 0.0, 0.0);
    for k in 0..n {
        let inc = [50.0, 60.0, 70.0, 85.0][k % 4];
        let dip = [45.2, -45.2, 60.0, -60.0][(k / 4) % 4];
        let azi = 360.0 * rng.uniform();
        let field = rng.field(k);
        let (iso, an) = if tool {
            (
                1.0 + 0.04 * (rng.uniform() - 0.5),
                0.04 * (rng.uniform() - 0.5),
            )
        } else {
            (1.0, 0.0)
        };
        let mut sp = casing_spec(
            Reference::new(50_050.0, dip).unwrap(),
            vec![azi],
            EarthField {
                nt: field,
                frame: EarthFrame::Ned,
            },
        );
        sp.inc_deg = inc;
        sp.samples_per_station = 3;
        sp.errors.soft_iron_scale = [iso + an, iso - an];
        if tool {
            sp.errors.hard_iron = HardIronSpec::Random {
                radial_max_nt: 800.0,
                axial_min_nt: -1500.0,
                axial_max_nt: 1500.0,
            };
        }
        let sim = simulate_rotation(&sp, 500 + k as u64).unwrap();
        let (recs, truth) = group(&sim, 0);
        let out = run(&recs, Method::Auto, Some(sp.reference));
        let e = mean_error(&out, &truth);
        let Some(sa) = out.summary.azimuth_sigma_deg else {
            continue;
        };
        tot += 1;
        cov += usize::from(e.abs() <= 3.0 * sa);
        warned += usize::from(
            out.summary
                .warnings
                .iter()
                .any(|w| matches!(w, Warning::EarthFrameDisturbancePossible { .. })),
        );
        sig += sa;
        e2 += e * e;
    }
    (tot, cov, warned, sig, e2)
}

/// The measurement behind the README's "Not covered: fields of any
/// direction" (measured: within 3σ in 78–80 %, errors 4.2–4.7° RMS, σ
/// 2.6° on average). One attitude sees one component of the field once
/// ΔBz has taken up its part along the tool axis's projection, so the
/// error's ratio to it is Cauchy-like and no useful σ covers 99 %: this
/// run guards the documented coverage (at least 75 %), not a target.
#[test]
#[ignore = "measurement: cargo test --release --test it earth::random_casing -- --ignored"]
fn random_casing_directions_on_one_group() {
    for tool in [false, true] {
        let (n, cov, warned, sig, e2) = random_casing_coverage(400, tool);
        eprintln!(
            "tool iron {tool}: {n} groups, within 3σ {cov} ({:.1} %), warned {warned}, mean σ {:.3}°, RMS error {:.3}°",
            100.0 * cov as f64 / n as f64,
            sig / n as f64,
            (e2 / n as f64).sqrt()
        );
        assert!(cov as f64 >= 0.75 * n as f64, "{cov}/{n}");
    }
}
