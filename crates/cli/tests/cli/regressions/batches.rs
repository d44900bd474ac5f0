//! Batches, paths and threads: interleaved groups read again, and the same bytes whatever the path
//! (file or standard input/output), the batch size and the thread count.

use crate::util::{assert_clean_failure, read_json, run, run_ok, s, tempdir, write};

/// The first two groups of `fixtures/rotation.csv`, samples 0 to 4 of each
/// station (360 rows a group, to keep the tests quick): the header, and the
/// data rows of each group in file order.
fn two_rotation_groups() -> (String, Vec<Vec<String>>) {
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/rotation.csv");
    let text = std::fs::read_to_string(fixture).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for l in lines {
        let mut cells = l.split(',');
        let g = cells.next().unwrap();
        if cells.nth(1).unwrap().parse::<u32>().unwrap() >= 5 {
            continue;
        }
        match groups.last_mut() {
            Some((label, rows)) if label == g => rows.push(l.to_string()),
            _ => groups.push((g.to_string(), vec![l.to_string()])),
        }
    }
    let groups: Vec<Vec<String>> = groups.into_iter().take(2).map(|(_, r)| r).collect();
    assert!(groups.iter().all(|g| g.len() == 360));
    (header, groups)
}

/// The groups' rows taken in turns of `block` rows (`usize::MAX`: one
/// group after the other).
fn interleave(header: &str, groups: &[Vec<String>], block: usize) -> String {
    let mut out = format!("{header}\n");
    let mut at = 0;
    while groups.iter().any(|g| at < g.len()) {
        for g in groups {
            for r in g.iter().skip(at).take(block) {
                out.push_str(r);
                out.push('\n');
            }
        }
        at = at.saturating_add(block);
    }
    out
}

const REFERENCE: [&str; 4] = ["--field-nt", "50000", "--dip-deg", "65"];

/// `--method paper` from a file to a file, groups interleaved beyond the
/// small first batch: exit 1 ("toolface coverage too small") where standard
/// output succeeded, because the partial groups of the first batch were
/// corrected (and refused) before the reappearing group made magfix read
/// the file again. The refusal now waits until the rest of the file is
/// known to hold no reappearing group. (Issue 10's reproducer: 129,600 rows
/// in blocks of 100 with the 2 MiB first batch; here 720 rows with
/// batches of 10 kB, the same situation.)
#[test]
fn paper_file_to_file_with_interleaved_groups_reads_again_instead_of_failing() {
    let (header, groups) = two_rotation_groups();
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "in.csv",
        interleave(&header, &groups, 100).as_bytes(),
    );
    let method = ["--method", "paper"];
    let to_stdout = run_ok(
        &[&["correct", s(&inp)][..], &method, &REFERENCE].concat(),
        None,
    );
    let out = dir.path().join("out.csv");
    let small = ["-o", s(&out), "--batch-bytes", "10000"];
    let o = run_ok(
        &[&["correct", s(&inp)][..], &small, &method, &REFERENCE].concat(),
        None,
    );
    assert!(
        o.stderr.contains("groups are not contiguous"),
        "{}",
        o.stderr
    );
    assert!(std::fs::read(&out).unwrap() == to_stdout.stdout);
    // A refusal of a complete group is still an error (each group alone
    // without a reference: the axial term is not observable).
    let o = run(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&out),
            "--batch-bytes",
            "10000",
            "--method",
            "paper",
        ],
        None,
    );
    assert_clean_failure(&o);
    assert!(!o.stderr.contains("coverage"), "{}", o.stderr);
}

/// Every method gives the same bytes from a file to a file, to standard
/// output and from standard input, in one batch or many, with one thread or
/// two — for groups interleaved past the first batch (a file is read twice;
/// standard input holds them in its first window) and for contiguous
/// groups streamed in batches smaller than a group.
#[test]
fn every_method_gives_the_same_bytes_whatever_the_path_batches_and_threads() {
    let (header, groups) = two_rotation_groups();
    let dir = tempdir();
    let mixed_text = interleave(&header, &groups, 100);
    let sorted_text = interleave(&header, &groups, usize::MAX);
    let mixed = write(dir.path(), "mixed.csv", mixed_text.as_bytes());
    let sorted = write(dir.path(), "sorted.csv", sorted_text.as_bytes());
    let (mixed, sorted) = (s(&mixed), s(&sorted));
    let out = dir.path().join("out.csv");
    let sum = dir.path().join("s.json");
    let (out_s, sum_s) = (s(&out), s(&sum));
    let small = "--batch-bytes=10000";
    for method in ["auto", "paper", "msa", "short-collar", "none"] {
        for threads in ["1", "2"] {
            let what = format!("--method {method} --threads {threads}");
            let go = |args: &[&str], stdin: Option<&str>| {
                let common = ["--method", method, "--threads", threads];
                run_ok(
                    &[args, &common, &REFERENCE].concat(),
                    stdin.map(str::as_bytes),
                )
            };
            // The reference: a file to standard output, in one batch.
            let reference = go(&["correct", mixed], None).stdout;
            assert_eq!(reference.iter().filter(|&&b| b == b'\n').count(), 1 + 720);
            // Standard input to standard output (its first 16 MiB window
            // holds the file).
            let o = go(&["correct", "-"], Some(&mixed_text));
            assert!(o.stdout == reference, "{what}: stdin to stdout differs");
            // A file to a file in small batches: read again whole, with the
            // summary of standard input to a file.
            let o = go(
                &["correct", mixed, "-o", out_s, "--summary", sum_s, small],
                None,
            );
            assert!(o.stderr.contains("not contiguous"), "{what}: {}", o.stderr);
            let file_to_file = (std::fs::read(&out).unwrap(), read_json(&sum));
            go(
                &["correct", "-", "-o", out_s, "--summary", sum_s],
                Some(&mixed_text),
            );
            assert!(file_to_file.0 == reference, "{what}: file to file differs");
            assert!(
                std::fs::read(&out).unwrap() == reference,
                "{what}: stdin to file differs"
            );
            assert_eq!(file_to_file.1, read_json(&sum), "{what}: summaries differ");
            // Contiguous groups in batches smaller than a group: the same
            // rows, one group after the other.
            let lines: Vec<&[u8]> = reference.split_inclusive(|&b| b == b'\n').collect();
            let mut expected = lines[0].to_vec();
            for label in [&b"azi060,"[..], b"azi150,"] {
                for l in lines[1..].iter().filter(|l| l.starts_with(label)) {
                    expected.extend_from_slice(l);
                }
            }
            assert_eq!(expected.len(), reference.len(), "{what}: group labels");
            let o = go(&["correct", "-", small], Some(&sorted_text));
            assert!(o.stdout == expected, "{what}: contiguous, stdin in batches");
            go(&["correct", sorted, "-o", out_s, small], None);
            assert!(
                std::fs::read(&out).unwrap() == expected,
                "{what}: contiguous, file in batches"
            );
        }
    }
}
