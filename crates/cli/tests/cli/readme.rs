//! The README's worked numbers, kept honest: the README's own commands run
//! on the shipped fixtures, and every number the worked example states is
//! parsed out of README.md and compared with what the binary gives. A README
//! edit that disagrees with the program, or a change of the program that
//! moves a stated number, fails here.
//!
//! A number printed with d decimals must be the rounding of the measured
//! value (|measured − printed| ≤ ½·10⁻ᵈ); counts must be equal.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::util::tempdir;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn readme() -> String {
    std::fs::read_to_string(root().join("README.md")).expect("README.md")
}

/// Prose with every run of white space (line wraps) as one space.
fn prose(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The text from `start` (which must occur) to the next `end` after it.
fn between<'a>(text: &'a str, start: &str, end: &str) -> &'a str {
    let i = text
        .find(start)
        .unwrap_or_else(|| panic!("README has no {start:?}"));
    let rest = &text[i + start.len()..];
    let j = rest
        .find(end)
        .unwrap_or_else(|| panic!("README: no {end:?} after {start:?}"));
    &rest[..j]
}

/// The body of the first fenced code block after `marker`.
fn code_block_after<'a>(text: &'a str, marker: &str) -> &'a str {
    let after = &text[text
        .find(marker)
        .unwrap_or_else(|| panic!("README has no {marker:?}"))..];
    let open = after.find("```").expect("a code block");
    let body = &after[open..];
    let body = &body[body.find('\n').unwrap() + 1..];
    &body[..body.find("```").expect("the code block ends")]
}

/// The rows of the first Markdown table after `marker`, cells trimmed,
/// without the header and separator rows.
fn table_after(text: &str, marker: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let after = &text[text
        .find(marker)
        .unwrap_or_else(|| panic!("README has no {marker:?}"))..];
    let lines: Vec<&str> = after
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .collect();
    let cells = |l: &str| -> Vec<String> {
        l.trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect()
    };
    assert!(lines.len() > 2, "no table after {marker:?}");
    (
        cells(lines[0]),
        lines[2..].iter().map(|l| cells(l)).collect(),
    )
}

/// Every decimal number in `s`, as its text (a leading `-` or `−` included).
fn numbers(s: &str) -> Vec<&str> {
    let chars: Vec<(usize, char)> = s.char_indices().collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < chars.len() {
        let (start, c) = chars[k];
        let signed =
            (c == '-' || c == '−') && chars.get(k + 1).is_some_and(|d| d.1.is_ascii_digit());
        if c.is_ascii_digit() || signed {
            k += 1;
            while k < chars.len()
                && (chars[k].1.is_ascii_digit()
                    || (chars[k].1 == '.'
                        && chars.get(k + 1).is_some_and(|d| d.1.is_ascii_digit())))
            {
                k += 1;
            }
            let end = chars.get(k).map_or(s.len(), |d| d.0);
            out.push(&s[start..end]);
        } else {
            k += 1;
        }
    }
    out
}

fn first_number(s: &str) -> &str {
    numbers(s)
        .first()
        .copied()
        .unwrap_or_else(|| panic!("no number in {s:?}"))
}

fn parse(text: &str) -> f64 {
    text.replace('−', "-").parse().unwrap()
}

/// `measured` rounds to the printed `text` (½ unit of its last digit).
fn assert_rounds_to(measured: f64, text: &str, what: &str) {
    let decimals = text.split('.').nth(1).map_or(0, str::len);
    let half = 0.5 * 10f64.powi(-(decimals as i32));
    let v = parse(text);
    assert!(
        (measured - v).abs() <= half * (1.0 + 1e-9),
        "README says {what} = {text}, the program gives {measured}"
    );
}

fn assert_count(measured: usize, text: &str, what: &str) {
    assert_eq!(
        text.parse::<usize>().ok(),
        Some(measured),
        "README says {what} = {text}, the program gives {measured}"
    );
}

