//! One test per fixed bug.

use crate::util::{
    GOOD, assert_clean_failure, correct_none, listing, read_json, run, run_ok, s, tempdir, write,
};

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

/// `magfix correct IN -o IN` (and `report -o IN`, `--summary IN`) exited 0
/// and the input was gone: the output replaced it. Any spelling of the same
/// file is refused before anything is read — `./IN`, a symbolic link, a
/// hard link, standard input redirected from it — with exit 1, and the
/// input is left as it was.
#[test]
fn an_output_onto_the_input_is_refused_before_reading() {
    use std::process::{Command, Stdio};
    let dir = tempdir();
    // Not a valid survey (a row with a bad number): had the input been read
    // first, its error would come before the refusal.
    let text = b"gx,gy,gz,bx,by,bz\n0,0,1,x,0,40000\n";
    let inp = write(dir.path(), "in.csv", text);
    let dotted = dir.path().join(".").join("in.csv");
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&inp, &link).unwrap();
    let hard = dir.path().join("hard.csv");
    std::fs::hard_link(&inp, &hard).unwrap();
    let (i, d, l, h) = (s(&inp), s(&dotted), s(&link), s(&hard));
    let runs: [&[&str]; 6] = [
        &["correct", i, "-o", i],
        &["correct", i, "-o", d],
        &["correct", i, "-o", l],
        &["correct", i, "-o", h],
        &["correct", i, "--summary", d],
        &["report", i, "-o", l],
    ];
    for args in runs {
        let o = run(&[args, &["--method", "none"]].concat(), None);
        assert_clean_failure(&o);
        assert!(
            o.stderr.contains("is the same file as the input")
                && o.stderr.contains("refusing to overwrite"),
            "{args:?}: {}",
            o.stderr
        );
        assert_eq!(std::fs::read(&inp).unwrap(), text, "{args:?}");
    }
    // `magfix correct - -o IN < IN`: standard input is the file.
    let o = Command::new(env!("CARGO_BIN_EXE_magfix"))
        .args(["correct", "-", "-o", h, "--method", "none"])
        .stdin(std::fs::File::open(&inp).unwrap())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("is the same file as standard input"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&inp).unwrap(), text);
    assert_eq!(listing(dir.path()), ["hard.csv", "in.csv", "link.csv"]);
}

/// `--summary X -o X` exited 0 with one of the two outputs silently lost.
/// Two outputs that are one file are refused, also when the file does not
/// exist yet and the two spellings differ, and when one of them is standard
/// output redirected to the other.
#[test]
fn two_outputs_onto_one_file_are_refused() {
    use std::process::{Command, Stdio};
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let x = dir.path().join("x.csv");
    let x_dotted = dir.path().join(".").join("x.csv");
    let (i, a, b) = (s(&inp), s(&x), s(&x_dotted));
    let runs: [&[&str]; 3] = [
        &["correct", i, "--summary", a, "-o", a],
        &["correct", i, "-o", a, "--summary", b],
        // Both to standard output.
        &["correct", i, "--summary", "-"],
    ];
    let sim: [&[&str]; 1] = [&["simulate", "rotation", "-o", a, "--truth", b]];
    let none: &[&str] = &["--method", "none"];
    for args in runs
        .iter()
        .map(|r| [*r, none].concat())
        .chain(sim.map(<[_]>::to_vec))
    {
        let o = run(&args, None);
        assert_clean_failure(&o);
        assert!(
            o.stderr.contains("are the same file"),
            "{args:?}: {}",
            o.stderr
        );
        assert!(o.stdout.is_empty(), "{args:?}");
        assert_eq!(listing(dir.path()), ["in.csv"], "{args:?}");
    }
    // An existing file, reached once by name and once as standard output.
    std::fs::write(&x, "keep\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_magfix"))
        .args(["correct", i, "--summary", a, "--method", "none"])
        .stdin(Stdio::null())
        .stdout(std::fs::OpenOptions::new().append(true).open(&x).unwrap())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("are the same file"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&x).unwrap(), "keep\n");
}

/// `-o FIFO` (and, as root, `-o /dev/null`) replaced the special file with a
/// regular one: the temporary file was renamed over it. Character devices
/// and FIFOs are now written directly.
#[test]
fn a_fifo_or_a_character_device_is_written_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let fifo = dir.path().join("fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo");
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        // Opening blocks until magfix opens the FIFO for writing.
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let o = run(
        &["correct", s(&inp), "-o", s(&fifo), "--method", "none"],
        None,
    );
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo(),
        "the FIFO was replaced"
    );
    assert!(o.ok(), "{}", o.stderr);
    let got = reader.join().unwrap();
    let direct = run_ok(&["correct", s(&inp), "--method", "none"], None);
    assert_eq!(got, direct.stdout, "the FIFO's reader gets the output");
    assert_eq!(listing(dir.path()), ["fifo", "in.csv"]);
    // The system's /dev/null stays a character device, also as the summary.
    run_ok(
        &[
            "correct",
            s(&inp),
            "-o",
            "/dev/null",
            "--summary",
            "/dev/null",
            "--method",
            "none",
        ],
        None,
    );
    let m = std::fs::symlink_metadata("/dev/null").unwrap();
    assert!(m.file_type().is_char_device());
}

/// `-o LINK` replaced the symbolic link with a regular file; the output now
/// goes to the file the link points to (a temporary file beside that file,
/// renamed onto it), and the link stays. A dangling link creates its
/// target.
#[test]
fn a_symlinked_output_is_written_through_the_link() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let real = write(&sub, "real.csv", b"old\n");
    let link = dir.path().join("out.csv");
    std::os::unix::fs::symlink("sub/real.csv", &link).unwrap();
    let dangling = dir.path().join("s.json");
    std::os::unix::fs::symlink("sub/new.json", &dangling).unwrap();
    run_ok(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&link),
            "--summary",
            s(&dangling),
            "--method",
            "none",
        ],
        None,
    );
    for l in [&link, &dangling] {
        assert!(
            std::fs::symlink_metadata(l)
                .unwrap()
                .file_type()
                .is_symlink(),
            "{} was replaced",
            l.display()
        );
    }
    let direct = run_ok(&["correct", s(&inp), "--method", "none"], None);
    assert_eq!(std::fs::read(&real).unwrap(), direct.stdout);
    let summary = read_json(&sub.join("new.json"));
    assert_eq!(summary[0]["n_samples"], 2);
    assert_eq!(listing(dir.path()), ["in.csv", "out.csv", "s.json", "sub"]);
    assert_eq!(listing(&sub), ["new.json", "real.csv"]);
}

/// A read-only output (mode 0444) was silently replaced (the rename needs
/// only the directory's permission, and root may write anything). It is
/// refused as `cp` refuses it, and left as it was.
#[test]
fn a_read_only_output_is_refused() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let ro = write(dir.path(), "ro.csv", b"precious\n");
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    for flag in ["-o", "--summary"] {
        let o = run(
            &["correct", s(&inp), flag, s(&ro), "--method", "none"],
            None,
        );
        assert_clean_failure(&o);
        assert!(o.stderr.contains("Permission denied"), "{}", o.stderr);
        assert_eq!(std::fs::read(&ro).unwrap(), b"precious\n");
        assert_eq!(listing(dir.path()), ["in.csv", "ro.csv"]);
    }
}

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

