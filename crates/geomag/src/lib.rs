//! # magfix-geomag
//!
//! The geomagnetic reference field for magfix: the **World Magnetic Model 2025**
//! (WMM2025, degree 12, valid 2025.0–2030.0) and the **International
//! Geomagnetic Reference Field, 14th generation** (IGRF-14, degree 13, valid
//! 1900.0–2030.0).
//!
//! The coefficient files are compiled into the crate (`include_str!`) and parsed
//! once, on first use; nothing is read from disk at run time. Inputs are WGS84
//! geodetic latitude, longitude and height above the ellipsoid; outputs are the
//! seven usual field elements in the local geodetic north-east-down frame,
//! the frame of the project's conventions (dip positive down, declination
//! positive east).
//!
//! ```
//! use magfix_geomag::{decimal_year, field, GeodeticPoint, Model};
//!
//! let t = decimal_year(2025, 1, 1)?; // 2025.0
//! let p = GeodeticPoint { lat_deg: 80.0, lon_deg: 0.0, height_m: 0.0 };
//! let f = field(Model::Wmm2025, p, t)?;
//! // NOAA's first WMM2025 test value: F = 55178.5 nT, I = 83.21°, D = 1.28°.
//! assert!((f.total_nt - 55178.5).abs() < 0.1);
//! assert!((f.dip_deg - 83.21).abs() < 0.01);
//! assert!((f.declination_deg - 1.28).abs() < 0.01);
//! # Ok::<(), magfix_geomag::GeomagError>(())
//! ```
//!
//! Method: geodetic → geocentric on the WGS84 ellipsoid (a = 6378.137 km,
//! f = 1/298.257223563), spherical-harmonic synthesis of the internal field
//! with Schmidt semi-normalised associated Legendre functions at reference
//! radius 6371.2 km, then rotation of the north and down components by the
//! difference between geodetic and geocentric latitude. The east component
//! uses Pₙᵐ/cos φ′ from its own recursion, so it is finite at the poles.
#![warn(unreachable_pub)]
#![warn(missing_docs)]

mod coeffs;
mod synth;

use std::fmt;
use std::str::FromStr;
use std::sync::OnceLock;

use serde::Serialize;

use coeffs::{ShcCoefficients, WmmCoefficients};

/// The embedded NOAA WMM2025 coefficient file (see `data/README.md`).
pub(crate) const WMM2025_COF: &str = include_str!("../data/WMM2025.COF");
/// The embedded IAGA IGRF-14 coefficient file (see `data/README.md`).
pub(crate) const IGRF14_SHC: &str = include_str!("../data/IGRF14.shc");

/// Lowest accepted height above the WGS84 ellipsoid, m (deepest wells are
/// ~12 km below the surface; WMM itself is specified from −1 km).
///
/// ```
/// use magfix_geomag::{field, GeodeticPoint, GeomagError, Model, MIN_HEIGHT_M};
/// assert!(field(Model::Igrf14, GeodeticPoint::new(60.0, 5.0, MIN_HEIGHT_M), 2020.0).is_ok());
/// let deeper = GeodeticPoint::new(60.0, 5.0, MIN_HEIGHT_M - 1.0);
/// assert!(matches!(field(Model::Igrf14, deeper, 2020.0), Err(GeomagError::HeightOutOfRange(_))));
/// ```
pub const MIN_HEIGHT_M: f64 = -10_000.0;
/// Highest accepted height above the WGS84 ellipsoid, m (WMM is specified to
/// 850 km; both models remain internal-field models up to ~1000 km).
///
/// ```
/// use magfix_geomag::{field, GeodeticPoint, GeomagError, Model, MAX_HEIGHT_M};
/// let top = field(Model::Wmm2025, GeodeticPoint::new(60.0, 5.0, MAX_HEIGHT_M), 2026.0)?;
/// let ground = field(Model::Wmm2025, GeodeticPoint::new(60.0, 5.0, 0.0), 2026.0)?;
/// // A dipole field falls as r⁻³: ((6371 + 1000) / 6371)³ ≈ 1.6.
/// assert!(top.total_nt < ground.total_nt / 1.4);
/// let higher = GeodeticPoint::new(60.0, 5.0, MAX_HEIGHT_M + 1.0);
/// assert!(matches!(field(Model::Wmm2025, higher, 2026.0), Err(GeomagError::HeightOutOfRange(_))));
/// # Ok::<(), magfix_geomag::GeomagError>(())
/// ```
pub const MAX_HEIGHT_M: f64 = 1_000_000.0;

