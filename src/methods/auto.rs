//! The default method (`auto`): a rotation test's robust joint fit with
//! DBSCAN-noise readmission and the azimuth σ, a well's MSA; and the
//! rotation-test detection that chooses between them.

use super::common::{
    azimuth_rms_change, ellipse_summary, fit_error, require_reference, rms_over_spread_inliers,
};
use super::msa::{MSA_REFERENCE_WHY, msa_corrected, msa_options, reference_detail};
use crate::scatter::StationScatter;
use crate::screen::screen;
use crate::stage::{Corrected, PendingAzimuthNoise};
use crate::{
    AxialSummary, CorrectOptions, Method, NoiseKind, PipelineError, RadialSummary, Stage, Warning,
};
use magfix_core::{SurveyRecord, Vector3};

/// Whether a group looks like a rotation test: nearly one inclination and the
/// toolface swept round (an ellipse is then determined).
///
/// The same answer as [`is_rotation_like_exact`] (which computes every
/// sample's inclination and toolface), at a fraction of the cost:
/// - the inclination percentiles are selected on a monotone key of the
///   inclination (a pseudo-angle, no `atan2`) and only the two selected
///   samples are converted to degrees. The selected values are then within
///   `1e-12`° of the exact order statistics (see [`inclination_key`]), so the
///   `< 3°` decision is the exact one unless the spread lies within
///   [`SPREAD_MARGIN_DEG`] of 3°, where the exact rule decides;
/// - the toolface coverage is first measured on an even subset of the
///   samples: a subset's largest gap is never smaller than the full set's
///   (adding angles only splits or shrinks gaps), so a subset gap below the
///   limit (by a margin far above rounding) settles it; otherwise the full
///   set decides.
pub(crate) fn is_rotation_like(records: &[SurveyRecord]) -> bool {
    if records.len() < 24 {
        return false;
    }
    let n = records.len();
    let mut keys: Vec<(f64, u32)> = Vec::with_capacity(n);
    for (i, r) in records.iter().enumerate() {
        let g = &r.sample.g;
        let k = inclination_key(g);
        // A non-finite key (zero or overflowing G) or an index beyond u32:
        // the exact rule (never met with real surveys).
        let Ok(i) = u32::try_from(i) else {
            return is_rotation_like_exact(records);
        };
        if !k.is_finite() {
            return is_rotation_like_exact(records);
        }
        keys.push((k, i));
    }
    let inc_of = |i: u32| inclination_deg(&records[i as usize].sample.g);
    let by_key = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0);
    let (_, &mut (_, lo), upper) = keys.select_nth_unstable_by(n / 20, by_key);
    let hi_rank = n - 1 - n / 20 - (n / 20 + 1);
    let (_, &mut (_, hi), _) = upper.select_nth_unstable_by(hi_rank, by_key);
    let spread = inc_of(hi) - inc_of(lo);
    if (spread - ROTATION_INC_SPREAD_DEG).abs() <= SPREAD_MARGIN_DEG {
        return is_rotation_like_exact(records);
    }
    if spread >= ROTATION_INC_SPREAD_DEG {
        return false;
    }
    let step = (n / GAP_SUBSET).max(1);
    let subset: Vec<f64> = records
        .iter()
        .step_by(step)
        .map(|r| toolface_deg(&r.sample.g))
        .collect();
    if magfix_fit::ellipse::largest_toolface_gap_deg(&subset)
        <= ROTATION_MAX_GAP_DEG - SPREAD_MARGIN_DEG
    {
        return true;
    }
    let tf: Vec<f64> = records.iter().map(|r| toolface_deg(&r.sample.g)).collect();
    magfix_fit::ellipse::largest_toolface_gap_deg(&tf) <= ROTATION_MAX_GAP_DEG
}

/// A rotation test spans less than this many degrees of inclination between
/// its 5th and 95th percentiles.
const ROTATION_INC_SPREAD_DEG: f64 = 3.0;

/// A rotation test's largest toolface gap is at most this, degrees.
const ROTATION_MAX_GAP_DEG: f64 = 100.0;

/// Margin, degrees, within which [`is_rotation_like`]'s fast answers defer to
/// the exact rule: a thousand times the worst rounding of the fast path.
const SPREAD_MARGIN_DEG: f64 = 1e-9;