/// A huge but finite reading (`bx = 1e160`) gave `b_total = inf` in a
/// successful output, and `inf` in the QC table. The formatter now refuses
/// a non-finite number: whatever stops it (this writer, or the library's
/// bounds on readings), the run fails naming the line, and no output holds
/// `inf` or `NaN`.
#[test]
fn no_output_holds_inf_or_nan() {
    let dir = tempdir();
    // Most rows plausible, so that the group's unit detection (median |B|)
    // is not what stops the run.
    let text = "gx,gy,gz,bx,by,bz\n\
                0.1,-0.5,0.86,20000,100,40000\n\
                0.1,-0.5,0.86,1e160,100,40000\n\
                0.1,-0.5,0.86,20000,110,40000\n\
                0.1,-0.5,0.86,20000,120,40000\n";
    let inp = write(dir.path(), "in.csv", text.as_bytes());
    let reference = ["--field-nt", "50000", "--dip-deg", "65", "--method", "none"];
    let out = dir.path().join("out.csv");
    let sum = dir.path().join("s.json");
    let runs: [Vec<&str>; 4] = [
        [
            &["correct", s(&inp), "-o", s(&out), "--summary", s(&sum)][..],
            &reference,
        ]
        .concat(),
        [&["correct", s(&inp)][..], &reference].concat(),
        [&["qc", s(&inp)][..], &reference].concat(),
        [&["qc", s(&inp), "--format", "json"][..], &reference].concat(),
    ];
    for args in runs {
        let o = run(&args, None);
        let stdout = o.stdout_str().to_ascii_lowercase();
        assert!(
            !stdout.contains("inf") && !stdout.contains("nan"),
            "{args:?}: {stdout}"
        );
        assert_clean_failure(&o);
        assert!(o.stderr.contains("line 3"), "{args:?}: {}", o.stderr);
        assert_eq!(listing(dir.path()), ["in.csv"], "{args:?}");
    }
    // The report shows refusals instead of failing: whatever it shows, no
    // number in it is NaN or inf.
    let html = dir.path().join("r.html");
    let o = run(
        &[&["report", s(&inp), "-o", s(&html)][..], &reference].concat(),
        None,
    );
    if o.ok() {
        let text = std::fs::read_to_string(&html).unwrap();
        assert_eq!(magfix_cli::output::find_non_finite_text(&text), None);
    } else {
        assert_clean_failure(&o);
        assert!(!html.exists());
    }
}

// ---- Units and frames (issue 10) -------------------------------------------

/// `text` (a decimal number) divided by 10^`k`, exactly, as text: the
/// fixtures converted to another unit carry the same digits.
fn shift_decimal(text: &str, k: usize) -> String {
    let (sign, digits) = match text.strip_prefix('-') {
        Some(d) => ("-", d),
        None => ("", text),
    };
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    let all = format!("{}{int}{frac}", "0".repeat(k + 1));
    let point = all.len() - frac.len() - k;
    let (i, f) = all.split_at(point);
    let i = i.trim_start_matches('0');
    format!("{sign}{}.{f}", if i.is_empty() { "0" } else { i })
}

#[test]
fn shift_decimal_is_exact() {
    assert_eq!(shift_decimal("19232.198", 3), "19.232198");
    assert_eq!(shift_decimal("-5840.868", 5), "-0.05840868");
    assert_eq!(shift_decimal("-0.0005865", 3), "-0.0000005865");
    assert_eq!(shift_decimal("47329", 3), "47.329");
}

/// A fixture with the columns named in `cols` divided by 10^`k`.
fn convert_fixture(name: &str, cols: &[&str], k: usize) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name);
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let idx: Vec<usize> = header
        .split(',')
        .enumerate()
        .filter(|(_, h)| cols.contains(h))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(idx.len(), cols.len(), "{name}: columns {cols:?}");
    let mut out = format!("{header}\n");
    for l in lines {
        let cells: Vec<String> = l
            .split(',')
            .enumerate()
            .map(|(i, c)| {
                if idx.contains(&i) {
                    shift_decimal(c, k)
                } else {
                    c.to_string()
                }
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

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

/// Runs `magfix correct` (default method) on `csv` with `extra` options;
/// returns the added cells and the summary.
fn correct_text(csv: &str, extra: &[&str]) -> (Vec<Vec<String>>, serde_json::Value) {
    let (cells, summary, _) = correct_frame(csv, extra);
    (cells, summary)
}

fn fixture_text(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(name),
    )
    .unwrap()
}

/// B in µT or gauss was taken for nT: MSA "corrected" bx by −4470 nT, every
/// row failed QC, and the run exited 0 without a word. The unit is now
/// detected per group from the median |B| (or given with --b-unit) and the
/// readings converted to nT: every added column — azimuths, the nT `_corr`
/// columns, b_total, qc — is the nT original's, to the printed digit.
#[test]
fn b_in_microtesla_or_gauss_is_detected_and_converted_to_nt() {
    for fixture in ["well.csv", "rotation.csv"] {
        let (want, want_sum) = correct_text(&fixture_text(fixture), &[]);
        assert_eq!(want_sum[0]["b_unit"], "nt");
        for (k, unit) in [(3, "ut"), (5, "gauss")] {
            let csv = convert_fixture(fixture, &["bx", "by", "bz"], k);
            for given in [None, Some(unit)] {
                let extra: Vec<&str> = given.map_or(vec![], |u| vec!["--b-unit", u]);
                let (got, sum) = correct_text(&csv, &extra);
                assert_eq!(got, want, "{fixture} in {unit} ({given:?})");
                for (g, w) in sum
                    .as_array()
                    .unwrap()
                    .iter()
                    .zip(want_sum.as_array().unwrap())
                {
                    assert_eq!(g["b_unit"], unit, "{fixture}");
                    // The fit is the nT original's: same terms, values to
                    // rounding (the µT digits × 1000 are not always the nT
                    // double to the last bit).
                    for key in ["msa", "axial", "radial", "qc_before", "qc_after", "n_noise"] {
                        json_close(&g[key], &w[key], &format!("{fixture} in {unit}: {key}"));
                    }
                }
            }
        }
    }
}

/// G in milli-g (median |G| ≈ 1000) was refused ("give --g-unit g|mps2").
/// It is now detected, and `--g-unit mg` says it; everything but the
/// g_total column (printed in the input's unit) equals the g original.
#[test]
fn g_in_milli_g_is_detected_and_accepted() {
    for fixture in ["well.csv", "rotation.csv"] {
        let (want, _) = correct_text(&fixture_text(fixture), &[]);
        // G × 1000, exactly (moving the decimal point of each cell).
        let csv: String = fixture_text(fixture)
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let c: Vec<String> = l
                    .split(',')
                    .enumerate()
                    .map(|(j, c)| {
                        if i > 0 && (3..6).contains(&j) {
                            times_1000(c)
                        } else {
                            c.to_string()
                        }
                    })
                    .collect();
                format!("{}\n", c.join(","))
            })
            .collect();
        for given in [None, Some("mg")] {
            let extra: Vec<&str> = given.map_or(vec![], |u| vec!["--g-unit", u]);
            let (got, sum) = correct_text(&csv, &extra);
            assert!(sum.as_array().unwrap().iter().all(|g| g["g_unit"] == "mg"));
            assert_eq!(got.len(), want.len());
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                for c in (0..15).filter(|&c| c != 9) {
                    assert_eq!(g[c], w[c], "{fixture} row {i} column {c}");
                }
                let (g9, w9): (f64, f64) = (g[9].parse().unwrap(), w[9].parse().unwrap());
                assert!(
                    (g9 - 1000.0 * w9).abs() <= 0.0005 + 1000.0 * 0.0000005,
                    "{fixture} row {i}"
                );
            }
        }
    }
}

