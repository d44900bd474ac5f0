//! The trajectory figure of a well: plan view (east, north) and vertical
//! section of the raw and the corrected trajectory (positions from
//! [`crate::report::track`]), with the ellipses of uncertainty of their
//! tool codes at regular md intervals: horizontal in the plan view, in the
//! section's plane in the vertical section.

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::Figure;
use super::style::{RAW, method_color};
use crate::report::error::ReportError;
use crate::report::extract::GroupReport;
use crate::report::track::{Track, TrackUncertainty};

/// Ellipses drawn along each trajectory (at regular md intervals).
const ELLIPSES: usize = 8;
/// Points of one ellipse's outline.
const OUTLINE_POINTS: usize = 48;

/// The outlines of the ellipses at `k` σ at regular intervals along the
/// track, each closed and separated from the next by a break: in the plan
/// view (east, north), and in the vertical section along `vs_azi`
/// (section, −TVD) when `vs` holds the points' section coordinates.
fn ellipse_outlines(
    t: &Track,
    u: &TrackUncertainty,
    k: f64,
    vs: Option<(f64, &[f64])>,
) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    for i in t.trajectory.regular_indices(ELLIPSES) {
        let (Some(p), Some(s)) = (t.trajectory.points.get(i), u.u.stations.get(i)) else {
            continue;
        };
        if !pts.is_empty() {
            pts.push((f64::NAN, f64::NAN));
        }
        match vs {
            None => pts.extend(
                s.ellipse(k)
                    .outline(p.north, p.east, OUTLINE_POINTS)
                    .into_iter()
                    .map(|(n, e)| (e, n)),
            ),
            Some((azi, x)) => {
                let Some(&x) = x.get(i) else { continue };
                pts.extend(
                    s.cov
                        .in_vertical_section(azi)
                        .horizontal_ellipse(k)
                        .outline(x, p.tvd, OUTLINE_POINTS)
                        .into_iter()
                        .map(|(x, d)| (x, -d)),
                );
            }
        }
    }
    pts
}

/// The caption's sentence on one trajectory's ellipses.
fn ellipse_note(name: &str, t: &Track, k: f64) -> String {
    match &t.uncertainty {
        Ok(u) => {
            let mut s = format!("{name}: {}", u.choice.code);
            if let Some(sub) = u.choice.substitution {
                s += &format!(" ({sub})");
            }
            if let Some(b) = u.u.stations.last() {
                let e = b.ellipse(k);
                s += &format!(
                    ", {k}σ at the bottom hole {:.2} × {:.2} (semi-axes), major axis at {:.1}°",
                    e.semi_major, e.semi_minor, e.azimuth_deg
                );
            }
            if u.u.flagged > 0 {
                s += &format!(
                    ", {} stations inside the exclusion band with {}'s terms",
                    u.u.flagged,
                    u.u.fallback.as_deref().unwrap_or("the fallback code")
                );
            }
            s
        }
        Err(why) => format!("{name}: no ellipses ({why})"),
    }
}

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
    let k = g.sigma;
    // The range of `--sigma` (a library caller may pass anything).
    let draw_ellipses = crate::opts::SIGMA.contains(k);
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
            label: Some(label.clone()),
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
        if let (true, Ok(u)) = (draw_ellipses, &t.uncertainty) {
            let name = format!("{label}: {k}σ ellipses, {}", u.choice.code);
            for (panel, section) in [(&mut plan, None), (&mut vs, Some((vs_azi, v.as_slice())))] {
                let pts = ellipse_outlines(t, u, k, section);
                if !pts.is_empty() {
                    panel.layers.push(Layer::Line {
                        label: Some(name.clone()),
                        color,
                        pts,
                        width: 1,
                        dashed: false,
                        markers: false,
                    });
                }
            }
        }
    }
    let (svg, axis_note) = figure("trajectory", (WIDTH, 1100), (2, 1), &[plan, vs])?;
    let north = if pt.true_north {
        "true north (the reference's declination)"
    } else {
        "magnetic north (no declination was given)"
    };
    let bottom = |t: &Track| t.trajectory.points.last().copied().unwrap_or_default();
    let (b, r) = (bottom(pt), bottom(rt));
    let mut caption = format!(
        "Minimum curvature from a vertical tie-on at md 0 (magfix::survey), stations reduced from \
         the rows each method kept; azimuths from {north}. Bottom hole at md {:.1}: corrected \
         (TVD, N, E) = ({:.2}, {:.2}, {:.2}), raw ({:.2}, {:.2}, {:.2}).",
        b.md, b.tvd, b.north, b.east, r.tvd, r.north, r.east
    );
    if draw_ellipses {
        let quality = [pt, rt].iter().find_map(|t| t.uncertainty.as_ref().ok());
        caption += &format!(
            " Thin closed curves: the {k}σ ellipses of uncertainty at {ELLIPSES} regular md \
             intervals, horizontal in the plan view and in the section's plane in the vertical \
             section (ISCWSA/OWSG model, magfix::survey; md read as metres) — {}; {}.",
            ellipse_note("raw", rt, k),
            ellipse_note("corrected", pt, k)
        );
        match quality {
            Some(u) if u.quality_assumed => {
                caption += &format!(
                    " The reference uncertainty has no OWSG class; the codes for {} are used.",
                    u.quality
                )
            }
            Some(u) => caption += &format!(" Codes for a reference of {}.", u.quality),
            None => {}
        }
    } else {
        caption += &format!(
            " No ellipses: their number of standard deviations is outside {}.",
            crate::opts::SIGMA
        );
    }
    Ok(Figure {
        id: "trajectory",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
