//! Error models as data, closed forms of the propagation, the exclusion
//! band (ISCWSA well #3), units, and properties (PSD, term sums).

use magfix_survey::{
    Cov3, Environment, ErrorModel, LengthUnit, Propagation, Station, StationQc, SurveyError, TieOn,
    Trajectory, WeightingFunction, minimum_curvature, propagate, propagate_terms, tool_codes,
};
use proptest::prelude::*;

const HEADER: &str = "tool_code,code,weighting_function,magnitude,units,propagation\n";

fn mc(s: &[Station], unit: LengthUnit) -> Trajectory {
    minimum_curvature(s, &TieOn::default(), unit).unwrap()
}

fn env1() -> Environment {
    Environment::new(50_000.0, 72.0, -4.0)
}

#[test]
fn builtin_codes_are_the_26_owsg_set_a_mwd_codes() {
    let codes = tool_codes();
    assert_eq!(codes.len(), 26);
    for c in codes {
        let m = ErrorModel::builtin(&c.code).unwrap();
        assert!(
            m.long_name.starts_with("OWSG MWD"),
            "{}: {}",
            c.code,
            m.long_name
        );
        assert!(m.terms.len() >= 33, "{}", c.code);
        let ax = c.code.contains("+AX");
        assert_eq!(
            m.exclusion_band_deg,
            if ax { 15.0 } else { 0.0 },
            "{}",
            c.code
        );
        assert_eq!(
            m.terms.iter().any(|t| t.function.is_axial()),
            ax,
            "{}",
            c.code
        );
        match m.fallback_model().unwrap() {
            Some(f) => {
                assert!(ax);
                assert_eq!(f.code, c.code.replace("+AX", ""));
                assert!(!f.terms.iter().any(|t| t.function.is_axial()));
            }
            None => assert!(!ax, "{} has no fallback", c.code),
        }
    }
    let srgm = ErrorModel::builtin("MWD+SRGM").unwrap();
    let dec = srgm.terms.iter().find(|t| t.code == "DEC-OS").unwrap();
    assert_eq!(dec.propagation, Propagation::Global);
    assert!((dec.magnitude - 0.24f64.to_radians()).abs() < 1e-18);
    let dbh = srgm.terms.iter().find(|t| t.code == "DBH-U").unwrap();
    assert!((dbh.magnitude - 2350f64.to_radians()).abs() < 1e-12);
    assert_eq!(dbh.propagation, Propagation::WellByWell);
    let e = ErrorModel::builtin("MWD+NOPE").unwrap_err();
    let SurveyError::UnknownToolCode { valid, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(valid.len(), 26);
    assert!(e.to_string().contains("MWD+SRGM+AX"));
}

#[test]
fn every_weighting_function_of_the_owsg_file_is_known_and_used() {
    let mut used = std::collections::BTreeSet::new();
    for c in tool_codes() {
        for t in ErrorModel::builtin(&c.code).unwrap().terms {
            used.insert(t.function.name());
        }
    }
    assert_eq!(used.len(), WeightingFunction::ALL.len());
}

#[test]
fn user_model_in_the_owsg_layout_reproduces_the_builtin() {
    // The MWD+SRGM rows of the embedded file, renamed, loaded as a user's model.
    let text = include_str!("../data/owsg_a_mwd_terms.csv");
    let mut lines = text.lines();
    let mut csv = format!("{}\n", lines.next().unwrap());
    for l in lines.filter(|l| l.starts_with("MWD+SRGM,")) {
        csv.push_str(&l.replacen("MWD+SRGM,", "MINE,", 1));
        csv.push('\n');
    }
    let mine = ErrorModel::from_csv(&csv).unwrap();
    assert_eq!(mine.code, "MINE");
    let builtin = ErrorModel::builtin("MWD+SRGM").unwrap();
    assert_eq!(mine.terms, builtin.terms);
    let s = [
        Station::new(0.0, 0.0, 0.0),
        Station::new(600.0, 40.0, 30.0),
        Station::new(1500.0, 80.0, 100.0),
    ];
    let t = mc(&s, LengthUnit::Metre);
    let a = propagate(&t, &mine, &env1()).unwrap();
    let b = propagate(&t, &builtin, &env1()).unwrap();
    assert_eq!(a.stations, b.stations);
}

#[test]
fn bad_model_files_name_what_is_wrong() {
    let e =
        ErrorModel::from_csv(&format!("{HEADER}A,X,DREF,1,m,R\nA,Y,WOBBLE,1,-,S\n")).unwrap_err();
    assert_eq!(
        e,
        SurveyError::UnknownWeightingFunction {
            line: 3,
            name: "WOBBLE".into()
        }
    );
    assert!(e.to_string().contains("WOBBLE") && e.to_string().contains("line 3"));
    let e = ErrorModel::from_csv("tool_code,code,magnitude,units,propagation\nA,X,1,m,R\n")
        .unwrap_err();
    assert_eq!(
        e,
        SurveyError::ModelColumnMissing {
            column: "weighting_function".into()
        }
    );
    let e = ErrorModel::from_csv(&format!("{HEADER}A,X,DREF,-1,m,R\n")).unwrap_err();
    assert_eq!(
        e,
        SurveyError::ModelBadMagnitude {
            line: 2,
            text: "-1".into()
        }
    );
    let e = ErrorModel::from_csv(&format!("{HEADER}A,X,DREF,nan,m,R\n")).unwrap_err();
    assert_eq!(
        e,
        SurveyError::ModelBadMagnitude {
            line: 2,
            text: "nan".into()
        }
    );
    let e = ErrorModel::from_csv(&format!("{HEADER}A,X,DREF,1,furlong,R\n")).unwrap_err();
    assert_eq!(
        e,
        SurveyError::ModelUnknownUnit {
            line: 2,
            unit: "furlong".into()
        }
    );
    let e = ErrorModel::from_csv(&format!("{HEADER}A,X,DREF,1,m,Q\n")).unwrap_err();
    assert_eq!(
        e,
        SurveyError::ModelBadPropagation {
            line: 2,
            text: "Q".into()
        }
    );
    let e = ErrorModel::from_csv(&format!("{HEADER}A,X,DREF,1,m,R\nB,X,DREF,1,m,R\n")).unwrap_err();
    assert_eq!(
        e,
        SurveyError::SeveralToolCodes {
            codes: vec!["A".into(), "B".into()]
        }
    );
    assert_eq!(
        ErrorModel::from_csv(HEADER).unwrap_err(),
        SurveyError::EmptyModel
    );
    // Feet and degrees are converted to SI.
    let m = ErrorModel::from_csv(&format!("{HEADER}A,X,DREF,1,ft,R\nA,Y,AZ,1,deg,S\n")).unwrap();
    assert_eq!(m.terms[0].magnitude, 0.3048);
    assert_eq!(m.terms[1].magnitude, 1f64.to_radians());
}

fn one_term(wf: &str, mag: &str, unit: &str, prop: &str) -> ErrorModel {
    ErrorModel::from_csv(&format!("{HEADER}T,X,{wf},{mag},{unit},{prop}\n")).unwrap()
}

#[test]
fn closed_forms_of_the_propagation() {
    let env = env1();
    // Depth scale on a straight inclined hole: (σ·MD)² t tᵀ at every station.
    let (inc, azi) = (40f64.to_radians(), 120f64.to_radians());
    let t_dir = [inc.sin() * azi.cos(), inc.sin() * azi.sin(), inc.cos()];
    let s: Vec<Station> = (0..=20)
        .map(|k| Station::new(50.0 * k as f64, 40.0, 120.0))
        .collect();
    let t = mc(&s, LengthUnit::Metre);
    let dsf = propagate(&t, &one_term("DSF", "0.001", "-", "S"), &env).unwrap();
    for (p, u) in t.points.iter().zip(&dsf.stations) {
        let e = 0.001 * p.md;
        let want = Cov3 {
            nn: e * e * t_dir[0] * t_dir[0],
            ee: e * e * t_dir[1] * t_dir[1],
            vv: e * e * t_dir[2] * t_dir[2],
            ne: e * e * t_dir[0] * t_dir[1],
            nv: e * e * t_dir[0] * t_dir[2],
            ev: e * e * t_dir[1] * t_dir[2],
        };
        for (g, w) in [
            (u.cov.nn, want.nn),
            (u.cov.ee, want.ee),
            (u.cov.vv, want.vv),
            (u.cov.ne, want.ne),
            (u.cov.nv, want.nv),
            (u.cov.ev, want.ev),
        ] {
            assert!(
                (g - w).abs() < 1e-12 * (1.0 + w.abs()),
                "md {}: {g} vs {w}",
                p.md
            );
        }
        // Along-hole only.
        // (√ of the rounding residue of the rotation: ~1e-8 of σ.)
        assert!(
            u.sigma_h <= 1e-7 * e && u.sigma_l <= 1e-7 * e && (u.sigma_a - e).abs() < 1e-9,
            "{u:?}"
        );
    }
    // A global azimuth error on a horizontal straight hole: σ·MD sideways.
    let s: Vec<Station> = (0..=10)
        .map(|k| Station::new(100.0 * k as f64, 90.0, 30.0))
        .collect();
    let t = mc(&s, LengthUnit::Metre);
    let az = propagate(&t, &one_term("AZ", "0.5", "deg", "G"), &env).unwrap();
    for (p, u) in t.points.iter().zip(&az.stations) {
        let want = 0.5f64.to_radians() * p.md;
        assert!(
            (u.sigma_l - want).abs() < 1e-12 * (1.0 + want),
            "md {}: {} vs {want}",
            p.md,
            u.sigma_l
        );
        assert!(
            u.sigma_h <= 1e-7 * want && u.sigma_a <= 1e-7 * want,
            "{u:?}"
        );
        let e = u.ellipse(2.0);
        assert!((e.semi_major - 2.0 * want).abs() < 1e-9 && e.semi_minor < 1e-6);
        if p.md > 0.0 {
            assert!((e.azimuth_deg - 120.0).abs() < 1e-6, "{}", e.azimuth_deg); // perpendicular to 30°
        }
    }
    // The same error random: Σ of independent station errors, √n growth.
    let azr = propagate(&t, &one_term("AZ", "0.5", "deg", "R"), &env).unwrap();
    let s = 0.5f64.to_radians() * 100.0;
    let last = azr.stations.last().unwrap();
    // Stations 1..9 move (L_k + L_{k+1})/2 = 100 m (the first: 150 m), the last 50 m.
    let want = (s * s * (1.5f64.powi(2) + 8.0 + 0.25)).sqrt();
    assert!(
        (last.sigma_l - want).abs() < 1e-12 * want,
        "{} vs {want}",
        last.sigma_l
    );
}

#[test]
fn feet_surveys_give_feet_squared() {
    let s = [
        Station::new(0.0, 0.0, 0.0),
        Station::new(900.0, 35.0, 60.0),
        Station::new(2500.0, 88.0, 140.0),
    ];
    let ft: Vec<Station> = s
        .iter()
        .map(|x| Station::new(x.md / 0.3048, x.inc_deg, x.azi_deg))
        .collect();
    let m = ErrorModel::builtin("MWD+SRGM").unwrap();
    let um = propagate(&mc(&s, LengthUnit::Metre), &m, &env1()).unwrap();
    let uf = propagate(&mc(&ft, LengthUnit::Foot), &m, &env1()).unwrap();
    assert_eq!(uf.unit, LengthUnit::Foot);
    for (a, b) in um.stations.iter().zip(&uf.stations) {
        let k = 0.3048f64 * 0.3048;
        assert!((a.cov.nn - b.cov.nn * k).abs() < 1e-9 * a.cov.nn.max(1e-9));
        assert!((a.cov.ev - b.cov.ev * k).abs() < 1e-9 * a.cov.trace().max(1e-9));
        assert!((a.sigma_l - b.sigma_l * 0.3048).abs() < 1e-9 * a.sigma_l.max(1e-9));
    }
}

fn well3() -> Vec<Station> {
    include_str!("data/iscwsa3_survey.csv")
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            Station::new(v[0], v[1], v[2])
        })
        .collect()
}

