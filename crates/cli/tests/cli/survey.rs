//! `magfix survey`: the Volve F-4 trajectory read from WITSML and from CSV
//! against the service company's positions, the `correct` output path,
//! standard input, and the bad-input matrix (each error names the file,
//! the line or XML element, and the column; exit 1; nothing written).

use crate::util::*;
use std::path::{Path, PathBuf};

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// The output CSV as a header and rows of cells.
fn table(bytes: &[u8]) -> (Vec<String>, Vec<Vec<String>>) {
    let text = String::from_utf8(bytes.to_vec()).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (head, rows)
}

fn col(head: &[String], name: &str) -> usize {
    head.iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {head:?}"))
}

/// The service company's solution per station: md, tvd, north, east (m)
/// and dls (°/30 m), from the WITSML text (read here with roxmltree, not
/// with magfix's reader).
fn volve_reference() -> Vec<[f64; 5]> {
    let text =
        std::fs::read_to_string(fixture("fixtures/volve/NO_15-9-F-4_trajectory.xml")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.tag_name().name() == "trajectoryStation")
        .map(|s| {
            let v = |name: &str| -> f64 {
                s.children()
                    .find(|c| c.tag_name().name() == name)
                    .and_then(|c| c.text())
                    .unwrap()
                    .parse()
                    .unwrap()
            };
            // dls is in rad/m.
            [
                v("md"),
                v("tvd"),
                v("dispNs"),
                v("dispEw"),
                v("dls").to_degrees() * 30.0,
            ]
        })
        .collect()
}

fn check_volve(out: &[u8]) {
    let reference = volve_reference();
    let (head, rows) = table(out);
    assert_eq!(rows.len(), reference.len(), "one row per station");
    let c: Vec<usize> = ["md", "tvd", "north", "east", "dls_deg_30m"]
        .iter()
        .map(|n| col(&head, n))
        .collect();
    let mut worst = [0.0f64; 5];
    for (r, want) in rows.iter().zip(&reference) {
        for k in 0..5 {
            let got: f64 = r[c[k]].parse().unwrap();
            worst[k] = worst[k].max((got - want[k]).abs());
        }
    }
    // The output has 4 decimals of length (0.05 mm rounding) and 6 of DLS.
    assert!(worst[0] < 1e-4, "md {worst:?}");
    for (k, w) in worst.iter().enumerate().take(4).skip(1) {
        assert!(*w < 1e-3, "column {k}: worst {w} m (tolerance 1 mm)");
    }
    assert!(worst[4] < 1e-4, "dls worst {} °/30 m", worst[4]);
}

#[test]
fn volve_f4_from_witsml() {
    let o = run_ok(
        &[
            "survey",
            s(&fixture("fixtures/volve/NO_15-9-F-4_trajectory.xml")),
        ],
        None,
    );
    check_volve(&o.stdout);
}

#[test]
fn volve_f4_from_csv_and_standard_input() {
    let csv = fixture("fixtures/volve/F-4_stations.csv");
    let o = run_ok(&["survey", s(&csv)], None);
    check_volve(&o.stdout);
    let bytes = std::fs::read(&csv).unwrap();
    let o2 = run_ok(&["survey", "-"], Some(&bytes));
    assert_eq!(o.stdout, o2.stdout, "standard input reads the same");
    // WITSML and CSV agree to the output's digits.
    let w = run_ok(
        &[
            "survey",
            s(&fixture("fixtures/volve/NO_15-9-F-4_trajectory.xml")),
        ],
        None,
    );
    let (hw, rw) = table(&w.stdout);
    let (hc, rc) = table(&o.stdout);
    assert_eq!(hw, hc);
    let tvd = col(&hw, "tvd");
    for (a, b) in rw.iter().zip(&rc) {
        let d = (a[tvd].parse::<f64>().unwrap() - b[tvd].parse::<f64>().unwrap()).abs();
        assert!(d <= 1.5e-4, "{a:?} vs {b:?}");
    }
}

