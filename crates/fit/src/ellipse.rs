//! Radial (x–y) correction: a direct least-squares ellipse fit to the
//! cross-axial magnetometer readings of a rotation test, physical acceptance
//! checks, and the map of the fitted ellipse to a centred circle (the
//! source paper's "ellipse correction").
//!
//! # The fit
//! Halíř & Flusser (1998), *Numerically stable direct least squares fitting
//! of ellipses*: minimise the algebraic distance `Σ (aᵀ dᵢ)²` of the conic
//! `A x² + B xy + C y² + D x + E y + F = 0` subject to the ellipse constraint
//! `4AC − B² = 1`, with the linear part `(D, E, F)` eliminated so that only a
//! 3 × 3 reduced problem remains. Two further steps for stability:
//! - the points are **centred on their mean and scaled by their RMS radius**
//!   before the scatter matrix is formed (the raw moments of 40 000 nT values
//!   would reach 10¹⁸ and lose every digit of the shape);
//! - the reduced generalised eigenproblem `M a = λ C₁ a` is solved as the
//!   *symmetric* 3 × 3 problem `L⁻¹ C₁ L⁻ᵀ y = λ⁻¹ y` with `M = L Lᵀ`
//!   (Cholesky). `C₁` has one positive eigenvalue, so by Sylvester's law
//!   exactly one eigenvalue of that matrix is positive and it is the ellipse
//!   solution — no eigenvector of a non-symmetric matrix is needed.
//!
//! Memory is O(1) in the number of points: three passes (mean; the 15
//! centred moments of the scatter matrix; residuals and covariance), no
//! per-point allocation.
//!
//! # Residual
//! [`EllipseFit::rms_residual_nt`] and [`EllipseFit::residual_nt`] are
//! **geometric** distances, computed as the distance to the tangent of the
//! ellipse at the point's radial projection from the centre: exact for a
//! circle, and for an ellipse of eccentricity `e` off by `O(e² δ²/R)` for a
//! point `δ` away — < 0.01 nT for 20 nT noise on a 20 000 nT circle.
//!
//! ```
//! use magfix_fit::ellipse::{fit_ellipse, RadialCorrection, RadialTarget};
//! // 36 points of an ellipse centred on (300, −200), semi-axes 21 000 and
//! // 20 000, major axis at 30°.
//! let (cx, cy, a, b, t) = (300.0, -200.0, 21_000.0, 20_000.0, 30f64.to_radians());
//! let pts: Vec<[f64; 2]> = (0..36)
//!     .map(|k| {
//!         let u = (k as f64 * 10.0).to_radians();
//!         let (x, y) = (a * u.cos(), b * u.sin());
//!         [cx + x * t.cos() - y * t.sin(), cy + x * t.sin() + y * t.cos()]
//!     })
//!     .collect();
//! let fit = fit_ellipse(&pts)?;
//! assert!((fit.centre[0] - 300.0).abs() < 1e-6 && (fit.centre[1] + 200.0).abs() < 1e-6);
//! assert!((fit.semi_major_nt - 21_000.0).abs() < 1e-6);
//! assert!((fit.angle_rad - t).abs() < 1e-9);
//! // Map to a centred circle of radius √(a·b).
//! let corr = RadialCorrection::from_ellipse(&fit, RadialTarget::GeometricMean)?;
//! let p = corr.apply(pts[7]);
//! assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - (a * b).sqrt()).abs() < 1e-6);
//! # Ok::<(), magfix_fit::FitError>(())
//! ```

// Negated comparisons (`!(x <= limit)`) are deliberate throughout: a NaN
// then fails the check instead of passing it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::FitError;
use magfix_core::{DEFAULT_MIN_INC_DEG, Sample};
use nalgebra::{Matrix2, Matrix3, SMatrix, SymmetricEigen, Vector3};
use std::fmt;

/// Fewest points the fit accepts: a conic has 5 degrees of freedom, so 5
/// points determine it exactly with nothing left to judge it by; the 6th
/// gives the first residual degree of freedom (the RMS residual and the
/// centre uncertainty use `n − 5`).
///
/// ```
/// use magfix_fit::{ellipse::{fit_ellipse, EllipseRejection, MIN_ELLIPSE_POINTS}, FitError};
/// let circle = |n: usize| -> Vec<[f64; 2]> {
///     (0..n).map(|k| { let u = k as f64 * std::f64::consts::TAU / n as f64; [2e4 * u.cos(), 2e4 * u.sin()] }).collect()
/// };
/// assert!(fit_ellipse(&circle(MIN_ELLIPSE_POINTS)).is_ok());
/// assert_eq!(
///     fit_ellipse(&circle(MIN_ELLIPSE_POINTS - 1)),
///     Err(FitError::Ellipse(EllipseRejection::TooFewPoints { n: 5, min: MIN_ELLIPSE_POINTS }))
/// );
/// ```
pub const MIN_ELLIPSE_POINTS: usize = 6;

/// Normalised discriminant `(4AC − B²)/(A + C)²` at or below which the conic
/// is taken for a parabola, hyperbola or line pair. For an ellipse it equals
/// `4 a² b² / (a² + b²)²`, so 1e-9 corresponds to an axis ratio of ~60 000:
/// the test only catches numerically degenerate solutions (the axis-ratio
/// check catches merely implausible ones).
///
/// ```
/// use magfix_fit::ellipse::{fit_ellipse, MIN_NORMALISED_DISCRIMINANT};
/// // Axis ratio 2: 4 a² b² / (a² + b²)² = 16 / 25, far above the threshold.
/// let pts: Vec<[f64; 2]> = (0..12)
///     .map(|k| { let u = (k as f64 * 30.0f64).to_radians(); [2.0e4 * u.cos(), 1.0e4 * u.sin()] })
///     .collect();
/// let f = fit_ellipse(&pts)?;
/// assert!((f.normalised_discriminant - 0.64).abs() < 1e-9);
/// assert!(f.normalised_discriminant > MIN_NORMALISED_DISCRIMINANT);
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
pub const MIN_NORMALISED_DISCRIMINANT: f64 = 1e-9;

