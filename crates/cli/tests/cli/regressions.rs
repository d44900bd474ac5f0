//! One test per fixed bug.

use crate::util::{run_ok, s, tempdir, write};

/// A record ending exactly at the 1 MiB read-block boundary made the reader
/// hand csv_core an empty slice, which it takes for the end of the input: the
/// rest of the file was silently dropped.
#[test]
fn record_ending_on_a_read_block_boundary_keeps_the_rest_of_the_file() {
    const BLOCK: usize = 1 << 20;
    let header = "gx,gy,gz,bx,by,bz,pad\n";
    let row = |pad: usize| format!("0.5,0,0.8660254,20000,1000,40000,{}\n", "x".repeat(pad));
    let mut text = String::from(header);
    let base = row(0).len();
    // Rows of 64 bytes until the next one would pass the boundary, then one
    // row padded to end exactly on it, then more rows after it.
    while text.len() + 2 * 64 <= BLOCK {
        text.push_str(&row(64 - base));
    }
    let last = BLOCK - text.len();
    assert!(last >= base);
    text.push_str(&row(last - base));
    assert_eq!(
        text.len(),
        BLOCK,
        "a record must end exactly at the boundary"
    );
    for _ in 0..1000 {
        text.push_str(&row(3));
    }
    let n_rows = text.lines().count() - 1;
    let dir = tempdir();
    let input = write(dir.path(), "in.csv", text.as_bytes());
    let out = run_ok(&["correct", s(&input), "--method", "none"], None);
    let n_out = out
        .stdout
        .split(|&b| b == b'\n')
        .filter(|l| !l.is_empty())
        .count()
        - 1;
    assert_eq!(n_out, n_rows, "every input row must come out");
}

/// Warnings went out with `eprintln!`, which panics when standard error is a
/// closed pipe (`magfix correct … 2>&1 | head -1`): the run died before the
/// output was put in place. Messages now ignore a failing standard error.
#[test]
fn a_closed_standard_error_does_not_abort_the_run() {
    use std::process::{Command, Stdio};
    let dir = tempdir();
    // A header-only file: the run warns, then writes the header.
    let inp = write(dir.path(), "in.csv", b"gx,gy,gz,bx,by,bz\n");
    let out = dir.path().join("out.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_magfix"))
        .args(["correct", s(&inp), "-o", s(&out), "--method", "none"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the child writes its warning.
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("gx,gy,gz,bx,by,bz,inc_deg,"), "{text}");
}

