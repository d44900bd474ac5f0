//! ISCWSA test well #1 under MWD+SRGM (= ISCWSA MWD Rev 5.11): every
//! source's NEV covariance and the total at md 1200, 2100, 5100, 8000 m
//! against the Rev 5.11 example workbook, to 1e-4 relative or 1e-5 m².

use magfix_survey::{
    Cov3, Environment, ErrorModel, LengthUnit, Station, TieOn, minimum_curvature, propagate_terms,
};

fn well1() -> Vec<Station> {
    include_str!("data/iscwsa1_survey.csv")
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            Station::new(v[0], v[1], v[2])
        })
        .collect()
}

struct RefRow {
    md: f64,
    source: String,
    cov: [f64; 6],
}

fn reference() -> Vec<RefRow> {
    include_str!("data/iscwsa1_rev511_covariance.csv")
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let n = |i: usize| f[i].trim().parse::<f64>().unwrap();
            RefRow {
                md: n(0),
                source: f[1].trim().to_string(),
                cov: [n(2), n(3), n(4), n(5), n(6), n(7)],
            }
        })
        .collect()
}

fn entries(c: &Cov3) -> [f64; 6] {
    [c.nn, c.ee, c.vv, c.ne, c.nv, c.ev]
}

const NAMES: [&str; 6] = ["nn", "ee", "vv", "ne", "nv", "ev"];

#[test]
fn iscwsa_well1_every_source_and_total_match_rev511() {
    let stations = well1();
    assert_eq!(stations.len(), 268);
    let t = minimum_curvature(&stations, &TieOn::default(), LengthUnit::Metre).unwrap();
    let env = Environment::new(50_000.0, 72.0, -4.0);
    let model = ErrorModel::builtin("MWD+SRGM").unwrap();
    let (u, terms) = propagate_terms(&t, &model, &env).unwrap();
    let reference = reference();
    let mut failures = Vec::new();
    let mut checked = 0;
    for r in &reference {
        let i = t
            .points
            .iter()
            .position(|p| p.md == r.md)
            .expect("reference md is a station");
        let got = if r.source == "TOTAL" {
            entries(&u.stations[i].cov)
        } else {
            let term = terms
                .iter()
                .find(|x| x.code == r.source)
                .unwrap_or_else(|| panic!("no term {}", r.source));
            entries(&term.cov[i])
        };
        for c in 0..6 {
            let (g, w) = (got[c], r.cov[c]);
            let ok = (g - w).abs() <= 1e-5 || (g - w).abs() <= 1e-4 * w.abs();
            checked += 1;
            if !ok {
                failures.push(format!(
                    "md {} {} {}: {g:.9e} vs {w:.9e} (rel {:.2e})",
                    r.md,
                    r.source,
                    NAMES[c],
                    (g - w) / w
                ));
            }
        }
    }
    assert_eq!(checked, 144 * 6);
    assert!(
        failures.is_empty(),
        "{} of {checked} entries off:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