#[test]
fn iscwsa_well3_through_the_exclusion_band_is_flagged_and_finite() {
    let env = Environment::new(61_000.0, -70.0, 13.0);
    let t = mc(&well3(), LengthUnit::Metre);
    let ax = ErrorModel::builtin("MWD+SRGM+AX").unwrap();
    let (u, terms) = propagate_terms(&t, &ax, &env).unwrap();
    // Inside the band: the tool axis within 15° of magnetic east–west.
    let cos15 = 15f64.to_radians().cos();
    let mut n_in = 0;
    for (p, s) in t.points.iter().zip(&u.stations) {
        let azm = (p.azi_deg - 13.0).to_radians();
        let inside = (p.inc_deg.to_radians().sin() * azm.sin()).abs() > cos15;
        assert_eq!(s.qc == StationQc::ExclusionBand, inside, "md {}", p.md);
        n_in += usize::from(inside);
        let c = &s.cov;
        for v in [
            c.nn, c.ee, c.vv, c.ne, c.nv, c.ev, s.sigma_h, s.sigma_l, s.sigma_a,
        ] {
            assert!(v.is_finite(), "md {}", p.md);
        }
    }
    // md 3030–3430 (inc 90°, magnetic azimuth 270°) and the bend either side.
    assert!(n_in >= 15, "{n_in}");
    assert_eq!(u.flagged, n_in);
    assert_eq!(u.fallback.as_deref(), Some("MWD+SRGM"));
    assert!(
        terms
            .iter()
            .all(|t| t.cov.iter().all(|c| c.trace().is_finite()))
    );
    // Exactly at inc 90°, magnetic 270° the AX terms contribute nothing
    // there, the fallback's do: the MWD+SRGM-only MBZ term appears.
    let k = t.points.iter().position(|p| p.md == 3210.0).unwrap();
    let mbz = terms.iter().find(|t| t.code == "MBZ").unwrap();
    assert!(mbz.cov[k].trace() > 0.0);
    let k0 = t.points.iter().position(|p| p.md == 2850.0).unwrap();
    assert_eq!(mbz.cov[k0].trace(), 0.0); // before the band MBZ is not in the AX model
    // A model with AX terms and no fallback refuses the band.
    let mut no_fb = ax.clone();
    no_fb.fallback = None;
    let e = propagate(&t, &no_fb, &env).unwrap_err();
    assert!(
        matches!(e, SurveyError::InsideExclusionBand { .. }),
        "{e:?}"
    );
    // Without the band the same code is finite outside it, and the
    // plain MWD+SRGM is finite everywhere.
    let plain = propagate(&t, &ErrorModel::builtin("MWD+SRGM").unwrap(), &env).unwrap();
    assert_eq!(plain.flagged, 0);
    assert!(plain.stations.iter().all(|s| s.cov.trace().is_finite()));
}

