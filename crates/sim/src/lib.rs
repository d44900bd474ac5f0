//! Synthetic surveys with known truth (see `magfix simulate`).
//!
//! Two geometries:
//! - [`simulate_rotation`]: the source paper's bench experiment — a fixed
//!   inclination, one group per magnetic azimuth, the toolface swept through
//!   360° in steps, several samples at each toolface station;
//! - [`simulate_well`]: one survey per station along a build-and-turn path
//!   with random toolface, the stations split into BHA runs (groups).
//!
//! Every reading is built from the forward model of `conventions.md`
//! ([`magfix_core::forward`]) and the tool-frame interference model
//! `B = S (B_true + b) + n` ([`magfix_core::Interference`]), with Gaussian
//! sensor noise on G and B, spike outliers (isolated samples), bursts
//! (consecutive bad samples sharing one offset) and earth-frame disturbances
//! (a fixed vector added to the true field, as near casing): for wells at
//! chosen stations ([`Disturbance`]), for rotation tests in every group
//! ([`RotationSpec::earth_field`], the paper's casing on a stand).
//!
//! Deterministic: the same spec and seed give the same numbers. The random
//! draws come from `ChaCha8Rng` seeded with the seed, one ChaCha *stream* per
//! purpose (interference, toolfaces, noise, spikes, bursts), so changing, say,
//! the spike fraction does not change the noise of the other samples.
//!
//! ```
//! use magfix_sim::{simulate_rotation, OutlierKind, RotationSpec};
//! let spec = RotationSpec { azimuths_deg: vec![30.0, 120.0], ..RotationSpec::default() };
//! let sim = simulate_rotation(&spec, 7)?;
//! assert_eq!(sim.rows.len(), 2 * 72 * 10);
//! assert_eq!(sim.groups, ["azi030", "azi120"]);
//! // 0.6 % of 1440 samples drawn as spikes (a burst sample drawn as a spike
//! // too counts as burst) and one burst of 6 samples.
//! let overwritten = sim.truth.iter().filter(|t| t.was_spike).count();
//! assert_eq!(sim.params.n_spikes + overwritten, 9);
//! assert_eq!(sim.params.n_burst_samples, 6);
//! assert!(sim.truth.iter().any(|t| t.kind == OutlierKind::Spike));
//! assert_eq!(simulate_rotation(&spec, 7)?, sim);
//! # Ok::<(), magfix_sim::SimError>(())
//! ```

use magfix_core::{
    GUnit, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3, attitude, forward,
    wrap_deg,
};
use rand::seq::index;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardNormal};
use serde::Serialize;

/// Largest number of rows a simulation may produce: the simulation is built
/// in memory (about 280 bytes a row with the CLI's CSV buffer: 560 MB peak
/// measured for `magfix simulate rotation` at the limit, with `--truth`). Larger
/// requests are refused with [`SimError::TooManyRows`] before anything is
/// allocated.
///
/// ```
/// use magfix_sim::{simulate_rotation, RotationSpec, SimError, MAX_ROWS};
/// // 8 groups × 72 stations × MAX_ROWS samples: refused before allocating.
/// let spec = RotationSpec { samples_per_station: MAX_ROWS, ..RotationSpec::default() };
/// assert!(matches!(simulate_rotation(&spec, 1), Err(SimError::TooManyRows { .. })));
/// ```
pub const MAX_ROWS: usize = 2_000_000;

/// Range of the reference's total field, nT: what the Earth's main field can
/// be (about 22 000 to 67 000 nT at the surface) with a wide margin.
///
/// ```
/// use magfix_sim::{simulate_well, WellSpec, FIELD_NT};
/// # use magfix_core::Reference;
/// let mut spec = WellSpec::default();
/// spec.reference = Reference::new(FIELD_NT.1 * 2.0, 65.0)?;
/// assert!(simulate_well(&spec, 1).is_err());
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
pub const FIELD_NT: (f64, f64) = Reference::EARTH_TOTAL_NT;

/// Largest magnitude of any injected offset, nT: each hard-iron component,
/// spike and burst magnitudes, each component of an earth-frame disturbance.
///
/// ```
/// use magfix_sim::{simulate_rotation, ErrorSpec, HardIronSpec, RotationSpec, MAX_OFFSET_NT};
/// let errors = ErrorSpec { hard_iron: HardIronSpec::Fixed([0.0, 0.0, 2.0 * MAX_OFFSET_NT]), ..ErrorSpec::none() };
/// assert!(simulate_rotation(&RotationSpec { errors, ..Default::default() }, 1).is_err());
/// ```
pub const MAX_OFFSET_NT: f64 = 100_000.0;

/// Range of each soft-iron scale factor.
///
/// ```
/// assert_eq!(magfix_sim::SOFT_IRON_SCALE, (0.5, 2.0));
/// ```
pub const SOFT_IRON_SCALE: (f64, f64) = (0.5, 2.0);

/// Largest |soft-iron cross-coupling|.
///
/// ```
/// assert_eq!(magfix_sim::MAX_SOFT_IRON_CROSS, 0.5);
/// ```
pub const MAX_SOFT_IRON_CROSS: f64 = 0.5;

/// Largest magnetometer noise σ, nT.
///
/// ```
/// assert_eq!(magfix_sim::MAX_NOISE_NT, 10_000.0);
/// ```
pub const MAX_NOISE_NT: f64 = 10_000.0;

/// Largest accelerometer noise σ, g.
///
/// ```
/// assert_eq!(magfix_sim::MAX_NOISE_G, 0.1);
/// ```
pub const MAX_NOISE_G: f64 = 0.1;

/// Largest measured depth of the first station of a well, m.
///
/// ```
/// assert_eq!(magfix_sim::MAX_MD_M, 100_000.0);
/// ```
pub const MAX_MD_M: f64 = 100_000.0;

/// Largest measured depth between well stations, m.
///
/// ```
/// assert_eq!(magfix_sim::MAX_MD_STEP_M, 1_000.0);
/// ```
pub const MAX_MD_STEP_M: f64 = 1_000.0;

/// Largest |build| and |turn| rate of a well, degrees per 30 m.
///
/// ```
/// assert_eq!(magfix_sim::MAX_RATE_DEG_PER_30M, 30.0);
/// ```
pub const MAX_RATE_DEG_PER_30M: f64 = 30.0;

/// Errors of the simulator: a parameter out of its range, or a request too
/// large.
///
/// ```
/// use magfix_sim::{simulate_rotation, RotationSpec, SimError};
/// let spec = RotationSpec { inc_deg: 0.0, ..RotationSpec::default() };
/// let err = simulate_rotation(&spec, 1).unwrap_err();
/// assert!(matches!(&err, SimError::Invalid(msg) if msg.contains("inclination")));
/// assert!(err.to_string().starts_with("invalid simulation parameter"));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A parameter is out of range; the message names it.
    #[error("invalid simulation parameter: {0}")]
    Invalid(String),
    /// The spec asks for more rows than [`MAX_ROWS`] (`requested` saturates
    /// at `u128::MAX`).
    #[error("the simulation would have {requested} rows, more than the limit of {max}")]
    TooManyRows {
        /// Rows the spec asks for.
        requested: u128,
        /// [`MAX_ROWS`].
        max: usize,
    },
    /// Bursts do not fit: `bursts × burst_len` exceeds the rows, so the
    /// bursts would overlap (and their count is unbounded work).
    #[error(
        "{bursts} bursts of {burst_len} samples need {} samples, more than the {rows} rows",
        (*bursts as u128) * (*burst_len as u128)
    )]
    TooManyBursts {
        /// Bursts asked for.
        bursts: usize,
        /// Samples per burst.
        burst_len: usize,
        /// Rows of the simulation.
        rows: usize,
    },
}

fn invalid<T>(msg: impl Into<String>) -> Result<T, SimError> {
    Err(SimError::Invalid(msg.into()))
}

fn within(name: &str, v: f64, lo: f64, hi: f64) -> Result<(), SimError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        invalid(format!("{name} must be within [{lo}, {hi}], got {v}"))
    }
}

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

    fn validate(&self) -> Result<(), SimError> {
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

    fn soft_iron(&self) -> Matrix3<f64> {
        let [sx, sy] = self.soft_iron_scale;
        let c = self.soft_iron_cross;
        Matrix3::new(sx, c, 0.0, c, sy, 0.0, 0.0, 0.0, 1.0)
    }
}