/// One run of a README command line (after `cargo run … --`), in the
/// repository root, with `-o` and `--summary` redirected into `dir`.
/// Returns the output CSV, the summary JSON and the standard error.
fn run_readme(line: &str, dir: &Path, extra: &[&str]) -> (Vec<u8>, serde_json::Value, String) {
    let args_text = line
        .split_once(" -- ")
        .unwrap_or_else(|| panic!("not a `cargo run -- …` line: {line}"))
        .1;
    let mut args: Vec<String> = Vec::new();
    let (mut out, mut sum) = (None, None);
    let mut it = args_text.split_whitespace();
    while let Some(a) = it.next() {
        match a {
            "-o" | "--summary" => {
                let p = dir.join(it.next().expect("a path"));
                args.push(a.to_string());
                args.push(p.to_str().unwrap().to_string());
                if a == "-o" {
                    out = Some(p);
                } else {
                    sum = Some(p);
                }
            }
            // A table row's method replaces the command's.
            "--method" if extra.contains(&"--method") => {
                it.next();
            }
            _ => args.push(a.to_string()),
        }
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = Command::new(env!("CARGO_BIN_EXE_magfix"))
        .args(&args)
        .current_dir(root())
        .output()
        .expect("run magfix");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "magfix {args:?}: {stderr}");
    let csv = std::fs::read(out.expect("the command has -o")).unwrap();
    let json = serde_json::from_slice(&std::fs::read(sum.expect("--summary")).unwrap()).unwrap();
    (csv, json, stderr)
}

/// The `cargo run` lines of the code block after `marker`.
fn commands_after(text: &str, marker: &str) -> Vec<String> {
    code_block_after(text, marker)
        .lines()
        .filter(|l| l.starts_with("cargo run"))
        .map(str::to_string)
        .collect()
}

/// A CSV as rows of name → text.
fn rows(csv: &[u8]) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_reader(csv);
    let h: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            h.iter()
                .cloned()
                .zip(rec.iter().map(str::to_string))
                .collect()
        })
        .collect()
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

/// The README's scoring: azimuth RMS over the clean rows (truth `outlier`
/// false) against the true azimuth, the noise floor (RMS of
/// `azi_noise_only_deg` against it over the same rows), outliers flagged as
/// noise, clean rows flagged.
struct Scored {
    n_clean: usize,
    rms: f64,
    floor: f64,
    n_outliers: usize,
    caught: usize,
    clean_flagged: usize,
}

fn score(out: &[u8], truth: &[u8]) -> Scored {
    let (o, t) = (rows(out), rows(truth));
    assert_eq!(o.len(), t.len(), "one output row per truth row");
    let (mut se, mut sf) = (0.0, 0.0);
    let mut s = Scored {
        n_clean: 0,
        rms: 0.0,
        floor: 0.0,
        n_outliers: 0,
        caught: 0,
        clean_flagged: 0,
    };
    for (r, tr) in o.iter().zip(&t) {
        let noise = r["noise"] == "true";
        if tr["outlier"] == "true" {
            s.n_outliers += 1;
            s.caught += noise as usize;
            continue;
        }
        s.clean_flagged += noise as usize;
        let truth = parse(&tr["azi_deg"]);
        se += angle_diff(parse(&r["azi_deg"]), truth).powi(2);
        sf += angle_diff(parse(&tr["azi_noise_only_deg"]), truth).powi(2);
        s.n_clean += 1;
    }
    s.rms = (se / s.n_clean as f64).sqrt();
    s.floor = (sf / s.n_clean as f64).sqrt();
    s
}

/// The method of a table row and the options it implies.
fn row_method(cell: &str) -> (String, Vec<&'static str>) {
    let m = cell.split('`').nth(1).expect("a `method` cell").to_string();
    let mut extra = vec!["--method"];
    extra.push(match m.as_str() {
        "none" => "none",
        "paper" => "paper",
        "auto" => "auto",
        "msa" => "msa",
        "short-collar" => "short-collar",
        other => panic!("unknown method {other} in the README"),
    });
    if m == "msa" && cell.contains("(biases)") {
        extra.extend(["--msa-terms", "biases"]);
    }
    (m, extra)
}