/// Toolface angles computed for the coverage check's first, subset pass.
const GAP_SUBSET: usize = 1024;

/// Inclination of a sample as [`is_rotation_like_exact`] computes it, degrees.
#[inline]
fn inclination_deg(g: &Vector3<f64>) -> f64 {
    (g.x * g.x + g.y * g.y).sqrt().atan2(g.z).to_degrees()
}

/// Gravity toolface as [`is_rotation_like_exact`] computes it, degrees.
#[inline]
fn toolface_deg(g: &Vector3<f64>) -> f64 {
    magfix_core::wrap_deg((-g.x).atan2(-g.y).to_degrees())
}

/// A pseudo-angle of the inclination: `p = r / (r + z)` for `z ≥ 0` and
/// `1 + |z| / (r + |z|)` below, with `r = √(gx² + gy²)` computed as in
/// [`inclination_deg`]. `p` is strictly increasing in the angle
/// `θ = atan2(r, z)` with `dp/dθ = 1 / (sin θ + |cos θ|)² ∈ [½, 1]`, and is
/// computed to ~1e-15 absolute; so a key order is the inclination order up
/// to ~4e-15 rad (+ the `atan2` rounding): below 1e-12°. NaN for zero G.
#[inline]
fn inclination_key(g: &Vector3<f64>) -> f64 {
    let r = (g.x * g.x + g.y * g.y).sqrt();
    if g.z >= 0.0 {
        r / (r + g.z)
    } else {
        1.0 - g.z / (r - g.z)
    }
}

/// [`is_rotation_like`] computing every sample's inclination and toolface:
/// the rule's definition.
fn is_rotation_like_exact(records: &[SurveyRecord]) -> bool {
    if records.len() < 24 {
        return false;
    }
    let mut inc: Vec<f64> = Vec::with_capacity(records.len());
    let mut tf: Vec<f64> = Vec::with_capacity(records.len());
    for r in records {
        let g = &r.sample.g;
        inc.push(inclination_deg(g));
        tf.push(toolface_deg(g));
    }
    // The 5th and 95th percentiles (order statistics, as from a full sort).
    let n = inc.len();
    let (_, &mut lo, upper) = inc.select_nth_unstable_by(n / 20, f64::total_cmp);
    let hi_rank = n - 1 - n / 20 - (n / 20 + 1);
    let (_, &mut hi, _) = upper.select_nth_unstable_by(hi_rank, f64::total_cmp);
    hi - lo < ROTATION_INC_SPREAD_DEG
        && magfix_fit::ellipse::largest_toolface_gap_deg(&tf) <= ROTATION_MAX_GAP_DEG
}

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
        &JointOptions::default(),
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

/// The corrected azimuths of at most this many inliers (evenly strided)
/// give the group's azimuth centre and spread for [`readmit`]: the MAD of
/// 2048 has a relative standard error of ~2.6 %, negligible at 4σ.
const READMIT_AZIMUTH_SAMPLE: usize = 2048;

