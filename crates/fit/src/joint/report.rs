//! The report passes of a fit: the RMS residuals before and after
//! correction.

use super::kernels::{dot_row, fill_block, lanes, zero_tail};
use super::model::JointFit;
use super::points::{BLOCK, LANES, MAXC, Points};
use crate::FitError;
use magfix_core::Reference;

/// `mean[(Bv − Bv,ref)² + (Bh − Bh,ref)²]` of the raw readings (all
/// parameters zero), nT²: [`JointFit::v_before`].
pub(super) fn v_before(pts: &Points, reference: &Reference) -> Result<f64, FitError> {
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

/// The RMS residuals after correction ([`JointFit::rms_bv_nt`] and the
/// three following fields).
pub(super) fn fill_rms(fit: &mut JointFit, pts: &Points, reference: &Reference) {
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
