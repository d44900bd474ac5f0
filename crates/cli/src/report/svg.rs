//! The report's figures: plotters with its SVG backend only. Text is written
//! as SVG `<text>` elements (plotters escapes it); no font library is used —
//! plotters' built-in size estimate lays out the labels and the browser
//! renders them with its own sans-serif font.

use super::ReportError;
use super::extract::{GroupReport, XKind, fmt_g, wrap180};
use magfix::Method;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Font family of every text.
const FONT: &str = "sans-serif";
/// Width of every figure, px (CSS scales it down to ≤ 180 mm on paper).
pub(crate) const WIDTH: u32 = 880;
const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 56;
const Y_LABEL_AREA: u32 = 92;
// plotters writes font-size = size / 1.24 into the SVG: 16 gives ~13 px.
const TITLE_SIZE: u32 = 21;
const DESC_SIZE: u32 = 18;
const LABEL_SIZE: u32 = 16;
const LEGEND_SIZE: u32 = 16;
/// Height of one legend row, px (measured on the rendered legend).
const LEGEND_ROW: u32 = 21;

/// Colour of the raw (uncorrected) data.
pub(crate) const RAW: RGBColor = RGBColor(120, 120, 120);
/// Colour of the truth.
pub(crate) const TRUTH: RGBColor = RGBColor(0, 0, 0);
/// Colour of a reference line and its tolerance band.
pub(crate) const REFERENCE: RGBColor = RGBColor(0, 140, 90);
/// Colour of fitted curves and chosen parameters.
pub(crate) const FIT: RGBColor = RGBColor(213, 94, 0);
/// Colour of the corrected samples.
pub(crate) const CORRECTED: RGBColor = RGBColor(0, 114, 178);

/// Colour of a method's series (Okabe–Ito palette, readable in print).
pub(crate) fn method_color(m: Method) -> RGBColor {
    match m {
        Method::None => RAW,
        Method::Auto => RGBColor(0, 114, 178),
        Method::Paper => RGBColor(213, 94, 0),
        Method::Msa => RGBColor(230, 159, 0),
        Method::ShortCollar => RGBColor(204, 121, 167),
    }
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    Circle,
    Cross,
    Triangle,
}

/// Colour and marker of a noise or outlier kind.
pub(crate) fn kind_style(kind: &str, i: usize) -> (RGBColor, Marker) {
    match kind {
        "dbscan" | "spike" => (RGBColor(213, 94, 0), Marker::Circle),
        "residual" => (RGBColor(204, 121, 167), Marker::Triangle),
        "burst" => (RGBColor(230, 159, 0), Marker::Cross),
        _ => {
            const OTHER: [RGBColor; 4] = [
                RGBColor(86, 180, 233),
                RGBColor(0, 158, 115),
                RGBColor(0, 0, 0),
                RGBColor(0, 114, 178),
            ];
            (
                OTHER[i % OTHER.len()],
                [Marker::Cross, Marker::Triangle, Marker::Circle][i % 3],
            )
        }
    }
}

/// Marker size of highlighted samples: smaller when there are many, so
/// that they do not hide the cloud.
fn noise_size(n: usize) -> u32 {
    if n > 300 { 2 } else { 4 }
}

/// A human name for a noise kind.
pub(crate) fn kind_label(kind: &str) -> String {
    match kind {
        "dbscan" => "DBSCAN noise (spike)".to_string(),
        "residual" => "residual rejection (burst)".to_string(),
        other => other.to_string(),
    }
}

/// One thing drawn on a panel.
#[derive(Debug, Clone)]
pub(crate) enum Layer {
    /// A scatter.
    Points {
        label: Option<String>,
        color: RGBColor,
        pts: Vec<(f64, f64)>,
        size: u32,
        marker: Marker,
        alpha: f64,
    },
    /// A polyline; non-finite y values break it.
    Line {
        label: Option<String>,
        color: RGBColor,
        pts: Vec<(f64, f64)>,
        width: u32,
        dashed: bool,
        markers: bool,
    },
    /// A horizontal band across the panel.
    HBand {
        label: Option<String>,
        color: RGBColor,
        y0: f64,
        y1: f64,
    },
    /// A vertical band.
    VBand {
        label: Option<String>,
        color: RGBColor,
        x0: f64,
        x1: f64,
    },
    /// A horizontal line.
    HLine {
        label: Option<String>,
        color: RGBColor,
        y: f64,
        dashed: bool,
    },
    /// A vertical line.
    VLine {
        label: Option<String>,
        color: RGBColor,
        x: f64,
        dashed: bool,
    },
}

/// One chart.
#[derive(Debug, Clone)]
pub(crate) struct Panel {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub layers: Vec<Layer>,
    /// Same nT per pixel on both axes (x–y plots of the field).
    pub equal_aspect: bool,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub legend: SeriesLabelPosition,
    /// Extend the y axis upwards so that the legend (upper right) sits
    /// above the data instead of over it.
    pub legend_headroom: bool,
    /// Label the y ticks modulo 360 (azimuths shown around a mean direction).
    pub y_wrap360: bool,
}

