//! Brooks multi-station analysis (MSA) over the stations of one group (one
//! BHA run).
//!
//! # Model
//!
//! The project's interference model is `B_meas = S (B_true + b) + n` with
//!
//! ```text
//!     ⎡ sx   sxy  0  ⎤
//! S = ⎢ sxy  sy   0  ⎥        (sxy = 0 unless the model has the cross term)
//!     ⎣ 0    0    sz ⎦
//! ```
//!
//! so the corrected field of station *i* is
//!
//! ```text
//! B_i = S⁻¹ B_meas,i − b
//! ```
//!
//! exactly [`Interference::remove`]. [`MsaTerms::Biases`] estimates
//! `b = (bx, by, bz)` (nT) with `S = I`; [`MsaTerms::BiasesAndScales`] also
//! estimates `s = (sx, sy, sz)` (dimensionless, near 1) with `S = diag(s)`;
//! [`MsaTerms::BiasesScalesCross`] also the symmetric cross-axial coupling
//! `sxy` (dimensionless, near 0), the seven terms of [`ALL_TERM_NAMES`].
//! `S` must stay positive definite (positive scales, `sx sy > sxy²`); a
//! solve that leaves that range is an error. `S` is symmetric: an
//! antisymmetric x–y part is a rotation of the magnetometer about the tool
//! axis against the accelerometers (a toolface misalignment), a different
//! error that this model does not contain.
//!
//! # Objective
//!
//! With `ĝ_i = G_i/|G_i|`, `Bv_i = ĝ_i·B_i` and `Bh_i = |B_i − Bv_i ĝ_i|`,
//!
//! ```text
//! χ²(b, s) = Σ_i n_i [ (Bv_i − Bv_ref)² + (Bh_i − Bh_ref)² ] / σ²
//! ```
//!
//! over the stations kept in the solve, `n_i` the number of samples averaged
//! at station *i* and `σ` the per-sample, per-component magnetometer noise.
//! The (Bv, Bh) form rather than (B-total, dip): both residuals are in nT,
//! smooth in the parameters (no `asin`, no singularity at dip ±90°), and for
//! isotropic sensor noise they are uncorrelated with equal variance
//! (`δBv = ĝ·n`, `δBh = ĥ·n`, `ĝ ⊥ ĥ`), so equal weights are the correct
//! ones — the (B, dip) form needs `σ_D = σ_B / F` to say the same thing and
//! is a rotation of it to first order. Geometrically, `χ²` is the squared
//! distance of each corrected vector from the circle of all vectors with the
//! reference vertical and horizontal components.
//!
//! # Repeated samples
//!
//! A station's samples are **averaged** (G and B separately) and the station
//! weighted by its sample count. The correction is affine in B, so
//! correcting the mean equals the mean of the corrected samples exactly; the
//! only loss is second order (the mean of the nonlinear Bv/Bh of noisy
//! samples versus Bv/Bh of the mean, `O(σ²/F)`, < 0.02 nT for 30 nT noise).
//! It makes the solve cost independent of the sample count: a million samples
//! cost one pass of averaging. Spikes within a station are for the screening
//! stage (DBSCAN) upstream; the within-station scatter is kept and gives a
//! noise estimate ([`MsaReport::repeat_sigma_nt`]).
//!
//! # Uncertainty
//!
//! Each estimate's 1σ is from `(JᵀWJ)⁻¹ · s²` where `W = diag(n_i)` and `s²
//! = χ²_min / (2 N_used − p)` with `σ = 1` — the **a-posteriori** residual
//! variance per sample and component (nT²), so sigmas are honest when the
//! noise is unknown or the model misses something. When a prior noise is
//! given, [`MsaReport::variance_factor`] is `s² / σ_prior²` (≈ 1 when the
//! model and the prior agree).
//!
//! # Estimability
//!
//! * **Station count**: at least [`MsaOptions::min_stations`] (default
//!   `2p + 4` for `p` parameters: 10 for biases, 16 with scales, 18 with
//!   scales and cross term) stations in
//!   the solve. That leaves `2N − p ≥ 3p + 8` degrees of freedom, so `s` is
//!   known to ≤ 17 % (`1/√(2·dof)`) and the median of the residuals used to
//!   screen outliers is taken over at least 10 stations. Fewer is an error.
//! * **Radial terms** (bx, by, sx, sy and sxy): only when the largest gap
//!   between the toolfaces of the stations is ≤ [`MsaOptions::max_toolface_gap_deg`]
//!   (100°, the practice of open MSA codes): a constant cross-axial offset is
//!   separated from the earth field only by rotating the tool. Otherwise
//!   they are fixed (0 nT, scale 1, sxy 0) and reported as
//!   [`Estimability::No`]. The toolface is the gravity toolface, or the
//!   magnetic toolface for stations below [`MsaOptions::low_inc_deg`] where
//!   gravity toolface is undefined.
//! * **Cross-axial coupling** (sxy) in detail. On the tool axes the
//!   cross-axial parts of gravity and of the earth field rotate with
//!   toolface `T`: `(Gx, Gy) = −g sin I (sin T, cos T)` and `(Bx, By) =
//!   (P sin T + Q cos T, P cos T − Q sin T)` with `P = Bh cos I cos A − Bv
//!   sin I`, `Q = Bh sin A` fixed by the attitude. To first order an `S − I`
//!   moves Bv by `ĝ·(S − I)B`, and
//!
//!   ```text
//!   bx Gx + by Gy              ∝ sin I (bx sin T + by cos T)      1st harmonic
//!   (sx + sy)/2 (Gx Bx + Gy By) ∝ sin I P                          no T
//!   (sx − sy)/2 (Gx Bx − Gy By) ∝ sin I (Q sin 2T − P cos 2T)      2nd harmonic
//!   sxy (Gx By + Gy Bx)         ∝ sin I (P sin 2T + Q cos 2T)      2nd harmonic
//!   ```
//!
//!   (Bh likewise, through the cross-axial part of ĥ, which rotates the
//!   same way and carries the signal in a vertical hole, against magnetic
//!   toolface). The radial biases are the first harmonic of toolface; the
//!   anisotropic x–y scale (sx − sy) and sxy are the two quadratures of the
//!   second harmonic, with amplitude `sxy·B⊥`, `B⊥ = √(P² + Q²) = √(F² −
//!   Bz²)` the cross-axial field, so they need toolface spread just as bx,
//!   by do and vanish for a tool along the field. A gap ≤ 100° covers ≥ 260°
//!   of `T`, > 520° of `2T`: both harmonics are sampled over a full period
//!   and are separated from one another and from the toolface-free earth
//!   field (the second harmonic would tolerate gaps up to ~180°; sxy is
//!   gated with sx, sy, its partner in the second harmonic, for one
//!   consistent rule). Measured on a 150-station build-and-turn well with
//!   random toolface (2° → 70°, 25 nT noise): VIF(sxy) = 1.0, σ(sxy) ≈ 7e-5
//!   (≈ σ / (B⊥ √N)), so a 0.004 coupling (~120 nT on a 30 000 nT
//!   cross-axial field) is resolved 50×. Without toolface spread it is held
//!   at 0 and reported [`Estimability::No`].
//! * **z-row cross terms** (sxz = S_xz = S_zx, syz; not modelled). sxz adds
//!   `sxz Bz` to Bx (a constant at one attitude: the signature of a radial
//!   bias `sxz Bz`, ~40 nT per 0.001 at Bz = 40 000 nT) and `sxz Bx` to Bz (the
//!   first harmonic of toolface in the axial channel). Both are first
//!   harmonics of toolface in (Bv, Bh), like bx, by: they need the same
//!   toolface spread and are separated from bx, by only by the different
//!   mix of the Bv and Bh channels and by the variation of Bz along the
//!   well. They are observable but correlated with the radial biases: with
//!   random toolface, VIF(sxz, syz) ≈ 5–8 on 150-station build-and-turn
//!   wells (2° → 70°; VIF 4.5 even at a single attitude), ≈ 1–2 on wells
//!   reaching horizontal, and σ(bx, by) grows 2.4× (2.5 → 6 nT) when they
//!   are added; with toolface in a 60° sector VIF 35–100. So a full
//!   symmetric S is estimable from a well with good toolface spread, at
//!   the price of the radial-bias precision; it is left out here.
//! * **Axial terms** (bz, sz): the sensitivity of a station's (Bv, Bh)
//!   residual to bz is `c_i = √(ĝ_z² + ĥ_z²) = √(1 − sin²I sin²A)` (nT per
//!   nT); it vanishes for a horizontal tool pointing east–west. The
//!   conditioning figure is its weighted RMS over the used stations,
//!   [`MsaReport::axial_sensitivity`]. A reference-field error `δ` (common to
//!   all stations, so it does not average out) moves bz by about `δ/κ`; below
//!   [`MsaOptions::min_axial_sensitivity`] (0.25: more than 4× amplification,
//!   as when the stations are horizontal and spread evenly within ±25° of
//!   east–west; for comparison a single station at the edge of the
//!   short-collar forbidden band, horizontal at 70°, has `c = 0.34`) bz and
//!   sz are [`Estimability::PoorlyConditioned`].
//! * **Any term** whose variance inflation factor (diagonal of the inverse of
//!   the normal matrix scaled to unit diagonal) exceeds
//!   [`MsaOptions::max_vif`] (25: multiple correlation > 0.98 with the other
//!   terms) is poorly conditioned, and so is every term when the normal
//!   matrix is singular.
//!
//! # Reference correction
//!
//! The reference field is never exact (a standard geomagnetic model is off
//! by 88 nT and 0.14° at 1σ, OWSG). With [`MsaOptions::reference_prior`] the
//! solve also estimates the correction of the reference, ΔF (total, nT) and
//! ΔD (dip, degrees): the residuals are taken against `(F + ΔF) sin(D + ΔD)`
//! and `(F + ΔF) cos(D + ΔD)`, and the prior adds `(ΔF/σ_F)² + (ΔD/σ_D)²` to
//! `χ²` (as two residual rows `λ ΔF/σ_F`, `λ ΔD/σ_D` with `λ` the noise per
//! sample and component, iterated to its a-posteriori value). A constant
//! error of the reference shows in every station's (Bv, Bh) alike, while
//! bz moves them by `(ĝ_z, ĥ_z) bz`, which varies with the attitude: the
//! data separate the two along a well whose attitude varies and the prior
//! regularises what they cannot (a well at one attitude). A common scale of
//! all three axes is exactly a total-field error (`S = kI` reads a field
//! `kF` with the same dip), so with the reference correction sz is held at
//! 1 and ΔF carries the common scale; the x–y scales are then relative to
//! sz. The correction's σ is the posterior one (data and prior); a term
//! whose σ exceeds `1/√2` of the prior's is *prior-dominated* (the data
//! add less than the prior) and flagged [`Estimability::PoorlyConditioned`].
//!
//! # Azimuth σ
//!
//! Every station gets the 1σ of its corrected azimuth
//! ([`StationResult::azi_sigma_deg`]): the covariance of the solved terms
//! propagated through `∂A/∂θ`, the terms held for lack of observability
//! (the radial terms without toolface spread) through their OWSG prior
//! (x–y bias 70 nT, scale 0.0016) as *consider* parameters — the error of a
//! held term moves the azimuth directly and through the solved terms that
//! absorb it — and the station's own sensor noise. Terms left out by the
//! model choice ([`msa_select`]) are taken as zero: the data showed no need
//! for them.
//!
//! # Outliers
//!
//! Stations disturbed by an earth-frame field (casing shoe, nearby well)
//! show as (Bv, Bh) residuals that no tool-frame correction explains. The
//! solve iterates: fit → residual distance `d_i` of every station (used or
//! not) → robust z-score `z_i = d_i √n_i / σ̂` with `σ̂ = max(median(d_i √n_i)
//! / √(2 ln 2), σ_floor)` (the median of a 2-D Gaussian residual's length is
//! `σ √(2 ln 2)`; the floor is the prior noise, else the repeat scatter,
//! else [`MsaOptions::min_noise_nt`]) → exclude stations with `z_i > k`,
//! readmit those now below → refit, until the set is unchanged or
//! [`MsaOptions::max_rounds`]. `k = max(min_outlier_z, √(2 ln(N/α)))` is the
//! Bonferroni threshold of the Rayleigh distribution for a family-wise false
//! alarm `α` ([`MsaOptions::outlier_false_alarm`], 1 %) over `N` stations
//! (4.54 for 300 stations). At most [`MsaOptions::max_outlier_fraction`] of
//! the stations are excluded (the worst first), and never so many that fewer
//! than `min_stations` remain.
//!
//! ```
//! use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3, G_STANDARD};
//! use magfix_fit::msa::{msa, Estimability, MsaOptions, MsaTerms, Station};
//!
//! let reference = Reference::new(50_000.0, 72.0)?;
//! let truth = Interference::new(Vector3::new(80.0, -60.0, 700.0), Matrix3::identity());
//! let stations: Vec<Station> = (0..40)
//!     .map(|i| {
//!         let i = i as f64;
//!         let att = TrueAttitude { inc_deg: 20.0 + 1.5 * i, azi_deg: 10.0 + 3.0 * i, gtf_deg: 37.0 * i };
//!         let s = forward(&att, &reference, G_STANDARD);
//!         Station::new(s.g, truth.apply(&s.b))
//!     })
//!     .collect();
//! let rep = msa(&stations, &reference, &MsaOptions::default())?;
//! assert_eq!(rep.bias[2].estimable, Estimability::Yes);
//! assert!((rep.bias[2].value - 700.0).abs() < 1e-6);
//! assert!((rep.bias[0].value - 80.0).abs() < 1e-6);
//!
//! // Soft iron with a symmetric x–y coupling, fitted with the 7-term model.
//! let s = Matrix3::new(1.01, 0.004, 0.0, 0.004, 0.99, 0.0, 0.0, 0.0, 1.0);
//! let truth = Interference::new(Vector3::new(80.0, -60.0, 700.0), s);
//! let meas: Vec<Station> = stations.iter().enumerate()
//!     .map(|(i, st)| {
//!         // The true field of the same attitude, seen through the new S.
//!         let i = i as f64;
//!         let att = TrueAttitude { inc_deg: 20.0 + 1.5 * i, azi_deg: 10.0 + 3.0 * i, gtf_deg: 37.0 * i };
//!         Station::new(st.g, truth.apply(&forward(&att, &reference, G_STANDARD).b))
//!     })
//!     .collect();
//! let opts = MsaOptions { terms: MsaTerms::BiasesScalesCross, ..MsaOptions::default() };
//! let rep = msa(&meas, &reference, &opts)?;
//! let sxy = rep.cross.as_ref().ok_or("no cross term")?;
//! assert_eq!(sxy.estimable, Estimability::Yes);
//! assert!((sxy.value - 0.004).abs() < 1e-8);
//! assert_eq!(rep.interference().soft_iron[(0, 1)], sxy.value);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::FitError;
use crate::lm::{self, LeastSquaresProblem, LmOptions, Termination};
pub use crate::owsg::{ReferenceKind, ReferencePrior};
use magfix_core::{Interference, Matrix3, Reference, Sample, SurveyRecord, Vector3, attitude};
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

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
    /// [module documentation](self#estimability) for when sxy is observable).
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
const NP: usize = 7;
/// Number of parameters of the solve: the interference terms, then the
/// reference correction (ΔF nT, ΔD degrees).
const NT: usize = NP + 2;
/// Index of sz in the parameter vector.
const SZ: usize = 5;
/// Index of sxy in the parameter vector.
const SXY: usize = 6;
/// Index of the reference total-field correction ΔF (nT).
const DF: usize = 7;
/// Index of the reference dip correction ΔD (degrees).
const DD: usize = 8;
/// Neutral (no-interference, exact reference) value of each parameter.
const NEUTRAL: [f64; NT] = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0];

