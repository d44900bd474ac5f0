//! The simulator's error type and the range checks that produce it.

/// Errors of the simulator: a parameter out of its range, or a request too
/// large.
///
/// ```
/// use magfix_sim::{simulate_rotation, RotationSpec, SimError};
/// let spec = RotationSpec { inc_deg: 0.0, ..RotationSpec::default() };
/// let err = simulate_rotation(&spec, 1).unwrap_err();
/// assert!(matches!(&err, SimError::Invalid(msg) if msg.contains("inclination")));
/// assert!(err.to_string().starts_with("invalid simulation parameter"));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A parameter is out of range; the message names it.
    #[error("invalid simulation parameter: {0}")]
    Invalid(String),
    /// The spec asks for more rows than [`MAX_ROWS`](super::MAX_ROWS) (`requested` saturates
    /// at `u128::MAX`).
    #[error("the simulation would have {requested} rows, more than the limit of {max}")]
    TooManyRows {
        /// Rows the spec asks for.
        requested: u128,
        /// [`MAX_ROWS`](super::MAX_ROWS).
        max: usize,
    },
    /// Bursts do not fit: `bursts × burst_len` exceeds the rows, so the
    /// bursts would overlap (and their count is unbounded work).
    #[error(
        "{bursts} bursts of {burst_len} samples need {} samples, more than the {rows} rows",
        (*bursts as u128) * (*burst_len as u128)
    )]
    TooManyBursts {
        /// Bursts asked for.
        bursts: usize,
        /// Samples per burst.
        burst_len: usize,
        /// Rows of the simulation.
        rows: usize,
    },
}

pub(crate) fn invalid<T>(msg: impl Into<String>) -> Result<T, SimError> {
    Err(SimError::Invalid(msg.into()))
}

pub(crate) fn within(name: &str, v: f64, lo: f64, hi: f64) -> Result<(), SimError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        invalid(format!("{name} must be within [{lo}, {hi}], got {v}"))
    }
}