/// A geomagnetic main-field model.
///
/// Parses from `"wmm2025"` or `"igrf14"` (case-insensitive) and displays as
/// `WMM2025` / `IGRF14`, which parse back; serialises as the lower-case id.
///
/// ```
/// use magfix_geomag::Model;
///
/// let m: Model = "IGRF14".parse()?;
/// assert_eq!(m, Model::Igrf14);
/// assert_eq!(m.to_string(), "IGRF14");
/// assert_eq!(m.id(), "igrf14");
/// assert_eq!(Model::Wmm2025.valid_range(), (2025.0, 2030.0));
/// assert!("wmm2020".parse::<Model>().is_err());
/// # Ok::<(), magfix_geomag::GeomagError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Model {
    /// World Magnetic Model 2025 (NOAA NCEI / BGS), degree 12, 2025.0–2030.0.
    Wmm2025,
    /// International Geomagnetic Reference Field, 14th generation (IAGA),
    /// degree 13 (10 before 2000), 1900.0–2030.0; 2025–2030 is its forecast.
    Igrf14,
}

impl Model {
    /// Both models, in a fixed order.
    ///
    /// ```
    /// use magfix_geomag::Model;
    /// assert_eq!(Model::ALL.len(), 2);
    /// for m in Model::ALL {
    ///     assert_eq!(m.id().parse::<Model>()?, m);
    /// }
    /// # Ok::<(), magfix_geomag::GeomagError>(())
    /// ```
    pub const ALL: [Model; 2] = [Model::Wmm2025, Model::Igrf14];

    /// Closed interval of decimal years in which the model is defined.
    ///
    /// ```
    /// use magfix_geomag::{field, GeodeticPoint, Model};
    /// let (start, end) = Model::Igrf14.valid_range();
    /// assert_eq!((start, end), (1900.0, 2030.0));
    /// let p = GeodeticPoint::new(45.0, 10.0, 0.0);
    /// assert!(field(Model::Igrf14, p, end).is_ok()); // closed interval
    /// assert!(field(Model::Igrf14, p, end + 0.01).is_err());
    /// ```
    #[must_use]
    pub const fn valid_range(self) -> (f64, f64) {
        match self {
            Model::Wmm2025 => (2025.0, 2030.0),
            Model::Igrf14 => (1900.0, 2030.0),
        }
    }

    /// Lower-case identifier used on the command line and in JSON.
    ///
    /// ```
    /// use magfix_geomag::Model;
    /// assert_eq!(Model::Wmm2025.id(), "wmm2025");
    /// assert_eq!(Model::Wmm2025.id().to_uppercase(), Model::Wmm2025.to_string());
    /// ```
    #[must_use]
    pub const fn id(self) -> &'static str {
        match self {
            Model::Wmm2025 => "wmm2025",
            Model::Igrf14 => "igrf14",
        }
    }

    /// Maximum spherical-harmonic degree of the model.
    ///
    /// ```
    /// use magfix_geomag::Model;
    /// assert_eq!((Model::Wmm2025.degree(), Model::Igrf14.degree()), (12, 13));
    /// ```
    #[must_use]
    pub const fn degree(self) -> usize {
        match self {
            Model::Wmm2025 => 12,
            Model::Igrf14 => 13,
        }
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Model::Wmm2025 => "WMM2025",
            Model::Igrf14 => "IGRF14",
        })
    }
}

impl FromStr for Model {
    type Err = GeomagError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.eq_ignore_ascii_case("wmm2025") {
            Ok(Model::Wmm2025)
        } else if s.eq_ignore_ascii_case("igrf14") {
            Ok(Model::Igrf14)
        } else {
            Err(GeomagError::UnknownModel(s.to_owned()))
        }
    }
}

/// A point given in WGS84 geodetic coordinates.
///
/// ```
/// use magfix_geomag::GeodeticPoint;
///
/// // A well site in the North Sea, rig floor 30 m above the ellipsoid.
/// let p = GeodeticPoint { lat_deg: 58.5, lon_deg: 1.75, height_m: 30.0 };
/// assert_eq!(p, GeodeticPoint::new(58.5, 1.75, 30.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GeodeticPoint {
    /// Geodetic latitude, degrees north, in [−90, 90].
    pub lat_deg: f64,
    /// Longitude, degrees east, in [−360, 360] (any convention: −180..180 or 0..360).
    pub lon_deg: f64,
    /// Height above the WGS84 ellipsoid, m, in [[`MIN_HEIGHT_M`], [`MAX_HEIGHT_M`]].
    /// Note: this is not height above mean sea level (they differ by the geoid
    /// undulation, up to ~±100 m, i.e. a few nT at most).
    pub height_m: f64,
}