/// Names of the two reference-correction terms of [`MsaReport::reference_correction`]
/// as they appear in [`MsaReport::solved`]: the correction to the reference
/// total field (nT) and to its dip (degrees).
///
/// ```
/// assert_eq!(magfix_fit::msa::REFERENCE_TERM_NAMES, ["delta_total_nt", "delta_dip_deg"]);
/// ```
pub const REFERENCE_TERM_NAMES: [&str; 2] = ["delta_total_nt", "delta_dip_deg"];

/// Name of parameter `f` of the solve.
fn term_name(f: usize) -> &'static str {
    if f < NP {
        ALL_TERM_NAMES[f]
    } else {
        REFERENCE_TERM_NAMES[f - NP]
    }
}

/// Whether parameter `f` is an axial (z) term, observable without toolface
/// spread.
#[inline]
fn is_axial(f: usize) -> bool {
    f == 2 || f == 5
}

/// One survey station: the mean of its repeated samples and their count.
///
/// ```
/// use magfix_core::{Sample, Vector3};
/// use magfix_fit::msa::Station;
/// let s = Station::from_samples(Some(7), 0, &[
///     Sample::new(Vector3::z(), Vector3::new(100.0, 0.0, 40_000.0)),
///     Sample::new(Vector3::z(), Vector3::new(102.0, 0.0, 40_000.0)),
/// ])?;
/// assert_eq!(s.n_samples, 2);
/// assert_eq!(s.b.x, 101.0);
/// assert_eq!(s.b_scatter_ss, 2.0);
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Station id of the input, when it has one.
    pub station: Option<u32>,
    /// 0-based row of the station's first sample in the input.
    pub first_row: usize,
    /// Number of samples averaged (the station's weight).
    pub n_samples: usize,
    /// Mean gravity on the tool axes.
    pub g: Vector3<f64>,
    /// Mean magnetic field on the tool axes, nT.
    pub b: Vector3<f64>,
    /// Σ over the samples of |B − mean B|², nT² (0 for a single sample).
    pub b_scatter_ss: f64,
}

impl Station {
    /// A single-sample station (no id, row 0).
    ///
    /// ```
    /// # use magfix_core::Vector3;
    /// # use magfix_fit::msa::Station;
    /// assert_eq!(Station::new(Vector3::z(), Vector3::x()).n_samples, 1);
    /// ```
    pub fn new(g: Vector3<f64>, b: Vector3<f64>) -> Self {
        Self {
            station: None,
            first_row: 0,
            n_samples: 1,
            g,
            b,
            b_scatter_ss: 0.0,
        }
    }

    /// The mean of repeated samples at one attitude.
    ///
    /// Errors: no samples, or a non-finite component.
    ///
    /// ```
    /// # use magfix_fit::msa::Station;
    /// assert!(Station::from_samples(None, 0, &[]).is_err());
    /// ```
    pub fn from_samples(
        station: Option<u32>,
        first_row: usize,
        samples: &[Sample],
    ) -> Result<Self, FitError> {
        let mut acc = Acc::default();
        for s in samples {
            acc.push(s)?;
        }
        acc.finish(station, first_row)
    }
}

/// Shifted-sum accumulator (sums of deviations from the first sample, so a
/// million samples of 5e4 nT lose no precision).
#[derive(Debug, Clone, Copy, Default)]
struct Acc {
    n: usize,
    first_row: usize,
    g0: Vector3<f64>,
    b0: Vector3<f64>,
    sg: Vector3<f64>,
    sb: Vector3<f64>,
    sbb: f64,
}

impl Acc {
    fn push(&mut self, s: &Sample) -> Result<(), FitError> {
        if !s.is_finite() {
            return Err(FitError::NonFinite {
                what: "sample".into(),
            });
        }
        if self.n == 0 {
            self.g0 = s.g;
            self.b0 = s.b;
        }
        let db = s.b - self.b0;
        self.sg += s.g - self.g0;
        self.sb += db;
        self.sbb += db.norm_squared();
        self.n += 1;
        Ok(())
    }

    fn finish(&self, station: Option<u32>, first_row: usize) -> Result<Station, FitError> {
        if self.n == 0 {
            return Err(FitError::TooFew {
                what: "samples in a station".into(),
                needed: 1,
                got: 0,
            });
        }
        let n = self.n as f64;
        let mb = self.sb / n;
        Ok(Station {
            station,
            first_row,
            n_samples: self.n,
            g: self.g0 + self.sg / n,
            b: self.b0 + mb,
            b_scatter_ss: (self.sbb - n * mb.norm_squared()).max(0.0),
        })
    }
}

/// Groups records into stations by their `station` id (records without an id
/// are stations of their own), in order of first appearance, averaging the
/// repeated samples.
///
/// Errors: a non-finite sample.
///
/// ```
/// use magfix_core::{Sample, SurveyRecord, Vector3};
/// use magfix_fit::msa::stations_from_records;
/// let rec = |row, station| SurveyRecord { row, station, md: None,
///     sample: Sample::new(Vector3::z(), Vector3::new(row as f64, 0.0, 4e4)) };
/// let st = stations_from_records(&[rec(0, Some(1)), rec(1, Some(0)), rec(2, Some(1)), rec(3, None)])?;
/// assert_eq!(st.len(), 3);
/// assert_eq!((st[0].station, st[0].n_samples, st[0].b.x), (Some(1), 2, 1.0));
/// assert_eq!(st[2].first_row, 3);
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
pub fn stations_from_records(records: &[SurveyRecord]) -> Result<Vec<Station>, FitError> {
    // Station ids are dense (assigned by the reader): index a vector when
    // they are, fall back to a map when they are not.
    let max_id = records.iter().filter_map(|r| r.station).max();
    let dense = max_id.is_some_and(|m| (m as usize) <= 2 * records.len() + 1024);
    // (first appearance order, accumulator)
    let mut accs: Vec<(Option<u32>, Acc)> = Vec::new();
    let mut slot_dense: Vec<usize> = if dense {
        vec![usize::MAX; max_id.map_or(0, |m| m as usize + 1)]
    } else {
        Vec::new()
    };
    let mut slot_map: BTreeMap<u32, usize> = BTreeMap::new();
    for r in records {
        let existing = match r.station {
            None => None,
            Some(id) if dense => {
                let s = slot_dense[id as usize];
                (s != usize::MAX).then_some(s)
            }
            Some(id) => slot_map.get(&id).copied(),
        };
        let k = match existing {
            Some(k) => k,
            None => {
                let k = accs.len();
                accs.push((
                    r.station,
                    Acc {
                        first_row: r.row,
                        ..Acc::default()
                    },
                ));
                if let Some(id) = r.station {
                    if dense {
                        slot_dense[id as usize] = k;
                    } else {
                        slot_map.insert(id, k);
                    }
                }
                k
            }
        };
        accs[k].1.push(&r.sample)?;
    }
    accs.iter()
        .map(|(id, a)| a.finish(*id, a.first_row))
        .collect()
}

/// Options of [`msa`].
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
    /// [`MsaReport::variance_factor`]; the reported sigmas are a-posteriori.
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
    /// estimated with the rest ([`MsaReport::reference_correction`]); with
    /// `None` the reference is taken as exact. Default: the OWSG standard
    /// model ([`ReferenceKind::StandardModel`](crate::owsg::ReferenceKind)).
    pub reference_prior: Option<ReferencePrior>,
    /// Terms of the model held at their neutral value (0 nT, scale 1, sxy 0)
    /// though the data might determine them, in [`ALL_TERM_NAMES`] order:
    /// how a caller compares nested models (e.g. the x–y soft-iron block
    /// without sz). Held terms are reported [`Estimability::No`]. Default none.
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