/// `a` and `b` are the same JSON, numbers within 1e-9 relative.
fn json_close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0),
                "{at}: {x} vs {y}"
            );
        }
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                json_close(x, y, &format!("{at}[{i}]"));
            }
        }
        (Object(x), Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, v) in x {
                json_close(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// `text` × 1000, exactly (the fixtures' G columns have 7 decimals).
fn times_1000(text: &str) -> String {
    let (sign, digits) = match text.strip_prefix('-') {
        Some(d) => ("-", d),
        None => ("", text),
    };
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    let frac = format!("{frac}000");
    let (head, tail) = frac.split_at(3);
    let int = format!("{int}{head}");
    let int = int.trim_start_matches('0');
    format!("{sign}{}.{tail}", if int.is_empty() { "0" } else { int })
}

/// A |B| in no unit's window (median 1000: between µT and nT) is refused,
/// naming the group, the median and the way out; nothing is written.
#[test]
fn b_in_no_plausible_unit_is_refused_with_the_median() {
    let dir = tempdir();
    // The well with B divided by 50: median |B| ≈ 1000.
    let text = fixture_text("well.csv");
    let mut csv = String::new();
    for (i, l) in text.lines().enumerate() {
        if i == 0 {
            csv.push_str(l);
        } else {
            let c: Vec<String> = l
                .split(',')
                .enumerate()
                .map(|(j, c)| {
                    if j >= 6 {
                        format!("{:.5}", c.parse::<f64>().unwrap() / 50.0)
                    } else {
                        c.to_string()
                    }
                })
                .collect();
            csv.push_str(&c.join(","));
        }
        csv.push('\n');
    }
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let out = dir.path().join("out.csv");
    let o = crate::util::run(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&out),
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
        ],
        None,
    );
    crate::util::assert_clean_failure(&o);
    assert!(
        o.stderr.contains("group 'run1'") && o.stderr.contains("unit of B"),
        "{}",
        o.stderr
    );
    let median: f64 = o
        .stderr
        .split("median |B| = ")
        .nth(1)
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((median - 1000.0).abs() < 10.0, "{}", o.stderr);
    assert!(o.stderr.contains("--b-unit nt|ut|gauss"), "{}", o.stderr);
    assert!(!out.exists());
    // Saying the unit runs it (the user's word is taken) where the readings
    // are within the physical bounds: 1000 nT is (1000 µT = 10⁶ nT is not,
    // see `huge_readings_are_errors_naming_line_and_column`).
    let o = run_ok(
        &["correct", s(&inp), "--b-unit", "nt", "--method", "none"],
        None,
    );
    assert!(o.ok());
    // A bad --b-unit value is a usage error.
    let o = crate::util::run(&["correct", s(&inp), "--b-unit", "tesla"], None);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
}

