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
//! With [`ShortCollarOptions::reference_prior`] the reference error is that
//! of its total field and dip, `δBv = sin D δF + F cos D δD`,
//! `δBh = cos D δF − F sin D δD` (correlated), in place of `σ_r`; the
//! cross-axial biases, which a short-collar correction cannot estimate,
//! enter like sensor noise on Bx, By through their prior
//! ([`ShortCollarOptions::sigma_bias_xy_nt`], OWSG's 70 nT). `σ(Bz)` is
//! computed from the same derivatives as the azimuth's below.
//!
//! # Azimuth σ
//!
//! The corrected azimuth `A(G, Bx, By, Bz*(G, Bx, By, Bv_ref, Bh_ref))`
//! depends on the measured Bx, By (noise and held biases), G (accelerometer
//! noise, [`ShortCollarOptions::sigma_gravity`]) and the reference, the
//! measured Bz not at all (it is replaced). Its linearised variance is
//! `Σ_p (dA/dp)² σ_p²` with `dA/dp = ∂A/∂p + ∂A/∂Bz · dBz*/dp` and, from
//! the stationarity `f'(Bz*; p) = 0`, `dBz*/dp = −(∂f'/∂p)/(∂f'/∂Bz)`
//! (the consider-parameter propagation of MSA's per-station σ, for one
//! solved term). The derivatives are central differences. The σ is
//! `None` where the correction is forbidden: the azimuth is then the raw
//! one, and its error the axial interference left in it.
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
use crate::owsg::{MBXY_NT, ReferencePrior};
use magfix_core::{Reference, Sample, Vector3, attitude};

/// Options of [`short_collar`].
///
/// ```
/// use magfix_fit::short_collar::ShortCollarOptions;
/// let o = ShortCollarOptions { sigma_reference_nt: 0.0, ..ShortCollarOptions::default() };
/// assert_eq!(o.sigma_sensor_nt, 30.0);
/// assert_eq!(o.sigma_bias_xy_nt, magfix_fit::owsg::MBXY_NT);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortCollarOptions {
    /// Magnetometer noise per component, nT (1σ). Default 30.
    pub sigma_sensor_nt: f64,
    /// Uncertainty of each reference component (Bv, Bh), nT (1σ), taken as
    /// independent. Default 150 (a global model's field and dip, e.g.
    /// ISCWSA's 130 nT and 0.2°). Set 0 for an exactly known reference.
    /// Not used when [`ShortCollarOptions::reference_prior`] is given.
    pub sigma_reference_nt: f64,
    /// The reference's uncertainty as 1σ of its total field and dip (the
    /// prior MSA uses for its reference correction); the errors of Bv and
    /// Bh it implies are correlated. `None` (default): the independent
    /// [`ShortCollarOptions::sigma_reference_nt`].
    pub reference_prior: Option<ReferencePrior>,
    /// 1σ of the cross-axial biases bx, by, nT: a short-collar correction
    /// takes Bx, By as right and cannot estimate them, so they are held at
    /// zero and enter every σ through this prior. Default OWSG's
    /// [`MBXY_NT`] (70 nT); 0 when they were removed beforehand.
    pub sigma_bias_xy_nt: f64,
    /// Accelerometer noise per component, in the unit of the samples' G
    /// (1σ). Default 0.
    pub sigma_gravity: f64,
    /// Newton iterations. Default 100.
    pub max_iterations: usize,
}

