//! # magfix-cluster: DBSCAN screening of magnetometer samples
//!
//! Exact DBSCAN on a uniform grid with **scikit-learn's semantics**, plus the
//! k-distance curve and a data-driven `eps` rule ([`auto_eps`]) for choosing the
//! parameters the source paper leaves open.
//!
//! ```
//! use magfix_cluster::Dbscan;
//!
//! // Two tight groups of (Bx, By) samples in nT and one spike.
//! let pts = [[0.0, 0.0], [3.0, 1.0], [1.0, 2.0], [500.0, 0.0], [502.0, 1.0], [501.0, 3.0], [4000.0, 9.0]];
//! let c = Dbscan::new(5.0, 3)?.fit(&pts)?;
//! assert_eq!(c.labels, vec![0, 0, 0, 1, 1, 1, -1]);
//! assert_eq!(c.n_clusters, 2);
//! # Ok::<(), magfix_cluster::ClusterError>(())
//! ```
//!
//! ## Semantics (identical to `sklearn.cluster.DBSCAN(eps, min_samples)`)
//! * `q` is a neighbour of `p` iff `Σ_d (p_d - q_d)² <= eps²`, evaluated in
//!   `f64` with the axes summed in order: inclusive, and the same arithmetic as
//!   sklearn's default KD-/ball-tree path (sklearn's `algorithm="brute"`, which it
//!   also auto-selects for at most 11 samples, expands `|p|² - 2p·q + |q|²` and
//!   may differ in the last bit for a pair at distance exactly `eps` that is not
//!   exactly representable).
//! * Every point is its own neighbour: `p` is **core** iff its neighbour count,
//!   itself included, is `>= min_samples`.
//! * Clusters are the connected components of core points under the neighbour
//!   relation, numbered `0, 1, …` in the order of their **smallest input index
//!   of a core point**; non-core points with no core neighbour are noise (`-1`).
//! * A **border** point (non-core, with a core neighbour) gets the **smallest
//!   cluster id among its core neighbours**.
//!
//! ### Why this is exactly sklearn's expansion order
//! sklearn's `dbscan_inner` iterates `i = 0..n`; at an unlabelled core point
//! it opens cluster `label_num` and runs a stack-based depth-first search:
//! a popped point still labelled `-1` gets `label_num`, and if it is core its
//! neighbours (in neighbour-list order) that are still `-1` are pushed. Two
//! facts make the result independent of the stack and neighbour-list order:
//! (1) the search started at `i` runs to completion before the outer loop moves
//! on, and labels every core point connected to `i` plus every still-unlabelled
//! neighbour of those core points; non-core points are never expanded, so
//! nothing else. (2) The next cluster is opened at the smallest index of a core
//! point not yet labelled. Hence cluster `j` is seeded at the `j`-th smallest
//! "minimum core index" of the components, and a border point is labelled by
//! the first search that touches it, i.e. by the smallest-numbered cluster
//! with a core point within `eps`. The order *within* one search only changes
//! which stack entry labels a point, never the label. The test suite checks
//! this against a literal port of `dbscan_inner` (brute-force neighbour lists,
//! explicit stack) on random data.
//!
//! ## Complexity (`fit`, n points, dimension D ≤ 3)
//! * Sorting into cells: `O(n)` (radix sort of packed `u64` words); memory `O(n)`.
//! * Cells holding `>= min_samples` points are core with no distance
//!   computation; otherwise counting stops at `min_samples`, so the typical
//!   cost is `O(n + n_sparse · m)` where `m` is the number of points in the
//!   `5^D` stencil of a sparse cell.
//! * Cluster merging: a union-find over cells, one early-exit core–core pair
//!   search per pair of neighbouring core cells not yet merged.
//! * Worst case (adversarial: many points in a stencil yet few within `eps`,
//!   e.g. a dense annulus just wider than eps, or a clamped grid for a tiny eps)
//!   is `O(n²)` distance tests, like every exact DBSCAN.
//!
//! ## Choosing the parameters
//! [`default_min_samples`] and [`auto_eps`] document the rules; the k-distance
//! curve itself is [`k_distances`].

#![warn(unreachable_pub)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod auto;
mod error;
mod grid;
mod kgrid;
mod knn;

pub use auto::{
    AUTO_EPS_CURVE_POINTS, AutoEps, DEFAULT_MEDIAN_FACTOR, EpsRule, KNEE_CAP_FACTOR, auto_eps,
    auto_eps_sampled, auto_eps_with_rule, default_min_samples,
};
pub use error::ClusterError;

