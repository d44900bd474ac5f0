//! Exact k-th nearest-neighbour distances of a few query points in 2-D, on a
//! uniform grid sized for k (the sampled auto-eps path).
//!
//! For the sampled curve ([`crate::auto_eps_sampled`]) only ~2000 queries run
//! against all n points; building a k-d tree over n points then costs more
//! than the queries. A counting-sorted grid is built in O(n) and each query
//! grows a rectangle of cells around its own, one row or column at a time on
//! the side nearest to it, until at least k candidates are closer than any
//! unvisited cell can be, then selects the k-th of those, so every distance is
//! exact (tested against brute force, bit for bit). The termination test only
//! counts; one selection per query (in the common case) is the main cost.

/// Relative allowance on squared lower bounds for the rounding of the
/// computed squared distances (a few ulps; this is ~4500 of them), so that a
/// bound never exceeds the computed distance of a point it bounds.
const REL: f64 = 1.0 - 1e-12;

/// A query that has not finished with `SHRINK_AT * k` candidates buffered
/// selects its k nearest so far, keeps only those, and from then on skips
/// cells and points that cannot come closer (far-out queries get there).
const SHRINK_AT: usize = 4;

/// Test-only counts of the bounded path: shrinks, cells skipped.
#[cfg(test)]
static BOUNDED: [std::sync::atomic::AtomicUsize; 2] = [
    std::sync::atomic::AtomicUsize::new(0),
    std::sync::atomic::AtomicUsize::new(0),
];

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

/// Cell layout without the points: side, counts per axis, and the cell of a
/// point.
#[derive(Clone, Copy)]
struct Layout {
    x0: f64,
    y0: f64,
    h: f64,
    nx: usize,
    ny: usize,
}

impl Layout {
    /// The layout with cell side `h` (doubled until there are at most
    /// 4n + 16 cells).
    fn new(n: usize, origin: [f64; 2], size: [f64; 2], mut h: f64) -> Self {
        let cells = |h: f64| {
            (
                (size[0] / h).floor() as usize + 1,
                (size[1] / h).floor() as usize + 1,
            )
        };
        let (mut nx, mut ny) = cells(h);
        while nx.saturating_mul(ny) > 4 * n + 16 {
            h *= 2.0;
            (nx, ny) = cells(h);
        }
        Self {
            x0: origin[0],
            y0: origin[1],
            h,
            nx,
            ny,
        }
    }

    #[inline(always)]
    fn cell_of(&self, p: &[f64; 2]) -> usize {
        let cx = (((p[0] - self.x0) / self.h) as usize).min(self.nx - 1);
        let cy = (((p[1] - self.y0) / self.h) as usize).min(self.ny - 1);
        cy * self.nx + cx
    }

