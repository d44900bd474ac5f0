//! Issue 15 §2: one tool at several bearings is one set of unknowns
//! (`CorrectOptions::shared_interference`).

use crate::util::{Score, angle_diff, group};
use magfix::core::{Reference, SurveyRecord};
use magfix::simulate::{
    HardIronSpec, OutlierKind, RotationSpec, Simulation, TruthRow, WellSpec, simulate_rotation,
    simulate_well,
};
use magfix::{
    CorrectOptions, GroupOutcome, Method, PipelineError, Warning, correct_group, correct_groups,
};

type Groups = Vec<(String, Vec<SurveyRecord>, Vec<TruthRow>)>;

/// Every group of a simulation: (name, records, truth).
fn groups(sim: &Simulation) -> Groups {
    (0..sim.groups.len())
        .map(|g| {
            let (r, t) = group(sim, g);
            (sim.groups[g].clone(), r, t)
        })
        .collect()
}

fn options(spec: &RotationSpec, shared: bool) -> CorrectOptions {
    CorrectOptions {
        reference: Some(spec.reference),
        shared_interference: shared,
        ..CorrectOptions::default()
    }
}

/// Every group corrected through `correct_groups` (shared or not).
fn correct_all(gs: &Groups, opts: &CorrectOptions) -> Result<Vec<GroupOutcome>, PipelineError> {
    let input: Vec<(&str, &[SurveyRecord])> = gs
        .iter()
        .map(|(n, r, _)| (n.as_str(), r.as_slice()))
        .collect();
    correct_groups(&input, opts)
}

/// The azimuths where the tool axis lies in the plane of the field and
/// magnetic east, `cos I cos D = sin I cos A sin D` (closed form).
fn singular_azimuths(inc_deg: f64, dip_deg: f64) -> [f64; 2] {
    let c = inc_deg.to_radians().cos() * dip_deg.to_radians().cos()
        / (inc_deg.to_radians().sin() * dip_deg.to_radians().sin());
    assert!(
        c.abs() <= 1.0,
        "no singular bearing at I {inc_deg} D {dip_deg}"
    );
    let a = c.acos().to_degrees();
    [a, 360.0 - a]
}

/// The bench at inclination `inc` and dip `dip` (negative: southern
/// hemisphere), the paper's eight bearings and the two singular ones
/// (rounded to 0.1°, as the issue gives them).
fn bench(inc: f64, dip: f64) -> RotationSpec {
    let mut spec = RotationSpec::shared_iron_bench();
    spec.inc_deg = inc;
    spec.reference = Reference::new(50_050.0, dip).unwrap();
    let mut az = vec![30.0, 60.0, 120.0, 150.0, 210.0, 240.0, 300.0, 330.0];
    az.extend(singular_azimuths(inc, dip).map(|a| (a * 10.0).round() / 10.0));
    spec.azimuths_deg = az;
    spec
}