/// Where the angular coverage of the points was measured.
///
/// ```
/// use magfix_fit::ellipse::{fit_ellipse, GapSource};
/// // No gravity given: coverage is measured about the fitted centre.
/// let pts: Vec<[f64; 2]> = (0..12)
///     .map(|k| { let u = (k as f64 * 30.0f64).to_radians(); [800.0 + 2.0e4 * u.cos(), 2.0e4 * u.sin()] })
///     .collect();
/// let f = fit_ellipse(&pts)?;
/// assert_eq!(f.gap_source, GapSource::Centre);
/// assert!((f.largest_gap_deg - 30.0).abs() < 1e-6);
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum GapSource {
    /// Gravity toolface of the samples (`atan2(−Gx, −Gy)`).
    Gravity,
    /// Angular position of the points about the fitted centre (used when no
    /// gravity is given or the tool is too close to vertical for a toolface).
    Centre,
}

/// Why an ellipse fit was rejected. Every variant carries the measured value
/// and the limit it broke.
///
/// ```
/// use magfix_fit::ellipse::EllipseRejection;
/// let r = EllipseRejection::TooFewPoints { n: 4, min: 6 };
/// assert_eq!(r.to_string(), "too few points for an ellipse: 4 < 6");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, thiserror::Error)]
pub enum EllipseRejection {
    /// Fewer points than the minimum ([`MIN_ELLIPSE_POINTS`] or
    /// [`EllipseChecks::min_points`]).
    #[error("too few points for an ellipse: {n} < {min}")]
    TooFewPoints {
        /// Points given (after masking).
        n: usize,
        /// Minimum required.
        min: usize,
    },
    /// The toolface range covered has a gap larger than allowed: the
    /// ellipse is then extrapolated over the gap and its centre and shape
    /// are poorly determined.
    #[error(
        "toolface coverage too small: largest gap {largest_gap_deg:.1}° > {max_gap_deg:.1}° \
         (from {gap_source:?})"
    )]
    ToolfaceCoverage {
        /// Largest angular gap, degrees.
        largest_gap_deg: f64,
        /// Allowed maximum, degrees.
        max_gap_deg: f64,
        /// How the gap was measured.
        gap_source: GapSource,
    },
    /// The best conic is not a (real) ellipse: points collinear or
    /// coincident, or the solution is numerically a parabola/hyperbola.
    #[error("not an ellipse: {detail} (normalised discriminant {normalised_discriminant:.3e})")]
    NotAnEllipse {
        /// `(4AC − B²)/(A + C)²`; 0 when no conic could be formed.
        normalised_discriminant: f64,
        /// What went wrong.
        detail: &'static str,
    },
    /// Semi-major / semi-minor axis ratio above the plausible maximum for a
    /// soft-iron x–y block near identity.
    #[error("implausible axis ratio {ratio:.4} > {max:.4}")]
    AxisRatio {
        /// `semi_major / semi_minor`.
        ratio: f64,
        /// Allowed maximum.
        max: f64,
    },
    /// A semi-axis outside the plausible range.
    #[error(
        "implausible radius: semi-axes {semi_minor_nt:.0}–{semi_major_nt:.0} nT outside \
         [{allowed_min_nt:.0}, {allowed_max_nt:.0}] nT"
    )]
    Radius {
        /// Fitted semi-major axis, nT.
        semi_major_nt: f64,
        /// Fitted semi-minor axis, nT.
        semi_minor_nt: f64,
        /// Lower end of the allowed range, nT.
        allowed_min_nt: f64,
        /// Upper end of the allowed range, nT.
        allowed_max_nt: f64,
    },
}

/// Physical acceptance checks of an ellipse fit, with documented defaults.
///
/// ```
/// use magfix_fit::ellipse::EllipseChecks;
/// let c = EllipseChecks { expected_radius_nt: Some(20_000.0), ..EllipseChecks::default() };
/// assert_eq!(c.max_gap_deg, 100.0);
/// assert_eq!(c.max_axis_ratio, 1.2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EllipseChecks {
    /// Fewest points. Default [`MIN_ELLIPSE_POINTS`] (6); values below it
    /// are raised to it.
    pub min_points: usize,
    /// Largest allowed toolface gap, degrees. Default 100°: with a gap of
    /// 100° the points still span 260°, and the centre is determined to a
    /// few times the full-circle uncertainty; beyond it the fit degrades
    /// quickly (at 180° the centre is determined in one direction only).
    pub max_gap_deg: f64,
    /// Largest plausible axis ratio. Default 1.2: a soft-iron x–y block
    /// with scale errors up to 3 % and a few % cross-coupling gives ratios
    /// ≤ ~1.1; a larger one points at an earth-frame disturbance varying
    /// with toolface, a sensor fault or surviving outliers rather than
    /// something an ellipse→circle map should absorb.
    pub max_axis_ratio: f64,
    /// Smallest plausible semi-axis, nT. Default 500 nT: the circle radius
    /// is the cross-axial field; below ~500 nT (tool axis nearly along the
    /// field) 20 nT noise leaves the shape uncertain by several percent and
    /// the map to a circle would amplify noise.
    pub min_semi_axis_nt: f64,
    /// Largest plausible semi-axis, nT. Default 100 000 nT: the
    /// geomagnetic field nowhere exceeds ~67 000 nT, so even with large
    /// soft-iron scale errors a larger radius is never physical.
    pub max_semi_axis_nt: f64,
    /// Expected circle radius, nT (e.g. the reference field's cross-axial
    /// component at the test attitude); `None` (default): not checked.
    pub expected_radius_nt: Option<f64>,
    /// Allowed relative departure of both semi-axes from
    /// `expected_radius_nt`. Default 0.10 (soft iron of a few % plus margin).
    pub radius_tolerance: f64,
}