impl Panel {
    pub fn new(
        title: impl Into<String>,
        x_desc: impl Into<String>,
        y_desc: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            layers: Vec::new(),
            equal_aspect: false,
            x_range: None,
            y_range: None,
            legend: SeriesLabelPosition::UpperRight,
            legend_headroom: true,
            y_wrap360: false,
        }
    }
}

fn plot_err(figure: &str, e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot {
        figure: figure.to_string(),
        why: e.to_string(),
    }
}

/// Extent of finite values, padded by 4 % (a unit either side when flat).
fn extent(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    if hi - lo < 1e-9 * hi.abs().max(1.0) {
        let d = (hi.abs() * 1e-3).max(1.0);
        return Some((lo - d, hi + d));
    }
    // Halves first: the span of finite values can overflow (±1.7e308);
    // the padded ends saturate at ±f64::MAX (safe_range limits them).
    let pad = (hi / 2.0 - lo / 2.0) * 0.08;
    Some(((lo - pad).max(-f64::MAX), (hi + pad).min(f64::MAX)))
}

fn data_ranges(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for l in &p.layers {
        match l {
            Layer::Points { pts, .. } | Layer::Line { pts, .. } => {
                for &(x, y) in pts {
                    if x.is_finite() && y.is_finite() {
                        xs.push(x);
                        ys.push(y);
                    }
                }
            }
            Layer::HBand { y0, y1, .. } => ys.extend([*y0, *y1]),
            Layer::HLine { y, .. } => ys.push(*y),
            Layer::VBand { .. } => {}
            Layer::VLine { x, .. } => xs.push(*x),
        }
    }
    let x = p
        .x_range
        .or_else(|| extent(xs.into_iter()))
        .unwrap_or((0.0, 1.0));
    let y = p
        .y_range
        .or_else(|| extent(ys.into_iter()))
        .unwrap_or((0.0, 1.0));
    (x, y)
}

/// Largest magnitude an axis end may have: beyond it, spans and tick steps
/// of plotters' f64 axes overflow (an axis from −1.7e308 to 1.7e308 has an
/// infinite span, and its tick generation never ends).
pub(crate) const AXIS_LIMIT: f64 = 1e300;

/// A drawable axis range for `(lo, hi)`: finite ends within ±[`AXIS_LIMIT`],
/// increasing, and a span not lost in rounding. Returns the range and, when
/// the data's range could not be used as it is, what was done instead (for
/// the caption). A range that is already drawable is returned unchanged.
pub(crate) fn safe_range(axis: &str, (lo, hi): (f64, f64)) -> ((f64, f64), Option<String>) {
    let drawable = |a: f64, b: f64| {
        a.is_finite()
            && b.is_finite()
            && a.abs() <= AXIS_LIMIT
            && b.abs() <= AXIS_LIMIT
            && b > a
            && b - a >= 1e-12 * a.abs().max(b.abs())
    };
    if drawable(lo, hi) {
        return ((lo, hi), None);
    }
    if lo.is_nan() || hi.is_nan() {
        return (
            (0.0, 1.0),
            Some(format!("the {axis} range is undefined, shown from 0 to 1")),
        );
    }
    let (a, b) = (
        lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
        hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
    );
    let (a, b) = if drawable(a, b) {
        (a, b)
    } else {
        // Flat (or reversed) after clamping: widen about the middle.
        let m = a / 2.0 + b / 2.0;
        let d = (m.abs() * 1e-3).max(1.0);
        let (a, b) = ((m - d).max(-AXIS_LIMIT), (m + d).min(AXIS_LIMIT));
        if drawable(a, b) { (a, b) } else { (0.0, 1.0) }
    };
    let why = if lo.abs() > AXIS_LIMIT || hi.abs() > AXIS_LIMIT {
        format!(
            "the {axis} range of the data ({lo:.3e} to {hi:.3e}) is beyond what an axis can show; \
             the axis is limited to {a:.0e} to {b:.0e} and values outside it are not drawn"
        )
    } else {
        format!(
            "the {axis} range {lo:.3e} to {hi:.3e} cannot be drawn; shown from {a:.3e} to {b:.3e}"
        )
    };
    ((a, b), Some(why))
}

/// A tick label: `decimals` places (−0 shown as 0), or exponent form.
fn tick_label(v: f64, decimals: usize, exponent: bool) -> String {
    if exponent {
        return format!("{v:.3e}");
    }
    let v = if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
        0.0
    } else {
        v
    };
    format!("{v:.decimals$}")
}

/// Decimals of tick labels for a span.
fn decimals(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 2;
    }
    let step = span / 8.0;
    (-step.log10().floor()).clamp(0.0, 6.0) as usize
}

