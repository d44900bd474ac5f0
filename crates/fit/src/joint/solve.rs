//! The fits: from the ellipse's start ([`fit_joint`]), from a given start
//! ([`fit_joint_from`]), the cached refit of the robust loop, and the
//! solve with the scale free or fixed.

use super::cache::RefitCache;
use super::model::{
    DEFAULT_SCALE_SIGMA, JointFit, JointInit, JointOptions, PARAM_NAMES, ScaleMode,
};
use super::points::{Points, prepare, prepare_into};
use super::problem::Problem;
use super::report::{fill_rms, v_before};
use crate::FitError;
use crate::ellipse::{
    EllipseFit, RadialCorrection, RadialTarget, finish_ellipse_samples, fit_ellipse_samples,
    fit_ellipse_samples_impl,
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
    if !(opts.scale_sigma >= 0.0 && opts.scale_sigma.is_finite()) {
        return Err(FitError::InvalidInput(
            "scale_sigma must be finite and ≥ 0".into(),
        ));
    }
    let mut run = |fixed: Option<f64>| {
        let f = solve_mode(pts, reference, init, opts, fixed, &mut vb, full_report)?;
        let mut f = check_other_root(f, pts, reference, iso0, opts, fixed, full_report)?;
        if fixed.is_some() {
            add_scale_prior(&mut f, pts, reference, opts, full_report)?;
        }
        Ok(f)
    };
    match opts.scale_mode {
        ScaleMode::Free => run(None),
        ScaleMode::Fixed => run(Some(iso0)),
        ScaleMode::Auto => match run(None).and_then(|f| {
            if f.conditioning < NEAR_THRESHOLD * opts.min_conditioning {
                widen_near_threshold(f, pts, reference, init, iso0, opts)
            } else {
                Ok(f)
            }
        }) {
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

/// Where a second solution fitting F and dip lies within this many units
/// of `−2 log` posterior (`Δχ²` of the data plus that of the scale prior)
/// of the fit, the data cannot tell the two apart: both lie inside the 3σ
/// likelihood region ([`check_other_root`]). The truth is one of them;
/// the wrong one is preferred by more than this only when the noise moves
/// `Δχ²` (mean `D`, s.d. ≈ `2√D`) by at least `(D + 9) / (2√D) ≥ 3` of its
/// s.d.
const OTHER_ROOT_CHI2: f64 = 9.0;

/// A second solution whose isotropic scale alone costs more than this in
/// units of the scale prior's `χ²` (beyond the fit's own) is not looked
/// for: no data term could bring it within [`OTHER_ROOT_CHI2`] of the fit
/// without the fit being far from its minimum. On ordinary attitudes the
/// second root's scale differs from the first by tens of percent.
const OTHER_ROOT_PRIOR_GATE: f64 = 36.0;

/// A free fit is checked for the other solution only below this
/// [`JointFit::conditioning`]: the two solutions separate as the attitude
/// leaves the singular curve (2° from it at I = 60°, conditioning 0.024:
/// 2.5 % apart in scale, 1400 nT in bz), and beyond this the other one is
/// far enough that the scale prior tells them apart — or, near horizontal,
/// a tens-of-percent scale with tens of thousands of nT of axial hard iron
/// that the prior on the scale alone does not exclude but no tool carries.
/// The facade's own near-singular band (`NEAR_SINGULAR_CONDITIONING` of
/// the crate root's rotation-fit methods) is the same 0.05.
const OTHER_ROOT_CONDITIONING: f64 = 0.05;

/// With the scale held, the second solution (the corrected axial field of
/// the opposite sign) is refitted only where its predicted misfit of Bv,
/// `n (2 ĝz Bz)² / s²`, is below this (near horizontal, `ĝz ≈ 0`).
const OTHER_ROOT_HELD_GATE: f64 = 100.0;

/// The fit checked against the other solution of its two constraints.
///
/// At one attitude the corrected field is fixed up to an isotropic x–y
/// scale `k` and an axial shift `e` (module docs), and the two
/// constraints meet in two points: Bv, linear in `(k, u)` with `u = Bz −
/// e` the corrected axial field (`k·Vxy + ĝz·u = Bv`, `Vxy` the x–y part
/// of Bv), and `|B|`, an ellipse (`k² R² + u² = F²`). One is the fit; the
/// other lies along the line at `t = −2 (R² ĝz − Bz Vxy) / (R² ĝz² +
/// Vxy²)`: `k = 1 + t ĝz`, `e = t Vxy`. The two coalesce on the singular
/// curve (the line tangent to the ellipse), so near it they are close, the
/// valley between them is not quadratic, and the linearised σ at one says
/// nothing of the other (seen: bz 877 ± 47 nT for a true 1200 on the
/// curve; 2° off it, bz −207 ± 21 nT for 1200 with every draw). With the
/// scale held (`k = 1`) the other solution is `u = −Bz`, the axial field's
/// sign flipped, which only Bv's `ĝz·u` tells apart — not at all when
/// horizontal.
///
/// Free fits are checked below [`OTHER_ROOT_CONDITIONING`], held ones
/// near horizontal. The other solution is refitted where it is plausible
/// ([`OTHER_ROOT_PRIOR_GATE`], [`OTHER_ROOT_HELD_GATE`]) and compared with
/// the fit on the data's `Δχ²`, plain and normalised by [`noise_factor`],
/// plus the scale prior's (free scale; the prior is
/// [`JointOptions::scale_sigma`], or [`DEFAULT_SCALE_SIGMA`] where that is
/// 0). Unless both prefer one by more than [`OTHER_ROOT_CHI2`], the fit is
/// refused as unobservable ([`ScaleMode::Auto`] then holds the scale) —
/// except a free fit of [`ScaleMode::Auto`] at conditioning ≥
/// [`NEAR_THRESHOLD`] × the threshold, which is kept with its σ widened to
/// reach the other solution ([`widening_to`]; the held scale's own error
/// grows away from the curve). Where both prefer the other, it is returned
/// instead. Where the refit falls back into the fit's own valley, the σ
/// must reach the other solution's point ([`bound_by_point`]).
fn check_other_root(
    fit: JointFit,
    pts: &Points,
    reference: &Reference,
    iso0: f64,
    opts: &JointOptions,
    fixed: Option<f64>,
    full_report: bool,
) -> Result<JointFit, FitError> {
    let n = pts.len();
    let np = if fixed.is_some() { 5 } else { 6 };
    let dof = (2 * n).saturating_sub(np) as f64;
    if !(fit.v_after > 0.0 && dof > 0.0)
        || fixed.is_none() && fit.conditioning >= OTHER_ROOT_CONDITIONING
    {
        return Ok(fit);
    }
    let (mut gz, mut mz) = (0.0, 0.0);
    for p in pts.iter() {
        gz += p.g.z;
        mz += p.m.z;
    }
    let (gz, bz) = (gz / n as f64, mz / n as f64 - fit.hard_iron.z);
    let f_nt = reference.total_nt();
    let vxy = reference.bv_nt() - gz * bz;
    let r2 = f_nt * f_nt - bz * bz;
    let (k, e) = if fixed.is_some() {
        let s2 = n as f64 * fit.v_after / dof;
        if !(n as f64 * (2.0 * gz * bz).powi(2) / s2 <= OTHER_ROOT_HELD_GATE) {
            return Ok(fit);
        }
        (1.0, 2.0 * bz)
    } else {
        let t = -2.0 * (r2 * gz - bz * vxy) / (r2 * gz * gz + vxy * vxy);
        (1.0 + t * gz, t * vxy)
    };
    if !(r2 > 0.0 && k > 0.5 && k < 1.5 && e.is_finite()) {
        return Ok(fit);
    }
    let sigma_iso = if opts.scale_sigma > 0.0 {
        opts.scale_sigma
    } else {
        DEFAULT_SCALE_SIGMA
    } * f_nt;
    let prior = |c: &Matrix2<f64>| match fixed {
        Some(_) => 0.0,
        None => ((0.5 * (c[(0, 0)] + c[(1, 1)] - 2.0) * f_nt - iso0) / sigma_iso).powi(2),
    };
    let prior_fit = prior(&fit.correction_xy);
    if prior(&(fit.correction_xy * k)) - prior_fit > OTHER_ROOT_PRIOR_GATE {
        return Ok(fit);
    }
    let b = fit.hard_iron;
    let start = JointInit {
        correction_xy: fit.correction_xy * k,
        hard_iron: Vector3::new(k * b.x, k * b.y, b.z + e),
    };
    let check = JointOptions {
        min_conditioning: 0.0,
        ..*opts
    };
    let mut vb = Some(fit.v_before);
    let other = solve_mode(pts, reference, &start, &check, fixed, &mut vb, false).ok();
    let dbz = other
        .as_ref()
        .map_or(0.0, |o| o.hard_iron.z - fit.hard_iron.z);
    let Some(other) = other.filter(|_| dbz.abs() > 2.0 * fit.sigma_hard_iron_nt.z) else {
        // The refit fell back into the fit's own valley (or failed): one
        // solution, whose valley reaches the other root's point.
        return match fixed {
            Some(_) => Ok(fit),
            None => bound_by_point(fit, &start, pts, reference, dof, opts),
        };
    };
    // Each solution's cost over its own noise factor: the corrected x–y
    // field, and with it the noise of the residuals, scales with `C`, so
    // the plain cost favours the smaller scale by ~`4 α n |δk|` (α the x–y
    // share of the noise), tens of units of Δχ² between the two.
    let (Some(w_fit), Some(w_other)) = (
        noise_factor(&fit.correction_xy, &fit.hard_iron, pts),
        noise_factor(&other.correction_xy, &other.hard_iron, pts),
    ) else {
        return Ok(fit);
    };
    let dprior = prior(&other.correction_xy) - prior_fit;
    let plain = dof * (other.v_after - fit.v_after) / fit.v_after + dprior;
    let (c_fit, c_other) = (fit.v_after / w_fit, other.v_after / w_other);
    let normalised = dof * (c_other - c_fit) / c_fit + dprior;
    // Neither is the likelihood: the factor leaves out the accelerometers'
    // noise, which does not scale with `C`, and the second-order terms.
    // Measured 2° off the curve, the plain cost prefers the smaller-scale
    // solution by ~50 and the normalised one the larger by ~8 to ~20, on
    // either side of the curve. A solution is preferred only where both
    // prefer it by more than [`OTHER_ROOT_CHI2`].
    let (lo, hi) = (plain.min(normalised), plain.max(normalised));
    let d = if lo > 0.0 {
        lo
    } else if hi < 0.0 {
        hi
    } else {
        0.0
    };
    if d < -OTHER_ROOT_CHI2 {
        let mut vb = Some(fit.v_before);
        let init = JointInit {
            correction_xy: other.correction_xy,
            hard_iron: other.hard_iron,
        };
        return solve_mode(pts, reference, &init, opts, fixed, &mut vb, full_report);
    }
    let keep_widened = fixed.is_none()
        && opts.scale_mode == ScaleMode::Auto
        && fit.conditioning >= NEAR_THRESHOLD * opts.min_conditioning;
    if d <= OTHER_ROOT_CHI2 && keep_widened {
        // Farther from the curve the held scale's own error grows: the
        // free fit is kept, its σ reaching the other solution.
        let f = widening_to(&fit, &other.correction_xy, &other.hard_iron, lo.max(1.0));
        return finish_widening(fit, f, false, opts);
    }
    if d <= OTHER_ROOT_CHI2 {
        return Err(FitError::Unobservable {
            reason: format!(
                "{} not determined by F and dip at this attitude: two solutions fit them \
                 equally (bz_nt {:.0} and {:.0}, Δχ² {lo:.1} to {hi:.1}, not beyond \
                 ±{OTHER_ROOT_CHI2}{}); this \
                 happens when the tool axis lies near the plane of the field and magnetic \
                 east",
                if fixed.is_some() {
                    "hard iron and x–y shape are"
                } else {
                    "hard and soft iron are"
                },
                fit.hard_iron.z,
                other.hard_iron.z,
                if fixed.is_some() {
                    ", the axial field of either sign"
                } else {
                    " with the scale prior"
                }
            ),
        });
    }
    Ok(fit)
}

/// A free fit whose valley reaches the other root's point `start` of
/// [`check_other_root`] (the two roots merging near the singular curve,
/// where the valley between them is far from quadratic): where `start` lies
/// inside the 3σ likelihood region (`Δχ² ≤` [`OTHER_ROOT_CHI2`] by the
/// plain cost or by the one normalised by the noise's scaling), the
/// stated σ must reach it — in a linear model a point at `Δχ²` from the
/// minimum has `|Δp_i| ≤ √Δχ² σ_i` — and the σ is widened as
/// [`finish_widening`] does, the fit refused where the conditioning so
/// corrected falls below the threshold (seen on the curve: bz 877 ± 47 nT
/// for a true 1200, conditioning 0.0107).
fn bound_by_point(
    fit: JointFit,
    start: &JointInit,
    pts: &Points,
    reference: &Reference,
    dof: f64,
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    let f_nt = reference.total_nt();
    let cost = |c: &Matrix2<f64>, b: &Vector3<f64>| {
        let p = DVector::from_vec(vec![
            b.x,
            b.y,
            b.z,
            (c[(0, 0)] - 1.0) * f_nt,
            c[(0, 1)] * f_nt,
            (c[(1, 1)] - 1.0) * f_nt,
        ]);
        let (mut jtj, mut jtr) = (DMatrix::zeros(6, 6), DVector::zeros(6));
        Problem::new(pts, reference, None)
            .normal_equations(&p, &mut jtj, &mut jtr)
            .ok()
    };
    let (Some(s_fit), Some(s_pt), Some(w_fit), Some(w_pt)) = (
        cost(&fit.correction_xy, &fit.hard_iron),
        cost(&start.correction_xy, &start.hard_iron),
        noise_factor(&fit.correction_xy, &fit.hard_iron, pts),
        noise_factor(&start.correction_xy, &start.hard_iron, pts),
    ) else {
        return Ok(fit);
    };
    let plain = dof * (s_pt - s_fit) / s_fit;
    let normalised = dof * (s_pt / w_pt - s_fit / w_fit) / (s_fit / w_fit);
    let dchi2 = plain.min(normalised);
    if !(dchi2 <= OTHER_ROOT_CHI2) {
        return Ok(fit);
    }
    let f = widening_to(&fit, &start.correction_xy, &start.hard_iron, dchi2.max(1.0));
    finish_widening(fit, f, true, opts)
}

/// The factor by which `fit`'s σ must grow for the point `(c, b)`, at
/// `dchi2` (≥ 1) above the fit's minimum, to satisfy the linear-model
/// bound `|Δp_i| ≤ √Δχ² σ_i` on every parameter; at least 1.
fn widening_to(fit: &JointFit, c: &Matrix2<f64>, b: &Vector3<f64>, dchi2: f64) -> f64 {
    let own = fit.parameters();
    let other = [b.x, b.y, b.z, c[(0, 0)], c[(0, 1)], c[(1, 1)]];
    let dp: [f64; 6] = std::array::from_fn(|i| other[i] - own[i]);
    let sd = fit.sigmas();
    dp.iter()
        .zip(sd)
        .filter(|(_, s)| *s > 0.0)
        .map(|(d, s)| d.abs() / (s * dchi2.sqrt()))
        .fold(1.0f64, f64::max)
}

/// The mean over the samples of `|∂Bv/∂m|² + |∂Bh/∂m|²` at `fit`, `m` the
/// measured field: the factor by which the corrected residuals' variance
/// exceeds the sensor's per-axis noise variance (`∂/∂m = diag(C, 1)` times
/// the gradient in the corrected field: `ĝ` for Bv, the unit horizontal
/// part of the field for Bh). `None` where a sample has no horizontal
/// field.
fn noise_factor(c: &Matrix2<f64>, hard_iron: &Vector3<f64>, pts: &Points) -> Option<f64> {
    let scaled = |v: &Vector3<f64>| {
        Vector3::new(
            c[(0, 0)] * v.x + c[(0, 1)] * v.y,
            c[(1, 0)] * v.x + c[(1, 1)] * v.y,
            v.z,
        )
    };
    let mut acc = 0.0;
    for p in pts.iter() {
        let b = Vector3::new(
            c[(0, 0)] * p.m.x + c[(0, 1)] * p.m.y - hard_iron.x,
            c[(1, 0)] * p.m.x + c[(1, 1)] * p.m.y - hard_iron.y,
            p.m.z - hard_iron.z,
        );
        let h = b - p.g * p.g.dot(&b);
        let hn = h.norm();
        if !(hn > 0.0) {
            return None;
        }
        acc += scaled(&p.g).norm_squared() + scaled(&(h / hn)).norm_squared();
    }
    let w = acc / pts.len() as f64;
    (w > 0.0 && w.is_finite()).then_some(w)
}

/// Below this multiple of [`JointOptions::min_conditioning`] a free-scale
/// fit of [`ScaleMode::Auto`] is checked against the held-scale fit
/// ([`widen_near_threshold`]); above it the free fit is returned as solved.
const NEAR_THRESHOLD: f64 = 3.0;

/// [`widen_near_threshold`] checks the free fit's σ against the held-scale
/// fit only where that fit lies within 5σ of the free one (`Δχ² ≤ 25`).
/// Farther out the data reject the held scale (the fixture-like soft iron
/// of 2.2 % off the area-preserving scale: Δχ² ≈ 200–250 at 45°
/// inclination 5° off the singular curve), and the bound, exact in the
/// linear regime, is broken by the curvature of a path many σ long rather
/// than by a σ too small at the estimate.
const HELD_WITHIN_CHI2: f64 = 25.0;

/// A free-scale fit near the singular curve, its σ checked along its
/// weakest combination ([`line_widening`]) and against the fit with the
/// scale held at `iso0` where the data do not reject that fit
/// ([`HELD_WITHIN_CHI2`]); the larger shortfall is applied. The linearised covariance is evaluated at the
/// estimate; near the curve the valley of the bz–scale trade-off is not
/// quadratic, the estimate wanders along it, and the curvature where it
/// stops can be several times that at the truth (seen: bz 877 ± 47 nT for a
/// true 1200, conditioning 0.0106 just above 0.01). In a linear model the
/// held fit, the minimum on the constraint `scale = iso0`, moves every
/// parameter by `|Δp_i| ≤ √Δχ² σ_i` (Cauchy–Schwarz on the constrained
/// step), where `Δχ²` is the cost it adds in units of the residual
/// variance; and a point with `Δχ² ≤ 1` lies inside the 1σ region. So
/// every `σ_i` is at least `|Δp_i| / √max(Δχ², 1)`: where that bound is
/// violated the covariance is scaled by the smallest factor `f²` that meets
/// it (correlations kept) and the conditioning divided by `f` (the
/// conditioning says `σ_weakest ≈ σ_noise / (conditioning · √n)`). Where
/// the held fit widened it and the conditioning so corrected falls below
/// the threshold, the fit is refused as unobservable, and
/// [`ScaleMode::Auto`] holds the scale ([`finish_widening`]). In
/// the linear regime the bound always holds and the fit is returned
/// unchanged.
fn widen_near_threshold(
    free: JointFit,
    pts: &Points,
    reference: &Reference,
    init: &JointInit,
    iso0: f64,
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    let f_line = line_widening(&free, pts, reference);
    let check = JointOptions {
        min_conditioning: 0.0,
        ..*opts
    };
    let mut vb = Some(free.v_before);
    let held = solve_mode(pts, reference, init, &check, Some(iso0), &mut vb, false).ok();
    // 2n residuals, six parameters; v_after = 2·cost/n.
    let m = (2 * free.n).saturating_sub(6) as f64;
    let held = held.filter(|_| free.v_after > 0.0 && m > 0.0);
    let dchi2 = held.as_ref().map_or(f64::INFINITY, |h| {
        (m * (h.v_after - free.v_after) / free.v_after).max(1.0)
    });
    // Where the data reject the held scale the scale is determined, and the
    // long path to the held fit says nothing of the σ at the estimate.
    let held = held.filter(|_| dchi2 <= HELD_WITHIN_CHI2);
    let Some(held) = held else {
        return finish_widening(free, f_line, false, opts);
    };
    let (h, f0) = (held.parameters(), free.parameters());
    let dp: [f64; 6] = std::array::from_fn(|i| h[i] - f0[i]);
    let sd = free.sigmas();
    let f = dp
        .iter()
        .zip(sd)
        .filter(|(_, s)| *s > 0.0)
        .map(|(d, s)| d.abs() / (s * dchi2.sqrt()))
        .fold(1.0f64, f64::max);
    finish_widening(free, f.max(f_line), f > 1.0, opts)
}

/// The factor by which the free fit's σ falls short along its weakest
/// combination `w`: the cost 3σ_w from the estimate, both ways along `w`,
/// in units of the residual variance, is 9 where the model is linear; a
/// line is an upper bound of the profile, so where it rises less (`Δχ² <
/// 9` on either side) the valley is flatter than the curvature at the
/// estimate says and σ_w is at least `3 / √Δχ²` times the stated one.
/// (Horizontal east–west, draws whose conditioning lands at 0.0107–0.0109
/// where the others give ~0.001: Δχ² 2.6–3.1 on one side.)
fn line_widening(free: &JointFit, pts: &Points, reference: &Reference) -> f64 {
    let scale = reference.total_nt();
    let (c, b) = (&free.correction_xy, &free.hard_iron);
    let p = DVector::from_vec(vec![
        b.x,
        b.y,
        b.z,
        (c[(0, 0)] - 1.0) * scale,
        c[(0, 1)] * scale,
        (c[(1, 1)] - 1.0) * scale,
    ]);
    let w = DVector::from_row_slice(&free.weakest_combination);
    let n = free.n as f64;
    let s2 = n * free.v_after / (2.0 * n - 6.0);
    let sw = (s2 / n).sqrt() / free.conditioning;
    if !(s2 > 0.0 && sw.is_finite()) {
        return 1.0;
    }
    let prob = Problem::new(pts, reference, None);
    let (mut jtj, mut jtr) = (DMatrix::zeros(6, 6), DVector::zeros(6));
    let mut ss = |q: &DVector<f64>| prob.normal_equations(q, &mut jtj, &mut jtr).ok();
    let (Some(s0), Some(sp), Some(sm)) = (
        ss(&p),
        ss(&(&p + &w * (3.0 * sw))),
        ss(&(&p - &w * (3.0 * sw))),
    ) else {
        return 1.0;
    };
    let rise = ((sp - s0).min(sm - s0) / s2).max(f64::MIN_POSITIVE);
    (3.0 / rise.sqrt()).clamp(1.0, 1e6)
}

/// The free fit with its σ scaled by `f` and its conditioning divided by
/// it, or, where `held_fits` (the held-scale fit, which the data do not
/// reject, lies outside the free fit's σ), the refusal where that
/// conditioning is below the threshold: [`ScaleMode::Auto`] then holds the
/// scale. Without that, holding the scale could trade a σ too small for a
/// bias the held fit's σ does not state (a 3 % isotropic soft iron that the
/// data determine), and the free fit is kept with its σ widened.
fn finish_widening(
    mut free: JointFit,
    f: f64,
    held_fits: bool,
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    if !(f > 1.0 && f.is_finite()) {
        return Ok(free);
    }
    let conditioning = free.conditioning / f;
    if held_fits && conditioning < opts.min_conditioning {
        return Err(FitError::Unobservable {
            reason: format!(
                "hard and soft iron are not determined by F and dip at this attitude (the \
                 likelihood is {f:.1} times wider than the free fit's σ along its weakest \
                 combination: sensitivity {conditioning:.1e} < {:.1e}); this happens when the \
                 tool axis lies near the plane of the field and magnetic east",
                opts.min_conditioning
            ),
        });
    }
    free.sigma_hard_iron_nt *= f;
    for s in &mut free.sigma_correction_xy {
        *s *= f;
    }
    free.conditioning = conditioning;
    Ok(free)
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
        held_scale_share: [0.0; 6],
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

/// Adds the held scale's prior (`scale_sigma`, a fraction) to a held-scale
/// fit's covariance as a consider parameter: `Σ += s sᵀ` with
/// `s = (∂p/∂iso) σ_iso`, `σ_iso = scale_sigma · F` (the isotropic part of
/// `C − I` in nT at the field scale, as the solver holds it). `∂p/∂iso`
/// from the normal equations at the solution: with the five fitted
/// parameters `q` (`p = T q + iso·u`, `u` the isotropic direction),
/// `∂q/∂iso = −(TᵀGT)⁻¹ TᵀG u` where `G = JᵀJ` of all six parameters, so
/// that the residuals stay at their minimum to first order.
///
/// With `beyond_linear` the share is then widened as
/// [`held_share_beyond_linear`] does (fits without `full_report` leave that
/// to [`complete_report`]).
fn add_scale_prior(
    fit: &mut JointFit,
    pts: &Points,
    reference: &Reference,
    opts: &JointOptions,
    beyond_linear: bool,
) -> Result<(), FitError> {
    let scale_sigma = opts.scale_sigma;
    if scale_sigma == 0.0 {
        return Ok(());
    }
    let f_nt = reference.total_nt();
    let c = &fit.correction_xy;
    let b = &fit.hard_iron;
    let p = DVector::from_vec(vec![
        b.x,
        b.y,
        b.z,
        (c[(0, 0)] - 1.0) * f_nt,
        c[(0, 1)] * f_nt,
        (c[(1, 1)] - 1.0) * f_nt,
    ]);
    let full = Problem::new(pts, reference, None);
    let mut g = DMatrix::<f64>::zeros(6, 6);
    let mut jtr = DVector::<f64>::zeros(6);
    full.normal_equations(&p, &mut g, &mut jtr)?;
    let mut t = DMatrix::<f64>::zeros(6, 5);
    for k in 0..3 {
        t[(k, k)] = 1.0;
    }
    t[(3, 3)] = 1.0;
    t[(5, 3)] = -1.0;
    t[(4, 4)] = 1.0;
    let u = DVector::from_vec(vec![0.0, 0.0, 0.0, 1.0, 0.0, 1.0]);
    let a = t.transpose() * &g * &t;
    let rhs = -(t.transpose() * &g * &u);
    let Some(dq) = a.cholesky().map(|ch| ch.solve(&rhs)) else {
        return Err(FitError::Solver(
            "held-scale normal equations not positive definite".into(),
        ));
    };
    let dp = &t * dq + u;
    let s_iso = scale_sigma * f_nt;
    let k = 1.0 / f_nt;
    let mut share: [f64; 6] = std::array::from_fn(|i| dp[i] * s_iso * if i < 3 { 1.0 } else { k });
    if beyond_linear {
        widen_share_beyond_linear(&mut share, fit, pts, reference, opts, s_iso);
    }
    if !share.iter().all(|v| v.is_finite()) {
        return Err(FitError::NonFinite {
            what: "held-scale prior share".into(),
        });
    }
    set_held_share(fit, share);
    Ok(())
}

/// Replaces the held scale's share in `fit`'s covariance by `share`: the
/// fit's own covariance (the stated one less the present share's outer
/// product) plus `share shareᵀ`.
fn set_held_share(fit: &mut JointFit, share: [f64; 6]) {
    let sd0 = fit.sigmas();
    let old = fit.held_scale_share;
    let cov = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
        fit.correlation[(i, j)] * sd0[i] * sd0[j] - old[i] * old[j] + share[i] * share[j]
    });
    let sd: [f64; 6] = std::array::from_fn(|i| cov[(i, i)].max(0.0).sqrt());
    fit.correlation = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
        let den = sd[i] * sd[j];
        if den > 0.0 { cov[(i, j)] / den } else { 0.0 }
    });
    fit.sigma_hard_iron_nt = Vector3::new(sd[0], sd[1], sd[2]);
    fit.sigma_correction_xy = [sd[3], sd[4], sd[5]];
    fit.held_scale_share = share;
}

