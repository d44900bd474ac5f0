//! Brooks multi-station analysis as a method.

use super::common::{fit_error, require_reference};
use crate::stage::Corrected;
use crate::{CorrectOptions, Method, PipelineError, Stage, Warning};
use magfix_core::SurveyRecord;

/// The MSA options of a run: the terms and the reference prior.
pub(crate) fn msa_options(
    opts: &CorrectOptions,
    terms: magfix_fit::msa::MsaTerms,
) -> magfix_fit::msa::MsaOptions {
    magfix_fit::msa::MsaOptions {
        terms,
        reference_prior: opts.reference_uncertainty.prior(),
        ..magfix_fit::msa::MsaOptions::default()
    }
}

fn terms_of(t: crate::MsaTermsChoice) -> magfix_fit::msa::MsaTerms {
    use magfix_fit::msa::MsaTerms;
    match t {
        crate::MsaTermsChoice::Biases => MsaTerms::Biases,
        crate::MsaTermsChoice::BiasesAndScales => MsaTerms::BiasesAndScales,
        crate::MsaTermsChoice::BiasesScalesCross => MsaTerms::BiasesScalesCross,
    }
}

fn choice_of(t: magfix_fit::msa::MsaTerms) -> crate::MsaTermsChoice {
    use magfix_fit::msa::MsaTerms;
    match t {
        MsaTerms::Biases => crate::MsaTermsChoice::Biases,
        MsaTerms::BiasesAndScales => crate::MsaTermsChoice::BiasesAndScales,
        MsaTerms::BiasesScalesCross => crate::MsaTermsChoice::BiasesScalesCross,
    }
}

pub(crate) const MSA_REFERENCE_WHY: &str =
    "multi-station analysis fits the readings to the reference field's total and dip";

