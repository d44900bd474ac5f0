//! Thread CPU time per call of `Dbscan::fit`, `k_distances` and `auto_eps`
//! on the rotation-test shape of `dbscan.rs` (10k / 100k / 1M points,
//! eps = 40 nT, min_samples = 10). CPU time of the calling thread (Linux
//! `/proc/thread-self/schedstat`) is less sensitive to a loaded machine than
//! wall time; without schedstat it falls back to wall time. Build without
//! the `parallel` feature so that all the work runs on the measured thread:
//!
//! `cargo bench -p magfix-cluster --no-default-features --bench cpu_time -- --warm-up-time 1 --measurement-time 3`
//!
//! (This replaces the ignored `tests/probe.rs`, which printed the same
//! figures and asserted nothing.)

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, SamplingMode, criterion_group, criterion_main};
use magfix_cluster::{Dbscan, auto_eps, k_distances};

#[path = "../tests/common/mod.rs"]
mod common;

/// CPU time of the current thread in ns (Linux `schedstat`), if available.
fn cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
}

/// Time of `iters` calls of `f`, as thread CPU time (or wall time). The
/// kernel updates a running thread's schedstat only at scheduler ticks, so
/// the calls continue until at least 50 ms have accumulated and the total
/// is scaled back to `iters` calls.
fn cpu_time<F: FnMut()>(iters: u64, mut f: F) -> Duration {
    let Some(c0) = cpu_ns() else {
        let t0 = Instant::now();
        for _ in 0..iters {
            f();
        }
        return t0.elapsed();
    };
    let mut calls = 0u64;
    let mut spent = 0u64;
    while calls < iters || spent < 50_000_000 {
        f();
        calls += 1;
        spent = cpu_ns().unwrap_or(c0) - c0;
    }
    Duration::from_nanos((spent as f64 * iters as f64 / calls as f64) as u64)
}

fn cpu(c: &mut Criterion) {
    let d = Dbscan::new(40.0, 10).unwrap();
    for (name, which) in [("cpu_fit", 0), ("cpu_k_distances", 1), ("cpu_auto_eps", 2)] {
        let mut g = c.benchmark_group(name);
        for n in [10_000usize, 100_000, 1_000_000] {
            let pts = common::bench_shape(n, 42);
            if n >= 100_000 && which > 0 || n >= 1_000_000 {
                g.sample_size(10).sampling_mode(SamplingMode::Flat);
            }
            g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
                b.iter_custom(|iters| {
                    cpu_time(iters, || match which {
                        0 => {
                            black_box(d.fit(black_box(pts)).unwrap());
                        }
                        1 => {
                            black_box(k_distances(black_box(pts), 10).unwrap());
                        }
                        _ => {
                            black_box(auto_eps(black_box(pts), 10).unwrap());
                        }
                    })
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, cpu);
criterion_main!(benches);
