//! Uniform-grid DBSCAN (exact), the engine behind [`crate::Dbscan::fit`].
//!
//! # Layout
//! * Cell side `s = eps / sqrt(D) * (1 - 1e-5)`: the cell diagonal is strictly
//!   below `eps`, so two points in the same cell are always neighbours (with a
//!   margin far larger than every rounding error involved, see [`Layout`]).
//!   Consequences: a cell holding `>= min_samples` points is all core without a
//!   single distance evaluation, and the core points of one cell are always in
//!   one cluster.
//! * Any two points within `eps` lie within `r = 2` cells of each other per
//!   axis, so the stencil is the `5^D` block around a cell. With cells sorted
//!   lexicographically by their integer coordinates, the block is `5^(D-1)`
//!   *runs* of consecutive cells (the last axis varies fastest), hence
//!   `5^(D-1)` contiguous ranges of the cell-sorted point array; the runs are
//!   found by monotone pointers while the cells are visited in order
//!   ([`Cursor`]), so no hash map and no dense array sized by the extent.
//! * Points are ordered by cell with an LSD radix sort of packed
//!   `(cell key, index)` words (stable: within a cell the input order is kept).
//!
//! # Pathological eps
//! If `extent / eps` would exceed `2^28` cells per axis (`2^20` in 3-D), the cell
//! side is enlarged to `extent / 2^28`, the stencil shrinks to `r = 1` if the
//! side reaches `eps`, and the same-cell shortcut is switched off (every pair is
//! tested); cell keys always fit a `u64`. A huge eps puts everything in one
//! cell: then `O(n)` if that cell has `>= min_samples` points.

#![allow(clippy::needless_range_loop)] // index loops over parallel arrays read better here

use crate::{ClusterError, Clustering};

/// Relative shrink of the cell side below `eps / sqrt(D)`.
const MARGIN: f64 = 1e-5;

/// Largest number of cells along one axis.
const fn max_cells_per_axis(d: usize) -> u64 {
    if d <= 2 { 1 << 28 } else { 1 << (60 / d) }
}

/// Number of bits needed to represent `x` (0 for 0).
fn bit_len(x: u64) -> u32 {
    64 - x.leading_zeros()
}

/// Validates finiteness and returns the bounding box `(lo, hi)`.
pub(crate) fn bounding_box<const D: usize>(
    points: &[[f64; D]],
) -> Result<([f64; D], [f64; D]), ClusterError> {
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    for (index, p) in points.iter().enumerate() {
        for axis in 0..D {
            let v = p[axis];
            if !v.is_finite() {
                return Err(ClusterError::NonFinite {
                    index,
                    axis,
                    value: v,
                });
            }
            lo[axis] = lo[axis].min(v);
            hi[axis] = hi[axis].max(v);
        }
    }
    Ok((lo, hi))
}

/// Squared Euclidean distance, summed over axes in order (the same operation
/// order as scikit-learn's KD-/ball-tree and linfa's `sq_l2_dist`).
#[inline(always)]
pub(crate) fn dist2<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        let t = a[d] - b[d];
        s += t * t;
    }
    s
}

/// Mapping from coordinates to integer cell coordinates and keys.
///
/// Rounding: `q = (x - lo) * (1/s)` has a relative error below `4·2^-53`, i.e. at
/// most `2^28 · 4.5e-16 < 1.2e-7` cells. The stencil radius is chosen with a
/// `1e-6` relative margin and the same-cell shortcut requires the cell diagonal
/// to be below `eps / (1 + 1e-6)`; both margins exceed these errors, so grid
/// decisions agree with the exact predicate `dist2 <= eps * eps`.
#[derive(Debug, Clone)]
pub(crate) struct Layout<const D: usize> {
    lo: [f64; D],
    scale: [f64; D],
    half: [bool; D],
    n: [u64; D],
    stride: [u64; D],
    r: [i64; D],
    /// Points sharing a cell are guaranteed neighbours.
    pub(crate) shortcut: bool,
    total: u64,
}

