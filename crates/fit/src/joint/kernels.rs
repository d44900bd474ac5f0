//! The blocked normal-equation kernels: gradient rows of a block of
//! samples and their lane-split Gram sums (fixed summation order).

use super::points::{BLOCK, Chunk, Cols, Gram, LANES, MAXC};

/// `∂B/∂p · u` for the six full parameters: `∂B/∂p` is −e_x, −e_y, −e_z,
/// (mx,0,0)/F, (my,mx,0)/F, (0,my,0)/F (`k = 1/F`).
#[inline(always)]
pub(super) fn grad(u: &[f64; 3], m: &[f64; 3], k: f64) -> [f64; 6] {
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
pub(super) fn reduce_to<const NP: usize>(j: &[f64; 6]) -> [f64; 6] {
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
pub(super) fn sample_row(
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
pub(super) fn fill_block<const NP: usize>(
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
#[inline]
pub(super) fn zero_tail(cols: &mut Cols, nc: usize, valid: usize) {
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
pub(super) fn dot_row<const R: usize>(
    x: &[f64; BLOCK],
    ys: &[[f64; BLOCK]],
    acc: &mut [[f64; LANES]],
) {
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
#[inline]
pub(super) fn dot_cols(
    x: &[f64; BLOCK],
    cols: &[[f64; BLOCK]],
    nc: usize,
    acc: &mut [[f64; LANES]],
) {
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
#[inline]
pub(super) fn gram_upper(cols: &Cols, nc: usize, acc: &mut Gram) {
    for k in 0..nc.min(MAXC) {
        dot_cols(&cols[k], &cols[k..], nc - k, &mut acc[k][k..]);
    }
}

/// The sum of a lane-split partial sum.
#[inline(always)]
pub(super) fn lanes(a: &[f64; LANES]) -> f64 {
    let (lo, hi) = a.split_at(LANES / 2);
    lo.iter().sum::<f64>() + hi.iter().sum::<f64>()
}
