use thiserror::Error;

/// Errors of the attitude core. Every one names what was wrong with the input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// A sensor value is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which quantity (e.g. `"G"`, `"B"`).
        what: &'static str,
    },
    /// The gravity vector has zero length: no inclination or toolface exists.
    #[error("gravity vector has zero length")]
    ZeroGravity,
    /// The magnetic vector has zero length: no azimuth or dip exists.
    #[error("magnetic vector has zero length")]
    ZeroField,
    /// A reference-field parameter is out of its physical range.
    #[error("invalid reference: {0}")]
    InvalidReference(String),
}
