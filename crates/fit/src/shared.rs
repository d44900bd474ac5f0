//! One tool at several attitudes: the joint fit's interference shared across
//! groups, and the test that the groups agree with it.
//!
//! # Which terms are the tool's
//! The joint model ([`crate::joint`]) is `B_true = diag(C, 1) B_meas − b`:
//! the hard iron `b` (its axial part ΔBz included) and the x–y soft-iron
//! block `C` are fixed in the tool frame, so one instrument rotated at
//! several bearings has **one** `(b, C)` in every group. Nothing else is
//! fitted: each sample's attitude (inclination, toolface, azimuth) is
//! computed from its own G and corrected B, and the reference field is the
//! site's. Fitted together, the groups' different attitudes determine what
//! one attitude cannot: on the singular curve of one bearing (the x–y scale
//! and ΔBz trading off) the other bearings' constraints fix the scale.
//!
//! # The agreement test
//! Whether the groups do share their interference is tested by the
//! likelihood ratio of the shared fit against the groups' own fits, on each
//! group's own inliers. The (Bv, Bh) residuals are split along the
//! reference field's direction (`δ|B|`, magnetometer noise) and across it
//! (`F·δdip`, where a tilt of the accelerometers adds its share: measured
//! 25 and 50 nT on the simulator's default noise), and each part is
//! weighted by its own pooled variance `s²_B`, `s²_D` from the groups' own
//! fits. With `W_k(p)` the weighted sum of squares of group `k` at
//! parameters `p`, `p_k` its own fit (6 parameters) and `p̂` the shared one,
//!
//! `χ²_k = W_k(p̂) − W_k(p_k)`, `χ² = Σ χ²_k` on `6 K − m̂` degrees of
//! freedom (`K` groups tested, `m̂` the shared fit's parameters).
//!
//! In the linear regime this is the Wald statistic
//! `Σ (p_k − p̂)ᵀ Σ_k⁻¹ (p_k − p̂)` of the groups' estimates against the
//! shared one; unlike it, it does not mind a group that took the second
//! root of its two constraints (which fits F and dip as well as the
//! first). A group whose own fit held its scale (its attitude on the
//! singular curve) is **not tested**: the held value is not its minimum —
//! the weak combination is flat only to first order, and a scale a few
//! percent off misfits F and dip by its square (≈ 45 nT at 3 %) — and its
//! free minimum lies along a quartic valley, where the statistic is not χ²
//! (measured: 2–3× its degrees of freedom); its data still enter the shared
//! fit. A group's own `χ²_k` is compared with `χ²(6)` to name the groups
//! that disagree (its expectation under agreement is a little below 6: the
//! test is conservative per group). Measured on the shared-iron bench (ten
//! bearings, 20 seeds): mean `χ²/dof` 0.98. An untested group is tested
//! by its mean residual against the shared fit instead
//! ([`mean_residual_term`], 2 dof).
//!
//! ```
//! use magfix_core::{forward, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
//! use magfix_fit::joint::{fit_joint, JointOptions};
//! use magfix_fit::shared::{agreement, fit_shared, GroupFit};
//! let r = Reference::new(50_000.0, 60.0)?;
//! let s = Matrix3::new(1.03, 0.01, 0.0, 0.01, 1.02, 0.0, 0.0, 0.0, 1.0);
//! let tool = Interference::new(Vector3::new(400.0, -300.0, 1200.0), s);
//! // Deterministic "noise" of a few nT, different in each group.
//! let group = |azi: f64| -> Vec<Sample> {
//!     (0..72).map(|k| {
//!         let mut x = forward(&TrueAttitude { inc_deg: 50.0, azi_deg: azi, gtf_deg: 5.0 * k as f64 }, &r, 1.0);
//!         x.b = tool.apply(&x.b) + Vector3::new(3.0 * (k as f64 * 1.3 + azi).sin(), 3.0 * (k as f64 * 0.7).cos(), 2.0 * (k as f64 * 2.1 + azi).sin());
//!         x
//!     }).collect()
//! };
//! let (a, b) = (group(30.0), group(200.0));
//! let all: Vec<Sample> = a.iter().chain(&b).copied().collect();
//! let masks = (vec![true; 72], vec![true; 72]);
//! let own = (fit_joint(&a, None, &r, &JointOptions::default())?, fit_joint(&b, None, &r, &JointOptions::default())?);
//! let shared = fit_shared(&all, &[true; 144], &r, &[&own.0, &own.1], &JointOptions::default())?;
//! assert!((shared.hard_iron - tool.hard_iron).norm() < 5.0);
//! let t = agreement(&shared, &[
//!     Some(GroupFit { samples: &a, mask: &masks.0, fit: &own.0 }),
//!     Some(GroupFit { samples: &b, mask: &masks.1, fit: &own.1 }),
//! ], &r)?;
//! assert_eq!(t.dof, 6); // 6 + 6 own parameters against 6 shared
//! assert!(t.p_value > 0.001, "{t:?}"); // one tool: they agree
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::FitError;
use crate::joint::{JointFit, JointInit, JointOptions, fit_joint_from};
use magfix_core::stats::chi2_survival;
use magfix_core::{Reference, Sample};