/// Mean signed azimuth error of the correction over the group's clean,
/// unflagged rows: the corrected azimuth against the noise-only one (the
/// same readings without interference), so that the mean of the sensor
/// noise itself (≈ 0.08°/√n per group, which the correction's σ does not
/// claim to include) is not counted.
fn mean_error(out: &GroupOutcome, truth: &[TruthRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (row, t) in out.rows.iter().zip(truth) {
        if let (OutlierKind::None, false, Some(a), Some(f)) =
            (t.kind, row.noise, row.azi_deg, t.azi_noise_only_deg)
        {
            s += angle_diff(a, f);
            n += 1;
        }
    }
    s / n as f64
}

#[test]
fn the_bench_reaches_the_noise_floor_at_every_bearing_with_shared_interference() {
    // The case, and the other hemisphere and inclinations.
    for (inc, dip, seed) in [
        (70.0, 45.2, 1u64),
        (70.0, -45.2, 2),
        (50.0, 45.2, 3),
        (85.0, 60.0, 4),
    ] {
        let spec = bench(inc, dip);
        let sim = simulate_rotation(&spec, seed).unwrap();
        let gs = groups(&sim);
        let own = correct_all(&gs, &options(&spec, false)).unwrap();
        let shared = correct_all(&gs, &options(&spec, true)).unwrap();
        let singular = singular_azimuths(inc, dip).map(|a| (a * 10.0).round() / 10.0);
        for (k, (name, _, truth)) in gs.iter().enumerate() {
            let (mut a, mut b) = (Score::default(), Score::default());
            a.add(&own[k], truth);
            b.add(&shared[k], truth);
            eprintln!(
                "I {inc} D {dip} {name}: alone {:.2}×, shared {:.3}×",
                a.ratio(),
                b.ratio()
            );
            // The baseline, group by group: the singular bearings are lost
            // (measured 88–94× at the case; the issue saw 55× on
            // its run), the others at the floor.
            if singular.contains(&spec.azimuths_deg[k]) {
                assert!(a.ratio() > 5.0, "{name}: alone {:.2}×", a.ratio());
            }
            assert!(
                b.ratio() <= 1.05,
                "I {inc} D {dip} {name}: shared {:.3}× the floor",
                b.ratio()
            );
            let s = shared[k].summary.shared_interference.as_ref().unwrap();
            assert!(s.agreement.agree, "{:?}", s.agreement);
            assert!(!s.disagrees);
            assert!(shared[k].summary.azimuth_sigma_deg.is_some());
            // The shared fit determines the scale the bearing cannot.
            let fit = shared[k].summary.interference_fit.as_ref().unwrap();
            assert!(!fit.scale_held);
            assert!(!shared[k].summary.warnings.iter().any(|w| matches!(
                w,
                Warning::ScaleNotObservable { .. } | Warning::ScaleWeaklyObservable { .. }
            )));
        }
        // One tool: the shared hard iron is the injected one, within 4σ.
        let fit = shared[0].summary.interference_fit.as_ref().unwrap();
        let truth = sim.params.groups[0].hard_iron_nt;
        for i in 0..3 {
            let d = fit.hard_iron_nt[i] - truth[i];
            assert!(
                d.abs() <= 4.0 * fit.hard_iron_sigma_nt[i],
                "b[{i}] {d} ± {}",
                fit.hard_iron_sigma_nt[i]
            );
        }
    }
}

/// One tool: the χ² statistic is calibrated (its mean over seeds near its
/// degrees of freedom) and the groups are not rejected.
#[test]
fn the_agreement_test_is_calibrated_on_one_tool() {
    let spec = bench(70.0, 45.2);
    let (mut ratio, mut rejected, n) = (0.0, 0, 6);
    for seed in 0..n {
        let sim = simulate_rotation(&spec, 100 + seed).unwrap();
        let out = correct_all(&groups(&sim), &options(&spec, true)).unwrap();
        let a = &out[0]
            .summary
            .shared_interference
            .as_ref()
            .unwrap()
            .agreement;
        // The two singular bearings are not tested: 8 groups × 6 − 6.
        assert!(a.dof >= 42, "{a:?}");
        ratio += a.chi2 / a.dof as f64 / n as f64;
        rejected += usize::from(!a.agree);
        assert!(out.iter().all(|o| {
            !o.summary
                .warnings
                .iter()
                .any(|w| matches!(w, Warning::SharedInterferenceRejected { .. }))
        }));
    }
    eprintln!("mean χ²/dof {ratio:.3}");
    // 6 draws of χ²(42)/42: the mean's σ is √(2/42/6) ≈ 0.09.
    assert!((ratio - 1.0).abs() < 0.3, "mean χ²/dof {ratio}");
    assert_eq!(rejected, 0);
}

/// Different tools (hard iron drawn per group): the test rejects the shared
/// model and the warning names groups; the estimates differ by hundreds of
/// nT against σ of ~1 nT.
#[test]
fn groups_that_are_not_one_tool_are_rejected_and_named() {
    let mut spec = bench(70.0, 45.2);
    spec.errors.hard_iron = HardIronSpec::Random {
        radial_max_nt: 600.0,
        axial_min_nt: -1200.0,
        axial_max_nt: 1200.0,
    };
    let sim = simulate_rotation(&spec, 5).unwrap();
    let out = correct_all(&groups(&sim), &options(&spec, true)).unwrap();
    let a = &out[0]
        .summary
        .shared_interference
        .as_ref()
        .unwrap()
        .agreement;
    assert!(!a.agree && a.p_value < 1e-6, "{a:?}");
    assert!(a.disagreeing.len() >= 2, "{a:?}");
    for o in &out {
        let s = o.summary.shared_interference.as_ref().unwrap();
        let warned = o.summary.warnings.iter().find_map(|w| match w {
            Warning::SharedInterferenceRejected { groups, .. } => Some(groups.clone()),
            _ => None,
        });
        assert_eq!(
            warned.is_some(),
            s.disagrees,
            "{}: {:?}",
            o.summary.group,
            o.summary.warnings
        );
        if let Some(g) = warned {
            assert!(g.contains(&o.summary.group));
        }
    }
}

/// Mean signed azimuth error against the true bearing over the group's
/// clean, unflagged rows (the sensor noise's mean included).
fn mean_error_vs_truth(out: &GroupOutcome, truth: &[TruthRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (row, t) in out.rows.iter().zip(truth) {
        if let (OutlierKind::None, false, Some(a)) = (t.kind, row.noise, row.azi_deg) {
            s += angle_diff(a, t.attitude.azi_deg);
            n += 1;
        }
    }
    s / n as f64
}

/// Coverage of a set of groups.
///
/// The groups of one seed are corrected by one shared fit, so their errors
/// are correlated: group g's mean error against the truth is
/// `ḡ_gᵀ δp + ν_g` (the shared parameters' error `δp ~ N(0, Σ)` through the
/// group's mean azimuth gradient `ḡ_g`, and the mean of its own sensor
/// noise `ν_g`, variance `σ_noise,g²/n_g`, independent between groups).
/// With `R` the correlation matrix of the seed's errors (computed here from
/// the reported covariance of the shared fit, the groups' samples and
/// noise, not from the σ under test), the z of a calibrated σ has
/// `Var(Σ_g z_g²) = 2 tr(R²)`, and for the indicator of `|z| ≤ k` (an even
/// function of z) `Var(Σ_g 1{|z_g| ≤ k}) ≤ p(1 − p) tr(R²)` (Lancaster:
/// even functions of a bivariate normal pair correlate at most by ρ²).
/// Seeds are independent, so `T = Σ_seeds tr(R²)` takes the place of the
/// number of groups N in every tolerance (T = N for independent groups).
/// Measured over the 120 seeds of [`heavy_coverage`]: T/N = 1.10 for the
/// mean's errors (the noise's independent share dominates) and T_c/N = 8.9
/// for the correction's share alone (of 10 groups per seed: nearly one
/// error per seed), where treating the groups as independent understated
/// the tolerance of its z² threefold.
///
/// Mutations: the mean's σ × 1.5 or × 0.7 fails the default run (mean z²
/// 0.46 and 2.1 against ±0.44); the correction's share × 1.5 or × 0.7
/// fails [`heavy_coverage`] (0.48 and 2.19 against ±0.37), as one
/// sample's σ in place of the mean's (1.37× it) does (0.53). The default
/// run's correction check (±1.3 at 10 seeds) catches only gross errors.
#[derive(Debug, Default)]
struct Coverage {
    n: usize,
    /// The correction's share of the mean's σ (`azimuth_mean_sigma_deg`
    /// less the noise's share `azimuth_noise_deg/√n`) against the mean error
    /// of the correction alone (corrected against noise-only azimuths):
    /// within 3σ, Σ z², and `Σ_seeds tr(R_c²)`.
    correction_3: usize,
    correction_z2: f64,
    correction_t: f64,
    /// The group mean's σ (`azimuth_mean_sigma_deg`) against the mean error
    /// against the truth, within 2σ and 3σ, Σ z², and `Σ_seeds tr(R²)`.
    mean_2: usize,
    mean_3: usize,
    z2: f64,
    t: f64,
    /// The mean against the truth within 3 `azimuth_sigma_deg` (the
    /// correction's share of one sample alone): printed, to compare.
    old_3: usize,
}

/// Mean over the group's clean, unflagged rows of the azimuth's gradient
/// with respect to the shared fit's parameters (hard iron, Cxx, Cxy, Cyy;
/// central differences of `C (Bx, By) − b`), degrees per unit, and the
/// number of rows.
fn mean_gradient(
    fit: &magfix::InterferenceEstimate,
    out: &GroupOutcome,
    recs: &[SurveyRecord],
    truth: &[TruthRow],
) -> ([f64; 6], usize) {
    use magfix::core::{Vector3, azimuth_deg};
    let c = fit.correction_xy;
    let b = fit.hard_iron_nt;
    let p0 = [b[0], b[1], b[2], c[0][0], c[0][1], c[1][1]];
    let corrected = |p: &[f64; 6], m: &Vector3<f64>| {
        Vector3::new(
            p[3] * m.x + p[4] * m.y - p[0],
            p[4] * m.x + p[5] * m.y - p[1],
            m.z - p[2],
        )
    };
    let (mut g, mut n) = ([0.0; 6], 0usize);
    for ((row, t), rec) in out.rows.iter().zip(truth).zip(recs) {
        if t.kind != OutlierKind::None || row.noise || row.azi_deg.is_none() {
            continue;
        }
        let s = rec.sample;
        for (k, gk) in g.iter_mut().enumerate() {
            let h = if k < 3 { 1.0 } else { 1e-5 };
            let (mut pp, mut pm) = (p0, p0);
            pp[k] += h;
            pm[k] -= h;
            let ap = azimuth_deg(&s.g, &corrected(&pp, &s.b)).unwrap();
            let am = azimuth_deg(&s.g, &corrected(&pm, &s.b)).unwrap();
            *gk += angle_diff(ap, am) / (2.0 * h);
        }
        n += 1;
    }
    (g.map(|v| v / n as f64), n)
}

/// `tr(R²)` of the covariance `k` (Σ ρ², the "effective" squared count).
fn trace_r2(k: &[Vec<f64>]) -> f64 {
    let mut t = 0.0;
    for (a, row) in k.iter().enumerate() {
        for (b, v) in row.iter().enumerate() {
            t += v * v / (k[a][a] * k[b][b]);
        }
    }
    t
}

/// σ coverage with the option over seeds, inclinations and hemispheres.
/// `mutate` = (m, c) multiplies the mean's σ by m and its correction's
/// share by c (mutation tests of the checks; (1, 1) for the real ones).
fn coverage(cases: &[(f64, f64, u64)], mutate: (f64, f64)) -> Coverage {
    let mut c = Coverage::default();
    for &(inc, dip, seed) in cases {
        let mut spec = bench(inc, dip);
        spec.samples_per_station = 3;
        let sim = simulate_rotation(&spec, seed).unwrap();
        let gs = groups(&sim);
        let out = correct_all(&gs, &options(&spec, true)).unwrap();
        // The shared fit's covariance (one fit for every group).
        let fit = out[0].summary.interference_fit.clone().unwrap();
        let sig = [
            fit.hard_iron_sigma_nt[0],
            fit.hard_iron_sigma_nt[1],
            fit.hard_iron_sigma_nt[2],
            fit.correction_xy_sigma[0],
            fit.correction_xy_sigma[1],
            fit.correction_xy_sigma[2],
        ];
        let mut grads = Vec::new();
        for (k, (name, recs, truth)) in gs.iter().enumerate() {
            let (grad, n_rows) = mean_gradient(&fit, &out[k], recs, truth);
            let noise = out[k].summary.azimuth_noise_deg.unwrap();
            grads.push((grad, noise * noise / n_rows as f64));
            let e = mean_error(&out[k], truth);
            let s = out[k].summary.azimuth_sigma_deg.unwrap();
            let et = mean_error_vs_truth(&out[k], truth);
            let sm = out[k]
                .summary
                .shared_interference
                .as_ref()
                .unwrap()
                .azimuth_mean_sigma_deg
                .unwrap();
            let used = out[k]
                .rows
                .iter()
                .filter(|r| !r.noise && r.azi_deg.is_some())
                .count();
            let noise_share = noise / (used as f64).sqrt();
            let sc = mutate.1 * (sm * sm - noise_share * noise_share).max(0.0).sqrt();
            let sm = mutate.0 * sc.hypot(noise_share);
            let z = et / sm;
            let zc = e / sc;
            c.n += 1;
            c.correction_3 += usize::from(zc.abs() <= 3.0);
            c.correction_z2 += zc * zc;
            c.mean_2 += usize::from(z.abs() <= 2.0);
            c.mean_3 += usize::from(z.abs() <= 3.0);
            c.z2 += z * z;
            c.old_3 += usize::from(et.abs() <= 3.0 * s);
            if z.abs() > 2.5 || zc.abs() > 3.0 {
                eprintln!(
                    "I {inc} D {dip} seed {seed} {name}: correction {e:+.5}° σ {sc:.5}°, \
                     mean {et:+.5}° σ {sm:.5}° (z {z:+.2})"
                );
            }
        }
        // The seed's covariances of the correction's mean errors, ḡ_gᵀ Σ ḡ_h,
        // and of the mean errors, with the independent noise on the diagonal.
        let quad = |a: &[f64; 6], b: &[f64; 6]| {
            let mut v = 0.0;
            for i in 0..6 {
                for j in 0..6 {
                    v += a[i] * b[j] * fit.correlation[i][j] * sig[i] * sig[j];
                }
            }
            v
        };
        let kc: Vec<Vec<f64>> = grads
            .iter()
            .map(|(a, _)| grads.iter().map(|(b, _)| quad(a, b)).collect())
            .collect();
        let km: Vec<Vec<f64>> = kc
            .iter()
            .enumerate()
            .map(|(a, row)| {
                row.iter()
                    .enumerate()
                    .map(|(b, v)| if a == b { v + grads[a].1 } else { *v })
                    .collect()
            })
            .collect();
        c.correction_t += trace_r2(&kc);
        c.t += trace_r2(&km);
    }
    eprintln!(
        "{c:?}, mean z² {:.3} (T/N {:.2}), correction's mean z² {:.3} (T_c/N {:.2})",
        c.z2 / c.n as f64,
        c.t / c.n as f64,
        c.correction_z2 / c.n as f64,
        c.correction_t / c.n as f64
    );
    c
}

/// The least count of `|z| ≤ k` a calibrated σ gives over N groups, with
/// room for the spread of a count of correlated indicators: `N p` less 3
/// standard deviations, the variance at most `p (1 − p) T` ([`Coverage`]:
/// `T = Σ_seeds tr(R²)`, N for independent groups), `P(|z| ≤ k)` 0.9545 at
/// 2σ and 0.9973 at 3σ.
fn coverage_floor(n: usize, t: f64, p: f64) -> f64 {
    n as f64 * p - 3.0 * (p * (1.0 - p) * t).sqrt()
}

/// The checks on a coverage count, each at 3 standard deviations of a
/// calibrated σ's spread with the groups' correlation ([`Coverage`]): at
/// 2σ and 3σ at least [`coverage_floor`], the mean z² within
/// `3 √(2T)/N` of 1 (a σ inflated until everything is covered fails here:
/// z² ≪ 1), and the same for the correction's share of the mean's σ
/// against the correction's own error.
fn assert_coverage(c: &Coverage) {
    let n = c.n;
    for (what, z2, t, within3) in [
        ("mean", c.z2, c.t, c.mean_3),
        (
            "correction",
            c.correction_z2,
            c.correction_t,
            c.correction_3,
        ),
    ] {
        let z2 = z2 / n as f64;
        let tol = 3.0 * (2.0 * t).sqrt() / n as f64;
        assert!(
            (z2 - 1.0).abs() <= tol,
            "{what}: mean z² {z2:.3} (±{tol:.3})"
        );
        assert!(
            within3 as f64 >= coverage_floor(n, t, 0.9973),
            "{what}: within 3σ in {within3}/{n}"
        );
    }
    assert!(
        c.mean_2 as f64 >= coverage_floor(n, c.t, 0.9545),
        "mean within 2σ in {}/{n}",
        c.mean_2
    );
}

fn heavy_cases() -> Vec<(f64, f64, u64)> {
    (0..120u64)
        .map(|k| {
            (
                [50.0, 60.0, 70.0, 85.0][k as usize % 4],
                [45.2, -45.2, 60.0, -70.0][(k as usize / 4) % 4],
                1000 + k,
            )
        })
        .collect()
}

fn default_cases() -> Vec<(f64, f64, u64)> {
    (0..10u64)
        .map(|k| {
            (
                [50.0, 70.0, 85.0][k as usize % 3],
                if k % 2 == 0 { 45.2 } else { -60.0 },
                200 + k,
            )
        })
        .collect()
}

/// Without the noise's share of the mean (the group's mean against the
/// truth with `azimuth_sigma_deg` alone; `old_3`), 86 of these 100 groups
/// are within 3σ. Measured: mean z² 1.031 (±0.44), 97 and 99 of 100 within
/// 2σ and 3σ; the correction's share 0.83 (±1.26), 100 within 3σ.
#[test]
fn the_stated_sigma_covers_the_error_with_shared_interference() {
    assert_coverage(&coverage(&default_cases(), (1.0, 1.0)));
}

/// 1 200 groups. Measured: mean z² 1.012 (±0.13), 1 125 and 1 197 within
/// 2σ and 3σ (floors 1 123 and 1 191); the correction's share 1.075
/// (±0.37), all within 3σ. With one sample's σ in place of the mean's own
/// gradient: mean z² 0.908, the correction's share 0.53.
#[test]
#[ignore = "heavier coverage run: cargo test --release --test it shared::heavy -- --ignored"]
fn heavy_coverage() {
    assert_coverage(&coverage(&heavy_cases(), (1.0, 1.0)));
}

/// Without the option, the singular bearings' warnings suggest fitting the
/// interference together when the other groups agree — and not when they
/// are different tools.
#[test]
fn a_singular_group_is_told_of_shared_interference_when_the_others_agree() {
    let mut spec = bench(70.0, 45.2);
    spec.samples_per_station = 4;
    let sim = simulate_rotation(&spec, 7).unwrap();
    let out = correct_all(&groups(&sim), &options(&spec, false)).unwrap();
    let mut told = 0;
    for o in &out {
        let weak = o.summary.warnings.iter().any(|w| {
            matches!(
                w,
                Warning::ScaleNotObservable { .. } | Warning::ScaleWeaklyObservable { .. }
            )
        });
        let suggested = o.summary.warnings.iter().find_map(|w| match w {
            Warning::SharedInterferenceSuggested {
                agreeing, p_value, ..
            } => Some((agreeing.len(), *p_value)),
            _ => None,
        });
        assert_eq!(
            weak,
            suggested.is_some(),
            "{}: {:?}",
            o.summary.group,
            o.summary.warnings
        );
        if let Some((n, p)) = suggested {
            assert!(n == 8 && p >= magfix::SHARED_AGREEMENT_ALPHA);
            told += 1;
        }
    }
    assert_eq!(told, 2);
    // Different tools: nothing suggested.
    spec.errors.hard_iron = HardIronSpec::Random {
        radial_max_nt: 600.0,
        axial_min_nt: -1200.0,
        axial_max_nt: 1200.0,
    };
    let sim = simulate_rotation(&spec, 7).unwrap();
    let out = correct_all(&groups(&sim), &options(&spec, false)).unwrap();
    assert!(out.iter().all(|o| {
        !o.summary
            .warnings
            .iter()
            .any(|w| matches!(w, Warning::SharedInterferenceSuggested { .. }))
    }));
}

#[test]
fn shared_interference_is_refused_where_it_does_not_apply() {
    let mut spec = bench(70.0, 45.2);
    spec.azimuths_deg.truncate(2);
    spec.samples_per_station = 2;
    let sim = simulate_rotation(&spec, 9).unwrap();
    let gs = groups(&sim);
    for method in [
        Method::Paper,
        Method::Msa,
        Method::ShortCollar,
        Method::None,
    ] {
        let opts = CorrectOptions {
            method,
            ..options(&spec, true)
        };
        let e = correct_all(&gs, &opts).unwrap_err();
        assert!(
            matches!(e, PipelineError::SharedNotApplicable { .. }),
            "{method}: {e}"
        );
        // One group through correct_group: the same refusal.
        let e = correct_group(&gs[0].0, &gs[0].1, &opts).unwrap_err();
        assert!(
            matches!(e, PipelineError::SharedNotApplicable { .. }),
            "{method}: {e}"
        );
    }
    // A well's stations are no rotation test.
    let well = simulate_well(&WellSpec::default(), 3).unwrap();
    let (recs, _) = group(&well, 0);
    let opts = CorrectOptions {
        reference: Some(WellSpec::default().reference),
        shared_interference: true,
        ..CorrectOptions::default()
    };
    let e = correct_groups(&[("run1", &recs)], &opts).unwrap_err();
    assert!(
        matches!(&e, PipelineError::SharedNotApplicable { group, .. } if group == "run1"),
        "{e}"
    );
    // Without a reference: asked for.
    let opts = CorrectOptions {
        reference: None,
        ..options(&spec, true)
    };
    assert!(correct_all(&gs, &opts).unwrap_err().needs_reference());
}
