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
//! as [`JointFit::scale_fixed`]), and refuses ([`FitError::Unobservable`])
//! only when even those are undetermined (horizontal east–west). The two
//! equations also have a second, discrete root `k* ≠ 1` far from identity
//! (like the classic two-root axial correction); starting from the ellipse
//! fit (`k ≈ 1 ± a few %`) the solver converges to the physical one.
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

use crate::FitError;
use crate::ellipse::{
    EllipseChecks, EllipseFit, RadialCorrection, RadialTarget, Shape, check_mask,
    finish_ellipse_samples, fit_ellipse_samples, fit_ellipse_samples_impl, is_used,
    wrapped_toolfaces,
};
use crate::lm::{LeastSquaresProblem, LmOptions, Termination, solve};
use magfix_core::{Interference, Matrix3, Reference, Sample, Vector3};
use nalgebra::{DMatrix, DVector, Matrix2, SMatrix};

/// Names of the six fitted parameters, in order.
///
/// ```
/// use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// use magfix_fit::joint::{fit_joint, JointOptions, PARAM_NAMES};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let interf = Interference::new(Vector3::new(300.0, 0.0, 900.0), Matrix3::identity());
/// let samples: Vec<_> = (0..36)
///     .map(|k| {
///         let mut x = forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
///         x.b = interf.apply(&x.b);
///         x
///     })
///     .collect();
/// let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
/// assert_eq!(PARAM_NAMES[2], "bz_nt");
/// // The correlation matrix and the weakest combination follow this order.
/// for (i, name) in PARAM_NAMES.iter().enumerate() {
///     assert!((fit.correlation[(i, i)] - 1.0).abs() < 1e-9, "{name}");
/// }
/// let w: f64 = fit.weakest_combination.iter().map(|x| x * x).sum();
/// assert!((w - 1.0).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const PARAM_NAMES: [&str; 6] = ["bx_nt", "by_nt", "bz_nt", "c_xx", "c_xy", "c_yy"];

/// Options of [`fit_joint`].
///
/// ```
/// use magfix_fit::joint::JointOptions;
/// let o = JointOptions::default();
/// assert_eq!(o.min_conditioning, 0.01);
/// // The solver stops once a step moves no parameter by more than 0.001 σ.
/// assert_eq!(o.lm.sigma_tol, 1e-3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOptions {
    /// Solver options. The default is [`LmOptions::default`] with
    /// [`LmOptions::sigma_tol`] = 1e-3: the residuals are sensor noise, and
    /// once a step moves every parameter by less than 0.001 of its standard
    /// error the remaining change is ~1000 times below the result's own
    /// uncertainty (for ΔBz with 10 000 samples: σ ≈ 0.3 nT, so < 0.0003 nT,
    /// < 1e-6° of azimuth); the tighter tolerances only add iterations.
    pub lm: LmOptions,
    /// Checks of the initialising ellipse fit.
    pub ellipse_checks: EllipseChecks,
    /// Smallest accepted [`JointFit::conditioning`]. Default 0.01: where a
    /// combination is structurally undetermined (horizontal east–west
    /// tool) only noise and the fit's own error give it sensitivity, of
    /// order `σ_noise / F` ≈ 4e-4 to a few 1e-3; 0.01 is well above that,
    /// and still admits geometries a degree or so from the singular one.
    pub min_conditioning: f64,
    /// Whether the isotropic x–y scale is fitted. Default
    /// [`ScaleMode::Auto`].
    pub scale_mode: ScaleMode,
}

impl Default for JointOptions {
    fn default() -> Self {
        Self {
            lm: LmOptions {
                sigma_tol: 1e-3,
                ..LmOptions::default()
            },
            ellipse_checks: EllipseChecks::default(),
            min_conditioning: 0.01,
            scale_mode: ScaleMode::Auto,
        }
    }
}

/// How the isotropic part of the x–y soft-iron block is treated.
///
/// ```
/// use magfix_fit::joint::{JointOptions, ScaleMode};
/// assert_eq!(JointOptions::default().scale_mode, ScaleMode::Auto);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ScaleMode {
    /// Fitted (six parameters); unobservable geometries are refused.
    Free,
    /// Held at the start's value (from the ellipse: the area-preserving
    /// `√(a b)` circle, i.e. the paper's scale); five parameters. Carries the
    /// paper's scale error but stays determined on the singular curve.
    Fixed,
    /// Free, falling back to fixed where the free fit is unobservable
    /// (tool axis within ~1° of the plane of the field and magnetic east);
    /// [`JointFit::scale_fixed`] says which was used.
    Auto,
}

/// Starting point of the joint fit: `corrected = C m − b`.
///
/// ```
/// use magfix_fit::joint::JointInit;
/// let i = JointInit::identity();
/// assert_eq!(i.hard_iron.norm(), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointInit {
    /// Initial `C` (inverse x–y soft-iron block, symmetrised).
    pub correction_xy: Matrix2<f64>,
    /// Initial `b`, nT.
    pub hard_iron: Vector3<f64>,
}

impl JointInit {
    /// No correction.
    ///
    /// ```
    /// # use magfix_fit::joint::JointInit;
    /// assert_eq!(JointInit::identity().correction_xy, nalgebra::Matrix2::identity());
    /// ```
    pub fn identity() -> Self {
        Self {
            correction_xy: Matrix2::identity(),
            hard_iron: Vector3::zeros(),
        }
    }

    /// From the paper's radial correction: `C = W`, `b_xy = W c`, `bz = 0`.
    ///
    /// ```
    /// # use magfix_fit::{ellipse::RadialCorrection, joint::JointInit};
    /// let r = RadialCorrection { centre: [10.0, 0.0], ..RadialCorrection::identity() };
    /// assert_eq!(JointInit::from_radial(&r).hard_iron.x, 10.0);
    /// ```
    pub fn from_radial(r: &RadialCorrection) -> Self {
        let (w, b) = r.hard_iron_form();
        Self {
            correction_xy: w,
            hard_iron: Vector3::new(b[0], b[1], 0.0),
        }
    }
}

