//! Figure 2 of a group: the raw (Bx, By) samples, those screened out by
//! kind, and the truth's outlier kinds when known.

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::{Figure, absent_reason};
use super::style::{Marker, RAW, kind_label, kind_style, noise_size};
use crate::report::error::ReportError;
use crate::report::extract::GroupReport;
use crate::report::text::user_text;

/// Figure 2: raw (Bx, By) with the screened-out samples by kind (and truth).
pub(crate) fn raw_xy(g: &GroupReport) -> Result<Figure, ReportError> {
    let title = "Raw (Bx, By) samples and screening".to_string();
    if g.n_samples == 0 {
        return Ok(Figure {
            id: "raw-xy",
            title,
            svg: Err("The group has no samples.".into()),
            caption: String::new(),
        });
    }
    // The run whose screening is shown: the one with DBSCAN, else the first
    // successful run that flagged anything, else the raw data alone.
    let chosen = g
        .provider(|s| s.screening.as_ref())
        .map(|(r, e, _)| (r, e))
        .or_else(|| {
            let p = g.primary();
            p.outcome
                .as_ref()
                .ok()
                .filter(|e| e.n_noise > 0)
                .map(|e| (p, e))
        })
        .or_else(|| {
            g.runs.iter().find_map(|r| {
                r.outcome
                    .as_ref()
                    .ok()
                    .filter(|e| e.n_noise > 0)
                    .map(|e| (r, e))
            })
        });
    let mut panels = Vec::new();
    let mut caption = String::new();
    let mut left = Panel::new("", "Bx (nT)", "By (nT)");
    left.equal_aspect = true;
    match chosen {
        Some((run, ex)) => {
            left.title = format!("Screening by method {}", run.method);
            let clean: Vec<(f64, f64)> = g
                .sel_raw
                .iter()
                .zip(&ex.sel_kind)
                .filter(|(_, k)| k.is_none())
                .map(|(p, _)| *p)
                .collect();
            let n_clean_total = g.n_samples - ex.n_noise;
            left.layers.push(Layer::Points {
                label: Some("kept samples".to_string()),
                color: RAW,
                pts: clean,
                size: 2,
                marker: Marker::Circle,
                alpha: 0.55,
            });
            for (i, (kind, total)) in ex.noise_by_kind.iter().enumerate() {
                let pts: Vec<(f64, f64)> = ex
                    .noise
                    .iter()
                    .filter(|n| n.kind == *kind)
                    .map(|n| n.raw)
                    .collect();
                let (color, marker) = kind_style(kind, i);
                left.layers.push(Layer::Points {
                    label: Some(format!("{}: {total}", kind_label(kind))),
                    color,
                    size: noise_size(pts.len()),
                    pts,
                    marker,
                    alpha: 0.9,
                });
            }
            let drawn_clean = g.sel_raw.len() - ex.sel_kind.iter().filter(|k| k.is_some()).count();
            caption.push_str(&format!(
                "Left: the raw samples, {} screened out by method {} ({}). Drawn: {} of {} kept samples, {} of {} screened-out. ",
                ex.n_noise,
                run.method,
                if ex.noise_by_kind.is_empty() {
                    "none".to_string()
                } else {
                    ex.noise_by_kind.iter().map(|(k, n)| format!("{k}: {n}")).collect::<Vec<_>>().join(", ")
                },
                drawn_clean,
                n_clean_total,
                ex.noise.len(),
                ex.n_noise
            ));
        }
        None => {
            left.title = "Raw samples (no screening ran)".to_string();
            left.layers.push(Layer::Points {
                label: Some("samples".to_string()),
                color: RAW,
                pts: g.sel_raw.clone(),
                size: 2,
                marker: Marker::Circle,
                alpha: 0.6,
            });
            caption.push_str(&format!(
                "{} Drawn: {} of {} samples. ",
                absent_reason(g, "screening"),
                g.sel_raw.len(),
                g.n_samples
            ));
        }
    }
    panels.push(left);
    if let Some(col) = &g.truth.kind_column {
        let mut right = Panel::new(
            format!("Truth outlier kinds (column {})", user_text(col)),
            "Bx (nT)",
            "By (nT)",
        );
        right.equal_aspect = true;
        let clean: Vec<(f64, f64)> = g
            .sel_raw
            .iter()
            .zip(&g.truth.sel_kind)
            .filter(|(_, k)| k.is_none())
            .map(|(p, _)| *p)
            .collect();
        right.layers.push(Layer::Points {
            label: Some("clean".to_string()),
            color: RAW,
            pts: clean,
            size: 2,
            marker: Marker::Circle,
            alpha: 0.55,
        });
        for (i, name) in g.truth.kind_names.iter().enumerate() {
            let pts: Vec<(f64, f64)> = g
                .truth
                .outliers
                .iter()
                .filter(|(_, k)| *k as usize == i)
                .map(|(p, _)| *p)
                .collect();
            let (color, marker) = kind_style(name, i);
            right.layers.push(Layer::Points {
                label: Some(format!(
                    "truth {}: {}",
                    user_text(name),
                    g.truth.n_outliers_by_kind.get(i).copied().unwrap_or(0)
                )),
                color,
                size: noise_size(pts.len()),
                pts,
                marker,
                alpha: 0.9,
            });
        }
        let drawn_clean = g.truth.sel_kind.iter().filter(|k| k.is_none()).count();
        caption.push_str(&format!(
            "Right: the same samples with the outlier kinds of the truth ({} outliers; drawn: {} of {} clean, {} of {} outliers). ",
            g.truth.n_outliers,
            drawn_clean,
            g.n_samples - g.truth.n_outliers,
            g.truth.outliers.len(),
            g.truth.n_outliers
        ));
        panels.push(right);
    }
    caption.push_str(&format!(
        "Points drawn: an even subset of the samples in file order (at most {}), and every screened-out sample up to {}.",
        g.sel_raw.len().max(1),
        g.noise_cap
    ));
    let n = panels.len();
    let size = if n == 2 { (WIDTH, 500) } else { (WIDTH, 560) };
    let (svg, axis_note) = figure("raw-xy", size, (1, n), &panels)?;
    Ok(Figure {
        id: "raw-xy",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