impl<const D: usize> Layout<D> {
    pub(crate) fn new(lo: [f64; D], hi: [f64; D], eps: f64) -> Self {
        let max = max_cells_per_axis(D);
        let s0 = eps / (D as f64).sqrt() * (1.0 - MARGIN);
        let mut scale = [0.0; D];
        let mut half = [false; D];
        let mut n = [1u64; D];
        let mut r = [1i64; D];
        let mut diag2 = 0.0;
        for d in 0..D {
            // Extent without overflow: halve first (exact for normal numbers).
            let half_extent = hi[d] * 0.5 - lo[d] * 0.5;
            let s_clamp = half_extent * (2.0 / max as f64);
            let s = s0.max(s_clamp).max(f64::MIN_POSITIVE);
            diag2 += s * s;
            let inv = 1.0 / s;
            half[d] = !(hi[d] - lo[d]).is_finite();
            scale[d] = if half[d] { 2.0 * inv } else { inv };
            // eps/s <= sqrt(3)/(1-MARGIN) < 2, so r is 1 or 2.
            r[d] = ((eps * inv * (1.0 + 1e-6)).floor() as i64 + 1).clamp(1, 2);
        }
        let mut layout = Layout {
            lo,
            scale,
            half,
            n: [u64::MAX; D],
            stride: [0; D],
            r,
            shortcut: diag2.sqrt() * (1.0 + 1e-6) <= eps,
            total: 0,
        };
        for d in 0..D {
            n[d] = layout.raw_coord(d, hi[d]).min(max + 1) + 1;
        }
        let mut stride = [0u64; D];
        let mut acc = 1u64;
        for d in (0..D).rev() {
            stride[d] = acc;
            acc = acc.saturating_mul(n[d]);
        }
        layout.n = n;
        layout.stride = stride;
        layout.total = acc;
        layout
    }

    #[inline(always)]
    fn raw_coord(&self, d: usize, x: f64) -> u64 {
        let q = if self.half[d] {
            (x * 0.5 - self.lo[d] * 0.5) * self.scale[d]
        } else {
            (x - self.lo[d]) * self.scale[d]
        };
        // q >= 0; `as` saturates (and maps NaN to 0): never panics.
        q as u64
    }

    #[inline(always)]
    fn key(&self, p: &[f64; D]) -> u64 {
        let mut k = 0u64;
        for d in 0..D {
            let c = self.raw_coord(d, p[d]).min(self.n[d] - 1);
            k += c * self.stride[d];
        }
        k
    }

    #[inline]
    fn decode(&self, mut key: u64) -> [i64; D] {
        let mut c = [0i64; D];
        for d in 0..D {
            c[d] = (key / self.stride[d]) as i64;
            key %= self.stride[d];
        }
        c
    }

    /// Stencil offsets over the first `D-1` axes, nearest first.
    fn offsets(&self) -> Vec<[i64; D]> {
        let mut out: Vec<[i64; D]> = vec![[0; D]];
        for d in 0..D.saturating_sub(1) {
            let mut next = Vec::with_capacity(out.len() * (2 * self.r[d] as usize + 1));
            for o in &out {
                for v in -self.r[d]..=self.r[d] {
                    let mut o2 = *o;
                    o2[d] = v;
                    next.push(o2);
                }
            }
            out = next;
        }
        out.sort_by_key(|o| (o.iter().map(|v| v * v).sum::<i64>(), *o));
        out
    }
}

/// Points sorted by cell, and the cell table.
pub(crate) struct Grid<const D: usize> {
    layout: Layout<D>,
    /// Points in cell order.
    pts: Vec<[f64; D]>,
    /// Input index of each sorted point.
    orig: Vec<u32>,
    /// `cell_start[c]..cell_start[c+1]` are the points of cell `c`.
    cell_start: Vec<u32>,
    /// Sorted, distinct keys of the non-empty cells.
    cell_key: Vec<u64>,
    /// Integer coordinates of each cell.
    cell_coord: Vec<[i64; D]>,
    /// Bounding box of each cell's points (tight, from the data).
    cell_box: Vec<[[f64; D]; 2]>,
    offsets: Vec<[i64; D]>,
}

