//! Running a case: the binary in a fresh directory with a timeout, and the
//! invariants its outcome is checked against ([`Class`]).

use super::case::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The failure classes a case is checked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// Exit 101 or "panicked" on standard error.
    Panic,
    /// Killed by a signal (abort, segfault, out of memory).
    Signal,
    /// Did not finish within the timeout.
    Hang,
    /// An exit code outside {0, 1, 2, 3}.
    ExitCode,
    /// Exit 1 for bad input data without naming a line.
    NoLine,
    /// Success with a number of output rows other than the input's.
    RowCount,
    /// Success with inf or NaN in the output (CSV added columns, JSON, HTML).
    NonFinite,
    /// Failure that left the output, the summary or a temporary file.
    LeftBehind,
    /// The input file changed (an output was written onto it).
    InputDestroyed,
    /// Two outputs onto one file, and the run succeeded (one is lost).
    OutputClash,
    /// An invalid option value, range or combination exited 1, not 2 (the
    /// usage-error status).
    OptionExit,
    /// The message says "internal error": a bug by its own account.
    Internal,
}

impl Class {
    pub const ALL: [Class; 12] = [
        Class::Panic,
        Class::Signal,
        Class::Hang,
        Class::ExitCode,
        Class::NoLine,
        Class::RowCount,
        Class::NonFinite,
        Class::LeftBehind,
        Class::InputDestroyed,
        Class::OutputClash,
        Class::OptionExit,
        Class::Internal,
    ];
}

/// What a case did.
#[derive(Debug)]
pub struct Outcome {
    /// Exit code, `None` on a signal or a hang.
    pub code: Option<i32>,
    pub elapsed: Duration,
    pub stderr: String,
    pub failures: Vec<(Class, String)>,
}

impl Outcome {
    /// The outcome's label for the counts: exit 0..3, or the failure.
    pub fn label(&self) -> String {
        match self.code {
            Some(c) => format!("exit {c}"),
            None if self.failures.iter().any(|f| f.0 == Class::Hang) => "hang".into(),
            None => "signal".into(),
        }
    }
}

/// Exit-1 messages that need no line: a group's refusal, a file-level
/// condition, an output refusal.
pub(super) fn is_refusal_or_file_level(msg: &str) -> bool {
    const NO_LINE_NEEDED: &[&str] = &[
        "group '",
        "the file is empty",
        "same file",
        "No such file",
        "Permission denied",
        "sort by group",
    ];
    NO_LINE_NEEDED.iter().any(|k| msg.contains(k))
}

/// An exit-1 message about an option (`magfix: error: --flag …`), not an
/// output refusal.
pub(super) fn is_option_error(msg: &str) -> bool {
    msg.starts_with("magfix: error: --") && !msg.contains("same file")
}

/// Tokens that are not finite numbers.
pub(super) fn non_finite(cell: &str) -> bool {
    let t = cell
        .trim()
        .trim_start_matches(['+', '-'])
        .to_ascii_lowercase();
    t == "inf" || t == "infinity" || t == "nan"
}

/// Words "NaN", "inf", "Infinity" in text (not inside other words), unless
/// the input has the same word: a label carried through (a group called
/// "NaN") is not a number magfix computed.
pub(super) fn has_non_finite_word(text: &str, input: &[u8]) -> Option<String> {
    for w in text.split(|c: char| !c.is_ascii_alphanumeric()) {
        if matches!(w, "NaN" | "nan" | "inf" | "Infinity" | "INF")
            && !input.windows(w.len()).any(|x| x == w.as_bytes())
        {
            return Some(w.to_string());
        }
    }
    None
}

/// Records of a CSV as the csv crate reads them (BOM stripped, CR, LF or
/// CRLF, quotes), without the header; `None` when it cannot be read.
pub(super) fn csv_records(bytes: &[u8], delimiter: u8) -> Option<Vec<csv::ByteRecord>> {
    let mut rd = csv::ReaderBuilder::new()
        .flexible(true)
        .has_headers(true)
        .delimiter(delimiter)
        .from_reader(bytes);
    rd.byte_records().collect::<Result<Vec<_>, _>>().ok()
}

