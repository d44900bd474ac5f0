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
//! exactly [`Interference::remove`](magfix_core::Interference::remove). [`MsaTerms::Biases`] estimates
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

mod change;
mod entry;
mod estimability;
mod model;
mod options;
mod report;
mod select;
mod sigma;
mod solve;
mod station;
mod terms;

pub use crate::owsg::{ReferenceKind, ReferencePrior};
pub use entry::{msa, msa_fixed, msa_records};
pub use options::MsaOptions;
pub use report::{
    AxialChange, Estimability, Estimate, FieldResidual, MIN_RUN_STATIONS, MsaReport,
    ReferenceCorrection, StationResult,
};
pub use select::{
    CandidateScore, ModelCandidate, ModelSelection, ReferenceTerm, Rejection, msa_select,
};
pub use station::{Station, stations_from_records};
pub use terms::{ALL_TERM_NAMES, MsaTerms, REFERENCE_TERM_NAMES, TERM_NAMES};
