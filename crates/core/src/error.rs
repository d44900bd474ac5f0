use thiserror::Error;

/// One of the six sensor columns of a survey record.
///
/// ```
/// use magfix_core::Column;
/// assert_eq!(Column::Gz.to_string(), "gz");
/// assert_eq!(Column::ALL.map(|c| c.index()), [0, 1, 2, 3, 4, 5]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Column {
    /// Gravity, x axis.
    Gx,
    /// Gravity, y axis.
    Gy,
    /// Gravity, z axis (along the tool, downhole).
    Gz,
    /// Magnetic field, x axis.
    Bx,
    /// Magnetic field, y axis.
    By,
    /// Magnetic field, z axis.
    Bz,
}

impl Column {
    /// The six columns in the order gx, gy, gz, bx, by, bz.
    ///
    /// ```
    /// assert_eq!(magfix_core::Column::ALL.len(), 6);
    /// ```
    pub const ALL: [Column; 6] = [
        Column::Gx,
        Column::Gy,
        Column::Gz,
        Column::Bx,
        Column::By,
        Column::Bz,
    ];

    /// Position in [`Column::ALL`] (gx 0 … bz 5).
    ///
    /// ```
    /// assert_eq!(magfix_core::Column::By.index(), 4);
    /// ```
    pub fn index(self) -> usize {
        self as usize
    }

    /// The column's conventional name (`gx` … `bz`, as in the CSV header).
    ///
    /// ```
    /// assert_eq!(magfix_core::Column::Bx.name(), "bx");
    /// ```
    pub fn name(self) -> &'static str {
        ["gx", "gy", "gz", "bx", "by", "bz"][self.index()]
    }
}

impl std::fmt::Display for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Errors of the attitude core. Every one names what was wrong with the input.
///
/// ```
/// use magfix_core::{Column, CoreError};
/// let e = CoreError::NonFiniteReading { column: Column::Bx, value: f64::NAN };
/// assert_eq!(e.to_string(), "bx is not a finite number (NaN)");
/// assert_eq!(e.column(), Some(Column::Bx));
/// assert_eq!(CoreError::ZeroGravity.column(), None);
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A sensor value is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which quantity (e.g. `"G"`, `"B"`).
        what: &'static str,
    },
    /// One component of a reading is NaN or infinite.
    #[error("{column} is not a finite number ({value})")]
    NonFiniteReading {
        /// The column.
        column: Column,
        /// Its value.
        value: f64,
    },
    /// The magnitude of a reading is outside what a survey tool can measure
    /// (see [`crate::Sample::check`]); `column` is its largest component.
    #[error(
        "{column} = {value:e}: |{vector}| = {magnitude:e} {unit} is outside the physical range [{min:e}, {max:e}] {unit} of a survey reading"
    )]
    OutOfRange {
        /// The largest component (in magnitude) of the vector.
        column: Column,
        /// Its value.
        value: f64,
        /// `"G"` or `"B"`.
        vector: &'static str,
        /// The vector's magnitude.
        magnitude: f64,
        /// Smallest magnitude accepted (same unit).
        min: f64,
        /// Largest magnitude accepted (same unit).
        max: f64,
        /// The unit of the magnitude (`g`, `mps2`, `nT`, …).
        unit: &'static str,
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

impl CoreError {
    /// The column the error is about, when it is about one.
    ///
    /// ```
    /// use magfix_core::{Column, CoreError};
    /// assert_eq!(CoreError::ZeroField.column(), None);
    /// ```
    pub fn column(&self) -> Option<Column> {
        match self {
            CoreError::NonFiniteReading { column, .. } | CoreError::OutOfRange { column, .. } => {
                Some(*column)
            }
            _ => None,
        }
    }
}
