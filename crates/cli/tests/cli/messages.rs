//! How error messages print what they quote: numbers compactly (1e308, not
//! 309 digits; the CSV outputs keep their fixed decimals), and the group
//! only when the file has groups (no "(group '')" for a file without a
//! group column).

use crate::util::{run, s, tempdir, write};

/// The binary's message for `args` run on `input` written to `name`.
fn error_of(name: &str, input: &str, args: &[&str]) -> String {
    let dir = tempdir();
    let path = write(dir.path(), name, input.as_bytes());
    let out = dir.path().join("out");
    let mut argv = vec![args[0], s(&path)];
    argv.extend_from_slice(&args[1..]);
    argv.extend(["-o", s(&out)]);
    let o = run(&argv, None);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(!out.exists());
    let dir = format!("{}/", s(dir.path()));
    o.stderr.trim_end().replace(&dir, "")
}

#[test]
fn survey_messages_print_numbers_compactly() {
    for (input, said) in [
        (
            "md,inc,azi\n1e308,0,0\n1e308,10,0\n",
            "magfix: error: s.csv: line 3, column 'md': duplicate md 1e308 (also line 2); one row per station",
        ),
        (
            "md,inc,azi\n1e300,0,0\n-2.5e-300,10,0\n",
            "magfix: error: s.csv: line 3, column 'md': md -2.5e-300 is not greater than the previous station's 1e300 (line 2): md must increase",
        ),
        (
            "md,inc,azi\n0,0,0\n10,1e200,0\n",
            "magfix: error: s.csv: line 3, column 'inc': 1e200 is outside [0, 180] degrees",
        ),
        // Inside the plain range numbers are as they were.
        (
            "md,inc,azi\n0,0,0\n1234.5,10,0\n1234.5,11,0\n",
            "magfix: error: s.csv: line 4, column 'md': duplicate md 1234.5 (also line 3); one row per station",
        ),
    ] {
        assert_eq!(error_of("s.csv", input, &["survey"]), said, "{input}");
    }
    // The library's errors (here: the tie-on's md) too.
    let said = error_of(
        "s.csv",
        "md,inc,azi\n1e-250,0,0\n10,1,0\n",
        &["survey", "--tie-on", "1000000,0,0,0"],
    );
    assert!(
        said.ends_with("md 1e-250 is above the tie-on md 1000000"),
        "{said}"
    );
}

/// A `magfix correct` output (one reading per station, its azimuth moved
/// by the correction from `raw` to `azi`) of the stations `(md, raw, azi)`,
/// with a group column when `group` is given.
fn correct_output(group: Option<&str>, rows: &[(&str, &str, &str)]) -> String {
    let added = magfix_cli::output::ADDED_COLUMNS.join(",");
    let mut t = match group {
        Some(_) => format!("group,station,md,gx,gy,gz,bx,by,bz,{added}\n"),
        None => format!("station,md,gx,gy,gz,bx,by,bz,{added}\n"),
    };
    for (md, raw, azi) in rows {
        if let Some(g) = group {
            t.push_str(&format!("{g},"));
        }
        t.push_str(&format!(
            "{md},{md},0,0,1,1,1,1,10.000000,{raw},{azi},,,0,1,1,1,1,1,1,false,,pass,\n"
        ));
    }
    t
}

#[test]
fn survey_messages_name_a_group_only_in_a_grouped_file() {
    // A correct output's azimuths are magnetic: the declination makes them true.
    let reference = [
        "--field-nt",
        "50000",
        "--dip-deg",
        "65",
        "--declination-deg",
        "0",
    ];
    let mut args = vec!["survey"];
    args.extend(reference);
    // The error model's: the azimuths were corrected, and no summary says how.
    let corrected = [("0", "44", "45"), ("100", "44", "45")];
    let ungrouped = error_of("c.csv", &correct_output(None, &corrected), &args);
    assert!(
        ungrouped.starts_with("magfix: error: c.csv: --tool-code auto cannot choose a code"),
        "{ungrouped}"
    );
    let grouped = error_of("c.csv", &correct_output(Some("r"), &corrected), &args);
    assert!(
        grouped
            .starts_with("magfix: error: c.csv: group 'r': --tool-code auto cannot choose a code"),
        "{grouped}"
    );
}

/// `correct` and `report` name a refused reading's line and column, and its
/// group only when the file has a group column.
#[test]
fn correct_and_report_name_a_group_only_in_a_grouped_file() {
    let rows = "0,-0.5,0.8660254,20000,0,40000\n0,-0.5,0.8660254,2e299,0,40000\n";
    let ungrouped = format!("gx,gy,gz,bx,by,bz\n{rows}");
    let grouped = format!(
        "group,gx,gy,gz,bx,by,bz\n{}",
        rows.lines().map(|l| format!("A,{l}\n")).collect::<String>()
    );
    for command in ["correct", "report"] {
        assert_eq!(
            error_of("in.csv", &ungrouped, &[command]),
            "magfix: error: in.csv: line 3, column 'bx' (field 4): bx = 2e299: |B| = 2e299 nT is \
             outside the physical range [1e-3, 1e6] nT of a survey reading",
            "{command}"
        );
        assert_eq!(
            error_of("in.csv", &grouped, &[command]),
            "magfix: error: in.csv: line 3, column 'bx' (field 5) (group 'A'): bx = 2e299: |B| = \
             2e299 nT is outside the physical range [1e-3, 1e6] nT of a survey reading",
            "{command}"
        );
    }
}