/// LSD radix sort of `data` on bits `shift..shift+bits` (stable).
pub(crate) fn radix_sort(data: &mut Vec<u64>, shift: u32, bits: u32) {
    if bits == 0 || data.len() < 2 {
        return;
    }
    if data.len() < 1024 {
        // Whole-word sort: ties broken by the low (index) bits = stable order.
        data.sort_unstable();
        return;
    }
    const MAX_DIGIT: u32 = 11;
    let passes = bits.div_ceil(MAX_DIGIT);
    let width = bits.div_ceil(passes);
    let buckets = 1usize << width;
    let mask = (buckets - 1) as u64;
    let mut hist = vec![0usize; buckets * passes as usize];
    for &v in data.iter() {
        for p in 0..passes as usize {
            let digit = ((v >> (shift + p as u32 * width)) & mask) as usize;
            hist[p * buckets + digit] += 1;
        }
    }
    let n = data.len();
    let mut buf = vec![0u64; n];
    for p in 0..passes as usize {
        let h = &mut hist[p * buckets..(p + 1) * buckets];
        if h.contains(&n) {
            continue; // every key has the same digit: the pass is the identity
        }
        let mut sum = 0;
        for c in h.iter_mut() {
            let t = *c;
            *c = sum;
            sum += t;
        }
        let sh = shift + p as u32 * width;
        for &v in data.iter() {
            let digit = ((v >> sh) & mask) as usize;
            buf[h[digit]] = v;
            h[digit] += 1;
        }
        std::mem::swap(data, &mut buf);
    }
}

impl<const D: usize> Grid<D> {
    /// Builds the grid. `points` must be non-empty, finite, with `lo`/`hi` its box.
    pub(crate) fn build(points: &[[f64; D]], lo: [f64; D], hi: [f64; D], eps: f64) -> Self {
        let layout = Layout::new(lo, hi, eps);
        let n = points.len();
        let idx_bits = bit_len(n as u64 - 1);
        let key_bits = bit_len(layout.total - 1);
        let (pts, orig, cell_start, cell_key);
        if idx_bits + key_bits <= 64 {
            let mut packed: Vec<u64> = points
                .iter()
                .enumerate()
                .map(|(i, p)| (layout.key(p) << idx_bits) | i as u64)
                .collect();
            radix_sort(&mut packed, idx_bits, key_bits);
            let mask = if idx_bits == 0 {
                0
            } else {
                u64::MAX >> (64 - idx_bits)
            };
            let o: Vec<u32> = packed.iter().map(|&v| (v & mask) as u32).collect();
            let ps: Vec<[f64; D]> = o.iter().map(|&id| points[id as usize]).collect();
            let mut cs = Vec::new();
            let mut ck = Vec::new();
            let mut prev = u64::MAX;
            for (i, &v) in packed.iter().enumerate() {
                let key = v >> idx_bits;
                if key != prev {
                    prev = key;
                    ck.push(key);
                    cs.push(i as u32);
                }
            }
            cs.push(n as u32);
            (pts, orig, cell_start, cell_key) = (ps, o, cs, ck);
        } else {
            // Only for > 2^36 cells with > 2^28 points: plain comparison sort.
            let mut pairs: Vec<(u64, u32)> = points
                .iter()
                .enumerate()
                .map(|(i, p)| (layout.key(p), i as u32))
                .collect();
            pairs.sort_unstable();
            let mut o = Vec::with_capacity(n);
            let mut ps = Vec::with_capacity(n);
            let mut cs = Vec::new();
            let mut ck = Vec::new();
            for (i, &(key, id)) in pairs.iter().enumerate() {
                if ck.last() != Some(&key) {
                    ck.push(key);
                    cs.push(i as u32);
                }
                o.push(id);
                ps.push(points[id as usize]);
            }
            cs.push(n as u32);
            (pts, orig, cell_start, cell_key) = (ps, o, cs, ck);
        }
        let offsets = layout.offsets();
        let cell_coord = cell_key.iter().map(|&k| layout.decode(k)).collect();
        let cell_box = (0..cell_key.len())
            .map(|c| points_box(&pts[cell_start[c] as usize..cell_start[c + 1] as usize]))
            .collect();
        Grid {
            layout,
            pts,
            orig,
            cell_start,
            cell_key,
            cell_coord,
            cell_box,
            offsets,
        }
    }