impl Default for EllipseChecks {
    fn default() -> Self {
        Self {
            min_points: MIN_ELLIPSE_POINTS,
            max_gap_deg: 100.0,
            max_axis_ratio: 1.2,
            min_semi_axis_nt: 500.0,
            max_semi_axis_nt: 100_000.0,
            expected_radius_nt: None,
            radius_tolerance: 0.10,
        }
    }
}

/// A fitted ellipse `(p − c)ᵀ N (p − c) = 1` in the Bx–By plane.
///
/// ```
/// # use magfix_fit::ellipse::fit_ellipse;
/// let pts: Vec<[f64; 2]> = (0..12)
///     .map(|k| { let u = (k as f64 * 30.0f64).to_radians(); [1000.0 + 5000.0 * u.cos(), 5000.0 * u.sin()] })
///     .collect();
/// let f = fit_ellipse(&pts)?;
/// assert!((f.axis_ratio() - 1.0).abs() < 1e-9);
/// assert!((f.residual_nt([1000.0, 5100.0]) - 100.0).abs() < 1e-6);
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EllipseFit {
    /// Centre `c`, nT.
    pub centre: [f64; 2],
    /// Semi-major axis `a`, nT.
    pub semi_major_nt: f64,
    /// Semi-minor axis `b`, nT.
    pub semi_minor_nt: f64,
    /// Direction of the major axis, radians from +x towards +y, in
    /// (−π/2, π/2]. Ill-defined (but harmless) for a near-circle.
    pub angle_rad: f64,
    /// RMS **geometric** distance of the points to the ellipse, nT (divided
    /// by `n`).
    pub rms_residual_nt: f64,
    /// 1σ uncertainty of the centre (x, y), nT: from the covariance of the
    /// linearised geometric fit, `s² (JᵀJ)⁻¹` with `s² = Σ dᵢ²/(n − 5)` and
    /// `J` the derivatives of the distances with respect to (centre, N).
    /// For a full circle it is `s √(2/n)`; gaps in coverage raise it.
    /// Infinite when that matrix is singular.
    pub centre_sigma_nt: [f64; 2],
    /// Points used.
    pub n: usize,
    /// Largest angular gap in the coverage, degrees.
    pub largest_gap_deg: f64,
    /// How [`EllipseFit::largest_gap_deg`] was measured.
    pub gap_source: GapSource,
    /// Normalised discriminant `(4AC − B²)/(A + C)²` of the conic (1 for a
    /// circle).
    pub normalised_discriminant: f64,
    /// Shape matrix `N` (nT⁻²): `(p − c)ᵀ N (p − c) = 1` on the ellipse.
    pub form: Matrix2<f64>,
}

impl EllipseFit {
    /// `semi_major / semi_minor` (≥ 1).
    ///
    /// ```
    /// # use magfix_fit::ellipse::fit_ellipse;
    /// # let pts: Vec<[f64; 2]> = (0..8).map(|k| { let u = k as f64 * 0.785; [2.0e4 * u.cos(), 1.0e4 * u.sin()] }).collect();
    /// assert!((fit_ellipse(&pts)?.axis_ratio() - 2.0).abs() < 1e-9);
    /// # Ok::<(), magfix_fit::FitError>(())
    /// ```
    pub fn axis_ratio(&self) -> f64 {
        self.semi_major_nt / self.semi_minor_nt
    }

    /// Geometric-mean radius `√(a b)` (the radius of the circle of equal
    /// area), nT.
    ///
    /// ```
    /// # use magfix_fit::ellipse::fit_ellipse;
    /// # let pts: Vec<[f64; 2]> = (0..8).map(|k| { let u = k as f64 * 0.785; [2.0e4 * u.cos(), 1.0e4 * u.sin()] }).collect();
    /// assert!((fit_ellipse(&pts)?.mean_radius_nt() - 2.0e4f64.sqrt() * 1.0e2).abs() < 1e-6);
    /// # Ok::<(), magfix_fit::FitError>(())
    /// ```
    pub fn mean_radius_nt(&self) -> f64 {
        (self.semi_major_nt * self.semi_minor_nt).sqrt()
    }

    /// Signed geometric distance of a point to the ellipse, nT (positive
    /// outside): distance to the tangent at the point's radial projection
    /// from the centre (exact for a circle). A point exactly at the centre
    /// gets `−semi_minor`.
    ///
    /// ```
    /// # use magfix_fit::ellipse::fit_ellipse;
    /// # let pts: Vec<[f64; 2]> = (0..8).map(|k| { let u = k as f64 * 0.785; [1.0e4 * u.cos(), 1.0e4 * u.sin()] }).collect();
    /// let f = fit_ellipse(&pts)?;
    /// assert!((f.residual_nt([0.0, -9_950.0]) + 50.0).abs() < 1e-6);
    /// # Ok::<(), magfix_fit::FitError>(())
    /// ```
    #[inline]
    pub fn residual_nt(&self, p: [f64; 2]) -> f64 {
        tangent_distance(&self.form, p[0] - self.centre[0], p[1] - self.centre[1])
            .unwrap_or(-self.semi_minor_nt)
    }

    /// Angular position of a point about the centre, degrees in [0, 360).
    ///
    /// ```
    /// # use magfix_fit::ellipse::fit_ellipse;
    /// # let pts: Vec<[f64; 2]> = (0..8).map(|k| { let u = k as f64 * 0.785; [1.0e4 * u.cos(), 1.0e4 * u.sin()] }).collect();
    /// assert!((fit_ellipse(&pts)?.angle_about_centre_deg([0.0, 1.0e4]) - 90.0).abs() < 1e-6);
    /// # Ok::<(), magfix_fit::FitError>(())
    /// ```
    pub fn angle_about_centre_deg(&self, p: [f64; 2]) -> f64 {
        magfix_core::wrap_deg(
            (p[1] - self.centre[1])
                .atan2(p[0] - self.centre[0])
                .to_degrees(),
        )
    }

