//! Mutation fuzzing of the `magfix` binary: mutated fixtures and odd
//! options, each run with a timeout and checked for the invariants of
//! `engine::Class` (no panic, no signal, no hang, exit code in {0, 1, 2, 3},
//! errors that name a line, one output row per input row, only finite
//! numbers out, nothing left behind on failure, inputs intact).
//!
//! ```sh
//! cargo build --release -p magfix-cli
//! cargo run --release -p magfix-cli --example fuzz -- --cases 5000 --seed 1
//! # one case again, keeping its directory (in.csv, the command in cmd.sh):
//! cargo run --release -p magfix-cli --example fuzz -- --seed 1 --case 1234 --keep /tmp/case
//! ```
//!
//! Options: `--cases N` (default 1000), `--seed S` (default 1), `--first I`
//! (first case index, default 0), `--case I` (only case I), `--bin PATH`
//! (default `target/release/magfix`), `--timeout-s T` (default 20),
//! `--work DIR` (scratch, default a directory under the system temp dir),
//! `--keep DIR` (with `--case`: leave the case there), `--verbose` (every
//! case). Exit status 1 when an invariant was violated.

mod engine;

use std::path::{Path, PathBuf};
use std::time::Duration;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut args = std::env::args().skip(1);
    let (mut cases, mut seed, mut first, mut only) = (1000u64, 1u64, 0u64, None);
    let mut bin = engine::default_bin(&root, "release");
    let mut timeout = Duration::from_secs(20);
    let mut work = std::env::temp_dir().join(format!("magfix-fuzz-{}", std::process::id()));
    let mut keep: Option<PathBuf> = None;
    let mut verbose = false;
    while let Some(a) = args.next() {
        let mut val = || args.next().unwrap_or_else(|| panic!("{a} needs a value"));
        match a.as_str() {
            "--cases" => cases = val().parse().expect("--cases N"),
            "--seed" => seed = val().parse().expect("--seed S"),
            "--first" => first = val().parse().expect("--first I"),
            "--case" => only = Some(val().parse::<u64>().expect("--case I")),
            "--bin" => bin = PathBuf::from(val()),
            "--timeout-s" => timeout = Duration::from_secs_f64(val().parse().expect("seconds")),
            "--work" => work = PathBuf::from(val()),
            "--keep" => keep = Some(PathBuf::from(val())),
            "--verbose" => verbose = true,
            _ => panic!("unknown option {a}; see the example's doc comment"),
        }
    }
    assert!(
        bin.exists(),
        "no magfix binary at {} (cargo build --release -p magfix-cli, or --bin)",
        bin.display()
    );
    // The case runs in its own directory: an absolute path.
    let bin = std::fs::canonicalize(&bin).unwrap();
    let fixtures = engine::fixtures(&root);
    let range = match only {
        Some(i) => i..i + 1,
        None => first..first + cases,
    };
    let mut tally = engine::Tally::default();
    for i in range {
        let case = engine::generate(seed, i, &fixtures);
        let dir = match (&keep, only) {
            (Some(k), Some(_)) => k.clone(),
            _ => work.join("case"),
        };
        let o = engine::run(&bin, &case, &dir, timeout);
        if verbose || only.is_some() || !o.failures.is_empty() {
            println!(
                "case {i} [{}] {} ({:.0?}): {}\n  {}\n  {:?}\n  stderr: {}",
                case.fixture,
                o.label(),
                o.elapsed,
                case.mutations.join("; "),
                case.shell(),
                o.failures,
                o.stderr.lines().next().unwrap_or("")
            );
        }
        if only.is_some() && keep.is_some() {
            // Leave the case: its input again (a failed run may have
            // changed it) and the command.
            std::fs::write(dir.join("in.csv"), &case.input).unwrap();
            std::fs::write(dir.join("cmd.sh"), format!("{}\n", case.shell())).unwrap();
            println!("kept in {}", dir.display());
        }
        tally.add(&case, &o);
    }
    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&work);
    }
    println!("{}", tally.report(seed));
    std::process::exit(if tally.failures.is_empty() { 0 } else { 1 });
}