/// Draws one panel; returns the notes of [`safe_range`] for its axes.
fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    p: &Panel,
    fig: &str,
) -> Result<Vec<String>, ReportError> {
    let e = |x: DrawingAreaErrorKind<_>| plot_err(fig, x);
    let area = area
        .titled(
            &p.title,
            (FONT, TITLE_SIZE).into_font().style(FontStyle::Bold),
        )
        .map_err(e)?;
    let ((mut x0, mut x1), (mut y0, mut y1)) = data_ranges(p);
    let n_labels = p
        .layers
        .iter()
        .filter(|l| match l {
            Layer::Points { label, .. }
            | Layer::Line { label, .. }
            | Layer::HBand { label, .. }
            | Layer::VBand { label, .. }
            | Layer::HLine { label, .. }
            | Layer::VLine { label, .. } => label.is_some(),
        })
        .count() as u32;
    let (w, h) = area.dim_in_pixel();
    let pw = f64::from(w.saturating_sub(2 * MARGIN + Y_LABEL_AREA).max(10));
    let ph = f64::from(h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(10));
    // In halves, saturating: spans of finite values can overflow.
    let sat = |v: f64| v.clamp(-f64::MAX, f64::MAX);
    let equalize = |(x0, x1): (f64, f64), (y0, y1): (f64, f64)| {
        let half = ((x1 / 2.0 - x0 / 2.0) / pw).max((y1 / 2.0 - y0 / 2.0) / ph);
        let (cx, cy) = (x0 / 2.0 + x1 / 2.0, y0 / 2.0 + y1 / 2.0);
        (
            (sat(cx - half * pw), sat(cx + half * pw)),
            (sat(cy - half * ph), sat(cy + half * ph)),
        )
    };
    let data_top = y1;
    if p.equal_aspect {
        ((x0, x1), (y0, y1)) = equalize((x0, x1), (y0, y1));
    }
    // Room for the legend (upper right) above the data: extend the y axis
    // by what the gap above the data lacks of the legend's height.
    let need = f64::from(n_labels * LEGEND_ROW + 24);
    let gap = (y1 - data_top) / (y1 - y0) * ph;
    if p.legend_headroom && n_labels > 0 && p.y_range.is_none() && gap < need && need < 0.6 * ph {
        let extra = need - gap;
        y1 = sat(y1 + (y1 / 2.0 - y0 / 2.0) * (2.0 * extra / (ph - extra)));
        if p.equal_aspect {
            ((x0, x1), (y0, y1)) = equalize((x0, x1), (y0, y1));
        }
    }
    let mut notes = Vec::new();
    let ((x0, x1), note) = safe_range("x", (x0, x1));
    notes.extend(note);
    let ((y0, y1), note) = safe_range("y", (y0, y1));
    notes.extend(note);
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    let (dx, dy) = (decimals(x1 - x0), decimals(y1 - y0));
    // Axes reaching 1e9 or more are labelled in exponent form.
    let (ex, ey) = (x0.abs().max(x1.abs()) >= 1e9, y0.abs().max(y1.abs()) >= 1e9);
    let fx = move |v: &f64| tick_label(*v, dx, ex);
    let wrap = p.y_wrap360;
    let fy = move |v: &f64| tick_label(if wrap { v.rem_euclid(360.0) } else { *v }, dy, ey);
    chart
        .configure_mesh()
        .x_desc(p.x_desc.as_str())
        .y_desc(p.y_desc.as_str())
        .axis_desc_style((FONT, DESC_SIZE))
        .label_style((FONT, LABEL_SIZE))
        .x_labels(if area.dim_in_pixel().0 < 520 { 5 } else { 8 })
        .y_labels(7)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(e)?;
    let inside_x = |x: f64| x >= x0 && x <= x1;
    let inside = |(x, y): (f64, f64)| inside_x(x) && y >= y0 && y <= y1;
    let mut labelled = false;
    // Bands first, so that everything else is drawn over them.
    for l in p
        .layers
        .iter()
        .filter(|l| matches!(l, Layer::HBand { .. } | Layer::VBand { .. }))
    {
        let (label, color, rect) = match l {
            Layer::HBand {
                label,
                color,
                y0: a,
                y1: b,
            } => (
                label,
                *color,
                [(x0, a.clamp(y0, y1)), (x1, b.clamp(y0, y1))],
            ),
            Layer::VBand {
                label,
                color,
                x0: a,
                x1: b,
            } => (
                label,
                *color,
                [(a.clamp(x0, x1), y0), (b.clamp(x0, x1), y1)],
            ),
            _ => continue,
        };
        let s = chart
            .draw_series(std::iter::once(Rectangle::new(
                rect,
                color.mix(0.16).filled(),
            )))
            .map_err(e)?;
        if let Some(t) = label {
            labelled = true;
            s.label(t.as_str()).legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 20, y + 6)], color.mix(0.3).filled())
            });
        }
    }
    for l in &p.layers {
        match l {
            Layer::Points {
                label,
                color,
                pts,
                size,
                marker,
                alpha,
            } => {
                let (c, sz, a) = (*color, *size, *alpha);
                let pts: Vec<(f64, f64)> = pts.iter().copied().filter(|&q| inside(q)).collect();
                let anno = match marker {
                    Marker::Circle => chart
                        .draw_series(pts.iter().map(|&q| Circle::new(q, sz, c.mix(a).filled())))
                        .map_err(e)?,
                    Marker::Cross => chart
                        .draw_series(
                            pts.iter()
                                .map(|&q| Cross::new(q, sz, c.mix(a).stroke_width(2))),
                        )
                        .map_err(e)?,
                    Marker::Triangle => chart
                        .draw_series(
                            pts.iter()
                                .map(|&q| TriangleMarker::new(q, sz + 1, c.mix(a).filled())),
                        )
                        .map_err(e)?,
                };
                if let Some(t) = label {
                    labelled = true;
                    let m = *marker;
                    anno.label(t.as_str()).legend(
                        move |(x, y)| -> DynElement<'static, SVGBackend<'_>, (i32, i32)> {
                            match m {
                                Marker::Circle => {
                                    Circle::new((x + 10, y), 4, c.filled()).into_dyn()
                                }
                                Marker::Cross => {
                                    Cross::new((x + 10, y), 4, c.stroke_width(2)).into_dyn()
                                }
                                Marker::Triangle => {
                                    TriangleMarker::new((x + 10, y), 5, c.filled()).into_dyn()
                                }
                            }
                        },
                    );
                }
            }
            Layer::Line {
                label,
                color,
                pts,
                width,
                dashed,
                markers,
            } => {
                let c = *color;
                let style = c.stroke_width(*width);
                // Runs of drawable points; a non-finite value ends a run.
                let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                for &(x, y) in pts {
                    if x.is_finite() && y.is_finite() && inside_x(x) {
                        if let Some(r) = runs.last_mut() {
                            r.push((x, y.clamp(y0, y1)));
                        }
                    } else if runs.last().is_some_and(|r| !r.is_empty()) {
                        runs.push(Vec::new());
                    }
                }
                let mut first = true;
                for r in &runs {
                    let anno = if *dashed {
                        chart
                            .draw_series(DashedLineSeries::new(r.iter().copied(), 9, 6, style))
                            .map_err(e)?
                    } else {
                        chart
                            .draw_series(LineSeries::new(r.iter().copied(), style))
                            .map_err(e)?
                    };
                    if first {
                        first = false;
                        if let Some(t) = label {
                            labelled = true;
                            let d = *dashed;
                            anno.label(t.as_str()).legend(
                                move |(x, y)| -> DynElement<'static, SVGBackend<'_>, (i32, i32)> {
                                    if d {
                                        PathElement::new(
                                            vec![(x, y), (x + 8, y), (x + 13, y), (x + 20, y)],
                                            style,
                                        )
                                        .into_dyn()
                                    } else {
                                        PathElement::new(vec![(x, y), (x + 20, y)], style)
                                            .into_dyn()
                                    }
                                },
                            );
                        }
                    }
                    if *markers {
                        chart
                            .draw_series(
                                r.iter()
                                    .filter(|&&q| inside(q))
                                    .map(|&q| Circle::new(q, 2, c.filled())),
                            )
                            .map_err(e)?;
                    }
                }
            }
            Layer::HLine {
                label,
                color,
                y,
                dashed,
            } => {
                if !(*y >= y0 && *y <= y1) {
                    continue;
                }
                let c = *color;
                let style = c.stroke_width(2);
                let pts = vec![(x0, *y), (x1, *y)];
                let anno = if *dashed {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 9, 6, style))
                        .map_err(e)?
                } else {
                    chart.draw_series(LineSeries::new(pts, style)).map_err(e)?
                };
                if let Some(t) = label {
                    labelled = true;
                    anno.label(t.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
            Layer::VLine {
                label,
                color,
                x,
                dashed,
            } => {
                if !inside_x(*x) {
                    continue;
                }
                let c = *color;
                let style = c.stroke_width(2);
                let pts = vec![(*x, y0), (*x, y1)];
                let anno = if *dashed {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 9, 6, style))
                        .map_err(e)?
                } else {
                    chart.draw_series(LineSeries::new(pts, style)).map_err(e)?
                };
                if let Some(t) = label {
                    labelled = true;
                    anno.label(t.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x + 10, y - 7), (x + 10, y + 7)], style)
                    });
                }
            }
            Layer::HBand { .. } | Layer::VBand { .. } => {}
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(p.legend.clone())
            .margin(8)
            .legend_area_size(28)
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(150, 150, 150))
            .label_font((FONT, LEGEND_SIZE))
            .draw()
            .map_err(e)?;
    }
    Ok(notes)
}