/// Every number, string and key the README's summary block shows is the
/// summary's (arrays up to their "…"; numbers to the README's digits).
fn assert_json_shows(readme: &serde_json::Value, actual: &serde_json::Value, path: &str) {
    use serde_json::Value;
    match (readme, actual) {
        (Value::Object(r), Value::Object(a)) => {
            for (k, v) in r {
                let av = a.get(k).unwrap_or_else(|| {
                    panic!("README's summary has {path}.{k}, the program's not")
                });
                assert_json_shows(v, av, &format!("{path}.{k}"));
            }
        }
        (Value::Array(r), Value::Array(a)) => {
            for (i, v) in r.iter().enumerate() {
                if v.as_str() == Some("…") {
                    return;
                }
                assert_json_shows(v, &a[i], &format!("{path}[{i}]"));
            }
            assert_eq!(
                r.len(),
                a.len(),
                "{path}: README shows every element, not all"
            );
        }
        (Value::Number(r), Value::Number(a)) => {
            // Display of an f64 is its shortest round-trip text: the
            // README's digits.
            let text = format!("{}", r.as_f64().unwrap());
            assert_rounds_to(a.as_f64().unwrap(), &text, path);
        }
        _ => assert_eq!(readme, actual, "{path}"),
    }
}

#[test]
fn readme_worked_example_numbers_hold() {
    let text = readme();
    let dir = tempdir();
    let ex = &text[text.find("## Worked example").expect("a worked example")..];
    let cmds = commands_after(ex, "```sh");
    assert_eq!(cmds.len(), 2, "the default and the paper command: {cmds:?}");
    assert!(cmds[1].contains("--method paper"), "{}", cmds[1]);
    let truth = std::fs::read(root().join("fixtures/rotation_truth.csv")).unwrap();

    // The README's two commands, as written.
    let (default_csv, default_json, _) = run_readme(&cmds[0], dir.path(), &[]);
    let (_, paper_json, _) = run_readme(&cmds[1], dir.path(), &[]);

    // "The first rows of `corrected.csv`", byte for byte.
    let shown = code_block_after(ex, "The first rows of `corrected.csv`");
    let n = shown.lines().count();
    let head: Vec<&str> = std::str::from_utf8(&default_csv)
        .unwrap()
        .lines()
        .take(n)
        .collect();
    assert_eq!(
        head,
        shown.lines().collect::<Vec<_>>(),
        "first rows of corrected.csv"
    );

    // "Scored against the truth file (azimuth RMS over the N clean samples;
    // … without interference, F°):" and the table.
    let intro = prose(between(ex, "Scored against the truth file", ":\n"));
    let nums = numbers(&intro);
    let (n_clean, floor) = (nums[0], nums[nums.len() - 1]);
    let (header, table) = table_after(ex, "Scored against the truth file");
    let n_outliers = first_number(&header[3]);
    assert_eq!(table.len(), 3, "{table:?}");
    for row in &table {
        let (m, extra) = row_method(&row[0]);
        let (csv, _, _) = run_readme(&cmds[0], dir.path(), &extra);
        let sc = score(&csv, &truth);
        assert_count(sc.n_clean, n_clean, "clean samples");
        assert_rounds_to(sc.floor, floor, "noise floor");
        assert_count(sc.n_outliers, n_outliers, "outliers");
        assert_rounds_to(sc.rms, first_number(&row[1]), &format!("{m} azimuth RMS"));
        assert_rounds_to(
            sc.rms / sc.floor,
            first_number(&row[2]),
            &format!("{m} × floor"),
        );
        assert_count(
            sc.caught,
            first_number(&row[3]),
            &format!("{m} outliers caught"),
        );
        let flagged = numbers(&row[4]);
        assert_count(sc.clean_flagged, flagged[0], &format!("{m} clean flagged"));
        if let Some(pct) = flagged.get(1) {
            assert_rounds_to(
                100.0 * sc.clean_flagged as f64 / sc.n_clean as f64,
                pct,
                &format!("{m} clean flagged %"),
            );
        }
        if m == "auto" {
            // The table's default row is the README command's output.
            assert_eq!(
                csv, default_csv,
                "the default row is the README's first command"
            );
        }
    }

    // "drags ΔBz to A–B nT; the default fits the scale (S) and finds
    // ΔBz = V ± σ nT (truth T)".
    let para = prose(between(ex, "The paper's chain leaves", "\n\n"));
    let para = para.as_str();
    let range = between(para, "drags ΔBz to", "nT");
    let r = numbers(range);
    let per_group = |v: &serde_json::Value, f: &dyn Fn(&serde_json::Value) -> f64| -> Vec<f64> {
        v.as_array().unwrap().iter().map(f).collect()
    };
    let paper_dbz = per_group(&paper_json, &|g| {
        g["axial"]["delta_bz_nt"].as_f64().unwrap()
    });
    let lo = paper_dbz.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = paper_dbz.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_rounds_to(lo, r[0], "the paper's smallest ΔBz");
    assert_rounds_to(hi, r[1], "the paper's largest ΔBz");
    // "the N % scale error of the soft iron": √det S_xy − 1 of the fixture.
    let params: serde_json::Value = serde_json::from_slice(
        &std::fs::read(root().join("fixtures/rotation_params.json")).unwrap(),
    )
    .unwrap();
    let pct = first_number(between(para, "so the", "% scale error"));
    for gp in params["groups"].as_array().unwrap() {
        let s = &gp["soft_iron"];
        let at = |i: usize, j: usize| s[i][j].as_f64().unwrap();
        let det = at(0, 0) * at(1, 1) - at(0, 1) * at(1, 0);
        assert_rounds_to(
            100.0 * (det.sqrt() - 1.0),
            pct,
            "the soft iron's x–y scale error %",
        );
    }
    let scale = first_number(between(para, "fits the scale", ")"));
    let fitted = between(para, "finds ΔBz =", "nT");
    let f = numbers(fitted);
    let truth_dbz = first_number(between(para, "(truth", ")"));
    for (g, gp) in default_json
        .as_array()
        .unwrap()
        .iter()
        .zip(params["groups"].as_array().unwrap())
    {
        let name = g["group"].as_str().unwrap();
        assert_rounds_to(
            g["radial"]["xy_scale"].as_f64().unwrap(),
            scale,
            &format!("{name} x–y scale"),
        );
        let (dbz, sigma) = (
            g["axial"]["delta_bz_nt"].as_f64().unwrap(),
            g["axial"]["sigma_nt"].as_f64().unwrap(),
        );
        // "V ± σ": within σ of V on every group, σ as printed.
        assert!(
            (dbz - parse(f[0])).abs() <= parse(f[1]),
            "README says ΔBz = {fitted}, {name} has {dbz}"
        );
        assert_rounds_to(sigma, f[1], &format!("{name} σ(ΔBz)"));
        assert_rounds_to(
            gp["hard_iron_nt"][2].as_f64().unwrap(),
            truth_dbz,
            "the truth's ΔBz",
        );
    }

    // The summary block: group azi060 of summary.json.
    let block = code_block_after(ex, "The summary (`summary.json`");
    let shown: serde_json::Value =
        serde_json::from_str(block).expect("the README's summary block is JSON");
    let group = default_json
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["group"] == shown["group"])
        .expect("the README's group");
    assert_json_shows(&shown, group, "summary");
    // "(after correction the N failing rows are the flagged outliers …)"
    let ex_prose = prose(ex);
    let n_fail = first_number(between(&ex_prose, "(after correction the", "failing rows"));
    let group_rows: Vec<_> = rows(&default_csv)
        .into_iter()
        .filter(|r| r["group"] == shown["group"].as_str().unwrap())
        .collect();
    let failing: Vec<_> = group_rows.iter().filter(|r| r["qc"] != "pass").collect();
    assert_count(failing.len(), n_fail, "rows failing QC after correction");
    assert!(
        failing.iter().all(|r| r["noise"] == "true"),
        "every row failing QC after correction is a flagged outlier"
    );
}

