//! Exact k-nearest-neighbour distances (all points against all points).
//!
//! Why not a uniform grid here: DBSCAN's grid has a natural cell size (eps),
//! k-NN has none. Rotation-test data mix dense stations (thousands of samples
//! within ~100 nT) with outliers spread over ~40 000 nT, a density ratio of
//! ~10^5: any single cell size is either far too coarse for the stations
//! (thousands of candidates per query) or far too fine for the outliers
//! (millions of empty cells to walk). A balanced k-d tree adapts to density.
//!
//! Tree: implicit complete binary tree over a permuted copy of the points,
//! split at the index median of the widest axis, leaves of at most
//! [`LEAF`] points, tight bounding boxes per node. Queries walk near-child
//! first with a fixed-size max-heap of the k best squared distances; a node is
//! pruned when its box distance is `>=` the current k-th best (exact: box
//! distances never exceed point distances in floating point, since subtraction
//! and squaring are monotone). Build `O(n log n)`, query typically
//! `O(log n + k)`; no allocation per query.

use crate::grid::dist2;

/// Maximum points per leaf.
const LEAF: usize = 16;

/// Search stack entry: node, point range, level, box distance bound.
type Entry = (usize, usize, usize, u32, f64);

pub(crate) struct KdTree<const D: usize> {
    pts: Vec<[f64; D]>,
    lo: Vec<[f64; D]>,
    hi: Vec<[f64; D]>,
    /// Point range `[start, end)` of each node.
    range: Vec<(u32, u32)>,
    depth: u32,
}

impl<const D: usize> KdTree<D> {
    /// Builds the tree (points non-empty and finite).
    pub(crate) fn build(points: &[[f64; D]]) -> Self {
        let n = points.len();
        let mut depth = 0u32;
        while n.div_ceil(1usize << depth) > LEAF {
            depth += 1;
        }
        let nnodes = (1usize << (depth + 1)) - 1;
        let mut t = KdTree {
            pts: points.to_vec(),
            lo: vec![[0.0; D]; nnodes],
            hi: vec![[0.0; D]; nnodes],
            range: vec![(0, 0); nnodes],
            depth,
        };
        let (lo, hi) = bbox(&t.pts);
        t.build_node(0, 0, n, 0, lo, hi);
        t
    }

    /// `(lo_est, hi_est)`: a box containing the range (parent box cut at the
    /// split), only used to choose the split axis.
    fn build_node(
        &mut self,
        node: usize,
        start: usize,
        end: usize,
        level: u32,
        lo_est: [f64; D],
        hi_est: [f64; D],
    ) {
        self.range[node] = (start as u32, end as u32);
        if level == self.depth {
            let (lo, hi) = bbox(&self.pts[start..end]);
            self.lo[node] = lo;
            self.hi[node] = hi;
            return;
        }
        let mut axis = 0;
        let mut w = f64::NEG_INFINITY;
        for d in 0..D {
            // Halved difference: no overflow for any finite input.
            let wd = hi_est[d] * 0.5 - lo_est[d] * 0.5;
            if wd > w {
                w = wd;
                axis = d;
            }
        }
        let mid = start + (end - start) / 2;
        let split = {
            let slice = &mut self.pts[start..end];
            if mid > start && mid < end {
                slice.select_nth_unstable_by(mid - start, |a, b| a[axis].total_cmp(&b[axis]));
                slice[mid - start][axis]
            } else {
                lo_est[axis]
            }
        };
        let (mut hl, mut lr) = (hi_est, lo_est);
        hl[axis] = split;
        lr[axis] = split;
        self.build_node(2 * node + 1, start, mid, level + 1, lo_est, hl);
        self.build_node(2 * node + 2, mid, end, level + 1, lr, hi_est);
        let (l, r) = (2 * node + 1, 2 * node + 2);
        for d in 0..D {
            self.lo[node][d] = self.lo[l][d].min(self.lo[r][d]);
            self.hi[node][d] = self.hi[l][d].max(self.hi[r][d]);
        }
    }

    /// Squared distance from `q` to the box of `node` (0 inside).
    #[inline(always)]
    fn box_dist2(&self, node: usize, q: &[f64; D]) -> f64 {
        let (lo, hi) = (&self.lo[node], &self.hi[node]);
        let mut s = 0.0;
        for d in 0..D {
            let t = if q[d] < lo[d] {
                lo[d] - q[d]
            } else if q[d] > hi[d] {
                q[d] - hi[d]
            } else {
                0.0
            };
            s += t * t;
        }
        s
    }