/// Re-admits DBSCAN noise the final fit explains; returns how many.
///
/// DBSCAN calls a sample noise when fewer than `min_samples` neighbours lie
/// within eps — e.g. the few clean survivors of a toolface station a burst
/// has hit. After the robust fit, a DBSCAN-noise sample is re-admitted
/// (its noise flag cleared; the fit is not refitted) when
///
/// 1. its residuals pass the fit's own final test
///    ([`RobustReport::passes`](magfix_fit::robust::RobustReport::passes):
///    the ellipse distance and the corrected |B| − F, dip − D, within 4
///    robust σ of their medians), and
/// 2. its corrected azimuth lies within 4 robust σ (1.4826 MAD) of the
///    median corrected azimuth of the inliers.
///
/// The second test is needed: |B| and dip do not see a displacement of B
/// along ĝ × B (it leaves both unchanged to first order), which is exactly
/// the azimuth's direction, and a spike along it is what DBSCAN catches
/// and the residuals cannot. A rotation test has one azimuth, so its spread
/// is the noise; together the three bound the displacement in every
/// direction.
pub(crate) fn readmit(
    samples: &[magfix_core::Sample],
    b_corr: &[Vector3<f64>],
    rep: &magfix_fit::robust::RobustReport<magfix_fit::joint::JointFit>,
    reference: &magfix_core::Reference,
    noise: &mut [Option<NoiseKind>],
) -> usize {
    use magfix_core::azimuth_deg;
    let cand: Vec<usize> = (0..noise.len())
        .filter(|&i| noise[i] == Some(NoiseKind::Dbscan) && rep.passes(&samples[i], reference))
        .collect();
    if cand.is_empty() {
        return 0;
    }
    let inliers: Vec<usize> = (0..samples.len()).filter(|&i| rep.inliers[i]).collect();
    let step = inliers.len().div_ceil(READMIT_AZIMUTH_SAMPLE).max(1);
    let azimuths: Vec<f64> = inliers
        .iter()
        .step_by(step)
        .filter_map(|&i| azimuth_deg(&samples[i].g, &b_corr[i]))
        .collect();
    if azimuths.len() < 8 {
        return 0;
    }
    // Angles relative to one inlier's, in (−180°, 180°]: no wrap at 0/360.
    let pivot = azimuths[0];
    let rel = |a: f64| (a - pivot + 540.0).rem_euclid(360.0) - 180.0;
    // Upper medians (values of the set); `azimuths` holds at least 8.
    let median = |v: &mut [f64]| magfix_core::stats::upper_median(v).unwrap_or(0.0);
    let mut d: Vec<f64> = azimuths.iter().map(|&a| rel(a)).collect();
    let centre = median(&mut d);
    d.iter_mut().for_each(|x| *x = (*x - centre).abs());
    let sigma = (1.4826 * median(&mut d)).max(1e-9);
    let k = rep.test.k_ellipse;
    let mut n = 0;
    for i in cand {
        let ok = azimuth_deg(&samples[i].g, &b_corr[i])
            .is_some_and(|a| (rel(a) - centre).abs() <= k * sigma);
        if ok {
            noise[i] = None;
            n += 1;
        }
    }
    n
}

/// The summary warns when the correction's own azimuth uncertainty exceeds
/// this fraction of the per-sample azimuth noise: beyond it the systematic
/// error adds more than ~3 % to the RMS at 1σ, and up to ~40 % at 3σ.
const POOR_SIGMA_FRACTION: f64 = 0.25;

/// The earth-frame warning of `p` when its share is material against the
/// per-sample azimuth noise `sn`, degrees.
pub(crate) fn material_earth_warning(p: &PendingAzimuthNoise, sn: f64) -> Option<Warning> {
    match &p.earth_warning {
        Some(w @ Warning::EarthFrameDisturbancePossible { sigma_deg, .. })
            if *sigma_deg > POOR_SIGMA_FRACTION * sn =>
        {
            Some(w.clone())
        }
        _ => None,
    }
}

/// The warning when the correction's own azimuth uncertainty `sa` is large
/// against the per-sample azimuth noise `sn` (degrees).
pub(crate) fn poor_conditioning_warning(sa: f64, sn: f64, conditioning: f64) -> Option<Warning> {
    (sa > POOR_SIGMA_FRACTION * sn).then_some(Warning::PoorlyConditioned {
        sigma_deg: sa,
        noise_deg: sn,
        conditioning,
    })
}

/// Pooled within-station standard deviation of the corrected azimuth over
/// inliers, degrees: the definition [`StationScatter`] computes row by row.
#[cfg(test)]
fn within_station_azimuth_scatter(
    records: &[SurveyRecord],
    b_corr: &[Vector3<f64>],
    inliers: &[bool],
) -> Option<f64> {
    // Ordered map: the pooled sum is added up in station order, so the
    // result is the same bits on every run.
    use std::collections::BTreeMap;
    let mut acc: BTreeMap<u32, (f64, f64, f64, usize)> = BTreeMap::new();
    for (i, r) in records.iter().enumerate() {
        let (Some(st), true) = (r.station, inliers[i]) else {
            continue;
        };
        let Some(a) = magfix_core::azimuth_deg(&r.sample.g, &b_corr[i]) else {
            continue;
        };
        let e = acc.entry(st).or_insert((a, 0.0, 0.0, 0));
        // Unwrap around the station's first azimuth, then accumulate.
        let d = (a - e.0 + 540.0).rem_euclid(360.0) - 180.0;
        e.1 += d;
        e.2 += d * d;
        e.3 += 1;
    }
    let (mut ss, mut dof) = (0.0, 0usize);
    for (_, s, s2, n) in acc.values() {
        if *n >= 2 {
            ss += s2 - s * s / *n as f64;
            dof += n - 1;
        }
    }
    (dof > 0).then(|| (ss.max(0.0) / dof as f64).sqrt())
}

