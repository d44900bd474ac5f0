//! The least-squares problem of the joint fit, with its normal equations
//! from the blocked kernels.

use super::kernels::*;
use super::points::{BLOCK, Gram, LANES, MAXC, Point, Points};
use crate::FitError;
use crate::lm::LeastSquaresProblem;
use magfix_core::Reference;
use nalgebra::{DMatrix, DVector};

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
pub(super) struct Problem<'a> {
    pub(super) pts: &'a Points,
    pub(super) n: usize,
    pub(super) bv_ref: f64,
    pub(super) bh_ref: f64,
    pub(super) scale: f64,
    pub(super) fixed_iso: Option<f64>,
    /// `Σ col(ĝ) col(ĝ)ᵀ` in the solver's parameters (`n_params()` square
    /// block used).
    pub(super) jtj_v: [[f64; 6]; 6],
}

impl<'a> Problem<'a> {
    pub(super) fn new(pts: &'a Points, reference: &Reference, fixed_iso: Option<f64>) -> Self {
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
    pub(super) fn gravity_gram<const NP: usize>(&self) -> [[f64; 6]; 6] {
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
    pub(super) fn expand(&self, p: &DVector<f64>) -> [f64; 6] {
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
    pub(super) fn reduce(&self, j: &[f64; 6]) -> [f64; 6] {
        match self.fixed_iso {
            None => reduce_to::<6>(j),
            Some(_) => reduce_to::<5>(j),
        }
    }

    /// Residuals (Bv, Bh) and their gradients (full parameters).
    #[inline]
    pub(super) fn row(&self, s: &Point, p: &[f64; 6]) -> ([f64; 2], [[f64; 6]; 2]) {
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
    pub(super) fn accumulate<const NP: usize>(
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