/// A fixture rewritten in another tool-frame convention: each of `g` and
/// `b` lists, for the file's x, y, z, which magfix axis it holds, signed
/// (so the file's x = sign × magfix's axis). Exact: only signs and order
/// change.
fn reframe_fixture(name: &str, g: [(usize, bool); 3], b: [(usize, bool); 3]) -> String {
    let text = fixture_text(name);
    let mut out = String::new();
    for (i, l) in text.lines().enumerate() {
        if i == 0 {
            out.push_str(l);
            out.push('\n');
            continue;
        }
        let c: Vec<&str> = l.split(',').collect();
        let neg = |s: &str| match s.strip_prefix('-') {
            Some(p) => p.to_string(),
            None => format!("-{s}"),
        };
        let pick = |base: usize, m: [(usize, bool); 3], k: usize| {
            let (axis, flip) = m[k];
            let v = c[base + axis];
            if flip { neg(v) } else { v.to_string() }
        };
        let mut cells: Vec<String> = c[..3].iter().map(|s| s.to_string()).collect();
        cells.extend((0..3).map(|k| pick(3, g, k)));
        cells.extend((0..3).map(|k| pick(6, b, k)));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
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

const ID: [(usize, bool); 3] = [(0, false), (1, false), (2, false)];

/// A vendor whose x and y are swapped (a mirror) gave a mirrored azimuth
/// that no QC can see: G·B and |B| do not change. `--axes y,x,z` maps the
/// file back, and then every added column is the original's (the `_corr`
/// columns are in magfix's frame); without it the azimuths come out
/// mirrored (A → 360° − A), QC passes alike and nothing warns — which is
/// why the README asks for a check against the test vector.
#[test]
fn swapped_x_and_y_corrected_with_axes_equal_the_original() {
    let swap = [(1, false), (0, false), (2, false)];
    let want = correct_frame(&fixture_text("rotation.csv"), &[]).0;
    let csv = reframe_fixture("rotation.csv", swap, swap);
    for extra in [
        &["--axes", "y,x,z"][..],
        &["--g-axes", "y,x,z", "--b-axes=y,x,z"],
    ] {
        assert_eq!(correct_frame(&csv, extra).0, want, "{extra:?}");
    }
    let (got, sum, err) = correct_frame(&csv, &[]);
    // A mirrored convention cannot be seen: no frame warning. (The fixture's
    // 2.2 % isotropic soft iron carries the earth-frame warning, which a
    // mirror does not change.)
    let frame_free = |w: &str| w.contains("possible external (earth-frame) disturbance");
    assert!(
        err.lines()
            .filter(|l| l.contains("warning"))
            .all(frame_free),
        "{err}"
    );
    assert!(sum.as_array().unwrap().iter().all(|g| {
        g["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .all(|w| frame_free(w.as_str().unwrap()))
    }));
    for (g, w) in got.iter().zip(&want) {
        // inc_deg identical; azi_raw_deg mirrored to the printed digit.
        assert_eq!(g[0], w[0]);
        let (a, b): (f64, f64) = (g[1].parse().unwrap(), w[1].parse().unwrap());
        assert!(
            ((a + b) % 360.0).abs() <= 1.5e-6 || ((a + b) % 360.0 - 360.0).abs() <= 1.5e-6,
            "{a} {b}"
        );
        assert_eq!((&g[14], &g[12]), (&w[14], &w[12]), "qc and noise alike");
    }
}

/// y and z reversed (a rotation by 180° about x): every inclination I reads
/// 180° − I and the azimuth A + 180°. In a well whose md increases down the
/// file that betrays itself (the tool would point up hole everywhere): it is
/// now a warning, and `--axes x,-y,-z` gives the original's columns.
#[test]
fn reversed_z_warns_in_a_well_and_axes_undo_it() {
    let yz = [(0, false), (1, true), (2, true)];
    let want = correct_frame(&fixture_text("well.csv"), &[]);
    assert!(!want.2.contains("above 90°"), "{}", want.2);
    let csv = reframe_fixture("well.csv", yz, yz);
    let (got, _, err) = correct_frame(&csv, &["--axes", "x,-y,-z"]);
    assert_eq!(got, want.0);
    assert_eq!(err, want.2);
    let (got, sum, err) = correct_frame(&csv, &[]);
    assert!(err.contains("every inclination is above 90°"), "{err}");
    let w = sum[0]["warnings"].as_array().unwrap();
    assert!(
        w.iter().any(|w| w.as_str().unwrap().contains("z axis")),
        "{w:?}"
    );
    for (g, w) in got.iter().zip(&want.0) {
        let (a, b): (f64, f64) = (g[0].parse().unwrap(), w[0].parse().unwrap());
        assert!((a + b - 180.0).abs() <= 1.5e-6, "inc {a} {b}");
    }
}

/// G and B in different frames (x and y swapped in B only) change G·B, so
/// the dip: with a reference, a median dip far from it now warns; the right
/// `--b-axes` gives the original's columns.
#[test]
fn g_and_b_in_different_frames_warn_through_the_dip() {
    let swap = [(1, false), (0, false), (2, false)];
    let want = correct_frame(&fixture_text("well.csv"), &[]).0;
    let csv = reframe_fixture("well.csv", ID, swap);
    assert_eq!(correct_frame(&csv, &["--b-axes", "y,x,z"]).0, want);
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let o = crate::util::run(
        &[
            "correct",
            s(&inp),
            "--method",
            "none",
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
        ],
        None,
    );
    assert!(o.ok(), "{}", o.stderr);
    assert!(
        o.stderr.contains("G and B are in different frames"),
        "{}",
        o.stderr
    );
}

/// An axis mapping that is not a signed permutation is a usage error, as is
/// --axes with --g-axes.
#[test]
fn bad_axis_mappings_are_usage_errors() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", crate::util::GOOD.as_bytes());
    for bad in [
        &["--axes", "x,x,z"][..],
        &["--axes", "x,y"],
        &["--b-axes", "x,y,w"],
        &["--axes", "x,y,z", "--g-axes", "x,y,z"],
    ] {
        let mut args = vec!["correct", s(&inp)];
        args.extend_from_slice(bad);
        let o = crate::util::run(&args, None);
        assert_eq!(o.code, Some(2), "{bad:?}: {}", o.stderr);
    }
    let o = crate::util::run(&["correct", s(&inp), "--axes", "x,x,z"], None);
    assert!(o.stderr.contains("axis x appears twice"), "{}", o.stderr);
}

/// The README's convention check: the test vector written by a tool with x
/// and y swapped reads mirrored without `--axes` and as the vector's
/// attitude (I 60°, A 79°, T 30°) with `--axes y,x,z`; the numbers are the
/// README's.
#[test]
fn readme_convention_check_numbers() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "tv.csv",
        b"gx,gy,gz,bx,by,bz\n-0.75,-0.433013,0.5,-41971.515,-6718.952,26329.595\n",
    );
    let cells = |extra: &[&str]| {
        let mut args = vec!["correct", s(&inp), "--method", "none"];
        args.extend_from_slice(extra);
        let c = added_cells(&run_ok(&args, None).stdout).remove(0);
        (c[0].clone(), c[1].clone(), c[5].clone())
    };
    let readme = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"),
    )
    .unwrap();
    let (i, a, t) = cells(&[]);
    assert_eq!(
        (i.as_str(), a.as_str(), t.as_str()),
        ("60.000004", "281.000012", "59.999983")
    );
    let (i2, a2, t2) = cells(&["--axes", "y,x,z"]);
    assert_eq!(
        (i2.as_str(), a2.as_str(), t2.as_str()),
        ("60.000004", "78.999988", "30.000017")
    );
    for n in [i, a, t, a2, t2] {
        assert!(readme.contains(&format!("{n}°")), "README lacks {n}°");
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

/// Option values outside their documented range were accepted (exit 0 with
/// garbage: `--declination-deg 1e20` gave a constant true azimuth on every
/// row; `--field-nt 1e-320`, `--tol-* 1e300`, `report --max-points 0`), or
/// refused with status 1 (`--field-nt 0`, `--min-inc-deg 91`,
/// `--tol-b-nt=-300`), or taken for an unknown flag (`--tol-g-mg -2.5`).
/// Every one is now a usage error: status 2, clap's message naming the
/// option and its valid range, before any file is read or written.
#[test]
fn every_out_of_range_option_value_is_a_usage_error_naming_the_option() {
    use crate::util::assert_usage_error;
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    let inp = s(&inp).to_string();
    let out_dir = tempdir();
    let out = out_dir.path().join("out.csv");
    let out = s(&out).to_string();
    let reference = ["--field-nt", "50000", "--dip-deg", "60"];
    // (the arguments after the input, the option the message must name)
    let survey_cases: &[(&[&str], &str)] = &[
        (&["--declination-deg", "1e20"], "--declination-deg"),
        (&["--declination-deg", "-180.5"], "--declination-deg"),
        (
            &["--grid-convergence-deg", "1e20"],
            "--grid-convergence-deg",
        ),
        (&["--grid-convergence-deg", "nan"], "--grid-convergence-deg"),
        (&["--tol-g-mg", "1e300"], "--tol-g-mg"),
        (&["--tol-g-mg", "-2.5"], "--tol-g-mg"),
        (&["--tol-g-mg", "0"], "--tol-g-mg"),
        (&["--tol-b-nt=-300"], "--tol-b-nt"),
        (&["--tol-b-nt", "1e300"], "--tol-b-nt"),
        (&["--tol-dip-deg", "1e300"], "--tol-dip-deg"),
        (&["--tol-dip-deg", "inf"], "--tol-dip-deg"),
        (&["--min-inc-deg", "91"], "--min-inc-deg"),
        (&["--min-inc-deg", "90"], "--min-inc-deg"),
        (&["--min-inc-deg", "-1"], "--min-inc-deg"),
        (&["--min-samples", "0"], "--min-samples"),
        (&["--min-samples", "-3"], "--min-samples"),
        (&["--min-samples", "1e12"], "--min-samples"),
        (&["--threads", "0"], "--threads"),
        (&["--threads", "100000"], "--threads"),
        (&["--eps-nt=-5"], "--eps-nt"),
        (&["--eps-nt", "-5"], "--eps-nt"),
        (&["--eps-nt", "1e300"], "--eps-nt"),
    ];
    let reference_cases: &[(&[&str], &str)] = &[
        (&["--field-nt", "1e-320", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "1e23", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "0", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "-1", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "999", "--dip-deg", "60"], "--field-nt"),
        (&["--field-nt", "50000", "--dip-deg", "91"], "--dip-deg"),
        (&["--field-nt", "50000", "--dip-deg", "-90.01"], "--dip-deg"),
        (
            &["--lat", "91", "--lon", "2", "--date", "2026-01-01"],
            "--lat",
        ),
        (
            &["--lat", "58", "--lon", "-181", "--date", "2026-01-01"],
            "--lon",
        ),
        (
            &["--lat", "58", "--lon", "2", "--date", "2031-01-01"],
            "--date",
        ),
        (
            &["--lat", "58", "--lon", "2", "--date", "1899-12-31"],
            "--date",
        ),
        (
            &["--lat", "58", "--lon", "2", "--date", "2026-02-30"],
            "--date",
        ),
        (
            &[
                "--lat",
                "58",
                "--lon",
                "2",
                "--date",
                "2026-01-01",
                "--altitude-m",
                "1e9",
            ],
            "--altitude-m",
        ),
        (
            &[
                "--lat",
                "58",
                "--lon",
                "2",
                "--date",
                "2015-01-01",
                "--model",
                "wmm2025",
            ],
            "--date",
        ),
        // Combinations.
        (&["--declination-deg", "3"], "--declination-deg"),
        (&["--grid-convergence-deg", "1"], "--grid-convergence-deg"),
    ];
    let mut cases: Vec<Vec<String>> = Vec::new();
    let mut names: Vec<&str> = Vec::new();
    for cmd in ["correct", "qc", "report"] {
        for (extra, name) in survey_cases {
            let mut a = vec![cmd, inp.as_str(), "--method", "none"];
            a.extend(reference);
            a.extend(*extra);
            cases.push(a.iter().map(|x| x.to_string()).collect());
            names.push(name);
        }
        for (extra, name) in reference_cases {
            let mut a = vec![cmd, inp.as_str(), "--method", "none"];
            a.extend(*extra);
            cases.push(a.iter().map(|x| x.to_string()).collect());
            names.push(name);
        }
    }
    let mut others: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["qc", &inp, "--fail-on-qc", "--method", "none"],
            "--fail-on-qc",
        ),
        (vec!["correct", &inp, "--method", "msa"], "--method msa"),
        (
            vec!["correct", &inp, "--method", "short-collar"],
            "--method short-collar",
        ),
        (vec!["qc", &inp, "--method", "msa"], "--method msa"),
        (
            vec!["qc", &inp, "--method", "short-collar"],
            "--method short-collar",
        ),
        (vec!["report", &inp, "--max-points", "0"], "--max-points"),
        (vec!["report", &inp, "--max-points", "99"], "--max-points"),
        (
            vec!["report", &inp, "--figure-groups", "-1"],
            "--figure-groups",
        ),
        (
            vec!["report", &inp, "--figure-groups", "10001"],
            "--figure-groups",
        ),
        (
            vec![
                "reference",
                "--lat",
                "-91",
                "--lon",
                "0",
                "--date",
                "2026-01-01",
            ],
            "--lat",
        ),
        (
            vec![
                "reference",
                "--lat",
                "0",
                "--lon",
                "1e20",
                "--date",
                "2026-01-01",
            ],
            "--lon",
        ),
        (
            vec![
                "reference",
                "--lat",
                "0",
                "--lon",
                "0",
                "--date",
                "2026-01-01",
                "--altitude-m",
                "-20000",
            ],
            "--altitude-m",
        ),
        (
            vec![
                "reference",
                "--lat",
                "0",
                "--lon",
                "0",
                "--date",
                "June 1st",
            ],
            "--date",
        ),
    ];
    let sim: &[(&str, &[&str], &str)] = &[
        ("rotation", &["--bursts", "1000000000"], "--bursts"),
        (
            "rotation",
            &["--toolface-step-deg", "0.001"],
            "--toolface-step-deg",
        ),
        (
            "rotation",
            &["--toolface-step-deg", "0"],
            "--toolface-step-deg",
        ),
        (
            "rotation",
            &["--samples-per-station", "0"],
            "--samples-per-station",
        ),
        (
            "rotation",
            &["--samples-per-station", "100000"],
            "--samples-per-station",
        ),
        ("rotation", &["--inc-deg", "0"], "--inc-deg"),
        ("rotation", &["--inc-deg", "180"], "--inc-deg"),
        ("rotation", &["--azimuths-deg", "30,400"], "--azimuths-deg"),
        (
            "rotation",
            &["--toolface-start-deg", "1e300"],
            "--toolface-start-deg",
        ),
        ("rotation", &["--noise-nt=-1"], "--noise-nt"),
        ("rotation", &["--noise-nt", "1e300"], "--noise-nt"),
        ("rotation", &["--noise-g", "5"], "--noise-g"),
        ("rotation", &["--spike-fraction", "1.5"], "--spike-fraction"),
        ("rotation", &["--spike-nt", "4000,800"], "--spike-nt"),
        ("rotation", &["--burst-nt", "0,1e300"], "--burst-nt"),
        ("rotation", &["--burst-len", "0"], "--burst-len"),
        ("rotation", &["--field-nt", "1e23"], "--field-nt"),
        ("rotation", &["--field-nt", "0"], "--field-nt"),
        ("rotation", &["--dip-deg", "95"], "--dip-deg"),
        (
            "rotation",
            &["--hard-iron-nt", "1e300,0,0"],
            "--hard-iron-nt",
        ),
        (
            "rotation",
            &["--hard-iron-random", "--hard-iron-radial-max-nt", "-5"],
            "--hard-iron-radial-max-nt",
        ),
        (
            "rotation",
            &["--hard-iron-axial-range-nt", "100,-100"],
            "--hard-iron-axial-range-nt",
        ),
        (
            "rotation",
            &["--soft-iron-scale", "0,1"],
            "--soft-iron-scale",
        ),
        (
            "rotation",
            &["--soft-iron-cross", "0.9"],
            "--soft-iron-cross",
        ),
        ("rotation", &["--seed", "-1"], "--seed"),
        ("well", &["--stations", "50000000"], "--stations"),
        ("well", &["--stations", "0"], "--stations"),
        ("well", &["--runs", "0"], "--runs"),
        ("well", &["--runs", "151"], "--runs"),
        ("well", &["--md-step-m", "0"], "--md-step-m"),
        ("well", &["--md-start-m", "-5"], "--md-start-m"),
        (
            "well",
            &["--build-deg-per-30m", "100"],
            "--build-deg-per-30m",
        ),
        (
            "well",
            &["--turn-deg-per-30m", "-1e300"],
            "--turn-deg-per-30m",
        ),
        ("well", &["--start-inc-deg", "181"], "--start-inc-deg"),
        ("well", &["--max-inc-deg", "-1"], "--max-inc-deg"),
        ("well", &["--start-azi-deg", "360"], "--start-azi-deg"),
        (
            "well",
            &["--disturbed-stations", "10", "--disturbed-start", "145"],
            "--disturbed-start",
        ),
        (
            "well",
            &["--disturbed-ned-nt", "0,0,1e300"],
            "--disturbed-ned-nt",
        ),
        (
            "well",
            &["--stations", "5", "--bursts", "5", "--burst-len", "2"],
            "--bursts",
        ),
    ];
    for (geometry, extra, name) in sim {
        let mut a = vec!["simulate", geometry, "-o", out.as_str()];
        a.extend(*extra);
        others.push((a, name));
    }
    for (a, name) in others {
        cases.push(a.iter().map(|x| x.to_string()).collect());
        names.push(name);
    }
    assert!(cases.len() > 150, "{} cases", cases.len());
    for (a, name) in cases.iter().zip(names) {
        let args: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = run(&args, None);
        assert_eq!(o.code, Some(2), "magfix {args:?}: {}", o.stderr);
        assert_usage_error(&o, name);
        assert!(
            o.stderr.contains("valid: ") || o.stderr.contains("Usage: magfix"),
            "magfix {args:?}: the range or the usage line: {}",
            o.stderr
        );
    }
    assert!(listing(out_dir.path()).is_empty(), "nothing written");
}