/// Smallest accepted `eps` (`eps²` must be a normal `f64`).
///
/// ```
/// use magfix_cluster::{Dbscan, EPS_MIN};
/// assert!(Dbscan::new(EPS_MIN, 1).is_ok());
/// assert!(Dbscan::new(EPS_MIN / 2.0, 1).is_err());
/// ```
pub const EPS_MIN: f64 = 1e-150;
/// Largest accepted `eps` (`eps²` must be finite).
///
/// ```
/// use magfix_cluster::{Dbscan, EPS_MAX};
/// assert!(Dbscan::new(EPS_MAX, 1).is_ok());
/// assert!(Dbscan::new(EPS_MAX * 2.0, 1).is_err());
/// assert!(Dbscan::new(f64::INFINITY, 1).is_err());
/// ```
pub const EPS_MAX: f64 = 1e150;

/// Largest number of points accepted (labels are `i32`, internal indices `u32`).
///
/// ```
/// use magfix_cluster::MAX_POINTS;
/// // Every accepted point index fits in an `i32` label.
/// assert!(i32::try_from(MAX_POINTS - 1).is_ok());
/// assert!(i32::try_from(MAX_POINTS + 1).is_err());
/// ```
pub const MAX_POINTS: usize = i32::MAX as usize;

/// DBSCAN parameters, validated by [`Dbscan::new`].
///
/// ```
/// use magfix_cluster::{ClusterError, Dbscan};
///
/// let d = Dbscan::new(40.0, 10)?;
/// assert_eq!((d.eps, d.min_samples), (40.0, 10));
/// assert!(matches!(Dbscan::new(0.0, 10), Err(ClusterError::InvalidEps { .. })));
/// assert_eq!(Dbscan::new(40.0, 0), Err(ClusterError::InvalidMinSamples));
/// # Ok::<(), ClusterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dbscan {
    /// Neighbourhood radius (inclusive), in the units of the points (nT).
    pub eps: f64,
    /// Minimum neighbourhood size for a core point, the point itself included.
    pub min_samples: usize,
}

/// Result of [`Dbscan::fit`], indexed like the input points.
///
/// ```
/// use magfix_cluster::Dbscan;
/// // One core point (1.0) whose two neighbours are border points, and noise.
/// let c = Dbscan::new(1.5, 3)?.fit(&[[0.0], [1.0], [2.5], [9.0]])?;
/// assert_eq!(c.labels, vec![0, 0, 0, -1]);
/// assert_eq!(c.core, vec![false, true, false, false]);
/// assert_eq!(c.n_clusters, 1);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Clustering {
    /// Cluster id `0..n_clusters` per point, `-1` for noise.
    pub labels: Vec<i32>,
    /// `true` for core points.
    pub core: Vec<bool>,
    /// Number of clusters.
    pub n_clusters: usize,
}

impl Clustering {
    /// Number of noise points (label `-1`).
    ///
    /// ```
    /// use magfix_cluster::Dbscan;
    /// let c = Dbscan::new(1.0, 2)?.fit(&[[0.0, 0.0], [1.0, 0.0], [9.0, 0.0]])?;
    /// assert_eq!(c.n_noise(), 1);
    /// # Ok::<(), magfix_cluster::ClusterError>(())
    /// ```
    pub fn n_noise(&self) -> usize {
        self.labels.iter().filter(|&&l| l < 0).count()
    }

    /// Number of points in each cluster, indexed by cluster id.
    ///
    /// ```
    /// use magfix_cluster::Dbscan;
    /// let c = Dbscan::new(1.0, 2)?.fit(&[[0.0, 0.0], [1.0, 0.0], [9.0, 0.0]])?;
    /// assert_eq!(c.cluster_sizes(), vec![2]);
    /// # Ok::<(), magfix_cluster::ClusterError>(())
    /// ```
    pub fn cluster_sizes(&self) -> Vec<usize> {
        let mut sizes = vec![0usize; self.n_clusters];
        for &l in &self.labels {
            if let Ok(i) = usize::try_from(l) {
                if let Some(s) = sizes.get_mut(i) {
                    *s += 1;
                }
            }
        }
        sizes
    }
}

/// Validates eps.
pub(crate) fn check_eps(eps: f64) -> Result<(), ClusterError> {
    if eps.is_finite() && (EPS_MIN..=EPS_MAX).contains(&eps) {
        Ok(())
    } else {
        Err(ClusterError::InvalidEps {
            eps,
            min: EPS_MIN,
            max: EPS_MAX,
        })
    }
}

/// Validates the point count.
pub(crate) fn check_len(n: usize) -> Result<(), ClusterError> {
    if n > MAX_POINTS {
        Err(ClusterError::TooManyPoints { n, max: MAX_POINTS })
    } else {
        Ok(())
    }
}

impl Dbscan {
    /// Validated parameters: `eps` finite in [[`EPS_MIN`], [`EPS_MAX`]],
    /// `min_samples >= 1`.
    ///
    /// ```
    /// use magfix_cluster::Dbscan;
    /// assert!(Dbscan::new(f64::NAN, 5).is_err());
    /// assert!(Dbscan::new(40.0, 5).is_ok());
    /// ```
    pub fn new(eps: f64, min_samples: usize) -> Result<Self, ClusterError> {
        let d = Dbscan { eps, min_samples };
        d.validate()?;
        Ok(d)
    }

