//! Several groups at once: shared interference (one tool at several
//! attitudes, [`CorrectOptions::shared_interference`]) and the warnings that
//! need every group of a run.
//!
//! With shared interference, every group is a rotation test of the same
//! instrument: one hard-iron vector (the axial ΔBz included) and one x–y
//! soft-iron block, fixed in the tool frame, are fitted over all groups'
//! inliers ([`magfix_fit::shared::fit_shared`]); each group keeps its own
//! attitude (computed per sample from G and the corrected B), its DBSCAN
//! screening, its own robust fit's residual rejection and its QC. Each
//! group's own fit is kept too, for the agreement test
//! ([`magfix_fit::shared::agreement`]) reported in every summary.

use crate::finish::finish_rows;
use crate::methods::common::{azimuth_rms_change, ellipse_summary, fit_error};
use crate::methods::{
    NEAR_SINGULAR_CONDITIONING, is_rotation_like, joint_azimuth_sigma, joint_variance_curve,
    readmit,
};
use crate::prepare::{Prepared, prepare};
use crate::scatter::StationScatter;
use crate::screen::screen;
use crate::stage::{Corrected, PendingAzimuthNoise};
use crate::{
    AxialSummary, CorrectOptions, GroupOutcome, GroupSummary, Method, NoiseKind, PipelineError,
    RadialSummary, Stage, Warning,
};
use magfix_core::stats::chi2_survival;
use magfix_core::{Reference, Sample, SurveyRecord, Vector3};
use magfix_fit::joint::{JointFit, JointInit, JointOptions, ScaleMode, fit_joint_from};
use magfix_fit::robust::{RobustOptions, RobustReport, robust_joint};
use magfix_fit::shared::{Agreement, GroupFit, GroupTerm, agreement, fit_shared};

/// Below this p-value the groups are taken not to share their
/// interference ([`Warning::SharedInterferenceRejected`]); at or above it,
/// groups "agree" ([`Warning::SharedInterferenceSuggested`]). 0.001: a tool
/// that is one tool is called two at most once in a thousand runs.
///
/// ```
/// assert_eq!(magfix::SHARED_AGREEMENT_ALPHA, 0.001);
/// ```
pub const SHARED_AGREEMENT_ALPHA: f64 = 0.001;

/// The joint fit's interference with its uncertainty: parameters in the
/// order of [`magfix_fit::joint::PARAM_NAMES`] (`bx, by, bz` in nT, then
/// `Cxx, Cxy, Cyy` of the inverse x–y soft-iron block applied to the
/// measured (Bx, By)).
///
/// ```
/// use magfix::InterferenceEstimate;
/// use magfix::core::{forward, Reference, TrueAttitude};
/// use magfix::fit::joint::{fit_joint, JointOptions};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let s: Vec<_> = (0..36)
///     .map(|k| { let mut x = forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0); x.b.z += 700.0; x })
///     .collect();
/// let e = InterferenceEstimate::from_fit(&fit_joint(&s, None, &r, &JointOptions::default())?);
/// assert!((e.hard_iron_nt[2] - 700.0).abs() < 1e-3);
/// assert!((e.correlation[2][2] - 1.0).abs() < 1e-12 && !e.scale_held);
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
    ///
    /// ```
    /// # use magfix::InterferenceEstimate;
    /// # use magfix::core::{forward, Reference, TrueAttitude};
    /// # use magfix::fit::joint::{fit_joint, JointOptions};
    /// # let r = Reference::new(50_000.0, 60.0)?;
    /// # let s: Vec<_> = (0..36).map(|k| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0)).collect();
    /// let fit = fit_joint(&s, None, &r, &JointOptions::default())?;
    /// assert_eq!(InterferenceEstimate::from_fit(&fit).n_samples, 36);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_fit(fit: &JointFit) -> Self {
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
    fn scaled(&self, scale_nt: f64) -> (nalgebra::Vector6<f64>, nalgebra::Matrix6<f64>) {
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
/// let a = SharedAgreement { chi2: 50.2, dof: 54, p_value: 0.62, alpha: 0.001, residual_sigma_nt: 25.1, agree: true, disagreeing: vec![] };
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
    /// ([`SHARED_AGREEMENT_ALPHA`]).
    pub alpha: f64,
    /// The pooled residual σ of the groups' own fits, nT.
    pub residual_sigma_nt: f64,
    /// `p_value ≥ alpha`.
    pub agree: bool,
    /// The groups whose own term has `p < alpha`.
    pub disagreeing: Vec<String>,
}

