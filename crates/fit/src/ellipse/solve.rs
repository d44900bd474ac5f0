//! The Halíř–Flusser fit of the x–y readings and its finish (centre,
//! axes, residuals, σ), from points or from samples with a mask.

use super::checks::{
    EllipseChecks, EllipseRejection, GapSource, MIN_ELLIPSE_POINTS, MIN_NORMALISED_DISCRIMINANT,
};
use super::gaps::{GapAccumulator, gravity_toolface_deg, largest_toolface_gap_deg};
use super::mask::{check_mask, is_used};
use super::result::EllipseFit;
use crate::FitError;
use magfix_core::Sample;
use nalgebra::{Matrix2, Matrix3, SMatrix, SymmetricEigen, Vector3};

pub(super) fn not_ellipse(d: f64, detail: &'static str) -> FitError {
    FitError::Ellipse(EllipseRejection::NotAnEllipse {
        normalised_discriminant: d,
        detail,
    })
}

/// The fit proper, over any re-iterable source of points (three passes).
/// `gravity_gap`: coverage from gravity toolface, when known. With `light`
/// and `gravity_gap`, pass 3 is skipped (its fields NaN) and the shape it
/// needs is returned for [`finish`].
pub(super) fn fit_core<I, F>(
    points: F,
    gravity_gap: Option<f64>,
    light: bool,
) -> Result<(EllipseFit, Option<Shape>), FitError>
where
    F: Fn() -> I,
    I: Iterator<Item = [f64; 2]>,
{
    // Pass 1: count and mean.
    let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
    for p in points() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(FitError::NonFinite {
                what: "ellipse point (Bx, By)".into(),
            });
        }
        n += 1;
        sx += p[0];
        sy += p[1];
    }
    if n < MIN_ELLIPSE_POINTS {
        return Err(FitError::Ellipse(EllipseRejection::TooFewPoints {
            n,
            min: MIN_ELLIPSE_POINTS,
        }));
    }
    let nf = n as f64;
    let (mx, my) = (sx / nf, sy / nf);

    // Pass 2: centred moments Σ dxⁱ dyʲ, i + j ≤ 4 (unscaled; scaled after).
    let mut m = [0.0f64; 15];
    for p in points() {
        let (x, y) = (p[0] - mx, p[1] - my);
        let (x2, y2, xy) = (x * x, y * y, x * y);
        m[0] += x;
        m[1] += y;
        m[2] += x2;
        m[3] += xy;
        m[4] += y2;
        m[5] += x2 * x;
        m[6] += x2 * y;
        m[7] += x * y2;
        m[8] += y2 * y;
        m[9] += x2 * x2;
        m[10] += x2 * xy;
        m[11] += x2 * y2;
        m[12] += xy * y2;
        m[13] += y2 * y2;
    }
    let s = ((m[2] + m[4]) / nf).sqrt();
    if !(s.is_finite() && s > 0.0) {
        return Err(not_ellipse(0.0, "all points coincide"));
    }
    // Scale: a moment of order k is divided by sᵏ.
    let order = [1, 1, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4];
    for (v, k) in m.iter_mut().zip(order) {
        *v /= s.powi(k);
    }
    let [
        m10,
        m01,
        m20,
        m11,
        m02,
        m30,
        m21,
        m12,
        m03,
        m40,
        m31,
        m22,
        m13,
        m04,
        _,
    ] = m;
    let s1 = Matrix3::new(m40, m31, m22, m31, m22, m13, m22, m13, m04);
    let s2 = Matrix3::new(m30, m21, m20, m21, m12, m11, m12, m03, m02);
    let s3 = Matrix3::new(m20, m11, m10, m11, m02, m01, m10, m01, nf);

    // Collinear points make S3 singular (x, y, 1 linearly dependent).
    let e3 = SymmetricEigen::new(s3).eigenvalues;
    let (lo3, hi3) = (e3.min(), e3.max());
    if !(lo3 > 1e-12 * hi3) {
        return Err(not_ellipse(0.0, "points are collinear"));
    }
    let Some(s3_chol) = s3.cholesky() else {
        return Err(not_ellipse(0.0, "points are collinear"));
    };
    let t = -s3_chol.solve(&s2.transpose());
    let mut mm = s1 + s2 * t;
    mm = (mm + mm.transpose()) * 0.5;
    // A tiny ridge keeps exact (noise-free) data, where M is singular,
    // factorisable; 1e-12·tr(M) is far below M's smallest eigenvalue for
    // any real noise level and moves the solution by ~1e-12 relative.
    let ridge = 1e-12 * mm.trace().abs().max(f64::MIN_POSITIVE);
    let mut reg = mm;
    for k in 0..3 {
        reg[(k, k)] += ridge;
    }
    let Some(chol) = reg.cholesky() else {
        return Err(not_ellipse(0.0, "scatter matrix not positive definite"));
    };
    let l = chol.l();
    let Some(linv) = l.try_inverse() else {
        return Err(not_ellipse(0.0, "scatter matrix singular"));
    };
    let c1 = Matrix3::new(0.0, 0.0, 2.0, 0.0, -1.0, 0.0, 2.0, 0.0, 0.0);
    let mut k = linv * c1 * linv.transpose();
    k = (k + k.transpose()) * 0.5;
    let eig = SymmetricEigen::new(k);
    let (imax, mu) =
        eig.eigenvalues
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (i, v)| if v > b.1 { (i, v) } else { b },
            );
    if !(mu > 0.0 && mu.is_finite()) {
        return Err(not_ellipse(0.0, "no elliptical solution"));
    }
    let y: Vector3<f64> = eig.eigenvectors.column(imax).into_owned();
    let mut a1 = linv.transpose() * y;
    if a1[0] + a1[2] < 0.0 {
        a1 = -a1;
    }
    let a2 = t * a1;
    let (ca, cb, cc, cd, ce, cf) = (a1[0], a1[1], a1[2], a2[0], a2[1], a2[2]);
    let tr = ca + cc;
    let disc = 4.0 * ca * cc - cb * cb;
    let ndisc = disc / (tr * tr);
    if !(ndisc > MIN_NORMALISED_DISCRIMINANT) {
        return Err(not_ellipse(
            if ndisc.is_finite() { ndisc } else { 0.0 },
            "conic is a parabola, hyperbola or line pair",
        ));
    }
    // Centre (scaled frame) and value of the conic there.
    let cxs = (-2.0 * cc * cd + cb * ce) / disc;
    let cys = (cb * cd - 2.0 * ca * ce) / disc;
    let f0 = cf + 0.5 * (cd * cxs + ce * cys);
    if !(f0 < 0.0) {
        return Err(not_ellipse(ndisc, "imaginary ellipse (no real points)"));
    }
    let ns = Matrix2::new(ca, 0.5 * cb, 0.5 * cb, cc) / (-f0);
    let (p, q, r) = (ns[(0, 0)], ns[(0, 1)], ns[(1, 1)]);
    let mean = 0.5 * (p + r);
    let dev = (0.25 * (p - r) * (p - r) + q * q).sqrt();
    let (l_small, l_big) = (mean - dev, mean + dev);
    if !(l_small > 0.0 && l_big.is_finite()) {
        return Err(not_ellipse(ndisc, "shape matrix not positive definite"));
    }
    let mut angle = 0.5 * (2.0 * q).atan2(p - r) + std::f64::consts::FRAC_PI_2;
    while angle > std::f64::consts::FRAC_PI_2 {
        angle -= std::f64::consts::PI;
    }
    while angle <= -std::f64::consts::FRAC_PI_2 {
        angle += std::f64::consts::PI;
    }

    let shape = Shape {
        mx,
        my,
        s,
        cxs,
        cys,
        p,
        q,
        r,
        l_big,
    };
    let mut fit = EllipseFit {
        centre: [mx + s * cxs, my + s * cys],
        semi_major_nt: s / l_small.sqrt(),
        semi_minor_nt: s / l_big.sqrt(),
        angle_rad: angle,
        rms_residual_nt: f64::NAN,
        centre_sigma_nt: [f64::NAN; 2],
        n,
        largest_gap_deg: gravity_gap.unwrap_or(f64::NAN),
        gap_source: GapSource::Gravity,
        normalised_discriminant: ndisc,
        form: ns / (s * s),
    };
    if light && gravity_gap.is_some() {
        return Ok((fit, Some(shape)));
    }
    finish(&mut fit, &shape, points(), gravity_gap);
    Ok((fit, None))
}

