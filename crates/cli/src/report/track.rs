//! A well's trajectory from one run's rows, for the trajectory figure:
//! stations reduced and positioned by `magfix::survey` (no numerics here).

use magfix::RowResult;
use magfix::survey::{LengthUnit, Reading, TieOn, Trajectory, minimum_curvature, reduce_stations};
use magfix_core::Reference;

/// A run's trajectory and what its azimuths were measured from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Track {
    pub trajectory: Trajectory,
    /// True north (the declination is known) or magnetic north.
    pub true_north: bool,
    /// Stations whose azimuth was undefined (0° used: vertical).
    pub n_azimuth_undefined: usize,
}

/// The trajectory of one run: its rows' stations (repeated readings
/// reduced, screened-out rows left out; the raw run keeps every row) by
/// minimum curvature from a vertical tie-on at md 0.
pub(crate) fn track(
    g: &super::data::GroupData,
    rows: &[RowResult],
    raw_method: bool,
    reference: Option<&Reference>,
) -> Result<Track, String> {
    let true_north = reference.and_then(|r| r.declination_deg()).is_some();
    let readings: Vec<Reading<(Option<u32>, usize)>> = g
        .records
        .iter()
        .zip(rows)
        .map(|(rec, r)| {
            let a = if raw_method { r.azi_raw_deg } else { r.azi_deg };
            Reading {
                station: (rec.station, if rec.station.is_some() { 0 } else { rec.row }),
                md: rec.md.unwrap_or(f64::NAN),
                inc_deg: r.inc_deg,
                azi_deg: a.map(|a| reference.and_then(|rf| rf.true_azimuth_deg(a)).unwrap_or(a)),
                excluded: !raw_method && r.noise,
            }
        })
        .collect();
    let reduced = reduce_stations(&readings).map_err(|e| e.to_string())?;
    let n_azimuth_undefined = reduced
        .stations
        .iter()
        .filter(|s| s.azi_deg.is_none())
        .count();
    let stations: Vec<_> = reduced.stations.iter().map(|s| s.station()).collect();
    if stations.is_empty() {
        return Err("no station with a usable reading".into());
    }
    let trajectory = minimum_curvature(&stations, &TieOn::default(), LengthUnit::Metre)
        .map_err(|e| format!("the stations cannot be positioned: {e}"))?;
    Ok(Track {
        trajectory,
        true_north,
        n_azimuth_undefined,
    })
}
