//! The paper's single-axis multi-station analysis: the axial offset ΔBz
//! that minimises the spread of the vertical and horizontal field
//! components,
//!
//! `V(ΔBz) = (1/n) Σ [(Bv,i − Bv,ref)² + (Bh,i − Bh,ref)²]`,
//!
//! with `Bv,i`, `Bh,i` computed from `(Bx, By, Bz − ΔBz)` (Bx, By already
//! radially corrected).
//!
//! # Reference
//! - [`FieldReference::External`]: `Bv,ref = F sin D`, `Bh,ref = F cos D`.
//! - [`FieldReference::SelfMean`]: the paper's definition — the means of the
//!   corrected `Bv`, `Bh` over the samples, so `V` is their total variance.
//!   With a fixed attitude (the paper's rotation test) every sample moves
//!   alike when ΔBz changes and `V` does not depend on ΔBz: the term is
//!   **unobservable**. [`fit_axial`] detects that and refuses
//!   ([`FitError::Unobservable`]); with varied attitudes (different
//!   inclinations/azimuths) self-reference works and the result says
//!   `self_referenced: true`.
//!
//! # Solver
//! A coarse scan of `V` over the bracket on a strided subsample (every k-th
//! sample, ≤ 2048 of them) locates the basin; argmin's `BrentOpt` minimises
//! `V` on the full data between the scan neighbours; Newton steps on
//! `dV/dΔBz = 0` with the analytic first and second derivatives polish the
//! minimum. The scan only brackets: its ΔBz resolution is the grid step
//! (100 nT by default), while the subsample moves the minimum of `V` by
//! about `σ/(c √2048)` — a few nT for 20 nT noise — so the bracket still
//! holds the full-data minimum, which Brent and Newton then find.
//!
//! # Uncertainty
//! Treat the `2n` numbers `rᵢ = (Bv,i − Bv,ref, Bh,i − Bh,ref)` as the
//! residuals of a one-parameter least-squares problem. Linearised
//! (Gauss–Newton), `Var(ΔBz) = s² / (JᵀJ)` with the Jacobian
//! `Jᵢ = (∂Bv,i/∂ΔBz, ∂Bh,i/∂ΔBz)` and the residual variance
//! `s² = n V_min / (2n − p)` (`p = 1` parameters for an external reference;
//! `p = 3` with self-reference, whose two means are fitted too — and whose
//! Jacobian is then centred on its mean). Writing `JᵀJ = n c²` with the
//! conditioning `c` below:
//!
//! `σ(ΔBz) = √( V_min / ((2n − p) c²) )`.
//!
//! This assumes independent residuals; a systematic misfit (uncorrected
//! soft iron, an earth-frame disturbance) is not in it.
//!
//! # Conditioning
//! `c = √mean[(∂Bv/∂ΔBz)² + (∂Bh/∂ΔBz)²]` (self-reference: of the
//! sensitivities minus their means): nT of field-component change per nT of
//! ΔBz, RMS over the samples — dimensionless in [0, 1]. With an external
//! reference `c² = cos²I + sin²I cos²A` at inclination I and magnetic
//! azimuth A (zero for a horizontal east–west tool). Then
//! `σ ≈ s / (c √n)` with `s` the per-component residual noise. Noise alone makes the self-referenced `c` of
//! fixed-attitude data about `σ_noise / F` (~4e-4 for 20 nT); a real
//! attitude spread of a degree gives ~0.02, the default limit
//! ([`AxialOptions::min_conditioning`]).
//!
//! ```
//! use magfix_core::{forward, Reference, TrueAttitude, Vector3};
//! use magfix_fit::axial::{fit_axial, AxialOptions, FieldReference};
//! let r = Reference::new(50_000.0, 60.0)?;
//! let samples: Vec<_> = (0..72)
//!     .map(|k| {
//!         let mut s = forward(&TrueAttitude { inc_deg: 40.0, azi_deg: 30.0, gtf_deg: 5.0 * k as f64 }, &r, 1.0);
//!         s.b += Vector3::new(0.0, 0.0, 800.0); // axial interference
//!         s
//!     })
//!     .collect();
//! let fit = fit_axial(&samples, None, None, &FieldReference::External(r), &AxialOptions::default())?;
//! assert!((fit.delta_bz_nt - 800.0).abs() < 1e-3);
//! assert!(fit.observable && !fit.self_referenced);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Negated comparisons (`!(x <= limit)`) are deliberate throughout: a NaN
// then fails the check instead of passing it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::FitError;
use crate::ellipse::{RadialCorrection, check_mask, is_used};
use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::brent::BrentOpt;
use magfix_core::{Reference, Sample};