/// What pass 3 of [`fit_core`] needs of the fitted shape (scaled frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Shape {
    mx: f64,
    my: f64,
    s: f64,
    cxs: f64,
    cys: f64,
    p: f64,
    q: f64,
    r: f64,
    l_big: f64,
}

/// Pass 3 of [`fit_core`] over the same points: residuals, JᵀJ of the
/// linearised geometric fit in (cx, cy, N11, N12, N22) (scaled frame),
/// coverage about the centre when `gravity_gap` is `None`. Fills
/// [`EllipseFit::rms_residual_nt`], [`EllipseFit::centre_sigma_nt`] and
/// the coverage.
pub(super) fn finish(
    fit: &mut EllipseFit,
    shape: &Shape,
    points: impl Iterator<Item = [f64; 2]>,
    gravity_gap: Option<f64>,
) {
    let Shape {
        mx,
        my,
        s,
        cxs,
        cys,
        p,
        q,
        r,
        l_big,
    } = *shape;
    let (n, nf) = (fit.n, fit.n as f64);
    let mut ss = 0.0;
    let mut jtj = SMatrix::<f64, 5, 5>::zeros();
    let mut gaps = GapAccumulator::new();
    let need_gap = gravity_gap.is_none();
    for pt in points {
        let dx = (pt[0] - mx) / s - cxs;
        let dy = (pt[1] - my) / s - cys;
        let nx = p * dx + q * dy;
        let ny = q * dx + r * dy;
        let g = (nx * nx + ny * ny).sqrt();
        let qq = (dx * nx + dy * ny).max(0.0).sqrt();
        let d = if g > 0.0 {
            (qq - 1.0) * qq / g
        } else {
            -1.0 / l_big.sqrt()
        };
        ss += d * d;
        if g > 0.0 {
            let inv = 0.5 / g;
            let j = [
                -nx / g,
                -ny / g,
                dx * dx * inv,
                2.0 * dx * dy * inv,
                dy * dy * inv,
            ];
            for a in 0..5 {
                for b in a..5 {
                    jtj[(a, b)] += j[a] * j[b];
                }
            }
        }
        if need_gap && (dx != 0.0 || dy != 0.0) {
            gaps.push(dy.atan2(dx).to_degrees());
        }
    }
    for a in 0..5 {
        for b in 0..a {
            jtj[(a, b)] = jtj[(b, a)];
        }
    }
    let var = ss / (n - 5) as f64;
    let centre_sigma = match jtj.cholesky() {
        Some(ch) => {
            let cov = ch.inverse();
            [
                s * (var * cov[(0, 0)]).sqrt(),
                s * (var * cov[(1, 1)]).sqrt(),
            ]
        }
        None => [f64::INFINITY; 2],
    };
    let (largest_gap_deg, gap_source) = match gravity_gap {
        Some(g) => (g, GapSource::Gravity),
        None => (gaps.largest_gap_deg(), GapSource::Centre),
    };
    fit.rms_residual_nt = s * (ss / nf).sqrt();
    fit.centre_sigma_nt = centre_sigma;
    fit.largest_gap_deg = largest_gap_deg;
    fit.gap_source = gap_source;
}

