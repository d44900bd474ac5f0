//! `magfix qc` and `magfix reference`.

use crate::util::*;

const CLEAN: [&str; 14] = [
    "--hard-iron-nt",
    "0,0,0",
    "--soft-iron-scale",
    "1,1",
    "--soft-iron-cross",
    "0",
    "--noise-nt",
    "0",
    "--noise-g",
    "0",
    "--spike-fraction",
    "0",
    "--bursts",
    "0",
];

#[test]
fn qc_table_and_fail_on_qc() {
    let dir = tempdir();
    let clean = dir.path().join("clean.csv");
    let dirty = dir.path().join("dirty.csv");
    let mut a = vec![
        "simulate",
        "rotation",
        "--azimuths-deg",
        "45",
        "--samples-per-station",
        "1",
        "-o",
        s(&clean),
    ];
    a.extend(CLEAN);
    run_ok(&a, None);
    run_ok(
        &[
            "simulate",
            "rotation",
            "--azimuths-deg",
            "45",
            "--samples-per-station",
            "1",
            "-o",
            s(&dirty),
        ],
        None,
    );
    let reference = ["--field-nt", "50000", "--dip-deg", "65", "--method", "none"];
    let mut a = vec!["qc", s(&clean), "--fail-on-qc"];
    a.extend(reference);
    let o = run_ok(&a, None);
    let text = o.stdout_str();
    assert!(text.contains("azi045"), "{text}");
    assert!(text.contains("0 row(s) fail QC after correction"), "{text}");
    // The default interference (650 nT axial) fails B-total: exit status 3.
    let mut a = vec!["qc", s(&dirty), "--fail-on-qc"];
    a.extend(reference);
    let o = run(&a, None);
    assert_eq!(o.code, Some(3), "{}", o.stderr);
    assert!(
        o.stdout_str()
            .contains("72 row(s) fail QC after correction"),
        "{}",
        o.stdout_str()
    );
    // JSON: the group summaries.
    let mut a = vec!["qc", s(&dirty), "--format", "json"];
    a.extend(reference);
    let v: serde_json::Value = serde_json::from_slice(&run_ok(&a, None).stdout).unwrap();
    assert_eq!(v[0]["qc_after"]["n_checked"], 72);
    // --fail-on-qc without a reference cannot check anything.
    let o = run(&["qc", s(&dirty), "--fail-on-qc", "--method", "none"], None);
    assert_usage_error(&o, "--fail-on-qc");
    assert!(o.stderr.contains("needs a reference field"), "{}", o.stderr);
}

#[test]
fn reference_json_and_text() {
    // North Sea, mid 2025: F about 50 µT, dip about 71°, declination near 0
    // (WMM2025 values are 50.4 µT, 71.3°, ~0.6°; the bounds are loose on
    // purpose: this checks the wiring, the geomag crate checks the numbers).
    let o = run_ok(
        &[
            "reference",
            "--lat",
            "58.5",
            "--lon",
            "1.75",
            "--date",
            "2025-06-01",
            "--format",
            "json",
        ],
        None,
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "total_nt",
        "dip_deg",
        "declination_deg",
        "horizontal_nt",
        "north_nt",
        "east_nt",
        "down_nt",
    ] {
        assert!(v[k].is_f64(), "{k} missing: {v}");
    }
    assert_eq!(v["model"], "wmm2025");
    let f = v["total_nt"].as_f64().unwrap();
    assert!((48_000.0..53_000.0).contains(&f), "{f}");
    assert!((69.0..74.0).contains(&v["dip_deg"].as_f64().unwrap()));
    assert!((-3.0..4.0).contains(&v["declination_deg"].as_f64().unwrap()));
    // The numbers through the binary, against NOAA's official WMM2025 test
    // values (WMM2025_TEST_VALUES.txt, 2025.0 rows; the geomag crate's
    // `wmm2025_noaa.rs` has all 12 and the tolerance: half the printed
    // digit plus a margin, 0.06 nT and 0.006°). Longitude 240° E is given
    // as −120; the third point is 100 km up.
    for (lat, lon, alt_m, want) in [
        (
            "80",
            "0",
            "0",
            [6521.6, 145.9, 54791.5, 6523.2, 55178.5, 83.21, 1.28],
        ),
        (
            "0",
            "120",
            "0",
            [39677.8, -109.6, -10580.2, 39677.9, 41064.3, -14.93, -0.16],
        ),
        (
            "-80",
            "-120",
            "100000",
            [5907.6, 14780.3, -49540.7, 15917.1, 52035.0, -72.19, 68.21],
        ),
    ] {
        let o = run_ok(
            &[
                "reference",
                "--lat",
                lat,
                "--lon",
                lon,
                "--altitude-m",
                alt_m,
                "--date",
                "2025-01-01",
                "--format",
                "json",
            ],
            None,
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["decimal_year"], 2025.0);
        let keys = [
            "north_nt",
            "east_nt",
            "down_nt",
            "horizontal_nt",
            "total_nt",
            "dip_deg",
            "declination_deg",
        ];
        for (k, w) in keys.iter().zip(want) {
            let got = v[*k].as_f64().unwrap();
            let tol = if k.ends_with("_deg") { 0.006 } else { 0.06 };
            assert!(
                (got - w).abs() <= tol,
                "({lat}, {lon}, {alt_m} m) {k}: {got} vs NOAA {w}"
            );
        }
    }
    let o = run_ok(
        &[
            "reference",
            "--lat",
            "58.5",
            "--lon",
            "1.75",
            "--date",
            "2015-06-01",
            "--model",
            "igrf14",
        ],
        None,
    );
    assert!(o.stdout_str().contains("IGRF14"), "{}", o.stdout_str());
    let o = run(
        &[
            "reference",
            "--lat",
            "58.5",
            "--lon",
            "1.75",
            "--date",
            "2015-06-01",
            "--model",
            "wmm2025",
        ],
        None,
    );
    assert_usage_error(&o, "--date");
    assert!(
        o.stderr.contains("outside the validity of WMM2025"),
        "{}",
        o.stderr
    );
    let o = run(
        &[
            "reference",
            "--lat",
            "58.5",
            "--lon",
            "1.75",
            "--date",
            "June 1st",
        ],
        None,
    );
    assert_usage_error(&o, "--date");
    assert!(o.stderr.contains("YYYY-MM-DD"), "{}", o.stderr);
}

