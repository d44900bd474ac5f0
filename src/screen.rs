//! Stage 1: DBSCAN screening of the raw (Bx, By) samples.

use crate::{EpsChoice, NoiseKind, PipelineError, ScreenSummary};
use magfix_cluster::{
    AUTO_EPS_CURVE_POINTS, ClusterError, Clustering, DEFAULT_MEDIAN_FACTOR, Dbscan, EPS_MAX,
    EPS_MIN, EpsRule, KNEE_CAP_FACTOR, auto_eps, default_min_samples,
};
use magfix_core::SurveyRecord;

/// The screened group: per record, the DBSCAN label and whether it is noise.
///
/// ```
/// use magfix::{screen, EpsChoice};
/// use magfix::core::{forward, Reference, SurveyRecord, TrueAttitude};
/// let r = Reference::new(50_000.0, 60.0).unwrap();
/// let recs: Vec<SurveyRecord> = (0..720)
///     .map(|i| SurveyRecord {
///         row: i,
///         station: Some((i / 10) as u32),
///         md: None,
///         sample: forward(&TrueAttitude { inc_deg: 60.0, azi_deg: 30.0, gtf_deg: 5.0 * (i / 10) as f64 }, &r, 1.0),
///     })
///     .collect();
/// let s = screen("g", &recs, EpsChoice::Fixed(40.0), None)?;
/// assert_eq!(s.summary.n_clusters, 72);
/// assert_eq!(s.summary.n_noise, 0);
/// # Ok::<(), magfix::PipelineError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Screened {
    /// DBSCAN labels per record (−1 noise) and core flags.
    pub clustering: Clustering,
    /// The stage's diagnostics.
    pub summary: ScreenSummary,
}

impl Screened {
    /// Noise kind per record (`Some(Dbscan)` for DBSCAN noise).
    ///
    /// ```
    /// # use magfix::{screen, EpsChoice};
    /// let s = screen("g", &[], EpsChoice::Auto, None).unwrap();
    /// assert!(s.noise_kinds().is_empty());
    /// ```
    pub fn noise_kinds(&self) -> Vec<Option<NoiseKind>> {
        self.clustering
            .labels
            .iter()
            .map(|&l| (l < 0).then_some(NoiseKind::Dbscan))
            .collect()
    }

    /// Inlier mask (`true` = kept).
    ///
    /// ```
    /// # use magfix::{screen, EpsChoice};
    /// let s = screen("g", &[], EpsChoice::Auto, None).unwrap();
    /// assert!(s.inliers().is_empty());
    /// ```
    pub fn inliers(&self) -> Vec<bool> {
        self.clustering.labels.iter().map(|&l| l >= 0).collect()
    }
}

/// Median number of samples per station, when records carry stations.
pub(crate) fn samples_per_station(records: &[SurveyRecord]) -> Option<usize> {
    let max = records.iter().filter_map(|r| r.station).max()?;
    let mut counts = vec![0usize; max as usize + 1];
    for r in records {
        if let Some(s) = r.station {
            counts[s as usize] += 1;
        }
    }
    counts.retain(|&c| c > 0);
    if counts.is_empty() {
        return None;
    }
    let mid = counts.len() / 2;
    let (_, m, _) = counts.select_nth_unstable(mid);
    Some(*m)
}