    /// `start` offsets of the counting sort (cell `c` holds
    /// `start[c]..start[c + 1]`).
    fn offsets(&self, points: &[[f64; 2]]) -> Vec<usize> {
        let mut start = vec![0usize; self.nx * self.ny + 1];
        for p in points {
            start[self.cell_of(p) + 1] += 1;
        }
        for c in 0..self.nx * self.ny {
            start[c + 1] += start[c];
        }
        start
    }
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
        let first = Layout::new(points.len(), [x0, y0], [w, hgt], h);
        let start = first.offsets(points);
        // Mean number of points sharing a point's cell.
        let occupancy = start
            .windows(2)
            .map(|c| ((c[1] - c[0]) as f64).powi(2))
            .sum::<f64>()
            / n;
        let target = (k as f64 / 2.0).max(1.0);
        if occupancy > 2.0 * target {
            let layout = Layout::new(
                points.len(),
                [x0, y0],
                [w, hgt],
                first.h * (target / occupancy).sqrt(),
            );
            let start = layout.offsets(points);
            Self::fill(points, layout, start)
        } else {
            Self::fill(points, first, start)
        }
    }

    /// The points sorted by cell of `layout`, given its offsets.
    fn fill(points: &[[f64; 2]], layout: Layout, start: Vec<usize>) -> Self {
        let mut fill = start.clone();
        let mut sorted = vec![[0.0; 2]; points.len()];
        for p in points {
            let c = layout.cell_of(p);
            sorted[fill[c]] = *p;
            fill[c] += 1;
        }
        let Layout { x0, y0, h, nx, ny } = layout;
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
    /// at `q` itself), exact. Starting from the cell of `q`, a rectangle of
    /// cells grows by one row or column at a time on the side nearest to `q`
    /// until at least `k` candidates are closer than any unvisited cell can
    /// be; the k-th smallest of those is the answer. `f64::INFINITY` if there
    /// are fewer than `k` points, 0 for `k = 0`.
    pub(crate) fn kth_dist2(&self, q: &[f64; 2], k: usize, scratch: &mut Scratch) -> f64 {
        let buf = &mut scratch.d2;
        buf.clear();
        if k == 0 {
            return 0.0;
        }
        let h = self.h;
        let fx = ((q[0] - self.x0) / h).max(0.0);
        let fy = ((q[1] - self.y0) / h).max(0.0);
        let cx = (fx as usize).min(self.nx - 1);
        let cy = (fy as usize).min(self.ny - 1);
        // Slack on positions for the rounding of cell indices and borders
        // (cell indices of the points, the border coordinates, q - border).
        let tol = 1e-9 * h
            + 1e-12
                * (self.x0.abs()
                    + self.y0.abs()
                    + q[0].abs()
                    + q[1].abs()
                    + (self.nx + self.ny) as f64 * h);
        // Only candidates below `bound` can still be among the k nearest
        // (set once the buffer has been cut down to the k nearest so far).
        let mut bound = f64::INFINITY;
        // Visited cells: columns xl..=xh, rows yl..=yh.
        let (mut xl, mut xh, mut yl, mut yh) = (cx, cx, cy, cy);
        self.add_cell(buf, q, cx, cy, bound, tol);
        loop {
            // Distances from q to the sides of the rectangle, less the slack;
            // infinite where no cells lie beyond.
            let side = |open: bool, d: f64| {
                if open {
                    (d - tol).max(0.0)
                } else {
                    f64::INFINITY
                }
            };
            let sides = [
                side(xl > 0, q[0] - (self.x0 + xl as f64 * h)),
                side(xh + 1 < self.nx, self.x0 + (xh + 1) as f64 * h - q[0]),
                side(yl > 0, q[1] - (self.y0 + yl as f64 * h)),
                side(yh + 1 < self.ny, self.y0 + (yh + 1) as f64 * h - q[1]),
            ];
            let (mut nearest, mut reach) = (0, sides[0]);
            for (i, &s) in sides.iter().enumerate().skip(1) {
                if s < reach {
                    (nearest, reach) = (i, s);
                }
            }
            // Every unvisited point is at least `reach` from q.
            let reach2 = reach * reach * REL;
            if buf.len() >= k {
                if reach2 >= bound {
                    // Nothing unvisited can come closer than the k-th so far
                    // (or nothing is unvisited).
                    return select_kth(buf, k);
                }
                if buf.iter().filter(|&&d| d <= reach2).count() >= k {
                    // The k nearest are among these: keep only them.
                    let mut m = 0;
                    for i in 0..buf.len() {
                        let d = buf[i];
                        buf[m] = d;
                        m += usize::from(d <= reach2);
                    }
                    buf.truncate(m);
                    return select_kth(buf, k);
                }
                if buf.len() >= SHRINK_AT * k {
                    #[cfg(test)]
                    BOUNDED[0].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    bound = select_kth(buf, k);
                    buf.truncate(k);
                }
            } else if reach == f64::INFINITY {
                // Every cell visited: fewer than k points.
                return f64::INFINITY;
            }
            match nearest {
                0 => {
                    xl -= 1;
                    for y in yl..=yh {
                        self.add_cell(buf, q, xl, y, bound, tol);
                    }
                }
                1 => {
                    xh += 1;
                    for y in yl..=yh {
                        self.add_cell(buf, q, xh, y, bound, tol);
                    }
                }
                2 => {
                    yl -= 1;
                    for x in xl..=xh {
                        self.add_cell(buf, q, x, yl, bound, tol);
                    }
                }
                _ => {
                    yh += 1;
                    for x in xl..=xh {
                        self.add_cell(buf, q, x, yh, bound, tol);
                    }
                }
            }
        }
    }

    /// Squared distances from `q` to the points of cell (`x`, `y`) that are
    /// below `bound` onto `buf` (the cell is skipped when none can be).
    #[inline(always)]
    fn add_cell(&self, buf: &mut Vec<f64>, q: &[f64; 2], x: usize, y: usize, bound: f64, tol: f64) {
        let c = y * self.nx + x;
        let pts = &self.sorted[self.start[c]..self.start[c + 1]];
        if pts.is_empty() {
            return;
        }
        let d2 = |p: &[f64; 2]| {
            let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
            dx * dx + dy * dy
        };
        if bound == f64::INFINITY {
            buf.extend(pts.iter().map(d2));
            return;
        }
        // Lower bound on the distance from q to the cell, less the slack.
        let gap = |lo: f64, v: f64| ((lo - v).max(v - (lo + self.h)) - tol).max(0.0);
        let gx = gap(self.x0 + x as f64 * self.h, q[0]);
        let gy = gap(self.y0 + y as f64 * self.h, q[1]);
        if (gx * gx + gy * gy) * REL >= bound {
            #[cfg(test)]
            BOUNDED[1].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            return;
        }
        buf.extend(pts.iter().map(d2).filter(|&d| d < bound));
    }
}