/// Result of [`fit_joint`].
///
/// ```
/// use magfix_core::{forward, Interference, Matrix3, Reference, TrueAttitude, Vector3};
/// use magfix_fit::joint::{fit_joint, JointOptions};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
/// let interf = Interference::new(Vector3::new(-200.0, 150.0, 700.0), s);
/// let samples: Vec<_> = (0..36)
///     .map(|k| {
///         let mut x = forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
///         x.b = interf.apply(&x.b);
///         x
///     })
///     .collect();
/// let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
/// assert_eq!(fit.n, 36);
/// assert!(fit.termination.is_converged() && fit.ellipse.is_some());
/// // Noise-free: the soft-iron block and the field are recovered.
/// assert!((fit.soft_xy[(0, 0)] - 1.02).abs() < 1e-6 && (fit.soft_xy[(0, 1)] - 0.01).abs() < 1e-6);
/// assert!(fit.v_after < 1e-6 * fit.v_before && fit.rms_b_total_nt < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct JointFit {
    /// Hard iron `b`, nT.
    pub hard_iron: Vector3<f64>,
    /// Soft-iron x–y block `S_xy` (= `C⁻¹`).
    pub soft_xy: Matrix2<f64>,
    /// Its inverse `C`, applied to the measured (Bx, By).
    pub correction_xy: Matrix2<f64>,
    /// 1σ of `b`, nT.
    pub sigma_hard_iron_nt: Vector3<f64>,
    /// 1σ of `(Cxx, Cxy, Cyy)` (dimensionless; ≈ σ of `S_xy`'s entries near
    /// identity).
    pub sigma_correction_xy: [f64; 3],
    /// Correlation matrix of the six parameters ([`PARAM_NAMES`] order).
    pub correlation: SMatrix<f64, 6, 6>,
    /// `√λ_min(JᵀJ / n)` with all parameters in nT (`b`, and `C − I`
    /// times F): RMS nT of residual change per nT of the least determined
    /// parameter combination (dimensionless; ~0.1–1 for regular
    /// geometries). `σ_weakest ≈ σ_noise / (conditioning · √n)`.
    pub conditioning: f64,
    /// `λ_min / λ_max` of the same matrix.
    pub rcond: f64,
    /// `true` when the isotropic x–y scale was held fixed
    /// ([`ScaleMode::Fixed`], or [`ScaleMode::Auto`] on the singular curve):
    /// the result then has the paper's scale error.
    pub scale_fixed: bool,
    /// Unit eigenvector of that matrix for `λ_min` ([`PARAM_NAMES`]
    /// order): the least determined parameter combination.
    pub weakest_combination: [f64; 6],
    /// RMS of `Bv − F sin D` after correction, nT.
    pub rms_bv_nt: f64,
    /// RMS of `Bh − F cos D` after correction, nT.
    pub rms_bh_nt: f64,
    /// RMS of `|B| − F` after correction, nT.
    pub rms_b_total_nt: f64,
    /// RMS of `dip − D` after correction, degrees.
    pub rms_dip_deg: f64,
    /// `mean[(Bv − Bv,ref)² + (Bh − Bh,ref)²]` of the raw readings, nT².
    pub v_before: f64,
    /// The same after correction, nT².
    pub v_after: f64,
    /// Samples used.
    pub n: usize,
    /// Solver iterations.
    pub iterations: usize,
    /// Why the solver stopped.
    pub termination: Termination,
    /// The ellipse fit the solver started from (`None` with a custom
    /// start, [`fit_joint_from`]).
    pub ellipse: Option<EllipseFit>,
}

impl JointFit {
    /// Corrects a measured B: `diag(C, 1) B − b`.
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
    /// # use magfix_fit::joint::{fit_joint, JointOptions};
    /// # let r = Reference::new(50_000.0, 60.0)?;
    /// # let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
    /// # let interf = Interference::new(Vector3::new(-200.0, 150.0, 700.0), s);
    /// # let truth = |k: usize| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
    /// # let samples: Vec<Sample> = (0..36).map(|k| { let mut x = truth(k); x.b = interf.apply(&x.b); x }).collect();
    /// # let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
    /// // Noise-free data: the corrected vector is the true field (1e-3 nT:
    /// // solver tolerance on ~50 000 nT).
    /// assert!((fit.correct(&samples[5].b) - truth(5).b).norm() < 1e-3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn correct(&self, b: &Vector3<f64>) -> Vector3<f64> {
        let c = &self.correction_xy;
        Vector3::new(
            c[(0, 0)] * b.x + c[(0, 1)] * b.y - self.hard_iron.x,
            c[(1, 0)] * b.x + c[(1, 1)] * b.y - self.hard_iron.y,
            b.z - self.hard_iron.z,
        )
    }

    /// The sample with B corrected; G unchanged.
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
    /// # use magfix_fit::joint::{fit_joint, JointOptions};
    /// # let r = Reference::new(50_000.0, 60.0)?;
    /// # let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
    /// # let interf = Interference::new(Vector3::new(-200.0, 150.0, 700.0), s);
    /// # let truth = |k: usize| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
    /// # let samples: Vec<Sample> = (0..36).map(|k| { let mut x = truth(k); x.b = interf.apply(&x.b); x }).collect();
    /// # let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
    /// let c = fit.correct_sample(&samples[7]);
    /// assert_eq!(c.g, samples[7].g);
    /// assert!((c.b - truth(7).b).norm() < 1e-3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn correct_sample(&self, s: &Sample) -> Sample {
        Sample::new(s.g, self.correct(&s.b))
    }

    /// The fitted interference in magfix-core's form (`S` with the x–y
    /// block, identity elsewhere).
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
    /// # use magfix_fit::joint::{fit_joint, JointOptions};
    /// # let r = Reference::new(50_000.0, 60.0)?;
    /// # let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
    /// # let interf = Interference::new(Vector3::new(-200.0, 150.0, 700.0), s);
    /// # let truth = |k: usize| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
    /// # let samples: Vec<Sample> = (0..36).map(|k| { let mut x = truth(k); x.b = interf.apply(&x.b); x }).collect();
    /// # let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
    /// let i = fit.interference();
    /// assert_eq!(i.soft_iron[(2, 2)], 1.0);
    /// // Applying the fitted interference to the truth gives the readings back.
    /// assert!((i.apply(&truth(3).b) - samples[3].b).norm() < 1e-3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn interference(&self) -> Interference {
        let s = &self.soft_xy;
        let m = Matrix3::new(
            s[(0, 0)],
            s[(0, 1)],
            0.0,
            s[(1, 0)],
            s[(1, 1)],
            0.0,
            0.0,
            0.0,
            1.0,
        );
        Interference::new(self.hard_iron, m)
    }
}

/// Samples per block of the normal-equations kernel. A block's column
/// buffers (2 × 7 × 64 f64, 7 KiB) stay in L1 between the two phases.
const BLOCK: usize = 64;
/// Independent partial sums per accumulated product (two SSE2 registers).
/// Fixed, so the summation order, and with it every bit of the result,
/// does not depend on the target.
const LANES: usize = 4;
/// Columns of a block buffer: up to six gradient columns and the residual.
const MAXC: usize = 7;

/// Per-block columns of one residual kind (Bv or Bh): the solver's
/// gradient columns, then the residual; structure of arrays.
type Cols = [[f64; BLOCK]; MAXC];
/// Lane-split partial sums of the upper triangle of a [`Cols`] Gram matrix.
type Gram = [[[f64; LANES]; MAXC]; MAXC];

/// One used sample: unit gravity `ĝ = G / |G|` and the measured B.
#[derive(Clone, Copy)]
struct Point {
    g: Vector3<f64>,
    m: Vector3<f64>,
}

/// [`BLOCK`] consecutive used samples, structure of arrays (`g[axis][i]`,
/// `m[axis][i]`). The last chunk is padded with zeros.
#[derive(Clone, Copy)]
struct Chunk {
    g: [[f64; BLOCK]; 3],
    m: [[f64; BLOCK]; 3],
}

/// The used samples, prepared once per fit, in index order.
struct Points {
    chunks: Vec<Chunk>,
    n: usize,
}

impl Points {
    fn len(&self) -> usize {
        self.n
    }

    fn iter(&self) -> impl Iterator<Item = Point> + '_ {
        self.chunks
            .iter()
            .flat_map(|c| {
                (0..BLOCK).map(move |i| Point {
                    g: Vector3::new(c.g[0][i], c.g[1][i], c.g[2][i]),
                    m: Vector3::new(c.m[0][i], c.m[1][i], c.m[2][i]),
                })
            })
            .take(self.n)
    }

    /// Used samples in chunk `ci` (the rest of it is padding).
    fn valid_in(&self, ci: usize) -> usize {
        self.n.saturating_sub(ci * BLOCK).min(BLOCK)
    }
}

