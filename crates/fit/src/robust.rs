//! Residual-based rejection after the fit, iterated to convergence.
//!
//! DBSCAN screening (upstream) removes isolated spikes, but a *burst* of
//! consecutive bad samples is dense enough to form a cluster of its own and
//! survives. Such samples are found by their residuals to the fitted model:
//!
//! - **ellipse residual**: signed geometric distance of (Bx, By) to the
//!   fitted ellipse ([`EllipseFit::residual_nt`]) — catches x–y bursts;
//! - **field residual** (joint fit, against the reference): `|B| − F` and
//!   `dip − D` of the corrected sample — catches bursts in any axis,
//!   including Bz, which the ellipse cannot see.
//!
//! Each residual is centred on its median and scaled by a robust σ,
//! `1.4826 · MAD` (the MAD of a Gaussian is 0.6745 σ), computed over the
//! samples the fit used. A sample is rejected when
//! `|r_e − med| > k_e σ_e` or `√(z_F² + z_D²) > k_F` (the two field
//! residuals normalised by their own σ), then the model is refitted on the
//! rest, until the set of inliers no longer changes (or a bound is hit:
//! [`RobustTermination`]).
//!
//! # The threshold
//! For clean Gaussian noise the ellipse residual is `N(0, σ²)` (the radial
//! part of the x–y noise), so `P(|z| > k) = erfc(k/√2)`; the field pair is
//! two near-independent Gaussians (for isotropic noise `(δ|B|, F δD)` is a
//! rotation of `(δBv, δBh)`), so its normalised radius is χ with 2 degrees
//! of freedom: `P(χ₂ > k) = exp(−k²/2)`. With the default `k = 4` for both,
//! `6.3e-5 + 3.4e-4 ≤ 4.0e-4`: at most 0.04 % of clean samples (≈ 4 of
//! 10⁴) are flagged, inside the 0.5 % budget with an order of magnitude to
//! spare. The MAD from `n` samples has a relative standard error of about
//! `1.17/√n` (1.2 % at 10⁴), which moves the realised rate by
//! `exp(±k² · 0.012)` ≈ ±20 % — still far inside. The thresholds that would
//! spend the whole 0.5 % (split equally) are `k_e = 3.02`, `k_F = 3.46`
//! ([`RobustOptions::for_false_rate`], [`magfix_core::stats::chi_threshold`]); 4 is preferred
//! because bursts worth removing (≥ 100 nT on ~20 nT noise) are beyond 5σ
//! anyway, so a lower k only eats into the clean tail.
//!
//! ```
//! use magfix_core::{forward, Reference, TrueAttitude};
//! use magfix_fit::{ellipse::EllipseChecks, robust::{robust_ellipse, RobustOptions, RobustTermination}};
//! let r = Reference::new(50_000.0, 60.0)?;
//! let mut s: Vec<_> = (0..360)
//!     .map(|k| {
//!         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: k as f64 }, &r, 1.0);
//!         x.b.x += 15.0 * (k as f64 * 1.7).sin(); // deterministic "noise"
//!         x
//!     })
//!     .collect();
//! for x in &mut s[100..110] { x.b.y += 400.0; } // a burst
//! let rep = robust_ellipse(&s, None, &EllipseChecks::default(), &RobustOptions::default())?;
//! assert_eq!(rep.termination, RobustTermination::Converged);
//! assert!((100..110).all(|i| !rep.inliers[i]));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Negated comparisons (`!(x <= limit)`) are deliberate throughout: a NaN
// then fails the check instead of passing it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::FitError;
use crate::ellipse::{EllipseChecks, EllipseFit, check_mask, fit_ellipse_samples};
use crate::joint::{JointFit, JointOptions, RefitCache, complete_report_cached, fit_joint_refit};
use magfix_core::stats::MedianScratch;
use magfix_core::{Reference, Sample, Vector3};

use magfix_core::stats::chi_threshold;

/// Options of the robust loop.
///
/// ```
/// use magfix_fit::robust::RobustOptions;
/// let o = RobustOptions::default();
/// assert_eq!((o.k_ellipse, o.k_field, o.max_iterations), (4.0, 4.0, 10));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobustOptions {
    /// Threshold for the ellipse residual, in robust σ. Default 4 (module
    /// docs).
    pub k_ellipse: f64,
    /// Threshold for the normalised field-residual radius (χ, 2 dof), in
    /// robust σ. Default 4.
    pub k_field: f64,
    /// Refits at most. Default 10 (a burst is usually gone after 2–3).
    pub max_iterations: usize,
    /// Largest fraction of the usable samples that may be rejected; beyond
    /// it the loop stops ([`RobustTermination::TooManyRejected`]) and keeps
    /// the previous fit. Default 0.25: the MAD breaks down at 50 %, and a
    /// rotation test with a quarter of its samples bad should be looked at,
    /// not silently trimmed.
    pub max_rejected_fraction: f64,
}

