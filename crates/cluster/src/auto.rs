//! Parameter rules: [`default_min_samples`] and [`auto_eps`].

use crate::{ClusterError, EPS_MAX, EPS_MIN};

/// Maximum number of `(index, k-distance)` pairs kept in [`AutoEps::curve`].
///
/// ```
/// use magfix_cluster::{auto_eps, AUTO_EPS_CURVE_POINTS};
/// // 2000 points on a line: the plotted curve is thinned, both ends kept.
/// let pts: Vec<[f64; 2]> = (0..2000).map(|i| [i as f64, 0.0]).collect();
/// let a = auto_eps(&pts, 4)?;
/// assert!(a.curve.len() <= AUTO_EPS_CURVE_POINTS);
/// assert_eq!(a.curve.first().map(|p| p.0), Some(0));
/// assert_eq!(a.curve.last().map(|p| p.0), Some(1999));
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub const AUTO_EPS_CURVE_POINTS: usize = 512;

/// Rule turning the sorted k-distance curve (k = `min_samples`) into eps.
///
/// ```
/// use magfix_cluster::{auto_eps_with_rule, EpsRule, DEFAULT_MEDIAN_FACTOR};
/// assert_eq!(EpsRule::default(), EpsRule::MedianMultiple(DEFAULT_MEDIAN_FACTOR));
/// let pts: Vec<[f64; 2]> = (0..30).map(|i| [i as f64, 0.0]).collect();
/// let a = auto_eps_with_rule(&pts, 3, EpsRule::MedianMultiple(3.0))?;
/// assert_eq!(a.eps, 3.0 * a.median);
/// // A non-positive factor is rejected.
/// assert!(auto_eps_with_rule(&pts, 3, EpsRule::MedianMultiple(0.0)).is_err());
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EpsRule {
    /// `eps = factor × median k-distance`. The default, with
    /// [`DEFAULT_MEDIAN_FACTOR`]: the median is unaffected by up to half the
    /// samples being outliers, however extreme.
    MedianMultiple(f64),
    /// `eps` = the k-distance at the Kneedle knee of the curve restricted to
    /// values `<= KNEE_CAP_FACTOR × median` (so that one huge glitch cannot
    /// drag the chord). Flags 2-5% of clean samples when the data contain no
    /// outliers (see the crate README), hence not the default.
    Knee,
}

/// Multiplier of the default rule `eps = 4 × median k-distance`.
///
/// ```
/// use magfix_cluster::{auto_eps, DEFAULT_MEDIAN_FACTOR};
/// // Evenly spaced points 2 nT apart: every 2-distance (itself included, i.e.
/// // the nearest other point) is 2 nT.
/// let pts: Vec<[f64; 1]> = (0..40).map(|i| [2.0 * i as f64]).collect();
/// let a = auto_eps(&pts, 2)?;
/// assert_eq!(a.median, 2.0);
/// assert_eq!(a.eps, DEFAULT_MEDIAN_FACTOR * a.median);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub const DEFAULT_MEDIAN_FACTOR: f64 = 4.0;

/// The knee is searched among k-distances `<= KNEE_CAP_FACTOR × median`.
///
/// ```
/// use magfix_cluster::{auto_eps_with_rule, EpsRule, KNEE_CAP_FACTOR};
/// // A dense line plus one glitch 10^6 nT away: the cap keeps the knee on the line.
/// let mut pts: Vec<[f64; 2]> = (0..100).map(|i| [i as f64, 0.0]).collect();
/// pts.push([1.0e6, 0.0]);
/// let a = auto_eps_with_rule(&pts, 4, EpsRule::Knee)?;
/// assert!(a.knee_value <= KNEE_CAP_FACTOR * a.median);
/// assert!(a.eps < 100.0);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub const KNEE_CAP_FACTOR: f64 = 20.0;

impl Default for EpsRule {
    fn default() -> Self {
        EpsRule::MedianMultiple(DEFAULT_MEDIAN_FACTOR)
    }
}