/// `magfix qc … | head -1` and `magfix reference … | head -1`: `println!`
/// panicked ("failed printing to stdout") when the reader had gone. A
/// closed standard output now ends the output quietly.
#[test]
fn a_closed_standard_output_ends_qc_and_reference_quietly() {
    use std::process::{Command, Stdio};
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "in.csv",
        b"gx,gy,gz,bx,by,bz\n0.1,-0.5,0.86,20000,100,40000\n",
    );
    let runs: [&[&str]; 2] = [
        &[
            "qc",
            s(&inp),
            "--method",
            "none",
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
        ],
        &[
            "reference",
            "--lat",
            "57",
            "--lon",
            "3",
            "--date",
            "2026-06-01",
        ],
    ];
    for args in runs {
        let mut child = Command::new(env!("CARGO_BIN_EXE_magfix"))
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// Option values outside their documented range were accepted (exit 0 with
/// garbage: `--declination-deg 1e20` gave a constant true azimuth on every
/// row; `--field-nt 1e-320`, `--tol-* 1e300`, `report --max-points 0`), or
/// refused with status 1 (`--field-nt 0`, `--min-inc-deg 91`,
/// `--tol-b-nt=-300`), or taken for an unknown flag (`--tol-g-mg -2.5`).
/// Every one is now a usage error: status 2, clap's message naming the
/// option and its valid range, before any file is read or written.
#[test]
fn every_out_of_range_option_value_is_a_usage_error_naming_the_option() {
    use crate::util::{GOOD, assert_usage_error, listing, run};
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let inp = s(&inp).to_string();
    let out_dir = tempdir();
    let out = out_dir.path().join("out.csv");
    let out = s(&out).to_string();
    let reference = ["--field-nt", "50000", "--dip-deg", "60"];
    let model = ["--lat", "58", "--lon", "2", "--date", "2026-01-01"];
    // (the arguments after the input, the option the message must name)
    let survey_cases: &[(&[&str], &str)] = &[
        (&["--declination-deg", "1e20"], "--declination-deg"),
        (&["--declination-deg", "-180.5"], "--declination-deg"),
        (
            &["--grid-convergence-deg", "1e20"],
            "--grid-convergence-deg",
        ),
        (&["--grid-convergence-deg", "nan"], "--grid-convergence-deg"),
        (&["--tol-g-mg", "1e300"], "--tol-g-mg"),
        (&["--tol-g-mg", "-2.5"], "--tol-g-mg"),
        (&["--tol-g-mg", "0"], "--tol-g-mg"),
        (&["--tol-b-nt=-300"], "--tol-b-nt"),
        (&["--tol-b-nt", "1e300"], "--tol-b-nt"),
        (&["--tol-dip-deg", "1e300"], "--tol-dip-deg"),
        (&["--tol-dip-deg", "inf"], "--tol-dip-deg"),
        (&["--min-inc-deg", "91"], "--min-inc-deg"),
        (&["--min-inc-deg", "90"], "--min-inc-deg"),
        (&["--min-inc-deg", "-1"], "--min-inc-deg"),
        (&["--min-samples", "0"], "--min-samples"),
        (&["--min-samples", "-3"], "--min-samples"),
        (&["--min-samples", "1e12"], "--min-samples"),
        (&["--threads", "0"], "--threads"),
        (&["--threads", "100000"], "--threads"),
        (&["--eps-nt=-5"], "--eps-nt"),
        (&["--eps-nt", "-5"], "--eps-nt"),
        (&["--eps-nt", "1e300"], "--eps-nt"),
    ];
    let reference_cases: &[(&[&str], &str)] = &[
        (&["--field-nt", "1e-320", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "1e23", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "0", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "-1", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "999", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "50000", "--dip-deg", "91"], "--dip-deg"),
        (&["--field-nt", "50000", "--dip-deg", "-90.01"], "--dip-deg"),
        (
            &["--lat", "91", "--lon", "2", "--date", "2026-01-01"],
            "--lat",
        ),
        (
            &["--lat", "58", "--lon", "-181", "--date", "2026-01-01"],
            "--lon",
        ),
        (
            &["--lat", "58", "--lon", "2", "--date", "2031-01-01"],
            "--date",
        ),
        (
            &["--lat", "58", "--lon", "2", "--date", "1899-12-31"],
            "--date",
        ),
        (
            &["--lat", "58", "--lon", "2", "--date", "2026-02-30"],
            "--date",
        ),
        (
            &[
                "--lat",
                "58",
                "--lon",
                "2",
                "--date",
                "2026-01-01",
                "--altitude-m",
                "1e9",
            ],
            "--altitude-m",
        ),
        (
            &[
                "--lat",
                "58",
                "--lon",
                "2",
                "--date",
                "2015-01-01",
                "--model",
                "wmm2025",
            ],
            "--date",
        ),
        // Combinations.
        (&["--declination-deg", "3"], "--declination-deg"),
        (&["--grid-convergence-deg", "1"], "--grid-convergence-deg"),
    ];
    let mut cases: Vec<Vec<String>> = Vec::new();
    let mut names: Vec<&str> = Vec::new();
    for cmd in ["correct", "qc", "report"] {
        for (extra, name) in survey_cases {
            let mut a = vec![cmd, inp.as_str(), "--method", "none"];
            a.extend(reference);
            a.extend(*extra);
            cases.push(a.iter().map(|x| x.to_string()).collect());
            names.push(name);
        }
        for (extra, name) in reference_cases {
            let mut a = vec![cmd, inp.as_str(), "--method", "none"];
            a.extend(*extra);
            cases.push(a.iter().map(|x| x.to_string()).collect());
            names.push(name);
        }
    }
    let mut others: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["qc", &inp, "--fail-on-qc", "--method", "none"],
            "--fail-on-qc",
        ),
        (vec!["report", &inp, "--max-points", "0"], "--max-points"),
        (vec!["report", &inp, "--max-points", "99"], "--max-points"),
        (
            vec![
                "reference",
                "--lat",
                "-91",
                "--lon",
                "0",
                "--date",
                "2026-01-01",
            ],
            "--lat",
        ),
        (
            vec![
                "reference",
                "--lat",
                "0",
                "--lon",
                "1e20",
                "--date",
                "2026-01-01",
            ],
            "--lon",
        ),
        (
            vec![
                "reference",
                "--lat",
                "0",
                "--lon",
                "0",
                "--date",
                "2026-01-01",
                "--altitude-m",
                "-20000",
            ],
            "--altitude-m",
        ),
        (
            vec![
                "reference",
                "--lat",
                "0",
                "--lon",
                "0",
                "--date",
                "June 1st",
            ],
            "--date",
        ),
    ];
    let sim: &[(&str, &[&str], &str)] = &[
        ("rotation", &["--bursts", "1000000000"], "--bursts"),
        (
            "rotation",
            &["--toolface-step-deg", "0.001"],
            "--toolface-step-deg",
        ),
        (
            "rotation",
            &["--toolface-step-deg", "0"],
            "--toolface-step-deg",
        ),
        (
            "rotation",
            &["--samples-per-station", "0"],
            "--samples-per-station",
        ),
        (
            "rotation",
            &["--samples-per-station", "100000"],
            "--samples-per-station",
        ),
        ("rotation", &["--inc-deg", "0"], "--inc-deg"),
        ("rotation", &["--inc-deg", "180"], "--inc-deg"),
        ("rotation", &["--azimuths-deg", "30,400"], "--azimuths-deg"),
        (
            "rotation",
            &["--toolface-start-deg", "1e300"],
            "--toolface-start-deg",
        ),
        ("rotation", &["--noise-nt=-1"], "--noise-nt"),
        ("rotation", &["--noise-nt", "1e300"], "--noise-nt"),
        ("rotation", &["--noise-g", "5"], "--noise-g"),
        ("rotation", &["--spike-fraction", "1.5"], "--spike-fraction"),
        ("rotation", &["--spike-nt", "4000,800"], "--spike-nt"),
        ("rotation", &["--burst-nt", "0,1e300"], "--burst-nt"),
        ("rotation", &["--burst-len", "0"], "--burst-len"),
        ("rotation", &["--field-nt", "1e23"], "--field-nt"),
        ("rotation", &["--field-nt", "0"], "--field-nt"),
        ("rotation", &["--dip-deg", "95"], "--dip-deg"),
        (
            "rotation",
            &["--hard-iron-nt", "1e300,0,0"],
            "--hard-iron-nt",
        ),
        (
            "rotation",
            &["--hard-iron-random", "--hard-iron-radial-max-nt", "-5"],
            "--hard-iron-radial-max-nt",
        ),
        (
            "rotation",
            &["--hard-iron-axial-range-nt", "100,-100"],
            "--hard-iron-axial-range-nt",
        ),
        (
            "rotation",
            &["--soft-iron-scale", "0,1"],
            "--soft-iron-scale",
        ),
        (
            "rotation",
            &["--soft-iron-cross", "0.9"],
            "--soft-iron-cross",
        ),
        ("rotation", &["--seed", "-1"], "--seed"),
        ("well", &["--stations", "50000000"], "--stations"),
        ("well", &["--stations", "0"], "--stations"),
        ("well", &["--runs", "0"], "--runs"),
        ("well", &["--runs", "151"], "--runs"),
        ("well", &["--md-step-m", "0"], "--md-step-m"),
        ("well", &["--md-start-m", "-5"], "--md-start-m"),
        (
            "well",
            &["--build-deg-per-30m", "100"],
            "--build-deg-per-30m",
        ),
        (
            "well",
            &["--turn-deg-per-30m", "-1e300"],
            "--turn-deg-per-30m",
        ),
        ("well", &["--start-inc-deg", "181"], "--start-inc-deg"),
        ("well", &["--max-inc-deg", "-1"], "--max-inc-deg"),
        ("well", &["--start-azi-deg", "360"], "--start-azi-deg"),
        (
            "well",
            &["--disturbed-stations", "10", "--disturbed-start", "145"],
            "--disturbed-start",
        ),
        (
            "well",
            &["--disturbed-ned-nt", "0,0,1e300"],
            "--disturbed-ned-nt",
        ),
        (
            "well",
            &["--stations", "5", "--bursts", "5", "--burst-len", "2"],
            "--bursts",
        ),
    ];
    for (geometry, extra, name) in sim {
        let mut a = vec!["simulate", geometry, "-o", out.as_str()];
        a.extend(*extra);
        others.push((a, name));
    }
    for (a, name) in others {
        cases.push(a.iter().map(|x| x.to_string()).collect());
        names.push(name);
    }
    assert!(cases.len() > 150, "{} cases", cases.len());
    for (a, name) in cases.iter().zip(names) {
        let args: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = run(&args, None);
        assert_eq!(o.code, Some(2), "magfix {args:?}: {}", o.stderr);
        assert_usage_error(&o, name);
        assert!(
            o.stderr.contains("valid: ") || o.stderr.contains("Usage: magfix"),
            "magfix {args:?}: the range or the usage line: {}",
            o.stderr
        );
    }
    assert!(listing(out_dir.path()).is_empty(), "nothing written");
}

