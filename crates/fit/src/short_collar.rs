//! Single-station axial ("short-collar") correction.
//!
//! # Method
//!
//! At one station the cross-axial readings `Bx, By` are taken as right
//! (radial interference absent or already removed) and the axial reading is
//! replaced by the `Bz` that brings the field closest to the reference, in
//! the minimum-vector-distance form
//!
//! ```text
//! f(Bz) = (Bh(Bz) − Bh_ref)² + (Bv(Bz) − Bv_ref)²
//! ```
//!
//! with `ĝ = G/|G|`, `Bv = ĝ·B`, `Bh = |B − Bv ĝ|`, `B = (Bx, By, Bz)`.
//! Geometrically `f` is the squared distance from the point `B` to the
//! circle of all vectors with the reference vertical and horizontal
//! components (the circle about `ĝ`), and `B(Bz)` runs along a line parallel
//! to the tool axis.
//!
//! **Derivatives.** `∂Bv/∂Bz = ĝ_z = cos I`; from `Bh² = |B|² − Bv²`,
//! `∂Bh/∂Bz = (Bz − Bv ĝ_z)/Bh = ĥ_z` (ĥ the unit horizontal direction of
//! B, `ĥ_z = sin I cos A`). So
//!
//! ```text
//! f'/2  = (Bh − Bh_ref) ĥ_z + (Bv − Bv_ref) ĝ_z
//! f''/2 = ĝ_z² + ĥ_z² + (Bh − Bh_ref)(1 − ĝ_z² − ĥ_z²)/Bh
//! ```
//!
//! Setting `f' = 0` and squaring gives a quartic in Bz (a line-to-circle
//! distance); rather than a quartic root finder with root selection, the
//! minimum is found by a safeguarded 1-D Newton iteration (Gauss–Newton
//! curvature `ĝ_z² + ĥ_z²` where `f''` is not positive, backtracking on `f`)
//! started at the measured Bz, so it converges to the minimum nearest the
//! measurement — the physically meaningful one, the interference being a
//! perturbation of the field.
//!
//! # Conditioning and uncertainty
//!
//! The conditioning figure is `c = √(ĝ_z² + ĥ_z²) = √(1 − sin²I sin²A)`, the
//! derivative of the residual vector `(Bv − Bv_ref, Bh − Bh_ref)` with respect
//! to Bz (nT per nT) at the solution. It vanishes as the tool axis becomes
//! perpendicular to the field's vertical plane (horizontal, east–west): then
//! Bz no longer changes Bv or Bh to first order and any error is amplified
//! by `1/c`.
//!
//! Linearising at the solution with sensor noise `σ_s` on Bx, By (Bz is
//! replaced, so its noise does not enter) and reference uncertainty `σ_r` on
//! each of Bv_ref, Bh_ref: `δBz = −u·δe / c²` with `u = (ĝ_z, ĥ_z)`; the
//! sensor part is `(P ẑ)·(δBx, δBy, 0)` with `P = ĝĝᵀ + ĥĥᵀ`, whose variance
//! is `σ_s² (|Pẑ|² − (Pẑ)_z²) = σ_s² (c² − c⁴)`. Hence
//!
//! ```text
//! σ(Bz) = √( σ_s² (1 − c²) + σ_r² ) / c
//! ```
//!
//! # Operating guidance
//!
//! Innova's guidance for short-collar corrections: **forbidden** for
//! magnetic azimuths 70–110° and 250–290° (the azimuth is then left
//! uncorrected, with the reason), **caution** at 60–70°, 110–120°, 240–250°
//! and 290–300°. It is applied to the **stricter of the raw and the
//! corrected azimuth**: the raw azimuth is biased by the very error being
//! corrected (by up to `ΔBz sin I sin A / Bh`, several degrees near
//! east–west), and the corrected one is produced by the correction being
//! judged; the true azimuth lies near both, so a station is only as safe as
//! the worse of the two. A vertical tool (no azimuth) is `Ok`.
//!
//! ```
//! use magfix_core::{forward, Reference, TrueAttitude, Vector3, G_STANDARD};
//! use magfix_fit::short_collar::{short_collar, Guidance, ShortCollarOptions};
//!
//! let r = Reference::new(50_000.0, 72.0)?;
//! let mut s = forward(&TrueAttitude { inc_deg: 60.0, azi_deg: 30.0, gtf_deg: 30.0 }, &r, G_STANDARD);
//! let true_bz = s.b.z;
//! s.b.z += 800.0; // axial drill-string interference
//! let sc = short_collar(&s, &r, &ShortCollarOptions::default())?;
//! assert_eq!(sc.guidance, Guidance::Ok);
//! assert!((sc.bz_corrected - true_bz).abs() < 1e-6);
//! assert!((sc.delta_bz + 800.0).abs() < 1e-6);
//! assert!((sc.azi_deg.unwrap() - 30.0).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::FitError;
use magfix_core::{Reference, Sample, Vector3, attitude};