/// A group's part of a run with shared interference
/// ([`GroupSummary::shared_interference`]; the shared fit itself is the
/// group's [`GroupSummary::interference_fit`]).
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
    /// `true` when its term has `p < alpha`.
    pub disagrees: bool,
    /// Circular mean of the group's corrected azimuths (rows not flagged
    /// as noise), degrees.
    pub azimuth_deg: Option<f64>,
    /// The same with the group's own fit's correction, degrees.
    pub own_azimuth_deg: Option<f64>,
}

/// The warnings that need every group of a run: where a group's x–y scale
/// is not (or only weakly) observable at its attitude
/// ([`Warning::ScaleNotObservable`], [`Warning::ScaleWeaklyObservable`]) and
/// at least two other groups have well-determined interference estimates
/// that agree with each other ([`agreement_of_estimates`],
/// `p ≥` [`SHARED_AGREEMENT_ALPHA`]), the group gets
/// [`Warning::SharedInterferenceSuggested`]. Runs with shared interference
/// are left alone. [`correct_groups`](crate::correct_groups) calls this; a caller correcting
/// group by group ([`correct_group`](crate::correct_group)) calls it on all the summaries at the
/// end.
///
/// ```
/// use magfix::add_cross_group_warnings;
/// // Nothing to compare: nothing added.
/// add_cross_group_warnings(&mut []);
/// ```
pub fn add_cross_group_warnings(summaries: &mut [&mut GroupSummary]) {
    if summaries.iter().any(|s| s.shared_interference.is_some()) {
        return;
    }
    let weak = |s: &GroupSummary| {
        s.warnings.iter().any(|w| {
            matches!(
                w,
                Warning::ScaleNotObservable { .. } | Warning::ScaleWeaklyObservable { .. }
            )
        })
    };
    let mut others: Vec<(&str, &InterferenceEstimate)> = Vec::new();
    let mut scale_nt = f64::NAN;
    for s in summaries.iter() {
        if let (Some(e), false) = (&s.interference_fit, weak(s)) {
            others.push((&s.group, e));
            if let Some(r) = &s.reference {
                scale_nt = r.total_nt();
            }
        }
    }
    if others.len() < 2 || !summaries.iter().any(|s| weak(s)) {
        return;
    }
    let ests: Vec<&InterferenceEstimate> = others.iter().map(|(_, e)| *e).collect();
    let Some((chi2, dof, p_value)) = agreement_of_estimates(&ests, scale_nt) else {
        return;
    };
    if p_value < SHARED_AGREEMENT_ALPHA {
        return;
    }
    let agreeing: Vec<String> = others.iter().map(|(g, _)| g.to_string()).collect();
    for s in summaries.iter_mut() {
        if s.interference_fit.is_some() && weak(s) {
            s.warnings.push(Warning::SharedInterferenceSuggested {
                agreeing: agreeing.clone(),
                chi2,
                dof,
                p_value,
            });
        }
    }
}

/// Whether interference estimates of several groups agree within their σ:
/// the χ² of their differences from their inverse-covariance-weighted mean,
/// `Σ (p_k − p̄)ᵀ Σ_k⁻¹ (p_k − p̄)`, on `6 (K − 1)` degrees of freedom, with
/// the soft-iron terms in nT at `scale_nt` (the reference field's total).
/// Returns `(χ², dof, p)`; `None` with fewer than two estimates, a held
/// scale among them or a covariance that is not positive definite.
///
/// ```
/// use magfix::{agreement_of_estimates, InterferenceEstimate};
/// use magfix::core::{forward, Reference, TrueAttitude};
/// use magfix::fit::joint::{fit_joint, JointOptions};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let est = |azi: f64, bz: f64| -> Result<InterferenceEstimate, Box<dyn std::error::Error>> {
///     let s: Vec<_> = (0..72).map(|k| {
///         let mut x = forward(&TrueAttitude { inc_deg: 50.0, azi_deg: azi, gtf_deg: 5.0 * k as f64 }, &r, 1.0);
///         x.b.z += bz;
///         x.b += magfix::core::Vector3::new((k as f64 + azi).sin(), (2.0 * k as f64).cos(), (0.3 * k as f64).sin());
///         x
///     }).collect();
///     Ok(InterferenceEstimate::from_fit(&fit_joint(&s, None, &r, &JointOptions::default())?))
/// };
/// let (a, b, c) = (est(30.0, 700.0)?, est(150.0, 700.0)?, est(150.0, 800.0)?);
/// let (_, dof, p) = agreement_of_estimates(&[&a, &b], 50_000.0).unwrap();
/// assert!(dof == 6 && p > 0.001);
/// let (_, _, p) = agreement_of_estimates(&[&a, &c], 50_000.0).unwrap();
/// assert!(p < 1e-6); // 100 nT of axial hard iron apart
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn agreement_of_estimates(
    estimates: &[&InterferenceEstimate],
    scale_nt: f64,
) -> Option<(f64, usize, f64)> {
    if estimates.len() < 2 || estimates.iter().any(|e| e.scale_held) || !(scale_nt > 0.0) {
        return None;
    }
    let mut parts = Vec::with_capacity(estimates.len());
    let mut wsum = nalgebra::Matrix6::<f64>::zeros();
    let mut wp = nalgebra::Vector6::<f64>::zeros();
    for e in estimates {
        let (p, cov) = e.scaled(scale_nt);
        let w = cov.cholesky()?.inverse();
        wsum += w;
        wp += w * p;
        parts.push((p, w));
    }
    let mean = wsum.cholesky()?.solve(&wp);
    let chi2: f64 = parts
        .iter()
        .map(|(p, w)| {
            let d = p - mean;
            (d.transpose() * w * d)[(0, 0)]
        })
        .sum();
    let dof = 6 * (estimates.len() - 1);
    chi2.is_finite()
        .then(|| (chi2, dof, chi2_survival(chi2, dof)))
}

