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
use crate::interference::{InterferenceEstimate, SharedAgreement, SharedInterferenceSummary};
use crate::methods::common::{azimuth_rms_change, ellipse_summary, fit_error};
use crate::methods::{
    NEAR_SINGULAR_CONDITIONING, is_rotation_like, joint_azimuth_sigma, joint_mean_azimuth_sigma,
    joint_variance_curve, readmit,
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
use magfix_fit::shared::{
    Agreement, GroupFit, GroupTerm, agreement, fit_shared, mean_residual_term,
};

/// Below this p-value the groups are taken not to share their
/// interference ([`Warning::SharedInterferenceRejected`]); at or above it,
/// groups "agree" ([`Warning::SharedInterferenceSuggested`]). 0.001: a tool
/// that is one tool is called two at most once in a thousand runs.
///
/// ```
/// assert_eq!(magfix::SHARED_AGREEMENT_ALPHA, 0.001);
/// ```
pub const SHARED_AGREEMENT_ALPHA: f64 = 0.001;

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
/// use magfix::{agreement_of_estimates, InterferenceEstimate, SHARED_AGREEMENT_ALPHA};
/// // Uncorrelated estimates: 5 nT on the hard iron, 1e-4 on `C` (5 nT at
/// // the 50 000 nT scale).
/// let est = |bz: f64| InterferenceEstimate {
///     hard_iron_nt: [120.0, -80.0, bz],
///     hard_iron_sigma_nt: [5.0; 3],
///     correction_xy: [[1.0, 0.0], [0.0, 1.0]],
///     correction_xy_sigma: [1e-4; 3],
///     soft_iron_xy: [[1.0, 0.0], [0.0, 1.0]],
///     correlation: std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 })),
///     scale_held: false,
///     conditioning: 1.0,
///     n_samples: 72,
/// };
/// let a = est(700.0);
/// // The same estimate twice: χ² = 0 on 6 (K − 1) = 6 dof, p = 1.
/// let (chi2, dof, p) = agreement_of_estimates(&[&a, &est(700.0)], 50_000.0).unwrap();
/// assert!(chi2.abs() < 1e-9 && dof == 6 && (p - 1.0).abs() < 1e-9);
/// // 15 nT apart in bz, σ 5 nT each: both 7.5 nT from the weighted mean,
/// // χ² = 2 (7.5 / 5)² = 4.5.
/// let (chi2, _, p) = agreement_of_estimates(&[&a, &est(715.0)], 50_000.0).unwrap();
/// assert!((chi2 - 4.5).abs() < 1e-9 && p > SHARED_AGREEMENT_ALPHA);
/// // 100 nT apart: χ² = 200, they disagree.
/// let (_, _, p) = agreement_of_estimates(&[&a, &est(800.0)], 50_000.0).unwrap();
/// assert!(p < 1e-6);
/// // A held scale is not tested.
/// let held = InterferenceEstimate { scale_held: true, ..est(700.0) };
/// assert!(agreement_of_estimates(&[&a, &held], 50_000.0).is_none());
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

/// How many candidates each exclusion step of the shared fit refits
/// without (the ones that reject it most, in order), when leaving out the
/// one that rejects most does not leave the rest agreeing. A field fixed in
/// the earth frame at one bearing pulls the shared scale and ΔBz; the group
/// it sits at then rejects most, or is outranked by the bearing the pull
/// misfits most (a casing next to the bearing at 0° and the clean one at
/// 180°): in every case of `tests/it/shared.rs` and
/// `tests/it/shared_earth.rs` the group left out is the first or the
/// second; 3 keeps a margin of one. Each trial is a fit of all the data:
/// with at most 3 per step and at most `K / 2` steps, the search costs
/// `O(K)` fits rather than one per candidate per step, `O(K²)`.
const EXCLUSION_TRIALS: usize = 3;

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
            &JointOptions {
                scale_sigma: opts.xy_scale_sigma,
                ..JointOptions::default()
            },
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
    let masks: Vec<Vec<bool>> = owns.iter().map(Own::mask).collect();
    if owns.iter().all(|o| o.fit.is_err()) {
        // No group could be fitted alone: the first one's reason.
        if let Some(Err(e)) = owns.into_iter().next().map(|o| o.fit) {
            return Err(e);
        }
        return Ok(Vec::new());
    }
    // Groups whose own fit held its scale are not tested (see
    // `magfix_fit::shared`).
    let tested: Vec<Option<GroupFit<'_>>> = owns
        .iter()
        .map(|o| {
            let r = o.fit.as_ref().ok().filter(|r| !r.fit.scale_fixed)?;
            Some(GroupFit {
                samples: &o.samples,
                mask: &r.inliers,
                fit: &r.fit,
            })
        })
        .collect();
    let fit_over = |inside: &[bool]| {
        fit_groups(
            &owns,
            &masks,
            &tested,
            inside,
            reference,
            opts.xy_scale_sigma,
        )
    };
    // One fit over every group; while the groups reject it, the group whose
    // own term rejects it most is left out and the rest refitted, as long as
    // the tested groups that remain are at least two and more than half of
    // all tested groups. A core of groups that then agree is the tool; the
    // groups left out carry something the tool does not (a field fixed in
    // the earth frame at their bearing). The majority keeps a chance
    // agreement of a few disturbed groups from being taken for the tool
    // (two bearings mirrored about north, each next to a casing, agree with
    // each other). Without such a core the fit over every group stands and
    // the test's rejection is reported.
    let n_tested = tested.iter().filter(|t| t.is_some()).count();
    let mut inside = vec![true; owns.len()];
    let full = fit_over(&inside)?;
    // The refits over every group but one made by the first step, kept
    // for the jackknife below.
    let mut left_out: Vec<Option<JointFit>> = vec![None; owns.len()];
    let mut core = full.clone();
    loop {
        // The candidates: groups in the fit whose statistic rejects it —
        // a tested group's term (only while the test over all rejects), an
        // untested group's mean residual (always: the test cannot see it) —
        // and whose leaving keeps the majority.
        let agreed = core.test.p_value >= SHARED_AGREEMENT_ALPHA;
        let mut candidates: Vec<(usize, GroupTerm)> = (0..owns.len())
            .filter(|&k| inside[k] && !(agreed && tested[k].is_some()))
            .filter_map(|k| core.stat(k).map(|t| (k, t)))
            .filter(|(_, t)| t.p_value < SHARED_AGREEMENT_ALPHA)
            .filter(|&(w, _)| {
                let left = (0..owns.len())
                    .filter(|&k| k != w && inside[k] && tested[k].is_some())
                    .count();
                let left_all = (0..owns.len()).filter(|&k| k != w && inside[k]).count();
                left >= 2 && 2 * left > n_tested && 2 * left_all > owns.len()
            })
            .collect();
        // The one that rejects most first: the smallest p-value; among
        // those that underflow, the largest χ² per degree of freedom.
        candidates.sort_by(|(i, a), (j, b)| {
            a.p_value
                .total_cmp(&b.p_value)
                .then((b.chi2 / b.dof as f64).total_cmp(&(a.chi2 / a.dof as f64)))
                .then(i.cmp(j))
        });
        // It goes if the rest then agree (the test, and every untested
        // group's mean residual). If not, the group that rejects most is
        // not always the disturbed one — a casing next to the bearing at
        // 0° pulls the shared scale and ΔBz until the clean bearing at
        // 180° misfits more than it does (measured: the clean bearings at
        // 90° and 270° then erred 0.3–0.9°, every group flagged) — so each
        // candidate is left out in turn and the one whose leaving best
        // explains the rest goes: the refit whose remaining groups reject
        // it least (χ² per degree of freedom of the test and of the
        // untested groups' mean residuals). Only the
        // [`EXCLUSION_TRIALS`] that reject most are tried (each trial is a
        // fit of all the data).
        let mut best: Option<(f64, Fitted, usize)> = None;
        let whole = inside.iter().all(|i| *i);
        for &(w, _) in candidates.iter().take(EXCLUSION_TRIALS) {
            let mut trial = inside.clone();
            trial[w] = false;
            let Ok(f) = fit_over(&trial) else { continue };
            if whole {
                // The same refit as the jackknife's with group `w` left out.
                left_out[w] = Some(f.shared.clone());
            }
            let (mut chi2, mut dof) = (f.test.chi2, f.test.dof);
            let mut rest_agree = f.test.p_value >= SHARED_AGREEMENT_ALPHA;
            for (k, t) in f.mean_terms.iter().enumerate() {
                if let (true, Some(t)) = (trial[k], t) {
                    chi2 += t.chi2;
                    dof += t.dof;
                    rest_agree &= t.p_value >= SHARED_AGREEMENT_ALPHA;
                }
            }
            let score = if dof > 0 { chi2 / dof as f64 } else { 0.0 };
            let first = best.is_none();
            if best.as_ref().is_none_or(|(b, _, _)| score < *b) {
                best = Some((score, f, w));
            }
            if first && rest_agree {
                break;
            }
        }
        let Some((_, f, w)) = best else { break };
        inside[w] = false;
        core = f;
    }
    let excluded: Vec<bool> = if core.test.p_value >= SHARED_AGREEMENT_ALPHA {
        inside.iter().map(|i| !i).collect()
    } else {
        core = full;
        vec![false; owns.len()]
    };
    let (shared, test) = (&core.shared, &core.test);
    // Every tested group's term against the final fit (the left-out
    // groups' included), for the flags; untested groups have their mean
    // residual's.
    let terms = if excluded.iter().any(|e| *e) {
        agreement(shared, &tested, reference)
            .map_err(|e| fit_error(SHARED_LABEL, Stage::JointFit, e))?
            .terms
    } else {
        test.terms.clone()
    };
    let names: Vec<String> = owns.iter().map(|o| o.name.to_string()).collect();
    let mut agreement = summary_of(test, &names);
    agreement.disagreeing = names
        .iter()
        .enumerate()
        .filter(|&(k, _)| {
            !excluded[k]
                && core
                    .stat(k)
                    .is_some_and(|t| t.p_value < SHARED_AGREEMENT_ALPHA)
        })
        .map(|(_, n)| n.clone())
        .collect();
    agreement.excluded = names
        .iter()
        .zip(&excluded)
        .filter(|(_, e)| **e)
        .map(|(n, _)| n.clone())
        .collect();
    // Where the groups reject the one-tool model and no agreeing majority
    // is left, the shared parameters' σ from the residuals says nothing of
    // how far the groups' own disturbances pull them: each group's share of
    // the fit's error is then the jackknife over the groups (every group
    // left out in turn, the spread of this group's mean azimuth under the
    // refits), which treats each group's disturbance as a draw of its own.
    let jackknife = if excluded.iter().all(|e| !e) && !agreement.agree && test.dof > 0 {
        let loo: Vec<JointFit> = (0..owns.len())
            .filter_map(|i| {
                if let Some(f) = left_out[i].take() {
                    return Some(f);
                }
                let mut trial = vec![true; owns.len()];
                trial[i] = false;
                fit_over(&trial).ok().map(|f| f.shared)
            })
            .collect();
        Some(loo)
    } else {
        None
    };
    let mut out = Vec::with_capacity(owns.len());
    for (k, own) in owns.iter().enumerate() {
        // A group in the fit: its term of the test; one left out: its term
        // against the final fit.
        let term = if excluded[k] {
            terms.get(k).copied().flatten()
        } else {
            test.terms.get(k).copied().flatten()
        };
        let mean_term = core.mean_terms.get(k).copied().flatten();
        let stat = term.or(mean_term);
        let disagrees = stat.is_some_and(|t| t.p_value < SHARED_AGREEMENT_ALPHA);
        // A group left out of the fit, one the agreement test cannot test
        // whose mean residual rejects the fit, or (without an agreeing
        // core) a tested one whose own term rejects the fit over every
        // group.
        let external = stat
            .filter(|_| excluded[k] || (disagrees && (term.is_none() || !agreement.agree)))
            .and_then(|t| {
                let misfit_nt =
                    crate::earth_frame::mean_misfit_nt(shared, &own.samples, &masks[k], reference)?;
                Some(Warning::ExternalDisturbance {
                    chi2: t.chi2,
                    dof: t.dof,
                    p_value: t.p_value,
                    excluded: excluded[k],
                    misfit_nt,
                    sigma_deg: crate::earth_frame::external_unseen_deg(misfit_nt, reference),
                })
            });
        let jack = jackknife
            .as_ref()
            .and_then(|loo| jackknife_sigma_deg(&core.shared, loo, &own.samples, &masks[k]));
        let corrected = shared_group(own, &core, reference, opts, jack, external);
        let recs = own.prepared.records();
        let mut o = finish_rows(
            own.name,
            recs,
            opts,
            own.prepared.g_unit,
            own.prepared.b_unit,
            corrected,
        )?;
        let used: Vec<&Sample> = o
            .rows
            .iter()
            .zip(&own.samples)
            .filter(|(r, _)| !r.noise && r.azi_deg.is_some())
            .map(|(_, s)| s)
            .collect();
        let mean_azimuth = |b: &dyn Fn(&Sample) -> Vector3<f64>| {
            magfix_core::stats::circular_mean_deg(
                used.iter()
                    .filter_map(|s| magfix_core::azimuth_deg(&s.g, &b(s))),
            )
        };
        let azimuth_deg = mean_azimuth(&|s| shared.correct(&s.b));
        let own_azimuth_deg = own
            .fit
            .as_ref()
            .ok()
            .and_then(|r| mean_azimuth(&|s| r.fit.correct(&s.b)));
        let azimuth_mean_sigma_deg = mean_sigma_deg(
            correction_mean_sigma_deg(o.summary.azimuth_sigma_deg, shared, own, &used, jack),
            o.summary.azimuth_noise_deg,
            used.len(),
        );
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
            mean_residual_term: mean_term,
            disagrees,
            excluded: excluded[k],
            azimuth_deg,
            azimuth_mean_sigma_deg,
            own_azimuth_deg,
        });
        out.push(o);
    }
    Ok(out)
}