#[test]
fn correct_with_a_model_reference() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let o = run_ok(
        &[
            "correct",
            s(&inp),
            "--method",
            "none",
            "--lat",
            "58.5",
            "--lon",
            "1.75",
            "--date",
            "2025-06-01",
        ],
        None,
    );
    let raw: Vec<&[u8]> = GOOD.lines().skip(1).map(str::as_bytes).collect();
    let cells = split_rows(&o.stdout, b"gx,gy,gz,bx,by,bz", &raw);
    // The model gives a declination: the true azimuth is filled in.
    assert!(!cells[0][3].is_empty());
}

/// The good side of the same boundaries: the ends of each range are
/// accepted, negative values are taken as values (not flags), and the run
/// succeeds.
#[test]
fn boundary_option_values_are_accepted() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let inp = s(&inp);
    for extra in [
        &[
            "--field-nt",
            "1000",
            "--dip-deg",
            "-90",
            "--declination-deg",
            "180",
        ][..],
        &[
            "--field-nt",
            "100000",
            "--dip-deg",
            "90",
            "--grid-convergence-deg",
            "-180",
        ],
        &[
            "--field-nt",
            "50000",
            "--dip-deg",
            "-65.5",
            "--declination-deg",
            "-180",
        ],
        &[
            "--tol-g-mg",
            "1000",
            "--tol-b-nt",
            "100000",
            "--tol-dip-deg",
            "90",
        ],
        &[
            "--tol-g-mg",
            "1e-9",
            "--min-inc-deg",
            "0",
            "--min-samples",
            "1",
            "--threads",
            "1",
        ],
        &[
            "--min-inc-deg",
            "89.999",
            "--eps-nt",
            "100000",
            "--min-samples",
            "100000",
        ],
        &[
            "--lat",
            "-90",
            "--lon",
            "180",
            "--date",
            "1900-01-01",
            "--altitude-m",
            "-10000",
        ],
        &[
            "--lat",
            "90",
            "--lon",
            "-180",
            "--date",
            "2030-01-01",
            "--altitude-m",
            "1000000",
        ],
        &[
            "--lat",
            "10",
            "--lon",
            "10",
            "--date",
            "2025-01-01",
            "--model",
            "wmm2025",
        ],
    ] {
        let mut a = vec!["correct", inp, "--method", "none"];
        a.extend(extra);
        run_ok(&a, None);
    }
    run_ok(
        &[
            "report",
            inp,
            "--method",
            "none",
            "--no-compare",
            "--max-points",
            "100",
        ],
        None,
    );
    let out = dir.path().join("sim.csv");
    run_ok(
        &[
            "simulate",
            "rotation",
            "-o",
            s(&out),
            "--inc-deg",
            "179.99",
            "--azimuths-deg",
            "0,359.99",
            "--toolface-step-deg",
            "360",
            "--toolface-start-deg",
            "-360",
            "--samples-per-station",
            "6",
            "--noise-nt",
            "0",
            "--spike-fraction",
            "1",
            "--soft-iron-cross",
            "-0.5",
            "--soft-iron-scale",
            "2,2",
            "--seed",
            "18446744073709551615",
            "--hard-iron-nt",
            "-100000,100000,0",
            "--field-nt",
            "1000",
            "--dip-deg",
            "-90",
            "--bursts",
            "2",
            "--burst-len",
            "6",
        ],
        None,
    );
    run_ok(
        &[
            "simulate",
            "well",
            "-o",
            s(&out),
            "--stations",
            "5",
            "--runs",
            "5",
            "--disturbed-start",
            "4",
            "--disturbed-stations",
            "1",
            "--md-start-m",
            "0",
            "--md-step-m",
            "1000",
            "--build-deg-per-30m",
            "-30",
            "--turn-deg-per-30m",
            "30",
            "--start-azi-deg",
            "359.9",
            "--bursts",
            "5",
            "--burst-len",
            "1",
        ],
        None,
    );
}