    /// Squared distance from every indexed point to its k-th nearest indexed
    /// point (the point itself is the first), in tree order. `1 <= k <= n`.
    ///
    /// Bottom-up search: scan the query's own leaf, then climb towards the
    /// root, searching each sibling subtree (top-down, pruned) whose box is
    /// closer than the current k-th distance, and stop climbing as soon as the
    /// ball of that radius lies inside the current node's box (every point
    /// outside the node is then at least that far, see the module notes).
    #[cfg(test)]
    pub(crate) fn kth_dist2_all(&self, k: usize) -> Vec<f64> {
        self.kth_dist2_strided(k, 1)
    }

    /// [`Self::kth_dist2_all`] for every `stride`-th point in tree order only
    /// (a deterministic, spatially even subset; `stride >= 1`). Each distance
    /// is still exact against all indexed points.
    pub(crate) fn kth_dist2_strided(&self, k: usize, stride: usize) -> Vec<f64> {
        let stride = stride.max(1);
        let first_leaf = (1usize << self.depth) - 1;
        let leaves = first_leaf..2 * first_leaf + 1;
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            // Independent queries: chunks of leaves in parallel, results
            // concatenated in leaf order (deterministic).
            const CHUNK: usize = 64;
            if self.pts.len() >= 8 * CHUNK * LEAF {
                let starts: Vec<usize> = leaves.clone().step_by(CHUNK).collect();
                let parts: Vec<Vec<f64>> = starts
                    .par_iter()
                    .map(|&s| self.kth_dist2_leaves(k, s..(s + CHUNK).min(leaves.end), stride))
                    .collect();
                return parts.concat();
            }
        }
        self.kth_dist2_leaves(k, leaves, stride)
    }

    /// k-th distances of the points of a range of leaves, in order.
    fn kth_dist2_leaves(
        &self,
        k: usize,
        leaves: std::ops::Range<usize>,
        stride: usize,
    ) -> Vec<f64> {
        let mut out = Vec::new();
        let mut best = KBest::new(k);
        let mut stack: Vec<Entry> = Vec::with_capacity(64);
        for leaf in leaves {
            let (ls, le) = self.range[leaf];
            let (ls, le) = (ls as usize, le as usize);
            let leaf_pts = &self.pts[ls..le];
            for (j, q) in leaf_pts.iter().enumerate() {
                if (ls + j) % stride != 0 {
                    continue;
                }
                best.reset();
                best.offer_leaf(q, leaf_pts);
                let mut node = leaf;
                let mut level = self.depth;
                while node != 0 && !self.ball_inside(node, q, best.worst()) {
                    let sib = if node % 2 == 1 { node + 1 } else { node - 1 };
                    if self.box_dist2(sib, q) < best.worst() {
                        let (s, e) = self.range[sib];
                        stack.clear();
                        stack.push((sib, s as usize, e as usize, level, 0.0));
                        self.search(q, &mut best, &mut stack);
                    }
                    node = (node - 1) / 2;
                    level -= 1;
                }
                out.push(best.worst());
            }
        }
        out
    }

    /// Is the ball around `q` (inside the box of `node`) of squared radius
    /// `r2` contained in that box? Exact in floating point (monotonicity).
    #[inline(always)]
    fn ball_inside(&self, node: usize, q: &[f64; D], r2: f64) -> bool {
        let (lo, hi) = (&self.lo[node], &self.hi[node]);
        (0..D).all(|d| {
            let a = q[d] - lo[d];
            let b = hi[d] - q[d];
            a * a >= r2 && b * b >= r2
        })
    }

    /// Top-down pruned search of the subtrees on `stack`.
    #[inline]
    fn search(&self, q: &[f64; D], best: &mut KBest, stack: &mut Vec<Entry>) {
        while let Some((node, start, end, level, bound)) = stack.pop() {
            if bound >= best.worst() {
                continue;
            }
            if level == self.depth {
                best.offer_leaf(q, &self.pts[start..end]);
                continue;
            }
            let mid = start + (end - start) / 2;
            let (l, r) = (2 * node + 1, 2 * node + 2);
            let (dl, dr) = (self.box_dist2(l, q), self.box_dist2(r, q));
            // Push the farther child first so the nearer one is visited first;
            // a child is dropped when it cannot hold a closer point.
            let (near, far) = if dl <= dr {
                ((l, start, mid, dl), (r, mid, end, dr))
            } else {
                ((r, mid, end, dr), (l, start, mid, dl))
            };
            if far.3 < best.worst() {
                stack.push((far.0, far.1, far.2, level + 1, far.3));
            }
            if near.3 < best.worst() {
                stack.push((near.0, near.1, near.2, level + 1, near.3));
            }
        }
    }
}