#[test]
fn readme_well_numbers_hold() {
    let text = readme();
    let dir = tempdir();
    let ex = &text[text.find("### A well").expect("the well example")..];
    let cmds = commands_after(ex, "```sh");
    assert_eq!(cmds.len(), 1, "{cmds:?}");
    let truth_bytes = std::fs::read(root().join("fixtures/well_truth.csv")).unwrap();
    let truth = rows(&truth_bytes);
    let (header, table) = table_after(ex, "```sh");
    let n_clean = first_number(&header[1]);
    let floor = first_number(&header[2]);
    assert_eq!(table.len(), 4, "{table:?}");
    let mut auto_json = None;
    let mut short_collar_csv = None;
    for row in &table {
        let (m, extra) = row_method(&row[0]);
        let (csv, json, _) = run_readme(&cmds[0], dir.path(), &extra);
        let sc = score(&csv, &truth_bytes);
        assert_count(sc.n_clean, n_clean, "clean stations");
        assert_rounds_to(sc.floor, floor, "noise floor");
        assert_rounds_to(sc.rms, first_number(&row[1]), &format!("{m} azimuth RMS"));
        assert_rounds_to(
            sc.rms / sc.floor,
            first_number(&row[2]),
            &format!("{m} × floor"),
        );
        // "casing stations excluded": "k of n" or "—" (the method has no
        // exclusion: none flagged).
        let out = rows(&csv);
        let disturbed: Vec<usize> = (0..truth.len())
            .filter(|&i| truth[i]["kind"] == "disturbed")
            .collect();
        let excluded = disturbed
            .iter()
            .filter(|&&i| out[i]["qc"].contains("station_excluded"))
            .count();
        let any_excluded = out
            .iter()
            .filter(|r| r["qc"].contains("station_excluded"))
            .count();
        if row[3] == "—" {
            assert_eq!(any_excluded, 0, "{m}: README says —");
        } else {
            let k = numbers(&row[3]);
            assert_count(excluded, k[0], &format!("{m} casing stations excluded"));
            assert_count(disturbed.len(), k[1], "casing stations");
            assert_eq!(any_excluded, excluded, "{m}: only casing stations excluded");
        }
        if m == "auto" {
            // "(MSA, biases + scales + x–y cross-coupling)"
            assert!(
                row[0].contains("biases + scales + x–y cross-coupling"),
                "{}",
                row[0]
            );
            assert_eq!(json[0]["msa"]["terms"], "biases-scales-cross");
            auto_json = Some(json);
        } else if m == "msa" {
            assert_eq!(json[0]["msa"]["terms"], "biases");
        } else if m == "short-collar" {
            short_collar_csv = Some(out);
        }
    }
    // "sz is held at 1 … every other term is `estimable: "yes"` here (e.g.
    // bz = V ± σ nT, sxy = V ± σ)"
    let ex = prose(ex);
    let ex = ex.as_str();
    let auto = auto_json.expect("an auto row");
    let est = auto[0]["msa"]["estimates"].as_array().unwrap();
    assert!(ex.contains("sz is held at 1"));
    assert!(ex.contains("every other term is `estimable: \"yes\"` here"));
    for e in est {
        if e["name"] == "sz" {
            assert!(
                e["estimable"]
                    .as_str()
                    .unwrap()
                    .starts_with("no: held at 1"),
                "{e:?}"
            );
        } else {
            assert_eq!(e["estimable"], "yes", "{e:?}");
        }
    }
    let eg = between(ex, "here (e.g.", ")");
    let mut checked = 0;
    for part in eg.split(',') {
        let (name, rest) = part.split_once('=').expect("name = value ± sigma");
        let name = name.trim();
        let v = numbers(rest);
        let e = est
            .iter()
            .find(|e| e["name"] == name)
            .unwrap_or_else(|| panic!("README names MSA term {name}"));
        assert_rounds_to(e["value"].as_f64().unwrap(), v[0], name);
        assert_rounds_to(e["sigma"].as_f64().unwrap(), v[1], &format!("σ {name}"));
        checked += 1;
    }
    assert!(checked >= 2, "{eg}");
    // "forbidden on the N rows near east–west (M more are in the caution bands)"
    let sc = short_collar_csv.expect("a short-collar row");
    let forbidden = first_number(between(ex, "forbidden on the", "rows"));
    let caution = first_number(between(ex, "east–west (", "more are in the caution"));
    let count = |flag: &str| sc.iter().filter(|r| r["qc"].contains(flag)).count();
    assert_count(count("short_collar_forbidden"), forbidden, "rows forbidden");
    assert_count(
        count("short_collar_caution"),
        caution,
        "rows in the caution bands",
    );
}