/// Short-collar's per-row results named the row by its index inside the
/// group (0 for the first row of every group), not by its data row in the
/// file like every other message: `per_station[k][0]` is now the data row
/// (file line − 2), so the second group's first row is 4, not 0.
#[test]
fn short_collar_rows_are_file_rows_not_group_indexes() {
    let dir = tempdir();
    // Inclination 30.7°, azimuth 48.9°: outside the forbidden bands.
    let row = "0.1,-0.5,0.86,20000,100,40000";
    let mut text = String::from("group,gx,gy,gz,bx,by,bz\n");
    for g in ["A", "B"] {
        for _ in 0..4 {
            text.push_str(&format!("{g},{row}\n"));
        }
    }
    let inp = write(dir.path(), "in.csv", text.as_bytes());
    let sum = dir.path().join("s.json");
    let out = dir.path().join("out.csv");
    run_ok(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&out),
            "--summary",
            s(&sum),
            "--method",
            "short-collar",
            "--field-nt",
            "50000",
            "--dip-deg",
            "60",
        ],
        None,
    );
    let v = read_json(&sum);
    for (g, first) in [(0, 0), (1, 4)] {
        let per = v[g]["short_collar"]["per_row"].as_array().unwrap();
        let rows: Vec<u64> = per.iter().map(|p| p["row"].as_u64().unwrap()).collect();
        let want: Vec<u64> = (0..4).map(|k| first + k).collect();
        assert_eq!(rows, want, "group {g}");
    }
}

