//! Brooks MSA and short-collar tests on wells simulated with magfix-core's
//! forward model (fitB).

#[path = "fitB_sim.rs"]
mod sim;

use magfix_core::{Interference, Matrix3, Reference, Sample, SurveyRecord, Vector3};
use magfix_fit::msa::{Estimability, MsaOptions, MsaTerms, Station, msa, msa_records};
use magfix_fit::short_collar::{Guidance, ShortCollarOptions, short_collar};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use rand::Rng;
use std::cell::Cell;

fn stations(samples: &[Sample]) -> Vec<Station> {
    samples.iter().map(|s| Station::new(s.g, s.b)).collect()
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    let (n, s) = x.fold((0usize, 0.0), |(n, s), v| (n + 1, s + v * v));
    (s / n as f64).sqrt()
}

/// Inject-and-recover over random wells: every term reported estimable lies
/// within its stated σ.
///
/// Tolerances: per term |error| ≤ 4σ is the hard bound (Bonferroni: 24
/// cases × ≤ 6 terms = 144 checks, P(|N(0,1)| > 4) = 6.3e-5 → 0.9 %
/// family-wise). The stated 3σ is checked as a rate: the number of 3σ
/// exceedances over the run is Binomial(≤144, 0.0027), mean ≤ 0.39, and
/// P(X ≥ 4) < 1e-3, so more than 3 means the sigmas are too small.
/// The RMS of the normalised errors checks that σ is not inflated.
/// The test is not vacuous: at least 80 % of the term checks must be of
/// terms reported estimable (the wells are built to be observable).
#[test]
fn msa_inject_and_recover_within_3_sigma() {
    let config = Config {
        cases: 24,
        rng_algorithm: RngAlgorithm::ChaCha,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]));
    let over3 = Cell::new(0usize);
    let checks = Cell::new(0usize);
    let estimable = Cell::new(0usize);
    let z2 = Cell::new(0.0f64);
    let strategy = (
        (-300.0..300.0f64, -300.0..300.0f64, -1500.0..1500.0f64),
        (
            40usize..80,
            0.0..360.0f64,
            40.0..90.0f64,
            -120.0..120.0f64,
            55.0..80.0f64,
        ),
        (
            any::<bool>(),
            (0.98..1.02f64, 0.98..1.02f64, 0.98..1.02f64),
            any::<u64>(),
        ),
    );
    runner
        .run(
            &strategy,
            |((bx, by, bz), (n, azi0, inc1, turn, dip), (scales, (sx, sy, sz), seed))| {
                let mut rng = sim::rng(seed);
                let reference = Reference::new(50_000.0, dip).unwrap();
                let s = if scales {
                    Vector3::new(sx, sy, sz)
                } else {
                    Vector3::new(1.0, 1.0, 1.0)
                };
                let truth_i =
                    Interference::new(Vector3::new(bx, by, bz), Matrix3::from_diagonal(&s));
                let path = sim::build_and_turn(n, 10.0, inc1, azi0, turn, &mut rng);
                let well = sim::simulate(path, &reference, &truth_i, 30.0, &[], &mut rng);
                let terms = if scales {
                    MsaTerms::BiasesAndScales
                } else {
                    MsaTerms::Biases
                };
                // The reference is exact here (the simulation's own field),
                // and the solve is told so: recovery of the tool terms alone.
                let opts = MsaOptions {
                    terms,
                    sigma_b_nt: Some(30.0),
                    reference_prior: None,
                    ..MsaOptions::default()
                };
                let rep = msa(&stations(&well.meas), &reference, &opts).unwrap();
                let truth = [bx, by, bz, sx, sy, sz];
                let est: Vec<_> = rep.bias.iter().chain(rep.scale.iter().flatten()).collect();
                for (k, e) in est.iter().enumerate() {
                    checks.set(checks.get() + 1);
                    if e.estimable != Estimability::Yes {
                        continue;
                    }
                    estimable.set(estimable.get() + 1);
                    let sigma = e.sigma.unwrap();
                    let err = (e.value - truth[k]).abs();
                    prop_assert!(
                        err <= 4.0 * sigma,
                        "term {k}: {} vs {} (σ {sigma})",
                        e.value,
                        truth[k]
                    );
                    z2.set(z2.get() + (err / sigma).powi(2));
                    if err > 3.0 * sigma {
                        over3.set(over3.get() + 1);
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let z_rms = (z2.get() / estimable.get() as f64).sqrt();
    eprintln!(
        "3σ exceedances {} / {} estimable of {} terms; normalised RMS {z_rms:.3}",
        over3.get(),
        estimable.get(),
        checks.get()
    );
    // The sigmas are not inflated either: the RMS of the normalised errors of
    // ~90 terms lies in the 99.9 % χ² range [0.7, 1.3].
    assert!((0.7..1.3).contains(&z_rms), "normalised RMS {z_rms}");
    assert!(
        over3.get() <= 3,
        "{} of {} checks beyond 3σ",
        over3.get(),
        estimable.get()
    );
    assert!(
        estimable.get() * 5 >= checks.get() * 4,
        "only {} of {} terms estimable",
        estimable.get(),
        checks.get()
    );
}

/// A narrow band near east–west at high inclination makes bz unobservable:
/// it must be flagged, not returned as a confident number; the same well
/// with a wide azimuth spread must not be flagged (so the test can fail).
#[test]
fn msa_bz_poorly_conditioned_near_east_west_horizontal() {
    let reference = Reference::new(50_000.0, 72.0).unwrap();
    let interf = Interference::new(Vector3::new(60.0, -40.0, 800.0), Matrix3::identity());
    let mut rng = sim::rng(11);
    let ew: Vec<_> = (0..60)
        .map(|_| magfix_core::TrueAttitude {
            inc_deg: rng.random_range(86.0..90.0),
            azi_deg: rng.random_range(85.0..95.0),
            gtf_deg: rng.random_range(0.0..360.0),
        })
        .collect();
    let well = sim::simulate(ew, &reference, &interf, 30.0, &[], &mut rng);
    let rep = msa(&stations(&well.meas), &reference, &MsaOptions::default()).unwrap();
    // Sensitivity √(cos²I + sin²I cos²A) ≤ √(0.07² + 0.087²) ≈ 0.11 here.
    eprintln!(
        "EW band: sensitivity {:.3}, bz {:?}",
        rep.axial_sensitivity, rep.bias[2]
    );
    assert!(rep.axial_sensitivity < 0.12, "{}", rep.axial_sensitivity);
    assert!(
        matches!(
            rep.bias[2].estimable,
            Estimability::PoorlyConditioned { .. }
        ),
        "{:?}",
        rep.bias[2]
    );
    assert!(!rep.all_estimable());
    // Radial terms are fine: random toolface.
    assert_eq!(rep.bias[0].estimable, Estimability::Yes);

    let mut rng = sim::rng(12);
    let path = sim::build_and_turn(60, 20.0, 88.0, 0.0, 180.0, &mut rng);
    let well = sim::simulate(path, &reference, &interf, 30.0, &[], &mut rng);
    let rep = msa(&stations(&well.meas), &reference, &MsaOptions::default()).unwrap();
    assert!(rep.axial_sensitivity > 0.5);
    assert_eq!(rep.bias[2].estimable, Estimability::Yes);
}

/// Toolface confined to a 60° sector: the radial biases are not estimable,
/// held at 0 and reported as such; bz is still solved.
#[test]
fn msa_radial_terms_fixed_without_toolface_spread() {
    let reference = Reference::new(50_000.0, 72.0).unwrap();
    let interf = Interference::new(Vector3::new(0.0, 0.0, 600.0), Matrix3::identity());
    let mut rng = sim::rng(5);
    let mut path = sim::build_and_turn(40, 20.0, 80.0, 10.0, 60.0, &mut rng);
    for a in &mut path {
        a.gtf_deg = rng.random_range(100.0..160.0);
    }
    let well = sim::simulate(path, &reference, &interf, 30.0, &[], &mut rng);
    let rep = msa(&stations(&well.meas), &reference, &MsaOptions::default()).unwrap();
    assert!(rep.toolface_gap_deg > 100.0);
    assert!(matches!(rep.bias[0].estimable, Estimability::No { .. }));
    assert!(matches!(rep.bias[1].estimable, Estimability::No { .. }));
    assert_eq!((rep.bias[0].value, rep.bias[0].sigma), (0.0, None));
    // bz, and the reference correction (the default prior).
    assert_eq!(rep.solved, vec!["bz", "delta_total_nt", "delta_dip_deg"]);
    let e = &rep.bias[2];
    assert_eq!(e.estimable, Estimability::Yes);
    // 4σ: a single check at < 1e-4 false-alarm probability.
    assert!((e.value - 600.0).abs() < 4.0 * e.sigma.unwrap(), "{e:?}");
}

/// Short collar on single stations: recovers the injected axial bias where
/// conditioned, within the stated σ; refuses where forbidden.
#[test]
fn short_collar_recovers_where_conditioned_and_refuses_where_forbidden() {
    let reference = Reference::new(50_000.0, 72.0).unwrap();
    let interf = Interference::new(Vector3::new(0.0, 0.0, 900.0), Matrix3::identity());
    let opts = ShortCollarOptions {
        sigma_sensor_nt: 30.0,
        sigma_reference_nt: 0.0,
        // No cross-axial bias is injected: its prior would inflate σ.
        sigma_bias_xy_nt: 0.0,
        ..Default::default()
    };
    let mut rng = sim::rng(21);
    // Azimuths at least 35° from east-west (clear of the caution bands even
    // for the raw azimuth, which the 900 nT bias moves by < 4°).
    let ok_azi = |r: &mut rand_chacha::ChaCha8Rng| {
        let a: f64 = r.random_range(-55.0..55.0);
        if r.random_bool(0.5) { a } else { 180.0 + a }
    };
    let path: Vec<_> = (0..60)
        .map(|_| magfix_core::TrueAttitude {
            inc_deg: rng.random_range(10.0..90.0),
            azi_deg: ok_azi(&mut rng),
            gtf_deg: rng.random_range(0.0..360.0),
        })
        .collect();
    let well = sim::simulate(path, &reference, &interf, 30.0, &[], &mut rng);
    let truth_bz: Vec<f64> = well
        .truth
        .iter()
        .map(|a| magfix_core::forward(a, &reference, 1.0).b.z)
        .collect();
    let mut zs = Vec::new();
    for (s, t) in well.meas.iter().zip(&truth_bz) {
        let sc = short_collar(s, &reference, &opts).unwrap();
        assert_eq!(sc.guidance, Guidance::Ok);
        let z = (sc.bz_corrected - t) / sc.sigma;
        // 4σ per station (Bonferroni over 60 stations: 0.4 % family-wise).
        assert!(z.abs() < 4.0, "z {z}: {sc:?}");
        zs.push(z);
    }
    // The stated σ is neither too small nor inflated: RMS of the normalised
    // errors over 60 stations lies in the 99.9 % χ²₆₀ range [0.70, 1.33].
    let r = rms(zs.iter().copied());
    eprintln!(
        "short collar normalised RMS {r:.3}, max |z| {:.2}",
        zs.iter().fold(0.0f64, |m, z| m.max(z.abs()))
    );
    assert!((0.70..1.33).contains(&r), "normalised RMS {r}");

    // Forbidden band: left uncorrected with the reason.
    for (inc, azi) in [(60.0, 75.0), (88.0, 92.0), (45.0, 265.0), (90.0, 109.0)] {
        let t = magfix_core::TrueAttitude {
            inc_deg: inc,
            azi_deg: azi,
            gtf_deg: 40.0,
        };
        let w = sim::simulate(vec![t], &reference, &interf, 30.0, &[], &mut rng);
        let sc = short_collar(&w.meas[0], &reference, &opts).unwrap();
        assert!(
            matches!(sc.guidance, Guidance::Forbidden { .. }),
            "{inc} {azi}: {sc:?}"
        );
        assert_eq!(sc.delta_bz, 0.0);
        assert_eq!(sc.bz_corrected, w.meas[0].b.z);
        assert_eq!(sc.azi_deg, sc.azi_raw_deg);
    }
    // Caution band: applied and flagged.
    let t = magfix_core::TrueAttitude {
        inc_deg: 50.0,
        azi_deg: 295.0,
        gtf_deg: 40.0,
    };
    let w = sim::simulate(vec![t], &reference, &interf, 30.0, &[], &mut rng);
    let sc = short_collar(&w.meas[0], &reference, &opts).unwrap();
    assert!(matches!(sc.guidance, Guidance::Caution { .. }), "{sc:?}");
    assert!(sc.delta_bz != 0.0);
}

/// The acceptance well: 300 stations, 400–1200 nT axial and ~100 nT
/// radial biases, 30 nT noise, four casing-disturbed stations.
#[test]
fn msa_300_station_well_near_noise_floor_and_flags_casing() {
    let reference = Reference::new(50_000.0, 72.0).unwrap();
    let interf = Interference::new(Vector3::new(95.0, -110.0, 850.0), Matrix3::identity());
    let mut rng = sim::rng(2024);
    let path = sim::build_and_turn(300, 5.0, 88.0, 30.0, 120.0, &mut rng);
    // Earth-frame disturbances (NED, nT) with a clear north or down part: a
    // purely east disturbance only rotates the horizontal field and is
    // invisible in B-total and dip (second order, Bh_δ²/2Bh).
    let dist = [
        (40, Vector3::new(800.0, 0.0, 1200.0)),
        (41, Vector3::new(-1500.0, 200.0, 600.0)),
        (150, Vector3::new(300.0, 300.0, -2000.0)),
        (260, Vector3::new(1000.0, -500.0, 500.0)),
    ];
    let well = sim::simulate(path, &reference, &interf, 30.0, &dist, &mut rng);
    let rep = msa(&stations(&well.meas), &reference, &MsaOptions::default()).unwrap();

    let excluded: Vec<usize> = (0..300)
        .filter(|&i| rep.stations[i].excluded.is_some())
        .collect();
    for d in &well.disturbed {
        assert!(
            excluded.contains(d),
            "disturbed station {d} not flagged: {excluded:?}"
        );
    }
    eprintln!(
        "excluded {excluded:?}, rounds {}, z threshold {:.2}",
        rep.rounds, rep.outlier_threshold_z
    );
    // False flags: the threshold is set for a 1 % family-wise false alarm.
    assert!(excluded.len() <= well.disturbed.len() + 1, "{excluded:?}");
    assert!(rep.all_estimable());

    let clean: Vec<usize> = (0..300).filter(|i| !well.disturbed.contains(i)).collect();
    let err = |az: &dyn Fn(usize) -> f64| {
        rms(clean
            .iter()
            .map(|&i| sim::dazi(az(i), well.truth[i].azi_deg)))
    };
    let floor = err(&|i| {
        magfix_core::attitude(&well.clean[i].g, &well.clean[i].b)
            .unwrap()
            .azi_deg
            .unwrap()
    });
    let raw = err(&|i| rep.stations[i].azi_raw_deg.unwrap());
    let corrected = err(&|i| rep.stations[i].azi_deg.unwrap());
    eprintln!(
        "azimuth RMS: floor {floor:.4}°, raw {raw:.4}°, MSA {corrected:.4}° ({:.3}× floor)",
        corrected / floor
    );
    eprintln!(
        "bias {:?}",
        rep.bias
            .iter()
            .map(|e| (e.value, e.sigma))
            .collect::<Vec<_>>()
    );
    // The interference matters (raw ≫ floor), and MSA gets within 1.15× of
    // the floor (the acceptance bound; the estimation error of three
    // biases from 296 stations adds ~σ/√N, a few per cent).
    assert!(raw > 3.0 * floor);
    assert!(corrected <= 1.15 * floor, "{corrected} vs floor {floor}");
    // Each bias within 4σ of the truth (3 checks, 2e-4 false alarm).
    for (e, t) in rep.bias.iter().zip([95.0, -110.0, 850.0]) {
        assert!((e.value - t).abs() < 4.0 * e.sigma.unwrap(), "{e:?} vs {t}");
    }
}

/// Repeated samples through records: averaged, weighted, and the repeat
/// scatter estimates the noise.
#[test]
fn msa_on_records_with_repeats() {
    let reference = Reference::new(50_000.0, 65.0).unwrap();
    let interf = Interference::new(Vector3::new(-50.0, 70.0, -400.0), Matrix3::identity());
    let mut rng = sim::rng(3);
    let path = sim::build_and_turn(30, 15.0, 75.0, 200.0, 90.0, &mut rng);
    let mut records = Vec::new();
    for rep in 0..5 {
        let w = sim::simulate(path.clone(), &reference, &interf, 30.0, &[], &mut rng);
        for (i, s) in w.meas.iter().enumerate() {
            records.push(SurveyRecord {
                row: rep * 30 + i,
                station: Some(i as u32),
                md: None,
                sample: *s,
            });
        }
    }
    let rep = msa_records(&records, &reference, &MsaOptions::default()).unwrap();
    assert_eq!(rep.stations.len(), 30);
    assert!(rep.stations.iter().all(|s| s.n_samples == 5));
    // Pooled scatter: 30 × 4 × 3 = 360 dof, relative sd 1/√720 = 3.7 %;
    // 15 % is 4 sd.
    let rs = rep.repeat_sigma_nt.unwrap();
    assert!((rs / 30.0 - 1.0).abs() < 0.15, "{rs}");
    // The a-posteriori σ from the station residuals agrees with it within
    // its own ~13 % (57 dof) × 4.
    assert!(
        (rep.sigma_b_nt / 30.0 - 1.0).abs() < 0.5,
        "{}",
        rep.sigma_b_nt
    );
    for (e, t) in rep.bias.iter().zip([-50.0, 70.0, -400.0]) {
        assert!((e.value - t).abs() < 4.0 * e.sigma.unwrap(), "{e:?} vs {t}");
    }
}

/// The soft-iron well of the cross-coupling issue: 150 stations every 30 m,
/// build 2° → 70°, azimuth 40° turning 0.5°/30 m (74.5° in all), random
/// toolface, 25 nT noise, S = [[1.01, 0.004, 0], [0.004, 0.99, 0], [0, 0, 1]]
/// and a moderate hard iron b = (40, −30, 450) nT.
fn cross_well() -> (Reference, sim::Well, [f64; 7]) {
    cross_well_seeded(4242)
}

/// [`cross_well`] drawn from `seed`.
fn cross_well_seeded(seed: u64) -> (Reference, sim::Well, [f64; 7]) {
    let reference = Reference::new(50_000.0, 72.0).unwrap();
    let truth = [40.0, -30.0, 450.0, 1.01, 0.99, 1.0, 0.004];
    let s = Matrix3::new(
        truth[3], truth[6], 0.0, truth[6], truth[4], 0.0, 0.0, 0.0, truth[5],
    );
    let interf = Interference::new(Vector3::new(truth[0], truth[1], truth[2]), s);
    let mut rng = sim::rng(seed);
    let path = sim::build_and_turn(150, 2.0, 70.0, 40.0, 0.5 * 149.0, &mut rng);
    let well = sim::simulate(path, &reference, &interf, 25.0, &[], &mut rng);
    (reference, well, truth)
}

/// Azimuth RMS (degrees) over all stations of `azi` against the truth.
fn azi_rms(well: &sim::Well, azi: impl Fn(usize) -> f64) -> f64 {
    rms((0..well.truth.len()).map(|i| sim::dazi(azi(i), well.truth[i].azi_deg)))
}

/// With the symmetric x–y cross-coupling in the model, MSA on the soft-iron
/// well gets to the noise floor; without it (diagonal scales only) it does
/// not. Each term of the 7-term model is recovered within 4σ.
#[test]
fn msa_cross_coupling_reaches_noise_floor() {
    let (reference, well, truth) = cross_well();
    let st = stations(&well.meas);
    let run = |terms| {
        // The simulation's reference is exact and the solve is told so.
        let opts = MsaOptions {
            terms,
            sigma_b_nt: Some(25.0),
            reference_prior: None,
            ..MsaOptions::default()
        };
        msa(&st, &reference, &opts).unwrap()
    };
    let diag = run(MsaTerms::BiasesAndScales);
    let cross = run(MsaTerms::BiasesScalesCross);

    let floor = azi_rms(&well, |i| {
        magfix_core::attitude(&well.clean[i].g, &well.clean[i].b)
            .unwrap()
            .azi_deg
            .unwrap()
    });
    let raw = azi_rms(&well, |i| cross.stations[i].azi_raw_deg.unwrap());
    let r_diag = azi_rms(&well, |i| diag.stations[i].azi_deg.unwrap()) / floor;
    let r_cross = azi_rms(&well, |i| cross.stations[i].azi_deg.unwrap()) / floor;
    eprintln!(
        "azimuth RMS: floor {floor:.4}°, raw {:.3}× floor, scales only {r_diag:.3}× \
         (variance factor {:.2}, {} excluded), with sxy {r_cross:.3}× (variance factor {:.2}, \
         {} excluded)",
        raw / floor,
        diag.variance_factor.unwrap(),
        150 - diag.n_used,
        cross.variance_factor.unwrap(),
        150 - cross.n_used,
    );
    for (rep, what) in [(&diag, "scales only"), (&cross, "with sxy")] {
        eprintln!("{what}: vif {:.1?}", rep.vif);
        for (name, e) in magfix_fit::msa::ALL_TERM_NAMES.iter().zip(rep.estimates()) {
            eprintln!(
                "  {name}: {:.6} ± {:.6?} ({:?})",
                e.value, e.sigma, e.estimable
            );
        }
    }

    // The test is not vacuous: the unmodelled 0.004 coupling of a ~30 000 nT
    // cross-axial field is ~120 nT, five times the noise, and keeps the
    // diagonal model well above the 1.15× bound (measured 2.69× here; 1.4
    // leaves ample room for a different noise draw).
    assert!(r_diag > 1.4, "scales-only model already at {r_diag}× floor");
    // How close to the floor the 7-term model gets, against what its own σ
    // predicts, is held over seeds (`cross_coupling_floor_over`): one
    // draw's ratio spreads well beyond the ~1.02× the σ predicts.
    let c = cross_floor_check(&well, &cross);
    assert!(
        c.q <= cross_q_bound(1e-3),
        "correction's error {:.2} of its σ² ({r_cross:.3}× floor)",
        c.q
    );
    // The model is complete: the a-posteriori variance agrees with the 25 nT
    // prior. 2·150 − 7 = 293 dof: relative sd of s² is √(2/293) = 8 %; 4 sd.
    let vf = cross.variance_factor.unwrap();
    assert!((vf - 1.0).abs() < 0.33, "variance factor {vf}");
    // No station is flagged on a clean well (1 % family-wise false alarm).
    assert!(cross.n_used >= 149, "{} used", cross.n_used);

    // The toolface-borne terms (bx, by, sx, sy, sxy) are estimable here:
    // random toolface, gap ≪ 100°. bz and sz may be flagged: over this well
    // Bz stays between ~10 000 and 47 500 nT, so the axial offset and the
    // axial scale are correlated (VIF ≈ 30 > 25, the same in the scale-only
    // model) — a flag against reference-field error, which this simulation
    // does not have, so their σ is still the right yardstick.
    assert_eq!(cross.solved, magfix_fit::msa::ALL_TERM_NAMES.to_vec());
    for (name, e) in magfix_fit::msa::ALL_TERM_NAMES
        .iter()
        .zip(cross.estimates())
    {
        if !matches!(*name, "bz" | "sz") {
            assert_eq!(e.estimable, Estimability::Yes, "{name}: {e:?}");
        }
    }
    // Every term within 4σ of the truth: 7 checks at P(|N(0,1)| > 4) =
    // 6.3e-5 each, 4.4e-4 family-wise, and σ is a-posteriori (the variance
    // factor above shows it is not inflated).
    for ((name, e), t) in magfix_fit::msa::ALL_TERM_NAMES
        .iter()
        .zip(cross.estimates())
        .zip(truth)
    {
        let sigma = e.sigma.unwrap();
        assert!(
            (e.value - t).abs() <= 4.0 * sigma,
            "{name}: {} vs {t} (σ {sigma})",
            e.value
        );
    }
    // The estimate is meaningful, not only consistent: sxy is resolved to
    // better than a tenth of its value (σ ≈ noise / (B⊥ √N) ~ 1e-4).
    let sxy = cross.cross.as_ref().unwrap();
    assert!(sxy.sigma.unwrap() < 4e-4, "{sxy:?}");

    // interference() and correct() agree (S⁻¹ of a 2×2 block, rounding of
    // 5e4 nT only).
    let i = cross.interference();
    assert_eq!(i.soft_iron[(0, 1)], sxy.value);
    assert_eq!(i.soft_iron[(1, 0)], sxy.value);
    for s in &well.meas {
        assert!((i.remove(&s.b).unwrap() - cross.correct(&s.b)).norm() < 1e-8);
    }
    // The diagonal model reports no cross term.
    assert!(diag.cross.is_none() && diag.scale.is_some());
}

/// Toolface confined to a 60° sector: sxy, like the radial biases and
/// scales, is not estimable, held at 0 and reported as such.
#[test]
fn msa_cross_term_fixed_without_toolface_spread() {
    let (reference, mut well, _) = cross_well();
    let mut rng = sim::rng(77);
    let s = Matrix3::new(1.01, 0.004, 0.0, 0.004, 0.99, 0.0, 0.0, 0.0, 1.0);
    let interf = Interference::new(Vector3::new(0.0, 0.0, 450.0), s);
    for a in &mut well.truth {
        a.gtf_deg = rng.random_range(100.0..160.0);
    }
    let well = sim::simulate(well.truth, &reference, &interf, 25.0, &[], &mut rng);
    let opts = MsaOptions {
        terms: MsaTerms::BiasesScalesCross,
        ..MsaOptions::default()
    };
    let rep = msa(&stations(&well.meas), &reference, &opts).unwrap();
    assert!(rep.toolface_gap_deg > 100.0, "{}", rep.toolface_gap_deg);
    let c = rep.cross.as_ref().unwrap();
    assert!(matches!(c.estimable, Estimability::No { .. }), "{c:?}");
    assert_eq!((c.value, c.sigma), (0.0, None));
    // sz is held too: with the reference correction estimated (the default
    // prior), a common scale of the axes is the reference total's error.
    assert_eq!(rep.solved, vec!["bz", "delta_total_nt", "delta_dip_deg"]);
    assert_eq!(rep.interference().soft_iron[(0, 1)], 0.0);
    assert!(!rep.all_estimable());
}

/// The minimum station count is 2p + 4 = 18 for the 7-term model.
#[test]
fn msa_cross_needs_18_stations() {
    let (reference, well, _) = cross_well();
    let st = stations(&well.meas);
    let opts = MsaOptions {
        terms: MsaTerms::BiasesScalesCross,
        ..MsaOptions::default()
    };
    // Every 8th station: toolface still random, 18 and 17 stations.
    let pick = |n: usize| (0..n).map(|k| st[8 * k]).collect::<Vec<_>>();
    assert!(msa(&pick(18), &reference, &opts).is_ok());
    match msa(&pick(17), &reference, &opts) {
        Err(magfix_fit::FitError::TooFew { needed, got, .. }) => {
            assert_eq!((needed, got), (18, 17))
        }
        other => panic!("{other:?}"),
    }
}

/// A change of the axial bias near the end of the stations: twelve stations
/// after the change, so the refinement's ±32 window reaches past the last
/// station. The splits it looks at stay inside the stations (a split past
/// the end would make `n - k` overflow, a panic in debug builds), and the
/// change is located at its station.
#[test]
fn msa_change_near_the_last_station_is_located_without_overflow() {
    let reference = Reference::new(50_000.0, 65.0).unwrap();
    let mut rng = sim::rng(31);
    let path = sim::build_and_turn(40, 10.0, 60.0, 30.0, 40.0, &mut rng);
    let before = Interference::new(Vector3::new(30.0, -20.0, 400.0), Matrix3::identity());
    let after = Interference::new(Vector3::new(30.0, -20.0, 1400.0), Matrix3::identity());
    let a = sim::simulate(path[..28].to_vec(), &reference, &before, 5.0, &[], &mut rng);
    let b = sim::simulate(path[28..].to_vec(), &reference, &after, 5.0, &[], &mut rng);
    let st = stations(&[a.meas, b.meas].concat());
    let opts = MsaOptions {
        min_stations: Some(10),
        ..MsaOptions::default()
    };
    let rep = msa(&st, &reference, &opts).unwrap();
    let c = rep.axial_change.expect("a 1000 nT step is found");
    assert_eq!(c.first_station, 28);
    // 5 nT noise on 12 and 28 stations: the step is known to a few nT.
    assert!(
        (c.shift_nt - 1000.0).abs() < 5.0 * c.bz_after_nt.1.hypot(c.bz_before_nt.1),
        "{c:?}"
    );
}

/// A well-conditioned station where f is flat to rounding near its minimum:
/// the Newton step falls below what f can resolve at working precision, and
/// the minimisation must stop there as converged (a step that does not move
/// Bz ends it) rather than report "did not converge" and leave the station
/// uncorrected. The minimum is checked against a brute-force scan of f over
/// Bz.
#[test]
fn short_collar_converges_where_f_is_flat_to_rounding() {
    let reference = Reference::new(50_000.0, 72.0).unwrap();
    let s = Sample::new(
        Vector3::new(-0.3309353149431308, 6.073626875167656, 7.692328816494044),
        Vector3::new(4875.121830526034, 18620.979882075706, 47064.7829737848),
    );
    let opts = ShortCollarOptions {
        sigma_sensor_nt: 30.0,
        sigma_reference_nt: 0.0,
        ..Default::default()
    };
    let sc = short_collar(&s, &reference, &opts).unwrap();
    assert_eq!(sc.guidance, Guidance::Ok, "{sc:?}");
    let ghat = s.g / s.g.norm();
    let f = |bz: f64| {
        let b = Vector3::new(s.b.x, s.b.y, bz);
        let bv = ghat.dot(&b);
        let bh = (b - bv * ghat).norm();
        (bh - reference.bh_nt()).powi(2) + (bv - reference.bv_nt()).powi(2)
    };
    let (mut best, mut fbest) = (0.0, f64::INFINITY);
    for k in 0..=200_000 {
        let bz = 46_000.0 + 1e-3 * k as f64;
        if f(bz) < fbest {
            (best, fbest) = (bz, f(bz));
        }
    }
    assert!(
        (sc.bz_corrected - best).abs() < 2e-3,
        "{} vs {best}",
        sc.bz_corrected
    );
}

/// One draw of the soft-iron well under the 7-term model: the measured
/// azimuth RMS ÷ floor, the ratio the stated σ predicts, and how large the
/// correction's realised error was against its σ.
///
/// Each station's σ splits into the correction's share `p`
/// (`azi_sigma_param_deg`) and the noise share `n` (σ² = p² + n²). A
/// correct σ predicts the RMS ÷ floor `√(Σ(p² + n²)/Σn²)` on average over
/// noise draws (the Cramér–Rao expectation of the linearised fit: 7 terms
/// from 150 stations, ≈ 1.025× here). The correction's realised error at a
/// station is the corrected azimuth minus the noise-only one (the same
/// readings without interference), and `q = Σ(e − f)²/Σp²` says how many
/// of its σ² this draw took.
struct CrossFloorCheck {
    measured: f64,
    expected: f64,
    q: f64,
}

fn cross_floor_check(well: &sim::Well, rep: &magfix_fit::msa::MsaReport) -> CrossFloorCheck {
    let noise_only = |i: usize| {
        magfix_core::attitude(&well.clean[i].g, &well.clean[i].b)
            .unwrap()
            .azi_deg
            .unwrap()
    };
    let measured = azi_rms(well, |i| rep.stations[i].azi_deg.unwrap()) / azi_rms(well, noise_only);
    let (mut p2, mut n2, mut d2) = (0.0, 0.0, 0.0);
    for (i, st) in rep.stations.iter().enumerate() {
        let (tot, p) = (st.azi_sigma_deg.unwrap(), st.azi_sigma_param_deg.unwrap());
        p2 += p * p;
        n2 += tot * tot - p * p;
        d2 += sim::dazi(st.azi_deg.unwrap(), noise_only(i)).powi(2);
    }
    CrossFloorCheck {
        measured,
        expected: ((p2 + n2) / n2).sqrt(),
        q: d2 / p2,
    }
}

/// The bound on one draw's `q` ([`CrossFloorCheck`]) at false-alarm rate
/// `alpha` (one draw: 1e-3, so a sweep of `MAGFIX_TEST_SEED` over N seeds
/// may see N/1000 failures; n draws together: 1 %/n each, Bonferroni). The correction's
/// error is `δθ ~ N(0, Σ)` through the stations' azimuth gradients `g_i`,
/// so `q = δθᵀ(Σ g_i g_iᵀ)δθ / tr(Σ Σ g_i g_iᵀ)` is a sum of weighted χ²₁
/// with weights summing to 1; above 1.54 no such sum has a heavier tail
/// than χ²₁ itself (Székely & Bakirov 2003, extremal probabilities of
/// Gaussian quadratic forms), so the χ²₁ quantile bounds it whatever the
/// weights.
fn cross_q_bound(alpha: f64) -> f64 {
    magfix_core::stats::chi_threshold(alpha, 1).powi(2)
}

/// The soft-iron well over `n` draws (seed 4242 and its XOR with 1…n−1).
///
/// The acceptance, within 1.15× of the floor, is a property of the
/// method on average, not of every draw: over 400 draws the RMS ratio is
/// 1.026× (1.025× predicted by the σ), and 2 draws of 400 exceed 1.15×
/// (1.174× at seed 4242 ^ 10, where the correction's error took 6.7 of its
/// σ²: q spreads over the draws with sd 1.09, as χ² with ~1.7 degrees of
/// freedom divided by them, and 6.7 is a ~0.5 % draw of that).
/// Held here:
///
/// - the RMS ratio over the draws within 1.15×;
/// - measured² − expected² within 3 standard errors (their spread over the
///   draws) of 0: the excess over the floor is what the σ predicts, no
///   more (+0.0033 ± 0.0034 over 400 draws), and the σ is not inflated;
/// - the mean q within 3√(2/n) of 1 (`q`'s variance is at most 2, that of
///   χ²₁, [`cross_q_bound`]; measured 1.046 over 400 draws), and every
///   draw's q within [`cross_q_bound`] at 1e-3 family-wise (largest of
///   400: 6.9).
///
/// False alarms of a calibrated σ: the second check is a t test on n − 1
/// degrees of freedom, 0.5 % at 40 draws; the third is conservative; the
/// fourth 1e-3. No failure over `MAGFIX_TEST_SEED` = 1…60.
///
/// σ × 1.5 fails the second check (−0.047 ± 0.012 at 40 draws), σ × 0.7
/// the second (+0.041 ± 0.012) and the third (mean q 2.3).
fn cross_coupling_floor_over(n: u64) {
    let checks: Vec<CrossFloorCheck> = (0..n)
        .map(|k| {
            let (reference, well, _) = cross_well_seeded(4242 ^ k);
            let opts = MsaOptions {
                terms: MsaTerms::BiasesScalesCross,
                sigma_b_nt: Some(25.0),
                reference_prior: None,
                ..MsaOptions::default()
            };
            let rep = msa(&stations(&well.meas), &reference, &opts).unwrap();
            cross_floor_check(&well, &rep)
        })
        .collect();
    let nf = n as f64;
    let mean = |f: &dyn Fn(&CrossFloorCheck) -> f64| checks.iter().map(f).sum::<f64>() / nf;
    let d = |c: &CrossFloorCheck| c.measured.powi(2) - c.expected.powi(2);
    let dm = mean(&d);
    let d_se = (checks.iter().map(|c| (d(c) - dm).powi(2)).sum::<f64>() / (nf - 1.0) / nf).sqrt();
    let rms_m = mean(&|c| c.measured.powi(2)).sqrt();
    let rms_e = mean(&|c| c.expected.powi(2)).sqrt();
    let q = mean(&|c| c.q);
    let q_max = checks.iter().map(|c| c.q).fold(0.0, f64::max);
    let r_max = checks.iter().map(|c| c.measured).fold(0.0, f64::max);
    eprintln!(
        "over {n} draws: RMS ratio measured {rms_m:.4}, predicted {rms_e:.4}; measured² − \
         expected² {dm:+.4} ± {d_se:.4}; mean q {q:.3}, largest {q_max:.2}; largest ratio {r_max:.3}"
    );
    assert!(rms_m <= 1.15, "RMS ratio {rms_m:.3}");
    assert!(
        dm.abs() <= 3.0 * d_se,
        "measured² − expected² = {dm:.4} ± {d_se:.4}"
    );
    let q_tol = 3.0 * (2.0 / nf).sqrt();
    assert!((q - 1.0).abs() <= q_tol, "mean q {q:.3} (±{q_tol:.3})");
    assert!(
        q_max <= cross_q_bound(1e-3 / nf),
        "largest q {q_max:.2} > {:.2}",
        cross_q_bound(1e-3 / nf)
    );
}

/// The 7-term model reaches what its σ says it can, over 40 draws
/// ([`cross_coupling_floor_over`]).
#[test]
fn msa_cross_coupling_floor_is_what_its_sigma_predicts() {
    cross_coupling_floor_over(40);
}

#[test]
#[ignore = "400 draws"]
fn msa_cross_coupling_floor_sweep() {
    cross_coupling_floor_over(400);
}
