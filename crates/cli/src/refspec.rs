//! The reference field as the commands take it — a field given as total and
//! dip, or a geomagnetic model evaluated at a place and date, with an
//! optional declination and grid convergence — and the field elements that
//! `magfix reference` reports. Shared by the `magfix` binary and the Python
//! binding, so both resolve a reference the same way.
//!
//! Values are taken as already range-checked ([`crate::opts`]); the errors
//! here are the combinations and the model's validity. Messages name no
//! command-line option: [`RefSpecError`]'s variants carry what a caller
//! needs to word them with its own option names.
//!
//! ```
//! use magfix_cli::refspec::ReferenceSpec;
//! let spec = ReferenceSpec { field_nt: Some(50_000.0), dip_deg: Some(65.0), ..Default::default() };
//! let resolved = spec.resolve()?.expect("a reference was given");
//! assert_eq!(resolved.reference.total_nt(), 50_000.0);
//! assert_eq!(resolved.description, "given: F 50000 nT, dip 65°");
//! // Nothing given: no reference.
//! assert!(ReferenceSpec::default().resolve()?.is_none());
//! # Ok::<(), magfix_cli::refspec::RefSpecError>(())
//! ```

use crate::opts::Date;
use magfix::core::{CoreError, Reference};
use magfix::geomag::{self, FieldElements, GeodeticPoint, GeomagError, Model};

/// Where the reference field comes from: either `field_nt` and `dip_deg`,
/// or `lat`, `lon` and `date` (with `altitude_m`, default 0, and `model`,
/// default [`default_model`]); `declination_deg` and
/// `grid_convergence_deg` need one of the two. All `None`: no reference.
///
/// ```
/// use magfix_cli::opts::DATE;
/// use magfix_cli::refspec::ReferenceSpec;
/// let spec = ReferenceSpec {
///     lat: Some(60.0), lon: Some(5.0), date: Some(DATE.parse("2026-06-01")?),
///     grid_convergence_deg: Some(1.5),
///     ..Default::default()
/// };
/// let r = spec.resolve().map_err(|e| e.to_string())?.expect("a reference").reference;
/// // The model gives the declination; the convergence is as given.
/// assert!(r.declination_deg().is_some());
/// assert_eq!(r.grid_convergence_deg(), Some(1.5));
/// # Ok::<(), String>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReferenceSpec {
    /// Total field, nT.
    pub field_nt: Option<f64>,
    /// Dip, degrees (positive down).
    pub dip_deg: Option<f64>,
    /// Geodetic latitude, degrees.
    pub lat: Option<f64>,
    /// Longitude, degrees.
    pub lon: Option<f64>,
    /// Date of the survey.
    pub date: Option<Date>,
    /// Height above the WGS84 ellipsoid, m (0 when `None`).
    pub altitude_m: Option<f64>,
    /// Geomagnetic model; `None` = [`default_model`] for the date.
    pub model: Option<Model>,
    /// Declination, degrees east (replaces the model's).
    pub declination_deg: Option<f64>,
    /// Grid convergence, degrees.
    pub grid_convergence_deg: Option<f64>,
}

/// A resolved reference and where it came from.
///
/// ```
/// use magfix_cli::refspec::ReferenceSpec;
/// let spec = ReferenceSpec { field_nt: Some(50_000.0), dip_deg: Some(65.0), ..Default::default() };
/// let r = spec.resolve()?.expect("a field was given");
/// assert_eq!((r.reference.total_nt(), r.reference.dip_deg()), (50_000.0, 65.0));
/// assert_eq!(r.description, "given: F 50000 nT, dip 65°");
/// // Nothing given: no reference.
/// assert!(ReferenceSpec::default().resolve()?.is_none());
/// # Ok::<(), magfix_cli::refspec::RefSpecError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// The reference field.
    pub reference: Reference,
    /// One line saying where it came from (e.g. `given: F 50000 nT, dip
    /// 65°`, or the model, place, date and its values).
    pub description: String,
}