/// Runs one case in `dir` (created empty) and checks it.
pub fn run(bin: &Path, case: &Case, dir: &Path, timeout: Duration) -> Outcome {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).expect("case dir");
    let inp = dir.join("in.csv");
    std::fs::write(&inp, &case.input).expect("write input");
    // Standard output and error go beside the case directory, so that its
    // listing shows only what magfix wrote.
    let out_path = dir.with_extension("stdout");
    let err_path = dir.with_extension("stderr");
    let so = std::fs::File::create(&out_path).unwrap();
    let se = std::fs::File::create(&err_path).unwrap();
    // Under a 2 GB address-space cap, so that a runaway allocation ends as
    // an abort (a signal) instead of taking the machine.
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg("ulimit -v 2000000 2>/dev/null; exec \"$0\" \"$@\"")
        .arg(bin)
        .args(&case.args)
        .current_dir(dir)
        .stdout(so)
        .stderr(se)
        .env("RUST_BACKTRACE", "0");
    cmd.stdin(if case.stdin {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let t0 = Instant::now();
    let mut child = cmd.spawn().expect("spawn magfix");
    if case.stdin {
        let mut si = child.stdin.take().unwrap();
        let data = case.input.clone();
        std::thread::spawn(move || {
            let _ = si.write_all(&data);
        });
    }
    let mut failures = Vec::new();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break Some(s);
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let elapsed = t0.elapsed();
    let stdout = std::fs::read(&out_path).unwrap_or_default();
    let stderr =
        String::from_utf8_lossy(&std::fs::read(&err_path).unwrap_or_default()).into_owned();
    let _ = std::fs::remove_file(&out_path);
    let _ = std::fs::remove_file(&err_path);
    let code = status.and_then(|s| s.code());
    match status {
        None => failures.push((Class::Hang, format!("no exit after {:?}", timeout))),
        Some(s) if s.code().is_none() => {
            #[cfg(unix)]
            let sig = std::os::unix::process::ExitStatusExt::signal(&s);
            #[cfg(not(unix))]
            let sig: Option<i32> = None;
            failures.push((Class::Signal, format!("signal {sig:?}")));
        }
        _ => {}
    }
    if code == Some(101) || stderr.contains("panicked") {
        failures.push((Class::Panic, first_line(&stderr)));
    } else if let Some(c) = code {
        if !(0..=3).contains(&c) {
            failures.push((
                Class::ExitCode,
                format!("exit {c}: {}", first_line(&stderr)),
            ));
        }
    }
    // The input must be intact whatever happened.
    let now = std::fs::read(&inp).unwrap_or_default();
    if !case.stdin && now != case.input {
        failures.push((
            Class::InputDestroyed,
            format!(
                "exit {code:?}; in.csv {} → {} bytes",
                case.input.len(),
                now.len()
            ),
        ));
    }
    let listing: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            let mut v: Vec<String> = d
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        })
        .unwrap_or_default();
    let success = code == Some(0) || (code == Some(3) && case.command == "qc");
    if stderr.contains("internal error") {
        failures.push((Class::Internal, first_line(&stderr)));
    }
    if code == Some(1) && is_option_error(&stderr) {
        failures.push((Class::OptionExit, first_line(&stderr)));
    } else if code == Some(1)
        && matches!(case.command, "correct" | "qc" | "report")
        && !stderr.contains("line")
        && !is_refusal_or_file_level(&stderr)
    {
        failures.push((Class::NoLine, first_line(&stderr)));
    }
    if status.is_some() && !success {
        let extra: Vec<&String> = listing.iter().filter(|n| n.as_str() != "in.csv").collect();
        if !extra.is_empty() {
            failures.push((Class::LeftBehind, format!("exit {code:?} left {extra:?}")));
        }
    }
    if success {
        if matches!(
            case.sink,
            Sink::SummaryOntoOutput | Sink::SummaryOntoInput | Sink::OntoInput
        ) {
            failures.push((Class::OutputClash, format!("{:?} succeeded", case.sink)));
        }
        check_success(case, dir, &stdout, &mut failures);
    }
    Outcome {
        code,
        elapsed,
        stderr,
        failures,
    }
}

