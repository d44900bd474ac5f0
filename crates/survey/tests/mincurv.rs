//! Minimum curvature against closed forms, the input errors, interpolation
//! and property tests (subdivision, rotation).

use std::f64::consts::PI;

use magfix_survey::{
    LengthUnit, Station, StationField, SurveyError, TieOn, Trajectory, minimum_curvature,
    ratio_factor,
};
use proptest::prelude::*;

fn mc(stations: &[Station]) -> Trajectory {
    minimum_curvature(stations, &TieOn::default(), LengthUnit::Metre).unwrap()
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b} (diff {:e})",
        (a - b).abs()
    );
}

#[test]
fn straight_inclined_hole_is_a_line() {
    for (inc, azi) in [
        (0.0, 0.0),
        (30.0, 45.0),
        (60.0, 200.0),
        (90.0, 300.0),
        (120.0, 10.0),
        (180.0, 0.0),
    ] {
        let s = [
            Station::new(0.0, inc, azi),
            Station::new(700.0, inc, azi),
            Station::new(1000.0, inc, azi),
        ];
        let t = mc(&s);
        let (i, a) = (f64::to_radians(inc), f64::to_radians(azi));
        let p = t.points[2];
        close(p.north, 1000.0 * i.sin() * a.cos(), 1e-9, "north");
        close(p.east, 1000.0 * i.sin() * a.sin(), 1e-9, "east");
        close(p.tvd, 1000.0 * i.cos(), 1e-9, "tvd");
        assert_eq!(p.dogleg_deg, 0.0);
        assert_eq!(p.dls, 0.0);
    }
}

#[test]
fn vertical_hole_tvd_is_md() {
    let s: Vec<Station> = (0..50)
        .map(|k| Station::new(k as f64 * 30.0, 0.0, 0.0))
        .collect();
    let t = mc(&s);
    for p in &t.points {
        assert_eq!(p.tvd, p.md);
        assert_eq!((p.north, p.east), (0.0, 0.0));
    }
}

#[test]
fn horizontal_hole_keeps_its_depth() {
    let s = [
        Station::new(1000.0, 90.0, 30.0),
        Station::new(1500.0, 90.0, 30.0),
        Station::new(2000.0, 90.0, 30.0),
    ];
    let tie = TieOn {
        md: 1000.0,
        tvd: 800.0,
        north: 10.0,
        east: 20.0,
        ..TieOn::default()
    };
    let t = minimum_curvature(&s, &tie, LengthUnit::Metre).unwrap();
    let p = t.points[2];
    close(p.tvd, 800.0, 1e-9, "tvd");
    close(
        p.north,
        10.0 + 1000.0 * 30f64.to_radians().cos(),
        1e-9,
        "north",
    );
    close(
        p.east,
        20.0 + 1000.0 * 30f64.to_radians().sin(),
        1e-9,
        "east",
    );
}

/// A build in one vertical plane from inc1 to inc2 over `len`: radius
/// R = len/β; the chord 2R sin(β/2) points along the mean inclination.
fn build_closed_form(inc1: f64, inc2: f64, len: f64) -> (f64, f64) {
    let beta = (inc2 - inc1).to_radians().abs();
    let chord = if beta == 0.0 {
        len
    } else {
        2.0 * len / beta * (beta / 2.0).sin()
    };
    let mid = (0.5 * (inc1 + inc2)).to_radians();
    (chord * mid.sin(), chord * mid.cos()) // (horizontal, vertical)
}