/// Why a reference could not be resolved.
///
/// ```
/// use magfix_cli::refspec::{RefSpecError, ReferenceSpec};
/// // A field and a place at once.
/// let spec = ReferenceSpec { field_nt: Some(5e4), dip_deg: Some(65.0), lat: Some(1.0), ..Default::default() };
/// assert!(matches!(spec.resolve(), Err(RefSpecError::Ambiguous)));
/// // A declination with no field to go with it.
/// let spec = ReferenceSpec { declination_deg: Some(2.0), ..Default::default() };
/// assert!(matches!(spec.resolve(), Err(RefSpecError::OrientationWithoutField)));
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RefSpecError {
    /// Neither exactly total and dip nor exactly latitude, longitude and
    /// date (both, or one in part).
    #[error(
        "give the reference either as field and dip, or as latitude, longitude and date (not both, and not in part)"
    )]
    Ambiguous,
    /// A declination or grid convergence without a reference field.
    #[error("a declination or grid convergence needs a reference field")]
    OrientationWithoutField,
    /// The date is outside the validity of the model asked for.
    #[error("{date}: outside the validity of {model} ({start} to {end})")]
    DateOutsideModel {
        /// The date as given.
        date: String,
        /// The model.
        model: Model,
        /// First decimal year of its validity.
        start: f64,
        /// Last decimal year of its validity.
        end: f64,
    },
    /// The given total and dip are not a valid field.
    #[error(transparent)]
    Field(CoreError),
    /// The given declination is invalid.
    #[error(transparent)]
    Declination(CoreError),
    /// The given grid convergence is invalid.
    #[error(transparent)]
    GridConvergence(CoreError),
    /// The geomagnetic model could not be evaluated there.
    #[error("geomagnetic model {model} at lat {lat}, lon {lon}, {date}")]
    Model {
        /// The model.
        model: Model,
        /// Latitude, degrees.
        lat: f64,
        /// Longitude, degrees.
        lon: f64,
        /// The date as given.
        date: String,
        /// The model's error.
        #[source]
        source: GeomagError,
    },
    /// The model's field is not a valid reference (an internal error).
    #[error("the geomagnetic model gave an invalid field")]
    ModelField(#[source] CoreError),
}

/// The model used without `--model`: WMM2025 within its validity
/// (2025.0 to 2030.0, end excluded), IGRF-14 otherwise.
///
/// ```
/// use magfix::geomag::Model;
/// use magfix_cli::refspec::default_model;
/// assert_eq!(default_model(2026.0), Model::Wmm2025);
/// assert_eq!(default_model(2010.0), Model::Igrf14);
/// ```
pub fn default_model(decimal_year: f64) -> Model {
    let (start, end) = Model::Wmm2025.valid_range();
    if (start..end).contains(&decimal_year) {
        Model::Wmm2025
    } else {
        Model::Igrf14
    }
}

/// Evaluates a geomagnetic model (`None`: [`default_model`]) at a place and
/// date. A date outside the validity of the model asked for is
/// [`RefSpecError::DateOutsideModel`].
///
/// ```
/// use magfix_cli::opts::DATE;
/// use magfix_cli::refspec::model_field;
/// let fe = model_field(60.0, 5.0, &DATE.parse("2026-06-01")?, 0.0, None).map_err(|e| e.to_string())?;
/// assert!((40_000.0..60_000.0).contains(&fe.total_nt));
/// # Ok::<(), String>(())
/// ```
pub fn model_field(
    lat: f64,
    lon: f64,
    date: &Date,
    altitude_m: f64,
    model: Option<Model>,
) -> Result<FieldElements, RefSpecError> {
    let year = date.decimal_year;
    let model = model.unwrap_or_else(|| default_model(year));
    let (start, end) = model.valid_range();
    if !(start..=end).contains(&year) {
        return Err(RefSpecError::DateOutsideModel {
            date: date.text.clone(),
            model,
            start,
            end,
        });
    }
    geomag::field(model, GeodeticPoint::new(lat, lon, altitude_m), year).map_err(|source| {
        RefSpecError::Model {
            model,
            lat,
            lon,
            date: date.text.clone(),
            source,
        }
    })
}

impl ReferenceSpec {
    /// The reference, if one was given.
    ///
    /// ```
    /// use magfix_cli::refspec::ReferenceSpec;
    /// let spec = ReferenceSpec { field_nt: Some(48_000.0), dip_deg: Some(70.0), declination_deg: Some(-3.0), ..Default::default() };
    /// let r = spec.resolve()?.unwrap();
    /// assert_eq!(r.reference.declination_deg(), Some(-3.0));
    /// assert_eq!(r.description, "given: F 48000 nT, dip 70°; declination -3° given");
    /// # Ok::<(), magfix_cli::refspec::RefSpecError>(())
    /// ```
    pub fn resolve(&self) -> Result<Option<Resolved>, RefSpecError> {
        let (mut reference, mut description) = match (
            self.field_nt,
            self.dip_deg,
            self.lat,
            self.lon,
            self.date.as_ref(),
        ) {
            (Some(f), Some(d), None, None, None) => {
                let r = Reference::new(f, d).map_err(RefSpecError::Field)?;
                (r, format!("given: F {f} nT, dip {d}°"))
            }
            (None, None, Some(lat), Some(lon), Some(date)) => {
                let alt = self.altitude_m.unwrap_or(0.0);
                let fe = model_field(lat, lon, date, alt, self.model)?;
                let r = Reference::new(fe.total_nt, fe.dip_deg)
                    .and_then(|r| r.with_declination(fe.declination_deg))
                    .map_err(RefSpecError::ModelField)?;
                let desc = format!(
                    "{} at lat {lat}°, lon {lon}°, {alt} m, {}: F {:.1} nT, dip {:.4}°, declination {:.4}°",
                    fe.model, date.text, fe.total_nt, fe.dip_deg, fe.declination_deg
                );
                (r, desc)
            }
            (None, None, None, None, None) => {
                if self.declination_deg.is_some() || self.grid_convergence_deg.is_some() {
                    return Err(RefSpecError::OrientationWithoutField);
                }
                return Ok(None);
            }
            _ => return Err(RefSpecError::Ambiguous),
        };
        if let Some(d) = self.declination_deg {
            reference = reference
                .with_declination(d)
                .map_err(RefSpecError::Declination)?;
            description.push_str(&format!("; declination {d}° given"));
        }
        if let Some(c) = self.grid_convergence_deg {
            reference = reference
                .with_grid_convergence(c)
                .map_err(RefSpecError::GridConvergence)?;
            description.push_str(&format!("; grid convergence {c}°"));
        }
        Ok(Some(Resolved {
            reference,
            description,
        }))
    }
}

