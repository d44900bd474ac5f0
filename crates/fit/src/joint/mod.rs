//! magfix's default correction for rotation-test data: hard iron and the
//! x–y soft-iron block fitted **jointly against the external reference**.
//!
//! # Why not the paper's chain
//! The paper maps the x–y ellipse to a circle and then fits ΔBz alone. An
//! ellipse fixes the soft-iron x–y block only up to an overall scale: the
//! circle radius is a free choice, and with soft iron `S` the corrected x–y
//! field keeps a scale error `√det S` (2.5 % for `S ≈ diag(1.03, 1.02)`),
//! which the axial step cannot remove and which biases the azimuth by tenths
//! of a degree. Here the scale is fitted too.
//!
//! # Model
//! `B_true = S⁻¹ B_meas − b` (conventions) with `S⁻¹ = diag(C, 1)`, `C` the
//! **symmetric** 2 × 2 inverse x–y soft-iron block and `b = (bx, by, bz)`:
//! six parameters `(bx, by, bz, Cxx, Cxy, Cyy)`, started from the ellipse fit
//! (`C₀ = W`, `b_xy,0 = W c`, `bz,0 = 0`). Least squares over all samples of
//!
//! `Σ [(Bv,i − F sin D)² + (Bh,i − F cos D)²]`
//!
//! with `Bv,i`, `Bh,i` from the corrected `B_i`. Bv/Bh residuals are used
//! rather than |B| and dip because both are in nT with the same noise
//! (`σ` per axis), and in the linear regime the pair (δ|B|, F δDip) is an
//! orthogonal rotation (by the dip angle) of (δBv, δBh): the two criteria
//! are the same least-squares problem, without a weight between nT and
//! degrees to choose. Solved by [`crate::lm`] on the normal equations,
//! accumulated in one pass per iteration (no `2n × 6` Jacobian is stored).
//!
//! # Observability at a fixed attitude (the paper's rotation test)
//! The tool is rotated through toolface T at fixed inclination I and
//! azimuth A; the true cross-axial field traces a circle of radius R, and
//! Bz is constant. Let another correction give `B'_xy = M B_xy + d`,
//! `B'_z = Bz + e`. Bv and Bh must stay constant over T and equal the
//! reference:
//! - the first harmonic in T forces `d = 0` (the centre is fixed);
//! - |B'| constant forces `MᵀM ∝ I`: `M = k·Rot(θ)`;
//! - with `C` symmetric, `θ = 0` (uniqueness of the polar decomposition):
//!   the ellipse shape fixes `C` up to the scale `k`;
//! - the remaining two unknowns, `k` and `e`, meet two constraints, the
//!   reference F and dip. Linearised,
//!   `δBv = −(sinI·P) κ + cosI·e`, `δ(|B|²)/2 = R² κ + Bz e`
//!   (`P = Bh cosI cosA − Bv sinI`, the cross-axial field's high-side
//!   part), with determinant `−(sinI·P·Bz + cosI·R²)`.
//!
//! So all six parameters are **locally observable except where
//! `sinI·P·Bz + cosI·R² = 0`**. Geometrically: `(κ, e)` move B within the
//! plane of the tool axis ẑ and B; the change is invisible to both Bv and
//! |B| when that plane contains the direction ⊥ to both g and B, magnetic
//! east Ê. So the singular set is **the tool axis lying in the plane of the
//! field and magnetic east**, `ẑ·(B̂ × Ê) = cosI cosD − sinI cosA sinD = 0`
//! — a whole curve of attitudes, e.g. at D = 60°: I = 45°, A ≈ ±54.7°;
//! I = 60°, A ≈ ±70.5°; I = 90°, A = ±90° (horizontal east–west, where
//! Bz = 0 and bz alone is undetermined); I = 30°, A = 0 (tool along the
//! field, R = 0). Near the curve the measured [`JointFit::conditioning`]
//! is ≈ `|cosI cosD − sinI cosA sinD|`, and the weak combination is bz
//! with the isotropic x–y scale.
//! [`fit_joint`] measures this with the smallest eigenvalue of `JᵀJ/n`
//! (parameters in nT, [`JointFit::conditioning`]); below
//! [`JointOptions::min_conditioning`] it holds the isotropic scale at the
//! ellipse's value and fits the other five ([`ScaleMode::Auto`], reported
//! as [`JointFit::scale_fixed`]), and refuses ([`FitError::Unobservable`](super::FitError::Unobservable))
//! only when even those are undetermined (horizontal east–west). The two
//! equations also have a second, discrete root `k* ≠ 1` (like the classic
//! two-root axial correction): Bv is a line and |B| an ellipse in `(k,
//! Bz − e)`, and they meet twice. On ordinary attitudes the second root is
//! tens of percent of scale away and the solver, started from the ellipse
//! fit (`k ≈ 1 ± a few %`), converges to the physical one. The two
//! coalesce on the singular curve, so near it (2° off at I = 60°: 2.5 % of
//! scale and 1400 nT of bz apart) both fit F and dip to the noise and the
//! linearised σ at one says nothing of the other. Below conditioning 0.05
//! the other root is computed in closed form, refitted and compared
//! (`Δχ²` of the data, plain and normalised by the noise's scaling with
//! `C`, plus the scale prior): where the data cannot tell them apart
//! (within 9) the free fit is refused ([`ScaleMode::Auto`] holds the scale;
//! from 3 × [`JointOptions::min_conditioning`] on it keeps the free fit
//! with its σ reaching the other root); where both measures prefer the
//! other by more than 9 it is returned instead. With the scale held, the
//! other root is the axial field's sign flipped, which only Bv's `ĝz`
//! share tells apart (not at all when horizontal): refused likewise.
//!
//! **Not observable, and therefore not fitted**: the antisymmetric part of
//! the x–y block — a rotation of the magnetometer's x–y axes about the tool
//! axis relative to the accelerometers (half of any x–y non-orthogonality).
//! With `θ` free, the same two constraints leave a one-parameter family of
//! `(k, θ, e)` that fit F and dip exactly, with different azimuths. A
//! single rotation test at one attitude cannot see it; it needs a
//! calibration, or stations at several attitudes.
//!
//! ```
//! use magfix_core::{azimuth_deg, forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
//! use magfix_fit::joint::{fit_joint, JointOptions};
//! let r = Reference::new(50_000.0, 60.0)?;
//! let s = Matrix3::new(1.03, 0.01, 0.0, 0.01, 1.02, 0.0, 0.0, 0.0, 1.0);
//! let interf = Interference::new(Vector3::new(400.0, -300.0, 1200.0), s);
//! let att = |k: usize| TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 5.0 * k as f64 };
//! let samples: Vec<_> = (0..72)
//!     .map(|k| { let mut x = forward(&att(k), &r, 1.0); x.b = interf.apply(&x.b); x })
//!     .collect();
//! let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
//! assert!((fit.hard_iron - interf.hard_iron).norm() < 1e-3);
//! let a = azimuth_deg(&samples[3].g, &fit.correct(&samples[3].b)).unwrap();
//! assert!((a - 30.0).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Negated comparisons (`!(x <= limit)`) are deliberate throughout: a NaN
// then fails the check instead of passing it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cache;
mod kernels;
mod model;
mod points;
mod problem;
mod report;
mod solve;
#[cfg(test)]
mod tests;

pub(crate) use cache::RefitCache;
pub use model::{DEFAULT_SCALE_SIGMA, JointFit, JointInit, JointOptions, PARAM_NAMES, ScaleMode};
#[cfg(test)]
pub(crate) use solve::complete_report;
pub(crate) use solve::complete_report_cached;
#[cfg(test)]
pub(crate) use solve::fit_joint_impl;
pub(crate) use solve::fit_joint_refit;
pub use solve::{fit_joint, fit_joint_from};
