//! Golden cases: scikit-learn's documented toy case, border-point order,
//! inclusive-eps boundaries, lattice and degenerate inputs. All coordinates and
//! eps values are exactly representable and every squared distance is exact,
//! so the expectations are exact (no tolerance needed or wanted).
#![allow(clippy::needless_range_loop)]

mod common;

use magfix_cluster::{Clustering, Dbscan};

fn line(xs: &[f64]) -> Vec<[f64; 2]> {
    xs.iter().map(|&x| [x, 0.0]).collect()
}

fn fit2(x: &[[f64; 2]], eps: f64, ms: usize) -> Clustering {
    Dbscan::new(eps, ms).unwrap().fit(x).unwrap()
}

fn core_indices(c: &Clustering) -> Vec<usize> {
    (0..c.core.len()).filter(|&i| c.core[i]).collect()
}

/// sklearn/cluster/tests/test_dbscan.py::test_dbscan_core_samples_toy.
#[test]
fn sklearn_core_samples_toy() {
    let x = line(&[0.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0]);

    let c = fit2(&x, 1.0, 1);
    assert_eq!(c.labels, vec![0, 1, 1, 1, 2, 3, 4]);
    assert_eq!(core_indices(&c), vec![0, 1, 2, 3, 4, 5, 6]);
    assert_eq!(c.n_clusters, 5);

    let c = fit2(&x, 1.0, 2);
    assert_eq!(c.labels, vec![-1, 0, 0, 0, -1, -1, -1]);
    assert_eq!(core_indices(&c), vec![1, 2, 3]);

    // Only the middle sample (index 2, x = 3) has 3 neighbours (itself, 2 and 4).
    let c = fit2(&x, 1.0, 3);
    assert_eq!(c.labels, vec![-1, 0, 0, 0, -1, -1, -1]);
    assert_eq!(core_indices(&c), vec![2]);

    let c = fit2(&x, 1.0, 4);
    assert_eq!(c.labels, vec![-1; 7]);
    assert!(core_indices(&c).is_empty());
    assert_eq!(c.n_clusters, 0);
}

/// A border point (x = 1) at distance exactly eps from two core points (x = 0
/// and x = 2) that are 2·eps apart, hence in different clusters. sklearn gives
/// it to the cluster whose seed (smallest core index) comes first.
#[test]
fn border_point_joins_first_seeded_cluster() {
    // Cores: x = 2 (neighbours 1, 2, 2.5, 3) and x = 0 (neighbours -1, -0.5, 0, 1).
    let x = line(&[-1.0, 2.0, 1.0, 0.0, 2.5, 3.0, -0.5]);
    let c = fit2(&x, 1.0, 4);
    assert_eq!(core_indices(&c), vec![1, 3]);
    // Seed of cluster 0 is index 1 (x = 2): the border x = 1 joins it.
    assert_eq!(c.labels, vec![1, 0, 0, 1, 0, 0, 1]);

    // Swap the seeds' order: now x = 0 (index 1) seeds cluster 0 and takes x = 1.
    let x = line(&[-1.0, 0.0, 1.0, 2.0, 2.5, 3.0, -0.5]);
    let c = fit2(&x, 1.0, 4);
    assert_eq!(core_indices(&c), vec![1, 3]);
    assert_eq!(c.labels, vec![0, 0, 0, 1, 1, 1, 0]);

    // The literal port of sklearn agrees on both.
    for xs in [
        [-1.0, 2.0, 1.0, 0.0, 2.5, 3.0, -0.5],
        [-1.0, 0.0, 1.0, 2.0, 2.5, 3.0, -0.5],
    ] {
        let x = line(&xs);
        let (labels, core) = common::sklearn_dbscan(&x, 1.0, 4);
        let c = fit2(&x, 1.0, 4);
        assert_eq!(c.labels, labels);
        assert_eq!(c.core, core);
    }
}

/// Distance exactly eps is a neighbour; one ulp less eps and it is not.
#[test]
fn eps_is_inclusive() {
    let below = |e: f64| f64::from_bits(e.to_bits() - 1);

    // 3-4-5 triangle: d² = 25 = eps² exactly.
    let x = [[0.0, 0.0], [3.0, 4.0]];
    let c = fit2(&x, 5.0, 2);
    assert_eq!(c.labels, vec![0, 0]);
    assert_eq!(c.core, vec![true, true]);
    let c = fit2(&x, below(5.0), 2);
    assert_eq!(c.labels, vec![-1, -1]);

    // Scaled by 1/8 (still exact), on a diagonal across grid cells.
    let x = [[0.0, 0.0], [0.375, 0.5]];
    assert_eq!(fit2(&x, 0.625, 2).labels, vec![0, 0]);
    assert_eq!(fit2(&x, below(0.625), 2).labels, vec![-1, -1]);

    // 3-D: (1, 2, 2) has length 3.
    let x3 = [[0.0, 0.0, 0.0], [1.0, 2.0, 2.0]];
    let d = Dbscan::new(3.0, 2).unwrap();
    assert_eq!(d.fit(&x3).unwrap().labels, vec![0, 0]);
    let d = Dbscan::new(below(3.0), 2).unwrap();
    assert_eq!(d.fit(&x3).unwrap().labels, vec![-1, -1]);

    // 1-D.
    let x1 = [[0.0], [1.0], [5.0]];
    let c = Dbscan::new(1.0, 2).unwrap().fit(&x1).unwrap();
    assert_eq!(c.labels, vec![0, 0, -1]);
}

