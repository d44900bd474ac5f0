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

mod checks;
mod gaps;
mod mask;
mod radial;
mod result;
mod solve;

pub use checks::{
    EllipseChecks, EllipseRejection, GapSource, MIN_ELLIPSE_POINTS, MIN_NORMALISED_DISCRIMINANT,
};
pub(crate) use gaps::wrapped_toolfaces;
pub use gaps::{largest_angular_gap_about_deg, largest_toolface_gap_deg};
pub(crate) use mask::{check_mask, is_used};
pub use radial::{RadialCorrection, RadialTarget};
pub use result::EllipseFit;
pub(crate) use solve::{Shape, finish_ellipse_samples, fit_ellipse_samples_impl};
pub use solve::{fit_ellipse, fit_ellipse_checked, fit_ellipse_samples};
