//! The radial correction: the map of the fitted ellipse to a circle.

use super::result::EllipseFit;
use crate::FitError;
use magfix_core::Sample;
use nalgebra::{Matrix2, SymmetricEigen, Vector3};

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