/// Draws `panels` on a grid (rows, columns) into one SVG document. Returns
/// the SVG and a note for the caption (empty, or a sentence starting with a
/// space) saying which axes could not show the data's range
/// ([`safe_range`]).
pub(crate) fn figure(
    name: &str,
    size: (u32, u32),
    grid: (usize, usize),
    panels: &[Panel],
) -> Result<(String, String), ReportError> {
    let mut buf = String::new();
    let mut notes = Vec::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|x| plot_err(name, x))?;
        let areas = root.split_evenly(grid);
        for (a, p) in areas.iter().zip(panels) {
            for n in draw_panel(a, p, name)? {
                if p.title.is_empty() {
                    notes.push(n);
                } else {
                    notes.push(format!("{} — {n}", p.title));
                }
            }
        }
        root.present().map_err(|x| plot_err(name, x))?;
    }
    let note = if notes.is_empty() {
        String::new()
    } else {
        format!(" Axes: {}.", notes.join("; "))
    };
    Ok((compact_dots(&buf), note))
}

/// The value of attribute `key` in one SVG element's text.
fn attr<'a>(el: &'a str, key: &str) -> Option<&'a str> {
    let i = el.find(&format!(" {key}=\""))? + key.len() + 3;
    el[i..].split('"').next()
}

