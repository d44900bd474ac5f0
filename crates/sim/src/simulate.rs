//! The two simulations: [`simulate_rotation`] and [`simulate_well`].

use crate::error::{SimError, invalid, within};
use crate::generate::{Plan, generate, rng, stream};
use crate::limits::*;
use crate::output::{SimSpec, Simulation};
use crate::rotation::RotationSpec;
use crate::well::{Toolface, WellSpec};
use magfix_core::{Reference, TrueAttitude, wrap_deg};
use rand::Rng;

pub(crate) fn check_reference(r: &Reference) -> Result<(), SimError> {
    // `Reference` checked its own ranges when it was built; the simulator
    // keeps to the Earth's.
    within("total field (nT)", r.total_nt(), FIELD_NT.0, FIELD_NT.1)
}

/// Rows of `groups × stations × samples`, refused above [`MAX_ROWS`].
pub(crate) fn row_count(groups: usize, stations: u128, samples: usize) -> Result<usize, SimError> {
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

pub(crate) fn azimuth_label(a: f64) -> String {
    if a.fract() == 0.0 && (0.0..1000.0).contains(&a) {
        format!("azi{:03}", a as u32)
    } else {
        format!("azi{a}")
    }
}

/// Simulates a rotation bench test (see the [module docs](super)).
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

/// Simulates a well survey (see the [module docs](super)).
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