/// One group's own fit, on its own samples and inliers (for [`agreement`]).
///
/// ```
/// # use magfix_core::{forward, Reference, TrueAttitude};
/// # use magfix_fit::joint::{fit_joint, JointOptions};
/// use magfix_fit::shared::GroupFit;
/// # let r = Reference::new(50_000.0, 60.0)?;
/// # let samples: Vec<_> = (0..36).map(|k| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0)).collect();
/// # let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
/// let mask = vec![true; samples.len()];
/// let g = GroupFit { samples: &samples, mask: &mask, fit: &fit };
/// assert_eq!(g.fit.n, 36);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct GroupFit<'a> {
    /// The group's samples (B in nT).
    pub samples: &'a [Sample],
    /// The samples its own fit used.
    pub mask: &'a [bool],
    /// Its own fit on them, with every parameter determined (not
    /// [`JointFit::scale_fixed`]: see the [module docs](self)).
    pub fit: &'a JointFit,
}

/// A group's term of the agreement test.
///
/// ```
/// use magfix_fit::shared::GroupTerm;
/// let t = GroupTerm { chi2: 4.0, dof: 6, p_value: 0.68 };
/// assert!(t.p_value > 0.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GroupTerm {
    /// `χ²_k = (RSS_k(shared) − RSS_k(own)) / s²`.
    pub chi2: f64,
    /// The group's own parameters `m_k` (6, or 5 with its scale held).
    pub dof: usize,
    /// `P(χ²(m_k) > χ²_k)`.
    pub p_value: f64,
}

/// Result of [`agreement`].
///
/// ```
/// use magfix_fit::shared::Agreement;
/// let a = Agreement { chi2: 3.0, dof: 6, p_value: 0.81, residual_sigma_nt: 25.0,
///                     variance_along_nt2: 625.0, variance_across_nt2: 625.0, terms: vec![None] };
/// assert!(a.terms[0].is_none()); // a group without its own fit
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Agreement {
    /// `Σ χ²_k`.
    pub chi2: f64,
    /// `Σ m_k − m̂` (0 when fewer than two groups have their own fit).
    pub dof: usize,
    /// `P(χ²(dof) > chi2)`; 1 without degrees of freedom.
    pub p_value: f64,
    /// `s`, the pooled residual σ of the groups' own fits, nT.
    pub residual_sigma_nt: f64,
    /// `s²_B`, the pooled variance of the residuals along the reference
    /// field's direction (`δ|B|`), nT² (0 without groups to pool).
    pub variance_along_nt2: f64,
    /// `s²_D`, the same across it (`F·δdip`), nT².
    pub variance_across_nt2: f64,
    /// Per group, in order: its term, `None` where it had no own fit.
    pub terms: Vec<Option<GroupTerm>>,
}

