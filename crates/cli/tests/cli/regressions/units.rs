//! Units of G and B (issue 10): detected per group (µT, gauss, milli-g) or given, converted to the
//! nT and g originals, and refused when no unit is plausible.

use super::{correct_frame, fixture_text};
use crate::util::{run_ok, s, tempdir, write};

/// `text` (a decimal number) divided by 10^`k`, exactly, as text: the
/// fixtures converted to another unit carry the same digits.
fn shift_decimal(text: &str, k: usize) -> String {
    let (sign, digits) = match text.strip_prefix('-') {
        Some(d) => ("-", d),
        None => ("", text),
    };
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    let all = format!("{}{int}{frac}", "0".repeat(k + 1));
    let point = all.len() - frac.len() - k;
    let (i, f) = all.split_at(point);
    let i = i.trim_start_matches('0');
    format!("{sign}{}.{f}", if i.is_empty() { "0" } else { i })
}

#[test]
fn shift_decimal_is_exact() {
    assert_eq!(shift_decimal("19232.198", 3), "19.232198");
    assert_eq!(shift_decimal("-5840.868", 5), "-0.05840868");
    assert_eq!(shift_decimal("-0.0005865", 3), "-0.0000005865");
    assert_eq!(shift_decimal("47329", 3), "47.329");
}

/// A fixture with the columns named in `cols` divided by 10^`k`.
fn convert_fixture(name: &str, cols: &[&str], k: usize) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name);
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let idx: Vec<usize> = header
        .split(',')
        .enumerate()
        .filter(|(_, h)| cols.contains(h))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(idx.len(), cols.len(), "{name}: columns {cols:?}");
    let mut out = format!("{header}\n");
    for l in lines {
        let cells: Vec<String> = l
            .split(',')
            .enumerate()
            .map(|(i, c)| {
                if idx.contains(&i) {
                    shift_decimal(c, k)
                } else {
                    c.to_string()
                }
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// Runs `magfix correct` (default method) on `csv` with `extra` options;
/// returns the added cells and the summary.
fn correct_text(csv: &str, extra: &[&str]) -> (Vec<Vec<String>>, serde_json::Value) {
    let (cells, summary, _) = correct_frame(csv, extra);
    (cells, summary)
}

/// B in µT or gauss was taken for nT: MSA "corrected" bx by −4470 nT, every
/// row failed QC, and the run exited 0 without a word. The unit is now
/// detected per group from the median |B| (or given with --b-unit) and the
/// readings converted to nT: every added column — azimuths, the nT `_corr`
/// columns, b_total, qc — is the nT original's, to the printed digit.
#[test]
fn b_in_microtesla_or_gauss_is_detected_and_converted_to_nt() {
    for fixture in ["well.csv", "rotation.csv"] {
        let (want, want_sum) = correct_text(&fixture_text(fixture), &[]);
        assert_eq!(want_sum[0]["b_unit"], "nt");
        for (k, unit) in [(3, "ut"), (5, "gauss")] {
            let csv = convert_fixture(fixture, &["bx", "by", "bz"], k);
            for given in [None, Some(unit)] {
                let extra: Vec<&str> = given.map_or(vec![], |u| vec!["--b-unit", u]);
                let (got, sum) = correct_text(&csv, &extra);
                assert_eq!(got, want, "{fixture} in {unit} ({given:?})");
                for (g, w) in sum
                    .as_array()
                    .unwrap()
                    .iter()
                    .zip(want_sum.as_array().unwrap())
                {
                    assert_eq!(g["b_unit"], unit, "{fixture}");
                    // The fit is the nT original's: same terms, values to
                    // rounding (the µT digits × 1000 are not always the nT
                    // double to the last bit).
                    for key in ["msa", "axial", "radial", "qc_before", "qc_after", "n_noise"] {
                        json_close(&g[key], &w[key], &format!("{fixture} in {unit}: {key}"));
                    }
                }
            }
        }
    }
}

/// G in milli-g (median |G| ≈ 1000) was refused ("give --g-unit g|mps2").
/// It is now detected, and `--g-unit mg` says it; everything but the
/// g_total column (printed in the input's unit) equals the g original.
#[test]
fn g_in_milli_g_is_detected_and_accepted() {
    for fixture in ["well.csv", "rotation.csv"] {
        let (want, _) = correct_text(&fixture_text(fixture), &[]);
        // G × 1000, exactly (moving the decimal point of each cell).
        let csv: String = fixture_text(fixture)
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let c: Vec<String> = l
                    .split(',')
                    .enumerate()
                    .map(|(j, c)| {
                        if i > 0 && (3..6).contains(&j) {
                            times_1000(c)
                        } else {
                            c.to_string()
                        }
                    })
                    .collect();
                format!("{}\n", c.join(","))
            })
            .collect();
        for given in [None, Some("mg")] {
            let extra: Vec<&str> = given.map_or(vec![], |u| vec!["--g-unit", u]);
            let (got, sum) = correct_text(&csv, &extra);
            assert!(sum.as_array().unwrap().iter().all(|g| g["g_unit"] == "mg"));
            assert_eq!(got.len(), want.len());
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                for c in (0..15).filter(|&c| c != 9) {
                    assert_eq!(g[c], w[c], "{fixture} row {i} column {c}");
                }
                let (g9, w9): (f64, f64) = (g[9].parse().unwrap(), w[9].parse().unwrap());
                assert!(
                    (g9 - 1000.0 * w9).abs() <= 0.0005 + 1000.0 * 0.0000005,
                    "{fixture} row {i}"
                );
            }
        }
    }
}

