//! The model and objective: the corrected field of a station for a
//! parameter vector, its (Bv, Bh) residuals against the (corrected)
//! reference, their analytic derivatives and the least-squares problem.

use super::terms::{DD, DF, NP, NT, SXY};
use crate::FitError;
use crate::lm::LeastSquaresProblem;
use magfix_core::Vector3;
use nalgebra::{DMatrix, DVector};

/// `S⁻¹ Bm` for the parameters `th` (the field before the bias is removed).
#[inline]
pub(super) fn unscaled(bm: &Vector3<f64>, th: &[f64; NT]) -> Vector3<f64> {
    let (sx, sy, sxy) = (th[3], th[4], th[SXY]);
    if sxy == 0.0 {
        // Diagonal S: exactly the operations of the scale-only model.
        Vector3::new(bm.x / sx, bm.y / sy, bm.z / th[5])
    } else {
        let det = sx * sy - sxy * sxy;
        Vector3::new(
            (sy * bm.x - sxy * bm.y) / det,
            (sx * bm.y - sxy * bm.x) / det,
            bm.z / th[5],
        )
    }
}

/// The corrected field `S⁻¹ Bm − b`.
#[inline]
pub(super) fn corrected(bm: &Vector3<f64>, th: &[f64; NT]) -> Vector3<f64> {
    unscaled(bm, th) - Vector3::new(th[0], th[1], th[2])
}

/// A station ready for the solve.
#[derive(Debug, Clone, Copy)]
pub(super) struct Prepared {
    pub(super) ghat: Vector3<f64>,
    pub(super) bm: Vector3<f64>,
    pub(super) w: f64,
}

/// Bv, Bh and the unit horizontal direction ĥ of a corrected field.
#[inline]
pub(super) fn vh(ghat: &Vector3<f64>, b: &Vector3<f64>) -> (f64, f64, Vector3<f64>) {
    let bv = ghat.dot(b);
    let h = b - bv * ghat;
    let bh = h.norm();
    let hhat = if bh > 0.0 { h / bh } else { Vector3::zeros() };
    (bv, bh, hhat)
}

pub(super) struct MsaProblem<'a> {
    pub(super) st: &'a [Prepared],
    pub(super) used: &'a [usize],
    pub(super) free: &'a [usize],
    pub(super) base: [f64; NT],
    /// The given reference total field, nT.
    pub(super) f_ref: f64,
    /// The given reference dip, radians.
    pub(super) d_ref: f64,
    /// Weights of the prior residuals of ΔF and ΔD: `λ/σ_F` (1/nT · nT) and
    /// `λ/σ_D` (nT per degree), `λ` the noise per sample and component.
    pub(super) prior_w: [f64; 2],
}

/// Bv and Bh of the reference corrected by `th`'s ΔF and ΔD.
#[inline]
pub(super) fn reference_vh(f_ref: f64, d_ref: f64, th: &[f64; NT]) -> (f64, f64) {
    let f = f_ref + th[DF];
    let (sd, cd) = (d_ref + th[DD].to_radians()).sin_cos();
    (f * sd, f * cd)
}

/// Derivative of the corrected field with respect to one parameter.
pub(super) enum Deriv {
    /// Along one tool axis only: (axis, value).
    Axis(usize, f64),
    /// A general vector.
    Vec(Vector3<f64>),
}

/// `∂(S⁻¹ Bm − b)/∂θ_f` at `th`, with `u = S⁻¹ Bm`: `−e_f` for a bias and
/// `−S⁻¹ (∂S/∂θ_f) u` for a term of `S`.
#[inline]
pub(super) fn deriv(f: usize, th: &[f64; NT], bm: &Vector3<f64>, u: &Vector3<f64>) -> Deriv {
    let (sx, sy, sxy) = (th[3], th[4], th[SXY]);
    let det = sx * sy - sxy * sxy;
    // Columns of the x–y block of S⁻¹, times det.
    let cx = Vector3::new(sy, -sxy, 0.0);
    let cy = Vector3::new(-sxy, sx, 0.0);
    match f {
        0..=2 => Deriv::Axis(f, -1.0),
        // Diagonal S (always so without the cross term): −Bm_a / s_a² e_a,
        // the scale-only model's expression.
        3..=5 if f == 5 || sxy == 0.0 => Deriv::Axis(f - 3, -bm[f - 3] / (th[f] * th[f])),
        // ∂S/∂sx = e_x e_xᵀ, ∂S/∂sy = e_y e_yᵀ.
        3 => Deriv::Vec(-cx * (u.x / det)),
        4 => Deriv::Vec(-cy * (u.y / det)),
        // ∂S/∂sxy = e_x e_yᵀ + e_y e_xᵀ.
        _ => Deriv::Vec(-(cx * u.y + cy * u.x) / det),
    }
}

