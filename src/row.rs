//! One output row per input row: attitude, corrected B, QC and notes.

use magfix_core::{QcFlags, Vector3};
use std::fmt;

/// Notes attached to a row besides the QC checks: why a value is missing or
/// was left uncorrected.
///
/// ```
/// use magfix::RowNotes;
/// let n = RowNotes { azimuth_undefined: true, ..RowNotes::default() };
/// assert!(!n.is_empty());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct RowNotes {
    /// Inclination below the threshold: no azimuth.
    pub azimuth_undefined: bool,
    /// Short-collar correction forbidden at this azimuth: left uncorrected.
    pub short_collar_forbidden: bool,
    /// Short-collar correction in the caution band.
    pub short_collar_caution: bool,
    /// Excluded from the solve as an outlier station (MSA).
    pub station_excluded: bool,
    /// The group's x–y scale was held or only weakly determined (a rotation
    /// test on or near the joint fit's singular curve): its azimuth σ rests
    /// on the x–y scale prior ([`crate::CorrectOptions::xy_scale_sigma`];
    /// [`crate::Warning::ScaleNotObservable`], [`crate::Warning::ScaleWeaklyObservable`]).
    pub scale_prior: bool,
    /// The group's own fit rejected the interference shared with the other
    /// groups ([`crate::CorrectOptions::shared_interference`]): a field fixed in
    /// the earth frame (steel near the sensor at this bearing) or a change
    /// of the tool; its azimuth σ includes the unexplained field's share
    /// ([`crate::Warning::ExternalDisturbance`]).
    pub external_disturbance: bool,
}

impl RowNotes {
    /// `true` when no note is set.
    ///
    /// ```
    /// assert!(magfix::RowNotes::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        *self == RowNotes::default()
    }

    fn names(&self) -> impl Iterator<Item = &'static str> {
        [
            (self.azimuth_undefined, "azimuth_undefined"),
            (self.short_collar_forbidden, "short_collar_forbidden"),
            (self.short_collar_caution, "short_collar_caution"),
            (self.station_excluded, "station_excluded"),
            (self.scale_prior, "scale_prior"),
            (self.external_disturbance, "external_disturbance"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
    }
}

/// The `qc` cell of a row: the QC checks against the external reference
/// (`None` when there is none) and the notes.
///
/// Displayed as `pass`, or the failed checks and the notes joined by `;`; an
/// empty string when there is no reference and no note.
///
/// ```
/// use magfix::{RowNotes, RowQc};
/// use magfix::core::QcFlags;
/// let q = RowQc { checks: Some(QcFlags { dip: true, ..QcFlags::default() }), notes: RowNotes::default() };
/// assert_eq!(q.to_string(), "dip");
/// let q = RowQc { checks: None, notes: RowNotes { azimuth_undefined: true, ..RowNotes::default() } };
/// assert_eq!(q.to_string(), "azimuth_undefined");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct RowQc {
    /// QC checks; `None` without an external reference.
    pub checks: Option<QcFlags>,
    /// Notes.
    pub notes: RowNotes,
}

impl fmt::Display for RowQc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        let mut put = |f: &mut fmt::Formatter<'_>, s: &dyn fmt::Display| -> fmt::Result {
            if !first {
                f.write_str(";")?;
            }
            first = false;
            write!(f, "{s}")
        };
        if let Some(c) = &self.checks {
            if !c.is_pass() || self.notes.is_empty() {
                put(f, c)?;
            }
        }
        for n in self.notes.names() {
            put(f, &n)?;
        }
        Ok(())
    }
}

/// Which screening flagged a sample.
///
/// ```
/// use magfix::NoiseKind;
/// assert_eq!(NoiseKind::Dbscan.as_str(), "dbscan");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum NoiseKind {
    /// DBSCAN labelled it noise (isolated: a spike).
    Dbscan,
    /// Residual-based rejection after the fit (e.g. a burst DBSCAN took for a cluster).
    Residual,
}

impl NoiseKind {
    /// Stable lower-case name.
    ///
    /// ```
    /// assert_eq!(magfix::NoiseKind::Residual.as_str(), "residual");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            NoiseKind::Dbscan => "dbscan",
            NoiseKind::Residual => "residual",
        }
    }
}

/// The computed output of one input row (the columns `conventions.md` adds).
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// use magfix::core::{forward, Reference, SurveyRecord, TrueAttitude};
/// let r = Reference::new(50_000.0, 65.0)?;
/// let att = TrueAttitude { inc_deg: 30.0, azi_deg: 79.0, gtf_deg: 45.0 };
/// let rec = SurveyRecord { row: 0, station: None, md: None, sample: forward(&att, &r, 1.0) };
/// let opts = CorrectOptions { method: Method::None, reference: Some(r), ..CorrectOptions::default() };
/// let row = correct_group("g", &[rec], &opts)?.rows[0];
/// // Exact readings (no noise): attitude and field come back to rounding error.
/// assert!((row.inc_deg - 30.0).abs() < 1e-9 && (row.gtf_deg - 45.0).abs() < 1e-9);
/// assert!((row.azi_deg.unwrap() - 79.0).abs() < 1e-9);
/// assert_eq!(row.azi_deg, row.azi_raw_deg); // Method::None: no correction
/// assert!((row.b_total - 50_000.0).abs() < 1e-6 && (row.dip_deg - 65.0).abs() < 1e-9);
/// assert_eq!(row.azi_true_deg, None); // the reference has no declination
/// assert!(!row.noise && row.cluster.is_none());
/// assert_eq!(row.qc.to_string(), "pass");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RowResult {
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Magnetic azimuth from the uncorrected readings.
    pub azi_raw_deg: Option<f64>,
    /// Magnetic azimuth after correction.
    pub azi_deg: Option<f64>,
    /// True azimuth (when a declination is known).
    pub azi_true_deg: Option<f64>,
    /// Grid azimuth (when declination and grid convergence are known).
    pub azi_grid_deg: Option<f64>,
    /// Gravity toolface, degrees.
    pub gtf_deg: f64,
    /// Corrected magnetometer readings, nT.
    pub b_corr: Vector3<f64>,
    /// |G| of the readings (input unit).
    pub g_total: f64,
    /// |B| of the corrected readings, nT.
    pub b_total: f64,
    /// Dip of the corrected readings, degrees.
    pub dip_deg: f64,
    /// Screened out as an outlier.
    pub noise: bool,
    /// Screening cluster id (−1 for noise); `None` when no screening ran.
    pub cluster: Option<i32>,
    /// Why the row is noise, when it is.
    pub noise_kind: Option<NoiseKind>,
    /// The `qc` cell.
    pub qc: RowQc,
    /// 1σ of `azi_deg`, degrees, from a method that states one per station
    /// (MSA, short-collar): the correction's own uncertainty and this
    /// reading's noise. `None` where the method states none or the azimuth
    /// is undefined.
    pub azi_sigma_deg: Option<f64>,
}