/// Sum of squared residuals `(Bv − F sin D)² + (Bh − F cos D)²` of `fit`'s
/// correction over the samples selected by `mask`, nT², and their count.
///
/// Errors: [`FitError::Dimension`] when `mask` does not match `samples`,
/// [`FitError::NonFinite`] when a selected sample or the sum is not finite
/// or a sample has zero gravity.
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::joint::{fit_joint, JointOptions};
/// use magfix_fit::shared::rss;
/// let r = Reference::new(50_000.0, 60.0)?;
/// let samples: Vec<_> = (0..36).map(|k| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0)).collect();
/// let fit = fit_joint(&samples, None, &r, &JointOptions::default())?;
/// let (s, n) = rss(&fit, &samples, &vec![true; 36], &r)?;
/// assert_eq!(n, 36);
/// assert!(s < 1e-6); // exact readings
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn rss(
    fit: &JointFit,
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
) -> Result<(f64, usize), FitError> {
    if mask.len() != samples.len() {
        return Err(FitError::Dimension {
            what: "shared-fit mask".into(),
            expected: samples.len(),
            got: mask.len(),
        });
    }
    let (bv_ref, bh_ref) = (reference.bv_nt(), reference.bh_nt());
    let (mut sum, mut n) = (0.0, 0usize);
    for (s, _) in samples.iter().zip(mask).filter(|(_, m)| **m) {
        let gn = s.g.norm();
        if !(gn > 0.0 && gn.is_finite()) {
            return Err(FitError::NonFinite {
                what: "gravity of a shared-fit sample".into(),
            });
        }
        let b = fit.correct(&s.b);
        let bv = s.g.dot(&b) / gn;
        let bh = (b.norm_squared() - bv * bv).max(0.0).sqrt();
        sum += (bv - bv_ref).powi(2) + (bh - bh_ref).powi(2);
        n += 1;
    }
    if !sum.is_finite() {
        return Err(FitError::NonFinite {
            what: "shared-fit residuals".into(),
        });
    }
    Ok((sum, n))
}

/// [`rss`] split along the reference field's direction in the (Bv, Bh)
/// plane (`δ|B|`) and across it (`F·δdip`): `(Σ δ|B|², Σ (F δdip)², n)`.
/// The two parts carry different noise: a tilt of the accelerometers
/// moves B across the field's direction only.
fn rss_split(
    fit: &JointFit,
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
) -> Result<(f64, f64, usize), FitError> {
    let (mut sb, mut sd, mut n) = (0.0, 0.0, 0usize);
    for r in split_residuals(fit, samples, mask, reference)? {
        let (along, across) = r?;
        sb += along * along;
        sd += across * across;
        n += 1;
    }
    if !(sb + sd).is_finite() {
        return Err(FitError::NonFinite {
            what: "shared-fit residuals".into(),
        });
    }
    Ok((sb, sd, n))
}

/// Each masked sample's residual against the reference after `fit`'s
/// correction, split along the reference field's direction in the (Bv, Bh)
/// plane (`δ|B|`, nT) and across it (`F·δdip`, nT). The mask must have one
/// entry per sample; a sample without a usable gravity vector is an error.
fn split_residuals<'a>(
    fit: &'a JointFit,
    samples: &'a [Sample],
    mask: &'a [bool],
    reference: &Reference,
) -> Result<impl Iterator<Item = Result<(f64, f64), FitError>> + 'a, FitError> {
    if mask.len() != samples.len() {
        return Err(FitError::Dimension {
            what: "shared-fit mask".into(),
            expected: samples.len(),
            got: mask.len(),
        });
    }
    let (bv_ref, bh_ref, f) = (reference.bv_nt(), reference.bh_nt(), reference.total_nt());
    Ok(samples
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(move |(s, _)| {
            let gn = s.g.norm();
            if !(gn > 0.0 && gn.is_finite()) {
                return Err(FitError::NonFinite {
                    what: "gravity of a shared-fit sample".into(),
                });
            }
            let b = fit.correct(&s.b);
            let bv = s.g.dot(&b) / gn;
            let bh = (b.norm_squared() - bv * bv).max(0.0).sqrt();
            let (rv, rh) = (bv - bv_ref, bh - bh_ref);
            Ok((
                (bv_ref * rv + bh_ref * rh) / f,
                (bh_ref * rv - bv_ref * rh) / f,
            ))
        }))
}

/// Parameters a joint fit solved: 5 with its scale held, else 6.
fn n_params(fit: &JointFit) -> usize {
    if fit.scale_fixed { 5 } else { 6 }
}