#[test]
fn feet_and_vertical_section() {
    // A straight hole at 90° inclination towards azimuth 90°: east = md -
    // 1000 after a vertical 1000 ft, and vs along 90° equals east.
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "ft.csv",
        b"md,inc,azi\n1000,0,90\n1000.5,0.5,90\n2000,90,90\n3000,90,90\n",
    );
    let o = run_ok(
        &[
            "survey",
            s(&inp),
            "--md-unit",
            "ft",
            "--vs-azimuth-deg",
            "90",
        ],
        None,
    );
    let (head, rows) = table(&o.stdout);
    assert_eq!(
        head,
        [
            "md",
            "inc_deg",
            "azi_deg",
            "tvd",
            "north",
            "east",
            "dls_deg_100ft",
            "vs"
        ]
    );
    let last = rows.last().unwrap();
    assert_eq!(last[col(&head, "vs")], last[col(&head, "east")]);
    assert_eq!(last[col(&head, "dls_deg_100ft")], "0.000000");
}

#[test]
fn magnetic_azimuths_need_a_declination_and_use_it() {
    let dir = tempdir();
    let inp = write(dir.path(), "m.csv", b"md,inc,azi\n0,0,0\n100,90,10\n");
    let o = run(&["survey", s(&inp), "--azi-ref", "magnetic"], None);
    assert_usage_error(&o, "declination");
    let o = run_ok(
        &[
            "survey",
            s(&inp),
            "--azi-ref",
            "magnetic",
            "--field-nt",
            "50000",
            "--dip-deg",
            "70",
            "--declination-deg",
            "-4",
            "--tool-code",
            "none",
        ],
        None,
    );
    let (head, rows) = table(&o.stdout);
    assert_eq!(rows[1][col(&head, "azi_deg")], "6.000000");
}

#[test]
fn a_correct_output_gives_raw_and_corrected_positions() {
    let dir = tempdir();
    let corrected = dir.path().join("c.csv");
    let sum = dir.path().join("cs.json");
    run_ok(
        &[
            "correct",
            s(&fixture("fixtures/well.csv")),
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "--declination-deg",
            "0",
            "-o",
            s(&corrected),
            "--summary",
            s(&sum),
        ],
        None,
    );
    let out = dir.path().join("s.csv");
    let summary = dir.path().join("s.json");
    run_ok(
        &[
            "survey",
            s(&corrected),
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "--declination-deg",
            "0",
            "--tool-code",
            "none",
            "-o",
            s(&out),
            "--summary",
            s(&summary),
        ],
        None,
    );
    let (head, rows) = table(&std::fs::read(&out).unwrap());
    assert_eq!(rows.len(), 150, "one row per station");
    for c in ["group", "tvd_raw", "north_raw", "east_raw", "shift"] {
        col(&head, c);
    }
    let j = read_json(&summary);
    let g = &j[0];
    assert_eq!(g["group"], "run1");
    assert_eq!(g["stations"], 150);
    assert_eq!(g["source"], "correct_output");
    let shift = g["bottom_hole"]["shift"].as_f64().unwrap();
    assert!(
        shift > 1.0,
        "the correction moves the bottom hole: {shift} m"
    );
    let last = rows.last().unwrap();
    let printed: f64 = last[col(&head, "shift")].parse().unwrap();
    assert!((printed - shift).abs() < 1e-4);
}

/// Runs `survey IN -o out.csv --summary s.json` in a fresh directory with
/// `input` as `name`; asserts the clean failure, that the message names
/// the file and every part, and that nothing was written.
fn fails(name: &str, input: &[u8], extra: &[&str], parts: &[&str]) {
    let dir = tempdir();
    let inp = write(dir.path(), name, input);
    let out = dir.path().join("out.csv");
    let sum = dir.path().join("s.json");
    let mut args = vec!["survey", s(&inp), "-o", s(&out), "--summary", s(&sum)];
    args.extend_from_slice(extra);
    let o = run(&args, None);
    assert_clean_failure(&o);
    assert!(o.stderr.contains(s(&inp)), "names the file: {}", o.stderr);
    for p in parts {
        assert!(o.stderr.contains(p), "message lacks {p:?}:\n{}", o.stderr);
    }
    assert_eq!(listing(dir.path()), [name], "nothing written");
}

