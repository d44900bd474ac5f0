//! Minimum curvature against a real service-company trajectory: Volve
//! 15/9-F-4 (Baker Hughes positions and dogleg severities), read from the
//! WITSML 1.4.1.1 file itself. The library does no I/O; the test parses.

use magfix_survey::{LengthUnit, Station, TieOn, minimum_curvature};

struct Row {
    md: f64,
    tvd: f64,
    inc_rad: f64,
    azi_rad: f64,
    north: f64,
    east: f64,
    dls_rad_per_m: f64,
}

fn value(node: roxmltree::Node, name: &str, uom: &str) -> f64 {
    let child = node
        .children()
        .find(|c| c.has_tag_name(name))
        .unwrap_or_else(|| panic!("no <{name}> in station"));
    assert_eq!(child.attribute("uom"), Some(uom), "<{name}> unit");
    child.text().unwrap_or_default().trim().parse().unwrap()
}

fn volve() -> Vec<Row> {
    let text = include_str!("data/NO_15-9-F-4_trajectory.xml");
    let doc = roxmltree::Document::parse(text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("trajectoryStation"))
        .map(|n| Row {
            md: value(n, "md", "m"),
            tvd: value(n, "tvd", "m"),
            inc_rad: value(n, "incl", "rad"),
            azi_rad: value(n, "azi", "rad"),
            north: value(n, "dispNs", "m"),
            east: value(n, "dispEw", "m"),
            dls_rad_per_m: value(n, "dls", "rad/m"),
        })
        .collect()
}

#[test]
fn volve_f4_positions_to_1_mm_and_dls_to_1e4_deg_per_30m() {
    let rows = volve();
    assert_eq!(rows.len(), 87);
    let stations: Vec<Station> = rows
        .iter()
        .map(|r| Station::new(r.md, r.inc_rad.to_degrees(), r.azi_rad.to_degrees()))
        .collect();
    // The WITSML tie-in point is the first station (md 0 at the origin).
    let tie = TieOn {
        md: rows[0].md,
        tvd: rows[0].tvd,
        north: rows[0].north,
        east: rows[0].east,
        ..TieOn::default()
    };
    let t = minimum_curvature(&stations, &tie, LengthUnit::Metre).unwrap();
    let (mut worst_pos, mut worst_dls) = (0.0f64, 0.0f64);
    for (p, r) in t.points.iter().zip(&rows) {
        for (got, want, what) in [
            (p.tvd, r.tvd, "tvd"),
            (p.north, r.north, "north"),
            (p.east, r.east, "east"),
        ] {
            assert!(
                (got - want).abs() < 1e-3,
                "md {}: {what} {got} vs {want}",
                r.md
            );
            worst_pos = worst_pos.max((got - want).abs());
        }
        let want_dls = r.dls_rad_per_m.to_degrees() * 30.0;
        assert!(
            (p.dls - want_dls).abs() < 1e-4,
            "md {}: dls {} vs {want_dls}",
            r.md,
            p.dls
        );
        worst_dls = worst_dls.max((p.dls - want_dls).abs());
    }
    // The bottom hole is 1 km away: the comparison is not vacuous.
    let last = t.points.last().unwrap();
    assert!(last.north < -800.0 && last.east > 600.0 && last.tvd > 3000.0);
    eprintln!(
        "Volve F-4: worst position difference {worst_pos:.2e} m, worst DLS difference {worst_dls:.2e} °/30 m"
    );
}

#[test]
fn volve_f4_from_a_deeper_tie_on_reproduces_the_rest() {
    // Tie on at station 40 with its reported position: the stations below
    // come out where the full survey puts them.
    let rows = volve();
    let k = 40;
    let stations: Vec<Station> = rows[k..]
        .iter()
        .map(|r| Station::new(r.md, r.inc_rad.to_degrees(), r.azi_rad.to_degrees()))
        .collect();
    let r0 = &rows[k];
    let tie = TieOn {
        md: r0.md,
        tvd: r0.tvd,
        north: r0.north,
        east: r0.east,
        ..TieOn::default()
    };
    let t = minimum_curvature(&stations, &tie, LengthUnit::Metre).unwrap();
    for (p, r) in t.points.iter().zip(&rows[k..]) {
        assert!(
            (p.tvd - r.tvd).abs() < 1e-3
                && (p.north - r.north).abs() < 1e-3
                && (p.east - r.east).abs() < 1e-3
        );
    }
}
