//! The correction pipeline (see the crate docs).

use crate::{InterferenceEstimate, SharedInterferenceSummary};
use magfix_cluster::ClusterError;
use magfix_core::{
    BUnit, CoreError, DEFAULT_MIN_INC_DEG, GUnit, QcFlags, QcTolerances, Reference, SurveyRecord,
    Vector3, azimuth_defined, azimuth_deg, field_components, tilt,
};
use magfix_fit::FitError;
use magfix_fit::lm::Termination;
use magfix_fit::msa::Estimability;
use std::fmt;

/// Which correction to run.
///
/// ```
/// use magfix::Method;
/// assert_eq!("short-collar".parse::<Method>(), Ok(Method::ShortCollar));
/// assert_eq!(Method::Paper.to_string(), "paper");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// magfix's best method for the data (the default).
    Auto,
    /// The source paper's method as published: DBSCAN → ellipse → single-axis MSA.
    Paper,
    /// Brooks multi-station analysis.
    Msa,
    /// Single-station axial (short-collar) correction.
    ShortCollar,
    /// No correction: attitude and QC only.
    None,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" | "default" => Ok(Method::Auto),
            "paper" => Ok(Method::Paper),
            "msa" => Ok(Method::Msa),
            "short-collar" | "short_collar" => Ok(Method::ShortCollar),
            "none" => Ok(Method::None),
            other => Err(format!(
                "unknown method '{other}' (expected auto, paper, msa, short-collar or none)"
            )),
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Method::Auto => "auto",
            Method::Paper => "paper",
            Method::Msa => "msa",
            Method::ShortCollar => "short-collar",
            Method::None => "none",
        })
    }
}

/// How DBSCAN's eps is chosen.
///
/// ```
/// use magfix::EpsChoice;
/// assert_eq!(EpsChoice::default(), EpsChoice::Auto);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub enum EpsChoice {
    /// Data-driven rule (see `magfix_cluster::auto_eps`).
    #[default]
    Auto,
    /// A fixed radius in nT.
    Fixed(f64),
}

/// Which terms Brooks MSA estimates.
///
/// ```
/// use magfix::MsaTermsChoice;
/// assert_eq!(MsaTermsChoice::default(), MsaTermsChoice::Biases);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MsaTermsChoice {
    /// Biases bx, by, bz.
    #[default]
    Biases,
    /// Biases and scale factors sx, sy, sz.
    BiasesAndScales,
    /// Biases, scale factors and the symmetric x–y cross-coupling sxy.
    BiasesScalesCross,
}

/// Options of a correction run.
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// let o = CorrectOptions::default();
/// assert_eq!(o.method, Method::Auto);
/// assert!(o.reference.is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectOptions {
    /// The correction method.
    pub method: Method,
    /// External reference field; `None` when not given.
    pub reference: Option<Reference>,
    /// DBSCAN eps.
    pub eps: EpsChoice,
    /// DBSCAN min_samples; `None` = the documented default rule.
    pub min_samples: Option<usize>,
    /// Unit of G; `None` = detect from the data.
    pub g_unit: Option<GUnit>,
    /// Unit of B; `None` = detect from the data (median |B| of the group,
    /// see [`BUnit::detect`]). Readings in µT or gauss are converted to nT
    /// before any stage: every nT figure of the output is nT.
    pub b_unit: Option<BUnit>,
    /// QC tolerances.
    pub tolerances: QcTolerances,
    /// Inclination (degrees) below which the azimuth is undefined.
    pub min_inc_deg: f64,
    /// Terms of Brooks MSA (`--method msa`; `auto` chooses its own).
    pub msa_terms: MsaTermsChoice,
    /// 1σ of the prior on the isotropic x–y soft-iron scale, as a fraction
    /// (default [`DEFAULT_XY_SCALE_SIGMA`], 3 %). Used only where a rotation
    /// test's attitude leaves the scale unobservable and the joint fit holds
    /// it at the ellipse's value ([`Warning::ScaleNotObservable`]): the
    /// azimuth's change over ±this fraction of the scale is folded into
    /// [`GroupSummary::azimuth_sigma_deg`]. Must be finite, in (0, 0.5].
    pub xy_scale_sigma: f64,
    /// The reference field's own uncertainty: the prior of the reference
    /// correction MSA estimates.
    pub reference_uncertainty: ReferenceUncertainty,
    /// Split a group where MSA finds a change of the axial interference
    /// ([`Warning::AxialChange`]) and correct each part as a run of its own,
    /// again split where a part has a change of its own (binary
    /// segmentation; the change-point test's threshold is the stop). The
    /// runs are in [`GroupOutcome::runs`], labelled `<group>#1`, `<group>#2`,
    /// … in input order. Default `false`: the change is only warned about.
    pub split_runs: bool,
    /// One tool at several attitudes (default `false`): the groups of a
    /// run share one hard-iron vector and one x–y soft-iron block, fitted
    /// across all of them ([`correct_groups`]), each group keeping its own
    /// attitude, screening and QC; each summary then holds the shared fit
    /// and the test that the groups agree with it
    /// ([`GroupSummary::shared_interference`]). Applies to the default
    /// method on rotation tests only ([`PipelineError::SharedNotApplicable`]
    /// elsewhere).
    pub shared_interference: bool,
}

/// How far the reference field may be from the true one: the Gaussian prior
/// of the reference correction (ΔF, ΔD) that Brooks MSA estimates with the
/// interference terms.
///
/// ```
/// use magfix::ReferenceUncertainty;
/// use magfix::fit::owsg::ReferenceKind;
/// let u = ReferenceUncertainty::default();
/// assert_eq!(u, ReferenceUncertainty::Owsg(ReferenceKind::StandardModel));
/// assert_eq!(u.prior().map(|p| p.sigma_total_nt), Some(88.0));
/// assert!(ReferenceUncertainty::Exact.prior().is_none());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReferenceUncertainty {
    /// The reference is taken as exact: no reference correction.
    Exact,
    /// The OWSG magnitudes of a kind of reference (the default: a standard
    /// model, 88 nT and 0.14°).
    Owsg(magfix_fit::owsg::ReferenceKind),
    /// 1σ given by the user.
    Given(magfix_fit::owsg::ReferencePrior),
}

impl Default for ReferenceUncertainty {
    fn default() -> Self {
        ReferenceUncertainty::Owsg(magfix_fit::owsg::ReferenceKind::StandardModel)
    }
}

impl ReferenceUncertainty {
    /// The prior, `None` for an exact reference.
    ///
    /// ```
    /// # use magfix::ReferenceUncertainty;
    /// # use magfix::fit::owsg::ReferenceKind;
    /// assert!(ReferenceUncertainty::Owsg(ReferenceKind::Ifr1).prior().is_some());
    /// ```
    pub fn prior(&self) -> Option<magfix_fit::owsg::ReferencePrior> {
        match self {
            ReferenceUncertainty::Exact => None,
            ReferenceUncertainty::Owsg(k) => Some(k.prior()),
            ReferenceUncertainty::Given(p) => Some(*p),
        }
    }

    /// Where the prior comes from, in words (for summaries).
    ///
    /// ```
    /// # use magfix::ReferenceUncertainty;
    /// assert!(ReferenceUncertainty::default().source().contains("OWSG"));
    /// ```
    pub fn source(&self) -> String {
        use magfix_fit::owsg::ReferenceKind;
        match self {
            ReferenceUncertainty::Exact => "exact (no reference correction)".into(),
            ReferenceUncertainty::Owsg(ReferenceKind::StandardModel) => {
                "OWSG standard model (MWD+SRGM+AX: MFI-OS 88 nT, MDI-OS 0.14°)".into()
            }
            ReferenceUncertainty::Owsg(ReferenceKind::Ifr1) => {
                "OWSG IFR1 (MWD+IFR1+AX: MFI-CI ⊕ MFI-OI 30.0 nT, MDI-CI ⊕ MDI-OI 0.067°)".into()
            }
            ReferenceUncertainty::Owsg(ReferenceKind::Ifr2) => {
                "OWSG IFR2 (MWD+IFR2+AX+SAG: MFI-CI ⊕ MFI-OI 30.0 nT, MDI-CI ⊕ MDI-OI 0.054°)"
                    .into()
            }
            ReferenceUncertainty::Given(_) => "given by the user".into(),
        }
    }
}

/// Default [`CorrectOptions::xy_scale_sigma`]: 0.03 (3 %, 1σ). The held value
/// is the ellipse's area-preserving circle, whose error is the soft iron's
/// isotropic x–y part `√det S_xy − 1`. Drill-string soft iron seen by an MWD
/// magnetometer in non-magnetic collars is typically of order 1 % and rarely
/// beyond several percent (the correction's own design case,
/// `S ≈ diag(1.03, 1.02)`, has 2.5 %; the repository's simulated tools use
/// 0–3 %): 3 % at 1σ covers 2.5 % within 1σ and 9 % within 3σ. Set it from a
/// calibration of the tool where one exists.
///
/// ```
/// assert_eq!(magfix::DEFAULT_XY_SCALE_SIGMA, magfix::CorrectOptions::default().xy_scale_sigma);
/// ```
pub const DEFAULT_XY_SCALE_SIGMA: f64 = 0.03;

/// Which QC tolerance an [`OptionsError`] is about.
///
/// ```
/// use magfix::Tolerance;
/// assert_eq!(Tolerance::B.unit(), "nT");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tolerance {
    /// |G − 1 g|, milli-g.
    G,
    /// |B − F|, nT.
    B,
    /// |dip − D|, degrees.
    Dip,
}

impl Tolerance {
    /// The tolerance's unit.
    ///
    /// ```
    /// assert_eq!(magfix::Tolerance::G.unit(), "mg");
    /// ```
    pub fn unit(self) -> &'static str {
        match self {
            Tolerance::G => "mg",
            Tolerance::B => "nT",
            Tolerance::Dip => "degrees",
        }
    }
}

impl fmt::Display for Tolerance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Tolerance::G => "G-total",
            Tolerance::B => "B-total",
            Tolerance::Dip => "dip",
        })
    }
}

/// An option of [`CorrectOptions`] outside its valid range (see
/// [`CorrectOptions::validate`]). The messages name the quantity, never a
/// command-line flag.
///
/// ```
/// use magfix::{CorrectOptions, OptionsError, Tolerance};
/// let mut o = CorrectOptions::default();
/// o.tolerances.b_nt = -300.0;
/// assert_eq!(o.validate(), Err(OptionsError::Tolerance { which: Tolerance::B, value: -300.0 }));
/// assert_eq!(o.validate().unwrap_err().to_string(),
///            "the B-total QC tolerance must be a positive finite number of nT, got -300");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptionsError {
    /// A QC tolerance is not a positive finite number.
    #[error("the {which} QC tolerance must be a positive finite number of {}, got {value}", .which.unit())]
    Tolerance {
        /// Which tolerance.
        which: Tolerance,
        /// The value given.
        value: f64,
    },
    /// The azimuth's inclination threshold is outside [0, 90) degrees.
    #[error(
        "the inclination below which the azimuth is undefined must be within [0, 90) degrees, got {value}"
    )]
    MinInclination {
        /// The value given.
        value: f64,
    },
    /// A fixed DBSCAN eps outside the range DBSCAN supports.
    #[error("DBSCAN eps: {0}")]
    Eps(#[source] ClusterError),
    /// DBSCAN's `min_samples` is 0.
    #[error("DBSCAN min_samples must be at least 1, got 0")]
    MinSamples,
    /// The reference's total field is outside what the Earth's field can
    /// be ([`Reference::EARTH_TOTAL_NT`]).
    #[error("the reference's total field must be within [{}, {}] nT, got {value}", Reference::EARTH_TOTAL_NT.0, Reference::EARTH_TOTAL_NT.1)]
    ReferenceField {
        /// The value given, nT.
        value: f64,
    },
    /// The x–y scale prior's 1σ ([`CorrectOptions::xy_scale_sigma`]) is not
    /// within (0, 0.5].
    #[error("the x–y soft-iron scale prior's 1σ must be a fraction within (0, 0.5], got {value}")]
    XyScaleSigma {
        /// The value given.
        value: f64,
    },
}