/// Checks the mask and the selected samples (finite, non-zero gravity) and
/// prepares them, in index order.
fn prepare(samples: &[Sample], mask: Option<&[bool]>) -> Result<Points, FitError> {
    let mut pts = Points {
        chunks: Vec::new(),
        n: 0,
    };
    prepare_into(samples, mask, None, &mut pts)?;
    Ok(pts)
}

/// `ĝ = G / |G|` of a sample, or the error [`prepare`] reports for it.
#[inline]
fn unit_gravity(s: &Sample, i: usize) -> Result<Vector3<f64>, FitError> {
    if !s.is_finite() {
        return Err(FitError::NonFinite {
            what: format!("sample {i}"),
        });
    }
    let gn = s.g.norm();
    if gn == 0.0 {
        return Err(FitError::Core(magfix_core::CoreError::ZeroGravity));
    }
    Ok(s.g / gn)
}

/// [`prepare`] into `pts` (its allocation reused). `ghat`, when given, is
/// [`unit_gravity`] of every sample, NaN where that is an error (then
/// recomputed here for the error): the same points without the per-sample
/// square root and division. On error `pts` holds a partial set.
fn prepare_into(
    samples: &[Sample],
    mask: Option<&[bool]>,
    ghat: Option<&[Vector3<f64>]>,
    pts: &mut Points,
) -> Result<(), FitError> {
    check_mask(mask, samples.len())?;
    let used = mask.map_or(samples.len(), |m| m.iter().filter(|&&b| b).count());
    let zero = Chunk {
        g: [[0.0; BLOCK]; 3],
        m: [[0.0; BLOCK]; 3],
    };
    pts.chunks.clear();
    pts.chunks.reserve(used.div_ceil(BLOCK));
    pts.n = 0;
    let mut n = 0;
    for (i, s) in samples.iter().enumerate() {
        if !is_used(mask, i) {
            continue;
        }
        let g = match ghat.and_then(|h| h.get(i)) {
            Some(g) if !g.x.is_nan() => *g,
            _ => unit_gravity(s, i)?,
        };
        let j = n % BLOCK;
        if j == 0 {
            pts.chunks.push(zero);
        }
        if let Some(c) = pts.chunks.last_mut() {
            for a in 0..3 {
                c.g[a][j] = g[a];
                c.m[a][j] = s.b[a];
            }
        }
        n += 1;
    }
    pts.n = n;
    Ok(())
}

/// Per-sample values shared by the refits of one robust loop (the same
/// samples on different masks), computed once, and the points of the last
/// refit ([`fit_joint_refit`], [`complete_report_cached`]).
pub(crate) struct RefitCache {
    /// [`unit_gravity`] per sample, NaN where it is an error.
    ghat: Vec<Vector3<f64>>,
    /// [`wrapped_toolfaces`] of the samples.
    toolfaces: Vec<f64>,
    /// The points of the last successful [`prepare_into`] ...
    pts: Points,
    /// ... and its mask (empty when there is none).
    mask: Vec<bool>,
    /// The shape that completes the last fit's light ellipse (`None` when
    /// it was fitted in full).
    shape: Option<Shape>,
}

impl RefitCache {
    /// `g_norm[i]` must be `samples[i].g.norm()` (the caller needs it too).
    pub(crate) fn new(samples: &[Sample], g_norm: &[f64]) -> Self {
        let ghat = samples
            .iter()
            .zip(g_norm)
            .map(|(s, &gn)| {
                // The same value as `unit_gravity` where that succeeds.
                if s.is_finite() && gn != 0.0 {
                    s.g / gn
                } else {
                    Vector3::repeat(f64::NAN)
                }
            })
            .collect();
        Self {
            ghat,
            toolfaces: wrapped_toolfaces(samples),
            pts: Points {
                chunks: Vec::new(),
                n: 0,
            },
            mask: Vec::new(),
            shape: None,
        }
    }
}

/// `∂B/∂p · u` for the six full parameters: `∂B/∂p` is −e_x, −e_y, −e_z,
/// (mx,0,0)/F, (my,mx,0)/F, (0,my,0)/F (`k = 1/F`).
#[inline(always)]
fn grad(u: &[f64; 3], m: &[f64; 3], k: f64) -> [f64; 6] {
    [
        -u[0],
        -u[1],
        -u[2],
        u[0] * m[0] * k,
        (u[0] * m[1] + u[1] * m[0]) * k,
        u[1] * m[1] * k,
    ]
}

/// A gradient row in full parameters mapped to the solver's `NP` (6 free,
/// 5 with the isotropic scale fixed: `exx = iso + a`, `eyy = iso − a`).
#[inline(always)]
fn reduce_to<const NP: usize>(j: &[f64; 6]) -> [f64; 6] {
    if NP == 6 {
        *j
    } else {
        [j[0], j[1], j[2], j[3] - j[5], j[4], 0.0]
    }
}

/// Residuals (Bv − `bv_ref`, Bh − `bh_ref`) of one sample at the full
/// parameters `p` and their gradients (full parameters): the one formula
/// both [`Problem::row`] and the block kernel use.
#[inline(always)]
fn sample_row(
    g: &[f64; 3],
    m: &[f64; 3],
    p: &[f64; 6],
    k: f64,
    bv_ref: f64,
    bh_ref: f64,
) -> ([f64; 2], [[f64; 6]; 2]) {
    let (cxx, cxy, cyy) = (1.0 + p[3] * k, p[4] * k, 1.0 + p[5] * k);
    let b = [
        cxx * m[0] + cxy * m[1] - p[0],
        cxy * m[0] + cyy * m[1] - p[1],
        m[2] - p[2],
    ];
    let bv = g[0] * b[0] + g[1] * b[1] + g[2] * b[2];
    let h = [b[0] - g[0] * bv, b[1] - g[1] * bv, b[2] - g[2] * bv];
    let bh = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
    // Branch-free (a select), so the block loop vectorises.
    let inv = if bh > 0.0 { 1.0 / bh } else { 0.0 };
    let hu = [h[0] * inv, h[1] * inv, h[2] * inv];
    ([bv - bv_ref, bh - bh_ref], [grad(g, m, k), grad(&hu, m, k)])
}

/// Phase 1 of a block: per sample, the solver's `NP` gradient columns and
/// the residual, Bv into `v`, Bh into `h`. Padding samples of the last
/// chunk are zeroed afterwards by [`zero_tail`].
#[inline(always)]
fn fill_block<const NP: usize>(
    c: &Chunk,
    p: &[f64; 6],
    k: f64,
    refs: (f64, f64),
    v: &mut Cols,
    h: &mut Cols,
) {
    for i in 0..BLOCK {
        let g = [c.g[0][i], c.g[1][i], c.g[2][i]];
        let m = [c.m[0][i], c.m[1][i], c.m[2][i]];
        let (res, jac) = sample_row(&g, &m, p, k, refs.0, refs.1);
        let (jv, jh) = (reduce_to::<NP>(&jac[0]), reduce_to::<NP>(&jac[1]));
        for q in 0..NP {
            v[q][i] = jv[q];
            h[q][i] = jh[q];
        }
        v[NP][i] = res[0];
        h[NP][i] = res[1];
    }
}