impl Default for RobustOptions {
    fn default() -> Self {
        Self {
            k_ellipse: 4.0,
            k_field: 4.0,
            max_iterations: 10,
            max_rejected_fraction: 0.25,
        }
    }
}

impl RobustOptions {
    /// Thresholds so that at most `alpha` of clean Gaussian samples are
    /// flagged, split equally between the two tests (`alpha/2` each).
    ///
    /// ```
    /// use magfix_fit::robust::RobustOptions;
    /// let o = RobustOptions::for_false_rate(0.005);
    /// assert!((o.k_ellipse - 3.023).abs() < 1e-3 && (o.k_field - 3.462).abs() < 1e-3);
    /// ```
    pub fn for_false_rate(alpha: f64) -> Self {
        Self {
            k_ellipse: chi_threshold(0.5 * alpha, 1),
            k_field: chi_threshold(0.5 * alpha, 2),
            ..Self::default()
        }
    }
}

/// Why a sample was rejected.
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{ellipse::EllipseChecks, robust::{robust_ellipse, RobustOptions}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// # // 120 samples 3° apart with ±15 nT deterministic "noise", a 6-sample burst at 30..36.
/// # let mut s: Vec<_> = (0..120)
/// #     .map(|k| {
/// #         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 3.0 * k as f64 }, &r, 1.0);
/// #         x.b.x += 15.0 * (k as f64 * 1.7).sin();
/// #         x
/// #     })
/// #     .collect();
/// # for x in &mut s[30..36] { x.b.y += 400.0; }
/// use magfix_fit::robust::RejectReason;
/// s[80].b.z = f64::NAN;
/// let rep = robust_ellipse(&s, None, &EllipseChecks::default(), &RobustOptions::default())?;
/// let reason = |i: usize| rep.rejected.iter().find(|x| x.index == i).map(|x| x.reason);
/// assert_eq!(reason(80), Some(RejectReason::NonFinite));
/// // The burst is ~400 nT off the ellipse, many robust sigmas.
/// assert!(matches!(reason(32), Some(RejectReason::EllipseResidual { residual_nt, sigma_nt })
///     if residual_nt.abs() > 10.0 * sigma_nt));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub enum RejectReason {
    /// A sensor value is NaN or infinite (never used).
    NonFinite,
    /// Too far from the fitted ellipse.
    EllipseResidual {
        /// Signed distance to the ellipse, nT.
        residual_nt: f64,
        /// The robust σ it was compared with, nT.
        sigma_nt: f64,
    },
    /// Corrected |B| and dip too far from the reference.
    FieldResidual {
        /// `|B| − F`, nT.
        b_total_residual_nt: f64,
        /// `dip − D`, degrees.
        dip_residual_deg: f64,
        /// `√(z_F² + z_D²)` in robust σ.
        normalised: f64,
    },
    /// Excluded by the last refit's inlier set but within the limits of the
    /// final fit (only when the loop did not converge).
    Unsettled,
}

/// One rejected sample.
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{ellipse::EllipseChecks, robust::{robust_ellipse, RobustOptions}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// # // 120 samples 3° apart with ±15 nT deterministic "noise", a 6-sample burst at 30..36.
/// # let mut s: Vec<_> = (0..120)
/// #     .map(|k| {
/// #         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 3.0 * k as f64 }, &r, 1.0);
/// #         x.b.x += 15.0 * (k as f64 * 1.7).sin();
/// #         x
/// #     })
/// #     .collect();
/// # for x in &mut s[30..36] { x.b.y += 400.0; }
/// let rep = robust_ellipse(&s, None, &EllipseChecks::default(), &RobustOptions::default())?;
/// // Exactly the burst is rejected, in index order.
/// let idx: Vec<usize> = rep.rejected.iter().map(|x| x.index).collect();
/// assert_eq!(idx, (30..36).collect::<Vec<_>>());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rejected {
    /// Index into the input samples.
    pub index: usize,
    /// Why.
    pub reason: RejectReason,
}

/// How the robust loop ended.
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{ellipse::EllipseChecks, robust::{robust_ellipse, RobustOptions}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// # // 120 samples 3° apart with ±15 nT deterministic "noise", a 6-sample burst at 30..36.
/// # let mut s: Vec<_> = (0..120)
/// #     .map(|k| {
/// #         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 3.0 * k as f64 }, &r, 1.0);
/// #         x.b.x += 15.0 * (k as f64 * 1.7).sin();
/// #         x
/// #     })
/// #     .collect();
/// # for x in &mut s[30..36] { x.b.y += 400.0; }
/// use magfix_fit::robust::RobustTermination;
/// let rep = robust_ellipse(&s, None, &EllipseChecks::default(), &RobustOptions::default())?;
/// assert_eq!(rep.termination, RobustTermination::Converged);
/// // Allowing at most 1% rejections: the 6 burst samples (5%) are too many,
/// // and the first fit is kept.
/// let opts = RobustOptions { max_rejected_fraction: 0.01, ..RobustOptions::default() };
/// let strict = robust_ellipse(&s, None, &EllipseChecks::default(), &opts)?;
/// assert!(matches!(strict.termination, RobustTermination::TooManyRejected { fraction } if fraction > 0.01));
/// assert!(strict.inliers.iter().all(|&u| u));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub enum RobustTermination {
    /// The inlier set reproduced itself.
    Converged,
    /// `max_iterations` refits without a fixed point (the last fit and its
    /// inlier set are returned).
    MaxIterations,
    /// The next step would have rejected more than `max_rejected_fraction`;
    /// the previous fit is kept.
    TooManyRejected {
        /// The fraction that would have been rejected.
        fraction: f64,
    },
}

