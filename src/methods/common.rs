//! What the methods share: typed fit errors and the summaries of the fits.

use crate::{
    AxialSummary, CorrectOptions, EllipseSummary, NoiseKind, PipelineError, RadialSummary, Stage,
};
use magfix_fit::FitError;
use magfix_fit::axial::AxialFit;
use magfix_fit::ellipse::{EllipseFit, RadialCorrection};

/// Maps a fit error of a group to the pipeline's error, keeping it typed.
pub(crate) fn fit_error(group: &str, stage: Stage, e: FitError) -> PipelineError {
    PipelineError::Fit {
        group: group.to_string(),
        stage,
        row: None,
        source: e,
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

/// Count of rows flagged by residual screening.
pub(crate) fn n_residual(noise: &[Option<NoiseKind>]) -> usize {
    noise
        .iter()
        .filter(|k| **k == Some(NoiseKind::Residual))
        .count()
}

pub(crate) fn require_reference<'a>(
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

/// RMS over up to 72 inliers spread over the group of the largest azimuth
/// change, degrees, from `base`'s correction to any of `others`'. `None`
/// when an azimuth is undefined or there are no inliers.
pub(crate) fn azimuth_rms_change(
    base: &magfix_fit::joint::JointFit,
    others: &[&magfix_fit::joint::JointFit],
    samples: &[magfix_core::Sample],
    inliers: &[bool],
) -> Option<f64> {
    rms_over_spread_inliers(samples, inliers, |s| {
        let a0 = magfix_core::azimuth_deg(&s.g, &base.correct(&s.b))?;
        let mut d = 0.0f64;
        for f in others {
            let a = magfix_core::azimuth_deg(&s.g, &f.correct(&s.b))?;
            d = d.max(((a - a0 + 540.0).rem_euclid(360.0) - 180.0).abs());
        }
        Some(d * d)
    })
}

/// √(mean of `square(sample)`) over up to 72 inliers spread evenly over the
/// group (every `⌊n/72⌋`-th inlier, in order); `None` when there are no
/// inliers, `square` gives `None` for one of them, or the result is not
/// finite.
pub(crate) fn rms_over_spread_inliers(
    samples: &[magfix_core::Sample],
    inliers: &[bool],
    mut square: impl FnMut(&magfix_core::Sample) -> Option<f64>,
) -> Option<f64> {
    let idx: Vec<usize> = (0..samples.len()).filter(|&i| inliers[i]).collect();
    if idx.is_empty() {
        return None;
    }
    let step = (idx.len() / 72).max(1);
    let (mut acc, mut n) = (0.0, 0usize);
    for &i in idx.iter().step_by(step) {
        acc += square(&samples[i])?;
        n += 1;
    }
    let v = (acc / n as f64).sqrt();
    v.is_finite().then_some(v)
}