/// Runs DBSCAN on the raw (Bx, By) of a group.
///
/// `min_samples`: `None` applies `magfix_cluster::default_min_samples` to the
/// median samples per station (half a station's samples, so a station of
/// repeated readings is one cluster while an isolated spike is noise).
/// `eps`: [`EpsChoice::Auto`] uses the knee of the k-distance curve.
///
/// ```
/// use magfix::{screen, EpsChoice};
/// assert!(screen("g", &[], EpsChoice::Fixed(-1.0), None).is_err());
/// ```
pub fn screen(
    group: &str,
    records: &[SurveyRecord],
    eps: EpsChoice,
    min_samples: Option<usize>,
) -> Result<Screened, PipelineError> {
    let refused = |why: String| PipelineError::Refused {
        group: group.to_string(),
        why,
    };
    let sps = samples_per_station(records);
    let (min_samples, min_samples_rule) = match min_samples {
        Some(k) => (k, "given".to_string()),
        None => {
            let k = default_min_samples(sps, 2);
            let rule = match sps {
                Some(n) if n >= 2 => format!("half the median samples per station ({n})"),
                _ => "2 × dimension (no repeated samples per station)".to_string(),
            };
            (k, rule)
        }
    };
    let points: Vec<[f64; 2]> = records
        .iter()
        .map(|r| [r.sample.b.x, r.sample.b.y])
        .collect();
    // A fixed eps is checked even when there is nothing to cluster (an
    // invalid option is an error whatever the data).
    if let EpsChoice::Fixed(e) = eps {
        Dbscan::new(e, min_samples.max(1)).map_err(|e| refused(format!("DBSCAN: {e}")))?;
    }
    if points.is_empty() {
        let clustering = Clustering {
            labels: Vec::new(),
            core: Vec::new(),
            n_clusters: 0,
        };
        let summary = ScreenSummary {
            eps_nt: 0.0,
            eps_rule: "no samples".to_string(),
            min_samples,
            min_samples_rule,
            n_clusters: 0,
            n_noise: 0,
            k_distance_curve: Vec::new(),
        };
        return Ok(Screened {
            clustering,
            summary,
        });
    }
    if points.len() < min_samples {
        return Err(refused(format!(
            "{} samples are too few for DBSCAN with min_samples {min_samples}",
            points.len()
        )));
    }
    let (eps_nt, eps_rule, curve) = match eps {
        EpsChoice::Fixed(e) => (e, "fixed".to_string(), Vec::new()),
        EpsChoice::Auto if points.len() > AUTO_EPS_MAX_QUERIES => {
            let a = sampled_auto_eps(&points, min_samples)
                .map_err(|e| refused(format!("auto eps: {e}")))?;
            let rule = format!(
                "auto: {DEFAULT_MEDIAN_FACTOR} × the median {min_samples}-distance ({:.3} nT)",
                a.median
            );
            (a.eps, rule, a.curve)
        }
        EpsChoice::Auto => {
            let a =
                auto_eps(&points, min_samples).map_err(|e| refused(format!("auto eps: {e}")))?;
            let n = points.len().max(1) as f64;
            let curve = a.curve.iter().map(|&(i, d)| [i as f64 / n, d]).collect();
            let rule = match a.rule {
                EpsRule::MedianMultiple(f) => {
                    format!(
                        "auto: {f} × the median {}-distance ({:.3} nT)",
                        a.k, a.median
                    )
                }
                EpsRule::Knee => format!("auto: knee of the {}-distance curve", a.k),
            };
            (a.eps, rule, curve)
        }
    };
    let db = Dbscan::new(eps_nt, min_samples).map_err(|e| refused(format!("DBSCAN: {e}")))?;
    let clustering = db
        .fit(&points)
        .map_err(|e| refused(format!("DBSCAN: {e}")))?;
    let summary = ScreenSummary {
        eps_nt,
        eps_rule,
        min_samples,
        min_samples_rule,
        n_clusters: clustering.n_clusters,
        n_noise: clustering.n_noise(),
        k_distance_curve: curve,
    };
    Ok(Screened {
        clustering,
        summary,
    })
}

/// Largest number of query points of the auto-eps k-distance curve.
///
/// Groups up to this size use `magfix_cluster::auto_eps` unchanged (every
/// point's k-distance). Larger groups compute the *exact* k-distance (against
/// all points of the group) of an evenly strided, deterministic subset of
/// this many points: the rule only needs the curve's median, whose relative
/// standard error from 2048 draws is about 1.25·CV/√2048 ≈ 1.4 % for a
/// k-distance coefficient of variation CV ≤ 0.5, small next to the ×4 margin
/// of the rule. This caps the cost of the curve (k-NN with k = min_samples,
/// typically 70) at O(2048 · k) instead of O(n · k) per group.
const AUTO_EPS_MAX_QUERIES: usize = 2048;

/// The auto-eps result on a strided subset of query points.
struct SampledEps {
    eps: f64,
    median: f64,
    /// `[fraction of query points, k-distance nT]`, subsampled for plotting.
    curve: Vec<[f64; 2]>,
}