impl CorrectOptions {
    /// Checks every option against its valid range: QC tolerances positive
    /// and finite, the inclination threshold within [0, 90) degrees, a fixed
    /// eps within DBSCAN's range ([`magfix_cluster::EPS_MIN`],
    /// [`magfix_cluster::EPS_MAX`]), `min_samples` at least 1 and the
    /// reference's total field within [`Reference::EARTH_TOTAL_NT`], the x–y
    /// scale prior's 1σ within (0, 0.5] (its
    /// other values are valid by construction: [`Reference`] checks them).
    /// [`correct_group`] calls this first, so a service gets the same
    /// refusals as the command line.
    ///
    /// ```
    /// use magfix::{CorrectOptions, EpsChoice, OptionsError};
    /// assert!(CorrectOptions::default().validate().is_ok());
    /// let o = CorrectOptions { min_inc_deg: 90.0, ..CorrectOptions::default() };
    /// assert_eq!(o.validate(), Err(OptionsError::MinInclination { value: 90.0 }));
    /// let o = CorrectOptions { eps: EpsChoice::Fixed(f64::NAN), ..CorrectOptions::default() };
    /// assert!(matches!(o.validate(), Err(OptionsError::Eps(_))));
    /// let o = CorrectOptions { min_samples: Some(0), ..CorrectOptions::default() };
    /// assert_eq!(o.validate(), Err(OptionsError::MinSamples));
    /// let r = magfix::core::Reference::new(1e23, 65.0).unwrap(); // positive, but no Earth field
    /// let o = CorrectOptions { reference: Some(r), ..CorrectOptions::default() };
    /// assert_eq!(o.validate(), Err(OptionsError::ReferenceField { value: 1e23 }));
    /// let o = CorrectOptions { xy_scale_sigma: 0.0, ..CorrectOptions::default() };
    /// assert_eq!(o.validate(), Err(OptionsError::XyScaleSigma { value: 0.0 }));
    /// ```
    pub fn validate(&self) -> Result<(), OptionsError> {
        let t = &self.tolerances;
        for (which, value) in [
            (Tolerance::G, t.g_mg),
            (Tolerance::B, t.b_nt),
            (Tolerance::Dip, t.dip_deg),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(OptionsError::Tolerance { which, value });
            }
        }
        let m = self.min_inc_deg;
        if !(m.is_finite() && (0.0..90.0).contains(&m)) {
            return Err(OptionsError::MinInclination { value: m });
        }
        if self.min_samples == Some(0) {
            return Err(OptionsError::MinSamples);
        }
        if let EpsChoice::Fixed(e) = self.eps {
            magfix_cluster::Dbscan::new(e, 1).map_err(OptionsError::Eps)?;
        }
        if let Some(r) = &self.reference {
            let (lo, hi) = Reference::EARTH_TOTAL_NT;
            let f = r.total_nt();
            if !(lo..=hi).contains(&f) {
                return Err(OptionsError::ReferenceField { value: f });
            }
        }
        let s = self.xy_scale_sigma;
        if !(s > 0.0 && s <= 0.5) {
            return Err(OptionsError::XyScaleSigma { value: s });
        }
        Ok(())
    }
}

impl Default for CorrectOptions {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            reference: None,
            eps: EpsChoice::Auto,
            min_samples: None,
            g_unit: None,
            b_unit: None,
            tolerances: QcTolerances::default(),
            min_inc_deg: DEFAULT_MIN_INC_DEG,
            msa_terms: MsaTermsChoice::Biases,
            xy_scale_sigma: DEFAULT_XY_SCALE_SIGMA,
            reference_uncertainty: ReferenceUncertainty::default(),
            split_runs: false,
            shared_interference: false,
        }
    }
}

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
    /// on the x–y scale prior ([`CorrectOptions::xy_scale_sigma`];
    /// [`Warning::ScaleNotObservable`], [`Warning::ScaleWeaklyObservable`]).
    pub scale_prior: bool,
    /// The group's own fit rejected the interference shared with the other
    /// groups ([`CorrectOptions::shared_interference`]): a field fixed in
    /// the earth frame (steel near the sensor at this bearing) or a change
    /// of the tool; its azimuth σ includes the unexplained field's share
    /// ([`Warning::ExternalDisturbance`]).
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
}

/// Where a group's reference field came from (`"external"`, `"self"`,
/// `"none"` in the summary JSON).
///
/// ```
/// use magfix::ReferenceSource;
/// assert_eq!(ReferenceSource::SelfReferenced.to_string(), "self");
/// assert_eq!(serde_json::to_string(&ReferenceSource::External).unwrap(), "\"external\"");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ReferenceSource {
    /// Given by the caller (a measured field or a geomagnetic model).
    #[serde(rename = "external")]
    External,
    /// Taken from the data, where the data make the term observable (the
    /// paper's mean-of-data reference).
    #[serde(rename = "self")]
    SelfReferenced,
    /// No reference: nothing was checked or fitted against one.
    #[serde(rename = "none")]
    None,
}

impl fmt::Display for ReferenceSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ReferenceSource::External => "external",
            ReferenceSource::SelfReferenced => "self",
            ReferenceSource::None => "none",
        })
    }
}

