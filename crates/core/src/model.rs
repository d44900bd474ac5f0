use crate::{Reference, Sample};
use nalgebra::{Matrix3, Vector3};

/// The true attitude of a tool: the input of the forward model.
///
/// ```
/// use magfix_core::TrueAttitude;
/// let t = TrueAttitude { inc_deg: 90.0, azi_deg: 90.0, gtf_deg: 0.0 };
/// assert_eq!(t.azi_deg, 90.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrueAttitude {
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Magnetic azimuth, degrees.
    pub azi_deg: f64,
    /// Gravity toolface, degrees.
    pub gtf_deg: f64,
}

/// Forward model: the ideal readings of a tool at `att` in the field
/// `reference`, with gravity magnitude `g_mag` (1.0 for g, [`G_STANDARD`](crate::G_STANDARD) for
/// m/s²). Exactly the formulas of the conventions.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, G_STANDARD};
/// let r = Reference::new(50_000.0, 72.0).unwrap();
/// let s = forward(&TrueAttitude { inc_deg: 60.0, azi_deg: 79.0, gtf_deg: 30.0 }, &r, G_STANDARD);
/// assert!((s.b.x - -6718.952).abs() < 1e-3);
/// assert!((s.g.y - -7.354988).abs() < 1e-6);
/// ```
pub fn forward(att: &TrueAttitude, reference: &Reference, g_mag: f64) -> Sample {
    let (si, ci) = att.inc_deg.to_radians().sin_cos();
    let (sa, ca) = att.azi_deg.to_radians().sin_cos();
    let (st, ct) = att.gtf_deg.to_radians().sin_cos();
    let bh = reference.bh_nt();
    let bv = reference.bv_nt();
    let g = Vector3::new(-g_mag * si * st, -g_mag * si * ct, g_mag * ci);
    let b = Vector3::new(
        bh * (ci * ca * st + sa * ct) - bv * si * st,
        bh * (ci * ca * ct - sa * st) - bv * si * ct,
        bh * si * ca + bv * ci,
    );
    Sample { g, b }
}

/// Interference fixed in the tool frame: `B_measured = S (B_true + b)`.
///
/// `hard_iron` is `b` (nT: x, y radial, z axial); `soft_iron` is `S`
/// (scale, cross-axis; identity when absent). Noise is not part of this
/// deterministic model: simulators add it.
///
/// ```
/// use magfix_core::{Interference, Matrix3, Vector3};
/// let i = Interference::new(Vector3::new(100.0, -50.0, 800.0), Matrix3::identity());
/// let truth = Vector3::new(1000.0, 2000.0, 40_000.0);
/// let meas = i.apply(&truth);
/// assert_eq!(meas, Vector3::new(1100.0, 1950.0, 40_800.0));
/// assert_eq!(i.remove(&meas), Some(truth));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interference {
    /// Hard-iron offset `b`, nT.
    pub hard_iron: Vector3<f64>,
    /// Soft-iron matrix `S`.
    pub soft_iron: Matrix3<f64>,
}

impl Default for Interference {
    fn default() -> Self {
        Self::none()
    }
}

impl Interference {
    /// Interference from its two parts.
    ///
    /// ```
    /// # use magfix_core::{Interference, Matrix3, Vector3};
    /// let i = Interference::new(Vector3::zeros(), Matrix3::identity());
    /// assert_eq!(i, Interference::none());
    /// ```
    pub fn new(hard_iron: Vector3<f64>, soft_iron: Matrix3<f64>) -> Self {
        Self {
            hard_iron,
            soft_iron,
        }
    }

    /// No interference: zero offset, identity matrix.
    ///
    /// ```
    /// # use magfix_core::{Interference, Vector3};
    /// assert_eq!(Interference::none().apply(&Vector3::x()), Vector3::x());
    /// ```
    pub fn none() -> Self {
        Self {
            hard_iron: Vector3::zeros(),
            soft_iron: Matrix3::identity(),
        }
    }

    /// The measured field for a true field: `S (B_true + b)`.
    ///
    /// ```
    /// # use magfix_core::{Interference, Matrix3, Vector3};
    /// let i = Interference::new(Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(1.01, 0.99, 1.0)));
    /// assert!((i.apply(&Vector3::new(100.0, 100.0, 0.0)).x - 101.0).abs() < 1e-12);
    /// ```
    pub fn apply(&self, b_true: &Vector3<f64>) -> Vector3<f64> {
        self.soft_iron * (b_true + self.hard_iron)
    }

    /// The true field for a measured one: `S⁻¹ B_measured − b`; `None` when `S`
    /// is singular.
    ///
    /// ```
    /// # use magfix_core::{Interference, Matrix3, Vector3};
    /// let i = Interference::new(Vector3::zeros(), Matrix3::zeros());
    /// assert_eq!(i.remove(&Vector3::x()), None);
    /// ```
    pub fn remove(&self, b_meas: &Vector3<f64>) -> Option<Vector3<f64>> {
        self.soft_iron
            .try_inverse()
            .map(|inv| inv * b_meas - self.hard_iron)
    }
}