    /// Applies the checks that need the fit (radius, axis ratio, coverage);
    /// the point count was checked by the fit itself but is re-checked
    /// against `checks.min_points`.
    ///
    /// ```
    /// use magfix_fit::ellipse::{fit_ellipse, EllipseChecks, EllipseRejection};
    /// let pts: Vec<[f64; 2]> = (0..12)
    ///     .map(|k| { let u = (k as f64 * 30.0f64).to_radians(); [30_000.0 * u.cos(), 20_000.0 * u.sin()] })
    ///     .collect();
    /// let f = fit_ellipse(&pts)?;
    /// assert!(matches!(f.check(&EllipseChecks::default()), Err(EllipseRejection::AxisRatio { .. })));
    /// # Ok::<(), magfix_fit::FitError>(())
    /// ```
    pub fn check(&self, checks: &EllipseChecks) -> Result<(), EllipseRejection> {
        let min = checks.min_points.max(MIN_ELLIPSE_POINTS);
        if self.n < min {
            return Err(EllipseRejection::TooFewPoints { n: self.n, min });
        }
        if !(self.largest_gap_deg <= checks.max_gap_deg) {
            return Err(EllipseRejection::ToolfaceCoverage {
                largest_gap_deg: self.largest_gap_deg,
                max_gap_deg: checks.max_gap_deg,
                gap_source: self.gap_source,
            });
        }
        let radius_err = |lo: f64, hi: f64| EllipseRejection::Radius {
            semi_major_nt: self.semi_major_nt,
            semi_minor_nt: self.semi_minor_nt,
            allowed_min_nt: lo,
            allowed_max_nt: hi,
        };
        let (lo, hi) = (checks.min_semi_axis_nt, checks.max_semi_axis_nt);
        if !(self.semi_minor_nt >= lo && self.semi_major_nt <= hi) {
            return Err(radius_err(lo, hi));
        }
        if !(self.axis_ratio() <= checks.max_axis_ratio) {
            return Err(EllipseRejection::AxisRatio {
                ratio: self.axis_ratio(),
                max: checks.max_axis_ratio,
            });
        }
        if let Some(r) = checks.expected_radius_nt {
            let (lo, hi) = (
                (r * (1.0 - checks.radius_tolerance)).max(lo),
                (r * (1.0 + checks.radius_tolerance)).min(hi),
            );
            if !(self.semi_minor_nt >= lo && self.semi_major_nt <= hi) {
                return Err(radius_err(lo, hi));
            }
        }
        Ok(())
    }
}

/// Distance of `d = p − c` to the ellipse `dᵀ N d = 1` along the normal of
/// the tangent at the radial projection `d/q`, `q = √(dᵀNd)`:
/// `(q − 1) q / |N d|`. `None` at the centre.
#[inline]
fn tangent_distance(n: &Matrix2<f64>, dx: f64, dy: f64) -> Option<f64> {
    let nx = n[(0, 0)] * dx + n[(0, 1)] * dy;
    let ny = n[(1, 0)] * dx + n[(1, 1)] * dy;
    let g = (nx * nx + ny * ny).sqrt();
    let q = (dx * nx + dy * ny).max(0.0).sqrt();
    (g > 0.0).then(|| (q - 1.0) * q / g)
}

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

#[inline]
pub(crate) fn is_used(mask: Option<&[bool]>, i: usize) -> bool {
    mask.is_none_or(|m| m.get(i).copied().unwrap_or(false))
}

pub(crate) fn check_mask(mask: Option<&[bool]>, n: usize) -> Result<(), FitError> {
    match mask {
        Some(m) if m.len() != n => Err(FitError::Dimension {
            what: "sample mask".into(),
            expected: n,
            got: m.len(),
        }),
        _ => Ok(()),
    }
}

fn not_ellipse(d: f64, detail: &'static str) -> FitError {
    FitError::Ellipse(EllipseRejection::NotAnEllipse {
        normalised_discriminant: d,
        detail,
    })
}