/// A condition of a group's correction a user should know about. Displayed
/// (and serialized in the summary's `warnings` array) as a sentence.
///
/// ```
/// use magfix::Warning;
/// let w = Warning::StationsExcluded { n: 3 };
/// assert_eq!(w.to_string(), "3 station(s) excluded from the MSA solve as outliers (B-total/dip residuals)");
/// assert_eq!(serde_json::to_string(&w).unwrap(), format!("\"{w}\""));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// The paper's method without an external reference: ΔBz was fitted
    /// against the data's own mean field.
    SelfReferencedAxial,
    /// An MSA term is poorly conditioned or not estimable.
    MsaTerm {
        /// The term.
        name: MsaTerm,
        /// Why it is not [`Estimability::Yes`].
        estimable: Estimability,
    },
    /// A term of the MSA reference correction is prior-dominated (or the
    /// solve singular).
    ReferenceTerm {
        /// ΔF or ΔD (`delta_total_nt` or `delta_dip_deg` in the text).
        name: magfix_fit::msa::ReferenceTerm,
        /// Why it is not [`Estimability::Yes`].
        estimable: Estimability,
    },
    /// The axial interference changes along the group's stations (a BHA
    /// change inside one run): correct the parts as separate groups.
    AxialChange {
        /// First data row (0-based) of the first station after the change.
        first_data_row: usize,
        /// Its measured depth, when the file has one.
        md: Option<f64>,
        /// The axial bias after minus before, nT.
        shift_nt: f64,
        /// The axial bias before the change and its 1σ, nT (two-part fit).
        bz_before_nt: (f64, f64),
        /// The axial bias after the change and its 1σ, nT (two-part fit).
        bz_after_nt: (f64, f64),
        /// How much the two-part fit lowers the residual sum of squares, nT².
        delta_rss_nt2: f64,
        /// The change-point statistic √F, σ units.
        z: f64,
        /// The threshold it exceeded.
        threshold: f64,
    },
    /// This group is one run of a group split at a change of the axial
    /// interference ([`CorrectOptions::split_runs`]).
    SplitRun {
        /// The group as the input names it.
        parent: String,
        /// This run's number, 1-based, in input order.
        run: usize,
        /// How many runs the group was split into.
        of: usize,
        /// The change that starts this run (`None` for the first run): the
        /// warning the one-run fit gave.
        change: Option<Box<Warning>>,
    },
    /// Stations excluded from the MSA solve as outliers.
    StationsExcluded {
        /// How many.
        n: usize,
    },
    /// Rows where the short-collar correction is forbidden (left uncorrected).
    ShortCollarForbidden {
        /// How many.
        n: usize,
    },
    /// Rows in the short-collar caution bands.
    ShortCollarCaution {
        /// How many.
        n: usize,
    },
    /// The joint fit held the x–y scale: not observable at this attitude.
    /// The group's `azimuth_sigma_deg` includes the scale prior's share.
    ScaleNotObservable {
        /// The fit's conditioning figure.
        conditioning: f64,
        /// The scale prior's 1σ, a fraction ([`CorrectOptions::xy_scale_sigma`]).
        scale_sigma: f64,
        /// The azimuth's 1σ from that prior alone, degrees (`None` when a
        /// refit at the shifted scale failed: no σ is then stated).
        sigma_deg: Option<f64>,
    },
    /// The joint fit determined the x–y scale only weakly (near the plane of
    /// the field and magnetic east: the fit's two constraints have a second
    /// root close by). The group's `azimuth_sigma_deg` includes the scale
    /// prior's share and the disagreement with the held-scale fit.
    ScaleWeaklyObservable {
        /// The fit's conditioning figure.
        conditioning: f64,
        /// The scale prior's 1σ, a fraction ([`CorrectOptions::xy_scale_sigma`]).
        scale_sigma: f64,
        /// The azimuth's 1σ from the prior and the held-scale fit's
        /// disagreement, degrees (`None` when a refit failed).
        sigma_deg: Option<f64>,
    },
    /// The data may hold a disturbance fixed in the earth frame (a casing or
    /// other steel near the sensor): at one attitude it is absorbed by the
    /// fitted x–y scale and ΔBz exactly like isotropic soft iron, and the
    /// data cannot tell the two apart. The group's `azimuth_sigma_deg`
    /// includes the azimuth's change under the other reading (the ellipse's
    /// scale plus an external field).
    EarthFrameDisturbancePossible {
        /// The fitted x–y scale relative to the ellipse's, a fraction.
        scale_departure: f64,
        /// The scale prior's 1σ, a fraction ([`CorrectOptions::xy_scale_sigma`]).
        scale_sigma: f64,
        /// The field the ellipse's scale leaves unexplained, nT.
        misfit_nt: f64,
        /// That reading's share of the azimuth σ, degrees.
        sigma_deg: f64,
    },
    /// The correction's own azimuth uncertainty is large against the
    /// per-sample azimuth noise.
    PoorlyConditioned {
        /// The correction's azimuth 1σ, degrees.
        sigma_deg: f64,
        /// The per-sample azimuth noise, degrees.
        noise_deg: f64,
        /// The fit's conditioning figure.
        conditioning: f64,
    },
    /// The joint fit's solver stopped before converging.
    JointNotConverged {
        /// Why it stopped.
        termination: Termination,
    },
    /// Every row of a well (md increasing down the file) points up hole:
    /// the z axis is likely reversed in the file's convention.
    EveryRowUpHole {
        /// The lowest inclination, degrees.
        min_inc_deg: f64,
    },
    /// The median dip before correction is far from the reference's: G and
    /// B are likely in different frames (or the reference is wrong).
    DipFarFromReference {
        /// Median of the readings' dip minus the reference's, degrees.
        deviation_deg: f64,
        /// The reference's dip, degrees.
        reference_dip_deg: f64,
    },
    /// This group's x–y scale is not (or only weakly) observable at its
    /// attitude, and the other groups' interference estimates agree with
    /// each other: if the run is one tool at several attitudes, fitting the
    /// groups' interference together ([`CorrectOptions::shared_interference`])
    /// determines it.
    SharedInterferenceSuggested {
        /// The groups whose estimates agree.
        agreeing: Vec<String>,
        /// Their agreement test ([`crate::agreement_of_estimates`]).
        chi2: f64,
        /// Its degrees of freedom.
        dof: usize,
        /// Its p-value.
        p_value: f64,
    },
    /// With shared interference, the groups' own estimates do not agree
    /// with the shared one within their σ: the groups named are not one
    /// tool's, or something else (an external, earth-frame disturbance, a
    /// change of the tool between groups) moves them.
    SharedInterferenceRejected {
        /// The agreement test's χ² over all groups.
        chi2: f64,
        /// Its degrees of freedom.
        dof: usize,
        /// Its p-value (below [`crate::SHARED_AGREEMENT_ALPHA`]).
        p_value: f64,
        /// The groups whose own terms reject it (empty: no single group
        /// stands out).
        groups: Vec<String>,
    },
    /// With shared interference: this group's own fit rejects the
    /// interference the groups share (its term of the agreement test), as a
    /// field fixed in the earth frame at this bearing (a casing on a stand
    /// next to the sensor) or a change of the tool would. Where the other
    /// groups agree among themselves the group is left out of the shared
    /// fit and corrected with theirs. Its `azimuth_sigma_deg` includes the
    /// field the shared correction leaves unexplained: the part the
    /// reference sees (`misfit_nt`), and as much again per component along
    /// magnetic east, which neither |B| nor the dip sees.
    ExternalDisturbance {
        /// The group's term of the agreement test.
        chi2: f64,
        /// Its degrees of freedom.
        dof: usize,
        /// Its p-value (below [`crate::SHARED_AGREEMENT_ALPHA`]).
        p_value: f64,
        /// `true` when the group was left out of the shared fit.
        excluded: bool,
        /// The field the shared correction leaves unexplained on the
        /// group's inliers, nT.
        misfit_nt: f64,
        /// Its share of the azimuth σ, degrees.
        sigma_deg: f64,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::SelfReferencedAxial => f.write_str(
                "no external reference: ΔBz is self-referenced (the paper's mean-of-data reference); \
                 the data's varied attitudes make it observable",
            ),
            Warning::MsaTerm { name, estimable } => write!(f, "MSA term {name}: {estimable}"),
            Warning::AxialChange {
                first_data_row,
                md,
                shift_nt,
                bz_before_nt,
                bz_after_nt,
                delta_rss_nt2,
                z,
                threshold,
            } => {
                write!(f, "the axial interference changes by {shift_nt:+.0} nT at data row {first_data_row}")?;
                if let Some(md) = md {
                    write!(f, " (md {md})")?;
                }
                write!(
                    f,
                    ": bz {:.0} ± {:.0} nT before, {:.0} ± {:.0} nT after; the two-part fit lowers the \
                     residual sum of squares by {delta_rss_nt2:.3e} nT² (change-point statistic √F = \
                     {z:.1}σ > {threshold:.1}σ); a BHA change inside one group? --split-runs corrects \
                     the parts as separate groups (or give the file a group column)",
                    bz_before_nt.0, bz_before_nt.1, bz_after_nt.0, bz_after_nt.1
                )
            }
            Warning::SplitRun {
                parent,
                run,
                of,
                change,
            } => {
                write!(f, "run {run} of {of} of group '{parent}' (split by --split-runs)")?;
                match change.as_deref() {
                    Some(Warning::AxialChange {
                        first_data_row,
                        md,
                        bz_before_nt,
                        bz_after_nt,
                        z,
                        ..
                    }) => {
                        write!(f, ", from data row {first_data_row}")?;
                        if let Some(md) = md {
                            write!(f, " (md {md})")?;
                        }
                        write!(
                            f,
                            ", where the one-run fit found the axial bias changing from {:.0} ± {:.0} \
                             to {:.0} ± {:.0} nT (√F = {z:.1}σ)",
                            bz_before_nt.0, bz_before_nt.1, bz_after_nt.0, bz_after_nt.1
                        )
                    }
                    Some(other) => write!(f, ", after: {other}"),
                    None => Ok(()),
                }
            }
            Warning::ReferenceTerm { name, estimable } => {
                write!(f, "MSA reference correction {name}: {estimable}")
            }
            Warning::StationsExcluded { n } => write!(
                f,
                "{n} station(s) excluded from the MSA solve as outliers (B-total/dip residuals)"
            ),
            Warning::ShortCollarForbidden { n } => write!(
                f,
                "{n} row(s) at magnetic azimuths 70–110° or 250–290°: short-collar correction \
                 forbidden there (operating guidance), azimuth left uncorrected"
            ),
            Warning::ShortCollarCaution { n } => write!(
                f,
                "{n} row(s) in the short-collar caution bands (60–70°, 110–120°, 240–250°, 290–300°)"
            ),
            Warning::ScaleNotObservable {
                conditioning,
                scale_sigma,
                sigma_deg,
            } => {
                write!(
                    f,
                    "the x–y scale is not observable at this attitude (the tool axis lies near the plane of \
                     the field and magnetic east; conditioning {conditioning:.3}): it was held at the ellipse's value, so \
                     the azimuth keeps the paper's scale error; "
                )?;
                match sigma_deg {
                    Some(s) => write!(
                        f,
                        "with a prior of {:.1} % (1σ) on that scale it is uncertain by {s:.3}° \
                         (1σ, included in the stated azimuth σ)",
                        100.0 * scale_sigma
                    ),
                    None => write!(
                        f,
                        "a prior of {:.1} % (1σ) on that scale could not be propagated (a refit failed): \
                         no uncertainty can be stated",
                        100.0 * scale_sigma
                    ),
                }
            }
            Warning::ScaleWeaklyObservable {
                conditioning,
                scale_sigma,
                sigma_deg,
            } => {
                write!(
                    f,
                    "the x–y scale is only weakly determined at this attitude (the tool axis lies near the plane \
                     of the field and magnetic east; conditioning {conditioning:.3}), where the fit may take the \
                     wrong one of two nearby solutions; "
                )?;
                match sigma_deg {
                    Some(s) => write!(
                        f,
                        "with a prior of {:.1} % (1σ) on that scale and the held-scale fit's disagreement the \
                         azimuth is uncertain by {s:.3}° (1σ, included in the stated azimuth σ)",
                        100.0 * scale_sigma
                    ),
                    None => write!(
                        f,
                        "a prior of {:.1} % (1σ) on that scale could not be propagated (a refit failed): \
                         no uncertainty can be stated",
                        100.0 * scale_sigma
                    ),
                }
            }
            Warning::EarthFrameDisturbancePossible {
                scale_departure,
                scale_sigma,
                misfit_nt,
                sigma_deg,
            } => write!(
                f,
                "possible external (earth-frame) disturbance, e.g. steel near the sensor: at one attitude \
                 the fitted x–y scale ({:+.2} % from the ellipse's; the prior's 1σ is {:.1} %) cannot be told \
                 from a field fixed in the earth frame; read as the ellipse's scale plus such a field \
                 ({misfit_nt:.0} nT of it seen against the reference), the azimuth moves by {sigma_deg:.3}° \
                 (1σ, included in the stated azimuth σ). The same tool rotated at several bearings and \
                 fitted as one tool tells the two apart",
                100.0 * scale_departure,
                100.0 * scale_sigma
            ),
            Warning::PoorlyConditioned {
                sigma_deg,
                noise_deg,
                conditioning,
            } => write!(
                f,
                "poorly conditioned: the correction's own azimuth uncertainty ({sigma_deg:.4}°, 1σ) is {:.0} % \
                 of the per-sample azimuth noise ({noise_deg:.4}°); the tool axis is near the plane of the \
                 field and magnetic east, where the x–y scale and ΔBz trade off (conditioning {conditioning:.3})",
                100.0 * sigma_deg / noise_deg
            ),
            Warning::JointNotConverged { termination } => {
                write!(f, "joint fit did not converge: {termination}")
            }
            Warning::EveryRowUpHole { min_inc_deg } => write!(
                f,
                "every inclination is above 90° (lowest {min_inc_deg:.1}°) in a well whose md increases down the file: the tool points up hole at every station, which suggests the z axis (of G, or of both sensors) is reversed in the file's convention; check the tool-frame mapping against the test vector"
            ),
            Warning::SharedInterferenceSuggested {
                agreeing,
                chi2,
                dof,
                p_value,
            } => write!(
                f,
                "the other groups' interference estimates agree ({}: χ² = {chi2:.1} on {dof} dof, \
                 p = {p_value:.3}): if these groups are one tool at several attitudes, fit their \
                 interference together (shared interference), which determines the x–y scale this \
                 attitude cannot",
                agreeing.join(", ")
            ),
            Warning::SharedInterferenceRejected {
                chi2,
                dof,
                p_value,
                groups,
            } => {
                write!(
                    f,
                    "the groups' own interference estimates do not agree with the shared one \
                     (χ² = {chi2:.1} on {dof} dof, p = {p_value:.2e}): "
                )?;
                if groups.is_empty() {
                    f.write_str("no single group stands out")?;
                } else {
                    write!(f, "{} disagree(s)", groups.join(", "))?;
                }
                f.write_str(
                    "; the groups may not be one tool's, or an external (earth-frame) disturbance or \
                     a change of the tool moves them: the shared correction and its σ assume one tool",
                )
            }
            Warning::ExternalDisturbance {
                chi2,
                dof,
                p_value,
                excluded,
                misfit_nt,
                sigma_deg,
            } => {
                write!(
                    f,
                    "possible external (earth-frame) disturbance at this bearing, e.g. steel near the sensor, \
                     or a change of the tool: the group's own fit rejects the interference shared with the \
                     other groups (χ² = {chi2:.1} on {dof} dof, p = {p_value:.2e}); "
                )?;
                if *excluded {
                    f.write_str(
                        "it is left out of the shared fit and corrected with the other groups' interference; ",
                    )?;
                }
                write!(
                    f,
                    "{misfit_nt:.0} nT of field stays unexplained against the reference, and as much again \
                     along magnetic east (unseen by |B| and dip) moves the azimuth by {sigma_deg:.3}° (1σ, \
                     included in the stated azimuth σ)"
                )
            }
            Warning::DipFarFromReference {
                deviation_deg,
                reference_dip_deg,
            } => write!(
                f,
                "the median dip before correction is {:.1}° against the reference's {reference_dip_deg:.1}° ({deviation_deg:+.1}°, more than interference explains, {FRAME_DIP_LIMIT_DEG}°): a common axis convention of G and B cannot change the dip, so G and B are in different frames here (one sensor's axis reversed, or x and y swapped for one only), or the reference is wrong",
                reference_dip_deg + deviation_deg
            ),
        }
    }
}

impl serde::Serialize for Warning {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Serializes a value as its `Display` text (the summary JSON keeps the
/// strings it had when these states were strings).
fn as_display<T: fmt::Display, S: serde::Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(v)
}

/// [`as_display`] of an optional value (`null` for `None`).
fn opt_as_display<T: fmt::Display, S: serde::Serializer>(
    v: &Option<T>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => s.collect_str(v),
        None => s.serialize_none(),
    }
}

