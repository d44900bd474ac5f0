use crate::CoreError;
use nalgebra::Vector3;

/// Default inclination (degrees) below which — or above 180° minus which — the
/// magnetic azimuth is reported as undefined.
///
/// At 0.25° the horizontal part of gravity is 4.4 mg: a 1 mg accelerometer
/// error already moves the azimuth by ~13°, so a number there would be noise
/// presented as a measurement. Callers can choose another threshold with
/// [`attitude_with`].
///
/// ```
/// use magfix_core::{attitude, forward, Reference, TrueAttitude, DEFAULT_MIN_INC_DEG};
/// let r = Reference::new(50_000.0, 72.0)?;
/// let at = |inc_deg: f64| {
///     let s = forward(&TrueAttitude { inc_deg, azi_deg: 79.0, gtf_deg: 30.0 }, &r, 1.0);
///     attitude(&s.g, &s.b)
/// };
/// assert_eq!(DEFAULT_MIN_INC_DEG, 0.25);
/// assert_eq!(at(0.2)?.azi_deg, None);
/// assert!((at(0.3)?.azi_deg.unwrap() - 79.0).abs() < 1e-6);
/// assert_eq!(at(179.8)?.azi_deg, None); // near vertical up hole too
/// assert!(at(179.7)?.azi_deg.is_some());
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
pub const DEFAULT_MIN_INC_DEG: f64 = 0.25;

/// Attitude of the tool computed from one sample.
///
/// ```
/// use magfix_core::{attitude, Vector3};
/// // A vertical tool: inclination 0, azimuth undefined.
/// let a = attitude(&Vector3::new(0.0, 0.0, 1.0), &Vector3::new(20_000.0, 0.0, 45_000.0))?;
/// assert_eq!(a.inc_deg, 0.0);
/// assert!(a.azi_deg.is_none());
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Attitude {
    /// Inclination, degrees in [0, 180].
    pub inc_deg: f64,
    /// Magnetic azimuth, degrees in [0, 360); `None` when the inclination is
    /// below the threshold (vertical tool: azimuth undefined).
    pub azi_deg: Option<f64>,
    /// Gravity toolface, degrees in [0, 360), clockwise looking downhole from
    /// the high side. Undefined for an exactly vertical tool, where it is 0;
    /// near vertical use the magnetic toolface.
    pub gtf_deg: f64,
    /// Magnetic toolface, degrees in [0, 360) (meaningful at low inclination).
    pub mtf_deg: f64,
}

/// QC quantities of one sample: field magnitudes and the components of B
/// along and across gravity.
///
/// ```
/// use magfix_core::{field_components, Vector3};
/// let f = field_components(&Vector3::new(0.0, 0.0, 1.0), &Vector3::new(30_000.0, 0.0, 40_000.0))?;
/// assert_eq!(f.b_total, 50_000.0);
/// assert_eq!(f.bv, 40_000.0);
/// assert!((f.bh - 30_000.0).abs() < 1e-9);
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FieldComponents {
    /// |G| in the unit of the input.
    pub g_total: f64,
    /// |B|, nT.
    pub b_total: f64,
    /// Vertical component of B (positive down), nT.
    pub bv: f64,
    /// Horizontal component of B, nT.
    pub bh: f64,
    /// Dip angle, degrees, positive down.
    pub dip_deg: f64,
}

/// Wraps an angle in degrees to [0, 360).
///
/// ```
/// use magfix_core::wrap_deg;
/// assert_eq!(wrap_deg(-90.0), 270.0);
/// assert_eq!(wrap_deg(720.0), 0.0);
/// assert_eq!(wrap_deg(-1e-15), 0.0);
/// ```
#[inline]
pub fn wrap_deg(x: f64) -> f64 {
    let w = x.rem_euclid(360.0);
    if w >= 360.0 { 0.0 } else { w }
}

#[inline]
fn check(g: &Vector3<f64>, b: &Vector3<f64>) -> Result<(), CoreError> {
    if !g.iter().all(|v| v.is_finite()) {
        return Err(CoreError::NonFinite { what: "G" });
    }
    if !b.iter().all(|v| v.is_finite()) {
        return Err(CoreError::NonFinite { what: "B" });
    }
    if g.x == 0.0 && g.y == 0.0 && g.z == 0.0 {
        return Err(CoreError::ZeroGravity);
    }
    Ok(())
}

/// Magnetic azimuth in degrees [0, 360) by the formula of the conventions,
/// without any inclination threshold; `None` when gravity has no cross-axial
/// part (exactly vertical) or an input is not finite.
///
/// `A = atan2(G (Gx By − Gy Bx), Bz (Gx² + Gy²) − Gz (Gx Bx + Gy By))`
///
/// ```
/// use magfix_core::{azimuth_deg, Vector3};
/// let g = Vector3::new(-0.433013, -0.75, 0.5);
/// let b = Vector3::new(-6718.952, -41971.515, 26329.595);
/// assert!((azimuth_deg(&g, &b).unwrap() - 79.0).abs() < 1e-3);
/// ```
#[inline]
pub fn azimuth_deg(g: &Vector3<f64>, b: &Vector3<f64>) -> Option<f64> {
    let gxy2 = g.x * g.x + g.y * g.y;
    if gxy2 == 0.0 || !gxy2.is_finite() {
        return None;
    }
    let gn = g.norm();
    let num = gn * (g.x * b.y - g.y * b.x);
    let den = b.z * gxy2 - g.z * (g.x * b.x + g.y * b.y);
    let a = num.atan2(den).to_degrees();
    a.is_finite().then(|| wrap_deg(a))
}

