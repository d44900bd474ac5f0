//! Angular coverage: the largest gap between toolfaces or between angles
//! about a centre.

use magfix_core::{DEFAULT_MIN_INC_DEG, Sample};

/// Accumulates the largest gap between angles with 360 one-degree bins
/// (each keeps its min and max), so the gap of any number of angles is found
/// in one pass without sorting or allocation. Exact whenever the largest gap
/// spans at least one empty bin (always the case for gaps ≥ 2°); when every
/// bin is occupied the result is the largest gap between adjacent bins
/// (< 2°).
#[derive(Clone)]
pub(crate) struct GapAccumulator {
    min: [f64; 360],
    max: [f64; 360],
    n: usize,
}

impl GapAccumulator {
    pub(crate) fn new() -> Self {
        Self {
            min: [f64::INFINITY; 360],
            max: [f64::NEG_INFINITY; 360],
            n: 0,
        }
    }

    #[inline]
    pub(crate) fn push(&mut self, deg: f64) {
        if !deg.is_finite() {
            return;
        }
        self.push_wrapped(magfix_core::wrap_deg(deg));
    }

    /// [`push`](Self::push) of an angle already wrapped to [0, 360) (by
    /// [`magfix_core::wrap_deg`]), so the same bits as `push` of the raw
    /// angle.
    #[inline]
    pub(crate) fn push_wrapped(&mut self, a: f64) {
        let k = (a as usize).min(359);
        self.min[k] = self.min[k].min(a);
        self.max[k] = self.max[k].max(a);
        self.n += 1;
    }

    pub(crate) fn largest_gap_deg(&self) -> f64 {
        if self.n < 2 {
            return 360.0;
        }
        let mut first = None;
        let mut prev_max = f64::NAN;
        let mut gap: f64 = 0.0;
        for k in 0..360 {
            if self.min[k] > self.max[k] {
                continue;
            }
            match first {
                None => first = Some(self.min[k]),
                Some(_) => gap = gap.max(self.min[k] - prev_max),
            }
            prev_max = self.max[k];
        }
        match first {
            Some(f) => gap.max(f + 360.0 - prev_max),
            None => 360.0,
        }
    }
}

/// Largest gap, in degrees, between toolface angles (any real numbers of
/// degrees; wrapped to [0, 360)), going round the circle. Non-finite values
/// are ignored; fewer than two angles give 360.
///
/// One pass, no sorting: exact when the gap is ≥ 2° (see the binning note in
/// the module source); used with a 100° limit, so that is always the case
/// that matters.
///
/// ```
/// use magfix_fit::ellipse::largest_toolface_gap_deg;
/// let tf: Vec<f64> = (0..72).map(|k| k as f64 * 5.0).collect();
/// assert!((largest_toolface_gap_deg(&tf) - 5.0).abs() < 1e-12);
/// assert!((largest_toolface_gap_deg(&[10.0, 350.0, 100.0]) - 250.0).abs() < 1e-12);
/// assert_eq!(largest_toolface_gap_deg(&[]), 360.0);
/// ```
pub fn largest_toolface_gap_deg(gtf_deg: &[f64]) -> f64 {
    let mut acc = GapAccumulator::new();
    gtf_deg.iter().for_each(|&a| acc.push(a));
    acc.largest_gap_deg()
}

/// Largest gap, in degrees, of the angular positions of points about a
/// centre — the coverage when no gravity toolface is available. Points at
/// the centre are ignored.
///
/// ```
/// use magfix_fit::ellipse::largest_angular_gap_about_deg;
/// let pts = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]];
/// assert!((largest_angular_gap_about_deg(&pts, [0.0, 0.0]) - 180.0).abs() < 1e-12);
/// ```
pub fn largest_angular_gap_about_deg(points: &[[f64; 2]], centre: [f64; 2]) -> f64 {
    let mut acc = GapAccumulator::new();
    for p in points {
        let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
        if dx != 0.0 || dy != 0.0 {
            acc.push(dy.atan2(dx).to_degrees());
        }
    }
    acc.largest_gap_deg()
}

/// Gravity toolface of a sample, degrees, or `None` when the tool is within
/// [`DEFAULT_MIN_INC_DEG`] of vertical (toolface undefined) or G is not
/// finite.
#[inline]
pub(crate) fn gravity_toolface_deg(s: &Sample) -> Option<f64> {
    let g = &s.g;
    let gn = g.norm();
    let gxy = (g.x * g.x + g.y * g.y).sqrt();
    let ok = gn.is_finite() && gn > 0.0 && gxy >= gn * DEFAULT_MIN_INC_DEG.to_radians().sin();
    ok.then(|| (-g.x).atan2(-g.y).to_degrees())
}

/// [`gravity_toolface_deg`] of every sample, wrapped by
/// [`magfix_core::wrap_deg`] (NaN where undefined): computed once for the
/// refits of one robust loop ([`fit_ellipse_samples_impl`]).
pub(crate) fn wrapped_toolfaces(samples: &[Sample]) -> Vec<f64> {
    samples
        .iter()
        .map(|s| gravity_toolface_deg(s).map_or(f64::NAN, magfix_core::wrap_deg))
        .collect()
}