/// Short-collar's per-row results named the row by its index inside the
/// group (0 for the first row of every group), not by its data row in the
/// file like every other message: `per_station[k][0]` is now the data row
/// (file line − 2), so the second group's first row is 4, not 0.
#[test]
fn short_collar_rows_are_file_rows_not_group_indexes() {
    use crate::util::{read_json, run_ok};
    let dir = tempdir();
    // Inclination 30.7°, azimuth 48.9°: outside the forbidden bands.
    let row = "0.1,-0.5,0.86,20000,100,40000";
    let mut text = String::from("group,gx,gy,gz,bx,by,bz\n");
    for g in ["A", "B"] {
        for _ in 0..4 {
            text.push_str(&format!("{g},{row}\n"));
        }
    }
    let inp = write(dir.path(), "in.csv", text.as_bytes());
    let sum = dir.path().join("s.json");
    let out = dir.path().join("out.csv");
    run_ok(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&out),
            "--summary",
            s(&sum),
            "--method",
            "short-collar",
            "--field-nt",
            "50000",
            "--dip-deg",
            "60",
        ],
        None,
    );
    let v = read_json(&sum);
    for (g, first) in [(0, 0.0), (1, 4.0)] {
        let per = v[g]["short_collar"]["per_station"].as_array().unwrap();
        let rows: Vec<f64> = per.iter().map(|p| p[0].as_f64().unwrap()).collect();
        let want: Vec<f64> = (0..4).map(|k| first + f64::from(k)).collect();
        assert_eq!(rows, want, "group {g}");
    }
}
