//! Readings at attitudes the caller gives ([`simulate_stations`]): the
//! simulator's lowest level, with any tool-frame interference (a full
//! soft-iron matrix: z scale, cross terms, a rotation about the tool axis),
//! earth-frame disturbances at chosen stations and the noise-only twin of
//! every reading. The attitude helpers [`rotation_attitudes`] and
//! [`build_and_turn`] make the two usual trajectories.

use crate::error::{SimError, invalid, within};
use crate::generate::{reading, rng, stream};
use crate::limits::*;
use crate::simulate::check_reference;
use magfix_core::{GUnit, Interference, Reference, Sample, TrueAttitude, wrap_deg};
use rand::Rng;
use rand_distr::Normal;
use serde::Serialize;

/// An earth-frame disturbance (NED, nT) added to the true field at one
/// station: a casing shoe, a nearby well. Unlike the interference it is
/// fixed in the earth frame, so its tool-frame image changes with the
/// attitude.
///
/// ```
/// use magfix_sim::StationDisturbance;
/// let d = StationDisturbance { station: 3, ned_nt: [0.0, 400.0, 0.0] };
/// assert_eq!(d.station, 3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StationDisturbance {
    /// Index of the station (in the attitudes given).
    pub station: usize,
    /// The disturbance, north, east, down, nT.
    pub ned_nt: [f64; 3],
}

/// What [`simulate_stations`] simulates at the given attitudes.
///
/// ```
/// use magfix_core::{GUnit, Interference, Matrix3, Reference, Vector3};
/// use magfix_sim::StationSpec;
/// // An axial scale error of 0.5 % and 700 nT of axial hard iron.
/// let spec = StationSpec {
///     interference: Interference::new(
///         Vector3::new(0.0, 0.0, 700.0),
///         Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 1.005)),
///     ),
///     ..StationSpec::new(Reference::new(50_000.0, 65.0)?)
/// };
/// assert_eq!((spec.noise_nt, spec.samples_per_station, spec.g_unit), (0.0, 1, GUnit::G));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StationSpec {
    /// The true earth field.
    pub reference: Reference,
    /// Unit of the gravity readings.
    pub g_unit: GUnit,
    /// Tool-frame interference `B_meas = S (B_true + b)`: hard iron within
    /// ±[`MAX_OFFSET_NT`] nT, the diagonal of `S` within
    /// [`SOFT_IRON_SCALE`], its other entries within
    /// ±[`MAX_SOFT_IRON_CROSS`].
    pub interference: Interference,
    /// Gaussian magnetometer noise, nT per axis (at most [`MAX_NOISE_NT`]).
    pub noise_nt: f64,
    /// Gaussian accelerometer noise, g per axis (at most [`MAX_NOISE_G`]).
    pub noise_g: f64,
    /// Readings per station (at least 1), each with its own noise.
    pub samples_per_station: usize,
    /// Earth-frame disturbances, at most one per station.
    pub disturbances: Vec<StationDisturbance>,
}

