//! Typed errors of `magfix-cluster`.

use thiserror::Error;

/// Everything that can go wrong in this crate. No function here panics on
/// input-derived data; each rejected input maps to one of these variants.
///
/// ```
/// use magfix_cluster::{ClusterError, Dbscan};
/// assert_eq!(Dbscan::new(5.0, 0), Err(ClusterError::InvalidMinSamples));
/// let d = Dbscan::new(5.0, 2)?;
/// let err = d.fit(&[[0.0, 0.0], [1.0, f64::NAN]]).unwrap_err();
/// assert!(matches!(err, ClusterError::NonFinite { index: 1, axis: 1, .. }));
/// assert!(err.to_string().contains("point 1"));
/// # Ok::<(), ClusterError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ClusterError {
    /// `eps` is not finite, not positive, or outside the supported range
    /// [`crate::EPS_MIN`, `crate::EPS_MAX`] (outside it `eps²` under- or
    /// overflows and the squared-distance test stops meaning `distance <= eps`).
    #[error("eps must be finite and in [{min:e}, {max:e}], got {eps:e}")]
    InvalidEps {
        /// The rejected value.
        eps: f64,
        /// Smallest accepted eps.
        min: f64,
        /// Largest accepted eps.
        max: f64,
    },
    /// `min_samples` was 0 (sklearn's `min_samples` counts the point itself,
    /// so 1 is the smallest meaningful value).
    #[error("min_samples must be at least 1, got 0")]
    InvalidMinSamples,
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate on axis {axis}: {value}")]
    NonFinite {
        /// Index of the offending point in the input slice.
        index: usize,
        /// Axis (0 = first coordinate) of the offending value.
        axis: usize,
        /// The offending value.
        value: f64,
    },
    /// `k` was 0 in a k-nearest-neighbour request (k counts the point itself).
    #[error("k must be at least 1, got 0")]
    InvalidK,
    /// `k` (or `min_samples` in [`crate::auto_eps`]) is larger than the number of points.
    #[error("k = {k} exceeds the number of points ({n})")]
    KTooLarge {
        /// Requested neighbour count.
        k: usize,
        /// Number of points given.
        n: usize,
    },
    /// More points than the 32-bit internal indices and `i32` labels can address.
    #[error("too many points: {n} (at most {max})")]
    TooManyPoints {
        /// Number of points given.
        n: usize,
        /// Largest supported count.
        max: usize,
    },
}
