//! CSV in and out: carried-through bytes, order, threads, streaming, stdin
//! and stdout.

use crate::util::*;

/// A file with a BOM, CRLF line ends, quoted fields (delimiters, quotes,
/// a line break, needless quotes), odd column names and interleaved groups.
fn tricky() -> (Vec<u8>, Vec<u8>, Vec<Vec<u8>>) {
    let header = " Weird Name ,GX,gy,\"gz\",bx,BY,bz,\u{fc}n\u{ef}code,,Group,station"
        .as_bytes()
        .to_vec();
    let rows: Vec<Vec<u8>> = vec![
        b"\"a, b\",0.1,-0.5,0.86,20000,100,40000,\"say \"\"hi\"\"\",x,A,s1".to_vec(),
        b"plain,0.1,-0.5,0.86,20010,100,40000,\"two\r\nlines\",,B,s1".to_vec(),
        b"\"12\", 0.1 ,-0.5,0.86,20020,100,40000,caf\xc3\xa9,  spaced  ,A,s2".to_vec(),
        b",0.1,-0.5,0.86,20030,100,40000,\"\",\"\",B , s1".to_vec(),
    ];
    let mut file = b"\xEF\xBB\xBF".to_vec();
    file.extend_from_slice(&header);
    for r in &rows {
        file.extend_from_slice(b"\r\n");
        file.extend_from_slice(r);
    }
    file.extend_from_slice(b"\r\n");
    (file, header, rows)
}

#[test]
fn carried_through_columns_are_byte_identical_and_rows_in_order() {
    let (file, header, rows) = tricky();
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", &file);
    let out = dir.path().join("out.csv");
    run_ok(
        &["correct", s(&inp), "-o", s(&out), "--method", "none"],
        None,
    );
    let bytes = std::fs::read(&out).unwrap();
    let raw: Vec<&[u8]> = rows.iter().map(Vec::as_slice).collect();
    let cells = split_rows(&bytes, &header, &raw);
    // `split_rows` checked the carried-through bytes row by row in input
    // order; the added cells must belong to the same rows, not be reordered
    // by group (A, B, A, B). The rows differ only in bx (20000, 20010,
    // 20020, 20030 nT), and with `--method none` each row's bx_corr is its
    // own bx, so a permutation of results moves a value to another row.
    let bx_corr: Vec<&str> = cells.iter().map(|c| c[6].as_str()).collect();
    assert_eq!(
        bx_corr,
        ["20000.000", "20010.000", "20020.000", "20030.000"],
        "added cells not on their own rows"
    );
    assert!(
        cells.iter().all(|c| !c[2].is_empty()),
        "every row has an azimuth"
    );
    // Without a reference: no true azimuth, no QC; no screening: no cluster.
    for c in &cells {
        assert_eq!(
            (
                c[3].as_str(),
                c[4].as_str(),
                c[12].as_str(),
                c[13].as_str(),
                c[14].as_str()
            ),
            ("", "", "false", "", "")
        );
    }
}

#[test]
fn groups_and_stations_are_read_from_their_columns() {
    let (file, _, _) = tricky();
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", &file);
    let (o, _, sum) = correct_none(dir.path(), &inp, &[]);
    assert!(o.ok(), "{}", o.stderr);
    let v = read_json(&sum);
    let groups: Vec<(&str, u64)> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|g| {
            (
                g["group"].as_str().unwrap(),
                g["n_samples"].as_u64().unwrap(),
            )
        })
        .collect();
    // Labels are trimmed ("B " is B), in order of first appearance.
    assert_eq!(groups, [("A", 2), ("B", 2)]);
    // --group-by another column.
    let (o, _, sum) = correct_none(dir.path(), &inp, &["--group-by", "STATION"]);
    assert!(o.ok(), "{}", o.stderr);
    let v = read_json(&sum);
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["group"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["s1", "s2"]);
}

#[test]
fn standard_input_and_output() {
    let (file, _, _) = tricky();
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", &file);
    let out = dir.path().join("out.csv");
    run_ok(
        &["correct", s(&inp), "-o", s(&out), "--method", "none"],
        None,
    );
    let o = run_ok(&["correct", "-", "--method", "none"], Some(&file));
    assert_eq!(o.stdout, std::fs::read(&out).unwrap());
    // `-o -` is standard output too.
    let o2 = run_ok(
        &["correct", "-", "-o", "-", "--method", "none"],
        Some(&file),
    );
    assert_eq!(o2.stdout, o.stdout);
    // Errors on standard input name it.
    let o = run(&["correct", "-", "--method", "none"], Some(b"gx,gy\n"));
    assert_clean_failure(&o);
    assert!(
        o.stderr.contains("standard input: line 1: no column 'gz'"),
        "{}",
        o.stderr
    );
}

/// A simulated rotation file of 4 groups.
fn rotation(dir: &std::path::Path) -> std::path::PathBuf {
    let p = dir.join("rot.csv");
    run_ok(
        &[
            "simulate",
            "rotation",
            "-o",
            s(&p),
            "--azimuths-deg",
            "30,120,210,300",
            "--samples-per-station",
            "3",
            "--seed",
            "5",
        ],
        None,
    );
    p
}