impl GeodeticPoint {
    /// Builds a point (no validation here; [`field`] validates).
    ///
    /// ```
    /// use magfix_geomag::{field, GeodeticPoint, GeomagError, Model};
    /// let p = GeodeticPoint::new(91.0, 0.0, 0.0); // accepted here...
    /// assert_eq!(p.lat_deg, 91.0);
    /// // ...rejected by `field`.
    /// assert_eq!(field(Model::Igrf14, p, 2020.0), Err(GeomagError::LatitudeOutOfRange(91.0)));
    /// ```
    #[must_use]
    pub const fn new(lat_deg: f64, lon_deg: f64, height_m: f64) -> Self {
        GeodeticPoint {
            lat_deg,
            lon_deg,
            height_m,
        }
    }
}

/// The geomagnetic main-field elements at one place and time, in the local
/// geodetic north-east-down frame.
///
/// Declination is undefined where the horizontal field vanishes (the magnetic
/// poles) and meaningless at the geographic poles (it then refers to the
/// meridian of the given longitude); it is still returned as a number there.
///
/// ```
/// use magfix_geomag::{field, GeodeticPoint, Model};
/// let f = field(Model::Wmm2025, GeodeticPoint::new(58.5, 1.75, 30.0), 2026.0)?;
/// assert_eq!((f.model, f.decimal_year), (Model::Wmm2025, 2026.0));
/// // The derived elements follow from X, Y, Z (to rounding).
/// assert!((f.north_nt.hypot(f.east_nt) - f.horizontal_nt).abs() < 1e-6);
/// assert!((f.horizontal_nt.hypot(f.down_nt) - f.total_nt).abs() < 1e-6);
/// assert!((f.down_nt.atan2(f.horizontal_nt).to_degrees() - f.dip_deg).abs() < 1e-9);
/// assert!((f.east_nt.atan2(f.north_nt).to_degrees() - f.declination_deg).abs() < 1e-9);
/// // North Sea: a steep (~72°) dip, field near 50 000 nT.
/// assert!(f.dip_deg > 65.0 && f.dip_deg < 80.0);
/// assert!(f.total_nt > 45_000.0 && f.total_nt < 55_000.0);
/// # Ok::<(), magfix_geomag::GeomagError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FieldElements {
    /// X: northward component, nT.
    pub north_nt: f64,
    /// Y: eastward component, nT.
    pub east_nt: f64,
    /// Z: downward component, nT.
    pub down_nt: f64,
    /// H = √(X² + Y²), nT.
    pub horizontal_nt: f64,
    /// F = √(X² + Y² + Z²), nT.
    pub total_nt: f64,
    /// I (inclination, dip) = atan2(Z, H), degrees, positive down.
    pub dip_deg: f64,
    /// D (declination) = atan2(Y, X), degrees, positive east of true north.
    pub declination_deg: f64,
    /// Model that produced the values.
    pub model: Model,
    /// Decimal year at which the model was evaluated.
    pub decimal_year: f64,
}