pub(super) fn first_line(s: &str) -> String {
    s.lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .chars()
        .take(200)
        .collect()
}

pub(super) fn delimiter(case: &Case) -> u8 {
    for (i, a) in case.args.iter().enumerate() {
        let v = if let Some(v) = a.strip_prefix("--delimiter=") {
            Some(v)
        } else if a == "--delimiter" {
            case.args.get(i + 1).map(String::as_str)
        } else {
            None
        };
        if let Some(v) = v {
            if v.len() == 1 {
                return v.as_bytes()[0];
            }
        }
    }
    b','
}

/// Invariants of a successful run.
pub(super) fn check_success(
    case: &Case,
    dir: &Path,
    stdout: &[u8],
    failures: &mut Vec<(Class, String)>,
) {
    match case.command {
        "correct" => {
            let out = match case.sink {
                Sink::Stdout => stdout.to_vec(),
                Sink::OntoInput => std::fs::read(dir.join("in.csv")).unwrap_or_default(),
                _ => std::fs::read(dir.join("out.csv")).unwrap_or_default(),
            };
            let d = delimiter(case);
            let (Some(inp), Some(outr)) = (csv_records(&case.input, d), csv_records(&out, d))
            else {
                failures.push((
                    Class::RowCount,
                    "output or input not readable as CSV".into(),
                ));
                return;
            };
            let rows_ok = if case.drop_noise {
                outr.len() <= inp.len()
            } else {
                outr.len() == inp.len()
            };
            if !rows_ok {
                failures.push((
                    Class::RowCount,
                    format!("{} input rows, {} output rows", inp.len(), outr.len()),
                ));
            }
            // The added columns are the last ones of every row.
            for (i, rec) in outr.iter().enumerate() {
                let n = rec.len();
                for cell in rec
                    .iter()
                    .skip(n.saturating_sub(magfix_cli::output::ADDED_COLUMNS.len()))
                {
                    let cell = String::from_utf8_lossy(cell);
                    if non_finite(&cell) {
                        failures.push((
                            Class::NonFinite,
                            format!("output row {} has {cell:?}", i + 1),
                        ));
                        return;
                    }
                }
            }
            if let Ok(j) = std::fs::read(dir.join("s.json")) {
                let text = String::from_utf8_lossy(&j);
                if let Some(w) = has_non_finite_word(&text, &case.input) {
                    failures.push((Class::NonFinite, format!("summary has {w}")));
                }
            }
        }
        "report" => {
            let html = std::fs::read(dir.join("out.html")).unwrap_or_default();
            let text = String::from_utf8_lossy(&html);
            if let Some(w) = has_non_finite_word(&text, &case.input) {
                failures.push((Class::NonFinite, format!("report has {w}")));
            }
        }
        "simulate" => {
            for f in ["sim.csv", "t.csv", "p.json"] {
                let text = String::from_utf8_lossy(&std::fs::read(dir.join(f)).unwrap_or_default())
                    .into_owned();
                if let Some(w) = has_non_finite_word(&text, &case.input) {
                    failures.push((Class::NonFinite, format!("{f} has {w}")));
                }
            }
        }
        _ => {
            let text = String::from_utf8_lossy(stdout);
            if let Some(w) = has_non_finite_word(&text, &case.input) {
                failures.push((Class::NonFinite, format!("{} output has {w}", case.command)));
            }
        }
    }
}

/// The default location of the binary: `target/<profile>/magfix` under the
/// repository root, or `$CARGO_TARGET_DIR`.
pub fn default_bin(root: &Path, profile: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    target.join(profile).join("magfix")
}