/// `a` and `b` are the same JSON, numbers within 1e-9 relative.
fn json_close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0),
                "{at}: {x} vs {y}"
            );
        }
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                json_close(x, y, &format!("{at}[{i}]"));
            }
        }
        (Object(x), Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, v) in x {
                json_close(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// `text` × 1000, exactly (the fixtures' G columns have 7 decimals).
fn times_1000(text: &str) -> String {
    let (sign, digits) = match text.strip_prefix('-') {
        Some(d) => ("-", d),
        None => ("", text),
    };
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    let frac = format!("{frac}000");
    let (head, tail) = frac.split_at(3);
    let int = format!("{int}{head}");
    let int = int.trim_start_matches('0');
    format!("{sign}{}.{tail}", if int.is_empty() { "0" } else { int })
}

/// A |B| in no unit's window (median 1000: between µT and nT) is refused,
/// naming the group, the median and the way out; nothing is written.
#[test]
fn b_in_no_plausible_unit_is_refused_with_the_median() {
    let dir = tempdir();
    // The well with B divided by 50: median |B| ≈ 1000.
    let text = fixture_text("well.csv");
    let mut csv = String::new();
    for (i, l) in text.lines().enumerate() {
        if i == 0 {
            csv.push_str(l);
        } else {
            let c: Vec<String> = l
                .split(',')
                .enumerate()
                .map(|(j, c)| {
                    if j >= 6 {
                        format!("{:.5}", c.parse::<f64>().unwrap() / 50.0)
                    } else {
                        c.to_string()
                    }
                })
                .collect();
            csv.push_str(&c.join(","));
        }
        csv.push('\n');
    }
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let out = dir.path().join("out.csv");
    let o = crate::util::run(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&out),
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
        ],
        None,
    );
    crate::util::assert_clean_failure(&o);
    assert!(
        o.stderr.contains("group 'run1'") && o.stderr.contains("unit of B"),
        "{}",
        o.stderr
    );
    let median: f64 = o
        .stderr
        .split("median |B| = ")
        .nth(1)
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((median - 1000.0).abs() < 10.0, "{}", o.stderr);
    assert!(o.stderr.contains("--b-unit nt|ut|gauss"), "{}", o.stderr);
    assert!(!out.exists());
    // Saying the unit runs it (the user's word is taken) where the readings
    // are within the physical bounds: 1000 nT is (1000 µT = 10⁶ nT is not,
    // see `huge_readings_are_errors_naming_line_and_column`).
    let o = run_ok(
        &["correct", s(&inp), "--b-unit", "nt", "--method", "none"],
        None,
    );
    assert!(o.ok());
    // A bad --b-unit value is a usage error.
    let o = crate::util::run(&["correct", s(&inp), "--b-unit", "tesla"], None);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
}
