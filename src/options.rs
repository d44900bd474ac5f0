//! The options of a correction: the method, DBSCAN and MSA choices, the
//! reference and its uncertainty, the QC tolerances, and their validation.

use magfix_cluster::ClusterError;
use magfix_core::DEFAULT_MIN_INC_DEG;

use magfix_core::{BUnit, GUnit, QcTolerances, Reference};
use std::fmt;

/// Which correction to run.
///
/// ```
/// use magfix::Method;
/// assert_eq!("short-collar".parse::<Method>(), Ok(Method::ShortCollar));
/// assert_eq!(Method::Paper.to_string(), "paper");
/// ```
///
/// Methods get added: a `match` outside magfix needs a `_` arm.
///
/// ```compile_fail
/// fn name(m: magfix::Method) -> &'static str {
///     match m {
///         magfix::Method::Auto => "auto",
///         magfix::Method::Paper => "paper",
///         magfix::Method::Msa => "msa",
///         magfix::Method::ShortCollar => "short-collar",
///         magfix::Method::None => "none",
///     }
/// }
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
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
    /// it at the ellipse's value ([`Warning::ScaleNotObservable`](crate::Warning::ScaleNotObservable)): the
    /// azimuth's change over ±this fraction of the scale is folded into
    /// [`GroupSummary::azimuth_sigma_deg`](crate::GroupSummary::azimuth_sigma_deg). Must be finite, in (0, 0.5].
    pub xy_scale_sigma: f64,
    /// The reference field's own uncertainty: the prior of the reference
    /// correction MSA estimates.
    pub reference_uncertainty: ReferenceUncertainty,
    /// Split a group where MSA finds a change of the axial interference
    /// ([`Warning::AxialChange`](crate::Warning::AxialChange)) and correct each part as a run of its own,
    /// again split where a part has a change of its own (binary
    /// segmentation; the change-point test's threshold is the stop). The
    /// runs are in [`GroupOutcome::runs`](crate::GroupOutcome::runs), labelled `<group>#1`, `<group>#2`,
    /// … in input order. Default `false`: the change is only warned about.
    pub split_runs: bool,
    /// One tool at several attitudes (default `false`): the groups of a
    /// run share one hard-iron vector and one x–y soft-iron block, fitted
    /// across all of them ([`correct_groups`](crate::correct_groups)), each group keeping its own
    /// attitude, screening and QC; each summary then holds the shared fit
    /// and the test that the groups agree with it
    /// ([`GroupSummary::shared_interference`](crate::GroupSummary::shared_interference)). Applies to the default
    /// method on rotation tests only ([`PipelineError::SharedNotApplicable`](crate::PipelineError::SharedNotApplicable)
    /// elsewhere).
    pub shared_interference: bool,
}

/// How far the reference field may be from the true one: the Gaussian prior
/// of the reference correction (ΔF, ΔD) that Brooks MSA estimates with the
/// interference terms.
///
/// ```
/// use magfix::ReferenceUncertainty;
/// use magfix::ReferenceKind;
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
    /// # use magfix::ReferenceKind;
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

/// Default [`CorrectOptions::xy_scale_sigma`]: the joint fit's own scale
/// prior, [`magfix_fit::joint::DEFAULT_SCALE_SIGMA`] (3 %, 1σ; why that
/// value is documented there). Set it from a calibration of the tool where
/// one exists.
///
/// ```
/// assert_eq!(magfix::DEFAULT_XY_SCALE_SIGMA, magfix::CorrectOptions::default().xy_scale_sigma);
/// ```
pub const DEFAULT_XY_SCALE_SIGMA: f64 = magfix_fit::joint::DEFAULT_SCALE_SIGMA;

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
    /// [`correct_group`](crate::correct_group) calls this first, so a service gets the same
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
