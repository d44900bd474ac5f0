//! `magfix report`: bounded axes and group counts, sparse station ids, errors and write errors said
//! once, and labels that read like non-finite numbers.

use super::{non_finite_tokens, run_with_deadline};
use crate::util::{GOOD, s, tempdir, write};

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

/// A write error of `magfix report` was said twice ("cannot write the
/// report: No space left on device (os error 28): No space left on device
/// (os error 28)"): the error displayed its cause and also returned it as
/// its source, which anyhow prints again. `/dev/full` is a character
/// device, so it is written directly and every write fails with ENOSPC.
#[test]
fn a_report_write_error_is_said_once() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let o = crate::util::run(
        &[
            "report",
            s(&inp),
            "-o",
            "/dev/full",
            "--field-nt",
            "50000",
            "--dip-deg",
            "60",
        ],
        None,
    );
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(o.stderr.contains("cannot write the report"), "{}", o.stderr);
    // The OS's own words for ENOSPC appear exactly once.
    assert_eq!(o.stderr.matches("os error 28").count(), 1, "{}", o.stderr);
}

/// Found by the fuzz driver: a group labelled `NaN` made `report` refuse
/// ("internal error: the report would show 'NaN'"): its guard against
/// printed non-finite numbers took the label for one. The label is shown
/// (its first letter as a character reference) and the guard still holds
/// for numbers.
#[test]
fn a_group_labelled_nan_is_reported() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "nan.csv",
        b"group,gx,gy,gz,bx,by,bz\nNaN,0.1,0.2,0.9,20000,2,40000\ninf,0.1,0.2,0.9,20000,2,40000\n",
    );
    let out = dir.path().join("r.html");
    let o = crate::util::run(
        &["report", s(&inp), "--method", "none", "-o", s(&out)],
        None,
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(
        html.contains("&#78;aN") && html.contains("&#105;nf"),
        "labels shown"
    );
    assert_eq!(magfix_cli::output::find_non_finite_text(&html), None);
}