/// Brooks multi-station analysis over the stations of the group.
pub(crate) fn run_msa(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Corrected, PipelineError> {
    use magfix_fit::msa::msa_records;
    let reference = require_reference(group, opts, MSA_REFERENCE_WHY)?;
    let mopts = msa_options(opts, terms_of(opts.msa_terms));
    let rep =
        msa_records(records, reference, &mopts).map_err(|e| fit_error(group, Stage::Msa, e))?;
    let detail = format!(
        "Brooks multi-station analysis ({} stations used){}",
        rep.n_used,
        reference_detail(&rep)
    );
    Ok(msa_corrected(records, opts, rep, None, Method::Msa, detail))
}

/// ", reference corrected by ΔF … ΔD …" for method_detail.
pub(crate) fn reference_detail(rep: &magfix_fit::msa::MsaReport) -> String {
    let Some(rc) = &rep.reference_correction else {
        return ", reference taken as exact".to_string();
    };
    let pm = |e: &magfix_fit::msa::Estimate, d: usize| match e.sigma {
        Some(s) => format!("{:+.*} ± {:.*}", d, e.value, d, s),
        None => format!("{:+.*}", d, e.value),
    };
    format!(
        ", reference corrected by ΔF = {} nT and ΔD = {}°",
        pm(&rc.total_nt, 1),
        pm(&rc.dip_deg, 3)
    )
}

/// Turns an MSA report into the group's correction and summary.
pub(crate) fn msa_corrected(
    records: &[SurveyRecord],
    opts: &CorrectOptions,
    rep: magfix_fit::msa::MsaReport,
    selection: Option<crate::ModelSelectionSummary>,
    method: Method,
    detail: String,
) -> Corrected {
    use magfix_fit::msa::{Estimability, ReferenceTerm};
    let mut warnings = Vec::new();
    let mut estimates = Vec::new();
    for (&name, e) in crate::MsaTerm::ALL.iter().zip(rep.estimates()) {
        let confident = !matches!(e.estimable, Estimability::No { .. });
        // sz held by design (the reference total carries the common scale)
        // is stated in its `estimable`, not warned about.
        let by_design = name == crate::MsaTerm::Sz && rep.reference_correction.is_some();
        if !matches!(e.estimable, Estimability::Yes) && !by_design {
            warnings.push(Warning::MsaTerm {
                name,
                estimable: e.estimable.clone(),
            });
        }
        estimates.push(crate::EstimateSummary {
            name,
            value: confident.then_some(e.value),
            sigma: if confident { e.sigma } else { None },
            estimable: e.estimable.clone(),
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
                station: st.station,
                first_data_row: st.first_row,
                reason: reason.clone(),
            });
        }
    }
    if let Some(c) = &rep.axial_change {
        warnings.push(Warning::AxialChange {
            first_data_row: c.first_row,
            md: records
                .iter()
                .find(|r| r.row == c.first_row)
                .and_then(|r| r.md),
            shift_nt: c.shift_nt,
            bz_before_nt: c.bz_before_nt,
            bz_after_nt: c.bz_after_nt,
            delta_rss_nt2: c.delta_rss_nt2,
            z: c.z,
            threshold: c.threshold,
        });
    }
    if !excluded_stations.is_empty() {
        warnings.push(Warning::StationsExcluded {
            n: excluded_stations.len(),
        });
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
    let reference_correction = rep.reference_correction.as_ref().map(|rc| {
        let mut term = |name: ReferenceTerm, e: &magfix_fit::msa::Estimate| {
            if !matches!(e.estimable, Estimability::Yes) {
                warnings.push(Warning::ReferenceTerm {
                    name,
                    estimable: e.estimable.clone(),
                });
            }
            crate::ReferenceEstimate {
                value: e.value,
                sigma: e.sigma,
                estimable: e.estimable.clone(),
            }
        };
        let delta_total_nt = term(ReferenceTerm::DeltaTotal, &rc.total_nt);
        let delta_dip_deg = term(ReferenceTerm::DeltaDip, &rc.dip_deg);
        crate::ReferenceCorrectionSummary {
            prior: opts.reference_uncertainty.source(),
            prior_sigma_total_nt: rc.prior.sigma_total_nt,
            prior_sigma_dip_deg: rc.prior.sigma_dip_deg,
            delta_total_nt,
            delta_dip_deg,
            total_nt: rc.corrected_total_nt,
            dip_deg: rc.corrected_dip_deg,
        }
    });
    let summary = crate::MsaSummary {
        terms: choice_of(rep.terms),
        estimates,
        correlation,
        n_stations_used: rep.n_used,
        excluded_stations,
        rms_b_before_nt: rms(&|s| s.before.db_total_nt),
        rms_b_after_nt: rms(&|s| s.after.db_total_nt),
        rms_dip_before_deg: rms(&|s| s.before.ddip_deg),
        rms_dip_after_deg: rms(&|s| s.after.ddip_deg),
        termination: rep.termination,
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
                azi_sigma_deg: st.azi_sigma_deg,
            })
            .collect(),
        reference_correction,
        model_selection: selection,
    };
    let b_corr = records.iter().map(|r| rep.correct(&r.sample.b)).collect();
    let azi_sigma = Some(row_azimuth_sigmas(records, &rep.stations));
    Corrected {
        azimuth_sigma_deg: rep.azimuth_sigma_deg,
        azi_sigma,
        notes: Some(notes),
        msa: Some(summary),
        warnings,
        ..Corrected::new(method, detail, b_corr)
    }
}

/// Each record's azimuth σ from its MSA station's: the correction's share
/// as it is, the noise share of one reading (`n` times the variance of the
/// station's mean of `n`); none for a station excluded from the solve.
fn row_azimuth_sigmas(
    records: &[SurveyRecord],
    stations: &[magfix_fit::msa::StationResult],
) -> Vec<Option<f64>> {
    let row_sigma = |st: &magfix_fit::msa::StationResult| {
        // An excluded station's reading holds a disturbance the model does
        // not explain: no σ covers it.
        if st.excluded.is_some() {
            return None;
        }
        let (t, p) = (st.azi_sigma_deg?, st.azi_sigma_param_deg?);
        let noise2 = (t * t - p * p).max(0.0);
        Some((p * p + st.n_samples.max(1) as f64 * noise2).sqrt())
    };
    let mut by_id = std::collections::HashMap::new();
    let mut by_row = std::collections::HashMap::new();
    for st in stations {
        match st.station {
            Some(id) => by_id.insert(id, row_sigma(st)),
            None => by_row.insert(st.first_row, row_sigma(st)),
        };
    }
    records
        .iter()
        .map(|r| {
            match r.station {
                Some(id) => by_id.get(&id),
                None => by_row.get(&r.row),
            }
            .copied()
            .flatten()
        })
        .collect()
}
