//! The plot engine: a figure is a grid of [`Panel`]s, each a list of
//! [`Layer`]s; plotters lays out the axes, ticks and legends, and
//! [`SvgWriter`] writes the SVG. Every axis range is finite and within
//! ±[`AXIS_LIMIT`]. Text is written as SVG `<text>` elements, escaped; no
//! font library is used — plotters' built-in size estimate lays out the
//! labels and the browser renders them with its own sans-serif font.

use super::style::Marker;
use super::writer::SvgWriter;
use crate::report::error::ReportError;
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
    pub(crate) fn new(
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
    area: &DrawingArea<SvgWriter<'_>, Shift>,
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
                        move |(x, y)| -> DynElement<'static, SvgWriter<'_>, (i32, i32)> {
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
                                move |(x, y)| -> DynElement<'static, SvgWriter<'_>, (i32, i32)> {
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
        let root = SvgWriter::new(&mut buf, size).into_drawing_area();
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
    Ok((buf, note))
}

/// Dots drawn in an SVG written by [`figure`]: circles and path dots.
#[cfg(test)]
pub(crate) fn count_dots(svg: &str) -> usize {
    svg.matches("<circle").count() + svg.matches("h0").count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::style::RAW;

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
        let pts: Vec<(f64, f64)> = (0..=180)
            .map(|i| {
                let t = f64::from(i) * std::f64::consts::TAU / 180.0;
                (5000.0 + 1000.0 * t.cos(), 1000.0 * t.sin())
            })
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
        let path = s.lines().find(|l| l.starts_with("<path")).unwrap();
        let d = path["<path d=\"".len()..].split('"').next().unwrap();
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
}
