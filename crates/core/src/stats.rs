//! Small statistics used to summarise rows: circular mean and spread of
//! angles, overflow-safe means, medians and quantiles, and the error
//! statistics (RMS, largest magnitude, mean) of a set of residuals.
//!
//! Conventions, stated once:
//!
//! - Angles are in degrees; a circular mean is in [0, 360) (see
//!   [`crate::wrap_deg`]), a wrapped difference in [−180, 180)
//!   ([`wrap180_deg`]).
//! - The **median of an even number of values is the mean of the two middle
//!   values** ([`median`]); of an odd number, the middle value.
//! - A quantile ([`quantile_sorted`]) is the element at index
//!   round((n − 1)·q) of the sorted values (no interpolation).
//! - Values are ordered with [`f64::total_cmp`].
//! - Nothing here overflows on finite input: means are running means,
//!   the RMS is accumulated with a running scale (as LAPACK's `dnrm2`).
//!
//! ```
//! use magfix_core::stats::{circular_mean_deg, median};
//! // The mean direction of 350° and 10° is north, not 180°.
//! let m = circular_mean_deg([350.0, 10.0]).unwrap();
//! assert!(m < 1e-9 || m > 360.0 - 1e-9);
//! assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
//! ```

/// Mean resultant length below which a set of angles has no mean direction
/// (e.g. 0° and 180°): the direction of a resultant this short is rounding
/// noise.
///
/// ```
/// use magfix_core::stats::{CircularMean, MIN_RESULTANT_LENGTH};
/// let mut m = CircularMean::default();
/// m.add(0.0);
/// m.add(180.0);
/// assert!(m.resultant_length().unwrap() < MIN_RESULTANT_LENGTH);
/// assert_eq!(m.mean_deg(), None);
/// ```
pub const MIN_RESULTANT_LENGTH: f64 = 1e-9;

/// `x` wrapped to [−180, 180) degrees (the signed difference of two angles
/// is `wrap180_deg(a − b)`).
///
/// ```
/// use magfix_core::stats::wrap180_deg;
/// assert_eq!(wrap180_deg(190.0), -170.0);
/// assert_eq!(wrap180_deg(180.0), -180.0);
/// assert_eq!(wrap180_deg(-180.0), -180.0);
/// assert_eq!(wrap180_deg(359.0), -1.0);
/// ```
#[inline]
pub fn wrap180_deg(x: f64) -> f64 {
    let w = (x + 180.0).rem_euclid(360.0) - 180.0;
    // rem_euclid can return 360 for a tiny negative argument.
    if w >= 180.0 { w - 360.0 } else { w }
}

/// Accumulator of the circular mean of angles in degrees: the direction of
/// the sum of the unit vectors (cos θ, sin θ).
///
/// ```
/// use magfix_core::stats::CircularMean;
/// let mut m = CircularMean::default();
/// for a in [80.0, 90.0, 100.0] {
///     m.add(a);
/// }
/// assert!((m.mean_deg().unwrap() - 90.0).abs() < 1e-12);
/// assert_eq!(m.len(), 3);
/// // R = (1 + 2 cos 10°) / 3
/// let r = (1.0 + 2.0 * 10f64.to_radians().cos()) / 3.0;
/// assert!((m.resultant_length().unwrap() - r).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CircularMean {
    sin: f64,
    cos: f64,
    n: usize,
}

impl CircularMean {
    /// Adds one angle (degrees). A non-finite angle is ignored.
    ///
    /// ```
    /// let mut m = magfix_core::stats::CircularMean::default();
    /// m.add(f64::NAN);
    /// assert!(m.is_empty());
    /// ```
    #[inline]
    pub fn add(&mut self, deg: f64) {
        if !deg.is_finite() {
            return;
        }
        let (s, c) = deg.to_radians().sin_cos();
        self.sin += s;
        self.cos += c;
        self.n += 1;
    }

    /// Number of angles added.
    ///
    /// ```
    /// let mut m = magfix_core::stats::CircularMean::default();
    /// m.add(1.0);
    /// assert_eq!(m.len(), 1);
    /// ```
    pub fn len(&self) -> usize {
        self.n
    }

    /// No angle added.
    ///
    /// ```
    /// assert!(magfix_core::stats::CircularMean::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Mean resultant length R ∈ [0, 1] (1: all angles equal), `None` when
    /// empty.
    ///
    /// ```
    /// let mut m = magfix_core::stats::CircularMean::default();
    /// assert_eq!(m.resultant_length(), None);
    /// m.add(0.0);
    /// m.add(90.0);
    /// assert!((m.resultant_length().unwrap() - 0.5f64.sqrt()).abs() < 1e-15);
    /// ```
    pub fn resultant_length(&self) -> Option<f64> {
        (self.n > 0).then(|| (self.sin.hypot(self.cos) / self.n as f64).min(1.0))
    }