/// A rotation bench test.
///
/// ```
/// use magfix_sim::RotationSpec;
/// let s = RotationSpec::default();
/// assert_eq!(s.azimuths_deg.len(), 8);
/// assert_eq!(s.toolface_step_deg, 5.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotationSpec {
    /// Earth's field (total, dip; declination unused).
    pub reference: Reference,
    /// Unit of the G columns.
    pub g_unit: GUnit,
    /// Fixed inclination, degrees, in (0, 180).
    pub inc_deg: f64,
    /// Magnetic azimuths, one group each, degrees.
    pub azimuths_deg: Vec<f64>,
    /// Toolface step, degrees, in (0, 360].
    pub toolface_step_deg: f64,
    /// Toolface of the first station, degrees.
    pub toolface_start_deg: f64,
    /// Samples per toolface station, ≥ 1.
    pub samples_per_station: usize,
    /// Injected errors.
    pub errors: ErrorSpec,
    /// A disturbance fixed in the earth frame (a casing on a stand next to
    /// the sensor, as in the paper's bench test), added to the true field
    /// of every group: it does not turn with the tool. `None` by default
    /// (and then absent from the `--params` JSON).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub earth_field: Option<EarthField>,
}

/// A field fixed in the earth frame, added to a rotation test's true field
/// (see [`RotationSpec::earth_field`]). Unlike hard and soft iron it does not
/// rotate with the tool: under toolface rotation it turns with the Earth's
/// field, so it moves neither the Bx–By centre nor the ellipse's shape, and
/// shows only as the total field and dip departing from the reference.
///
/// ```
/// use magfix_sim::{EarthField, EarthFrame};
/// // A casing's field of 1500 nT, horizontal, along each group's bearing.
/// let c = EarthField { nt: [1500.0, 0.0, 0.0], frame: EarthFrame::Bearing };
/// let ned = c.ned_nt(90.0);
/// assert!(ned[0].abs() < 1e-9 && (ned[1] - 1500.0).abs() < 1e-9 && ned[2] == 0.0);
/// // Fixed north, east, down: the same vector whatever the bearing.
/// let n = EarthField { nt: [100.0, -50.0, 20.0], frame: EarthFrame::Ned };
/// assert_eq!(n.ned_nt(123.0), [100.0, -50.0, 20.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EarthField {
    /// The three components, nT, in `frame`.
    pub nt: [f64; 3],
    /// The frame of `nt`.
    pub frame: EarthFrame,
}

/// The frame in which an [`EarthField`] is given.
///
/// ```
/// use magfix_sim::EarthFrame;
/// assert_ne!(EarthFrame::Ned, EarthFrame::Bearing);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EarthFrame {
    /// North (magnetic), east, down: the same vector in every group.
    Ned,
    /// Along the group's magnetic bearing (horizontal), to its right
    /// (horizontal, 90° clockwise) and down: the same vector relative to
    /// each group's bearing (a casing placed the same way at every bearing).
    Bearing,
}

impl EarthField {
    /// The field as north, east, down at magnetic azimuth `azi_deg`, nT.
    ///
    /// ```
    /// use magfix_sim::{EarthField, EarthFrame};
    /// let c = EarthField { nt: [0.0, 1000.0, 5.0], frame: EarthFrame::Bearing };
    /// // To the right of a tool heading north is east.
    /// let v = c.ned_nt(0.0);
    /// assert!(v[0].abs() < 1e-9 && (v[1] - 1000.0).abs() < 1e-9 && v[2] == 5.0);
    /// ```
    pub fn ned_nt(&self, azi_deg: f64) -> [f64; 3] {
        match self.frame {
            EarthFrame::Ned => self.nt,
            EarthFrame::Bearing => {
                let (s, c) = azi_deg.to_radians().sin_cos();
                let [a, r, d] = self.nt;
                [a * c - r * s, a * s + r * c, d]
            }
        }
    }
}

impl Default for RotationSpec {
    /// The paper's eight relative bearings at 30° inclination, 5° toolface
    /// steps (72 stations), 10 samples per station, F = 50 000 nT, D = 65°.
    fn default() -> Self {
        Self {
            reference: Reference::new(50_000.0, 65.0).expect("50 000 nT and 65° are in range"),
            g_unit: GUnit::G,
            inc_deg: 30.0,
            azimuths_deg: vec![30.0, 60.0, 120.0, 150.0, 210.0, 240.0, 300.0, 330.0],
            toolface_step_deg: 5.0,
            toolface_start_deg: 0.0,
            samples_per_station: 10,
            errors: ErrorSpec::default(),
            earth_field: None,
        }
    }
}

impl RotationSpec {
    /// One instrument rotated at several bearings, as in the source paper's
    /// bench experiment: every group shares the same hard iron
    /// (420, −310, 1150) nT and the same soft iron (3 % isotropic x–y scale,
    /// 0.5 % cross-coupling); inclination 70°, F = 50 050 nT, dip 45.2°
    /// (issue 15's case), 72 toolface stations × 10 samples per bearing, 25 nT
    /// noise, no outliers, at the bearings
    /// [`SHARED_IRON_BENCH_AZIMUTHS_DEG`] — two of them on the joint fit's
    /// singular curve, where one bearing alone cannot determine the x–y
    /// scale. `magfix simulate rotation --inc-deg 70 --field-nt 50050
    /// --dip-deg 45.2 --azimuths-deg 30,60,68.8,120,150,210,240,291.2,300,330
    /// --hard-iron-nt 420,-310,1150 --soft-iron-scale 1.03,1.03
    /// --soft-iron-cross 0.005 --spike-fraction 0 --bursts 0` writes the same
    /// readings.
    ///
    /// ```
    /// use magfix_sim::{simulate_rotation, HardIronSpec, RotationSpec};
    /// let spec = RotationSpec::shared_iron_bench();
    /// assert!(matches!(spec.errors.hard_iron, HardIronSpec::Fixed(_)));
    /// let sim = simulate_rotation(&spec, 1)?;
    /// assert_eq!(sim.groups.len(), 10);
    /// // One tool: every group has the same interference.
    /// assert!(sim.params.groups.windows(2).all(|g| g[0].hard_iron_nt == g[1].hard_iron_nt
    ///     && g[0].soft_iron == g[1].soft_iron));
    /// # Ok::<(), magfix_sim::SimError>(())
    /// ```
    pub fn shared_iron_bench() -> Self {
        Self {
            reference: Reference::new(50_050.0, 45.2).expect("50 050 nT and 45.2° are in range"),
            inc_deg: 70.0,
            azimuths_deg: SHARED_IRON_BENCH_AZIMUTHS_DEG.to_vec(),
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Fixed([420.0, -310.0, 1150.0]),
                soft_iron_scale: [1.03, 1.03],
                soft_iron_cross: 0.005,
                spike_fraction: 0.0,
                bursts: 0,
                ..ErrorSpec::default()
            },
            ..Self::default()
        }
    }
}

/// The bearings of [`RotationSpec::shared_iron_bench`], degrees.
///
/// ```
/// assert_eq!(magfix_sim::SHARED_IRON_BENCH_AZIMUTHS_DEG[2], 68.8);
/// ```
pub const SHARED_IRON_BENCH_AZIMUTHS_DEG: [f64; 10] = [
    30.0, 60.0, 68.8, 120.0, 150.0, 210.0, 240.0, 291.2, 300.0, 330.0,
];

/// An earth-frame disturbance at consecutive stations of a well.
///
/// ```
/// use magfix_sim::Disturbance;
/// let d = Disturbance { start: 0, count: 5, ned_nt: [300.0, -200.0, 450.0] };
/// assert_eq!(d.count, 5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Disturbance {
    /// First disturbed station (0-based).
    pub start: usize,
    /// Number of disturbed stations.
    pub count: usize,
    /// North, east, down vector added to the true field, nT.
    pub ned_nt: [f64; 3],
}

/// How the true field of a simulated well differs from its spec's
/// `reference` (the field the correction is given): the readings are made
/// in a field `total_nt` stronger and `dip_deg` steeper. Zero by default
/// (an exact reference).
///
/// ```
/// use magfix_sim::{simulate_well, FieldOffset, WellSpec};
/// let spec = WellSpec { true_field_offset: FieldOffset { total_nt: 150.0, dip_deg: 0.15 }, ..WellSpec::default() };
/// let sim = simulate_well(&spec, 1)?;
/// assert_eq!(sim.params.true_field.total_nt(), 50_150.0);
/// assert!((sim.params.true_field.dip_deg() - 65.15).abs() < 1e-12);
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FieldOffset {
    /// True total field minus the reference's, nT.
    pub total_nt: f64,
    /// True dip minus the reference's, degrees.
    pub dip_deg: f64,
}

/// The toolface of a simulated well's stations.
///
/// ```
/// use magfix_sim::Toolface;
/// assert_eq!(Toolface::default(), Toolface::Random);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Toolface {
    /// Uniform over the circle (rotary drilling).
    #[default]
    Random,
    /// A sliding run: uniform within `centre ± spread` degrees.
    Sliding {
        /// Centre, degrees.
        centre_deg: f64,
        /// Half-width, degrees (≥ 0).
        spread_deg: f64,
    },
}

