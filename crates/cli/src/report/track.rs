//! A well's trajectory from one run's rows, for the trajectory figure:
//! stations reduced and positioned, and their uncertainty under the OWSG
//! tool code of what the run did, by `magfix::survey` (no numerics here).

use magfix::survey::{
    Environment, ErrorModel, LengthUnit, MagneticCorrection, Reading, ReferenceQuality, TieOn,
    ToolChoice, Trajectory, Uncertainty, minimum_curvature, owsg_mwd_code, propagate,
    reduce_stations,
};
use magfix::{GroupSummary, ReferenceUncertainty, RowResult};
use magfix_core::Reference;

/// A run's trajectory and what its azimuths were measured from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Track {
    pub trajectory: Trajectory,
    /// True north (the declination is known) or magnetic north.
    pub true_north: bool,
    /// Stations whose azimuth was undefined (0° used: vertical).
    pub n_azimuth_undefined: usize,
    /// The positional uncertainty under the run's tool code, or why there
    /// is none.
    pub uncertainty: Result<TrackUncertainty, String>,
}

/// The error model's result along a run's trajectory.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrackUncertainty {
    /// The tool code, and the substitution when set A lacks the one that
    /// fits.
    pub choice: ToolChoice,
    /// The reference quality the code was chosen for.
    pub quality: ReferenceQuality,
    /// Whether `quality` was assumed (an exact or user-given reference
    /// uncertainty has no OWSG class: a standard model's is used).
    pub quality_assumed: bool,
    /// One entry per trajectory point.
    pub u: Uncertainty,
}

/// What a run did to the azimuths, from its summary: MSA, an axial or
/// rotation-test correction, or nothing (the raw run).
pub(crate) fn correction_of(summary: &GroupSummary, raw_method: bool) -> MagneticCorrection {
    if raw_method {
        MagneticCorrection::Nothing
    } else if summary.msa.is_some() {
        MagneticCorrection::MultiStation
    } else if summary.short_collar.is_some() || summary.axial.is_some() || summary.radial.is_some()
    {
        MagneticCorrection::Axial
    } else {
        MagneticCorrection::Nothing
    }
}

/// The OWSG reference class of the correction's reference uncertainty;
/// `true` when none applies and a standard model's was assumed.
pub(crate) fn reference_quality(u: &ReferenceUncertainty) -> (ReferenceQuality, bool) {
    use magfix::ReferenceKind;
    match u {
        ReferenceUncertainty::Owsg(ReferenceKind::StandardModel) => (ReferenceQuality::Srgm, false),
        ReferenceUncertainty::Owsg(ReferenceKind::Ifr1) => (ReferenceQuality::Ifr1, false),
        ReferenceUncertainty::Owsg(ReferenceKind::Ifr2) => (ReferenceQuality::Ifr2, false),
        ReferenceUncertainty::Exact | ReferenceUncertainty::Given(_) => {
            (ReferenceQuality::Srgm, true)
        }
    }
}

/// The trajectory of one run: its rows' stations (repeated readings
/// reduced, screened-out rows left out; the raw run keeps every row) by
/// minimum curvature from a vertical tie-on at md 0, and with a reference
/// their uncertainty under the OWSG code of `correction` (the field, dip
/// and declination of the reference; without a declination the azimuths
/// are magnetic and the declination 0).
pub(crate) fn track(
    g: &super::data::GroupData,
    rows: &[RowResult],
    raw_method: bool,
    reference: Option<&Reference>,
    correction: MagneticCorrection,
    quality: (ReferenceQuality, bool),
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
    let uncertainty = match reference {
        None => Err("no reference field, which the error model needs".to_string()),
        Some(r) => {
            let choice = owsg_mwd_code(correction, quality.0);
            let env = Environment::new(
                r.total_nt(),
                r.dip_deg(),
                r.declination_deg().unwrap_or(0.0),
            );
            ErrorModel::builtin(choice.code)
                .and_then(|m| propagate(&trajectory, &m, &env))
                .map(|u| TrackUncertainty {
                    choice,
                    quality: quality.0,
                    quality_assumed: quality.1,
                    u,
                })
                .map_err(|e| format!("{}: {e}", choice.code))
        }
    };
    Ok(Track {
        trajectory,
        true_north,
        n_azimuth_undefined,
        uncertainty,
    })
}