fn is_psd(c: &Cov3, tol: f64) -> bool {
    let m = c.matrix();
    let d1 = m[0][0];
    let d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let d3 = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let s = c.trace().max(1e-300);
    m.iter().all(|r| r.iter().all(|v| v.is_finite()))
        && c.nn >= -tol * s
        && c.ee >= -tol * s
        && c.vv >= -tol * s
        && d1 >= -tol * s
        && d2 >= -tol * s * s
        && d3 >= -tol * s * s * s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every station's covariance is finite and positive semi-definite,
    /// for every built-in code, and the terms sum to the total.
    #[test]
    fn covariance_is_psd_and_terms_sum_to_total(
        stations in prop::collection::vec((5.0..200.0f64, 0.0..180.0f64, 0.0..360.0f64), 2..25),
        code in 0usize..26,
        dip in -85.0..85.0f64,
        dec in -30.0..30.0f64,
    ) {
        let mut md = 0.0;
        let mut s = vec![Station::new(0.0, 0.0, 0.0)];
        s.extend(stations.iter().map(|&(d, i, a)| { md += d; Station::new(md, i, a) }));
        let t = mc(&s, LengthUnit::Metre);
        let model = ErrorModel::builtin(&tool_codes()[code].code).unwrap();
        let env = Environment::new(50_000.0, dip, dec);
        let (u, terms) = propagate_terms(&t, &model, &env).unwrap();
        for (k, st) in u.stations.iter().enumerate() {
            prop_assert!(is_psd(&st.cov, 1e-9), "station {k}: {:?}", st.cov);
            let e = st.ellipse(2.0);
            prop_assert!(e.semi_major.is_finite() && e.semi_minor <= e.semi_major && (0.0..180.0).contains(&e.azimuth_deg));
            let sum: f64 = terms.iter().map(|t| t.cov[k].nn).sum();
            prop_assert!((sum - st.cov.nn).abs() <= 1e-9 * st.cov.nn.abs().max(1e-12));
            // HLA keeps the trace.
            let hla = st.sigma_h.powi(2) + st.sigma_l.powi(2) + st.sigma_a.powi(2);
            prop_assert!((hla - st.cov.trace()).abs() <= 1e-9 * st.cov.trace().max(1e-12));
        }
    }
}

/// Regression: md of 1e150 made the covariances overflow (inf − inf = NaN
/// in the cross terms), and `propagate` returned them; `magfix survey`
/// then stopped with an internal error. It is a typed error naming the
/// station now.
#[test]
fn overflowing_covariance_is_an_error_not_a_nan() {
    let s = [
        Station::new(0.0, 0.0, 0.0),
        Station::new(1e150, 10.0, 20.0),
        Station::new(2e150, 20.0, 30.0),
    ];
    let t = mc(&s, LengthUnit::Metre);
    let e = propagate(&t, &ErrorModel::builtin("MWD+SRGM").unwrap(), &env1()).unwrap_err();
    assert_eq!(
        e,
        SurveyError::CovarianceNotFinite {
            index: 1,
            md: 1e150
        }
    );
    assert!(
        e.to_string().contains("too large for the error model"),
        "{e}"
    );
    // Long but representable: finite.
    let s = [Station::new(0.0, 0.0, 0.0), Station::new(1e6, 10.0, 20.0)];
    let u = propagate(
        &mc(&s, LengthUnit::Metre),
        &ErrorModel::builtin("MWD+SRGM").unwrap(),
        &env1(),
    )
    .unwrap();
    assert!(u.stations[1].cov.trace().is_finite());
}