/// Whether a term could be estimated from the data.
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
/// use magfix_fit::msa::Estimability;
/// // Varied attitudes determine all three biases.
/// assert!(rep.bias.iter().all(|e| e.estimable == Estimability::Yes));
/// assert!(rep.all_estimable());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Estimability {
    /// Estimated and well conditioned.
    Yes,
    /// Estimated, but the data barely constrain it: the value is not to be
    /// trusted whatever its sigma says.
    PoorlyConditioned {
        /// Why, with the figure and its threshold.
        why: String,
    },
    /// Not estimated (held at its neutral value: 0 nT, scale 1, cross
    /// coupling 0).
    No {
        /// Why.
        why: String,
    },
}

/// `yes`, `poorly conditioned: …` or `no: …`, as the summaries print it.
///
/// ```
/// use magfix_fit::msa::Estimability;
/// assert_eq!(Estimability::Yes.to_string(), "yes");
/// assert_eq!(Estimability::No { why: "held".into() }.to_string(), "no: held");
/// ```
impl std::fmt::Display for Estimability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Estimability::Yes => f.write_str("yes"),
            Estimability::PoorlyConditioned { why } => write!(f, "poorly conditioned: {why}"),
            Estimability::No { why } => write!(f, "no: {why}"),
        }
    }
}

/// One estimated term.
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
/// // Noise-free data: each bias is recovered (1e-3 nT covers the solver's
/// // convergence tolerance).
/// for (e, truth) in rep.bias.iter().zip([150.0, -80.0, 400.0]) {
///     assert!((e.value - truth).abs() < 1e-3);
///     assert!(e.sigma.is_some_and(|s| s.is_finite() && s >= 0.0));
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Value (nT for biases, dimensionless for scales).
    pub value: f64,
    /// 1σ (same unit); `None` when the term was not estimated or the normal
    /// matrix is singular.
    pub sigma: Option<f64>,
    /// Whether the value can be trusted.
    pub estimable: Estimability,
}

/// Residuals of one station against the reference.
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
/// // The biases disturb |B| before the correction; after it the residual is gone.
/// let st = &rep.stations[5];
/// assert!(st.before.db_total_nt.abs() > 10.0);
/// assert!(st.after.db_total_nt.abs() < 1e-3 && st.after.ddip_deg.abs() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldResidual {
    /// Bv − Bv_ref, nT.
    pub dbv_nt: f64,
    /// Bh − Bh_ref, nT.
    pub dbh_nt: f64,
    /// |B| − F, nT.
    pub db_total_nt: f64,
    /// Dip − D, degrees.
    pub ddip_deg: f64,
}

/// Per-station outcome of [`msa`].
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
/// assert_eq!(rep.stations.len(), 24);
/// let st = &rep.stations[4];
/// assert_eq!((st.n_samples, st.excluded.as_deref()), (1, None));
/// assert!((st.inc_deg - 30.0).abs() < 1e-9);
/// // The corrected azimuth is the true one (60°).
/// assert!(st.azi_deg.is_some_and(|a| (a - 60.0).abs() < 1e-4));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StationResult {
    /// Station id of the input.
    pub station: Option<u32>,
    /// Row of the first sample.
    pub first_row: usize,
    /// Samples averaged.
    pub n_samples: usize,
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Toolface used for the gap test (gravity, or magnetic at low
    /// inclination), degrees.
    pub toolface_deg: f64,
    /// Magnetic azimuth from the raw readings (`None` near vertical).
    pub azi_raw_deg: Option<f64>,
    /// Magnetic azimuth after the correction.
    pub azi_deg: Option<f64>,
    /// Residuals before the correction.
    pub before: FieldResidual,
    /// Residuals after the correction.
    pub after: FieldResidual,
    /// Robust z-score of the corrected residual (see the module docs).
    pub z_score: f64,
    /// `Some(reason)` when the station was excluded from the final solve.
    pub excluded: Option<String>,
    /// 1σ of the corrected azimuth due to the correction itself, degrees:
    /// the solved terms' covariance, plus the terms held for lack of
    /// observability through their OWSG prior (see the [module docs](self#azimuth-σ)).
    /// `None` when the azimuth is undefined or the normal matrix singular.
    pub azi_sigma_param_deg: Option<f64>,
    /// 1σ of the corrected azimuth in all, degrees: `azi_sigma_param_deg`
    /// and the station's own sensor noise (the a-posteriori magnetometer
    /// noise and the accelerometer noise measured from the scatter of |G|)
    /// in quadrature.
    pub azi_sigma_deg: Option<f64>,
}

/// The estimated correction of the reference field: the true field is
/// estimated as `F + ΔF` with dip `D + ΔD`, each with its posterior 1σ
/// (data and prior together). `estimable` is
/// [`Estimability::PoorlyConditioned`] when the term is *prior-dominated*
/// (its σ above `1/√2` of the prior's: the data add less information than
/// the prior), so the value is mostly the prior's zero.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::msa::{msa, MsaOptions, Station};
/// // Readings made in a field 150 nT stronger and 0.15° steeper than the
/// // reference given; a BHA bias of 700 nT along z.
/// let given = Reference::new(50_000.0, 65.0)?;
/// let truth = Reference::new(50_150.0, 65.15)?;
/// let st: Vec<Station> = (0..60).map(|i| {
///     let att = TrueAttitude { inc_deg: 5.0 + 1.4 * i as f64, azi_deg: 20.0 + i as f64, gtf_deg: 97.0 * i as f64 };
///     let s = forward(&att, &truth, 1.0);
///     Station::new(s.g, s.b + Vector3::new(0.0, 0.0, 700.0))
/// }).collect();
/// let rep = msa(&st, &given, &MsaOptions::default())?;
/// let rc = rep.reference_correction.as_ref().ok_or("no correction")?;
/// // Noise-free: the correction and the bias are recovered.
/// assert!((rc.total_nt.value - 150.0).abs() < 0.1 && (rc.dip_deg.value - 0.15).abs() < 1e-4);
/// assert!((rep.bias[2].value - 700.0).abs() < 0.1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceCorrection {
    /// The prior used.
    pub prior: ReferencePrior,
    /// ΔF, nT.
    pub total_nt: Estimate,
    /// ΔD, degrees.
    pub dip_deg: Estimate,
    /// `F + ΔF`, nT.
    pub corrected_total_nt: f64,
    /// `D + ΔD`, degrees.
    pub corrected_dip_deg: f64,
}

/// Result of [`msa`].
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
/// use magfix_fit::msa::MsaTerms;
/// assert_eq!(rep.terms, MsaTerms::Biases);
/// assert!(rep.scale.is_none() && rep.cross.is_none());
/// assert_eq!(rep.n_used, 24);
/// assert!(rep.rounds_converged && rep.termination.is_converged());
/// // The correction removes the fitted bias (1e-3 nT: solver tolerance).
/// let b = rep.correct(&interf.apply(&Vector3::new(1.0e4, 2.0e4, 3.0e4)));
/// assert!((b - Vector3::new(1.0e4, 2.0e4, 3.0e4)).norm() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MsaReport {
    /// Terms of the model.
    pub terms: MsaTerms,
    /// bx, by, bz (nT).
    pub bias: [Estimate; 3],
    /// sx, sy, sz with [`MsaTerms::BiasesAndScales`] and
    /// [`MsaTerms::BiasesScalesCross`].
    pub scale: Option<[Estimate; 3]>,
    /// The symmetric x–y cross-coupling sxy (dimensionless, near 0) with
    /// [`MsaTerms::BiasesScalesCross`].
    pub cross: Option<Estimate>,
    /// The estimated correction of the reference field (with
    /// [`MsaOptions::reference_prior`]).
    pub reference_correction: Option<ReferenceCorrection>,
    /// Names of the terms actually solved for, the order of `covariance`
    /// and `correlation` (a subset of [`ALL_TERM_NAMES`]).
    pub solved: Vec<&'static str>,
    /// Covariance of the solved terms (a-posteriori scaled); `None` when the
    /// normal matrix is singular.
    pub covariance: Option<DMatrix<f64>>,
    /// Correlation matrix of the solved terms; `None` when singular.
    pub correlation: Option<DMatrix<f64>>,
    /// Variance inflation factor of each solved term.
    pub vif: Vec<f64>,
    /// A-posteriori noise per sample and component, nT: `√(χ²/(2N − p))`.
    pub sigma_b_nt: f64,
    /// `(sigma_b_nt / prior)²` when a prior noise was given.
    pub variance_factor: Option<f64>,
    /// Pooled within-station scatter per component, nT, when stations have
    /// repeated samples.
    pub repeat_sigma_nt: Option<f64>,
    /// Largest toolface gap of the used stations, degrees.
    pub toolface_gap_deg: f64,
    /// Weighted RMS of `√(1 − sin²I sin²A)` over the used stations.
    pub axial_sensitivity: f64,
    /// Robust z threshold of the outlier test.
    pub outlier_threshold_z: f64,
    /// Number of stations in the final solve.
    pub n_used: usize,
    /// RMS over the used stations of [`StationResult::azi_sigma_param_deg`]:
    /// the azimuth uncertainty the correction itself leaves, degrees.
    pub azimuth_sigma_deg: Option<f64>,
    /// Weighted sum of the squared (Bv, Bh) residuals of the used stations,
    /// nT² (the prior's part of the cost excluded).
    pub rss_nt2: f64,
    /// Bayesian information criterion of the solve, `m ln(RSS/m) + k ln m`
    /// with `m = 2 n_used` residuals and `k` solved terms: of two models on
    /// the same stations, the one with the smaller value is preferred.
    pub bic: f64,
    /// Per-station results, in input order.
    pub stations: Vec<StationResult>,
    /// Solve → exclude rounds done.
    pub rounds: usize,
    /// `false` when `max_rounds` was reached with the station set still changing.
    pub rounds_converged: bool,
    /// Termination of the final LM solve.
    pub termination: Termination,
    /// LM iterations summed over all rounds.
    pub lm_iterations: usize,
    /// The strongest change of the axial interference along the stations
    /// (see [`AxialChange`]), when it exceeds the threshold.
    pub axial_change: Option<AxialChange>,
}