    fn n_cells(&self) -> usize {
        self.cell_key.len()
    }

    #[inline(always)]
    fn cell_range(&self, c: usize) -> (usize, usize) {
        (self.cell_start[c] as usize, self.cell_start[c + 1] as usize)
    }
}

/// Tight bounding box `[lo, hi]` of a non-empty slice.
fn points_box<const D: usize>(pts: &[[f64; D]]) -> [[f64; D]; 2] {
    let mut b = [[f64::INFINITY; D], [f64::NEG_INFINITY; D]];
    for p in pts {
        for d in 0..D {
            b[0][d] = b[0][d].min(p[d]);
            b[1][d] = b[1][d].max(p[d]);
        }
    }
    b
}

/// Smallest squared distance from `p` to the box (0 inside). Never larger than
/// `dist2(p, q)` for a `q` in the box, in floating point too (subtraction and
/// squaring are monotone), so pruning with it is exact.
#[inline(always)]
fn box_min_d2<const D: usize>(p: &[f64; D], b: &[[f64; D]; 2]) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        let t = if p[d] < b[0][d] {
            b[0][d] - p[d]
        } else if p[d] > b[1][d] {
            p[d] - b[1][d]
        } else {
            0.0
        };
        s += t * t;
    }
    s
}

/// Largest squared distance from `p` to a point of the box; never smaller than
/// `dist2(p, q)` for a `q` in the box (same monotonicity argument).
#[inline(always)]
fn box_max_d2<const D: usize>(p: &[f64; D], b: &[[f64; D]; 2]) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        let t = (p[d] - b[0][d]).max(b[1][d] - p[d]);
        s += t * t;
    }
    s
}

/// Smallest squared distance between two boxes (lower bound, exact as above).
#[inline(always)]
fn box_box_min_d2<const D: usize>(a: &[[f64; D]; 2], b: &[[f64; D]; 2]) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        let t = (b[0][d] - a[1][d]).max(a[0][d] - b[1][d]).max(0.0);
        s += t * t;
    }
    s
}

/// Yields, for cells visited in increasing order, the stencil as runs of
/// consecutive cell indices `[lo, hi)`. Each pointer only moves forward, so a
/// full sweep over all cells costs `O(n_cells · 5^(D-1))`.
struct Cursor {
    lo: Vec<usize>,
    hi: Vec<usize>,
    runs: Vec<(usize, usize)>,
}

impl Cursor {
    fn new(nruns: usize) -> Self {
        Cursor {
            lo: vec![0; nruns],
            hi: vec![0; nruns],
            runs: vec![(0, 0); nruns],
        }
    }

    /// Computes the runs of cell `c`; `c` must not decrease between calls.
    fn compute<const D: usize>(&mut self, g: &Grid<D>, c: usize) -> &[(usize, usize)] {
        let l = &g.layout;
        let cc = g.cell_coord[c];
        let last = D - 1;
        let keys = &g.cell_key;
        for (j, o) in g.offsets.iter().enumerate() {
            let mut base = 0u64;
            let mut ok = true;
            for d in 0..last {
                let v = cc[d] + o[d];
                if v < 0 || v as u64 >= l.n[d] {
                    ok = false;
                    break;
                }
                base += v as u64 * l.stride[d];
            }
            if !ok {
                self.runs[j] = (0, 0);
                continue;
            }
            let k_lo = base + (cc[last] - l.r[last]).max(0) as u64;
            let k_hi = base + ((cc[last] + l.r[last]) as u64).min(l.n[last] - 1);
            let mut a = self.lo[j];
            while a < keys.len() && keys[a] < k_lo {
                a += 1;
            }
            let mut b = self.hi[j].max(a);
            while b < keys.len() && keys[b] <= k_hi {
                b += 1;
            }
            self.lo[j] = a;
            self.hi[j] = b;
            self.runs[j] = (a, b);
        }
        &self.runs
    }
}

