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
