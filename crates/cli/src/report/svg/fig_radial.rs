//! Figure 3 of a group: the fitted ellipse and the corrected (Bx, By).

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::{Figure, from_note, push_kept_and_screened};
use super::style::{CORRECTED, FIT, Marker, RAW, TRUTH};
use crate::report::error::ReportError;
use crate::report::extract::GroupReport;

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
