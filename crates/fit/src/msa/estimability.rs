//! Estimability of the terms of a solve: the toolface gap, axial
//! sensitivity, VIF and prior-dominance rules of the [module
//! documentation](super#estimability).

use super::options::MsaOptions;
use super::report::{Estimability, Estimate, ReferenceCorrection};
use super::terms::{DD, DF, NP, NT, SZ, is_axial, neutral_text};
use crate::owsg::ReferencePrior;
use magfix_core::Reference;
use nalgebra::DMatrix;

/// Largest circular gap (degrees) between angles; 360 for fewer than two.
pub(super) fn largest_gap_deg(angles: &mut [f64]) -> f64 {
    if angles.len() < 2 {
        return 360.0;
    }
    angles.sort_by(f64::total_cmp);
    let wrap = angles[0] + 360.0 - angles[angles.len() - 1];
    angles.windows(2).map(|w| w[1] - w[0]).fold(wrap, f64::max)
}

/// The fraction of a reference term's prior σ above which the term is
/// *prior-dominated*: `σ_post > σ_prior/√2` means the data add less
/// information than the prior itself.
pub(super) const PRIOR_DOMINATED: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The estimates of the interference terms `0..n_full` of a solve: the
/// value, its 1σ and its estimability by the rules of the [module
/// documentation](super#estimability) (held terms `No`, a singular normal
/// matrix, a low axial sensitivity or a large VIF `PoorlyConditioned`).
#[allow(clippy::too_many_arguments)]
pub(super) fn term_estimates(
    th: &[f64; NT],
    n_full: usize,
    free: &[usize],
    covariance: Option<&DMatrix<f64>>,
    vif: &[f64],
    axial_sensitivity: f64,
    gap: f64,
    opts: &MsaOptions,
) -> Vec<Estimate> {
    let prior = opts.reference_prior;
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
                let sigma = covariance.map(|c| c[(k, k)].sqrt());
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
    est
}

/// The correction of the reference (ΔF, ΔD) of a solve with a reference
/// prior, each term flagged `PoorlyConditioned` when singular or
/// prior-dominated ([`PRIOR_DOMINATED`]).
pub(super) fn reference_correction(
    th: &[f64; NT],
    free: &[usize],
    covariance: Option<&DMatrix<f64>>,
    f_ref: f64,
    reference: &Reference,
    prior: Option<ReferencePrior>,
) -> Option<ReferenceCorrection> {
    prior.map(|pr| {
        let term = |f: usize, sigma_prior: f64, unit: &str| {
            let k = free.iter().position(|&x| x == f);
            let sigma = k.and_then(|k| covariance.map(|c| c[(k, k)].sqrt()));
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
    })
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
}
