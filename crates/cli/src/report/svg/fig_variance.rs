//! Figure 4 of a group: the single-axis MSA's variance curve V(ΔBz).

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::{Figure, fmt_sig, from_note};
use super::style::{CORRECTED, FIT, Marker};
use crate::report::error::ReportError;
use crate::report::extract::GroupReport;
use plotters::prelude::SeriesLabelPosition;

/// Figure 4: V(ΔBz) with its minimum and ±σ.
pub(crate) fn variance(g: &GroupReport) -> Result<Figure, ReportError> {
    let title = "Axial correction: variance curve".to_string();
    let Some((run, _, a)) = g.provider(|s| s.axial.as_ref()) else {
        return Ok(Figure::absent("variance", title, g, "an axial correction"));
    };
    let curve: Vec<(f64, f64)> = a.variance_curve.iter().map(|p| (p[0], p[1])).collect();
    let mut p = Panel::new(
        "V(ΔBz) = mean[(Bv − Bv,ref)² + (Bh − Bh,ref)²]",
        "trial axial correction ΔBz (nT)",
        "V (nT²)",
    );
    p.legend = SeriesLabelPosition::UpperMiddle;
    p.legend_headroom = false;
    if a.sigma_nt.is_finite() && a.sigma_nt > 0.0 {
        p.layers.push(Layer::VBand {
            label: Some(format!("±1σ = ±{:.1} nT", a.sigma_nt)),
            color: FIT,
            x0: a.delta_bz_nt - a.sigma_nt,
            x1: a.delta_bz_nt + a.sigma_nt,
        });
    }
    p.layers.push(Layer::Line {
        label: Some(format!("V over {} trial values", curve.len())),
        color: CORRECTED,
        pts: curve.clone(),
        width: 2,
        dashed: false,
        markers: curve.len() <= 200,
    });
    p.layers.push(Layer::VLine {
        label: Some(format!("minimum: ΔBz = {:.1} nT", a.delta_bz_nt)),
        color: FIT,
        x: a.delta_bz_nt,
        dashed: true,
    });
    p.layers.push(Layer::Points {
        label: Some(format!("V after = {} nT²", fmt_sig(a.v_after))),
        color: FIT,
        pts: vec![(a.delta_bz_nt, a.v_after)],
        size: 5,
        marker: Marker::Circle,
        alpha: 1.0,
    });
    let (svg, axis_note) = figure("variance", (WIDTH, 430), (1, 1), &[p])?;
    let caption = format!(
        "ΔBz = {:.1} ± {:.1} nT (1σ); V before {} nT², after {} nT²; conditioning {}; reference {}. {}",
        a.delta_bz_nt,
        a.sigma_nt,
        fmt_sig(a.v_before),
        fmt_sig(a.v_after),
        fmt_sig(a.conditioning),
        if a.self_referenced {
            "taken from the data (the paper's definition)"
        } else {
            "external"
        },
        from_note(g, run.method),
    );
    Ok(Figure {
        id: "variance",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