/// `magfix_cluster::auto_eps` (the default median-multiple rule) with the
/// k-distance curve taken over every `s`-th point, `s = ⌈n / 2048⌉`; each
/// k-distance is exact against all `n` points (uniform-grid search).
fn sampled_auto_eps(points: &[[f64; 2]], k: usize) -> Result<SampledEps, ClusterError> {
    if k == 0 {
        return Err(ClusterError::InvalidMinSamples);
    }
    if points.len() > magfix_cluster::MAX_POINTS {
        return Err(ClusterError::TooManyPoints {
            n: points.len(),
            max: magfix_cluster::MAX_POINTS,
        });
    }
    if points.len() < k {
        return Err(ClusterError::KTooLarge { k, n: points.len() });
    }
    for (index, p) in points.iter().enumerate() {
        for (axis, &value) in p.iter().enumerate() {
            if !value.is_finite() {
                return Err(ClusterError::NonFinite { index, axis, value });
            }
        }
    }
    let stride = points.len().div_ceil(AUTO_EPS_MAX_QUERIES);
    let grid = Grid::build(points, k);
    let mut buf = Vec::new();
    let mut curve: Vec<f64> = points
        .iter()
        .step_by(stride)
        .map(|q| grid.kth_dist2(q, k, &mut buf).sqrt())
        .collect();
    curve.sort_unstable_by(f64::total_cmp);
    let n = curve.len();
    let median = if n % 2 == 1 {
        curve[n / 2]
    } else {
        0.5 * (curve[n / 2 - 1] + curve[n / 2])
    };
    let mut base = median;
    if base <= 0.0 {
        // Smallest positive k-distance, if any (as magfix_cluster does).
        base = curve[curve.partition_point(|&v| v <= 0.0).min(n - 1)];
    }
    let eps = if base <= 0.0 {
        EPS_MIN
    } else {
        (DEFAULT_MEDIAN_FACTOR * base).clamp(EPS_MIN, EPS_MAX)
    };
    // Knee of the capped curve, kept in the plotted subsample as magfix_cluster does.
    let cap = curve.partition_point(|&v| v <= KNEE_CAP_FACTOR * median);
    let cap = if median > 0.0 { cap.max(3).min(n) } else { n };
    let knee = kneedle(&curve[..cap]);
    let idx: Vec<usize> = if n <= AUTO_EPS_CURVE_POINTS {
        (0..n).collect()
    } else {
        let m = AUTO_EPS_CURVE_POINTS - 1;
        let mut v: Vec<usize> = (0..m).map(|j| j * (n - 1) / (m - 1)).collect();
        v.push(knee.min(n - 1));
        v.sort_unstable();
        v.dedup();
        v
    };
    let nf = n as f64;
    let curve = idx.into_iter().map(|i| [i as f64 / nf, curve[i]]).collect();
    Ok(SampledEps { eps, median, curve })
}

/// Index of the knee of an ascending curve (largest distance below the chord
/// in normalised coordinates), as `magfix_cluster`'s rule.
fn kneedle(curve: &[f64]) -> usize {
    let n = curve.len();
    if n < 3 {
        return n.saturating_sub(1);
    }
    let (y0, y1) = (curve[0], curve[n - 1]);
    let span = y1 - y0;
    if span <= 0.0 {
        return n - 1;
    }
    let (mut best, mut best_v) = (0usize, f64::NEG_INFINITY);
    let inv_x = 1.0 / (n - 1) as f64;
    for (i, &y) in curve.iter().enumerate() {
        let v = i as f64 * inv_x - (y - y0) / span;
        if v > best_v {
            best_v = v;
            best = i;
        }
    }
    best
}