/// Options of [`short_collar`].
///
/// ```
/// use magfix_fit::short_collar::ShortCollarOptions;
/// let o = ShortCollarOptions { sigma_reference_nt: 0.0, ..ShortCollarOptions::default() };
/// assert_eq!(o.sigma_sensor_nt, 30.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortCollarOptions {
    /// Magnetometer noise per component, nT (1σ). Default 30.
    pub sigma_sensor_nt: f64,
    /// Uncertainty of each reference component (Bv, Bh), nT (1σ). Default
    /// 150 (a global model's field and dip, e.g. ISCWSA's 130 nT and 0.2°).
    /// Set 0 for an exactly known reference.
    pub sigma_reference_nt: f64,
    /// Newton iterations. Default 100.
    pub max_iterations: usize,
}

impl Default for ShortCollarOptions {
    fn default() -> Self {
        Self {
            sigma_sensor_nt: 30.0,
            sigma_reference_nt: 150.0,
            max_iterations: 100,
        }
    }
}

/// Operating guidance for a station (see the module docs).
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::short_collar::{short_collar, Guidance, ShortCollarOptions};
/// let r = Reference::new(50_000.0, 72.0)?;
/// // Azimuth 65°: in the 60–70° caution band, corrected but flagged.
/// let mut s = forward(&TrueAttitude { inc_deg: 60.0, azi_deg: 65.0, gtf_deg: 0.0 }, &r, 1.0);
/// s.b.z += 300.0;
/// let sc = short_collar(&s, &r, &ShortCollarOptions::default())?;
/// assert!(matches!(&sc.guidance, Guidance::Caution { reason } if reason.contains("east-west")));
/// assert!((sc.delta_bz + 300.0).abs() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Guidance {
    /// Outside the caution bands.
    Ok,
    /// In a caution band: the correction is applied but flagged.
    Caution {
        /// Which azimuth and band.
        reason: String,
    },
    /// In a forbidden band (or the minimisation failed): the correction is
    /// **not** applied.
    Forbidden {
        /// Which azimuth and band.
        reason: String,
    },
}

impl Guidance {
    fn severity(&self) -> u8 {
        match self {
            Guidance::Ok => 0,
            Guidance::Caution { .. } => 1,
            Guidance::Forbidden { .. } => 2,
        }
    }
}

/// The guidance band of a magnetic azimuth (degrees, any range).
///
/// ```
/// use magfix_fit::short_collar::{guidance_for_azimuth, Guidance};
/// assert_eq!(guidance_for_azimuth(30.0), Guidance::Ok);
/// assert!(matches!(guidance_for_azimuth(65.0), Guidance::Caution { .. }));
/// assert!(matches!(guidance_for_azimuth(-80.0), Guidance::Forbidden { .. }));
/// ```
pub fn guidance_for_azimuth(azi_deg: f64) -> Guidance {
    let a = magfix_core::wrap_deg(azi_deg);
    // Angular distance from the nearest of east (90) and west (270).
    let d = (a - 90.0).abs().min((a - 270.0).abs());
    if d <= 20.0 {
        Guidance::Forbidden {
            reason: format!(
                "magnetic azimuth {a:.1}° is within 20° of east-west (70-110°, 250-290°)"
            ),
        }
    } else if d <= 30.0 {
        Guidance::Caution {
            reason: format!(
                "magnetic azimuth {a:.1}° is 20-30° from east-west (60-70°, 110-120°, 240-250°, 290-300°)"
            ),
        }
    } else {
        Guidance::Ok
    }
}

