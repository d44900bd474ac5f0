//! The per-group summary and its sections (the summary JSON).

use crate::{Method, MsaTerm, MsaTermsChoice, RowResult};
use magfix_core::{BUnit, GUnit, QcFlags};

use crate::Warning;
use crate::warning::{as_display, opt_as_display};
use crate::{InterferenceEstimate, SharedInterferenceSummary};
use magfix_core::Reference;
use magfix_fit::lm::Termination;
use magfix_fit::msa::Estimability;
use std::fmt;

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
    /// [`CorrectOptions::shared_interference`](crate::CorrectOptions::shared_interference).
    pub shared_interference: Option<SharedInterferenceSummary>,
    /// Every warning raised for this group (an array of sentences in the
    /// JSON).
    pub warnings: Vec<Warning>,
}

/// DBSCAN screening of one group.
///
/// ```
/// # use magfix::correct_group;
/// # let (records, opts) = magfix::doc_setup::paper_rotation()?;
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
/// # use magfix::correct_group;
/// # let (records, opts) = magfix::doc_setup::paper_rotation()?;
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
/// # use magfix::correct_group;
/// # let (records, opts) = magfix::doc_setup::paper_rotation()?;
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
/// # use magfix::correct_group;
/// # let (records, opts) = magfix::doc_setup::paper_rotation()?;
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

/// One estimated parameter of Brooks MSA.
///
/// ```
/// # use magfix::{correct_group, CorrectOptions, Method};
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let records = magfix::doc_setup::records(&simulate_well(&spec, 3)?);
/// # let opts = CorrectOptions { method: Method::Msa, reference: Some(spec.reference), ..CorrectOptions::default() };
/// // A simulated well: 20 stations, hard iron (120, −80, 650) nT, 25 nT noise.
/// let out = correct_group("run1", &records, &opts)?;
/// let msa = out.summary.msa.unwrap();
/// let names: Vec<&str> = msa.estimates.iter().map(|e| e.name.name()).collect();
/// assert_eq!(names, ["bx", "by", "bz"]);
/// let bz = &msa.estimates[2];
/// assert_eq!(bz.estimable, magfix::Estimability::Yes);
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
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let records = magfix::doc_setup::records(&simulate_well(&spec, 3)?);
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
/// # use magfix::simulate::{simulate_well, FieldOffset, WellSpec};
/// // A well whose true field is 150 nT stronger than the reference given.
/// let spec = WellSpec { true_field_offset: FieldOffset { total_nt: 150.0, dip_deg: 0.0 }, ..WellSpec::default() };
/// # let records = magfix::doc_setup::records(&simulate_well(&spec, 3)?);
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
/// use magfix::Estimability;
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
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec::default();
/// # let records = magfix::doc_setup::records(&simulate_well(&spec, 3)?);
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
/// use magfix::Rejection;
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
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let records = magfix::doc_setup::records(&simulate_well(&spec, 3)?);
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
/// # use magfix::simulate::{simulate_well, Disturbance, WellSpec};
/// # let spec = WellSpec {
/// #     stations: 20,
/// #     disturbance: Some(Disturbance { start: 10, count: 1, ned_nt: [3000.0, 0.0, 3000.0] }),
/// #     ..WellSpec::default()
/// # };
/// # let records = magfix::doc_setup::records(&simulate_well(&spec, 3)?);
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
    /// The station id of its records ([`SurveyRecord::station`](magfix_core::SurveyRecord::station)); `None`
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
/// # use magfix::simulate::{simulate_well, WellSpec};
/// # let spec = WellSpec { stations: 20, ..WellSpec::default() };
/// # let records = magfix::doc_setup::records(&simulate_well(&spec, 3)?);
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
    /// Mean over the corrected stations of the squared residual against the
    /// reference ÷ its predicted variance (1 when none). Above 1 the data
    /// hold errors the stated priors do not (soft iron, larger cross-axial
    /// biases), and the rows' `azi_sigma_deg` are scaled by its square root.
    /// `None` (absent from the JSON) when it is not finite: the rows'
    /// `azi_sigma_deg` are then withheld
    /// ([`Warning::ShortCollarSigmaWithheld`](crate::Warning::ShortCollarSigmaWithheld)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub variance_factor: Option<f64>,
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
    /// The record's data row ([`SurveyRecord::row`](magfix_core::SurveyRecord::row), 0-based).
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
    pub(crate) fn add(&mut self, flags: &QcFlags, g_mg: f64, b_nt: f64, dip_deg: f64) {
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
/// # use magfix::{correct_group, Method};
/// # let (records, opts) = magfix::doc_setup::paper_rotation()?;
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
    /// With [`CorrectOptions::split_runs`](crate::CorrectOptions::split_runs), when the group was split: the
    /// summary of each run (group `<group>#1`, `<group>#2`, … in input
    /// order; each states where it was split in a [`Warning::SplitRun`]).
    /// `rows` then hold each row's run's correction and `summary` is the
    /// one-run correction that located the change. Empty otherwise.
    pub runs: Vec<GroupSummary>,
}
