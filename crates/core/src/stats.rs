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
//!   values**, computed as a/2 + b/2 ([`median`], [`median_sorted`],
//!   [`MedianScratch`]); of an odd number, the middle value. Where a caller
//!   needs an actual value of the set instead (a unit detected from it, a
//!   count), it asks for the **upper median**, the value of rank ⌊n/2⌋ — the
//!   upper of the two middle values of an even count ([`upper_median`],
//!   [`upper_median_by`]); the name says which rule is used.
//! - A quantile ([`quantile_sorted`]) is the element at index
//!   round((n − 1)·q) of the sorted values (no interpolation).
//! - Values are ordered with [`f64::total_cmp`].
//! - Nothing here overflows on finite input: means are running means,
//!   the RMS is accumulated with a running scale (as LAPACK's `dnrm2`).
//! - Tail probabilities: the χ survival function [`chi_survival`] (with
//!   `libm`'s `erfc`, the C library's algorithm: below 1 ulp), its
//!   inverse [`chi_threshold`], and the χ² survival function
//!   [`chi2_survival`] (of χ² statistics: agreement tests).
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

/// Median of **sorted** values (ascending in [`f64::total_cmp`] order): the
/// middle value, or the mean of the two middle values (a/2 + b/2) of an
/// even count, as [`median`]; `None` when empty.
///
/// ```
/// use magfix_core::stats::median_sorted;
/// assert_eq!(median_sorted(&[1.0, 2.0, 4.0]), Some(2.0));
/// assert_eq!(median_sorted(&[1.0, 2.0, 4.0, 8.0]), Some(3.0));
/// assert_eq!(median_sorted(&[]), None);
/// ```
pub fn median_sorted(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let upper = sorted[n / 2];
    if n % 2 == 1 {
        return Some(upper);
    }
    Some(sorted[n / 2 - 1] / 2.0 + upper / 2.0)
}

/// Upper median of `values` (reordered in place): the value of rank ⌊n/2⌋
/// in [`f64::total_cmp`] order — the middle value of an odd count, **the
/// upper of the two middle values of an even count** (always a value of the
/// set); `None` when empty.
///
/// ```
/// use magfix_core::stats::upper_median;
/// assert_eq!(upper_median(&mut [3.0, 1.0, 2.0]), Some(2.0));
/// assert_eq!(upper_median(&mut [3.0, 1.0, 2.0, 10.0]), Some(3.0));
/// assert_eq!(upper_median(&mut []), None);
/// ```
pub fn upper_median(values: &mut [f64]) -> Option<f64> {
    upper_median_by(values, f64::total_cmp)
}

/// [`upper_median`] of values of any type under the order `cmp` (e.g. counts
/// with `Ord::cmp`).
///
/// ```
/// use magfix_core::stats::upper_median_by;
/// assert_eq!(upper_median_by(&mut [10usize, 10, 9, 11], Ord::cmp), Some(10));
/// assert_eq!(upper_median_by(&mut [1usize, 2], Ord::cmp), Some(2));
/// assert_eq!(upper_median_by(&mut [] as &mut [usize], Ord::cmp), None);
/// ```
pub fn upper_median_by<T: Copy>(
    values: &mut [T],
    cmp: impl FnMut(&T, &T) -> std::cmp::Ordering,
) -> Option<T> {
    if values.is_empty() {
        return None;
    }
    let mid = values.len() / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, cmp);
    Some(*m)
}

/// Below this length [`MedianScratch::median`] is [`median`].
const BRACKET_MIN: usize = 2048;
/// Sample size of the bracket in [`bracket_median`].
const BRACKET_SAMPLE: usize = 256;
/// Half-width of the bracket, in sample ranks: the median's rank in a
/// sample of 256 has a standard deviation of √256 / 2 = 8, so ±24 (3σ)
/// misses it in ~0.3 % of calls (then the full selection runs), while
/// the bracket holds ~48/256 ≈ 19 % of the values.
const BRACKET_HALF: usize = 24;

/// Reusable scratch for the [`median`] of long slices, which it computes
/// faster (the same bits) by Floyd–Rivest bracketing: a sorted strided
/// sample brackets the middle rank(s), one pass counts the values below the
/// bracket and gathers those inside it, and only those are selected among.
///
/// ```
/// use magfix_core::stats::{median, MedianScratch};
/// let mut scratch = MedianScratch::default();
/// let v: Vec<f64> = (0..5000).map(|i| ((i * 7919) % 5000) as f64).collect();
/// let (mut a, mut b) = (v.clone(), v.clone());
/// assert_eq!(scratch.median(&mut a), median(&mut b));
/// assert_eq!(scratch.median(&mut a), Some(2499.5));
/// assert_eq!(scratch.median(&mut []), None);
/// ```
#[derive(Debug, Clone, Default)]
pub struct MedianScratch {
    bucket: Vec<f64>,
}