/// Result of [`auto_eps`]: the chosen eps and what it was derived from.
///
/// ```
/// use magfix_cluster::{auto_eps, EPS_MIN};
/// let pts: Vec<[f64; 2]> = (0..20).map(|i| [i as f64, 0.0]).collect();
/// let a = auto_eps(&pts, 5)?;
/// assert_eq!((a.k, a.n_queries), (5, 20));
/// assert!(!a.degenerate && a.eps > a.median);
/// assert_eq!(a.curve.len(), 20); // short curves are kept whole
/// // All points identical: every k-distance is 0.
/// let d = auto_eps(&[[7.0, 7.0]; 6], 3)?;
/// assert!(d.degenerate);
/// assert_eq!(d.eps, EPS_MIN);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct AutoEps {
    /// The chosen eps (always valid for [`crate::Dbscan::new`]).
    pub eps: f64,
    /// The `k` of the k-distance curve (= the `min_samples` passed in).
    pub k: usize,
    /// The rule that produced `eps`.
    pub rule: EpsRule,
    /// Scale the rule was applied to: the median k-distance, or the knee value
    /// for [`EpsRule::Knee`]; replaced by the smallest positive k-distance when
    /// it is 0 (many exact duplicates).
    pub base: f64,
    /// True when every k-distance is 0 (each point has `k-1` exact
    /// duplicates): then `eps` is [`EPS_MIN`] and only duplicates are neighbours.
    pub degenerate: bool,
    /// Median k-distance.
    pub median: f64,
    /// Index of the Kneedle knee in the full sorted curve (`0..n`), searched
    /// among values `<= KNEE_CAP_FACTOR × median`; a diagnostic for plots
    /// whatever the rule.
    pub knee_index: usize,
    /// k-distance at the knee.
    pub knee_value: f64,
    /// Points whose k-distance made the curve (`n` unless sampled, see
    /// [`auto_eps_sampled`]).
    pub n_queries: usize,
    /// Subsample of the sorted curve for plotting: `(index, k-distance)`,
    /// at most [`AUTO_EPS_CURVE_POINTS`] pairs, both ends and the knee
    /// included, indices increasing.
    pub curve: Vec<(usize, f64)>,
}

/// Default `min_samples`.
///
/// * Per-station sample count `N` known (rotation test, repeated readings):
///   `max(2, ceil(N / 2))`, capped at `N`. A genuine station then needs half its
///   samples within eps of a point for that point to be core, while a burst of
///   fewer than `N/2` consecutive bad samples cannot form a cluster of its own.
/// * Unknown (or one sample per station, as in well surveys): `2·D`, the
///   rule of thumb of Sander et al. (1998) for D-dimensional data (4 for Bx–By).
///
/// ```
/// use magfix_cluster::default_min_samples;
/// assert_eq!(default_min_samples(Some(50), 2), 25);
/// assert_eq!(default_min_samples(Some(3), 2), 2);
/// assert_eq!(default_min_samples(None, 2), 4);
/// assert_eq!(default_min_samples(Some(1), 2), 4);
/// ```
pub fn default_min_samples(samples_per_station: Option<usize>, dim: usize) -> usize {
    let fallback = (2 * dim).max(2);
    match samples_per_station {
        Some(n) if n >= 2 => n.div_ceil(2).max(2).min(n),
        _ => fallback,
    }
}

/// Kneedle knee of an ascending curve: the index maximising the distance below
/// the chord from the first to the last point (in normalised coordinates).
pub(crate) fn kneedle(curve: &[f64]) -> usize {
    let n = curve.len();
    if n < 3 {
        return n.saturating_sub(1);
    }
    let (y0, y1) = (curve[0], curve[n - 1]);
    let span = y1 - y0;
    if span <= 0.0 {
        return n - 1;
    }
    let mut best = 0usize;
    let mut best_v = f64::NEG_INFINITY;
    let inv_x = 1.0 / (n - 1) as f64;
    for (i, &y) in curve.iter().enumerate() {
        let v = i as f64 * inv_x - (y - y0) / span;
        if v > best_v {
            best_v = v;
            best = i;
        }
    }
    best
}