/// The joint fit of one interference to the samples of several groups
/// (`samples` and `mask`: every group's, concatenated), started from the
/// groups' own fit with the best conditioning among those that fitted their
/// scale (any own fit when none did). The start matters: each bearing's
/// two constraints have a second root, and a start from a well-determined
/// bearing lies by the physical one. With the scale unobservable even
/// across the groups, [`JointOptions::scale_mode`] decides as in
/// [`fit_joint_from`] (the held scale is the start's).
///
/// Errors: [`FitError::TooFew`] without any own fit to start from, and
/// those of [`fit_joint_from`].
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::{joint::JointOptions, shared::fit_shared, FitError};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let s: Vec<_> = (0..36).map(|k| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0)).collect();
/// let e = fit_shared(&s, &[true; 36], &r, &[], &JointOptions::default());
/// assert!(matches!(e, Err(FitError::TooFew { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit_shared(
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
    own: &[&JointFit],
    opts: &JointOptions,
) -> Result<JointFit, FitError> {
    let best = own
        .iter()
        .filter(|f| !f.scale_fixed)
        .max_by(|a, b| a.conditioning.total_cmp(&b.conditioning))
        .or_else(|| {
            own.iter()
                .max_by(|a, b| a.conditioning.total_cmp(&b.conditioning))
        })
        .ok_or_else(|| FitError::TooFew {
            what: "groups with their own fit to start the shared fit from".into(),
            needed: 1,
            got: 0,
        })?;
    let init = JointInit {
        correction_xy: best.correction_xy,
        hard_iron: best.hard_iron,
    };
    fit_joint_from(samples, Some(mask), reference, &init, opts)
}

/// The likelihood-ratio test that the groups share `shared`'s
/// interference (see the [module docs](self)). `groups[k]` is group `k`'s
/// own fit, `None` where it has none (it then adds no term).
///
/// Errors: those of [`rss`]; [`FitError::NonFinite`] when the statistic is not
/// finite (it then tests nothing).
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude};
/// use magfix_fit::joint::{fit_joint, JointOptions};
/// use magfix_fit::shared::agreement;
/// let r = Reference::new(50_000.0, 60.0)?;
/// let s: Vec<_> = (0..36).map(|k| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0)).collect();
/// let fit = fit_joint(&s, None, &r, &JointOptions::default())?;
/// // No group with its own fit: nothing to test.
/// let t = agreement(&fit, &[None, None], &r)?;
/// assert_eq!((t.dof, t.p_value, t.terms.len()), (0, 1.0, 2));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn agreement(
    shared: &JointFit,
    groups: &[Option<GroupFit<'_>>],
    reference: &Reference,
) -> Result<Agreement, FitError> {
    // Per group: RSS at its own and at the shared parameters, on its own
    // inliers.
    let mut parts = Vec::with_capacity(groups.len());
    let (mut own_b, mut own_d, mut resid_dof, mut m_own) = (0.0, 0.0, 0usize, 0usize);
    for g in groups {
        let Some(g) = g else {
            parts.push(None);
            continue;
        };
        let (ob, od, n) = rss_split(g.fit, g.samples, g.mask, reference)?;
        let (sb, sd, _) = rss_split(shared, g.samples, g.mask, reference)?;
        let m = n_params(g.fit);
        own_b += ob;
        own_d += od;
        resid_dof += (2 * n).saturating_sub(m);
        m_own += m;
        parts.push(Some(((ob, od), (sb, sd), m)));
    }
    let with_own = parts.iter().filter(|p| p.is_some()).count();
    // Each direction's variance, the fitted parameters' degrees of freedom
    // shared out in proportion.
    let (s2b, s2d) = if resid_dof > 0 {
        let k = 2.0 / resid_dof as f64;
        (own_b * k, own_d * k)
    } else {
        (f64::NAN, f64::NAN)
    };
    let valid = s2b > 0.0 && s2d > 0.0 && (s2b + s2d).is_finite();
    let terms: Vec<Option<GroupTerm>> = parts
        .iter()
        .map(|p| {
            p.filter(|_| valid)
                .map(|((ob, od), (sb, sd), m)| {
                    // Whitened: each direction by its own variance. The own
                    // fit minimises its RSS: a negative difference is the
                    // solvers' tolerance, or a held scale the shared fit
                    // improves on. A non-finite statistic tests nothing
                    // (`NaN.max(0.0)` would read as perfect agreement).
                    let raw = (sb - ob) / s2b + (sd - od) / s2d;
                    if !raw.is_finite() {
                        return Err(FitError::NonFinite {
                            what: "shared-fit agreement statistic".into(),
                        });
                    }
                    let chi2 = raw.max(0.0);
                    Ok(GroupTerm {
                        chi2,
                        dof: m,
                        p_value: chi2_survival(chi2, m),
                    })
                })
                .transpose()
        })
        .collect::<Result<_, _>>()?;
    let dof = if with_own >= 2 && valid {
        m_own.saturating_sub(n_params(shared))
    } else {
        0
    };
    let chi2: f64 = terms.iter().flatten().map(|t| t.chi2).sum();
    if !chi2.is_finite() {
        return Err(FitError::NonFinite {
            what: "shared-fit agreement statistic".into(),
        });
    }
    Ok(Agreement {
        chi2: if dof > 0 { chi2 } else { 0.0 },
        dof,
        p_value: chi2_survival(chi2, dof),
        residual_sigma_nt: if valid {
            (0.5 * (s2b + s2d)).sqrt()
        } else {
            0.0
        },
        variance_along_nt2: if valid { s2b } else { 0.0 },
        variance_across_nt2: if valid { s2d } else { 0.0 },
        terms,
    })
}