/// Union-find root with path halving.
#[inline]
fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let g = parent[parent[x as usize] as usize];
        parent[x as usize] = g;
        x = g;
    }
    x
}

/// Links two roots, the smaller index becoming the root (deterministic).
#[inline]
fn link(parent: &mut [u32], a: u32, b: u32) {
    if a < b {
        parent[b as usize] = a;
    } else {
        parent[a as usize] = b;
    }
}

/// Does any point of `a` lie within `eps` of any point of `b`? (early exit)
#[inline]
fn any_pair_within<const D: usize>(
    a: &[[f64; D]],
    b: &[[f64; D]],
    b_box: &[[f64; D]; 2],
    eps2: f64,
) -> bool {
    a.iter()
        .any(|p| box_min_d2(p, b_box) <= eps2 && b.iter().any(|q| dist2(p, q) <= eps2))
}

/// Neighbour count of `p` (in cell `c`, of `size` points), stopping at
/// `min_samples`. Whole cells are skipped when their box is out of reach and
/// counted in bulk when the box lies entirely within eps.
#[inline]
fn count_neighbours<const D: usize>(
    g: &Grid<D>,
    runs: &[(usize, usize)],
    c: usize,
    p: &[f64; D],
    eps2: f64,
    min_samples: usize,
) -> usize {
    let shortcut = g.layout.shortcut;
    let (a, b) = g.cell_range(c);
    let mut count = if shortcut { b - a } else { 0 };
    for &(clo, chi) in runs {
        for c2 in clo..chi {
            if shortcut && c2 == c {
                continue;
            }
            let bx = &g.cell_box[c2];
            if box_min_d2(p, bx) > eps2 {
                continue;
            }
            let (s, e) = g.cell_range(c2);
            if box_max_d2(p, bx) <= eps2 {
                count += e - s;
            } else {
                for q in &g.pts[s..e] {
                    if dist2(p, q) <= eps2 {
                        count += 1;
                        if count >= min_samples {
                            return count;
                        }
                    }
                }
            }
            if count >= min_samples {
                return count;
            }
        }
    }
    count
}

