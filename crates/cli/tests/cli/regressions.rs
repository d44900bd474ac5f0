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
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", crate::util::GOOD.as_bytes());
    let o = crate::util::run(&["correct", s(&inp), "--method", "msa"], None);
    crate::util::assert_clean_failure(&o);
    assert!(
        o.stderr
            .contains("give a reference: --field-nt F --dip-deg D"),
        "{}",
        o.stderr
    );
}