/// Errors of this crate.
///
/// ```
/// use magfix_geomag::{decimal_year, field, GeodeticPoint, GeomagError, Model};
/// let err = field(Model::Igrf14, GeodeticPoint::new(0.0, 400.0, 0.0), 2020.0).unwrap_err();
/// assert_eq!(err, GeomagError::LongitudeOutOfRange(400.0));
/// assert_eq!(err.to_string(), "longitude 400° is outside [-360, 360]");
/// assert!(matches!(decimal_year(2025, 13, 1), Err(GeomagError::InvalidDate { month: 13, .. })));
/// assert!(matches!("wmm".parse::<Model>(), Err(GeomagError::UnknownModel(_))));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeomagError {
    /// The date is outside the model's validity.
    #[error(
        "decimal year {decimal_year} is outside the validity of {model} ({start:.1} to {end:.1})"
    )]
    DateOutOfRange {
        /// Model asked for.
        model: Model,
        /// Requested decimal year.
        decimal_year: f64,
        /// First valid decimal year.
        start: f64,
        /// Last valid decimal year.
        end: f64,
    },
    /// Latitude outside [−90°, 90°].
    #[error("latitude {0}° is outside [-90, 90]")]
    LatitudeOutOfRange(f64),
    /// Longitude outside [−360°, 360°].
    #[error("longitude {0}° is outside [-360, 360]")]
    LongitudeOutOfRange(f64),
    /// Height outside [[`MIN_HEIGHT_M`], [`MAX_HEIGHT_M`]].
    #[error(
        "height {0} m above the ellipsoid is outside the supported range -10000 m to 1000000 m"
    )]
    HeightOutOfRange(f64),
    /// An input was NaN or infinite.
    #[error("{0} is not a finite number")]
    NonFinite(&'static str),
    /// A calendar date that does not exist.
    #[error("invalid calendar date {year:04}-{month:02}-{day:02}")]
    InvalidDate {
        /// Year.
        year: i32,
        /// Month (1–12 expected).
        month: u32,
        /// Day of month.
        day: u32,
    },
    /// A model name that is not known.
    #[error("unknown geomagnetic model '{0}': expected 'wmm2025' or 'igrf14'")]
    UnknownModel(String),
    /// The embedded coefficient data did not parse (a build defect; the crate's
    /// unit tests parse both files, so a released build cannot produce this).
    #[error("embedded {model} coefficient data is malformed (line {line}): {reason}")]
    CoefficientData {
        /// Model whose data failed.
        model: Model,
        /// 1-based line number, 0 when the whole file was checked.
        line: usize,
        /// What was wrong.
        reason: String,
    },
}

fn wmm() -> Result<&'static WmmCoefficients, GeomagError> {
    static WMM: OnceLock<Result<WmmCoefficients, GeomagError>> = OnceLock::new();
    WMM.get_or_init(|| coeffs::parse_cof(WMM2025_COF, Model::Wmm2025, 12, 2025.0))
        .as_ref()
        .map_err(Clone::clone)
}

fn igrf() -> Result<&'static ShcCoefficients, GeomagError> {
    static IGRF: OnceLock<Result<ShcCoefficients, GeomagError>> = OnceLock::new();
    let (start, end) = Model::Igrf14.valid_range();
    IGRF.get_or_init(|| coeffs::parse_shc(IGRF14_SHC, Model::Igrf14, 13, start, end))
        .as_ref()
        .map_err(Clone::clone)
}

/// Computes the main geomagnetic field of `model` at `point` and decimal year
/// `decimal_year` (see [`decimal_year`]).
///
/// # Errors
///
/// [`GeomagError::NonFinite`] for a NaN or infinite input,
/// [`GeomagError::LatitudeOutOfRange`] outside [−90, 90],
/// [`GeomagError::LongitudeOutOfRange`] outside [−360, 360],
/// [`GeomagError::HeightOutOfRange`] outside [[`MIN_HEIGHT_M`], [`MAX_HEIGHT_M`]],
/// [`GeomagError::DateOutOfRange`] outside [`Model::valid_range`] (checked in
/// this order). [`GeomagError::CoefficientData`] cannot occur in a build whose
/// unit tests pass (they parse both embedded files).
///
/// ```
/// use magfix_geomag::{field, GeodeticPoint, GeomagError, Model};
///
/// let p = GeodeticPoint::new(0.0, 120.0, 0.0);
/// let f = field(Model::Igrf14, p, 2000.0)?;
/// assert!(f.down_nt < 0.0); // field points up south of the dip equator here
/// assert!((f.horizontal_nt.hypot(f.down_nt) - f.total_nt).abs() < 1e-6);
///
/// let err = field(Model::Wmm2025, p, 2024.5).unwrap_err();
/// assert!(matches!(err, GeomagError::DateOutOfRange { model: Model::Wmm2025, .. }));
/// assert!(err.to_string().contains("WMM2025"));
/// # Ok::<(), GeomagError>(())
/// ```
pub fn field(
    model: Model,
    point: GeodeticPoint,
    decimal_year: f64,
) -> Result<FieldElements, GeomagError> {
    let GeodeticPoint {
        lat_deg,
        lon_deg,
        height_m,
    } = point;
    for (v, what) in [
        (lat_deg, "latitude"),
        (lon_deg, "longitude"),
        (height_m, "height"),
        (decimal_year, "decimal year"),
    ] {
        if !v.is_finite() {
            return Err(GeomagError::NonFinite(what));
        }
    }
    if !(-90.0..=90.0).contains(&lat_deg) {
        return Err(GeomagError::LatitudeOutOfRange(lat_deg));
    }
    if !(-360.0..=360.0).contains(&lon_deg) {
        return Err(GeomagError::LongitudeOutOfRange(lon_deg));
    }
    if !(MIN_HEIGHT_M..=MAX_HEIGHT_M).contains(&height_m) {
        return Err(GeomagError::HeightOutOfRange(height_m));
    }
    let (start, end) = model.valid_range();
    if !(start..=end).contains(&decimal_year) {
        return Err(GeomagError::DateOutOfRange {
            model,
            decimal_year,
            start,
            end,
        });
    }

    let coef = match model {
        Model::Wmm2025 => wmm()?.at(decimal_year),
        Model::Igrf14 => igrf()?.at(decimal_year),
    };
    let lat = lat_deg.to_radians();
    let gc = synth::geodetic_to_geocentric(lat, height_m / 1000.0);
    let v = synth::synthesise(&coef, model.degree(), &gc, lon_deg.to_radians());
    let v = synth::to_geodetic(v, lat - gc.lat_rad);

    let horizontal = v.north.hypot(v.east);
    Ok(FieldElements {
        north_nt: v.north,
        east_nt: v.east,
        down_nt: v.down,
        horizontal_nt: horizontal,
        total_nt: horizontal.hypot(v.down),
        dip_deg: v.down.atan2(horizontal).to_degrees(),
        declination_deg: v.east.atan2(v.north).to_degrees(),
        model,
        decimal_year,
    })
}