#[test]
fn builds_and_drops_match_the_circle() {
    for (i1, i2) in [
        (0.0, 90.0),
        (10.0, 50.0),
        (80.0, 20.0),
        (90.0, 179.0),
        (0.0, 179.9999),
        (5.0, 175.0),
    ] {
        let t = mc(&[Station::new(0.0, i1, 135.0), Station::new(300.0, i2, 135.0)]);
        let (h, v) = build_closed_form(i1, i2, 300.0);
        let p = t.points[1];
        close(p.tvd, v, 1e-9, "tvd");
        close(p.north, h * 135f64.to_radians().cos(), 1e-9, "north");
        close(p.east, h * 135f64.to_radians().sin(), 1e-9, "east");
        close(p.dogleg_deg, (i2 - i1).abs(), 1e-9, "dogleg");
        close(p.dls, (i2 - i1).abs() / 300.0 * 30.0, 1e-10, "dls");
        close(p.build_rate, (i2 - i1) / 300.0 * 30.0, 1e-10, "build");
    }
}

#[test]
fn dogleg_of_180_degrees_is_a_half_circle() {
    // Vertical down to vertical up over L: a half circle of radius L/π in
    // the vertical plane of the second azimuth, back at the starting depth.
    let len = 100.0;
    let t = mc(&[Station::new(0.0, 0.0, 60.0), Station::new(len, 180.0, 60.0)]);
    let p = t.points[1];
    close(p.dogleg_deg, 180.0, 1e-12, "dogleg");
    close(p.dls, 180.0 / len * 30.0, 1e-12, "dls");
    close(p.tvd, 0.0, 1e-12, "tvd");
    let d = 2.0 * len / PI;
    close(p.north, d * 60f64.to_radians().cos(), 1e-12, "north");
    close(p.east, d * 60f64.to_radians().sin(), 1e-12, "east");
    assert!(
        t.points
            .iter()
            .all(|p| p.north.is_finite() && p.east.is_finite() && p.tvd.is_finite())
    );
    // The half circle's midpoint is horizontal, at the azimuth, L/π out and down.
    let m = t.interpolate(len / 2.0).unwrap();
    close(m.inc_deg, 90.0, 1e-9, "mid inc");
    close(m.azi_deg, 60.0, 1e-9, "mid azi");
    close(m.tvd, len / PI, 1e-12, "mid tvd");
    close(m.north.hypot(m.east), len / PI, 1e-12, "mid horizontal");
}

#[test]
fn horizontal_u_turn_of_180_degrees_bends_down_as_documented() {
    // North to south, both horizontal: no plane is defined; the arc bends
    // straight down (documented in `minimum_curvature`'s module).
    let len = 50.0;
    let t = mc(&[Station::new(0.0, 90.0, 0.0), Station::new(len, 90.0, 180.0)]);
    let p = t.points[1];
    close(p.dogleg_deg, 180.0, 1e-12, "dogleg");
    close(p.tvd, 2.0 * len / PI, 1e-12, "tvd");
    close(p.north, 0.0, 1e-12, "north");
    close(p.east, 0.0, 1e-12, "east");
}

#[test]
fn azimuth_wraps_through_north() {
    // Horizontal turn 359° → 1°: a 2° dogleg (not 358°), turn rate +2°/L·30.
    let len = 60.0;
    let t = mc(&[Station::new(0.0, 90.0, 359.0), Station::new(len, 90.0, 1.0)]);
    let p = t.points[1];
    close(p.dogleg_deg, 2.0, 1e-10, "dogleg");
    close(p.turn_rate, 2.0 / len * 30.0, 1e-10, "turn");
    let beta = 2f64.to_radians();
    close(
        p.north,
        2.0 * len / beta * (beta / 2.0).sin(),
        1e-9,
        "north",
    );
    close(p.east, 0.0, 1e-9, "east");
    close(p.tvd, 0.0, 1e-12, "tvd");
    assert_eq!(p.azi_deg, 1.0);
    // Azimuths given outside [0, 360) are wrapped.
    let w = mc(&[
        Station::new(0.0, 90.0, -1.0),
        Station::new(len, 90.0, 361.0),
    ]);
    assert_eq!(w.points[0].azi_deg, 359.0);
    close(w.points[1].azi_deg, 1.0, 1e-12, "wrapped");
    close(w.points[1].north, p.north, 1e-9, "same turn");
}