impl StationSpec {
    /// No interference, no noise, one reading per station, gravity in g.
    ///
    /// ```
    /// use magfix_core::Reference;
    /// use magfix_sim::StationSpec;
    /// let spec = StationSpec::new(Reference::new(50_000.0, 65.0)?);
    /// assert!(spec.disturbances.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(reference: Reference) -> Self {
        Self {
            reference,
            g_unit: GUnit::G,
            interference: Interference::none(),
            noise_nt: 0.0,
            noise_g: 0.0,
            samples_per_station: 1,
            disturbances: Vec::new(),
        }
    }

    fn validate(&self, stations: usize) -> Result<(), SimError> {
        check_reference(&self.reference)?;
        within("magnetometer noise", self.noise_nt, 0.0, MAX_NOISE_NT)?;
        within("accelerometer noise", self.noise_g, 0.0, MAX_NOISE_G)?;
        if self.samples_per_station == 0 {
            return invalid("samples per station must be at least 1");
        }
        let h = &self.interference.hard_iron;
        if !h.iter().all(|v| v.abs() <= MAX_OFFSET_NT) {
            return invalid(format!(
                "hard iron must be finite and within ±{MAX_OFFSET_NT} nT, got {:?}",
                h.as_slice()
            ));
        }
        let s = &self.interference.soft_iron;
        for i in 0..3 {
            for j in 0..3 {
                if i == j {
                    within(
                        "soft iron scale factor",
                        s[(i, j)],
                        SOFT_IRON_SCALE.0,
                        SOFT_IRON_SCALE.1,
                    )?;
                } else {
                    within(
                        "soft iron cross term",
                        s[(i, j)],
                        -MAX_SOFT_IRON_CROSS,
                        MAX_SOFT_IRON_CROSS,
                    )?;
                }
            }
        }
        let mut seen = vec![false; stations];
        for d in &self.disturbances {
            if d.station >= stations || std::mem::replace(&mut seen[d.station], true) {
                return invalid(format!(
                    "disturbance at station {} of {stations}: out of range or repeated",
                    d.station
                ));
            }
            if !d.ned_nt.iter().all(|v| v.abs() <= MAX_OFFSET_NT) {
                return invalid(format!(
                    "disturbance must be finite and within ±{MAX_OFFSET_NT} nT, got {:?}",
                    d.ned_nt
                ));
            }
        }
        Ok(())
    }
}

/// The readings of [`simulate_stations`], station by station
/// (`samples_per_station` consecutive readings each).
///
/// ```
/// use magfix_core::Reference;
/// use magfix_sim::{StationSpec, rotation_attitudes, simulate_stations};
/// let spec = StationSpec {
///     samples_per_station: 2,
///     ..StationSpec::new(Reference::new(50_000.0, 65.0)?)
/// };
/// let r = simulate_stations(&rotation_attitudes(30.0, 60.0, 4), &spec, 1)?;
/// assert_eq!(r.station, [0, 0, 1, 1, 2, 2, 3, 3]);
/// // No interference and no noise: the readings are their clean twins.
/// assert_eq!(r.meas, r.clean);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StationReadings {
    /// The readings: interference, disturbance and noise.
    pub meas: Vec<Sample>,
    /// The same readings with the same noise but neither interference nor
    /// disturbance: what a perfect correction recovers, so its azimuth error
    /// is the noise floor.
    pub clean: Vec<Sample>,
    /// The station of every reading.
    pub station: Vec<usize>,
}