/// The k smallest values offered so far (initially k infinities); `worst()`
/// is the k-th smallest, cached. Small k: a sorted array with insertion from
/// the end (candidates arrive roughly nearest-first, so shifts are short);
/// large k: a binary max-heap.
struct KBest {
    v: Vec<f64>,
    worst: f64,
    heap: bool,
}

/// Largest k handled by the sorted-array representation.
const SORTED_MAX_K: usize = 32;

impl KBest {
    fn new(k: usize) -> Self {
        KBest {
            v: vec![f64::INFINITY; k],
            worst: f64::INFINITY,
            heap: k > SORTED_MAX_K,
        }
    }

    #[inline(always)]
    fn reset(&mut self) {
        self.v.fill(f64::INFINITY);
        self.worst = f64::INFINITY;
    }

    #[inline(always)]
    fn worst(&self) -> f64 {
        self.worst
    }

    /// Offers the distances from `q` to every point of a leaf: computed into
    /// a buffer first (vectorisable), then offered.
    #[inline(always)]
    fn offer_leaf<const D: usize>(&mut self, q: &[f64; D], pts: &[[f64; D]]) {
        let mut buf = [0.0f64; LEAF];
        for chunk in pts.chunks(LEAF) {
            let m = chunk.len();
            for (b, p) in buf[..m].iter_mut().zip(chunk) {
                *b = dist2(q, p);
            }
            for &d in &buf[..m] {
                self.offer(d);
            }
        }
    }

    #[inline(always)]
    fn offer(&mut self, d: f64) {
        if d < self.worst {
            if self.heap {
                heap_replace_top(&mut self.v, d);
                self.worst = self.v[0];
            } else {
                let v = &mut self.v[..];
                let mut j = v.len() - 1;
                while j > 0 && v[j - 1] > d {
                    v[j] = v[j - 1];
                    j -= 1;
                }
                v[j] = d;
                self.worst = v[v.len() - 1];
            }
        }
    }
}

/// Replaces the maximum of a binary max-heap and restores the heap property.
#[inline]
fn heap_replace_top(h: &mut [f64], v: f64) {
    let n = h.len();
    let mut i = 0;
    loop {
        let l = 2 * i + 1;
        if l >= n {
            break;
        }
        let r = l + 1;
        let c = if r < n && h[r] > h[l] { r } else { l };
        if h[c] <= v {
            break;
        }
        h[i] = h[c];
        i = c;
    }
    h[i] = v;
}

fn bbox<const D: usize>(pts: &[[f64; D]]) -> ([f64; D], [f64; D]) {
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    for p in pts {
        for d in 0..D {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The parallel path (taken from 8192 points on) must equal the
    /// sequential one exactly: same tree, same queries, order preserved.
    #[test]
    fn parallel_equals_sequential() {
        let n = 20_000;
        // Deterministic pseudo-random cloud (LCG), clustered on a coarse lattice.
        let mut x: u64 = 12345;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|i| [(i % 37) as f64 * 100.0 + next() * 30.0, next() * 50.0])
            .collect();
        let t = KdTree::build(&pts);
        let first_leaf = (1usize << t.depth) - 1;
        for k in [1usize, 7] {
            let seq = t.kth_dist2_leaves(k, first_leaf..2 * first_leaf + 1, 1);
            assert_eq!(t.kth_dist2_all(k), seq);
            assert_eq!(seq.len(), n);
            // Strided: exactly every stride-th value of the full pass (tree
            // order), in parallel or not.
            for stride in [2usize, 7, 1000] {
                let part = t.kth_dist2_strided(k, stride);
                let want: Vec<f64> = seq.iter().copied().step_by(stride).collect();
                assert_eq!(part, want, "k {k}, stride {stride}");
            }
        }
    }

    #[test]
    fn kbest_keeps_k_smallest() {
        for k in [1usize, 3, 40] {
            let mut b = KBest::new(k);
            let vals: Vec<f64> = (0..100).map(|i| ((i * 37) % 101) as f64).collect();
            for &v in &vals {
                b.offer(v);
            }
            let mut s = vals.clone();
            s.sort_by(f64::total_cmp);
            assert_eq!(b.worst(), s[k - 1], "k = {k}");
        }
    }

    #[test]
    fn heap_keeps_k_smallest() {
        let mut h = vec![f64::INFINITY; 3];
        for v in [5.0, 1.0, 4.0, 2.0, 8.0, 0.5] {
            if v < h[0] {
                heap_replace_top(&mut h, v);
            }
        }
        // The 3 smallest of the inputs are 0.5, 1, 2: the top is the 3rd smallest.
        assert_eq!(h[0], 2.0);
    }
}