impl MsaProblem<'_> {
    pub(super) fn full(&self, p: &DVector<f64>) -> [f64; NT] {
        let mut th = self.base;
        for (k, &f) in self.free.iter().enumerate() {
            th[f] = p[k];
        }
        th
    }

    /// Residual pair and their gradients w.r.t. the free parameters.
    #[inline]
    pub(super) fn station(
        &self,
        th: &[f64; NT],
        s: &Prepared,
        dv: &mut [f64; NT],
        dh: &mut [f64; NT],
    ) -> (f64, f64) {
        let u = unscaled(&s.bm, th);
        let b = u - Vector3::new(th[0], th[1], th[2]);
        let (bv, bh, hhat) = vh(&s.ghat, &b);
        let fr = self.f_ref + th[DF];
        let (sd, cd) = (self.d_ref + th[DD].to_radians()).sin_cos();
        let sw = s.w.sqrt();
        for (k, &f) in self.free.iter().enumerate() {
            match f {
                // r = √w (Bv − F' sin D', Bh − F' cos D').
                DF => {
                    dv[k] = -sw * sd;
                    dh[k] = -sw * cd;
                }
                DD => {
                    let r = std::f64::consts::PI / 180.0;
                    dv[k] = -sw * fr * cd * r;
                    dh[k] = sw * fr * sd * r;
                }
                _ => match deriv(f, th, &s.bm, &u) {
                    Deriv::Axis(axis, d) => {
                        dv[k] = sw * s.ghat[axis] * d;
                        dh[k] = sw * hhat[axis] * d;
                    }
                    Deriv::Vec(d) => {
                        dv[k] = sw * s.ghat.dot(&d);
                        dh[k] = sw * hhat.dot(&d);
                    }
                },
            }
        }
        (sw * (bv - fr * sd), sw * (bh - fr * cd))
    }

    /// The prior residuals `λ ΔF/σ_F`, `λ ΔD/σ_D` of the free reference
    /// terms: (index among the free parameters, weight, residual).
    pub(super) fn priors<'s>(
        &'s self,
        th: &'s [f64; NT],
    ) -> impl Iterator<Item = (usize, f64, f64)> + 's {
        self.free
            .iter()
            .enumerate()
            .filter(|&(_, &f)| f >= NP)
            .map(move |(k, &f)| {
                let w = self.prior_w[f - NP];
                (k, w, w * th[f])
            })
    }

    pub(super) fn n_prior(&self) -> usize {
        self.free.iter().filter(|&&f| f >= NP).count()
    }
}

