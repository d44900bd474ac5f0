//! The methods: each turns a group's records into corrected B vectors plus
//! diagnostics; `finish` then computes the rows.

use crate::pipeline::Corrected;
use crate::screen::{Screened, screen};
use crate::{
    AxialSummary, CorrectOptions, EllipseSummary, Method, NoiseKind, PipelineError, RadialSummary,
};
use magfix_core::{SurveyRecord, Vector3};
use magfix_fit::FitError;
use magfix_fit::axial::{AxialFit, AxialOptions, FieldReference, fit_axial};
use magfix_fit::ellipse::{
    EllipseChecks, EllipseFit, RadialCorrection, RadialTarget, fit_ellipse_samples,
};

/// Maps a fit error of a group to the pipeline's error, keeping the reason.
pub(crate) fn fit_error(group: &str, stage: &str, e: FitError) -> PipelineError {
    match e {
        FitError::Unobservable { reason } => PipelineError::NeedsReference {
            group: group.to_string(),
            why: format!("{stage}: {reason}"),
        },
        other => PipelineError::Refused {
            group: group.to_string(),
            why: format!("{stage}: {other}"),
        },
    }
}

pub(crate) fn ellipse_summary(fit: &EllipseFit) -> EllipseSummary {
    EllipseSummary {
        centre_nt: fit.centre,
        semi_major_nt: fit.semi_major_nt,
        semi_minor_nt: fit.semi_minor_nt,
        angle_deg: fit.angle_rad.to_degrees(),
        rms_nt: fit.rms_residual_nt,
        n_points: fit.n,
        largest_toolface_gap_deg: fit.largest_gap_deg,
    }
}

pub(crate) fn radial_summary(c: &RadialCorrection, sigma: Option<[f64; 2]>) -> RadialSummary {
    let m = c.matrix;
    RadialSummary {
        centre_nt: c.centre,
        centre_sigma_nt: sigma,
        matrix: [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]],
        xy_scale: m.determinant().abs().sqrt(),
    }
}

pub(crate) fn axial_summary(a: &AxialFit) -> AxialSummary {
    AxialSummary {
        delta_bz_nt: a.delta_bz_nt,
        sigma_nt: a.sigma_nt,
        self_referenced: a.self_referenced,
        v_before: a.v_before,
        v_after: a.v_after,
        conditioning: a.conditioning,
        variance_curve: a.curve.iter().map(|&(x, v)| [x, v]).collect(),
    }
}

/// The source paper's method, per group: DBSCAN on the raw (Bx, By) →
/// ellipse fit on the non-noise samples → map the ellipse to a centred circle
/// of the same area → single-axis MSA for ΔBz → attitude.
pub(crate) fn run_paper(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Corrected, PipelineError> {
    let screened: Screened = screen(group, records, opts.eps, opts.min_samples)?;
    let inliers = screened.inliers();
    let samples: Vec<_> = records.iter().map(|r| r.sample).collect();
    let ellipse = fit_ellipse_samples(&samples, Some(&inliers), &EllipseChecks::default())
        .map_err(|e| fit_error(group, "radial correction", e))?;
    let radial = RadialCorrection::from_ellipse(&ellipse, RadialTarget::GeometricMean)
        .map_err(|e| fit_error(group, "radial correction", e))?;
    let reference = match opts.reference {
        Some(r) => FieldReference::External(r),
        None => FieldReference::SelfMean,
    };
    let axial = fit_axial(
        &samples,
        Some(&inliers),
        Some(&radial),
        &reference,
        &AxialOptions::default(),
    )
    .map_err(|e| fit_error(group, "axial correction (single-axis MSA)", e))?;
    let b_corr: Vec<Vector3<f64>> = samples
        .iter()
        .map(|s| {
            let xy = radial.apply([s.b.x, s.b.y]);
            Vector3::new(xy[0], xy[1], s.b.z - axial.delta_bz_nt)
        })
        .collect();
    let mut warnings = Vec::new();
    if axial.self_referenced {
        warnings.push(
            "no external reference: ΔBz is self-referenced (the paper's mean-of-data reference); \
             the data's varied attitudes make it observable"
                .to_string(),
        );
    }
    Ok(Corrected {
        noise: screened.noise_kinds(),
        cluster: Some(screened.clustering.labels.clone()),
        reference_source: if axial.self_referenced {
            "self"
        } else {
            "external"
        },
        screening: Some(screened.summary),
        ellipse: Some(ellipse_summary(&ellipse)),
        radial: Some(radial_summary(&radial, Some(ellipse.centre_sigma_nt))),
        axial: Some(axial_summary(&axial)),
        warnings,
        ..Corrected::new(
            Method::Paper,
            "the paper's method: DBSCAN on raw (Bx, By), ellipse fit, map to the centred circle of equal area, single-axis MSA for ΔBz".to_string(),
            b_corr,
        )
    })
}

/// Count of rows flagged by residual screening.
pub(crate) fn n_residual(noise: &[Option<NoiseKind>]) -> usize {
    noise
        .iter()
        .filter(|k| **k == Some(NoiseKind::Residual))
        .count()
}

fn require_reference<'a>(
    group: &str,
    opts: &'a CorrectOptions,
    why: &str,
) -> Result<&'a magfix_core::Reference, PipelineError> {
    opts.reference
        .as_ref()
        .ok_or_else(|| PipelineError::NeedsReference {
            group: group.to_string(),
            why: why.to_string(),
        })
}