/// 1σ of the corrected azimuth due to the joint fit's parameter uncertainty,
/// degrees: `σ_A² = gᵀ Σ g` with `g = ∂A/∂p` by central differences at up to
/// 72 inlier samples spread over the group, `Σ` from the fit's σ and
/// correlation; the RMS over those samples is reported.
pub(crate) fn joint_azimuth_sigma(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    inliers: &[bool],
) -> Option<f64> {
    let sig = [
        fit.sigma_hard_iron_nt.x,
        fit.sigma_hard_iron_nt.y,
        fit.sigma_hard_iron_nt.z,
        fit.sigma_correction_xy[0],
        fit.sigma_correction_xy[1],
        fit.sigma_correction_xy[2],
    ];
    if !sig.iter().all(|v| v.is_finite()) {
        return None;
    }
    let c = fit.correction_xy;
    let b = fit.hard_iron;
    let p0 = [b.x, b.y, b.z, c[(0, 0)], c[(0, 1)], c[(1, 1)]];
    let corrected = |p: &[f64; 6], m: &Vector3<f64>| {
        Vector3::new(
            p[3] * m.x + p[4] * m.y - p[0],
            p[4] * m.x + p[5] * m.y - p[1],
            m.z - p[2],
        )
    };
    rms_over_spread_inliers(samples, inliers, |s| {
        let mut g = [0.0; 6];
        for k in 0..6 {
            let h = sig[k].max(1e-9);
            let (mut pp, mut pm) = (p0, p0);
            pp[k] += h;
            pm[k] -= h;
            let ap = magfix_core::azimuth_deg(&s.g, &corrected(&pp, &s.b))?;
            let am = magfix_core::azimuth_deg(&s.g, &corrected(&pm, &s.b))?;
            let d = (ap - am + 540.0).rem_euclid(360.0) - 180.0;
            g[k] = d / (2.0 * h);
        }
        let mut var = 0.0;
        for j in 0..6 {
            for k in 0..6 {
                var += g[j] * g[k] * fit.correlation[(j, k)] * sig[j] * sig[k];
            }
        }
        Some(var.max(0.0))
    })
}

/// 1σ of the corrected azimuth, degrees, from a prior of 1σ `sigma` (a
/// fraction) on the x–y scale that a fit with the scale held
/// ([`magfix_fit::joint::JointFit::scale_fixed`]) could not determine. The
/// group is refitted with the held scale moved by `±sigma` (the x–y block
/// `C` multiplied by `1 ± sigma`, the other five parameters refitted, as
/// they absorb part of the change); at up to 72 inliers spread over the
/// group the larger of the two azimuth changes is taken, and their RMS
/// reported. The larger side rather than the half difference: on the
/// singular curve the azimuth is not linear in the scale over a few percent.
/// `None` when a refit fails or an azimuth is undefined.
fn held_scale_azimuth_sigma(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    inliers: &[bool],
    reference: &magfix_core::Reference,
    sigma: f64,
) -> Option<f64> {
    use magfix_fit::joint::{JointInit, JointOptions, ScaleMode, fit_joint_from};
    let opts = JointOptions {
        scale_mode: ScaleMode::Fixed,
        ..JointOptions::default()
    };
    let refit = |f: f64| {
        let b = fit.hard_iron;
        let init = JointInit {
            correction_xy: fit.correction_xy * f,
            hard_iron: Vector3::new(b.x * f, b.y * f, b.z),
        };
        fit_joint_from(samples, Some(inliers), reference, &init, &opts).ok()
    };
    let (hi, lo) = (refit(1.0 + sigma)?, refit(1.0 - sigma)?);
    azimuth_rms_change(fit, &[&hi, &lo], samples, inliers)
}

