//! Model choice by BIC ([`msa_select`]): candidates from biases to the
//! full model, rejected when not estimable or ill-conditioned, scored on a
//! common station set.

use super::change::locate_change;
use super::entry::msa_fixed;
use super::options::MsaOptions;
use super::report::{Estimability, MsaReport};
use super::solve::{Fitted, msa_impl};
use super::station::Station;
use super::terms::{ALL_TERM_NAMES, MsaTerms, NP, REFERENCE_TERM_NAMES, SZ};
use crate::FitError;
use magfix_core::Reference;

/// One model [`msa_select`] may choose: the terms, and those held at
/// their neutral value.
///
/// ```
/// use magfix_fit::msa::{ModelCandidate, MsaTerms};
/// let c = ModelCandidate::new("biases", MsaTerms::Biases);
/// assert_eq!((c.name, c.held), ("biases", [false; 7]));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelCandidate {
    /// Name for summaries.
    pub name: &'static str,
    /// Terms of the model.
    pub terms: MsaTerms,
    /// Terms held at neutral ([`MsaOptions::held`]).
    pub held: [bool; NP],
}

impl ModelCandidate {
    /// A candidate with no held terms.
    ///
    /// ```
    /// # use magfix_fit::msa::{ModelCandidate, MsaTerms};
    /// assert_eq!(ModelCandidate::new("b", MsaTerms::Biases).terms, MsaTerms::Biases);
    /// ```
    pub fn new(name: &'static str, terms: MsaTerms) -> Self {
        Self {
            name,
            terms,
            held: [false; NP],
        }
    }

    /// The nested models magfix chooses among, simplest first: biases;
    /// biases and the x–y scales (sx, sy); biases, x–y scales and the x–y
    /// cross-coupling sxy. (sz is held whenever the reference correction is
    /// estimated, see [`MsaOptions::reference_prior`]; without it, the scale
    /// models also free sz.)
    ///
    /// ```
    /// # use magfix_fit::msa::ModelCandidate;
    /// assert_eq!(ModelCandidate::ladder().len(), 3);
    /// ```
    pub fn ladder() -> Vec<ModelCandidate> {
        vec![
            ModelCandidate::new("biases", MsaTerms::Biases),
            ModelCandidate::new("biases and scale factors", MsaTerms::BiasesAndScales),
            ModelCandidate::new(
                "biases, scale factors and x–y cross-coupling",
                MsaTerms::BiasesScalesCross,
            ),
        ]
    }
}

/// One of the two terms of the reference correction
/// ([`MsaReport::reference_correction`]).
///
/// ```
/// use magfix_fit::msa::ReferenceTerm;
/// assert_eq!(ReferenceTerm::DeltaTotal.to_string(), "delta_total_nt");
/// assert_eq!(ReferenceTerm::ALL.map(|t| t.name()), magfix_fit::msa::REFERENCE_TERM_NAMES);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReferenceTerm {
    /// ΔF, the correction of the total field (nT).
    DeltaTotal,
    /// ΔD, the correction of the dip (degrees).
    DeltaDip,
}

impl ReferenceTerm {
    /// Both terms, in [`REFERENCE_TERM_NAMES`] order.
    ///
    /// ```
    /// use magfix_fit::msa::{REFERENCE_TERM_NAMES, ReferenceTerm};
    /// let names: Vec<&str> = ReferenceTerm::ALL.iter().map(|t| t.name()).collect();
    /// assert_eq!(names, REFERENCE_TERM_NAMES);
    /// ```
    pub const ALL: [ReferenceTerm; 2] = [ReferenceTerm::DeltaTotal, ReferenceTerm::DeltaDip];

    /// The name as in [`REFERENCE_TERM_NAMES`] and [`MsaReport::solved`].
    ///
    /// ```
    /// assert_eq!(magfix_fit::msa::ReferenceTerm::DeltaDip.name(), "delta_dip_deg");
    /// ```
    pub fn name(self) -> &'static str {
        REFERENCE_TERM_NAMES[self as usize]
    }
}

