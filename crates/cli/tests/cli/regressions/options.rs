//! Option values out of their documented range: usage errors (status 2) naming the option, before
//! anything is read or written.

use crate::util::{GOOD, listing, run, s, tempdir, write};

/// Option values outside their documented range were accepted (exit 0 with
/// garbage: `--declination-deg 1e20` gave a constant true azimuth on every
/// row; `--field-nt 1e-320`, `--tol-* 1e300`, `report --max-points 0`), or
/// refused with status 1 (`--field-nt 0`, `--min-inc-deg 91`,
/// `--tol-b-nt=-300`), or taken for an unknown flag (`--tol-g-mg -2.5`).
/// Every one is now a usage error: status 2, clap's message naming the
/// option and its valid range, before any file is read or written.
#[test]
fn every_out_of_range_option_value_is_a_usage_error_naming_the_option() {
    use crate::util::assert_usage_error;
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let inp = s(&inp).to_string();
    let out_dir = tempdir();
    let out = out_dir.path().join("out.csv");
    let out = s(&out).to_string();
    let reference = ["--field-nt", "50000", "--dip-deg", "60"];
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
        (vec!["correct", &inp, "--method", "msa"], "--method msa"),
        (
            vec!["correct", &inp, "--method", "short-collar"],
            "--method short-collar",
        ),
        (vec!["qc", &inp, "--method", "msa"], "--method msa"),
        (
            vec!["qc", &inp, "--method", "short-collar"],
            "--method short-collar",
        ),
        (vec!["report", &inp, "--max-points", "0"], "--max-points"),
        (vec!["report", &inp, "--max-points", "99"], "--max-points"),
        (
            vec!["report", &inp, "--figure-groups", "-1"],
            "--figure-groups",
        ),
        (
            vec!["report", &inp, "--figure-groups", "10001"],
            "--figure-groups",
        ),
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

/// Found by the fuzz driver: `--eps-nt 1e-300` exited 1 with the value
/// printed in hundreds of digits, where every other out-of-range option
/// value is a usage error. A radius below 0.001 nT (far below any
/// magnetometer's resolution) is now out of `--eps-nt`'s range.
#[test]
fn a_tiny_eps_is_a_usage_error() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    for e in ["1e-300", "0.0009"] {
        let o = crate::util::run(
            &[
                "correct",
                s(&inp),
                "--field-nt",
                "50000",
                "--dip-deg",
                "60",
                "--eps-nt",
                e,
            ],
            None,
        );
        crate::util::assert_usage_error(&o, "--eps-nt");
        assert!(o.stderr.len() < 600, "short message: {}", o.stderr);
    }
    let o = crate::util::run(
        &[
            "correct",
            s(&inp),
            "--field-nt",
            "50000",
            "--dip-deg",
            "60",
            "--eps-nt",
            "0.001",
        ],
        None,
    );
    assert_ne!(o.code, Some(2), "0.001 nT is in range: {}", o.stderr);
}