/// The external-disturbance share of the azimuth σ is warned about when it
/// exceeds this multiple of the fit's own σ (on data without an isotropic
/// discrepancy the share is of the order of the fit's σ, from noise) ...
const EXTERNAL_WARN_FACTOR: f64 = 3.0;

/// ... and the fitted scale's departure from the ellipse's exceeds this
/// many of its own σ (a departure the data resolve, not noise).
const EXTERNAL_WARN_Z: f64 = 5.0;

/// [`held_scale_azimuth_sigma`] allowing for the azimuth's growth beyond
/// linear in the scale: the largest of the azimuth changes at ±k·`sigma`
/// divided by k, for k = 1, 2, 3 (k = 2 and 3 only where their refits
/// succeed). A scale error within 3σ of the prior then moves the azimuth by
/// at most 3 of these σ (the change growing with the scale error). Measured
/// on the singular curve at I = 85° (near horizontal east–west): the change
/// at 5 % was ~4× the change at 3 %, and the linear σ left errors at 4.9σ.
fn held_scale_azimuth_sigma_wide(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    inliers: &[bool],
    reference: &magfix_core::Reference,
    sigma: f64,
) -> Option<f64> {
    let mut s = held_scale_azimuth_sigma(fit, samples, inliers, reference, sigma)?;
    for k in [2.0, 3.0] {
        // The scale stays positive (the prior's 1σ is at most 0.5).
        if k * sigma >= 0.5 {
            break;
        }
        if let Some(d) = held_scale_azimuth_sigma(fit, samples, inliers, reference, k * sigma) {
            s = s.max(d / k);
        }
    }
    Some(s)
}

/// The azimuth's 1σ, degrees, of a free-scale fit near the singular curve
/// from the held-scale view: the held-scale (ellipse) fit's
/// [`held_scale_azimuth_sigma`] combined in quadrature with the RMS azimuth
/// difference between `fit` and that held-scale fit. `None` when a fit
/// fails or an azimuth is undefined.
fn held_scale_spread(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    inliers: &[bool],
    reference: &magfix_core::Reference,
    sigma: f64,
) -> Option<f64> {
    use magfix_fit::joint::{JointOptions, ScaleMode, fit_joint};
    let fixed = JointOptions {
        scale_mode: ScaleMode::Fixed,
        ..JointOptions::default()
    };
    let held = fit_joint(samples, Some(inliers), reference, &fixed).ok()?;
    let p = held_scale_azimuth_sigma(&held, samples, inliers, reference, sigma)?;
    let d = azimuth_rms_change(fit, &[&held], samples, inliers)?;
    Some(p.hypot(d))
}

/// Below this [`magfix_fit::joint::JointFit::conditioning`] a free-scale
/// joint fit is treated as near the singular curve (5× the held-scale
/// threshold [`magfix_fit::joint::JointOptions::min_conditioning`]). Set
/// from measurement, not derived: over 240 simulated rotation tests on and
/// near the curve (I = 50°, 70°, 85°; 25 nT noise; soft iron's isotropic
/// part within ±5 %) the free fit took the wrong root of its two
/// constraints — azimuth errors of ~5° with a linearised σ of ~0.1° — at
/// conditioning up to 0.028, and never above it; 0.05 leaves a margin of ~2.
/// Restarting free fits from the held-scale fit at ±2σ of the prior did
/// not find the other root reliably (measured), so below this threshold
/// the σ is [`held_scale_spread`]'s: honest, but wide.
pub(crate) const NEAR_SINGULAR_CONDITIONING: f64 = 0.05;

