//! The build-and-turn well's spec ([`WellSpec`]): trajectory, toolface,
//! disturbances and BHA changes.

use crate::sensor::ErrorSpec;
use magfix_core::{GUnit, Reference};
use serde::Serialize;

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
    /// while turning 0.5°/30 m from 40°; no spikes or bursts; F = 50 000 nT,
    /// D = 65°.
    ///
    /// ```
    /// use magfix_core::Reference;
    /// let s = magfix_sim::WellSpec::default();
    /// assert_eq!(s.reference, Reference::new(50_000.0, 65.0)?);
    /// assert_eq!((s.stations, s.md_start_m, s.md_step_m), (150, 300.0, 30.0));
    /// assert_eq!((s.errors.spike_fraction, s.errors.bursts), (0.0, 0));
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    fn default() -> Self {
        Self {
            reference: const_reference!(50_000.0, 65.0),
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