    fn validate(&self) -> Result<(), ClusterError> {
        check_eps(self.eps)?;
        if self.min_samples == 0 {
            return Err(ClusterError::InvalidMinSamples);
        }
        Ok(())
    }

    /// Clusters `points` (any dimension `D` in 1..=3; `[f64; 2]` for Bx–By).
    ///
    /// The fields are public, so they are validated again here. Empty input
    /// gives an empty [`Clustering`]. Errors: [`ClusterError::NonFinite`] for a
    /// NaN/inf coordinate, parameter errors as in [`Dbscan::new`],
    /// [`ClusterError::TooManyPoints`] above [`MAX_POINTS`].
    ///
    /// ```
    /// use magfix_cluster::Dbscan;
    ///
    /// // scikit-learn's toy case: X = 0, 2, 3, 4, 6, 8, 10 on a line, eps = 1.
    /// let x: Vec<[f64; 2]> = [0.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0].iter().map(|&v| [v, 0.0]).collect();
    /// let c = Dbscan::new(1.0, 2)?.fit(&x)?;
    /// assert_eq!(c.labels, vec![-1, 0, 0, 0, -1, -1, -1]);
    /// assert_eq!(c.core, vec![false, true, true, true, false, false, false]);
    ///
    /// // 3-D works the same way.
    /// let c3 = Dbscan::new(1.0, 2)?.fit(&[[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])?;
    /// assert_eq!(c3.labels, vec![0, 0]);
    /// # Ok::<(), magfix_cluster::ClusterError>(())
    /// ```
    pub fn fit<const D: usize>(&self, points: &[[f64; D]]) -> Result<Clustering, ClusterError> {
        const {
            assert!(
                D >= 1 && D <= 3,
                "magfix-cluster supports 1 to 3 dimensions"
            )
        };
        self.validate()?;
        check_len(points.len())?;
        if points.is_empty() {
            return Ok(Clustering::default());
        }
        let (lo, hi) = grid::bounding_box(points)?;
        Ok(grid::dbscan(points, lo, hi, self.eps, self.min_samples))
    }
}

/// The k-distance curve: for every point the distance to its k-th nearest
/// point, **the point itself counting as the first** (as sklearn's
/// `min_samples` does, so `k = min_samples` gives the smallest eps at which each
/// point would be core), sorted ascending.
///
/// Exact, via a k-d tree (see the `knn` module notes on why not a grid):
/// `O(n log n)` build, typically `O(log n + k)` per point; about 0.4 s for
/// 10^6 rotation-test samples with k = 10 on the 2-core reference machine
/// (0.65 s on one thread without the `parallel` feature; see README).
/// Empty input gives an empty curve. Errors: `k == 0`, `k > n` (for `n > 0`),
/// non-finite coordinates, too many points.
///
/// ```
/// use magfix_cluster::k_distances;
///
/// let pts = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]];
/// // k = 1: every point is its own nearest neighbour.
/// assert_eq!(k_distances(&pts, 1)?, vec![0.0, 0.0, 0.0]);
/// // k = 2: distance to the nearest *other* point: 1, 1, 2.
/// assert_eq!(k_distances(&pts, 2)?, vec![1.0, 1.0, 2.0]);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub fn k_distances<const D: usize>(
    points: &[[f64; D]],
    k: usize,
) -> Result<Vec<f64>, ClusterError> {
    const {
        assert!(
            D >= 1 && D <= 3,
            "magfix-cluster supports 1 to 3 dimensions"
        )
    };
    k_distances_strided(points, k, 1)
}

/// [`k_distances`] of every `stride`-th point (in the k-d tree's order: a
/// deterministic, spatially even subset), each exact against all points.
pub(crate) fn k_distances_strided<const D: usize>(
    points: &[[f64; D]],
    k: usize,
    stride: usize,
) -> Result<Vec<f64>, ClusterError> {
    if k == 0 {
        return Err(ClusterError::InvalidK);
    }
    check_len(points.len())?;
    if points.is_empty() {
        return Ok(Vec::new());
    }
    if k > points.len() {
        return Err(ClusterError::KTooLarge { k, n: points.len() });
    }
    grid::bounding_box(points)?;
    let tree = knn::KdTree::build(points);
    let d2 = tree.kth_dist2_strided(k, stride);
    // Non-negative f64 order equals the order of their bit patterns.
    let mut bits: Vec<u64> = d2.iter().map(|v| v.to_bits()).collect();
    grid::radix_sort(&mut bits, 0, 64);
    Ok(bits.into_iter().map(|b| f64::from_bits(b).sqrt()).collect())
}
