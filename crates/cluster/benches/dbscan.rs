//! DBSCAN benchmarks on the rotation-test shape: 72 Gaussian clusters
//! (sigma 20 nT) on a circle of radius 20 000 nT, 2% uniform outliers,
//! eps = 40 nT, min_samples = 10.
//!
//! Run: `cargo bench -p magfix-cluster --bench dbscan -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, SamplingMode, criterion_group, criterion_main};
use linfa::ParamGuard;
use linfa::traits::Transformer;
use magfix_cluster::{Dbscan, auto_eps, k_distances};
use ndarray::Array2;

#[path = "../tests/common/mod.rs"]
mod common;

const EPS: f64 = 40.0;
const MIN_SAMPLES: usize = 10;

fn grid(c: &mut Criterion) {
    let mut g = c.benchmark_group("dbscan_grid");
    let d = Dbscan::new(EPS, MIN_SAMPLES).unwrap();
    for n in [10_000usize, 100_000, 1_000_000] {
        let pts = common::bench_shape(n, 42);
        if n >= 1_000_000 {
            g.sample_size(20);
        }
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| d.fit(black_box(pts)).unwrap())
        });
    }
    g.finish();
}

fn linfa(c: &mut Criterion) {
    let mut g = c.benchmark_group("dbscan_linfa");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    for n in [10_000usize, 100_000] {
        let pts = common::bench_shape(n, 42);
        let a = Array2::from_shape_fn((n, 2), |(i, j)| pts[i][j]);
        let p = linfa_clustering::Dbscan::params(MIN_SAMPLES)
            .tolerance(EPS)
            .check()
            .unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(n), &a, |b, a| {
            b.iter(|| p.transform(black_box(a)))
        });
    }
    g.finish();
}

fn kdist(c: &mut Criterion) {
    let mut g = c.benchmark_group("k_distances");
    for n in [10_000usize, 100_000, 1_000_000] {
        let pts = common::bench_shape(n, 42);
        if n >= 1_000_000 {
            g.sample_size(10).sampling_mode(SamplingMode::Flat);
        }
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| k_distances(black_box(pts), MIN_SAMPLES).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("auto_eps");
    for n in [10_000usize, 100_000, 1_000_000] {
        let pts = common::bench_shape(n, 42);
        if n >= 1_000_000 {
            g.sample_size(10).sampling_mode(SamplingMode::Flat);
        }
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| auto_eps(black_box(pts), MIN_SAMPLES).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, grid, linfa, kdist);
criterion_main!(benches);
