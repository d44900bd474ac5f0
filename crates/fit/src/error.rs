//! Errors of the fitting crate.

use thiserror::Error;

/// Errors of magfix-fit. Every variant names what was wrong with the input
/// (or which quantity became non-finite), so a caller can report it.
///
/// ```
/// use magfix_fit::{ellipse::{fit_ellipse, EllipseRejection}, FitError};
/// let e = fit_ellipse(&[[0.0, 0.0]; 3]).unwrap_err();
/// assert_eq!(e, FitError::Ellipse(EllipseRejection::TooFewPoints { n: 3, min: 6 }));
/// assert_eq!(e.to_string(), "ellipse fit rejected: too few points for an ellipse: 3 < 6");
/// let mut pts: Vec<[f64; 2]> = (0..8).map(|k| { let u = k as f64 * 0.785; [2e4 * u.cos(), 2e4 * u.sin()] }).collect();
/// pts[2][1] = f64::NAN;
/// assert!(matches!(fit_ellipse(&pts), Err(FitError::NonFinite { .. })));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FitError {
    /// A value (input, residual, Jacobian entry, parameter) is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which quantity.
        what: String,
    },
    /// A vector or matrix has the wrong size.
    #[error("{what}: expected size {expected}, got {got}")]
    Dimension {
        /// Which quantity.
        what: String,
        /// The size the solver needs.
        expected: usize,
        /// The size it was given.
        got: usize,
    },
    /// Not enough data for the requested fit.
    #[error("too few {what}: need at least {needed}, got {got}")]
    TooFew {
        /// What is counted (e.g. `"stations"`).
        what: String,
        /// The minimum.
        needed: usize,
        /// What was given.
        got: usize,
    },
    /// An input or option is out of its valid range.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// An error of the attitude core (non-finite sensor, zero gravity, ...).
    #[error(transparent)]
    Core(#[from] magfix_core::CoreError),
    /// An ellipse (radial) fit was rejected; the value names the failed check.
    #[error("ellipse fit rejected: {0}")]
    Ellipse(#[from] crate::ellipse::EllipseRejection),
    /// The data do not determine the requested term (e.g. the axial offset
    /// from self-referenced, fixed-attitude data); `reason` says why and
    /// what would make it observable.
    #[error("not observable: {reason}")]
    Unobservable {
        /// Why, and what is needed.
        reason: String,
    },
    /// A numerical solver failed or found no minimum where one must be.
    #[error("solver failed: {0}")]
    Solver(String),
}