/// Robust scales of the final iteration.
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{ellipse::EllipseChecks, robust::{robust_ellipse, RobustOptions}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// # // 120 samples 3° apart with ±15 nT deterministic "noise", a 6-sample burst at 30..36.
/// # let mut s: Vec<_> = (0..120)
/// #     .map(|k| {
/// #         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 3.0 * k as f64 }, &r, 1.0);
/// #         x.b.x += 15.0 * (k as f64 * 1.7).sin();
/// #         x
/// #     })
/// #     .collect();
/// # for x in &mut s[30..36] { x.b.y += 400.0; }
/// let rep = robust_ellipse(&s, None, &EllipseChecks::default(), &RobustOptions::default())?;
/// // The ±15 nT sinusoid has an RMS of ~10.6 nT; the robust σ is of that order.
/// assert!(rep.scale.ellipse_nt > 3.0 && rep.scale.ellipse_nt < 30.0);
/// // Ellipse-only fit: no reference, no field scales.
/// assert!(rep.scale.b_total_nt.is_none() && rep.scale.dip_deg.is_none());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RobustScale {
    /// σ of the ellipse residual, nT.
    pub ellipse_nt: f64,
    /// σ of `|B| − F`, nT (`None` without a reference).
    pub b_total_nt: Option<f64>,
    /// σ of `dip − D`, degrees (`None` without a reference).
    pub dip_deg: Option<f64>,
}

/// The final iteration's test: the residuals' centres (medians) and robust
/// σ over the final inliers, with the thresholds. A sample that never
/// entered the fit (e.g. DBSCAN noise, excluded by `prior`) can be put to
/// the same test with [`RobustReport::passes`].
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{joint::JointOptions, robust::{robust_joint, RobustOptions}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// let mut s: Vec<_> = (0..360)
///     .map(|k| {
///         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: k as f64 }, &r, 1.0);
///         x.b.z += 900.0 + 15.0 * (k as f64 * 1.3).sin();
///         x
///     })
///     .collect();
/// s[7].b.z += 400.0; // a spike, kept out of the fit with its neighbours
/// let prior: Vec<bool> = (0..360).map(|i| !(5..10).contains(&i)).collect();
/// let opts = RobustOptions { k_field: 5.0, ..RobustOptions::default() };
/// let rep = robust_joint(&s, Some(&prior), &r, &JointOptions::default(), &opts)?;
/// // The thresholds are the options'; the test is the one `passes` applies.
/// assert_eq!((rep.test.k_ellipse, rep.test.k_field), (opts.k_ellipse, 5.0));
/// assert!(rep.passes(&s[6], &r) && !rep.passes(&s[7], &r));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustTest {
    th: Thresholds,
    /// The ellipse-residual threshold, robust σ.
    pub k_ellipse: f64,
    /// The field-residual threshold, robust σ.
    pub k_field: f64,
}