impl std::fmt::Display for ReferenceTerm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why [`msa_select`] could not use a candidate model. Displayed as the
/// sentence the summaries print.
///
/// ```
/// use magfix_fit::msa::{Estimability, ReferenceTerm, Rejection};
/// let r = Rejection::NotEstimable {
///     term: "sxy",
///     estimable: Estimability::PoorlyConditioned { why: "variance inflation factor 40.0 > 25".into() },
/// };
/// assert_eq!(
///     r.to_string(),
///     "sxy: poorly conditioned, variance inflation factor 40.0 > 25"
/// );
/// assert_eq!(Rejection::Singular.to_string(), "normal matrix singular");
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Rejection {
    /// The candidate's own solve failed.
    SolveFailed(FitError),
    /// A term of the candidate is structurally not estimable (e.g. the
    /// toolface gap holds the radial terms).
    NotEstimable {
        /// The term ([`ALL_TERM_NAMES`]).
        term: &'static str,
        /// Why.
        estimable: Estimability,
    },
    /// The normal matrix is singular: no azimuth uncertainty can be stated.
    Singular,
    /// The candidate's terms trade off: its own azimuth uncertainty exceeds
    /// the limit.
    IllConditioned {
        /// The candidate's azimuth σ of the correction, degrees.
        sigma_deg: f64,
        /// The limit, degrees: `max(2 floor_sigma_deg, fraction · noise_deg)`.
        limit_deg: f64,
        /// The floor model's azimuth σ of the correction, degrees.
        floor_sigma_deg: f64,
        /// The fraction of the per-station azimuth noise.
        fraction: f64,
        /// The per-station azimuth noise, degrees.
        noise_deg: f64,
        /// The largest variance inflation and its term, if any.
        worst_vif: Option<(f64, &'static str)>,
    },
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::SolveFailed(e) => write!(f, "the solve failed: {e}"),
            Rejection::NotEstimable { term, estimable } => {
                write!(f, "{term}: {}", estimability_words(estimable))
            }
            Rejection::Singular => f.write_str("normal matrix singular"),
            Rejection::IllConditioned {
                sigma_deg,
                limit_deg,
                floor_sigma_deg,
                fraction,
                noise_deg,
                worst_vif,
            } => {
                write!(
                    f,
                    "ill-conditioned: the correction's own azimuth uncertainty \
                     {sigma_deg:.4}° exceeds {limit_deg:.4}° (twice the simpler model's \
                     {floor_sigma_deg:.4}°, or {fraction} of the {noise_deg:.4}° \
                     per-station azimuth noise)"
                )?;
                if let Some((v, n)) = worst_vif {
                    write!(f, "; largest variance inflation {v:.1} ({n})")?;
                }
                Ok(())
            }
        }
    }
}

/// How one candidate fared in [`msa_select`].
///
/// ```
/// use magfix_fit::msa::CandidateScore;
/// let c = CandidateScore { name: "biases", n_params: 5, rss_nt2: 1.0e5, bic: -10.0, rejected: None };
/// assert!(c.rejected.is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateScore {
    /// The candidate's name.
    pub name: &'static str,
    /// Terms solved (the reference correction included).
    pub n_params: usize,
    /// Weighted residual sum of squares on the common stations, nT²
    /// (`NaN` when rejected before the comparison).
    pub rss_nt2: f64,
    /// BIC on the common stations (`NaN` when rejected).
    pub bic: f64,
    /// Why the candidate could not be used, if so.
    pub rejected: Option<Rejection>,
}

/// The model choice of [`msa_select`]: every candidate's score and the
/// chosen one.
///
/// ```
/// # use magfix_fit::msa::{CandidateScore, ModelSelection};
/// let s = ModelSelection { chosen: 0, n_common_stations: 40, candidates: vec![] };
/// assert_eq!(s.chosen, 0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSelection {
    /// Index of the chosen candidate.
    pub chosen: usize,
    /// Stations the candidates were compared on (those every usable
    /// candidate kept).
    pub n_common_stations: usize,
    /// The candidates, in the order given.
    pub candidates: Vec<CandidateScore>,
}

