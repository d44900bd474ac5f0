//! Colours, markers and names of what the figures draw.

use magfix::Method;
use plotters::style::RGBColor;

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
        // `Method` is non-exhaustive: a method added to the library is
        // drawn in the palette's sky blue until it gets its own colour.
        _ => RGBColor(86, 180, 233),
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
pub(crate) fn noise_size(n: usize) -> u32 {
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