impl MedianScratch {
    /// [`median`] of `values` (reordered in place when the bracket does
    /// not apply): the same bits, faster from 2048 values on.
    ///
    /// ```
    /// let mut s = magfix_core::stats::MedianScratch::default();
    /// assert_eq!(s.median(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
    /// ```
    pub fn median(&mut self, values: &mut [f64]) -> Option<f64> {
        if values.len() < BRACKET_MIN {
            return median(values);
        }
        match bracket_median(values, &mut self.bucket) {
            Some(m) => Some(m),
            None => median(values),
        }
    }
}

/// [`median`] of `v` (left unchanged; `bucket` is scratch) by bracketing;
/// `None` (use the full selection) when the bracket misses, or a value is
/// NaN. The order statistics are the same values whatever finds them.
///
/// Without NaN, `<` on f64 is the total order of `f64::total_cmp` with
/// `−0 = +0`, so `{x < lo}` and `{x ≤ hi}` are both down-sets of the
/// total order: the bucket `{lo ≤ x ≤ hi}` is a run of consecutive ranks,
/// starting at the count below it, and selecting in it by `total_cmp`
/// gives the exact order statistic.
///
/// Even length: the lower middle value is the largest of the bucket's part
/// below the upper one by `f64::max`, where [`median`] takes the largest by
/// `total_cmp`; without NaN both are the largest of values all ≤ it in the
/// total order, so equal up to the sign of zero, which `a/2 + b/2` does not
/// see (`hi = +0`: `±0 + 0 = +0`; `hi = −0`: `lo` cannot be `+0`; otherwise
/// `hi ≠ 0` and a zero `lo` adds nothing).
fn bracket_median(v: &[f64], bucket: &mut Vec<f64>) -> Option<f64> {
    let n = v.len();
    if n < BRACKET_SAMPLE {
        return None;
    }
    let mut sample = [0.0f64; BRACKET_SAMPLE];
    for (j, x) in sample.iter_mut().enumerate() {
        *x = v.get(j * n / BRACKET_SAMPLE).copied()?;
    }
    sample.sort_unstable_by(f64::total_cmp);
    let k = n / 2;
    let k_lo = if n % 2 == 1 { k } else { k - 1 };
    let r = k * BRACKET_SAMPLE / n;
    let lo = sample[r.saturating_sub(BRACKET_HALF)];
    let hi = sample[(r + BRACKET_HALF).min(BRACKET_SAMPLE - 1)];
    // Branch-free gather: every value is written at `m`, kept by `m += 1`.
    // Only `bucket[..m]` is read afterwards: stale values beyond are
    // harmless, so it is only grown, never cleared.
    if bucket.len() < n {
        bucket.resize(n, 0.0);
    }
    let (mut below, mut m, mut nan) = (0usize, 0usize, false);
    for (&x, i) in v.iter().zip(0..n) {
        nan |= x.is_nan();
        below += usize::from(x < lo);
        // `m ≤ i < n`.
        bucket[m.min(i)] = x;
        m += usize::from(x >= lo && x <= hi);
    }
    if nan || !(below <= k_lo && k < below + m) {
        return None;
    }
    let b = &mut bucket[..m];
    let (low, &mut h, _) = b.select_nth_unstable_by(k - below, f64::total_cmp);
    if n % 2 == 1 {
        return Some(h);
    }
    // `k − 1 ≥ below`: the lower neighbour is in the bucket, the largest of
    // `low` (non-empty).
    let l = low.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(l / 2.0 + h / 2.0)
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

/// Survival function of the χ distribution with `dof` degrees of freedom:
/// `P(χ > k) = Q(dof/2, k²/2)` (regularised upper incomplete gamma, summed
/// in closed form for integer `dof`). `dof = 0` is treated as 1. NaN for a
/// NaN `k`: no statistic, no probability (never 1, "agrees"); 0 for an
/// infinite `k`.
///
/// ```
/// use magfix_core::stats::chi_survival;
/// assert!((chi_survival(4.0, 2) - (-8.0f64).exp()).abs() < 1e-15);
/// assert!((chi_survival(1.959964, 1) - 0.05).abs() < 1e-6);
/// assert!(chi_survival(f64::NAN, 2).is_nan());
/// ```
pub fn chi_survival(k: f64, dof: u32) -> f64 {
    if k.is_nan() {
        return f64::NAN;
    }
    if !(k > 0.0) {
        return 1.0;
    }
    if k == f64::INFINITY {
        return 0.0;
    }
    let dof = dof.max(1);
    let y = 0.5 * k * k;
    let e = (-y).exp();
    if e < f64::MIN_POSITIVE {
        // e^{-y} underflows (y > 708): the sums below would multiply a
        // subnormal or zero by a sum that may overflow (0 · ∞ = NaN). Each
        // term in logarithms instead, `exp(ln term − y)`.
        return chi_survival_log(y, dof);
    }
    if dof % 2 == 0 {
        // Q(m, y) = e^{-y} Σ_{j<m} y^j / j!
        let (mut term, mut sum) = (1.0, 0.0);
        for j in 0..dof / 2 {
            if j > 0 {
                term *= y / j as f64;
            }
            sum += term;
        }
        e * sum
    } else {
        // Q(m + ½, y) = erfc(√y) + e^{-y} Σ_{j=1..m} y^{j−½} / Γ(j + ½)
        let mut sum = libm::erfc(y.sqrt());
        let mut term = y.sqrt() / (std::f64::consts::PI.sqrt() * 0.5); // y^{1/2}/Γ(3/2)
        for j in 1..=dof / 2 {
            if j > 1 {
                term *= y / (j as f64 - 0.5);
            }
            sum += e * term;
        }
        sum
    }
}

/// [`chi_survival`]'s sums with each term `y^j / j!` (even `dof`) or
/// `y^{j−½} / Γ(j + ½)` (odd) times `e^{−y}` formed as one exponential of
/// its logarithm: finite for any `y`, for `y` too large for `e^{−y}`.
fn chi_survival_log(y: f64, dof: u32) -> f64 {
    let ly = y.ln();
    if dof % 2 == 0 {
        (0..dof / 2)
            .map(|j| {
                let j = f64::from(j);
                (j * ly - libm::lgamma(j + 1.0) - y).exp()
            })
            .sum()
    } else {
        libm::erfc(y.sqrt())
            + (1..=dof / 2)
                .map(|j| {
                    let j = f64::from(j);
                    ((j - 0.5) * ly - libm::lgamma(j + 0.5) - y).exp()
                })
                .sum::<f64>()
    }
}

/// Survival function of the χ² distribution with `dof` degrees of freedom,
/// `P(χ²(dof) > x)`: [`chi_survival`] of `√x` (χ² is the square of χ). 1
/// for `dof = 0` (no degrees of freedom: nothing tested) and for `x ≤ 0`;
/// NaN for a NaN `x` (a statistic that could not be computed tests nothing:
/// callers say so rather than compare the NaN with a threshold).
///
/// ```
/// use magfix_core::stats::chi2_survival;
/// // The 5 % point of χ²(2) is 2 ln 20; of χ²(6), 12.5916 (tabulated).
/// assert!((chi2_survival(2.0 * 20f64.ln(), 2) - 0.05).abs() < 1e-12);
/// assert!((chi2_survival(12.591_587, 6) - 0.05).abs() < 1e-7);
/// assert_eq!(chi2_survival(5.0, 0), 1.0);
/// assert!(chi2_survival(f64::NAN, 6).is_nan());
/// // Far in the tail at many dof: 0, not 0 · ∞.
/// assert_eq!(chi2_survival(6.0e6, 150), 0.0);
/// ```
pub fn chi2_survival(x: f64, dof: usize) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if dof == 0 {
        return 1.0;
    }
    let dof = u32::try_from(dof).unwrap_or(u32::MAX);
    chi_survival(x.max(0.0).sqrt(), dof)
}