/// A held-scale fit's share of the scale prior widened beyond linear
/// ([`widen_share_beyond_linear`]), for fits made without `full_report`
/// (the robust loop's refits) once their report is completed. Other fits
/// are left as they are.
pub(super) fn held_share_beyond_linear(
    fit: &mut JointFit,
    pts: &Points,
    reference: &Reference,
    opts: &JointOptions,
) {
    if !fit.scale_fixed || !(opts.scale_sigma > 0.0) {
        return;
    }
    let mut share = fit.held_scale_share;
    widen_share_beyond_linear(
        &mut share,
        fit,
        pts,
        reference,
        opts,
        opts.scale_sigma * reference.total_nt(),
    );
    if share.iter().all(|v| v.is_finite()) {
        set_held_share(fit, share);
    }
}

/// The held scale's share beyond linear: each parameter's share is at
/// least its change over `k` when the held isotropic part moves by
/// `±k·s_iso` (`k` = 1 … 4; the other five refitted), so that a scale
/// error within 4σ of the prior moves it by at most 4 of these σ. Near
/// horizontal the held bz is far from linear in the scale (I = 88°,
/// east–west: errors to 6.6σ of the linear share over 100 draws of the
/// prior; to 4.2σ with `k` ≤ 3, on a draw 2.9σ out in S, 3.2σ in C = S⁻¹,
/// which the prior is applied to). Refits that fail are skipped.
fn widen_share_beyond_linear(
    share: &mut [f64; 6],
    fit: &JointFit,
    pts: &Points,
    reference: &Reference,
    opts: &JointOptions,
    s_iso: f64,
) {
    let f_nt = reference.total_nt();
    let iso = 0.5 * (fit.correction_xy[(0, 0)] + fit.correction_xy[(1, 1)] - 2.0) * f_nt;
    let check = JointOptions {
        min_conditioning: 0.0,
        ..*opts
    };
    let start = JointInit {
        correction_xy: fit.correction_xy,
        hard_iron: fit.hard_iron,
    };
    let own = fit.parameters();
    for k in [1.0, 2.0, 3.0, 4.0] {
        // The scale stays positive.
        if k * s_iso >= 0.5 * f_nt {
            break;
        }
        for side in [1.0, -1.0] {
            let mut vb = Some(fit.v_before);
            let Ok(r) = solve_mode(
                pts,
                reference,
                &start,
                &check,
                Some(iso + side * k * s_iso),
                &mut vb,
                false,
            ) else {
                continue;
            };
            let moved = r.parameters();
            for i in 0..6 {
                let d = (moved[i] - own[i]).abs() / k;
                if d.is_finite() && d > share[i].abs() {
                    share[i] = d.copysign(share[i]);
                }
            }
        }
    }
}

