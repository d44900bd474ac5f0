//! The physical checks a fitted ellipse must pass, their thresholds
//! ([`EllipseChecks`]) and the typed reasons for a rejection.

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
#[non_exhaustive]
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
