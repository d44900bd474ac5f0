//! The rotation bench test's spec ([`RotationSpec`]) and its earth-frame
//! field ([`EarthField`]).

use crate::sensor::{ErrorSpec, HardIronSpec};
use magfix_core::{GUnit, Reference};
use serde::Serialize;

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
    ///
    /// ```
    /// use magfix_core::Reference;
    /// let s = magfix_sim::RotationSpec::default();
    /// assert_eq!(s.reference, Reference::new(50_000.0, 65.0)?);
    /// assert_eq!((s.inc_deg, s.samples_per_station), (30.0, 10));
    /// assert_eq!(s.azimuths_deg, [30.0, 60.0, 120.0, 150.0, 210.0, 240.0, 300.0, 330.0]);
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    fn default() -> Self {
        Self {
            reference: const_reference!(50_000.0, 65.0),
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
    /// assert_eq!(Ok(spec.reference), magfix_core::Reference::new(50_050.0, 45.2));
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
            reference: const_reference!(50_050.0, 45.2),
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