/// Readings of a tool at `attitudes` (one station each): gravity and the
/// magnetometer from magfix-core's forward model, the interference of
/// `spec` and its disturbances, Gaussian noise. The physics is that of
/// [`simulate_rotation`](crate::simulate_rotation) and
/// [`simulate_well`](crate::simulate_well), without their spikes, bursts and
/// trajectories; the same `seed` gives the same readings.
///
/// Errors: [`SimError::Invalid`] for a parameter out of its range (see
/// [`StationSpec`]), [`SimError::TooManyRows`] above [`MAX_ROWS`] readings.
///
/// ```
/// use magfix_core::{Interference, Matrix3, Reference, TrueAttitude, Vector3, forward};
/// use magfix_sim::{StationDisturbance, StationSpec, rotation_attitudes, simulate_stations};
/// let r = Reference::new(50_000.0, 65.0)?;
/// let interference = Interference::new(Vector3::new(100.0, -50.0, 600.0), Matrix3::identity());
/// let spec = StationSpec {
///     interference,
///     noise_nt: 20.0,
///     samples_per_station: 3,
///     disturbances: vec![StationDisturbance { station: 0, ned_nt: [0.0, 500.0, 0.0] }],
///     ..StationSpec::new(r)
/// };
/// let att = rotation_attitudes(60.0, 30.0, 72);
/// let sim = simulate_stations(&att, &spec, 7)?;
/// assert_eq!((sim.meas.len(), sim.station[5]), (216, 1));
/// // Away from the disturbance, meas − clean is the interference exactly.
/// let (m, c) = (sim.meas[9], sim.clean[9]);
/// assert!((m.b - interference.apply(&c.b)).norm() < 1e-9);
/// // The clean twin is the forward model plus noise only (20 nT per axis).
/// assert!((c.b - forward(&att[3], &r, 1.0).b).norm() < 6.0 * 20.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate_stations(
    attitudes: &[TrueAttitude],
    spec: &StationSpec,
    seed: u64,
) -> Result<StationReadings, SimError> {
    spec.validate(attitudes.len())?;
    let n = (attitudes.len() as u128).saturating_mul(spec.samples_per_station as u128);
    if n > MAX_ROWS as u128 {
        return Err(SimError::TooManyRows {
            requested: n,
            max: MAX_ROWS,
        });
    }
    let one_g = spec.g_unit.one_g();
    let noise_b = Normal::new(0.0, spec.noise_nt).map_err(|e| SimError::Invalid(e.to_string()))?;
    let noise_g =
        Normal::new(0.0, spec.noise_g * one_g).map_err(|e| SimError::Invalid(e.to_string()))?;
    let mut disturbance = vec![None; attitudes.len()];
    for d in &spec.disturbances {
        disturbance[d.station] = Some(d.ned_nt);
    }
    let mut r_noise = rng(seed, stream::NOISE);
    let n = n as usize;
    let mut out = StationReadings {
        meas: Vec::with_capacity(n),
        clean: Vec::with_capacity(n),
        station: Vec::with_capacity(n),
    };
    for (k, att) in attitudes.iter().enumerate() {
        for _ in 0..spec.samples_per_station {
            let r = reading(
                att,
                &spec.reference,
                one_g,
                &spec.interference,
                disturbance[k],
                (&noise_b, &noise_g),
                &mut r_noise,
            );
            out.meas.push(Sample::new(r.g, r.b));
            out.clean.push(Sample::new(r.g, r.b_clean));
            out.station.push(k);
        }
    }
    Ok(out)
}

/// A rotation test's attitudes: `stations` toolfaces `360°/stations` apart
/// from 0°, at a fixed inclination and azimuth (degrees).
///
/// ```
/// let att = magfix_sim::rotation_attitudes(60.0, 30.0, 72);
/// assert_eq!((att.len(), att[1].gtf_deg, att[71].azi_deg), (72, 5.0, 30.0));
/// ```
pub fn rotation_attitudes(inc_deg: f64, azi_deg: f64, stations: usize) -> Vec<TrueAttitude> {
    (0..stations)
        .map(|k| TrueAttitude {
            inc_deg,
            azi_deg,
            gtf_deg: 360.0 * k as f64 / stations as f64,
        })
        .collect()
}

/// A build-and-turn path of `n` stations: inclination and azimuth change
/// linearly from (`inc0`, `azi0`) to (`inc1`, `azi0 + turn`) (degrees),
/// toolface uniform on [0°, 360°) from the seeded attitude stream.
///
/// ```
/// let path = magfix_sim::build_and_turn(50, 10.0, 80.0, 350.0, 20.0, 3);
/// assert_eq!((path[0].inc_deg, path[49].inc_deg, path[49].azi_deg), (10.0, 80.0, 10.0));
/// assert_eq!(path, magfix_sim::build_and_turn(50, 10.0, 80.0, 350.0, 20.0, 3));
/// assert!(path.iter().all(|a| (0.0..360.0).contains(&a.gtf_deg)));
/// ```
pub fn build_and_turn(
    n: usize,
    inc0: f64,
    inc1: f64,
    azi0: f64,
    turn: f64,
    seed: u64,
) -> Vec<TrueAttitude> {
    let mut r = rng(seed, stream::ATTITUDE);
    (0..n)
        .map(|i| {
            let t = if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            TrueAttitude {
                inc_deg: inc0 + (inc1 - inc0) * t,
                azi_deg: wrap_deg(azi0 + turn * t),
                gtf_deg: r.random_range(0.0..360.0),
            }
        })
        .collect()
}
