use crate::{Column, CoreError, GUnit};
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

    /// Largest |G| of a survey reading, in standard gravities: a tool at
    /// rest reads 1 g; 10 g is beyond any survey accelerometer's range.
    ///
    /// ```
    /// assert_eq!(magfix_core::Sample::MAX_G_TOTAL_G, 10.0);
    /// ```
    pub const MAX_G_TOTAL_G: f64 = 10.0;

    /// Smallest |G| of a reading, in standard gravities: below 1 µg (a
    /// tenth of an accelerometer's noise floor) there is no reading, and the
    /// inclination is not defined.
    ///
    /// ```
    /// assert_eq!(magfix_core::Sample::MIN_G_TOTAL_G, 1e-6);
    /// ```
    pub const MIN_G_TOTAL_G: f64 = 1e-6;

    /// Largest |B| of a reading, nT: the Earth's field is below 70 000 nT
    /// and survey magnetometers saturate well below 10⁶ nT.
    ///
    /// ```
    /// assert_eq!(magfix_core::Sample::MAX_B_TOTAL_NT, 1e6);
    /// ```
    pub const MAX_B_TOTAL_NT: f64 = 1e6;

    /// Smallest |B| of a reading, nT: below 10⁻³ nT (a thousandth of a
    /// magnetometer's resolution) there is no reading, and the azimuth and
    /// dip are not defined.
    ///
    /// ```
    /// assert_eq!(magfix_core::Sample::MIN_B_TOTAL_NT, 1e-3);
    /// ```
    pub const MIN_B_TOTAL_NT: f64 = 1e-3;

    /// Checks that the reading is one a survey tool can produce: every
    /// component finite, `MIN_G_TOTAL_G ≤ |G| ≤ MAX_G_TOTAL_G` (in `unit`)
    /// and `MIN_B_TOTAL_NT ≤ |B| ≤ MAX_B_TOTAL_NT` (B in nT). The errors
    /// name the column: the non-finite one, or the largest component of the
    /// vector out of range; an exactly zero vector is
    /// [`CoreError::ZeroGravity`] or [`CoreError::ZeroField`].
    ///
    /// Within these bounds no norm, square or product of two readings can
    /// overflow or underflow.
    ///
    /// ```
    /// use magfix_core::{Column, CoreError, GUnit, Sample, Vector3};
    /// let ok = Sample::new(Vector3::new(0.0, 0.0, 9.81), Vector3::new(20_000.0, 0.0, 40_000.0));
    /// assert!(ok.check(GUnit::Mps2).is_ok());
    /// // 12 is 1.2 g in m/s² but 12 g read as g: beyond 10 g.
    /// let g12 = Sample { g: Vector3::new(0.0, 0.0, 12.0), ..ok };
    /// assert!(g12.check(GUnit::Mps2).is_ok() && g12.check(GUnit::G).is_err());
    /// let huge = Sample { g: Vector3::new(0.0, 0.0, 1e308), ..ok };
    /// assert!(matches!(huge.check(GUnit::G), Err(CoreError::OutOfRange { column: Column::Gz, .. })));
    /// let zero = Sample { g: Vector3::zeros(), ..ok };
    /// assert_eq!(zero.check(GUnit::G), Err(CoreError::ZeroGravity));
    /// let nan = Sample { b: Vector3::new(1.0, f64::NAN, 0.0), ..ok };
    /// assert!(matches!(nan.check(GUnit::G), Err(CoreError::NonFiniteReading { column: Column::By, .. })));
    /// ```
    pub fn check(&self, unit: GUnit) -> Result<(), CoreError> {
        for (i, v) in self.g.iter().chain(self.b.iter()).enumerate() {
            if !v.is_finite() {
                return Err(CoreError::NonFiniteReading {
                    column: Column::ALL[i],
                    value: *v,
                });
            }
        }
        self.check_g(unit)?;
        self.check_b()
    }

    /// The G half of [`Sample::check`] (G finite, assumed: the components
    /// are checked by `check`): `MIN_G_TOTAL_G ≤ |G| ≤ MAX_G_TOTAL_G` in
    /// `unit`.
    ///
    /// ```
    /// use magfix_core::{GUnit, Sample, Vector3};
    /// let s = Sample::new(Vector3::new(0.0, 0.0, 1000.0), Vector3::x());
    /// assert!(s.check_g(GUnit::Mg).is_ok() && s.check_g(GUnit::G).is_err());
    /// ```
    pub fn check_g(&self, unit: GUnit) -> Result<(), CoreError> {
        let one_g = unit.one_g();
        check_magnitude(
            &self.g,
            0,
            "G",
            Self::MIN_G_TOTAL_G * one_g,
            Self::MAX_G_TOTAL_G * one_g,
            unit.symbol(),
            CoreError::ZeroGravity,
        )
    }

    /// The B half of [`Sample::check`], B in nT:
    /// `MIN_B_TOTAL_NT ≤ |B| ≤ MAX_B_TOTAL_NT`.
    ///
    /// ```
    /// use magfix_core::{Sample, Vector3};
    /// let s = Sample::new(Vector3::z(), Vector3::new(0.0, 0.0, 2e6));
    /// assert!(s.check_b().is_err());
    /// ```
    pub fn check_b(&self) -> Result<(), CoreError> {
        check_magnitude(
            &self.b,
            3,
            "B",
            Self::MIN_B_TOTAL_NT,
            Self::MAX_B_TOTAL_NT,
            "nT",
            CoreError::ZeroField,
        )
    }
}

/// The magnitude of a finite vector, computed without overflow or
/// underflow (scaled by its largest component), and that component's index.
fn scaled_norm(v: &Vector3<f64>) -> (f64, usize) {
    let mut k = 0;
    for i in 1..3 {
        if v[i].abs() > v[k].abs() {
            k = i;
        }
    }
    let m = v[k].abs();
    if m == 0.0 {
        return (0.0, k);
    }
    let s = v / m;
    (m * s.norm(), k)
}

fn check_magnitude(
    v: &Vector3<f64>,
    first_column: usize,
    vector: &'static str,
    min: f64,
    max: f64,
    unit: &'static str,
    zero: CoreError,
) -> Result<(), CoreError> {
    // Fast path: the plain squared norm, when it lies inside the squared
    // bounds, cannot have overflowed or underflowed (both would put it
    // outside); anything else is decided on the scaled norm.
    let n2 = v.x * v.x + v.y * v.y + v.z * v.z;
    if n2 >= min * min && n2 <= max * max {
        return Ok(());
    }
    let (magnitude, k) = scaled_norm(v);
    if magnitude == 0.0 {
        return Err(zero);
    }
    if (min..=max).contains(&magnitude) {
        return Ok(());
    }
    Err(CoreError::OutOfRange {
        column: Column::ALL[first_column + k],
        value: v[k],
        vector,
        magnitude,
        min,
        max,
        unit,
    })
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