/// Per-group summary of a run (the `--summary` JSON).
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// use magfix::core::{forward, Reference, SurveyRecord, TrueAttitude};
/// let r = Reference::new(50_000.0, 65.0)?;
/// let att = TrueAttitude { inc_deg: 30.0, azi_deg: 79.0, gtf_deg: 45.0 };
/// let rec = SurveyRecord { row: 0, station: None, md: None, sample: forward(&att, &r, 1.0) };
/// let opts = CorrectOptions { method: Method::None, reference: Some(r), ..CorrectOptions::default() };
/// let s = correct_group("well-1", &[rec], &opts)?.summary;
/// assert_eq!((s.group.as_str(), s.method, s.n_samples, s.n_noise), ("well-1", Method::None, 1, 0));
/// assert_eq!(s.reference_source, magfix::ReferenceSource::External);
/// assert_eq!(s.qc_before.map(|q| q.n_checked), Some(1));
/// assert_eq!(s.qc_after.map(|q| q.n_fail), Some(0)); // exact readings pass QC
/// assert!(s.screening.is_none() && s.msa.is_none() && s.warnings.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GroupSummary {
    /// Group name (the `--group-by` value; empty when the file has one group).
    pub group: String,
    /// Method that ran.
    pub method: Method,
    /// What the method did on this group, in words (e.g. which model auto
    /// chose and why).
    pub method_detail: String,
    /// Number of samples.
    pub n_samples: usize,
    /// Samples flagged as noise.
    pub n_noise: usize,
    /// Unit of G used.
    pub g_unit: GUnit,
    /// Unit of the input's B columns (detected or given); every nT figure
    /// of the output, the `_corr` columns included, is in nT whatever it is.
    pub b_unit: BUnit,
    /// Reference used, and where it came from.
    pub reference: Option<Reference>,
    /// Where the reference came from (`"external"`, `"self"` or `"none"`).
    pub reference_source: ReferenceSource,
    /// DBSCAN screening, when it ran.
    pub screening: Option<ScreenSummary>,
    /// The ellipse fitted to the screened (Bx, By), when one was fitted.
    pub ellipse: Option<EllipseSummary>,
    /// The radial (x–y) correction applied, when one was.
    pub radial: Option<RadialSummary>,
    /// The axial correction ΔBz, when one was estimated.
    pub axial: Option<AxialSummary>,
    /// Samples rejected by residual-based screening after the fit.
    pub n_residual_rejected: usize,
    /// 1σ of the corrected azimuth from the uncertainty of the fitted
    /// parameters, degrees (a systematic error shared by the group's
    /// samples; per-sample sensor noise comes on top). `None` where it cannot
    /// be stated (e.g. the x–y scale held fixed) or the method does not
    /// provide it.
    pub azimuth_sigma_deg: Option<f64>,
    /// Per-sample azimuth noise after correction (pooled within-station
    /// standard deviation), degrees, where stations have repeated samples.
    pub azimuth_noise_deg: Option<f64>,
    /// Brooks MSA estimates, when MSA ran.
    pub msa: Option<MsaSummary>,
    /// Short-collar per-station results, when that method ran.
    pub short_collar: Option<ShortCollarSummary>,
    /// QC failures before correction (per check), when a reference is known.
    pub qc_before: Option<QcCounts>,
    /// QC failures after correction.
    pub qc_after: Option<QcCounts>,
    /// The joint fit's interference with σ and correlation (the default
    /// method on rotation tests; with shared interference, this group's own
    /// fit is in [`SharedInterferenceSummary::own`] and this is the shared
    /// fit).
    pub interference_fit: Option<InterferenceEstimate>,
    /// The shared fit and its agreement test, with
    /// [`CorrectOptions::shared_interference`].
    pub shared_interference: Option<SharedInterferenceSummary>,
    /// Every warning raised for this group (an array of sentences in the
    /// JSON).
    pub warnings: Vec<Warning>,
}

/// DBSCAN screening of one group.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0],
/// #     toolface_step_deg: 30.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec { spike_fraction: 0.0, bursts: 0, ..ErrorSpec::default() },
/// #     ..RotationSpec::default()
/// # };
/// # let sim = simulate_rotation(&spec, 1)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: None, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Paper, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // The paper's method on a simulated rotation test: 12 toolface stations
/// // × 2 samples, hard iron (120, −80, 650) nT, 25 nT noise, no outliers.
/// let out = correct_group("azi079", &records, &opts)?;
/// let s = out.summary.screening.unwrap();
/// // Each toolface station is one tight cluster: its 2 samples lie ~25 nT
/// // apart, neighbouring stations ~14 000 nT apart on the (Bx, By) circle.
/// assert_eq!((s.n_clusters, s.n_noise, s.min_samples), (12, 0, 2));
/// assert!(s.eps_rule.starts_with("auto"));
/// assert!(s.k_distance_curve.windows(2).all(|w| w[0][1] <= w[1][1])); // sorted
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScreenSummary {
    /// eps used, nT.
    pub eps_nt: f64,
    /// How eps was chosen (`"fixed"` or the auto rule's description).
    pub eps_rule: String,
    /// min_samples used.
    pub min_samples: usize,
    /// How min_samples was chosen.
    pub min_samples_rule: String,
    /// Clusters found.
    pub n_clusters: usize,
    /// Samples DBSCAN labelled noise.
    pub n_noise: usize,
    /// Of those, re-admitted after the fit (default method, rotation
    /// tests): their residuals pass the fit's own robust test and their
    /// corrected azimuth the group's (see the README). They keep
    /// `cluster = −1` but are not flagged as noise. Always 0 for the paper's
    /// method.
    pub n_readmitted: usize,
    /// The sorted k-distance curve (k = min_samples), subsampled for plotting:
    /// `[fraction of points, distance nT]`.
    pub k_distance_curve: Vec<[f64; 2]>,
}

/// An ellipse fitted to (Bx, By).
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0],
/// #     toolface_step_deg: 30.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec { spike_fraction: 0.0, bursts: 0, ..ErrorSpec::default() },
/// #     ..RotationSpec::default()
/// # };
/// # let sim = simulate_rotation(&spec, 1)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: None, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Paper, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // The paper's method on a simulated rotation test: 12 toolface stations
/// // × 2 samples, hard iron (120, −80, 650) nT, 25 nT noise, no outliers.
/// let out = correct_group("azi079", &records, &opts)?;
/// let e = out.summary.ellipse.unwrap();
/// assert_eq!(e.n_points, 24);
/// assert!(e.semi_minor_nt <= e.semi_major_nt);
/// // The centre is the radial hard iron S·b = (120.9, −78.7) nT; 24 points
/// // with 25 nT noise give it a 1σ of ~6 nT, so 40 nT is over 6σ.
/// assert!((e.centre_nt[0] - 120.9).abs() < 40.0 && (e.centre_nt[1] + 78.7).abs() < 40.0);
/// // Stations every 30°; 0.0005 g accelerometer noise moves toolface ~0.03°.
/// assert!((e.largest_toolface_gap_deg - 30.0).abs() < 1.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EllipseSummary {
    /// Centre (Bx, By), nT.
    pub centre_nt: [f64; 2],
    /// Semi-major axis, nT.
    pub semi_major_nt: f64,
    /// Semi-minor axis, nT.
    pub semi_minor_nt: f64,
    /// Orientation of the major axis from the +x axis, degrees.
    pub angle_deg: f64,
    /// RMS residual of the fit, nT.
    pub rms_nt: f64,
    /// Points fitted.
    pub n_points: usize,
    /// Largest toolface gap among the fitted samples, degrees.
    pub largest_toolface_gap_deg: f64,
}

impl EllipseSummary {
    /// Geometric-mean radius √(a·b), nT: the radius of the circle of the
    /// same area, which a radial correction of x–y scale `xy_scale` maps the
    /// ellipse to after multiplying by it (give 1 for the radius itself).
    /// Non-negative; 0 for a degenerate ellipse.
    ///
    /// ```
    /// let e = magfix::EllipseSummary {
    ///     centre_nt: [0.0, 0.0], semi_major_nt: 400.0, semi_minor_nt: 100.0, angle_deg: 0.0,
    ///     rms_nt: 0.0, n_points: 8, largest_toolface_gap_deg: 45.0,
    /// };
    /// assert_eq!(e.equal_area_radius_nt(1.0), 200.0);
    /// assert_eq!(e.equal_area_radius_nt(1.5), 300.0);
    /// ```
    pub fn equal_area_radius_nt(&self, xy_scale: f64) -> f64 {
        let r = self.semi_major_nt.max(0.0).sqrt() * self.semi_minor_nt.max(0.0).sqrt();
        r * xy_scale
    }

    /// `n + 1` points of the ellipse's outline (the first repeated at the
    /// end, for a closed polyline), nT: centre + R(angle)·(a cos t, b sin t)
    /// for t = 0, 2π/n, …, 2π.
    ///
    /// ```
    /// let e = magfix::EllipseSummary {
    ///     centre_nt: [10.0, 20.0], semi_major_nt: 4.0, semi_minor_nt: 2.0, angle_deg: 90.0,
    ///     rms_nt: 0.0, n_points: 8, largest_toolface_gap_deg: 45.0,
    /// };
    /// let p = e.outline_nt(4);
    /// assert_eq!(p.len(), 5);
    /// // The major axis points along +y: t = 0 is 4 nT above the centre.
    /// assert!((p[0][0] - 10.0).abs() < 1e-12 && (p[0][1] - 24.0).abs() < 1e-12);
    /// assert!((p[1][0] - 8.0).abs() < 1e-12 && (p[1][1] - 20.0).abs() < 1e-12);
    /// assert!((p[4][0] - p[0][0]).abs() < 1e-12);
    /// ```
    pub fn outline_nt(&self, n: usize) -> Vec<[f64; 2]> {
        let n = n.max(3);
        let (sa, ca) = self.angle_deg.to_radians().sin_cos();
        let (a, b) = (self.semi_major_nt, self.semi_minor_nt);
        let [cx, cy] = self.centre_nt;
        (0..=n)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / n as f64;
                let (x, y) = (a * t.cos(), b * t.sin());
                [cx + ca * x - sa * y, cy + sa * x + ca * y]
            })
            .collect()
    }
}

/// The radial correction `b_xy' = matrix · (b_xy − centre)`.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0],
/// #     toolface_step_deg: 30.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec { spike_fraction: 0.0, bursts: 0, ..ErrorSpec::default() },
/// #     ..RotationSpec::default()
/// # };
/// # let sim = simulate_rotation(&spec, 1)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: None, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Paper, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // The paper's method on a simulated rotation test: 12 toolface stations
/// // × 2 samples, hard iron (120, −80, 650) nT, 25 nT noise, no outliers.
/// let out = correct_group("azi079", &records, &opts)?;
/// let r = out.summary.radial.unwrap();
/// // The paper's map to the circle of equal area: x–y scale 1 (to rounding).
/// assert!((r.xy_scale - 1.0).abs() < 1e-9);
/// // It removes the fitted ellipse's centre.
/// assert_eq!(Some(r.centre_nt), out.summary.ellipse.map(|e| e.centre_nt));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RadialSummary {
    /// Offset removed (the radial hard iron), nT.
    pub centre_nt: [f64; 2],
    /// 1σ of the offset, nT, where known.
    pub centre_sigma_nt: Option<[f64; 2]>,
    /// The 2×2 matrix applied after removing the offset (row-major).
    pub matrix: [[f64; 2]; 2],
    /// The x–y scale of the correction (geometric mean of the matrix's
    /// singular values): 1 means the paper's area-preserving map; the default
    /// method fits it against the reference.
    pub xy_scale: f64,
}