/// The fit proper, over any re-iterable source of points (three passes).
/// `gravity_gap`: coverage from gravity toolface, when known. With `light`
/// and `gravity_gap`, pass 3 is skipped (its fields NaN) and the shape it
/// needs is returned for [`finish`].
fn fit_core<I, F>(
    points: F,
    gravity_gap: Option<f64>,
    light: bool,
) -> Result<(EllipseFit, Option<Shape>), FitError>
where
    F: Fn() -> I,
    I: Iterator<Item = [f64; 2]>,
{
    // Pass 1: count and mean.
    let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
    for p in points() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(FitError::NonFinite {
                what: "ellipse point (Bx, By)".into(),
            });
        }
        n += 1;
        sx += p[0];
        sy += p[1];
    }
    if n < MIN_ELLIPSE_POINTS {
        return Err(FitError::Ellipse(EllipseRejection::TooFewPoints {
            n,
            min: MIN_ELLIPSE_POINTS,
        }));
    }
    let nf = n as f64;
    let (mx, my) = (sx / nf, sy / nf);

    // Pass 2: centred moments Σ dxⁱ dyʲ, i + j ≤ 4 (unscaled; scaled after).
    let mut m = [0.0f64; 15];
    for p in points() {
        let (x, y) = (p[0] - mx, p[1] - my);
        let (x2, y2, xy) = (x * x, y * y, x * y);
        m[0] += x;
        m[1] += y;
        m[2] += x2;
        m[3] += xy;
        m[4] += y2;
        m[5] += x2 * x;
        m[6] += x2 * y;
        m[7] += x * y2;
        m[8] += y2 * y;
        m[9] += x2 * x2;
        m[10] += x2 * xy;
        m[11] += x2 * y2;
        m[12] += xy * y2;
        m[13] += y2 * y2;
    }
    let s = ((m[2] + m[4]) / nf).sqrt();
    if !(s.is_finite() && s > 0.0) {
        return Err(not_ellipse(0.0, "all points coincide"));
    }
    // Scale: a moment of order k is divided by sᵏ.
    let order = [1, 1, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4];
    for (v, k) in m.iter_mut().zip(order) {
        *v /= s.powi(k);
    }
    let [
        m10,
        m01,
        m20,
        m11,
        m02,
        m30,
        m21,
        m12,
        m03,
        m40,
        m31,
        m22,
        m13,
        m04,
        _,
    ] = m;
    let s1 = Matrix3::new(m40, m31, m22, m31, m22, m13, m22, m13, m04);
    let s2 = Matrix3::new(m30, m21, m20, m21, m12, m11, m12, m03, m02);
    let s3 = Matrix3::new(m20, m11, m10, m11, m02, m01, m10, m01, nf);

    // Collinear points make S3 singular (x, y, 1 linearly dependent).
    let e3 = SymmetricEigen::new(s3).eigenvalues;
    let (lo3, hi3) = (e3.min(), e3.max());
    if !(lo3 > 1e-12 * hi3) {
        return Err(not_ellipse(0.0, "points are collinear"));
    }
    let Some(s3_chol) = s3.cholesky() else {
        return Err(not_ellipse(0.0, "points are collinear"));
    };
    let t = -s3_chol.solve(&s2.transpose());
    let mut mm = s1 + s2 * t;
    mm = (mm + mm.transpose()) * 0.5;
    // A tiny ridge keeps exact (noise-free) data, where M is singular,
    // factorisable; 1e-12·tr(M) is far below M's smallest eigenvalue for
    // any real noise level and moves the solution by ~1e-12 relative.
    let ridge = 1e-12 * mm.trace().abs().max(f64::MIN_POSITIVE);
    let mut reg = mm;
    for k in 0..3 {
        reg[(k, k)] += ridge;
    }
    let Some(chol) = reg.cholesky() else {
        return Err(not_ellipse(0.0, "scatter matrix not positive definite"));
    };
    let l = chol.l();
    let Some(linv) = l.try_inverse() else {
        return Err(not_ellipse(0.0, "scatter matrix singular"));
    };
    let c1 = Matrix3::new(0.0, 0.0, 2.0, 0.0, -1.0, 0.0, 2.0, 0.0, 0.0);
    let mut k = linv * c1 * linv.transpose();
    k = (k + k.transpose()) * 0.5;
    let eig = SymmetricEigen::new(k);
    let (imax, mu) =
        eig.eigenvalues
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (i, v)| if v > b.1 { (i, v) } else { b },
            );
    if !(mu > 0.0 && mu.is_finite()) {
        return Err(not_ellipse(0.0, "no elliptical solution"));
    }
    let y: Vector3<f64> = eig.eigenvectors.column(imax).into_owned();
    let mut a1 = linv.transpose() * y;
    if a1[0] + a1[2] < 0.0 {
        a1 = -a1;
    }
    let a2 = t * a1;
    let (ca, cb, cc, cd, ce, cf) = (a1[0], a1[1], a1[2], a2[0], a2[1], a2[2]);
    let tr = ca + cc;
    let disc = 4.0 * ca * cc - cb * cb;
    let ndisc = disc / (tr * tr);
    if !(ndisc > MIN_NORMALISED_DISCRIMINANT) {
        return Err(not_ellipse(
            if ndisc.is_finite() { ndisc } else { 0.0 },
            "conic is a parabola, hyperbola or line pair",
        ));
    }
    // Centre (scaled frame) and value of the conic there.
    let cxs = (-2.0 * cc * cd + cb * ce) / disc;
    let cys = (cb * cd - 2.0 * ca * ce) / disc;
    let f0 = cf + 0.5 * (cd * cxs + ce * cys);
    if !(f0 < 0.0) {
        return Err(not_ellipse(ndisc, "imaginary ellipse (no real points)"));
    }
    let ns = Matrix2::new(ca, 0.5 * cb, 0.5 * cb, cc) / (-f0);
    let (p, q, r) = (ns[(0, 0)], ns[(0, 1)], ns[(1, 1)]);
    let mean = 0.5 * (p + r);
    let dev = (0.25 * (p - r) * (p - r) + q * q).sqrt();
    let (l_small, l_big) = (mean - dev, mean + dev);
    if !(l_small > 0.0 && l_big.is_finite()) {
        return Err(not_ellipse(ndisc, "shape matrix not positive definite"));
    }
    let mut angle = 0.5 * (2.0 * q).atan2(p - r) + std::f64::consts::FRAC_PI_2;
    while angle > std::f64::consts::FRAC_PI_2 {
        angle -= std::f64::consts::PI;
    }
    while angle <= -std::f64::consts::FRAC_PI_2 {
        angle += std::f64::consts::PI;
    }

    let shape = Shape {
        mx,
        my,
        s,
        cxs,
        cys,
        p,
        q,
        r,
        l_big,
    };
    let mut fit = EllipseFit {
        centre: [mx + s * cxs, my + s * cys],
        semi_major_nt: s / l_small.sqrt(),
        semi_minor_nt: s / l_big.sqrt(),
        angle_rad: angle,
        rms_residual_nt: f64::NAN,
        centre_sigma_nt: [f64::NAN; 2],
        n,
        largest_gap_deg: gravity_gap.unwrap_or(f64::NAN),
        gap_source: GapSource::Gravity,
        normalised_discriminant: ndisc,
        form: ns / (s * s),
    };
    if light && gravity_gap.is_some() {
        return Ok((fit, Some(shape)));
    }
    finish(&mut fit, &shape, points(), gravity_gap);
    Ok((fit, None))
}

/// What pass 3 of [`fit_core`] needs of the fitted shape (scaled frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Shape {
    mx: f64,
    my: f64,
    s: f64,
    cxs: f64,
    cys: f64,
    p: f64,
    q: f64,
    r: f64,
    l_big: f64,
}