/// Replaces each run of consecutive filled `<circle>`s of one style (as
/// plotters writes a scatter: ~100 bytes a point) by one `<path>` of
/// zero-length round-capped segments (~15 bytes a point), which browsers
/// draw as the same dots. Keeps million-row reports at a few MB. Overlaps
/// within a run no longer darken each other (one stroke, one opacity).
fn compact_dots(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    // (radius, opacity, colour) of the current run, and its path data.
    let mut run: Option<((String, String, String), String)> = None;
    let flush = |out: &mut String, run: &mut Option<((String, String, String), String)>| {
        if let Some(((r, op, fill), d)) = run.take() {
            let w = r.parse::<f64>().map_or(2.0, |r| 2.0 * r);
            out.push_str(&format!(
                "<path d=\"{d}\" fill=\"none\" stroke=\"{fill}\" stroke-opacity=\"{op}\" stroke-width=\"{w}\" stroke-linecap=\"round\"/>\n"
            ));
        }
    };
    for line in svg.split_inclusive('\n') {
        let dot = line
            .starts_with("<circle ")
            .then(|| {
                let (cx, cy, r, op, fill) = (
                    attr(line, "cx")?,
                    attr(line, "cy")?,
                    attr(line, "r")?,
                    attr(line, "opacity")?,
                    attr(line, "fill")?,
                );
                (fill != "none" && attr(line, "stroke") == Some("none"))
                    .then_some((cx, cy, r, op, fill))
            })
            .flatten();
        match dot {
            Some((cx, cy, r, op, fill)) => {
                let key = (r.to_string(), op.to_string(), fill.to_string());
                if run.as_ref().is_some_and(|(k, _)| *k != key) {
                    flush(&mut out, &mut run);
                }
                let (_, d) = run.get_or_insert_with(|| (key, String::new()));
                d.push_str(&format!("M{cx} {cy}h0"));
            }
            None => {
                flush(&mut out, &mut run);
                out.push_str(line);
            }
        }
    }
    flush(&mut out, &mut run);
    out
}

/// Dots drawn in an SVG written by [`figure`]: circles and path dots.
/// The kept samples, and the screened-out ones (grey crosses) drawn beneath
/// them: the fit is about the kept ones.
fn push_kept_and_screened(
    panel: &mut Panel,
    label: &str,
    color: RGBColor,
    kept: Vec<(f64, f64)>,
    screened: Vec<(f64, f64)>,
) {
    if !screened.is_empty() {
        let size = noise_size(screened.len()).min(3);
        panel.layers.push(Layer::Points {
            label: Some("screened out".to_string()),
            color: RGBColor(190, 190, 190),
            pts: screened,
            size,
            marker: Marker::Cross,
            alpha: 0.9,
        });
    }
    panel.layers.push(Layer::Points {
        label: Some(label.to_string()),
        color,
        pts: kept,
        size: 2,
        marker: Marker::Circle,
        alpha: 0.5,
    });
}

#[cfg(test)]
pub(crate) fn count_dots(svg: &str) -> usize {
    svg.matches("<circle").count() + svg.matches("h0").count()
}

/// A figure of the report: the SVG, or why it is missing, and its caption.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Figure {
    /// Short id (`kdist`, `raw-xy`, `radial`, `variance`, `azimuth`, `qc`).
    pub id: &'static str,
    /// Heading.
    pub title: String,
    /// The SVG document, or the reason there is none.
    pub svg: Result<String, String>,
    /// Caption (plain text; escaped by the HTML writer).
    pub caption: String,
}

impl Figure {
    /// The figure of a stage no method run produced, with the reason.
    fn absent(id: &'static str, title: String, g: &GroupReport, what: &str) -> Self {
        Figure {
            id,
            title,
            svg: Err(absent_reason(g, what)),
            caption: String::new(),
        }
    }
}