/// The axial correction of one group.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0],
/// #     toolface_step_deg: 30.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec { spike_fraction: 0.0, bursts: 0, ..ErrorSpec::default() },
/// #     ..RotationSpec::default()
/// # };
/// # let sim = simulate_rotation(&spec, 1)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: None, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Paper, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // The paper's method on a simulated rotation test: 12 toolface stations
/// // × 2 samples, hard iron (120, −80, 650) nT, 25 nT noise, no outliers.
/// let out = correct_group("azi079", &records, &opts)?;
/// let a = out.summary.axial.unwrap();
/// assert!(!a.self_referenced); // an external reference was given
/// // The injected axial hard iron is 650 nT; 4σ plus 10 nT for the residual
/// // radial (soft-iron) error bounds the estimate.
/// assert!((a.delta_bz_nt - 650.0).abs() < 4.0 * a.sigma_nt + 10.0);
/// assert!(a.v_after < a.v_before);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AxialSummary {
    /// ΔBz removed, nT.
    pub delta_bz_nt: f64,
    /// 1σ of ΔBz, nT.
    pub sigma_nt: f64,
    /// Reference taken from the data (the paper's definition) rather than external.
    pub self_referenced: bool,
    /// V = mean[(Bv − Bv_ref)² + (Bh − Bh_ref)²] before the axial correction, nT².
    pub v_before: f64,
    /// V after, nT².
    pub v_after: f64,
    /// Conditioning figure (see magfix-fit docs); larger is better.
    pub conditioning: f64,
    /// V over a range of trial ΔBz, `[ΔBz nT, V nT²]`, for reports.
    pub variance_curve: Vec<[f64; 2]>,
}

/// A term of Brooks MSA, in the order of
/// [`magfix_fit::msa::ALL_TERM_NAMES`]; serialized as its name.
///
/// ```
/// use magfix::MsaTerm;
/// assert_eq!(MsaTerm::Sxy.to_string(), "sxy");
/// assert!(MsaTerm::Bz.is_bias() && !MsaTerm::Sx.is_bias());
/// assert_eq!(MsaTerm::ALL.map(|t| t.name()), magfix::fit::msa::ALL_TERM_NAMES);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MsaTerm {
    /// Bias on x, nT.
    Bx,
    /// Bias on y, nT.
    By,
    /// Bias on z (the axial term), nT.
    Bz,
    /// Scale factor on x.
    Sx,
    /// Scale factor on y.
    Sy,
    /// Scale factor on z.
    Sz,
    /// Symmetric x–y cross-coupling.
    Sxy,
}

impl MsaTerm {
    /// Every term, in the fit's parameter order.
    ///
    /// ```
    /// assert_eq!(magfix::MsaTerm::ALL.len(), 7);
    /// ```
    pub const ALL: [MsaTerm; 7] = [
        MsaTerm::Bx,
        MsaTerm::By,
        MsaTerm::Bz,
        MsaTerm::Sx,
        MsaTerm::Sy,
        MsaTerm::Sz,
        MsaTerm::Sxy,
    ];

    /// The term's name (`bx` … `sxy`).
    ///
    /// ```
    /// assert_eq!(magfix::MsaTerm::By.name(), "by");
    /// ```
    pub fn name(self) -> &'static str {
        ["bx", "by", "bz", "sx", "sy", "sz", "sxy"][self as usize]
    }

    /// `true` for the biases (values in nT); the others are dimensionless.
    ///
    /// ```
    /// assert!(magfix::MsaTerm::Bx.is_bias());
    /// ```
    pub fn is_bias(self) -> bool {
        matches!(self, MsaTerm::Bx | MsaTerm::By | MsaTerm::Bz)
    }
}

impl fmt::Display for MsaTerm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One estimated parameter of Brooks MSA.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let sim = simulate_well(&spec, 3)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: r.md, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Msa, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // A simulated well: 20 stations, hard iron (120, −80, 650) nT, 25 nT noise.
/// let out = correct_group("run1", &records, &opts)?;
/// let msa = out.summary.msa.unwrap();
/// let names: Vec<&str> = msa.estimates.iter().map(|e| e.name.name()).collect();
/// assert_eq!(names, ["bx", "by", "bz"]);
/// let bz = &msa.estimates[2];
/// assert_eq!(bz.estimable, magfix::fit::msa::Estimability::Yes);
/// assert_eq!(bz.estimable.to_string(), "yes");
/// // 20 stations with 25 nT noise give σ ≈ 20 nT; 4σ covers the injected 650 nT.
/// assert!((bz.value.unwrap() - 650.0).abs() < 4.0 * bz.sigma.unwrap());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EstimateSummary {
    /// The parameter (`"bx"` … `"sxy"` in the JSON).
    pub name: MsaTerm,
    /// Value (nT for biases, dimensionless for scales); `None` when not estimable.
    pub value: Option<f64>,
    /// 1σ.
    pub sigma: Option<f64>,
    /// Whether the value can be trusted, with the reason when not (`"yes"`,
    /// `"poorly conditioned: …"` or `"no: …"` in the JSON).
    #[serde(serialize_with = "as_display")]
    pub estimable: Estimability,
}

/// Brooks multi-station analysis of one group.
///
/// ```
/// use magfix::MsaTermsChoice;
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let sim = simulate_well(&spec, 3)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: r.md, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Msa, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // A simulated well: 20 stations, hard iron (120, −80, 650) nT, 25 nT noise.
/// let out = correct_group("run1", &records, &opts)?;
/// let msa = out.summary.msa.unwrap();
/// assert_eq!(msa.terms, MsaTermsChoice::Biases);
/// assert_eq!((msa.n_stations_used, msa.stations.len()), (20, 20));
/// assert!(msa.excluded_stations.is_empty());
/// assert_eq!(msa.correlation.len(), 5); // bx, by, bz and the reference's ΔF, ΔD
/// // ~650 nT of axial hard iron inflates |B| by hundreds of nT; after the
/// // correction the residual is at the 25 nT noise level (100 nT: 4σ).
/// assert!(msa.rms_b_before_nt > 300.0 && msa.rms_b_after_nt < 100.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MsaSummary {
    /// Terms estimated.
    pub terms: MsaTermsChoice,
    /// Every parameter with its 1σ and estimability.
    pub estimates: Vec<EstimateSummary>,
    /// Correlation matrix of the estimated parameters (order of `estimates`
    /// that were estimated).
    pub correlation: Vec<Vec<f64>>,
    /// Stations used in the solve.
    pub n_stations_used: usize,
    /// Stations excluded as outliers, with the reason.
    pub excluded_stations: Vec<ExcludedStation>,
    /// RMS B-total residual before/after, nT.
    pub rms_b_before_nt: f64,
    /// RMS B-total residual after, nT.
    pub rms_b_after_nt: f64,
    /// RMS dip residual before, degrees.
    pub rms_dip_before_deg: f64,
    /// RMS dip residual after, degrees.
    pub rms_dip_after_deg: f64,
    /// Why the solver stopped (a sentence in the JSON, e.g. `"converged:
    /// step below tolerance"`).
    #[serde(serialize_with = "as_display")]
    pub termination: Termination,
    /// Per station: B-total and dip residuals against the reference before
    /// and after the correction.
    pub stations: Vec<StationResidual>,
    /// The estimated correction of the reference field (`None` when the
    /// reference is taken as exact).
    pub reference_correction: Option<ReferenceCorrectionSummary>,
    /// How the model was chosen (`auto`; `None` when the terms were given).
    pub model_selection: Option<ModelSelectionSummary>,
}

/// The reference correction estimated by Brooks MSA: the true field is
/// estimated as the reference's total + ΔF with dip + ΔD.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_well, FieldOffset, WellSpec};
/// // A well whose true field is 150 nT stronger than the reference given.
/// let spec = WellSpec { true_field_offset: FieldOffset { total_nt: 150.0, dip_deg: 0.0 }, ..WellSpec::default() };
/// # let sim = simulate_well(&spec, 3)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: r.md, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Msa, reference: Some(spec.reference), ..CorrectOptions::default() };
/// let out = correct_group("run1", &records, &opts)?;
/// let rc = out.summary.msa.unwrap().reference_correction.unwrap();
/// assert_eq!(rc.prior_sigma_total_nt, 88.0);
/// let d = &rc.delta_total_nt;
/// // Within 3σ of the truth.
/// assert!((d.value - 150.0).abs() < 3.0 * d.sigma.unwrap());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReferenceCorrectionSummary {
    /// Where the prior comes from.
    pub prior: String,
    /// Prior 1σ of the total field, nT.
    pub prior_sigma_total_nt: f64,
    /// Prior 1σ of the dip, degrees.
    pub prior_sigma_dip_deg: f64,
    /// ΔF, nT, with its posterior 1σ.
    pub delta_total_nt: ReferenceEstimate,
    /// ΔD, degrees, with its posterior 1σ.
    pub delta_dip_deg: ReferenceEstimate,
    /// The corrected reference total, nT.
    pub total_nt: f64,
    /// The corrected reference dip, degrees.
    pub dip_deg: f64,
}

/// One term of the reference correction.
///
/// ```
/// use magfix::ReferenceEstimate;
/// use magfix::fit::msa::Estimability;
/// let e = ReferenceEstimate { value: 140.0, sigma: Some(12.0), estimable: Estimability::Yes };
/// assert!((e.value - 150.0).abs() < 2.0 * e.sigma.unwrap());
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReferenceEstimate {
    /// Value.
    pub value: f64,
    /// Posterior 1σ (data and prior); `None` when the solve is singular.
    pub sigma: Option<f64>,
    /// `"yes"`, or `"poorly conditioned: prior-dominated …"` when the data
    /// add less information than the prior.
    #[serde(serialize_with = "as_display")]
    pub estimable: Estimability,
}

/// How `auto` chose the MSA model: every candidate's score on the stations
/// all usable candidates kept.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec::default();
/// # let sim = simulate_well(&spec, 3)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: r.md, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { reference: Some(spec.reference), ..CorrectOptions::default() };
/// // The default well has x–y soft iron (1.01/0.99, coupling 0.004).
/// let out = correct_group("run1", &records, &opts)?;
/// let sel = out.summary.msa.unwrap().model_selection.unwrap();
/// assert_eq!(sel.chosen, "biases, scale factors and x–y cross-coupling");
/// assert_eq!(sel.candidates.len(), 3);
/// assert!(sel.candidates[2].delta_bic == Some(0.0) && sel.candidates[0].delta_bic.unwrap() > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModelSelectionSummary {
    /// The criterion.
    pub criterion: String,
    /// Stations the candidates were compared on.
    pub n_common_stations: usize,
    /// The chosen candidate's name.
    pub chosen: String,
    /// Every candidate, simplest first.
    pub candidates: Vec<CandidateSummary>,
}

/// One candidate model of [`ModelSelectionSummary`].
///
/// ```
/// use magfix::CandidateSummary;
/// use magfix::fit::msa::Rejection;
/// let c = CandidateSummary { name: "biases".into(), n_params: 5, rss_nt2: None, bic: None, delta_bic: None, rejected: Some(Rejection::Singular) };
/// assert!(c.bic.is_none());
/// let json = serde_json::to_value(&c).unwrap();
/// assert_eq!(json["rejected"], "normal matrix singular");
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CandidateSummary {
    /// Name.
    pub name: String,
    /// Terms solved, the reference correction included.
    pub n_params: usize,
    /// Weighted residual sum of squares, nT².
    pub rss_nt2: Option<f64>,
    /// BIC.
    pub bic: Option<f64>,
    /// BIC minus the chosen model's (0 for the chosen one).
    pub delta_bic: Option<f64>,
    /// Why the candidate could not be used (its text in the summary JSON,
    /// `null` when usable).
    #[serde(serialize_with = "opt_as_display")]
    pub rejected: Option<magfix_fit::msa::Rejection>,
}

