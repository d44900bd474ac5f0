//! Tests of the simulator: the forward model, interference and noise,
//! outliers, earth-frame fields and the limits of a spec.

use super::*;
use magfix_core::{
    Interference, Matrix3, Reference, TrueAttitude, Vector3, attitude, forward, wrap_deg,
};

fn clean_rotation() -> RotationSpec {
    RotationSpec {
        azimuths_deg: vec![30.0, 200.0],
        samples_per_station: 2,
        errors: ErrorSpec::none(),
        ..RotationSpec::default()
    }
}

#[test]
fn earth_to_tool_is_a_rotation() {
    for (i, a, t) in [
        (0.0, 0.0, 0.0),
        (60.0, 79.0, 30.0),
        (90.0, 200.0, 300.0),
        (135.0, 10.0, 95.0),
    ] {
        let att = TrueAttitude {
            inc_deg: i,
            azi_deg: a,
            gtf_deg: t,
        };
        let r = earth_to_tool(&att);
        // Orthonormal with determinant +1, to rounding (entries are O(1)).
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        // Gravity (down) maps to the forward model's G.
        let g = forward(&att, &Reference::new(1.0, 0.0).unwrap(), 1.0).g;
        assert!((r * Vector3::z() - g).norm() < 1e-12);
    }
}

#[test]
fn without_errors_the_readings_are_the_forward_model() {
    let sim = simulate_rotation(&clean_rotation(), 1).unwrap();
    assert_eq!(sim.rows.len(), 2 * 72 * 2);
    for (r, t) in sim.rows.iter().zip(&sim.truth) {
        let a = attitude(&r.reading.g, &r.reading.b).unwrap();
        // Forward then inverse in f64: agreement to ~1e-12°; 1e-9 leaves room.
        assert!((a.inc_deg - t.attitude.inc_deg).abs() < 1e-9);
        assert!((a.azi_deg.unwrap() - t.attitude.azi_deg).abs() < 1e-9);
        let dt = (a.gtf_deg - t.attitude.gtf_deg + 180.0).rem_euclid(360.0) - 180.0;
        assert!(dt.abs() < 1e-9);
        assert_eq!(t.kind, OutlierKind::None);
        assert_eq!(
            t.azi_noise_only_deg
                .map(|x| (x - t.attitude.azi_deg).abs() < 1e-9),
            Some(true)
        );
    }
}

