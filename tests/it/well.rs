//! Issue 4's acceptance: Brooks MSA and short-collar on simulated wells.

use crate::util::{Score, angle_diff, group, run};
use magfix::Method;
use magfix::simulate::{
    Disturbance, ErrorSpec, HardIronSpec, OutlierKind, WellSpec, simulate_well,
};

fn well_300() -> WellSpec {
    WellSpec {
        stations: 300,
        md_step_m: 10.0,
        start_inc_deg: 5.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        start_azi_deg: 20.0,
        turn_deg_per_30m: 0.5,
        disturbance: Some(Disturbance {
            start: 0,
            count: 4,
            ned_nt: [900.0, 300.0, -1200.0],
        }),
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Random {
                radial_max_nt: 100.0,
                axial_min_nt: 400.0,
                axial_max_nt: 1200.0,
            },
            soft_iron_scale: [1.0, 1.0],
            soft_iron_cross: 0.0,
            noise_nt: 30.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        ..WellSpec::default()
    }
}

#[test]
fn msa_reaches_the_noise_floor_and_flags_casing_stations() {
    let spec = well_300();
    let sim = simulate_well(&spec, 4).unwrap();
    let (recs, truth) = group(&sim, 0);
    let out = run(&recs, Method::Msa, Some(spec.reference));
    let mut s = Score::default();
    s.add(&out, &truth);
    let raw: f64 = {
        let mut acc = Score::default();
        acc.add(&run(&recs, Method::None, Some(spec.reference)), &truth);
        acc.ratio()
    };
    eprintln!(
        "MSA {:.3}× floor ({:.4}°), raw {:.1}×",
        s.ratio(),
        s.floor(),
        raw
    );
    // 1.15×: three biases from 296 stations cost ≈ √(3/296) ≈ 10 % of the
    // noise at most; the bound.
    assert!(s.ratio() <= 1.15, "MSA {:.3}× the floor", s.ratio());
    assert!(
        raw > 3.0,
        "the test must have interference to remove ({raw:.2}×)"
    );
    for (row, t) in out.rows.iter().zip(&truth) {
        let disturbed = t.kind == OutlierKind::Disturbed;
        assert_eq!(row.qc.notes.station_excluded, disturbed, "row {:?}", t);
    }
    let msa = out.summary.msa.as_ref().unwrap();
    let bz = msa
        .estimates
        .iter()
        .find(|e| e.name == magfix::MsaTerm::Bz)
        .unwrap();
    let truth_bz = sim.params.groups[0].hard_iron_nt[2];
    let (v, sd) = (bz.value.unwrap(), bz.sigma.unwrap());
    assert!(
        (v - truth_bz).abs() <= 4.0 * sd,
        "bz {v} ± {sd} vs {truth_bz}"
    );
}

#[test]
fn auto_on_a_well_runs_msa() {
    let spec = well_300();
    let sim = simulate_well(&spec, 8).unwrap();
    let (recs, truth) = group(&sim, 0);
    let out = run(&recs, Method::Auto, Some(spec.reference));
    assert!(out.summary.msa.is_some());
    let mut s = Score::default();
    s.add(&out, &truth);
    assert!(s.ratio() <= 1.15, "auto {:.3}×", s.ratio());
}

#[test]
fn short_collar_corrects_where_allowed_and_refuses_where_forbidden() {
    let spec = WellSpec {
        stations: 120,
        start_inc_deg: 30.0,
        build_deg_per_30m: 0.5,
        start_azi_deg: 0.0,
        turn_deg_per_30m: 9.0,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([0.0, 0.0, 800.0]),
            soft_iron_scale: [1.0, 1.0],
            soft_iron_cross: 0.0,
            noise_nt: 10.0,
            ..WellSpec::default().errors
        },
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 2).unwrap();
    let (recs, truth) = group(&sim, 0);
    let out = run(&recs, Method::ShortCollar, Some(spec.reference));
    let (mut n_ok, mut n_forbidden) = (0, 0);
    for (row, t) in out.rows.iter().zip(&truth) {
        let a = t.attitude.azi_deg.rem_euclid(360.0);
        let raw_err = angle_diff(row.azi_raw_deg.unwrap(), t.attitude.azi_deg).abs();
        if row.qc.notes.short_collar_forbidden {
            n_forbidden += 1;
            assert_eq!(
                row.azi_deg, row.azi_raw_deg,
                "forbidden rows stay uncorrected"
            );
        } else {
            // Where allowed, the 800 nT bias is removed down to the noise: the
            // corrected error equals the noise floor's plus the bz estimate's
            // error, σ_bz ≈ σ_n / c ≤ 20 nT (σ_n = 10 nT, conditioning c ≥ 0.5
            // outside the forbidden bands), which moves the azimuth by
            // σ_bz·sinI·|sinA|/Bh rad; 4σ of that is the tolerance.
            let floor = angle_diff(t.azi_noise_only_deg.unwrap(), t.attitude.azi_deg);
            let (si, sa) = (
                t.attitude.inc_deg.to_radians().sin(),
                a.to_radians().sin().abs(),
            );
            let tol = (4.0 * 20.0 * si * sa / spec.reference.bh_nt()).to_degrees() + 1e-3;
            let err = angle_diff(row.azi_deg.unwrap(), t.attitude.azi_deg);
            n_ok += 1;
            assert!(
                (err - floor).abs() <= tol,
                "azi {a:.1}: error {err:.4}° vs floor {floor:.4}° (tol {tol:.4}°, raw {raw_err:.3}°)"
            );
        }
    }
    assert!(
        n_ok > 30 && n_forbidden > 5,
        "ok {n_ok}, forbidden {n_forbidden}"
    );
}

/// With x–y soft iron on a well, Brooks MSA with biases alone
/// stays several times above the floor and the misfit hides casing stations;
/// the default picks the model with scales and cross-coupling.
#[test]
fn auto_models_soft_iron_on_a_well() {
    let spec = WellSpec {
        disturbance: Some(Disturbance {
            start: 40,
            count: 3,
            ned_nt: [600.0, 0.0, 900.0],
        }),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 11).unwrap();
    let (recs, truth) = group(&sim, 0);
    let mut biases = Score::default();
    biases.add(&run(&recs, Method::Msa, Some(spec.reference)), &truth);
    let out = run(&recs, Method::Auto, Some(spec.reference));
    let mut auto = Score::default();
    auto.add(&out, &truth);
    eprintln!(
        "biases-only {:.2}×, auto {:.3}×",
        biases.ratio(),
        auto.ratio()
    );
    assert!(
        biases.ratio() > 2.0,
        "the soft iron must matter here ({:.2}×)",
        biases.ratio()
    );
    // Seven terms from 147 stations: ≈ √(7/147) ≈ 22 % in quadrature at most
    // on the worst station, far less in RMS; the bound.
    assert!(auto.ratio() <= 1.15, "auto {:.3}×", auto.ratio());
    for (row, t) in out.rows.iter().zip(&truth) {
        assert_eq!(
            row.qc.notes.station_excluded,
            t.kind == OutlierKind::Disturbed
        );
    }
}