/// Result of [`short_collar`] for one station.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::short_collar::{short_collar, Guidance, ShortCollarOptions};
/// let r = Reference::new(50_000.0, 72.0)?;
/// let mut s = forward(&TrueAttitude { inc_deg: 30.0, azi_deg: 10.0, gtf_deg: 45.0 }, &r, 1.0);
/// s.b.z -= 500.0;
/// let sc = short_collar(&s, &r, &ShortCollarOptions::default())?;
/// assert_eq!(sc.guidance, Guidance::Ok);
/// // Applied and candidate change agree when not forbidden; the reference is met
/// // (1e-6 nT: Newton converges to rounding on noise-free data).
/// assert_eq!(sc.delta_bz, sc.candidate_delta_bz);
/// assert!((sc.delta_bz - 500.0).abs() < 1e-6 && sc.residual_nt < 1e-6);
/// assert!(sc.conditioning > 0.9 && sc.conditioning <= 1.0);
/// assert!(sc.azi_deg.is_some_and(|a| (a - 10.0).abs() < 1e-6));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ShortCollar {
    /// Axial reading after the correction, nT (the measured one when
    /// forbidden).
    pub bz_corrected: f64,
    /// Applied change `bz_corrected − Bz_measured`, nT (0 when forbidden).
    pub delta_bz: f64,
    /// The change the minimisation found, applied or not, nT.
    pub candidate_delta_bz: f64,
    /// 1σ of the candidate Bz, nT (see the module docs).
    pub sigma: f64,
    /// `√(1 − sin²I sin²A)` at the candidate: ∂|residual|/∂Bz, in [0, 1].
    pub conditioning: f64,
    /// Remaining distance from the reference at the candidate, nT.
    pub residual_nt: f64,
    /// Operating guidance.
    pub guidance: Guidance,
    /// Azimuth from the raw readings, degrees (`None` near vertical).
    pub azi_raw_deg: Option<f64>,
    /// Azimuth after the applied correction, degrees.
    pub azi_deg: Option<f64>,
}

/// Bv, Bh, ĥ_z and the objective at `z`.
#[inline]
fn state(ghat: &Vector3<f64>, b: &Vector3<f64>, v: f64, h: f64) -> (f64, f64, f64, f64) {
    let bv = ghat.dot(b);
    let bh = (b.norm_squared() - bv * bv).max(0.0).sqrt();
    let hz = if bh > 0.0 {
        (b.z - bv * ghat.z) / bh
    } else {
        0.0
    };
    let f = (bh - h).powi(2) + (bv - v).powi(2);
    (bv, bh, hz, f)
}