/// The reference the components are compared with.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::axial::{fit_axial, AxialOptions, FieldReference};
/// let r = Reference::new(50_000.0, 60.0)?;
/// // Varied inclination and azimuth: self-reference can see ΔBz.
/// let samples: Vec<_> = (0..24)
///     .map(|k| {
///         let att = TrueAttitude { inc_deg: 20.0 + 3.0 * k as f64, azi_deg: 15.0 * k as f64, gtf_deg: 40.0 * k as f64 };
///         let mut s = forward(&att, &r, 1.0);
///         s.b.z += 600.0;
///         s
///     })
///     .collect();
/// let ext = fit_axial(&samples, None, None, &FieldReference::External(r), &AxialOptions::default())?;
/// let own = fit_axial(&samples, None, None, &FieldReference::SelfMean, &AxialOptions::default())?;
/// // Noise-free data: both references find the offset (1e-2 nT: solver tolerance).
/// assert!((ext.delta_bz_nt - 600.0).abs() < 1e-2 && (own.delta_bz_nt - 600.0).abs() < 1e-2);
/// assert!(own.self_referenced && !ext.self_referenced);
/// // The external reference is reported as given.
/// assert!((ext.reference_bv_bh_nt.0 - r.bv_nt()).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum FieldReference {
    /// An external reference (geomagnetic model or user-given F and dip).
    External(Reference),
    /// The means of the corrected components over the samples (the paper's
    /// definition; needs varied attitudes to be observable).
    SelfMean,
}

/// Options of [`fit_axial`].
///
/// ```
/// use magfix_fit::axial::AxialOptions;
/// let o = AxialOptions { bracket_nt: (-3000.0, 3000.0), ..AxialOptions::default() };
/// assert_eq!(o.min_conditioning, 0.02);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AxialOptions {
    /// Search bracket for ΔBz, nT. Default ±5000 nT (axial drill-string
    /// interference beyond a few thousand nT is not correctable anyway).
    pub bracket_nt: (f64, f64),
    /// Points of the coarse scan over the bracket. Default 101 (100 nT
    /// spacing on the default bracket).
    pub scan_points: usize,
    /// Brent iteration limit. Default 100.
    pub max_brent_iterations: u64,
    /// Brent absolute tolerance, nT. Default 1e-3.
    pub tolerance_nt: f64,
    /// Newton polish steps after Brent. Default 5.
    pub newton_steps: usize,
    /// Smallest conditioning `c` (see the module docs) for which ΔBz counts
    /// as observable. Default 0.02.
    pub min_conditioning: f64,
    /// When `true` (default), an unobservable ΔBz is an error
    /// ([`FitError::Unobservable`]); when `false` the fit is returned with
    /// `observable: false` (for reports of the flat `V` curve).
    pub refuse_unobservable: bool,
    /// Points of the `V` curve for reports (0: none). Default 81.
    pub curve_points: usize,
    /// Half-width of the curve about the minimum, nT; `None` (default):
    /// `max(10 σ, 500 nT)`, clipped to the bracket width.
    pub curve_half_width_nt: Option<f64>,
}

