//! The public types: options, start, the fit and the correction it applies.

use crate::ellipse::{EllipseChecks, EllipseFit, RadialCorrection};
use crate::lm::{LmOptions, Termination};
use magfix_core::{Interference, Matrix3, Sample, Vector3};
use nalgebra::{Matrix2, SMatrix};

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

/// Options of [`fit_joint`](super::fit_joint).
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
    /// 1σ prior on the isotropic x–y scale (a fraction), used only where
    /// the scale is held ([`JointFit::scale_fixed`]): the data do not
    /// determine it there, so its error is propagated into the parameters'
    /// σ as a consider parameter ([`JointFit::held_scale_share`]). Default
    /// [`DEFAULT_SCALE_SIGMA`]; 0 states no scale error.
    pub scale_sigma: f64,
}

/// Default [`JointOptions::scale_sigma`]: 0.03 (3 %, 1σ). The held value
/// is the ellipse's area-preserving circle, whose error is the soft iron's
/// isotropic x–y part `√det S_xy − 1`. Drill-string soft iron seen by an MWD
/// magnetometer in non-magnetic collars is typically of order 1 % and rarely
/// beyond several percent (the correction's own design case,
/// `S ≈ diag(1.03, 1.02)`, has 2.5 %; the repository's simulated tools use
/// 0–3 %): 3 % at 1σ covers 2.5 % within 1σ and 9 % within 3σ. Set it from a
/// calibration of the tool where one exists.
///
/// ```
/// use magfix_fit::joint::{JointOptions, DEFAULT_SCALE_SIGMA};
/// assert_eq!(JointOptions::default().scale_sigma, DEFAULT_SCALE_SIGMA);
/// ```
pub const DEFAULT_SCALE_SIGMA: f64 = 0.03;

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
            scale_sigma: DEFAULT_SCALE_SIGMA,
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

/// Result of [`fit_joint`](super::fit_joint).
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
    /// 1σ of `b`, nT. Where the scale is held this includes the scale
    /// prior's share ([`JointFit::held_scale_share`]).
    pub sigma_hard_iron_nt: Vector3<f64>,
    /// 1σ of `(Cxx, Cxy, Cyy)` (dimensionless; ≈ σ of `S_xy`'s entries near
    /// identity). Where the scale is held this includes the scale prior's
    /// share ([`JointFit::held_scale_share`]).
    pub sigma_correction_xy: [f64; 3],
    /// Correlation matrix of the six parameters ([`PARAM_NAMES`] order),
    /// of the same covariance as the σ.
    pub correlation: SMatrix<f64, 6, 6>,
    /// Where the scale is held: the change of each parameter
    /// ([`PARAM_NAMES`] order; `b` in nT, `C` dimensionless) when the held
    /// scale moves by [`JointOptions::scale_sigma`], the other parameters
    /// refitted (linearised, from the normal equations). Its outer product
    /// is added to the covariance the σ and correlation state; the fit's own
    /// share is the covariance minus it. All zero where the scale is fitted.
    pub held_scale_share: [f64; 6],
    /// `√λ_min(JᵀJ / n)` with all parameters in nT (`b`, and `C − I`
    /// times F): RMS nT of residual change per nT of the least determined
    /// parameter combination (dimensionless; ~0.1–1 for regular
    /// geometries). `σ_weakest ≈ σ_noise / (conditioning · √n)`. Near the
    /// threshold ([`JointOptions::min_conditioning`]) a free-scale fit of
    /// [`ScaleMode::Auto`] that the held-scale fit shows to have a σ too
    /// small has its σ widened and this figure divided by the same factor.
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
    /// start, [`fit_joint_from`](super::fit_joint_from)).
    pub ellipse: Option<EllipseFit>,
}

impl JointFit {
    /// The six parameters in [`PARAM_NAMES`] order: `b` (nT), then
    /// `Cxx`, `Cxy`, `Cyy` of `C`.
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
    /// # use magfix_fit::joint::{fit_joint, JointOptions, PARAM_NAMES};
    /// # let r = Reference::new(50_000.0, 60.0)?;
    /// # let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
    /// # let interf = Interference::new(Vector3::new(-200.0, 150.0, 700.0), s);
    /// # let truth = |k: usize| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
    /// # let samples: Vec<Sample> = (0..36).map(|k| { let mut x = truth(k); x.b = interf.apply(&x.b); x }).collect();
    /// let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
    /// let p = fit.parameters();
    /// assert_eq!(PARAM_NAMES[2], "bz_nt");
    /// assert!((p[2] - 700.0).abs() < 1e-3); // noise-free: the injected bz
    /// assert_eq!(p[4], fit.correction_xy[(0, 1)]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn parameters(&self) -> [f64; 6] {
        let (b, c) = (&self.hard_iron, &self.correction_xy);
        [b.x, b.y, b.z, c[(0, 0)], c[(0, 1)], c[(1, 1)]]
    }

    /// The 1σ of [`JointFit::parameters`], the same order:
    /// [`JointFit::sigma_hard_iron_nt`] then
    /// [`JointFit::sigma_correction_xy`].
    ///
    /// ```
    /// # use magfix_core::{forward, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
    /// # use magfix_fit::joint::{fit_joint, JointOptions};
    /// # let r = Reference::new(50_000.0, 60.0)?;
    /// # let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
    /// # let interf = Interference::new(Vector3::new(-200.0, 150.0, 700.0), s);
    /// # let truth = |k: usize| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
    /// # let samples: Vec<Sample> = (0..36).map(|k| { let mut x = truth(k); x.b = interf.apply(&x.b); x }).collect();
    /// let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
    /// let s = fit.sigmas();
    /// assert_eq!(s[2], fit.sigma_hard_iron_nt.z);
    /// assert_eq!(s[5], fit.sigma_correction_xy[2]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn sigmas(&self) -> [f64; 6] {
        let (b, c) = (&self.sigma_hard_iron_nt, &self.sigma_correction_xy);
        [b.x, b.y, b.z, c[0], c[1], c[2]]
    }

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
