//! The sensor errors of a simulation: hard and soft iron, noise, spikes
//! and bursts ([`ErrorSpec`]).

use crate::error::{SimError, invalid, within};
use crate::limits::*;
use magfix_core::Matrix3;
use serde::Serialize;

/// Hard iron (tool-frame offset `b`), fixed or drawn per group.
///
/// ```
/// use magfix_sim::HardIronSpec;
/// let h = HardIronSpec::Fixed([100.0, -50.0, 600.0]);
/// assert!(matches!(h, HardIronSpec::Fixed(_)));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HardIronSpec {
    /// The same x, y, z offset (nT) for every group.
    Fixed([f64; 3]),
    /// Drawn per group: x, y uniform in [−radial_max, radial_max], z uniform
    /// in [axial_min, axial_max] (nT).
    Random {
        /// Largest |x|, |y|, nT.
        radial_max_nt: f64,
        /// Smallest axial offset, nT.
        axial_min_nt: f64,
        /// Largest axial offset, nT.
        axial_max_nt: f64,
    },
}

/// The injected errors: interference, sensor noise and outliers.
///
/// ```
/// use magfix_sim::ErrorSpec;
/// let clean = ErrorSpec::none();
/// assert_eq!(clean.noise_nt, 0.0);
/// assert_eq!(ErrorSpec::default().soft_iron_scale, [1.01, 0.99]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorSpec {
    /// Hard iron.
    pub hard_iron: HardIronSpec,
    /// Soft iron x and y scale factors (1 = none).
    pub soft_iron_scale: [f64; 2],
    /// Soft iron x–y cross-coupling (symmetric off-diagonal of `S`).
    pub soft_iron_cross: f64,
    /// Magnetometer noise σ per axis, nT.
    pub noise_nt: f64,
    /// Accelerometer noise σ per axis, in g (scaled for m/s²).
    pub noise_g: f64,
    /// Fraction of samples with a spike, in [0, 1].
    pub spike_fraction: f64,
    /// Spike magnitude range, nT (uniform; direction uniform on the sphere).
    pub spike_nt: [f64; 2],
    /// Number of bursts.
    pub bursts: usize,
    /// Consecutive samples per burst (within one group).
    pub burst_len: usize,
    /// Burst magnitude range, nT (one offset per burst).
    pub burst_nt: [f64; 2],
}

impl Default for ErrorSpec {
    /// A magnetised BHA with mild soft iron, realistic noise, 0.6 % spikes and
    /// one burst of 6 samples.
    fn default() -> Self {
        Self {
            hard_iron: HardIronSpec::Fixed([120.0, -80.0, 650.0]),
            soft_iron_scale: [1.01, 0.99],
            soft_iron_cross: 0.004,
            noise_nt: 25.0,
            noise_g: 0.0005,
            spike_fraction: 0.006,
            spike_nt: [800.0, 4000.0],
            bursts: 1,
            burst_len: 6,
            burst_nt: [500.0, 2500.0],
        }
    }
}

impl ErrorSpec {
    /// No interference, noise or outliers at all.
    ///
    /// ```
    /// # use magfix_sim::ErrorSpec;
    /// assert_eq!(ErrorSpec::none().bursts, 0);
    /// ```
    pub fn none() -> Self {
        Self {
            hard_iron: HardIronSpec::Fixed([0.0; 3]),
            soft_iron_scale: [1.0, 1.0],
            soft_iron_cross: 0.0,
            noise_nt: 0.0,
            noise_g: 0.0,
            spike_fraction: 0.0,
            spike_nt: [0.0, 0.0],
            bursts: 0,
            burst_len: 1,
            burst_nt: [0.0, 0.0],
        }
    }

    pub(crate) fn validate(&self) -> Result<(), SimError> {
        let offsets = |name: &str, v: &[f64]| -> Result<(), SimError> {
            if v.iter().all(|x| x.abs() <= MAX_OFFSET_NT) {
                Ok(())
            } else {
                invalid(format!(
                    "{name} must be finite and within ±{MAX_OFFSET_NT} nT, got {v:?}"
                ))
            }
        };
        match self.hard_iron {
            HardIronSpec::Fixed(h) => offsets("hard iron", &h)?,
            HardIronSpec::Random {
                radial_max_nt,
                axial_min_nt,
                axial_max_nt,
            } => {
                offsets(
                    "hard iron ranges",
                    &[radial_max_nt, axial_min_nt, axial_max_nt],
                )?;
                if !(radial_max_nt >= 0.0 && axial_min_nt <= axial_max_nt) {
                    return invalid("hard iron ranges: need radial max >= 0 and axial min <= max");
                }
            }
        }
        let (lo, hi) = SOFT_IRON_SCALE;
        for s in self.soft_iron_scale {
            within("soft iron scale factor", s, lo, hi)?;
        }
        within(
            "soft iron cross-coupling",
            self.soft_iron_cross,
            -MAX_SOFT_IRON_CROSS,
            MAX_SOFT_IRON_CROSS,
        )?;
        let [sx, sy] = self.soft_iron_scale;
        if sx * sy - self.soft_iron_cross * self.soft_iron_cross <= 0.0 {
            return invalid(
                "soft iron matrix must be invertible and orientation-preserving (sx·sy > cross²)",
            );
        }
        within("magnetometer noise", self.noise_nt, 0.0, MAX_NOISE_NT)?;
        within("accelerometer noise", self.noise_g, 0.0, MAX_NOISE_G)?;
        within("spike fraction", self.spike_fraction, 0.0, 1.0)?;
        for (name, r) in [
            ("spike magnitude", self.spike_nt),
            ("burst magnitude", self.burst_nt),
        ] {
            offsets(name, &r)?;
            if !(r[0] >= 0.0 && r[0] <= r[1]) {
                return invalid(format!(
                    "{name} range must satisfy 0 <= min <= max, got {}..{}",
                    r[0], r[1]
                ));
            }
        }
        if self.bursts > 0 && self.burst_len == 0 {
            return invalid("burst length must be at least 1");
        }
        Ok(())
    }

    pub(crate) fn soft_iron(&self) -> Matrix3<f64> {
        let [sx, sy] = self.soft_iron_scale;
        let c = self.soft_iron_cross;
        Matrix3::new(sx, c, 0.0, c, sy, 0.0, 0.0, 0.0, 1.0)
    }
}