/// The group label of errors about the shared fit itself.
const SHARED_LABEL: &str = "(shared)";

/// One group's stages up to its own fit.
struct Own<'a> {
    name: &'a str,
    prepared: Prepared<'a>,
    samples: Vec<Sample>,
    screened: crate::Screened,
    /// Its own robust joint fit, or why it failed.
    fit: Result<RobustReport<JointFit>, PipelineError>,
}

impl Own<'_> {
    /// The samples the shared fit uses: the own fit's inliers, or DBSCAN's
    /// where there is no own fit.
    fn mask(&self) -> Vec<bool> {
        match &self.fit {
            Ok(rep) => rep.inliers.clone(),
            Err(_) => self.screened.inliers(),
        }
    }
}

/// [`correct_groups`](crate::correct_groups) with shared interference.
pub(crate) fn correct_shared(
    groups: &[(&str, &[SurveyRecord])],
    opts: &CorrectOptions,
) -> Result<Vec<GroupOutcome>, PipelineError> {
    let first = groups.first().map_or("", |g| g.0);
    if opts.method != Method::Auto {
        return Err(PipelineError::SharedNotApplicable {
            group: first.to_string(),
            why: format!(
                "it is the default method's joint fit over several rotation tests; the {} method \
                 corrects each group on its own",
                opts.method
            ),
        });
    }
    let reference = opts
        .reference
        .as_ref()
        .ok_or_else(|| PipelineError::NeedsReference {
            group: first.to_string(),
            why: "the shared interference is fitted against the reference field's total and dip"
                .to_string(),
        })?;
    let mut owns = Vec::with_capacity(groups.len());
    for &(name, records) in groups {
        let prepared = prepare(name, records, opts)?;
        let recs = prepared.records();
        if recs.is_empty() || !is_rotation_like(recs) {
            return Err(PipelineError::SharedNotApplicable {
                group: name.to_string(),
                why: "the group is not a rotation test (one inclination, the toolface turned \
                      through the circle); shared interference is fitted over rotation tests — \
                      a well's stations are corrected together by multi-station analysis"
                    .to_string(),
            });
        }
        let samples: Vec<Sample> = recs.iter().map(|r| r.sample).collect();
        let screened = screen(name, recs, opts.eps, opts.min_samples)?;
        let fit = robust_joint(
            &samples,
            Some(&screened.inliers()),
            reference,
            &JointOptions::default(),
            &RobustOptions::default(),
        )
        .map_err(|e| fit_error(name, Stage::JointFit, e));
        owns.push(Own {
            name,
            prepared,
            samples,
            screened,
            fit,
        });
    }
    let all: Vec<Sample> = owns
        .iter()
        .flat_map(|o| o.samples.iter().copied())
        .collect();
    let masks: Vec<Vec<bool>> = owns.iter().map(Own::mask).collect();
    let all_mask: Vec<bool> = masks.iter().flatten().copied().collect();
    let own_fits: Vec<&JointFit> = owns
        .iter()
        .filter_map(|o| o.fit.as_ref().ok().map(|r| &r.fit))
        .collect();
    if own_fits.is_empty() {
        // No group could be fitted alone: the first one's reason.
        if let Some(Err(e)) = owns.into_iter().next().map(|o| o.fit) {
            return Err(e);
        }
        return Ok(Vec::new());
    }
    let shared = fit_shared(
        &all,
        &all_mask,
        reference,
        &own_fits,
        &JointOptions::default(),
    )
    .map_err(|e| fit_error(SHARED_LABEL, Stage::JointFit, e))?;
    // Groups whose own fit held its scale are not tested (see
    // `magfix_fit::shared`).
    let test = agreement(
        &shared,
        &owns
            .iter()
            .map(|o| {
                let r = o.fit.as_ref().ok().filter(|r| !r.fit.scale_fixed)?;
                Some(GroupFit {
                    samples: &o.samples,
                    mask: &r.inliers,
                    fit: &r.fit,
                })
            })
            .collect::<Vec<_>>(),
        reference,
    )
    .map_err(|e| fit_error(SHARED_LABEL, Stage::JointFit, e))?;
    let names: Vec<String> = owns.iter().map(|o| o.name.to_string()).collect();
    let agreement = summary_of(&test, &names);
    let mut out = Vec::with_capacity(owns.len());
    for (k, own) in owns.iter().enumerate() {
        let corrected = shared_group(own, &shared, &all, &all_mask, reference, opts);
        let recs = own.prepared.records();
        let mut o = finish_rows(
            own.name,
            recs,
            opts,
            own.prepared.g_unit,
            own.prepared.b_unit,
            corrected,
        )?;
        let mean_azimuth = |b: &dyn Fn(&Sample) -> Vector3<f64>| {
            magfix_core::stats::circular_mean_deg(
                o.rows
                    .iter()
                    .zip(&own.samples)
                    .filter(|(r, _)| !r.noise && r.azi_deg.is_some())
                    .filter_map(|(_, s)| magfix_core::azimuth_deg(&s.g, &b(s))),
            )
        };
        let azimuth_deg = mean_azimuth(&|s| shared.correct(&s.b));
        let own_azimuth_deg = own
            .fit
            .as_ref()
            .ok()
            .and_then(|r| mean_azimuth(&|s| r.fit.correct(&s.b)));
        let term = test.terms.get(k).copied().flatten();
        let disagrees = term.is_some_and(|t| t.p_value < SHARED_AGREEMENT_ALPHA);
        if !agreement.agree && (disagrees || agreement.disagreeing.is_empty()) {
            o.summary
                .warnings
                .push(Warning::SharedInterferenceRejected {
                    chi2: agreement.chi2,
                    dof: agreement.dof,
                    p_value: agreement.p_value,
                    groups: agreement.disagreeing.clone(),
                });
        }
        o.summary.shared_interference = Some(SharedInterferenceSummary {
            groups: names.clone(),
            agreement: agreement.clone(),
            own: own
                .fit
                .as_ref()
                .ok()
                .map(|r| InterferenceEstimate::from_fit(&r.fit)),
            own_error: own.fit.as_ref().err().map(ToString::to_string),
            term,
            disagrees,
            azimuth_deg,
            own_azimuth_deg,
        });
        out.push(o);
    }
    Ok(out)
}