/// Unit lattice, eps = 1, min_samples = 5: interior points have exactly 5
/// neighbours (themselves and 4 at distance exactly 1) and are core; edge points
/// have 4 and are border; corners have only edge (non-core) neighbours and are
/// noise.
#[test]
fn lattice_with_boundary_distances() {
    let m = 10;
    let mut x = Vec::new();
    for i in 0..m {
        for j in 0..m {
            x.push([i as f64, j as f64]);
        }
    }
    let c = fit2(&x, 1.0, 5);
    for i in 0..m {
        for j in 0..m {
            let k = i * m + j;
            let edge_i = i == 0 || i == m - 1;
            let edge_j = j == 0 || j == m - 1;
            match (edge_i, edge_j) {
                (true, true) => assert_eq!((c.labels[k], c.core[k]), (-1, false), "corner {i},{j}"),
                (false, false) => {
                    assert_eq!((c.labels[k], c.core[k]), (0, true), "interior {i},{j}")
                }
                _ => assert_eq!((c.labels[k], c.core[k]), (0, false), "edge {i},{j}"),
            }
        }
    }
    assert_eq!(c.n_clusters, 1);
}

#[test]
fn empty_and_degenerate_inputs() {
    let empty: [[f64; 2]; 0] = [];
    assert_eq!(fit2(&empty, 1.0, 3), Clustering::default());

    // Five identical points: each has 5 neighbours.
    let x = [[7.0, -3.0]; 5];
    let c = fit2(&x, 1e-9, 5);
    assert_eq!(c.labels, vec![0; 5]);
    assert!(c.core.iter().all(|&b| b));
    let c = fit2(&x, 1e-9, 6);
    assert_eq!(c.labels, vec![-1; 5]);

    // Single point.
    assert_eq!(fit2(&[[1.0, 2.0]], 1.0, 1).labels, vec![0]);
    assert_eq!(fit2(&[[1.0, 2.0]], 1.0, 2).labels, vec![-1]);
}

/// Pathological eps: tiny against the extent (clamped grid, no same-cell
/// shortcut) and huge (one cell). Results are checked against the sklearn port.
#[test]
fn pathological_eps_matches_port() {
    // Extent 2e9 with eps 1e-3: 2e12 cells per axis would be needed.
    let mut x: Vec<[f64; 2]> = vec![[-1e9, -1e9], [1e9, 1e9]];
    for i in 0..40 {
        let f = i as f64;
        x.push([f * 1e-3, (f * 0.37).sin() * 1e-3]);
        x.push([5.0 + f * 7e-4, 5.0]);
    }
    for (eps, ms) in [(1e-3, 2), (1.5e-3, 3), (1e-4, 2), (1e12, 3), (1e150, 1)] {
        let (labels, core) = common::sklearn_dbscan(&x, eps, ms);
        let c = fit2(&x, eps, ms);
        assert_eq!(c.labels, labels, "eps {eps} min_samples {ms}");
        assert_eq!(c.core, core, "eps {eps} min_samples {ms}");
    }
    // Coordinates near f64::MAX: the extent overflows; no panic, exact answer.
    let x = [[-1.7e308, 0.0], [1.7e308, 0.0], [1.7e308, 1.0]];
    assert_eq!(fit2(&x, 1.0, 2).labels, vec![-1, 0, 0]);
}

/// The paper's scenario at small scale: 72 toolface stations, spikes. Every
/// station must come out as its own cluster: stations are ~1745 nT apart and
/// eps = 40 nT is 2 sigma of the 20 nT noise.
#[test]
fn rotation_test_finds_72_clusters() {
    let s = common::rotation_test(7, 72, 40, 20000.0, 20.0, 0.02, 0.0);
    let c = fit2(&s.points, 40.0, 10);
    assert_eq!(c.n_clusters, 72);
    let caught = (0..s.points.len())
        .filter(|&i| s.bad[i] && c.labels[i] == -1)
        .count();
    let n_bad = s.bad.iter().filter(|&&b| b).count();
    // A spike lands inside another station's cloud with probability ~0.2%
    // (area of 3-4 nearby clouds over the 3000 nT disc): for 58 spikes, all but
    // at most one are expected to be caught.
    assert!(caught + 1 >= n_bad, "caught {caught} of {n_bad}");
}

/// k-distances against brute force (exact: same arithmetic, so equality).
#[test]
fn k_distances_match_brute_force() {
    let s = common::rotation_test(3, 12, 40, 3000.0, 20.0, 0.03, 0.02);
    let mut pts = s.points.clone();
    // Add exact duplicates and a far point to exercise ties and deep searches.
    pts.extend_from_slice(&s.points[..30]);
    pts.push([1e6, -1e6]);
    for k in [1usize, 2, 5, 10, 31] {
        let mut brute: Vec<f64> = pts
            .iter()
            .map(|p| {
                let mut d: Vec<f64> = pts
                    .iter()
                    .map(|q| ((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1])).sqrt())
                    .collect();
                d.sort_by(f64::total_cmp);
                d[k - 1]
            })
            .collect();
        brute.sort_by(f64::total_cmp);
        assert_eq!(
            magfix_cluster::k_distances(&pts, k).unwrap(),
            brute,
            "k = {k}"
        );
    }
    let p3: Vec<[f64; 3]> = pts
        .iter()
        .map(|p| [p[0], p[1], (p[0] * 0.01).sin() * 30.0])
        .collect();
    let k = 7;
    let mut brute: Vec<f64> = p3
        .iter()
        .map(|p| {
            let mut d: Vec<f64> = p3
                .iter()
                .map(|q| {
                    let (a, b, c) = (p[0] - q[0], p[1] - q[1], p[2] - q[2]);
                    (a * a + b * b + c * c).sqrt()
                })
                .collect();
            d.sort_by(f64::total_cmp);
            d[k - 1]
        })
        .collect();
    brute.sort_by(f64::total_cmp);
    assert_eq!(magfix_cluster::k_distances(&p3, k).unwrap(), brute);
}