impl Default for AxialOptions {
    fn default() -> Self {
        Self {
            bracket_nt: (-5000.0, 5000.0),
            scan_points: 101,
            max_brent_iterations: 100,
            tolerance_nt: 1e-3,
            newton_steps: 5,
            min_conditioning: 0.02,
            refuse_unobservable: true,
            curve_points: 81,
            curve_half_width_nt: None,
        }
    }
}

/// How the minimisation ended.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::axial::{fit_axial, AxialOptions, AxialTermination, FieldReference};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let samples: Vec<_> = (0..36)
///     .map(|k| {
///         let mut s = forward(&TrueAttitude { inc_deg: 40.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
///         s.b.z -= 300.0;
///         s
///     })
///     .collect();
/// let fit = fit_axial(&samples, None, None, &FieldReference::External(r), &AxialOptions::default())?;
/// assert_ne!(fit.termination, AxialTermination::MaxIterations);
/// assert!((fit.delta_bz_nt + 300.0).abs() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub enum AxialTermination {
    /// Brent converged and the Newton polish met the tolerance.
    Converged,
    /// Brent converged; the Newton polish could not improve (non-positive
    /// curvature or a rise of V): the Brent minimum is kept.
    BrentOnly,
    /// Brent's iteration limit was reached (the value is the best found).
    MaxIterations,
}

/// Result of [`fit_axial`].
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::axial::{fit_axial, AxialOptions, FieldReference};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let samples: Vec<_> = (0..36)
///     .map(|k| {
///         let mut s = forward(&TrueAttitude { inc_deg: 40.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0);
///         s.b.z += 500.0;
///         s
///     })
///     .collect();
/// let fit = fit_axial(&samples, None, None, &FieldReference::External(r), &AxialOptions::default())?;
/// assert_eq!(fit.n, 36);
/// // The offset explains the whole spread of noise-free data.
/// assert!(fit.v_before > 1e4 && fit.v_after < 1e-3);
/// assert!(fit.observable && fit.conditioning > 0.5);
/// assert_eq!(fit.curve.len(), AxialOptions::default().curve_points);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AxialFit {
    /// ΔBz at the minimum of V, nT (subtract it from Bz).
    pub delta_bz_nt: f64,
    /// 1σ of ΔBz, nT (formula in the module docs).
    pub sigma_nt: f64,
    /// V at ΔBz = 0, nT².
    pub v_before: f64,
    /// V at the minimum, nT².
    pub v_after: f64,
    /// (ΔBz, V) pairs about the minimum, for reports.
    pub curve: Vec<(f64, f64)>,
    /// Conditioning `c` (dimensionless, module docs).
    pub conditioning: f64,
    /// Second derivative of V at the minimum, nT²/nT² (≈ 2 c²).
    pub curvature: f64,
    /// Whether ΔBz is determined by the data (`c ≥ min_conditioning`).
    pub observable: bool,
    /// `true` when the reference was the data's own mean.
    pub self_referenced: bool,
    /// The reference components at the minimum (the external values, or the
    /// means), nT: (Bv, Bh).
    pub reference_bv_bh_nt: (f64, f64),
    /// Samples used.
    pub n: usize,
    /// Brent iterations plus Newton steps.
    pub iterations: usize,
    /// How the minimisation ended.
    pub termination: AxialTermination,
}

/// Per-sample data, precomputed once: `Bv(Δ) = bv0 − Δ gz`,
/// `|B|²(Δ) = q0 − 2 bz Δ + Δ²`.
#[derive(Clone, Copy)]
struct Pre {
    bv0: f64,
    gz: f64,
    q0: f64,
    bz: f64,
}

impl Pre {
    #[inline]
    fn bv_bh(&self, d: f64) -> (f64, f64) {
        let bv = self.bv0 - d * self.gz;
        let b2 = self.q0 + d * (d - 2.0 * self.bz);
        (bv, (b2 - bv * bv).max(0.0).sqrt())
    }
}

#[derive(Clone, Copy)]
enum Ref {
    Ext { bv: f64, bh: f64 },
    SelfMean { shift_bv: f64, shift_bh: f64 },
}

