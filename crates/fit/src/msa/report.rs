//! What a solve reports: estimates with their estimability, per-station
//! residuals and azimuth σ, the reference correction and an axial change.

use super::model::corrected;
use super::terms::{MsaTerms, NEUTRAL};
use crate::lm::Termination;
use crate::owsg::ReferencePrior;
use magfix_core::{Interference, Matrix3, Vector3};
use nalgebra::DMatrix;

/// Whether a term could be estimated from the data.
///
/// ```
/// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// # use magfix_fit::msa::{msa, MsaOptions, Station};
/// # let r = Reference::new(48_000.0, 60.0)?;
/// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
/// # // 24 stations: varied inclination, azimuth and toolface; biased readings.
/// # let stations: Vec<Station> = (0..24)
/// #     .map(|i| {
/// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
/// #         let s = forward(&att, &r, 1.0);
/// #         Station::new(s.g, interf.apply(&s.b))
/// #     })
/// #     .collect();
/// # let rep = msa(&stations, &r, &MsaOptions::default())?;
/// use magfix_fit::msa::Estimability;
/// // Varied attitudes determine all three biases.
/// assert!(rep.bias.iter().all(|e| e.estimable == Estimability::Yes));
/// assert!(rep.all_estimable());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Estimability {
    /// Estimated and well conditioned.
    Yes,
    /// Estimated, but the data barely constrain it: the value is not to be
    /// trusted whatever its sigma says.
    PoorlyConditioned {
        /// Why, with the figure and its threshold.
        why: String,
    },
    /// Not estimated (held at its neutral value: 0 nT, scale 1, cross
    /// coupling 0).
    No {
        /// Why.
        why: String,
    },
}

/// `yes`, `poorly conditioned: …` or `no: …`, as the summaries print it.
///
/// ```
/// use magfix_fit::msa::Estimability;
/// assert_eq!(Estimability::Yes.to_string(), "yes");
/// assert_eq!(Estimability::No { why: "held".into() }.to_string(), "no: held");
/// ```
impl std::fmt::Display for Estimability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Estimability::Yes => f.write_str("yes"),
            Estimability::PoorlyConditioned { why } => write!(f, "poorly conditioned: {why}"),
            Estimability::No { why } => write!(f, "no: {why}"),
        }
    }
}

/// One estimated term.
///
/// ```
/// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// # use magfix_fit::msa::{msa, MsaOptions, Station};
/// # let r = Reference::new(48_000.0, 60.0)?;
/// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
/// # // 24 stations: varied inclination, azimuth and toolface; biased readings.
/// # let stations: Vec<Station> = (0..24)
/// #     .map(|i| {
/// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
/// #         let s = forward(&att, &r, 1.0);
/// #         Station::new(s.g, interf.apply(&s.b))
/// #     })
/// #     .collect();
/// # let rep = msa(&stations, &r, &MsaOptions::default())?;
/// // Noise-free data: each bias is recovered (1e-3 nT covers the solver's
/// // convergence tolerance).
/// for (e, truth) in rep.bias.iter().zip([150.0, -80.0, 400.0]) {
///     assert!((e.value - truth).abs() < 1e-3);
///     assert!(e.sigma.is_some_and(|s| s.is_finite() && s >= 0.0));
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Value (nT for biases, dimensionless for scales).
    pub value: f64,
    /// 1σ (same unit); `None` when the term was not estimated or the normal
    /// matrix is singular.
    pub sigma: Option<f64>,
    /// Whether the value can be trusted.
    pub estimable: Estimability,
}

/// Residuals of one station against the reference.
///
/// ```
/// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// # use magfix_fit::msa::{msa, MsaOptions, Station};
/// # let r = Reference::new(48_000.0, 60.0)?;
/// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
/// # // 24 stations: varied inclination, azimuth and toolface; biased readings.
/// # let stations: Vec<Station> = (0..24)
/// #     .map(|i| {
/// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
/// #         let s = forward(&att, &r, 1.0);
/// #         Station::new(s.g, interf.apply(&s.b))
/// #     })
/// #     .collect();
/// # let rep = msa(&stations, &r, &MsaOptions::default())?;
/// // The biases disturb |B| before the correction; after it the residual is gone.
/// let st = &rep.stations[5];
/// assert!(st.before.db_total_nt.abs() > 10.0);
/// assert!(st.after.db_total_nt.abs() < 1e-3 && st.after.ddip_deg.abs() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldResidual {
    /// Bv − Bv_ref, nT.
    pub dbv_nt: f64,
    /// Bh − Bh_ref, nT.
    pub dbh_nt: f64,
    /// |B| − F, nT.
    pub db_total_nt: f64,
    /// Dip − D, degrees.
    pub ddip_deg: f64,
}