impl LeastSquaresProblem for MsaProblem<'_> {
    fn n_params(&self) -> usize {
        self.free.len()
    }
    fn n_residuals(&self) -> usize {
        2 * self.used.len() + self.n_prior()
    }
    fn eval(
        &self,
        p: &DVector<f64>,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<(), FitError> {
        let th = self.full(p);
        let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
        for (i, &u) in self.used.iter().enumerate() {
            let (rv, rh) = self.station(&th, &self.st[u], &mut dv, &mut dh);
            r[2 * i] = rv;
            r[2 * i + 1] = rh;
            for k in 0..self.free.len() {
                j[(2 * i, k)] = dv[k];
                j[(2 * i + 1, k)] = dh[k];
            }
        }
        let base = 2 * self.used.len();
        for (row, (k, w, res)) in self.priors(&th).enumerate() {
            r[base + row] = res;
            for l in 0..self.free.len() {
                j[(base + row, l)] = if l == k { w } else { 0.0 };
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
        let th = self.full(p);
        let n = self.free.len();
        let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
        let mut a = [[0.0; NT]; NT];
        let mut g = [0.0; NT];
        let mut ss = 0.0;
        for &u in self.used {
            let (rv, rh) = self.station(&th, &self.st[u], &mut dv, &mut dh);
            ss += rv * rv + rh * rh;
            for k in 0..n {
                g[k] += dv[k] * rv + dh[k] * rh;
                for l in 0..=k {
                    a[k][l] += dv[k] * dv[l] + dh[k] * dh[l];
                }
            }
        }
        for (k, w, res) in self.priors(&th) {
            ss += res * res;
            g[k] += w * res;
            a[k][k] += w * w;
        }
        for k in 0..n {
            jtr[k] = g[k];
            for l in 0..=k {
                jtj[(k, l)] = a[k][l];
                jtj[(l, k)] = a[k][l];
            }
        }
        if !ss.is_finite() || !g.iter().all(|v| v.is_finite()) {
            return Err(FitError::NonFinite {
                what: "MSA residual".into(),
            });
        }
        Ok(ss)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msa::terms::term_name;
    use magfix_core::{Interference, Matrix3};

    /// The analytic Jacobian of the (Bv, Bh) residuals against central
    /// differences, for all seven terms, with and without a cross term (the
    /// diagonal and the general branch of `deriv`).
    #[test]
    fn jacobian_matches_finite_differences() {
        let st: Vec<Prepared> = (0..5)
            .map(|i| {
                let i = i as f64;
                let g = Vector3::new((0.7 * i).sin(), (1.3 * i + 0.4).cos(), 0.2 + 0.15 * i);
                Prepared {
                    ghat: g / g.norm(),
                    bm: Vector3::new(
                        20_000.0 * (0.9 * i + 1.0).cos(),
                        -15_000.0 + 6_000.0 * i,
                        38_000.0 - 3_000.0 * i,
                    ),
                    w: 1.0 + i,
                }
            })
            .collect();
        let used: Vec<usize> = (0..st.len()).collect();
        let free: Vec<usize> = (0..NT).collect();
        for sxy in [0.0, 0.013] {
            let th = [120.0, -80.0, 700.0, 1.02, 0.97, 1.01, sxy, 140.0, -0.12];
            let pr = MsaProblem {
                st: &st,
                used: &used,
                free: &free,
                base: th,
                f_ref: 48_000.0,
                d_ref: 69.3f64.to_radians(),
                prior_w: [0.3, 200.0],
            };
            for s in &st {
                let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
                pr.station(&th, s, &mut dv, &mut dh);
                for f in 0..NT {
                    // Steps: 1e-3 nT for biases, 1e-7 for the dimensionless
                    // terms. Rounding of ~5e4 nT residuals costs
                    // 2.2e-16 · 5e4 / h (1e-8 nT/nT, 1e-4 nT per unit scale);
                    // truncation h² r''' is smaller still. The derivatives
                    // are O(1) nT/nT and O(5e4) nT per unit scale, so a
                    // relative 1e-6 of max(|d|, 1) is 100× those errors and
                    // far below any real mistake (a wrong sign or factor).
                    // ΔF in nT like a bias; ΔD in degrees (F·π/180 ≈ 840
                    // nT per degree) with the dimensionless terms' step.
                    let h = if f < 3 || f == DF { 1e-3 } else { 1e-7 };
                    let (mut dvp, mut dhp) = ([0.0; NT], [0.0; NT]);
                    let mut tp = th;
                    tp[f] += h;
                    let (vp, hp) = pr.station(&tp, s, &mut dvp, &mut dhp);
                    let mut tm = th;
                    tm[f] -= h;
                    let (vm, hm) = pr.station(&tm, s, &mut dvp, &mut dhp);
                    let (fv, fh) = ((vp - vm) / (2.0 * h), (hp - hm) / (2.0 * h));
                    for (a, n, what) in [(dv[f], fv, "Bv"), (dh[f], fh, "Bh")] {
                        assert!(
                            (a - n).abs() <= 1e-6 * a.abs().max(1.0),
                            "∂{what}/∂{} at sxy {sxy}: analytic {a}, numeric {n}",
                            term_name(f)
                        );
                    }
                }
            }
            // The correction is the core model's inverse.
            let mut m = Matrix3::from_diagonal(&Vector3::new(th[3], th[4], th[5]));
            m[(0, 1)] = sxy;
            m[(1, 0)] = sxy;
            let i = Interference::new(Vector3::new(th[0], th[1], th[2]), m);
            for s in &st {
                let d = (corrected(&s.bm, &th) - i.remove(&s.bm).unwrap()).norm();
                // Two ways of inverting a 2×2 block of 5e4 nT: rounding only.
                assert!(d < 1e-9, "{d}");
            }
        }
    }
}