/// An MSA-excluded station was "station starting at data row N (line N+2)",
/// a sentence built by the library (which knows neither labels nor lines);
/// the summary now holds the station id and its first data row, and the
/// report names the station by the file's label.
#[test]
fn excluded_stations_are_named_by_their_label() {
    let dir = tempdir();
    // The well fixture with its station labels renamed ST-<n>.
    let text = fixture_text("well.csv");
    let mut csv = String::new();
    for (i, l) in text.lines().enumerate() {
        let mut c: Vec<String> = l.split(',').map(String::from).collect();
        if i > 0 {
            c[1] = format!("ST-{}", c[1]);
        }
        csv.push_str(&c.join(","));
        csv.push('\n');
    }
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let html = dir.path().join("r.html");
    let sum = dir.path().join("s.json");
    let out = dir.path().join("o.csv");
    let reference = ["--field-nt", "50000", "--dip-deg", "65"];
    let mut args = vec!["correct", s(&inp), "-o", s(&out), "--summary", s(&sum)];
    args.extend(reference);
    run_ok(&args, None);
    let v = read_json(&sum);
    let ex = v[0]["msa"]["excluded_stations"].as_array().unwrap();
    let got: Vec<(u64, u64)> = ex
        .iter()
        .map(|x| {
            (
                x["station"].as_u64().unwrap(),
                x["first_data_row"].as_u64().unwrap(),
            )
        })
        .collect();
    // The casing stations 40–42: one sample each, ids in order of appearance.
    assert_eq!(got, [(40, 40), (41, 41), (42, 42)]);
    let mut args = vec!["report", s(&inp), "-o", s(&html)];
    args.extend(reference);
    run_ok(&args, None);
    let page = std::fs::read_to_string(&html).unwrap();
    for k in 40..=42 {
        let want = format!("station &#39;ST-{k}&#39; from data row {k} (");
        assert!(page.contains(&want), "{want}");
    }
    assert!(!page.contains("station starting at"));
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

/// Found by the fuzz driver: `--eps-nt 1e-300` exited 1 with the value
/// printed in hundreds of digits, where every other out-of-range option
/// value is a usage error. A radius below 0.001 nT (far below any
/// magnetometer's resolution) is now out of `--eps-nt`'s range.
#[test]
fn a_tiny_eps_is_a_usage_error() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", GOOD.as_bytes());
    for e in ["1e-300", "0.0009"] {
        let o = crate::util::run(
            &[
                "correct",
                s(&inp),
                "--field-nt",
                "50000",
                "--dip-deg",
                "60",
                "--eps-nt",
                e,
            ],
            None,
        );
        crate::util::assert_usage_error(&o, "--eps-nt");
        assert!(o.stderr.len() < 600, "short message: {}", o.stderr);
    }
    let o = crate::util::run(
        &[
            "correct",
            s(&inp),
            "--field-nt",
            "50000",
            "--dip-deg",
            "60",
            "--eps-nt",
            "0.001",
        ],
        None,
    );
    assert_ne!(o.code, Some(2), "0.001 nT is in range: {}", o.stderr);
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

/// `--shared-interference` (issue 15 §2): refused with status 2 where it
/// cannot apply (another method, no reference, a well), and with it the
/// output and summary are byte-identical with 1 and 2 threads.
#[test]
fn shared_interference_refusals_and_determinism() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let rot = root.join("fixtures/rotation.csv");
    let well = root.join("fixtures/well.csv");
    let (rot, well) = (rot.to_str().unwrap(), well.to_str().unwrap());
    let o = crate::util::run(
        &[
            "correct",
            rot,
            "--method",
            "paper",
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "--shared-interference",
        ],
        None,
    );
    crate::util::assert_usage_error(&o, "--shared-interference");
    let o = crate::util::run(&["correct", rot, "--shared-interference"], None);
    crate::util::assert_usage_error(&o, "--shared-interference");
    let o = crate::util::run(
        &[
            "correct",
            well,
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "--shared-interference",
        ],
        None,
    );
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(
        o.stderr.contains("not a rotation test") && o.stderr.contains("--shared-interference"),
        "{}",
        o.stderr
    );
    let dir = crate::util::tempdir();
    let mut outs = Vec::new();
    for t in ["1", "2"] {
        let (csv, js) = (
            dir.path().join(format!("o{t}.csv")),
            dir.path().join(format!("s{t}.json")),
        );
        crate::util::run_ok(
            &[
                "correct",
                rot,
                "--field-nt",
                "50000",
                "--dip-deg",
                "65",
                "--shared-interference",
                "--threads",
                t,
                "-o",
                csv.to_str().unwrap(),
                "--summary",
                js.to_str().unwrap(),
            ],
            None,
        );
        outs.push((std::fs::read(&csv).unwrap(), std::fs::read(&js).unwrap()));
    }
    assert!(outs[0] == outs[1], "threads 1 and 2 differ");
    let s: serde_json::Value = serde_json::from_slice(&outs[0].1).unwrap();
    for g in s.as_array().unwrap() {
        let sh = &g["shared_interference"];
        assert_eq!(sh["groups"].as_array().unwrap().len(), 4);
        assert!(sh["agreement"]["dof"].as_u64().unwrap() == 18, "{sh}");
        assert!(g["azimuth_sigma_deg"].as_f64().unwrap() < 0.01, "{g}");
    }
}

/// Issue 14 §3: a file without a group column in which the BHA changed
/// halfway (axial bias 400 → 1300 nT at station 150 of 300) was corrected as
/// one run with no warning. Now the change is warned with its md and
/// evidence and suggests --split-runs; with --split-runs the summary has the
/// two runs `#1` and `#2` (the file's one group has the empty label), split
/// where the axial bias changed, and the output rows are as many as the input
/// rows, in order.
#[test]
fn bha_change_is_warned_and_split_with_split_runs() {
    use magfix::simulate::{BhaChange, ErrorSpec, HardIronSpec, WellSpec, simulate_well};
    let spec = WellSpec {
        stations: 300,
        md_step_m: 10.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        turn_deg_per_30m: 0.5,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([80.0, -60.0, 400.0]),
            noise_nt: 30.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        bha_change: Some(BhaChange {
            station: 150,
            hard_iron_nt: [80.0, -60.0, 1300.0],
        }),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 1).unwrap();
    let mut csv = String::from("md,gx,gy,gz,bx,by,bz\n");
    for r in &sim.rows {
        let (g, b) = (r.reading.g, r.reading.b);
        csv += &format!(
            "{},{},{},{},{},{},{}\n",
            r.md.unwrap(),
            g.x,
            g.y,
            g.z,
            b.x,
            b.y,
            b.z
        );
    }
    let dir = tempdir();
    let input = write(dir.path(), "two_runs.csv", csv.as_bytes());
    let field = format!("{}", spec.reference.total_nt());
    let dip = format!("{}", spec.reference.dip_deg());
    let md_150 = format!("md {}", sim.rows[150].md.unwrap());
    for split in [false, true] {
        let summary = dir.path().join(format!("s{split}.json"));
        let out = dir.path().join(format!("o{split}.csv"));
        let mut args = vec![
            "correct",
            s(&input),
            "-o",
            s(&out),
            "--summary",
            s(&summary),
            "--field-nt",
            &field,
            "--dip-deg",
            &dip,
        ];
        if split {
            args.push("--split-runs");
        }
        run_ok(&args, None);
        let j = read_json(&summary);
        let groups = j.as_array().unwrap();
        let rows = std::fs::read_to_string(&out).unwrap();
        assert_eq!(rows.lines().count(), 301);
        let text = groups[0]["warnings"].to_string();
        if split {
            let labels: Vec<&str> = groups
                .iter()
                .map(|g| g["group"].as_str().unwrap())
                .collect();
            assert_eq!(labels, ["#1", "#2"], "{j}");
            assert_eq!(groups[0]["n_samples"], 150);
            let second = groups[1]["warnings"].to_string();
            assert!(
                second.contains("run 2 of 2") && second.contains(&md_150),
                "{second}"
            );
        } else {
            assert_eq!(groups.len(), 1);
            assert!(
                text.contains("--split-runs") && text.contains(&md_150) && text.contains("√F"),
                "{text}"
            );
        }
    }
}

