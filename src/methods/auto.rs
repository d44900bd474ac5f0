//! The default method (`auto`): on a rotation test
//! ([`is_rotation_like`]), the robust joint fit with DBSCAN-noise
//! readmission and the azimuth σ (`rotation_fit`); on a well, MSA with the
//! model chosen by the data.

use super::common::{ellipse_summary, fit_error, require_reference};
use super::msa::{MSA_REFERENCE_WHY, msa_corrected, msa_options, reference_detail};
use super::rotation_fit::{
    NEAR_SINGULAR_CONDITIONING, held_scale_azimuth_sigma_wide, held_scale_spread,
    joint_azimuth_sigma, joint_variance_curve, readmit,
};
use super::rotation_test::is_rotation_like;
use crate::scatter::StationScatter;
use crate::screen::screen;
use crate::stage::{Corrected, PendingAzimuthNoise};
use crate::{
    AxialSummary, CorrectOptions, Method, NoiseKind, PipelineError, RadialSummary, Stage, Warning,
};
use magfix_core::{SurveyRecord, Vector3};

/// `auto` on a well: Brooks MSA with the model chosen by the data
/// ([`magfix_fit::msa::msa_select`]: nested models, ill-conditioned ones
/// rejected, the rest compared by BIC), biases only as the floor.
fn run_auto_well(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Corrected, PipelineError> {
    use magfix_fit::msa::{ModelCandidate, msa_select, stations_from_records};
    let reference = require_reference(group, opts, MSA_REFERENCE_WHY)?;
    let stations = stations_from_records(records).map_err(|e| fit_error(group, Stage::Msa, e))?;
    let mopts = msa_options(opts, magfix_fit::msa::MsaTerms::Biases);
    let (rep, sel) = msa_select(&stations, reference, &mopts, &ModelCandidate::ladder())
        .map_err(|e| fit_error(group, Stage::Msa, e))?;
    let chosen = &sel.candidates[sel.chosen];
    let best_bic = chosen.bic;
    let candidates: Vec<crate::CandidateSummary> = sel
        .candidates
        .iter()
        .map(|c| {
            let fin = |x: f64| x.is_finite().then_some(x);
            crate::CandidateSummary {
                name: c.name.to_string(),
                n_params: c.n_params,
                rss_nt2: fin(c.rss_nt2),
                bic: fin(c.bic),
                delta_bic: fin(c.bic - best_bic),
                rejected: c.rejected.clone(),
            }
        })
        .collect();
    let why: Vec<String> = candidates
        .iter()
        .map(|c| match (&c.rejected, c.delta_bic) {
            (Some(r), _) => format!("{}: rejected ({r})", c.name),
            (None, Some(d)) => format!("{}: ΔBIC {d:+.1}", c.name),
            (None, None) => format!("{}: not compared", c.name),
        })
        .collect();
    let detail = format!(
        "well (stations at varied attitudes): Brooks multi-station analysis, {} — chosen by the \
         smallest BIC on {} common stations among the usable nested models ({}){}",
        chosen.name,
        sel.n_common_stations,
        why.join("; "),
        reference_detail(&rep)
    );
    let summary = crate::ModelSelectionSummary {
        criterion: "BIC = m ln(RSS/m) + k ln m over the m = 2N (Bv, Bh) residuals of the N \
                    common stations, k terms solved; models with a term not estimable or poorly \
                    conditioned are rejected, biases only is the floor"
            .to_string(),
        n_common_stations: sel.n_common_stations,
        chosen: chosen.name.to_string(),
        candidates,
    };
    Ok(msa_corrected(
        records,
        opts,
        rep,
        Some(summary),
        Method::Auto,
        detail,
    ))
}

/// magfix's default: for rotation-like groups, DBSCAN → robust joint fit of
/// hard iron and the x–y soft-iron block against the reference (the x–y scale
/// the paper leaves free), with residual-based rejection; for wells, Brooks
/// MSA with robust station exclusion.
pub(crate) fn run_auto(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Corrected, PipelineError> {
    use magfix_fit::joint::JointOptions;
    use magfix_fit::robust::{RobustOptions, robust_joint};
    if !is_rotation_like(records) {
        return run_auto_well(group, records, opts);
    }
    let reference = require_reference(
        group,
        opts,
        "a rotation test at one fixed attitude leaves the axial offset unobservable from the data alone \
         (V does not depend on ΔBz when the reference is the data's own mean)",
    )?;
    let screened = screen(group, records, opts.eps, opts.min_samples)?;
    let prior = screened.inliers();
    let samples: Vec<_> = records.iter().map(|r| r.sample).collect();
    let rep = robust_joint(
        &samples,
        Some(&prior),
        reference,
        &JointOptions {
            scale_sigma: opts.xy_scale_sigma,
            ..JointOptions::default()
        },
        &RobustOptions::default(),
    )
    .map_err(|e| fit_error(group, Stage::JointFit, e))?;
    let fit = &rep.fit;
    let mut noise = screened.noise_kinds();
    for (k, inl) in noise.iter_mut().zip(&rep.inliers) {
        if k.is_none() && !inl {
            *k = Some(NoiseKind::Residual);
        }
    }
    let b_corr: Vec<Vector3<f64>> = samples.iter().map(|s| fit.correct(&s.b)).collect();
    let mut screened = screened;
    screened.summary.n_readmitted = readmit(&samples, &b_corr, &rep, reference, &mut noise);
    let mut warnings = Vec::new();
    let azimuth_sigma_deg = if fit.scale_fixed {
        // The held scale's error propagated from the stated prior, combined
        // with the five fitted parameters' share (independent: the prior is
        // not from these data).
        let prior = held_scale_azimuth_sigma_wide(
            fit,
            &samples,
            &rep.inliers,
            reference,
            opts.xy_scale_sigma,
        );
        let fitted = joint_azimuth_sigma(fit, &samples, &rep.inliers);
        warnings.push(Warning::ScaleNotObservable {
            conditioning: fit.conditioning,
            scale_sigma: opts.xy_scale_sigma,
            sigma_deg: prior,
        });
        match (prior, fitted) {
            (Some(p), Some(f)) => Some(p.hypot(f)),
            _ => None,
        }
    } else if fit.conditioning < NEAR_SINGULAR_CONDITIONING {
        // Near the curve the two constraints' second root is close and the
        // solver may take it: its linearised σ then says nothing of the
        // error (measured: ~5° errors with σ ≈ 0.1°). The data cannot tell
        // the roots apart, so the σ is the held-scale fit's: the scale
        // prior's share, plus how far this fit's azimuth is from it.
        let fitted = joint_azimuth_sigma(fit, &samples, &rep.inliers);
        let near = held_scale_spread(fit, &samples, &rep.inliers, reference, opts.xy_scale_sigma);
        warnings.push(Warning::ScaleWeaklyObservable {
            conditioning: fit.conditioning,
            scale_sigma: opts.xy_scale_sigma,
            sigma_deg: near,
        });
        match (near, fitted) {
            (Some(a), Some(f)) => Some(a.hypot(f)),
            _ => None,
        }
    } else {
        joint_azimuth_sigma(fit, &samples, &rep.inliers)
    };
    // The same data read as the paper's scale plus a field fixed in the
    // earth frame (`crate::earth_frame`): its share is folded into the σ.
    // Near the curve the held-scale fit's disagreement is in the σ already;
    // only the unseen east component is added there.
    let fit_sigma_deg = azimuth_sigma_deg;
    let mut earth_warning = None;
    let azimuth_sigma_deg = match (fit.scale_fixed, azimuth_sigma_deg) {
        (false, Some(sa)) => {
            let share = crate::earth_frame::external_share(fit, &samples, &rep.inliers, reference);
            match share {
                Some(x) => {
                    let near = fit.conditioning < NEAR_SINGULAR_CONDITIONING;
                    let add = if near { x.unseen_deg } else { x.sigma_deg() };
                    if add > EXTERNAL_WARN_FACTOR * sa && x.departure_z > EXTERNAL_WARN_Z {
                        earth_warning = Some(Warning::EarthFrameDisturbancePossible {
                            scale_departure: x.scale_departure,
                            scale_sigma: opts.xy_scale_sigma,
                            misfit_nt: x.misfit_nt,
                            sigma_deg: add,
                        });
                    }
                    Some(sa.hypot(add))
                }
                None => None,
            }
        }
        (_, other) => other,
    };
    // The per-sample azimuth noise needs every inlier's corrected azimuth,
    // which the final stage computes anyway: it is accumulated there (same
    // values, same order) and its warning, if any, goes here in the list.
    let noise_warning_at = warnings.len();
    if !fit.termination.is_converged() {
        warnings.push(Warning::JointNotConverged {
            termination: fit.termination,
        });
    }
    let c = fit.correction_xy;
    let radial = RadialSummary {
        centre_nt: [fit.hard_iron.x, fit.hard_iron.y],
        centre_sigma_nt: Some([fit.sigma_hard_iron_nt.x, fit.sigma_hard_iron_nt.y]),
        matrix: [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]],
        xy_scale: c.determinant().abs().sqrt(),
    };
    let axial = AxialSummary {
        delta_bz_nt: fit.hard_iron.z,
        sigma_nt: fit.sigma_hard_iron_nt.z,
        self_referenced: false,
        v_before: fit.v_before,
        v_after: fit.v_after,
        conditioning: fit.conditioning,
        variance_curve: joint_variance_curve(fit, &samples, &b_corr, &rep.inliers, reference),
    };
    let method_detail = if fit.scale_fixed {
        "rotation test: DBSCAN, then hard iron and the x–y soft-iron block (isotropic scale held: not observable here) fitted against the reference, with residual-based rejection"
    } else {
        "rotation test: DBSCAN, then hard iron and the x–y soft-iron block fitted jointly against the reference, with residual-based rejection"
    };
    // Every row of a group whose σ rests on the scale prior says so in `qc`.
    let on_prior = fit.scale_fixed || fit.conditioning < NEAR_SINGULAR_CONDITIONING;
    let notes = on_prior.then(|| {
        vec![
            crate::RowNotes {
                scale_prior: true,
                ..crate::RowNotes::default()
            };
            records.len()
        ]
    });
    let azimuth_noise = Some(PendingAzimuthNoise {
        scatter: StationScatter::new(records, rep.inliers),
        warning_at: noise_warning_at,
        conditioning: fit.conditioning,
        fit_sigma_deg,
        earth_warning,
    });
    Ok(Corrected {
        azimuth_sigma_deg,
        azimuth_noise,
        notes,
        noise,
        cluster: Some(screened.clustering.labels.clone()),
        screening: Some(screened.summary),
        ellipse: fit.ellipse.as_ref().map(ellipse_summary),
        radial: Some(radial),
        axial: Some(axial),
        interference_fit: Some(crate::InterferenceEstimate::from_fit(fit)),
        warnings,
        ..Corrected::new(Method::Auto, method_detail.to_string(), b_corr)
    })
}

/// The external-disturbance share of the azimuth σ is warned about when it
/// exceeds this multiple of the fit's own σ (on data without an isotropic
/// discrepancy the share is of the order of the fit's σ, from noise) ...
const EXTERNAL_WARN_FACTOR: f64 = 3.0;

/// ... and the fitted scale's departure from the ellipse's exceeds this
/// many of its own σ (a departure the data resolve, not noise).
const EXTERNAL_WARN_Z: f64 = 5.0;