    /// Mean direction in [0, 360) degrees; `None` when empty or when the
    /// angles have no direction (R < [`MIN_RESULTANT_LENGTH`]).
    ///
    /// ```
    /// let mut m = magfix_core::stats::CircularMean::default();
    /// m.add(-30.0);
    /// m.add(-10.0);
    /// assert!((m.mean_deg().unwrap() - 340.0).abs() < 1e-12);
    /// ```
    pub fn mean_deg(&self) -> Option<f64> {
        let r = self.resultant_length()?;
        (r >= MIN_RESULTANT_LENGTH).then(|| crate::wrap_deg(self.sin.atan2(self.cos).to_degrees()))
    }

    /// Circular standard deviation √(−2 ln R), degrees; `None` when empty.
    /// It is 0 for equal angles; for a wrapped normal distribution of
    /// standard deviation σ, R = e^(−σ²/2), so it is σ; it grows without
    /// bound as R → 0.
    ///
    /// ```
    /// let mut m = magfix_core::stats::CircularMean::default();
    /// m.add(10.0);
    /// m.add(10.0);
    /// assert_eq!(m.std_deg(), Some(0.0));
    /// ```
    pub fn std_deg(&self) -> Option<f64> {
        let r = self.resultant_length()?;
        Some((-2.0 * r.ln()).max(0.0).sqrt().to_degrees())
    }
}

/// Circular mean of angles in degrees, in [0, 360); `None` when there are
/// none or they have no mean direction (see [`CircularMean::mean_deg`]).
///
/// ```
/// use magfix_core::stats::circular_mean_deg;
/// assert!((circular_mean_deg([170.0, -170.0]).unwrap() - 180.0).abs() < 1e-12);
/// assert_eq!(circular_mean_deg([0.0, 180.0]), None);
/// assert_eq!(circular_mean_deg([]), None);
/// ```
pub fn circular_mean_deg(angles: impl IntoIterator<Item = f64>) -> Option<f64> {
    let mut m = CircularMean::default();
    angles.into_iter().for_each(|a| m.add(a));
    m.mean_deg()
}

/// Circular standard deviation of angles in degrees, √(−2 ln R); `None`
/// when there are none.
///
/// ```
/// use magfix_core::stats::circular_std_deg;
/// // Two angles 2δ apart: R = cos δ.
/// let d = 20f64;
/// let want = (-2.0 * d.to_radians().cos().ln()).sqrt().to_degrees();
/// assert!((circular_std_deg([-d, d]).unwrap() - want).abs() < 1e-12);
/// ```
pub fn circular_std_deg(angles: impl IntoIterator<Item = f64>) -> Option<f64> {
    let mut m = CircularMean::default();
    angles.into_iter().for_each(|a| m.add(a));
    m.std_deg()
}

/// Running arithmetic mean that cannot overflow on finite values
/// (`m ← m + x/k − m/k`). Non-finite values are ignored.
///
/// ```
/// use magfix_core::stats::Mean;
/// let mut m = Mean::default();
/// m.add(-1.7e308);
/// m.add(1.7e308);
/// m.add(3.0);
/// assert_eq!(m.mean(), Some(1.0));
/// assert_eq!(Mean::default().mean(), None);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Mean {
    mean: f64,
    n: usize,
}

impl Mean {
    /// Adds a value (ignored when not finite).
    ///
    /// ```
    /// let mut m = magfix_core::stats::Mean::default();
    /// m.add(f64::INFINITY);
    /// assert_eq!(m.len(), 0);
    /// ```
    #[inline]
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() {
            return;
        }
        self.n += 1;
        let k = self.n as f64;
        self.mean += x / k - self.mean / k;
    }

    /// Number of values added.
    ///
    /// ```
    /// let mut m = magfix_core::stats::Mean::default();
    /// m.add(2.0);
    /// assert_eq!(m.len(), 1);
    /// ```
    pub fn len(&self) -> usize {
        self.n
    }

    /// No value added.
    ///
    /// ```
    /// assert!(magfix_core::stats::Mean::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The mean, `None` when empty.
    ///
    /// ```
    /// let mut m = magfix_core::stats::Mean::default();
    /// [1.0, 2.0, 6.0].into_iter().for_each(|x| m.add(x));
    /// assert_eq!(m.mean(), Some(3.0));
    /// ```
    pub fn mean(&self) -> Option<f64> {
        (self.n > 0).then_some(self.mean)
    }
}