/// Subsample for plotting: every point if the curve is short, otherwise
/// `AUTO_EPS_CURVE_POINTS - 1` evenly spaced indices (both ends included) plus `keep`.
fn subsample(curve: &[f64], keep: usize) -> Vec<(usize, f64)> {
    let n = curve.len();
    let idx: Vec<usize> = if n <= AUTO_EPS_CURVE_POINTS {
        (0..n).collect()
    } else {
        let m = AUTO_EPS_CURVE_POINTS - 1;
        let mut v: Vec<usize> = (0..m).map(|j| j * (n - 1) / (m - 1)).collect();
        v.push(keep.min(n - 1));
        v.sort_unstable();
        v.dedup();
        v
    };
    idx.into_iter().map(|i| (i, curve[i])).collect()
}

/// Data-driven eps with the default rule, `eps = 4 × median k-distance`
/// (k = `min_samples`, the point itself counted).
///
/// Why: for a station of Gaussian samples the k-distance grows with the
/// distance from the station centre like `exp(r²/4σ²)`; the median belongs to
/// points near the median radius (about 1.2σ), so `eps = 4 × median` makes
/// every point out to about 2σ core and everything within eps of those border,
/// i.e. the whole station, while a spike a few eps away stays noise. The
/// median ignores the outliers themselves (breakdown point 50%).
///
/// Evaluated against the Kneedle knee on synthetic rotation tests (72
/// stations × 20/50/100 samples, sigma 20 nT, 2-5% spikes of 200-3000 nT,
/// bursts of 5-15 samples; numbers in the crate README): it catches ≥ 99.5% of
/// the spikes with ≤ 0.06% of clean samples flagged (pooled) on a 20 000 nT
/// circle, ≥ 97% when stations are only 436 nT apart (5000 nT circle, where
/// some spikes land on other stations), and stays below 0.15% on clean
/// data; the knee fails on clean data (2-5% flagged) and, on the full curve,
/// on a single 10^6 nT glitch. On well-survey data (one sample per station)
/// it returns a few times the typical spacing, i.e. screening only isolated
/// gross errors — DBSCAN has no dense stations to work with there.
///
/// Errors: `min_samples == 0`, fewer points than `min_samples` (including
/// none), non-finite coordinates.
///
/// ```
/// use magfix_cluster::{auto_eps, Dbscan, EpsRule};
///
/// // Two stations of 20 readings 1 nT apart along a line, one spike.
/// let mut pts: Vec<[f64; 2]> = (0..20).map(|i| [i as f64, 0.0]).collect();
/// pts.extend((0..20).map(|i| [1000.0 + i as f64, 0.0]));
/// pts.push([500.0, 300.0]);
/// let a = auto_eps(&pts, 10)?;
/// assert_eq!(a.rule, EpsRule::MedianMultiple(4.0));
/// assert_eq!(a.median, 5.0); // the 10th point (itself included) is 5 nT away
/// assert_eq!(a.eps, 20.0);
/// let c = Dbscan::new(a.eps, 10)?.fit(&pts)?;
/// assert_eq!(c.n_clusters, 2);
/// assert_eq!(c.labels[40], -1);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub fn auto_eps<const D: usize>(
    points: &[[f64; D]],
    min_samples: usize,
) -> Result<AutoEps, ClusterError> {
    auto_eps_with_rule(points, min_samples, EpsRule::default())
}

/// [`auto_eps`] with an explicit [`EpsRule`].
///
/// `EpsRule::MedianMultiple(f)` needs a finite `f > 0`
/// ([`ClusterError::InvalidEps`] carries `f` otherwise).
///
/// ```
/// use magfix_cluster::{auto_eps_with_rule, EpsRule};
/// let pts: Vec<[f64; 2]> = (0..50).map(|i| [(i * i) as f64, 0.0]).collect();
/// let a = auto_eps_with_rule(&pts, 4, EpsRule::Knee)?;
/// assert_eq!(a.eps, a.knee_value);
/// let m = auto_eps_with_rule(&pts, 4, EpsRule::MedianMultiple(2.0))?;
/// assert_eq!(m.eps, 2.0 * m.median);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub fn auto_eps_with_rule<const D: usize>(
    points: &[[f64; D]],
    min_samples: usize,
    rule: EpsRule,
) -> Result<AutoEps, ClusterError> {
    auto_eps_impl(points, min_samples, rule, 1)
}