/// The test of a group's **mean** residual against `shared`, for a group
/// the agreement test cannot test (its own fit held its scale, or failed):
/// with `m_B`, `m_D` the means of `δ|B|` and `F·δdip` over its `n` samples
/// selected by `mask`, `χ² = n (m_B² / s²_B + m_D² / s²_D)` on 2 degrees of
/// freedom, the variances those of `test` ([`agreement`]). Under the shared
/// model the means are the noise's, `s/√n`; a field the shared correction
/// leaves unexplained (one fixed in the earth frame at this bearing) moves
/// them. `None` when `test` has no variances (nothing pooled) or `mask`
/// selects nothing.
///
/// Errors: those of [`rss`].
///
/// ```
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// use magfix_fit::joint::{fit_joint, JointOptions};
/// use magfix_fit::shared::{mean_residual_term, Agreement};
/// let r = Reference::new(50_000.0, 60.0)?;
/// let s: Vec<_> = (0..36).map(|k| forward(&TrueAttitude { inc_deg: 50.0, azi_deg: 30.0, gtf_deg: 10.0 * k as f64 }, &r, 1.0)).collect();
/// let fit = fit_joint(&s, None, &r, &JointOptions::default())?;
/// let test = Agreement { chi2: 0.0, dof: 0, p_value: 1.0, residual_sigma_nt: 25.0,
///                        variance_along_nt2: 625.0, variance_across_nt2: 625.0, terms: vec![] };
/// // The same readings with 300 nT added along the field: the mean moves.
/// let moved: Vec<_> = s.iter().map(|x| { let mut y = *x; y.b += y.b.normalize() * 300.0; y }).collect();
/// let t = mean_residual_term(&fit, &moved, &[true; 36], &r, &test)?.unwrap();
/// assert_eq!(t.dof, 2);
/// assert!((t.chi2 - 36.0 * 300.0f64.powi(2) / 625.0).abs() < 1.0, "{t:?}");
/// assert!(mean_residual_term(&fit, &s, &[true; 36], &r, &test)?.unwrap().chi2 < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn mean_residual_term(
    shared: &JointFit,
    samples: &[Sample],
    mask: &[bool],
    reference: &Reference,
    test: &Agreement,
) -> Result<Option<GroupTerm>, FitError> {
    let (s2b, s2d) = (test.variance_along_nt2, test.variance_across_nt2);
    if !(s2b > 0.0 && s2d > 0.0) {
        return Ok(None);
    }
    let (mut mb, mut md, mut n) = (0.0, 0.0, 0usize);
    for r in split_residuals(shared, samples, mask, reference)? {
        let (along, across) = r?;
        mb += along;
        md += across;
        n += 1;
    }
    if n == 0 {
        return Ok(None);
    }
    let nf = n as f64;
    let chi2 = nf * ((mb / nf).powi(2) / s2b + (md / nf).powi(2) / s2d);
    if !chi2.is_finite() {
        return Err(FitError::NonFinite {
            what: "shared-fit residuals".into(),
        });
    }
    Ok(Some(GroupTerm {
        chi2,
        dof: 2,
        p_value: chi2_survival(chi2, 2),
    }))
}
