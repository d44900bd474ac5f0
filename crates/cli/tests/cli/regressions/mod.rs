//! One regression test per fixed bug of the binary, in the file of its topic.
//! A new one goes in the file for its topic (a new file for a new topic);
//! helpers shared by several files are below.

mod batches;
mod frames;
mod input;
mod msa_short_collar;
mod options;
mod outputs;
mod report;
mod shared_interference;
mod split_runs;
mod survey;
mod units;

use crate::util::{run_ok, s, tempdir, write};

// ---- Helpers shared by several files ----------------------------------

/// The added cells (the last 15) of every output row.
fn added_cells(out: &[u8]) -> Vec<Vec<String>> {
    String::from_utf8_lossy(out)
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let n = magfix_cli::output::ADDED_COLUMNS.len();
            c[c.len() - n..].iter().map(|s| s.to_string()).collect()
        })
        .collect()
}

fn fixture_text(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(name),
    )
    .unwrap()
}

/// Runs `magfix correct` (default method) on `csv`; the added cells, the
/// summary and standard error.
fn correct_frame(csv: &str, extra: &[&str]) -> (Vec<Vec<String>>, serde_json::Value, String) {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let sum = dir.path().join("s.json");
    let mut args = vec![
        "correct",
        s(&inp),
        "--summary",
        s(&sum),
        "--field-nt",
        "50000",
        "--dip-deg",
        "65",
    ];
    args.extend_from_slice(extra);
    let o = run_ok(&args, None);
    (
        added_cells(&o.stdout),
        crate::util::read_json(&sum),
        o.stderr,
    )
}

/// Runs `magfix ARGS` and kills it after `secs` seconds: a hang fails the
/// test instead of stalling the suite.
fn run_with_deadline(args: &[&str], secs: u64) -> crate::util::Out {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_magfix"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(secs) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("magfix {args:?} did not finish within {secs} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    crate::util::Out {
        code: o.status.code(),
        stdout: o.stdout,
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

/// The numbers of an SVG or HTML text that are not finite (`inf`, `NaN`
/// as attribute values or text).
fn non_finite_tokens(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == '.'))
        .filter(|t| {
            let t = t.trim_start_matches('-');
            t.eq_ignore_ascii_case("inf") || t.eq_ignore_ascii_case("nan") || t == "infinity"
        })
        .map(str::to_string)
        .collect()
}
