//! Output safety: no output overwrites an input or another output, special files and symbolic links
//! are written through, read-only outputs are refused, closed pipes end quietly, and no output
//! holds inf or NaN.

use crate::util::{GOOD, assert_clean_failure, listing, read_json, run, run_ok, s, tempdir, write};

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