/// One station's residuals in a multi-station solve.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let sim = simulate_well(&spec, 3)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: r.md, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Msa, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // A simulated well: 20 stations, hard iron (120, −80, 650) nT, 25 nT noise.
/// let out = correct_group("run1", &records, &opts)?;
/// let s = &out.summary.msa.unwrap().stations[5];
/// assert_eq!((s.first_data_row, s.n_samples, s.excluded), (5, 1, false));
/// // Station 5 is at 9.5° (2° + 5 × 1.5°); G noise moves it ~0.03°.
/// assert!((s.inc_deg - 9.5).abs() < 0.5);
/// // Hard iron inflates B-total by hundreds of nT; afterwards it is at
/// // the 25 nT noise level (100 nT: 4σ).
/// assert!(s.db_total_before_nt.abs() > 300.0 && s.db_total_after_nt.abs() < 100.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StationResidual {
    /// First data row of the station (0-based, header excluded; the file
    /// line is this + 2).
    pub first_data_row: usize,
    /// Samples averaged into the station.
    pub n_samples: usize,
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Corrected magnetic azimuth, degrees.
    pub azi_deg: Option<f64>,
    /// B − F before correction, nT.
    pub db_total_before_nt: f64,
    /// Dip − D before correction, degrees.
    pub ddip_before_deg: f64,
    /// B − F after correction, nT.
    pub db_total_after_nt: f64,
    /// Dip − D after correction, degrees.
    pub ddip_after_deg: f64,
    /// Excluded from the solve as an outlier.
    pub excluded: bool,
    /// 1σ of the corrected azimuth, degrees: the correction's own
    /// uncertainty (the solved terms' covariance and, for terms the data
    /// cannot determine, their OWSG prior) and the station's sensor noise;
    /// `None` where the azimuth is undefined or the solve singular.
    pub azi_sigma_deg: Option<f64>,
}

/// A station excluded from a multi-station solve.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_well, Disturbance, WellSpec};
/// # let spec = WellSpec {
/// #     stations: 20,
/// #     disturbance: Some(Disturbance { start: 10, count: 1, ned_nt: [3000.0, 0.0, 3000.0] }),
/// #     ..WellSpec::default()
/// # };
/// # let sim = simulate_well(&spec, 3)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: r.md, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Msa, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // A simulated well of 20 stations; station 10 sees a 4200 nT disturbance
/// // (casing) the tool-frame model cannot explain.
/// let out = correct_group("run1", &records, &opts)?;
/// let msa = out.summary.msa.unwrap();
/// assert_eq!(msa.excluded_stations.len(), 1);
/// assert_eq!(msa.excluded_stations[0].first_data_row, 10);
/// assert_eq!(msa.excluded_stations[0].station, Some(10)); // the record's station id
/// assert!(msa.excluded_stations[0].reason.contains("disturbance"));
/// assert!(msa.stations[10].excluded);
/// assert_eq!(msa.n_stations_used, 19);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ExcludedStation {
    /// The station id of its records ([`SurveyRecord::station`]); `None`
    /// when the records carry none (then each record is a station).
    pub station: Option<u32>,
    /// First data row of the station (0-based, header excluded).
    pub first_data_row: usize,
    /// Why.
    pub reason: String,
}

/// Short-collar correction of one group.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let sim = simulate_well(&spec, 3)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: r.md, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::ShortCollar, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // A simulated well: 20 stations, hard iron (120, −80, 650) nT, 25 nT noise.
/// let out = correct_group("run1", &records, &opts)?;
/// let sc = out.summary.short_collar.unwrap();
/// assert_eq!((sc.n_corrected, sc.n_caution, sc.n_forbidden), (20, 0, 0));
/// let r = &sc.per_row[5];
/// assert_eq!(r.row, 5); // the record's data row
/// // One station alone: σ ≈ 150 nT; 4σ covers the injected 650 nT.
/// assert!((r.delta_bz_nt - 650.0).abs() < 4.0 * r.sigma_nt);
/// // Near-vertical tool: its axis lies close to the vertical/field plane.
/// assert!(r.conditioning > 0.9 && r.conditioning <= 1.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShortCollarSummary {
    /// Stations corrected.
    pub n_corrected: usize,
    /// Stations in the caution band (corrected, flagged).
    pub n_caution: usize,
    /// Stations where the correction is forbidden (left uncorrected).
    pub n_forbidden: usize,
    /// One entry per corrected row, in input order.
    pub per_row: Vec<ShortCollarRow>,
}

/// The short-collar correction of one row.
///
/// ```
/// use magfix::ShortCollarRow;
/// let r = ShortCollarRow { row: 12, delta_bz_nt: 640.0, sigma_nt: 150.0, conditioning: 0.95 };
/// assert_eq!(serde_json::to_string(&r).unwrap(),
///            r#"{"row":12,"delta_bz_nt":640.0,"sigma_nt":150.0,"conditioning":0.95}"#);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ShortCollarRow {
    /// The record's data row ([`SurveyRecord::row`], 0-based).
    pub row: usize,
    /// ΔBz removed, nT.
    pub delta_bz_nt: f64,
    /// 1σ of ΔBz, nT.
    pub sigma_nt: f64,
    /// `√(ĝz² + ĥz²)`: 1 with the tool axis in the vertical/horizontal-field
    /// plane, → 0 as it turns perpendicular to the field; σ grows as
    /// 1/conditioning.
    pub conditioning: f64,
}

/// Counts of QC failures in a group, and the worst deviations.
///
/// ```
/// use magfix::QcCounts;
/// assert_eq!(QcCounts::default().n_fail, 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct QcCounts {
    /// Rows checked.
    pub n_checked: usize,
    /// Rows failing any check.
    pub n_fail: usize,
    /// Rows failing G-total.
    pub n_g_total: usize,
    /// Rows failing B-total.
    pub n_b_total: usize,
    /// Rows failing dip.
    pub n_dip: usize,
    /// Worst |G − 1 g|, mg.
    pub worst_g_mg: f64,
    /// Worst |B − F|, nT.
    pub worst_b_nt: f64,
    /// Worst |dip − D|, degrees.
    pub worst_dip_deg: f64,
}

impl QcCounts {
    fn add(&mut self, flags: &QcFlags, g_mg: f64, b_nt: f64, dip_deg: f64) {
        self.n_checked += 1;
        self.n_fail += usize::from(!flags.is_pass());
        self.n_g_total += usize::from(flags.g_total);
        self.n_b_total += usize::from(flags.b_total);
        self.n_dip += usize::from(flags.dip);
        self.worst_g_mg = self.worst_g_mg.max(g_mg.abs());
        self.worst_b_nt = self.worst_b_nt.max(b_nt.abs());
        self.worst_dip_deg = self.worst_dip_deg.max(dip_deg.abs());
    }
}

/// The outcome of correcting one group: one row result per input record, in
/// order, and the summary.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::core::SurveyRecord;
/// # use magfix::simulate::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0],
/// #     toolface_step_deg: 30.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec { spike_fraction: 0.0, bursts: 0, ..ErrorSpec::default() },
/// #     ..RotationSpec::default()
/// # };
/// # let sim = simulate_rotation(&spec, 1)?;
/// # let records: Vec<SurveyRecord> = sim.rows.iter().enumerate()
/// #     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: None, sample: r.reading })
/// #     .collect();
/// # let opts = CorrectOptions { method: Method::Paper, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // The paper's method on a simulated rotation test: 12 toolface stations
/// // × 2 samples, hard iron (120, −80, 650) nT, 25 nT noise, no outliers.
/// let out = correct_group("azi079", &records, &opts)?;
/// assert_eq!(out.rows.len(), records.len());
/// assert_eq!((out.summary.n_samples, out.summary.method), (24, Method::Paper));
/// // Corrected azimuths of the 79° group: 25 nT noise on a ~21 000 nT
/// // horizontal field is ~0.07° per sample; 0.5° leaves room for the fit.
/// assert!(out.rows.iter().all(|r| (r.azi_deg.unwrap() - 79.0).abs() < 0.5));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GroupOutcome {
    /// One result per input record, in input order.
    pub rows: Vec<RowResult>,
    /// The group's summary.
    pub summary: GroupSummary,
    /// With [`CorrectOptions::split_runs`], when the group was split: the
    /// summary of each run (group `<group>#1`, `<group>#2`, … in input
    /// order; each states where it was split in a [`Warning::SplitRun`]).
    /// `rows` then hold each row's run's correction and `summary` is the
    /// one-run correction that located the change. Empty otherwise.
    pub runs: Vec<GroupSummary>,
}

/// The stage of the pipeline an error comes from.
///
/// ```
/// assert_eq!(magfix::Stage::Msa.to_string(), "MSA");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Stage {
    /// DBSCAN screening.
    Screening,
    /// The data-driven choice of DBSCAN's eps.
    AutoEps,
    /// The paper's ellipse fit and map to a circle.
    RadialCorrection,
    /// The paper's single-axis MSA for ΔBz.
    AxialCorrection,
    /// The joint radial/axial fit of the default method.
    JointFit,
    /// Brooks multi-station analysis.
    Msa,
    /// The short-collar correction of one row.
    ShortCollar,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stage::Screening => "DBSCAN",
            Stage::AutoEps => "auto eps",
            Stage::RadialCorrection => "radial correction",
            Stage::AxialCorrection => "axial correction (single-axis MSA)",
            Stage::JointFit => "joint radial/axial fit",
            Stage::Msa => "MSA",
            Stage::ShortCollar => "short-collar",
        })
    }
}

/// `group 'g'` or `group 'g', data row N`.
fn where_(group: &str, row: &Option<usize>) -> String {
    match row {
        Some(r) => format!("group '{group}', data row {r}"),
        None => format!("group '{group}'"),
    }
}

