//! Figure 5 of a group: the azimuth of every method (and the truth)
//! against toolface or along the well.

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::{
    Figure, pts_small, refused_note, run_series, series_label, units_note, x_desc,
};
use super::style::{Marker, TRUTH, method_color};
use crate::report::error::ReportError;
use crate::report::extract::{GroupReport, XKind, wrap180};
use crate::report::text::user_text;
use plotters::style::RGBColor;

/// Figure 5: azimuth against toolface or depth, every method and the truth.
pub(crate) fn azimuth(g: &GroupReport) -> Result<Figure, ReportError> {
    let title = if g.layout.x == XKind::Toolface {
        "Azimuth against toolface"
    } else {
        "Azimuth along the well"
    }
    .to_string();
    if g.units.x.is_empty() {
        return Ok(Figure {
            id: "azimuth",
            title,
            svg: Err("No samples to draw.".into()),
            caption: String::new(),
        });
    }
    let series = run_series(g, |u| &u.azi);
    // Window of the y axis: centred on the mean direction when the azimuths
    // are concentrated (a rotation test, a straight well), else 0–360.
    let centre_src = g
        .primary()
        .outcome
        .as_ref()
        .ok()
        .map(|e| &e.units.azi)
        .or_else(|| series.first().map(|s| s.1));
    let mut mean = magfix_core::stats::CircularMean::default();
    for a in centre_src.into_iter().flatten().flatten() {
        mean.add(*a);
    }
    let centre = mean
        .resultant_length()
        .filter(|&r| r > 0.5)
        .and_then(|_| mean.mean_deg());
    let show = |a: f64| match centre {
        Some(m) => m + wrap180(a - m),
        None => a.rem_euclid(360.0),
    };
    let lines = g.units.by_station || !g.layout.rotation;
    let mut p = Panel::new(
        format!("Magnetic azimuth, {} and corrected", "raw"),
        x_desc(g),
        "magnetic azimuth (°)",
    );
    p.y_wrap360 = centre.is_some();
    let to_layer = |label: String,
                    color: RGBColor,
                    vals: &[Option<f64>],
                    dashed: bool,
                    f: &dyn Fn(usize, f64) -> Option<f64>|
     -> Layer {
        let pts: Vec<(f64, f64)> = g
            .units
            .x
            .iter()
            .zip(vals)
            .enumerate()
            .map(|(i, (&x, v))| (x, v.and_then(|v| f(i, v)).unwrap_or(f64::NAN)))
            .collect();
        if lines || dashed {
            Layer::Line {
                label: Some(label),
                color,
                pts,
                width: 2,
                dashed,
                markers: !dashed && pts_small(g),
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
    for (m, vals) in &series {
        p.layers.push(to_layer(
            series_label(*m),
            method_color(*m),
            vals,
            false,
            &|_, v| Some(show(v)),
        ));
    }
    let has_truth = !g.truth.unit_azi.is_empty() && g.truth.unit_azi.iter().any(Option::is_some);
    if has_truth {
        p.layers.push(to_layer(
            "truth".into(),
            TRUTH,
            &g.truth.unit_azi,
            true,
            &|_, v| Some(show(v)),
        ));
    }
    let mut panels = vec![p];
    let mut caption = String::new();
    if has_truth {
        let mut e = Panel::new(
            "Azimuth error against the truth",
            x_desc(g),
            "azimuth − true azimuth (°)",
        );
        for (m, vals) in &series {
            let truth = &g.truth.unit_azi;
            e.layers.push(to_layer(
                series_label(*m),
                method_color(*m),
                vals,
                false,
                &|i, v| truth.get(i).copied().flatten().map(|t| wrap180(v - t)),
            ));
        }
        e.layers.push(Layer::HLine {
            label: None,
            color: TRUTH,
            y: 0.0,
            dashed: false,
        });
        panels.push(e);
        caption.push_str(&format!(
            "Bottom: each method's azimuth minus the truth (column {}). ",
            user_text(g.truth.azi_column.as_deref().unwrap_or(""))
        ));
    }
    if g.layout.x == XKind::Toolface {
        for p in &mut panels {
            p.x_range = Some((0.0, 360.0));
        }
    }
    let h = if panels.len() == 2 { 820 } else { 460 };
    let (svg, axis_note) = figure("azimuth", (WIDTH, h), (panels.len(), 1), &panels)?;
    caption.insert_str(
        0,
        &format!(
            "{} {}{}",
            match centre {
                Some(m) => format!(
                    "Azimuths shown within ±180° of {:.1}°.",
                    m.rem_euclid(360.0)
                ),
                None => "Azimuths shown in [0, 360)°.".to_string(),
            },
            if g.layout.x == XKind::Toolface {
                "x: gravity toolface. "
            } else {
                ""
            },
            "",
        ),
    );
    caption.push_str(&units_note(g));
    caption.push_str(&refused_note(g));
    Ok(Figure {
        id: "azimuth",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