/// Lengths whose squares overflow (md of 1e150) made the error model's
/// covariance NaN: `magfix survey` stopped with "internal error … please
/// report this input", and `magfix report` printed a NaN ellipse azimuth in
/// the trajectory caption (hidden from the non-finite guard by the caption's
/// escaping). The library refuses the covariance now: a plain error naming
/// the station, and a report without those ellipses that says why.
#[test]
fn survey_lengths_beyond_the_error_model_are_an_error_not_a_nan() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "h.csv",
        b"md,inc,azi\n0,0,0\n1e150,10,20\n2e150,20,30\n",
    );
    let reference = [
        "--field-nt",
        "50000",
        "--dip-deg",
        "65",
        "--declination-deg",
        "0",
    ];
    let mut a = vec!["survey", s(&inp)];
    a.extend(reference);
    let o = run(&a, None);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains("too large for the error model") && !o.stderr.contains("internal error"),
        "{}",
        o.stderr
    );
    // --tool-code none: the positions alone are still given.
    let mut a = vec!["survey", s(&inp), "--tool-code", "none"];
    a.extend(reference);
    run_ok(&a, None);

    let inp = write(
        dir.path(),
        "r.csv",
        b"md,gx,gy,gz,bx,by,bz\n\
          0,0,-0.5,0.8660254,20000,0,40000\n\
          1e150,0.1,-0.5,0.8660254,20000,100,40000\n\
          2e150,0.1,-0.5,0.8660254,20000,100,40000\n",
    );
    let out = dir.path().join("r.html");
    let mut a = vec!["report", s(&inp), "-o", s(&out), "--method", "short-collar"];
    a.extend(reference);
    let o = run_with_deadline(&a, 120);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let html = std::fs::read_to_string(&out).unwrap();
    let bad = non_finite_tokens(&html);
    assert!(bad.is_empty(), "non-finite numbers in the report: {bad:?}");
    assert!(!html.contains("&#78;aN") && !html.contains("&#105;nf"));
    assert!(
        html.contains("raw: no ellipses (MWD+SRGM: station 1")
            && html.contains("too large for the error model"),
        "the caption says why there are no ellipses"
    );
}

/// `--shared-interference` with one group next to a casing (issue 15
/// §3(3)): the shared-iron bench (`fixtures/bench.csv`) and one more group
/// simulated with a field of 1 500 nT fixed in the earth frame along its
/// bearing. Before, the casing group was corrected with the fit it had
/// pulled off (and pulled every other bearing off with it), its rows said
/// nothing and its σ was a few thousandths of a degree; now the summary
/// names it as left out, its rows say `external_disturbance` in `qc`, its
/// warning says why, and its σ includes the unexplained field.
#[test]
fn shared_interference_names_a_group_next_to_a_casing() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let bench = std::fs::read_to_string(root.join("fixtures/bench.csv")).unwrap();
    let dir = crate::util::tempdir();
    let one = dir.path().join("one.csv");
    let args = [
        &["simulate"],
        crate::util::CASING_ROTATION,
        &["-o", one.to_str().unwrap()],
    ];
    crate::util::run_ok(&args.concat(), None);
    let one = std::fs::read_to_string(&one).unwrap();
    let mut csv = bench.clone();
    for l in one.lines().skip(1) {
        csv.push_str(&l.replacen("azi150,", "casing150,", 1));
        csv.push('\n');
    }
    let input = crate::util::write(dir.path(), "in.csv", csv.as_bytes());
    let (out, js) = (dir.path().join("o.csv"), dir.path().join("s.json"));
    let o = crate::util::run_ok(
        &[
            "correct",
            input.to_str().unwrap(),
            "--field-nt",
            "50050",
            "--dip-deg",
            "45.2",
            "--shared-interference",
            "-o",
            out.to_str().unwrap(),
            "--summary",
            js.to_str().unwrap(),
        ],
        None,
    );
    assert!(
        o.stderr
            .contains("group 'casing150': possible external (earth-frame) disturbance")
            && o.stderr.contains("left out of the shared fit"),
        "{}",
        o.stderr
    );
    let summary = crate::util::read_json(&js);
    let groups = summary
        .get("groups")
        .unwrap_or(&summary)
        .as_array()
        .unwrap()
        .clone();
    assert_eq!(groups.len(), 11);
    for g in &groups {
        let name = g["group"].as_str().unwrap();
        let s = &g["shared_interference"];
        assert_eq!(s["agreement"]["excluded"], serde_json::json!(["casing150"]));
        assert_eq!(s["agreement"]["agree"], true);
        assert_eq!(s["excluded"], name == "casing150", "{name}");
        let sigma = g["azimuth_sigma_deg"].as_f64().unwrap();
        if name == "casing150" {
            assert!(sigma > 0.5, "{name}: σ {sigma}");
        } else {
            assert!(sigma < 0.01, "{name}: σ {sigma}");
        }
    }
    let text = String::from_utf8(std::fs::read(&out).unwrap()).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let qc = header.iter().position(|h| *h == "qc").unwrap();
    let (mut casing, mut others) = (0, 0);
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        let noted = cells[qc].split(';').any(|n| n == "external_disturbance");
        if cells[0] == "casing150" {
            assert!(noted, "{l}");
            casing += 1;
        } else {
            assert!(!noted, "{l}");
            others += 1;
        }
    }
    assert_eq!((casing, others), (288, 2880));
}

/// Issue 14 §4: MSA and short-collar state each row's azimuth σ in the
/// `azi_sigma_deg` column; methods without a per-station σ leave it empty;
/// the cell is empty where the azimuth is (forbidden short-collar rows keep
/// their raw azimuth and state no σ; nor do stations MSA excluded as
/// disturbed). On the well fixture the stated σ covers the error: ≥ 95 % of
/// the clean rows within 3σ of the truth (the rows share one bias and one
/// reference error, so they are not independent draws and no binomial
/// bound applies; 95 % is a floor for a σ that is not far too small —
/// the seeded coverage test is crates/fit/tests/short_collar_sigma.rs).
#[test]
fn msa_and_short_collar_state_a_per_row_azimuth_sigma() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let well = root.join("fixtures/well.csv");
    let truth = std::fs::read_to_string(root.join("fixtures/well_truth.csv")).unwrap();
    let mut t = truth.lines();
    let th: Vec<&str> = t.next().unwrap().split(',').collect();
    let col = |n: &str| th.iter().position(|c| *c == n).unwrap();
    let (ta, tk) = (col("azi_deg"), col("kind"));
    let truth: Vec<(f64, bool)> = t
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[ta].parse().unwrap(), c[tk] == "none")
        })
        .collect();
    let dir = tempdir();
    for (method, stated) in [
        ("msa", true),
        ("short-collar", true),
        ("auto", true),
        ("paper", false),
        ("none", false),
    ] {
        let out = dir.path().join(format!("{method}.csv"));
        crate::util::run_ok(
            &[
                "correct",
                well.to_str().unwrap(),
                "--method",
                method,
                "--field-nt",
                "50000",
                "--dip-deg",
                "65",
                "-o",
                s(&out),
            ],
            None,
        );
        let text = std::fs::read_to_string(&out).unwrap();
        let mut lines = text.lines();
        let h: Vec<&str> = lines.next().unwrap().split(',').collect();
        let at = |n: &str| h.iter().position(|c| *c == n).unwrap();
        let (ia, is, iq) = (at("azi_deg"), at("azi_sigma_deg"), at("qc"));
        let (mut n, mut within, mut with_sigma) = (0, 0, 0);
        let mut zz = Vec::new();
        for (l, (truth_azi, clean)) in lines.zip(&truth) {
            let c: Vec<&str> = l.split(',').collect();
            assert!(!c[is].contains("NaN") && !c[is].contains("inf"), "{l}");
            if !stated || c[ia].is_empty() {
                assert_eq!(c[is], "", "{method}: {l}");
                continue;
            }
            if c[iq].contains("short_collar_forbidden") || c[iq].contains("station_excluded") {
                assert_eq!(c[is], "", "{method}: {l}");
                continue;
            }
            let sigma: f64 = c[is].parse().unwrap();
            assert!(sigma > 0.0 && sigma < 10.0, "{method}: {l}");
            with_sigma += 1;
            if *clean {
                let a: f64 = c[ia].parse().unwrap();
                let e = (a - truth_azi + 540.0).rem_euclid(360.0) - 180.0;
                n += 1;
                within += usize::from(e.abs() <= 3.0 * sigma);
                zz.push(e / sigma);
            }
        }
        if stated {
            // The well turns into the forbidden band: 67 rows of 150 corrected by
            // short-collar.
            assert!(with_sigma > 60, "{method}: {with_sigma} rows with a σ");
            let frac = within as f64 / n as f64;
            eprintln!(
                "{method}: {:.1} % of {n} clean rows within 3σ",
                100.0 * frac
            );
            assert!(frac >= 0.95, "{method}: {:.1} % within 3σ", 100.0 * frac);
            // Against inflation (a σ so large that everything is covered):
            // for a correct σ the RMS of error ÷ σ over the rows is 1. The
            // rows share one correction error, so on this one well it is one
            // draw, not an average; measured 1.04 (short-collar), 0.81 (auto)
            // and 0.46 (msa: biases only, whose a-posteriori noise absorbs
            // the fixture's unmodelled 1 % soft iron, so its σ is honestly
            // large). The floor 0.3 fails a σ more than 3.3× a correct one
            // on every row (e.g. degrees taken for radians, 57×).
            let rms = (zz.iter().map(|z| z * z).sum::<f64>() / zz.len() as f64).sqrt();
            eprintln!("{method}: RMS of error/σ {rms:.2}");
            assert!(rms >= 0.3, "{method}: RMS of error/σ {rms:.2}: σ inflated");
        }
    }
}

