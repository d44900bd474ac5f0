//! Issue 15 §3: what one rotation test cannot tell apart — a tool-frame
//! x–y scale (isotropic soft iron) and a field fixed in the earth frame
//! (a casing next to the sensor) — and its share of the azimuth σ.
//!
//! At one attitude the corrected field is three numbers (its high-side,
//! lateral and axial parts over the toolface sweep), and the joint fit has
//! three unknowns for them: the azimuth, the isotropic x–y scale and ΔBz. A
//! field `d` fixed in the earth frame turns with the Earth's field under
//! toolface rotation, so it moves neither the Bx–By centre nor the ellipse's
//! shape: the scale and ΔBz absorb it and the total field and dip match the
//! reference again (QC after passes), with the azimuth off by up to
//! `|d| / Bh`. An isotropic soft iron of the same size gives exactly the
//! same data. So the free-scale fit's answer holds only if the scale it
//! found is the tool's; the other reading of the same data is the paper's
//! scale (the ellipse's area-preserving circle, scale 1) with an external
//! field making up the rest. This module measures that alternative:
//!
//! - `ΔA`: the RMS azimuth change from the free-scale fit to the fit with
//!   the scale held at the ellipse's value (the other five parameters
//!   refitted);
//! - `m`: how much field that held-scale fit leaves unexplained, the mean
//!   `|B| − F` and `F·(dip − D)` over the inliers combined — the part of an
//!   external field the reference can see. Its third component, along
//!   magnetic east, changes neither |B| nor the dip to first order and moves
//!   the azimuth by `d_E / Bh`; the data say nothing of it, so it is taken
//!   as large as the seen part per component (`m / √2`, an isotropic
//!   disturbance).
//!
//! The share is `√(ΔA² + (m / (√2 Bh))²)`, degrees. It is zero when the
//! fitted scale is the ellipse's (no isotropic discrepancy to explain), and
//! grows with the discrepancy whichever its cause: the data cannot say which.

use crate::methods::common::azimuth_rms_change;
use magfix_core::{Reference, Sample};
use magfix_fit::ellipse::{RadialCorrection, RadialTarget};
use magfix_fit::joint::{JointFit, JointInit, JointOptions, ScaleMode, fit_joint_from};
use nalgebra::Matrix2;

/// How many times `m / √2 / Bh` (the unseen east component taken as large
/// as the seen part per component) the azimuth's 1σ is for a group whose
/// field is known to be external — one the shared fit leaves out, or
/// flags, as disturbed from outside ([`crate::shared`]) — so that 3σ
/// covers the error in 99 % of randomly oriented fields.
///
/// With the tool's interference known (from the other groups), what is
/// left at one attitude is the external field `c` itself. The reference
/// sees two of its components — along the field (`|B| − F`) and across it
/// in the vertical plane of the field (`F·(dip − D)`), `m = |c_ND|` — and
/// not the third, `c_E` along magnetic east, which is exactly what turns
/// the horizontal field: the azimuth error is `−c_E / Bh`. For a field of
/// random direction (isotropic: any magnitude distribution, since the
/// ratio below depends on the direction alone), `c_E / (m / √2)` is a
/// standard normal over the root of an independent `χ²₂ / 2`: Student's t
/// with 2 degrees of freedom, not a normal — the unseen component's scale
/// is estimated from two seen ones. Its two-sided quantile has a closed
/// form, `P(|t₂| ≤ q) = q / √(2 + q²)`, so `P(|t₂| ≤ q) = 0.99` at
/// `q = 0.99 √(2 / (1 − 0.99²)) = 9.925`, and the 1σ whose 3σ is that
/// quantile is `q / 3 = 3.308` times `m / √2 / Bh`. With the factor 1
/// (the normal reading), 3σ covers `3 / √11` = 90.45 % of random
/// directions: about one casing in ten is outside its 3σ.
///
/// The share is then wide by design: one attitude cannot see `c_E`, and
/// its scale is only known from two seen components (a field along
/// magnetic east is not seen at all).
///
/// ```text
/// P(|t₂| ≤ 3 · 3.308) = 9.925 / √(2 + 9.925²) = 0.9900
/// ```
pub(crate) const UNSEEN_T2_FACTOR: f64 = 3.308;

/// The 1σ share, degrees, of the unseen east component of an external
/// field of which `misfit_nt` is seen against the reference:
/// [`UNSEEN_T2_FACTOR`] `· (misfit / √2) / Bh`.
pub(crate) fn external_unseen_deg(misfit_nt: f64, reference: &Reference) -> f64 {
    (UNSEEN_T2_FACTOR * misfit_nt / std::f64::consts::SQRT_2 / reference.bh_nt()).to_degrees()
}

/// The alternative reading of a free-scale joint fit (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ExternalShare {
    /// The fitted x–y scale relative to the ellipse's (a fraction).
    pub scale_departure: f64,
    /// RMS azimuth change to the held-scale fit, degrees.
    pub held_change_deg: f64,
    /// Field the held-scale fit leaves unexplained, nT.
    pub misfit_nt: f64,
    /// The east component's share `(m / √2) / Bh`, degrees.
    pub unseen_deg: f64,
    /// The departure in units of its σ from the free fit (the isotropic
    /// part of `C`'s σ and correlation).
    pub departure_z: f64,
}

impl ExternalShare {
    /// The whole share, degrees: `ΔA ⊕ unseen`.
    pub(crate) fn sigma_deg(&self) -> f64 {
        self.held_change_deg.hypot(self.unseen_deg)
    }
}