/// A change of the BHA's hard iron inside one group (a new BHA, or a
/// magnetised component added, without a new group in the file).
///
/// ```
/// use magfix_sim::{simulate_well, BhaChange, WellSpec};
/// let spec = WellSpec { bha_change: Some(BhaChange { station: 75, hard_iron_nt: [0.0, 0.0, 1300.0] }), ..WellSpec::default() };
/// let sim = simulate_well(&spec, 1)?;
/// assert_eq!(sim.truth[75].hard_iron_nt, [0.0, 0.0, 1300.0]);
/// assert_eq!(sim.truth[74].hard_iron_nt, [120.0, -80.0, 650.0]);
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BhaChange {
    /// First station (0-based, along the whole well) with the new hard iron.
    pub station: usize,
    /// The hard iron from that station on, nT (the soft iron is unchanged).
    pub hard_iron_nt: [f64; 3],
}

/// A well survey along a build-and-turn path.
///
/// ```
/// use magfix_sim::WellSpec;
/// let s = WellSpec::default();
/// assert_eq!(s.stations, 150);
/// assert_eq!(s.errors.spike_fraction, 0.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WellSpec {
    /// Earth's field.
    pub reference: Reference,
    /// Unit of the G columns.
    pub g_unit: GUnit,
    /// Number of stations, ≥ 1.
    pub stations: usize,
    /// BHA runs (groups), in 1..=stations; stations are split into equal
    /// consecutive parts.
    pub runs: usize,
    /// Measured depth of the first station, m.
    pub md_start_m: f64,
    /// Measured depth between stations, m (> 0).
    pub md_step_m: f64,
    /// Inclination at the first station, degrees.
    pub start_inc_deg: f64,
    /// Build rate, degrees per 30 m (negative drops).
    pub build_deg_per_30m: f64,
    /// Largest inclination, degrees (the hold angle; the smallest is 0).
    pub max_inc_deg: f64,
    /// Magnetic azimuth at the first station, degrees.
    pub start_azi_deg: f64,
    /// Turn rate, degrees per 30 m.
    pub turn_deg_per_30m: f64,
    /// Earth-frame disturbed stations, if any.
    pub disturbance: Option<Disturbance>,
    /// Injected errors (hard iron drawn per run when random).
    pub errors: ErrorSpec,
    /// The true field's difference from `reference`.
    pub true_field_offset: FieldOffset,
    /// Toolface of the stations.
    pub toolface: Toolface,
    /// A hard-iron change inside a group, if any.
    pub bha_change: Option<BhaChange>,
}

impl Default for WellSpec {
    /// 150 stations every 30 m from 300 m, building 1.5°/30 m from 2° to 70°
    /// while turning 0.5°/30 m from 40°; no spikes or bursts.
    fn default() -> Self {
        Self {
            reference: Reference::new(50_000.0, 65.0).expect("50 000 nT and 65° are in range"),
            g_unit: GUnit::G,
            stations: 150,
            runs: 1,
            md_start_m: 300.0,
            md_step_m: 30.0,
            start_inc_deg: 2.0,
            build_deg_per_30m: 1.5,
            max_inc_deg: 70.0,
            start_azi_deg: 40.0,
            turn_deg_per_30m: 0.5,
            disturbance: None,
            errors: ErrorSpec {
                spike_fraction: 0.0,
                bursts: 0,
                ..ErrorSpec::default()
            },
            true_field_offset: FieldOffset::default(),
            toolface: Toolface::Random,
            bha_change: None,
        }
    }
}

/// What made a sample an outlier.
///
/// ```
/// use magfix_sim::OutlierKind;
/// assert_eq!(OutlierKind::Burst.as_str(), "burst");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum OutlierKind {
    /// A clean sample (noise only).
    None,
    /// An isolated spike added to B.
    Spike,
    /// Part of a burst of consecutive bad samples.
    Burst,
    /// An earth-frame disturbance added to the true field.
    Disturbed,
}

impl OutlierKind {
    /// Lower-case name (the truth CSV's `kind`).
    ///
    /// ```
    /// assert_eq!(magfix_sim::OutlierKind::None.as_str(), "none");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            OutlierKind::None => "none",
            OutlierKind::Spike => "spike",
            OutlierKind::Burst => "burst",
            OutlierKind::Disturbed => "disturbed",
        }
    }
}

/// One simulated reading.
///
/// ```
/// # use magfix_sim::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0, 200.0],
/// #     toolface_step_deg: 90.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec::none(),
/// #     ..RotationSpec::default()
/// # };
/// // Two groups (79°, 200°) of 4 toolface stations × 2 samples, no errors.
/// let sim = simulate_rotation(&spec, 42)?;
/// // Group by group, station by station, sample by sample.
/// let r = &sim.rows[11];
/// assert_eq!((r.group, r.station, r.sample, r.md), (1, 1, 1, None));
/// assert_eq!(sim.groups[r.group], "azi200");
/// // G in g (the spec's unit) with no noise: |G| is 1 to rounding.
/// assert!((r.reading.g.norm() - 1.0).abs() < 1e-12);
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimRow {
    /// Group index into [`Simulation::groups`].
    pub group: usize,
    /// Station: toolface station within the group (rotation) or station
    /// along the well (well), 0-based.
    pub station: usize,
    /// Sample within the station (0 for wells).
    pub sample: usize,
    /// Measured depth, m (wells).
    pub md: Option<f64>,
    /// The readings (G in the spec's unit, B in nT).
    pub reading: Sample,
}

/// The truth of one reading.
///
/// ```
/// # use magfix_sim::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0, 200.0],
/// #     toolface_step_deg: 90.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec::none(),
/// #     ..RotationSpec::default()
/// # };
/// // Two groups (79°, 200°) of 4 toolface stations × 2 samples, no errors.
/// let sim = simulate_rotation(&spec, 42)?;
/// let t = &sim.truth[11];
/// assert_eq!((t.attitude.azi_deg, t.attitude.gtf_deg), (200.0, 90.0));
/// assert_eq!(t.kind, magfix_sim::OutlierKind::None);
/// assert!(!t.was_spike && t.offset_nt == [0.0; 3]);
/// // No noise: the noise-only azimuth is the true one, to rounding.
/// assert!((t.azi_noise_only_deg.unwrap() - 200.0).abs() < 1e-9);
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TruthRow {
    /// The true attitude (magnetic azimuth).
    pub attitude: TrueAttitude,
    /// What, besides noise and tool-frame interference, is in the reading.
    pub kind: OutlierKind,
    /// A burst sample that had also been drawn as a spike (the burst wins).
    pub was_spike: bool,
    /// Magnetic azimuth from the same noisy G and the true field plus the same
    /// magnetometer noise — no interference, outlier or disturbance: the noise
    /// floor a perfect correction can reach. `None` below the azimuth
    /// threshold (vertical tool).
    pub azi_noise_only_deg: Option<f64>,
    /// The outlier offset added to B (tool frame for spikes and bursts, the
    /// disturbance resolved on the tool axes), nT.
    pub offset_nt: [f64; 3],
    /// The hard iron of this reading, nT (its group's, or the
    /// [`BhaChange`]'s from the change on).
    pub hard_iron_nt: [f64; 3],
}

/// The interference injected in one group.
///
/// ```
/// use magfix_sim::{simulate_rotation, RotationSpec};
/// // The default errors: fixed hard iron (120, −80, 650) nT, soft iron
/// // scales 1.01 / 0.99 with cross-coupling 0.004.
/// let spec = RotationSpec { azimuths_deg: vec![30.0], ..RotationSpec::default() };
/// let g = &simulate_rotation(&spec, 1)?.params.groups[0];
/// assert_eq!((g.name.as_str(), g.n_rows), ("azi030", 720));
/// assert_eq!(g.hard_iron_nt, [120.0, -80.0, 650.0]);
/// assert_eq!(g.soft_iron, [[1.01, 0.004, 0.0], [0.004, 0.99, 0.0], [0.0, 0.0, 1.0]]);
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupParams {
    /// Group label.
    pub name: String,
    /// Hard iron b, nT (x, y, z).
    pub hard_iron_nt: [f64; 3],
    /// Soft iron matrix S, row by row.
    pub soft_iron: [[f64; 3]; 3],
    /// Rows of the group.
    pub n_rows: usize,
}

impl GroupParams {
    /// The group's interference as the core model.
    ///
    /// ```
    /// # use magfix_sim::{simulate_rotation, RotationSpec};
    /// let sim = simulate_rotation(&RotationSpec { azimuths_deg: vec![10.0], ..Default::default() }, 1)?;
    /// assert_eq!(sim.params.groups[0].interference().hard_iron.z, 650.0);
    /// # Ok::<(), magfix_sim::SimError>(())
    /// ```
    pub fn interference(&self) -> Interference {
        let s = &self.soft_iron;
        Interference::new(
            Vector3::from(self.hard_iron_nt),
            Matrix3::new(
                s[0][0], s[0][1], s[0][2], s[1][0], s[1][1], s[1][2], s[2][0], s[2][1], s[2][2],
            ),
        )
    }
}

