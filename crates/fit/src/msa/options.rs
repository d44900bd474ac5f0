//! The options of the solve and their validation.

use super::terms::{MsaTerms, NP};
use crate::FitError;
use crate::lm::LmOptions;
use crate::owsg::{ReferenceKind, ReferencePrior};
use magfix_core::Reference;

/// Options of [`msa`](super::msa).
///
/// ```
/// use magfix_fit::msa::{MsaOptions, MsaTerms};
/// let o = MsaOptions { terms: MsaTerms::BiasesAndScales, sigma_b_nt: Some(30.0), ..MsaOptions::default() };
/// assert_eq!(o.max_toolface_gap_deg, 100.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MsaOptions {
    /// Terms to estimate. Default [`MsaTerms::Biases`].
    pub terms: MsaTerms,
    /// Prior magnetometer noise per sample and component, nT (1σ), when
    /// known. Used as the floor of the outlier scale and for
    /// [`MsaReport::variance_factor`](super::MsaReport::variance_factor); the reported sigmas are a-posteriori.
    pub sigma_b_nt: Option<f64>,
    /// Largest toolface gap (degrees) for which the radial terms are
    /// estimated. Default 100.
    pub max_toolface_gap_deg: f64,
    /// Stations below this inclination (degrees) use magnetic toolface for
    /// the gap. Default 3.
    pub low_inc_deg: f64,
    /// Smallest axial sensitivity for which bz, sz are confident. Default 0.25.
    pub min_axial_sensitivity: f64,
    /// Largest variance inflation factor of a confident term. Default 25.
    pub max_vif: f64,
    /// Minimum number of stations in the solve; `None`: `2p + 4`.
    pub min_stations: Option<usize>,
    /// Family-wise false-alarm probability of the outlier test. Default 0.01.
    pub outlier_false_alarm: f64,
    /// Smallest robust z-score that excludes a station. Default 3.
    pub min_outlier_z: f64,
    /// Largest fraction of stations excluded as outliers. Default 0.3.
    pub max_outlier_fraction: f64,
    /// Floor of the outlier scale when no prior or repeat noise is known, nT.
    /// Default 1.
    pub min_noise_nt: f64,
    /// Maximum solve → exclude rounds. Default 8.
    pub max_rounds: usize,
    /// Options of the inner Levenberg–Marquardt solve.
    pub lm: LmOptions,
    /// Gaussian prior of the reference field's own error: with `Some`, the
    /// corrections ΔF (total, nT) and ΔD (dip, degrees) of the reference are
    /// estimated with the rest ([`MsaReport::reference_correction`](super::MsaReport::reference_correction)); with
    /// `None` the reference is taken as exact. Default: the OWSG standard
    /// model ([`ReferenceKind::StandardModel`](crate::owsg::ReferenceKind)).
    pub reference_prior: Option<ReferencePrior>,
    /// Terms of the model held at their neutral value (0 nT, scale 1, sxy 0)
    /// though the data might determine them, in [`ALL_TERM_NAMES`](super::ALL_TERM_NAMES) order:
    /// how a caller compares nested models (e.g. the x–y soft-iron block
    /// without sz). Held terms are reported [`Estimability::No`](super::Estimability::No). Default none.
    pub held: [bool; NP],
}

impl Default for MsaOptions {
    fn default() -> Self {
        Self {
            terms: MsaTerms::Biases,
            sigma_b_nt: None,
            max_toolface_gap_deg: 100.0,
            low_inc_deg: 3.0,
            min_axial_sensitivity: 0.25,
            max_vif: 25.0,
            min_stations: None,
            outlier_false_alarm: 0.01,
            min_outlier_z: 3.0,
            max_outlier_fraction: 0.3,
            min_noise_nt: 1.0,
            max_rounds: 8,
            lm: LmOptions::default(),
            reference_prior: Some(ReferenceKind::StandardModel.prior()),
            held: [false; NP],
        }
    }
}

pub(super) fn validate(reference: &Reference, o: &MsaOptions) -> Result<(), FitError> {
    Reference::new(reference.total_nt(), reference.dip_deg())?;
    let pos = |x: f64| x.is_finite() && x > 0.0;
    let ok = o.sigma_b_nt.is_none_or(pos)
        && pos(o.max_toolface_gap_deg)
        && o.low_inc_deg.is_finite()
        && o.min_axial_sensitivity.is_finite()
        && pos(o.max_vif)
        && pos(o.outlier_false_alarm)
        && o.outlier_false_alarm < 1.0
        && pos(o.min_outlier_z)
        && (0.0..1.0).contains(&o.max_outlier_fraction)
        && pos(o.min_noise_nt)
        && o.max_rounds >= 1
        && o.reference_prior.is_none_or(|p| p.is_valid());
    if ok {
        Ok(())
    } else {
        Err(FitError::InvalidInput(format!("invalid MSA options {o:?}")))
    }
}