#[test]
fn bad_station_csv() {
    fails(
        "a.csv",
        b"md,inc,azi\n0,0,0\n100,10,0\n90,10,0\n",
        &[],
        &["line 4", "column 'md'", "must increase"],
    );
    fails(
        "a.csv",
        b"md,inc,azi\n0,0,0\n0,10,0\n",
        &[],
        &["line 3", "column 'md'", "duplicate md"],
    );
    fails(
        "a.csv",
        b"md,inc,azi\n0,0,0\n100,180.5,0\n",
        &[],
        &["line 3", "column 'inc'", "[0, 180]"],
    );
    fails(
        "a.csv",
        b"md,inc,azi\n0,0,0\n100,-1,0\n",
        &[],
        &["line 3", "column 'inc'"],
    );
    fails(
        "a.csv",
        b"md,inc\n0,0\n",
        &[],
        &["line 1", "no column 'azi' or 'azi_deg'"],
    );
    fails(
        "a.csv",
        b"depth,inc,azi\n0,0,0\n",
        &[],
        &["line 1", "no column 'md'", "--md-column"],
    );
    fails(
        "a.csv",
        b"md,inc,azi\n",
        &[],
        &["line 1", "an empty survey"],
    );
    fails("a.csv", b"", &[], &["empty"]);
    fails(
        "a.csv",
        b"md,inc,azi\n0,0,0\n100,nan,0\n",
        &[],
        &["line 3", "column 'inc'", "not a finite number"],
    );
    fails(
        "a.csv",
        b"md,inc,azi\n0,0,0\n100,1,\n",
        &[],
        &["line 3", "column 'azi'"],
    );
    fails(
        "a.csv",
        b"md,i,a\n0,0,0\n",
        &["--inc-column", "inc"],
        &["no column 'inc'", "--inc-column"],
    );
    fails(
        "a.csv",
        b"md,inc,azi\n0,0,0\n5,1,\xff\n",
        &[],
        &["line 3", "UTF-8"],
    );
}

#[test]
fn bad_witsml() {
    let station = |md: &str, incl: &str, azi: &str| {
        format!(
            "<trajectoryStation uid=\"st1\"><md uom=\"m\">{md}</md><incl uom=\"{incl}\">0.1</incl><azi uom=\"{azi}\">1</azi></trajectoryStation>"
        )
    };
    let doc = |s: &str| {
        format!(
            "<?xml version=\"1.0\"?>\n<trajectorys xmlns=\"http://www.witsml.org/schemas/1series\" version=\"1.4.1.1\">\n<trajectory uid=\"t\">\n{s}\n</trajectory>\n</trajectorys>\n"
        )
    };
    fails(
        "w.xml",
        doc(&station("10", "deg", "rad")).as_bytes(),
        &[],
        &[
            "line 4",
            "element <incl>",
            "uid 'st1'",
            "unit 'deg'",
            "rad, dega",
        ],
    );
    fails(
        "w.xml",
        doc(&format!(
            "{}\n{}",
            station("10", "rad", "rad"),
            station("5", "rad", "rad")
        ))
        .as_bytes(),
        &[],
        &["line 5", "element <md>", "uid 'st1'", "md"],
    );
    fails(
        "w.xml",
        doc("").as_bytes(),
        &[],
        &["no trajectoryStation", "an empty survey"],
    );
    fails(
        "w.xml",
        b"<trajectorys><trajectory>",
        &[],
        &["not well-formed XML"],
    );
    fails(
        "w.xml",
        doc("<trajectoryStation uid=\"x\"><md uom=\"m\">1</md><incl uom=\"rad\">0</incl></trajectoryStation>").as_bytes(),
        &[],
        &["line 4", "uid 'x'", "no <azi> element"],
    );
}

#[test]
fn output_never_overwrites_the_input() {
    let dir = tempdir();
    let inp = write(dir.path(), "a.csv", b"md,inc,azi\n0,0,0\n");
    let o = run(&["survey", s(&inp), "-o", s(&inp)], None);
    assert_clean_failure(&o);
    assert_eq!(std::fs::read(&inp).unwrap(), b"md,inc,azi\n0,0,0\n");
}

