//! The trajectory figure of a well: plan view (east, north) and vertical
//! section of the raw and the corrected trajectory (positions from
//! [`crate::report::track`]).

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::Figure;
use super::style::{RAW, method_color};
use crate::report::error::ReportError;
use crate::report::extract::GroupReport;
use crate::report::track::Track;

/// Figure: plan view and vertical section, raw and corrected.
pub(crate) fn trajectory(g: &GroupReport) -> Result<Figure, ReportError> {
    let title = "Trajectory: plan view and vertical section, raw and corrected".to_string();
    let tracks: Vec<(magfix::Method, &Track)> = g
        .runs
        .iter()
        .filter_map(|r| match &r.outcome {
            Ok(e) => match &e.track {
                Some(Ok(t)) => Some((r.method, t)),
                _ => None,
            },
            Err(_) => None,
        })
        .collect();
    let primary = g.primary();
    let corrected = tracks
        .iter()
        .find(|(m, _)| *m == primary.method && *m != magfix::Method::None);
    let raw = tracks.iter().find(|(m, _)| *m == magfix::Method::None);
    let (Some((pm, pt)), Some((_, rt))) = (corrected, raw) else {
        let why = g
            .runs
            .iter()
            .map(|r| match &r.outcome {
                Ok(e) => match &e.track {
                    Some(Err(why)) => format!("{}: {why}", r.method),
                    Some(Ok(_)) => format!("{}: positioned", r.method),
                    None => format!("{}: no md", r.method),
                },
                Err(why) => format!("{}: refused ({why})", r.method),
            })
            .collect::<Vec<_>>()
            .join("; ");
        return Ok(Figure {
            id: "trajectory",
            title,
            svg: Err(format!(
                "The requested method and the raw data are both needed ({why})."
            )),
            caption: String::new(),
        });
    };
    // The vertical section runs along the corrected bottom hole's azimuth.
    let vs_azi = pt.trajectory.points.last().map_or(0.0, |p| p.azi_deg);
    let mut plan = Panel::new("Plan view", "east (file units)", "north (file units)");
    plan.equal_aspect = true;
    let mut vs = Panel::new(
        format!("Vertical section along {vs_azi:.1}°"),
        "vertical section (file units)",
        "−TVD (file units, up)",
    );
    for (label, color, t) in [
        ("raw (none)".to_string(), RAW, rt),
        (format!("corrected: {pm}"), method_color(*pm), pt),
    ] {
        plan.layers.push(Layer::Line {
            label: Some(label.clone()),
            color,
            pts: t
                .trajectory
                .points
                .iter()
                .map(|p| (p.east, p.north))
                .collect(),
            width: 2,
            dashed: false,
            markers: false,
        });
        let v = t.trajectory.vertical_section(vs_azi);
        vs.layers.push(Layer::Line {
            label: Some(label),
            color,
            pts: v
                .iter()
                .zip(&t.trajectory.points)
                .map(|(x, p)| (*x, -p.tvd))
                .collect(),
            width: 2,
            dashed: false,
            markers: false,
        });
    }
    let (svg, axis_note) = figure("trajectory", (WIDTH, 1100), (2, 1), &[plan, vs])?;
    let north = if pt.true_north {
        "true north (the reference's declination)"
    } else {
        "magnetic north (no declination was given)"
    };
    let bottom = |t: &Track| t.trajectory.points.last().copied().unwrap_or_default();
    let (b, r) = (bottom(pt), bottom(rt));
    let caption = format!(
        "Minimum curvature from a vertical tie-on at md 0 (magfix::survey), stations reduced from \
         the rows each method kept; azimuths from {north}. Bottom hole at md {:.1}: corrected \
         (TVD, N, E) = ({:.2}, {:.2}, {:.2}), raw ({:.2}, {:.2}, {:.2}).",
        b.md, b.tvd, b.north, b.east, r.tvd, r.north, r.east
    );
    Ok(Figure {
        id: "trajectory",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
