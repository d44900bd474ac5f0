//! The fitted ellipse ([`EllipseFit`]): its geometry, residuals and the
//! checks it is put to.

use super::checks::{EllipseChecks, EllipseRejection, GapSource, MIN_ELLIPSE_POINTS};
use nalgebra::Matrix2;
use std::fmt;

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
pub(super) fn tangent_distance(n: &Matrix2<f64>, dx: f64, dy: f64) -> Option<f64> {
    let nx = n[(0, 0)] * dx + n[(0, 1)] * dy;
    let ny = n[(1, 0)] * dx + n[(1, 1)] * dy;
    let g = (nx * nx + ny * ny).sqrt();
    let q = (dx * nx + dy * ny).max(0.0).sqrt();
    (g > 0.0).then(|| (q - 1.0) * q / g)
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
