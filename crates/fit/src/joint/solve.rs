//! The fits: from the ellipse's start ([`fit_joint`]), from a given start
//! ([`fit_joint_from`]), the cached refit of the robust loop, and the
//! solve with the scale free or fixed.

use super::cache::RefitCache;
use super::model::{JointFit, JointInit, JointOptions, PARAM_NAMES, ScaleMode};
use super::points::{Points, prepare, prepare_into};
use super::problem::Problem;
use super::report::{fill_rms, v_before};
use crate::FitError;
use crate::ellipse::{
    EllipseFit, RadialCorrection, RadialTarget, fit_ellipse_samples, fit_ellipse_samples_impl,
};
use crate::lm::{LeastSquaresProblem, solve};
use magfix_core::{Reference, Sample, Vector3};
use nalgebra::{DMatrix, DVector, Matrix2, SMatrix};

/// Joint fit started from the ellipse fit of the same samples (the default
/// method for rotation-test data). `mask` selects samples (all when `None`).
///
/// Errors: those of [`fit_ellipse_samples`] (the start needs an acceptable
/// ellipse) and of [`fit_joint_from`].
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::{joint::{fit_joint, JointOptions}, FitError};
/// let r = Reference::new(50_000.0, 60.0)?;
/// // Horizontal, pointing east: Bz carries no field, bz is undetermined
/// // whatever the scale — refused.
/// let samples: Vec<_> = (0..72)
///     .map(|k| forward(&TrueAttitude { inc_deg: 90.0, azi_deg: 90.0, gtf_deg: 5.0 * k as f64 }, &r, 1.0))
///     .collect();
/// let e = fit_joint(&samples, None, &r, &JointOptions::default());
/// assert!(matches!(e, Err(FitError::Unobservable { .. })), "{e:?}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_joint(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    fit_joint_impl(samples, mask, reference, opts, true, None)
}

/// [`fit_joint`]; without `full_report` the passes for
/// [`JointFit::v_before`] and the four RMS fields are skipped and those
/// fields are NaN (for refits whose result is discarded; see
/// [`complete_report`]). With `warm`, the solver starts from that fit's
/// hard iron and x–y block (a refit on a slightly different mask, as the
/// robust loop makes) instead of the ellipse's; the held isotropic scale
/// ([`ScaleMode::Fixed`], or [`ScaleMode::Auto`] on the singular curve) is
/// still this mask's ellipse's. The minimum is the same; only the path to
/// it is shorter.
pub(crate) fn fit_joint_impl(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    opts: &JointOptions,
    full_report: bool,
    warm: Option<&JointFit>,
) -> Result<JointFit, FitError> {
    let ellipse = fit_ellipse_samples(samples, mask, &opts.ellipse_checks)?;
    let (start, iso0) = start_of(&ellipse, reference, warm)?;
    let mut fit = fit_joint_from_impl(samples, mask, reference, &start, iso0, opts, full_report)?;
    fit.ellipse = Some(ellipse);
    Ok(fit)
}

/// [`fit_joint_impl`] without `full_report`, on samples whose per-sample
/// values `cache` holds ([`RefitCache::new`] of the same `samples`): the
/// same fit, bit for bit, except that the ellipse may be light (its RMS
/// residual and centre σ NaN, [`fit_ellipse_samples_impl`]). The cache then
/// holds this fit's points and ellipse shape for [`complete_report_cached`],
/// which completes both.
pub(crate) fn fit_joint_refit(
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
    opts: &JointOptions,
    warm: Option<&JointFit>,
    cache: &mut RefitCache,
) -> Result<JointFit, FitError> {
    let (ellipse, shape) = fit_ellipse_samples_impl(
        samples,
        Some(mask),
        &opts.ellipse_checks,
        Some(&cache.toolfaces),
        true,
    )?;
    let (start, iso0) = start_of(&ellipse, reference, warm)?;
    cache.shape = shape;
    cache.mask.clear();
    prepare_into(samples, Some(mask), Some(&cache.ghat), &mut cache.pts)?;
    cache.mask.extend_from_slice(mask);
    let mut fit = fit_joint_points(&cache.pts, reference, &start, iso0, opts, false)?;
    fit.ellipse = Some(ellipse);
    Ok(fit)
}

/// The solver's start (the ellipse's, or `warm`'s solution) and the
/// isotropic scale held when the scale is fixed (always the ellipse's).
pub(super) fn start_of(
    ellipse: &EllipseFit,
    reference: &Reference,
    warm: Option<&JointFit>,
) -> Result<(JointInit, f64), FitError> {
    let radial = RadialCorrection::from_ellipse(ellipse, RadialTarget::GeometricMean)?;
    let from_ellipse = JointInit::from_radial(&radial);
    let start = warm.map_or(from_ellipse, |w| JointInit {
        correction_xy: w.correction_xy,
        hard_iron: w.hard_iron,
    });
    Ok((start, iso_of(&from_ellipse, reference)))
}