/// The geometry and spec of a simulation.
///
/// ```
/// # use magfix_sim::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0, 200.0],
/// #     toolface_step_deg: 90.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec::none(),
/// #     ..RotationSpec::default()
/// # };
/// // Two groups (79°, 200°) of 4 toolface stations × 2 samples, no errors.
/// let sim = simulate_rotation(&spec, 42)?;
/// use magfix_sim::SimSpec;
/// assert!(matches!(&sim.params.spec, SimSpec::Rotation(s) if *s == spec));
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "geometry", rename_all = "lowercase")]
pub enum SimSpec {
    /// A rotation test.
    Rotation(RotationSpec),
    /// A well.
    Well(WellSpec),
}

/// Every injected parameter (the `--params` JSON).
///
/// ```
/// # use magfix_sim::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0, 200.0],
/// #     toolface_step_deg: 90.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec::none(),
/// #     ..RotationSpec::default()
/// # };
/// // Two groups (79°, 200°) of 4 toolface stations × 2 samples, no errors.
/// let sim = simulate_rotation(&spec, 42)?;
/// let p = &sim.params;
/// assert_eq!((p.seed, p.one_g), (42, 1.0)); // G in g
/// assert_eq!(p.groups.len(), 2);
/// assert_eq!((p.n_spikes, p.n_burst_samples, p.n_disturbed), (0, 0, 0));
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimParams {
    /// The seed.
    pub seed: u64,
    /// The spec as given.
    pub spec: SimSpec,
    /// One G at rest in the unit of the G columns.
    pub one_g: f64,
    /// Per-group interference.
    pub groups: Vec<GroupParams>,
    /// Count of spike samples.
    pub n_spikes: usize,
    /// Count of burst samples.
    pub n_burst_samples: usize,
    /// Count of disturbed samples.
    pub n_disturbed: usize,
    /// The field the readings were made in (the spec's reference, moved by
    /// a well's [`WellSpec::true_field_offset`]).
    pub true_field: Reference,
}

/// A simulated survey: readings, truth and parameters.
///
/// ```
/// # use magfix_sim::{simulate_rotation, ErrorSpec, RotationSpec};
/// # let spec = RotationSpec {
/// #     azimuths_deg: vec![79.0, 200.0],
/// #     toolface_step_deg: 90.0,
/// #     samples_per_station: 2,
/// #     errors: ErrorSpec::none(),
/// #     ..RotationSpec::default()
/// # };
/// // Two groups (79°, 200°) of 4 toolface stations × 2 samples, no errors.
/// let sim = simulate_rotation(&spec, 42)?;
/// assert_eq!(sim.groups, ["azi079", "azi200"]);
/// assert_eq!(sim.rows.len(), 2 * 4 * 2);
/// assert_eq!(sim.truth.len(), sim.rows.len());
/// assert_eq!(sim.params.groups.iter().map(|g| g.n_rows).sum::<usize>(), 16);
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Group labels.
    pub groups: Vec<String>,
    /// The readings, in file order.
    pub rows: Vec<SimRow>,
    /// The truth, row by row.
    pub truth: Vec<TruthRow>,
    /// The injected parameters.
    pub params: SimParams,
}

/// The rotation taking earth-frame (NED, magnetic north) vectors to the tool
/// frame of `att`: `v_tool = R v_ned`. Its first and third columns are the
/// forward model's north and down responses; the east column is the north one
/// at azimuth A − 90°.
///
/// ```
/// use magfix_sim::earth_to_tool;
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// let att = TrueAttitude { inc_deg: 60.0, azi_deg: 79.0, gtf_deg: 30.0 };
/// let r = Reference::new(50_000.0, 72.0).unwrap();
/// let b = earth_to_tool(&att) * Vector3::new(r.bh_nt(), 0.0, r.bv_nt());
/// assert!((b - forward(&att, &r, 1.0).b).norm() < 1e-8);
/// ```
pub fn earth_to_tool(att: &TrueAttitude) -> Matrix3<f64> {
    let (si, ci) = att.inc_deg.to_radians().sin_cos();
    let (sa, ca) = att.azi_deg.to_radians().sin_cos();
    let (st, ct) = att.gtf_deg.to_radians().sin_cos();
    Matrix3::new(
        ci * ca * st + sa * ct,
        ci * sa * st - ca * ct,
        -si * st,
        ci * ca * ct - sa * st,
        ci * sa * ct + ca * st,
        -si * ct,
        si * ca,
        si * sa,
        ci,
    )
}

/// ChaCha stream ids, one per purpose.
mod stream {
    pub const INTERFERENCE: u64 = 0;
    pub const ATTITUDE: u64 = 1;
    pub const NOISE: u64 = 2;
    pub const SPIKES: u64 = 3;
    pub const BURSTS: u64 = 4;
}

fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

fn unit_vector(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
        );
        let n: f64 = v.norm();
        if n > 1e-6 {
            return v / n;
        }
    }
}

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if lo < hi {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// What the generic generator needs per row.
struct Plan {
    group: usize,
    station: usize,
    sample: usize,
    md: Option<f64>,
    attitude: TrueAttitude,
    disturbance_ned: Option<[f64; 3]>,
    /// A hard iron replacing the group's (a BHA change).
    hard_iron: Option<[f64; 3]>,
}

fn generate(
    seed: u64,
    spec: SimSpec,
    reference: &Reference,
    g_unit: GUnit,
    errors: &ErrorSpec,
    groups: Vec<String>,
    plan: Vec<Plan>,
) -> Result<Simulation, SimError> {
    errors.validate()?;
    let n = plan.len();
    if (errors.bursts as u128) * (errors.burst_len as u128) > n as u128 {
        return Err(SimError::TooManyBursts {
            bursts: errors.bursts,
            burst_len: errors.burst_len,
            rows: n,
        });
    }
    let one_g = g_unit.one_g();
    // Group sizes and first rows (rows of a group are consecutive).
    let mut sizes = vec![0usize; groups.len()];
    let mut first = vec![usize::MAX; groups.len()];
    for (i, p) in plan.iter().enumerate() {
        sizes[p.group] += 1;
        first[p.group] = first[p.group].min(i);
    }
    if errors.bursts > 0 && sizes.iter().any(|&s| s < errors.burst_len) {
        return invalid(format!(
            "burst length {} exceeds the rows of a group (smallest group: {})",
            errors.burst_len,
            sizes.iter().min().copied().unwrap_or(0)
        ));
    }

    // Interference per group.
    let mut r_int = rng(seed, stream::INTERFERENCE);
    let soft = errors.soft_iron();
    let group_params: Vec<GroupParams> = groups
        .iter()
        .zip(&sizes)
        .map(|(name, &n_rows)| {
            let h = match errors.hard_iron {
                HardIronSpec::Fixed(h) => h,
                HardIronSpec::Random {
                    radial_max_nt,
                    axial_min_nt,
                    axial_max_nt,
                } => [
                    uniform(&mut r_int, [-radial_max_nt, radial_max_nt]),
                    uniform(&mut r_int, [-radial_max_nt, radial_max_nt]),
                    uniform(&mut r_int, [axial_min_nt, axial_max_nt]),
                ],
            };
            let mut s = [[0.0; 3]; 3];
            for (i, row) in s.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = soft[(i, j)];
                }
            }
            GroupParams {
                name: name.clone(),
                hard_iron_nt: h,
                soft_iron: s,
                n_rows,
            }
        })
        .collect();
    let interference: Vec<Interference> =
        group_params.iter().map(GroupParams::interference).collect();

    // Outliers: spikes (isolated), then bursts (which win over spikes).
    let mut kind = vec![OutlierKind::None; n];
    let mut was_spike = vec![false; n];
    let mut offset = vec![Vector3::zeros(); n];
    let n_spikes = (errors.spike_fraction * n as f64).round() as usize;
    let mut r_sp = rng(seed, stream::SPIKES);
    let mut spikes = index::sample(&mut r_sp, n, n_spikes.min(n)).into_vec();
    spikes.sort_unstable();
    for &i in &spikes {
        kind[i] = OutlierKind::Spike;
        offset[i] = unit_vector(&mut r_sp) * uniform(&mut r_sp, errors.spike_nt);
    }
    let mut r_bu = rng(seed, stream::BURSTS);
    for _ in 0..errors.bursts {
        let g = r_bu.random_range(0..groups.len());
        let start = first[g] + r_bu.random_range(0..=sizes[g] - errors.burst_len);
        let v = unit_vector(&mut r_bu) * uniform(&mut r_bu, errors.burst_nt);
        for i in start..start + errors.burst_len {
            was_spike[i] |= kind[i] == OutlierKind::Spike;
            kind[i] = OutlierKind::Burst;
            offset[i] = v;
        }
    }

    let noise_b =
        Normal::new(0.0, errors.noise_nt).map_err(|e| SimError::Invalid(e.to_string()))?;
    let noise_g =
        Normal::new(0.0, errors.noise_g * one_g).map_err(|e| SimError::Invalid(e.to_string()))?;
    let mut r_noise = rng(seed, stream::NOISE);
    let mut rows = Vec::with_capacity(n);
    let mut truth = Vec::with_capacity(n);
    let mut n_disturbed = 0;
    for (i, p) in plan.into_iter().enumerate() {
        let ideal = forward(&p.attitude, reference, one_g);
        let ng = Vector3::new(
            noise_g.sample(&mut r_noise),
            noise_g.sample(&mut r_noise),
            noise_g.sample(&mut r_noise),
        );
        let nb = Vector3::new(
            noise_b.sample(&mut r_noise),
            noise_b.sample(&mut r_noise),
            noise_b.sample(&mut r_noise),
        );
        let g = ideal.g + ng;
        let mut b_true = ideal.b;
        if let Some(d) = p.disturbance_ned {
            let d_tool = earth_to_tool(&p.attitude) * Vector3::from(d);
            b_true += d_tool;
            if kind[i] == OutlierKind::None {
                kind[i] = OutlierKind::Disturbed;
                offset[i] = d_tool;
            }
            n_disturbed += 1;
        }
        let changed = p
            .hard_iron
            .map(|h| Interference::new(Vector3::from(h), interference[p.group].soft_iron));
        let interf = changed.as_ref().unwrap_or(&interference[p.group]);
        let b = interf.apply(&b_true)
            + nb
            + match kind[i] {
                OutlierKind::Spike | OutlierKind::Burst => offset[i],
                _ => Vector3::zeros(),
            };
        let azi_noise_only_deg = attitude(&g, &(ideal.b + nb)).ok().and_then(|a| a.azi_deg);
        rows.push(SimRow {
            group: p.group,
            station: p.station,
            sample: p.sample,
            md: p.md,
            reading: Sample::new(g, b),
        });
        truth.push(TruthRow {
            attitude: p.attitude,
            kind: kind[i],
            was_spike: was_spike[i],
            azi_noise_only_deg,
            offset_nt: offset[i].into(),
            hard_iron_nt: interf.hard_iron.into(),
        });
    }
    let n_burst_samples = kind.iter().filter(|&&k| k == OutlierKind::Burst).count();
    let n_spikes = kind.iter().filter(|&&k| k == OutlierKind::Spike).count();
    Ok(Simulation {
        groups,
        rows,
        truth,
        params: SimParams {
            seed,
            spec,
            one_g,
            groups: group_params,
            n_spikes,
            n_burst_samples,
            n_disturbed,
            true_field: *reference,
        },
    })
}

