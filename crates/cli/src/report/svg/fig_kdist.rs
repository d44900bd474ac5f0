//! Figure 1 of a group: DBSCAN's k-distance curve and the eps chosen.

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::{Figure, from_note};
use super::style::{CORRECTED, FIT, RAW};
use crate::report::error::ReportError;
use crate::report::extract::GroupReport;
use plotters::prelude::SeriesLabelPosition;

/// Figure 1: the k-distance curve and eps.
pub(crate) fn kdist(g: &GroupReport) -> Result<Figure, ReportError> {
    let title = "DBSCAN parameters".to_string();
    let Some((run, _, s)) = g.provider(|s| s.screening.as_ref()) else {
        return Ok(Figure::absent("kdist", title, g, "DBSCAN screening"));
    };
    let curve: Vec<(f64, f64)> = s.k_distance_curve.iter().map(|p| (p[0], p[1])).collect();
    let max_d = curve
        .iter()
        .map(|p| p.1)
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let d90 = curve.iter().find(|p| p.0 >= 0.9).map_or(max_d, |p| p.1);
    // Show the knee: the tail of isolated samples can be orders of magnitude
    // above eps, so the axis stops at 4 eps (or the 90 % value if higher).
    let clip = (4.0 * s.eps_nt).max(d90) * 1.1;
    let clipped = max_d > clip;
    let top = if clipped {
        clip
    } else {
        max_d.max(s.eps_nt) * 1.08
    };
    let top = if top.is_finite() && top > 0.0 {
        top
    } else {
        1.0
    };
    let mut p = Panel::new(
        format!("k-distance curve (k = min_samples = {})", s.min_samples),
        "samples sorted by k-distance (fraction of the group, –)",
        "distance to k-th neighbour in (Bx, By) (nT)",
    );
    p.x_range = Some((0.0, 1.0));
    p.y_range = Some((0.0, top));
    p.legend = SeriesLabelPosition::UpperLeft;
    let beyond = curve.iter().find(|q| q.1 > s.eps_nt).map(|q| q.0);
    p.layers.push(Layer::Line {
        label: Some(format!("k-distance, {} points", curve.len())),
        color: CORRECTED,
        pts: curve.clone(),
        width: 2,
        dashed: false,
        markers: false,
    });
    p.layers.push(Layer::HLine {
        label: Some(format!("eps = {:.1} nT", s.eps_nt)),
        color: FIT,
        y: s.eps_nt,
        dashed: true,
    });
    if let Some(f) = beyond {
        p.layers.push(Layer::VLine {
            label: Some(format!("k-distance > eps beyond {:.1} %", f * 100.0)),
            color: RAW,
            x: f,
            dashed: true,
        });
    }
    let (svg, axis_note) = figure("k-distance", (WIDTH, 430), (1, 1), &[p])?;
    let caption = format!(
        "eps = {:.2} nT, chosen by: {}. min_samples = {} ({}). {} clusters, {} samples labelled noise by DBSCAN. \
         Curve subsampled to {} points{}. {}",
        s.eps_nt,
        s.eps_rule,
        s.min_samples,
        s.min_samples_rule,
        s.n_clusters,
        s.n_noise,
        curve.len(),
        if clipped {
            format!(
                "; axis clipped at {:.0} nT (largest k-distance {:.0} nT)",
                clip, max_d
            )
        } else {
            String::new()
        },
        from_note(g, run.method),
    );
    Ok(Figure {
        id: "kdist",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
