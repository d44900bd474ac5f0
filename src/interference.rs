//! The interference a joint fit estimated, with its uncertainty, and a
//! group's part of a run with shared interference (summary sections).

use magfix_fit::joint::JointFit;
use magfix_fit::shared::GroupTerm;

/// The joint fit's interference with its uncertainty: parameters in the
/// order of [`magfix_fit::joint::PARAM_NAMES`] (`bx, by, bz` in nT, then
/// `Cxx, Cxy, Cyy` of the inverse x–y soft-iron block applied to the
/// measured (Bx, By)).
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// # let (records, opts) = magfix::doc_setup::paper_rotation()?;
/// // The default method's joint fit on a simulated rotation test: 12
/// // toolface stations × 2 samples, hard iron (120, −80, 650) nT, 25 nT noise.
/// let opts = CorrectOptions { method: Method::Auto, ..opts };
/// let e = correct_group("azi079", &records, &opts)?.summary.interference_fit.unwrap();
/// assert!((e.hard_iron_nt[2] - 650.0).abs() < 4.0 * e.hard_iron_sigma_nt[2]);
/// assert!((0..6).all(|i| (e.correlation[i][i] - 1.0).abs() < 1e-12) && !e.scale_held);
/// assert_eq!(e.n_samples, 24);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InterferenceEstimate {
    /// Hard iron `b` (tool frame), nT.
    pub hard_iron_nt: [f64; 3],
    /// Its 1σ, nT.
    pub hard_iron_sigma_nt: [f64; 3],
    /// `C`, the correction applied to the measured (Bx, By), row by row.
    pub correction_xy: [[f64; 2]; 2],
    /// 1σ of `Cxx, Cxy, Cyy`.
    pub correction_xy_sigma: [f64; 3],
    /// The soft-iron x–y block `S_xy = C⁻¹`, row by row.
    pub soft_iron_xy: [[f64; 2]; 2],
    /// Correlation of the six parameters.
    pub correlation: [[f64; 6]; 6],
    /// `true` when the isotropic x–y scale was held (not observable).
    pub scale_held: bool,
    /// The fit's conditioning figure ([`JointFit::conditioning`]).
    pub conditioning: f64,
    /// Samples the fit used.
    pub n_samples: usize,
}

impl InterferenceEstimate {
    /// From a joint fit.
    pub(crate) fn from_fit(fit: &JointFit) -> Self {
        let (c, s, b, sb) = (
            &fit.correction_xy,
            &fit.soft_xy,
            &fit.hard_iron,
            &fit.sigma_hard_iron_nt,
        );
        Self {
            hard_iron_nt: [b.x, b.y, b.z],
            hard_iron_sigma_nt: [sb.x, sb.y, sb.z],
            correction_xy: [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]],
            correction_xy_sigma: fit.sigma_correction_xy,
            soft_iron_xy: [[s[(0, 0)], s[(0, 1)]], [s[(1, 0)], s[(1, 1)]]],
            correlation: std::array::from_fn(|i| std::array::from_fn(|j| fit.correlation[(i, j)])),
            scale_held: fit.scale_fixed,
            conditioning: fit.conditioning,
            n_samples: fit.n,
        }
    }

    /// The six parameters with `C` scaled by `scale_nt` (so all are nT)
    /// and their covariance in the same units.
    pub(crate) fn scaled(&self, scale_nt: f64) -> (nalgebra::Vector6<f64>, nalgebra::Matrix6<f64>) {
        let c = &self.correction_xy;
        let p = nalgebra::Vector6::new(
            self.hard_iron_nt[0],
            self.hard_iron_nt[1],
            self.hard_iron_nt[2],
            c[0][0] * scale_nt,
            0.5 * (c[0][1] + c[1][0]) * scale_nt,
            c[1][1] * scale_nt,
        );
        let sd = [
            self.hard_iron_sigma_nt[0],
            self.hard_iron_sigma_nt[1],
            self.hard_iron_sigma_nt[2],
            self.correction_xy_sigma[0] * scale_nt,
            self.correction_xy_sigma[1] * scale_nt,
            self.correction_xy_sigma[2] * scale_nt,
        ];
        let cov = nalgebra::Matrix6::from_fn(|i, j| self.correlation[i][j] * sd[i] * sd[j]);
        (p, cov)
    }
}