impl MsaReport {
    /// The fitted correction as an [`Interference`] (`S = diag(s)`, plus
    /// `S_xy = S_yx = sxy` with [`MsaTerms::BiasesScalesCross`]), every
    /// solved term applied whatever its estimability (check
    /// [`MsaReport::all_estimable`] first).
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// let i = rep.interference();
    /// // Noise-free: the fitted hard iron is the injected one (1e-3 nT).
    /// assert!((i.hard_iron - interf.hard_iron).norm() < 1e-3);
    /// assert_eq!(i.soft_iron, Matrix3::identity());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn interference(&self) -> Interference {
        let b = Vector3::new(self.bias[0].value, self.bias[1].value, self.bias[2].value);
        let s = match &self.scale {
            Some(s) => Vector3::new(s[0].value, s[1].value, s[2].value),
            None => Vector3::new(1.0, 1.0, 1.0),
        };
        let mut m = Matrix3::from_diagonal(&s);
        if let Some(c) = &self.cross {
            m[(0, 1)] = c.value;
            m[(1, 0)] = c.value;
        }
        Interference::new(b, m)
    }

    /// Every term of the model in [`ALL_TERM_NAMES`] order: bias, then
    /// scale and cross when the model has them.
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// let names: Vec<_> = ALL_TERM_NAMES.iter().zip(rep.estimates()).map(|(n, _)| *n).collect();
    /// assert_eq!(names, ["bx", "by", "bz"]);
    /// let bz = rep.estimates().nth(2).unwrap();
    /// assert!((bz.value - 400.0).abs() < 1e-3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn estimates(&self) -> impl Iterator<Item = &Estimate> {
        self.bias
            .iter()
            .chain(self.scale.iter().flatten())
            .chain(self.cross.iter())
    }

    /// `true` when every term of the model is [`Estimability::Yes`].
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// // Varied inclination, azimuth and toolface: every bias is estimable.
    /// assert!(rep.all_estimable());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn all_estimable(&self) -> bool {
        self.estimates().all(|e| e.estimable == Estimability::Yes)
    }

    /// The corrected field `S⁻¹ b_meas − b` of one reading (`S` as in
    /// [`MsaReport::interference`]).
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
    /// # use magfix_fit::msa::*;
    /// # let r = Reference::new(48_000.0, 60.0)?;
    /// # let interf = Interference::new(Vector3::new(150.0, -80.0, 400.0), Matrix3::identity());
    /// # let stations: Vec<Station> = (0..24)
    /// #     .map(|i| {
    /// #         let att = TrueAttitude { inc_deg: 20.0 + 2.5 * i as f64, azi_deg: 15.0 * i as f64, gtf_deg: 47.0 * i as f64 };
    /// #         let s = forward(&att, &r, 1.0);
    /// #         Station::new(s.g, interf.apply(&s.b))
    /// #     })
    /// #     .collect();
    /// # let rep = msa(&stations, &r, &MsaOptions::default())?;
    /// let b = rep.correct(&Vector3::new(1.0, 2.0, 3.0));
    /// assert!((b - Vector3::new(-149.0, 82.0, -397.0)).norm() < 1e-3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn correct(&self, b_meas: &Vector3<f64>) -> Vector3<f64> {
        let mut th = NEUTRAL;
        for (t, e) in th.iter_mut().zip(self.estimates()) {
            *t = e.value;
        }
        corrected(b_meas, &th)
    }
}

/// `S⁻¹ Bm` for the parameters `th` (the field before the bias is removed).
#[inline]
fn unscaled(bm: &Vector3<f64>, th: &[f64; NT]) -> Vector3<f64> {
    let (sx, sy, sxy) = (th[3], th[4], th[SXY]);
    if sxy == 0.0 {
        // Diagonal S: exactly the operations of the scale-only model.
        Vector3::new(bm.x / sx, bm.y / sy, bm.z / th[5])
    } else {
        let det = sx * sy - sxy * sxy;
        Vector3::new(
            (sy * bm.x - sxy * bm.y) / det,
            (sx * bm.y - sxy * bm.x) / det,
            bm.z / th[5],
        )
    }
}

/// The corrected field `S⁻¹ Bm − b`.
#[inline]
fn corrected(bm: &Vector3<f64>, th: &[f64; NT]) -> Vector3<f64> {
    unscaled(bm, th) - Vector3::new(th[0], th[1], th[2])
}

/// A station ready for the solve.
#[derive(Debug, Clone, Copy)]
struct Prepared {
    ghat: Vector3<f64>,
    bm: Vector3<f64>,
    w: f64,
}

/// Bv, Bh and the unit horizontal direction ĥ of a corrected field.
#[inline]
fn vh(ghat: &Vector3<f64>, b: &Vector3<f64>) -> (f64, f64, Vector3<f64>) {
    let bv = ghat.dot(b);
    let h = b - bv * ghat;
    let bh = h.norm();
    let hhat = if bh > 0.0 { h / bh } else { Vector3::zeros() };
    (bv, bh, hhat)
}

struct MsaProblem<'a> {
    st: &'a [Prepared],
    used: &'a [usize],
    free: &'a [usize],
    base: [f64; NT],
    /// The given reference total field, nT.
    f_ref: f64,
    /// The given reference dip, radians.
    d_ref: f64,
    /// Weights of the prior residuals of ΔF and ΔD: `λ/σ_F` (1/nT · nT) and
    /// `λ/σ_D` (nT per degree), `λ` the noise per sample and component.
    prior_w: [f64; 2],
}

/// Bv and Bh of the reference corrected by `th`'s ΔF and ΔD.
#[inline]
fn reference_vh(f_ref: f64, d_ref: f64, th: &[f64; NT]) -> (f64, f64) {
    let f = f_ref + th[DF];
    let (sd, cd) = (d_ref + th[DD].to_radians()).sin_cos();
    (f * sd, f * cd)
}

/// Derivative of the corrected field with respect to one parameter.
enum Deriv {
    /// Along one tool axis only: (axis, value).
    Axis(usize, f64),
    /// A general vector.
    Vec(Vector3<f64>),
}

/// `∂(S⁻¹ Bm − b)/∂θ_f` at `th`, with `u = S⁻¹ Bm`: `−e_f` for a bias and
/// `−S⁻¹ (∂S/∂θ_f) u` for a term of `S`.
#[inline]
fn deriv(f: usize, th: &[f64; NT], bm: &Vector3<f64>, u: &Vector3<f64>) -> Deriv {
    let (sx, sy, sxy) = (th[3], th[4], th[SXY]);
    let det = sx * sy - sxy * sxy;
    // Columns of the x–y block of S⁻¹, times det.
    let cx = Vector3::new(sy, -sxy, 0.0);
    let cy = Vector3::new(-sxy, sx, 0.0);
    match f {
        0..=2 => Deriv::Axis(f, -1.0),
        // Diagonal S (always so without the cross term): −Bm_a / s_a² e_a,
        // the scale-only model's expression.
        3..=5 if f == 5 || sxy == 0.0 => Deriv::Axis(f - 3, -bm[f - 3] / (th[f] * th[f])),
        // ∂S/∂sx = e_x e_xᵀ, ∂S/∂sy = e_y e_yᵀ.
        3 => Deriv::Vec(-cx * (u.x / det)),
        4 => Deriv::Vec(-cy * (u.y / det)),
        // ∂S/∂sxy = e_x e_yᵀ + e_y e_xᵀ.
        _ => Deriv::Vec(-(cx * u.y + cy * u.x) / det),
    }
}

impl MsaProblem<'_> {
    fn full(&self, p: &DVector<f64>) -> [f64; NT] {
        let mut th = self.base;
        for (k, &f) in self.free.iter().enumerate() {
            th[f] = p[k];
        }
        th
    }

    /// Residual pair and their gradients w.r.t. the free parameters.
    #[inline]
    fn station(
        &self,
        th: &[f64; NT],
        s: &Prepared,
        dv: &mut [f64; NT],
        dh: &mut [f64; NT],
    ) -> (f64, f64) {
        let u = unscaled(&s.bm, th);
        let b = u - Vector3::new(th[0], th[1], th[2]);
        let (bv, bh, hhat) = vh(&s.ghat, &b);
        let fr = self.f_ref + th[DF];
        let (sd, cd) = (self.d_ref + th[DD].to_radians()).sin_cos();
        let sw = s.w.sqrt();
        for (k, &f) in self.free.iter().enumerate() {
            match f {
                // r = √w (Bv − F' sin D', Bh − F' cos D').
                DF => {
                    dv[k] = -sw * sd;
                    dh[k] = -sw * cd;
                }
                DD => {
                    let r = std::f64::consts::PI / 180.0;
                    dv[k] = -sw * fr * cd * r;
                    dh[k] = sw * fr * sd * r;
                }
                _ => match deriv(f, th, &s.bm, &u) {
                    Deriv::Axis(axis, d) => {
                        dv[k] = sw * s.ghat[axis] * d;
                        dh[k] = sw * hhat[axis] * d;
                    }
                    Deriv::Vec(d) => {
                        dv[k] = sw * s.ghat.dot(&d);
                        dh[k] = sw * hhat.dot(&d);
                    }
                },
            }
        }
        (sw * (bv - fr * sd), sw * (bh - fr * cd))
    }

    /// The prior residuals `λ ΔF/σ_F`, `λ ΔD/σ_D` of the free reference
    /// terms: (index among the free parameters, weight, residual).
    fn priors<'s>(&'s self, th: &'s [f64; NT]) -> impl Iterator<Item = (usize, f64, f64)> + 's {
        self.free
            .iter()
            .enumerate()
            .filter(|&(_, &f)| f >= NP)
            .map(move |(k, &f)| {
                let w = self.prior_w[f - NP];
                (k, w, w * th[f])
            })
    }

    fn n_prior(&self) -> usize {
        self.free.iter().filter(|&&f| f >= NP).count()
    }
}

impl LeastSquaresProblem for MsaProblem<'_> {
    fn n_params(&self) -> usize {
        self.free.len()
    }
    fn n_residuals(&self) -> usize {
        2 * self.used.len() + self.n_prior()
    }
    fn eval(
        &self,
        p: &DVector<f64>,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<(), FitError> {
        let th = self.full(p);
        let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
        for (i, &u) in self.used.iter().enumerate() {
            let (rv, rh) = self.station(&th, &self.st[u], &mut dv, &mut dh);
            r[2 * i] = rv;
            r[2 * i + 1] = rh;
            for k in 0..self.free.len() {
                j[(2 * i, k)] = dv[k];
                j[(2 * i + 1, k)] = dh[k];
            }
        }
        let base = 2 * self.used.len();
        for (row, (k, w, res)) in self.priors(&th).enumerate() {
            r[base + row] = res;
            for l in 0..self.free.len() {
                j[(base + row, l)] = if l == k { w } else { 0.0 };
            }
        }
        Ok(())
    }
    fn normal_equations(
        &self,
        p: &DVector<f64>,
        jtj: &mut DMatrix<f64>,
        jtr: &mut DVector<f64>,
    ) -> Result<f64, FitError> {
        let th = self.full(p);
        let n = self.free.len();
        let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
        let mut a = [[0.0; NT]; NT];
        let mut g = [0.0; NT];
        let mut ss = 0.0;
        for &u in self.used {
            let (rv, rh) = self.station(&th, &self.st[u], &mut dv, &mut dh);
            ss += rv * rv + rh * rh;
            for k in 0..n {
                g[k] += dv[k] * rv + dh[k] * rh;
                for l in 0..=k {
                    a[k][l] += dv[k] * dv[l] + dh[k] * dh[l];
                }
            }
        }
        for (k, w, res) in self.priors(&th) {
            ss += res * res;
            g[k] += w * res;
            a[k][k] += w * w;
        }
        for k in 0..n {
            jtr[k] = g[k];
            for l in 0..=k {
                jtj[(k, l)] = a[k][l];
                jtj[(l, k)] = a[k][l];
            }
        }
        if !ss.is_finite() || !g.iter().all(|v| v.is_finite()) {
            return Err(FitError::NonFinite {
                what: "MSA residual".into(),
            });
        }
        Ok(ss)
    }
}

/// Largest circular gap (degrees) between angles; 360 for fewer than two.
fn largest_gap_deg(angles: &mut [f64]) -> f64 {
    if angles.len() < 2 {
        return 360.0;
    }
    angles.sort_by(f64::total_cmp);
    let wrap = angles[0] + 360.0 - angles[angles.len() - 1];
    angles.windows(2).map(|w| w[1] - w[0]).fold(wrap, f64::max)
}