/// V over a set of samples.
struct Objective<'a> {
    data: &'a [Pre],
    reference: Ref,
}

/// Sums over a slice of samples at one Δ, with four independent lanes so
/// the loop-carried additions do not serialise (and can vectorise):
/// external reference → `[Σ (Bv−Bvr)² + (Bh−Bhr)², 0, 0, 0]`; self →
/// `[Σ v, Σ v², Σ h, Σ h²]` of the shifted components.
#[inline]
fn sums(data: &[Pre], d: f64, r: Ref) -> [f64; 4] {
    let mut lanes = [[0.0f64; 4]; 4];
    let quads = data.chunks_exact(4);
    let rest = quads.remainder();
    match r {
        Ref::Ext { bv, bh } => {
            let mut acc = [0.0f64; 4];
            for q in quads {
                for (a, p) in acc.iter_mut().zip(q) {
                    let (v, h) = p.bv_bh(d);
                    *a += (v - bv) * (v - bv) + (h - bh) * (h - bh);
                }
            }
            for p in rest {
                let (v, h) = p.bv_bh(d);
                acc[0] += (v - bv) * (v - bv) + (h - bh) * (h - bh);
            }
            [acc[0] + acc[1] + acc[2] + acc[3], 0.0, 0.0, 0.0]
        }
        Ref::SelfMean { shift_bv, shift_bh } => {
            let mut add = |l: usize, p: &Pre| {
                let (v, h) = p.bv_bh(d);
                let (v, h) = (v - shift_bv, h - shift_bh);
                lanes[0][l] += v;
                lanes[1][l] += v * v;
                lanes[2][l] += h;
                lanes[3][l] += h * h;
            };
            for q in quads {
                for (l, p) in q.iter().enumerate() {
                    add(l, p);
                }
            }
            for p in rest {
                add(0, p);
            }
            lanes.map(|x| x[0] + x[1] + x[2] + x[3])
        }
    }
}

/// V from the sums of [`sums`] over `n` samples.
#[inline]
fn v_from(s: [f64; 4], n: usize, r: Ref) -> f64 {
    let nf = n.max(1) as f64;
    match r {
        Ref::Ext { .. } => s[0] / nf,
        Ref::SelfMean { .. } => {
            (s[1] / nf - (s[0] / nf).powi(2)) + (s[3] / nf - (s[2] / nf).powi(2))
        }
    }
}