#[test]
fn interference_is_the_core_model_and_noise_has_the_given_sigma() {
    let spec = RotationSpec {
        azimuths_deg: vec![30.0, 120.0, 210.0, 300.0],
        samples_per_station: 10,
        errors: ErrorSpec {
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        ..RotationSpec::default()
    };
    let sim = simulate_rotation(&spec, 5).unwrap();
    let (mut sb, mut sg, mut n) = (0.0, 0.0, 0.0);
    for (r, t) in sim.rows.iter().zip(&sim.truth) {
        let ideal = forward(&t.attitude, &spec.reference, 1.0);
        let i = sim.params.groups[r.group].interference();
        let db = r.reading.b - i.apply(&ideal.b);
        let dg = r.reading.g - ideal.g;
        sb += db.norm_squared();
        sg += dg.norm_squared();
        n += 3.0;
    }
    // Sample σ of 3·2880 normal draws: relative standard error
    // 1/√(2·8640) = 0.8 %; 5 % is more than 6 standard errors.
    let (sigma_b, sigma_g) = ((sb / n).sqrt(), (sg / n).sqrt());
    assert!((sigma_b / 25.0 - 1.0).abs() < 0.05, "σ_B = {sigma_b}");
    assert!((sigma_g / 0.0005 - 1.0).abs() < 0.05, "σ_G = {sigma_g}");
}

#[test]
fn outliers_are_counted_bounded_and_do_not_move_the_other_samples() {
    let base = RotationSpec {
        azimuths_deg: vec![45.0, 135.0],
        ..RotationSpec::default()
    };
    let sim = simulate_rotation(&base, 9).unwrap();
    let n = sim.rows.len();
    let drawn = (0.006 * n as f64).round() as usize;
    let overwritten = sim.truth.iter().filter(|t| t.was_spike).count();
    assert_eq!(sim.params.n_spikes + overwritten, drawn);
    assert_eq!(sim.params.n_burst_samples, 6);
    for t in &sim.truth {
        let m = Vector3::from(t.offset_nt).norm();
        match t.kind {
            // Magnitudes drawn in [min, max]; 1e-9 for the unit vector's rounding.
            OutlierKind::Spike => assert!((800.0 - 1e-9..=4000.0 + 1e-9).contains(&m), "{m}"),
            OutlierKind::Burst => assert!((500.0 - 1e-9..=2500.0 + 1e-9).contains(&m), "{m}"),
            _ => assert_eq!(m, 0.0),
        }
    }
    // The burst is 6 consecutive samples of one group with one offset.
    let idx: Vec<usize> = (0..n)
        .filter(|&i| sim.truth[i].kind == OutlierKind::Burst)
        .collect();
    assert_eq!(idx.last().map(|l| l - idx[0]), Some(5));
    assert!(
        idx.iter()
            .all(|&i| sim.rows[i].group == sim.rows[idx[0]].group)
    );
    // Separate random streams: without outliers, every other sample is
    // bit-identical.
    let quiet = RotationSpec {
        errors: ErrorSpec {
            spike_fraction: 0.0,
            bursts: 0,
            ..base.errors
        },
        ..base.clone()
    };
    let q = simulate_rotation(&quiet, 9).unwrap();
    for i in 0..n {
        if sim.truth[i].kind == OutlierKind::None {
            assert_eq!(sim.rows[i], q.rows[i]);
        } else {
            let d = sim.rows[i].reading.b - q.rows[i].reading.b;
            assert!((d - Vector3::from(sim.truth[i].offset_nt)).norm() < 1e-6);
        }
    }
}

#[test]
fn earth_frame_disturbance_follows_the_attitude() {
    let d = Disturbance {
        start: 3,
        count: 2,
        ned_nt: [600.0, 0.0, 900.0],
    };
    let spec = WellSpec {
        stations: 10,
        disturbance: Some(d),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 4).unwrap();
    let calm = simulate_well(
        &WellSpec {
            disturbance: None,
            ..spec.clone()
        },
        4,
    )
    .unwrap();
    for i in 0..10 {
        let t = &sim.truth[i];
        let diff = sim.rows[i].reading.b - calm.rows[i].reading.b;
        if (3..5).contains(&i) {
            assert_eq!(t.kind, OutlierKind::Disturbed);
            // S·R·d on the tool axes (S near identity rescales x, y by 1 %).
            let s = sim.params.groups[0].interference().soft_iron;
            let want = s * earth_to_tool(&t.attitude) * Vector3::from(d.ned_nt);
            assert!((diff - want).norm() < 1e-6, "{diff} vs {want}");
            // The recorded offset is R·d, a rotation of d: |d| = 1081.665 nT
            // whatever the attitude (1e-3: the printed digits).
            assert!((Vector3::from(t.offset_nt).norm() - 1081.665).abs() < 1e-3);
        } else {
            assert_eq!(diff, Vector3::zeros());
        }
    }
    // The path: md, build and hold, turn.
    assert_eq!(sim.rows[9].md, Some(570.0));
    assert!((sim.truth[9].attitude.inc_deg - (2.0 + 1.5 * 9.0)).abs() < 1e-12);
    let long = simulate_well(
        &WellSpec {
            stations: 100,
            ..WellSpec::default()
        },
        1,
    )
    .unwrap();
    assert_eq!(long.truth[99].attitude.inc_deg, 70.0);
    assert!((long.truth[99].attitude.azi_deg - (40.0 + 0.5 * 99.0)).abs() < 1e-9);
}

/// A rotation test's earth-frame field is the Earth's field moved by a
/// fixed vector: without interference and noise every reading is the
/// forward model in the field `B_ned + d` (a closed form independent of
/// `earth_to_tool`), so the readings' azimuth is the bearing measured
/// from that field's horizontal direction, the Bx–By circle stays
/// centred, and every row is marked disturbed.
#[test]
fn rotation_earth_field_is_a_moved_earth_field() {
    let casing = EarthField {
        nt: [1500.0, 0.0, 0.0],
        frame: EarthFrame::Bearing,
    };
    let spec = RotationSpec {
        inc_deg: 70.0,
        azimuths_deg: vec![30.0, 120.0, 210.0, 300.0],
        samples_per_station: 1,
        errors: ErrorSpec::none(),
        earth_field: Some(casing),
        ..RotationSpec::default()
    };
    let sim = simulate_rotation(&spec, 3).unwrap();
    assert_eq!(sim.params.n_disturbed, sim.rows.len());
    let r = spec.reference;
    for (g, &azi) in spec.azimuths_deg.iter().enumerate() {
        let a = azi.to_radians();
        // The moved field: north, east, down.
        let (n, e, d) = (r.bh_nt() + 1500.0 * a.cos(), 1500.0 * a.sin(), r.bv_nt());
        let moved = Reference::new(
            (n * n + e * e + d * d).sqrt(),
            d.atan2(n.hypot(e)).to_degrees(),
        )
        .unwrap();
        let shift = e.atan2(n).to_degrees();
        let (mut sx, mut sy, mut k) = (0.0, 0.0, 0);
        for (row, t) in sim
            .rows
            .iter()
            .zip(&sim.truth)
            .filter(|(row, _)| row.group == g)
        {
            assert_eq!(t.kind, OutlierKind::Disturbed);
            let att = TrueAttitude {
                azi_deg: wrap_deg(azi - shift),
                ..t.attitude
            };
            let want = forward(&att, &moved, 1.0).b;
            assert!(
                (row.reading.b - want).norm() < 1e-6,
                "{} vs {want}",
                row.reading.b
            );
            let got = attitude(&row.reading.g, &row.reading.b)
                .unwrap()
                .azi_deg
                .unwrap();
            assert!((got - wrap_deg(azi - shift)).abs() < 1e-9);
            // The truth keeps the undisturbed bearing.
            assert_eq!(t.attitude.azi_deg, azi);
            sx += row.reading.b.x;
            sy += row.reading.b.y;
            k += 1;
        }
        assert!(sx.abs() / (k as f64) < 1e-6 && sy.abs() / (k as f64) < 1e-6);
    }
    // Out of range: refused, named.
    let bad = RotationSpec {
        earth_field: Some(EarthField {
            nt: [0.0, f64::NAN, 0.0],
            frame: EarthFrame::Ned,
        }),
        ..spec.clone()
    };
    assert!(
        matches!(simulate_rotation(&bad, 1), Err(SimError::Invalid(m)) if m.contains("earth-frame"))
    );
}

/// `--bursts 1000000000` ran unbounded, `--toolface-step-deg 0.001`
/// reached 5.5 GB and `well --stations 50000000` 4.5 GB: such specs are
/// refused with a typed error before anything is allocated.
#[test]
fn oversized_specs_are_refused_before_allocating() {
    // Never print an accepted (large) simulation.
    let refused = |r: Result<Simulation, SimError>| match r {
        Ok(sim) => panic!("accepted: {} rows", sim.rows.len()),
        Err(e) => e,
    };
    let r = RotationSpec {
        samples_per_station: 10,
        ..clean_rotation()
    };
    let e = refused(simulate_rotation(
        &RotationSpec {
            toolface_step_deg: 0.001,
            ..r.clone()
        },
        1,
    ));
    // 360 000 stations × 10 samples × 2 groups.
    assert_eq!(
        e,
        SimError::TooManyRows {
            requested: 360_000 * 10 * 2,
            max: MAX_ROWS
        }
    );
    // Just over the limit: 2 × 100 001 stations of 10 samples.
    let e = refused(simulate_rotation(
        &RotationSpec {
            toolface_step_deg: 360.0 / 100_001.0,
            ..r.clone()
        },
        1,
    ));
    assert!(
        matches!(
            e,
            SimError::TooManyRows {
                requested: 2_000_020,
                ..
            }
        ),
        "{e:?}"
    );
    for step in [1e-300, f64::MIN_POSITIVE] {
        let e = refused(simulate_rotation(
            &RotationSpec {
                toolface_step_deg: step,
                ..r.clone()
            },
            1,
        ));
        assert!(matches!(e, SimError::TooManyRows { .. }), "{e:?}");
    }
    let w = WellSpec {
        stations: 50_000_000,
        ..WellSpec::default()
    };
    assert_eq!(
        refused(simulate_well(&w, 1)),
        SimError::TooManyRows {
            requested: 50_000_000,
            max: MAX_ROWS
        }
    );
    // Bursts: at most the rows, checked before the burst loop runs.
    let rows = 72 * 10 * 2;
    for (bursts, burst_len) in [(1_000_000_000, 6), (rows / 6 + 1, 6), (1, rows + 1)] {
        let errors = ErrorSpec {
            bursts,
            burst_len,
            ..ErrorSpec::none()
        };
        let e = refused(simulate_rotation(
            &RotationSpec {
                errors,
                ..r.clone()
            },
            1,
        ));
        assert_eq!(
            e,
            SimError::TooManyBursts {
                bursts,
                burst_len,
                rows
            }
        );
    }
    // Exactly at the limit of bursts × length: accepted (each burst fits
    // a group of 720 rows).
    let errors = ErrorSpec {
        bursts: rows / 6,
        burst_len: 6,
        ..ErrorSpec::none()
    };
    let sim = simulate_rotation(
        &RotationSpec {
            errors,
            ..r.clone()
        },
        1,
    )
    .unwrap();
    assert_eq!(sim.rows.len(), rows);
}

/// Many azimuths: the rows are counted before anything else, and a
/// repeated azimuth is found in linear time (the check was quadratic in
/// the number of azimuths, so a long list hung before the row limit).
#[test]
fn long_azimuth_lists_are_checked_in_linear_time() {
    let n = 2_500_000;
    let azimuths_deg: Vec<f64> = (0..n).map(|i| i as f64 * (360.0 / n as f64)).collect();
    let spec = RotationSpec {
        azimuths_deg,
        toolface_step_deg: 360.0,
        samples_per_station: 1,
        ..clean_rotation()
    };
    match simulate_rotation(&spec, 1) {
        Err(SimError::TooManyRows { requested, .. }) => assert_eq!(requested, n as u128),
        other => panic!("{:?}", other.map(|s| s.rows.len())),
    }
    let mut spec = RotationSpec {
        azimuths_deg: spec.azimuths_deg[..200_000].to_vec(),
        ..spec
    };
    spec.azimuths_deg.push(spec.azimuths_deg[123]);
    match simulate_rotation(&spec, 1) {
        Err(SimError::Invalid(m)) => assert!(m.contains("given twice"), "{m}"),
        other => panic!("{:?}", other.map(|s| s.rows.len())),
    }
}

/// The library holds the same ranges as the command line: every float
/// parameter outside its range (or NaN) is refused.
#[test]
fn out_of_range_parameters_are_refused() {
    let r = clean_rotation();
    let rot = |f: &dyn Fn(&mut RotationSpec)| {
        let mut s = r.clone();
        f(&mut s);
        simulate_rotation(&s, 1)
    };
    type Edit<T> = Box<dyn Fn(&mut T)>;
    let cases: Vec<(&str, Edit<RotationSpec>)> = vec![
        // (A dip beyond ±90° cannot be built: `Reference::new` refuses it.)
        (
            "field",
            Box::new(|s| s.reference = Reference::new(1e23, 65.0).unwrap()),
        ),
        (
            "field",
            Box::new(|s| s.reference = Reference::new(1e-320, 65.0).unwrap()),
        ),
        ("toolface start", Box::new(|s| s.toolface_start_deg = 1e300)),
        ("azimuths", Box::new(|s| s.azimuths_deg = vec![360.0])),
        ("azimuths", Box::new(|s| s.azimuths_deg = vec![f64::NAN])),
        (
            "hard iron",
            Box::new(|s| s.errors.hard_iron = HardIronSpec::Fixed([0.0, 0.0, 1e6])),
        ),
        (
            "soft iron scale",
            Box::new(|s| s.errors.soft_iron_scale = [2.5, 1.0]),
        ),
        ("cross", Box::new(|s| s.errors.soft_iron_cross = 0.6)),
        (
            "magnetometer noise",
            Box::new(|s| s.errors.noise_nt = 1e300),
        ),
        (
            "accelerometer noise",
            Box::new(|s| s.errors.noise_g = f64::NAN),
        ),
        (
            "spike fraction",
            Box::new(|s| s.errors.spike_fraction = -0.1),
        ),
        (
            "spike magnitude",
            Box::new(|s| s.errors.spike_nt = [0.0, 1e300]),
        ),
        (
            "burst magnitude",
            Box::new(|s| s.errors.burst_nt = [5.0, 1.0]),
        ),
    ];
    for (what, f) in &cases {
        match rot(f.as_ref()) {
            Err(SimError::Invalid(m)) => assert!(m.contains(what), "{what}: {m}"),
            other => panic!("{what}: {other:?}"),
        }
    }
    let well = |f: &dyn Fn(&mut WellSpec)| {
        let mut s = WellSpec::default();
        f(&mut s);
        simulate_well(&s, 1)
    };
    let cases: Vec<(&str, Edit<WellSpec>)> = vec![
        ("md start", Box::new(|s| s.md_start_m = -1.0)),
        ("md step", Box::new(|s| s.md_step_m = 1001.0)),
        ("build rate", Box::new(|s| s.build_deg_per_30m = 31.0)),
        ("turn rate", Box::new(|s| s.turn_deg_per_30m = -1e300)),
        ("start azimuth", Box::new(|s| s.start_azi_deg = 360.0)),
        (
            "disturbance vector",
            Box::new(|s| {
                s.disturbance = Some(Disturbance {
                    start: 0,
                    count: 1,
                    ned_nt: [0.0, 0.0, 1e300],
                })
            }),
        ),
    ];
    for (what, f) in &cases {
        match well(f.as_ref()) {
            Err(SimError::Invalid(m)) => assert!(m.contains(what), "{what}: {m}"),
            other => panic!("{what}: {other:?}"),
        }
    }
}

#[test]
fn invalid_specs_are_errors() {
    let bad = |r: Result<Simulation, SimError>, what: &str| match r {
        Err(SimError::Invalid(m)) => assert!(m.contains(what), "{m}"),
        Err(e) => panic!("{what}: {e}"),
        Ok(_) => panic!("accepted a spec with a bad {what}"),
    };
    let r = clean_rotation();
    bad(
        simulate_rotation(
            &RotationSpec {
                inc_deg: 0.0,
                ..r.clone()
            },
            1,
        ),
        "inclination",
    );
    bad(
        simulate_rotation(
            &RotationSpec {
                azimuths_deg: vec![],
                ..r.clone()
            },
            1,
        ),
        "azimuth",
    );
    bad(
        simulate_rotation(
            &RotationSpec {
                azimuths_deg: vec![10.0, 10.0],
                ..r.clone()
            },
            1,
        ),
        "twice",
    );
    bad(
        simulate_rotation(
            &RotationSpec {
                toolface_step_deg: 0.0,
                ..r.clone()
            },
            1,
        ),
        "toolface step",
    );
    bad(
        simulate_rotation(
            &RotationSpec {
                samples_per_station: 0,
                ..r.clone()
            },
            1,
        ),
        "samples",
    );
    let e = ErrorSpec {
        noise_nt: -1.0,
        ..ErrorSpec::none()
    };
    bad(
        simulate_rotation(
            &RotationSpec {
                errors: e,
                ..r.clone()
            },
            1,
        ),
        "noise",
    );
    let e = ErrorSpec {
        soft_iron_scale: [1.0, 0.0],
        ..ErrorSpec::none()
    };
    bad(
        simulate_rotation(
            &RotationSpec {
                errors: e,
                ..r.clone()
            },
            1,
        ),
        "soft iron",
    );
    let e = ErrorSpec {
        spike_nt: [5.0, 1.0],
        ..ErrorSpec::none()
    };
    bad(
        simulate_rotation(
            &RotationSpec {
                errors: e,
                ..r.clone()
            },
            1,
        ),
        "spike magnitude",
    );
    let w = WellSpec::default();
    bad(
        simulate_well(
            &WellSpec {
                runs: 0,
                ..w.clone()
            },
            1,
        ),
        "runs",
    );
    bad(
        simulate_well(
            &WellSpec {
                md_step_m: 0.0,
                ..w.clone()
            },
            1,
        ),
        "md step",
    );
    let d = Disturbance {
        start: 149,
        count: 2,
        ned_nt: [0.0; 3],
    };
    bad(
        simulate_well(
            &WellSpec {
                disturbance: Some(d),
                ..w.clone()
            },
            1,
        ),
        "disturbed",
    );
    // An invalid reference cannot reach the simulator (`Reference`
    // checks its ranges when it is built); a valid one outside the
    // Earth's range is refused by the simulator.
    assert!(Reference::new(-1.0, w.reference.dip_deg()).is_err());
    let rf = Reference::new(FIELD_NT.0 / 2.0, w.reference.dip_deg()).unwrap();
    bad(
        simulate_well(&WellSpec { reference: rf, ..w }, 1),
        "total field",
    );
}

fn station_spec() -> StationSpec {
    StationSpec {
        interference: Interference::new(
            Vector3::new(150.0, -90.0, 700.0),
            Matrix3::new(1.02, 0.01, 0.003, 0.01, 0.98, -0.002, 0.003, -0.002, 1.006),
        ),
        noise_nt: 25.0,
        noise_g: 5e-4,
        samples_per_station: 4,
        disturbances: vec![StationDisturbance {
            station: 7,
            ned_nt: [300.0, -450.0, 200.0],
        }],
        ..StationSpec::new(Reference::new(48_000.0, 62.0).unwrap())
    }
}

#[test]
fn stations_are_the_interference_of_the_clean_twin_plus_the_disturbance() {
    let spec = station_spec();
    let att = build_and_turn(30, 5.0, 85.0, 200.0, 90.0, 4);
    let sim = simulate_stations(&att, &spec, 9).unwrap();
    assert_eq!(sim.meas.len(), 120);
    let s = spec.interference.soft_iron;
    for i in 0..sim.meas.len() {
        let k = sim.station[i];
        assert_eq!(k, i / 4);
        assert_eq!(sim.meas[i].g, sim.clean[i].g);
        // meas = S (B_true + d + b) + n and clean = B_true + n, the same n
        // (1e-8 nT: rounding of 5e4 nT products).
        let d = if k == 7 {
            earth_to_tool(&att[k]) * Vector3::new(300.0, -450.0, 200.0)
        } else {
            Vector3::zeros()
        };
        let n = sim.clean[i].b - forward(&att[k], &spec.reference, 1.0).b;
        let expect = spec.interference.apply(&(sim.clean[i].b - n)) + n + s * d;
        assert!((sim.meas[i].b - expect).norm() < 1e-8, "reading {i}");
    }
}

#[test]
fn station_noise_has_the_given_sigma_and_the_seed_decides_it() {
    let mut spec = station_spec();
    spec.disturbances.clear();
    spec.samples_per_station = 50;
    let att = rotation_attitudes(40.0, 120.0, 72);
    for seed in [1, 2, 3] {
        let sim = simulate_stations(&att, &spec, seed).unwrap();
        let (mut sb, mut sg) = (0.0, 0.0);
        for (i, c) in sim.clean.iter().enumerate() {
            let ideal = forward(&att[sim.station[i]], &spec.reference, 1.0);
            sb += (c.b - ideal.b).norm_squared();
            sg += (c.g - ideal.g).norm_squared();
        }
        let m = 3.0 * sim.clean.len() as f64;
        // 3600 readings × 3 axes: the RMS is within 4 × 1/√(2m) (≈ 2.7 %).
        let tol = 4.0 / (2.0 * m).sqrt();
        assert!(((sb / m).sqrt() / 25.0 - 1.0).abs() < tol, "seed {seed}");
        assert!(((sg / m).sqrt() / 5e-4 - 1.0).abs() < tol, "seed {seed}");
        assert_eq!(sim, simulate_stations(&att, &spec, seed).unwrap());
        assert_ne!(
            sim.meas,
            simulate_stations(&att, &spec, seed + 10).unwrap().meas
        );
    }
}

#[test]
fn build_and_turn_toolface_is_uniform() {
    let path = build_and_turn(4000, 2.0, 70.0, 40.0, 75.0, 5);
    // Mean of a uniform toolface: 180° ± 4 × 360/√(12 n) (≈ 6.6°).
    let mean = path.iter().map(|a| a.gtf_deg).sum::<f64>() / path.len() as f64;
    assert!(
        (mean - 180.0).abs() < 4.0 * 360.0 / (12.0 * 4000f64).sqrt(),
        "{mean}"
    );
    assert_ne!(path, build_and_turn(4000, 2.0, 70.0, 40.0, 75.0, 6));
}

#[test]
fn invalid_station_specs_are_refused() {
    let att = rotation_attitudes(60.0, 30.0, 10);
    let bad = |f: &dyn Fn(&mut StationSpec)| {
        let mut s = station_spec();
        f(&mut s);
        simulate_stations(&att, &s, 1).unwrap_err()
    };
    assert!(matches!(
        bad(&|s| s.samples_per_station = 0),
        SimError::Invalid(_)
    ));
    assert!(matches!(bad(&|s| s.noise_nt = -1.0), SimError::Invalid(_)));
    assert!(matches!(
        bad(&|s| s.noise_nt = f64::NAN),
        SimError::Invalid(_)
    ));
    assert!(matches!(bad(&|s| s.noise_g = 1.0), SimError::Invalid(_)));
    assert!(matches!(
        bad(&|s| s.interference.hard_iron.z = f64::INFINITY),
        SimError::Invalid(_)
    ));
    assert!(matches!(
        bad(&|s| s.interference.soft_iron[(2, 2)] = 3.0),
        SimError::Invalid(_)
    ));
    assert!(matches!(
        bad(&|s| s.interference.soft_iron[(0, 2)] = 0.9),
        SimError::Invalid(_)
    ));
    assert!(matches!(
        bad(&|s| s.disturbances[0].station = 10),
        SimError::Invalid(_)
    ));
    assert!(matches!(
        bad(&|s| s.disturbances.push(s.disturbances[0])),
        SimError::Invalid(_)
    ));
    assert!(matches!(
        bad(&|s| s.disturbances[0].ned_nt[1] = f64::NAN),
        SimError::Invalid(_)
    ));
    assert!(matches!(
        bad(&|s| s.samples_per_station = MAX_ROWS),
        SimError::TooManyRows { .. }
    ));
    // The station at index 7 is out of range for 5 attitudes, and fine for 10.
    assert!(simulate_stations(&att[..5], &station_spec(), 1).is_err());
    assert!(simulate_stations(&att, &station_spec(), 1).is_ok());
}