/// Zeroes entries `valid..` of the first `nc` columns (padding samples
/// then contribute exactly nothing).
fn zero_tail(cols: &mut Cols, nc: usize, valid: usize) {
    for col in cols.iter_mut().take(nc) {
        if let Some(t) = col.get_mut(valid..) {
            t.fill(0.0);
        }
    }
}

/// `acc[r][j] += Σ_c x[c·LANES + j] · ys[r][c·LANES + j]`: `R` dot products
/// sharing `x`, in lane-split partial sums held in registers.
// Index loops: parallel arrays (structure of arrays) indexed together,
// with constant trip counts, which the compiler unrolls and vectorises.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn dot_row<const R: usize>(x: &[f64; BLOCK], ys: &[[f64; BLOCK]], acc: &mut [[f64; LANES]]) {
    let (Some(ys), Some(acc)) = (ys.first_chunk::<R>(), acc.first_chunk_mut::<R>()) else {
        return;
    };
    let mut a = *acc;
    for c in 0..BLOCK / LANES {
        for r in 0..R {
            for j in 0..LANES {
                let i = c * LANES + j;
                a[r][j] += x[i] * ys[r][i];
            }
        }
    }
    *acc = a;
}

/// `acc[row] += Σ x · cols[q]` for `q < nc`.
fn dot_cols(x: &[f64; BLOCK], cols: &[[f64; BLOCK]], nc: usize, acc: &mut [[f64; LANES]]) {
    match nc {
        7 => dot_row::<7>(x, cols, acc),
        6 => dot_row::<6>(x, cols, acc),
        5 => dot_row::<5>(x, cols, acc),
        4 => dot_row::<4>(x, cols, acc),
        3 => dot_row::<3>(x, cols, acc),
        2 => dot_row::<2>(x, cols, acc),
        1 => dot_row::<1>(x, cols, acc),
        // `nc` is at most `MAXC` = 7 by construction (NP + 1).
        _ => {}
    }
}

/// Phase 2 of a block: the upper triangle of the Gram matrix of the first
/// `nc` columns, added to `acc` (`acc[k][l]`, `l ≥ k`).
fn gram_upper(cols: &Cols, nc: usize, acc: &mut Gram) {
    for k in 0..nc.min(MAXC) {
        dot_cols(&cols[k], &cols[k..], nc - k, &mut acc[k][k..]);
    }
}

/// The sum of a lane-split partial sum.
#[inline(always)]
fn lanes(a: &[f64; LANES]) -> f64 {
    let (lo, hi) = a.split_at(LANES / 2);
    lo.iter().sum::<f64>() + hi.iter().sum::<f64>()
}

/// `mean[(Bv − Bv,ref)² + (Bh − Bh,ref)²]` of the raw readings (all
/// parameters zero), nT²: [`JointFit::v_before`].
fn v_before(pts: &Points, reference: &Reference) -> Result<f64, FitError> {
    let (k, refs) = (
        1.0 / reference.total_nt(),
        (reference.bv_nt(), reference.bh_nt()),
    );
    let (mut v, mut h) = ([[0.0; BLOCK]; MAXC], [[0.0; BLOCK]; MAXC]);
    let (mut sv, mut sh) = ([[0.0; LANES]; 1], [[0.0; LANES]; 1]);
    for (ci, c) in pts.chunks.iter().enumerate() {
        fill_block::<6>(c, &[0.0; 6], k, refs, &mut v, &mut h);
        let valid = pts.valid_in(ci);
        if valid < BLOCK {
            zero_tail(&mut v, MAXC, valid);
            zero_tail(&mut h, MAXC, valid);
        }
        dot_row::<1>(&v[6], &v[6..], &mut sv);
        dot_row::<1>(&h[6], &h[6..], &mut sh);
    }
    let ss = lanes(&sv[0]) + lanes(&sh[0]);
    if !ss.is_finite() {
        return Err(FitError::NonFinite {
            what: "joint-fit residuals".into(),
        });
    }
    Ok(ss / pts.len() as f64)
}

/// The least-squares problem. Parameters (free scale):
/// `(bx, by, bz, exx, exy, eyy)` with `C = I + E / F`, so every column of J
/// is O(1) in nT. With the isotropic scale fixed at `iso`:
/// `(bx, by, bz, a, exy)` with `exx = iso + a`, `eyy = iso − a`.
///
/// `Bv = ĝ · B` is affine in the parameters with gradient `col(ĝ)`
/// independent of them, so the Bv part of `JᵀJ`, `Σ col(ĝ) col(ĝ)ᵀ`, is
/// accumulated once here (`jtj_v`); each pass adds it and accumulates only
/// the Bv residuals' `Jᵀr` and `Σ r²` (from the residuals themselves, not
/// from an expanded quadratic form, which would cancel) and the Bh part.
#[derive(Clone, Copy)]
struct Problem<'a> {
    pts: &'a Points,
    n: usize,
    bv_ref: f64,
    bh_ref: f64,
    scale: f64,
    fixed_iso: Option<f64>,
    /// `Σ col(ĝ) col(ĝ)ᵀ` in the solver's parameters (`n_params()` square
    /// block used).
    jtj_v: [[f64; 6]; 6],
}

impl<'a> Problem<'a> {
    fn new(pts: &'a Points, reference: &Reference, fixed_iso: Option<f64>) -> Self {
        let mut p = Problem {
            pts,
            n: pts.len(),
            bv_ref: reference.bv_nt(),
            bh_ref: reference.bh_nt(),
            scale: reference.total_nt(),
            fixed_iso,
            jtj_v: [[0.0; 6]; 6],
        };
        p.jtj_v = match fixed_iso {
            None => p.gravity_gram::<6>(),
            Some(_) => p.gravity_gram::<5>(),
        };
        p
    }

    /// `Σ col(ĝ) col(ĝ)ᵀ` in the solver's `NP` parameters.
    fn gravity_gram<const NP: usize>(&self) -> [[f64; 6]; 6] {
        let k = 1.0 / self.scale;
        let mut v = [[0.0; BLOCK]; MAXC];
        let mut acc: Gram = [[[0.0; LANES]; MAXC]; MAXC];
        // Padding samples have ĝ = 0 and m = 0: their columns are zero.
        for c in &self.pts.chunks {
            for i in 0..BLOCK {
                let g = [c.g[0][i], c.g[1][i], c.g[2][i]];
                let m = [c.m[0][i], c.m[1][i], c.m[2][i]];
                let j = reduce_to::<NP>(&grad(&g, &m, k));
                for (vq, jq) in v.iter_mut().zip(j).take(NP) {
                    vq[i] = jq;
                }
            }
            gram_upper(&v, NP, &mut acc);
        }
        let mut out = [[0.0; 6]; 6];
        for a in 0..NP {
            for b in a..NP {
                out[a][b] = lanes(&acc[a][b]);
                out[b][a] = out[a][b];
            }
        }
        out
    }

    /// The six full parameters from the solver's.
    fn expand(&self, p: &DVector<f64>) -> [f64; 6] {
        match self.fixed_iso {
            None => {
                let mut a = [0.0; 6];
                a.iter_mut().zip(p.iter()).for_each(|(x, v)| *x = *v);
                a
            }
            Some(iso) => [p[0], p[1], p[2], iso + p[3], p[4], iso - p[3]],
        }
    }

