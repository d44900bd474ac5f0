//! Reading the input and the errors about it: every row read, readings beyond the physical bounds,
//! unclosed quotes and header clashes named by file, line and column, and the hints the binary
//! adds.

use crate::util::{assert_clean_failure, correct_none, listing, run, run_ok, s, tempdir, write};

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

/// A huge but finite reading (`gz=1e308`, `bx=1e160`, `gx=1e200`) gave
/// `g_total=inf` and `dip_deg=NaN` in a successful output, or an error
/// naming no row ("MSA residual is not a finite number"). Readings beyond
/// the physical bounds (|G| ≤ 10 g, |B| ≤ 10⁶ nT) are errors naming the
/// line and the column; nothing is written.
#[test]
fn huge_readings_are_errors_naming_line_and_column() {
    let dir = tempdir();
    for (col, field, value, method) in [
        ("gz", 3, "1e308", "none"),
        ("gx", 1, "1e200", "auto"),
        ("bx", 4, "1e160", "msa"),
        ("bx", 4, "1e160", "short-collar"),
    ] {
        // Row 2 of the data (line 3) carries the value.
        let mut cells: Vec<String> = "-0.433013,-0.75,0.5,-6718.952,-41971.515,26329.595"
            .split(',')
            .map(String::from)
            .collect();
        cells[field - 1] = value.to_string();
        let text = format!(
            "gx,gy,gz,bx,by,bz\n-0.433013,-0.75,0.5,-6718.952,-41971.515,26329.595\n{}\n",
            cells.join(",")
        );
        let inp = write(dir.path(), "in.csv", text.as_bytes());
        let out = dir.path().join("out.csv");
        let o = crate::util::run(
            &[
                "correct",
                s(&inp),
                "-o",
                s(&out),
                "--method",
                method,
                "--field-nt",
                "50000",
                "--dip-deg",
                "65",
            ],
            None,
        );
        crate::util::assert_clean_failure(&o);
        let want = format!("line 3, column '{col}' (field {field})");
        assert!(
            o.stderr.contains(&want),
            "{method}: want {want}: {}",
            o.stderr
        );
        assert!(o.stderr.contains("physical range"), "{}", o.stderr);
        assert!(!out.exists(), "{method}: output written");
    }
}

/// The library's messages named command-line flags; the binary adds them:
/// the reference hint when none was given.
#[test]
fn the_binary_adds_the_reference_hint() {
    // The default method on a rotation test needs a reference only once it
    // sees the data (methods that always need one are refused as usage
    // errors before reading).
    let inp = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/rotation.csv");
    let dir = tempdir();
    let out = dir.path().join("out.csv");
    let o = crate::util::run(&["correct", inp, "-o", s(&out)], None);
    crate::util::assert_clean_failure(&o);
    assert!(o.stderr.contains("unobservable"), "{}", o.stderr);
    assert!(
        o.stderr
            .contains("give a reference: --field-nt F --dip-deg D"),
        "{}",
        o.stderr
    );
}

/// An unclosed quote at the end of a file was accepted: the rest of the
/// file became one cell, and the output's last row reopened the quote. It
/// is an error naming the line and column where the quote opened.
#[test]
fn an_unclosed_quote_at_the_end_is_an_error_naming_where_it_opened() {
    let dir = tempdir();
    let text = "gx,gy,gz,bx,by,bz,note\n\
                0.1,-0.5,0.86,20000,100,40000,ok\n\
                0.1,-0.5,0.86,20000,100,40000,\"never closed\n\
                0.1,-0.5,0.86,20000,100,40000,swallowed\n";
    let inp = write(dir.path(), "in.csv", text.as_bytes());
    let (o, out, sum) = correct_none(dir.path(), &inp, &[]);
    assert_clean_failure(&o);
    assert!(
        o.stderr.contains(&format!(
            "{}: line 3, column 'note' (field 7): the quoted field opened here is never closed",
            s(&inp)
        )),
        "{}",
        o.stderr
    );
    assert!(!out.exists() && !sum.exists());
    assert_eq!(listing(dir.path()), ["in.csv"]);
}

/// Issue 10 (fuzz driver): an input column named like an added column was
/// an error naming the file and the column but not the line (the header,
/// line 1), unlike every other header error.
#[test]
fn a_column_named_like_an_added_one_names_line_1() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "in.csv",
        b"gx,gy,gz,bx,by,bz,azi_deg\n0,0,1,20000,0,40000,1\n",
    );
    let o = run(
        &["correct", s(&inp), "-o", s(&dir.path().join("o.csv"))],
        None,
    );
    assert_clean_failure(&o);
    assert!(
        o.stderr
            .contains("in.csv: line 1, column 'azi_deg' (field 7)"),
        "{}",
        o.stderr
    );
}
