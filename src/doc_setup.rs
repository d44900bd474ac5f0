//! The setups the facade's doc examples share (hidden from the docs, not
//! part of the API: it may change without notice). Each example calls one
//! of these on a hidden line instead of repeating the same simulation.

use crate::{CorrectOptions, Method};
use magfix_core::SurveyRecord;
use magfix_sim::{ErrorSpec, RotationSpec, SimError, Simulation, simulate_rotation};

/// The records of a simulation, one per row in order: row index, station
/// and measured depth as simulated.
///
/// ```
/// use magfix::simulate::{simulate_well, WellSpec};
/// let sim = simulate_well(&WellSpec { stations: 20, ..WellSpec::default() }, 3)?;
/// let records = magfix::doc_setup::records(&sim);
/// assert_eq!(records.len(), 20);
/// assert_eq!((records[5].row, records[5].station), (5, Some(5)));
/// assert!(records[5].md.is_some());
/// # Ok::<(), magfix::simulate::SimError>(())
/// ```
pub fn records(sim: &Simulation) -> Vec<SurveyRecord> {
    sim.rows
        .iter()
        .enumerate()
        .map(|(i, r)| SurveyRecord {
            row: i,
            station: Some(r.station as u32),
            md: r.md,
            sample: r.reading,
        })
        .collect()
}

/// The paper's method on a simulated rotation test, seed 1: one group at
/// azimuth 79°, 12 toolface stations 30° apart × 2 samples, the default
/// spec's hard iron (120, −80, 650) nT and 25 nT noise, no spikes or bursts;
/// the options run [`Method::Paper`] against the spec's reference.
///
/// ```
/// let (records, opts) = magfix::doc_setup::paper_rotation()?;
/// assert_eq!(records.len(), 24);
/// assert_eq!(opts.method, magfix::Method::Paper);
/// assert!(opts.reference.is_some());
/// # Ok::<(), magfix::simulate::SimError>(())
/// ```
pub fn paper_rotation() -> Result<(Vec<SurveyRecord>, CorrectOptions), SimError> {
    let spec = RotationSpec {
        azimuths_deg: vec![79.0],
        toolface_step_deg: 30.0,
        samples_per_station: 2,
        errors: ErrorSpec {
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        ..RotationSpec::default()
    };
    let sim = simulate_rotation(&spec, 1)?;
    let opts = CorrectOptions {
        method: Method::Paper,
        reference: Some(spec.reference),
        ..CorrectOptions::default()
    };
    Ok((records(&sim), opts))
}
