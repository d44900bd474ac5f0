//! The source paper's method: DBSCAN, ellipse fit, single-axis MSA.

use super::common::{axial_summary, ellipse_summary, fit_error, radial_summary};
use crate::screen::{Screened, screen};
use crate::stage::Corrected;
use crate::{CorrectOptions, Method, PipelineError, ReferenceSource, Stage, Warning};
use magfix_core::{SurveyRecord, Vector3};
use magfix_fit::axial::{AxialOptions, FieldReference, fit_axial};
use magfix_fit::ellipse::{EllipseChecks, RadialCorrection, RadialTarget, fit_ellipse_samples};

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
        .map_err(|e| fit_error(group, Stage::RadialCorrection, e))?;
    let radial = RadialCorrection::from_ellipse(&ellipse, RadialTarget::GeometricMean)
        .map_err(|e| fit_error(group, Stage::RadialCorrection, e))?;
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
    .map_err(|e| fit_error(group, Stage::AxialCorrection, e))?;
    let b_corr: Vec<Vector3<f64>> = samples
        .iter()
        .map(|s| {
            let xy = radial.apply([s.b.x, s.b.y]);
            Vector3::new(xy[0], xy[1], s.b.z - axial.delta_bz_nt)
        })
        .collect();
    let mut warnings = Vec::new();
    if axial.self_referenced {
        warnings.push(Warning::SelfReferencedAxial);
    }
    Ok(Corrected {
        noise: screened.noise_kinds(),
        cluster: Some(screened.clustering.labels.clone()),
        reference_source: if axial.self_referenced {
            ReferenceSource::SelfReferenced
        } else {
            ReferenceSource::External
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
