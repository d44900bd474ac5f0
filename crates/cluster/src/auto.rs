//! Parameter rules: [`default_min_samples`] and [`auto_eps`].

use crate::{ClusterError, EPS_MAX, EPS_MIN};

/// Maximum number of `(index, k-distance)` pairs kept in [`AutoEps::curve`].
pub const AUTO_EPS_CURVE_POINTS: usize = 512;

/// Which branch of the [`auto_eps`] rule produced the value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EpsRule {
    /// The knee of the k-distance curve.
    Knee,
    /// The robust multiple of the median k-distance.
    MedianMultiple,
    /// All k-distances are zero (every point has `k-1` exact duplicates):
    /// eps is [`EPS_MIN`], so only exact duplicates are neighbours.
    Degenerate,
}

/// Result of [`auto_eps`]: the chosen eps and what it was derived from.
#[derive(Debug, Clone, PartialEq)]
pub struct AutoEps {
    /// The chosen eps.
    pub eps: f64,
    /// The `k` of the k-distance curve (= the `min_samples` passed in).
    pub k: usize,
    /// Which rule produced `eps`.
    pub rule: EpsRule,
    /// Index of the knee in the full sorted k-distance curve (`0..n`).
    pub knee_index: usize,
    /// k-distance at the knee.
    pub knee_value: f64,
    /// Median k-distance.
    pub median: f64,
    /// Subsample of the sorted curve for plotting: `(index, k-distance)`,
    /// at most [`AUTO_EPS_CURVE_POINTS`] pairs, first and last point and the
    /// knee always included, indices increasing.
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
    if !(span > 0.0) {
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

/// Median of a sorted slice (non-empty).
pub(crate) fn median_sorted(s: &[f64]) -> f64 {
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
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

/// Data-driven eps (the rule is being finalised; see the crate README).
///
/// ```
/// use magfix_cluster::auto_eps;
/// let pts: Vec<[f64; 2]> = (0..100).map(|i| [i as f64, 0.0]).collect();
/// let a = auto_eps(&pts, 4)?;
/// assert!(a.eps > 0.0);
/// # Ok::<(), magfix_cluster::ClusterError>(())
/// ```
pub fn auto_eps<const D: usize>(
    points: &[[f64; D]],
    min_samples: usize,
) -> Result<AutoEps, ClusterError> {
    if min_samples == 0 {
        return Err(ClusterError::InvalidMinSamples);
    }
    if points.len() < min_samples || points.is_empty() {
        return Err(ClusterError::KTooLarge {
            k: min_samples,
            n: points.len(),
        });
    }
    let curve = crate::k_distances(points, min_samples)?;
    let knee_index = kneedle(&curve);
    let knee_value = curve[knee_index];
    let median = median_sorted(&curve);
    let (eps, rule) = if knee_value > 0.0 {
        (knee_value, EpsRule::Knee)
    } else {
        (EPS_MIN, EpsRule::Degenerate)
    };
    Ok(AutoEps {
        eps: eps.clamp(EPS_MIN, EPS_MAX),
        k: min_samples,
        rule,
        knee_index,
        knee_value,
        median,
        curve: subsample(&curve, knee_index),
    })
}
