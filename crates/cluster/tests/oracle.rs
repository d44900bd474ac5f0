//! Differential tests.
//!
//! 1. Against a literal port of scikit-learn's algorithm (`common::sklearn_dbscan`:
//!    brute-force neighbourhoods, stack-based `dbscan_inner`): labels and core
//!    flags must be *identical*, including border assignment and numbering.
//! 2. Against linfa-clustering 0.8.1. Semantics mapping, checked in its source:
//!    * `Dbscan::params(min_points)` counts every point returned by
//!      `within_range`, which includes the query point itself: `min_points` =
//!      our `min_samples` (linfa rejects `min_points < 2`, so the oracle starts
//!      at 2).
//!    * `.tolerance(eps)` is a plain distance: linfa-nn squares it itself
//!      (`L2Dist::dist_to_rdist`) and the kd-tree keeps points with
//!      `sq_l2_dist <= eps²`: inclusive, the same squared test as ours.
//!    * `None` = noise = our `-1`. linfa exposes no core flags; linfa's core set
//!      is read from its OPTICS with the same `min_points`/`tolerance`
//!      (`core_distance.is_some()` iff `within_range` returns `>= min_points`
//!      points — the very test its DBSCAN uses).
//!
//!    Asserted: same core set, same noise set, same partition of the core points.
//!    (linfa seeds clusters in index order too and its BFS gives a border point
//!    to the first cluster reaching it, so the labels coincide as well; only the
//!    partition is asserted, as the task asks, plus an exact-label check that is
//!    reported separately.)
//!
//! Strategies: integer-lattice points (many pairs at distance exactly eps,
//! exercising the inclusive boundary) and continuous points, clustered and
//! uniform; at most 300 points; 64 cases each with a fixed ChaCha seed.
#![allow(clippy::needless_range_loop)]

mod common;

use linfa::ParamGuard;
use linfa::traits::Transformer;
use linfa_clustering::{Dbscan as LinfaDbscan, Optics};
use magfix_cluster::Dbscan;
use ndarray::Array2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

fn config(seed: u64) -> Config {
    Config {
        cases: 64,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Points on a half-unit lattice around up to 4 centres: exact squared
/// distances, many exact-eps ties.
fn lattice_points() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (
        prop::collection::vec((-40i32..40, -40i32..40), 4),
        prop::collection::vec((0usize..5, -12i32..12, -12i32..12), 1..300),
    )
        .prop_map(|(centres, offs)| {
            offs.into_iter()
                .map(|(c, dx, dy)| {
                    if c == 4 {
                        // "uniform" outlier: a lattice point anywhere in the box
                        [dx as f64 * 4.0, dy as f64 * 4.0]
                    } else {
                        let (cx, cy) = centres[c];
                        [(cx + dx) as f64 * 0.5, (cy + dy) as f64 * 0.5]
                    }
                })
                .collect()
        })
}

/// Continuous points: Gaussian-ish clusters (sum of two uniforms) and uniform noise.
fn continuous_points() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (
        prop::collection::vec((-100.0f64..100.0, -100.0f64..100.0), 3),
        prop::collection::vec(
            (
                0usize..4,
                -1.0f64..1.0,
                -1.0f64..1.0,
                -1.0f64..1.0,
                -1.0f64..1.0,
            ),
            1..300,
        ),
    )
        .prop_map(|(centres, offs)| {
            offs.into_iter()
                .map(|(c, a, b, e, f)| {
                    if c == 3 {
                        [a * 120.0, b * 120.0]
                    } else {
                        let (cx, cy) = centres[c];
                        [cx + 6.0 * (a + e), cy + 6.0 * (b + f)]
                    }
                })
                .collect()
        })
}