/// Why no run has a stage: each run's method and its refusal or absence.
fn absent_reason(g: &GroupReport, what: &str) -> String {
    let parts: Vec<String> = g
        .runs
        .iter()
        .map(|r| match &r.outcome {
            Ok(_) => format!("{}: no {what}", r.method),
            Err(why) => format!("{}: refused ({why})", r.method),
        })
        .collect();
    format!("No method that ran produced {what}. {}.", parts.join("; "))
}

fn from_note(g: &GroupReport, m: Method) -> String {
    if m == g.primary().method {
        format!("From method {m}.")
    } else {
        format!(
            "From method {m} (the requested method {} has none{}).",
            g.primary().method,
            match &g.primary().outcome {
                Err(why) => format!(": it refused — {why}"),
                Ok(_) => String::new(),
            }
        )
    }
}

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
            format!("Truth outlier kinds (column {col})"),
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
                    "truth {name}: {}",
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

/// A circle of radius `r` about the origin, as a closed polyline (from
/// [`magfix::EllipseSummary::outline_nt`]).
fn circle_points(r: f64) -> Vec<(f64, f64)> {
    let circle = magfix::EllipseSummary {
        centre_nt: [0.0, 0.0],
        semi_major_nt: r,
        semi_minor_nt: r,
        angle_deg: 0.0,
        rms_nt: 0.0,
        n_points: 0,
        largest_toolface_gap_deg: 0.0,
    };
    outline(&circle)
}

/// The outline of an ellipse as drawn (180 segments).
fn outline(e: &magfix::EllipseSummary) -> Vec<(f64, f64)> {
    e.outline_nt(180).into_iter().map(|[x, y]| (x, y)).collect()
}