/// Reusable buffers of [`Grid::kth_dist2`].
#[derive(Default)]
pub(crate) struct Scratch {
    /// Candidate squared distances.
    d2: Vec<f64>,
}

/// The k-th smallest of `buf` (`1 <= k <= buf.len()`), which it leaves
/// partitioned with the k smallest first.
fn select_kth(buf: &mut [f64], k: usize) -> f64 {
    // Squared distances are never negative or NaN (+0 at the least, +inf at
    // the most), and for those the bit patterns order as the values do
    // (the same order as `f64::total_cmp`, cheaper).
    let (_, kth, _) = buf.select_nth_unstable_by(k - 1, |a, b| a.to_bits().cmp(&b.to_bits()));
    *kth
}

/// Sorted k-distances of every `stride`-th point (input order) against all
/// points. Points finite and non-empty, `1 <= k <= n`.
pub(crate) fn k_distances_strided_2d(points: &[[f64; 2]], k: usize, stride: usize) -> Vec<f64> {
    let grid = Grid::build(points, k);
    let mut scratch = Scratch::default();
    let mut curve: Vec<f64> = points
        .iter()
        .step_by(stride.max(1))
        .map(|q| grid.kth_dist2(q, k, &mut scratch).sqrt())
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
            let mut scratch = Scratch::default();
            for q in pts.iter().step_by(37) {
                let mut d: Vec<f64> = pts
                    .iter()
                    .map(|p| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
                    .collect();
                d.sort_by(f64::total_cmp);
                // Same arithmetic on the same operands: bit-identical.
                assert_eq!(grid.kth_dist2(q, k, &mut scratch), d[k - 1], "k = {k}");
            }
        }
    }

    /// Brute-force k-th smallest squared distance, the same arithmetic on
    /// the same operands as the grid (`1 <= k <= n`).
    fn brute(pts: &[[f64; 2]], q: &[f64; 2], k: usize) -> f64 {
        let mut d: Vec<f64> = pts
            .iter()
            .map(|p| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
            .collect();
        d.sort_by(f64::total_cmp);
        d[k - 1]
    }

    /// Every point as a query, each k: bit-identical to brute force.
    fn assert_exact(pts: &[[f64; 2]], ks: &[usize], case: &str) {
        let mut scratch = Scratch::default();
        for &k in ks {
            let grid = Grid::build(pts, k);
            for q in pts {
                assert_eq!(
                    grid.kth_dist2(q, k, &mut scratch).to_bits(),
                    brute(pts, q, k).to_bits(),
                    "{case}: k = {k}, q = {q:?}"
                );
            }
        }
    }

    #[test]
    fn exact_on_degenerate_layouts() {
        let wave = |i: usize| ((i * 7919) % 1000) as f64 / 1000.0;
        // One point; all points identical (one cell, every distance 0).
        assert_exact(&[[3.0, -4.0]], &[1], "single point");
        assert_exact(&vec![[5.0, 5.0]; 50], &[1, 25, 50], "identical");
        // 90 % exact duplicates plus a scattered rest: ties at 0 and k
        // straddling the tie block.
        let dup: Vec<[f64; 2]> = (0..300)
            .map(|i| {
                if i % 10 == 0 {
                    [100.0 * wave(i), 100.0 * wave(i + 1)]
                } else {
                    [1.0, 2.0]
                }
            })
            .collect();
        assert_exact(&dup, &[1, 7, 269, 270, 271, 300], "duplicates");
        // Collinear: horizontal, vertical (one row or column of cells),
        // diagonal (equal distances on both sides of a point).
        let horiz: Vec<[f64; 2]> = (0..200).map(|i| [i as f64 * 0.5, 7.0]).collect();
        let vert: Vec<[f64; 2]> = (0..200).map(|i| [-7.0, 1e3 * wave(i)]).collect();
        let diag: Vec<[f64; 2]> = (0..200).map(|i| [i as f64, i as f64]).collect();
        for (pts, case) in [
            (&horiz, "horizontal"),
            (&vert, "vertical"),
            (&diag, "diagonal"),
        ] {
            assert_exact(pts, &[1, 2, 3, 70, 199, 200], case);
        }
        // A tight cluster far from the origin: borders near the rounding
        // of the coordinates.
        let far: Vec<[f64; 2]> = (0..200)
            .map(|i| [1e9 + 1e-3 * wave(i), -1e9 + 1e-3 * wave(i + 3)])
            .collect();
        assert_exact(&far, &[1, 10, 200], "offset");
        // Integer lattice: many exact ties at every distance.
        let lattice: Vec<[f64; 2]> = (0..400)
            .map(|i| [(i % 20) as f64, (i / 20) as f64])
            .collect();
        assert_exact(&lattice, &[1, 5, 9, 70, 400], "lattice");
    }

    #[test]
    fn k_outside_one_to_n() {
        let pts = points(100);
        let grid = Grid::build(&pts, 5);
        let mut scratch = Scratch::default();
        assert_eq!(grid.kth_dist2(&pts[3], 0, &mut scratch), 0.0);
        assert_eq!(grid.kth_dist2(&pts[3], 101, &mut scratch), f64::INFINITY);
        assert_eq!(
            grid.kth_dist2(&pts[3], 100, &mut scratch),
            brute(&pts, &pts[3], 100)
        );
    }

    #[test]
    fn far_queries_take_the_bounded_path_exactly() {
        // 2000 points in clusters on a ring of radius ~10 and three far
        // outliers: an outlier's rectangle reaches the ring with far more
        // than SHRINK_AT * k candidates, then bounds the rest.
        let mut pts: Vec<[f64; 2]> = points(5000)
            .into_iter()
            .filter(|p| p[0].hypot(p[1]) > 1400.0)
            .take(2000)
            .map(|p| [p[0] / 150.0, p[1] / 150.0])
            .collect();
        pts.extend([[500.0, 0.0], [0.0, -700.0], [350.0, 350.0]]);
        let before = BOUNDED
            .each_ref()
            .map(|c| c.load(std::sync::atomic::Ordering::Relaxed));
        let mut scratch = Scratch::default();
        for k in [1, 3, 10, 40] {
            let grid = Grid::build(&pts, k);
            for q in pts.iter().rev().step_by(7) {
                assert_eq!(
                    grid.kth_dist2(q, k, &mut scratch).to_bits(),
                    brute(&pts, q, k).to_bits(),
                    "k = {k}, q = {q:?}"
                );
            }
        }
        let after = BOUNDED
            .each_ref()
            .map(|c| c.load(std::sync::atomic::Ordering::Relaxed));
        assert!(after[0] > before[0], "no query shrank its candidates");
        assert!(
            after[1] > before[1],
            "no cell was skipped by its lower bound"
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 48,
            rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x6b67_7269_6400_0001),
            failure_persistence: None,
            ..proptest::test_runner::Config::default()
        })]
        /// Lattice points around a few centres (exact ties at many
        /// distances, clusters, empty cells), scaled: bit-identical to brute
        /// force for every point and any k.
        #[test]
        fn grid_equals_brute_force(
            centres in proptest::collection::vec((-30i32..30, -30i32..30), 1..4),
            offsets in proptest::collection::vec((0usize..4, -6i32..6, -6i32..6), 1..160),
            scale in proptest::sample::select(vec![1e-3, 0.5, 1.0, 37.0]),
            k_frac in 0.0f64..1.0,
        ) {
            let pts: Vec<[f64; 2]> = offsets
                .iter()
                .map(|&(c, x, y)| {
                    let (cx, cy) = centres[c % centres.len()];
                    [(cx * 10 + x) as f64 * scale, (cy * 10 + y) as f64 * scale]
                })
                .collect();
            let k = 1 + ((pts.len() - 1) as f64 * k_frac) as usize;
            let grid = Grid::build(&pts, k);
            let mut scratch = Scratch::default();
            for q in &pts {
                proptest::prop_assert_eq!(
                    grid.kth_dist2(q, k, &mut scratch).to_bits(),
                    brute(&pts, q, k).to_bits()
                );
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