/// Result of a robust fit.
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{ellipse::EllipseChecks, robust::{robust_ellipse, RobustOptions}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// # // 120 samples 3° apart with ±15 nT deterministic "noise", a 6-sample burst at 30..36.
/// # let mut s: Vec<_> = (0..120)
/// #     .map(|k| {
/// #         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 3.0 * k as f64 }, &r, 1.0);
/// #         x.b.x += 15.0 * (k as f64 * 1.7).sin();
/// #         x
/// #     })
/// #     .collect();
/// # for x in &mut s[30..36] { x.b.y += 400.0; }
/// let rep = robust_ellipse(&s, None, &EllipseChecks::default(), &RobustOptions::default())?;
/// assert_eq!(rep.inliers.len(), s.len());
/// let used = rep.inliers.iter().filter(|&&u| u).count();
/// assert_eq!(used + rep.rejected.len(), s.len());
/// assert_eq!(rep.fit.n, used);
/// assert!(rep.iterations >= 2); // the burst needs at least one refit
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RobustReport<T> {
    /// The fit on the final inliers.
    pub fit: T,
    /// Per input sample: used by the final fit.
    pub inliers: Vec<bool>,
    /// The rejected samples (excluding those already excluded by `prior`),
    /// in index order, with the reason.
    pub rejected: Vec<Rejected>,
    /// Robust scales of the final iteration.
    pub scale: RobustScale,
    /// Refits done (the first fit counts as 1).
    pub iterations: usize,
    /// How the loop ended.
    pub termination: RobustTermination,
    /// The final iteration's test (see [`RobustReport::passes`]).
    pub test: RobustTest,
}

/// Residuals of one sample.
struct Res {
    ellipse: f64,
    field: Option<(f64, f64)>,
}

/// Reused buffers of [`robust_scale`].
#[derive(Default)]
struct Scratch {
    values: Vec<f64>,
    median: MedianScratch,
}

/// (median, 1.4826 · MAD) of the values; the scratch buffers are reused.
fn robust_scale(
    values: impl Iterator<Item = f64>,
    scratch: &mut Scratch,
    floor: f64,
) -> (f64, f64) {
    let Scratch { values: v, median } = scratch;
    v.clear();
    v.extend(values);
    let med = median.median(v).unwrap_or(f64::NAN);
    v.iter_mut().for_each(|x| *x = (*x - med).abs());
    let mad = median.median(v).unwrap_or(f64::NAN);
    (med, (1.4826 * mad).max(floor))
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Thresholds {
    e: (f64, f64),
    f: Option<((f64, f64), (f64, f64))>,
}

/// The thresholds `classify` reads.
trait Limits {
    fn k_ellipse(&self) -> f64;
    fn k_field(&self) -> f64;
}

impl Limits for RobustOptions {
    fn k_ellipse(&self) -> f64 {
        self.k_ellipse
    }
    fn k_field(&self) -> f64 {
        self.k_field
    }
}

impl Limits for RobustTest {
    fn k_ellipse(&self) -> f64 {
        self.k_ellipse
    }
    fn k_field(&self) -> f64 {
        self.k_field
    }
}

fn classify(r: &Res, t: &Thresholds, o: &impl Limits) -> Option<RejectReason> {
    if let Some(((mf, sf), (md, sd))) = t.f {
        if let Some((rf, rd)) = r.field {
            let z = (((rf - mf) / sf).powi(2) + ((rd - md) / sd).powi(2)).sqrt();
            if !(z <= o.k_field()) {
                return Some(RejectReason::FieldResidual {
                    b_total_residual_nt: rf,
                    dip_residual_deg: rd,
                    normalised: z,
                });
            }
        }
    }
    let (me, se) = t.e;
    if !((r.ellipse - me).abs() <= o.k_ellipse() * se) {
        return Some(RejectReason::EllipseResidual {
            residual_nt: r.ellipse,
            sigma_nt: se,
        });
    }
    None
}

/// The generic loop: `fit(mask, previous fit)` (the previous fit, when there
/// is one, may be used as a warm start) and `residual(fit, sample)`.
fn robust_loop<T>(
    samples: &[Sample],
    prior: Option<&[bool]>,
    opts: &RobustOptions,
    mut fit: impl FnMut(&[bool], Option<&T>) -> Result<T, FitError>,
    residual: impl Fn(&T, usize, &Sample) -> Res,
    floors: impl Fn(&T) -> (f64, f64, f64),
) -> Result<RobustReport<T>, FitError> {
    check_mask(prior, samples.len())?;
    let valid = |o: &RobustOptions| {
        o.k_ellipse > 0.0 && o.k_field > 0.0 && (0.0..=1.0).contains(&o.max_rejected_fraction)
    };
    if !valid(opts) {
        return Err(FitError::InvalidInput(format!(
            "invalid robust options {opts:?}"
        )));
    }
    let n = samples.len();
    let usable: Vec<bool> = (0..n)
        .map(|i| prior.is_none_or(|p| p[i]) && samples[i].is_finite())
        .collect();
    let n_usable = usable.iter().filter(|&&u| u).count();
    let mut mask = usable.clone();
    let mut current = fit(&mask, None)?;
    let mut iterations = 1;
    let mut res: Vec<Res> = Vec::with_capacity(n);
    let mut scratch = Scratch::default();
    let mut cand = vec![false; n];

    let evaluate =
        |f: &T, mask: &[bool], res: &mut Vec<Res>, scratch: &mut Scratch| -> Thresholds {
            res.clear();
            res.extend(samples.iter().zip(&usable).enumerate().map(|(i, (s, &u))| {
                if u {
                    residual(f, i, s)
                } else {
                    Res {
                        ellipse: f64::NAN,
                        field: None,
                    }
                }
            }));
            let (fe, ff, fd) = floors(f);
            let used = || res.iter().zip(mask).filter(|(_, m)| **m).map(|(r, _)| r);
            let e = robust_scale(used().map(|r| r.ellipse), scratch, fe);
            let has_field = used().any(|r| r.field.is_some());
            let f = has_field.then(|| {
                (
                    robust_scale(used().filter_map(|r| r.field.map(|x| x.0)), scratch, ff),
                    robust_scale(used().filter_map(|r| r.field.map(|x| x.1)), scratch, fd),
                )
            });
            Thresholds { e, f }
        };

    // Every `break` comes straight after `evaluate` on the current fit and
    // mask, so `res` and the thresholds it returns are those of the final
    // fit: no second evaluation is needed.
    let (termination, th) = loop {
        let th = evaluate(&current, &mask, &mut res, &mut scratch);
        for i in 0..n {
            cand[i] = usable[i] && classify(&res[i], &th, opts).is_none();
        }
        if cand == mask {
            break (RobustTermination::Converged, th);
        }
        let rejected = n_usable - cand.iter().filter(|&&c| c).count();
        let fraction = rejected as f64 / n_usable.max(1) as f64;
        if fraction > opts.max_rejected_fraction {
            break (RobustTermination::TooManyRejected { fraction }, th);
        }
        if iterations > opts.max_iterations {
            break (RobustTermination::MaxIterations, th);
        }
        std::mem::swap(&mut mask, &mut cand);
        current = fit(&mask, Some(&current))?;
        iterations += 1;
    };
    let mut rejected = Vec::new();
    for i in 0..n {
        if prior.is_some_and(|p| !p[i]) || mask[i] {
            continue;
        }
        let reason = if !samples[i].is_finite() {
            RejectReason::NonFinite
        } else {
            classify(&res[i], &th, opts).unwrap_or(RejectReason::Unsettled)
        };
        rejected.push(Rejected { index: i, reason });
    }
    let scale = RobustScale {
        ellipse_nt: th.e.1,
        b_total_nt: th.f.map(|f| f.0.1),
        dip_deg: th.f.map(|f| f.1.1),
    };
    Ok(RobustReport {
        fit: current,
        inliers: mask,
        rejected,
        scale,
        iterations,
        termination,
        test: RobustTest {
            th,
            k_ellipse: opts.k_ellipse,
            k_field: opts.k_field,
        },
    })
}

/// Robust ellipse fit: ellipse residuals only (no reference needed).
/// `prior` excludes samples from the start (e.g. DBSCAN noise); they are
/// never used and not listed as rejected.
///
/// Errors: those of [`fit_ellipse_samples`] on any refit;
/// [`FitError::Dimension`] for `prior`; [`FitError::InvalidInput`] for bad
/// options.
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{ellipse::EllipseChecks, robust::{robust_ellipse, RobustOptions}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// let s: Vec<_> = (0..72)
///     .map(|k| forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 5.0 * k as f64 }, &r, 1.0))
///     .collect();
/// let rep = robust_ellipse(&s, None, &EllipseChecks::default(), &RobustOptions::default())?;
/// assert!(rep.rejected.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn robust_ellipse(
    samples: &[Sample],
    prior: Option<&[bool]>,
    checks: &EllipseChecks,
    opts: &RobustOptions,
) -> Result<RobustReport<EllipseFit>, FitError> {
    robust_loop(
        samples,
        prior,
        opts,
        |m, _| fit_ellipse_samples(samples, Some(m), checks),
        |f, _, s| Res {
            ellipse: f.residual_nt([s.b.x, s.b.y]),
            field: None,
        },
        |f| (1e-9 * f.semi_major_nt, 0.0, 0.0),
    )
}

/// Robust joint fit: ellipse residuals (to the joint fit's initialising
/// ellipse) and field residuals (`|B| − F`, `dip − D` after the joint
/// correction). `prior` as in [`robust_ellipse`].
///
/// Errors: those of [`fit_joint`](crate::joint::fit_joint) on any refit; as [`robust_ellipse`].
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::{joint::JointOptions, robust::{robust_joint, RobustOptions, RejectReason}};
/// # let r = Reference::new(50_000.0, 60.0)?;
/// let mut s: Vec<_> = (0..360)
///     .map(|k| {
///         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: k as f64 }, &r, 1.0);
///         x.b.z += 900.0 + 15.0 * (k as f64 * 1.3).sin();
///         x
///     })
///     .collect();
/// for x in &mut s[200..210] { x.b.z += 300.0; } // an axial burst: invisible to the ellipse
/// let rep = robust_joint(&s, None, &r, &JointOptions::default(), &RobustOptions::default())?;
/// assert!(rep.rejected.iter().all(|x| matches!(x.reason, RejectReason::FieldResidual { .. })));
/// assert!((200..210).all(|i| !rep.inliers[i]));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn robust_joint(
    samples: &[Sample],
    prior: Option<&[bool]>,
    reference: &Reference,
    jopts: &JointOptions,
    opts: &RobustOptions,
) -> Result<RobustReport<JointFit>, FitError> {
    // Per-sample values every refit and residual pass needs, computed once.
    let g_norm: Vec<f64> = samples.iter().map(|s| s.g.norm()).collect();
    let mut cache = RefitCache::new(samples, &g_norm);
    // Refits skip `v_before` and the RMS residuals (a full pass each); only
    // the final fit's are reported, computed once below on its mask.
    let mut rep = robust_loop(
        samples,
        prior,
        opts,
        |m, prev| fit_joint_refit(samples, m, reference, jopts, prev, &mut cache),
        |f, i, s| joint_residual(f, s, g_norm.get(i).copied().unwrap_or(f64::NAN), reference),
        |f| {
            let r = f
                .ellipse
                .as_ref()
                .map_or(reference.total_nt(), |e| e.semi_major_nt);
            (1e-9 * r, 1e-9 * reference.total_nt(), 1e-9)
        },
    )?;
    complete_report_cached(
        &mut rep.fit,
        samples,
        &rep.inliers,
        reference,
        jopts,
        &cache,
    )?;
    Ok(rep)
}

/// The residuals of one sample to a joint fit (`g_total` = `s.g.norm()`).
#[inline]
fn joint_residual(f: &JointFit, s: &Sample, g_total: f64, reference: &Reference) -> Res {
    let ellipse = f
        .ellipse
        .as_ref()
        .map_or(f64::NAN, |e| e.residual_nt([s.b.x, s.b.y]));
    let field = field_residual(&s.g, g_total, &f.correct(&s.b), reference);
    Res { ellipse, field }
}

impl RobustReport<JointFit> {
    /// Whether `sample` passes the final iteration's test against the final
    /// fit — the same residuals (ellipse distance; corrected |B| − F and
    /// dip − D), centres, robust σ and thresholds that kept the inliers.
    /// For samples that never entered the fit (excluded by `prior`, e.g.
    /// DBSCAN noise); a non-finite sample never passes.
    ///
    /// ```
    /// # use magfix_core::{forward, Reference, TrueAttitude};
    /// # use magfix_fit::{joint::JointOptions, robust::{robust_joint, RobustOptions}};
    /// # let r = Reference::new(50_000.0, 60.0)?;
    /// let mut s: Vec<_> = (0..360)
    ///     .map(|k| {
    ///         let mut x = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: k as f64 }, &r, 1.0);
    ///         x.b.z += 900.0 + 15.0 * (k as f64 * 1.3).sin();
    ///         x
    ///     })
    ///     .collect();
    /// s[7].b.z += 400.0; // a spike
    /// // Samples 5..10 kept out of the fit (as DBSCAN noise would be).
    /// let prior: Vec<bool> = (0..360).map(|i| !(5..10).contains(&i)).collect();
    /// let rep = robust_joint(&s, Some(&prior), &r, &JointOptions::default(), &RobustOptions::default())?;
    /// let back: Vec<usize> = (5..10).filter(|&i| rep.passes(&s[i], &r)).collect();
    /// assert_eq!(back, [5, 6, 8, 9]); // the fit explains them; not the spike
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn passes(&self, sample: &Sample, reference: &Reference) -> bool {
        if !sample.is_finite() {
            return false;
        }
        let r = joint_residual(&self.fit, sample, sample.g.norm(), reference);
        classify(&r, &self.test.th, &self.test).is_none()
    }
}

/// `(|B| − F, dip − D)` of the corrected `b`, exactly as from
/// [`magfix_core::field_components`] (the same operations in the same
/// order; `g_total` must be `g.norm()`), without its unused horizontal
/// component and with `|G|` supplied; `None` where it is an error.
#[inline]
fn field_residual(
    g: &Vector3<f64>,
    g_total: f64,
    b: &Vector3<f64>,
    reference: &Reference,
) -> Option<(f64, f64)> {
    let finite = g.iter().chain(b.iter()).all(|v| v.is_finite());
    if !finite || (g.x == 0.0 && g.y == 0.0 && g.z == 0.0) {
        return None;
    }
    let b_total = b.norm();
    if b_total == 0.0 {
        return None;
    }
    let bv = g.dot(b) / g_total;
    let dip_deg = (bv / b_total).clamp(-1.0, 1.0).asin().to_degrees();
    Some((
        b_total - reference.total_nt(),
        dip_deg - reference.dip_deg(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use magfix_core::{Interference, Matrix3, TrueAttitude};
    use rand::{Rng, SeedableRng};

    #[test]
    fn field_residual_is_field_components_bit_for_bit() {
        let r = Reference::new(50_000.0, 65.0).unwrap();
        // Attitudes over the whole sphere and toolface, readings with 300 nT
        // of noise per axis on B and 1 % on G (magfix-sim).
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
        let att: Vec<TrueAttitude> = (0..500)
            .map(|_| TrueAttitude {
                inc_deg: rng.random_range(0.0..180.0),
                azi_deg: rng.random_range(0.0..360.0),
                gtf_deg: rng.random_range(0.0..360.0),
            })
            .collect();
        let spec = magfix_sim::StationSpec {
            noise_nt: 300.0,
            noise_g: 0.01,
            ..magfix_sim::StationSpec::new(r)
        };
        let sim = magfix_sim::simulate_stations(&att, &spec, 42).unwrap();
        for (k, s) in sim.meas.iter().enumerate() {
            let b = s.b;
            let c = magfix_core::field_components(&s.g, &b).unwrap();
            let (rf, rd) = field_residual(&s.g, s.g.norm(), &b, &r).unwrap();
            // The same operations in the same order: the same bits.
            assert_eq!(rf.to_bits(), (c.b_total - r.total_nt()).to_bits(), "{k}");
            assert_eq!(rd.to_bits(), (c.dip_deg - r.dip_deg()).to_bits(), "{k}");
        }
        let g = Vector3::new(0.0, 0.0, 1.0);
        assert_eq!(field_residual(&g, 1.0, &Vector3::zeros(), &r), None);
        let nan = Vector3::new(f64::NAN, 0.0, 1.0);
        assert_eq!(field_residual(&g, 1.0, &nan, &r), None);
        assert_eq!(field_residual(&Vector3::zeros(), 0.0, &g, &r), None);
    }

    /// The robust loop as it was before the shared-median and cache
    /// changes: the plain selection median only.
    fn robust_scale_ref(values: impl Iterator<Item = f64>, floor: f64) -> (f64, f64) {
        let mut v: Vec<f64> = values.collect();
        let med = magfix_core::stats::median(&mut v).unwrap_or(f64::NAN);
        v.iter_mut().for_each(|x| *x = (*x - med).abs());
        let mad = magfix_core::stats::median(&mut v).unwrap_or(f64::NAN);
        (med, (1.4826 * mad).max(floor))
    }

    /// [`robust_loop`] written out with [`robust_scale_ref`] (same control
    /// flow), the straightforward reference.
    fn robust_loop_ref<T>(
        samples: &[Sample],
        prior: Option<&[bool]>,
        opts: &RobustOptions,
        fit: impl Fn(&[bool], Option<&T>) -> Result<T, FitError>,
        residual: impl Fn(&T, &Sample) -> Res,
        floors: impl Fn(&T) -> (f64, f64, f64),
    ) -> Result<RobustReport<T>, FitError> {
        check_mask(prior, samples.len())?;
        let n = samples.len();
        let usable: Vec<bool> = (0..n)
            .map(|i| prior.is_none_or(|p| p[i]) && samples[i].is_finite())
            .collect();
        let n_usable = usable.iter().filter(|&&u| u).count();
        let mut mask = usable.clone();
        let mut current = fit(&mask, None)?;
        let mut iterations = 1;
        let evaluate = |f: &T, mask: &[bool]| -> (Vec<Res>, Thresholds) {
            let res: Vec<Res> = samples
                .iter()
                .zip(&usable)
                .map(|(s, &u)| {
                    if u {
                        residual(f, s)
                    } else {
                        Res {
                            ellipse: f64::NAN,
                            field: None,
                        }
                    }
                })
                .collect();
            let (fe, ff, fd) = floors(f);
            let used = || res.iter().zip(mask).filter(|(_, m)| **m).map(|(r, _)| r);
            let e = robust_scale_ref(used().map(|r| r.ellipse), fe);
            let f = used().any(|r| r.field.is_some()).then(|| {
                (
                    robust_scale_ref(used().filter_map(|r| r.field.map(|x| x.0)), ff),
                    robust_scale_ref(used().filter_map(|r| r.field.map(|x| x.1)), fd),
                )
            });
            (res, Thresholds { e, f })
        };
        let (termination, res, th) = loop {
            let (res, th) = evaluate(&current, &mask);
            let cand: Vec<bool> = (0..n)
                .map(|i| usable[i] && classify(&res[i], &th, opts).is_none())
                .collect();
            if cand == mask {
                break (RobustTermination::Converged, res, th);
            }
            let rejected = n_usable - cand.iter().filter(|&&c| c).count();
            let fraction = rejected as f64 / n_usable.max(1) as f64;
            if fraction > opts.max_rejected_fraction {
                break (RobustTermination::TooManyRejected { fraction }, res, th);
            }
            if iterations > opts.max_iterations {
                break (RobustTermination::MaxIterations, res, th);
            }
            mask = cand;
            current = fit(&mask, Some(&current))?;
            iterations += 1;
        };
        let mut rejected = Vec::new();
        for i in 0..n {
            if prior.is_some_and(|p| !p[i]) || mask[i] {
                continue;
            }
            let reason = if !samples[i].is_finite() {
                RejectReason::NonFinite
            } else {
                classify(&res[i], &th, opts).unwrap_or(RejectReason::Unsettled)
            };
            rejected.push(Rejected { index: i, reason });
        }
        Ok(RobustReport {
            fit: current,
            inliers: mask,
            rejected,
            scale: RobustScale {
                ellipse_nt: th.e.1,
                b_total_nt: th.f.map(|f| f.0.1),
                dip_deg: th.f.map(|f| f.1.1),
            },
            iterations,
            termination,
            test: RobustTest {
                th,
                k_ellipse: opts.k_ellipse,
                k_field: opts.k_field,
            },
        })
    }

    /// `robust_joint` the straightforward way: full ellipse fits, ĝ and
    /// toolface per refit, `field_components`, points prepared again for
    /// the report.
    fn robust_joint_ref(
        samples: &[Sample],
        prior: Option<&[bool]>,
        reference: &Reference,
        jopts: &JointOptions,
        opts: &RobustOptions,
    ) -> Result<RobustReport<JointFit>, FitError> {
        use crate::joint::{complete_report, fit_joint_impl};
        let mut rep = robust_loop_ref(
            samples,
            prior,
            opts,
            |m, prev| fit_joint_impl(samples, Some(m), reference, jopts, false, prev),
            |f, s| Res {
                ellipse: f
                    .ellipse
                    .as_ref()
                    .map_or(f64::NAN, |e| e.residual_nt([s.b.x, s.b.y])),
                field: magfix_core::field_components(&s.g, &f.correct(&s.b))
                    .ok()
                    .map(|c| {
                        (
                            c.b_total - reference.total_nt(),
                            c.dip_deg - reference.dip_deg(),
                        )
                    }),
            },
            |f| {
                let r = f
                    .ellipse
                    .as_ref()
                    .map_or(reference.total_nt(), |e| e.semi_major_nt);
                (1e-9 * r, 1e-9 * reference.total_nt(), 1e-9)
            },
        )?;
        complete_report(&mut rep.fit, samples, Some(&rep.inliers), reference, jopts)?;
        Ok(rep)
    }

    /// A rotation test from magfix-sim (noise, hard and soft iron) with
    /// outliers put in: single spikes on Bx every 97 samples and an axial
    /// burst of +400 nT over n/40 samples.
    fn rotation_with_outliers(n: usize, seed: u64) -> (Vec<Sample>, Reference) {
        let r = Reference::new(48_000.0, 58.0).unwrap();
        let s = Matrix3::new(1.015, 0.01, 0.0, 0.01, 0.985, 0.0, 0.0, 0.0, 1.0);
        let spec = magfix_sim::StationSpec {
            interference: Interference::new(Vector3::new(150.0, -90.0, 700.0), s),
            noise_nt: 20.0,
            noise_g: 1e-4,
            ..magfix_sim::StationSpec::new(r)
        };
        let att = magfix_sim::rotation_attitudes(38.0, 75.0, n);
        let mut samples = magfix_sim::simulate_stations(&att, &spec, seed)
            .unwrap()
            .meas;
        for (k, x) in samples.iter_mut().enumerate() {
            if k % 97 == 5 {
                x.b.x += if k % 2 == 0 { 1_500.0 } else { -1_800.0 };
            }
            if (n / 3..n / 3 + n / 40).contains(&k) {
                x.b.z += 400.0;
            }
        }
        (samples, r)
    }

    #[test]
    fn robust_joint_is_the_straightforward_loop_bit_for_bit() {
        let jopts = JointOptions::default();
        let opts = RobustOptions::default();
        // Debug text: every f64 to the last bit (and −0 from +0).
        let same = |a: &Result<RobustReport<JointFit>, FitError>,
                    b: &Result<RobustReport<JointFit>, FitError>| {
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
        };
        // Long enough for the bracketed medians (≥ 2048 used values).
        let (s, r) = rotation_with_outliers(2600, 0x1234_5678_9abc_def1);
        let fast = robust_joint(&s, None, &r, &jopts, &opts);
        let slow = robust_joint_ref(&s, None, &r, &jopts, &opts);
        let rep = fast.as_ref().unwrap();
        assert!(
            rep.iterations >= 2 && rep.rejected.len() > 20,
            "{:?} {} {}",
            rep.termination,
            rep.iterations,
            rep.rejected.len()
        );
        same(&fast, &slow);
        // Short, a prior mask, a non-finite sample, and a vertical sample
        // (toolface undefined: the ellipse is fitted in full, no light path).
        let (mut s, r) = rotation_with_outliers(240, 99);
        s[7].b.y = f64::INFINITY;
        s[31].g = Vector3::new(0.0, 0.0, 1.0);
        let prior: Vec<bool> = (0..s.len()).map(|i| i % 50 != 3).collect();
        same(
            &robust_joint(&s, Some(&prior), &r, &jopts, &opts),
            &robust_joint_ref(&s, Some(&prior), &r, &jopts, &opts),
        );
        s[31] = s[32];
        same(
            &robust_joint(&s, None, &r, &jopts, &opts),
            &robust_joint_ref(&s, None, &r, &jopts, &opts),
        );
        // Tight options: too many rejected / iteration limit end the loop.
        for o in [
            RobustOptions {
                max_rejected_fraction: 0.01,
                ..opts
            },
            RobustOptions {
                max_iterations: 1,
                k_field: 1.0,
                k_ellipse: 1.0,
                ..opts
            },
        ] {
            same(
                &robust_joint(&s, None, &r, &jopts, &o),
                &robust_joint_ref(&s, None, &r, &jopts, &o),
            );
        }
        // Zero gravity on a used sample: the same error either way.
        s[40].g = Vector3::zeros();
        let e = robust_joint(&s, None, &r, &jopts, &opts);
        assert!(e.is_err());
        same(&e, &robust_joint_ref(&s, None, &r, &jopts, &opts));
    }
}