/// Runs a README `cargo run -- …` line with every file it names outside
/// `fixtures/` placed in `dir` (the outputs, and the inputs made by the
/// lines before it).
fn run_readme_in(line: &str, dir: &Path) {
    let args: Vec<String> = line
        .split_once(" -- ")
        .unwrap_or_else(|| panic!("not a `cargo run -- …` line: {line}"))
        .1
        .split_whitespace()
        .map(|a| {
            if (a.ends_with(".csv") || a.ends_with(".json")) && !a.starts_with("fixtures/") {
                dir.join(a).to_str().unwrap().to_string()
            } else {
                a.to_string()
            }
        })
        .collect();
    let o = Command::new(env!("CARGO_BIN_EXE_magfix"))
        .args(&args)
        .current_dir(root())
        .output()
        .expect("run magfix");
    assert!(
        o.status.success(),
        "magfix {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn readme_survey_numbers_hold() {
    let text = readme();
    let dir = tempdir();
    let ex = &text[text
        .find("### The definitive survey of the well")
        .expect("the survey example")..];
    let ex = &ex[..ex.find("\n## ").unwrap_or(ex.len())];
    let cmds = commands_after(ex, "```sh");
    assert_eq!(cmds.len(), 3, "{cmds:?}");
    for c in &cmds {
        run_readme_in(c, dir.path());
    }
    let json = |name: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.path().join(name)).unwrap()).unwrap()
    };
    let survey = json("well-survey.json");
    let truth = json("truth-survey.json");
    let bh = &survey[0]["bottom_hole"];
    let t = &truth[0]["bottom_hole"]["corrected"];
    let (_, table) = table_after(ex, "| bottom hole");
    assert_eq!(table.len(), 3);
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let dist = |p: &serde_json::Value| {
        (f(&p["north"]) - f(&t["north"])).hypot(f(&p["east"]) - f(&t["east"]))
    };
    for (row, p) in table.iter().zip([t, &bh["raw"], &bh["corrected"]]) {
        for (k, c) in ["tvd", "north", "east"].iter().enumerate() {
            assert_rounds_to(f(&p[*c]), &row[k + 1], &format!("{} {c}", row[0]));
        }
        if row[4] != "—" {
            assert_rounds_to(dist(p), &row[4], &format!("{} distance", row[0]));
        }
    }
    assert_eq!(survey[0]["tool_code"]["code"], "MWD+IFR1+MS");
    assert!(ex.contains("picks `MWD+IFR1+MS`"));
    let p = prose(ex);
    assert_rounds_to(
        f(&bh["shift"]),
        first_number(between(&p, "moves the bottom hole by", " m")),
        "shift",
    );
    let raw_e = &survey[0]["ellipse"]["raw"];
    assert_eq!(raw_e["code"], "MWD+SRGM");
    let raw_text = numbers(between(&p, "of the raw survey,", ")"));
    assert_rounds_to(f(&raw_e["semi_major"]), raw_text[0], "raw ellipse major");
    assert_rounds_to(f(&raw_e["semi_minor"]), raw_text[1], "raw ellipse minor");
    // The ellipse table: the corrected survey under each code.
    let (_, table) = table_after(ex, "| tool code");
    assert_eq!(table.len(), 3);
    let survey_cmd = &cmds[1];
    for row in &table {
        let code = row[0].trim_matches('`');
        let line =
            format!("{survey_cmd} --tool-code {code}").replace("well-survey.", "code-survey.");
        run_readme_in(&line, dir.path());
        let e = &json("code-survey.json")[0]["ellipse"]["corrected"];
        assert_eq!(e["code"], code);
        assert_rounds_to(f(&e["semi_major"]), &row[1], &format!("{code} major"));
        assert_rounds_to(f(&e["semi_minor"]), &row[2], &format!("{code} minor"));
        assert_rounds_to(f(&e["azimuth_deg"]), &row[3], &format!("{code} azimuth"));
    }
    let inside = first_number(between(&p, "The true bottom hole lies", " m"));
    assert_rounds_to(dist(&bh["corrected"]), inside, "distance from the truth");
}