/// Pass 3 of [`fit_core`] over the same points: residuals, JᵀJ of the
/// linearised geometric fit in (cx, cy, N11, N12, N22) (scaled frame),
/// coverage about the centre when `gravity_gap` is `None`. Fills
/// [`EllipseFit::rms_residual_nt`], [`EllipseFit::centre_sigma_nt`] and
/// the coverage.
fn finish(
    fit: &mut EllipseFit,
    shape: &Shape,
    points: impl Iterator<Item = [f64; 2]>,
    gravity_gap: Option<f64>,
) {
    let Shape {
        mx,
        my,
        s,
        cxs,
        cys,
        p,
        q,
        r,
        l_big,
    } = *shape;
    let (n, nf) = (fit.n, fit.n as f64);
    let mut ss = 0.0;
    let mut jtj = SMatrix::<f64, 5, 5>::zeros();
    let mut gaps = GapAccumulator::new();
    let need_gap = gravity_gap.is_none();
    for pt in points {
        let dx = (pt[0] - mx) / s - cxs;
        let dy = (pt[1] - my) / s - cys;
        let nx = p * dx + q * dy;
        let ny = q * dx + r * dy;
        let g = (nx * nx + ny * ny).sqrt();
        let qq = (dx * nx + dy * ny).max(0.0).sqrt();
        let d = if g > 0.0 {
            (qq - 1.0) * qq / g
        } else {
            -1.0 / l_big.sqrt()
        };
        ss += d * d;
        if g > 0.0 {
            let inv = 0.5 / g;
            let j = [
                -nx / g,
                -ny / g,
                dx * dx * inv,
                2.0 * dx * dy * inv,
                dy * dy * inv,
            ];
            for a in 0..5 {
                for b in a..5 {
                    jtj[(a, b)] += j[a] * j[b];
                }
            }
        }
        if need_gap && (dx != 0.0 || dy != 0.0) {
            gaps.push(dy.atan2(dx).to_degrees());
        }
    }
    for a in 0..5 {
        for b in 0..a {
            jtj[(a, b)] = jtj[(b, a)];
        }
    }
    let var = ss / (n - 5) as f64;
    let centre_sigma = match jtj.cholesky() {
        Some(ch) => {
            let cov = ch.inverse();
            [
                s * (var * cov[(0, 0)]).sqrt(),
                s * (var * cov[(1, 1)]).sqrt(),
            ]
        }
        None => [f64::INFINITY; 2],
    };
    let (largest_gap_deg, gap_source) = match gravity_gap {
        Some(g) => (g, GapSource::Gravity),
        None => (gaps.largest_gap_deg(), GapSource::Centre),
    };
    fit.rms_residual_nt = s * (ss / nf).sqrt();
    fit.centre_sigma_nt = centre_sigma;
    fit.largest_gap_deg = largest_gap_deg;
    fit.gap_source = gap_source;
}

/// Completes an ellipse fitted by [`fit_ellipse_samples_impl`] with
/// `light` (which returned `shape`), on the same samples and mask: the
/// fit [`fit_ellipse_samples`] gives, bit for bit.
pub(crate) fn finish_ellipse_samples(
    fit: &mut EllipseFit,
    shape: &Shape,
    samples: &[Sample],
    mask: Option<&[bool]>,
) {
    let points = samples
        .iter()
        .enumerate()
        .filter(move |(i, _)| is_used(mask, *i))
        .map(|(_, s)| [s.b.x, s.b.y]);
    let gap = fit.largest_gap_deg;
    finish(fit, shape, points, Some(gap));
}

/// Fits an ellipse to points (Bx, By), nT, without acceptance checks
/// beyond what the fit itself needs (≥ [`MIN_ELLIPSE_POINTS`] points, a
/// real ellipse). Coverage is measured about the fitted centre.
///
/// Errors: [`FitError::Ellipse`] with [`EllipseRejection::TooFewPoints`] or
/// [`EllipseRejection::NotAnEllipse`]; [`FitError::NonFinite`].
///
/// ```
/// use magfix_fit::{ellipse::{fit_ellipse, EllipseRejection}, FitError};
/// let line: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, 2.0 * k as f64]).collect();
/// assert!(matches!(fit_ellipse(&line),
///     Err(FitError::Ellipse(EllipseRejection::NotAnEllipse { .. }))));
/// ```
pub fn fit_ellipse(points: &[[f64; 2]]) -> Result<EllipseFit, FitError> {
    fit_core(|| points.iter().copied(), None, false).map(|(f, _)| f)
}

/// Fits an ellipse and applies `checks`. When `gtf_deg` (gravity toolface
/// per point, degrees) is given, coverage is taken from it and checked
/// *before* fitting; otherwise from the positions about the fitted centre.
///
/// Errors: as [`fit_ellipse`], plus [`FitError::Ellipse`] with the failed
/// check; [`FitError::Dimension`] when `gtf_deg` has another length.
///
/// ```
/// use magfix_fit::{ellipse::{fit_ellipse_checked, EllipseChecks, EllipseRejection}, FitError};
/// // Points only over 0–90° of toolface.
/// let tf: Vec<f64> = (0..19).map(|k| k as f64 * 5.0).collect();
/// let pts: Vec<[f64; 2]> = tf.iter().map(|t| { let u = t.to_radians(); [2e4 * u.sin(), 2e4 * u.cos()] }).collect();
/// let e = fit_ellipse_checked(&pts, Some(&tf), &EllipseChecks::default());
/// assert!(matches!(e, Err(FitError::Ellipse(EllipseRejection::ToolfaceCoverage { .. }))));
/// ```
pub fn fit_ellipse_checked(
    points: &[[f64; 2]],
    gtf_deg: Option<&[f64]>,
    checks: &EllipseChecks,
) -> Result<EllipseFit, FitError> {
    let min = checks.min_points.max(MIN_ELLIPSE_POINTS);
    if points.len() < min {
        return Err(FitError::Ellipse(EllipseRejection::TooFewPoints {
            n: points.len(),
            min,
        }));
    }
    let gap = match gtf_deg {
        Some(t) if t.len() != points.len() => {
            return Err(FitError::Dimension {
                what: "toolface angles".into(),
                expected: points.len(),
                got: t.len(),
            });
        }
        Some(t) => {
            let g = largest_toolface_gap_deg(t);
            pre_check_gap(g, checks)?;
            Some(g)
        }
        None => None,
    };
    let (fit, _) = fit_core(|| points.iter().copied(), gap, false)?;
    fit.check(checks)?;
    Ok(fit)
}