#[test]
fn tiny_dogleg_keeps_its_digits() {
    // A 1e-9° build: the dogleg from the arccosine of the dot product would
    // be 0 or ~1e-6°, that of direction vectors ~1e-5 relative off; the
    // half-angle form keeps it to ~1e-15 relative.
    for db in [1e-9, 1e-7, 1e-5, 1e-3] {
        let t = mc(&[
            Station::new(0.0, 40.0, 10.0),
            Station::new(30.0, 40.0 + db, 10.0),
        ]);
        let p = t.points[1];
        let exact = (40.0 + db) - 40.0; // the increment as represented (Sterbenz: exact)
        close(p.dogleg_deg / exact, 1.0, 1e-12, "dogleg relative");
        let (h, v) = build_closed_form(40.0, 40.0 + db, 30.0);
        close(p.tvd, v, 1e-12, "tvd");
        close(p.north.hypot(p.east), h, 1e-12, "horizontal");
    }
    // The ratio factor goes to exactly 1, smoothly.
    assert_eq!(ratio_factor(0.0), Some(1.0));
    for b in [1e-12f64, 1e-8, 9.99e-5, 1.0001e-4, 1e-2] {
        let series = 1.0 + b * b / 12.0 + b.powi(4) / 120.0;
        close(ratio_factor(b).unwrap(), series, 2e-15, "RF");
    }
}

#[test]
fn tie_on_other_than_origin_shifts_everything() {
    let s = [
        Station::new(500.0, 10.0, 20.0),
        Station::new(800.0, 35.0, 80.0),
        Station::new(1200.0, 60.0, 95.0),
    ];
    let base = minimum_curvature(
        &s,
        &TieOn {
            md: 500.0,
            ..TieOn::default()
        },
        LengthUnit::Metre,
    )
    .unwrap();
    let tie = TieOn {
        md: 500.0,
        tvd: 480.0,
        north: -12.5,
        east: 33.0,
        ..TieOn::default()
    };
    let t = minimum_curvature(&s, &tie, LengthUnit::Metre).unwrap();
    for (a, b) in t.points.iter().zip(&base.points) {
        close(a.tvd - b.tvd, 480.0, 1e-9, "tvd");
        close(a.north - b.north, -12.5, 1e-9, "north");
        close(a.east - b.east, 33.0, 1e-9, "east");
        assert_eq!(a.dls, b.dls);
    }
    // A first station deeper than the tie-on: the course from the tie-on
    // (vertical by default, or the attitude given) is an arc.
    let deeper = minimum_curvature(&s, &TieOn::default(), LengthUnit::Metre).unwrap();
    let (h, v) = build_closed_form(0.0, 10.0, 500.0);
    close(deeper.points[0].tvd, v, 1e-9, "tvd from a vertical tie-on");
    close(
        deeper.points[0].north.hypot(deeper.points[0].east),
        h,
        1e-9,
        "h",
    );
    close(
        deeper.points[0].dogleg_deg,
        10.0,
        1e-12,
        "dogleg from the tie-on",
    );
    let tilted = TieOn {
        inc_deg: 10.0,
        azi_deg: 20.0,
        ..TieOn::default()
    };
    let straight = minimum_curvature(&s, &tilted, LengthUnit::Metre).unwrap();
    close(
        straight.points[0].tvd,
        500.0 * 10f64.to_radians().cos(),
        1e-9,
        "straight from a tilted tie-on",
    );
    assert_eq!(
        minimum_curvature(
            &s,
            &TieOn {
                md: 600.0,
                ..TieOn::default()
            },
            LengthUnit::Metre
        ),
        Err(SurveyError::AboveTieOn {
            md: 500.0,
            tie_on_md: 600.0
        })
    );
}