/// V(ΔBz) = mean[(Bv − Bv,ref)² + (Bh − Bh,ref)²] around the joint fit's ΔBz,
/// other parameters held, over at most 2048 inliers spread over the group
/// (for the report's figure; the fit itself used every inlier). `b_corr`:
/// the fit's corrected readings of `samples`.
///
/// All 41 points of the curve are accumulated in one pass over the samples,
/// each point's sum still in sample order (the same bits as one pass per
/// point); the parts of Bv and |B|² that do not depend on ΔBz are computed
/// once per sample.
pub(crate) fn joint_variance_curve(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    b_corr: &[Vector3<f64>],
    inliers: &[bool],
    reference: &magfix_core::Reference,
) -> Vec<[f64; 2]> {
    const STEPS: usize = 40;
    let n_inliers = inliers.iter().filter(|&&k| k).count();
    if n_inliers == 0 {
        return Vec::new();
    }
    let step = n_inliers.div_ceil(2048).max(1);
    let (bv_ref, bh_ref) = (reference.bv_nt(), reference.bh_nt());
    let half = (20.0 * fit.sigma_hard_iron_nt.z).clamp(25.0, 2000.0);
    let d: [f64; STEPS + 1] =
        std::array::from_fn(|k| fit.hard_iron.z - half + 2.0 * half * k as f64 / STEPS as f64);
    // `b` already has the fitted ΔBz removed; each point moves it by
    // d − ΔBz from there.
    let shift: [f64; STEPS + 1] = std::array::from_fn(|k| d[k] - fit.hard_iron.z);
    let mut acc = [0.0f64; STEPS + 1];
    let mut n_used = 0usize;
    for i in (0..samples.len()).filter(|&i| inliers[i]).step_by(step) {
        let s = &samples[i];
        let gn = s.g.norm();
        let gu = s.g / gn;
        let b = &b_corr[i];
        // Bv = gu·B = (gu.x Bx + gu.y By) + gu.z Bz and
        // |B|² = (Bx² + By²) + Bz², summed in nalgebra's order.
        let bv_xy = gu.x * b.x + gu.y * b.y;
        let n_xy = b.x * b.x + b.y * b.y;
        for (a, sh) in acc.iter_mut().zip(&shift) {
            let bz = b.z - sh;
            let bv = bv_xy + gu.z * bz;
            let bh = ((n_xy + bz * bz) - bv * bv).max(0.0).sqrt();
            *a += (bv - bv_ref).powi(2) + (bh - bh_ref).powi(2);
        }
        n_used += 1;
    }
    (0..=STEPS)
        .map(|k| [d[k], acc[k] / n_used as f64])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::{RotationSpec, simulate_rotation};

    fn records(spec: &RotationSpec, seed: u64) -> Vec<SurveyRecord> {
        let sim = simulate_rotation(spec, seed).unwrap();
        sim.rows
            .iter()
            .enumerate()
            .map(|(i, r)| SurveyRecord {
                row: i,
                station: Some(r.station as u32),
                md: None,
                sample: r.reading,
            })
            .collect()
    }

    /// A spike along ẑ × B (tangential to the Bx–By circle) at a magnetic
    /// azimuth near 180° moves neither |B| nor the dip (G·B) nor the ellipse
    /// distance: the fit's residual test alone would take it back, with its
    /// wrong azimuth. The azimuth test keeps it flagged; the clean samples
    /// around it are not touched.
    #[test]
    fn a_tangential_spike_is_not_readmitted() {
        use crate::simulate::ErrorSpec;
        let spec = RotationSpec {
            inc_deg: 20.0,
            azimuths_deg: vec![178.0],
            errors: ErrorSpec {
                spike_fraction: 0.0,
                bursts: 0,
                noise_nt: 20.0,
                ..ErrorSpec::default()
            },
            ..RotationSpec::default()
        };
        let mut recs = records(&spec, 5);
        let i = 333;
        let b = recs[i].sample.b;
        let t = Vector3::new(-b.y, b.x, 0.0).normalize();
        recs[i].sample.b += 400.0 * t;
        let opts = CorrectOptions {
            reference: Some(spec.reference),
            ..CorrectOptions::default()
        };
        let reference = spec.reference;
        // The pieces of run_auto: DBSCAN calls it noise, and the fit's own
        // test would pass it.
        let screened = screen("t", &recs, opts.eps, opts.min_samples).unwrap();
        assert!(screened.clustering.labels[i] < 0);
        let samples: Vec<_> = recs.iter().map(|r| r.sample).collect();
        let rep = magfix_fit::robust::robust_joint(
            &samples,
            Some(&screened.inliers()),
            &reference,
            &magfix_fit::joint::JointOptions::default(),
            &magfix_fit::robust::RobustOptions::default(),
        )
        .unwrap();
        assert!(rep.passes(&samples[i], &reference));
        // Its corrected azimuth is about 400 / Bh rad ≈ 1° off (Bh ≈
        // 21 100 nT), where 20 nT of noise gives ~0.06° per sample.
        let az = |b: &Vector3<f64>| {
            magfix_core::azimuth_deg(&samples[i].g, &rep.fit.correct(b)).unwrap()
        };
        let off = az(&samples[i].b) - az(&(samples[i].b - 400.0 * t));
        assert!(off.abs() > 0.7, "{off}");
        let out = crate::correct_group("t", &recs, &opts).unwrap();
        assert!(out.rows[i].noise, "the tangential spike was re-admitted");
        assert_eq!(out.rows.iter().filter(|r| r.noise).count(), 1);
    }

    /// The fast rule gives the exact rule's answer on rotation tests, on
    /// groups spread in inclination (tilted copies) and with gaps in toolface.
    #[test]
    fn rotation_rule_matches_its_definition() {
        let recs = records(&RotationSpec::default(), 5);
        assert!(is_rotation_like(&recs) && is_rotation_like_exact(&recs));
        // Half the toolface circle removed: a gap of ~180°.
        let half: Vec<SurveyRecord> = recs
            .iter()
            .filter(|r| toolface_deg(&r.sample.g) < 180.0)
            .copied()
            .collect();
        assert!(!is_rotation_like(&half) && !is_rotation_like_exact(&half));
        // Tilting a growing share of the samples by 4° moves the 95th
        // percentile across the 3° limit; both rules flip together.
        for share in [0, 2, 4, 6, 8, 10, 20] {
            let tilted: Vec<SurveyRecord> = recs
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let mut r = *r;
                    if i % 100 < share {
                        let (c, s) = (4f64.to_radians().cos(), 4f64.to_radians().sin());
                        let g = r.sample.g;
                        r.sample.g = Vector3::new(g.x, g.y * c - g.z * s, g.y * s + g.z * c);
                    }
                    r
                })
                .collect();
            assert_eq!(
                is_rotation_like(&tilted),
                is_rotation_like_exact(&tilted),
                "share {share}"
            );
        }
        // Zero G: the key is NaN; the exact rule decides.
        let mut zero = recs.clone();
        zero[3].sample.g = Vector3::zeros();
        assert_eq!(is_rotation_like(&zero), is_rotation_like_exact(&zero));
    }

    /// The pseudo-angle key is increasing in the inclination over the whole
    /// range, including the vertical and horizontal directions.
    #[test]
    fn inclination_key_is_monotone() {
        let keys: Vec<(f64, f64)> = (0..=3600)
            .map(|k| {
                let t = (k as f64 * 0.05).to_radians();
                let g = Vector3::new(0.3 * t.sin(), -0.954 * t.sin(), t.cos());
                (inclination_key(&g), inclination_deg(&g))
            })
            .collect();
        assert!(keys.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 < w[1].1));
    }

    /// The row-by-row accumulator gives the same bits as the definition, with
    /// dense, sparse and interleaved station ids.
    #[test]
    fn station_scatter_matches_its_definition() {
        let recs = records(&RotationSpec::default(), 9);
        let b: Vec<Vector3<f64>> = recs.iter().map(|r| r.sample.b).collect();
        let inliers: Vec<bool> = (0..recs.len()).map(|i| i % 7 != 3).collect();
        let relabel = |f: &dyn Fn(u32, usize) -> u32| -> Vec<SurveyRecord> {
            recs.iter()
                .enumerate()
                .map(|(i, r)| SurveyRecord {
                    station: r.station.map(|s| f(s, i)),
                    ..*r
                })
                .collect()
        };
        for rs in [
            relabel(&|s, _| s),
            relabel(&|s, _| u32::MAX - 3 * s),
            relabel(&|_, i| (i % 13) as u32),
        ] {
            let mut acc = StationScatter::new(&rs, inliers.clone());
            for (i, r) in rs.iter().enumerate() {
                if let Some(st) = acc.wants(i, r) {
                    if let Some(a) = magfix_core::azimuth_deg(&r.sample.g, &b[i]) {
                        acc.push(st, a);
                    }
                }
            }
            let want = within_station_azimuth_scatter(&rs, &b, &inliers);
            assert!(want.is_some());
            assert_eq!(acc.finish().map(f64::to_bits), want.map(f64::to_bits));
        }
    }
}