fn pre_check_gap(gap: f64, checks: &EllipseChecks) -> Result<(), FitError> {
    if gap <= checks.max_gap_deg {
        Ok(())
    } else {
        Err(FitError::Ellipse(EllipseRejection::ToolfaceCoverage {
            largest_gap_deg: gap,
            max_gap_deg: checks.max_gap_deg,
            gap_source: GapSource::Gravity,
        }))
    }
}

/// Fits an ellipse to (Bx, By) of the samples selected by `mask` (all when
/// `None`) and applies `checks`. Coverage comes from the gravity toolface of
/// the samples (checked before fitting); when a sample is within
/// [`DEFAULT_MIN_INC_DEG`] of vertical, where toolface is undefined, from
/// the positions about the fitted centre instead.
///
/// Errors: as [`fit_ellipse_checked`]; [`FitError::Dimension`] for a mask
/// of the wrong length; [`FitError::NonFinite`] for a selected sample with
/// a non-finite B.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::ellipse::{fit_ellipse_samples, EllipseChecks, GapSource};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let s: Vec<_> = (0..72)
///     .map(|k| forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 5.0 * k as f64 }, &r, 1.0))
///     .collect();
/// let f = fit_ellipse_samples(&s, None, &EllipseChecks::default())?;
/// assert_eq!(f.gap_source, GapSource::Gravity);
/// assert!(f.centre[0].abs() < 1e-6 && (f.axis_ratio() - 1.0).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_ellipse_samples(
    samples: &[Sample],
    mask: Option<&[bool]>,
    checks: &EllipseChecks,
) -> Result<EllipseFit, FitError> {
    fit_ellipse_samples_impl(samples, mask, checks, None, false).map(|(f, _)| f)
}

/// [`fit_ellipse_samples`]; `toolfaces`, when given, is
/// [`wrapped_toolfaces`] of `samples` (same result, without the per-sample
/// `atan2` and wrap). Its length must be that of `samples`. With `light`,
/// when the coverage comes from gravity, [`EllipseFit::rms_residual_nt`]
/// and [`EllipseFit::centre_sigma_nt`] are left NaN (a pass saved) and the
/// returned shape completes them ([`finish_ellipse_samples`]).
pub(crate) fn fit_ellipse_samples_impl(
    samples: &[Sample],
    mask: Option<&[bool]>,
    checks: &EllipseChecks,
    toolfaces: Option<&[f64]>,
    light: bool,
) -> Result<(EllipseFit, Option<Shape>), FitError> {
    check_mask(mask, samples.len())?;
    if let Some(t) = toolfaces {
        if t.len() != samples.len() {
            return Err(FitError::Dimension {
                what: "cached toolface angles".into(),
                expected: samples.len(),
                got: t.len(),
            });
        }
    }
    let used = || {
        samples
            .iter()
            .enumerate()
            .filter(move |(i, _)| is_used(mask, *i))
    };
    let n = used().count();
    let min = checks.min_points.max(MIN_ELLIPSE_POINTS);
    if n < min {
        return Err(FitError::Ellipse(EllipseRejection::TooFewPoints { n, min }));
    }
    let mut acc = GapAccumulator::new();
    let mut all_defined = true;
    match toolfaces {
        Some(tf) => {
            for (i, _) in used() {
                // NaN exactly where `gravity_toolface_deg` is `None`.
                let a = tf.get(i).copied().unwrap_or(f64::NAN);
                if a.is_nan() {
                    all_defined = false;
                    break;
                }
                acc.push_wrapped(a);
            }
        }
        None => {
            for (_, s) in used() {
                match gravity_toolface_deg(s) {
                    Some(t) => acc.push(t),
                    None => {
                        all_defined = false;
                        break;
                    }
                }
            }
        }
    }
    let gap = all_defined.then(|| acc.largest_gap_deg());
    if let Some(g) = gap {
        pre_check_gap(g, checks)?;
    }
    let (fit, shape) = fit_core(|| used().map(|(_, s)| [s.b.x, s.b.y]), gap, light)?;
    fit.check(checks)?;
    Ok((fit, shape))
}

/// Which circle radius [`RadialCorrection`] maps the ellipse to.
///
/// ```
/// use magfix_fit::ellipse::{fit_ellipse, RadialCorrection, RadialTarget};
/// let pts: Vec<[f64; 2]> = (0..12)
///     .map(|k| { let u = (k as f64 * 30.0f64).to_radians(); [2.0e4 * u.cos(), 1.0e4 * u.sin()] })
///     .collect();
/// let f = fit_ellipse(&pts)?;
/// // Same-area circle: radius √(a b).
/// let g = RadialCorrection::from_ellipse(&f, RadialTarget::GeometricMean)?;
/// assert!((g.radius_nt - (2.0e4f64 * 1.0e4).sqrt()).abs() < 1e-6);
/// let r = RadialCorrection::from_ellipse(&f, RadialTarget::Radius(1.5e4))?;
/// assert_eq!(r.radius_nt, 1.5e4);
/// assert!(RadialCorrection::from_ellipse(&f, RadialTarget::Radius(-1.0)).is_err());
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RadialTarget {
    /// `√(a b)`: the circle of the same area, so the map has determinant 1
    /// (the paper's method leaves the scale open; this is the neutral
    /// choice).
    GeometricMean,
    /// A given radius, nT (e.g. the reference field's cross-axial part).
    Radius(f64),
}

