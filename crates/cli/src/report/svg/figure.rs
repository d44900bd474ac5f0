//! What the figure builders share: the [`Figure`] they return, the
//! captions' common sentences, series labels and number formatting.

use super::engine::{Layer, Panel};
use super::style::{Marker, noise_size};
use crate::report::extract::{GroupReport, UnitVals, XKind};
use magfix::Method;
use plotters::style::RGBColor;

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
    pub(crate) fn absent(id: &'static str, title: String, g: &GroupReport, what: &str) -> Self {
        Figure {
            id,
            title,
            svg: Err(absent_reason(g, what)),
            caption: String::new(),
        }
    }
}

/// Why no run has a stage: each run's method and its refusal or absence.
pub(crate) fn absent_reason(g: &GroupReport, what: &str) -> String {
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

pub(crate) fn from_note(g: &GroupReport, m: Method) -> String {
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

/// The kept samples, and the screened-out ones (grey crosses) drawn beneath
/// them: the fit is about the kept ones.
pub(crate) fn push_kept_and_screened(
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

pub(crate) fn x_desc(g: &GroupReport) -> String {
    match (g.layout.x, g.units.by_station) {
        (XKind::Toolface, true) => "gravity toolface, station mean (°)".into(),
        (XKind::Toolface, false) => "gravity toolface (°)".into(),
        (XKind::Md, true) => "measured depth, station mean (file units)".into(),
        (XKind::Md, false) => "measured depth (file units)".into(),
        (XKind::Row, true) => "station, in file order (–)".into(),
        (XKind::Row, false) => "data row (–)".into(),
    }
}

pub(crate) fn units_note(g: &GroupReport) -> String {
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
pub(crate) fn run_series<'a>(
    g: &'a GroupReport,
    pick: impl Fn(&'a UnitVals) -> &'a Vec<Option<f64>>,
) -> Vec<(Method, &'a Vec<Option<f64>>)> {
    g.runs
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok().map(|e| (r.method, pick(&e.units))))
        .collect()
}

pub(crate) fn series_label(m: Method) -> String {
    if m == Method::None {
        "raw (none)".to_string()
    } else {
        format!("corrected: {m}")
    }
}

pub(crate) fn refused_note(g: &GroupReport) -> String {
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

pub(crate) fn pts_small(g: &GroupReport) -> bool {
    g.units.x.len() <= 150
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmt_sig_digits() {
        assert_eq!(fmt_sig(1234.5678), "1235");
        assert_eq!(fmt_sig(0.012345), "0.01235");
        assert_eq!(fmt_sig(1.5e9), "1.500e9");
        assert_eq!(fmt_sig(0.0), "0");
        assert_eq!(fmt_sig(f64::INFINITY), "n/a");
    }
}