/// The agreement test of a run with shared interference (the same in every
/// group's summary).
///
/// ```
/// use magfix::SharedAgreement;
/// let a = SharedAgreement { chi2: 50.2, dof: 54, p_value: 0.62, alpha: 0.001, residual_sigma_nt: 25.1, agree: true, disagreeing: vec![], excluded: vec![] };
/// assert!(a.agree && a.p_value >= a.alpha);
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SharedAgreement {
    /// `Σ χ²_k` over the groups with their own fit (see
    /// [`magfix_fit::shared`]).
    pub chi2: f64,
    /// Its degrees of freedom (0: fewer than two groups with their own fit,
    /// nothing tested).
    pub dof: usize,
    /// `P(χ²(dof) > chi2)`.
    pub p_value: f64,
    /// The level below which the groups are said to disagree
    /// ([`SHARED_AGREEMENT_ALPHA`](crate::SHARED_AGREEMENT_ALPHA)).
    pub alpha: f64,
    /// The pooled residual σ of the groups' own fits, nT.
    pub residual_sigma_nt: f64,
    /// `p_value ≥ alpha`.
    pub agree: bool,
    /// The groups in the fit whose own term has `p < alpha` (for a group
    /// the test cannot test, its mean residual's:
    /// [`SharedInterferenceSummary::mean_residual_term`]).
    pub disagreeing: Vec<String>,
    /// The groups left out of the shared fit: their own terms rejected the
    /// fit over every group, and the others agree without them
    /// ([`Warning::ExternalDisturbance`](crate::Warning::ExternalDisturbance)).
    /// The test above is over the groups in the fit.
    pub excluded: Vec<String>,
}

/// A group's part of a run with shared interference
/// ([`GroupSummary::shared_interference`](crate::GroupSummary::shared_interference); the shared fit itself is the
/// group's [`GroupSummary::interference_fit`](crate::GroupSummary::interference_fit)).
///
/// ```
/// use magfix::simulate::{simulate_rotation, RotationSpec};
/// use magfix::{correct_groups, CorrectOptions};
/// use magfix::core::SurveyRecord;
/// let mut spec = RotationSpec::shared_iron_bench();
/// spec.azimuths_deg = vec![30.0, 68.8, 150.0];
/// spec.samples_per_station = 2;
/// let sim = simulate_rotation(&spec, 3)?;
/// let recs: Vec<Vec<SurveyRecord>> = (0..3).map(|g| sim.rows.iter().enumerate()
///     .filter(|(_, r)| r.group == g)
///     .map(|(i, r)| SurveyRecord { row: i, station: Some(r.station as u32), md: None, sample: r.reading })
///     .collect()).collect();
/// let groups: Vec<(&str, &[SurveyRecord])> = sim.groups.iter().map(String::as_str).zip(recs.iter().map(Vec::as_slice)).collect();
/// let opts = CorrectOptions { reference: Some(spec.reference), shared_interference: true, ..CorrectOptions::default() };
/// let out = correct_groups(&groups, &opts)?;
/// let s = out[1].summary.shared_interference.as_ref().unwrap();
/// assert_eq!(s.groups, ["azi030", "azi68.8", "azi150"]);
/// // Alone, the bearing on the singular curve holds its scale; shared, the
/// // other bearings determine it.
/// assert!(s.own.as_ref().unwrap().scale_held);
/// assert!(!out[1].summary.interference_fit.as_ref().unwrap().scale_held);
/// // The held group is not tested: two groups × 6 − 6 shared parameters.
/// assert!(s.agreement.agree && s.agreement.dof == 6 + 6 - 6 && s.term.is_none());
/// // Nothing left out; the mean azimuth's σ adds the noise's share of the mean.
/// assert!(s.agreement.excluded.is_empty() && !s.excluded);
/// assert!(s.azimuth_mean_sigma_deg.unwrap() > out[1].summary.azimuth_sigma_deg.unwrap());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SharedInterferenceSummary {
    /// The groups the interference was fitted over, in order.
    pub groups: Vec<String>,
    /// Whether they agree with it.
    pub agreement: SharedAgreement,
    /// This group's own fit (its interference as if fitted alone), `None`
    /// when it could not be fitted alone ([`Self::own_error`]).
    pub own: Option<InterferenceEstimate>,
    /// Why it could not, in words.
    pub own_error: Option<String>,
    /// This group's term of the agreement test.
    pub term: Option<GroupTerm>,
    /// For a group the agreement test cannot test (its own fit held its
    /// scale or failed), the test of its mean residual against the shared
    /// fit ([`magfix_fit::shared::mean_residual_term`], 2 dof).
    pub mean_residual_term: Option<GroupTerm>,
    /// `true` when its term (or its mean residual's) has `p < alpha`.
    pub disagrees: bool,
    /// `true` when the group was left out of the shared fit
    /// ([`SharedAgreement::excluded`]).
    pub excluded: bool,
    /// Circular mean of the group's corrected azimuths (rows not flagged
    /// as noise), degrees.
    pub azimuth_deg: Option<f64>,
    /// 1σ of [`Self::azimuth_deg`], degrees: the correction's share of the
    /// mean and the sensor noise's share (`azimuth_noise_deg / √n` over its
    /// `n` rows) in quadrature. The correction's share is the group's
    /// `azimuth_sigma_deg` (one row's) with the fitted parameters entering
    /// through the rows' mean azimuth gradient instead of each row's: their
    /// error moves the rows' azimuths differently round the toolface and
    /// partly cancels in the mean.
    pub azimuth_mean_sigma_deg: Option<f64>,
    /// The same with the group's own fit's correction, degrees.
    pub own_azimuth_deg: Option<f64>,
}