fn check_reference(r: &Reference) -> Result<(), SimError> {
    // `Reference` checked its own ranges when it was built; the simulator
    // keeps to the Earth's.
    within("total field (nT)", r.total_nt(), FIELD_NT.0, FIELD_NT.1)
}

/// Rows of `groups × stations × samples`, refused above [`MAX_ROWS`].
fn row_count(groups: usize, stations: u128, samples: usize) -> Result<usize, SimError> {
    let requested = (groups as u128)
        .saturating_mul(stations)
        .saturating_mul(samples as u128);
    if requested > MAX_ROWS as u128 {
        return Err(SimError::TooManyRows {
            requested,
            max: MAX_ROWS,
        });
    }
    Ok(requested as usize)
}

fn azimuth_label(a: f64) -> String {
    if a.fract() == 0.0 && (0.0..1000.0).contains(&a) {
        format!("azi{:03}", a as u32)
    } else {
        format!("azi{a}")
    }
}

/// Simulates a rotation bench test (see the [module docs](self)).
///
/// Rows are ordered group by group (azimuths in the given order), station by
/// station (toolface ascending from the start), sample by sample. Station
/// `k` has toolface `start + k·step` for k while that is below start + 360°.
///
/// ```
/// use magfix_sim::{simulate_rotation, ErrorSpec, RotationSpec};
/// use magfix_core::attitude;
/// let spec = RotationSpec { azimuths_deg: vec![79.0], errors: ErrorSpec::none(), ..Default::default() };
/// let sim = simulate_rotation(&spec, 1)?;
/// let r = &sim.rows[37];
/// let a = attitude(&r.reading.g, &r.reading.b).unwrap();
/// assert!((a.azi_deg.unwrap() - 79.0).abs() < 1e-9); // no errors: exact
/// assert!((a.gtf_deg - 15.0).abs() < 1e-9); // station 3 at 5° steps
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
pub fn simulate_rotation(spec: &RotationSpec, seed: u64) -> Result<Simulation, SimError> {
    check_reference(&spec.reference)?;
    if !(spec.inc_deg.is_finite() && spec.inc_deg > 0.0 && spec.inc_deg < 180.0) {
        return invalid(format!(
            "inclination must be within (0, 180) degrees, got {}",
            spec.inc_deg
        ));
    }
    if spec.azimuths_deg.is_empty() {
        return invalid("give at least one azimuth");
    }
    if let Some(a) = spec
        .azimuths_deg
        .iter()
        .find(|a| !(0.0..360.0).contains(*a))
    {
        return invalid(format!("azimuths must be within [0, 360) degrees, got {a}"));
    }
    if !(spec.toolface_step_deg.is_finite()
        && spec.toolface_step_deg > 0.0
        && spec.toolface_step_deg <= 360.0)
    {
        return invalid(format!(
            "toolface step must be within (0, 360] degrees, got {}",
            spec.toolface_step_deg
        ));
    }
    within(
        "toolface start (degrees)",
        spec.toolface_start_deg,
        -360.0,
        360.0,
    )?;
    if spec.samples_per_station == 0 {
        return invalid("samples per station must be at least 1");
    }
    if let Some(e) = &spec.earth_field {
        for v in e.nt {
            within(
                "earth-frame field component (nT)",
                v,
                -MAX_OFFSET_NT,
                MAX_OFFSET_NT,
            )?;
        }
    }
    // At least 1 station (step <= 360); `as` saturates for tiny steps. The
    // rows are counted first: every later step is linear in them.
    let stations = (((360.0 - 1e-9) / spec.toolface_step_deg).floor() as u128).saturating_add(1);
    let total = row_count(spec.azimuths_deg.len(), stations, spec.samples_per_station)?;
    let groups: Vec<String> = spec
        .azimuths_deg
        .iter()
        .map(|&a| azimuth_label(a))
        .collect();
    let mut seen = std::collections::HashSet::with_capacity(groups.len());
    for (g, a) in groups.iter().zip(&spec.azimuths_deg) {
        if !seen.insert(g) {
            return invalid(format!("azimuth {a} is given twice"));
        }
    }
    // Within MAX_ROWS, so it fits a usize.
    let stations = stations as usize;
    let mut plan = Vec::with_capacity(total);
    for (g, &azi) in spec.azimuths_deg.iter().enumerate() {
        for st in 0..stations {
            let tf = wrap_deg(spec.toolface_start_deg + st as f64 * spec.toolface_step_deg);
            for sample in 0..spec.samples_per_station {
                plan.push(Plan {
                    group: g,
                    station: st,
                    sample,
                    md: None,
                    attitude: TrueAttitude {
                        inc_deg: spec.inc_deg,
                        azi_deg: wrap_deg(azi),
                        gtf_deg: tf,
                    },
                    disturbance_ned: spec.earth_field.map(|e| e.ned_nt(wrap_deg(azi))),
                    hard_iron: None,
                });
            }
        }
    }
    generate(
        seed,
        SimSpec::Rotation(spec.clone()),
        &spec.reference,
        spec.g_unit,
        &spec.errors,
        groups,
        plan,
    )
}