fn points_3d() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec((0usize..3, -8i32..8, -8i32..8, -8i32..8), 1..250).prop_map(|v| {
        v.into_iter()
            .map(|(c, x, y, z)| {
                let o = [[0.0, 0.0, 0.0], [6.0, 0.0, 0.0], [0.0, 0.0, 20.0]][c];
                [
                    o[0] + x as f64 * 0.5,
                    o[1] + y as f64 * 0.5,
                    o[2] + z as f64 * 0.5,
                ]
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(config(0x5eed_0001))]
    #[test]
    fn lattice_equals_sklearn_port(
        x in lattice_points(),
        eps in prop::sample::select(vec![0.5, 1.0, 1.5, 2.0, 2.5, 4.0]),
        ms in 1usize..9,
    ) {
        let (labels, core) = common::sklearn_dbscan(&x, eps, ms);
        let c = Dbscan::new(eps, ms).unwrap().fit(&x).unwrap();
        prop_assert_eq!(&c.core, &core);
        prop_assert_eq!(&c.labels, &labels);
        prop_assert_eq!(c.n_clusters, labels.iter().map(|&l| l + 1).max().unwrap_or(0) as usize);
    }
}

proptest! {
    #![proptest_config(config(0x5eed_0002))]
    #[test]
    fn continuous_equals_sklearn_port(
        x in continuous_points(),
        eps in 0.5f64..15.0,
        ms in 1usize..12,
    ) {
        let (labels, core) = common::sklearn_dbscan(&x, eps, ms);
        let c = Dbscan::new(eps, ms).unwrap().fit(&x).unwrap();
        prop_assert_eq!(&c.core, &core);
        prop_assert_eq!(&c.labels, &labels);
    }
}

proptest! {
    #![proptest_config(config(0x5eed_0003))]
    #[test]
    fn three_d_equals_sklearn_port(
        x in points_3d(),
        eps in prop::sample::select(vec![0.5, 1.0, 1.5, 3.0]),
        ms in 1usize..10,
    ) {
        let (labels, core) = common::sklearn_dbscan(&x, eps, ms);
        let c = Dbscan::new(eps, ms).unwrap().fit(&x).unwrap();
        prop_assert_eq!(&c.core, &core);
        prop_assert_eq!(&c.labels, &labels);
    }
}

/// linfa's view of the data: (labels, core flags).
fn linfa_fit(x: &[[f64; 2]], eps: f64, ms: usize) -> (Vec<Option<usize>>, Vec<bool>) {
    let a = Array2::from_shape_fn((x.len(), 2), |(i, j)| x[i][j]);
    let labels = LinfaDbscan::params(ms)
        .tolerance(eps)
        .check()
        .unwrap()
        .transform(&a)
        .to_vec();
    let optics = Optics::params(ms)
        .tolerance(eps)
        .check()
        .unwrap()
        .transform(a.view());
    let mut core = vec![false; x.len()];
    let mut seen = vec![false; x.len()];
    for s in optics.iter() {
        seen[s.index()] = true;
        core[s.index()] = s.core_distance().is_some();
    }
    assert!(seen.iter().all(|&b| b), "OPTICS must report every sample");
    (labels, core)
}

fn check_against_linfa(x: &[[f64; 2]], eps: f64, ms: usize) -> Result<(), TestCaseError> {
    let (ll, lcore) = linfa_fit(x, eps, ms);
    let c = Dbscan::new(eps, ms).unwrap().fit(x).unwrap();
    prop_assert_eq!(&c.core, &lcore, "core set");
    for i in 0..x.len() {
        prop_assert_eq!(c.labels[i] == -1, ll[i].is_none(), "noise status of {}", i);
    }
    let cores: Vec<usize> = (0..x.len()).filter(|&i| c.core[i]).collect();
    for (a, &i) in cores.iter().enumerate() {
        for &j in &cores[a + 1..] {
            prop_assert_eq!(
                c.labels[i] == c.labels[j],
                ll[i] == ll[j],
                "core points {} and {} partition",
                i,
                j
            );
        }
    }
    // Stronger (see module docs): identical numbering and border assignment.
    let ours: Vec<Option<usize>> = c.labels.iter().map(|&l| usize::try_from(l).ok()).collect();
    prop_assert_eq!(ours, ll, "exact labels");
    Ok(())
}

proptest! {
    #![proptest_config(config(0x5eed_0004))]
    #[test]
    fn lattice_matches_linfa(
        x in lattice_points(),
        eps in prop::sample::select(vec![0.5, 1.0, 1.5, 2.5]),
        ms in 2usize..9,
    ) {
        check_against_linfa(&x, eps, ms)?;
    }
}

proptest! {
    #![proptest_config(config(0x5eed_0005))]
    #[test]
    fn continuous_matches_linfa(
        x in continuous_points(),
        eps in 0.5f64..15.0,
        ms in 2usize..12,
    ) {
        check_against_linfa(&x, eps, ms)?;
    }
}

/// Larger, realistic sample against the port: a small rotation test.
#[test]
fn rotation_sample_equals_sklearn_port() {
    // 1440 points: above the radix-sort threshold (1024).
    let s = common::rotation_test(11, 48, 30, 5000.0, 20.0, 0.03, 0.02);
    for (eps, ms) in [(25.0, 5), (40.0, 10), (60.0, 15), (300.0, 4)] {
        let (labels, core) = common::sklearn_dbscan(&s.points, eps, ms);
        let c = Dbscan::new(eps, ms).unwrap().fit(&s.points).unwrap();
        assert_eq!(c.core, core, "eps {eps} ms {ms}");
        assert_eq!(c.labels, labels, "eps {eps} ms {ms}");
    }
}

/// The benchmark shape (72 clusters + 2% uniform outliers, eps 40 nT,
/// min_samples 10) at a size the debug build handles: identical to linfa's
/// labels and to the sklearn port's labels and core flags.
#[test]
fn bench_shape_matches_linfa_and_port() {
    let pts = common::bench_shape(4000, 42);
    let c = Dbscan::new(40.0, 10).unwrap().fit(&pts).unwrap();
    let a = Array2::from_shape_fn((pts.len(), 2), |(i, j)| pts[i][j]);
    let ll = LinfaDbscan::params(10)
        .tolerance(40.0)
        .check()
        .unwrap()
        .transform(&a)
        .to_vec();
    let ours: Vec<Option<usize>> = c.labels.iter().map(|&l| usize::try_from(l).ok()).collect();
    assert_eq!(ours, ll);
    let (labels, core) = common::sklearn_dbscan(&pts, 40.0, 10);
    assert_eq!(c.labels, labels);
    assert_eq!(c.core, core);
    assert!(c.n_clusters >= 72, "{} clusters", c.n_clusters);
}