/// The shared-interference worked example (`fixtures/bench.csv`): the
/// README's command with and without `--shared-interference`, every cell of
/// its table (per group × floor, σ, mean error, the mean's σ) and the
/// agreement test it quotes.
#[test]
fn readme_shared_interference_numbers_hold() {
    let text = readme();
    let dir = tempdir();
    let ex = between(
        &text,
        "#### The shared-iron bench, worked through",
        "### The reference correction",
    );
    let cmds = commands_after(ex, "```sh");
    assert_eq!(cmds.len(), 1, "{cmds:?}");
    assert!(cmds[0].contains(" --shared-interference"), "{}", cmds[0]);
    let truth = std::fs::read(root().join("fixtures/bench_truth.csv")).unwrap();
    let (shared_csv, shared_json, _) = run_readme(&cmds[0], dir.path(), &[]);
    let alone_dir = dir.path().join("alone");
    std::fs::create_dir(&alone_dir).unwrap();
    let alone_cmd = cmds[0].replace(" --shared-interference", "");
    let (alone_csv, alone_json, _) = run_readme(&alone_cmd, &alone_dir, &[]);
    let summary = |j: &serde_json::Value, g: &str| -> serde_json::Value {
        let list = j.get("groups").unwrap_or(j).as_array().expect("groups");
        list.iter()
            .find(|s| s["group"] == g)
            .unwrap_or_else(|| panic!("no group {g}"))
            .clone()
    };
    // Per group: × floor, and the mean signed error against the truth.
    let per_group = |csv_bytes: &[u8]| {
        let (o, t) = (rows(csv_bytes), rows(&truth));
        assert_eq!(o.len(), t.len());
        let mut acc: std::collections::BTreeMap<String, (f64, f64, f64, usize)> =
            Default::default();
        for (r, tr) in o.iter().zip(&t) {
            assert_eq!(r["group"], tr["group"]);
            if tr["outlier"] == "true" {
                continue;
            }
            let truth = parse(&tr["azi_deg"]);
            let e = angle_diff(parse(&r["azi_deg"]), truth);
            let a = acc.entry(r["group"].clone()).or_default();
            a.0 += e * e;
            a.1 += angle_diff(parse(&tr["azi_noise_only_deg"]), truth).powi(2);
            a.2 += e;
            a.3 += 1;
        }
        acc.into_iter()
            .map(|(g, (se, sf, s, n))| (g, ((se / sf).sqrt(), s / n as f64)))
            .collect::<std::collections::BTreeMap<_, _>>()
    };
    let (alone, shared) = (per_group(&alone_csv), per_group(&shared_csv));
    let (header, table) = table_after(ex, "| group");
    assert_eq!(header.len(), 6, "{header:?}");
    assert_eq!(table.len(), alone.len(), "one row per group");
    for row in &table {
        let g = row[0].trim_matches('`');
        let (a, s) = (alone[g], shared[g]);
        assert_rounds_to(a.0, &row[1], &format!("{g} alone × floor"));
        let sa = summary(&alone_json, g)["azimuth_sigma_deg"]
            .as_f64()
            .unwrap();
        assert_rounds_to(sa, first_number(&row[2]), &format!("{g} alone σ"));
        assert_rounds_to(s.0, &row[3], &format!("{g} shared × floor"));
        let mean = row[4].trim_end_matches('°').trim_start_matches('+');
        assert_rounds_to(s.1, mean, &format!("{g} shared mean error"));
        let sj = summary(&shared_json, g);
        let sm = sj["shared_interference"]["azimuth_mean_sigma_deg"]
            .as_f64()
            .unwrap();
        assert_rounds_to(sm, first_number(&row[5]), &format!("{g} mean σ"));
        // What the prose says of the table.
        assert!(s.0 <= 1.05, "{g}: shared {}×", s.0);
        assert!(s.1.abs() <= 3.0 * sm, "{g}: {}° vs σ {sm}°", s.1);
    }
    let p = prose(ex);
    let quoted = numbers(between(&p, "the agreement test accepts (", ";"));
    let a = &summary(&shared_json, "azi030")["shared_interference"]["agreement"];
    assert_rounds_to(a["chi2"].as_f64().unwrap(), quoted[0], "χ²");
    assert_count(a["dof"].as_u64().unwrap() as usize, quoted[1], "dof");
    assert_rounds_to(a["p_value"].as_f64().unwrap(), quoted[2], "p");
    assert_eq!(a["agree"], true);
}
