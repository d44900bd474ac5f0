//! Issue 15 §1: on the joint fit's singular curve (tool axis in the plane of
//! the field and magnetic east) the x–y scale is held, and the stated azimuth
//! σ includes the documented prior on it.

use crate::util::{angle_diff, group, run};
use magfix::core::Reference;
use magfix::simulate::{ErrorSpec, HardIronSpec, OutlierKind, RotationSpec, simulate_rotation};
use magfix::{GroupOutcome, Method, Warning};

/// The issue's case: I = 70°, F = 50 050 nT, D = 45.2°; the curve
/// cos I cos D = sin I cos A sin D is at A = ±68.8°.
fn spec(
    azimuths: Vec<f64>,
    soft: [f64; 2],
    cross: f64,
    samples_per_station: usize,
) -> RotationSpec {
    RotationSpec {
        reference: Reference::new(50_050.0, 45.2).unwrap(),
        inc_deg: 70.0,
        azimuths_deg: azimuths,
        samples_per_station,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Random {
                radial_max_nt: 600.0,
                axial_min_nt: -1200.0,
                axial_max_nt: 1200.0,
            },
            soft_iron_scale: soft,
            soft_iron_cross: cross,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        ..RotationSpec::default()
    }
}

/// Mean signed azimuth error over the group's clean, unflagged rows, degrees.
fn mean_error(out: &GroupOutcome, truth: &[magfix::simulate::TruthRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (row, t) in out.rows.iter().zip(truth) {
        if t.kind == OutlierKind::None && !row.noise {
            if let Some(a) = row.azi_deg {
                s += angle_diff(a, t.attitude.azi_deg);
                n += 1;
            }
        }
    }
    s / n as f64
}

/// The azimuths where the tool axis lies in the plane of the field and
/// magnetic east at inclination `inc`, from the closed form
/// `cos I cos D = sin I cos A sin D` (independent of the fit's conditioning
/// figure): `±acos(cot I cot D)`, `None` where there is none.
fn singular_azimuth(inc_deg: f64, dip_deg: f64) -> Option<f64> {
    let c = inc_deg.to_radians().cos() * dip_deg.to_radians().cos()
        / (inc_deg.to_radians().sin() * dip_deg.to_radians().sin());
    (c.abs() <= 1.0).then(|| c.acos().to_degrees())
}

/// One corrected group: (mean azimuth error, stated σ, scale held).
fn one_group(sp: &RotationSpec, seed: u64) -> (f64, Option<f64>, bool) {
    let sim = simulate_rotation(sp, seed).unwrap();
    let (recs, truth) = group(&sim, 0);
    let out = run(&recs, Method::Auto, Some(sp.reference));
    let held = out
        .summary
        .warnings
        .iter()
        .any(|w| matches!(w, Warning::ScaleNotObservable { .. }));
    (
        mean_error(&out, &truth),
        out.summary.azimuth_sigma_deg,
        held,
    )
}

#[test]
fn the_issue_case_states_a_sigma_on_the_singular_curve() {
    // Fails before issue 15 §1: `azimuth_sigma_deg` was null at 68.8° and
    // 291.2°. Soft iron with an isotropic x–y part of 3 % (the held value's
    // error): the stated σ uses the default 3 % prior, so the error is ≈ 1σ
    // (linear propagation: the refit at the true scale recovers the truth).
    assert_eq!(magfix::CorrectOptions::default().xy_scale_sigma, 0.03);
    let a = singular_azimuth(70.0, 45.2).unwrap();
    assert!((a - 68.8).abs() < 0.05, "{a}");
    let sp = spec(vec![68.8, 291.2, 71.8, 65.8], [1.03, 1.03], 0.005, 6);
    let sim = simulate_rotation(&sp, 15).unwrap();
    for (g, azi) in sp.azimuths_deg.iter().enumerate() {
        let (recs, truth) = group(&sim, g);
        let out = run(&recs, Method::Auto, Some(sp.reference));
        let e = mean_error(&out, &truth);
        let sa = out
            .summary
            .azimuth_sigma_deg
            .unwrap_or_else(|| panic!("A = {azi}: no σ stated ({:?})", out.summary.warnings));
        let held = out.summary.warnings.iter().find_map(|w| match w {
            Warning::ScaleNotObservable {
                scale_sigma,
                sigma_deg,
                ..
            } => Some((*scale_sigma, *sigma_deg)),
            _ => None,
        });
        eprintln!("A {azi}: error {e:+.4}° σ {sa:.4}° held {held:?}");
        // The rows say when the σ rests on the scale prior (`qc`:
        // `scale_prior`): the held groups and those near the curve.
        let on_prior = out.summary.warnings.iter().any(|w| {
            matches!(
                w,
                Warning::ScaleNotObservable { .. } | Warning::ScaleWeaklyObservable { .. }
            )
        });
        assert!(on_prior || held.is_none());
        assert!(
            out.rows.iter().all(|r| r.qc.notes.scale_prior == on_prior
                && r.qc.to_string().contains("scale_prior") == on_prior),
            "A = {azi}"
        );
        assert!(e.abs() <= 3.0 * sa, "A = {azi}: error {e}° > 3σ ({sa}°)");
        if *azi == 68.8 || *azi == 291.2 {
            let (ss, sp_deg) = held.expect("the scale is held on the curve");
            assert_eq!(ss, 0.03);
            let sp_deg = sp_deg.expect("the prior's share is stated");
            assert!(sp_deg <= sa && sp_deg > 0.9 * sa, "{sp_deg} vs {sa}");
            // The truth's scale error equals the prior's 1σ: the error is
            // about 1σ — not a σ so wide it covers anything.
            let z = e.abs() / sa;
            assert!((0.6..=1.4).contains(&z), "A = {azi}: |error|/σ = {z}");
        } else {
            assert!(held.is_none(), "A = {azi}: {:?}", out.summary.warnings);
        }
    }
}

/// Coverage over `n` groups on and near the singular curve, at three
/// inclinations and both branches of the curve: soft iron's isotropic x–y
/// part uniform in ±5 % (within 1.7σ of the default prior; the prior's
/// calibration is the regression test above), anisotropy ±3 %,
/// cross-coupling ±1 %. Returns (covered, total, worst |error|/σ).
fn coverage(n: usize, samples_per_station: usize) -> (usize, usize, f64) {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut u = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    // Offsets from the curve, degrees of azimuth: on it, inside and just
    // outside the held-scale band (≈ ±0.9° at I = 70°), and a few degrees off.
    let offsets = [0.0, 0.3, -0.5, 0.8, -1.2, 1.6, -2.5, 4.0];
    let (mut ok, mut worst) = (0, 0.0f64);
    for k in 0..n {
        let inc = [50.0, 70.0, 85.0][k % 3];
        let a0 = singular_azimuth(inc, 45.2).unwrap();
        let branch = if (k / 3) % 2 == 0 { a0 } else { 360.0 - a0 };
        let azi = (branch + offsets[(k / 6) % offsets.len()]).rem_euclid(360.0);
        let iso = 1.0 + 0.1 * (u() - 0.5);
        let an = 0.06 * (u() - 0.5);
        let cross = 0.02 * (u() - 0.5);
        let mut sp = spec(vec![azi], [iso + an, iso - an], cross, samples_per_station);
        sp.inc_deg = inc;
        let (e, sa, held) = one_group(&sp, 1000 + k as u64);
        let sa = sa.unwrap_or_else(|| panic!("I {inc} A {azi:.2}: no σ"));
        let z = e.abs() / sa;
        worst = worst.max(z);
        ok += usize::from(z <= 3.0);
        if z > 3.0 {
            eprintln!(
                "not covered: k {k} I {inc} A {azi:.2} held {held}: error {e:+.4}° σ {sa:.4}°"
            );
        }
    }
    (ok, n, worst)
}

/// Near horizontal east–west (I = 85°) on the curve the azimuth grows much
/// faster than linearly in the held scale: with isotropic soft iron of 5 %
/// (1.7σ of the default prior) the error was ~9° against a σ of ~2° from
/// the ±1σ refits (the heavy sweep's three misses, 477/480). The σ from the
/// largest change per σ at ±1, 2, 3σ covers it on both branches.
#[test]
fn the_sigma_covers_a_large_scale_error_near_east_west() {
    let a0 = singular_azimuth(85.0, 45.2).unwrap();
    for (k, (azi, iso)) in [
        (a0, 1.05),
        (360.0 - a0, 1.05),
        (a0 - 0.5, 0.95),
        (360.0 - a0 + 0.3, 1.05),
    ]
    .into_iter()
    .enumerate()
    {
        let mut sp = spec(vec![azi], [iso, iso], 0.0, 3);
        sp.inc_deg = 85.0;
        let (e, sa, held) = one_group(&sp, 500 + k as u64);
        let sa = sa.expect("σ stated");
        eprintln!("A {azi:.2} iso {iso}: error {e:+.3}° σ {sa:.3}° held {held}");
        assert!(held, "A {azi}: the scale is held on the curve");
        assert!(
            e.abs() <= 3.0 * sa,
            "A {azi:.2}: error {e:+.3}° > 3σ ({sa:.3}°)"
        );
    }
}

#[test]
fn the_stated_sigma_covers_the_error_on_and_near_the_curve() {
    // 36 groups: ≥ 99 % means every one.
    let (ok, n, worst) = coverage(36, 3);
    eprintln!("covered {ok}/{n}, worst |error|/σ {worst:.2}");
    assert!(ok as f64 >= 0.99 * n as f64, "covered {ok}/{n}");
}

#[test]
#[ignore = "heavier coverage run (≈ 1–2 min in debug): cargo test --test it singular::heavy -- --ignored"]
fn heavy_coverage() {
    let (ok, n, worst) = coverage(480, 10);
    eprintln!("covered {ok}/{n}, worst |error|/σ {worst:.2}");
    assert!(ok as f64 >= 0.99 * n as f64, "covered {ok}/{n}");
}
