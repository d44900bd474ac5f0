//! The solve: preparation of the stations, the outlier exclusion loop
//! around the Levenberg–Marquardt fit, and the report of its result.

use super::estimability::{largest_gap_deg, reference_correction, term_estimates};
use super::model::{MsaProblem, Prepared, corrected, reference_vh, vh};
use super::options::{MsaOptions, validate};
use super::report::{Estimate, FieldResidual, MsaReport, StationResult};
use super::sigma::{HeldTerms, azimuth_sigmas};
use super::station::Station;
use super::terms::{DD, DF, NEUTRAL, NP, NT, SXY, SZ, is_axial, term_name};
use crate::FitError;
use crate::lm::{self};
use magfix_core::{Reference, Vector3, attitude};
use nalgebra::{DMatrix, DVector};

pub(super) fn residual(ghat: &Vector3<f64>, b: &Vector3<f64>, r: &Reference) -> FieldResidual {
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

/// The final state of a solve, for the change-point search.
pub(super) struct Fitted {
    pub(super) prep: Vec<Prepared>,
    pub(super) used: Vec<usize>,
    pub(super) free: Vec<usize>,
    pub(super) th: [f64; NT],
    pub(super) f_ref: f64,
    pub(super) d_ref: f64,
    pub(super) prior_w: [f64; 2],
    pub(super) dof: usize,
}

impl Fitted {
    pub(super) fn problem<'a>(&'a self, used: &'a [usize]) -> MsaProblem<'a> {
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
pub(super) fn msa_impl(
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

    let est = term_estimates(
        &th,
        n_full,
        &free,
        covariance.as_ref(),
        &vif,
        axial_sensitivity,
        gap,
        opts,
    );
    let mut it = est.into_iter();
    let mut next3 = || -> Option<[Estimate; 3]> { Some([it.next()?, it.next()?, it.next()?]) };
    let bias = next3().ok_or_else(|| FitError::InvalidInput("internal: bias terms".into()))?;
    let scale = next3();
    let cross = it.next();

    let reference_correction =
        reference_correction(&th, &free, covariance.as_ref(), f_ref, reference, prior);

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