fn is_leap(year: i32) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

/// Converts a Gregorian calendar date to a decimal year with NOAA's convention
/// (as in the WMM software): `year + (day_of_year − 1) / days_in_year`, i.e.
/// the instant 00:00 of that day.
///
/// So 1 January is exactly `year.0`, and 2027.5 (a date of NOAA's WMM2025 test
/// values) falls on 2 July 2027 at 12:00, which a calendar date cannot express:
/// `decimal_year(2027, 7, 2)` is 2027 + 182/365 = 2027.4986. NOAA's test values
/// are given as decimal years and are tested as such.
///
/// # Errors
///
/// [`GeomagError::InvalidDate`] for a month outside 1–12 or a day that the
/// month does not have (Gregorian leap years).
///
/// ```
/// use magfix_geomag::decimal_year;
///
/// assert_eq!(decimal_year(2025, 1, 1)?, 2025.0);
/// assert!((decimal_year(2027, 7, 2)? - (2027.0 + 182.0 / 365.0)).abs() < 1e-12);
/// assert!((decimal_year(2024, 12, 31)? - (2024.0 + 365.0 / 366.0)).abs() < 1e-12);
/// assert!(decimal_year(2025, 2, 29).is_err());
/// # Ok::<(), magfix_geomag::GeomagError>(())
/// ```
pub fn decimal_year(year: i32, month: u32, day: u32) -> Result<f64, GeomagError> {
    const DAYS: [u32; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    let invalid = GeomagError::InvalidDate { year, month, day };
    if !(1..=12).contains(&month) {
        return Err(invalid);
    }
    let leap = is_leap(year);
    let month_len = |m: u32| -> u32 {
        let base = DAYS[(m - 1) as usize];
        if m == 2 && leap { base + 1 } else { base }
    };
    if day < 1 || day > month_len(month) {
        return Err(invalid);
    }
    let day_of_year: u32 = (1..month).map(month_len).sum::<u32>() + day;
    let days_in_year = if leap { 366.0 } else { 365.0 };
    Ok(f64::from(year) + f64::from(day_of_year - 1) / days_in_year)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leap_years() {
        assert!(is_leap(2024) && is_leap(2000) && !is_leap(1900) && !is_leap(2025));
        assert_eq!(decimal_year(2024, 3, 1).unwrap(), 2024.0 + 60.0 / 366.0);
        assert_eq!(decimal_year(2025, 3, 1).unwrap(), 2025.0 + 59.0 / 365.0);
        assert!(decimal_year(2024, 2, 29).is_ok());
        assert!(decimal_year(1900, 2, 29).is_err());
        assert!(decimal_year(2025, 0, 1).is_err());
        assert!(decimal_year(2025, 13, 1).is_err());
        assert!(decimal_year(2025, 4, 31).is_err());
        assert!(decimal_year(2025, 4, 0).is_err());
    }

    #[test]
    fn lazily_parsed_statics_are_ok() {
        assert!(wmm().is_ok());
        assert!(igrf().is_ok());
    }
}