/// [`auto_eps_with_rule`] with the k-distance curve taken over at most
/// `max_queries` points: every `⌈n / max_queries⌉`-th point (input order in
/// 2-D, k-d tree order otherwise; deterministic), each k-distance still exact
/// against all `n` points. Groups of at most `max_queries` points get exactly
/// [`auto_eps_with_rule`]'s result.
///
/// Why it is enough: the default rule needs the curve's median, whose
/// relative standard error from m draws is about 1.25·CV/√m (≈ 1.4 % for
/// m = 2048 and a k-distance coefficient of variation CV ≤ 0.5), small next to
/// the ×4 margin of the rule; the cost of the curve drops from O(n·k) to
/// O(m·k) queries. `AutoEps::curve` indices then count query points
/// (`0..n_queries`).
///
/// ```
/// use magfix_cluster::{auto_eps, auto_eps_sampled, EpsRule};
/// let pts: Vec<[f64; 2]> = (0..5000).map(|i| [(i % 100) as f64, (i / 100) as f64]).collect();
/// let full = auto_eps(&pts, 5)?;
/// let sampled = auto_eps_sampled(&pts, 5, EpsRule::default(), 512)?;
/// assert_eq!(sampled.n_queries, 500);
/// assert!((sampled.eps - full.eps).abs() <= 0.05 * full.eps);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub fn auto_eps_sampled<const D: usize>(
    points: &[[f64; D]],
    min_samples: usize,
    rule: EpsRule,
    max_queries: usize,
) -> Result<AutoEps, ClusterError> {
    let stride = points.len().div_ceil(max_queries.max(1)).max(1);
    auto_eps_impl(points, min_samples, rule, stride)
}

fn auto_eps_impl<const D: usize>(
    points: &[[f64; D]],
    min_samples: usize,
    rule: EpsRule,
    stride: usize,
) -> Result<AutoEps, ClusterError> {
    const {
        assert!(
            D >= 1 && D <= 3,
            "magfix-cluster supports 1 to 3 dimensions"
        )
    };
    if min_samples == 0 {
        return Err(ClusterError::InvalidMinSamples);
    }
    if let EpsRule::MedianMultiple(f) = rule {
        if !(f.is_finite() && f > 0.0) {
            return Err(ClusterError::InvalidEps {
                eps: f,
                min: EPS_MIN,
                max: EPS_MAX,
            });
        }
    }
    if points.len() < min_samples {
        return Err(ClusterError::KTooLarge {
            k: min_samples,
            n: points.len(),
        });
    }
    let curve = if stride > 1 && D == 2 {
        // Few queries against many points: an O(n) grid beats building a
        // k-d tree (same exact distances; the queries are every stride-th
        // point in input order).
        crate::check_len(points.len())?;
        crate::grid::bounding_box(points)?;
        let pts: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1 % D]]).collect();
        crate::kgrid::k_distances_strided_2d(&pts, min_samples, stride)
    } else {
        crate::k_distances_strided(points, min_samples, stride)?
    };
    let median = magfix_core::stats::median_sorted(&curve).unwrap_or(0.0);
    let cap = curve.partition_point(|&v| v <= KNEE_CAP_FACTOR * median);
    let cap = if median > 0.0 {
        cap.max(3).min(curve.len())
    } else {
        curve.len()
    };
    let knee_index = kneedle(&curve[..cap]);
    let knee_value = curve[knee_index];
    let (mut base, factor) = match rule {
        EpsRule::MedianMultiple(f) => (median, f),
        EpsRule::Knee => (knee_value, 1.0),
    };
    if base <= 0.0 {
        // Smallest positive k-distance, if any.
        base = curve[curve.partition_point(|&v| v <= 0.0).min(curve.len() - 1)];
    }
    let degenerate = base <= 0.0;
    let eps = if degenerate {
        EPS_MIN
    } else {
        (factor * base).clamp(EPS_MIN, EPS_MAX)
    };
    Ok(AutoEps {
        eps,
        k: min_samples,
        rule,
        base,
        degenerate,
        median,
        knee_index,
        knee_value,
        n_queries: curve.len(),
        curve: subsample(&curve, knee_index),
    })
}