impl Default for ShortCollarOptions {
    fn default() -> Self {
        Self {
            sigma_sensor_nt: 30.0,
            sigma_reference_nt: 150.0,
            reference_prior: None,
            sigma_bias_xy_nt: MBXY_NT,
            sigma_gravity: 0.0,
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
/// // The azimuth's 1σ: the reference, the held x–y biases and the noise.
/// assert!(sc.azi_sigma_deg.is_some_and(|s| s > 0.01 && s < 1.0));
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
    /// 1σ of the corrected azimuth, degrees: the solution's uncertainty
    /// (the reference's, and the cross-axial biases held at zero through
    /// their prior) and the station's sensor noise, propagated through the
    /// solved Bz (see the [module docs](self#azimuth-σ)). `None` where the
    /// azimuth is undefined or the correction forbidden (the azimuth is
    /// then the raw one, off by the axial interference left in it).
    pub azi_sigma_deg: Option<f64>,
    /// `√(1 − sin²I sin²A)` at the candidate: ∂|residual|/∂Bz, in [0, 1].
    pub conditioning: f64,
    /// Remaining distance from the reference at the candidate, nT.
    pub residual_nt: f64,
    /// 1σ of that distance's signed value (the residual across the line
    /// Bz moves the reading along) under the same errors as
    /// [`ShortCollar::azi_sigma_deg`], nT: the residual a group's stations
    /// should show if the stated errors are all there is.
    pub residual_sigma_nt: f64,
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
/// // The raw azimuth is kept: no σ is stated for it.
/// assert!(sc.azi_sigma_deg.is_none());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn short_collar(
    sample: &Sample,
    reference: &Reference,
    opts: &ShortCollarOptions,
) -> Result<ShortCollar, FitError> {
    let ok = |x: f64| x.is_finite() && x >= 0.0;
    if !(ok(opts.sigma_sensor_nt)
        && ok(opts.sigma_reference_nt)
        && ok(opts.sigma_bias_xy_nt)
        && ok(opts.sigma_gravity)
        && opts.reference_prior.is_none_or(|p| p.is_valid()))
        || opts.max_iterations == 0
    {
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
    let sens = sensitivities(&sample.g, &b, reference);
    let sigma = sens.bz.variance(reference, opts).sqrt();
    let residual_sigma_nt = sens.residual.variance(reference, opts).sqrt();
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
    let azi_sigma_deg = sens
        .azi
        .filter(|_| apply && azi_deg.is_some())
        .map(|a| a.variance(reference, opts).sqrt());
    Ok(ShortCollar {
        bz_corrected,
        delta_bz,
        candidate_delta_bz,
        sigma,
        azi_sigma_deg,
        conditioning: c,
        residual_nt: f.sqrt(),
        residual_sigma_nt,
        guidance,
        azi_raw_deg: att.azi_deg,
        azi_deg,
    })
}

/// The derivatives of one output of the correction (the solved Bz, or the
/// corrected azimuth) with respect to the inputs that carry error: Bx, By
/// (sensor noise and the held biases), the three G components, and the
/// reference's Bv and Bh.
#[derive(Debug, Clone, Copy)]
struct Gradient {
    bxy: [f64; 2],
    g: [f64; 3],
    v: f64,
    h: f64,
}

impl Gradient {
    /// Variance of the output under the errors of `opts`.
    fn variance(&self, reference: &Reference, opts: &ShortCollarOptions) -> f64 {
        let s_xy2 = opts.sigma_sensor_nt.powi(2) + opts.sigma_bias_xy_nt.powi(2);
        let mut var = (self.bxy[0].powi(2) + self.bxy[1].powi(2)) * s_xy2
            + self.g.iter().map(|d| d * d).sum::<f64>() * opts.sigma_gravity.powi(2);
        var += match opts.reference_prior {
            // Bv = F sin D, Bh = F cos D: δBv = sin D δF + F cos D δD,
            // δBh = cos D δF − F sin D δD.
            Some(p) => {
                let (sd, cd) = reference.dip_deg().to_radians().sin_cos();
                let f = reference.total_nt();
                let a_f = self.v * sd + self.h * cd;
                let a_d = f * (self.v * cd - self.h * sd);
                (a_f * p.sigma_total_nt).powi(2) + (a_d * p.sigma_dip_deg.to_radians()).powi(2)
            }
            None => (self.v * self.v + self.h * self.h) * opts.sigma_reference_nt.powi(2),
        };
        var.max(0.0)
    }
}

/// Sensitivities of the solution `b` (Bz solved) of a sample with gravity `g`.
struct Sensitivities {
    bz: Gradient,
    /// The signed residual across the solution's direction of motion.
    residual: Gradient,
    /// `None` where the azimuth is undefined.
    azi: Option<Gradient>,
}

/// `f'/2`, the stationarity condition the solved Bz meets (module docs).
fn stationarity(g: &Vector3<f64>, b: &Vector3<f64>, v: f64, h: f64) -> f64 {
    let ghat = g / g.norm();
    let (bv, bh, hz, _) = state(&ghat, b, v, h);
    (bh - h) * hz + (bv - v) * ghat.z
}

/// The implicit-function derivatives of the solved Bz, `dBz/dp =
/// −(∂f'/∂p)/(∂f'/∂Bz)`, and of the corrected azimuth, `dA/dp = ∂A/∂p +
/// ∂A/∂Bz · dBz/dp`, by central differences (1 nT on the field, 10⁻⁶ |G| on
/// gravity; f' and A are smooth on those scales).
fn sensitivities(g: &Vector3<f64>, b: &Vector3<f64>, reference: &Reference) -> Sensitivities {
    let (v, h) = (reference.bv_nt(), reference.bh_nt());
    let hg = 1e-6 * g.norm();
    let fz = {
        let (mut bp, mut bm) = (*b, *b);
        bp.z += 1.0;
        bm.z -= 1.0;
        (stationarity(g, &bp, v, h) - stationarity(g, &bm, v, h)) / 2.0
    }
    .max(1e-24);
    let dz_b = |axis: usize| {
        let (mut bp, mut bm) = (*b, *b);
        bp[axis] += 1.0;
        bm[axis] -= 1.0;
        -(stationarity(g, &bp, v, h) - stationarity(g, &bm, v, h)) / (2.0 * fz)
    };
    let dz_g = |axis: usize| {
        let (mut gp, mut gm) = (*g, *g);
        gp[axis] += hg;
        gm[axis] -= hg;
        -(stationarity(&gp, b, v, h) - stationarity(&gm, b, v, h)) / (2.0 * hg * fz)
    };
    let dz_v = -(stationarity(g, b, v + 1.0, h) - stationarity(g, b, v - 1.0, h)) / (2.0 * fz);
    let dz_h = -(stationarity(g, b, v, h + 1.0) - stationarity(g, b, v, h - 1.0)) / (2.0 * fz);
    let bz = Gradient {
        bxy: [dz_b(0), dz_b(1)],
        g: [dz_g(0), dz_g(1), dz_g(2)],
        v: dz_v,
        h: dz_h,
    };
    let azi = || -> Option<Gradient> {
        let az = |g: &Vector3<f64>, b: &Vector3<f64>| magfix_core::azimuth_deg(g, b);
        let dazi = |a: f64, b: f64| (a - b + 540.0).rem_euclid(360.0) - 180.0;
        az(g, b)?;
        let da_b = |axis: usize| -> Option<f64> {
            let (mut bp, mut bm) = (*b, *b);
            bp[axis] += 1.0;
            bm[axis] -= 1.0;
            Some(dazi(az(g, &bp)?, az(g, &bm)?) / 2.0)
        };
        let da_g = |axis: usize| -> Option<f64> {
            let (mut gp, mut gm) = (*g, *g);
            gp[axis] += hg;
            gm[axis] -= hg;
            Some(dazi(az(&gp, b)?, az(&gm, b)?) / (2.0 * hg))
        };
        let a_z = da_b(2)?;
        Some(Gradient {
            bxy: [da_b(0)? + a_z * bz.bxy[0], da_b(1)? + a_z * bz.bxy[1]],
            g: [
                da_g(0)? + a_z * bz.g[0],
                da_g(1)? + a_z * bz.g[1],
                da_g(2)? + a_z * bz.g[2],
            ],
            v: a_z * bz.v,
            h: a_z * bz.h,
        })
    };
    // ρ = w·(Bv − v, Bh − h) with w ⊥ (ĝ_z, ĥ_z) fixed at the solution; ρ
    // does not move with Bz to first order, so its derivatives are taken at
    // the solved Bz.
    let ghat = g / g.norm();
    let (_, _, hz0, _) = state(&ghat, b, v, h);
    let cn = (ghat.z * ghat.z + hz0 * hz0).sqrt().max(1e-12);
    let w = (-hz0 / cn, ghat.z / cn);
    let rho = |g: &Vector3<f64>, b: &Vector3<f64>, v: f64, h: f64| {
        let gh = g / g.norm();
        let (bv, bh, _, _) = state(&gh, b, v, h);
        w.0 * (bv - v) + w.1 * (bh - h)
    };
    let d_b = |axis: usize| {
        let (mut bp, mut bm) = (*b, *b);
        bp[axis] += 1.0;
        bm[axis] -= 1.0;
        (rho(g, &bp, v, h) - rho(g, &bm, v, h)) / 2.0
    };
    let d_g = |axis: usize| {
        let (mut gp, mut gm) = (*g, *g);
        gp[axis] += hg;
        gm[axis] -= hg;
        (rho(&gp, b, v, h) - rho(&gm, b, v, h)) / (2.0 * hg)
    };
    let residual = Gradient {
        bxy: [d_b(0), d_b(1)],
        g: [d_g(0), d_g(1), d_g(2)],
        v: (rho(g, b, v + 1.0, h) - rho(g, b, v - 1.0, h)) / 2.0,
        h: (rho(g, b, v, h + 1.0) - rho(g, b, v, h - 1.0)) / 2.0,
    };
    Sensitivities {
        bz,
        residual,
        azi: azi(),
    }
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

    /// With independent reference components, no bias prior and no
    /// gravity noise, the propagated σ(Bz) is the closed form of the module
    /// docs, `√(σ_s²(1 − c²) + σ_r²)/c`, to the linearisation's accuracy
    /// (the residual term of f'', here ~1e-3, is what separates them).
    #[test]
    fn sigma_bz_matches_the_closed_form() {
        let r = Reference::new(50_000.0, 72.0).unwrap();
        let o = ShortCollarOptions {
            sigma_bias_xy_nt: 0.0,
            ..ShortCollarOptions::default()
        };
        for (inc, azi) in [(5.0, 10.0), (60.0, 30.0), (88.0, 50.0), (45.0, 300.0)] {
            let mut s = forward(
                &TrueAttitude {
                    inc_deg: inc,
                    azi_deg: azi,
                    gtf_deg: 77.0,
                },
                &r,
                1.0,
            );
            s.b.z += 900.0;
            s.b.x += 40.0;
            let sc = short_collar(&s, &r, &o).unwrap();
            let c = sc.conditioning;
            let closed = (30.0f64.powi(2) * (1.0 - c * c) + 150.0f64.powi(2)).sqrt() / c;
            assert!(
                (sc.sigma / closed - 1.0).abs() < 5e-3,
                "{inc} {azi}: {} against {closed}",
                sc.sigma
            );
        }
    }

    /// The azimuth σ against a finite-difference of the whole correction
    /// (re-solved with the reference moved by ±1σ of its total field):
    /// the propagated reference share matches the re-solved change.
    #[test]
    fn azimuth_sigma_reference_share_matches_a_resolve() {
        let r = Reference::new(48_000.0, 60.0).unwrap();
        let mut s = forward(
            &TrueAttitude {
                inc_deg: 70.0,
                azi_deg: 35.0,
                gtf_deg: 200.0,
            },
            &r,
            1.0,
        );
        s.b.z += 600.0;
        let prior = ReferencePrior {
            sigma_total_nt: 100.0,
            sigma_dip_deg: 1e-9,
        };
        let o = ShortCollarOptions {
            sigma_sensor_nt: 0.0,
            sigma_bias_xy_nt: 0.0,
            reference_prior: Some(prior),
            ..ShortCollarOptions::default()
        };
        let sc = short_collar(&s, &r, &o).unwrap();
        let at = |f: f64| {
            let rr = Reference::new(f, 60.0).unwrap();
            short_collar(&s, &rr, &o).unwrap().azi_deg.unwrap()
        };
        let resolved = (at(48_100.0) - at(47_900.0)).abs() / 2.0;
        let sa = sc.azi_sigma_deg.unwrap();
        assert!(resolved > 0.01, "{resolved}");
        assert!(
            (sa / resolved - 1.0).abs() < 1e-3,
            "{sa} against {resolved}"
        );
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