#[test]
fn tool_codes_auto_and_the_exclusion_band() {
    let o = run_ok(&["survey", "--list-tool-codes"], None);
    let list = o.stdout_str();
    assert_eq!(list.lines().count(), 26, "{list}");
    assert!(
        list.lines()
            .any(|l| l.starts_with("MWD+IFR1+MS ") && l.contains("Multi-Station"))
    );
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "h.csv",
        b"md,inc,azi\n0,0,0\n500,0,0\n1500,90,90\n2000,90,90\n",
    );
    let o = run(
        &[
            "survey",
            s(&inp),
            "--tool-code",
            "MWD+XYZ",
            "--field-nt",
            "50000",
            "--dip-deg",
            "70",
            "--declination-deg",
            "0",
        ],
        None,
    );
    assert_usage_error(&o, "MWD+XYZ");
    assert!(
        o.stderr.contains("MWD+SRGM+AX"),
        "lists the valid codes: {}",
        o.stderr
    );
    // Horizontal, due (magnetic) east: inside the +AX band, flagged, and
    // MWD+SRGM's terms used there; every number finite.
    let sum = dir.path().join("s.json");
    let o = run_ok(
        &[
            "survey",
            s(&inp),
            "--tool-code",
            "MWD+SRGM+AX",
            "--field-nt",
            "50000",
            "--dip-deg",
            "70",
            "--declination-deg",
            "0",
            "--summary",
            s(&sum),
        ],
        None,
    );
    let (head, rows) = table(&o.stdout);
    let (code, qc) = (col(&head, "tool_code"), col(&head, "qc"));
    let last = rows.last().unwrap();
    assert_eq!(last[code], "MWD+SRGM");
    assert_eq!(last[qc], "ax_exclusion_band");
    assert_eq!(rows[1][code], "MWD+SRGM+AX");
    assert_eq!(rows[1][qc], "pass");
    for r in &rows {
        for c in &r[col(&head, "cov_nn")..=col(&head, "ellipse_azi_deg")] {
            assert!(c.parse::<f64>().unwrap().is_finite(), "{r:?}");
        }
    }
    let j = read_json(&sum);
    assert_eq!(j[0]["ellipse"]["stations_in_exclusion_band"], 2);
    assert_eq!(j[0]["ellipse"]["exclusion_band_fallback"], "MWD+SRGM");
    assert_eq!(j[0]["flagged"][0]["flags"][0], "ax_exclusion_band");
}

#[test]
fn auto_takes_the_correction_from_the_correct_summary() {
    let dir = tempdir();
    let corrected = dir.path().join("c.csv");
    let cs = dir.path().join("cs.json");
    let refr = [
        "--field-nt",
        "50000",
        "--dip-deg",
        "65",
        "--declination-deg",
        "0",
    ];
    let well = fixture("fixtures/well.csv");
    let mut args = vec![
        "correct",
        s(&well),
        "-o",
        s(&corrected),
        "--summary",
        s(&cs),
    ];
    args.extend(refr);
    run_ok(&args, None);
    // Without the summary, auto cannot tell what the correction was.
    let mut args = vec!["survey", s(&corrected)];
    args.extend(refr);
    let o = run(&args, None);
    assert_clean_failure(&o);
    assert!(o.stderr.contains("--correct-summary"), "{}", o.stderr);
    let sum = dir.path().join("s.json");
    args.extend([
        "--correct-summary",
        s(&cs),
        "--summary",
        s(&sum),
        "-o",
        "/dev/null",
    ]);
    run_ok(&args, None);
    let j = read_json(&sum);
    let t = &j[0]["tool_code"];
    assert_eq!(t["code"], "MWD+IFR1+MS");
    assert_eq!(t["correction"], "msa");
    assert!(t["why"].as_str().unwrap().contains("only with IFR"), "{t}");
    let e = &j[0]["ellipse"];
    assert_eq!(e["raw"]["code"], "MWD+SRGM");
    assert!(
        e["corrected"]["semi_major"].as_f64().unwrap() < e["raw"]["semi_major"].as_f64().unwrap()
    );
}
