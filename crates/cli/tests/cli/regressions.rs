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

/// `magfix report` hung at 100 % CPU when `md` spanned ±1.7e308: the axis
/// span overflowed to infinity and plotters' tick generation never ended.
/// Every axis range is now finite and bounded, and the caption says so.
#[test]
fn report_with_md_spanning_the_f64_range_finishes_and_says_so() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "in.csv",
        b"md,gx,gy,gz,bx,by,bz\n\
          -1.7e308,0,-0.5,0.8660254,20000,0,40000\n\
          1.7e308,0.1,-0.5,0.8660254,20000,100,40000\n",
    );
    let out = dir.path().join("r.html");
    let o = run_with_deadline(&["report", s(&inp), "-o", s(&out)], 120);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.trim_end().ends_with("</html>"));
    assert!(
        html.contains("(-1.798e308 to 1.798e308) is beyond what an axis can show"),
        "the fallback is stated"
    );
    let bad = non_finite_tokens(&html);
    assert!(bad.is_empty(), "non-finite numbers in the report: {bad:?}");
}

/// One-row groups in their thousands made `magfix report` draw every group
/// (30,000 groups: 43 s, 1.96 GB of memory, a 1.8 GB file). Only the first
/// 50 groups are drawn in full now; the others get a row of the summary
/// table, and the report says so. Check it by growth: 150 more groups add
/// table rows (well under 2 kB each), not sections (~60 kB each).
#[test]
fn report_of_many_groups_draws_the_first_fifty_and_lists_the_rest() {
    let dir = tempdir();
    let mut sizes = Vec::new();
    for n in [60usize, 210] {
        let mut text = String::from("group,gx,gy,gz,bx,by,bz\n");
        for i in 0..n {
            text.push_str(&format!("g{i},0,-0.5,0.8660254,20000,{},40000\n", i % 100));
        }
        let inp = write(dir.path(), &format!("in{n}.csv"), text.as_bytes());
        let out = dir.path().join(format!("r{n}.html"));
        let o = run_with_deadline(&["report", s(&inp), "-o", s(&out)], 300);
        assert_eq!(o.code, Some(0), "{}", o.stderr);
        let html = std::fs::read_to_string(&out).unwrap();
        assert_eq!(html.matches("<section class=\"group\"").count(), 50);
        assert_eq!(html.matches("<svg").count(), html.matches("</svg>").count());
        // Every group has its row in the summary table: linked to its
        // section for the first 50, plain for the others.
        assert_eq!(html.matches("<td><a href=\"#g").count(), 50, "{n}");
        assert_eq!(html.matches("<td>Group g").count(), n - 50, "{n}");
        let shown = format!("the first 50 of {n} groups");
        assert!(html.contains(&shown), "{n}: the choice is stated");
        sizes.push(html.len());
    }
    let per_group = (sizes[1] - sizes[0]) / 150;
    assert!(
        per_group < 2000,
        "each group beyond 50 adds {per_group} bytes"
    );
}

/// The report sized its per-station tables by the largest station id + 1:
/// a library caller's station id near `u32::MAX` asked for ~100 GB and
/// aborted. Stations are indexed densely now (a map for sparse ids).
#[test]
fn report_with_station_ids_near_u32_max_renders() {
    use magfix::core::{Reference, SurveyRecord, TrueAttitude, forward};
    use magfix_cli::report::{GroupData, ReportInput, render_report};
    let reference = Reference::new(50_000.0, 60.0).unwrap();
    let records: Vec<SurveyRecord> = (0..12)
        .map(|i| SurveyRecord {
            row: i,
            station: Some(u32::MAX - (i / 3) as u32),
            md: Some(100.0 * (i / 3) as f64),
            sample: forward(
                &TrueAttitude {
                    inc_deg: 30.0,
                    azi_deg: 45.0,
                    gtf_deg: 30.0 * i as f64,
                },
                &reference,
                1.0,
            ),
        })
        .collect();
    let mut input = ReportInput::new("sparse.csv", vec![GroupData::new("A", records)]);
    input.options.method = magfix::Method::None;
    input.compare.clear();
    let html = render_report(&input).unwrap();
    // Four stations, drawn as four units of the azimuth figure.
    assert!(html.contains("12 (4 stations)"), "station count");
    assert!(html.contains("Drawn: 4 of 4 stations"), "station units");
}

/// `magfix report` printed every input error twice ("X: X"), and its
/// "cannot tell the unit of G" named no file. Both now read as `correct`'s.
#[test]
fn report_errors_are_said_once_and_name_the_file() {
    use crate::util::{assert_clean_failure, run};
    let dir = tempdir();
    let bad = write(dir.path(), "bad.csv", b"gx,gy,gz,bx,by,bz\n0,0,1,1,0,x\n");
    let g5 = write(
        dir.path(),
        "g5.csv",
        b"gx,gy,gz,bx,by,bz\n0,0,5,20000,0,40000\n",
    );
    let out = dir.path().join("r.html");
    for inp in [&bad, &g5] {
        let report = run(&["report", s(inp), "-o", s(&out)], None);
        let correct = run(
            &["correct", s(inp), "-o", s(&dir.path().join("o.csv"))],
            None,
        );
        assert_clean_failure(&report);
        assert_clean_failure(&correct);
        let first_line = |t: &str| t.lines().next().unwrap_or("").to_string();
        let (r, c) = (first_line(&report.stderr), first_line(&correct.stderr));
        assert!(
            r.contains(&format!("{}: ", inp.display())),
            "names the file: {r}"
        );
        // Said once: the message is `correct`'s, word for word.
        assert_eq!(r, c);
        assert!(!out.exists(), "no report on failure");
    }
    let r = run(&["report", s(&g5), "-o", s(&out)], None).stderr;
    assert!(r.contains("cannot tell the unit of G"), "{r}");
    let r = run(&["report", s(&bad), "-o", s(&out)], None).stderr;
    assert_eq!(r.matches("is not a number").count(), 1, "{r}");
}
