//! What a rotation test's robust joint fit yields besides the correction,
//! shared by the default method and shared interference: DBSCAN noise the
//! fit explains re-admitted, the corrected azimuth's 1σ (the fitted
//! parameters', the held scale's prior, near the singular curve) and the
//! variance curve V(ΔBz).

use super::common::{azimuth_rms_change, rms_over_spread_inliers};
use crate::NoiseKind;
use magfix_core::Vector3;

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

/// 1σ of the corrected azimuth due to the joint fit's parameter uncertainty,
/// degrees: `σ_A² = gᵀ Σ g` with `g = ∂A/∂p` by central differences at up to
/// 72 inlier samples spread over the group, `Σ` from the fit's σ and
/// correlation less the held scale prior's share
/// ([`magfix_fit::joint::JointFit::held_scale_share`]: where the scale is
/// held its share of the azimuth σ is [`held_scale_azimuth_sigma_wide`]'s,
/// beyond linear); the RMS over those samples is reported.
pub(crate) fn joint_azimuth_sigma(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    inliers: &[bool],
) -> Option<f64> {
    let cov = FittedCovariance::new(fit)?;
    rms_over_spread_inliers(samples, inliers, |s| Some(cov.quad(&cov.gradient(s)?)))
}

/// At most this many samples, evenly strided, give the mean azimuth
/// gradient of [`joint_mean_azimuth_sigma`] (a rotation test's samples come
/// station by station round the toolface, so a stride keeps them spread).
const MEAN_GRADIENT_SAMPLES: usize = 720;

/// 1σ of the *mean* corrected azimuth over `used` due to the joint fit's
/// parameter uncertainty, degrees: `√(ḡᵀ Σ ḡ)` with `ḡ` the mean of the
/// samples' gradients `∂A/∂p` and `Σ` as in [`joint_azimuth_sigma`].
///
/// An error of the parameters moves each sample's azimuth by `gᵀ δp`, which
/// changes with toolface (a radial bias swings the azimuth one way at one
/// toolface and the other way half a turn later); the group's mean azimuth
/// moves by `ḡᵀ δp`. [`joint_azimuth_sigma`], the RMS over the samples of
/// `√(gᵀ Σ g)`, is the σ of one sample's share and is at least this one
/// (`ḡᵀΣḡ ≤ mean(gᵀΣg)`, Jensen): on the shared-iron bench about 0.66 of
/// it. `None` when no sample has an azimuth.
pub(crate) fn joint_mean_azimuth_sigma(
    fit: &magfix_fit::joint::JointFit,
    used: &[&magfix_core::Sample],
) -> Option<f64> {
    let cov = FittedCovariance::new(fit)?;
    let step = used.len().div_ceil(MEAN_GRADIENT_SAMPLES).max(1);
    let (mut mean, mut n) = ([0.0; 6], 0usize);
    for s in used.iter().step_by(step) {
        let g = cov.gradient(s)?;
        mean.iter_mut().zip(g).for_each(|(m, g)| *m += g);
        n += 1;
    }
    if n == 0 {
        return None;
    }
    mean.iter_mut().for_each(|m| *m /= n as f64);
    let v = cov.quad(&mean).sqrt();
    v.is_finite().then_some(v)
}

/// The joint fit's parameters ([`magfix_fit::joint::PARAM_NAMES`] order),
/// their σ and the covariance less the held scale prior's share, for the
/// azimuth's linearised σ.
struct FittedCovariance<'a> {
    fit: &'a magfix_fit::joint::JointFit,
    p0: [f64; 6],
    sig: [f64; 6],
}

impl<'a> FittedCovariance<'a> {
    fn new(fit: &'a magfix_fit::joint::JointFit) -> Option<Self> {
        let sig = fit.sigmas();
        if !sig.iter().all(|v| v.is_finite()) {
            return None;
        }
        let c = fit.correction_xy;
        let b = fit.hard_iron;
        let p0 = [b.x, b.y, b.z, c[(0, 0)], c[(0, 1)], c[(1, 1)]];
        Some(Self { fit, p0, sig })
    }