fn residual(ghat: &Vector3<f64>, b: &Vector3<f64>, r: &Reference) -> FieldResidual {
    let (bv, bh, _) = vh(ghat, b);
    let bt = b.norm();
    let dip = if bt > 0.0 {
        (bv / bt).clamp(-1.0, 1.0).asin().to_degrees()
    } else {
        f64::NAN
    };
    FieldResidual {
        dbv_nt: bv - r.bv_nt(),
        dbh_nt: bh - r.bh_nt(),
        db_total_nt: bt - r.total_nt(),
        ddip_deg: dip - r.dip_deg(),
    }
}

/// Brooks multi-station analysis of one group's stations against a reference
/// field. See the [module documentation](self) for the model, objective,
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

/// The fraction of a reference term's prior σ above which the term is
/// *prior-dominated*: `σ_post > σ_prior/√2` means the data add less
/// information than the prior itself.
const PRIOR_DOMINATED: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The final state of a solve, for the change-point search.
struct Fitted {
    prep: Vec<Prepared>,
    used: Vec<usize>,
    free: Vec<usize>,
    th: [f64; NT],
    f_ref: f64,
    d_ref: f64,
    prior_w: [f64; 2],
    dof: usize,
}

impl Fitted {
    fn problem<'a>(&'a self, used: &'a [usize]) -> MsaProblem<'a> {
        MsaProblem {
            st: &self.prep,
            used,
            free: &self.free,
            base: self.th,
            f_ref: self.f_ref,
            d_ref: self.d_ref,
            prior_w: self.prior_w,
        }
    }
}

/// The solve of [`msa`] and [`msa_fixed`], without the change-point search
/// (`axial_change` is `None`).
fn msa_impl(
    stations: &[Station],
    reference: &Reference,
    opts: &MsaOptions,
    keep: Option<&[bool]>,
) -> Result<(MsaReport, Fitted), FitError> {
    validate(reference, opts)?;
    let n_full = opts.terms.n_terms();
    let min_st = opts
        .min_stations
        .unwrap_or(2 * n_full + 4)
        .max(n_full.div_ceil(2) + 1);
    let n = stations.len();
    let n_kept = keep.map_or(n, |k| k.iter().filter(|&&x| x).count());
    if n_kept < min_st {
        return Err(FitError::TooFew {
            what: "MSA stations".into(),
            needed: min_st,
            got: n_kept,
        });
    }

    // Prepare: unit gravity, attitude, toolface for the gap test.
    let mut prep = Vec::with_capacity(n);
    let mut tf = Vec::with_capacity(n);
    let mut atts = Vec::with_capacity(n);
    for s in stations {
        if s.n_samples == 0 {
            return Err(FitError::InvalidInput("station with zero samples".into()));
        }
        let att = attitude(&s.g, &s.b)?;
        if s.b.norm() == 0.0 {
            return Err(magfix_core::CoreError::ZeroField.into());
        }
        let ghat = s.g / s.g.norm();
        prep.push(Prepared {
            ghat,
            bm: s.b,
            w: s.n_samples as f64,
        });
        tf.push(if att.inc_deg >= opts.low_inc_deg {
            att.gtf_deg
        } else {
            att.mtf_deg
        });
        atts.push(att);
    }

    // Noise floor of the outlier scale.
    let repeat_dof: usize = stations.iter().map(|s| s.n_samples - 1).sum();
    let repeat_sigma_nt = (repeat_dof > 0).then(|| {
        (stations.iter().map(|s| s.b_scatter_ss).sum::<f64>() / (3 * repeat_dof) as f64).sqrt()
    });
    let floor = opts
        .sigma_b_nt
        .or(repeat_sigma_nt)
        .unwrap_or(opts.min_noise_nt)
        .max(opts.min_noise_nt);
    let k_z = (2.0 * (n as f64 / opts.outlier_false_alarm).ln())
        .sqrt()
        .max(opts.min_outlier_z);
    let max_excl = ((opts.max_outlier_fraction * n as f64).floor() as usize).min(n - min_st);

    let (f_ref, d_ref) = (reference.total_nt(), reference.dip_deg().to_radians());
    let prior = opts.reference_prior;
    let mut used: Vec<usize> = match keep {
        Some(k) => (0..n).filter(|&i| k[i]).collect(),
        None => (0..n).collect(),
    };
    let mut th = NEUTRAL;
    let mut lm_iterations = 0;
    let mut rounds = 0;
    let mut rounds_converged = false;
    let mut z = vec![0.0; n];
    // The noise per sample and component that weights the reference prior
    // (`None` until a first solve has measured it).
    let mut lambda: Option<f64> = None;
    let mut prior_w;
    let mut free;
    let mut gap;
    let mut rep;
    loop {
        rounds += 1;
        // Which terms are free for this station set.
        let mut a: Vec<f64> = used.iter().map(|&u| tf[u]).collect();
        gap = largest_gap_deg(&mut a);
        let radial = gap <= opts.max_toolface_gap_deg;
        free = (0..n_full)
            .filter(|&f| (radial || is_axial(f)) && !opts.held[f] && !(f == SZ && prior.is_some()))
            .collect::<Vec<_>>();
        if prior.is_some() {
            free.extend([DF, DD]);
        }
        for (f, t) in th.iter_mut().enumerate() {
            if !free.contains(&f) {
                *t = NEUTRAL[f];
            }
        }
        // The solve. With a reference prior, its weight λ/σ is the noise λ
        // of the residuals, unknown: a first solve with the reference held
        // measures it, then λ is iterated to the a-posteriori noise of the
        // solve with the reference terms (a fixed point: the prior's weight
        // hardly moves the noise estimate; 1e-3 relative is far below the
        // 17 % that noise estimate is known to).
        let mut inner = 0;
        loop {
            let solve_free: Vec<usize> = match lambda {
                None => free.iter().copied().filter(|&f| f < NP).collect(),
                Some(_) => free.clone(),
            };
            prior_w = match (prior, lambda) {
                (Some(p), Some(l)) => [l / p.sigma_total_nt, l / p.sigma_dip_deg],
                _ => [0.0; 2],
            };
            let problem = MsaProblem {
                st: &prep,
                used: &used,
                free: &solve_free,
                base: th,
                f_ref,
                d_ref,
                prior_w,
            };
            let p0 = DVector::from_iterator(solve_free.len(), solve_free.iter().map(|&f| th[f]));
            rep = lm::solve(&problem, p0, &opts.lm)?;
            lm_iterations += rep.iterations;
            th = problem.full(&rep.params);
            if prior.is_none() {
                break;
            }
            let p_interf = solve_free.iter().filter(|&&f| f < NP).count();
            let s = (2.0 * rep.cost / (2 * used.len() - p_interf) as f64)
                .sqrt()
                .max(opts.min_noise_nt);
            let settled = lambda.is_some_and(|l| (s - l).abs() <= 1e-3 * l);
            inner += 1;
            if settled || inner > 12 {
                break;
            }
            lambda = Some(s);
        }
        // S must stay positive definite: positive scales and, with the cross
        // term, a positive x–y determinant.
        let det_xy = th[3] * th[4] - th[SXY] * th[SXY];
        if th[3..NP].iter().any(|s| !s.is_finite())
            || th[3..6].iter().any(|s| *s <= 0.0)
            || det_xy <= 0.0
        {
            return Err(FitError::InvalidInput(format!(
                "MSA scale factors left the physical range: {:?}",
                &th[3..n_full.max(3)]
            )));
        }

        // Robust z-scores of every station against this fit (and the
        // corrected reference).
        let (v_ref, h_ref) = reference_vh(f_ref, d_ref, &th);
        let mut u: Vec<f64> = prep
            .iter()
            .map(|s| {
                let (bv, bh, _) = vh(&s.ghat, &corrected(&s.bm, &th));
                (bv - v_ref).hypot(bh - h_ref) * s.w.sqrt()
            })
            .collect();
        let median = magfix_core::stats::median(&mut u.clone()).unwrap_or(0.0);
        let scale = (median / (2.0 * std::f64::consts::LN_2).sqrt()).max(floor);
        for (zi, ui) in z.iter_mut().zip(u.iter_mut()) {
            *zi = *ui / scale;
        }
        if keep.is_some() {
            rounds_converged = true;
            break;
        }
        let mut over: Vec<usize> = (0..n).filter(|&i| z[i] > k_z).collect();
        over.sort_by(|&i, &j| z[j].total_cmp(&z[i]));
        over.truncate(max_excl);
        let mut new_used: Vec<usize> = (0..n).filter(|i| !over.contains(i)).collect();
        new_used.sort_unstable();
        if new_used == used {
            rounds_converged = true;
            break;
        }
        if rounds >= opts.max_rounds {
            break;
        }
        used = new_used;
    }

    // Uncertainty: a-posteriori variance per sample and component. The
    // prior rows and the reference terms balance in the degrees of freedom.
    let p = free.len();
    let n_prior = free.iter().filter(|&&f| f >= NP).count();
    let dof = 2 * used.len() - (p - n_prior);
    let s2 = 2.0 * rep.cost / dof as f64;
    let sigma_b_nt = s2.sqrt();
    let prior_ss: f64 = free
        .iter()
        .filter(|&&f| f >= NP)
        .map(|&f| (prior_w[f - NP] * th[f]).powi(2))
        .sum();
    let rss_nt2 = (2.0 * rep.cost - prior_ss).max(0.0);
    let covariance = rep.covariance.as_ref().map(|c| c * s2);
    // From the unscaled covariance: the same correlation, and defined even
    // when the residuals are exactly zero (s² = 0).
    let correlation = rep
        .covariance
        .as_ref()
        .map(|c| DMatrix::from_fn(p, p, |i, j| c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt()));
    let d = DVector::from_fn(p, |k, _| rep.jtj[(k, k)]);
    let vif: Vec<f64> = match d.iter().all(|v| *v > 0.0) {
        true => {
            let r = DMatrix::from_fn(p, p, |i, j| rep.jtj[(i, j)] / (d[i] * d[j]).sqrt());
            match lm::spd_inverse(&r) {
                Some(ri) => (0..p).map(|k| ri[(k, k)]).collect(),
                None => vec![f64::INFINITY; p],
            }
        }
        false => vec![f64::INFINITY; p],
    };

    let (sw, sc2) = used.iter().fold((0.0, 0.0), |(sw, sc2), &u| {
        let s = &prep[u];
        let (_, _, hhat) = vh(&s.ghat, &corrected(&s.bm, &th));
        (
            sw + s.w,
            sc2 + s.w * (s.ghat.z * s.ghat.z + hhat.z * hhat.z),
        )
    });
    let axial_sensitivity = (sc2 / sw).sqrt();

    let mut est: Vec<Estimate> = Vec::with_capacity(NP);
    for (f, &value) in th.iter().enumerate().take(n_full) {
        let e = match free.iter().position(|&x| x == f) {
            None => Estimate {
                value,
                sigma: None,
                estimable: Estimability::No {
                    why: if f == SZ && prior.is_some() && !opts.held[f] {
                        "held at 1: a common scale of the three axes is the same, to the data, \
                         as an error of the reference total field, which is estimated instead \
                         (its correction then includes the magnetometer's common scale error)"
                            .to_string()
                    } else if opts.held[f] {
                        format!("held at {} by the model choice", neutral_text(f))
                    } else {
                        format!(
                            "largest toolface gap {gap:.1}° > {:.0}°: a radial term is not \
                             separable from the earth field without tool rotation; held at {}",
                            opts.max_toolface_gap_deg,
                            neutral_text(f)
                        )
                    },
                },
            },
            Some(k) => {
                let sigma = covariance.as_ref().map(|c| c[(k, k)].sqrt());
                let estimable = if sigma.is_none() {
                    Estimability::PoorlyConditioned {
                        why: "normal matrix singular".into(),
                    }
                } else if is_axial(f) && axial_sensitivity < opts.min_axial_sensitivity {
                    Estimability::PoorlyConditioned {
                        why: format!(
                            "axial sensitivity {axial_sensitivity:.3} < {}: stations too close \
                             to horizontal east-west (sin I sin A near 1); a reference-field \
                             error is amplified {:.0}x into this term",
                            opts.min_axial_sensitivity,
                            1.0 / axial_sensitivity.max(1e-12)
                        ),
                    }
                } else if vif[k].is_nan() || vif[k] > opts.max_vif {
                    Estimability::PoorlyConditioned {
                        why: format!(
                            "variance inflation factor {:.1} > {}: correlated with other terms",
                            vif[k], opts.max_vif
                        ),
                    }
                } else {
                    Estimability::Yes
                };
                Estimate {
                    value,
                    sigma,
                    estimable,
                }
            }
        };
        est.push(e);
    }
    let mut it = est.into_iter();
    let mut next3 = || -> Option<[Estimate; 3]> { Some([it.next()?, it.next()?, it.next()?]) };
    let bias = next3().ok_or_else(|| FitError::InvalidInput("internal: bias terms".into()))?;
    let scale = next3();
    let cross = it.next();

    let reference_correction = prior.map(|pr| {
        let term = |f: usize, sigma_prior: f64, unit: &str| {
            let k = free.iter().position(|&x| x == f);
            let sigma = k.and_then(|k| covariance.as_ref().map(|c| c[(k, k)].sqrt()));
            let estimable = match sigma {
                None => Estimability::PoorlyConditioned {
                    why: "normal matrix singular".into(),
                },
                Some(sg) if sg > PRIOR_DOMINATED * sigma_prior => Estimability::PoorlyConditioned {
                    why: format!(
                        "prior-dominated: σ {sg:.3} {unit} against the prior's {sigma_prior} \
                             {unit}; the data add {:.0} % to the prior's information",
                        100.0 * ((sigma_prior / sg).powi(2) - 1.0).max(0.0)
                    ),
                },
                Some(_) => Estimability::Yes,
            };
            Estimate {
                value: th[f],
                sigma,
                estimable,
            }
        };
        ReferenceCorrection {
            prior: pr,
            total_nt: term(DF, pr.sigma_total_nt, "nT"),
            dip_deg: term(DD, pr.sigma_dip_deg, "°"),
            corrected_total_nt: f_ref + th[DF],
            corrected_dip_deg: reference.dip_deg() + th[DD],
        }
    });

    let mut is_used = vec![false; n];
    used.iter().for_each(|&u| is_used[u] = true);
    let az_sigma = azimuth_sigmas(
        stations,
        &prep,
        &used,
        &free,
        &th,
        covariance.as_ref(),
        s2,
        &HeldTerms {
            n_full,
            held: &opts.held,
            prior: prior.is_some(),
        },
        (f_ref, d_ref, prior_w),
    )?;
    let used_param: Vec<f64> = used
        .iter()
        .filter_map(|&u| az_sigma[u].map(|(p, _)| p))
        .collect();
    let azimuth_sigma_deg = (!used_param.is_empty() && covariance.is_some())
        .then(|| (used_param.iter().map(|v| v * v).sum::<f64>() / used_param.len() as f64).sqrt());
    let results = stations
        .iter()
        .zip(&prep)
        .enumerate()
        .map(|(i, (s, pr))| {
            let bc = corrected(&s.b, &th);
            let before = residual(&pr.ghat, &s.b, reference);
            let after = residual(&pr.ghat, &bc, reference);
            let excluded = (!is_used[i]).then(|| {
                if keep.is_some_and(|k| !k[i]) {
                    "left out of this solve by the caller".to_string()
                } else {
                    format!(
                        "B-total off by {:+.0} nT and dip by {:+.3}° after correction (robust z \
                         {:.1} > {k_z:.2}): a disturbance the tool-frame model does not explain \
                         (casing, nearby well)",
                        after.db_total_nt, after.ddip_deg, z[i]
                    )
                }
            });
            StationResult {
                station: s.station,
                first_row: s.first_row,
                n_samples: s.n_samples,
                inc_deg: atts[i].inc_deg,
                toolface_deg: tf[i],
                azi_raw_deg: atts[i].azi_deg,
                azi_deg: attitude(&s.g, &bc).ok().and_then(|a| a.azi_deg),
                before,
                after,
                z_score: z[i],
                excluded,
                azi_sigma_param_deg: az_sigma[i].filter(|_| covariance.is_some()).map(|(p, _)| p),
                azi_sigma_deg: az_sigma[i]
                    .filter(|_| covariance.is_some())
                    .map(|(p, q)| p.hypot(q)),
            }
        })
        .collect();

    let m = (2 * used.len()) as f64;
    let bic = m * (rss_nt2.max(f64::MIN_POSITIVE) / m).ln() + p as f64 * m.ln();
    let report = MsaReport {
        terms: opts.terms,
        bias,
        scale,
        cross,
        reference_correction,
        solved: free.iter().map(|&f| term_name(f)).collect(),
        covariance,
        correlation,
        vif,
        sigma_b_nt,
        variance_factor: opts.sigma_b_nt.map(|s| s2 / (s * s)),
        repeat_sigma_nt,
        toolface_gap_deg: gap,
        axial_sensitivity,
        outlier_threshold_z: k_z,
        n_used: used.len(),
        azimuth_sigma_deg,
        rss_nt2,
        bic,
        stations: results,
        rounds,
        rounds_converged,
        termination: rep.termination,
        lm_iterations,
        axial_change: None,
    };
    Ok((
        report,
        Fitted {
            prep,
            used,
            free,
            th,
            f_ref,
            d_ref,
            prior_w,
            dof,
        },
    ))
}