/// Completes an ellipse fitted by [`fit_ellipse_samples_impl`] with
/// `light` (which returned `shape`), on the same samples and mask: the
/// fit [`fit_ellipse_samples`] gives, bit for bit.
pub(crate) fn finish_ellipse_samples(
    fit: &mut EllipseFit,
    shape: &Shape,
    samples: &[Sample],
    mask: Option<&[bool]>,
) {
    let points = samples
        .iter()
        .enumerate()
        .filter(move |(i, _)| is_used(mask, *i))
        .map(|(_, s)| [s.b.x, s.b.y]);
    let gap = fit.largest_gap_deg;
    finish(fit, shape, points, Some(gap));
}

/// Fits an ellipse to points (Bx, By), nT, without acceptance checks
/// beyond what the fit itself needs (≥ [`MIN_ELLIPSE_POINTS`] points, a
/// real ellipse). Coverage is measured about the fitted centre.
///
/// Errors: [`FitError::Ellipse`] with [`EllipseRejection::TooFewPoints`] or
/// [`EllipseRejection::NotAnEllipse`]; [`FitError::NonFinite`].
///
/// ```
/// use magfix_fit::{ellipse::{fit_ellipse, EllipseRejection}, FitError};
/// let line: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, 2.0 * k as f64]).collect();
/// assert!(matches!(fit_ellipse(&line),
///     Err(FitError::Ellipse(EllipseRejection::NotAnEllipse { .. }))));
/// ```
pub fn fit_ellipse(points: &[[f64; 2]]) -> Result<EllipseFit, FitError> {
    fit_core(|| points.iter().copied(), None, false).map(|(f, _)| f)
}