/// Attitude with the default azimuth threshold [`DEFAULT_MIN_INC_DEG`].
///
/// Errors: non-finite components, or a gravity vector of zero length.
///
/// ```
/// use magfix_core::{attitude, Vector3};
/// assert!(attitude(&Vector3::zeros(), &Vector3::x()).is_err());
/// ```
#[inline]
pub fn attitude(g: &Vector3<f64>, b: &Vector3<f64>) -> Result<Attitude, CoreError> {
    attitude_with(g, b, DEFAULT_MIN_INC_DEG)
}

/// Attitude with a chosen inclination threshold (degrees) below which (and
/// above 180° minus which) the azimuth is `None`.
///
/// ```
/// use magfix_core::{attitude_with, Vector3};
/// let g = Vector3::new(0.0, -(1.0f64.to_radians().sin()), 1.0f64.to_radians().cos());
/// let b = Vector3::new(0.0, 15_000.0, 45_000.0);
/// assert!(attitude_with(&g, &b, 0.5)?.azi_deg.is_some());
/// assert!(attitude_with(&g, &b, 2.0)?.azi_deg.is_none());
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
#[inline]
pub fn attitude_with(
    g: &Vector3<f64>,
    b: &Vector3<f64>,
    min_inc_deg: f64,
) -> Result<Attitude, CoreError> {
    check(g, b)?;
    let (inc_deg, gtf_deg) = tilt_unchecked(g);
    let azi_deg = if azimuth_defined(inc_deg, min_inc_deg) {
        azimuth_deg(g, b)
    } else {
        None
    };
    let gn = g.norm();
    let bv = (g.x * b.x + g.y * b.y + g.z * b.z) / gn;
    let hx = b.x - bv * g.x / gn;
    let hy = b.y - bv * g.y / gn;
    let mtf_deg = wrap_deg(hx.atan2(hy).to_degrees());
    Ok(Attitude {
        inc_deg,
        azi_deg,
        gtf_deg,
        mtf_deg,
    })
}

/// Inclination and gravity toolface (degrees) of a finite, non-zero G.
#[inline]
fn tilt_unchecked(g: &Vector3<f64>) -> (f64, f64) {
    let gxy = (g.x * g.x + g.y * g.y).sqrt();
    let inc_deg = gxy.atan2(g.z).to_degrees();
    // `0.0 - x` (not `-x`) keeps an exact zero positive: an exactly vertical
    // tool gets toolface 0, not atan2(−0, −0) = −180°.
    let gtf_deg = wrap_deg((0.0 - g.x).atan2(0.0 - g.y).to_degrees());
    (inc_deg, gtf_deg)
}

/// Whether the azimuth is defined at this inclination for a threshold
/// (strictly inside `[min, 180 − min]`, as [`attitude_with`] decides).
///
/// ```
/// use magfix_core::azimuth_defined;
/// assert!(!azimuth_defined(0.1, 0.25));
/// assert!(azimuth_defined(0.25, 0.25));
/// assert!(!azimuth_defined(179.9, 0.25));
/// ```
#[inline]
pub fn azimuth_defined(inc_deg: f64, min_inc_deg: f64) -> bool {
    !(inc_deg < min_inc_deg || inc_deg > 180.0 - min_inc_deg)
}

/// Inclination and gravity toolface, degrees, from G alone — the part of
/// [`attitude_with`] that does not depend on B (for callers that need the
/// azimuth of several B vectors at one G).
///
/// Errors: non-finite components, or zero G.
///
/// ```
/// use magfix_core::{tilt, Vector3};
/// let (inc, gtf) = tilt(&Vector3::new(-0.5, 0.0, 0.8660254037844386))?;
/// assert!((inc - 30.0).abs() < 1e-9 && (gtf - 90.0).abs() < 1e-9);
/// assert!(tilt(&Vector3::zeros()).is_err());
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
#[inline]
pub fn tilt(g: &Vector3<f64>) -> Result<(f64, f64), CoreError> {
    check(g, &Vector3::zeros())?;
    Ok(tilt_unchecked(g))
}

/// QC quantities (G-total, B-total, Bv, Bh, dip) of one sample.
///
/// Errors: non-finite components, zero gravity, or a zero magnetic vector
/// (dip undefined).
///
/// ```
/// use magfix_core::{field_components, Vector3};
/// assert!(field_components(&Vector3::z(), &Vector3::zeros()).is_err());
/// ```
#[inline]
pub fn field_components(g: &Vector3<f64>, b: &Vector3<f64>) -> Result<FieldComponents, CoreError> {
    check(g, b)?;
    let g_total = g.norm();
    let b_total = b.norm();
    if b_total == 0.0 {
        return Err(CoreError::ZeroField);
    }
    let bv = g.dot(b) / g_total;
    let bh = (b_total * b_total - bv * bv).max(0.0).sqrt();
    let dip_deg = (bv / b_total).clamp(-1.0, 1.0).asin().to_degrees();
    Ok(FieldComponents {
        g_total,
        b_total,
        bv,
        bh,
        dip_deg,
    })
}
