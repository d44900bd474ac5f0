//! Helpers: run the `magfix` binary, temporary directories, files.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The outcome of one run of the binary.
pub struct Out {
    pub code: Option<i32>,
    pub stdout: Vec<u8>,
    pub stderr: String,
}

impl Out {
    pub fn ok(&self) -> bool {
        self.code == Some(0)
    }

    pub fn stdout_str(&self) -> String {
        String::from_utf8_lossy(&self.stdout).into_owned()
    }
}

/// Runs `magfix ARGS`, feeding `stdin` when given.
pub fn run(args: &[&str], stdin: Option<&[u8]>) -> Out {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_magfix"));
    cmd.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.stdin(if stdin.is_some() {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let mut child = cmd.spawn().expect("spawn magfix");
    if let Some(input) = stdin {
        let mut si = child.stdin.take().expect("stdin");
        // Write from a thread: the child may fill its stdout pipe first.
        let data = input.to_vec();
        std::thread::spawn(move || {
            let _ = si.write_all(&data);
        });
    }
    let o = child.wait_with_output().expect("wait magfix");
    Out {
        code: o.status.code(),
        stdout: o.stdout,
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

/// Runs and asserts success; returns the output.
pub fn run_ok(args: &[&str], stdin: Option<&[u8]>) -> Out {
    let o = run(args, stdin);
    assert!(
        o.ok(),
        "magfix {args:?} failed ({:?}):\n{}",
        o.code,
        o.stderr
    );
    o
}

pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

pub fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write test file");
    p
}

pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

/// The names in a directory, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| {
            e.expect("dir entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}

/// `magfix correct IN -o DIR/out.csv --summary DIR/s.json --method none
/// EXTRA…`, not asserting the outcome; returns it with the output and
/// summary paths.
pub fn correct_none(dir: &Path, inp: &Path, extra: &[&str]) -> (Out, PathBuf, PathBuf) {
    let out = dir.join("out.csv");
    let sum = dir.join("s.json");
    let mut args = vec![
        "correct",
        s(inp),
        "-o",
        s(&out),
        "--summary",
        s(&sum),
        "--method",
        "none",
    ];
    args.extend_from_slice(extra);
    (run(&args, None), out, sum)
}

/// The summary JSON a run wrote.
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// Asserts a clean failure: non-zero exit, a `magfix: error:` message, no
/// panic.
pub fn assert_clean_failure(o: &Out) {
    assert!(
        !o.ok(),
        "expected failure, got success; stderr:\n{}",
        o.stderr
    );
    assert_eq!(o.code, Some(1), "exit code; stderr:\n{}", o.stderr);
    assert!(
        o.stderr.starts_with("magfix: error: "),
        "message format: {}",
        o.stderr
    );
    assert!(!o.stderr.contains("panicked"), "panic: {}", o.stderr);
    assert!(!o.stderr.contains("RUST_BACKTRACE"), "panic: {}", o.stderr);
}

/// Asserts a usage error: exit status 2, clap's `error:` message naming
/// `option`, the help hint, no panic, nothing on standard output.
pub fn assert_usage_error(o: &Out, option: &str) {
    assert_eq!(o.code, Some(2), "exit code; stderr:\n{}", o.stderr);
    assert!(
        o.stderr.starts_with("error: "),
        "message format: {}",
        o.stderr
    );
    assert!(o.stderr.contains(option), "names {option}: {}", o.stderr);
    assert!(
        o.stderr.contains("try '--help'"),
        "usage hint: {}",
        o.stderr
    );
    assert!(!o.stderr.contains("panicked"), "panic: {}", o.stderr);
    assert!(o.stdout.is_empty(), "no output on a usage error");
}

/// The added columns, as `magfix correct` writes them after the input ones.
pub const ADDED: &str = "inc_deg,azi_raw_deg,azi_deg,azi_true_deg,azi_grid_deg,gtf_deg,bx_corr,by_corr,bz_corr,g_total,b_total,dip_deg,noise,cluster,qc,azi_sigma_deg";

/// A small valid survey.
pub const GOOD: &str = "gx,gy,gz,bx,by,bz\n\
    -0.433013,-0.75,0.5,-6718.952,-41971.515,26329.595\n\
    -0.433013,-0.75,0.5,-6718.952,-41971.515,26829.595\n";

/// Splits `output` into rows, checking that row `i` starts with `raw[i]`
/// followed by a comma; returns the added cells of each row.
pub fn split_rows(output: &[u8], header: &[u8], raw: &[&[u8]]) -> Vec<Vec<String>> {
    let mut expected_header = header.to_vec();
    expected_header.push(b',');
    expected_header.extend_from_slice(ADDED.as_bytes());
    expected_header.push(b'\n');
    assert!(
        output.starts_with(&expected_header),
        "header:\n{}",
        String::from_utf8_lossy(&output[..output.len().min(300)])
    );
    let mut pos = expected_header.len();
    let mut rows = Vec::new();
    for (i, r) in raw.iter().enumerate() {
        let rest = &output[pos..];
        assert!(
            rest.starts_with(r) && rest.get(r.len()) == Some(&b','),
            "row {i}: expected raw {:?}, got {:?}",
            String::from_utf8_lossy(r),
            String::from_utf8_lossy(&rest[..rest.len().min(r.len() + 20)])
        );
        let cells_start = pos + r.len() + 1;
        let nl = output[cells_start..]
            .iter()
            .position(|&b| b == b'\n')
            .expect("line end")
            + cells_start;
        let cells: Vec<String> = String::from_utf8_lossy(&output[cells_start..nl])
            .split(',')
            .map(str::to_string)
            .collect();
        assert_eq!(cells.len(), 16, "row {i}: added cells {cells:?}");
        rows.push(cells);
        pos = nl + 1;
    }
    assert_eq!(pos, output.len(), "extra output after the last row");
    rows
}

/// `magfix simulate` arguments of one rotation-test group next to a casing
/// (issue 15 §3): one bearing (150°) of the shared-iron bench's tool at
/// inclination 70° with 1 500 nT fixed in the earth frame along it. The
/// shared-interference regression test and the report's test add it to
/// `fixtures/bench.csv`.
pub const CASING_ROTATION: &[&str] = &[
    "rotation",
    "--seed",
    "16",
    "--inc-deg",
    "70",
    "--field-nt",
    "50050",
    "--dip-deg",
    "45.2",
    "--azimuths-deg",
    "150",
    "--hard-iron-nt",
    "420,-310,1150",
    "--soft-iron-scale",
    "1.03,1.03",
    "--soft-iron-cross",
    "0.005",
    "--spike-fraction",
    "0",
    "--bursts",
    "0",
    "--samples-per-station",
    "4",
    "--earth-field-nt",
    "1500,0,0",
];