/// The paper's radial correction: the affine map that takes the fitted
/// ellipse onto a centred circle, `p ↦ W (p − c)` with `W = ρ N^{1/2}`
/// (symmetric, so it adds no rotation about the tool axis).
///
/// **Known weakness**: an ellipse determines the soft-iron x–y block only up
/// to an overall scale (and a rotation, which `W` symmetric fixes to none):
/// the radius `ρ` is a *choice*. With [`RadialTarget::GeometricMean`] a
/// soft-iron block `S` leaves the corrected x–y readings scaled by
/// `√det S` — a 3 % scale error stays a 3 % error and biases the azimuth.
/// The joint fit ([`crate::joint`]) fixes the scale against the reference.
///
/// In the convention's form `B_true = S⁻¹ B_meas − b`, the map is
/// `S⁻¹ = W` and `b_xy = W c` ([`RadialCorrection::hard_iron_form`]).
///
/// ```
/// use magfix_fit::ellipse::RadialCorrection;
/// let id = RadialCorrection::identity();
/// assert_eq!(id.apply([3.0, 4.0]), [3.0, 4.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RadialCorrection {
    /// Ellipse centre `c`, nT.
    pub centre: [f64; 2],
    /// `W` (symmetric, positive definite).
    pub matrix: Matrix2<f64>,
    /// Radius `ρ` of the target circle, nT.
    pub radius_nt: f64,
}

impl RadialCorrection {
    /// No correction.
    ///
    /// ```
    /// # use magfix_fit::ellipse::RadialCorrection;
    /// assert_eq!(RadialCorrection::identity().centre, [0.0, 0.0]);
    /// ```
    pub fn identity() -> Self {
        Self {
            centre: [0.0, 0.0],
            matrix: Matrix2::identity(),
            radius_nt: f64::NAN,
        }
    }

    /// The map of `fit` onto the centred circle of radius chosen by `target`.
    ///
    /// Errors: [`FitError::InvalidInput`] for a non-positive or non-finite
    /// target radius.
    ///
    /// ```
    /// # use magfix_fit::ellipse::{fit_ellipse, RadialCorrection, RadialTarget};
    /// let pts: Vec<[f64; 2]> = (0..8).map(|k| { let u = k as f64 * 0.785; [500.0 + 2.1e4 * u.cos(), 2.0e4 * u.sin()] }).collect();
    /// let c = RadialCorrection::from_ellipse(&fit_ellipse(&pts)?, RadialTarget::Radius(1.0e4))?;
    /// let p = c.apply(pts[3]);
    /// assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - 1.0e4).abs() < 1e-6);
    /// # Ok::<(), magfix_fit::FitError>(())
    /// ```
    pub fn from_ellipse(fit: &EllipseFit, target: RadialTarget) -> Result<Self, FitError> {
        let rho = match target {
            RadialTarget::GeometricMean => fit.mean_radius_nt(),
            RadialTarget::Radius(r) => r,
        };
        if !(rho.is_finite() && rho > 0.0) {
            return Err(FitError::InvalidInput(format!(
                "target radius must be > 0 nT, got {rho}"
            )));
        }
        let eig = SymmetricEigen::new(fit.form);
        let v = eig.eigenvectors;
        let d = Matrix2::from_diagonal(&eig.eigenvalues.map(|l| rho * l.max(0.0).sqrt()));
        let w = v * d * v.transpose();
        let w = (w + w.transpose()) * 0.5;
        if !w.iter().all(|x| x.is_finite()) {
            return Err(FitError::NonFinite {
                what: "radial correction matrix".into(),
            });
        }
        Ok(Self {
            centre: fit.centre,
            matrix: w,
            radius_nt: rho,
        })
    }

    /// Corrects one (Bx, By) reading: `W (p − c)`.
    ///
    /// ```
    /// # use magfix_fit::ellipse::RadialCorrection;
    /// # use nalgebra::Matrix2;
    /// let c = RadialCorrection { centre: [100.0, 0.0], matrix: Matrix2::identity() * 2.0, radius_nt: 1.0 };
    /// assert_eq!(c.apply([101.0, 1.0]), [2.0, 2.0]);
    /// ```
    #[inline]
    pub fn apply(&self, bxy: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (bxy[0] - self.centre[0], bxy[1] - self.centre[1]);
        let w = &self.matrix;
        [
            w[(0, 0)] * dx + w[(0, 1)] * dy,
            w[(1, 0)] * dx + w[(1, 1)] * dy,
        ]
    }

    /// The sample with its (Bx, By) corrected; G and Bz unchanged.
    ///
    /// ```
    /// # use magfix_fit::ellipse::RadialCorrection;
    /// # use magfix_core::{Sample, Vector3};
    /// let c = RadialCorrection { centre: [100.0, 0.0], ..RadialCorrection::identity() };
    /// let s = c.apply_sample(&Sample::new(Vector3::z(), Vector3::new(100.0, 5.0, 7.0)));
    /// assert_eq!(s.b, Vector3::new(0.0, 5.0, 7.0));
    /// ```
    #[inline]
    pub fn apply_sample(&self, s: &Sample) -> Sample {
        let [x, y] = self.apply([s.b.x, s.b.y]);
        Sample::new(s.g, Vector3::new(x, y, s.b.z))
    }

    /// The same map as `(S⁻¹_xy, b_xy)` with `corrected = S⁻¹_xy p − b_xy`:
    /// `S⁻¹_xy = W`, `b_xy = W c`.
    ///
    /// ```
    /// # use magfix_fit::ellipse::RadialCorrection;
    /// let c = RadialCorrection { centre: [100.0, -50.0], ..RadialCorrection::identity() };
    /// let (w, b) = c.hard_iron_form();
    /// assert_eq!((w[(0, 0)], b[0], b[1]), (1.0, 100.0, -50.0));
    /// ```
    pub fn hard_iron_form(&self) -> (Matrix2<f64>, nalgebra::Vector2<f64>) {
        let b = self.matrix * nalgebra::Vector2::new(self.centre[0], self.centre[1]);
        (self.matrix, b)
    }
}

impl fmt::Display for EllipseFit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "centre ({:.1}, {:.1}) nT, semi-axes {:.1}/{:.1} nT, angle {:.2}°, rms {:.2} nT, n {}",
            self.centre[0],
            self.centre[1],
            self.semi_major_nt,
            self.semi_minor_nt,
            self.angle_rad.to_degrees(),
            self.rms_residual_nt,
            self.n
        )
    }
}