#[test]
fn threads_and_batches_do_not_change_the_output() {
    let dir = tempdir();
    let inp = rotation(dir.path());
    let one = dir.path().join("one.csv");
    let two = dir.path().join("two.csv");
    let small = dir.path().join("small.csv");
    let common = ["--method", "none", "--field-nt", "50000", "--dip-deg", "65"];
    let mut a = vec!["correct", s(&inp), "-o", s(&one), "--threads", "1"];
    a.extend(common);
    run_ok(&a, None);
    let mut a = vec!["correct", s(&inp), "-o", s(&two), "--threads", "2"];
    a.extend(common);
    run_ok(&a, None);
    // Streaming in batches of ~5 kB: many batches, each of whole groups.
    let mut a = vec![
        "correct",
        s(&inp),
        "-o",
        s(&small),
        "--threads",
        "2",
        "--batch-bytes",
        "5000",
    ];
    a.extend(common);
    run_ok(&a, None);
    let one = std::fs::read(one).unwrap();
    assert_eq!(one.iter().filter(|&&b| b == b'\n').count(), 1 + 4 * 72 * 3);
    assert!(
        one == std::fs::read(two).unwrap(),
        "--threads 1 and 2 differ"
    );
    assert!(
        one == std::fs::read(small).unwrap(),
        "batched output differs"
    );
}

#[test]
fn non_contiguous_groups_are_read_whole() {
    let dir = tempdir();
    let mut file = b"group,gx,gy,gz,bx,by,bz\n".to_vec();
    for i in 0..60 {
        let g = ["A", "B", "C"][i % 3];
        file.extend_from_slice(format!("{g},0.1,-0.5,0.86,{},100,40000\n", 20000 + i).as_bytes());
    }
    let inp = write(dir.path(), "in.csv", &file);
    let whole = dir.path().join("whole.csv");
    let streamed = dir.path().join("streamed.csv");
    run_ok(
        &["correct", s(&inp), "-o", s(&whole), "--method", "none"],
        None,
    );
    // Tiny batches: group A reappears after its batch was written, so the
    // file is read again whole.
    let o = run_ok(
        &[
            "correct",
            s(&inp),
            "-o",
            s(&streamed),
            "--method",
            "none",
            "--batch-bytes",
            "50",
        ],
        None,
    );
    assert!(
        o.stderr.contains("group 'A' appears again at line 5"),
        "{}",
        o.stderr
    );
    assert!(std::fs::read(&whole).unwrap() == std::fs::read(&streamed).unwrap());
    // From standard input it cannot be read twice: a clear error.
    let o = run(
        &["correct", "-", "--method", "none", "--batch-bytes", "50"],
        Some(&file),
    );
    assert_clean_failure(&o);
    assert!(
        o.stderr
            .contains("line 5, column 'group': group 'A' appears again"),
        "{}",
        o.stderr
    );
    assert!(o.stderr.contains("sort it by group"), "{}", o.stderr);
}

#[test]
fn semicolon_delimiter() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "in.csv",
        b"gx;gy;gz;bx;by;bz;note\n0,1;-0.5;0.86;20000;100;40000;\"a;b\"\n",
    );
    let o = run(
        &["correct", s(&inp), "--method", "none", "--delimiter", ";"],
        None,
    );
    // "0,1" is not a number with '.' as the decimal point.
    assert_clean_failure(&o);
    assert!(o.stderr.contains("line 2, column 'gx'"), "{}", o.stderr);
    let inp = write(
        dir.path(),
        "in2.csv",
        b"gx;gy;gz;bx;by;bz;note\n0.1;-0.5;0.86;20000;100;40000;\"a;b\"\n",
    );
    let o = run_ok(
        &[
            "correct",
            s(&inp),
            "--method",
            "none",
            "--delimiter",
            ";",
            "--field-nt",
            "50000",
            "--dip-deg",
            "60",
        ],
        None,
    );
    let text = o.stdout_str();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!("gx;gy;gz;bx;by;bz;note;{}", ADDED.replace(',', ";"))
    );
    let row = lines.next().unwrap();
    assert!(
        row.starts_with("0.1;-0.5;0.86;20000;100;40000;\"a;b\";"),
        "{row}"
    );
    // The qc cell "b_total;dip" contains the delimiter: quoted (then the
    // empty azi_sigma_deg cell of a method without one).
    assert!(row.ends_with(";\"b_total;dip\";"), "{row}");
}

