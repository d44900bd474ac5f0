//! The result every method hands to the shared final stage.

use crate::scatter::StationScatter;
use crate::{
    AxialSummary, EllipseSummary, InterferenceEstimate, Method, MsaSummary, NoiseKind,
    RadialSummary, ReferenceSource, RowNotes, ScreenSummary, ShortCollarSummary, Warning,
};
use magfix_core::SurveyRecord;

use magfix_core::Vector3;

/// What a method produces before the shared final stage: the corrected B
/// per record and the method's diagnostics.
pub(crate) struct Corrected {
    pub azimuth_sigma_deg: Option<f64>,
    /// Per record, the 1σ of its corrected azimuth, degrees, when the
    /// method states one ([`crate::RowResult::azi_sigma_deg`]).
    pub azi_sigma: Option<Vec<Option<f64>>>,
    /// The per-sample azimuth noise, finished by `finish::finish_rows` from the
    /// corrected azimuths it computes.
    pub azimuth_noise: Option<PendingAzimuthNoise>,
    pub method: Method,
    pub method_detail: String,
    pub b_corr: Vec<Vector3<f64>>,
    pub noise: Vec<Option<NoiseKind>>,
    pub cluster: Option<Vec<i32>>,
    pub notes: Option<Vec<RowNotes>>,
    pub reference_source: ReferenceSource,
    pub screening: Option<ScreenSummary>,
    pub ellipse: Option<EllipseSummary>,
    pub radial: Option<RadialSummary>,
    pub axial: Option<AxialSummary>,
    pub msa: Option<MsaSummary>,
    pub short_collar: Option<ShortCollarSummary>,
    pub interference_fit: Option<InterferenceEstimate>,
    pub warnings: Vec<Warning>,
}

impl Corrected {
    /// A method's result with no diagnostics yet: no screening (no noise,
    /// no clusters), no notes, an external reference; methods fill in the
    /// rest with struct-update syntax.
    pub(crate) fn new(method: Method, method_detail: String, b_corr: Vec<Vector3<f64>>) -> Self {
        let n = b_corr.len();
        Self {
            azimuth_sigma_deg: None,
            azi_sigma: None,
            azimuth_noise: None,
            method,
            method_detail,
            b_corr,
            noise: vec![None; n],
            cluster: None,
            notes: None,
            reference_source: ReferenceSource::External,
            screening: None,
            ellipse: None,
            radial: None,
            axial: None,
            msa: None,
            short_collar: None,
            interference_fit: None,
            warnings: Vec::new(),
        }
    }

    /// No correction: the `_corr` columns equal the inputs.
    pub(crate) fn identity(records: &[SurveyRecord]) -> Self {
        Self {
            reference_source: ReferenceSource::None,
            ..Self::new(
                Method::None,
                "no correction: attitude and QC of the readings as given".to_string(),
                records.iter().map(|r| r.sample.b).collect(),
            )
        }
    }
}

/// The per-sample azimuth noise of a group, to be finished by the final
/// stage (which computes the corrected azimuths).
pub(crate) struct PendingAzimuthNoise {
    /// The accumulator, fed one corrected azimuth per row.
    pub scatter: StationScatter,
    /// Where in the warnings the poor-conditioning warning goes.
    pub warning_at: usize,
    /// The fit's conditioning (for the warning's text).
    pub conditioning: f64,
    /// The azimuth σ without the earth-frame share (which has its own
    /// warning): the conditioning warning is about this part.
    pub fit_sigma_deg: Option<f64>,
    /// [`Warning::EarthFrameDisturbancePossible`], given when its share is
    /// material as the conditioning warning's is: above
    /// `POOR_SIGMA_FRACTION` (methods/auto.rs) of the per-sample azimuth
    /// noise.
    pub earth_warning: Option<Warning>,
}