impl Objective<'_> {
    fn v(&self, d: f64) -> f64 {
        v_from(
            sums(self.data, d, self.reference),
            self.data.len(),
            self.reference,
        )
    }

    /// V at every `ds[k]` into `out[k]`, in one cache-blocked sweep over the
    /// samples (each chunk of samples is visited for all Δ while it is in
    /// cache).
    fn v_many(&self, ds: &[f64], out: &mut [f64]) {
        const CHUNK: usize = 4096;
        let mut acc = vec![[0.0f64; 4]; ds.len()];
        for chunk in self.data.chunks(CHUNK) {
            for (a, &d) in acc.iter_mut().zip(ds) {
                let s = sums(chunk, d, self.reference);
                a.iter_mut().zip(s).for_each(|(x, y)| *x += y);
            }
        }
        for (o, a) in out.iter_mut().zip(&acc) {
            *o = v_from(*a, self.data.len(), self.reference);
        }
    }

    /// (V, V', V'', c², Bv_ref, Bh_ref) at `d` on all samples.
    fn derivatives(&self, d: f64) -> Derivs {
        // Sums: residual-free moments so both references share one pass.
        let mut acc = [0.0f64; 12];
        for p in self.data {
            let (v, h) = p.bv_bh(d);
            let dv = -p.gz; // ∂Bv/∂Δ
            let bz = p.bz - d;
            // q = |B|² − Bv², q' = −2 bz + 2 Bv gz, q'' = 2 − 2 gz².
            let qp = -2.0 * bz + 2.0 * v * p.gz;
            let qpp = 2.0 - 2.0 * p.gz * p.gz;
            let (dh, ddh) = if h > 0.0 {
                let dh = qp / (2.0 * h);
                (dh, (0.5 * qpp - dh * dh) / h)
            } else {
                (0.0, 0.0)
            };
            let (vs, hs) = match self.reference {
                Ref::Ext { bv, bh } => (v - bv, h - bh),
                Ref::SelfMean { shift_bv, shift_bh } => (v - shift_bv, h - shift_bh),
            };
            acc[0] += vs;
            acc[1] += hs;
            acc[2] += vs * vs + hs * hs;
            acc[3] += dv;
            acc[4] += dh;
            acc[5] += vs * dv + hs * dh;
            acc[6] += dv * dv + dh * dh;
            acc[7] += hs * ddh;
            acc[8] += ddh;
            acc[9] += dv * dv;
            acc[10] += dh * dh;
        }
        let n = self.data.len().max(1) as f64;
        let m = acc.map(|a| a / n);
        match self.reference {
            Ref::Ext { bv, bh } => Derivs {
                v: m[2],
                d1: 2.0 * m[5],
                d2: 2.0 * (m[6] + m[7]),
                c2: m[6],
                refs: (bv, bh),
            },
            Ref::SelfMean { shift_bv, shift_bh } => {
                // Centred moments: V = var Bv + var Bh,
                // V' = 2 [cov(Bv, Bv') + cov(Bh, Bh')],
                // V'' = 2 [var Bv' + var Bh' + cov(Bh, Bh'')].
                let var = m[2] - m[0] * m[0] - m[1] * m[1];
                let cov1 = m[5] - m[0] * m[3] - m[1] * m[4];
                let c2 = (m[9] - m[3] * m[3]) + (m[10] - m[4] * m[4]);
                let cov2 = m[7] - m[1] * m[8];
                Derivs {
                    v: var,
                    d1: 2.0 * cov1,
                    d2: 2.0 * (c2 + cov2),
                    c2: c2.max(0.0),
                    refs: (shift_bv + m[0], shift_bh + m[1]),
                }
            }
        }
    }
}

struct Derivs {
    v: f64,
    d1: f64,
    d2: f64,
    c2: f64,
    refs: (f64, f64),
}

impl CostFunction for Objective<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, d: &f64) -> Result<f64, argmin::core::Error> {
        Ok(self.v(*d))
    }
}

/// Largest number of samples the coarse scan looks at (module docs: the
/// scan only brackets the minimum).
const SCAN_SAMPLES: usize = 2048;