/// A change of the axial interference along the stations of one group (a
/// BHA change inside what the file calls one run), located by a two-part
/// fit.
///
/// The one-run fit is extended, for every split of the used stations (in
/// input order, at least [`MIN_RUN_STATIONS`] on each side), by one term:
/// a step `δ` of the axial bias bz from the split on, every other term
/// shared and refitted with it. Linearised at the one-run solution `θ̂` (its
/// Jacobian `J`, prior rows included, and residual `r`), the step's column
/// `u` (the bz column on the stations after the split) lowers the residual
/// sum of squares by exactly the least-squares amount
///
/// ```text
/// ΔRSS = (uᵀP r)² / (uᵀP u),   P = I − J (JᵀJ)⁻¹ Jᵀ,   δ = −uᵀP r / uᵀP u
/// ```
///
/// — the projection `P` is what lets bz, the scales and the reference
/// correction re-adjust to the step instead of blurring it. The split with
/// the largest ΔRSS is the change; its statistic is
/// `z = √(ΔRSS / s₂²)` with `s₂² = (RSS − ΔRSS)/(dof − 1)` the noise of the
/// two-part fit (`z²` is the F statistic of the added term, 1 and `dof − 1`
/// degrees of freedom), and it is reported when `z > max(5, √(2 ln(N/0.01)))`
/// (a Bonferroni bound over the N splits, floored at 5σ). The axial bias
/// before and after the change, with their 1σ, are those of the two-part fit.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::msa::{msa, MsaOptions, Station};
/// let r = Reference::new(50_000.0, 65.0)?;
/// // The axial bias jumps from 400 to 1300 nT at station 40 of 80.
/// let st: Vec<Station> = (0..80).map(|i| {
///     let att = TrueAttitude { inc_deg: 10.0 + 0.8 * i as f64, azi_deg: 30.0 + i as f64, gtf_deg: 77.0 * i as f64 };
///     let s = forward(&att, &r, 1.0);
///     let bz = if i < 40 { 400.0 } else { 1300.0 };
///     Station::new(s.g, s.b + Vector3::new(0.0, 0.0, bz) + Vector3::new(3.0, -2.0, 1.0) * ((i * 7 % 5) as f64))
/// }).collect();
/// let rep = msa(&st, &r, &MsaOptions::default())?;
/// let c = rep.axial_change.ok_or("no change found")?;
/// assert_eq!(c.first_station, 40);
/// assert!((c.shift_nt - 900.0).abs() < 30.0);
/// assert!((c.bz_before_nt.0 - 400.0).abs() < 30.0 && (c.bz_after_nt.0 - 1300.0).abs() < 30.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialChange {
    /// Index (in the stations given) of the first station after the change.
    pub first_station: usize,
    /// 0-based row of that station's first sample.
    pub first_row: usize,
    /// The axial bias after minus before, nT (`δ`).
    pub shift_nt: f64,
    /// The axial bias before the change and its 1σ, nT.
    pub bz_before_nt: (f64, f64),
    /// The axial bias after the change and its 1σ, nT.
    pub bz_after_nt: (f64, f64),
    /// How much the two-part fit lowers the weighted residual sum of
    /// squares, nT².
    pub delta_rss_nt2: f64,
    /// The test statistic `√F` (σ units).
    pub z: f64,
    /// The threshold it exceeded.
    pub threshold: f64,
}

/// Fewest stations on each side of an [`AxialChange`].
pub const MIN_RUN_STATIONS: usize = 10;

/// Per station of `problem.used`, the bz column's products with the
/// residual and with every column, and the normal matrix, gradient and
/// total sum of squares (prior rows included) at `th`.
struct StepSums {
    kz: usize,
    ur: Vec<f64>,
    uj: Vec<[f64; NT]>,
    nm: DMatrix<f64>,
    g: DVector<f64>,
    ss: f64,
}

fn step_sums(problem: &MsaProblem<'_>, th: &[f64; NT]) -> Option<StepSums> {
    let p = problem.free.len();
    let kz = problem.free.iter().position(|&f| f == 2)?;
    let n = problem.used.len();
    let mut nm = DMatrix::<f64>::zeros(p, p);
    let mut g = DVector::<f64>::zeros(p);
    let mut ss = 0.0;
    let mut ur = Vec::with_capacity(n);
    let mut uj: Vec<[f64; NT]> = Vec::with_capacity(n);
    let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
    for &i in problem.used {
        let (rv, rh) = problem.station(th, &problem.st[i], &mut dv, &mut dh);
        ss += rv * rv + rh * rh;
        let mut row = [0.0; NT];
        for k in 0..p {
            g[k] += dv[k] * rv + dh[k] * rh;
            row[k] = dv[kz] * dv[k] + dh[kz] * dh[k];
            for l in 0..p {
                nm[(k, l)] += dv[k] * dv[l] + dh[k] * dh[l];
            }
        }
        ur.push(dv[kz] * rv + dh[kz] * rh);
        uj.push(row);
    }
    for (k, w, res) in problem.priors(th) {
        ss += res * res;
        g[k] += w * res;
        nm[(k, k)] += w * w;
    }
    ss.is_finite().then_some(StepSums {
        kz,
        ur,
        uj,
        nm,
        g,
        ss,
    })
}

/// The split (position in `used`, at least [`MIN_RUN_STATIONS`] on each
/// side) whose bz step lowers the sum of squares most, linearised:
/// `(position, ΔRSS, δ)`.
fn best_step(t: &StepSums) -> Option<(usize, f64, f64)> {
    let n = t.ur.len();
    let p = t.g.len();
    if n < 2 * MIN_RUN_STATIONS {
        return None;
    }
    let ni = lm::spd_inverse(&t.nm)?;
    let nig = &ni * &t.g;
    let (mut s_ur, mut s_uj) = (0.0, DVector::<f64>::zeros(p));
    let mut best: Option<(usize, f64, f64)> = None;
    for left in (1..n).rev() {
        s_ur += t.ur[left];
        for k in 0..p {
            s_uj[k] += t.uj[left][k];
        }
        if left < MIN_RUN_STATIONS || n - left < MIN_RUN_STATIONS {
            continue;
        }
        // uᵀu is the bz entry of uᵀJ.
        let upu = s_uj[t.kz] - s_uj.dot(&(&ni * &s_uj));
        let upr = s_ur - s_uj.dot(&nig);
        if !(upu > 1e-9 * s_uj[t.kz]) {
            continue;
        }
        let d_rss = upr * upr / upu;
        if d_rss.is_finite() && best.is_none_or(|(_, b, _)| d_rss > b) {
            best = Some((left, d_rss, -upr / upu));
        }
    }
    best
}

