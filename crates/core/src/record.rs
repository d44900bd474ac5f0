use nalgebra::Vector3;

/// One triaxial reading: gravity `g` (g or m/s², any consistent unit) and the
/// magnetic field `b` (nT), both resolved on the tool axes.
///
/// ```
/// use magfix_core::{Sample, Vector3};
/// let s = Sample::new(Vector3::new(0.0, 0.0, 1.0), Vector3::new(20_000.0, 0.0, 40_000.0));
/// assert_eq!(s.g.z, 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Gravity on the tool axes.
    pub g: Vector3<f64>,
    /// Magnetic field on the tool axes, nT.
    pub b: Vector3<f64>,
}

impl Sample {
    /// A sample from its two vectors.
    ///
    /// ```
    /// # use magfix_core::{Sample, Vector3};
    /// let s = Sample::new(Vector3::z(), Vector3::x());
    /// assert_eq!(s.b.x, 1.0);
    /// ```
    pub fn new(g: Vector3<f64>, b: Vector3<f64>) -> Self {
        Self { g, b }
    }

    /// `true` when all six components are finite.
    ///
    /// ```
    /// # use magfix_core::{Sample, Vector3};
    /// assert!(!Sample::new(Vector3::new(f64::NAN, 0.0, 1.0), Vector3::x()).is_finite());
    /// ```
    pub fn is_finite(&self) -> bool {
        self.g.iter().chain(self.b.iter()).all(|v| v.is_finite())
    }
}

/// A typed survey record: one row of a survey file.
///
/// `row` is the 0-based index of the data row in its file (header excluded), so
/// every stage can report which input row a diagnostic is about. `station` is a
/// dense id assigned by the reader to each distinct station label; samples that
/// share it are repeated readings at one attitude.
///
/// ```
/// use magfix_core::{Sample, SurveyRecord, Vector3};
/// let r = SurveyRecord {
///     row: 0,
///     station: Some(3),
///     md: Some(1520.0),
///     sample: Sample::new(Vector3::z(), Vector3::new(20_000.0, 0.0, 40_000.0)),
/// };
/// assert_eq!(r.station, Some(3));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurveyRecord {
    /// 0-based data row index in the input.
    pub row: usize,
    /// Station id (dense, assigned by the reader), when the input has stations.
    pub station: Option<u32>,
    /// Measured depth, when known (unit of the input file).
    pub md: Option<f64>,
    /// The readings.
    pub sample: Sample,
}
