//! The terms of the MSA model: which the solve estimates, their names and
//! their index in the parameter vector.

/// Which terms the MSA estimates.
///
/// ```
/// use magfix_fit::msa::{MsaTerms, ALL_TERM_NAMES};
/// // Parameters in the order of ALL_TERM_NAMES, the first `n_terms()` of it.
/// assert_eq!(MsaTerms::BiasesScalesCross.n_terms(), 7);
/// assert_eq!(ALL_TERM_NAMES[6], "sxy");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MsaTerms {
    /// Hard-iron biases bx, by, bz (nT).
    #[default]
    Biases,
    /// Biases and per-axis scale factors sx, sy, sz.
    BiasesAndScales,
    /// Biases, per-axis scale factors and the symmetric x–y cross-coupling
    /// sxy: `S = [[sx, sxy, 0], [sxy, sy, 0], [0, 0, sz]]` (see the
    /// [module documentation](super#estimability) for when sxy is observable).
    BiasesScalesCross,
}

impl MsaTerms {
    /// Number of parameters of the full model: 3, 6 or 7 (the first that
    /// many of [`ALL_TERM_NAMES`]).
    ///
    /// ```
    /// # use magfix_fit::msa::MsaTerms;
    /// assert_eq!(MsaTerms::Biases.n_terms(), 3);
    /// ```
    pub fn n_terms(self) -> usize {
        match self {
            MsaTerms::Biases => 3,
            MsaTerms::BiasesAndScales => 6,
            MsaTerms::BiasesScalesCross => 7,
        }
    }
}

/// Names of the six bias and scale terms, in parameter order.
///
/// ```
/// use magfix_fit::msa::{MsaTerms, TERM_NAMES};
/// // The first `n_terms` names are the terms of a model without cross-coupling.
/// assert_eq!(&TERM_NAMES[..MsaTerms::Biases.n_terms()], &["bx", "by", "bz"]);
/// assert_eq!(TERM_NAMES.len(), MsaTerms::BiasesAndScales.n_terms());
/// ```
pub const TERM_NAMES: [&str; 6] = ["bx", "by", "bz", "sx", "sy", "sz"];

/// Names of all seven model terms, in parameter order: [`TERM_NAMES`] then
/// the x–y cross-coupling `sxy`.
///
/// ```
/// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// # use magfix_fit::msa::{msa, MsaOptions, Station};
/// # let r = Reference::new(48_000.0, 60.0)?;
/// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
/// # // 24 stations: varied inclination, azimuth and toolface; biased readings.
/// # let stations: Vec<Station> = (0..24)
/// #     .map(|i| {
/// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
/// #         let s = forward(&att, &r, 1.0);
/// #         Station::new(s.g, interf.apply(&s.b))
/// #     })
/// #     .collect();
/// # let rep = msa(&stations, &r, &MsaOptions::default())?;
/// use magfix_fit::msa::ALL_TERM_NAMES;
/// assert_eq!(ALL_TERM_NAMES[6], "sxy");
/// // The default model solves the three biases, named as here, and the
/// // reference correction.
/// assert_eq!(rep.solved[..3], ALL_TERM_NAMES[..3]);
/// assert_eq!(rep.solved[3..], magfix_fit::msa::REFERENCE_TERM_NAMES);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const ALL_TERM_NAMES: [&str; NP] = ["bx", "by", "bz", "sx", "sy", "sz", "sxy"];

/// Number of interference parameters of the largest model.
pub(super) const NP: usize = 7;
/// Number of parameters of the solve: the interference terms, then the
/// reference correction (ΔF nT, ΔD degrees).
pub(super) const NT: usize = NP + 2;
/// Index of sz in the parameter vector.
pub(super) const SZ: usize = 5;
/// Index of sxy in the parameter vector.
pub(super) const SXY: usize = 6;
/// Index of the reference total-field correction ΔF (nT).
pub(super) const DF: usize = 7;
/// Index of the reference dip correction ΔD (degrees).
pub(super) const DD: usize = 8;
/// Neutral (no-interference, exact reference) value of each parameter.
pub(super) const NEUTRAL: [f64; NT] = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0];

/// Names of the two reference-correction terms of [`MsaReport::reference_correction`](super::MsaReport::reference_correction)
/// as they appear in [`MsaReport::solved`](super::MsaReport::solved): the correction to the reference
/// total field (nT) and to its dip (degrees).
///
/// ```
/// assert_eq!(magfix_fit::msa::REFERENCE_TERM_NAMES, ["delta_total_nt", "delta_dip_deg"]);
/// ```
pub const REFERENCE_TERM_NAMES: [&str; 2] = ["delta_total_nt", "delta_dip_deg"];

/// Name of parameter `f` of the solve.
pub(super) fn term_name(f: usize) -> &'static str {
    if f < NP {
        ALL_TERM_NAMES[f]
    } else {
        REFERENCE_TERM_NAMES[f - NP]
    }
}

/// Whether parameter `f` is an axial (z) term, observable without toolface
/// spread.
#[inline]
pub(super) fn is_axial(f: usize) -> bool {
    f == 2 || f == 5
}

/// The neutral value of term `f` in words.
pub(super) fn neutral_text(f: usize) -> &'static str {
    match f {
        0..=2 => "0 nT",
        SXY => "0",
        _ => "1",
    }
}