/// Exact DBSCAN with sklearn semantics; `points` must be non-empty and finite,
/// `eps` and `min_samples` validated, `n <= u32::MAX`.
pub(crate) fn dbscan<const D: usize>(
    points: &[[f64; D]],
    lo: [f64; D],
    hi: [f64; D],
    eps: f64,
    min_samples: usize,
) -> Clustering {
    let mut g = Grid::build(points, lo, hi, eps);
    let n = points.len();
    let eps2 = eps * eps;
    let shortcut = g.layout.shortcut;
    let ncells = g.n_cells();
    let nruns = g.offsets.len();
    let last = D - 1;

    // 1. Core flags by counting, and within each cell the core points moved
    //    first (their relative order kept): cell c's cores are the first
    //    ncore[c] points of the cell. Reordering a finished cell does not affect
    //    later counts, which only depend on each cell's set of points.
    let mut ncore = vec![0u32; ncells];
    let mut flags: Vec<bool> = Vec::new();
    let mut cur = Cursor::new(nruns);
    for c in 0..ncells {
        let (a, b) = g.cell_range(c);
        if shortcut && b - a >= min_samples {
            ncore[c] = (b - a) as u32;
            continue;
        }
        let runs = cur.compute(&g, c);
        flags.clear();
        for i in a..b {
            flags.push(count_neighbours(&g, runs, c, &g.pts[i], eps2, min_samples) >= min_samples);
        }
        let mut w = a;
        for (k, &f) in flags.iter().enumerate() {
            if f {
                g.pts.swap(a + k, w);
                g.orig.swap(a + k, w);
                w += 1;
            }
        }
        ncore[c] = (w - a) as u32;
    }
    let core_box: Vec<[[f64; D]; 2]> = (0..ncells)
        .map(|c| {
            let (a, b) = g.cell_range(c);
            let k = ncore[c] as usize;
            if k == b - a {
                g.cell_box[c]
            } else if k > 0 {
                points_box(&g.pts[a..a + k])
            } else {
                [[0.0; D]; 2]
            }
        })
        .collect();

    // 2. Connected components of core points by union-find. With the same-cell
    //    shortcut the core points of a cell are one set, so the units are
    //    cells; otherwise single points. Pass 0 joins cells adjacent in the
    //    grid (their boxes touch, so a connecting pair is found almost at
    //    once); pass 1 the rest of the stencil, mostly already joined by then.
    let n_units = if shortcut { ncells } else { n };
    let mut parent: Vec<u32> = (0..n_units as u32).collect();
    for pass in 0..2 {
        let mut cur = Cursor::new(nruns);
        for c in 0..ncells {
            if ncore[c] == 0 {
                continue;
            }
            let a = g.cell_start[c] as usize;
            let ea = a + ncore[c] as usize;
            let c_last = g.cell_coord[c][last];
            let runs = cur.compute(&g, c);
            for (j, &(clo, chi)) in runs.iter().enumerate() {
                let o = &g.offsets[j];
                let near_prefix = (0..last).all(|d| o[d].abs() <= 1);
                if pass == 0 && !near_prefix {
                    continue;
                }
                let first = if shortcut { clo.max(c + 1) } else { clo.max(c) };
                for c2 in first..chi {
                    if ncore[c2] == 0 {
                        continue;
                    }
                    let dl = (g.cell_coord[c2][last] - c_last).abs();
                    if (near_prefix && dl <= 1) != (pass == 0) {
                        continue;
                    }
                    if box_box_min_d2(&core_box[c], &core_box[c2]) > eps2 {
                        continue;
                    }
                    let b = g.cell_start[c2] as usize;
                    let eb = b + ncore[c2] as usize;
                    if shortcut {
                        let ra = find(&mut parent, c as u32);
                        let rb = find(&mut parent, c2 as u32);
                        if ra != rb
                            && any_pair_within(&g.pts[a..ea], &g.pts[b..eb], &core_box[c2], eps2)
                        {
                            link(&mut parent, ra, rb);
                        }
                    } else {
                        for i in a..ea {
                            let start = if c2 == c { i + 1 } else { b };
                            for j in start..eb {
                                if dist2(&g.pts[i], &g.pts[j]) <= eps2 {
                                    let ri = find(&mut parent, i as u32);
                                    let rj = find(&mut parent, j as u32);
                                    if ri != rj {
                                        link(&mut parent, ri, rj);
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    // 3. Cluster ids in order of each component's smallest input index of a
    //    core point (= the order in which sklearn's outer loop seeds them).
    //    `ulab` first holds that minimum at root units, then the id.
    const NONE: u32 = u32::MAX;
    let unit = |c: usize, i: usize| if shortcut { c } else { i };
    let mut ulab = vec![NONE; n_units];
    for c in 0..ncells {
        let a = g.cell_start[c] as usize;
        let cores = a..a + ncore[c] as usize;
        if shortcut {
            if let Some(m) = g.orig[cores].iter().min() {
                let r = find(&mut parent, c as u32) as usize;
                ulab[r] = ulab[r].min(*m);
            }
        } else {
            for i in cores {
                let r = find(&mut parent, i as u32) as usize;
                ulab[r] = ulab[r].min(g.orig[i]);
            }
        }
    }
    let mut roots: Vec<(u32, u32)> = Vec::new();
    for c in 0..ncells {
        let a = g.cell_start[c] as usize;
        let units = if shortcut {
            c..c + (ncore[c] > 0) as usize
        } else {
            a..a + ncore[c] as usize
        };
        for u in units {
            if parent[u] == u as u32 {
                roots.push((ulab[u], u as u32));
            }
        }
    }
    roots.sort_unstable();
    let n_clusters = roots.len();
    for (id, &(_, r)) in roots.iter().enumerate() {
        ulab[r as usize] = id as u32;
    }
    for c in 0..ncells {
        let a = g.cell_start[c] as usize;
        let units = if shortcut {
            c..c + (ncore[c] > 0) as usize
        } else {
            a..a + ncore[c] as usize
        };
        for u in units {
            if parent[u] != u as u32 {
                let r = find(&mut parent, u as u32) as usize;
                ulab[u] = ulab[r];
            }
        }
    }
    drop(parent);

    // 4. Output. Core points: their component's id. Border points: the
    //    smallest id among core neighbours, which is the first cluster
    //    sklearn's expansion reaches them with. Noise: -1.
    let mut labels = vec![-1i32; n];
    let mut core = vec![false; n];
    let mut cur = Cursor::new(nruns);
    for c in 0..ncells {
        let (a, b) = g.cell_range(c);
        let nc = ncore[c] as usize;
        for i in a..a + nc {
            let o = g.orig[i] as usize;
            labels[o] = ulab[unit(c, i)] as i32;
            core[o] = true;
        }
        if a + nc == b {
            continue;
        }
        let runs = cur.compute(&g, c);
        for i in a + nc..b {
            let p = &g.pts[i];
            let mut best = if shortcut && nc > 0 { ulab[c] } else { NONE };
            for &(clo, chi) in runs {
                for c2 in clo..chi {
                    let k = ncore[c2] as usize;
                    if k == 0 || (shortcut && c2 == c) {
                        continue;
                    }
                    if (shortcut && ulab[c2] >= best) || box_min_d2(p, &core_box[c2]) > eps2 {
                        continue;
                    }
                    let s = g.cell_start[c2] as usize;
                    if shortcut {
                        if g.pts[s..s + k].iter().any(|q| dist2(p, q) <= eps2) {
                            best = ulab[c2];
                        }
                    } else {
                        for j in s..s + k {
                            if ulab[j] < best && dist2(p, &g.pts[j]) <= eps2 {
                                best = ulab[j];
                            }
                        }
                    }
                }
            }
            if best != NONE {
                labels[g.orig[i] as usize] = best as i32;
            }
        }
    }
    Clustering {
        labels,
        core,
        n_clusters,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radix_sort_matches_std_sort() {
        let mut x: u64 = 99;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            x
        };
        for (n, bits) in [(10usize, 64u32), (5000, 64), (5000, 22), (3000, 7)] {
            let mask = if bits == 64 {
                u64::MAX
            } else {
                (1u64 << bits) - 1
            };
            // Low 12 bits constant: exercises the skipped (identity) passes.
            let v: Vec<u64> = (0..n).map(|_| (next() & mask) | 0xabc).collect();
            let mut a = v.clone();
            radix_sort(&mut a, 0, bits);
            let mut b = v;
            b.sort_unstable();
            assert_eq!(a, b, "n {n} bits {bits}");
        }
    }

    #[test]
    fn layout_shortcut_and_stencil() {
        // Normal eps: cell diagonal below eps, stencil radius 2.
        let l = Layout::<2>::new([0.0, 0.0], [100.0, 100.0], 1.0);
        assert!(l.shortcut);
        assert_eq!(l.r, [2, 2]);
        // Tiny eps: clamped grid, no shortcut, stencil radius 1.
        let l = Layout::<2>::new([0.0, 0.0], [1e12, 1e12], 1e-3);
        assert!(!l.shortcut);
        assert_eq!(l.r, [1, 1]);
        assert!(l.total <= (max_cells_per_axis(2) + 2).pow(2));
        // Overflowing extent.
        let l = Layout::<2>::new([-f64::MAX, 0.0], [f64::MAX, 0.0], 1.0);
        assert!(l.half[0] && !l.half[1]);
        assert_eq!(l.key(&[f64::MAX, 0.0]) / l.stride[0], l.n[0] - 1);
    }
}