/// Figure 3: the fitted ellipse and the corrected (Bx, By).
pub(crate) fn radial(g: &GroupReport) -> Result<Figure, ReportError> {
    let title = "Radial correction".to_string();
    let Some((run, ex, el)) = g.provider(|s| s.ellipse.as_ref()) else {
        return Ok(Figure::absent("radial", title, g, "an ellipse fit"));
    };
    let mut left = Panel::new("Raw samples and the fitted ellipse", "Bx (nT)", "By (nT)");
    left.equal_aspect = true;
    let kept = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter()
            .zip(&ex.sel_kind)
            .filter(|(_, k)| k.is_none())
            .map(|(p, _)| *p)
            .collect()
    };
    let raw_kept = kept(&g.sel_raw);
    let n_kept_drawn = raw_kept.len();
    debug_assert!(n_kept_drawn <= g.sel_raw.len());
    push_kept_and_screened(
        &mut left,
        "raw samples kept",
        RAW,
        raw_kept,
        ex.noise.iter().map(|n| n.raw).collect(),
    );
    left.layers.push(Layer::Line {
        label: Some(format!(
            "ellipse a={:.0}, b={:.0} nT, {:.1}°",
            el.semi_major_nt, el.semi_minor_nt, el.angle_deg
        )),
        color: FIT,
        pts: outline(el),
        width: 2,
        dashed: false,
        markers: false,
    });
    left.layers.push(Layer::Points {
        label: Some(format!(
            "centre ({:.0}, {:.0}) nT",
            el.centre_nt[0], el.centre_nt[1]
        )),
        color: FIT,
        pts: vec![(el.centre_nt[0], el.centre_nt[1])],
        size: 7,
        marker: Marker::Cross,
        alpha: 1.0,
    });
    let mut right = Panel::new(
        format!("Corrected (Bx, By), method {}", run.method),
        "Bx corrected (nT)",
        "By corrected (nT)",
    );
    right.equal_aspect = true;
    push_kept_and_screened(
        &mut right,
        "corrected samples kept",
        CORRECTED,
        kept(&ex.sel_corr),
        ex.noise.iter().map(|n| n.corr).collect(),
    );
    let scale = ex.summary.radial.as_ref().map_or(1.0, |r| r.xy_scale);
    let r = el.equal_area_radius_nt(scale);
    if r.is_finite() && r > 0.0 {
        right.layers.push(Layer::Line {
            label: Some(format!("circle r = √(ab)·s = {r:.0} nT")),
            color: FIT,
            pts: circle_points(r),
            width: 2,
            dashed: true,
            markers: false,
        });
    }
    right.layers.push(Layer::Points {
        label: Some("origin".into()),
        color: TRUTH,
        pts: vec![(0.0, 0.0)],
        size: 6,
        marker: Marker::Cross,
        alpha: 1.0,
    });
    let (svg, axis_note) = figure("radial", (WIDTH, 500), (1, 2), &[left, right])?;
    let radial_text = match &ex.summary.radial {
        Some(rs) => format!(
            "Offset removed ({:.1}, {:.1}) nT{}, x–y scale {:.4}, matrix [[{:.4}, {:.4}], [{:.4}, {:.4}]].",
            rs.centre_nt[0],
            rs.centre_nt[1],
            rs.centre_sigma_nt
                .map_or(String::new(), |s| format!(" ± ({:.1}, {:.1})", s[0], s[1])),
            rs.xy_scale,
            rs.matrix[0][0],
            rs.matrix[0][1],
            rs.matrix[1][0],
            rs.matrix[1][1]
        ),
        None => "No radial correction was applied.".to_string(),
    };
    let caption = format!(
        "Ellipse fitted to {} samples: centre ({:.1}, {:.1}) nT, semi-axes {:.1} and {:.1} nT, major axis at {:.1}° from +x, \
         RMS residual {:.2} nT, largest toolface gap {:.1}°. {} The dashed circle is the centred circle of the same area, \
         times the x–y scale. Drawn: {} of {} kept samples, {} screened-out. {}",
        el.n_points,
        el.centre_nt[0],
        el.centre_nt[1],
        el.semi_major_nt,
        el.semi_minor_nt,
        el.angle_deg,
        el.rms_nt,
        el.largest_toolface_gap_deg,
        radial_text,
        n_kept_drawn,
        g.n_samples - ex.n_noise,
        ex.noise.len(),
        from_note(g, run.method),
    );
    Ok(Figure {
        id: "radial",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}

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

/// Four significant digits.
pub(crate) fn fmt_sig(v: f64) -> String {
    if !v.is_finite() {
        // No report prints inf or NaN: the value is not available.
        return "n/a".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    if (-3..6).contains(&mag) {
        format!("{:.*}", (3 - mag).max(0) as usize, v)
    } else {
        format!("{v:.3e}")
    }
}

fn x_desc(g: &GroupReport) -> String {
    match (g.layout.x, g.units.by_station) {
        (XKind::Toolface, true) => "gravity toolface, station mean (°)".into(),
        (XKind::Toolface, false) => "gravity toolface (°)".into(),
        (XKind::Md, true) => "measured depth, station mean (file units)".into(),
        (XKind::Md, false) => "measured depth (file units)".into(),
        (XKind::Row, true) => "station, in file order (–)".into(),
        (XKind::Row, false) => "data row (–)".into(),
    }
}

fn units_note(g: &GroupReport) -> String {
    let what = if g.units.by_station {
        "stations"
    } else {
        "samples"
    };
    let how = if g.units.by_station {
        "each point is a station's mean over the rows a method kept (circular mean for azimuths; the raw data use every row)"
    } else {
        "each point is a sample; samples a method screened out are left out of its series"
    };
    format!(
        "Drawn: {} of {} {what} ({how}).",
        g.units.x.len(),
        g.units.n_total
    )
}

/// Series of the runs at the units: (method, values), successful runs only.
fn run_series<'a>(
    g: &'a GroupReport,
    pick: impl Fn(&'a super::extract::UnitVals) -> &'a Vec<Option<f64>>,
) -> Vec<(Method, &'a Vec<Option<f64>>)> {
    g.runs
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok().map(|e| (r.method, pick(&e.units))))
        .collect()
}

fn series_label(m: Method) -> String {
    if m == Method::None {
        "raw (none)".to_string()
    } else {
        format!("corrected: {m}")
    }
}

fn refused_note(g: &GroupReport) -> String {
    let refused: Vec<String> = g
        .runs
        .iter()
        .filter_map(|r| {
            r.outcome
                .as_ref()
                .err()
                .map(|why| format!("{} refused: {why}", r.method))
        })
        .collect();
    if refused.is_empty() {
        String::new()
    } else {
        format!(" {}.", refused.join("; "))
    }
}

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
            g.truth.azi_column.as_deref().unwrap_or("")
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

fn pts_small(g: &GroupReport) -> bool {
    g.units.x.len() <= 150
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_svg_text_and_escaped() {
        let mut p = Panel::new("a <b> & c", "x (nT)", "y (°)");
        p.layers.push(Layer::Points {
            label: Some("pts \"q\"".into()),
            color: RAW,
            pts: vec![(0.0, 0.0), (1.0, 2.0)],
            size: 2,
            marker: Marker::Circle,
            alpha: 1.0,
        });
        let (s, _) = figure("t", (400, 300), (1, 1), &[p]).unwrap();
        assert!(s.contains("<text"));
        assert!(s.contains("a &lt;b&gt; &amp; c"));
        assert!(s.contains("x (nT)") && s.contains("y (°)"));
        assert!(s.contains("pts &quot;q&quot;"));
    }

    #[test]
    fn equal_aspect_keeps_circles_round() {
        // A circle of radius 1000 nT: with equal aspect, the drawn x and y
        // extents in pixels agree within a pixel or two of rounding.
        let pts: Vec<(f64, f64)> = circle_points(1000.0)
            .into_iter()
            .map(|(x, y)| (x + 5000.0, y))
            .collect();
        let mut p = Panel::new("c", "Bx (nT)", "By (nT)");
        p.equal_aspect = true;
        p.layers.push(Layer::Points {
            label: None,
            color: RAW,
            pts,
            size: 1,
            marker: Marker::Circle,
            alpha: 1.0,
        });
        let (s, _) = figure("c", (800, 400), (1, 1), &[p]).unwrap();
        let mut cx = Vec::new();
        let mut cy = Vec::new();
        let d = attr(s.lines().find(|l| l.starts_with("<path")).unwrap(), "d").unwrap();
        for seg in d.split('M').skip(1) {
            let xy: Vec<f64> = seg
                .trim_end_matches("h0")
                .split(' ')
                .map(|v| v.parse().unwrap())
                .collect();
            cx.push(xy[0]);
            cy.push(xy[1]);
        }
        assert_eq!(count_dots(&s), 181);
        let span = |v: &[f64]| {
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        assert!(
            (span(&cx) - span(&cy)).abs() <= 2.0,
            "{} vs {}",
            span(&cx),
            span(&cy)
        );
        assert!(span(&cx) > 100.0);
    }

    #[test]
    fn dots_are_compacted_by_style() {
        let svg = "<svg>\n<circle cx=\"1\" cy=\"2\" r=\"2\" opacity=\"0.5\" fill=\"#787878\" stroke=\"none\" stroke-width=\"1\"/>\n\
                   <circle cx=\"3\" cy=\"4\" r=\"2\" opacity=\"0.5\" fill=\"#787878\" stroke=\"none\" stroke-width=\"1\"/>\n\
                   <circle cx=\"5\" cy=\"6\" r=\"4\" opacity=\"1\" fill=\"#D55E00\" stroke=\"none\" stroke-width=\"1\"/>\n\
                   <circle cx=\"7\" cy=\"8\" r=\"4\" opacity=\"1\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"/>\n</svg>\n";
        let c = compact_dots(svg);
        assert_eq!(
            c,
            "<svg>\n<path d=\"M1 2h0M3 4h0\" fill=\"none\" stroke=\"#787878\" stroke-opacity=\"0.5\" stroke-width=\"4\" stroke-linecap=\"round\"/>\n\
             <path d=\"M5 6h0\" fill=\"none\" stroke=\"#D55E00\" stroke-opacity=\"1\" stroke-width=\"8\" stroke-linecap=\"round\"/>\n\
             <circle cx=\"7\" cy=\"8\" r=\"4\" opacity=\"1\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"/>\n</svg>\n"
        );
        assert_eq!(count_dots(&c), 4);
    }

    #[test]
    fn axis_ranges_are_finite_and_bounded() {
        // Drawable ranges are kept as they are, without a note.
        assert_eq!(safe_range("x", (-3.0, 7.5)), ((-3.0, 7.5), None));
        assert_eq!(safe_range("x", (-AXIS_LIMIT, AXIS_LIMIT)).1, None);
        // Beyond the limit or infinite: clamped, and said.
        for (lo, hi) in [
            (-1.7e308, 1.7e308),
            (f64::NEG_INFINITY, f64::INFINITY),
            (0.0, f64::MAX),
        ] {
            let ((a, b), note) = safe_range("x", (lo, hi));
            assert!(a.is_finite() && b.is_finite() && b > a && (b - a).is_finite());
            assert!(a >= -AXIS_LIMIT && b <= AXIS_LIMIT);
            assert!(note.unwrap().contains("not drawn"));
        }
        // Flat beyond the limit, reversed, NaN: a finite range and a note.
        for r in [(1e308, 1e308), (5.0, 1.0), (f64::NAN, 1.0), (1e300, 1e300)] {
            let ((a, b), note) = safe_range("y", r);
            assert!(a.is_finite() && b.is_finite() && b > a, "{r:?}: {a} {b}");
            assert!(note.is_some(), "{r:?}");
        }
        // A panel of points at ±1.7e308 draws (it hung in tick generation)
        // and its note names the panel.
        let mut p = Panel::new("huge", "x", "y");
        p.layers.push(Layer::Points {
            label: None,
            color: RAW,
            pts: vec![(-1.7e308, 0.0), (1.7e308, 1.0)],
            size: 2,
            marker: Marker::Circle,
            alpha: 1.0,
        });
        let (svg, note) = figure("h", (400, 300), (1, 1), &[p]).unwrap();
        assert!(svg.contains("</svg>"));
        assert!(
            note.starts_with(" Axes: huge — the x range of the data"),
            "{note}"
        );
    }

    #[test]
    fn fmt_sig_digits() {
        assert_eq!(fmt_sig(1234.5678), "1235");
        assert_eq!(fmt_sig(0.012345), "0.01235");
        assert_eq!(fmt_sig(1.5e9), "1.500e9");
        assert_eq!(fmt_sig(0.0), "0");
        assert_eq!(fmt_sig(f64::INFINITY), "n/a");
    }
}
