//! Exact k-th nearest-neighbour distances of a few query points in 2-D, on a
//! uniform grid sized for k (the sampled auto-eps path).
//!
//! For the sampled curve ([`crate::auto_eps_sampled`]) only ~2000 queries run
//! against all n points; building a k-d tree over n points then costs more
//! than the queries. A counting-sorted grid is built in O(n) and each query
//! widens rings of cells until the k-th smallest candidate is closer than any
//! unvisited cell can be, so every distance is exact (tested against brute
//! force, bit for bit).

/// A uniform grid over 2-D points (cells in row-major order, points sorted by
/// cell) for exact k-nearest-neighbour distance queries.
pub(crate) struct Grid {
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
    pub(crate) fn build(points: &[[f64; 2]], k: usize) -> Self {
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
    pub(crate) fn kth_dist2(&self, q: &[f64; 2], k: usize, buf: &mut Vec<f64>) -> f64 {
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

/// Sorted k-distances of every `stride`-th point (input order) against all
/// points. Points finite and non-empty, `1 <= k <= n`.
pub(crate) fn k_distances_strided_2d(points: &[[f64; 2]], k: usize, stride: usize) -> Vec<f64> {
    let grid = Grid::build(points, k);
    let mut buf = Vec::new();
    let mut curve: Vec<f64> = points
        .iter()
        .step_by(stride.max(1))
        .map(|q| grid.kth_dist2(q, k, &mut buf).sqrt())
        .collect();
    curve.sort_unstable_by(f64::total_cmp);
    curve
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn strided_equals_the_kd_tree_on_the_same_queries() {
        let pts = points(5000);
        let all = crate::k_distances(&pts, 9).unwrap();
        let grid = k_distances_strided_2d(&pts, 9, 1);
        assert_eq!(grid, all);
    }
}
