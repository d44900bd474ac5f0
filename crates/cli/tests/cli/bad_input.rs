//! The bad-input matrix: each case fails with a message naming the file, the
//! line (editor numbering, header = line 1) and the column; exit status 1;
//! no output file and no temporary file left behind; no panic.

use crate::util::*;

/// Runs `correct` on `input` (written as `in.csv`) with `-o out.csv` and
/// `--summary s.json`; asserts the clean failure and that nothing was
/// written; returns stderr.
fn fails(input: &[u8]) -> String {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", input);
    let (o, _, _) = correct_none(dir.path(), &inp, &[]);
    assert_clean_failure(&o);
    assert!(o.stderr.contains(s(&inp)), "names the file: {}", o.stderr);
    assert_eq!(
        listing(dir.path()),
        ["in.csv"],
        "no output or temporary file may remain"
    );
    o.stderr
}

fn has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message lacks {p:?}:\n{msg}");
    }
}

#[test]
fn missing_required_column() {
    let e = fails(b"gx,gy,gz,bx,by,note\n0,0,1,1,2,x\n");
    has(
        &e,
        &[
            "line 1",
            "no column 'bz'",
            "the header has: gx, gy, gz, bx, by, note",
        ],
    );
}

#[test]
fn non_numeric_cell() {
    let e = fails(b"gx,gy,gz,bx,by,bz\n0,0,1,1,2,3\n0,0,1,abc,2,3\n");
    has(
        &e,
        &["line 3", "column 'bx'", "field 4", "'abc' is not a number"],
    );
}

#[test]
fn empty_cell_in_required_column() {
    let e = fails(b"gx,gy,GZ,bx,by,bz\n0,0, ,1,2,3\n");
    has(&e, &["line 2", "column 'GZ'", "empty cell"]);
}

#[test]
fn ragged_row() {
    let e = fails(b"gx,gy,gz,bx,by,bz,note\n0,0,1,1,2,3,a\n0,0,1,1,2\n");
    has(
        &e,
        &["line 3", "5 field(s), but the header has 7", "column 'bz'"],
    );
    let e = fails(b"gx,gy,gz,bx,by,bz\n0,0,1,1,2,3,extra\n");
    has(&e, &["line 2", "7 field(s), but the header has 6"]);
}

#[test]
fn empty_file() {
    let e = fails(b"");
    has(&e, &["the file is empty", "header row"]);
    // A BOM and blank lines are still empty.
    let e = fails(b"\xEF\xBB\xBF\r\n\r\n");
    has(&e, &["the file is empty"]);
}

#[test]
fn duplicate_column_names() {
    let e = fails(b"gx,gy,gz,bx,by,bz, GX \n0,0,1,1,2,3,4\n");
    has(
        &e,
        &["line 1", "column 'gx' appears twice", "fields 1 and 7"],
    );
    // Carried-through columns too: the output would be ambiguous.
    let e = fails(b"Note,gx,gy,gz,bx,by,bz,note\na,0,0,1,1,2,3,b\n");
    has(&e, &["column 'Note' appears twice"]);
}

#[test]
fn nan_and_infinity() {
    let e = fails(b"gx,gy,gz,bx,by,bz\n0,0,1,1,NaN,3\n");
    has(
        &e,
        &["line 2", "column 'by'", "'NaN' is not a finite number"],
    );
    let e = fails(b"gx,gy,gz,bx,by,bz\n0,0,1,1,2,3\n0,0,inf,1,2,3\n");
    has(
        &e,
        &["line 3", "column 'gz'", "'inf' is not a finite number"],
    );
    // Overflow to infinity is not finite either.
    let e = fails(b"gx,gy,gz,bx,by,bz\n0,0,1,1e999,2,3\n");
    has(&e, &["line 2", "column 'bx'", "not a finite number"]);
}

#[test]
fn gravity_of_zero_length() {
    let e = fails(b"gx,gy,gz,bx,by,bz\n0,0,1,1,2,3\n0,0.0,-0,1,2,3\n");
    has(
        &e,
        &[
            "line 3",
            "columns gx, gy, gz",
            "gravity vector has zero length",
        ],
    );
}

