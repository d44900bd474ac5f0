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