/// Simulates a well survey (see the [module docs](self)).
///
/// Station `i` is at `md = md_start + i·md_step`; its inclination is
/// `start_inc + build·(md − md_start)/30` (building stops at `max_inc`,
/// dropping at 0), its
/// azimuth `start_azi + turn·(md − md_start)/30` and its toolface uniform
/// random. Groups `run1..runN` split the stations into consecutive parts.
///
/// ```
/// use magfix_sim::{simulate_well, Disturbance, OutlierKind, WellSpec};
/// let spec = WellSpec {
///     runs: 2,
///     disturbance: Some(Disturbance { start: 0, count: 4, ned_nt: [300.0, -200.0, 450.0] }),
///     ..WellSpec::default()
/// };
/// let sim = simulate_well(&spec, 3)?;
/// assert_eq!(sim.rows.len(), 150);
/// assert_eq!(sim.groups, ["run1", "run2"]);
/// assert_eq!(sim.rows[75].group, 1);
/// assert_eq!(sim.truth.iter().filter(|t| t.kind == OutlierKind::Disturbed).count(), 4);
/// assert_eq!(sim.rows[1].md, Some(330.0));
/// # Ok::<(), magfix_sim::SimError>(())
/// ```
pub fn simulate_well(spec: &WellSpec, seed: u64) -> Result<Simulation, SimError> {
    check_reference(&spec.reference)?;
    if spec.stations == 0 {
        return invalid("stations must be at least 1");
    }
    row_count(1, spec.stations as u128, 1)?;
    if spec.runs == 0 || spec.runs > spec.stations {
        return invalid(format!(
            "runs must be within 1..={} (the stations)",
            spec.stations
        ));
    }
    let nums = [
        spec.md_start_m,
        spec.md_step_m,
        spec.start_inc_deg,
        spec.build_deg_per_30m,
        spec.max_inc_deg,
        spec.start_azi_deg,
        spec.turn_deg_per_30m,
    ];
    if nums.iter().any(|v| !v.is_finite()) {
        return invalid("well path parameters must be finite");
    }
    within("md start (m)", spec.md_start_m, 0.0, MAX_MD_M)?;
    if !(spec.md_step_m > 0.0 && spec.md_step_m <= MAX_MD_STEP_M) {
        return invalid(format!(
            "md step must be within (0, {MAX_MD_STEP_M}] m, got {}",
            spec.md_step_m
        ));
    }
    if !(0.0..=180.0).contains(&spec.max_inc_deg) || !(0.0..=180.0).contains(&spec.start_inc_deg) {
        return invalid("inclinations must be within [0, 180] degrees");
    }
    if !(0.0..360.0).contains(&spec.start_azi_deg) {
        return invalid(format!(
            "start azimuth must be within [0, 360) degrees, got {}",
            spec.start_azi_deg
        ));
    }
    for (name, r) in [
        ("build rate (degrees per 30 m)", spec.build_deg_per_30m),
        ("turn rate (degrees per 30 m)", spec.turn_deg_per_30m),
    ] {
        within(name, r, -MAX_RATE_DEG_PER_30M, MAX_RATE_DEG_PER_30M)?;
    }
    if let Some(d) = &spec.disturbance {
        if d.start
            .checked_add(d.count)
            .is_none_or(|e| e > spec.stations)
        {
            return invalid(format!(
                "disturbed stations {}..{} exceed the {} stations",
                d.start,
                d.start.saturating_add(d.count),
                spec.stations
            ));
        }
        if !d.ned_nt.iter().all(|v| v.abs() <= MAX_OFFSET_NT) {
            return invalid(format!(
                "disturbance vector must be finite and within ±{MAX_OFFSET_NT} nT per component"
            ));
        }
    }
    let off = spec.true_field_offset;
    if !(off.total_nt.is_finite() && off.dip_deg.is_finite()) {
        return invalid("true field offset must be finite");
    }
    let mut true_field = Reference::new(
        spec.reference.total_nt() + off.total_nt,
        spec.reference.dip_deg() + off.dip_deg,
    )
    .map_err(|e| SimError::Invalid(format!("true field (reference + offset): {e}")))?;
    if let Some(d) = spec.reference.declination_deg() {
        true_field = true_field
            .with_declination(d)
            .map_err(|e| SimError::Invalid(e.to_string()))?;
    }
    if let Some(c) = spec.reference.grid_convergence_deg() {
        true_field = true_field
            .with_grid_convergence(c)
            .map_err(|e| SimError::Invalid(e.to_string()))?;
    }
    check_reference(&true_field)?;
    if let Toolface::Sliding {
        centre_deg,
        spread_deg,
    } = spec.toolface
    {
        if !(centre_deg.is_finite()
            && spread_deg.is_finite()
            && (0.0..=180.0).contains(&spread_deg))
        {
            return invalid("sliding toolface: finite centre and a spread within [0, 180] degrees");
        }
    }
    if let Some(c) = &spec.bha_change {
        if c.station >= spec.stations || c.hard_iron_nt.iter().any(|v| !(v.abs() <= MAX_OFFSET_NT))
        {
            return invalid(format!(
                "BHA change: station {} must be below the {} stations, hard iron within \
                 ±{MAX_OFFSET_NT} nT per component",
                c.station, spec.stations
            ));
        }
    }
    let groups: Vec<String> = (1..=spec.runs).map(|r| format!("run{r}")).collect();
    let mut r_att = rng(seed, stream::ATTITUDE);
    let plan = (0..spec.stations)
        .map(|i| {
            let md = spec.md_start_m + i as f64 * spec.md_step_m;
            let along = (md - spec.md_start_m) / 30.0;
            let raw = spec.start_inc_deg + spec.build_deg_per_30m * along;
            // Building stops at the hold angle, dropping at vertical.
            let inc = if spec.build_deg_per_30m >= 0.0 {
                raw.min(spec.max_inc_deg.max(spec.start_inc_deg))
            } else {
                raw.max(0.0)
            };
            let azi = wrap_deg(spec.start_azi_deg + spec.turn_deg_per_30m * along);
            let tf: f64 = match spec.toolface {
                Toolface::Random => r_att.random_range(0.0..360.0),
                Toolface::Sliding {
                    centre_deg,
                    spread_deg,
                } => wrap_deg(centre_deg + spread_deg * r_att.random_range(-1.0..=1.0)),
            };
            let disturbed = spec
                .disturbance
                .filter(|d| (d.start..d.start + d.count).contains(&i));
            Plan {
                group: i * spec.runs / spec.stations,
                station: i,
                sample: 0,
                md: Some(md),
                attitude: TrueAttitude {
                    inc_deg: inc,
                    azi_deg: azi,
                    gtf_deg: tf,
                },
                disturbance_ned: disturbed.map(|d| d.ned_nt),
                hard_iron: spec
                    .bha_change
                    .filter(|c| i >= c.station)
                    .map(|c| c.hard_iron_nt),
            }
        })
        .collect();
    generate(
        seed,
        SimSpec::Well(spec.clone()),
        &true_field,
        spec.g_unit,
        &spec.errors,
        groups,
        plan,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clean_rotation() -> RotationSpec {
        RotationSpec {
            azimuths_deg: vec![30.0, 200.0],
            samples_per_station: 2,
            errors: ErrorSpec::none(),
            ..RotationSpec::default()
        }
    }

    #[test]
    fn earth_to_tool_is_a_rotation() {
        for (i, a, t) in [
            (0.0, 0.0, 0.0),
            (60.0, 79.0, 30.0),
            (90.0, 200.0, 300.0),
            (135.0, 10.0, 95.0),
        ] {
            let att = TrueAttitude {
                inc_deg: i,
                azi_deg: a,
                gtf_deg: t,
            };
            let r = earth_to_tool(&att);
            // Orthonormal with determinant +1, to rounding (entries are O(1)).
            assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            // Gravity (down) maps to the forward model's G.
            let g = forward(&att, &Reference::new(1.0, 0.0).unwrap(), 1.0).g;
            assert!((r * Vector3::z() - g).norm() < 1e-12);
        }
    }

    #[test]
    fn without_errors_the_readings_are_the_forward_model() {
        let sim = simulate_rotation(&clean_rotation(), 1).unwrap();
        assert_eq!(sim.rows.len(), 2 * 72 * 2);
        for (r, t) in sim.rows.iter().zip(&sim.truth) {
            let a = attitude(&r.reading.g, &r.reading.b).unwrap();
            // Forward then inverse in f64: agreement to ~1e-12°; 1e-9 leaves room.
            assert!((a.inc_deg - t.attitude.inc_deg).abs() < 1e-9);
            assert!((a.azi_deg.unwrap() - t.attitude.azi_deg).abs() < 1e-9);
            let dt = (a.gtf_deg - t.attitude.gtf_deg + 180.0).rem_euclid(360.0) - 180.0;
            assert!(dt.abs() < 1e-9);
            assert_eq!(t.kind, OutlierKind::None);
            assert_eq!(
                t.azi_noise_only_deg
                    .map(|x| (x - t.attitude.azi_deg).abs() < 1e-9),
                Some(true)
            );
        }
    }

    #[test]
    fn interference_is_the_core_model_and_noise_has_the_given_sigma() {
        let spec = RotationSpec {
            azimuths_deg: vec![30.0, 120.0, 210.0, 300.0],
            samples_per_station: 10,
            errors: ErrorSpec {
                spike_fraction: 0.0,
                bursts: 0,
                ..ErrorSpec::default()
            },
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&spec, 5).unwrap();
        let (mut sb, mut sg, mut n) = (0.0, 0.0, 0.0);
        for (r, t) in sim.rows.iter().zip(&sim.truth) {
            let ideal = forward(&t.attitude, &spec.reference, 1.0);
            let i = sim.params.groups[r.group].interference();
            let db = r.reading.b - i.apply(&ideal.b);
            let dg = r.reading.g - ideal.g;
            sb += db.norm_squared();
            sg += dg.norm_squared();
            n += 3.0;
        }
        // Sample σ of 3·2880 normal draws: relative standard error
        // 1/√(2·8640) = 0.8 %; 5 % is more than 6 standard errors.
        let (sigma_b, sigma_g) = ((sb / n).sqrt(), (sg / n).sqrt());
        assert!((sigma_b / 25.0 - 1.0).abs() < 0.05, "σ_B = {sigma_b}");
        assert!((sigma_g / 0.0005 - 1.0).abs() < 0.05, "σ_G = {sigma_g}");
    }

    #[test]
    fn outliers_are_counted_bounded_and_do_not_move_the_other_samples() {
        let base = RotationSpec {
            azimuths_deg: vec![45.0, 135.0],
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&base, 9).unwrap();
        let n = sim.rows.len();
        let drawn = (0.006 * n as f64).round() as usize;
        let overwritten = sim.truth.iter().filter(|t| t.was_spike).count();
        assert_eq!(sim.params.n_spikes + overwritten, drawn);
        assert_eq!(sim.params.n_burst_samples, 6);
        for t in &sim.truth {
            let m = Vector3::from(t.offset_nt).norm();
            match t.kind {
                // Magnitudes drawn in [min, max]; 1e-9 for the unit vector's rounding.
                OutlierKind::Spike => assert!((800.0 - 1e-9..=4000.0 + 1e-9).contains(&m), "{m}"),
                OutlierKind::Burst => assert!((500.0 - 1e-9..=2500.0 + 1e-9).contains(&m), "{m}"),
                _ => assert_eq!(m, 0.0),
            }
        }
        // The burst is 6 consecutive samples of one group with one offset.
        let idx: Vec<usize> = (0..n)
            .filter(|&i| sim.truth[i].kind == OutlierKind::Burst)
            .collect();
        assert_eq!(idx.last().map(|l| l - idx[0]), Some(5));
        assert!(
            idx.iter()
                .all(|&i| sim.rows[i].group == sim.rows[idx[0]].group)
        );
        // Separate random streams: without outliers, every other sample is
        // bit-identical.
        let quiet = RotationSpec {
            errors: ErrorSpec {
                spike_fraction: 0.0,
                bursts: 0,
                ..base.errors
            },
            ..base.clone()
        };
        let q = simulate_rotation(&quiet, 9).unwrap();
        for i in 0..n {
            if sim.truth[i].kind == OutlierKind::None {
                assert_eq!(sim.rows[i], q.rows[i]);
            } else {
                let d = sim.rows[i].reading.b - q.rows[i].reading.b;
                assert!((d - Vector3::from(sim.truth[i].offset_nt)).norm() < 1e-6);
            }
        }
    }

    #[test]
    fn earth_frame_disturbance_follows_the_attitude() {
        let d = Disturbance {
            start: 3,
            count: 2,
            ned_nt: [600.0, 0.0, 900.0],
        };
        let spec = WellSpec {
            stations: 10,
            disturbance: Some(d),
            ..WellSpec::default()
        };
        let sim = simulate_well(&spec, 4).unwrap();
        let calm = simulate_well(
            &WellSpec {
                disturbance: None,
                ..spec.clone()
            },
            4,
        )
        .unwrap();
        for i in 0..10 {
            let t = &sim.truth[i];
            let diff = sim.rows[i].reading.b - calm.rows[i].reading.b;
            if (3..5).contains(&i) {
                assert_eq!(t.kind, OutlierKind::Disturbed);
                // S·R·d on the tool axes (S near identity rescales x, y by 1 %).
                let s = sim.params.groups[0].interference().soft_iron;
                let want = s * earth_to_tool(&t.attitude) * Vector3::from(d.ned_nt);
                assert!((diff - want).norm() < 1e-6, "{diff} vs {want}");
                // The recorded offset is R·d, a rotation of d: |d| = 1081.665 nT
                // whatever the attitude (1e-3: the printed digits).
                assert!((Vector3::from(t.offset_nt).norm() - 1081.665).abs() < 1e-3);
            } else {
                assert_eq!(diff, Vector3::zeros());
            }
        }
        // The path: md, build and hold, turn.
        assert_eq!(sim.rows[9].md, Some(570.0));
        assert!((sim.truth[9].attitude.inc_deg - (2.0 + 1.5 * 9.0)).abs() < 1e-12);
        let long = simulate_well(
            &WellSpec {
                stations: 100,
                ..WellSpec::default()
            },
            1,
        )
        .unwrap();
        assert_eq!(long.truth[99].attitude.inc_deg, 70.0);
        assert!((long.truth[99].attitude.azi_deg - (40.0 + 0.5 * 99.0)).abs() < 1e-9);
    }

    /// A rotation test's earth-frame field is the Earth's field moved by a
    /// fixed vector: without interference and noise every reading is the
    /// forward model in the field `B_ned + d` (a closed form independent of
    /// `earth_to_tool`), so the readings' azimuth is the bearing measured
    /// from that field's horizontal direction, the Bx–By circle stays
    /// centred, and every row is marked disturbed.
    #[test]
    fn rotation_earth_field_is_a_moved_earth_field() {
        let casing = EarthField {
            nt: [1500.0, 0.0, 0.0],
            frame: EarthFrame::Bearing,
        };
        let spec = RotationSpec {
            inc_deg: 70.0,
            azimuths_deg: vec![30.0, 120.0, 210.0, 300.0],
            samples_per_station: 1,
            errors: ErrorSpec::none(),
            earth_field: Some(casing),
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&spec, 3).unwrap();
        assert_eq!(sim.params.n_disturbed, sim.rows.len());
        let r = spec.reference;
        for (g, &azi) in spec.azimuths_deg.iter().enumerate() {
            let a = azi.to_radians();
            // The moved field: north, east, down.
            let (n, e, d) = (r.bh_nt() + 1500.0 * a.cos(), 1500.0 * a.sin(), r.bv_nt());
            let moved = Reference::new(
                (n * n + e * e + d * d).sqrt(),
                d.atan2(n.hypot(e)).to_degrees(),
            )
            .unwrap();
            let shift = e.atan2(n).to_degrees();
            let (mut sx, mut sy, mut k) = (0.0, 0.0, 0);
            for (row, t) in sim
                .rows
                .iter()
                .zip(&sim.truth)
                .filter(|(row, _)| row.group == g)
            {
                assert_eq!(t.kind, OutlierKind::Disturbed);
                let att = TrueAttitude {
                    azi_deg: wrap_deg(azi - shift),
                    ..t.attitude
                };
                let want = forward(&att, &moved, 1.0).b;
                assert!(
                    (row.reading.b - want).norm() < 1e-6,
                    "{} vs {want}",
                    row.reading.b
                );
                let got = attitude(&row.reading.g, &row.reading.b)
                    .unwrap()
                    .azi_deg
                    .unwrap();
                assert!((got - wrap_deg(azi - shift)).abs() < 1e-9);
                // The truth keeps the undisturbed bearing.
                assert_eq!(t.attitude.azi_deg, azi);
                sx += row.reading.b.x;
                sy += row.reading.b.y;
                k += 1;
            }
            assert!(sx.abs() / (k as f64) < 1e-6 && sy.abs() / (k as f64) < 1e-6);
        }
        // Out of range: refused, named.
        let bad = RotationSpec {
            earth_field: Some(EarthField {
                nt: [0.0, f64::NAN, 0.0],
                frame: EarthFrame::Ned,
            }),
            ..spec.clone()
        };
        assert!(
            matches!(simulate_rotation(&bad, 1), Err(SimError::Invalid(m)) if m.contains("earth-frame"))
        );
    }

    /// `--bursts 1000000000` ran unbounded, `--toolface-step-deg 0.001`
    /// reached 5.5 GB and `well --stations 50000000` 4.5 GB: such specs are
    /// refused with a typed error before anything is allocated.
    #[test]
    fn oversized_specs_are_refused_before_allocating() {
        // Never print an accepted (large) simulation.
        let refused = |r: Result<Simulation, SimError>| match r {
            Ok(sim) => panic!("accepted: {} rows", sim.rows.len()),
            Err(e) => e,
        };
        let r = RotationSpec {
            samples_per_station: 10,
            ..clean_rotation()
        };
        let e = refused(simulate_rotation(
            &RotationSpec {
                toolface_step_deg: 0.001,
                ..r.clone()
            },
            1,
        ));
        // 360 000 stations × 10 samples × 2 groups.
        assert_eq!(
            e,
            SimError::TooManyRows {
                requested: 360_000 * 10 * 2,
                max: MAX_ROWS
            }
        );
        // Just over the limit: 2 × 100 001 stations of 10 samples.
        let e = refused(simulate_rotation(
            &RotationSpec {
                toolface_step_deg: 360.0 / 100_001.0,
                ..r.clone()
            },
            1,
        ));
        assert!(
            matches!(
                e,
                SimError::TooManyRows {
                    requested: 2_000_020,
                    ..
                }
            ),
            "{e:?}"
        );
        for step in [1e-300, f64::MIN_POSITIVE] {
            let e = refused(simulate_rotation(
                &RotationSpec {
                    toolface_step_deg: step,
                    ..r.clone()
                },
                1,
            ));
            assert!(matches!(e, SimError::TooManyRows { .. }), "{e:?}");
        }
        let w = WellSpec {
            stations: 50_000_000,
            ..WellSpec::default()
        };
        assert_eq!(
            refused(simulate_well(&w, 1)),
            SimError::TooManyRows {
                requested: 50_000_000,
                max: MAX_ROWS
            }
        );
        // Bursts: at most the rows, checked before the burst loop runs.
        let rows = 72 * 10 * 2;
        for (bursts, burst_len) in [(1_000_000_000, 6), (rows / 6 + 1, 6), (1, rows + 1)] {
            let errors = ErrorSpec {
                bursts,
                burst_len,
                ..ErrorSpec::none()
            };
            let e = refused(simulate_rotation(
                &RotationSpec {
                    errors,
                    ..r.clone()
                },
                1,
            ));
            assert_eq!(
                e,
                SimError::TooManyBursts {
                    bursts,
                    burst_len,
                    rows
                }
            );
        }
        // Exactly at the limit of bursts × length: accepted (each burst fits
        // a group of 720 rows).
        let errors = ErrorSpec {
            bursts: rows / 6,
            burst_len: 6,
            ..ErrorSpec::none()
        };
        let sim = simulate_rotation(
            &RotationSpec {
                errors,
                ..r.clone()
            },
            1,
        )
        .unwrap();
        assert_eq!(sim.rows.len(), rows);
    }

    /// Many azimuths: the rows are counted before anything else, and a
    /// repeated azimuth is found in linear time (the check was quadratic in
    /// the number of azimuths, so a long list hung before the row limit).
    #[test]
    fn long_azimuth_lists_are_checked_in_linear_time() {
        let n = 2_500_000;
        let azimuths_deg: Vec<f64> = (0..n).map(|i| i as f64 * (360.0 / n as f64)).collect();
        let spec = RotationSpec {
            azimuths_deg,
            toolface_step_deg: 360.0,
            samples_per_station: 1,
            ..clean_rotation()
        };
        match simulate_rotation(&spec, 1) {
            Err(SimError::TooManyRows { requested, .. }) => assert_eq!(requested, n as u128),
            other => panic!("{:?}", other.map(|s| s.rows.len())),
        }
        let mut spec = RotationSpec {
            azimuths_deg: spec.azimuths_deg[..200_000].to_vec(),
            ..spec
        };
        spec.azimuths_deg.push(spec.azimuths_deg[123]);
        match simulate_rotation(&spec, 1) {
            Err(SimError::Invalid(m)) => assert!(m.contains("given twice"), "{m}"),
            other => panic!("{:?}", other.map(|s| s.rows.len())),
        }
    }

    /// The library holds the same ranges as the command line: every float
    /// parameter outside its range (or NaN) is refused.
    #[test]
    fn out_of_range_parameters_are_refused() {
        let r = clean_rotation();
        let rot = |f: &dyn Fn(&mut RotationSpec)| {
            let mut s = r.clone();
            f(&mut s);
            simulate_rotation(&s, 1)
        };
        type Edit<T> = Box<dyn Fn(&mut T)>;
        let cases: Vec<(&str, Edit<RotationSpec>)> = vec![
            // (A dip beyond ±90° cannot be built: `Reference::new` refuses it.)
            (
                "field",
                Box::new(|s| s.reference = Reference::new(1e23, 65.0).unwrap()),
            ),
            (
                "field",
                Box::new(|s| s.reference = Reference::new(1e-320, 65.0).unwrap()),
            ),
            ("toolface start", Box::new(|s| s.toolface_start_deg = 1e300)),
            ("azimuths", Box::new(|s| s.azimuths_deg = vec![360.0])),
            ("azimuths", Box::new(|s| s.azimuths_deg = vec![f64::NAN])),
            (
                "hard iron",
                Box::new(|s| s.errors.hard_iron = HardIronSpec::Fixed([0.0, 0.0, 1e6])),
            ),
            (
                "soft iron scale",
                Box::new(|s| s.errors.soft_iron_scale = [2.5, 1.0]),
            ),
            ("cross", Box::new(|s| s.errors.soft_iron_cross = 0.6)),
            (
                "magnetometer noise",
                Box::new(|s| s.errors.noise_nt = 1e300),
            ),
            (
                "accelerometer noise",
                Box::new(|s| s.errors.noise_g = f64::NAN),
            ),
            (
                "spike fraction",
                Box::new(|s| s.errors.spike_fraction = -0.1),
            ),
            (
                "spike magnitude",
                Box::new(|s| s.errors.spike_nt = [0.0, 1e300]),
            ),
            (
                "burst magnitude",
                Box::new(|s| s.errors.burst_nt = [5.0, 1.0]),
            ),
        ];
        for (what, f) in &cases {
            match rot(f.as_ref()) {
                Err(SimError::Invalid(m)) => assert!(m.contains(what), "{what}: {m}"),
                other => panic!("{what}: {other:?}"),
            }
        }
        let well = |f: &dyn Fn(&mut WellSpec)| {
            let mut s = WellSpec::default();
            f(&mut s);
            simulate_well(&s, 1)
        };
        let cases: Vec<(&str, Edit<WellSpec>)> = vec![
            ("md start", Box::new(|s| s.md_start_m = -1.0)),
            ("md step", Box::new(|s| s.md_step_m = 1001.0)),
            ("build rate", Box::new(|s| s.build_deg_per_30m = 31.0)),
            ("turn rate", Box::new(|s| s.turn_deg_per_30m = -1e300)),
            ("start azimuth", Box::new(|s| s.start_azi_deg = 360.0)),
            (
                "disturbance vector",
                Box::new(|s| {
                    s.disturbance = Some(Disturbance {
                        start: 0,
                        count: 1,
                        ned_nt: [0.0, 0.0, 1e300],
                    })
                }),
            ),
        ];
        for (what, f) in &cases {
            match well(f.as_ref()) {
                Err(SimError::Invalid(m)) => assert!(m.contains(what), "{what}: {m}"),
                other => panic!("{what}: {other:?}"),
            }
        }
    }

    #[test]
    fn invalid_specs_are_errors() {
        let bad = |r: Result<Simulation, SimError>, what: &str| match r {
            Err(SimError::Invalid(m)) => assert!(m.contains(what), "{m}"),
            Err(e) => panic!("{what}: {e}"),
            Ok(_) => panic!("accepted a spec with a bad {what}"),
        };
        let r = clean_rotation();
        bad(
            simulate_rotation(
                &RotationSpec {
                    inc_deg: 0.0,
                    ..r.clone()
                },
                1,
            ),
            "inclination",
        );
        bad(
            simulate_rotation(
                &RotationSpec {
                    azimuths_deg: vec![],
                    ..r.clone()
                },
                1,
            ),
            "azimuth",
        );
        bad(
            simulate_rotation(
                &RotationSpec {
                    azimuths_deg: vec![10.0, 10.0],
                    ..r.clone()
                },
                1,
            ),
            "twice",
        );
        bad(
            simulate_rotation(
                &RotationSpec {
                    toolface_step_deg: 0.0,
                    ..r.clone()
                },
                1,
            ),
            "toolface step",
        );
        bad(
            simulate_rotation(
                &RotationSpec {
                    samples_per_station: 0,
                    ..r.clone()
                },
                1,
            ),
            "samples",
        );
        let e = ErrorSpec {
            noise_nt: -1.0,
            ..ErrorSpec::none()
        };
        bad(
            simulate_rotation(
                &RotationSpec {
                    errors: e,
                    ..r.clone()
                },
                1,
            ),
            "noise",
        );
        let e = ErrorSpec {
            soft_iron_scale: [1.0, 0.0],
            ..ErrorSpec::none()
        };
        bad(
            simulate_rotation(
                &RotationSpec {
                    errors: e,
                    ..r.clone()
                },
                1,
            ),
            "soft iron",
        );
        let e = ErrorSpec {
            spike_nt: [5.0, 1.0],
            ..ErrorSpec::none()
        };
        bad(
            simulate_rotation(
                &RotationSpec {
                    errors: e,
                    ..r.clone()
                },
                1,
            ),
            "spike magnitude",
        );
        let w = WellSpec::default();
        bad(
            simulate_well(
                &WellSpec {
                    runs: 0,
                    ..w.clone()
                },
                1,
            ),
            "runs",
        );
        bad(
            simulate_well(
                &WellSpec {
                    md_step_m: 0.0,
                    ..w.clone()
                },
                1,
            ),
            "md step",
        );
        let d = Disturbance {
            start: 149,
            count: 2,
            ned_nt: [0.0; 3],
        };
        bad(
            simulate_well(
                &WellSpec {
                    disturbance: Some(d),
                    ..w.clone()
                },
                1,
            ),
            "disturbed",
        );
        // An invalid reference cannot reach the simulator (`Reference`
        // checks its ranges when it is built); a valid one outside the
        // Earth's range is refused by the simulator.
        assert!(Reference::new(-1.0, w.reference.dip_deg()).is_err());
        let rf = Reference::new(FIELD_NT.0 / 2.0, w.reference.dip_deg()).unwrap();
        bad(
            simulate_well(&WellSpec { reference: rf, ..w }, 1),
            "total field",
        );
    }
}