#[test]
fn feet_use_100_ft_for_dls() {
    let s = [Station::new(0.0, 0.0, 0.0), Station::new(100.0, 3.0, 0.0)];
    let ft = minimum_curvature(&s, &TieOn::default(), LengthUnit::Foot).unwrap();
    let m = minimum_curvature(&s, &TieOn::default(), LengthUnit::Metre).unwrap();
    close(ft.points[1].dls, 3.0, 1e-12, "°/100 ft");
    close(m.points[1].dls, 0.9, 1e-12, "°/30 m");
    assert_eq!(ft.points[1].tvd, m.points[1].tvd); // lengths are in the survey's unit
}

#[test]
fn bad_input_is_a_typed_error_naming_the_station() {
    let ok = Station::new(0.0, 0.0, 0.0);
    let run =
        |s: &[Station]| minimum_curvature(s, &TieOn::default(), LengthUnit::Metre).map(|_| ());
    assert_eq!(run(&[]), Err(SurveyError::Empty));
    assert_eq!(
        run(&[
            ok,
            Station::new(10.0, 0.0, 0.0),
            Station::new(10.0, 1.0, 0.0)
        ]),
        Err(SurveyError::DuplicateMd { index: 2, md: 10.0 })
    );
    assert_eq!(
        run(&[
            ok,
            Station::new(10.0, 0.0, 0.0),
            Station::new(9.0, 1.0, 0.0)
        ]),
        Err(SurveyError::MdNotIncreasing {
            index: 2,
            md: 9.0,
            previous: 10.0
        })
    );
    assert_eq!(
        run(&[ok, Station::new(10.0, -0.1, 0.0)]),
        Err(SurveyError::InclinationOutOfRange {
            index: 1,
            inc_deg: -0.1
        })
    );
    assert_eq!(
        run(&[ok, Station::new(10.0, 180.5, 0.0)]),
        Err(SurveyError::InclinationOutOfRange {
            index: 1,
            inc_deg: 180.5
        })
    );
    assert_eq!(
        run(&[ok, Station::new(f64::NAN, 1.0, 0.0)]),
        Err(SurveyError::NotFinite {
            index: 1,
            field: StationField::Md
        })
    );
    assert_eq!(
        run(&[ok, Station::new(10.0, f64::INFINITY, 0.0)]),
        Err(SurveyError::NotFinite {
            index: 1,
            field: StationField::Inclination
        })
    );
    assert_eq!(
        run(&[ok, Station::new(10.0, 1.0, f64::NEG_INFINITY)]),
        Err(SurveyError::NotFinite {
            index: 1,
            field: StationField::Azimuth
        })
    );
    let bad_tie = TieOn {
        north: f64::NAN,
        ..TieOn::default()
    };
    assert_eq!(
        minimum_curvature(&[ok], &bad_tie, LengthUnit::Metre).map(|_| ()),
        Err(SurveyError::TieOnNotFinite {
            field: StationField::North
        })
    );
}

#[test]
fn interpolation_at_stations_and_out_of_range() {
    let t = mc(&[
        Station::new(100.0, 0.0, 0.0),
        Station::new(400.0, 30.0, 70.0),
        Station::new(900.0, 70.0, 110.0),
    ]);
    assert_eq!(t.interpolate(400.0).unwrap(), t.points[1]);
    assert_eq!(t.interpolate(100.0).unwrap(), t.points[0]);
    assert_eq!(t.interpolate(900.0).unwrap(), t.points[2]);
    for md in [99.9, 900.1, f64::NAN] {
        assert!(matches!(
            t.interpolate(md),
            Err(SurveyError::MdOutOfRange { .. })
        ));
    }
    // The inclination along a pure build (constant azimuth) is linear in md.
    let b = mc(&[
        Station::new(0.0, 10.0, 50.0),
        Station::new(200.0, 70.0, 50.0),
    ]);
    for k in 1..10 {
        let md = 20.0 * k as f64;
        let p = b.interpolate(md).unwrap();
        close(p.inc_deg, 10.0 + 60.0 * md / 200.0, 1e-9, "inc");
        close(p.azi_deg, 50.0, 1e-9, "azi");
        let (h, v) = build_closed_form(10.0, p.inc_deg, md);
        close(p.tvd, v, 1e-9, "tvd");
        close(p.north.hypot(p.east), h, 1e-9, "horizontal");
    }
}