    /// `∂A/∂p` at one sample, degrees per unit of each parameter, by
    /// central differences; `None` where the azimuth is undefined.
    fn gradient(&self, s: &magfix_core::Sample) -> Option<[f64; 6]> {
        let corrected = |p: &[f64; 6], m: &Vector3<f64>| {
            Vector3::new(
                p[3] * m.x + p[4] * m.y - p[0],
                p[4] * m.x + p[5] * m.y - p[1],
                m.z - p[2],
            )
        };
        let mut g = [0.0; 6];
        for k in 0..6 {
            // The step is the fit's own σ (the azimuth is not linear over
            // a held scale prior's share).
            let own = (self.sig[k] * self.sig[k] - self.fit.held_scale_share[k].powi(2))
                .max(0.0)
                .sqrt();
            let h = own.max(1e-9);
            let (mut pp, mut pm) = (self.p0, self.p0);
            pp[k] += h;
            pm[k] -= h;
            let ap = magfix_core::azimuth_deg(&s.g, &corrected(&pp, &s.b))?;
            let am = magfix_core::azimuth_deg(&s.g, &corrected(&pm, &s.b))?;
            let d = (ap - am + 540.0).rem_euclid(360.0) - 180.0;
            g[k] = d / (2.0 * h);
        }
        Some(g)
    }

    /// `gᵀ Σ g` with the held scale prior's share taken out, deg².
    fn quad(&self, g: &[f64; 6]) -> f64 {
        let mut var = 0.0;
        for j in 0..6 {
            for k in 0..6 {
                var += g[j] * g[k] * self.fit.correlation[(j, k)] * self.sig[j] * self.sig[k];
            }
        }
        let gs: f64 = (0..6).map(|k| g[k] * self.fit.held_scale_share[k]).sum();
        (var - gs * gs).max(0.0)
    }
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
    // Only the refits' corrections are used: no prior share to compute.
    let opts = JointOptions {
        scale_mode: ScaleMode::Fixed,
        scale_sigma: 0.0,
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

/// [`held_scale_azimuth_sigma`] allowing for the azimuth's growth beyond
/// linear in the scale: the largest of the azimuth changes at ±k·`sigma`
/// divided by k, for k = 1, 2, 3 (k = 2 and 3 only where their refits
/// succeed). A scale error within 3σ of the prior then moves the azimuth by
/// at most 3 of these σ (the change growing with the scale error). Measured
/// on the singular curve at I = 85° (near horizontal east–west): the change
/// at 5 % was ~4× the change at 3 %, and the linear σ left errors at 4.9σ.
pub(super) fn held_scale_azimuth_sigma_wide(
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
pub(super) fn held_scale_spread(
    fit: &magfix_fit::joint::JointFit,
    samples: &[magfix_core::Sample],
    inliers: &[bool],
    reference: &magfix_core::Reference,
    sigma: f64,
) -> Option<f64> {
    use magfix_fit::joint::{JointOptions, ScaleMode, fit_joint};
    // Only the held fit's correction is used: no prior share to compute.
    let fixed = JointOptions {
        scale_mode: ScaleMode::Fixed,
        scale_sigma: 0.0,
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
    // The fit's own σ of ΔBz (without a held scale prior's share).
    let own_z = fit.sigma_hard_iron_nt.z.powi(2) - fit.held_scale_share[2].powi(2);
    let half = (20.0 * own_z.max(0.0).sqrt()).clamp(25.0, 2000.0);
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
    use crate::simulate::{RotationSpec, simulate_rotation};
    use crate::{CorrectOptions, screen::screen};
    use magfix_core::{SurveyRecord, Vector3};

    fn records(spec: &RotationSpec, seed: u64) -> Vec<SurveyRecord> {
        crate::doc_setup::records(&simulate_rotation(spec, seed).unwrap())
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
}