/// Per-station outcome of [`msa`](super::msa).
///
/// ```
/// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// # use magfix_fit::msa::{msa, MsaOptions, Station};
/// # let r = Reference::new(48_000.0, 60.0)?;
/// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
/// # // 24 stations: varied inclination, azimuth and toolface; biased readings.
/// # let stations: Vec<Station> = (0..24)
/// #     .map(|i| {
/// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
/// #         let s = forward(&att, &r, 1.0);
/// #         Station::new(s.g, interf.apply(&s.b))
/// #     })
/// #     .collect();
/// # let rep = msa(&stations, &r, &MsaOptions::default())?;
/// assert_eq!(rep.stations.len(), 24);
/// let st = &rep.stations[4];
/// assert_eq!((st.n_samples, st.excluded.as_deref()), (1, None));
/// assert!((st.inc_deg - 30.0).abs() < 1e-9);
/// // The corrected azimuth is the true one (60°).
/// assert!(st.azi_deg.is_some_and(|a| (a - 60.0).abs() < 1e-4));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StationResult {
    /// Station id of the input.
    pub station: Option<u32>,
    /// Row of the first sample.
    pub first_row: usize,
    /// Samples averaged.
    pub n_samples: usize,
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Toolface used for the gap test (gravity, or magnetic at low
    /// inclination), degrees.
    pub toolface_deg: f64,
    /// Magnetic azimuth from the raw readings (`None` near vertical).
    pub azi_raw_deg: Option<f64>,
    /// Magnetic azimuth after the correction.
    pub azi_deg: Option<f64>,
    /// Residuals before the correction.
    pub before: FieldResidual,
    /// Residuals after the correction.
    pub after: FieldResidual,
    /// Robust z-score of the corrected residual (see the module docs).
    pub z_score: f64,
    /// `Some(reason)` when the station was excluded from the final solve.
    pub excluded: Option<String>,
    /// 1σ of the corrected azimuth due to the correction itself, degrees:
    /// the solved terms' covariance, plus the terms held for lack of
    /// observability through their OWSG prior (see the [module docs](super#azimuth-σ)).
    /// `None` when the azimuth is undefined or the normal matrix singular.
    pub azi_sigma_param_deg: Option<f64>,
    /// 1σ of the corrected azimuth in all, degrees: `azi_sigma_param_deg`
    /// and the station's own sensor noise (the a-posteriori magnetometer
    /// noise and the accelerometer noise measured from the scatter of |G|)
    /// in quadrature.
    pub azi_sigma_deg: Option<f64>,
}

/// The estimated correction of the reference field: the true field is
/// estimated as `F + ΔF` with dip `D + ΔD`, each with its posterior 1σ
/// (data and prior together). `estimable` is
/// [`Estimability::PoorlyConditioned`] when the term is *prior-dominated*
/// (its σ above `1/√2` of the prior's: the data add less information than
/// the prior), so the value is mostly the prior's zero.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::msa::{msa, MsaOptions, Station};
/// // Readings made in a field 150 nT stronger and 0.15° steeper than the
/// // reference given; a BHA bias of 700 nT along z.
/// let given = Reference::new(50_000.0, 65.0)?;
/// let truth = Reference::new(50_150.0, 65.15)?;
/// let st: Vec<Station> = (0..60).map(|i| {
///     let att = TrueAttitude { inc_deg: 5.0 + 1.4 * i as f64, azi_deg: 20.0 + i as f64, gtf_deg: 97.0 * i as f64 };
///     let s = forward(&att, &truth, 1.0);
///     Station::new(s.g, s.b + Vector3::new(0.0, 0.0, 700.0))
/// }).collect();
/// let rep = msa(&st, &given, &MsaOptions::default())?;
/// let rc = rep.reference_correction.as_ref().ok_or("no correction")?;
/// // Noise-free: the correction and the bias are recovered.
/// assert!((rc.total_nt.value - 150.0).abs() < 0.1 && (rc.dip_deg.value - 0.15).abs() < 1e-4);
/// assert!((rep.bias[2].value - 700.0).abs() < 0.1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceCorrection {
    /// The prior used.
    pub prior: ReferencePrior,
    /// ΔF, nT.
    pub total_nt: Estimate,
    /// ΔD, degrees.
    pub dip_deg: Estimate,
    /// `F + ΔF`, nT.
    pub corrected_total_nt: f64,
    /// `D + ΔD`, degrees.
    pub corrected_dip_deg: f64,
}

