//! The change-point search of [`AxialChange`]: a step of the axial bias
//! along the stations, located by a two-part fit.

use super::model::MsaProblem;
use super::options::MsaOptions;
use super::report::{AxialChange, MIN_RUN_STATIONS};
use super::solve::{Fitted, msa_impl};
use super::station::Station;
use super::terms::{NP, NT, SZ};
use crate::lm;
use magfix_core::Reference;
use nalgebra::{DMatrix, DVector};

/// Per station of `problem.used`, the bz column's products with the
/// residual and with every column, and the normal matrix, gradient and
/// total sum of squares (prior rows included) at `th`.
pub(super) struct StepSums {
    kz: usize,
    ur: Vec<f64>,
    uj: Vec<[f64; NT]>,
    nm: DMatrix<f64>,
    g: DVector<f64>,
    ss: f64,
}

pub(super) fn step_sums(problem: &MsaProblem<'_>, th: &[f64; NT]) -> Option<StepSums> {
    let p = problem.free.len();
    let kz = problem.free.iter().position(|&f| f == 2)?;
    let n = problem.used.len();
    let mut nm = DMatrix::<f64>::zeros(p, p);
    let mut g = DVector::<f64>::zeros(p);
    let mut ss = 0.0;
    let mut ur = Vec::with_capacity(n);
    let mut uj: Vec<[f64; NT]> = Vec::with_capacity(n);
    let (mut dv, mut dh) = ([0.0; NT], [0.0; NT]);
    for &i in problem.used {
        let (rv, rh) = problem.station(th, &problem.st[i], &mut dv, &mut dh);
        ss += rv * rv + rh * rh;
        let mut row = [0.0; NT];
        for k in 0..p {
            g[k] += dv[k] * rv + dh[k] * rh;
            row[k] = dv[kz] * dv[k] + dh[kz] * dh[k];
            for l in 0..p {
                nm[(k, l)] += dv[k] * dv[l] + dh[k] * dh[l];
            }
        }
        ur.push(dv[kz] * rv + dh[kz] * rh);
        uj.push(row);
    }
    for (k, w, res) in problem.priors(th) {
        ss += res * res;
        g[k] += w * res;
        nm[(k, k)] += w * w;
    }
    ss.is_finite().then_some(StepSums {
        kz,
        ur,
        uj,
        nm,
        g,
        ss,
    })
}

/// The split (position in `used`, at least [`MIN_RUN_STATIONS`] on each
/// side) whose bz step lowers the sum of squares most, linearised:
/// `(position, ΔRSS, δ)`.
pub(super) fn best_step(t: &StepSums) -> Option<(usize, f64, f64)> {
    let n = t.ur.len();
    let p = t.g.len();
    if n < 2 * MIN_RUN_STATIONS {
        return None;
    }
    let ni = lm::spd_inverse(&t.nm)?;
    let nig = &ni * &t.g;
    let (mut s_ur, mut s_uj) = (0.0, DVector::<f64>::zeros(p));
    let mut best: Option<(usize, f64, f64)> = None;
    for left in (1..n).rev() {
        s_ur += t.ur[left];
        for k in 0..p {
            s_uj[k] += t.uj[left][k];
        }
        if left < MIN_RUN_STATIONS || n - left < MIN_RUN_STATIONS {
            continue;
        }
        // uᵀu is the bz entry of uᵀJ.
        let upu = s_uj[t.kz] - s_uj.dot(&(&ni * &s_uj));
        let upr = s_ur - s_uj.dot(&nig);
        if !(upu > 1e-9 * s_uj[t.kz]) {
            continue;
        }
        let d_rss = upr * upr / upu;
        if d_rss.is_finite() && best.is_none_or(|(_, b, _)| d_rss > b) {
            best = Some((left, d_rss, -upr / upu));
        }
    }
    best
}

/// The Gauss–Newton two-part fit with a bz step from position `left` of
/// `used` on: (sum of squares after it, δ, bz before ± σ, bz after ± σ)
/// with σ from `s2 M⁻¹`, `M` the augmented normal matrix.
pub(super) fn step_fit(
    t: &StepSums,
    th: &[f64; NT],
    left: usize,
    dof: usize,
) -> Option<(f64, f64, (f64, f64), (f64, f64))> {
    let p = t.g.len();
    let mut m = DMatrix::<f64>::zeros(p + 1, p + 1);
    m.view_mut((0, 0), (p, p)).copy_from(&t.nm);
    let mut rhs = DVector::<f64>::zeros(p + 1);
    rhs.rows_mut(0, p).copy_from(&t.g);
    for i in left..t.ur.len() {
        for k in 0..p {
            m[(k, p)] += t.uj[i][k];
        }
        rhs[p] += t.ur[i];
    }
    for k in 0..p {
        m[(p, k)] = m[(k, p)];
    }
    m[(p, p)] = m[(t.kz, p)];
    let mi = lm::spd_inverse(&m)?;
    let step = -(&mi * &rhs);
    // The sum of squares of the linearised model after the step.
    let ss = (t.ss + rhs.dot(&step)).max(0.0);
    let s2 = ss / (dof.max(2) - 1) as f64;
    let kz = t.kz;
    let before = th[2] + step[kz];
    let var_b = s2 * mi[(kz, kz)];
    let var_a = s2 * (mi[(kz, kz)] + 2.0 * mi[(kz, p)] + mi[(p, p)]);
    let out = (
        ss,
        step[p],
        (before, var_b.max(0.0).sqrt()),
        (before + step[p], var_a.max(0.0).sqrt()),
    );
    [out.0, out.1, out.2.0, out.2.1, out.3.0, out.3.1]
        .iter()
        .all(|v| v.is_finite())
        .then_some(out)
}

