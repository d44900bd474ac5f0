//! The MSA figure of a well: per-station B-total and dip residuals against
//! the reference before and after Brooks MSA, the stations the solve
//! excluded marked. Every value is the MSA summary's
//! (`magfix::MsaSummary::stations`); the md of each station comes from its
//! first record.

use super::engine::{Layer, Panel, WIDTH, figure};
use super::figure::Figure;
use super::style::{CORRECTED, Marker, RAW, REFERENCE};
use crate::report::error::ReportError;
use crate::report::extract::GroupReport;
use plotters::style::RGBColor;

/// Colour of the excluded stations' markers.
const EXCLUDED: RGBColor = RGBColor(213, 94, 0);

/// Figure: the MSA residuals per station, before and after, for a well.
pub(crate) fn msa_residuals(g: &GroupReport) -> Result<Figure, ReportError> {
    let title = "MSA residuals per station: B-total and dip against the reference".to_string();
    let Some((run, e, msa)) = g.provider(|s| s.msa.as_ref()) else {
        return Ok(Figure {
            id: "msa",
            title,
            svg: Err(format!(
                "No method that ran is Brooks MSA ({}).",
                g.runs
                    .iter()
                    .map(|r| match &r.outcome {
                        Ok(_) => format!("{}: no MSA", r.method),
                        Err(why) => format!("{}: refused ({why})", r.method),
                    })
                    .collect::<Vec<_>>()
                    .join("; ")
            )),
            caption: String::new(),
        });
    };
    let mds = &e.msa_station_md;
    let by_md = mds.iter().all(Option::is_some) && !mds.is_empty();
    let x_of = |i: usize| -> f64 {
        if by_md {
            mds[i].unwrap_or(f64::NAN)
        } else {
            (i + 1) as f64
        }
    };
    let x_desc = if by_md {
        "measured depth of the station (file units)"
    } else {
        "station, in file order (–)"
    };
    let mut b = Panel::new("B-total − F", x_desc, "ΔB-total (nT)");
    let mut d = Panel::new("dip − D", x_desc, "Δdip (°)");
    let series =
        |pick: &dyn Fn(&magfix::StationResidual) -> f64, excluded: bool| -> Vec<(f64, f64)> {
            msa.stations
                .iter()
                .enumerate()
                .filter(|(_, s)| s.excluded == excluded)
                .map(|(i, s)| (x_of(i), pick(s)))
                .collect()
        };
    for (p, before, after) in [
        (
            &mut b,
            (&|s: &magfix::StationResidual| s.db_total_before_nt)
                as &dyn Fn(&magfix::StationResidual) -> f64,
            (&|s: &magfix::StationResidual| s.db_total_after_nt)
                as &dyn Fn(&magfix::StationResidual) -> f64,
        ),
        (
            &mut d,
            &|s: &magfix::StationResidual| s.ddip_before_deg,
            &|s: &magfix::StationResidual| s.ddip_after_deg,
        ),
    ] {
        p.layers.push(Layer::HLine {
            label: None,
            color: REFERENCE,
            y: 0.0,
            dashed: true,
        });
        p.layers.push(Layer::Points {
            label: Some("before (raw readings)".into()),
            color: RAW,
            pts: series(before, false),
            size: 3,
            marker: Marker::Circle,
            alpha: 0.8,
        });
        p.layers.push(Layer::Points {
            label: Some(format!("after ({})", run.method)),
            color: CORRECTED,
            pts: series(after, false),
            size: 3,
            marker: Marker::Circle,
            alpha: 0.9,
        });
        let ex_after = series(after, true);
        if !ex_after.is_empty() {
            let mut ex = series(before, true);
            ex.extend(ex_after);
            p.layers.push(Layer::Points {
                label: Some("excluded from the solve (before and after)".into()),
                color: EXCLUDED,
                pts: ex,
                size: 5,
                marker: Marker::Cross,
                alpha: 1.0,
            });
        }
    }
    let (svg, axis_note) = figure("msa", (WIDTH, 820), (2, 1), &[b, d])?;
    let n_ex = msa.stations.iter().filter(|s| s.excluded).count();
    let caption = format!(
        "From method {} ({}). {} stations, {} excluded from the solve as outliers (crosses). \
         RMS before → after: B-total {:.1} → {:.1} nT, dip {:.4} → {:.4}° (stations used in the solve).{}",
        run.method,
        match msa.terms {
            magfix::MsaTermsChoice::Biases => "biases",
            magfix::MsaTermsChoice::BiasesAndScales => "biases and scale factors",
            magfix::MsaTermsChoice::BiasesScalesCross =>
                "biases, scale factors and x–y cross-coupling",
        },
        msa.stations.len(),
        n_ex,
        msa.rms_b_before_nt,
        msa.rms_b_after_nt,
        msa.rms_dip_before_deg,
        msa.rms_dip_after_deg,
        if by_md {
            String::new()
        } else {
            " The records carry no md: stations are in file order.".to_string()
        }
    );
    Ok(Figure {
        id: "msa",
        title,
        svg: Ok(svg),
        caption: caption + &axis_note,
    })
}