/// Median of `values` (reordered in place): the middle value of an odd
/// count, **the mean of the two middle values of an even count**; `None`
/// when empty. Ordered with [`f64::total_cmp`] (a NaN sorts after +∞, or
/// before −∞ when negative). The even-length mean is computed as
/// a/2 + b/2, so it does not overflow.
///
/// ```
/// use magfix_core::stats::median;
/// assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
/// assert_eq!(median(&mut [3.0, 1.0, 2.0, 10.0]), Some(2.5));
/// assert_eq!(median(&mut [f64::MAX, f64::MAX]), Some(f64::MAX));
/// assert_eq!(median(&mut []), None);
/// ```
pub fn median(values: &mut [f64]) -> Option<f64> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mid = n / 2;
    let (below, &mut upper, _) = values.select_nth_unstable_by(mid, f64::total_cmp);
    if n % 2 == 1 {
        return Some(upper);
    }
    let lower = below
        .iter()
        .copied()
        .max_by(f64::total_cmp)
        .unwrap_or(upper);
    Some(lower / 2.0 + upper / 2.0)
}

/// Quantile `q` ∈ [0, 1] of **sorted** values: the element at index
/// round((n − 1)·q), no interpolation (`q` is clamped to [0, 1]); `None`
/// when empty.
///
/// ```
/// use magfix_core::stats::quantile_sorted;
/// let v: Vec<f64> = (0..=100).map(f64::from).collect();
/// assert_eq!(quantile_sorted(&v, 0.05), Some(5.0));
/// assert_eq!(quantile_sorted(&v, 0.95), Some(95.0));
/// assert_eq!(quantile_sorted(&[1.0, 2.0], 0.5), Some(2.0)); // index round(0.5) = 1
/// assert_eq!(quantile_sorted(&[], 0.5), None);
/// ```
pub fn quantile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let q = if q.is_nan() { 0.5 } else { q.clamp(0.0, 1.0) };
    let i = ((n - 1) as f64 * q).round() as usize;
    sorted.get(i.min(n - 1)).copied()
}

/// How many of `n` equal sectors of the circle hold at least one of the
/// angles (degrees, any range; sector k is [k·360/n, (k+1)·360/n)).
/// Non-finite angles are ignored; `n = 0` gives 0.
///
/// ```
/// use magfix_core::stats::occupied_sectors;
/// // 12 sectors of 30°: 5° and 29.9° share one, −1° is in the last.
/// assert_eq!(occupied_sectors([5.0, 29.9, 30.0, -1.0, f64::NAN], 12), 3);
/// assert_eq!(occupied_sectors((0..36).map(|k| 10.0 * k as f64), 12), 12);
/// assert_eq!(occupied_sectors([1.0], 0), 0);
/// ```
pub fn occupied_sectors(angles: impl IntoIterator<Item = f64>, n: usize) -> usize {
    if n == 0 {
        return 0;
    }
    let mut seen = vec![false; n];
    let width = 360.0 / n as f64;
    for a in angles.into_iter().filter(|a| a.is_finite()) {
        let k = ((crate::wrap_deg(a) / width) as usize).min(n - 1);
        seen[k] = true;
    }
    seen.iter().filter(|&&s| s).count()
}

/// Statistics of a set of residuals (errors): RMS, largest magnitude, mean
/// and count.
///
/// ```
/// use magfix_core::stats::{ErrorStats, Residuals};
/// let mut r = Residuals::default();
/// for e in [3.0, -4.0] {
///     r.add(e);
/// }
/// let s: ErrorStats = r.finish().unwrap();
/// assert!((s.rms - 12.5f64.sqrt()).abs() < 1e-15);
/// assert_eq!((s.max_abs, s.mean, s.n), (4.0, -0.5, 2));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    /// √(mean of e²).
    pub rms: f64,
    /// max |e|.
    pub max_abs: f64,
    /// Mean of e (the bias).
    pub mean: f64,
    /// Number of residuals.
    pub n: usize,
}

/// Accumulator of [`ErrorStats`]; finite residuals only (others are
/// ignored). The sum of squares is kept as scale²·ssq with the largest
/// magnitude as the scale, so it does not overflow.
///
/// ```
/// use magfix_core::stats::Residuals;
/// let mut r = Residuals::default();
/// r.add(1e300);
/// r.add(-1e300);
/// let s = r.finish().unwrap();
/// assert!((s.rms - 1e300).abs() <= 1e285);
/// assert_eq!(s.mean, 0.0);
/// assert_eq!(Residuals::default().finish(), None);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Residuals {
    scale: f64,
    ssq: f64,
    mean: Mean,
}