/// The `k` with `P(χ_dof > k) = alpha` (bisection on [`chi_survival`]);
/// `alpha` is clamped to [1e-300, 1].
///
/// ```
/// use magfix_core::stats::chi_threshold;
/// assert!((chi_threshold(0.05, 1) - 1.959964).abs() < 1e-5);
/// assert!((chi_threshold((-8.0f64).exp(), 2) - 4.0).abs() < 1e-9);
/// ```
pub fn chi_threshold(alpha: f64, dof: u32) -> f64 {
    let a = if alpha.is_nan() {
        1.0
    } else {
        alpha.clamp(1e-300, 1.0)
    };
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chi_survival(mid, dof) > a {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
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

    /// Deterministic xorshift values, uniform on [−1, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    #[test]
    fn bracketed_median_is_the_selected_median_bit_for_bit() {
        let mut u = uniform(0x9e37_79b9_7f4a_7c15);
        let mut cases: Vec<Vec<f64>> = Vec::new();
        for n in [BRACKET_MIN, BRACKET_MIN + 1, 10_080, 10_081] {
            cases.push((0..n).map(|_| 20.0 * u()).collect()); // residual-like
            cases.push((0..n).map(|_| u().abs()).collect()); // MAD-like, ≥ 0
            cases.push((0..n).map(|i| i as f64).collect()); // sorted
            cases.push((0..n).map(|i| -(i as f64)).collect()); // reversed
            cases.push((0..n).map(|_| (4.0 * u()).round()).collect()); // ties
            // Signed zeros around the middle, and a heavy tail.
            cases.push(
                (0..n)
                    .map(|i| if i % 3 == 0 { 0.0 } else { -0.0 })
                    .collect(),
            );
            cases.push((0..n).map(|_| u().powi(9) * 1e6).collect());
        }
        for (c, v) in cases.iter().enumerate() {
            let mut a = v.clone();
            let mut b = v.clone();
            let mut scratch = MedianScratch::default();
            let (ma, mb) = (scratch.median(&mut a).unwrap(), median(&mut b).unwrap());
            // The same order statistics: the same bits.
            assert_eq!(ma.to_bits(), mb.to_bits(), "case {c}: {ma} vs {mb}");
        }
    }

    #[test]
    fn bracketed_median_declines_nan_and_misses() {
        let mut u = uniform(7);
        let mut v: Vec<f64> = (0..4000).map(|_| u()).collect();
        let mut bucket = Vec::new();
        let mut scratch = MedianScratch::default();
        assert!(bracket_median(&v, &mut bucket).is_some());
        v[1234] = f64::NAN;
        assert_eq!(bracket_median(&v, &mut bucket), None);
        // `median` then falls back to the full selection.
        let (mut a, mut b) = (v.clone(), v.clone());
        let m = scratch.median(&mut a).unwrap();
        assert_eq!(m.to_bits(), median(&mut b).unwrap().to_bits());
        // A strided sample that sees only the low half (every sampled index
        // is even, the evens are small): the bracket misses the median.
        let n = 4096;
        let w: Vec<f64> = (0..n)
            .map(|i| {
                if i % 2 == 0 {
                    -1.0 - i as f64
                } else {
                    1.0 + i as f64
                }
            })
            .collect();
        assert_eq!(bracket_median(&w, &mut bucket), None);
        let (mut a, mut b) = (w.clone(), w.clone());
        assert_eq!(
            scratch.median(&mut a).unwrap().to_bits(),
            median(&mut b).unwrap().to_bits()
        );
    }

    #[test]
    fn the_median_rules_agree_with_sorting() {
        // median, median_sorted and MedianScratch: the mean of the two
        // middle values of the sorted set (a/2 + b/2); upper_median: the
        // upper of them.
        let mut u = uniform(3);
        for n in [1usize, 2, 3, 4, 5, 10, 11, 2047, 2048, 2049, 5000] {
            let v: Vec<f64> = (0..n).map(|_| (50.0 * u()).round()).collect();
            let mut sorted = v.clone();
            sorted.sort_by(f64::total_cmp);
            let want = if n % 2 == 1 {
                sorted[n / 2]
            } else {
                0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
            };
            assert_eq!(median(&mut v.clone()), Some(want), "{n}");
            assert_eq!(median_sorted(&sorted), Some(want), "{n}");
            assert_eq!(
                MedianScratch::default().median(&mut v.clone()),
                Some(want),
                "{n}"
            );
            assert_eq!(upper_median(&mut v.clone()), Some(sorted[n / 2]), "{n}");
        }
        assert_eq!(upper_median_by(&mut [3usize, 1, 2, 4], Ord::cmp), Some(3));
    }

    /// Wilson–Hilferty: `(x/k)^{1/3}` is normal with mean `1 − 2/(9k)`
    /// and variance `2/(9k)`; its error is O(1/k), below 1e-4 at k ≥ 1000.
    fn wilson_hilferty(x: f64, k: f64) -> f64 {
        let v = 2.0 / (9.0 * k);
        let z = ((x / k).cbrt() - (1.0 - v)) / v.sqrt();
        0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
    }

    #[test]
    fn chi2_survival_where_the_exponential_underflows() {
        // A statistic far in the tail at many dof (a shared fit over 32
        // groups each next to a casing: χ² ≈ 6·10⁶ on 150 dof) was
        // 0 · ∞ = NaN; it is 0.
        for dof in [150, 151, 2, 3] {
            let p = chi2_survival(5_973_138.6, dof);
            assert_eq!(p, 0.0, "dof {dof}");
        }
        // Past the underflow (x/2 > 708) with more dof than x: most of the
        // mass is above x, not 0 (nor NaN). Against Wilson–Hilferty, and
        // continuous across the switch at x/2 = 708.4.
        for (x, dof) in [
            (1600.0, 2000usize),
            (2001.0, 2001),
            (2000.0, 2000),
            (1500.0, 1400),
            (1500.0, 1401),
        ] {
            let p = chi2_survival(x, dof);
            let wh = wilson_hilferty(x, dof as f64);
            assert!((p - wh).abs() < 1e-3, "x {x} dof {dof}: {p} vs {wh}");
        }
        for dof in [1400usize, 1401] {
            // 1416 on the direct sums, 1418 on the logarithms.
            let (below, above) = (chi2_survival(1416.0, dof), chi2_survival(1418.0, dof));
            let (wb, wa) = (
                wilson_hilferty(1416.0, dof as f64),
                wilson_hilferty(1418.0, dof as f64),
            );
            assert!(
                below > above && (below - wb).abs() < 1e-3 && (above - wa).abs() < 1e-3,
                "{dof}: {below} {above} {wb} {wa}"
            );
        }
    }

    #[test]
    fn chi_survival_against_tabulated_values() {
        // χ with 1 dof is |N(0,1)|: P(χ > k) = erfc(k/√2); erfc at 0.5, 1,
        // 2, 3, 4 to 16 digits (Abramowitz & Stegun 7.1, 30-digit tables).
        for (x, want) in [
            (0.5f64, 0.479_500_122_186_953_5),
            (1.0, 0.157_299_207_050_285_13),
            (2.0, 0.004_677_734_981_047_266),
            (3.0, 2.209_049_699_858_544e-5),
            (4.0, 1.541_725_790_028_002e-8),
        ] {
            let got = chi_survival(x * std::f64::consts::SQRT_2, 1);
            // The argument's rounding (k²/2 = x² to 1 ulp) moves erfc by
            // 2x²·erfc·ε relative at most: < 1e-14 here.
            assert!((got / want - 1.0).abs() < 1e-14, "x {x}: {got}");
        }
        // 3 dof: Q(3/2, y) = erfc(√y) + 2 √(y/π) e^{−y}.
        let k = 2.5f64;
        let y = 0.5 * k * k;
        let q3 = libm::erfc(y.sqrt()) + 2.0 * (y / std::f64::consts::PI).sqrt() * (-y).exp();
        assert!((chi_survival(k, 3) / q3 - 1.0).abs() < 1e-15);
        // 2 dof: e^{−k²/2}; 4 dof: e^{−y}(1 + y).
        assert!((chi_survival(3.0, 2) / (-4.5f64).exp() - 1.0).abs() < 1e-15);
        assert!((chi_survival(3.0, 4) / ((-4.5f64).exp() * 5.5) - 1.0).abs() < 1e-15);
        for (alpha, dof) in [(0.05, 1), (0.0025, 1), (0.0025, 2), (1e-6, 3)] {
            let k = chi_threshold(alpha, dof);
            assert!(
                (chi_survival(k, dof) / alpha - 1.0).abs() < 1e-9,
                "{alpha} {dof}"
            );
        }
        assert!((chi_threshold(0.05, 1) - 1.959_963_984_540_054).abs() < 1e-12);
        // χ²: upper percentage points (Abramowitz & Stegun table 26.8).
        for (x, dof, want) in [
            (3.841_459, 1, 0.05),
            (23.209_25, 10, 0.01),
            (12.591_59, 6, 0.05),
            (59.703_1, 30, 0.001),
        ] {
            let got = chi2_survival(x, dof);
            assert!((got / want - 1.0).abs() < 1e-5, "{x} {dof}: {got}");
        }
        assert_eq!(chi2_survival(-1.0, 3), 1.0);
        assert_eq!(chi2_survival(7.0, 0), 1.0);
        // A NaN statistic is no evidence of agreement (`NaN.max(0.0)` is 0,
        // whose survival is 1).
        assert!(chi2_survival(f64::NAN, 3).is_nan());
        assert!(chi2_survival(f64::NAN, 0).is_nan());
        assert!(chi_survival(f64::NAN, 1).is_nan());
        assert_eq!(chi2_survival(f64::INFINITY, 3), 0.0);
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