/// The isotropic part of a start's `C − I`, in nT at the field scale (the
/// value [`ScaleMode::Fixed`] holds).
pub(super) fn iso_of(init: &JointInit, reference: &Reference) -> f64 {
    let c0 = &init.correction_xy;
    0.5 * (c0[(0, 0)] + c0[(1, 1)] - 2.0) * reference.total_nt()
}

/// Joint fit from a given start (any data, e.g. stations at several
/// attitudes, where no ellipse exists). With [`ScaleMode::Fixed`] (or
/// [`ScaleMode::Auto`] falling back to it) the isotropic part of `C` stays
/// at the start's value.
///
/// Errors: [`FitError::Dimension`] (mask), [`FitError::NonFinite`] /
/// [`FitError::Core`] (a selected sample not finite or with zero gravity),
/// [`FitError::TooFew`] (fewer than 6 samples), [`FitError::Unobservable`]
/// (the parameters are not all determined, see the module docs),
/// [`FitError::Solver`] (the fitted soft-iron block is singular).
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::joint::{fit_joint_from, JointInit, JointOptions};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let samples: Vec<_> = (0..36)
///     .map(|k| {
///         let mut s = forward(&TrueAttitude { inc_deg: 30.0, azi_deg: 200.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
///         s.b.z += 700.0;
///         s
///     })
///     .collect();
/// let fit = fit_joint_from(&samples, None, &r, &JointInit::identity(), &JointOptions::default())?;
/// assert!((fit.hard_iron - Vector3::new(0.0, 0.0, 700.0)).norm() < 1e-3);
/// assert!(!fit.scale_fixed);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_joint_from(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    init: &JointInit,
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    fit_joint_from_impl(
        samples,
        mask,
        reference,
        init,
        iso_of(init, reference),
        opts,
        true,
    )
}

/// `iso0`: the isotropic scale held when the scale is fixed.
pub(super) fn fit_joint_from_impl(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    init: &JointInit,
    iso0: f64,
    opts: &JointOptions,
    full_report: bool,
) -> Result<JointFit, FitError> {
    let pts = prepare(samples, mask)?;
    fit_joint_points(&pts, reference, init, iso0, opts, full_report)
}

/// [`fit_joint_from_impl`] on prepared points.
pub(super) fn fit_joint_points(
    pts: &Points,
    reference: &Reference,
    init: &JointInit,
    iso0: f64,
    opts: &JointOptions,
    full_report: bool,
) -> Result<JointFit, FitError> {
    let n = pts.len();
    if n < 6 {
        return Err(FitError::TooFew {
            what: "samples for the joint fit".into(),
            needed: 6,
            got: n,
        });
    }
    if !(opts.min_conditioning >= 0.0) {
        return Err(FitError::InvalidInput(
            "min_conditioning must be ≥ 0".into(),
        ));
    }
    // `v_before` does not depend on the mode: computed at most once.
    let mut vb = (!full_report).then_some(f64::NAN);
    let mut run = |fixed| solve_mode(pts, reference, init, opts, fixed, &mut vb, full_report);
    match opts.scale_mode {
        ScaleMode::Free => run(None),
        ScaleMode::Fixed => run(Some(iso0)),
        ScaleMode::Auto => match run(None) {
            Err(FitError::Unobservable { reason: free }) => run(Some(iso0)).map_err(|e| match e {
                FitError::Unobservable { reason } => FitError::Unobservable {
                    reason: format!("{free}; with the x–y scale fixed as well: {reason}"),
                },
                other => other,
            }),
            other => other,
        },
    }
}

