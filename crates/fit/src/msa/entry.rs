//! The entry points: [`msa`] (with the change-point search),
//! [`msa_fixed`] on a fixed station set and [`msa_records`].

use super::change::locate_change;
use super::options::MsaOptions;
use super::report::MsaReport;
use super::solve::msa_impl;
use super::station::{Station, stations_from_records};
use crate::FitError;
use magfix_core::{Reference, SurveyRecord};

/// Brooks multi-station analysis of one group's stations against a reference
/// field. See the [module documentation](super) for the model, objective,
/// uncertainty, estimability rules and outlier handling.
///
/// Errors: fewer stations than the minimum; a non-finite station, zero
/// gravity or zero field; invalid options; a non-finite solve.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, G_STANDARD, Vector3};
/// use magfix_fit::msa::{msa, MsaOptions, Station};
/// let r = Reference::new(48_000.0, 60.0)?;
/// // Five stations are too few for three biases (minimum 10).
/// let st: Vec<Station> = (0..5).map(|i| {
///     let s = forward(&TrueAttitude { inc_deg: 45.0, azi_deg: 30.0 * i as f64, gtf_deg: 0.0 }, &r, 1.0);
///     Station::new(s.g, s.b)
/// }).collect();
/// assert!(msa(&st, &r, &MsaOptions::default()).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn msa(
    stations: &[Station],
    reference: &Reference,
    opts: &MsaOptions,
) -> Result<MsaReport, FitError> {
    let (mut rep, fit) = msa_impl(stations, reference, opts, None)?;
    rep.axial_change = locate_change(stations, reference, opts, &fit);
    Ok(rep)
}

/// [`msa`] on a fixed set of stations: the stations with `keep[i] = false`
/// are left out of the solve and no outlier exclusion is done (their
/// z-scores are still reported). Used to compare models on one common set
/// of stations; no change-point search ([`MsaReport::axial_change`] is
/// `None`).
///
/// Errors: those of [`msa`], and `keep` not of the stations' length.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::msa::{msa_fixed, MsaOptions, Station};
/// let r = Reference::new(48_000.0, 60.0)?;
/// let st: Vec<Station> = (0..24).map(|i| {
///     let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
///     let s = forward(&att, &r, 1.0);
///     Station::new(s.g, s.b + Vector3::new(0.0, 0.0, 300.0))
/// }).collect();
/// let keep: Vec<bool> = (0..24).map(|i| i != 3).collect();
/// let rep = msa_fixed(&st, &r, &MsaOptions::default(), &keep)?;
/// assert_eq!(rep.n_used, 23);
/// assert!(rep.stations[3].excluded.is_some());
/// assert!((rep.bias[2].value - 300.0).abs() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn msa_fixed(
    stations: &[Station],
    reference: &Reference,
    opts: &MsaOptions,
    keep: &[bool],
) -> Result<MsaReport, FitError> {
    if keep.len() != stations.len() {
        return Err(FitError::Dimension {
            what: "MSA station mask".into(),
            expected: stations.len(),
            got: keep.len(),
        });
    }
    msa_impl(stations, reference, opts, Some(keep)).map(|(rep, _)| rep)
}

/// [`msa`] on survey records: groups them with [`stations_from_records`].
///
/// ```
/// use magfix_fit::msa::{msa_records, MsaOptions};
/// let r = magfix_core::Reference::new(50_000.0, 70.0)?;
/// assert!(msa_records(&[], &r, &MsaOptions::default()).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn msa_records(
    records: &[SurveyRecord],
    reference: &Reference,
    opts: &MsaOptions,
) -> Result<MsaReport, FitError> {
    msa(&stations_from_records(records)?, reference, opts)
}