    /// A gradient row in full parameters mapped to the solver's.
    #[inline]
    fn reduce(&self, j: &[f64; 6]) -> [f64; 6] {
        match self.fixed_iso {
            None => reduce_to::<6>(j),
            Some(_) => reduce_to::<5>(j),
        }
    }

    /// Residuals (Bv, Bh) and their gradients (full parameters).
    #[inline]
    fn row(&self, s: &Point, p: &[f64; 6]) -> ([f64; 2], [[f64; 6]; 2]) {
        sample_row(
            &s.g.into(),
            &s.m.into(),
            p,
            1.0 / self.scale,
            self.bv_ref,
            self.bh_ref,
        )
    }

    /// [`LeastSquaresProblem::normal_equations`] with the solver's
    /// parameter count `NP` (6 free, 5 with the scale fixed) known at
    /// compile time: per block of samples, the gradient columns and
    /// residuals (phase 1, vectorised), then their products (phase 2).
    #[inline]
    fn accumulate<const NP: usize>(
        &self,
        p: &[f64; 6],
        jtj: &mut DMatrix<f64>,
        jtr: &mut DVector<f64>,
    ) -> Result<f64, FitError> {
        let (k, refs, nc) = (1.0 / self.scale, (self.bv_ref, self.bh_ref), NP + 1);
        let (mut v, mut h) = ([[0.0; BLOCK]; MAXC], [[0.0; BLOCK]; MAXC]);
        let mut acc_h: Gram = [[[0.0; LANES]; MAXC]; MAXC];
        let mut acc_v = [[0.0; LANES]; MAXC];
        for (ci, c) in self.pts.chunks.iter().enumerate() {
            fill_block::<NP>(c, p, k, refs, &mut v, &mut h);
            let valid = self.pts.valid_in(ci);
            if valid < BLOCK {
                zero_tail(&mut v, nc, valid);
                zero_tail(&mut h, nc, valid);
            }
            gram_upper(&h, nc, &mut acc_h);
            // Bv: only Jᵀr and Σ r² (the Gram block is `jtj_v`).
            dot_cols(&v[NP], &v, nc, &mut acc_v);
        }
        let ss = lanes(&acc_h[NP][NP]) + lanes(&acc_v[NP]);
        let mut all_finite = ss.is_finite();
        for a in 0..NP {
            jtr[a] = lanes(&acc_h[a][NP]) + lanes(&acc_v[a]);
            all_finite &= jtr[a].is_finite();
            for b in a..NP {
                let s = lanes(&acc_h[a][b]) + self.jtj_v[a][b];
                jtj[(a, b)] = s;
                jtj[(b, a)] = s;
            }
        }
        if !all_finite {
            return Err(FitError::NonFinite {
                what: "joint-fit residuals".into(),
            });
        }
        Ok(ss)
    }
}

