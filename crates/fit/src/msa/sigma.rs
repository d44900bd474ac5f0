//! The 1σ of every station's corrected azimuth: the solved terms'
//! covariance, the held terms as consider parameters and the station's
//! own noise.

use super::model::{MsaProblem, Prepared, corrected};
use super::station::Station;
use super::terms::{NP, NT, SZ};
use crate::FitError;
use crate::lm::LeastSquaresProblem;
use magfix_core::Vector3;
use nalgebra::{DMatrix, DVector};

/// Which terms [`azimuth_sigmas`] treats as held for lack of observability.
pub(super) struct HeldTerms<'a> {
    pub(super) n_full: usize,
    pub(super) held: &'a [bool; NP],
    pub(super) prior: bool,
}

/// OWSG 1σ of a term held for lack of observability (the consider prior).
pub(super) fn held_prior(f: usize) -> f64 {
    use crate::owsg::{MBXY_NT, MBZ_NT, MSXY, MSZ};
    match f {
        0 | 1 => MBXY_NT,
        2 => MBZ_NT,
        SZ => MSZ,
        _ => MSXY,
    }
}

/// Signed difference of two azimuths, degrees.
pub(super) fn dazi(a: f64, b: f64) -> f64 {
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
pub(super) fn azimuth_sigmas(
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
