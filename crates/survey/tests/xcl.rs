//! The course-length terms XCLA and XCLH (SPE 187249; OWSG MWD+SRGM terms
//! 34–35) on a long first course, against closed forms, against the
//! ISCWSA Rev 5.11 workbook's own XCL values scaled to the course length,
//! and the totals against an independent implementation (welleng).
//!
//! The tangential XCL vector of a course of length L ending at station k is
//! σ L max(|ΔA| sin I, τ L) along the lateral and σ L max(|ΔI|, τ L) along
//! the high side (σ = 0.167, τ = 1°/100 ft), random. A straight course
//! therefore contributes (σ τ L²)² per axis: quadratic in L, so one course
//! of 300 m carries (300/30)⁴ = 10⁴ times the variance of one 30 m course,
//! and 10³ times that of the same 300 m in ten courses. A first station
//! 300 m below a vertical tie-on gets 8.61 m 1σ per horizontal axis from
//! XCL alone, and 8.75 m in total under MWD+SRGM.

use magfix_survey::{
    Environment, ErrorModel, LengthUnit, OWSG_XCL_TORTUOSITY_RAD_PER_M, Station, TermCovariance,
    TieOn, minimum_curvature, propagate_terms,
};

/// The XCL magnitude of every OWSG set-A MWD code (dimensionless).
const SIGMA_XCL: f64 = 0.167;

fn terms(stations: &[Station]) -> (magfix_survey::Uncertainty, Vec<TermCovariance>) {
    let t = minimum_curvature(stations, &TieOn::default(), LengthUnit::Metre).unwrap();
    let model = ErrorModel::builtin("MWD+SRGM").unwrap();
    propagate_terms(&t, &model, &Environment::new(50_000.0, 72.0, -4.0)).unwrap()
}

fn term<'a>(terms: &'a [TermCovariance], code: &str) -> &'a TermCovariance {
    terms.iter().find(|t| t.code == code).unwrap()
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs() + 1e-12,
        "{what}: {got} vs {want}"
    );
}

/// The Rev 5.11 workbook's XCLA east variance at md 1200 of ISCWSA #1
/// (vertical from md 0, 40 courses of 30 m): one course's share.
fn rev511_xcla_per_30m_course() -> f64 {
    let line = include_str!("data/iscwsa1_rev511_covariance.csv")
        .lines()
        .find(|l| l.starts_with("1200,XCLA,"))
        .unwrap();
    let ee: f64 = line.split(',').nth(3).unwrap().parse().unwrap();
    ee / 40.0
}

#[test]
fn xcl_on_a_long_vertical_first_course_is_quadratic_in_its_length() {
    let l = 300.0;
    let (u, terms) = terms(&[Station::new(0.0, 0.0, 0.0), Station::new(l, 0.0, 0.0)]);
    let per_axis = SIGMA_XCL * OWSG_XCL_TORTUOSITY_RAD_PER_M * l * l;
    close(per_axis, 8.6066, 1e-4, "σ τ L²");
    // The workbook's 30 m course, scaled by (300/30)⁴.
    let from_rev511 = rev511_xcla_per_30m_course() * 1e4;
    close(per_axis * per_axis, from_rev511, 1e-6, "Rev 5.11 scaled");
    // Vertical at azimuth 0: the lateral is east, the high side north.
    let xcla = term(&terms, "XCLA").cov[1];
    let xclh = term(&terms, "XCLH").cov[1];
    close(xcla.ee, per_axis * per_axis, 1e-12, "XCLA ee");
    close(xclh.nn, per_axis * per_axis, 1e-12, "XCLH nn");
    for v in [xcla.nn, xcla.vv, xcla.ne, xclh.ee, xclh.vv, xclh.ne] {
        assert!(v.abs() < 1e-9, "{xcla:?} {xclh:?}");
    }
    // The station's total: 8.75 m 1σ horizontally, 97 % of it XCL.
    let total = u.stations[1].cov;
    let one_sigma = u.stations[1].ellipse(1.0).semi_major;
    close(one_sigma, 8.7494, 1e-4, "total 1σ");
    let share = (xcla.ee + xclh.nn) / (total.nn + total.ee);
    assert!(share > 0.96 && share < 0.98, "XCL share {share}");
}

#[test]
fn subdividing_the_course_divides_its_xcl_variance_by_the_cube_of_the_count() {
    let l = 300.0;
    let one = terms(&[Station::new(0.0, 0.0, 0.0), Station::new(l, 0.0, 0.0)]).1;
    let ten: Vec<Station> = (0..=10)
        .map(|k| Station::new(30.0 * k as f64, 0.0, 0.0))
        .collect();
    let ten = terms(&ten).1;
    let a1 = term(&one, "XCLA").cov[1].ee;
    let a10 = term(&ten, "XCLA").cov[10].ee;
    close(a1 / a10, 1000.0, 1e-9, "one course / ten courses");
    // Ten 30 m courses: ten times the workbook's 30 m course.
    close(
        a10,
        10.0 * rev511_xcla_per_30m_course(),
        1e-6,
        "ten courses",
    );
}