/// Brooks MSA with the model chosen by the data among nested `candidates`
/// (simplest first; the first is the floor, used whenever no richer one
/// qualifies).
///
/// 1. Each candidate is solved with robust station exclusion ([`msa`](super::msa)).
/// 2. A richer candidate is **rejected** when a term is structurally not
///    estimable (e.g. the toolface gap), when a term is poorly conditioned
///    (variance inflation, axial sensitivity): a model whose terms trade
///    off is never used. A reference correction the candidate leaves
///    prior-dominated is not a reason to reject it: the azimuth σ carries
///    the prior, and the limit on that σ guards the azimuth.
/// 3. The usable candidates are compared on the stations all of them kept
///    by the **Bayesian information criterion** `m ln(RSS/m) + k ln m`
///    ([`MsaReport::bic`]): a richer model must lower the residuals by more
///    than its `ln m` per added term (≈ 6.4 for 300 stations: an added term
///    must explain ~2 % of the residual variance of 600 residuals).
/// 4. The smallest BIC wins; its robust solve is returned.
///
/// Errors: those of [`msa`](super::msa) for the floor candidate; no candidates.
///
/// ```
/// use magfix_core::{Interference, Matrix3, Reference, Vector3};
/// use magfix_fit::msa::{msa_select, ModelCandidate, MsaOptions, Station};
/// use magfix_sim::{build_and_turn, simulate_stations, StationSpec};
/// let r = Reference::new(50_000.0, 65.0)?;
/// // Biases only, with 20 nT noise: the scale models do not pay for their terms.
/// let spec = StationSpec {
///     interference: Interference::new(Vector3::new(50.0, -40.0, 600.0), Matrix3::identity()),
///     noise_nt: 20.0,
///     ..StationSpec::new(r)
/// };
/// let sim = simulate_stations(&build_and_turn(80, 5.0, 76.1, 30.0, 79.0, 3), &spec, 3)?;
/// let st: Vec<Station> = sim.meas.iter().map(|s| Station::new(s.g, s.b)).collect();
/// let (rep, sel) = msa_select(&st, &r, &MsaOptions::default(), &ModelCandidate::ladder())?;
/// assert_eq!(sel.chosen, 0);
/// assert!(sel.candidates[1].bic > sel.candidates[0].bic);
/// assert!(rep.scale.is_none());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn msa_select(
    stations: &[Station],
    reference: &Reference,
    opts: &MsaOptions,
    candidates: &[ModelCandidate],
) -> Result<(MsaReport, ModelSelection), FitError> {
    if candidates.is_empty() {
        return Err(FitError::InvalidInput("no MSA model candidates".into()));
    }
    let opts_of = |c: &ModelCandidate| MsaOptions {
        terms: c.terms,
        held: c.held,
        ..*opts
    };
    let (floor, floor_fit) = msa_impl(stations, reference, &opts_of(&candidates[0]), None)?;
    let floor_sigma = floor.azimuth_sigma_deg.unwrap_or(0.0);
    let noise: Vec<f64> = floor
        .stations
        .iter()
        .filter(|s| s.excluded.is_none())
        .filter_map(|s| {
            let (t, p) = (s.azi_sigma_deg?, s.azi_sigma_param_deg?);
            Some((t * t - p * p).max(0.0))
        })
        .collect();
    let floor_noise = if noise.is_empty() {
        0.0
    } else {
        (noise.iter().sum::<f64>() / noise.len() as f64).sqrt()
    };
    let mut reports: Vec<Option<MsaReport>> = vec![Some(floor)];
    let mut fits: Vec<Option<Fitted>> = vec![Some(floor_fit)];
    let mut rejected: Vec<Option<Rejection>> = vec![None];
    for c in &candidates[1..] {
        match msa_impl(stations, reference, &opts_of(c), None) {
            Err(e) => {
                reports.push(None);
                fits.push(None);
                rejected.push(Some(Rejection::SolveFailed(e)));
            }
            Ok((r, fit)) => {
                fits.push(Some(fit));
                let mut why = None;
                for (f, e) in r.estimates().enumerate() {
                    let structural = matches!(&e.estimable, Estimability::No { .. })
                        && !c.held[f]
                        && !(f == SZ && opts.reference_prior.is_some());
                    if structural {
                        why = Some(Rejection::NotEstimable {
                            term: ALL_TERM_NAMES[f],
                            estimable: e.estimable.clone(),
                        });
                        break;
                    }
                }
                if why.is_none() {
                    // Terms that trade off against one another show in the
                    // azimuth the correction leaves uncertain.
                    let limit = (2.0 * floor_sigma).max(POOR_AZIMUTH_SIGMA * floor_noise);
                    match r.azimuth_sigma_deg {
                        None => why = Some(Rejection::Singular),
                        Some(sa) if sa > limit => {
                            why = Some(Rejection::IllConditioned {
                                sigma_deg: sa,
                                limit_deg: limit,
                                floor_sigma_deg: floor_sigma,
                                fraction: POOR_AZIMUTH_SIGMA,
                                noise_deg: floor_noise,
                                worst_vif: worst_vif(&r),
                            })
                        }
                        Some(_) => {}
                    }
                }
                rejected.push(why.clone());
                reports.push(Some(r));
            }
        }
    }
    // The stations every usable candidate kept.
    let n = stations.len();
    let mut common = vec![true; n];
    for (r, why) in reports.iter().zip(&rejected) {
        if let (Some(r), None) = (r, why) {
            for (k, s) in common.iter_mut().zip(&r.stations) {
                *k &= s.excluded.is_none();
            }
        }
    }
    let n_common = common.iter().filter(|&&k| k).count();
    let mut scores = Vec::with_capacity(candidates.len());
    let mut best: Option<(usize, f64)> = None;
    for (i, c) in candidates.iter().enumerate() {
        let mut score = CandidateScore {
            name: c.name,
            n_params: reports[i].as_ref().map_or(0, |r| r.solved.len()),
            rss_nt2: f64::NAN,
            bic: f64::NAN,
            rejected: rejected[i].clone(),
        };
        if score.rejected.is_none() {
            match msa_fixed(stations, reference, &opts_of(c), &common) {
                Ok(r) => {
                    score.rss_nt2 = r.rss_nt2;
                    score.bic = r.bic;
                    if best.is_none_or(|(_, b)| r.bic < b) {
                        best = Some((i, r.bic));
                    }
                }
                Err(e) if i > 0 => score.rejected = Some(Rejection::SolveFailed(e)),
                // The floor on the common stations: fewer than its minimum
                // is impossible (the common set holds at least the floor's
                // minimum unless a richer model excluded more), so this is
                // the floor's own result.
                Err(_) => {}
            }
        }
        scores.push(score);
    }
    let chosen = best.map_or(0, |(i, _)| i);
    let mut report = reports
        .swap_remove(chosen)
        .ok_or_else(|| FitError::InvalidInput("internal: chosen MSA model has no solve".into()))?;
    if let Some(fit) = &fits[chosen] {
        report.axial_change =
            locate_change(stations, reference, &opts_of(&candidates[chosen]), fit);
    }
    Ok((
        report,
        ModelSelection {
            chosen,
            n_common_stations: n_common,
            candidates: scores,
        },
    ))
}

/// A richer model is rejected when its own azimuth uncertainty exceeds this
/// fraction of the per-station azimuth noise (and twice the floor model's):
/// beyond it the correction adds more than ~3 % to the azimuth RMS.
pub(super) const POOR_AZIMUTH_SIGMA: f64 = 0.25;

/// The largest variance inflation of a solve and its term.
pub(super) fn worst_vif(r: &MsaReport) -> Option<(f64, &'static str)> {
    r.vif
        .iter()
        .zip(&r.solved)
        .max_by(|a, b| a.0.total_cmp(b.0))
        .map(|(v, n)| (*v, *n))
}

/// An estimability in words (for rejection reasons).
pub(super) fn estimability_words(e: &Estimability) -> String {
    match e {
        Estimability::Yes => "estimable".into(),
        Estimability::PoorlyConditioned { why } => format!("poorly conditioned, {why}"),
        Estimability::No { why } => format!("not estimable, {why}"),
    }
}