impl LeastSquaresProblem for Problem<'_> {
    fn n_params(&self) -> usize {
        if self.fixed_iso.is_some() { 5 } else { 6 }
    }
    fn n_residuals(&self) -> usize {
        2 * self.n
    }
    fn eval(
        &self,
        p: &DVector<f64>,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<(), FitError> {
        let np = self.n_params();
        let p = self.expand(p);
        for (i, s) in self.pts.iter().enumerate() {
            let (res, jac) = self.row(&s, &p);
            for t in 0..2 {
                r[2 * i + t] = res[t];
                let jr = self.reduce(&jac[t]);
                for k in 0..np {
                    j[(2 * i + t, k)] = jr[k];
                }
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
        let p = self.expand(p);
        match self.fixed_iso {
            None => self.accumulate::<6>(&p, jtj, jtr),
            Some(_) => self.accumulate::<5>(&p, jtj, jtr),
        }
    }
}

/// Joint fit started from the ellipse fit of the same samples (the default
/// method for rotation-test data). `mask` selects samples (all when `None`).
///
/// Errors: those of [`fit_ellipse_samples`] (the start needs an acceptable
/// ellipse) and of [`fit_joint_from`].
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::{joint::{fit_joint, JointOptions}, FitError};
/// let r = Reference::new(50_000.0, 60.0)?;
/// // Horizontal, pointing east: Bz carries no field, bz is undetermined
/// // whatever the scale — refused.
/// let samples: Vec<_> = (0..72)
///     .map(|k| forward(&TrueAttitude { inc_deg: 90.0, azi_deg: 90.0, gtf_deg: 5.0 * k as f64 }, &r, 1.0))
///     .collect();
/// let e = fit_joint(&samples, None, &r, &JointOptions::default());
/// assert!(matches!(e, Err(FitError::Unobservable { .. })), "{e:?}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_joint(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    fit_joint_impl(samples, mask, reference, opts, true, None)
}

/// [`fit_joint`]; without `full_report` the passes for
/// [`JointFit::v_before`] and the four RMS fields are skipped and those
/// fields are NaN (for refits whose result is discarded; see
/// [`complete_report`]). With `warm`, the solver starts from that fit's
/// hard iron and x–y block (a refit on a slightly different mask, as the
/// robust loop makes) instead of the ellipse's; the held isotropic scale
/// ([`ScaleMode::Fixed`], or [`ScaleMode::Auto`] on the singular curve) is
/// still this mask's ellipse's. The minimum is the same; only the path to
/// it is shorter.
pub(crate) fn fit_joint_impl(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    opts: &JointOptions,
    full_report: bool,
    warm: Option<&JointFit>,
) -> Result<JointFit, FitError> {
    let ellipse = fit_ellipse_samples(samples, mask, &opts.ellipse_checks)?;
    let (start, iso0) = start_of(&ellipse, reference, warm)?;
    let mut fit = fit_joint_from_impl(samples, mask, reference, &start, iso0, opts, full_report)?;
    fit.ellipse = Some(ellipse);
    Ok(fit)
}

/// [`fit_joint_impl`] without `full_report`, on samples whose per-sample
/// values `cache` holds ([`RefitCache::new`] of the same `samples`): the
/// same fit, bit for bit, except that the ellipse may be light (its RMS
/// residual and centre σ NaN, [`fit_ellipse_samples_impl`]). The cache then
/// holds this fit's points and ellipse shape for [`complete_report_cached`],
/// which completes both.
pub(crate) fn fit_joint_refit(
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
    opts: &JointOptions,
    warm: Option<&JointFit>,
    cache: &mut RefitCache,
) -> Result<JointFit, FitError> {
    let (ellipse, shape) = fit_ellipse_samples_impl(
        samples,
        Some(mask),
        &opts.ellipse_checks,
        Some(&cache.toolfaces),
        true,
    )?;
    let (start, iso0) = start_of(&ellipse, reference, warm)?;
    cache.shape = shape;
    cache.mask.clear();
    prepare_into(samples, Some(mask), Some(&cache.ghat), &mut cache.pts)?;
    cache.mask.extend_from_slice(mask);
    let mut fit = fit_joint_points(&cache.pts, reference, &start, iso0, opts, false)?;
    fit.ellipse = Some(ellipse);
    Ok(fit)
}

/// The solver's start (the ellipse's, or `warm`'s solution) and the
/// isotropic scale held when the scale is fixed (always the ellipse's).
fn start_of(
    ellipse: &EllipseFit,
    reference: &Reference,
    warm: Option<&JointFit>,
) -> Result<(JointInit, f64), FitError> {
    let radial = RadialCorrection::from_ellipse(ellipse, RadialTarget::GeometricMean)?;
    let from_ellipse = JointInit::from_radial(&radial);
    let start = warm.map_or(from_ellipse, |w| JointInit {
        correction_xy: w.correction_xy,
        hard_iron: w.hard_iron,
    });
    Ok((start, iso_of(&from_ellipse, reference)))
}

/// The isotropic part of a start's `C − I`, in nT at the field scale (the
/// value [`ScaleMode::Fixed`] holds).
fn iso_of(init: &JointInit, reference: &Reference) -> f64 {
    let c0 = &init.correction_xy;
    0.5 * (c0[(0, 0)] + c0[(1, 1)] - 2.0) * reference.total_nt()
}

/// Fills [`JointFit::v_before`] and the RMS fields of a fit made by
/// [`fit_joint_impl`] without `full_report` on the same `samples` and
/// `mask` (bit-identical to the values [`fit_joint`] reports).
pub(crate) fn complete_report(
    fit: &mut JointFit,
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
) -> Result<(), FitError> {
    let pts = prepare(samples, mask)?;
    fit.v_before = v_before(&pts, reference)?;
    fill_rms(fit, &pts, reference);
    Ok(())
}

/// [`complete_report`] of the last [`fit_joint_refit`] made with `cache`,
/// which must be `fit` on `mask`: its points are reused and its light
/// ellipse completed. (When `mask` is not that fit's, only
/// [`complete_report`] is done.)
pub(crate) fn complete_report_cached(
    fit: &mut JointFit,
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
    cache: &RefitCache,
) -> Result<(), FitError> {
    if cache.mask.as_slice() != mask {
        return complete_report(fit, samples, Some(mask), reference);
    }
    if let (Some(e), Some(shape)) = (fit.ellipse.as_mut(), cache.shape.as_ref()) {
        finish_ellipse_samples(e, shape, samples, Some(mask));
    }
    fit.v_before = v_before(&cache.pts, reference)?;
    fill_rms(fit, &cache.pts, reference);
    Ok(())
}

/// The RMS residuals after correction ([`JointFit::rms_bv_nt`] and the
/// three following fields).
fn fill_rms(fit: &mut JointFit, pts: &Points, reference: &Reference) {
    let (bv_ref, bh_ref) = (reference.bv_nt(), reference.bh_nt());
    let (mut sv, mut sh, mut sb, mut sdip) = (0.0, 0.0, 0.0, 0.0);
    for s in pts.iter() {
        let b = fit.correct(&s.m);
        let g = s.g;
        let bv = g.dot(&b);
        let bt = b.norm();
        let bh = (bt * bt - bv * bv).max(0.0).sqrt();
        let dip = if bt > 0.0 {
            (bv / bt).clamp(-1.0, 1.0).asin().to_degrees()
        } else {
            f64::NAN
        };
        sv += (bv - bv_ref).powi(2);
        sh += (bh - bh_ref).powi(2);
        sb += (bt - reference.total_nt()).powi(2);
        sdip += (dip - reference.dip_deg()).powi(2);
    }
    let nf = pts.len() as f64;
    fit.rms_bv_nt = (sv / nf).sqrt();
    fit.rms_bh_nt = (sh / nf).sqrt();
    fit.rms_b_total_nt = (sb / nf).sqrt();
    fit.rms_dip_deg = (sdip / nf).sqrt();
}

/// Joint fit from a given start (any data, e.g. stations at several
/// attitudes, where no ellipse exists). With [`ScaleMode::Fixed`] (or
/// [`ScaleMode::Auto`] falling back to it) the isotropic part of `C` stays
/// at the start's value.
///
/// Errors: [`FitError::Dimension`] (mask), [`FitError::NonFinite`] /
/// [`FitError::Core`] (a selected sample not finite or with zero gravity),
/// [`FitError::TooFew`] (fewer than 6 samples), [`FitError::Unobservable`]
/// (the parameters are not all determined, see the module docs),
/// [`FitError::Solver`] (the fitted soft-iron block is singular).
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::joint::{fit_joint_from, JointInit, JointOptions};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let samples: Vec<_> = (0..36)
///     .map(|k| {
///         let mut s = forward(&TrueAttitude { inc_deg: 30.0, azi_deg: 200.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
///         s.b.z += 700.0;
///         s
///     })
///     .collect();
/// let fit = fit_joint_from(&samples, None, &r, &JointInit::identity(), &JointOptions::default())?;
/// assert!((fit.hard_iron - Vector3::new(0.0, 0.0, 700.0)).norm() < 1e-3);
/// assert!(!fit.scale_fixed);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_joint_from(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    init: &JointInit,
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    fit_joint_from_impl(
        samples,
        mask,
        reference,
        init,
        iso_of(init, reference),
        opts,
        true,
    )
}

/// `iso0`: the isotropic scale held when the scale is fixed.
fn fit_joint_from_impl(
    samples: &[Sample],
    mask: Option<&[bool]>,
    reference: &Reference,
    init: &JointInit,
    iso0: f64,
    opts: &JointOptions,
    full_report: bool,
) -> Result<JointFit, FitError> {
    let pts = prepare(samples, mask)?;
    fit_joint_points(&pts, reference, init, iso0, opts, full_report)
}

/// [`fit_joint_from_impl`] on prepared points.
fn fit_joint_points(
    pts: &Points,
    reference: &Reference,
    init: &JointInit,
    iso0: f64,
    opts: &JointOptions,
    full_report: bool,
) -> Result<JointFit, FitError> {
    let n = pts.len();
    if n < 6 {
        return Err(FitError::TooFew {
            what: "samples for the joint fit".into(),
            needed: 6,
            got: n,
        });
    }
    if !(opts.min_conditioning >= 0.0) {
        return Err(FitError::InvalidInput(
            "min_conditioning must be ≥ 0".into(),
        ));
    }
    // `v_before` does not depend on the mode: computed at most once.
    let mut vb = (!full_report).then_some(f64::NAN);
    let mut run = |fixed| solve_mode(pts, reference, init, opts, fixed, &mut vb, full_report);
    match opts.scale_mode {
        ScaleMode::Free => run(None),
        ScaleMode::Fixed => run(Some(iso0)),
        ScaleMode::Auto => match run(None) {
            Err(FitError::Unobservable { reason: free }) => run(Some(iso0)).map_err(|e| match e {
                FitError::Unobservable { reason } => FitError::Unobservable {
                    reason: format!("{free}; with the x–y scale fixed as well: {reason}"),
                },
                other => other,
            }),
            other => other,
        },
    }
}