impl Residuals {
    /// Adds one residual (ignored when not finite).
    ///
    /// ```
    /// let mut r = magfix_core::stats::Residuals::default();
    /// r.add(f64::NAN);
    /// assert_eq!(r.finish(), None);
    /// ```
    pub fn add(&mut self, e: f64) {
        if !e.is_finite() {
            return;
        }
        self.mean.add(e);
        let a = e.abs();
        if a > self.scale {
            self.ssq = 1.0 + self.ssq * (self.scale / a) * (self.scale / a);
            self.scale = a;
        } else if a > 0.0 {
            self.ssq += (a / self.scale) * (a / self.scale);
        }
    }

    /// The statistics, `None` without residuals.
    ///
    /// ```
    /// let mut r = magfix_core::stats::Residuals::default();
    /// r.add(0.0);
    /// assert_eq!(r.finish().map(|s| (s.rms, s.max_abs, s.n)), Some((0.0, 0.0, 1)));
    /// ```
    pub fn finish(&self) -> Option<ErrorStats> {
        let n = self.mean.len();
        let mean = self.mean.mean()?;
        Some(ErrorStats {
            rms: self.scale * (self.ssq / n as f64).sqrt(),
            max_abs: self.scale,
            mean,
            n,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_mean_of_symmetric_sets_is_the_centre() {
        // k angles evenly spread ±w about c: the mean is c exactly (closed
        // form), for centres all around the circle and across north.
        for c in [0.0, 1.0, 45.0, 179.0, 180.0, 270.0, 359.5] {
            for w in [1.0, 30.0, 80.0] {
                let angles: Vec<f64> = (-4..=4).map(|k| c + w * f64::from(k) / 4.0).collect();
                let m = circular_mean_deg(angles.iter().copied()).unwrap();
                assert!(wrap180_deg(m - c).abs() < 1e-9, "c {c} w {w}: {m}");
                assert!((0.0..360.0).contains(&m));
            }
        }
    }

    #[test]
    fn resultant_length_and_std_match_closed_forms() {
        // Angles c ± d (pairs): R = cos d, std = √(−2 ln cos d).
        for d in [0.5f64, 5.0, 30.0, 60.0, 89.0] {
            let mut m = CircularMean::default();
            for c in [10.0, 200.0] {
                m = CircularMean::default();
                m.add(c - d);
                m.add(c + d);
                let r = d.to_radians().cos();
                assert!((m.resultant_length().unwrap() - r).abs() < 1e-14, "{d}");
                let s = (-2.0 * r.ln()).sqrt().to_degrees();
                assert!((m.std_deg().unwrap() - s).abs() < 1e-9 * s.max(1.0), "{d}");
            }
            assert_eq!(m.len(), 2);
        }
        // Four angles at 90° steps: no direction.
        assert_eq!(circular_mean_deg([0.0, 90.0, 180.0, 270.0]), None);
        // Small spread: the circular std tends to the linear std.
        let a = [-0.1, 0.1];
        let lin = 0.1;
        assert!((circular_std_deg(a).unwrap() - lin).abs() < 1e-6);
    }

    #[test]
    fn median_even_and_odd() {
        assert_eq!(median(&mut [5.0]), Some(5.0));
        assert_eq!(median(&mut [5.0, 1.0]), Some(3.0));
        let mut v: Vec<f64> = (1..=10).rev().map(f64::from).collect();
        assert_eq!(median(&mut v), Some(5.5));
        let mut v: Vec<f64> = (1..=11).rev().map(f64::from).collect();
        assert_eq!(median(&mut v), Some(6.0));
        assert_eq!(median(&mut [-f64::MAX, -f64::MAX]), Some(-f64::MAX));
    }

    #[test]
    fn residual_stats_closed_form() {
        // e = 1..=n: mean (n+1)/2, mean square (n+1)(2n+1)/6.
        let n = 1000usize;
        let mut r = Residuals::default();
        for k in 1..=n {
            r.add(k as f64);
        }
        let s = r.finish().unwrap();
        let nf = n as f64;
        assert!((s.mean - (nf + 1.0) / 2.0).abs() < 1e-9);
        let rms = ((nf + 1.0) * (2.0 * nf + 1.0) / 6.0).sqrt();
        assert!((s.rms - rms).abs() < 1e-9 * rms);
        assert_eq!((s.max_abs, s.n), (nf, n));
    }

    #[test]
    fn mean_is_exact_on_small_integers_and_finite_at_the_limits() {
        let mut m = Mean::default();
        for x in [f64::MAX, f64::MAX, f64::MAX] {
            m.add(x);
        }
        assert!(m.mean().unwrap().is_finite());
        assert!((m.mean().unwrap() / f64::MAX - 1.0).abs() < 1e-15);
    }
}
