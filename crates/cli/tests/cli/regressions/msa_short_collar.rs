//! MSA and short-collar: per-row results named by file row, excluded stations named by their label,
//! and each row's stated azimuth σ.

use super::fixture_text;
use crate::util::{read_json, run_ok, s, tempdir, write};

/// Short-collar's per-row results named the row by its index inside the
/// group (0 for the first row of every group), not by its data row in the
/// file like every other message: `per_station[k][0]` is now the data row
/// (file line − 2), so the second group's first row is 4, not 0.
#[test]
fn short_collar_rows_are_file_rows_not_group_indexes() {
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
    for (g, first) in [(0, 0), (1, 4)] {
        let per = v[g]["short_collar"]["per_row"].as_array().unwrap();
        let rows: Vec<u64> = per.iter().map(|p| p["row"].as_u64().unwrap()).collect();
        let want: Vec<u64> = (0..4).map(|k| first + k).collect();
        assert_eq!(rows, want, "group {g}");
    }
}

/// An MSA-excluded station was "station starting at data row N (line N+2)",
/// a sentence built by the library (which knows neither labels nor lines);
/// the summary now holds the station id and its first data row, and the
/// report names the station by the file's label.
#[test]
fn excluded_stations_are_named_by_their_label() {
    let dir = tempdir();
    // The well fixture with its station labels renamed ST-<n>.
    let text = fixture_text("well.csv");
    let mut csv = String::new();
    for (i, l) in text.lines().enumerate() {
        let mut c: Vec<String> = l.split(',').map(String::from).collect();
        if i > 0 {
            c[1] = format!("ST-{}", c[1]);
        }
        csv.push_str(&c.join(","));
        csv.push('\n');
    }
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let html = dir.path().join("r.html");
    let sum = dir.path().join("s.json");
    let out = dir.path().join("o.csv");
    let reference = ["--field-nt", "50000", "--dip-deg", "65"];
    let mut args = vec!["correct", s(&inp), "-o", s(&out), "--summary", s(&sum)];
    args.extend(reference);
    run_ok(&args, None);
    let v = read_json(&sum);
    let ex = v[0]["msa"]["excluded_stations"].as_array().unwrap();
    let got: Vec<(u64, u64)> = ex
        .iter()
        .map(|x| {
            (
                x["station"].as_u64().unwrap(),
                x["first_data_row"].as_u64().unwrap(),
            )
        })
        .collect();
    // The casing stations 40–42: one sample each, ids in order of appearance.
    assert_eq!(got, [(40, 40), (41, 41), (42, 42)]);
    let mut args = vec!["report", s(&inp), "-o", s(&html)];
    args.extend(reference);
    run_ok(&args, None);
    let page = std::fs::read_to_string(&html).unwrap();
    for k in 40..=42 {
        let want = format!("station &#39;ST-{k}&#39; from data row {k} (");
        assert!(page.contains(&want), "{want}");
    }
    assert!(!page.contains("station starting at"));
}

/// Issue 14 §4: MSA and short-collar state each row's azimuth σ in the
/// `azi_sigma_deg` column; methods without a per-station σ leave it empty;
/// the cell is empty where the azimuth is (forbidden short-collar rows keep
/// their raw azimuth and state no σ; nor do stations MSA excluded as
/// disturbed). On the well fixture the stated σ covers the error: ≥ 95 % of
/// the clean rows within 3σ of the truth (the rows share one bias and one
/// reference error, so they are not independent draws and no binomial
/// bound applies; 95 % is a floor for a σ that is not far too small —
/// the seeded coverage test is crates/fit/tests/short_collar_sigma.rs).
#[test]
fn msa_and_short_collar_state_a_per_row_azimuth_sigma() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let well = root.join("fixtures/well.csv");
    let truth = std::fs::read_to_string(root.join("fixtures/well_truth.csv")).unwrap();
    let mut t = truth.lines();
    let th: Vec<&str> = t.next().unwrap().split(',').collect();
    let col = |n: &str| th.iter().position(|c| *c == n).unwrap();
    let (ta, tk) = (col("azi_deg"), col("kind"));
    let truth: Vec<(f64, bool)> = t
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[ta].parse().unwrap(), c[tk] == "none")
        })
        .collect();
    let dir = tempdir();
    for (method, stated) in [
        ("msa", true),
        ("short-collar", true),
        ("auto", true),
        ("paper", false),
        ("none", false),
    ] {
        let out = dir.path().join(format!("{method}.csv"));
        crate::util::run_ok(
            &[
                "correct",
                well.to_str().unwrap(),
                "--method",
                method,
                "--field-nt",
                "50000",
                "--dip-deg",
                "65",
                "-o",
                s(&out),
            ],
            None,
        );
        let text = std::fs::read_to_string(&out).unwrap();
        let mut lines = text.lines();
        let h: Vec<&str> = lines.next().unwrap().split(',').collect();
        let at = |n: &str| h.iter().position(|c| *c == n).unwrap();
        let (ia, is, iq) = (at("azi_deg"), at("azi_sigma_deg"), at("qc"));
        let (mut n, mut within, mut with_sigma) = (0, 0, 0);
        let mut zz = Vec::new();
        for (l, (truth_azi, clean)) in lines.zip(&truth) {
            let c: Vec<&str> = l.split(',').collect();
            assert!(!c[is].contains("NaN") && !c[is].contains("inf"), "{l}");
            if !stated || c[ia].is_empty() {
                assert_eq!(c[is], "", "{method}: {l}");
                continue;
            }
            if c[iq].contains("short_collar_forbidden") || c[iq].contains("station_excluded") {
                assert_eq!(c[is], "", "{method}: {l}");
                continue;
            }
            let sigma: f64 = c[is].parse().unwrap();
            assert!(sigma > 0.0 && sigma < 10.0, "{method}: {l}");
            with_sigma += 1;
            if *clean {
                let a: f64 = c[ia].parse().unwrap();
                let e = (a - truth_azi + 540.0).rem_euclid(360.0) - 180.0;
                n += 1;
                within += usize::from(e.abs() <= 3.0 * sigma);
                zz.push(e / sigma);
            }
        }
        if stated {
            // The well turns into the forbidden band: 67 rows of 150 corrected by
            // short-collar.
            assert!(with_sigma > 60, "{method}: {with_sigma} rows with a σ");
            let frac = within as f64 / n as f64;
            eprintln!(
                "{method}: {:.1} % of {n} clean rows within 3σ",
                100.0 * frac
            );
            assert!(frac >= 0.95, "{method}: {:.1} % within 3σ", 100.0 * frac);
            // Against inflation (a σ so large that everything is covered):
            // for a correct σ the RMS of error ÷ σ over the rows is 1. The
            // rows share one correction error, so on this one well it is one
            // draw, not an average; measured 1.04 (short-collar), 0.81 (auto)
            // and 0.46 (msa: biases only, whose a-posteriori noise absorbs
            // the fixture's unmodelled 1 % soft iron, so its σ is honestly
            // large). The floor 0.3 fails a σ more than 3.3× a correct one
            // on every row (e.g. degrees taken for radians, 57×).
            let rms = (zz.iter().map(|z| z * z).sum::<f64>() / zz.len() as f64).sqrt();
            eprintln!("{method}: RMS of error/σ {rms:.2}");
            assert!(rms >= 0.3, "{method}: RMS of error/σ {rms:.2}: σ inflated");
        }
    }
}