/// A uniform grid over 2-D points (cells in row-major order, points sorted by
/// cell) for exact k-nearest-neighbour distance queries.
struct Grid {
    x0: f64,
    y0: f64,
    /// Cell side.
    h: f64,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c + 1]` indexes `sorted` for cell `c`.
    start: Vec<usize>,
    /// The points sorted by cell.
    sorted: Vec<[f64; 2]>,
}

impl Grid {
    /// Cells sized for about `k / 2` points in the cell of a typical point
    /// (first sized for a uniform spread, then refined once from the actual
    /// occupancy, as clustered data fill few cells), at most ~4n cells.
    /// Points must be finite and non-empty.
    fn build(points: &[[f64; 2]], k: usize) -> Self {
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for p in points {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
        let n = points.len() as f64;
        let (w, hgt) = ((x1 - x0).max(0.0), (y1 - y0).max(0.0));
        let area = (w * hgt).max(w.max(hgt).powi(2) / n);
        let mut h = (area * k as f64 / n).sqrt();
        if !(h.is_finite() && h > 0.0) {
            h = 1.0;
        }
        let grid = Self::with_cell(points, [x0, y0], [w, hgt], h);
        // Mean number of points sharing a point's cell.
        let occupancy = grid
            .start
            .windows(2)
            .map(|c| ((c[1] - c[0]) as f64).powi(2))
            .sum::<f64>()
            / n;
        let target = (k as f64 / 2.0).max(1.0);
        if occupancy > 2.0 * target {
            Self::with_cell(
                points,
                [x0, y0],
                [w, hgt],
                grid.h * (target / occupancy).sqrt(),
            )
        } else {
            grid
        }
    }

    /// The grid with cell side `h` (doubled until there are at most 4n + 16 cells).
    fn with_cell(points: &[[f64; 2]], origin: [f64; 2], size: [f64; 2], mut h: f64) -> Self {
        let [x0, y0] = origin;
        let cells = |h: f64| {
            (
                (size[0] / h).floor() as usize + 1,
                (size[1] / h).floor() as usize + 1,
            )
        };
        let (mut nx, mut ny) = cells(h);
        while nx.saturating_mul(ny) > 4 * points.len() + 16 {
            h *= 2.0;
            (nx, ny) = cells(h);
        }
        let cell_of = |p: &[f64; 2]| {
            let cx = (((p[0] - x0) / h) as usize).min(nx - 1);
            let cy = (((p[1] - y0) / h) as usize).min(ny - 1);
            cy * nx + cx
        };
        let mut start = vec![0usize; nx * ny + 1];
        for p in points {
            start[cell_of(p) + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut sorted = vec![[0.0; 2]; points.len()];
        for p in points {
            let c = cell_of(p);
            sorted[fill[c]] = *p;
            fill[c] += 1;
        }
        Self {
            x0,
            y0,
            h,
            nx,
            ny,
            start,
            sorted,
        }
    }

    /// Squared distance from `q` to its k-th nearest point (counting a point
    /// at `q` itself), exact: rings of cells are added until the k-th
    /// smallest candidate is closer than any unvisited cell can be.
    fn kth_dist2(&self, q: &[f64; 2], k: usize, buf: &mut Vec<f64>) -> f64 {
        buf.clear();
        let fx = ((q[0] - self.x0) / self.h).max(0.0);
        let fy = ((q[1] - self.y0) / self.h).max(0.0);
        let cx = (fx as usize).min(self.nx - 1);
        let cy = (fy as usize).min(self.ny - 1);
        // Distance from q to the border of its own cell.
        let mx =
            (q[0] - (self.x0 + cx as f64 * self.h)).min(self.x0 + (cx + 1) as f64 * self.h - q[0]);
        let my =
            (q[1] - (self.y0 + cy as f64 * self.h)).min(self.y0 + (cy + 1) as f64 * self.h - q[1]);
        // Less a hair for the rounding of the cell index against the border.
        let margin = (mx.min(my) - 1e-9 * self.h).max(0.0);
        let max_r = self.nx.max(self.ny);
        let add_cell = |buf: &mut Vec<f64>, x: usize, y: usize| {
            let c = y * self.nx + x;
            for p in &self.sorted[self.start[c]..self.start[c + 1]] {
                let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
                buf.push(dx * dx + dy * dy);
            }
        };
        for r in 0..=max_r {
            let (xl, xh) = (cx as isize - r as isize, cx + r);
            let (yl, yh) = (cy as isize - r as isize, cy + r);
            for y in yl.max(0) as usize..=yh.min(self.ny - 1) {
                let on_edge_row = y as isize == yl || y == yh;
                if on_edge_row {
                    for x in xl.max(0) as usize..=xh.min(self.nx - 1) {
                        add_cell(buf, x, y);
                    }
                } else {
                    if xl >= 0 {
                        add_cell(buf, xl as usize, y);
                    }
                    if xh < self.nx && r > 0 {
                        add_cell(buf, xh, y);
                    }
                }
            }
            if buf.len() >= k {
                let (_, kth, _) = buf.select_nth_unstable_by(k - 1, f64::total_cmp);
                let kth = *kth;
                let reach = r as f64 * self.h + margin;
                if kth <= reach * reach || r == max_r {
                    return kth;
                }
            }
        }
        // Unreachable for 1 <= k <= n (the last ring covers the grid).
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::{RotationSpec, simulate_rotation};

    /// Deterministic scattered points: clusters on a ring plus a uniform
    /// background and exact duplicates (ties at distance 0).
    fn points(n: usize) -> Vec<[f64; 2]> {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut u = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|i| match i % 5 {
                0 => [4000.0 * u() - 2000.0, 4000.0 * u() - 2000.0],
                1 => [7.0, -3.0],
                _ => {
                    let a = (i % 36) as f64 * 10f64.to_radians();
                    [1500.0 * a.cos() + 30.0 * u(), 1500.0 * a.sin() + 30.0 * u()]
                }
            })
            .collect()
    }

    #[test]
    fn grid_kth_distance_is_exact() {
        let pts = points(3000);
        for k in [1, 2, 7, 70, 3000] {
            let grid = Grid::build(&pts, k);
            let mut buf = Vec::new();
            for q in pts.iter().step_by(37) {
                let mut d: Vec<f64> = pts
                    .iter()
                    .map(|p| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
                    .collect();
                d.sort_by(f64::total_cmp);
                // Same arithmetic on the same operands: bit-identical.
                assert_eq!(grid.kth_dist2(q, k, &mut buf), d[k - 1], "k = {k}");
            }
        }
    }

    #[test]
    fn sampled_eps_matches_the_full_rule_on_a_large_group() {
        let spec = RotationSpec {
            azimuths_deg: vec![40.0],
            samples_per_station: 140,
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&spec, 3).unwrap();
        let pts: Vec<[f64; 2]> = sim
            .rows
            .iter()
            .map(|r| [r.reading.b.x, r.reading.b.y])
            .collect();
        assert!(pts.len() > AUTO_EPS_MAX_QUERIES);
        let full = auto_eps(&pts, 70).unwrap();
        let part = sampled_auto_eps(&pts, 70).unwrap();
        // The median of 2048 of the 10 080 k-distances: relative standard
        // error ≈ 1.4 % (see AUTO_EPS_MAX_QUERIES); 5 % is > 3σ.
        let rel = (part.eps / full.eps - 1.0).abs();
        assert!(
            rel < 0.05,
            "sampled eps {} vs full {} ({rel:.4})",
            part.eps,
            full.eps
        );
        // And the screening they give: the same samples flagged as noise
        // but for a handful at the margin (the spikes are 800–4000 nT off,
        // far outside either eps; clean samples sit well inside both).
        let noise = |eps: f64| {
            Dbscan::new(eps, 70)
                .unwrap()
                .fit(&pts)
                .unwrap()
                .labels
                .iter()
                .map(|&l| l < 0)
                .collect::<Vec<_>>()
        };
        let (a, b) = (noise(full.eps), noise(part.eps));
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        eprintln!(
            "eps {} vs {}: {differ} of {} noise flags differ, {} noise",
            part.eps,
            full.eps,
            pts.len(),
            a.iter().filter(|&&x| x).count()
        );
        assert!(differ <= pts.len() / 1000, "{differ} noise flags differ");
        assert!(part.curve.len() <= AUTO_EPS_CURVE_POINTS + 1);
        assert!(
            part.curve
                .windows(2)
                .all(|w| w[0][0] < w[1][0] && w[0][1] <= w[1][1])
        );
    }

    #[test]
    fn sampled_eps_rejects_bad_input() {
        assert!(matches!(
            sampled_auto_eps(&[[0.0, 0.0]; 3], 0),
            Err(ClusterError::InvalidMinSamples)
        ));
        assert!(matches!(
            sampled_auto_eps(&[[0.0, 0.0]; 3], 4),
            Err(ClusterError::KTooLarge { .. })
        ));
        let mut p = vec![[0.0, 0.0]; 5];
        p[3][1] = f64::NAN;
        assert!(matches!(
            sampled_auto_eps(&p, 2),
            Err(ClusterError::NonFinite {
                index: 3,
                axis: 1,
                ..
            })
        ));
        // All points identical: degenerate, eps at its floor.
        assert_eq!(sampled_auto_eps(&[[1.0, 1.0]; 50], 5).unwrap().eps, EPS_MIN);
    }
}