fn arc_end(t: &Trajectory) -> [f64; 3] {
    let p = t.points.last().unwrap();
    [p.north, p.east, p.tvd]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Splitting a course at points interpolated on its arc and surveying
    /// again gives the same positions: the arc is the arc.
    #[test]
    fn position_is_independent_of_subdivision_along_the_arc(
        i1 in 0.0..180.0f64, a1 in 0.0..360.0f64, i2 in 0.0..180.0f64, a2 in 0.0..360.0f64,
        len in 1.0..2000.0f64, k in 1usize..12,
    ) {
        let coarse = mc(&[Station::new(0.0, i1, a1), Station::new(len, i2, a2)]);
        prop_assume!(coarse.points[1].dogleg_deg < 179.0);
        let mut fine = vec![Station::new(0.0, i1, a1)];
        for j in 1..k {
            let p = coarse.interpolate(len * j as f64 / k as f64).unwrap();
            fine.push(Station::new(p.md, p.inc_deg, p.azi_deg));
        }
        fine.push(Station::new(len, i2, a2));
        let f = mc(&fine);
        let (e1, e2) = (arc_end(&coarse), arc_end(&f));
        for c in 0..3 {
            prop_assert!((e1[c] - e2[c]).abs() < 1e-9 * len, "{:?} vs {:?}", e1, e2);
        }
        // Doglegs add up along one arc.
        let sum: f64 = f.points.iter().skip(1).map(|p| p.dogleg_deg).sum();
        prop_assert!((sum - coarse.points[1].dogleg_deg).abs() < 1e-7);
    }

    /// Turning every azimuth by δ turns the plan view by δ and keeps TVD
    /// and doglegs.
    #[test]
    fn rotating_azimuths_rotates_the_plan(
        stations in prop::collection::vec((1.0..300.0f64, 0.0..180.0f64, 0.0..360.0f64), 2..20),
        delta in -720.0..720.0f64,
    ) {
        let mut md = 0.0;
        let s: Vec<Station> = stations.iter().map(|&(d, i, a)| { md += d; Station::new(md, i, a) }).collect();
        let r: Vec<Station> = s.iter().map(|x| Station::new(x.md, x.inc_deg, x.azi_deg + delta)).collect();
        let (t, u) = (mc(&s), mc(&r));
        let (sd, cd) = delta.to_radians().sin_cos();
        for (p, q) in t.points.iter().zip(&u.points) {
            if p.dogleg_deg > 179.0 { return Ok(()); } // no plane defined: not a rotation-invariant case
            let tol = 1e-9 * md;
            prop_assert!((q.tvd - p.tvd).abs() < tol);
            prop_assert!((q.north - (p.north * cd - p.east * sd)).abs() < tol);
            prop_assert!((q.east - (p.north * sd + p.east * cd)).abs() < tol);
            prop_assert!((q.dogleg_deg - p.dogleg_deg).abs() < 1e-8);
        }
    }

    /// A course is never longer than its md and never shorter than the
    /// half circle's chord (2/π of it).
    #[test]
    fn chord_is_between_the_half_circle_and_the_course(
        i1 in 0.0..=180.0f64, a1 in 0.0..360.0f64, i2 in 0.0..=180.0f64, a2 in 0.0..360.0f64, len in 0.01..5000.0f64,
    ) {
        let t = mc(&[Station::new(0.0, i1, a1), Station::new(len, i2, a2)]);
        let e = arc_end(&t);
        let chord = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        prop_assert!(chord <= len * (1.0 + 1e-12));
        prop_assert!(chord >= len * 2.0 / PI * (1.0 - 1e-12));
        let beta = t.points[1].dogleg_deg.to_radians();
        let want = if beta == 0.0 { len } else { 2.0 * len / beta * (beta / 2.0).sin() };
        prop_assert!((chord - want).abs() < 1e-10 * len);
    }
}
