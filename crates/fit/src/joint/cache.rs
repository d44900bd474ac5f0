//! Per-sample values shared by the refits of one robust loop.

use super::points::Points;
use crate::ellipse::{Shape, wrapped_toolfaces};
use magfix_core::{Sample, Vector3};

/// Per-sample values shared by the refits of one robust loop (the same
/// samples on different masks), computed once, and the points of the last
/// refit ([`fit_joint_refit`], [`complete_report_cached`]).
pub(crate) struct RefitCache {
    /// [`unit_gravity`] per sample, NaN where it is an error.
    pub(super) ghat: Vec<Vector3<f64>>,
    /// [`wrapped_toolfaces`] of the samples.
    pub(super) toolfaces: Vec<f64>,
    /// The points of the last successful [`prepare_into`] ...
    pub(super) pts: Points,
    /// ... and its mask (empty when there is none).
    pub(super) mask: Vec<bool>,
    /// The shape that completes the last fit's light ellipse (`None` when
    /// it was fitted in full).
    pub(super) shape: Option<Shape>,
}

impl RefitCache {
    /// `g_norm[i]` must be `samples[i].g.norm()` (the caller needs it too).
    pub(crate) fn new(samples: &[Sample], g_norm: &[f64]) -> Self {
        let ghat = samples
            .iter()
            .zip(g_norm)
            .map(|(s, &gn)| {
                // The same value as `unit_gravity` where that succeeds.
                if s.is_finite() && gn != 0.0 {
                    s.g / gn
                } else {
                    Vector3::repeat(f64::NAN)
                }
            })
            .collect();
        Self {
            ghat,
            toolfaces: wrapped_toolfaces(samples),
            pts: Points {
                chunks: Vec::new(),
                n: 0,
            },
            mask: Vec::new(),
            shape: None,
        }
    }
}
