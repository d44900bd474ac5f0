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
    let sopts = ShortCollarOptions::default();
    let mut b_corr = Vec::with_capacity(records.len());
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
        notes.push(n);
    }
    let mut warnings = Vec::new();
    if n_forbidden > 0 {
        warnings.push(Warning::ShortCollarForbidden { n: n_forbidden });
    }
    if n_caution > 0 {
        warnings.push(Warning::ShortCollarCaution { n: n_caution });
    }
    Ok(Corrected {
        notes: Some(notes),
        short_collar: Some(crate::ShortCollarSummary {
            n_corrected,
            n_caution,
            n_forbidden,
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