/// One solve with the scale free (`fixed_iso: None`) or fixed. `v_before`
/// caches [`JointFit::v_before`] across calls (computed at the same point
/// as before the solve when still `None`).
pub(super) fn solve_mode(
    pts: &Points,
    reference: &Reference,
    init: &JointInit,
    opts: &JointOptions,
    fixed_iso: Option<f64>,
    v_before: &mut Option<f64>,
    rms: bool,
) -> Result<JointFit, FitError> {
    let scale = reference.total_nt();
    let n = pts.len();
    let problem = Problem::new(pts, reference, fixed_iso);
    let c0 = &init.correction_xy;
    let cxy0 = 0.5 * (c0[(0, 1)] + c0[(1, 0)]) * scale;
    let (exx0, eyy0) = ((c0[(0, 0)] - 1.0) * scale, (c0[(1, 1)] - 1.0) * scale);
    let b0 = &init.hard_iron;
    let p0 = match fixed_iso {
        None => DVector::from_vec(vec![b0.x, b0.y, b0.z, exx0, cxy0, eyy0]),
        Some(_) => DVector::from_vec(vec![b0.x, b0.y, b0.z, 0.5 * (exx0 - eyy0), cxy0]),
    };
    if !p0.iter().all(|v| v.is_finite()) {
        return Err(FitError::NonFinite {
            what: "joint-fit start".into(),
        });
    }
    let np = problem.n_params();
    let v_before = match *v_before {
        Some(v) => v,
        None => *v_before.insert(self::v_before(pts, reference)?),
    };
    let rep = solve(&problem, p0, &opts.lm)?;

    // Observability: JᵀJ/n with every parameter in nT (b in nT, E in nT at
    // the field scale F): its smallest eigenvalue is the squared RMS
    // sensitivity of the residuals to the least determined combination.
    let jn = rep.jtj.clone() / n as f64;
    let eig = jn.symmetric_eigen();
    let (imin, lmin) =
        eig.eigenvalues
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |b, (i, v)| if v < b.1 { (i, v) } else { b },
            );
    let lmax = eig.eigenvalues.max();
    let conditioning = if lmin.is_finite() {
        lmin.max(0.0).sqrt()
    } else {
        0.0
    };
    let rcond = if lmax > 0.0 && lmin.is_finite() {
        (lmin / lmax).max(0.0)
    } else {
        0.0
    };
    // Map solver-parameter vectors/matrices to the six full parameters.
    let tmat = {
        let mut t = DMatrix::<f64>::zeros(6, np);
        for k in 0..3 {
            t[(k, k)] = 1.0;
        }
        if np == 6 {
            for k in 3..6 {
                t[(k, k)] = 1.0;
            }
        } else {
            t[(3, 3)] = 1.0;
            t[(5, 3)] = -1.0;
            t[(4, 4)] = 1.0;
        }
        t
    };
    let wv = &tmat * eig.eigenvectors.column(imin);
    let wn = wv.norm().max(f64::MIN_POSITIVE);
    let mut weakest = [0.0; 6];
    for k in 0..6 {
        weakest[k] = wv[k] / wn;
    }
    let cov = match (&rep.covariance, rep.residual_variance()) {
        (Some(c), Some(s2)) if conditioning >= opts.min_conditioning => {
            &tmat * (c * s2) * tmat.transpose()
        }
        _ => {
            let mut parts: Vec<(f64, &str)> = weakest
                .iter()
                .zip(PARAM_NAMES)
                .map(|(w, nme)| (*w, nme))
                .filter(|(w, _)| w.abs() > 0.2)
                .collect();
            parts.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
            let combo: Vec<String> = parts
                .iter()
                .map(|(w, nme)| format!("{w:+.2}·{nme}"))
                .collect();
            return Err(FitError::Unobservable {
                reason: format!(
                    "{} not determined by F and dip at this attitude (sensitivity of the weakest \
                     combination {conditioning:.1e} < {:.1e}: {}); this happens when the tool axis \
                     lies in the plane of the field and magnetic east (e.g. horizontal east–west); \
                     use rotation data at another attitude",
                    if fixed_iso.is_some() {
                        "hard iron and x–y shape are"
                    } else {
                        "hard and soft iron are"
                    },
                    opts.min_conditioning,
                    combo.join(" ")
                ),
            });
        }
    };
    let p = problem.expand(&rep.params);
    let k = 1.0 / scale;
    let correction_xy = Matrix2::new(1.0 + p[3] * k, p[4] * k, p[4] * k, 1.0 + p[5] * k);
    let Some(soft_xy) = correction_xy.try_inverse() else {
        return Err(FitError::Solver(
            "fitted soft-iron block is singular".into(),
        ));
    };
    let sd: Vec<f64> = (0..6).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
    let correlation = SMatrix::<f64, 6, 6>::from_fn(|a, b| {
        let den = sd[a] * sd[b];
        if den > 0.0 { cov[(a, b)] / den } else { 0.0 }
    });

    let mut fit = JointFit {
        hard_iron: Vector3::new(p[0], p[1], p[2]),
        soft_xy,
        correction_xy,
        sigma_hard_iron_nt: Vector3::new(sd[0], sd[1], sd[2]),
        sigma_correction_xy: [sd[3] * k, sd[4] * k, sd[5] * k],
        correlation,
        conditioning,
        rcond,
        weakest_combination: weakest,
        scale_fixed: fixed_iso.is_some(),
        rms_bv_nt: f64::NAN,
        rms_bh_nt: f64::NAN,
        rms_b_total_nt: f64::NAN,
        rms_dip_deg: f64::NAN,
        v_before,
        v_after: 2.0 * rep.cost / n as f64,
        n,
        iterations: rep.iterations,
        termination: rep.termination,
        ellipse: None,
    };
    // RMS residuals after correction.
    if rms {
        fill_rms(&mut fit, pts, reference);
    }
    Ok(fit)
}