/// Short-collar correction of one sample against a reference. See the
/// [module documentation](self).
///
/// Errors: a non-finite or zero gravity vector, a non-finite field, invalid
/// options.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, G_STANDARD};
/// use magfix_fit::short_collar::{short_collar, Guidance, ShortCollarOptions};
/// let r = Reference::new(50_000.0, 72.0)?;
/// let mut s = forward(&TrueAttitude { inc_deg: 88.0, azi_deg: 92.0, gtf_deg: 0.0 }, &r, 1.0);
/// s.b.z += 800.0;
/// let sc = short_collar(&s, &r, &ShortCollarOptions::default())?;
/// assert!(matches!(sc.guidance, Guidance::Forbidden { .. }));
/// assert_eq!(sc.delta_bz, 0.0);
/// assert!(sc.conditioning < 0.1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn short_collar(
    sample: &Sample,
    reference: &Reference,
    opts: &ShortCollarOptions,
) -> Result<ShortCollar, FitError> {
    let ok = |x: f64| x.is_finite() && x >= 0.0;
    if !(ok(opts.sigma_sensor_nt) && ok(opts.sigma_reference_nt)) || opts.max_iterations == 0 {
        return Err(FitError::InvalidInput(format!(
            "invalid short-collar options {opts:?}"
        )));
    }
    Reference::new(reference.total_nt(), reference.dip_deg())?;
    let att = attitude(&sample.g, &sample.b)?;
    let ghat = sample.g / sample.g.norm();
    let (v, h) = (reference.bv_nt(), reference.bh_nt());
    let scale = reference.total_nt();

    let mut b = sample.b;
    let (mut bv, mut bh, mut hz, mut f) = state(&ghat, &b, v, h);
    let mut converged = false;
    for _ in 0..opts.max_iterations {
        let grad = (bh - h) * hz + (bv - v) * ghat.z;
        let gn = ghat.z * ghat.z + hz * hz;
        let newton = if bh > 0.0 {
            gn + (bh - h) * (1.0 - gn) / bh
        } else {
            gn
        };
        let curv = if newton > 0.0 { newton } else { gn }.max(1e-12);
        let mut step = -grad / curv;
        if step.abs() <= 1e-10 * scale {
            converged = true;
            break;
        }
        // Backtracking: accept the first halving that does not increase f.
        let mut accepted = false;
        for _ in 0..60 {
            let mut bt = b;
            bt.z += step;
            if bt.z == b.z {
                // The step no longer moves Bz: no representable point along
                // the descent direction lowers f.
                break;
            }
            let s = state(&ghat, &bt, v, h);
            if s.3 <= f {
                b = bt;
                (bv, bh, hz, f) = s;
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            // No decrease along the descent direction at working precision:
            // a minimum.
            converged = true;
            break;
        }
    }
    if !b.z.is_finite() {
        return Err(FitError::NonFinite {
            what: "short-collar Bz".into(),
        });
    }

    let c = (ghat.z * ghat.z + hz * hz).sqrt().min(1.0);
    let sigma = (opts.sigma_sensor_nt.powi(2) * (1.0 - c * c) + opts.sigma_reference_nt.powi(2))
        .sqrt()
        / c.max(1e-12);
    let candidate_delta_bz = b.z - sample.b.z;
    let azi_candidate = attitude(&sample.g, &b).ok().and_then(|a| a.azi_deg);

    let mut guidance = Guidance::Ok;
    for (label, az) in [("raw", att.azi_deg), ("corrected", azi_candidate)] {
        if let Some(az) = az {
            let g = match guidance_for_azimuth(az) {
                Guidance::Ok => Guidance::Ok,
                Guidance::Caution { reason } => Guidance::Caution {
                    reason: format!("{label} {reason}"),
                },
                Guidance::Forbidden { reason } => Guidance::Forbidden {
                    reason: format!("{label} {reason}: azimuth left uncorrected"),
                },
            };
            if g.severity() > guidance.severity() {
                guidance = g;
            }
        }
    }
    if !converged && guidance.severity() < 2 {
        guidance = Guidance::Forbidden {
            reason: format!(
                "minimisation did not converge in {} iterations: azimuth left uncorrected",
                opts.max_iterations
            ),
        };
    }

    let apply = guidance.severity() < 2;
    let (bz_corrected, delta_bz, azi_deg) = if apply {
        (b.z, candidate_delta_bz, azi_candidate)
    } else {
        (sample.b.z, 0.0, att.azi_deg)
    };
    Ok(ShortCollar {
        bz_corrected,
        delta_bz,
        candidate_delta_bz,
        sigma,
        conditioning: c,
        residual_nt: f.sqrt(),
        guidance,
        azi_raw_deg: att.azi_deg,
        azi_deg,
    })
}

/// [`short_collar`] on every sample, in order.
///
/// ```
/// use magfix_fit::short_collar::{short_collar_all, ShortCollarOptions};
/// let r = magfix_core::Reference::new(50_000.0, 72.0)?;
/// assert!(short_collar_all(&[], &r, &ShortCollarOptions::default())?.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn short_collar_all(
    samples: &[Sample],
    reference: &Reference,
    opts: &ShortCollarOptions,
) -> Result<Vec<ShortCollar>, FitError> {
    samples
        .iter()
        .map(|s| short_collar(s, reference, opts))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use magfix_core::{TrueAttitude, forward};

    #[test]
    fn bands() {
        for (a, sev) in [
            (0.0, 0),
            (59.9, 0),
            (60.0, 1),
            (69.9, 1),
            (70.0, 2),
            (110.0, 2),
            (110.1, 1),
            (120.1, 0),
            (240.0, 1),
            (250.0, 2),
            (290.0, 2),
            (295.0, 1),
            (300.1, 0),
        ] {
            assert_eq!(guidance_for_azimuth(a).severity(), sev, "{a}");
        }
    }

    #[test]
    fn exact_recovery_and_conditioning_formula() {
        let r = Reference::new(50_000.0, 72.0).unwrap();
        for (inc, azi) in [
            (5.0, 0.0),
            (60.0, 30.0),
            (90.0, 180.0),
            (45.0, 315.0),
            (30.0, 200.0),
        ] {
            let mut s = forward(
                &TrueAttitude {
                    inc_deg: inc,
                    azi_deg: azi,
                    gtf_deg: 123.0,
                },
                &r,
                1.0,
            );
            let t = s.b.z;
            s.b.z -= 1500.0;
            let sc = short_collar(&s, &r, &ShortCollarOptions::default()).unwrap();
            // Noise-free: exact up to the Newton tolerance (1e-10 F = 5e-6 nT)
            // amplified by 1/c² ≤ 4.
            assert!((sc.bz_corrected - t).abs() < 1e-4, "{inc} {azi}");
            let (si, sa) = (inc.to_radians().sin(), azi.to_radians().sin());
            let c = (1.0 - si * si * sa * sa).sqrt();
            assert!((sc.conditioning - c).abs() < 1e-9);
            assert!(sc.residual_nt < 1e-6);
        }
    }

    #[test]
    fn non_finite_is_error() {
        let r = Reference::new(50_000.0, 72.0).unwrap();
        let s = Sample::new(Vector3::new(0.0, 0.0, f64::NAN), Vector3::x());
        assert!(short_collar(&s, &r, &ShortCollarOptions::default()).is_err());
        let s = Sample::new(Vector3::z(), Vector3::new(1.0, 2.0, 3.0));
        let o = ShortCollarOptions {
            sigma_sensor_nt: -1.0,
            ..ShortCollarOptions::default()
        };
        assert!(short_collar(&s, &r, &o).is_err());
    }
}