#[test]
fn xcl_on_a_long_building_first_course_takes_the_inclination_change() {
    // From a vertical tie-on to 30° in one 300 m course: the inclination
    // change (0.524 rad) exceeds τ L (0.172 rad), so XCLH is σ L ΔI along
    // the high side; the course starts vertical, so its azimuth change is
    // no turn and XCLA is σ τ L² along the lateral.
    let (l, inc, azi) = (300.0, 30.0f64, 45.0f64);
    let (_, terms) = terms(&[Station::new(0.0, 0.0, 0.0), Station::new(l, inc, azi)]);
    let (si, ci) = inc.to_radians().sin_cos();
    let (sa, ca) = azi.to_radians().sin_cos();
    let h = [ci * ca, ci * sa, -si];
    let lat = [-sa, ca, 0.0];
    let xh = SIGMA_XCL * l * inc.to_radians();
    let xa = SIGMA_XCL * OWSG_XCL_TORTUOSITY_RAD_PER_M * l * l;
    close(xh, 26.2323, 1e-4, "σ L ΔI");
    let xclh = term(&terms, "XCLH").cov[1];
    let xcla = term(&terms, "XCLA").cov[1];
    for (got, want, what) in [
        (xclh.nn, xh * xh * h[0] * h[0], "XCLH nn"),
        (xclh.ee, xh * xh * h[1] * h[1], "XCLH ee"),
        (xclh.vv, xh * xh * h[2] * h[2], "XCLH vv"),
        (xclh.ne, xh * xh * h[0] * h[1], "XCLH ne"),
        (xclh.nv, xh * xh * h[0] * h[2], "XCLH nv"),
        (xcla.nn, xa * xa * lat[0] * lat[0], "XCLA nn"),
        (xcla.ee, xa * xa * lat[1] * lat[1], "XCLA ee"),
        (xcla.ne, xa * xa * lat[0] * lat[1], "XCLA ne"),
    ] {
        close(got, want, 1e-12, what);
    }
    assert!(xcla.vv.abs() < 1e-12);
}

#[test]
fn xcl_of_a_turning_course_takes_the_azimuth_change_when_it_exceeds_the_tortuosity() {
    // Horizontal, turning 20° over 100 m: |ΔA| sin I = 0.349 rad > τ L =
    // 0.057 rad; XCLA is σ L |ΔA| along the lateral. Holding the azimuth
    // instead, τ L wins: σ τ L².
    let l = 100.0;
    let base = [
        Station::new(0.0, 0.0, 0.0),
        Station::new(1000.0, 90.0, 80.0),
    ];
    let turn = [base[0], base[1], Station::new(1000.0 + l, 90.0, 100.0)];
    let hold = [base[0], base[1], Station::new(1000.0 + l, 90.0, 80.0)];
    let (_, t_turn) = terms(&turn);
    let (_, t_hold) = terms(&hold);
    let xcla = |t: &[TermCovariance]| {
        let c = &term(t, "XCLA").cov;
        c[2].nn + c[2].ee - (c[1].nn + c[1].ee)
    };
    close(
        xcla(&t_turn),
        (SIGMA_XCL * l * 20f64.to_radians()).powi(2),
        1e-9,
        "turning course",
    );
    close(
        xcla(&t_hold),
        (SIGMA_XCL * OWSG_XCL_TORTUOSITY_RAD_PER_M * l * l).powi(2),
        1e-9,
        "holding course",
    );
}

/// An independent implementation on the same long first courses: welleng
/// 0.30.0 (PyPI), `Survey(md, inc, azi, header, error_model="MWD+SRGM")`
/// with the ISCWSA #1 header (50 000 nT, dip 72°, declination −4°, G
/// 9.80665), the NEV covariance at md 300 printed to 10 digits (a station
/// at md 301 follows, as welleng needs three; the covariance at md 300 does
/// not depend on it).
#[test]
fn long_first_course_totals_match_welleng() {
    let cases: [(&[Station], [f64; 6]); 3] = [
        (
            &[Station::new(0.0, 0.0, 0.0), Station::new(300.0, 0.0, 0.0)],
            [76.55244724, 76.55244724, 0.15123025, 0.0, 0.0, 0.0],
        ),
        (
            &[Station::new(0.0, 0.0, 0.0), Station::new(300.0, 30.0, 45.0)],
            [
                298.6931968,
                298.6482257,
                172.8442011,
                219.476514,
                -211.5131052,
                -211.4947459,
            ],
        ),
        (
            &[
                Station::new(0.0, 0.0, 0.0),
                Station::new(30.0, 0.0, 0.0),
                Station::new(60.0, 0.0, 0.0),
                Station::new(90.0, 0.0, 0.0),
                Station::new(120.0, 0.0, 0.0),
                Station::new(150.0, 0.0, 0.0),
                Station::new(180.0, 0.0, 0.0),
                Station::new(210.0, 0.0, 0.0),
                Station::new(240.0, 0.0, 0.0),
                Station::new(270.0, 0.0, 0.0),
                Station::new(300.0, 0.0, 0.0),
            ],
            [0.3481206129, 0.3481206129, 0.15123025, 0.0, 0.0, 0.0],
        ),
    ];
    for (stations, want) in cases {
        let (u, _) = terms(stations);
        let c = u.stations.last().unwrap().cov;
        for (got, w, name) in [
            (c.nn, want[0], "nn"),
            (c.ee, want[1], "ee"),
            (c.vv, want[2], "vv"),
            (c.ne, want[3], "ne"),
            (c.nv, want[4], "nv"),
            (c.ev, want[5], "ev"),
        ] {
            // 10 printed digits; zeros to rounding.
            assert!(
                (got - w).abs() <= 2e-9 * w.abs() + 1e-9,
                "{} stations, {name}: {got} vs welleng {w}",
                stations.len()
            );
        }
    }
}