/// Fits the axial offset ΔBz (see the module docs).
///
/// `samples` carry G and the magnetometer readings; when `radial` is given
/// it is applied to (Bx, By) first (the paper's chain: ellipse correction,
/// then this), otherwise (Bx, By) are taken as already corrected. `mask`
/// selects samples (all when `None`).
///
/// Errors: [`FitError::TooFew`] (fewer than 3 samples); [`FitError::Dimension`]
/// (mask length); [`FitError::NonFinite`] / [`FitError::Core`] for bad
/// samples; [`FitError::InvalidInput`] for bad options;
/// [`FitError::Unobservable`] when ΔBz is not determined and
/// `refuse_unobservable`; [`FitError::Solver`] when the minimum lies on the
/// bracket edge (the true one is outside).
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::{axial::{fit_axial, AxialOptions, FieldReference}, FitError};
/// let r = Reference::new(50_000.0, 60.0)?;
/// // Fixed attitude, self-referenced: refused.
/// let samples: Vec<_> = (0..72)
///     .map(|k| forward(&TrueAttitude { inc_deg: 40.0, azi_deg: 30.0, gtf_deg: 5.0 * k as f64 }, &r, 1.0))
///     .collect();
/// let e = fit_axial(&samples, None, None, &FieldReference::SelfMean, &AxialOptions::default());
/// assert!(matches!(e, Err(FitError::Unobservable { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_axial(
    samples: &[Sample],
    mask: Option<&[bool]>,
    radial: Option<&RadialCorrection>,
    reference: &FieldReference,
    opts: &AxialOptions,
) -> Result<AxialFit, FitError> {
    check_mask(mask, samples.len())?;
    let (lo, hi) = opts.bracket_nt;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(FitError::InvalidInput(format!(
            "axial bracket must be lo < hi, got {lo}..{hi}"
        )));
    }
    if !(opts.tolerance_nt > 0.0 && opts.min_conditioning >= 0.0) {
        return Err(FitError::InvalidInput(
            "axial tolerance must be > 0 and min_conditioning ≥ 0".into(),
        ));
    }
    let mut data =
        Vec::with_capacity(mask.map_or(samples.len(), |m| m.iter().filter(|&&b| b).count()));
    for (i, s) in samples.iter().enumerate() {
        if !is_used(mask, i) {
            continue;
        }
        if !s.is_finite() {
            return Err(FitError::NonFinite {
                what: format!("sample {i}"),
            });
        }
        let gn = s.g.norm();
        if gn == 0.0 {
            return Err(FitError::Core(magfix_core::CoreError::ZeroGravity));
        }
        let [bx, by] = radial.map_or([s.b.x, s.b.y], |r| r.apply([s.b.x, s.b.y]));
        let (gx, gy, gz) = (s.g.x / gn, s.g.y / gn, s.g.z / gn);
        data.push(Pre {
            bv0: gx * bx + gy * by + gz * s.b.z,
            gz,
            q0: bx * bx + by * by + s.b.z * s.b.z,
            bz: s.b.z,
        });
    }
    let n = data.len();
    if n < 3 {
        return Err(FitError::TooFew {
            what: "samples for the axial fit".into(),
            needed: 3,
            got: n,
        });
    }
    let nf = n as f64;
    let (reference_ref, self_referenced, p_fit) = match reference {
        FieldReference::External(r) => (
            Ref::Ext {
                bv: r.bv_nt(),
                bh: r.bh_nt(),
            },
            false,
            1.0,
        ),
        FieldReference::SelfMean => {
            let (mut sv, mut sh) = (0.0, 0.0);
            for p in &data {
                let (v, h) = p.bv_bh(0.0);
                sv += v;
                sh += h;
            }
            (
                Ref::SelfMean {
                    shift_bv: sv / nf,
                    shift_bh: sh / nf,
                },
                true,
                3.0,
            )
        }
    };
    let full = Objective {
        data: &data,
        reference: reference_ref,
    };
    // A strided copy, so the scan runs the same vectorised sums.
    let stride = n.div_ceil(SCAN_SAMPLES);
    let subsample: Vec<Pre>;
    let coarse = Objective {
        data: if stride <= 1 {
            &data
        } else {
            subsample = data.iter().step_by(stride).copied().collect();
            &subsample
        },
        reference: reference_ref,
    };

    // Coarse scan for the basin.
    let np = opts.scan_points.max(3);
    let step = (hi - lo) / (np - 1) as f64;
    let (mut kbest, mut vbest) = (0usize, f64::INFINITY);
    for k in 0..np {
        let v = coarse.v(lo + step * k as f64);
        if v < vbest {
            (kbest, vbest) = (k, v);
        }
    }
    let a = lo + step * kbest.saturating_sub(1) as f64;
    let b = lo + step * (kbest + 1).min(np - 1) as f64;

    // Brent on the full data.
    let solver = BrentOpt::new(a, b).set_tolerance(1e-12, opts.tolerance_nt);
    let res = Executor::new(full, solver)
        .configure(|s| s.max_iters(opts.max_brent_iterations))
        .run()
        .map_err(|e| FitError::Solver(format!("Brent minimisation of V(ΔBz): {e}")))?;
    let state = res.state();
    let brent_iters = state.get_iter() as usize;
    let mut termination = match &state.termination_status {
        TerminationStatus::Terminated(TerminationReason::SolverConverged) => {
            AxialTermination::Converged
        }
        _ => AxialTermination::MaxIterations,
    };
    let mut x = state.best_param.unwrap_or(0.5 * (a + b));
    let full = Objective {
        data: &data,
        reference: reference_ref,
    };

    // Newton polish on dV/dΔ = 0.
    let mut newton = 0usize;
    let mut d = full.derivatives(x);
    if termination == AxialTermination::Converged {
        let mut polished = false;
        for _ in 0..opts.newton_steps {
            if !(d.d2 > 0.0) {
                break;
            }
            let step = -d.d1 / d.d2;
            let xn = (x + step).clamp(lo, hi);
            let dn = full.derivatives(xn);
            newton += 1;
            if !(dn.v <= d.v * (1.0 + 1e-12) + 1e-300) {
                break;
            }
            x = xn;
            d = dn;
            if step.abs() <= opts.tolerance_nt {
                polished = true;
                break;
            }
        }
        if !polished {
            termination = AxialTermination::BrentOnly;
        }
    }

    let conditioning = d.c2.max(0.0).sqrt();
    let observable = conditioning >= opts.min_conditioning && conditioning > 0.0;
    if !observable && opts.refuse_unobservable {
        let reason = if self_referenced {
            format!(
                "self-referenced V(ΔBz) is flat: the sensitivity of Bv/Bh to ΔBz varies by only \
                 {conditioning:.2e} (< {:.2e}) across the samples — they share one attitude, so \
                 ΔBz moves every sample alike; give an external reference (total field and dip, \
                 or a geomagnetic model)",
                opts.min_conditioning
            )
        } else {
            format!(
                "Bv and Bh hardly depend on ΔBz at this attitude (conditioning {conditioning:.2e} \
                 < {:.2e}: the tool axis is nearly horizontal and perpendicular to magnetic north); \
                 the axial offset cannot be determined from these data",
                opts.min_conditioning
            )
        };
        return Err(FitError::Unobservable { reason });
    }
    let edge = 1e-6 * (hi - lo);
    if observable && (x - lo <= edge || hi - x <= edge) {
        return Err(FitError::Solver(format!(
            "V(ΔBz) has its minimum at the bracket edge ({x:.1} nT of {lo:.0}..{hi:.0}): widen the bracket"
        )));
    }
    let v_after = d.v;
    let dof = (2.0 * nf - p_fit).max(1.0);
    let sigma_nt = if conditioning > 0.0 {
        (v_after.max(0.0) / (dof * d.c2)).sqrt()
    } else {
        f64::INFINITY
    };
    let v_before = full.v(0.0);

    let mut curve = Vec::with_capacity(opts.curve_points);
    if opts.curve_points > 0 {
        let hw = opts
            .curve_half_width_nt
            .unwrap_or_else(|| {
                if sigma_nt.is_finite() {
                    (10.0 * sigma_nt).max(500.0)
                } else {
                    500.0
                }
            })
            .min(hi - lo)
            .max(opts.tolerance_nt);
        let m = opts.curve_points;
        let ds: Vec<f64> = (0..m)
            .map(|k| {
                x + hw
                    * if m == 1 {
                        0.0
                    } else {
                        -1.0 + 2.0 * k as f64 / (m - 1) as f64
                    }
            })
            .collect();
        let mut vs = vec![0.0; m];
        full.v_many(&ds, &mut vs);
        curve.extend(ds.into_iter().zip(vs));
    }
    Ok(AxialFit {
        delta_bz_nt: x,
        sigma_nt,
        v_before,
        v_after,
        curve,
        conditioning,
        curvature: d.d2,
        observable,
        self_referenced,
        reference_bv_bh_nt: d.refs,
        n,
        iterations: brent_iters + newton,
        termination,
    })
}