/// The Gauss–Newton two-part fit with a bz step from position `left` of
/// `used` on: (sum of squares after it, δ, bz before ± σ, bz after ± σ)
/// with σ from `s2 M⁻¹`, `M` the augmented normal matrix.
fn step_fit(
    t: &StepSums,
    th: &[f64; NT],
    left: usize,
    dof: usize,
) -> Option<(f64, f64, (f64, f64), (f64, f64))> {
    let p = t.g.len();
    let mut m = DMatrix::<f64>::zeros(p + 1, p + 1);
    m.view_mut((0, 0), (p, p)).copy_from(&t.nm);
    let mut rhs = DVector::<f64>::zeros(p + 1);
    rhs.rows_mut(0, p).copy_from(&t.g);
    for i in left..t.ur.len() {
        for k in 0..p {
            m[(k, p)] += t.uj[i][k];
        }
        rhs[p] += t.ur[i];
    }
    for k in 0..p {
        m[(p, k)] = m[(k, p)];
    }
    m[(p, p)] = m[(t.kz, p)];
    let mi = lm::spd_inverse(&m)?;
    let step = -(&mi * &rhs);
    // The sum of squares of the linearised model after the step.
    let ss = (t.ss + rhs.dot(&step)).max(0.0);
    let s2 = ss / (dof.max(2) - 1) as f64;
    let kz = t.kz;
    let before = th[2] + step[kz];
    let var_b = s2 * mi[(kz, kz)];
    let var_a = s2 * (mi[(kz, kz)] + 2.0 * mi[(kz, p)] + mi[(p, p)]);
    let out = (
        ss,
        step[p],
        (before, var_b.max(0.0).sqrt()),
        (before + step[p], var_a.max(0.0).sqrt()),
    );
    [out.0, out.1, out.2.0, out.2.1, out.3.0, out.3.1]
        .iter()
        .all(|v| v.is_finite())
        .then_some(out)
}

/// The stations with the axial reading shifted by `-delta` from index
/// `from` on (a bz step of `delta` removed; `sz` the axial scale of the
/// correction, which multiplies the reading).
fn shifted(stations: &[Station], from: usize, delta: f64, sz: f64) -> Vec<Station> {
    stations
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut s = *s;
            if i >= from {
                s.b.z -= delta * sz;
            }
            s
        })
        .collect()
}

/// Bonferroni threshold of the change-point statistic over `n` splits.
fn change_threshold(n: usize) -> f64 {
    (2.0 * (n as f64 / 0.01).ln()).sqrt().max(5.0)
}

/// The change-point search of [`AxialChange`] after a solve.
///
/// 1. A linearised scan at the one-run solution over *every* station
///    (those excluded as outliers too: a change excludes the stations after
///    it when they are few) proposes the split `k` and step `δ`; nothing
///    more is done when its statistic is below the threshold.
/// 2. The stations with the step removed (the axial reading shifted by
///    `δ` from `k` on) are solved with robust exclusion: the stations `U`
///    that fit a two-part model. The one-run solve on `U` against it is a
///    first check of the evidence (step 4 with the step as proposed): a
///    proposal made by outliers, which the robust solves exclude, ends
///    here.
/// 3. On `U`, every split near `k` (coarse steps of 4 within ±32, then
///    single steps within ±4 of the best) is solved with the step removed
///    there and a linearised step refitted on top; the split with the
///    smallest sum of squares is the change.
/// 4. The evidence: the one-run solve on `U` against that two-part fit,
///    `F = ΔRSS / s₂²`; the change is reported when `√F` exceeds the
///    threshold.
fn locate_change(
    stations: &[Station],
    reference: &Reference,
    opts: &MsaOptions,
    one: &Fitted,
) -> Option<AxialChange> {
    let n = stations.len();
    let all: Vec<usize> = (0..n).collect();
    let threshold = change_threshold(n);
    let t = step_sums(&one.problem(&all), &one.th)?;
    let p_interf = one.free.iter().filter(|&&f| f < NP).count();
    let dof_all = (2 * n).checked_sub(p_interf)?;
    let (k0, d_rss, delta0) = best_step(&t)?;
    let s2 = (t.ss - d_rss) / (dof_all.max(2) - 1) as f64;
    if !((d_rss / s2.max(f64::MIN_POSITIVE)).sqrt() > threshold) {
        return None;
    }
    let sz = one.th[SZ];
    let (_, f1) = msa_impl(&shifted(stations, k0, delta0, sz), reference, opts, None).ok()?;
    let mut keep = vec![false; n];
    for &u in &f1.used {
        keep[u] = true;
    }
    // The one-run solve on the same stations, and a first check of the
    // evidence with the step as proposed (not yet refined: a lower bound of
    // the refined ΔRSS): a proposal made by outliers, which the robust
    // solves exclude, ends here.
    let (_, f0) = msa_impl(stations, reference, opts, Some(&keep)).ok()?;
    let ss1 = step_sums(&f0.problem(&f0.used), &f0.th)?.ss;
    let evidence = |ss2: f64, dof2: usize| {
        let d_rss = (ss1 - ss2).max(0.0);
        let s2 = ss2 / dof2.max(1) as f64;
        (d_rss, (d_rss / s2.max(f64::MIN_POSITIVE)).sqrt())
    };
    let ss_f1 = step_sums(&f1.problem(&f1.used), &f1.th)?.ss;
    if !(evidence(ss_f1, f1.dof).1 > threshold) {
        return None;
    }
    // Sum of squares of the two-part model split at station `k`.
    let two_part = |k: usize| -> Option<(f64, (f64, f64), (f64, f64), usize)> {
        // The scan around k0 may reach past the last station.
        if k < MIN_RUN_STATIONS || n.saturating_sub(k) < MIN_RUN_STATIONS {
            return None;
        }
        let st = shifted(stations, k, delta0, sz);
        let (_, f) = msa_impl(&st, reference, opts, Some(&keep)).ok()?;
        let left = f.used.iter().position(|&u| u >= k)?;
        let t = step_sums(&f.problem(&f.used), &f.th)?;
        let (ss, _, b, a) = step_fit(&t, &f.th, left, f.dof)?;
        // δ0 was removed from the readings: the step is δ0 plus the refit.
        Some((ss, b, (a.0 + delta0, a.1), f.dof.checked_sub(1)?))
    };
    let mut best: Option<(usize, (f64, (f64, f64), (f64, f64), usize))> = None;
    let consider = |k: usize, best: &mut Option<(usize, _)>| {
        if let Some(r) = two_part(k) {
            if best
                .as_ref()
                .is_none_or(|(_, b): &(usize, (f64, _, _, _))| r.0 < b.0)
            {
                *best = Some((k, r));
            }
        }
    };
    for d in (-32i64..=32).step_by(4) {
        if let Ok(k) = usize::try_from(k0 as i64 + d) {
            consider(k, &mut best);
        }
    }
    let kc = best.as_ref()?.0;
    for d in -4i64..=4 {
        if d % 4 != 0 {
            if let Ok(k) = usize::try_from(kc as i64 + d) {
                consider(k, &mut best);
            }
        }
    }
    let (k, (ss2, before, after, dof2)) = best?;
    let (d_rss, z) = evidence(ss2, dof2);
    (z > threshold && z.is_finite()).then(|| AxialChange {
        first_station: k,
        first_row: stations[k].first_row,
        shift_nt: after.0 - before.0,
        bz_before_nt: before,
        bz_after_nt: after,
        delta_rss_nt2: d_rss,
        z,
        threshold,
    })
}

/// Which terms [`azimuth_sigmas`] treats as held for lack of observability.
struct HeldTerms<'a> {
    n_full: usize,
    held: &'a [bool; NP],
    prior: bool,
}

/// OWSG 1σ of a term held for lack of observability (the consider prior).
fn held_prior(f: usize) -> f64 {
    use crate::owsg::{MBXY_NT, MBZ_NT, MSXY, MSZ};
    match f {
        0 | 1 => MBXY_NT,
        2 => MBZ_NT,
        SZ => MSZ,
        _ => MSXY,
    }
}