/// Errors of the pipeline. Each names the group and, where it applies, the
/// input row (0-based data row index of the record) and, for a bad reading,
/// the column ([`PipelineError::column`]). The fit's and the clustering's
/// own errors stay typed as the `source`. No message names a command-line
/// flag: a program embedding the library adds its own hints
/// ([`PipelineError::needs_reference`] says when a reference would help).
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method, PipelineError};
/// use magfix::core::{forward, Column, Reference, SurveyRecord, TrueAttitude};
/// let r = Reference::new(50_000.0, 65.0)?;
/// let att = TrueAttitude { inc_deg: 30.0, azi_deg: 79.0, gtf_deg: 0.0 };
/// let rec = |row| SurveyRecord { row, station: None, md: None, sample: forward(&att, &r, 1.0) };
/// // MSA fits the readings to a reference field: without one it refuses.
/// let opts = CorrectOptions { method: Method::Msa, ..CorrectOptions::default() };
/// let err = correct_group("run1", &[rec(0)], &opts).unwrap_err();
/// assert!(matches!(&err, PipelineError::NeedsReference { group, .. } if group == "run1"));
/// assert!(err.needs_reference());
/// assert!(err.to_string().starts_with("group 'run1'"));
/// // A non-finite reading is reported with its row and column.
/// let mut bad = rec(7);
/// bad.sample.b.x = f64::NAN;
/// let err = correct_group("run1", &[bad], &CorrectOptions::default()).unwrap_err();
/// assert!(matches!(err, PipelineError::BadRecord { row: 7, .. }));
/// assert_eq!((err.row(), err.column()), (Some(7), Some(Column::Bx)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// A record's readings are unusable (non-finite, zero or out of the
    /// physical range of [`magfix_core::Sample::check`]).
    #[error("group '{group}', data row {row}: {source}")]
    BadRecord {
        /// Group name.
        group: String,
        /// 0-based data row index.
        row: usize,
        /// What is wrong.
        source: CoreError,
    },
    /// An option is outside its valid range ([`CorrectOptions::validate`]).
    #[error("invalid options: {0}")]
    InvalidOptions(#[from] OptionsError),
    /// The G unit could not be detected.
    #[error("group '{group}': cannot tell the unit of G (median |G| = {median})")]
    UnknownGUnit {
        /// Group name.
        group: String,
        /// Median |G| of the group.
        median: f64,
    },
    /// The B unit could not be detected: the group's median |B| lies in
    /// none of the windows of [`BUnit::detect`].
    #[error(
        "group '{group}': cannot tell the unit of B (median |B| = {median}; the Earth's field reads 5000–200000 in nT, 5–200 in µT, 0.05–2 in gauss)"
    )]
    UnknownBUnit {
        /// Group name.
        group: String,
        /// Median |B| of the group, in the file's unit.
        median: f64,
    },
    /// The method needs an external reference field and none was given.
    #[error("group '{group}': {why}")]
    NeedsReference {
        /// Group name.
        group: String,
        /// Why the data alone do not suffice.
        why: String,
    },
    /// A fit refused the group's data (or, with `row`, one record's).
    #[error("{}: {stage}: {source}", where_(.group, .row))]
    Fit {
        /// Group name.
        group: String,
        /// The stage that refused.
        stage: Stage,
        /// The record concerned, when the fit is per row (short-collar).
        row: Option<usize>,
        /// The fit's error.
        source: FitError,
    },
    /// DBSCAN or its eps rule refused the group's data.
    #[error("group '{group}': {stage}: {source}")]
    Cluster {
        /// Group name.
        group: String,
        /// The stage ([`Stage::Screening`] or [`Stage::AutoEps`]).
        stage: Stage,
        /// The clustering's error.
        source: ClusterError,
    },
    /// Fewer samples than DBSCAN's `min_samples`.
    #[error("group '{group}': {n} samples are too few for DBSCAN with min_samples {min_samples}")]
    TooFewSamples {
        /// Group name.
        group: String,
        /// Samples in the group.
        n: usize,
        /// DBSCAN's min_samples.
        min_samples: usize,
    },
    /// A method cannot run on this group's data.
    #[error("group '{group}': {why}")]
    Refused {
        /// Group name.
        group: String,
        /// The reason.
        why: String,
    },
    /// Shared interference ([`CorrectOptions::shared_interference`]) was
    /// asked for where it does not apply: another method than the default,
    /// or a group that is not a rotation test.
    #[error("group '{group}': shared interference does not apply: {why}")]
    SharedNotApplicable {
        /// Group name (empty when about the options).
        group: String,
        /// Why.
        why: String,
    },
}

impl PipelineError {
    /// The data row the error is about, when it is about one.
    ///
    /// ```
    /// use magfix::PipelineError;
    /// let e = PipelineError::UnknownGUnit { group: "g".into(), median: 4.0 };
    /// assert_eq!(e.row(), None);
    /// ```
    pub fn row(&self) -> Option<usize> {
        match self {
            PipelineError::BadRecord { row, .. } => Some(*row),
            PipelineError::Fit { row, .. } => *row,
            _ => None,
        }
    }

    /// The sensor column the error is about, when it is about one.
    ///
    /// ```
    /// use magfix::PipelineError;
    /// use magfix::core::CoreError;
    /// let e = PipelineError::BadRecord { group: "g".into(), row: 3, source: CoreError::ZeroGravity };
    /// assert_eq!(e.column(), None); // all three G columns
    /// ```
    pub fn column(&self) -> Option<magfix_core::Column> {
        match self {
            PipelineError::BadRecord { source, .. } => source.column(),
            PipelineError::Fit {
                source: FitError::Core(c),
                ..
            } => c.column(),
            _ => None,
        }
    }

    /// `true` when an external reference field would let the group be
    /// corrected: the method needs one, or a term is unobservable from the
    /// data alone (meaningful when no reference was given).
    ///
    /// ```
    /// use magfix::PipelineError;
    /// let e = PipelineError::NeedsReference { group: "g".into(), why: "MSA needs one".into() };
    /// assert!(e.needs_reference());
    /// ```
    pub fn needs_reference(&self) -> bool {
        matches!(
            self,
            PipelineError::NeedsReference { .. }
                | PipelineError::Fit {
                    source: FitError::Unobservable { .. },
                    ..
                }
        )
    }
}

/// Median of |G| over records, used to detect the unit.
fn median_g_total(records: &[SurveyRecord]) -> f64 {
    median_of(records.iter().map(|r| r.sample.g.norm()).collect())
}

/// The upper median of a vector (`magfix_core::stats::upper_median`: a
/// value of the set; NaN when empty).
fn median_of(mut v: Vec<f64>) -> f64 {
    magfix_core::stats::upper_median(&mut v).unwrap_or(f64::NAN)
}

