//! The short-collar (single-station axial) method.

use super::common::require_reference;
use crate::stage::Corrected;
use crate::{CorrectOptions, Method, PipelineError, Stage, Warning};
use magfix_core::{SurveyRecord, Vector3};
use magfix_fit::FitError;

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
    // The reference's error as MSA takes it (its prior), the accelerometer
    // noise from the scatter of |G| over the group (as MSA's per-station σ).
    let prior = opts.reference_uncertainty.prior();
    let sopts = ShortCollarOptions {
        reference_prior: prior,
        sigma_reference_nt: if prior.is_some() {
            ShortCollarOptions::default().sigma_reference_nt
        } else {
            0.0
        },
        sigma_gravity: gravity_scatter(records),
        ..ShortCollarOptions::default()
    };
    let mut b_corr = Vec::with_capacity(records.len());
    let mut azi_sigma = Vec::with_capacity(records.len());
    let mut chi2 = Vec::new();
    let mut notes = Vec::with_capacity(records.len());
    let (mut n_corrected, mut n_caution, mut n_forbidden) = (0, 0, 0);
    let mut per_row = Vec::new();
    for r in records {
        let sc = short_collar(&r.sample, reference, &sopts).map_err(|e| match e {
            FitError::Core(source) => PipelineError::BadRecord {
                group: group.to_string(),
                row: r.row,
                source,
            },
            other => PipelineError::Fit {
                group: group.to_string(),
                stage: Stage::ShortCollar,
                row: Some(r.row),
                source: other,
            },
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
            per_row.push(crate::ShortCollarRow {
                row: r.row,
                delta_bz_nt: -sc.delta_bz,
                sigma_nt: sc.sigma,
                conditioning: sc.conditioning,
            });
        }
        b_corr.push(Vector3::new(r.sample.b.x, r.sample.b.y, sc.bz_corrected));
        azi_sigma.push(sc.azi_sigma_deg);
        let z2 = (sc.residual_nt / sc.residual_sigma_nt).powi(2);
        // A station whose residual has no stated spread (σ 0) says nothing.
        if !n.short_collar_forbidden && z2.is_finite() {
            chi2.push(z2);
        }
        notes.push(n);
    }
    // The residuals left against the reference, against what the stated
    // errors predict: a mean χ² above 1 says errors the priors do not hold
    // (soft iron, larger biases) are in the data, and every σ is scaled by
    // its root. Never below 1: the biases and the reference error are drawn
    // once per group, so a small χ² does not show the priors too wide.
    let variance_factor = variance_factor(&chi2);
    match variance_factor {
        Some(vf) => {
            let inflate = vf.max(1.0).sqrt();
            azi_sigma.iter_mut().flatten().for_each(|s| *s *= inflate);
        }
        // Unscaled σ would understate the error the residuals show: none
        // is stated.
        None => azi_sigma.iter_mut().for_each(|s| *s = None),
    }
    let mut warnings = Vec::new();
    if n_forbidden > 0 {
        warnings.push(Warning::ShortCollarForbidden { n: n_forbidden });
    }
    if n_caution > 0 {
        warnings.push(Warning::ShortCollarCaution { n: n_caution });
    }
    if variance_factor.is_none() {
        warnings.push(Warning::ShortCollarSigmaWithheld);
    }
    Ok(Corrected {
        notes: Some(notes),
        azi_sigma: Some(azi_sigma),
        short_collar: Some(crate::ShortCollarSummary {
            n_corrected,
            n_caution,
            n_forbidden,
            variance_factor,
            per_row,
        }),
        warnings,
        ..Corrected::new(
            Method::ShortCollar,
            "short-collar: per row the Bz minimising (Bh − Bh,ref)² + (Bv − Bv,ref)²".to_string(),
            b_corr,
        )
    })
}

/// The mean of the stations' χ² (1 when there are none), `None` when it is
/// not finite: no scale for the σ can then be stated.
fn variance_factor(chi2: &[f64]) -> Option<f64> {
    if chi2.is_empty() {
        return Some(1.0);
    }
    let mean = chi2.iter().sum::<f64>() / chi2.len() as f64;
    mean.is_finite().then_some(mean)
}

/// Standard deviation of |G| over the records (0 for fewer than two): the
/// radial part of the accelerometer noise, the same per component for
/// isotropic noise.
fn gravity_scatter(records: &[SurveyRecord]) -> f64 {
    let n = records.len();
    if n < 2 {
        return 0.0;
    }
    let g: Vec<f64> = records.iter().map(|r| r.sample.g.norm()).collect();
    let m = g.iter().sum::<f64>() / n as f64;
    let v = g.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64;
    if v.is_finite() { v.sqrt() } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::variance_factor;

    #[test]
    fn variance_factor_is_the_mean_or_none_when_not_finite() {
        assert_eq!(variance_factor(&[]), Some(1.0));
        assert_eq!(variance_factor(&[1.0, 3.0]), Some(2.0));
        // Two finite χ² whose sum overflows: no factor, not inf.
        assert_eq!(variance_factor(&[f64::MAX, f64::MAX]), None);
        assert_eq!(variance_factor(&[f64::INFINITY]), None);
        assert_eq!(variance_factor(&[f64::NAN, 1.0]), None);
    }
}