/// Fills [`JointFit::v_before`] and the RMS fields of a fit made by
/// [`fit_joint_impl`] without `full_report` on the same `samples`, `mask`
/// and `opts`, and widens a held scale's share beyond linear
/// ([`held_share_beyond_linear`]): bit-identical to what [`fit_joint`]
/// reports.
pub(crate) fn complete_report(
    fit: &mut JointFit,
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    opts: &JointOptions,
) -> Result<(), FitError> {
    let pts = prepare(samples, mask)?;
    fit.v_before = v_before(&pts, reference)?;
    fill_rms(fit, &pts, reference);
    held_share_beyond_linear(fit, &pts, reference, opts);
    Ok(())
}

/// [`complete_report`] of the last [`fit_joint_refit`] made with `cache`,
/// which must be `fit` on `mask`: its points are reused and its light
/// ellipse completed. (When `mask` is not that fit's, only
/// [`complete_report`] is done.)
pub(crate) fn complete_report_cached(
    fit: &mut JointFit,
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
    opts: &JointOptions,
    cache: &RefitCache,
) -> Result<(), FitError> {
    if cache.mask.as_slice() != mask {
        return complete_report(fit, samples, Some(mask), reference, opts);
    }
    if let (Some(e), Some(shape)) = (fit.ellipse.as_mut(), cache.shape.as_ref()) {
        finish_ellipse_samples(e, shape, samples, Some(mask));
    }
    fit.v_before = v_before(&cache.pts, reference)?;
    fill_rms(fit, &cache.pts, reference);
    held_share_beyond_linear(fit, &cache.pts, reference, opts);
    Ok(())
}
