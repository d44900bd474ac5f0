//! Figure 6 of a group: B-total and dip against the reference and its
//! tolerance.

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::{Figure, pts_small, refused_note, series_label, units_note, x_desc};
use super::style::{Marker, REFERENCE, method_color};
use crate::report::error::ReportError;
use crate::report::extract::{GroupReport, XKind, fmt_g};
use plotters::style::RGBColor;

/// Figure 6: B-total and dip against the reference and its tolerance.
pub(crate) fn qc(
    g: &GroupReport,
    reference: Option<&magfix_core::Reference>,
    tol: &magfix_core::QcTolerances,
) -> Result<Figure, ReportError> {
    let title = "B-total and dip against the reference".to_string();
    if g.units.x.is_empty() {
        return Ok(Figure {
            id: "qc",
            title,
            svg: Err("No samples to draw.".into()),
            caption: String::new(),
        });
    }
    let lines = g.units.by_station || !g.layout.rotation;
    let mk = |label: String, color: RGBColor, vals: &[Option<f64>]| -> Layer {
        let pts: Vec<(f64, f64)> = g
            .units
            .x
            .iter()
            .zip(vals)
            .map(|(&x, v)| (x, v.unwrap_or(f64::NAN)))
            .collect();
        if lines {
            Layer::Line {
                label: Some(label),
                color,
                pts,
                width: 2,
                dashed: false,
                markers: pts_small(g),
            }
        } else {
            Layer::Points {
                label: Some(label),
                color,
                pts,
                size: 2,
                marker: Marker::Circle,
                alpha: 0.7,
            }
        }
    };
    let mut b = Panel::new("B-total", x_desc(g), "B-total (nT)");
    let mut d = Panel::new("Dip", x_desc(g), "dip (°)");
    if let Some(r) = reference {
        b.layers.push(Layer::HBand {
            label: Some(format!("tolerance ±{} nT", fmt_g(tol.b_nt))),
            color: REFERENCE,
            y0: r.total_nt() - tol.b_nt,
            y1: r.total_nt() + tol.b_nt,
        });
        b.layers.push(Layer::HLine {
            label: Some(format!("reference {:.0} nT", r.total_nt())),
            color: REFERENCE,
            y: r.total_nt(),
            dashed: true,
        });
        d.layers.push(Layer::HBand {
            label: Some(format!("tolerance ±{}°", tol.dip_deg)),
            color: REFERENCE,
            y0: r.dip_deg() - tol.dip_deg,
            y1: r.dip_deg() + tol.dip_deg,
        });
        d.layers.push(Layer::HLine {
            label: Some(format!("reference {:.2}°", r.dip_deg())),
            color: REFERENCE,
            y: r.dip_deg(),
            dashed: true,
        });
    }
    for r in &g.runs {
        if let Ok(e) = &r.outcome {
            b.layers.push(mk(
                series_label(r.method),
                method_color(r.method),
                &e.units.b_total,
            ));
            d.layers.push(mk(
                series_label(r.method),
                method_color(r.method),
                &e.units.dip,
            ));
        }
    }
    if g.layout.x == XKind::Toolface {
        b.x_range = Some((0.0, 360.0));
        d.x_range = Some((0.0, 360.0));
    }
    let (svg, axis_note) = figure("qc", (WIDTH, 820), (2, 1), &[b, d])?;
    let mut caption = match reference {
        Some(r) => format!(
            "Reference F = {:.1} nT, dip = {:.3}°; shaded: the QC tolerance (±{} nT, ±{}°). ",
            r.total_nt(),
            r.dip_deg(),
            fmt_g(tol.b_nt),
            tol.dip_deg
        ),
        None => "No reference field was given, so there is no tolerance band (give --field-nt/--dip-deg or --lat/--lon/--date). ".to_string(),
    };
    caption.push_str(&units_note(g));
    caption.push_str(&refused_note(g));
    Ok(Figure {
        id: "qc",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