#[test]
fn magnetic_field_of_zero_length() {
    let e = fails(b"gx,gy,gz,bx,by,bz\n0,0,1,0,0,0\n");
    has(
        &e,
        &[
            "line 2",
            "columns bx, by, bz",
            "magnetic vector has zero length",
        ],
    );
}

#[test]
fn not_utf8() {
    // Latin-1 "é" (0xE9) in a carried-through column on line 4.
    let e = fails(b"gx,gy,gz,bx,by,bz,note\n0,0,1,1,2,3,a\n0,0,1,1,2,3,b\n0,0,1,1,2,3,caf\xE9\n");
    has(&e, &["line 4", "column 'note'", "not valid UTF-8"]);
    // In the header.
    let e = fails(b"gx,gy,gz,bx,by,bz,n\xFFte\n0,0,1,1,2,3,a\n");
    has(&e, &["line 1", "not valid UTF-8"]);
}

#[test]
fn line_numbers_count_blank_lines_and_quoted_line_breaks() {
    // Header line 1; row on lines 2-3 (quoted break); blank line 4; bad row line 5.
    let e =
        fails(b"gx,gy,gz,bx,by,bz,note\r\n0,0,1,1,2,3,\"two\r\nlines\"\r\n\r\n0,0,1,x,2,3,c\r\n");
    has(&e, &["line 5", "column 'bx'"]);
}

#[test]
fn unknown_group_by_column() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let out = dir.path().join("out.csv");
    let o = run(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&out),
            "--method",
            "none",
            "--group-by",
            "Run",
        ],
        None,
    );
    assert_clean_failure(&o);
    has(
        &o.stderr,
        &[s(&inp), "line 1", "no column 'Run'", "--group-by"],
    );
    assert_eq!(listing(dir.path()), ["in.csv"]);
}

#[test]
fn input_column_named_like_an_added_column() {
    let e = fails(b"gx,gy,gz,bx,by,bz,AZI_DEG\n0,0,1,1,2,3,4\n");
    has(&e, &["column 'AZI_DEG' (field 7)", "magfix adds"]);
}

#[test]
fn missing_input_file() {
    let dir = tempdir();
    let inp = dir.path().join("nope.csv");
    let out = dir.path().join("out.csv");
    let o = run(
        &["correct", s(&inp), "-o", s(&out), "--method", "none"],
        None,
    );
    assert_clean_failure(&o);
    has(&o.stderr, &[s(&inp), "cannot open"]);
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn header_only_file_gives_header_and_no_rows() {
    // Decision: not an error. The output is the header plus the added
    // columns, the summary an empty list, and a warning says so.
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "in.csv",
        b"\xEF\xBB\xBFgx,gy,gz,bx,by,bz,note\r\n",
    );
    let (o, out, sum) = correct_none(dir.path(), &inp, &[]);
    assert!(o.ok(), "{}", o.stderr);
    assert!(
        o.stderr.contains("has a header but no data rows"),
        "{}",
        o.stderr
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        format!("gx,gy,gz,bx,by,bz,note,{ADDED}\n")
    );
    assert_eq!(read_json(&sum), serde_json::json!([]));
}

#[test]
fn bad_options_fail_cleanly() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    // clap usage errors exit with 2.
    let o = run(&["correct", s(&inp), "--method", "fancy"], None);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(o.stderr.contains("unknown method 'fancy'"), "{}", o.stderr);
    let o = run(&["correct", s(&inp), "--field-nt", "50000"], None);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(o.stderr.contains("--dip-deg"), "{}", o.stderr);
    let o = run(
        &[
            "correct",
            s(&inp),
            "--field-nt",
            "-5",
            "--dip-deg",
            "60",
            "--method",
            "none",
        ],
        None,
    );
    assert_usage_error(&o, "--field-nt");
    assert!(
        o.stderr.contains("valid: [1000, 100000] nT"),
        "{}",
        o.stderr
    );
    let o = run(
        &[
            "correct",
            s(&inp),
            "--declination-deg",
            "3",
            "--method",
            "none",
        ],
        None,
    );
    assert_usage_error(&o, "--declination-deg");
    assert!(o.stderr.contains("need a reference field"), "{}", o.stderr);
}