/// Result of [`msa`](super::msa).
///
/// ```
/// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// # use magfix_fit::msa::{msa, MsaOptions, Station};
/// # let r = Reference::new(48_000.0, 60.0)?;
/// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
/// # // 24 stations: varied inclination, azimuth and toolface; biased readings.
/// # let stations: Vec<Station> = (0..24)
/// #     .map(|i| {
/// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
/// #         let s = forward(&att, &r, 1.0);
/// #         Station::new(s.g, interf.apply(&s.b))
/// #     })
/// #     .collect();
/// # let rep = msa(&stations, &r, &MsaOptions::default())?;
/// use magfix_fit::msa::MsaTerms;
/// assert_eq!(rep.terms, MsaTerms::Biases);
/// assert!(rep.scale.is_none() && rep.cross.is_none());
/// assert_eq!(rep.n_used, 24);
/// assert!(rep.rounds_converged && rep.termination.is_converged());
/// // The correction removes the fitted bias (1e-3 nT: solver tolerance).
/// let b = rep.correct(&interf.apply(&Vector3::new(1.0e4, 2.0e4, 3.0e4)));
/// assert!((b - Vector3::new(1.0e4, 2.0e4, 3.0e4)).norm() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MsaReport {
    /// Terms of the model.
    pub terms: MsaTerms,
    /// bx, by, bz (nT).
    pub bias: [Estimate; 3],
    /// sx, sy, sz with [`MsaTerms::BiasesAndScales`] and
    /// [`MsaTerms::BiasesScalesCross`].
    pub scale: Option<[Estimate; 3]>,
    /// The symmetric x–y cross-coupling sxy (dimensionless, near 0) with
    /// [`MsaTerms::BiasesScalesCross`].
    pub cross: Option<Estimate>,
    /// The estimated correction of the reference field (with
    /// [`MsaOptions::reference_prior`](super::MsaOptions::reference_prior)).
    pub reference_correction: Option<ReferenceCorrection>,
    /// Names of the terms actually solved for, the order of `covariance`
    /// and `correlation` (a subset of [`ALL_TERM_NAMES`](super::ALL_TERM_NAMES)).
    pub solved: Vec<&'static str>,
    /// Covariance of the solved terms (a-posteriori scaled); `None` when the
    /// normal matrix is singular.
    pub covariance: Option<DMatrix<f64>>,
    /// Correlation matrix of the solved terms; `None` when singular.
    pub correlation: Option<DMatrix<f64>>,
    /// Variance inflation factor of each solved term.
    pub vif: Vec<f64>,
    /// A-posteriori noise per sample and component, nT: `√(χ²/(2N − p))`.
    pub sigma_b_nt: f64,
    /// `(sigma_b_nt / prior)²` when a prior noise was given.
    pub variance_factor: Option<f64>,
    /// Pooled within-station scatter per component, nT, when stations have
    /// repeated samples.
    pub repeat_sigma_nt: Option<f64>,
    /// Largest toolface gap of the used stations, degrees.
    pub toolface_gap_deg: f64,
    /// Weighted RMS of `√(1 − sin²I sin²A)` over the used stations.
    pub axial_sensitivity: f64,
    /// Robust z threshold of the outlier test.
    pub outlier_threshold_z: f64,
    /// Number of stations in the final solve.
    pub n_used: usize,
    /// RMS over the used stations of [`StationResult::azi_sigma_param_deg`]:
    /// the azimuth uncertainty the correction itself leaves, degrees.
    pub azimuth_sigma_deg: Option<f64>,
    /// Weighted sum of the squared (Bv, Bh) residuals of the used stations,
    /// nT² (the prior's part of the cost excluded).
    pub rss_nt2: f64,
    /// Bayesian information criterion of the solve, `m ln(RSS/m) + k ln m`
    /// with `m = 2 n_used` residuals and `k` solved terms: of two models on
    /// the same stations, the one with the smaller value is preferred.
    pub bic: f64,
    /// Per-station results, in input order.
    pub stations: Vec<StationResult>,
    /// Solve → exclude rounds done.
    pub rounds: usize,
    /// `false` when `max_rounds` was reached with the station set still changing.
    pub rounds_converged: bool,
    /// Termination of the final LM solve.
    pub termination: Termination,
    /// LM iterations summed over all rounds.
    pub lm_iterations: usize,
    /// The strongest change of the axial interference along the stations
    /// (see [`AxialChange`]), when it exceeds the threshold.
    pub axial_change: Option<AxialChange>,
}

