//! DBSCAN benchmarks on the rotation-test shape: 72 Gaussian clusters
//! (sigma 20 nT) on a circle of radius 20 000 nT, 2% uniform outliers,
//! eps = 40 nT, min_samples = 10.
//!
//! The hand-written parts against the well-kept crates they replace, in the
//! same run: the grid DBSCAN against linfa-clustering's and against DBSCAN on
//! `kiddo`'s k-d tree (radius queries), the k-d tree's exact k-distances
//! against `kiddo`'s `nearest_n`, and the sampled auto-eps curve (2048
//! queries, k = 70, on the O(n) grid of `kgrid.rs`) against `kiddo`. Before
//! timing, each pair is checked to do the same work: identical labels and
//! core flags, identical k-distance bits, identical median and eps.
//!
//! Run (one thread on both sides, so build without `parallel`):
//! `cargo bench -p magfix-cluster --no-default-features --bench dbscan -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, SamplingMode, criterion_group, criterion_main};
use kiddo::SquaredEuclidean;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use linfa::ParamGuard;
use linfa::traits::Transformer;
use magfix_cluster::{Dbscan, EpsRule, auto_eps, auto_eps_sampled, k_distances};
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

/// kiddo's immutable k-d tree (leaf size 32, its documented default).
type Kiddo = ImmutableKdTree<f64, u32, 2, 32>;

/// DBSCAN with scikit-learn's semantics on kiddo's radius queries: core flags
/// from the neighbour counts (inclusive `d² <= eps²`, the point itself
/// counted), then clusters expanded from the smallest unlabelled core index,
/// re-querying each core point (storing every neighbourhood would take
/// gigabytes at 100k points of this shape).
fn kiddo_dbscan(pts: &[[f64; 2]], eps: f64, min_samples: usize) -> (Vec<i32>, Vec<bool>) {
    let tree = Kiddo::new_from_slice(pts);
    let eps2 = eps * eps;
    let core: Vec<bool> = pts
        .iter()
        .map(|p| tree.within_unsorted::<SquaredEuclidean>(p, eps2).len() >= min_samples)
        .collect();
    let mut labels = vec![-1i32; pts.len()];
    let mut next = 0;
    let mut stack = Vec::new();
    for s in 0..pts.len() {
        if labels[s] != -1 || !core[s] {
            continue;
        }
        labels[s] = next;
        stack.push(s);
        while let Some(i) = stack.pop() {
            for nb in tree.within_unsorted::<SquaredEuclidean>(&pts[i], eps2) {
                let j = nb.item as usize;
                if labels[j] == -1 {
                    labels[j] = next;
                    if core[j] {
                        stack.push(j);
                    }
                }
            }
        }
        next += 1;
    }
    (labels, core)
}

/// Sorted k-distances of the points `0, stride, 2·stride, …` against all
/// points, on kiddo (`nearest_n` counts the point itself, as `k_distances`
/// does).
fn kiddo_k_distances(pts: &[[f64; 2]], k: usize, stride: usize) -> Vec<f64> {
    let tree = Kiddo::new_from_slice(pts);
    let qty = std::num::NonZero::new(k).expect("k >= 1");
    let mut d: Vec<f64> = pts
        .iter()
        .step_by(stride)
        .map(|p| {
            let nn = tree.nearest_n::<SquaredEuclidean>(p, qty);
            nn[k - 1].distance.sqrt()
        })
        .collect();
    d.sort_unstable_by(f64::total_cmp);
    d
}

fn vs_kiddo(c: &mut Criterion) {
    let mut g = c.benchmark_group("dbscan_kiddo");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    let d = Dbscan::new(EPS, MIN_SAMPLES).unwrap();
    for n in [10_000usize, 100_000] {
        let pts = common::bench_shape(n, 42);
        let ours = d.fit(&pts).unwrap();
        let (labels, core) = kiddo_dbscan(&pts, EPS, MIN_SAMPLES);
        assert_eq!(labels, ours.labels, "kiddo DBSCAN labels differ at n = {n}");
        assert_eq!(core, ours.core, "kiddo DBSCAN core flags differ at n = {n}");
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| kiddo_dbscan(black_box(pts), EPS, MIN_SAMPLES))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("k_distances_kiddo");
    for n in [10_000usize, 100_000, 1_000_000] {
        let pts = common::bench_shape(n, 42);
        let ours = k_distances(&pts, MIN_SAMPLES).unwrap();
        let theirs = kiddo_k_distances(&pts, MIN_SAMPLES, 1);
        assert!(
            ours.iter()
                .map(|v| v.to_bits())
                .eq(theirs.iter().map(|v| v.to_bits())),
            "k-distances differ at n = {n}"
        );
        if n >= 1_000_000 {
            g.sample_size(10).sampling_mode(SamplingMode::Flat);
        }
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| kiddo_k_distances(black_box(pts), MIN_SAMPLES, 1))
        });
    }
    g.finish();

    // The pipeline's screening: k = min_samples = 70, at most 2048 queries.
    const K: usize = 70;
    const QUERIES: usize = 2048;
    let mut ours_g = c.benchmark_group("auto_eps_sampled");
    let mut pairs = Vec::new();
    for n in [10_000usize, 100_000, 1_000_000] {
        let pts = common::bench_shape(n, 42);
        let a = auto_eps_sampled(&pts, K, EpsRule::default(), QUERIES).unwrap();
        let stride = n.div_ceil(QUERIES);
        let curve = kiddo_k_distances(&pts, K, stride);
        let median = magfix_core::stats::median_sorted(&curve).unwrap();
        assert_eq!(curve.len(), a.n_queries, "query count differs at n = {n}");
        assert_eq!(
            median.to_bits(),
            a.median.to_bits(),
            "median differs at n = {n}"
        );
        assert_eq!(
            (magfix_cluster::DEFAULT_MEDIAN_FACTOR * median).to_bits(),
            a.eps.to_bits(),
            "eps differs at n = {n}"
        );
        ours_g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| auto_eps_sampled(black_box(pts), K, EpsRule::default(), QUERIES).unwrap())
        });
        pairs.push((n, pts, stride));
    }
    ours_g.finish();
    let mut g = c.benchmark_group("auto_eps_sampled_kiddo");
    for (n, pts, stride) in &pairs {
        g.bench_with_input(BenchmarkId::from_parameter(n), pts, |b, pts| {
            b.iter(|| {
                let curve = kiddo_k_distances(black_box(pts), K, *stride);
                magfix_core::stats::median_sorted(&curve)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, grid, linfa, kdist, vs_kiddo);
criterion_main!(benches);