/// Issue 14 §3: `report --split-runs` shows the runs `correct --split-runs`
/// corrects, not the group corrected as one run (whose bz, ≈ 850 nT, lies
/// between the two BHAs' 400 and 1 300): each run is a group of the report,
/// `#1` and `#2`, with its own sections, figures and table rows, and the
/// axial bias each run's MSA found (≈ 400 and ≈ 1 300 nT, within 4σ of the
/// truth).
#[test]
fn report_with_split_runs_shows_each_run() {
    use magfix::simulate::{BhaChange, ErrorSpec, HardIronSpec, WellSpec, simulate_well};
    let spec = WellSpec {
        stations: 300,
        md_step_m: 10.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        turn_deg_per_30m: 0.5,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([80.0, -60.0, 400.0]),
            noise_nt: 30.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        bha_change: Some(BhaChange {
            station: 150,
            hard_iron_nt: [80.0, -60.0, 1300.0],
        }),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 1).unwrap();
    let mut csv = String::from("md,gx,gy,gz,bx,by,bz\n");
    for r in &sim.rows {
        let (g, b) = (r.reading.g, r.reading.b);
        csv += &format!(
            "{},{},{},{},{},{},{}\n",
            r.md.unwrap(),
            g.x,
            g.y,
            g.z,
            b.x,
            b.y,
            b.z
        );
    }
    let dir = tempdir();
    let input = write(dir.path(), "two_runs.csv", csv.as_bytes());
    let field = format!("{}", spec.reference.total_nt());
    let dip = format!("{}", spec.reference.dip_deg());
    let mut htmls = Vec::new();
    for split in [false, true] {
        let out = dir.path().join(format!("r{split}.html"));
        let mut args = vec![
            "report",
            s(&input),
            "-o",
            s(&out),
            "--method",
            "msa",
            "--no-compare",
            "--field-nt",
            &field,
            "--dip-deg",
            &dip,
        ];
        if split {
            args.push("--split-runs");
        }
        run_ok(&args, None);
        htmls.push(std::fs::read_to_string(&out).unwrap());
    }
    // The summary table's MSA estimates, "…; bz V ± S; …", in group order.
    let bz = |html: &str| -> Vec<(f64, f64)> {
        html.split("; bz ")
            .skip(1)
            .map(|rest| {
                let mut w = rest.split_whitespace();
                let v: f64 = w.next().unwrap().parse().unwrap();
                assert_eq!(w.next(), Some("±"));
                let s: f64 = w.next().unwrap().trim_end_matches(';').parse().unwrap();
                (v, s)
            })
            .collect()
    };
    let (one, split) = (&htmls[0], &htmls[1]);
    assert!(!one.contains("<h2>Group #"), "one run drawn as runs");
    assert!(
        split.contains("<h2>Group #1") && split.contains("<h2>Group #2"),
        "each run its own section"
    );
    // One run: a single bz between the two BHAs'; split: each run's own.
    let b1 = bz(one);
    assert!(b1.iter().all(|&(v, _)| v < 1000.0), "{b1:?}");
    let b2 = bz(split);
    assert!(b2.len() >= 2, "{b2:?}");
    for (&(v, s), truth) in b2.iter().zip([400.0, 1300.0]) {
        assert!((v - truth).abs() <= 4.0 * s, "bz {v} ± {s} against {truth}");
    }
}

/// `report --split-runs`: a group whose correction failed was silently
/// shown unsplit, and a truth shorter than the records was sliced into
/// empty per-run truths without a word. Both now keep the group whole with
/// a note in its section saying why.
#[test]
fn report_split_runs_says_why_a_group_stays_whole() {
    use magfix::core::{Sample, SurveyRecord, Vector3};
    use magfix::simulate::{BhaChange, ErrorSpec, HardIronSpec, WellSpec, simulate_well};
    use magfix::{CorrectOptions, Method};
    use magfix_cli::report::{GroupData, ReportInput, render_report, split_runs};
    // A correction that fails: short-collar without a reference.
    let recs: Vec<SurveyRecord> = (0..6)
        .map(|i| SurveyRecord {
            row: i,
            station: None,
            md: None,
            sample: Sample::new(
                Vector3::new(0.5, 0.0, 0.866_025_4),
                Vector3::new(20_000.0, 1_000.0 * i as f64, 40_000.0),
            ),
        })
        .collect();
    let mut input = ReportInput::new("x.csv", vec![GroupData::new("g", recs)]);
    input.options = CorrectOptions {
        method: Method::ShortCollar,
        split_runs: true,
        ..CorrectOptions::default()
    };
    input.compare.clear();
    let out = split_runs(&input).unwrap();
    assert_eq!(out.groups.len(), 1);
    let note = &out.groups[0].notes;
    assert!(
        note.len() == 1 && note[0].contains("not split") && note[0].contains("failed"),
        "{note:?}"
    );
    let html = render_report(&input).unwrap();
    assert!(
        html.contains("[report] --split-runs: not split"),
        "no note in the section"
    );

    // A well the split cuts in two, with a truth of 10 values for 300 records.
    let spec = WellSpec {
        stations: 300,
        md_step_m: 10.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        turn_deg_per_30m: 0.5,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([80.0, -60.0, 400.0]),
            noise_nt: 30.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        bha_change: Some(BhaChange {
            station: 150,
            hard_iron_nt: [80.0, -60.0, 1300.0],
        }),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 1).unwrap();
    let recs: Vec<SurveyRecord> = sim
        .rows
        .iter()
        .enumerate()
        .map(|(i, r)| SurveyRecord {
            row: i,
            station: None,
            md: r.md,
            sample: r.reading,
        })
        .collect();
    let mut g = GroupData::new("well", recs);
    let opts = CorrectOptions {
        method: Method::Msa,
        reference: Some(spec.reference),
        split_runs: true,
        ..CorrectOptions::default()
    };
    let mut input = ReportInput::new("w.csv", vec![g.clone()]);
    input.options = opts.clone();
    // With a full truth the group is split (the case is one that splits).
    g.truth.azi_deg = Some(("azi_true".into(), vec![Some(1.0); 300]));
    input.groups = vec![g.clone()];
    let out = split_runs(&input).unwrap();
    assert!(out.groups.len() >= 2, "{}", out.groups.len());
    assert!(out.groups.iter().all(|g| g.notes.is_empty()));
    g.truth.azi_deg = Some(("azi_true".into(), vec![Some(1.0); 10]));
    input.groups = vec![g];
    let out = split_runs(&input).unwrap();
    assert_eq!(out.groups.len(), 1, "a short truth split anyway");
    let note = &out.groups[0].notes;
    assert!(
        note.len() == 1 && note[0].contains("'azi_true' has 10 values for 300 records"),
        "{note:?}"
    );
}