impl MsaReport {
    /// The fitted correction as an [`Interference`] (`S = diag(s)`, plus
    /// `S_xy = S_yx = sxy` with [`MsaTerms::BiasesScalesCross`]), every
    /// solved term applied whatever its estimability (check
    /// [`MsaReport::all_estimable`] first).
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// let i = rep.interference();
    /// // Noise-free: the fitted hard iron is the injected one (1e-3 nT).
    /// assert!((i.hard_iron - interf.hard_iron).norm() < 1e-3);
    /// assert_eq!(i.soft_iron, Matrix3::identity());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn interference(&self) -> Interference {
        let b = Vector3::new(self.bias[0].value, self.bias[1].value, self.bias[2].value);
        let s = match &self.scale {
            Some(s) => Vector3::new(s[0].value, s[1].value, s[2].value),
            None => Vector3::new(1.0, 1.0, 1.0),
        };
        let mut m = Matrix3::from_diagonal(&s);
        if let Some(c) = &self.cross {
            m[(0, 1)] = c.value;
            m[(1, 0)] = c.value;
        }
        Interference::new(b, m)
    }

    /// Every term of the model in [`ALL_TERM_NAMES`](super::ALL_TERM_NAMES) order: bias, then
    /// scale and cross when the model has them.
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// let names: Vec<_> = ALL_TERM_NAMES.iter().zip(rep.estimates()).map(|(n, _)| *n).collect();
    /// assert_eq!(names, ["bx", "by", "bz"]);
    /// let bz = rep.estimates().nth(2).unwrap();
    /// assert!((bz.value - 400.0).abs() < 1e-3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn estimates(&self) -> impl Iterator<Item = &Estimate> {
        self.bias
            .iter()
            .chain(self.scale.iter().flatten())
            .chain(self.cross.iter())
    }

    /// `true` when every term of the model is [`Estimability::Yes`].
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// // Varied inclination, azimuth and toolface: every bias is estimable.
    /// assert!(rep.all_estimable());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn all_estimable(&self) -> bool {
        self.estimates().all(|e| e.estimable == Estimability::Yes)
    }

    /// The corrected field `S⁻¹ b_meas − b` of one reading (`S` as in
    /// [`MsaReport::interference`]).
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// let b = rep.correct(&Vector3::new(1.0, 2.0, 3.0));
    /// assert!((b - Vector3::new(-149.0, 82.0, -397.0)).norm() < 1e-3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn correct(&self, b_meas: &Vector3<f64>) -> Vector3<f64> {
        let mut th = NEUTRAL;
        for (t, e) in th.iter_mut().zip(self.estimates()) {
            *t = e.value;
        }
        corrected(b_meas, &th)
    }
}