#[test]
fn drop_noise_leaves_out_exactly_the_noise_rows() {
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/rotation.csv");
    let dir = tempdir();
    let (kept, dropped, sum) = (
        dir.path().join("kept.csv"),
        dir.path().join("dropped.csv"),
        dir.path().join("s.json"),
    );
    let reference = ["--field-nt", "50000", "--dip-deg", "65"];
    let mut a = vec!["correct", s(&fixture), "-o", s(&kept), "--summary", s(&sum)];
    a.extend(reference);
    run_ok(&a, None);
    let mut a = vec!["correct", s(&fixture), "-o", s(&dropped), "--drop-noise"];
    a.extend(reference);
    run_ok(&a, None);
    let v = read_json(&sum);
    let n_noise: u64 = v
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["n_noise"].as_u64().unwrap())
        .sum();
    // The fixture has 58 spikes and two bursts: screening must flag some.
    assert!(n_noise > 0);
    let kept = std::fs::read_to_string(kept).unwrap();
    let dropped = std::fs::read_to_string(dropped).unwrap();
    let noise_col = 9 + 12; // 9 input columns, then noise is the 13th added
    let flagged: Vec<&str> = kept
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(noise_col) == Some("true"))
        .collect();
    assert_eq!(kept.lines().count(), 1 + 2880);
    assert_eq!(flagged.len() as u64, n_noise);
    assert_eq!(dropped.lines().count() as u64, 1 + 2880 - n_noise);
    // The dropped file is the kept one without the flagged rows.
    let rest: Vec<&str> = kept.lines().filter(|l| !flagged.contains(l)).collect();
    assert_eq!(rest, dropped.lines().collect::<Vec<_>>());
}

/// A streamed, many-batch run that meets a bad row late in the file stops
/// with that row's line, whichever the thread count (the reader, worker and
/// writer threads of a multi-threaded run must hand the reader's error
/// over, and leave no output behind).
#[test]
fn a_bad_row_in_a_late_batch_is_reported_and_leaves_no_output() {
    let dir = tempdir();
    let mut file = b"group,gx,gy,gz,bx,by,bz\n".to_vec();
    let mut line = 1;
    for g in 0..40 {
        for i in 0..25 {
            line += 1;
            let gz = if g == 33 && i == 7 { "0.8x6" } else { "0.86" };
            file.extend_from_slice(
                format!("G{g},0.1,-0.5,{gz},{},100,40000\n", 20000 + i).as_bytes(),
            );
            if g == 33 && i == 7 {
                assert_eq!(line, 33 * 25 + 8 + 1);
            }
        }
    }
    let inp = write(dir.path(), "in.csv", &file);
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("out{threads}.csv"));
        let o = run(
            &[
                "correct",
                s(&inp),
                "-o",
                s(&out),
                "--method",
                "none",
                "--threads",
                threads,
                "--batch-bytes",
                "2000",
            ],
            None,
        );
        assert_clean_failure(&o);
        assert!(
            o.stderr.contains("line 834, column 'gz'"),
            "threads {threads}: {}",
            o.stderr
        );
        assert!(!out.exists(), "threads {threads}: output left behind");
    }
    assert_eq!(listing(dir.path()), ["in.csv"]);
}

/// A write error (a full device) in the writer thread of a multi-threaded,
/// many-batch run is an error with a message, not a hang or a panic.
#[cfg(target_os = "linux")]
#[test]
fn a_write_error_to_standard_output_is_reported() {
    let dir = tempdir();
    let inp = rotation(dir.path());
    for threads in ["1", "2"] {
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_magfix"))
            .args([
                "correct",
                s(&inp),
                "--method",
                "none",
                "--field-nt",
                "50000",
                "--dip-deg",
                "65",
                "--threads",
                threads,
                "--batch-bytes",
                "5000",
            ])
            .stdout(full)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "threads {threads}: {stderr}");
        assert!(
            stderr.contains("cannot write the output"),
            "threads {threads}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "threads {threads}: {stderr}");
    }
}

/// Groups interleaved beyond the small first batch of a file run (2 MiB)
/// but within the 16 MiB window: from a file the reappearing group makes
/// magfix read the file again whole; from standard input (which cannot be
/// read twice) the window holds it. Both give the same rows.
#[test]
fn interleaving_past_the_first_small_batch_is_handled_both_ways() {
    let dir = tempdir();
    let mut file = b"group,gx,gy,gz,bx,by,bz\n".to_vec();
    let row = |g: &str, i: usize| format!("{g},0.1,-0.5,0.86,{},100,40000\n", 20000 + i % 1000);
    let mut n = 0;
    while file.len() < (2 << 20) + (200 << 10) {
        file.extend_from_slice(row("A", n).as_bytes());
        n += 1;
    }
    let line_b = n + 2;
    for i in 0..10 {
        file.extend_from_slice(row("B", i).as_bytes());
    }
    for i in 0..10 {
        file.extend_from_slice(row("A", i).as_bytes());
    }
    let inp = write(dir.path(), "in.csv", &file);
    let out = dir.path().join("out.csv");
    let o = run_ok(
        &["correct", s(&inp), "-o", s(&out), "--method", "none"],
        None,
    );
    let note = format!("group 'A' appears again at line {}", line_b + 10);
    assert!(o.stderr.contains(&note), "{}", o.stderr);
    let piped = run_ok(&["correct", "-", "--method", "none"], Some(&file));
    assert!(!piped.stderr.contains("appears again"), "{}", piped.stderr);
    let from_file = std::fs::read(&out).unwrap();
    assert!(from_file == piped.stdout, "file and pipe outputs differ");
    assert_eq!(
        from_file.iter().filter(|&&b| b == b'\n').count(),
        1 + n + 20
    );
}
