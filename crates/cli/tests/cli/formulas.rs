//! `--method none` values against the core formulas and the conventions'
//! test vector.

use crate::util::*;
use magfix_core::{Vector3, attitude, field_components};

/// The ISCWSA example well #1 field vector of conventions.md, in m/s², and
/// the same with +500 nT on Bz.
const VECTOR: &str = "gx,gy,gz,bx,by,bz\n\
    -4.246404,-7.354988,4.903325,-6718.952,-41971.515,26329.595\n\
    -4.246404,-7.354988,4.903325,-6718.952,-41971.515,26829.595\n";

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}"))
}

#[test]
fn method_none_matches_core_formulas_and_test_vector() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", VECTOR.as_bytes());
    let o = run_ok(
        &[
            "correct",
            s(&inp),
            "--method",
            "none",
            "--field-nt",
            "50000",
            "--dip-deg",
            "72",
            "--declination-deg",
            "-4",
            "--grid-convergence-deg",
            "1.5",
        ],
        None,
    );
    let raw: Vec<&[u8]> = VECTOR.lines().skip(1).map(str::as_bytes).collect();
    let cells = split_rows(&o.stdout, b"gx,gy,gz,bx,by,bz", &raw);
    for (line, c) in VECTOR.lines().skip(1).zip(&cells) {
        let v: Vec<f64> = line.split(',').map(num).collect();
        let g = Vector3::new(v[0], v[1], v[2]);
        let b = Vector3::new(v[3], v[4], v[5]);
        let a = attitude(&g, &b).unwrap();
        let f = field_components(&g, &b).unwrap();
        // The file holds the core's values rounded to 6 decimals (degrees,
        // g_total) or 3 (nT): they agree to half a unit of the last place,
        // plus nothing (same f64 inputs, same formulas).
        let close = |cell: &str, want: f64, half_ulp: f64, what: &str| {
            assert!(
                (num(cell) - want).abs() <= half_ulp,
                "{what}: file {cell}, core {want}"
            );
        };
        close(&c[0], a.inc_deg, 5e-7, "inc_deg");
        close(&c[1], a.azi_deg.unwrap(), 5e-7, "azi_raw_deg");
        close(&c[2], a.azi_deg.unwrap(), 5e-7, "azi_deg");
        close(
            &c[3],
            a.azi_deg.unwrap() - 4.0,
            5e-7 + 1e-12,
            "azi_true_deg",
        );
        close(
            &c[4],
            a.azi_deg.unwrap() - 4.0 - 1.5,
            5e-7 + 1e-12,
            "azi_grid_deg",
        );
        close(&c[5], a.gtf_deg, 5e-7, "gtf_deg");
        close(&c[6], b.x, 5e-4, "bx_corr");
        close(&c[7], b.y, 5e-4, "by_corr");
        close(&c[8], b.z, 5e-4, "bz_corr");
        close(&c[9], f.g_total, 5e-7, "g_total");
        close(&c[10], f.b_total, 5e-4, "b_total");
        close(&c[11], f.dip_deg, 5e-7, "dip_deg");
        assert_eq!(c[12], "false");
        assert_eq!(c[13], "");
    }
    // Against the published numbers. The vector is printed to 1e-6 m/s² and
    // 1e-3 nT: that moves angles by < 1e-5° (1e-6/9.8 rad and 1e-3/15450 rad),
    // so 1e-4° is a safe bound; B-total to 0.01 nT.
    let c = &cells[0];
    for (i, want) in [
        (0, 60.0),
        (1, 79.0),
        (2, 79.0),
        (3, 75.0),
        (4, 73.5),
        (5, 30.0),
        (11, 72.0),
    ] {
        assert!(
            (num(&c[i]) - want).abs() < 1e-4,
            "column {i}: {} vs {want}",
            c[i]
        );
    }
    assert!((num(&c[9]) - 9.80665).abs() < 1e-5, "g_total {}", c[9]);
    assert!((num(&c[10]) - 50_000.0).abs() < 0.01, "b_total {}", c[10]);
    assert_eq!(c[14], "pass");
    // +500 nT on Bz: B = 50265.09 nT, dip 71.9922°, A = 77.4326° (published
    // to 0.01 nT and 1e-4°: half of that as the bound, plus the vector's own
    // rounding above).
    let c = &cells[1];
    assert!((num(&c[10]) - 50_265.09).abs() < 0.01, "b_total {}", c[10]);
    assert!((num(&c[11]) - 71.9922).abs() < 1e-4, "dip {}", c[11]);
    assert!((num(&c[2]) - 77.4326).abs() < 1e-4, "azi {}", c[2]);
    // 265 nT is within the 300 nT B tolerance, 0.0078° within the dip one.
    assert_eq!(c[14], "pass");
    // With --tol-b-nt 200 the B-total check fails.
    let o = run_ok(
        &[
            "correct",
            s(&inp),
            "--method",
            "none",
            "--field-nt",
            "50000",
            "--dip-deg",
            "72",
            "--tol-b-nt",
            "200",
        ],
        None,
    );
    let cells = split_rows(&o.stdout, b"gx,gy,gz,bx,by,bz", &raw);
    assert_eq!(cells[0][14], "pass");
    assert_eq!(cells[1][14], "b_total");
    // No declination: true and grid azimuth are empty.
    assert_eq!((cells[0][3].as_str(), cells[0][4].as_str()), ("", ""));
}

#[test]
fn vertical_tool_has_an_empty_azimuth() {
    let dir = tempdir();
    // 0.1° inclination: below the default 0.25° threshold; above --min-inc-deg 0.05.
    let t = 0.1f64.to_radians();
    let csv = format!(
        "gx,gy,gz,bx,by,bz\n0,{},{},15000,0,45000\n",
        -t.sin(),
        t.cos()
    );
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let raw: Vec<&[u8]> = csv.lines().skip(1).map(str::as_bytes).collect();
    let o = run_ok(
        &[
            "correct",
            s(&inp),
            "--method",
            "none",
            "--field-nt",
            "47434",
            "--dip-deg",
            "71.565",
        ],
        None,
    );
    let c = &split_rows(&o.stdout, b"gx,gy,gz,bx,by,bz", &raw)[0];
    assert_eq!((c[1].as_str(), c[2].as_str()), ("", ""));
    assert!(c[14].contains("azimuth_undefined"), "{}", c[14]);
    let o = run_ok(
        &[
            "correct",
            s(&inp),
            "--method",
            "none",
            "--min-inc-deg",
            "0.05",
        ],
        None,
    );
    let c = &split_rows(&o.stdout, b"gx,gy,gz,bx,by,bz", &raw)[0];
    assert!(!c[2].is_empty());
}