/// Fits an ellipse and applies `checks`. When `gtf_deg` (gravity toolface
/// per point, degrees) is given, coverage is taken from it and checked
/// *before* fitting; otherwise from the positions about the fitted centre.
///
/// Errors: as [`fit_ellipse`], plus [`FitError::Ellipse`] with the failed
/// check; [`FitError::Dimension`] when `gtf_deg` has another length.
///
/// ```
/// use magfix_fit::{ellipse::{fit_ellipse_checked, EllipseChecks, EllipseRejection}, FitError};
/// // Points only over 0–90° of toolface.
/// let tf: Vec<f64> = (0..19).map(|k| k as f64 * 5.0).collect();
/// let pts: Vec<[f64; 2]> = tf.iter().map(|t| { let u = t.to_radians(); [2e4 * u.sin(), 2e4 * u.cos()] }).collect();
/// let e = fit_ellipse_checked(&pts, Some(&tf), &EllipseChecks::default());
/// assert!(matches!(e, Err(FitError::Ellipse(EllipseRejection::ToolfaceCoverage { .. }))));
/// ```
pub fn fit_ellipse_checked(
    points: &[[f64; 2]],
    gtf_deg: Option<&[f64]>,
    checks: &EllipseChecks,
) -> Result<EllipseFit, FitError> {
    let min = checks.min_points.max(MIN_ELLIPSE_POINTS);
    if points.len() < min {
        return Err(FitError::Ellipse(EllipseRejection::TooFewPoints {
            n: points.len(),
            min,
        }));
    }
    let gap = match gtf_deg {
        Some(t) if t.len() != points.len() => {
            return Err(FitError::Dimension {
                what: "toolface angles".into(),
                expected: points.len(),
                got: t.len(),
            });
        }
        Some(t) => {
            let g = largest_toolface_gap_deg(t);
            pre_check_gap(g, checks)?;
            Some(g)
        }
        None => None,
    };
    let (fit, _) = fit_core(|| points.iter().copied(), gap, false)?;
    fit.check(checks)?;
    Ok(fit)
}

pub(super) fn pre_check_gap(gap: f64, checks: &EllipseChecks) -> Result<(), FitError> {
    if gap <= checks.max_gap_deg {
        Ok(())
    } else {
        Err(FitError::Ellipse(EllipseRejection::ToolfaceCoverage {
            largest_gap_deg: gap,
            max_gap_deg: checks.max_gap_deg,
            gap_source: GapSource::Gravity,
        }))
    }
}