fn estimability_text(e: &magfix_fit::msa::Estimability) -> String {
    use magfix_fit::msa::Estimability;
    match e {
        Estimability::Yes => "yes".to_string(),
        Estimability::PoorlyConditioned { why } => format!("poorly conditioned: {why}"),
        Estimability::No { why } => format!("no: {why}"),
    }
}

/// Brooks multi-station analysis over the stations of the group.
pub(crate) fn run_msa(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Corrected, PipelineError> {
    use magfix_fit::msa::{ALL_TERM_NAMES, Estimability, MsaOptions, MsaTerms, msa_records};
    let reference = require_reference(
        group,
        opts,
        "multi-station analysis fits the readings to the reference field's total and dip",
    )?;
    let terms = match opts.msa_terms {
        crate::MsaTermsChoice::Biases => MsaTerms::Biases,
        crate::MsaTermsChoice::BiasesAndScales => MsaTerms::BiasesAndScales,
        crate::MsaTermsChoice::BiasesScalesCross => MsaTerms::BiasesScalesCross,
    };
    let mopts = MsaOptions {
        terms,
        ..MsaOptions::default()
    };
    let rep = msa_records(records, reference, &mopts).map_err(|e| fit_error(group, "MSA", e))?;
    let mut warnings = Vec::new();
    let mut estimates = Vec::new();
    for (name, e) in ALL_TERM_NAMES.iter().zip(rep.estimates()) {
        let text = estimability_text(&e.estimable);
        let confident = !matches!(e.estimable, Estimability::No { .. });
        if !matches!(e.estimable, Estimability::Yes) {
            warnings.push(format!("MSA term {name}: {text}"));
        }
        estimates.push(crate::EstimateSummary {
            name: name.to_string(),
            value: confident.then_some(e.value),
            sigma: if confident { e.sigma } else { None },
            estimable: text,
        });
    }
    // Map per-station exclusions back to rows.
    let mut excluded_rows = std::collections::HashSet::new();
    let mut excluded_stations = Vec::new();
    let mut excluded_ids = std::collections::HashSet::new();
    for st in &rep.stations {
        if let Some(reason) = &st.excluded {
            match st.station {
                Some(id) => {
                    excluded_ids.insert(id);
                }
                None => {
                    excluded_rows.insert(st.first_row);
                }
            }
            excluded_stations.push(crate::ExcludedStation {
                station: format!(
                    "station starting at data row {} (line {})",
                    st.first_row,
                    st.first_row + 2
                ),
                first_data_row: st.first_row,
                reason: reason.clone(),
            });
        }
    }
    if !excluded_stations.is_empty() {
        warnings.push(format!(
            "{} station(s) excluded from the MSA solve as outliers (B-total/dip residuals)",
            excluded_stations.len()
        ));
    }
    let notes: Vec<crate::RowNotes> = records
        .iter()
        .map(|r| crate::RowNotes {
            station_excluded: r.station.map_or(excluded_rows.contains(&r.row), |s| {
                excluded_ids.contains(&s)
            }),
            ..Default::default()
        })
        .collect();
    let rms = |f: &dyn Fn(&magfix_fit::msa::StationResult) -> f64| {
        let used: Vec<f64> = rep
            .stations
            .iter()
            .filter(|s| s.excluded.is_none())
            .map(f)
            .collect();
        if used.is_empty() {
            0.0
        } else {
            (used.iter().map(|v| v * v).sum::<f64>() / used.len() as f64).sqrt()
        }
    };
    let correlation = rep
        .correlation
        .as_ref()
        .map(|c| {
            (0..c.nrows())
                .map(|i| (0..c.ncols()).map(|j| c[(i, j)]).collect())
                .collect()
        })
        .unwrap_or_default();
    let summary = crate::MsaSummary {
        terms: opts.msa_terms,
        estimates,
        correlation,
        n_stations_used: rep.n_used,
        excluded_stations,
        rms_b_before_nt: rms(&|s| s.before.db_total_nt),
        rms_b_after_nt: rms(&|s| s.after.db_total_nt),
        rms_dip_before_deg: rms(&|s| s.before.ddip_deg),
        rms_dip_after_deg: rms(&|s| s.after.ddip_deg),
        termination: termination_text(&rep.termination),
        stations: rep
            .stations
            .iter()
            .map(|st| crate::StationResidual {
                first_data_row: st.first_row,
                n_samples: st.n_samples,
                inc_deg: st.inc_deg,
                azi_deg: st.azi_deg,
                db_total_before_nt: st.before.db_total_nt,
                ddip_before_deg: st.before.ddip_deg,
                db_total_after_nt: st.after.db_total_nt,
                ddip_after_deg: st.after.ddip_deg,
                excluded: st.excluded.is_some(),
            })
            .collect(),
    };
    let b_corr = records.iter().map(|r| rep.correct(&r.sample.b)).collect();
    Ok(Corrected {
        notes: Some(notes),
        msa: Some(summary),
        warnings,
        ..Corrected::new(
            Method::Msa,
            format!(
                "Brooks multi-station analysis ({} stations used)",
                rep.n_used
            ),
            b_corr,
        )
    })
}

/// Short-collar (single-station axial) correction, row by row.
pub(crate) fn run_short_collar(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Corrected, PipelineError> {
    use magfix_fit::short_collar::{Guidance, ShortCollarOptions, short_collar};
    let reference = require_reference(
        group,
        opts,
        "short-collar correction solves Bz against the reference field's Bh and Bv",
    )?;
    let sopts = ShortCollarOptions::default();
    let mut b_corr = Vec::with_capacity(records.len());
    let mut notes = Vec::with_capacity(records.len());
    let (mut n_corrected, mut n_caution, mut n_forbidden) = (0, 0, 0);
    let mut per_station = Vec::new();
    for (i, r) in records.iter().enumerate() {
        let sc = short_collar(&r.sample, reference, &sopts).map_err(|e| match e {
            FitError::Core(source) => PipelineError::BadRecord {
                group: group.to_string(),
                row: r.row,
                source,
            },
            other => fit_error(group, &format!("short-collar, data row {}", r.row), other),
        })?;
        let mut n = crate::RowNotes::default();
        match sc.guidance {
            Guidance::Forbidden { .. } => {
                n.short_collar_forbidden = true;
                n_forbidden += 1;
            }
            Guidance::Caution { .. } => {
                n.short_collar_caution = true;
                n_caution += 1;
            }
            Guidance::Ok => {}
        }
        if !n.short_collar_forbidden {
            n_corrected += 1;
            per_station.push([i as f64, -sc.delta_bz, sc.sigma, sc.conditioning]);
        }
        b_corr.push(Vector3::new(r.sample.b.x, r.sample.b.y, sc.bz_corrected));
        notes.push(n);
    }
    let mut warnings = Vec::new();
    if n_forbidden > 0 {
        warnings.push(format!(
            "{n_forbidden} row(s) at magnetic azimuths 70–110° or 250–290°: short-collar correction \
             forbidden there (operating guidance), azimuth left uncorrected"
        ));
    }
    if n_caution > 0 {
        warnings.push(format!("{n_caution} row(s) in the short-collar caution bands (60–70°, 110–120°, 240–250°, 290–300°)"));
    }
    Ok(Corrected {
        notes: Some(notes),
        short_collar: Some(crate::ShortCollarSummary {
            n_corrected,
            n_caution,
            n_forbidden,
            per_station,
        }),
        warnings,
        ..Corrected::new(
            Method::ShortCollar,
            "short-collar: per row the Bz minimising (Bh − Bh,ref)² + (Bv − Bv,ref)²".to_string(),
            b_corr,
        )
    })
}

/// Whether a group looks like a rotation test: nearly one inclination and the
/// toolface swept round (an ellipse is then determined).
pub(crate) fn is_rotation_like(records: &[SurveyRecord]) -> bool {
    if records.len() < 24 {
        return false;
    }
    let mut inc: Vec<f64> = Vec::with_capacity(records.len());
    let mut tf: Vec<f64> = Vec::with_capacity(records.len());
    for r in records {
        let g = &r.sample.g;
        inc.push((g.x * g.x + g.y * g.y).sqrt().atan2(g.z).to_degrees());
        tf.push(magfix_core::wrap_deg((-g.x).atan2(-g.y).to_degrees()));
    }
    // The 5th and 95th percentiles (order statistics, as from a full sort).
    let n = inc.len();
    let (_, &mut lo, upper) = inc.select_nth_unstable_by(n / 20, f64::total_cmp);
    let hi_rank = n - 1 - n / 20 - (n / 20 + 1);
    let (_, &mut hi, _) = upper.select_nth_unstable_by(hi_rank, f64::total_cmp);
    hi - lo < 3.0 && magfix_fit::ellipse::largest_toolface_gap_deg(&tf) <= 100.0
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
        // Stations at varied attitudes: Brooks MSA with the richest model
        // whose every term the geometry can determine: biases, scales and the
        // x–y cross-coupling, then biases and scales, then biases only.
        // Unmodelled soft iron biases the azimuth, so a richer model wins
        // unless one of its terms is structurally not estimable; terms that
        // are merely poorly conditioned are kept, with their σ and a warning.
        let mut chosen = None;
        for (terms, what) in [
            (
                crate::MsaTermsChoice::BiasesScalesCross,
                "biases, scale factors and x–y cross-coupling",
            ),
            (
                crate::MsaTermsChoice::BiasesAndScales,
                "biases and scale factors",
            ),
        ] {
            let o = CorrectOptions {
                msa_terms: terms,
                ..opts.clone()
            };
            if let Ok(c) = run_msa(group, records, &o) {
                let all_determined = c
                    .msa
                    .as_ref()
                    .is_some_and(|m| m.estimates.iter().all(|e| !e.estimable.starts_with("no")));
                if all_determined {
                    chosen = Some((c, what));
                    break;
                }
            }
        }
        let (mut c, what) = match chosen {
            Some(x) => x,
            None => (
                run_msa(
                    group,
                    records,
                    &CorrectOptions {
                        msa_terms: crate::MsaTermsChoice::Biases,
                        ..opts.clone()
                    },
                )?,
                "biases only (the scale and cross-coupling terms are not all determined here)",
            ),
        };
        let note =
            format!("well (stations at varied attitudes): Brooks multi-station analysis, {what}");
        c.method = Method::Auto;
        c.method_detail = note;
        return Ok(c);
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
    .map_err(|e| fit_error(group, "joint radial/axial fit", e))?;
    let fit = &rep.fit;
    let mut noise = screened.noise_kinds();
    for (k, inl) in noise.iter_mut().zip(&rep.inliers) {
        if k.is_none() && !inl {
            *k = Some(NoiseKind::Residual);
        }
    }
    let b_corr: Vec<Vector3<f64>> = samples.iter().map(|s| fit.correct(&s.b)).collect();
    let mut warnings = Vec::new();
    let azimuth_sigma_deg = if fit.scale_fixed {
        warnings.push(format!(
            "the x–y scale is not observable at this attitude (the tool axis lies near the plane of \
             the field and magnetic east; conditioning {:.3}): it was held at the ellipse's value, so \
             the azimuth keeps the paper's scale error and no uncertainty can be stated",
            fit.conditioning
        ));
        None
    } else {
        joint_azimuth_sigma(fit, &samples, &rep.inliers)
    };
    let azimuth_noise_deg = within_station_azimuth_scatter(records, &b_corr, &rep.inliers);
    if let (Some(sa), Some(sn)) = (azimuth_sigma_deg, azimuth_noise_deg) {
        if sa > POOR_SIGMA_FRACTION * sn {
            warnings.push(format!(
                "poorly conditioned: the correction's own azimuth uncertainty ({sa:.4}°, 1σ) is {:.0} % \
                 of the per-sample azimuth noise ({sn:.4}°); the tool axis is near the plane of the \
                 field and magnetic east, where the x–y scale and ΔBz trade off (conditioning {:.3})",
                100.0 * sa / sn,
                fit.conditioning
            ));
        }
    }
    if !fit.termination.is_converged() {
        warnings.push(format!("joint fit did not converge: {:?}", fit.termination));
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
        variance_curve: joint_variance_curve(fit, &samples, &rep.inliers, reference),
    };
    let method_detail = if fit.scale_fixed {
        "rotation test: DBSCAN, then hard iron and the x–y soft-iron block (isotropic scale held: not observable here) fitted against the reference, with residual-based rejection"
    } else {
        "rotation test: DBSCAN, then hard iron and the x–y soft-iron block fitted jointly against the reference, with residual-based rejection"
    };
    Ok(Corrected {
        azimuth_sigma_deg,
        azimuth_noise_deg,
        noise,
        cluster: Some(screened.clustering.labels.clone()),
        screening: Some(screened.summary),
        ellipse: fit.ellipse.as_ref().map(ellipse_summary),
        radial: Some(radial),
        axial: Some(axial),
        warnings,
        ..Corrected::new(Method::Auto, method_detail.to_string(), b_corr)
    })
}

/// The summary warns when the correction's own azimuth uncertainty exceeds
/// this fraction of the per-sample azimuth noise: beyond it the systematic
/// error adds more than ~3 % to the RMS at 1σ, and up to ~40 % at 3σ.
const POOR_SIGMA_FRACTION: f64 = 0.25;

/// Pooled within-station standard deviation of the corrected azimuth over
/// inliers, degrees: the per-sample azimuth noise. `None` without stations
/// with repeated samples.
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
fn joint_azimuth_sigma(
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
    let idx: Vec<usize> = (0..samples.len()).filter(|&i| inliers[i]).collect();
    if idx.is_empty() {
        return None;
    }
    let step = (idx.len() / 72).max(1);
    let (mut acc, mut n) = (0.0, 0usize);
    for &i in idx.iter().step_by(step) {
        let s = &samples[i];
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
        acc += var.max(0.0);
        n += 1;
    }
    let v = (acc / n as f64).sqrt();
    v.is_finite().then_some(v)
}

/// A solver's termination reason in words (for summaries).
pub(crate) fn termination_text(t: &magfix_fit::lm::Termination) -> String {
    use magfix_fit::lm::{Criterion, Termination};
    match t {
        Termination::Converged { criterion } => match criterion {
            Criterion::ZeroResidual => "converged: zero residual",
            Criterion::Gradient => "converged: gradient below tolerance",
            Criterion::CostChange => "converged: cost change below tolerance",
            Criterion::Step => "converged: step below tolerance",
            Criterion::StepWithinSigma => "converged: step a small fraction of every parameter's σ",
            _ => "converged",
        }
        .to_string(),
        Termination::MaxIterations => "stopped: iteration limit reached".to_string(),
        Termination::Stalled => "stopped: no step reduced the cost".to_string(),
        _ => format!("{t:?}"),
    }
}

/// V(ΔBz) = mean[(Bv − Bv,ref)² + (Bh − Bh,ref)²] around the joint fit's ΔBz,
/// other parameters held, over at most 2048 inliers spread over the group
/// (for the report's figure; the fit itself used every inlier).
fn joint_variance_curve(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    inliers: &[bool],
    reference: &magfix_core::Reference,
) -> Vec<[f64; 2]> {
    let idx: Vec<usize> = (0..samples.len()).filter(|&i| inliers[i]).collect();
    if idx.is_empty() {
        return Vec::new();
    }
    let step = idx.len().div_ceil(2048).max(1);
    let used: Vec<(Vector3<f64>, Vector3<f64>)> = idx
        .iter()
        .step_by(step)
        .map(|&i| {
            let s = &samples[i];
            let gn = s.g.norm();
            (s.g / gn, fit.correct(&s.b))
        })
        .collect();
    let (bv_ref, bh_ref) = (reference.bv_nt(), reference.bh_nt());
    let v_at = |d: f64| {
        let mut acc = 0.0;
        for (gu, b) in &used {
            // `b` already has the fitted ΔBz removed; move it by d from there.
            let bz = b.z - (d - fit.hard_iron.z);
            let bb = Vector3::new(b.x, b.y, bz);
            let bv = gu.dot(&bb);
            let bh = (bb.norm_squared() - bv * bv).max(0.0).sqrt();
            acc += (bv - bv_ref).powi(2) + (bh - bh_ref).powi(2);
        }
        acc / used.len() as f64
    };
    let half = (20.0 * fit.sigma_hard_iron_nt.z).clamp(25.0, 2000.0);
    (0..=40)
        .map(|k| {
            let d = fit.hard_iron.z - half + 2.0 * half * k as f64 / 40.0;
            [d, v_at(d)]
        })
        .collect()
}