/// The summary form of the agreement test.
fn summary_of(test: &Agreement, names: &[String]) -> SharedAgreement {
    SharedAgreement {
        chi2: test.chi2,
        dof: test.dof,
        p_value: test.p_value,
        alpha: SHARED_AGREEMENT_ALPHA,
        residual_sigma_nt: test.residual_sigma_nt,
        agree: test.p_value >= SHARED_AGREEMENT_ALPHA,
        disagreeing: names
            .iter()
            .zip(&test.terms)
            .filter(|(_, t)| t.is_some_and(|t| t.p_value < SHARED_AGREEMENT_ALPHA))
            .map(|(n, _)| n.clone())
            .collect(),
    }
}

/// One group's correction with the shared fit.
fn shared_group(
    own: &Own<'_>,
    shared: &JointFit,
    all: &[Sample],
    all_mask: &[bool],
    reference: &Reference,
    opts: &CorrectOptions,
) -> Corrected {
    let samples = &own.samples;
    let mut noise = own.screened.noise_kinds();
    let b_corr: Vec<Vector3<f64>> = samples.iter().map(|s| shared.correct(&s.b)).collect();
    let mut screening = own.screened.summary.clone();
    let inliers = own.mask();
    if let Ok(rep) = &own.fit {
        for (k, inl) in noise.iter_mut().zip(&rep.inliers) {
            if k.is_none() && !inl {
                *k = Some(NoiseKind::Residual);
            }
        }
        screening.n_readmitted = readmit(samples, &b_corr, rep, reference, &mut noise);
    }
    let mut warnings = Vec::new();
    let fitted = joint_azimuth_sigma(shared, samples, &inliers);
    let azimuth_sigma_deg =
        if shared.scale_fixed || shared.conditioning < NEAR_SINGULAR_CONDITIONING {
            // Even across the groups the x–y scale is (nearly) undetermined:
            // the prior's share, from refits of all groups at the scale ± its
            // 1σ, on top of the fitted parameters' share.
            let prior = held_scale_sigma(shared, all, all_mask, samples, &inliers, reference, opts);
            warnings.push(if shared.scale_fixed {
                Warning::ScaleNotObservable {
                    conditioning: shared.conditioning,
                    scale_sigma: opts.xy_scale_sigma,
                    sigma_deg: prior,
                }
            } else {
                Warning::ScaleWeaklyObservable {
                    conditioning: shared.conditioning,
                    scale_sigma: opts.xy_scale_sigma,
                    sigma_deg: prior,
                }
            });
            match (prior, fitted) {
                (Some(p), Some(f)) => Some(p.hypot(f)),
                _ => None,
            }
        } else {
            fitted
        };
    let noise_warning_at = warnings.len();
    if !shared.termination.is_converged() {
        warnings.push(Warning::JointNotConverged {
            termination: shared.termination,
        });
    }
    let c = shared.correction_xy;
    let radial = RadialSummary {
        centre_nt: [shared.hard_iron.x, shared.hard_iron.y],
        centre_sigma_nt: Some([shared.sigma_hard_iron_nt.x, shared.sigma_hard_iron_nt.y]),
        matrix: [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]],
        xy_scale: c.determinant().abs().sqrt(),
    };
    let (v_before, v_after) = match &own.fit {
        Ok(rep) => (
            rep.fit.v_before,
            magfix_fit::shared::rss(shared, samples, &rep.inliers, reference)
                .map_or(f64::NAN, |(s, n)| s / n.max(1) as f64),
        ),
        Err(_) => (f64::NAN, f64::NAN),
    };
    let axial = AxialSummary {
        delta_bz_nt: shared.hard_iron.z,
        sigma_nt: shared.sigma_hard_iron_nt.z,
        self_referenced: false,
        v_before: if v_before.is_finite() { v_before } else { 0.0 },
        v_after: if v_after.is_finite() { v_after } else { 0.0 },
        conditioning: shared.conditioning,
        variance_curve: joint_variance_curve(shared, samples, &b_corr, &inliers, reference),
    };
    let ellipse = own
        .fit
        .as_ref()
        .ok()
        .and_then(|r| r.fit.ellipse.as_ref())
        .map(ellipse_summary);
    let azimuth_noise = Some(PendingAzimuthNoise {
        scatter: StationScatter::new(own.prepared.records(), inliers),
        warning_at: noise_warning_at,
        conditioning: shared.conditioning,
        fit_sigma_deg: azimuth_sigma_deg,
        earth_warning: None,
    });
    Corrected {
        azimuth_sigma_deg,
        azimuth_noise,
        noise,
        cluster: Some(own.screened.clustering.labels.clone()),
        screening: Some(screening),
        ellipse,
        radial: Some(radial),
        axial: Some(axial),
        interference_fit: Some(InterferenceEstimate::from_fit(shared)),
        warnings,
        ..Corrected::new(
            Method::Auto,
            "rotation test, interference shared by all groups: DBSCAN and a robust joint fit per \
             group screen the samples, then one hard iron and one x–y soft-iron block are fitted \
             against the reference over every group's inliers"
                .to_string(),
            b_corr,
        )
    }
}

/// The azimuth's 1σ on `samples` (a group) from the x–y scale prior, with
/// the shared fit's scale moved by ± the prior's 1σ and the other five
/// parameters refitted over all groups (`all`, `all_mask`): the RMS over
/// the group of the larger azimuth change. `None` when a refit fails.
fn held_scale_sigma(
    shared: &JointFit,
    all: &[Sample],
    all_mask: &[bool],
    samples: &[Sample],
    inliers: &[bool],
    reference: &Reference,
    opts: &CorrectOptions,
) -> Option<f64> {
    let fixed = JointOptions {
        scale_mode: ScaleMode::Fixed,
        ..JointOptions::default()
    };
    let refit = |f: f64| {
        let b = shared.hard_iron;
        let init = JointInit {
            correction_xy: shared.correction_xy * f,
            hard_iron: Vector3::new(b.x * f, b.y * f, b.z),
        };
        fit_joint_from(all, Some(all_mask), reference, &init, &fixed).ok()
    };
    let s = opts.xy_scale_sigma;
    let (hi, lo) = (refit(1.0 + s)?, refit(1.0 - s)?);
    azimuth_rms_change(shared, &[&hi, &lo], samples, inliers)
}