/// One solve with the scale free (`fixed_iso: None`) or fixed. `v_before`
/// caches [`JointFit::v_before`] across calls (computed at the same point
/// as before the solve when still `None`).
fn solve_mode(
    pts: &Points,
    reference: &Reference,
    init: &JointInit,
    opts: &JointOptions,
    fixed_iso: Option<f64>,
    v_before: &mut Option<f64>,
    rms: bool,
) -> Result<JointFit, FitError> {
    let scale = reference.total_nt();
    let n = pts.len();
    let problem = Problem::new(pts, reference, fixed_iso);
    let c0 = &init.correction_xy;
    let cxy0 = 0.5 * (c0[(0, 1)] + c0[(1, 0)]) * scale;
    let (exx0, eyy0) = ((c0[(0, 0)] - 1.0) * scale, (c0[(1, 1)] - 1.0) * scale);
    let b0 = &init.hard_iron;
    let p0 = match fixed_iso {
        None => DVector::from_vec(vec![b0.x, b0.y, b0.z, exx0, cxy0, eyy0]),
        Some(_) => DVector::from_vec(vec![b0.x, b0.y, b0.z, 0.5 * (exx0 - eyy0), cxy0]),
    };
    if !p0.iter().all(|v| v.is_finite()) {
        return Err(FitError::NonFinite {
            what: "joint-fit start".into(),
        });
    }
    let np = problem.n_params();
    let v_before = match *v_before {
        Some(v) => v,
        None => *v_before.insert(self::v_before(pts, reference)?),
    };
    let rep = solve(&problem, p0, &opts.lm)?;

    // Observability: JᵀJ/n with every parameter in nT (b in nT, E in nT at
    // the field scale F): its smallest eigenvalue is the squared RMS
    // sensitivity of the residuals to the least determined combination.
    let jn = rep.jtj.clone() / n as f64;
    let eig = jn.symmetric_eigen();
    let (imin, lmin) =
        eig.eigenvalues
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |b, (i, v)| if v < b.1 { (i, v) } else { b },
            );
    let lmax = eig.eigenvalues.max();
    let conditioning = if lmin.is_finite() {
        lmin.max(0.0).sqrt()
    } else {
        0.0
    };
    let rcond = if lmax > 0.0 && lmin.is_finite() {
        (lmin / lmax).max(0.0)
    } else {
        0.0
    };
    // Map solver-parameter vectors/matrices to the six full parameters.
    let tmat = {
        let mut t = DMatrix::<f64>::zeros(6, np);
        for k in 0..3 {
            t[(k, k)] = 1.0;
        }
        if np == 6 {
            for k in 3..6 {
                t[(k, k)] = 1.0;
            }
        } else {
            t[(3, 3)] = 1.0;
            t[(5, 3)] = -1.0;
            t[(4, 4)] = 1.0;
        }
        t
    };
    let wv = &tmat * eig.eigenvectors.column(imin);
    let wn = wv.norm().max(f64::MIN_POSITIVE);
    let mut weakest = [0.0; 6];
    for k in 0..6 {
        weakest[k] = wv[k] / wn;
    }
    let cov = match (&rep.covariance, rep.residual_variance()) {
        (Some(c), Some(s2)) if conditioning >= opts.min_conditioning => {
            &tmat * (c * s2) * tmat.transpose()
        }
        _ => {
            let mut parts: Vec<(f64, &str)> = weakest
                .iter()
                .zip(PARAM_NAMES)
                .map(|(w, nme)| (*w, nme))
                .filter(|(w, _)| w.abs() > 0.2)
                .collect();
            parts.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
            let combo: Vec<String> = parts
                .iter()
                .map(|(w, nme)| format!("{w:+.2}·{nme}"))
                .collect();
            return Err(FitError::Unobservable {
                reason: format!(
                    "{} not determined by F and dip at this attitude (sensitivity of the weakest \
                     combination {conditioning:.1e} < {:.1e}: {}); this happens when the tool axis \
                     lies in the plane of the field and magnetic east (e.g. horizontal east–west); \
                     use rotation data at another attitude",
                    if fixed_iso.is_some() {
                        "hard iron and x–y shape are"
                    } else {
                        "hard and soft iron are"
                    },
                    opts.min_conditioning,
                    combo.join(" ")
                ),
            });
        }
    };
    let p = problem.expand(&rep.params);
    let k = 1.0 / scale;
    let correction_xy = Matrix2::new(1.0 + p[3] * k, p[4] * k, p[4] * k, 1.0 + p[5] * k);
    let Some(soft_xy) = correction_xy.try_inverse() else {
        return Err(FitError::Solver(
            "fitted soft-iron block is singular".into(),
        ));
    };
    let sd: Vec<f64> = (0..6).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
    let correlation = SMatrix::<f64, 6, 6>::from_fn(|a, b| {
        let den = sd[a] * sd[b];
        if den > 0.0 { cov[(a, b)] / den } else { 0.0 }
    });

    let mut fit = JointFit {
        hard_iron: Vector3::new(p[0], p[1], p[2]),
        soft_xy,
        correction_xy,
        sigma_hard_iron_nt: Vector3::new(sd[0], sd[1], sd[2]),
        sigma_correction_xy: [sd[3] * k, sd[4] * k, sd[5] * k],
        correlation,
        conditioning,
        rcond,
        weakest_combination: weakest,
        scale_fixed: fixed_iso.is_some(),
        rms_bv_nt: f64::NAN,
        rms_bh_nt: f64::NAN,
        rms_b_total_nt: f64::NAN,
        rms_dip_deg: f64::NAN,
        v_before,
        v_after: 2.0 * rep.cost / n as f64,
        n,
        iterations: rep.iterations,
        termination: rep.termination,
        ellipse: None,
    };
    // RMS residuals after correction.
    if rms {
        fill_rms(&mut fit, pts, reference);
    }
    Ok(fit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use magfix_core::{TrueAttitude, forward};

    /// A rotation test with hard and soft iron and uniform pseudo-noise of
    /// 25 nT RMS per axis.
    fn noisy_rotation(n: usize) -> (Vec<Sample>, Reference) {
        let r = Reference::new(50_000.0, 65.0).unwrap();
        let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
        let interf = Interference::new(Vector3::new(120.0, -80.0, 650.0), s);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut noise = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            // Uniform on ±√3·25: RMS 25 nT.
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * 3f64.sqrt() * 25.0
        };
        let samples = (0..n)
            .map(|k| {
                let att = TrueAttitude {
                    inc_deg: 30.0,
                    azi_deg: 120.0,
                    gtf_deg: 360.0 * k as f64 / n as f64,
                };
                let mut x = forward(&att, &r, 1.0);
                x.b = interf.apply(&x.b) + Vector3::new(noise(), noise(), noise());
                x
            })
            .collect();
        (samples, r)
    }

    #[test]
    fn normal_equations_match_the_dense_jacobian() {
        // 1000 used samples: not a multiple of the block size, so the
        // zero-padded tail of the last block is exercised.
        let (samples, r) = noisy_rotation(1100);
        let mask: Vec<bool> = (0..samples.len()).map(|i| i % 11 != 4).collect();
        let pts = prepare(&samples, Some(&mask)).unwrap();
        assert_eq!(pts.len(), 1000);
        for fixed in [None, Some(300.0)] {
            let pr = Problem::new(&pts, &r, fixed);
            let np = pr.n_params();
            // Away from the minimum, so Jᵀr is not near zero.
            let full = [100.0, -50.0, 600.0, 400.0, 150.0, -300.0];
            let p = DVector::from_column_slice(&full[..np]);
            let (mut jtj, mut jtr) = (DMatrix::zeros(np, np), DVector::zeros(np));
            let ss = pr.normal_equations(&p, &mut jtj, &mut jtr).unwrap();
            let (mut res, mut jac) = (
                DVector::zeros(2 * pts.len()),
                DMatrix::zeros(2 * pts.len(), np),
            );
            pr.eval(&p, &mut res, &mut jac).unwrap();
            // Same per-sample values, different summation order: each sum
            // of n terms agrees to n·ε of the sum of the terms' magnitudes
            // (2000 terms: 4.4e-13); 1e-12 leaves a margin.
            let tol = |abs_sum: f64| 1e-12 * abs_sum;
            let ss_dense: f64 = res.iter().map(|x| x * x).sum();
            assert!(
                (ss - ss_dense).abs() <= tol(ss_dense),
                "ss {ss} vs {ss_dense}"
            );
            let (ja, ra) = (jac.abs(), res.abs());
            let (jtj_d, jtr_d) = (jac.transpose() * &jac, jac.transpose() * &res);
            let (jtj_m, jtr_m) = (ja.transpose() * &ja, ja.transpose() * &ra);
            for a in 0..np {
                let d = (jtr[a] - jtr_d[a]).abs();
                assert!(d <= tol(jtr_m[a]), "Jᵀr[{a}] {} vs {}", jtr[a], jtr_d[a]);
                for b in 0..np {
                    let d = (jtj[(a, b)] - jtj_d[(a, b)]).abs();
                    assert!(
                        d <= tol(jtj_m[(a, b)]),
                        "JᵀJ[{a},{b}] {} vs {}",
                        jtj[(a, b)],
                        jtj_d[(a, b)]
                    );
                }
            }
        }
        // v_before: the mean squared residual at zero parameters.
        let pr = Problem::new(&pts, &r, None);
        let (mut res, mut jac) = (
            DVector::zeros(2 * pts.len()),
            DMatrix::zeros(2 * pts.len(), 6),
        );
        pr.eval(&DVector::zeros(6), &mut res, &mut jac).unwrap();
        let dense = res.iter().map(|x| x * x).sum::<f64>() / pts.len() as f64;
        let vb = v_before(&pts, &r).unwrap();
        assert!((vb - dense).abs() <= 1e-12 * dense, "{vb} vs {dense}");
    }

    #[test]
    fn warm_start_reaches_the_cold_start_minimum() {
        let (samples, r) = noisy_rotation(2000);
        let opts = JointOptions::default();
        let all = vec![true; samples.len()];
        let first = fit_joint_impl(&samples, Some(&all), &r, &opts, false, None).unwrap();
        // A refit on a slightly different mask, as the robust loop makes.
        let mask: Vec<bool> = (0..samples.len()).map(|i| i % 97 != 3).collect();
        let cold = fit_joint_impl(&samples, Some(&mask), &r, &opts, false, None).unwrap();
        let warm = fit_joint_impl(&samples, Some(&mask), &r, &opts, false, Some(&first)).unwrap();
        assert!(
            warm.iterations < cold.iterations,
            "{} vs {}",
            warm.iterations,
            cold.iterations
        );
        // Each run stops within 0.001 σ of the same minimum (sigma_tol), so
        // the two differ by at most 0.002 σ per parameter.
        for k in 0..3 {
            let d = (warm.hard_iron[k] - cold.hard_iron[k]).abs();
            let sigma = cold.sigma_hard_iron_nt[k];
            assert!(d <= 2e-3 * sigma, "b[{k}]: {d:e} nT vs σ {sigma:e}");
        }
        let (cw, cc) = (warm.correction_xy, cold.correction_xy);
        let pairs = [((0, 0), 0), ((0, 1), 1), ((1, 1), 2)];
        for (ij, k) in pairs {
            let d = (cw[ij] - cc[ij]).abs();
            let sigma = cold.sigma_correction_xy[k];
            assert!(d <= 2e-3 * sigma, "C{ij:?}: {d:e} vs σ {sigma:e}");
        }
    }

    #[test]
    fn cached_refit_is_the_plain_refit_bit_for_bit() {
        let (mut samples, r) = noisy_rotation(3000);
        // A vertical sample (toolface undefined) and a
        // non-finite one: the first switches the coverage to the centre
        // gap, the second must be excluded by the mask and never read.
        samples[10].g = Vector3::new(0.0, 0.0, 1.0);
        samples[20].b.x = f64::NAN;
        let g_norm: Vec<f64> = samples.iter().map(|s| s.g.norm()).collect();
        let mut cache = RefitCache::new(&samples, &g_norm);
        let opts = JointOptions::default();
        let mut prev: Option<JointFit> = None;
        let masks = [
            (0..samples.len())
                .map(|i| i != 20 && i != 10)
                .collect::<Vec<_>>(),
            (0..samples.len()).map(|i| i != 20 && i % 53 != 1).collect(),
        ];
        for mask in &masks {
            let mut plain =
                fit_joint_impl(&samples, Some(mask), &r, &opts, false, prev.as_ref()).unwrap();
            let mut cached =
                fit_joint_refit(&samples, mask, &r, &opts, prev.as_ref(), &mut cache).unwrap();
            complete_report(&mut plain, &samples, Some(mask), &r).unwrap();
            complete_report_cached(&mut cached, &samples, mask, &r, &cache).unwrap();
            // The same inputs through the same arithmetic: equal, not close.
            assert_eq!(plain, cached);
            prev = Some(cached);
        }
        assert_eq!(
            prev.as_ref()
                .and_then(|f| f.ellipse.as_ref())
                .map(|e| e.gap_source),
            Some(crate::ellipse::GapSource::Centre)
        );
        // Another mask than the cache's last fit: its points are prepared
        // again, with the same result as `complete_report`.
        let (mut a, mut b) = (prev.clone().unwrap(), prev.unwrap());
        complete_report(&mut a, &samples, Some(&masks[0]), &r).unwrap();
        complete_report_cached(&mut b, &samples, &masks[0], &r, &cache).unwrap();
        assert_eq!(a, b);
        // A selected non-finite sample is the same error either way.
        let all = vec![true; samples.len()];
        let e1 = prepare(&samples, Some(&all)).err();
        let mut pts = Points {
            chunks: Vec::new(),
            n: 0,
        };
        let e2 = prepare_into(&samples, Some(&all), Some(&cache.ghat), &mut pts).err();
        assert!(e1.is_some());
        assert_eq!(e1, e2);
    }

    #[test]
    fn cached_toolfaces_give_the_same_ellipse() {
        let (samples, _) = noisy_rotation(1500);
        let tf = wrapped_toolfaces(&samples);
        let mask: Vec<bool> = (0..samples.len()).map(|i| i % 7 != 0).collect();
        let checks = EllipseChecks::default();
        let plain = fit_ellipse_samples(&samples, Some(&mask), &checks).unwrap();
        let (full, none) =
            fit_ellipse_samples_impl(&samples, Some(&mask), &checks, Some(&tf), false).unwrap();
        assert_eq!(plain, full);
        assert!(none.is_none());
        assert_eq!(plain.gap_source, crate::ellipse::GapSource::Gravity);
        // Light: pass 3 left out, then done by `finish_ellipse_samples`.
        let (mut light, shape) =
            fit_ellipse_samples_impl(&samples, Some(&mask), &checks, Some(&tf), true).unwrap();
        assert!(light.rms_residual_nt.is_nan() && light.centre_sigma_nt[0].is_nan());
        finish_ellipse_samples(&mut light, &shape.unwrap(), &samples, Some(&mask));
        assert_eq!(plain, light);
        let short = fit_ellipse_samples_impl(&samples, Some(&mask), &checks, Some(&tf[1..]), true);
        assert!(matches!(short, Err(FitError::Dimension { .. })));
    }
}