/// A change of the axial interference along the stations of one group (a
/// BHA change inside what the file calls one run), located by a two-part
/// fit.
///
/// The one-run fit is extended, for every split of the used stations (in
/// input order, at least [`MIN_RUN_STATIONS`] on each side), by one term:
/// a step `δ` of the axial bias bz from the split on, every other term
/// shared and refitted with it. Linearised at the one-run solution `θ̂` (its
/// Jacobian `J`, prior rows included, and residual `r`), the step's column
/// `u` (the bz column on the stations after the split) lowers the residual
/// sum of squares by exactly the least-squares amount
///
/// ```text
/// ΔRSS = (uᵀP r)² / (uᵀP u),   P = I − J (JᵀJ)⁻¹ Jᵀ,   δ = −uᵀP r / uᵀP u
/// ```
///
/// — the projection `P` is what lets bz, the scales and the reference
/// correction re-adjust to the step instead of blurring it. The split with
/// the largest ΔRSS is the change; its statistic is
/// `z = √(ΔRSS / s₂²)` with `s₂² = (RSS − ΔRSS)/(dof − 1)` the noise of the
/// two-part fit (`z²` is the F statistic of the added term, 1 and `dof − 1`
/// degrees of freedom), and it is reported when `z > max(5, √(2 ln(N/0.01)))`
/// (a Bonferroni bound over the N splits, floored at 5σ). The axial bias
/// before and after the change, with their 1σ, are those of the two-part fit.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::msa::{msa, MsaOptions, Station};
/// let r = Reference::new(50_000.0, 65.0)?;
/// // The axial bias jumps from 400 to 1300 nT at station 40 of 80.
/// let st: Vec<Station> = (0..80).map(|i| {
///     let att = TrueAttitude { inc_deg: 10.0 + 0.8 * i as f64, azi_deg: 30.0 + i as f64, gtf_deg: 77.0 * i as f64 };
///     let s = forward(&att, &r, 1.0);
///     let bz = if i < 40 { 400.0 } else { 1300.0 };
///     Station::new(s.g, s.b + Vector3::new(0.0, 0.0, bz) + Vector3::new(3.0, -2.0, 1.0) * ((i * 7 % 5) as f64))
/// }).collect();
/// let rep = msa(&st, &r, &MsaOptions::default())?;
/// let c = rep.axial_change.ok_or("no change found")?;
/// assert_eq!(c.first_station, 40);
/// assert!((c.shift_nt - 900.0).abs() < 30.0);
/// assert!((c.bz_before_nt.0 - 400.0).abs() < 30.0 && (c.bz_after_nt.0 - 1300.0).abs() < 30.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialChange {
    /// Index (in the stations given) of the first station after the change.
    pub first_station: usize,
    /// 0-based row of that station's first sample.
    pub first_row: usize,
    /// The axial bias after minus before, nT (`δ`).
    pub shift_nt: f64,
    /// The axial bias before the change and its 1σ, nT.
    pub bz_before_nt: (f64, f64),
    /// The axial bias after the change and its 1σ, nT.
    pub bz_after_nt: (f64, f64),
    /// How much the two-part fit lowers the weighted residual sum of
    /// squares, nT².
    pub delta_rss_nt2: f64,
    /// The test statistic `√F` (σ units).
    pub z: f64,
    /// The threshold it exceeded.
    pub threshold: f64,
}

/// Fewest stations on each side of an [`AxialChange`].
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::msa::{msa, MsaOptions, Station, MIN_RUN_STATIONS};
/// let r = Reference::new(50_000.0, 65.0)?;
/// // 80 stations; the axial bias jumps by 900 nT at station `at`.
/// let change_at = |at: usize| -> Result<Option<usize>, Box<dyn std::error::Error>> {
///     let st: Vec<Station> = (0..80).map(|i| {
///         let att = TrueAttitude { inc_deg: 10.0 + 0.8 * i as f64, azi_deg: 30.0 + i as f64, gtf_deg: 77.0 * i as f64 };
///         let s = forward(&att, &r, 1.0);
///         let bz = if i < at { 400.0 } else { 1300.0 };
///         Station::new(s.g, s.b + Vector3::new(0.0, 0.0, bz) + Vector3::new(3.0, -2.0, 1.0) * ((i * 7 % 5) as f64))
///     }).collect();
///     Ok(msa(&st, &r, &MsaOptions::default())?.axial_change.map(|c| c.first_station))
/// };
/// assert_eq!(MIN_RUN_STATIONS, 10);
/// // A run of MIN_RUN_STATIONS stations at either end is found,
/// assert_eq!(change_at(MIN_RUN_STATIONS)?, Some(MIN_RUN_STATIONS));
/// assert_eq!(change_at(80 - MIN_RUN_STATIONS)?, Some(80 - MIN_RUN_STATIONS));
/// // a shorter one is not located where it is.
/// assert_ne!(change_at(MIN_RUN_STATIONS - 4)?, Some(MIN_RUN_STATIONS - 4));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const MIN_RUN_STATIONS: usize = 10;