/// Signed difference of two azimuths, degrees.
fn dazi(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

/// Per station: (1σ of the azimuth from the correction, 1σ from the
/// station's own noise), degrees; `None` where the azimuth is undefined.
///
/// Correction part: `gᵀ Σ g` with `g = ∂A/∂θ` (central differences) over the
/// solved terms, plus for every term `h` held for lack of observability
/// (toolface gap) its OWSG prior `σ_h` propagated as a *consider*
/// parameter: an error `δθ_h` moves the azimuth directly and through the
/// solved terms that absorb it, `δθ_f = −(JfᵀJf)⁻¹ JfᵀJh δθ_h`, so it adds
/// `(g_h + g_fᵀ K)² σ_h²`. Noise part: `Σ_k (∂A/∂B_k)² s²/n_i` with `s` the
/// a-posteriori noise per sample and component, plus `Σ_k (∂A/∂G_k)² σ_G²`
/// with `σ_G²` the variance of |G| over the used stations (the radial
/// component of the accelerometer noise; the same for every component of
/// isotropic noise).
#[allow(clippy::too_many_arguments)]
fn azimuth_sigmas(
    stations: &[Station],
    prep: &[Prepared],
    used: &[usize],
    free: &[usize],
    th: &[f64; NT],
    covariance: Option<&DMatrix<f64>>,
    s2: f64,
    held: &HeldTerms<'_>,
    (f_ref, d_ref, prior_w): (f64, f64, [f64; 2]),
) -> Result<Vec<Option<(f64, f64)>>, FitError> {
    let gap_held: Vec<usize> = (0..NP)
        .filter(|&f| {
            !free.contains(&f)
                && !(f == SZ && held.prior)
                // Only interference terms are consider parameters here; the
                // reference terms (f ≥ n_full) are never held.
                && f < held.n_full
                && !held.held[f]
        })
        .collect();
    let nf = free.len();
    let nh = gap_held.len();
    // K = −(JfᵀJf)⁻¹ JfᵀJh from the normal matrix of free ∪ held, with the
    // unscaled covariance (JfᵀJf)⁻¹.
    let k_mat = if nh > 0 {
        let all: Vec<usize> = free.iter().chain(&gap_held).copied().collect();
        let problem = MsaProblem {
            st: prep,
            used,
            free: &all,
            base: *th,
            f_ref,
            d_ref,
            prior_w,
        };
        let p_all = DVector::from_iterator(all.len(), all.iter().map(|&f| th[f]));
        let mut a = DMatrix::zeros(all.len(), all.len());
        let mut g = DVector::zeros(all.len());
        problem.normal_equations(&p_all, &mut a, &mut g)?;
        let afh = a.view((0, nf), (nf, nh)).into_owned();
        covariance.filter(|_| s2 > 0.0).map(|c| -(c / s2) * afh)
    } else {
        None
    };
    // σ² of |G| over the used stations.
    let gn: Vec<f64> = used.iter().map(|&u| stations[u].g.norm()).collect();
    let gm = gn.iter().sum::<f64>() / gn.len() as f64;
    let var_g = if gn.len() > 1 {
        gn.iter().map(|v| (v - gm).powi(2)).sum::<f64>() / (gn.len() - 1) as f64
    } else {
        0.0
    };
    let step = |f: usize| match f {
        0..=2 => 1e-2,
        _ => 1e-6,
    };
    let out = stations
        .iter()
        .zip(prep)
        .map(|(s, pr)| {
            let az = |t: &[f64; NT], bm: &Vector3<f64>, g: &Vector3<f64>| {
                magfix_core::azimuth_deg(g, &corrected(bm, t))
            };
            az(th, &s.b, &s.g)?;
            let grad = |f: usize| -> Option<f64> {
                let h = step(f);
                let (mut tp, mut tm) = (*th, *th);
                tp[f] += h;
                tm[f] -= h;
                Some(dazi(az(&tp, &s.b, &s.g)?, az(&tm, &s.b, &s.g)?) / (2.0 * h))
            };
            let gf: Vec<f64> = free
                .iter()
                .map(|&f| if f >= NP { Some(0.0) } else { grad(f) })
                .collect::<Option<_>>()?;
            let mut var_p = 0.0;
            if let Some(c) = covariance {
                for j in 0..nf {
                    for k in 0..nf {
                        var_p += gf[j] * gf[k] * c[(j, k)];
                    }
                }
            }
            for (hk, &h) in gap_held.iter().enumerate() {
                let direct = grad(h)?;
                let through: f64 = k_mat
                    .as_ref()
                    .map_or(0.0, |k| (0..nf).map(|j| gf[j] * k[(j, hk)]).sum());
                var_p += ((direct + through) * held_prior(h)).powi(2);
            }
            // The station's own noise.
            let mut var_n = 0.0;
            for axis in 0..3 {
                let (mut bp, mut bm) = (s.b, s.b);
                bp[axis] += 1.0;
                bm[axis] -= 1.0;
                let db = dazi(az(th, &bp, &s.g)?, az(th, &bm, &s.g)?) / 2.0;
                var_n += db * db * s2 / pr.w;
                let hg = 1e-6 * s.g.norm();
                let (mut gp, mut gm) = (s.g, s.g);
                gp[axis] += hg;
                gm[axis] -= hg;
                let dg = dazi(az(th, &s.b, &gp)?, az(th, &s.b, &gm)?) / (2.0 * hg);
                var_n += dg * dg * var_g;
            }
            Some((var_p.max(0.0).sqrt(), var_n.max(0.0).sqrt()))
        })
        .collect();
    Ok(out)
}

/// The neutral value of term `f` in words.
fn neutral_text(f: usize) -> &'static str {
    match f {
        0..=2 => "0 nT",
        SXY => "0",
        _ => "1",
    }
}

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
/// let r = Rejection::ReferenceDegraded {
///     term: ReferenceTerm::DeltaDip,
///     estimable: Estimability::PoorlyConditioned { why: "prior-dominated".into() },
/// };
/// assert_eq!(
///     r.to_string(),
///     "delta_dip_deg: poorly conditioned, prior-dominated (it was not in the simpler model)"
/// );
/// assert_eq!(Rejection::Singular.to_string(), "normal matrix singular");
/// ```
#[derive(Debug, Clone, PartialEq)]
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
    /// A reference-correction term estimable in the floor model is not in
    /// this one (prior-dominated or singular).
    ReferenceDegraded {
        /// The term.
        term: ReferenceTerm,
        /// Its estimability in this candidate.
        estimable: Estimability,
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
            Rejection::ReferenceDegraded { term, estimable } => write!(
                f,
                "{term}: {} (it was not in the simpler model)",
                estimability_words(estimable)
            ),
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
/// 1. Each candidate is solved with robust station exclusion ([`msa`]).
/// 2. A richer candidate is **rejected** when a term is structurally not
///    estimable (e.g. the toolface gap), when a term is poorly conditioned
///    (variance inflation, axial sensitivity), or when the reference
///    correction becomes prior-dominated where the floor's was not: a model
///    whose terms trade off is never used.
/// 3. The usable candidates are compared on the stations all of them kept
///    by the **Bayesian information criterion** `m ln(RSS/m) + k ln m`
///    ([`MsaReport::bic`]): a richer model must lower the residuals by more
///    than its `ln m` per added term (≈ 6.4 for 300 stations: an added term
///    must explain ~2 % of the residual variance of 600 residuals).
/// 4. The smallest BIC wins; its robust solve is returned.
///
/// Errors: those of [`msa`] for the floor candidate; no candidates.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::msa::{msa_select, ModelCandidate, MsaOptions, Station};
/// use rand::{Rng, SeedableRng};
/// let r = Reference::new(50_000.0, 65.0)?;
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
/// // Biases only, with 20 nT noise: the scale models do not pay for their terms.
/// let st: Vec<Station> = (0..80).map(|i| {
///     let att = TrueAttitude { inc_deg: 5.0 + 0.9 * i as f64, azi_deg: 30.0 + i as f64, gtf_deg: 360.0 * rng.random::<f64>() };
///     let s = forward(&att, &r, 1.0);
///     let n = Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * 69.0;
///     Station::new(s.g, s.b + Vector3::new(50.0, -40.0, 600.0) + n)
/// }).collect();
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
    let floor_ref_ok = |r: &MsaReport| {
        r.reference_correction.as_ref().map(|c| {
            [
                c.total_nt.estimable == Estimability::Yes,
                c.dip_deg.estimable == Estimability::Yes,
            ]
        })
    };
    let floor_flags = floor_ref_ok(&floor);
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
                if why.is_none() {
                    if let (Some(fl), Some(rc)) = (floor_flags, r.reference_correction.as_ref()) {
                        for (k, e) in [&rc.total_nt, &rc.dip_deg].into_iter().enumerate() {
                            if fl[k] && e.estimable != Estimability::Yes {
                                why = Some(Rejection::ReferenceDegraded {
                                    term: ReferenceTerm::ALL[k],
                                    estimable: e.estimable.clone(),
                                });
                                break;
                            }
                        }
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
const POOR_AZIMUTH_SIGMA: f64 = 0.25;

/// The largest variance inflation of a solve and its term.
fn worst_vif(r: &MsaReport) -> Option<(f64, &'static str)> {
    r.vif
        .iter()
        .zip(&r.solved)
        .max_by(|a, b| a.0.total_cmp(b.0))
        .map(|(v, n)| (*v, *n))
}

/// An estimability in words (for rejection reasons).
fn estimability_words(e: &Estimability) -> String {
    match e {
        Estimability::Yes => "estimable".into(),
        Estimability::PoorlyConditioned { why } => format!("poorly conditioned, {why}"),
        Estimability::No { why } => format!("not estimable, {why}"),
    }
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

fn validate(reference: &Reference, o: &MsaOptions) -> Result<(), FitError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap() {
        assert_eq!(largest_gap_deg(&mut [10.0]), 360.0);
        assert_eq!(largest_gap_deg(&mut [350.0, 10.0, 100.0]), 250.0);
        assert_eq!(largest_gap_deg(&mut [0.0, 90.0, 180.0, 270.0]), 90.0);
    }

    /// The analytic Jacobian of the (Bv, Bh) residuals against central
    /// differences, for all seven terms, with and without a cross term (the
    /// diagonal and the general branch of `deriv`).
    #[test]
    fn jacobian_matches_finite_differences() {
        let st: Vec<Prepared> = (0..5)
            .map(|i| {
                let i = i as f64;
                let g = Vector3::new((0.7 * i).sin(), (1.3 * i + 0.4).cos(), 0.2 + 0.15 * i);
                Prepared {
                    ghat: g / g.norm(),
                    bm: Vector3::new(
                        20_000.0 * (0.9 * i + 1.0).cos(),
                        -15_000.0 + 6_000.0 * i,
                        38_000.0 - 3_000.0 * i,
                    ),
                    w: 1.0 + i,
                }
            })
            .collect();
        let used: Vec<usize> = (0..st.len()).collect();
        let free: Vec<usize> = (0..NT).collect();
        for sxy in [0.0, 0.013] {
            let th = [120.0, -80.0, 700.0, 1.02, 0.97, 1.01, sxy, 140.0, -0.12];
            let pr = MsaProblem {
                st: &st,
                used: &used,
                free: &free,
                base: th,
                f_ref: 48_000.0,
                d_ref: 69.3f64.to_radians(),
                prior_w: [0.3, 200.0],
            };
            for s in &st {
                let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
                pr.station(&th, s, &mut dv, &mut dh);
                for f in 0..NT {
                    // Steps: 1e-3 nT for biases, 1e-7 for the dimensionless
                    // terms. Rounding of ~5e4 nT residuals costs
                    // 2.2e-16 · 5e4 / h (1e-8 nT/nT, 1e-4 nT per unit scale);
                    // truncation h² r''' is smaller still. The derivatives
                    // are O(1) nT/nT and O(5e4) nT per unit scale, so a
                    // relative 1e-6 of max(|d|, 1) is 100× those errors and
                    // far below any real mistake (a wrong sign or factor).
                    // ΔF in nT like a bias; ΔD in degrees (F·π/180 ≈ 840
                    // nT per degree) with the dimensionless terms' step.
                    let h = if f < 3 || f == DF { 1e-3 } else { 1e-7 };
                    let (mut dvp, mut dhp) = ([0.0; NT], [0.0; NT]);
                    let mut tp = th;
                    tp[f] += h;
                    let (vp, hp) = pr.station(&tp, s, &mut dvp, &mut dhp);
                    let mut tm = th;
                    tm[f] -= h;
                    let (vm, hm) = pr.station(&tm, s, &mut dvp, &mut dhp);
                    let (fv, fh) = ((vp - vm) / (2.0 * h), (hp - hm) / (2.0 * h));
                    for (a, n, what) in [(dv[f], fv, "Bv"), (dh[f], fh, "Bh")] {
                        assert!(
                            (a - n).abs() <= 1e-6 * a.abs().max(1.0),
                            "∂{what}/∂{} at sxy {sxy}: analytic {a}, numeric {n}",
                            term_name(f)
                        );
                    }
                }
            }
            // The correction is the core model's inverse.
            let mut m = Matrix3::from_diagonal(&Vector3::new(th[3], th[4], th[5]));
            m[(0, 1)] = sxy;
            m[(1, 0)] = sxy;
            let i = Interference::new(Vector3::new(th[0], th[1], th[2]), m);
            for s in &st {
                let d = (corrected(&s.bm, &th) - i.remove(&s.bm).unwrap()).norm();
                // Two ways of inverting a 2×2 block of 5e4 nT: rounding only.
                assert!(d < 1e-9, "{d}");
            }
        }
    }

    #[test]
    fn records_group_sparse_ids() {
        let rec = |row, station| SurveyRecord {
            row,
            station,
            md: None,
            sample: Sample::new(Vector3::z(), Vector3::new(row as f64, 0.0, 4e4)),
        };
        // Ids far beyond the record count use the map path.
        let st = stations_from_records(&[
            rec(0, Some(4_000_000_000)),
            rec(1, Some(5)),
            rec(2, Some(4_000_000_000)),
        ])
        .unwrap();
        assert_eq!(st.len(), 2);
        assert_eq!(
            (st[0].n_samples, st[0].b.x, st[0].b_scatter_ss),
            (2, 1.0, 2.0)
        );
        let nan = SurveyRecord {
            sample: Sample::new(Vector3::z(), Vector3::new(f64::NAN, 0.0, 0.0)),
            ..rec(0, None)
        };
        assert!(stations_from_records(&[nan]).is_err());
    }
}