/// The stations with the axial reading shifted by `-delta` from index
/// `from` on (a bz step of `delta` removed; `sz` the axial scale of the
/// correction, which multiplies the reading).
pub(super) fn shifted(stations: &[Station], from: usize, delta: f64, sz: f64) -> Vec<Station> {
    stations
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut s = *s;
            if i >= from {
                s.b.z -= delta * sz;
            }
            s
        })
        .collect()
}

/// Bonferroni threshold of the change-point statistic over `n` splits.
pub(super) fn change_threshold(n: usize) -> f64 {
    (2.0 * (n as f64 / 0.01).ln()).sqrt().max(5.0)
}

/// The change-point search of [`AxialChange`] after a solve.
///
/// 1. A linearised scan at the one-run solution over *every* station
///    (those excluded as outliers too: a change excludes the stations after
///    it when they are few) proposes the split `k` and step `δ`; nothing
///    more is done when its statistic is below the threshold.
/// 2. The stations with the step removed (the axial reading shifted by
///    `δ` from `k` on) are solved with robust exclusion: the stations `U`
///    that fit a two-part model. The one-run solve on `U` against it is a
///    first check of the evidence (step 4 with the step as proposed): a
///    proposal made by outliers, which the robust solves exclude, ends
///    here.
/// 3. On `U`, every split near `k` (coarse steps of 4 within ±32, then
///    single steps within ±4 of the best) is solved with the step removed
///    there and a linearised step refitted on top; the split with the
///    smallest sum of squares is the change.
/// 4. The evidence: the one-run solve on `U` against that two-part fit,
///    `F = ΔRSS / s₂²`; the change is reported when `√F` exceeds the
///    threshold.
pub(super) fn locate_change(
    stations: &[Station],
    reference: &Reference,
    opts: &MsaOptions,
    one: &Fitted,
) -> Option<AxialChange> {
    let n = stations.len();
    let all: Vec<usize> = (0..n).collect();
    let threshold = change_threshold(n);
    let t = step_sums(&one.problem(&all), &one.th)?;
    let p_interf = one.free.iter().filter(|&&f| f < NP).count();
    let dof_all = (2 * n).checked_sub(p_interf)?;
    let (k0, d_rss, delta0) = best_step(&t)?;
    let s2 = (t.ss - d_rss) / (dof_all.max(2) - 1) as f64;
    if !((d_rss / s2.max(f64::MIN_POSITIVE)).sqrt() > threshold) {
        return None;
    }
    let sz = one.th[SZ];
    let (_, f1) = msa_impl(&shifted(stations, k0, delta0, sz), reference, opts, None).ok()?;
    let mut keep = vec![false; n];
    for &u in &f1.used {
        keep[u] = true;
    }
    // The one-run solve on the same stations, and a first check of the
    // evidence with the step as proposed (not yet refined: a lower bound of
    // the refined ΔRSS): a proposal made by outliers, which the robust
    // solves exclude, ends here.
    let (_, f0) = msa_impl(stations, reference, opts, Some(&keep)).ok()?;
    let ss1 = step_sums(&f0.problem(&f0.used), &f0.th)?.ss;
    let evidence = |ss2: f64, dof2: usize| {
        let d_rss = (ss1 - ss2).max(0.0);
        let s2 = ss2 / dof2.max(1) as f64;
        (d_rss, (d_rss / s2.max(f64::MIN_POSITIVE)).sqrt())
    };
    let ss_f1 = step_sums(&f1.problem(&f1.used), &f1.th)?.ss;
    if !(evidence(ss_f1, f1.dof).1 > threshold) {
        return None;
    }
    // Sum of squares of the two-part model split at station `k`.
    let two_part = |k: usize| -> Option<(f64, (f64, f64), (f64, f64), usize)> {
        // The scan around k0 may reach past the last station.
        if k < MIN_RUN_STATIONS || n.saturating_sub(k) < MIN_RUN_STATIONS {
            return None;
        }
        let st = shifted(stations, k, delta0, sz);
        let (_, f) = msa_impl(&st, reference, opts, Some(&keep)).ok()?;
        let left = f.used.iter().position(|&u| u >= k)?;
        let t = step_sums(&f.problem(&f.used), &f.th)?;
        let (ss, _, b, a) = step_fit(&t, &f.th, left, f.dof)?;
        // δ0 was removed from the readings: the step is δ0 plus the refit.
        Some((ss, b, (a.0 + delta0, a.1), f.dof.checked_sub(1)?))
    };
    let mut best: Option<(usize, (f64, (f64, f64), (f64, f64), usize))> = None;
    let consider = |k: usize, best: &mut Option<(usize, _)>| {
        if let Some(r) = two_part(k) {
            if best
                .as_ref()
                .is_none_or(|(_, b): &(usize, (f64, _, _, _))| r.0 < b.0)
            {
                *best = Some((k, r));
            }
        }
    };
    for d in (-32i64..=32).step_by(4) {
        if let Ok(k) = usize::try_from(k0 as i64 + d) {
            consider(k, &mut best);
        }
    }
    let kc = best.as_ref()?.0;
    for d in -4i64..=4 {
        if d % 4 != 0 {
            if let Ok(k) = usize::try_from(kc as i64 + d) {
                consider(k, &mut best);
            }
        }
    }
    let (k, (ss2, before, after, dof2)) = best?;
    let (d_rss, z) = evidence(ss2, dof2);
    (z > threshold && z.is_finite()).then(|| AxialChange {
        first_station: k,
        first_row: stations[k].first_row,
        shift_nt: after.0 - before.0,
        bz_before_nt: before,
        bz_after_nt: after,
        delta_rss_nt2: d_rss,
        z,
        threshold,
    })
}