/// Resolves the G unit from the options or the data.
fn resolve_g_unit(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<GUnit, PipelineError> {
    if let Some(u) = opts.g_unit {
        return Ok(u);
    }
    if records.is_empty() {
        return Ok(GUnit::G);
    }
    let median = median_g_total(records);
    GUnit::detect(median).ok_or_else(|| {
        // A reading impossible in every unit is the reason, when there is
        // one (a huge value can be the median of a small group): name it.
        for r in records {
            let mut last = None;
            for u in GUnit::ALL {
                match r.sample.check_g(u) {
                    Ok(()) => {
                        last = None;
                        break;
                    }
                    Err(e) => last = Some(e),
                }
            }
            if let Some(source) = last {
                return PipelineError::BadRecord {
                    group: group.to_string(),
                    row: r.row,
                    source,
                };
            }
        }
        PipelineError::UnknownGUnit {
            group: group.to_string(),
            median,
        }
    })
}

/// Resolves the B unit from the options or the data.
fn resolve_b_unit(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<BUnit, PipelineError> {
    if let Some(u) = opts.b_unit {
        return Ok(u);
    }
    if records.is_empty() {
        return Ok(BUnit::Nt);
    }
    let median = median_of(records.iter().map(|r| r.sample.b.norm()).collect());
    BUnit::detect(median).ok_or_else(|| {
        // As for G: a reading impossible in every unit is the reason.
        for r in records {
            let mut last = None;
            for u in BUnit::ALL {
                let s = magfix_core::Sample::new(r.sample.g, r.sample.b * u.nt_per_unit());
                match s.check_b() {
                    Ok(()) => {
                        last = None;
                        break;
                    }
                    Err(e) => last = Some(e),
                }
            }
            if let Some(source) = last {
                // Named as read (in nT: the first unit).
                let source = magfix_core::Sample::new(r.sample.g, r.sample.b)
                    .check_b()
                    .err()
                    .unwrap_or(source);
                return PipelineError::BadRecord {
                    group: group.to_string(),
                    row: r.row,
                    source,
                };
            }
        }
        PipelineError::UnknownBUnit {
            group: group.to_string(),
            median,
        }
    })
}

/// Computes one row's output from the raw and corrected magnetometer vectors.
///
/// This is the final stage shared by every method.
// The per-row inputs of the final stage; a struct for them would only be
// built and taken apart again in the one caller.
#[allow(clippy::too_many_arguments)]
fn finish_row(
    group: &str,
    rec: &SurveyRecord,
    b_corr: &Vector3<f64>,
    opts: &CorrectOptions,
    unit: GUnit,
    noise_kind: Option<NoiseKind>,
    cluster: Option<i32>,
    mut notes: RowNotes,
    counts: &mut (QcCounts, QcCounts),
    dip_before: &mut Vec<f64>,
    want_azimuth: bool,
) -> Result<(RowResult, Option<f64>), PipelineError> {
    let bad = |source| PipelineError::BadRecord {
        group: group.to_string(),
        row: rec.row,
        source,
    };
    let g = &rec.sample.g;
    // Inclination and toolface depend on G only: once per row; the two
    // azimuths share them (same values as `attitude_with` twice).
    let (inc_deg, gtf_deg) = tilt(g).map_err(bad)?;
    if !rec.sample.b.iter().all(|v| v.is_finite()) {
        return Err(bad(CoreError::NonFinite { what: "B" }));
    }
    let defined = azimuth_defined(inc_deg, opts.min_inc_deg);
    let azi_raw_deg = if defined {
        azimuth_deg(g, &rec.sample.b)
    } else {
        None
    };
    // The corrected azimuth without the inclination threshold, when the row
    // shows it or the caller wants it (the per-sample azimuth noise).
    let azi_corr = if defined || want_azimuth {
        azimuth_deg(g, b_corr)
    } else {
        None
    };
    let azi_deg = if defined { azi_corr } else { None };
    let fc = field_components(g, b_corr).map_err(bad)?;
    notes.azimuth_undefined = azi_deg.is_none();
    let checks = match &opts.reference {
        Some(r) => {
            let before = field_components(g, &rec.sample.b).map_err(bad)?;
            let fb = QcFlags::check(&before, r, unit, &opts.tolerances);
            let fa = QcFlags::check(&fc, r, unit, &opts.tolerances);
            let dev = |f: &magfix_core::FieldComponents| {
                (
                    (f.g_total / unit.one_g() - 1.0) * 1000.0,
                    f.b_total - r.total_nt(),
                    f.dip_deg - r.dip_deg(),
                )
            };
            let (a, b, c) = dev(&before);
            counts.0.add(&fb, a, b, c);
            dip_before.push(c);
            let (a, b, c) = dev(&fc);
            counts.1.add(&fa, a, b, c);
            Some(fa)
        }
        None => None,
    };
    let (azi_true_deg, azi_grid_deg) = match (&opts.reference, azi_deg) {
        (Some(r), Some(a)) => (r.true_azimuth_deg(a), r.grid_azimuth_deg(a)),
        _ => (None, None),
    };
    let row = RowResult {
        inc_deg,
        azi_raw_deg,
        azi_deg,
        azi_true_deg,
        azi_grid_deg,
        gtf_deg,
        b_corr: *b_corr,
        g_total: fc.g_total,
        b_total: fc.b_total,
        dip_deg: fc.dip_deg,
        noise: noise_kind.is_some(),
        cluster,
        noise_kind,
        qc: RowQc { checks, notes },
    };
    Ok((row, azi_corr))
}

/// What a method produces before the shared final stage: the corrected B
/// per record and the method's diagnostics.
pub(crate) struct Corrected {
    pub azimuth_sigma_deg: Option<f64>,
    /// The per-sample azimuth noise, finished by [`finish_rows`] from the
    /// corrected azimuths it computes.
    pub azimuth_noise: Option<crate::methods::PendingAzimuthNoise>,
    pub method: Method,
    pub method_detail: String,
    pub b_corr: Vec<Vector3<f64>>,
    pub noise: Vec<Option<NoiseKind>>,
    pub cluster: Option<Vec<i32>>,
    pub notes: Option<Vec<RowNotes>>,
    pub reference_source: ReferenceSource,
    pub screening: Option<ScreenSummary>,
    pub ellipse: Option<EllipseSummary>,
    pub radial: Option<RadialSummary>,
    pub axial: Option<AxialSummary>,
    pub msa: Option<MsaSummary>,
    pub short_collar: Option<ShortCollarSummary>,
    pub interference_fit: Option<InterferenceEstimate>,
    pub warnings: Vec<Warning>,
}

impl Corrected {
    /// A method's result with no diagnostics yet: no screening (no noise,
    /// no clusters), no notes, an external reference; methods fill in the
    /// rest with struct-update syntax.
    pub(crate) fn new(method: Method, method_detail: String, b_corr: Vec<Vector3<f64>>) -> Self {
        let n = b_corr.len();
        Self {
            azimuth_sigma_deg: None,
            azimuth_noise: None,
            method,
            method_detail,
            b_corr,
            noise: vec![None; n],
            cluster: None,
            notes: None,
            reference_source: ReferenceSource::External,
            screening: None,
            ellipse: None,
            radial: None,
            axial: None,
            msa: None,
            short_collar: None,
            interference_fit: None,
            warnings: Vec::new(),
        }
    }

    /// No correction: the `_corr` columns equal the inputs.
    fn identity(records: &[SurveyRecord]) -> Self {
        Self {
            reference_source: ReferenceSource::None,
            ..Self::new(
                Method::None,
                "no correction: attitude and QC of the readings as given".to_string(),
                records.iter().map(|r| r.sample.b).collect(),
            )
        }
    }
}

/// A group's median dip before correction may depart from the reference's
/// by this much (degrees) before the data are taken to betray G and B in
/// different frames: an axial hard iron of ~9 000 nT would be needed
/// (1 000 nT moves the dip by about 1°).
pub const FRAME_DIP_LIMIT_DEG: f64 = 10.0;

/// Warnings where the data betray a wrong tool-frame convention.
///
/// What can be seen (and only that, see `AxisMap`): |G|, |B| and G·B are
/// unchanged by any rotation or reflection applied to both sensors, so a
/// mirrored common convention is invisible (the azimuth is mirrored
/// silently). A reversed z axis (common or of G) turns every inclination
/// I into 180° − I: a well (records with md, increasing down the file) whose
/// every row points up hole says so. G and B in different frames change
/// G·B, hence the dip: a median dip far from the reference's says so.
fn frame_warnings(
    records: &[SurveyRecord],
    rows: &[RowResult],
    opts: &CorrectOptions,
    mut dip_before: Vec<f64>,
) -> Vec<Warning> {
    let mut w = Vec::new();
    let mds: Vec<f64> = records.iter().filter_map(|r| r.md).collect();
    let increasing =
        mds.len() >= 2 && mds.windows(2).all(|p| p[0] <= p[1]) && mds[0] < mds[mds.len() - 1];
    if increasing && rows.iter().all(|r| r.inc_deg > 90.0) {
        let min = rows.iter().map(|r| r.inc_deg).fold(f64::INFINITY, f64::min);
        w.push(Warning::EveryRowUpHole { min_inc_deg: min });
    }
    if let Some(r) = &opts.reference {
        if !dip_before.is_empty() {
            let dev = median_of(std::mem::take(&mut dip_before));
            if dev.abs() > FRAME_DIP_LIMIT_DEG {
                w.push(Warning::DipFarFromReference {
                    deviation_deg: dev,
                    reference_dip_deg: r.dip_deg(),
                });
            }
        }
    }
    w
}

/// The final stage shared by every method: attitude and QC of every row.
pub(crate) fn finish_rows(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
    unit: GUnit,
    b_unit: BUnit,
    mut c: Corrected,
) -> Result<GroupOutcome, PipelineError> {
    let mut counts = (QcCounts::default(), QcCounts::default());
    // Sized once: collecting a Result iterator gives the Vec no size hint,
    // and regrowing it touched fresh pages a dozen times per group.
    let mut rows = Vec::with_capacity(records.len());
    let mut noise_acc = c.azimuth_noise.take();
    let mut dip_before = Vec::new();
    if opts.reference.is_some() {
        dip_before.reserve_exact(records.len());
    }
    for (i, r) in records.iter().enumerate() {
        let station = noise_acc.as_ref().and_then(|p| p.scatter.wants(i, r));
        let (row, azi_corr) = finish_row(
            group,
            r,
            &c.b_corr[i],
            opts,
            unit,
            c.noise[i],
            c.cluster.as_ref().map(|l| l[i]),
            c.notes.as_ref().map(|n| n[i]).unwrap_or_default(),
            &mut counts,
            &mut dip_before,
            station.is_some(),
        )?;
        rows.push(row);
        if let (Some(p), Some(st), Some(a)) = (noise_acc.as_mut(), station, azi_corr) {
            p.scatter.push(st, a);
        }
    }
    let mut warnings = c.warnings;
    warnings.extend(frame_warnings(records, &rows, opts, dip_before));
    let azimuth_noise_deg = noise_acc.and_then(|p| {
        let sn = p.scatter.finish();
        if let (Some(sa), Some(sn)) = (p.fit_sigma_deg, sn) {
            if let Some(w) = crate::methods::poor_conditioning_warning(sa, sn, p.conditioning) {
                warnings.insert(p.warning_at.min(warnings.len()), w);
            }
        }
        // Without a per-sample noise to judge it against, it is given.
        let earth = match sn {
            Some(sn) => crate::methods::material_earth_warning(&p, sn),
            None => p.earth_warning.clone(),
        };
        if let Some(w) = earth {
            warnings.insert(p.warning_at.min(warnings.len()), w);
        }
        sn
    });
    let n_noise = c.noise.iter().filter(|k| k.is_some()).count();
    let reference_source = match (opts.reference.is_some(), c.reference_source) {
        (true, _) => ReferenceSource::External,
        (false, s) => s,
    };
    let summary = GroupSummary {
        group: group.to_string(),
        method: c.method,
        method_detail: c.method_detail,
        n_samples: records.len(),
        n_noise,
        g_unit: unit,
        b_unit,
        reference: opts.reference,
        reference_source,
        n_residual_rejected: crate::methods::n_residual(&c.noise),
        azimuth_sigma_deg: c.azimuth_sigma_deg,
        azimuth_noise_deg,
        screening: c.screening,
        ellipse: c.ellipse,
        radial: c.radial,
        axial: c.axial,
        msa: c.msa,
        short_collar: c.short_collar,
        qc_before: opts.reference.map(|_| counts.0),
        qc_after: opts.reference.map(|_| counts.1),
        interference_fit: c.interference_fit,
        shared_interference: None,
        warnings,
    };
    Ok(GroupOutcome {
        rows,
        summary,
        runs: Vec::new(),
    })
}

/// Corrects one group of records with the chosen method.
///
/// Returns one [`RowResult`] per record, in order, and the group's summary.
/// Errors name the group and the data row.
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// let out = correct_group("empty", &[], &CorrectOptions { method: Method::None, ..Default::default() })?;
/// assert!(out.rows.is_empty());
/// # Ok::<(), magfix::PipelineError>(())
/// ```
pub fn correct_group(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<GroupOutcome, PipelineError> {
    let one = correct_one(group, records, opts)?;
    if !opts.split_runs || split_point(&one, records).is_none() {
        return Ok(one);
    }
    let mut parts = Vec::new();
    segment(group, records, opts, one.clone(), None, &mut parts)?;
    let of = parts.len();
    let mut rows = Vec::with_capacity(records.len());
    let mut runs = Vec::with_capacity(of);
    for (i, (o, change)) in parts.into_iter().enumerate() {
        rows.extend(o.rows);
        let mut summary = o.summary;
        summary.group = format!("{group}#{}", i + 1);
        summary.warnings.insert(
            0,
            Warning::SplitRun {
                parent: group.to_string(),
                run: i + 1,
                of,
                change: change.map(Box::new),
            },
        );
        runs.push(summary);
    }
    Ok(GroupOutcome {
        rows,
        summary: one.summary,
        runs,
    })
}

/// Where a group's correction found a change of the axial interference:
/// the index in `records` of the first record after it, and the warning.
fn split_point(o: &GroupOutcome, records: &[SurveyRecord]) -> Option<(usize, Warning)> {
    o.summary.warnings.iter().find_map(|w| match w {
        Warning::AxialChange { first_data_row, .. } => {
            let j = records.iter().position(|r| r.row >= *first_data_row)?;
            (j > 0).then(|| (j, w.clone()))
        }
        _ => None,
    })
}

/// Binary segmentation: `o` (the correction of `records`) is split at its
/// change, each part corrected and split again where it has a change of its
/// own; the parts, in order, go to `out` with the change that starts each.
fn segment(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
    o: GroupOutcome,
    change: Option<Warning>,
    out: &mut Vec<(GroupOutcome, Option<Warning>)>,
) -> Result<(), PipelineError> {
    match split_point(&o, records) {
        None => out.push((o, change)),
        Some((j, w)) => {
            let (a, b) = records.split_at(j);
            let left = correct_one(group, a, opts)?;
            segment(group, a, opts, left, change, out)?;
            let right = correct_one(group, b, opts)?;
            segment(group, b, opts, right, Some(w), out)?;
        }
    }
    Ok(())
}

/// [`correct_group`] without the split into runs.
fn correct_one(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<GroupOutcome, PipelineError> {
    opts.validate()?;
    if opts.shared_interference {
        let groups = [(group, records)];
        let mut out = crate::shared::correct_shared(&groups, opts)?;
        return out.pop().ok_or_else(|| PipelineError::Refused {
            group: group.to_string(),
            why: "internal error: the shared correction returned no group".to_string(),
        });
    }
    let p = prepare(group, records, opts)?;
    let records = p.records();
    let corrected = match opts.method {
        Method::None => Corrected::identity(records),
        _ if records.is_empty() => Corrected {
            method: opts.method,
            ..Corrected::identity(records)
        },
        Method::Paper => crate::methods::run_paper(group, records, opts)?,
        Method::Msa => crate::methods::run_msa(group, records, opts)?,
        Method::ShortCollar => crate::methods::run_short_collar(group, records, opts)?,
        Method::Auto => crate::methods::run_auto(group, records, opts)?,
    };
    finish_rows(group, records, opts, p.g_unit, p.b_unit, corrected)
}

/// A group's records ready for the stages: B in nT, every reading checked,
/// and the units that were used.
pub(crate) struct Prepared<'a> {
    /// Unit of G.
    pub g_unit: GUnit,
    /// Unit of the input's B (the records are in nT).
    pub b_unit: BUnit,
    borrowed: &'a [SurveyRecord],
    converted: Option<Vec<SurveyRecord>>,
}

impl Prepared<'_> {
    /// The records, B in nT.
    pub(crate) fn records(&self) -> &[SurveyRecord] {
        self.converted.as_deref().unwrap_or(self.borrowed)
    }
}

/// What [`correct_group`] does before any stage: non-finite readings
/// refused, the units resolved, B converted to nT and every reading checked.
pub(crate) fn prepare<'a>(
    group: &str,
    records: &'a [SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Prepared<'a>, PipelineError> {
    // Non-finite readings first, before any median of the group.
    for r in records {
        if let Some(i) = r
            .sample
            .g
            .iter()
            .chain(r.sample.b.iter())
            .position(|v| !v.is_finite())
        {
            let value = if i < 3 {
                r.sample.g[i]
            } else {
                r.sample.b[i - 3]
            };
            return Err(PipelineError::BadRecord {
                group: group.to_string(),
                row: r.row,
                source: CoreError::NonFiniteReading {
                    column: magfix_core::Column::ALL[i],
                    value,
                },
            });
        }
    }
    let unit = resolve_g_unit(group, records, opts)?;
    let b_unit = resolve_b_unit(group, records, opts)?;
    // Readings not in nT are converted once, here: every stage after works
    // in nT (the nT path borrows the records as they are).
    let converted = (b_unit != BUnit::Nt).then(|| {
        let k = b_unit.nt_per_unit();
        records
            .iter()
            .map(|r| SurveyRecord {
                sample: magfix_core::Sample::new(r.sample.g, r.sample.b * k),
                ..*r
            })
            .collect::<Vec<_>>()
    });
    let checked = converted.as_deref().unwrap_or(records);
    // Every reading (B now in nT) within the physical bounds of
    // `Sample::check`: no stage sees a zero, an overflowing or a vanishing
    // vector (a huge reading converted from gauss is caught here too).
    for r in checked {
        r.sample
            .check(unit)
            .map_err(|source| PipelineError::BadRecord {
                group: group.to_string(),
                row: r.row,
                source,
            })?;
    }
    Ok(Prepared {
        g_unit: unit,
        b_unit,
        borrowed: records,
        converted,
    })
}