/// The held-scale alternative of `fit` (a free-scale fit started from an
/// ellipse, [`JointFit::ellipse`]) on the same inliers. `None` when the
/// fit has no ellipse, the held fit fails, or an azimuth is undefined.
pub(crate) fn external_share(
    fit: &JointFit,
    samples: &[Sample],
    inliers: &[bool],
    reference: &Reference,
) -> Option<ExternalShare> {
    let ellipse = fit.ellipse.as_ref()?;
    let radial = RadialCorrection::from_ellipse(ellipse, RadialTarget::GeometricMean).ok()?;
    let start = JointInit::from_radial(&radial);
    // Start from the free fit's solution with its isotropic part moved to
    // the ellipse's (the value a held fit keeps): a short solve.
    let iso = |c: &Matrix2<f64>| 0.5 * (c[(0, 0)] + c[(1, 1)]);
    let shift = iso(&start.correction_xy) - iso(&fit.correction_xy);
    let init = JointInit {
        correction_xy: fit.correction_xy + Matrix2::identity() * shift,
        hard_iron: fit.hard_iron,
    };
    // Only the held fit's correction is used: no prior share to compute.
    let opts = JointOptions {
        scale_mode: ScaleMode::Fixed,
        scale_sigma: 0.0,
        ..JointOptions::default()
    };
    let held = fit_joint_from(samples, Some(inliers), reference, &init, &opts).ok()?;
    let held_change_deg = azimuth_rms_change(fit, &[&held], samples, inliers)?;
    let misfit_nt = mean_misfit_nt(&held, samples, inliers, reference)?;
    let unseen_deg = (misfit_nt / std::f64::consts::SQRT_2 / reference.bh_nt()).to_degrees();
    let scale = |c: &Matrix2<f64>| c.determinant().abs().sqrt();
    let scale_departure = scale(&held.correction_xy) / scale(&fit.correction_xy) - 1.0;
    let (s0, s2, rho) = (
        fit.sigma_correction_xy[0],
        fit.sigma_correction_xy[2],
        fit.correlation[(3, 5)],
    );
    let sigma_iso = 0.5 * (s0 * s0 + s2 * s2 + 2.0 * rho * s0 * s2).max(0.0).sqrt();
    let departure_z = if sigma_iso > 0.0 {
        shift.abs() / sigma_iso
    } else {
        f64::INFINITY
    };
    let s = ExternalShare {
        scale_departure,
        held_change_deg,
        misfit_nt,
        unseen_deg,
        departure_z,
    };
    (s.sigma_deg().is_finite() && scale_departure.is_finite()).then_some(s)
}

/// `√(mean(|B| − F)² + (F·mean(dip − D))²)` over the inliers after `fit`'s
/// correction, nT (means, so the sensor noise averages out: σ/√n).
pub(crate) fn mean_misfit_nt(
    fit: &JointFit,
    samples: &[Sample],
    inliers: &[bool],
    reference: &Reference,
) -> Option<f64> {
    let (f, dip) = (reference.total_nt(), reference.dip_deg().to_radians());
    let (mut sb, mut sd, mut n) = (0.0, 0.0, 0usize);
    for (s, _) in samples.iter().zip(inliers).filter(|(_, k)| **k) {
        let b = fit.correct(&s.b);
        let (gn, bt) = (s.g.norm(), b.norm());
        if !(gn > 0.0 && bt > 0.0) {
            continue;
        }
        let bv = s.g.dot(&b) / gn;
        sb += bt - f;
        sd += (bv / bt).clamp(-1.0, 1.0).asin() - dip;
        n += 1;
    }
    if n == 0 {
        return None;
    }
    let m = (sb / n as f64).hypot(f * sd / n as f64);
    m.is_finite().then_some(m)
}

#[cfg(test)]
mod tests {
    use super::UNSEEN_T2_FACTOR;

    /// Student's t with 2 degrees of freedom: `P(|t| ≤ q) = q / √(2 + q²)`
    /// (its CDF is `1/2 + t / (2 √(2 + t²))`).
    fn t2_two_sided(q: f64) -> f64 {
        q / (2.0 + q * q).sqrt()
    }

    #[test]
    fn the_factor_makes_three_sigma_the_t2_99_percent_quantile() {
        let q = 0.99 * (2.0 / (1.0 - 0.99f64 * 0.99)).sqrt();
        assert!((q / 3.0 - UNSEEN_T2_FACTOR).abs() < 5e-4, "{}", q / 3.0);
        assert!((t2_two_sided(3.0 * UNSEEN_T2_FACTOR) - 0.99).abs() < 2e-5);
        // The normal reading (factor 1): 3 / √11 = 90.45 %.
        assert!((t2_two_sided(3.0) - 0.9045).abs() < 1e-4);
    }

    /// The same by sampling: a field of uniformly random direction (here
    /// on a deterministic Fibonacci sphere), the error `c_E` against the
    /// seen part `|c_ND| / √2`: 99 % within 3 factor-widths, 90.5 % within
    /// 3 without the factor.
    #[test]
    fn random_directions_are_covered_in_99_percent() {
        let n = 20_000;
        let (mut with, mut without) = (0usize, 0usize);
        for k in 0..n {
            // Uniform in the component along east: z of a Fibonacci point.
            let e = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let seen = (1.0 - e * e).sqrt() / std::f64::consts::SQRT_2;
            with += usize::from(e.abs() <= 3.0 * UNSEEN_T2_FACTOR * seen);
            without += usize::from(e.abs() <= 3.0 * seen);
        }
        let (a, b) = (with as f64 / n as f64, without as f64 / n as f64);
        assert!((a - 0.99).abs() < 5e-4, "{a}");
        assert!((b - 0.9045).abs() < 5e-4, "{b}");
    }
}