/// The shared fit over the groups marked `inside`, with its agreement test
/// and the samples it used.
#[derive(Clone)]
struct Fitted {
    shared: JointFit,
    test: Agreement,
    /// Per group, for the groups without a term of the test: the test of
    /// their mean residual.
    mean_terms: Vec<Option<GroupTerm>>,
    /// The samples of the groups inside, concatenated.
    all: Vec<Sample>,
    /// The fit's mask over them.
    all_mask: Vec<bool>,
}

impl Fitted {
    /// Group `k`'s statistic against this fit: its term of the test, or
    /// for an untested group its mean residual's.
    fn stat(&self, k: usize) -> Option<GroupTerm> {
        self.test
            .terms
            .get(k)
            .copied()
            .flatten()
            .or(self.mean_terms.get(k).copied().flatten())
    }
}

/// [`fit_shared`] and [`agreement`] over the groups marked `inside`, and
/// [`mean_residual_term`] of every untested group.
fn fit_groups(
    owns: &[Own<'_>],
    masks: &[Vec<bool>],
    tested: &[Option<GroupFit<'_>>],
    inside: &[bool],
    reference: &Reference,
    scale_sigma: f64,
) -> Result<Fitted, PipelineError> {
    let pick = |k: &usize| inside[*k];
    let idx: Vec<usize> = (0..owns.len()).filter(pick).collect();
    let all: Vec<Sample> = idx
        .iter()
        .flat_map(|&k| owns[k].samples.iter().copied())
        .collect();
    let all_mask: Vec<bool> = idx.iter().flat_map(|&k| masks[k].iter().copied()).collect();
    let own_fits: Vec<&JointFit> = idx
        .iter()
        .filter_map(|&k| owns[k].fit.as_ref().ok().map(|r| &r.fit))
        .collect();
    let shared = fit_shared(
        &all,
        &all_mask,
        reference,
        &own_fits,
        &JointOptions {
            scale_sigma,
            ..JointOptions::default()
        },
    )
    .map_err(|e| fit_error(SHARED_LABEL, Stage::JointFit, e))?;
    let groups: Vec<Option<GroupFit<'_>>> = tested
        .iter()
        .zip(inside)
        .map(|(t, i)| t.filter(|_| *i))
        .collect();
    let test = agreement(&shared, &groups, reference)
        .map_err(|e| fit_error(SHARED_LABEL, Stage::JointFit, e))?;
    let mean_terms = owns
        .iter()
        .zip(masks)
        .zip(tested)
        .map(|((o, m), t)| match t {
            Some(_) => Ok(None),
            None => mean_residual_term(&shared, &o.samples, m, reference, &test),
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| fit_error(SHARED_LABEL, Stage::JointFit, e))?;
    Ok(Fitted {
        shared,
        test,
        mean_terms,
        all,
        all_mask,
    })
}

/// The jackknife σ, degrees, of a group's mean azimuth under `shared`
/// from its refits `loo` with one group left out each: with `d_i` the mean
/// change of the group's azimuth (over every `max(1, ⌊n/72⌋)`-th of its
/// `n` inliers: all of them below 144, else 72 to 143 spread over the
/// group) from `shared` to `loo[i]`, `√((K − 1)/K · Σ (d_i − d̄)²)`. `None`
/// with fewer than two refits or an undefined azimuth.
fn jackknife_sigma_deg(
    shared: &JointFit,
    loo: &[JointFit],
    samples: &[Sample],
    inliers: &[bool],
) -> Option<f64> {
    if loo.len() < 2 {
        return None;
    }
    let idx: Vec<usize> = (0..samples.len()).filter(|&i| inliers[i]).collect();
    let step = (idx.len() / 72).max(1);
    let mut d = Vec::with_capacity(loo.len());
    for f in loo {
        let (mut acc, mut n) = (0.0, 0usize);
        for &i in idx.iter().step_by(step) {
            let s = &samples[i];
            let a0 = magfix_core::azimuth_deg(&s.g, &shared.correct(&s.b))?;
            let a = magfix_core::azimuth_deg(&s.g, &f.correct(&s.b))?;
            acc += (a - a0 + 540.0).rem_euclid(360.0) - 180.0;
            n += 1;
        }
        if n == 0 {
            return None;
        }
        d.push(acc / n as f64);
    }
    let k = d.len() as f64;
    let mean = d.iter().sum::<f64>() / k;
    let v = (k - 1.0) / k * d.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    let v = v.sqrt();
    v.is_finite().then_some(v)
}

/// The correction's share of the σ of the group's mean azimuth, degrees:
/// the group's `azimuth_sigma_deg` (one sample's share) with its fitted
/// parameters' part, the RMS over the samples of `√(gᵀΣg)`, replaced by
/// the mean's, `√(ḡᵀΣḡ)` ([`joint_mean_azimuth_sigma`]), each with the
/// jackknife share where there is one (as in [`shared_group`]; it is of
/// the group's mean already). The parameters' error moves each sample's
/// azimuth differently round the toolface and partly cancels in the mean;
/// the other parts (a held scale's prior, an unexplained field's share)
/// are kept at one sample's size.
fn correction_mean_sigma_deg(
    sigma_deg: Option<f64>,
    shared: &JointFit,
    own: &Own<'_>,
    used: &[&Sample],
    jackknife_deg: Option<f64>,
) -> Option<f64> {
    let s = sigma_deg?;
    let Some(per_sample) = joint_azimuth_sigma(shared, &own.samples, &own.mask()) else {
        return Some(s);
    };
    let with_jack = |x: f64| jackknife_deg.map_or(x, |j| x.hypot(j));
    let mean = with_jack(joint_mean_azimuth_sigma(shared, used).unwrap_or(per_sample));
    let per_sample = with_jack(per_sample);
    Some(
        (s * s - per_sample * per_sample)
            .max(0.0)
            .sqrt()
            .hypot(mean),
    )
}

/// 1σ of a group's mean corrected azimuth over `n` rows, degrees: the
/// correction's share of the mean ([`correction_mean_sigma_deg`]) and the
/// sensor noise's share, the per-sample azimuth noise over `√n`
/// (independent samples), in quadrature. `None` without the correction's
/// σ; without a noise estimate (no station with repeated samples), the
/// correction's σ alone.
fn mean_sigma_deg(sigma_deg: Option<f64>, noise_deg: Option<f64>, n: usize) -> Option<f64> {
    let s = sigma_deg?;
    match noise_deg {
        Some(sn) if n > 0 => Some(s.hypot(sn / (n as f64).sqrt())),
        _ => Some(s),
    }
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
        excluded: Vec::new(),
    }
}

/// One group's correction with the shared fit.
fn shared_group(
    own: &Own<'_>,
    fitted: &Fitted,
    reference: &Reference,
    opts: &CorrectOptions,
    jackknife_deg: Option<f64>,
    external: Option<Warning>,
) -> Corrected {
    let (shared, all, all_mask) = (&fitted.shared, &fitted.all, &fitted.all_mask);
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
    let fitted = joint_azimuth_sigma(shared, samples, &inliers)
        .map(|s| jackknife_deg.map_or(s, |j| s.hypot(j)));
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
    // A group the shared model does not explain: the unexplained field's
    // share on top (the conditioning warning is about the fit's part).
    let fit_sigma_deg = azimuth_sigma_deg;
    let azimuth_sigma_deg = match &external {
        Some(Warning::ExternalDisturbance { sigma_deg, .. }) => {
            azimuth_sigma_deg.map(|s| s.hypot(*sigma_deg))
        }
        _ => azimuth_sigma_deg,
    };
    let on_prior = shared.scale_fixed || shared.conditioning < NEAR_SINGULAR_CONDITIONING;
    let notes = (on_prior || external.is_some()).then(|| {
        vec![
            crate::RowNotes {
                scale_prior: on_prior,
                external_disturbance: external.is_some(),
                ..crate::RowNotes::default()
            };
            samples.len()
        ]
    });
    warnings.extend(external);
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
        fit_sigma_deg,
        earth_warning: None,
    });
    Corrected {
        azimuth_sigma_deg,
        azimuth_noise,
        notes,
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
    // Only the refits' corrections are used: no prior share to compute.
    let fixed = JointOptions {
        scale_mode: ScaleMode::Fixed,
        scale_sigma: 0.0,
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