/// Fits an ellipse to (Bx, By) of the samples selected by `mask` (all when
/// `None`) and applies `checks`. Coverage comes from the gravity toolface of
/// the samples (checked before fitting); when a sample is within
/// [`DEFAULT_MIN_INC_DEG`](magfix_core::DEFAULT_MIN_INC_DEG) of vertical, where toolface is undefined, from
/// the positions about the fitted centre instead.
///
/// Errors: as [`fit_ellipse_checked`]; [`FitError::Dimension`] for a mask
/// of the wrong length; [`FitError::NonFinite`] for a selected sample with
/// a non-finite B.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::ellipse::{fit_ellipse_samples, EllipseChecks, GapSource};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let s: Vec<_> = (0..72)
///     .map(|k| forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0, gtf_deg: 5.0 * k as f64 }, &r, 1.0))
///     .collect();
/// let f = fit_ellipse_samples(&s, None, &EllipseChecks::default())?;
/// assert_eq!(f.gap_source, GapSource::Gravity);
/// assert!(f.centre[0].abs() < 1e-6 && (f.axis_ratio() - 1.0).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_ellipse_samples(
    samples: &[Sample],
    mask: Option<&[bool]>,
    checks: &EllipseChecks,
) -> Result<EllipseFit, FitError> {
    fit_ellipse_samples_impl(samples, mask, checks, None, false).map(|(f, _)| f)
}

/// [`fit_ellipse_samples`]; `toolfaces`, when given, is
/// [`wrapped_toolfaces`] of `samples` (same result, without the per-sample
/// `atan2` and wrap). Its length must be that of `samples`. With `light`,
/// when the coverage comes from gravity, [`EllipseFit::rms_residual_nt`]
/// and [`EllipseFit::centre_sigma_nt`] are left NaN (a pass saved) and the
/// returned shape completes them ([`finish_ellipse_samples`]).
pub(crate) fn fit_ellipse_samples_impl(
    samples: &[Sample],
    mask: Option<&[bool]>,
    checks: &EllipseChecks,
    toolfaces: Option<&[f64]>,
    light: bool,
) -> Result<(EllipseFit, Option<Shape>), FitError> {
    check_mask(mask, samples.len())?;
    if let Some(t) = toolfaces {
        if t.len() != samples.len() {
            return Err(FitError::Dimension {
                what: "cached toolface angles".into(),
                expected: samples.len(),
                got: t.len(),
            });
        }
    }
    let used = || {
        samples
            .iter()
            .enumerate()
            .filter(move |(i, _)| is_used(mask, *i))
    };
    let n = used().count();
    let min = checks.min_points.max(MIN_ELLIPSE_POINTS);
    if n < min {
        return Err(FitError::Ellipse(EllipseRejection::TooFewPoints { n, min }));
    }
    let mut acc = GapAccumulator::new();
    let mut all_defined = true;
    match toolfaces {
        Some(tf) => {
            for (i, _) in used() {
                // NaN exactly where `gravity_toolface_deg` is `None`.
                let a = tf.get(i).copied().unwrap_or(f64::NAN);
                if a.is_nan() {
                    all_defined = false;
                    break;
                }
                acc.push_wrapped(a);
            }
        }
        None => {
            for (_, s) in used() {
                match gravity_toolface_deg(s) {
                    Some(t) => acc.push(t),
                    None => {
                        all_defined = false;
                        break;
                    }
                }
            }
        }
    }
    let gap = all_defined.then(|| acc.largest_gap_deg());
    if let Some(g) = gap {
        pre_check_gap(g, checks)?;
    }
    let (fit, shape) = fit_core(|| used().map(|(_, s)| [s.b.x, s.b.y]), gap, light)?;
    fit.check(checks)?;
    Ok((fit, shape))
}