/// The field elements of `magfix reference --format json`, with the place
/// and date they are for.
///
/// ```
/// use magfix_cli::opts::DATE;
/// use magfix_cli::refspec::ReferenceReport;
/// let r = ReferenceReport::new(60.0, 5.0, &DATE.parse("2026-06-01")?, 0.0, None).map_err(|e| e.to_string())?;
/// assert_eq!(r.model, "wmm2025");
/// assert_eq!(r.date, "2026-06-01");
/// assert!((r.horizontal_nt.hypot(r.down_nt) - r.total_nt).abs() < 1e-6);
/// # Ok::<(), String>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReferenceReport {
    /// Total field, nT.
    pub total_nt: f64,
    /// Dip (inclination of the field), degrees, positive down.
    pub dip_deg: f64,
    /// Declination, degrees, positive east.
    pub declination_deg: f64,
    /// Horizontal intensity, nT.
    pub horizontal_nt: f64,
    /// North component, nT.
    pub north_nt: f64,
    /// East component, nT.
    pub east_nt: f64,
    /// Down component, nT.
    pub down_nt: f64,
    /// The model's id (`wmm2025`, `igrf14`).
    pub model: &'static str,
    /// The date as a decimal year.
    pub decimal_year: f64,
    /// The date as given.
    pub date: String,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Height above the WGS84 ellipsoid, m.
    pub altitude_m: f64,
}

impl ReferenceReport {
    /// Evaluates the model ([`model_field`]) and gathers the report.
    ///
    /// ```
    /// use magfix::geomag::Model;
    /// use magfix_cli::opts::DATE;
    /// use magfix_cli::refspec::{RefSpecError, ReferenceReport};
    /// // WMM2025 starts in 2025.
    /// let e = ReferenceReport::new(0.0, 0.0, &DATE.parse("2010-01-01")?, 0.0, Some(Model::Wmm2025)).unwrap_err();
    /// assert!(matches!(e, RefSpecError::DateOutsideModel { .. }));
    /// # Ok::<(), String>(())
    /// ```
    pub fn new(
        lat: f64,
        lon: f64,
        date: &Date,
        altitude_m: f64,
        model: Option<Model>,
    ) -> Result<Self, RefSpecError> {
        let fe = model_field(lat, lon, date, altitude_m, model)?;
        Ok(Self::from_elements(&fe, date, lat, lon, altitude_m))
    }

    /// The report of field elements already evaluated.
    ///
    /// ```
    /// use magfix_cli::opts::DATE;
    /// use magfix_cli::refspec::{model_field, ReferenceReport};
    /// let date = DATE.parse("2026-06-01")?;
    /// let fe = model_field(60.0, 5.0, &date, 0.0, None).map_err(|e| e.to_string())?;
    /// assert_eq!(ReferenceReport::from_elements(&fe, &date, 60.0, 5.0, 0.0).total_nt, fe.total_nt);
    /// # Ok::<(), String>(())
    /// ```
    pub fn from_elements(
        fe: &FieldElements,
        date: &Date,
        lat: f64,
        lon: f64,
        altitude_m: f64,
    ) -> Self {
        Self {
            total_nt: fe.total_nt,
            dip_deg: fe.dip_deg,
            declination_deg: fe.declination_deg,
            horizontal_nt: fe.horizontal_nt,
            north_nt: fe.north_nt,
            east_nt: fe.east_nt,
            down_nt: fe.down_nt,
            model: fe.model.id(),
            decimal_year: fe.decimal_year,
            date: date.text.clone(),
            lat_deg: lat,
            lon_deg: lon,
            altitude_m,
        }
    }
}
