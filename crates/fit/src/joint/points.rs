//! The used samples prepared for the kernels: unit gravity and measured B
//! in blocks of [`BLOCK`] samples, structure of arrays.

use crate::FitError;
use crate::ellipse::{check_mask, is_used};
use magfix_core::{Sample, Vector3};

/// Samples per block of the normal-equations kernel. A block's column
/// buffers (2 × 7 × 64 f64, 7 KiB) stay in L1 between the two phases.
pub(super) const BLOCK: usize = 64;
/// Independent partial sums per accumulated product (two SSE2 registers).
/// Fixed, so the summation order, and with it every bit of the result,
/// does not depend on the target.
pub(super) const LANES: usize = 4;
/// Columns of a block buffer: up to six gradient columns and the residual.
pub(super) const MAXC: usize = 7;

/// Per-block columns of one residual kind (Bv or Bh): the solver's
/// gradient columns, then the residual; structure of arrays.
pub(super) type Cols = [[f64; BLOCK]; MAXC];
/// Lane-split partial sums of the upper triangle of a [`Cols`] Gram matrix.
pub(super) type Gram = [[[f64; LANES]; MAXC]; MAXC];

/// One used sample: unit gravity `ĝ = G / |G|` and the measured B.
#[derive(Clone, Copy)]
pub(super) struct Point {
    pub(super) g: Vector3<f64>,
    pub(super) m: Vector3<f64>,
}

/// [`BLOCK`] consecutive used samples, structure of arrays (`g[axis][i]`,
/// `m[axis][i]`). The last chunk is padded with zeros.
#[derive(Clone, Copy)]
pub(super) struct Chunk {
    pub(super) g: [[f64; BLOCK]; 3],
    pub(super) m: [[f64; BLOCK]; 3],
}

/// The used samples, prepared once per fit, in index order.
pub(super) struct Points {
    pub(super) chunks: Vec<Chunk>,
    pub(super) n: usize,
}

impl Points {
    pub(super) fn len(&self) -> usize {
        self.n
    }

    pub(super) fn iter(&self) -> impl Iterator<Item = Point> + '_ {
        self.chunks
            .iter()
            .flat_map(|c| {
                (0..BLOCK).map(move |i| Point {
                    g: Vector3::new(c.g[0][i], c.g[1][i], c.g[2][i]),
                    m: Vector3::new(c.m[0][i], c.m[1][i], c.m[2][i]),
                })
            })
            .take(self.n)
    }

    /// Used samples in chunk `ci` (the rest of it is padding).
    pub(super) fn valid_in(&self, ci: usize) -> usize {
        self.n.saturating_sub(ci * BLOCK).min(BLOCK)
    }
}

/// Checks the mask and the selected samples (finite, non-zero gravity) and
/// prepares them, in index order.
pub(super) fn prepare(samples: &[Sample], mask: Option<&[bool]>) -> Result<Points, FitError> {
    let mut pts = Points {
        chunks: Vec::new(),
        n: 0,
    };
    prepare_into(samples, mask, None, &mut pts)?;
    Ok(pts)
}

/// `ĝ = G / |G|` of a sample, or the error [`prepare`] reports for it.
#[inline]
pub(super) fn unit_gravity(s: &Sample, i: usize) -> Result<Vector3<f64>, FitError> {
    if !s.is_finite() {
        return Err(FitError::NonFinite {
            what: format!("sample {i}"),
        });
    }
    let gn = s.g.norm();
    if gn == 0.0 {
        return Err(FitError::Core(magfix_core::CoreError::ZeroGravity));
    }
    Ok(s.g / gn)
}

/// [`prepare`] into `pts` (its allocation reused). `ghat`, when given, is
/// [`unit_gravity`] of every sample, NaN where that is an error (then
/// recomputed here for the error): the same points without the per-sample
/// square root and division. On error `pts` holds a partial set.
pub(super) fn prepare_into(
    samples: &[Sample],
    mask: Option<&[bool]>,
    ghat: Option<&[Vector3<f64>]>,
    pts: &mut Points,
) -> Result<(), FitError> {
    check_mask(mask, samples.len())?;
    let used = mask.map_or(samples.len(), |m| m.iter().filter(|&&b| b).count());
    let zero = Chunk {
        g: [[0.0; BLOCK]; 3],
        m: [[0.0; BLOCK]; 3],
    };
    pts.chunks.clear();
    pts.chunks.reserve(used.div_ceil(BLOCK));
    pts.n = 0;
    let mut n = 0;
    for (i, s) in samples.iter().enumerate() {
        if !is_used(mask, i) {
            continue;
        }
        let g = match ghat.and_then(|h| h.get(i)) {
            Some(g) if !g.x.is_nan() => *g,
            _ => unit_gravity(s, i)?,
        };
        let j = n % BLOCK;
        if j == 0 {
            pts.chunks.push(zero);
        }
        if let Some(c) = pts.chunks.last_mut() {
            for a in 0..3 {
                c.g[a][j] = g[a];
                c.m[a][j] = s.b[a];
            }
        }
        n += 1;
    }
    pts.n = n;
    Ok(())
}
