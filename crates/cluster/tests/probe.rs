//! Timing probe (ignored by default): thread CPU time per call, robust to a
//! loaded machine. `cargo test --release -p magfix-cluster --test probe -- --ignored --nocapture`
#![allow(clippy::needless_range_loop)]

mod common;

use magfix_cluster::{Dbscan, auto_eps, k_distances};

/// CPU time of the current thread in ns (Linux `schedstat`), or wall time.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(0)
}

/// Mean CPU ms per call over batches of at least 300 ms; best of `reps` batches.
fn time<F: FnMut()>(reps: usize, mut f: F) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = cpu_ns();
        let mut calls = 0u32;
        while cpu_ns() - t < 300_000_000 {
            f();
            calls += 1;
        }
        best = best.min((cpu_ns() - t) as f64 / 1e6 / calls as f64);
    }
    best
}

#[test]
#[ignore]
fn probe() {
    let d = Dbscan::new(40.0, 10).unwrap();
    for n in [10_000usize, 100_000, 1_000_000] {
        let pts = common::bench_shape(n, 42);
        let reps = 3;
        let t_fit = time(reps, || {
            std::hint::black_box(d.fit(&pts).unwrap());
        });
        let t_k = time(reps.min(5), || {
            std::hint::black_box(k_distances(&pts, 10).unwrap());
        });
        let t_a = time(reps.min(3), || {
            std::hint::black_box(auto_eps(&pts, 10).unwrap());
        });
        println!("n={n:>8}  fit {t_fit:8.3} ms  k_distances {t_k:9.3} ms  auto_eps {t_a:9.3} ms");
    }
}
