//! What a simulation returns: the rows, their truth and the parameters of
//! each group.

use crate::rotation::RotationSpec;
use crate::well::WellSpec;
use magfix_core::{Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
use serde::Serialize;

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
    /// [`BhaChange`](super::BhaChange)'s from the change on).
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
