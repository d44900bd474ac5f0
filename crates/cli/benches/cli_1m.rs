//! Issue 5: `magfix correct` end to end on a 1M-row rotation file, and in the
//! same criterion run the floor — only reading and writing the same file with
//! the csv crate (`examples/csv_floor.rs`, run in-process).
//!
//! ```text
//! cargo bench -p magfix-cli --bench cli_1m            # ≈ 1.5 min
//! MAGFIX_BENCH_DIR=/some/dir cargo bench -p magfix-cli --bench cli_1m
//! ```
//!
//! The input (100 groups × 72 stations × 140 samples = 1 008 000 rows, 76 MB)
//! is generated once with `magfix simulate` into `$MAGFIX_BENCH_DIR`
//! (default: `magfix-cli1m` in the system's temporary directory), the same
//! file `benches/cli_1m.sh` of the workspace uses. Each command's output is
//! removed before each of its runs: replacing an existing 190 MB output makes
//! the kernel free the old file (~0.1 s), which is not the program's work.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

#[path = "../examples/csv_floor.rs"]
#[allow(dead_code)]
mod csv_floor;

const BIN: &str = env!("CARGO_BIN_EXE_magfix");
const REF: [&str; 4] = ["--field-nt", "50000", "--dip-deg", "65"];
const ROWS: u64 = 1_008_000;

fn dir() -> PathBuf {
    std::env::var_os("MAGFIX_BENCH_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("magfix-cli1m"))
}

/// The 1M-row input, generated when missing (as `benches/cli_1m.sh` does).
fn input(dir: &Path) -> PathBuf {
    let path = dir.join("in.csv");
    if !path.exists() {
        std::fs::create_dir_all(dir).expect("create the bench directory");
        let az: Vec<String> = (0..100)
            .map(|i| format!("{:.1}", 1.0 + 3.6 * f64::from(i)))
            .collect();
        let status = Command::new(BIN)
            .args(["simulate", "rotation", "--azimuths-deg", &az.join(",")])
            .args(["--samples-per-station", "140", "--seed", "5"])
            .args(REF)
            .arg("-o")
            .arg(&path)
            .status()
            .expect("run magfix simulate");
        assert!(status.success(), "magfix simulate failed");
    }
    path
}

fn correct(input: &Path, output: &Path, extra: &[&str]) {
    let o = Command::new(BIN)
        .arg("correct")
        .arg(input)
        .arg("-o")
        .arg(output)
        .args(REF)
        .args(extra)
        .output()
        .expect("run magfix correct");
    assert!(
        o.status.success(),
        "magfix correct failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn cli(c: &mut Criterion) {
    let dir = dir();
    let inp = input(&dir);
    let mut grp = c.benchmark_group("cli_1m");
    grp.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(12))
        .throughput(Throughput::Elements(ROWS));
    let runs: [(&str, &[&str]); 4] = [
        ("auto_threads2", &["--threads", "2"]),
        ("auto_threads1", &["--threads", "1"]),
        ("paper_threads2", &["--method", "paper", "--threads", "2"]),
        ("none_threads2", &["--method", "none", "--threads", "2"]),
    ];
    for (name, extra) in runs {
        let out = dir.join(format!("crit_{name}.csv"));
        grp.bench_function(name, |b| {
            b.iter_batched(
                || {
                    let _ = std::fs::remove_file(&out);
                },
                |()| correct(&inp, &out, extra),
                BatchSize::PerIteration,
            )
        });
    }
    let out = dir.join("crit_floor.csv");
    grp.bench_function("csv_floor", |b| {
        b.iter_batched(
            || {
                let _ = std::fs::remove_file(&out);
            },
            |()| {
                let n = csv_floor::floor(&inp, &out).expect("csv floor");
                assert_eq!(n as u64, ROWS + 1);
            },
            BatchSize::PerIteration,
        )
    });
    grp.finish();
}

criterion_group!(benches, cli);
criterion_main!(benches);
