//! The reference field from the command line, and `magfix reference`.

use crate::args::{ModelArg, RefFormat, ReferenceArgs, ReferenceCmdArgs};
use crate::terminal::{print_stdout, usage};
use anyhow::{Context, Result};
use magfix::core::Reference;
use magfix::geomag::{self, FieldElements, GeodeticPoint, Model};
use magfix_cli::opts::Date;

fn model_for(arg: Option<ModelArg>, year: f64) -> Model {
    match arg {
        Some(ModelArg::Igrf14) => Model::Igrf14,
        Some(ModelArg::Wmm2025) => Model::Wmm2025,
        None => {
            let (start, end) = Model::Wmm2025.valid_range();
            if (start..end).contains(&year) {
                Model::Wmm2025
            } else {
                Model::Igrf14
            }
        }
    }
}

/// Evaluates a geomagnetic model at a place and date.
///
/// The values are within their ranges (the value parsers of `opts`); a date
/// outside the validity of the model asked for is a usage error.
fn model_field(
    lat: f64,
    lon: f64,
    date: &Date,
    altitude_m: f64,
    model: Option<ModelArg>,
) -> Result<FieldElements> {
    let year = date.decimal_year;
    let model = model_for(model, year);
    let (start, end) = model.valid_range();
    if !(start..=end).contains(&year) {
        return Err(usage(format!(
            "--date {}: outside the validity of {model} ({start} to {end}); give --model igrf14 or another date",
            date.text
        )));
    }
    geomag::field(model, GeodeticPoint::new(lat, lon, altitude_m), year).with_context(|| {
        format!(
            "geomagnetic model {model} at lat {lat}, lon {lon}, {}",
            date.text
        )
    })
}

/// The reference given on the command line, if any, and a description of
/// where it came from.
pub fn resolve(a: &ReferenceArgs) -> Result<Option<(Reference, String)>> {
    let mut r = match (a.field_nt, a.dip_deg, a.lat, a.lon, a.date.as_ref()) {
        (Some(f), Some(d), None, None, None) => {
            let r = Reference::new(f, d).context("--field-nt/--dip-deg")?;
            (r, format!("given: F {f} nT, dip {d}°"))
        }
        (None, None, Some(lat), Some(lon), Some(date)) => {
            let alt = a.altitude_m.unwrap_or(0.0);
            let fe = model_field(lat, lon, date, alt, a.model)?;
            let r = Reference::new(fe.total_nt, fe.dip_deg)
                .and_then(|r| r.with_declination(fe.declination_deg))
                .context("the geomagnetic model gave an invalid field")?;
            let desc = format!(
                "{} at lat {lat}°, lon {lon}°, {alt} m, {}: F {:.1} nT, dip {:.4}°, declination {:.4}°",
                fe.model, date.text, fe.total_nt, fe.dip_deg, fe.declination_deg
            );
            (r, desc)
        }
        (None, None, None, None, None) => {
            if a.declination_deg.is_some() || a.grid_convergence_deg.is_some() {
                return Err(usage(
                    "--declination-deg and --grid-convergence-deg need a reference field: give --field-nt F --dip-deg D, or --lat --lon --date",
                ));
            }
            return Ok(None);
        }
        _ => {
            return Err(usage(
                "give the reference either as --field-nt F --dip-deg D, or as --lat --lon --date (not both, and not in part)",
            ));
        }
    };
    if let Some(d) = a.declination_deg {
        r.0 = r.0.with_declination(d).context("--declination-deg")?;
        r.1.push_str(&format!("; declination {d}° given"));
    }
    if let Some(c) = a.grid_convergence_deg {
        r.0 =
            r.0.with_grid_convergence(c)
                .context("--grid-convergence-deg")?;
        r.1.push_str(&format!("; grid convergence {c}°"));
    }
    Ok(Some(r))
}

#[derive(serde::Serialize)]
struct RefJson<'a> {
    total_nt: f64,
    dip_deg: f64,
    declination_deg: f64,
    horizontal_nt: f64,
    north_nt: f64,
    east_nt: f64,
    down_nt: f64,
    model: &'static str,
    decimal_year: f64,
    date: &'a str,
    lat_deg: f64,
    lon_deg: f64,
    altitude_m: f64,
}

/// `magfix reference`.
pub fn command(a: &ReferenceCmdArgs) -> Result<()> {
    let fe = model_field(a.lat, a.lon, &a.date, a.altitude_m, a.model)?;
    let mut text = String::new();
    match a.format {
        RefFormat::Json => {
            let j = RefJson {
                total_nt: fe.total_nt,
                dip_deg: fe.dip_deg,
                declination_deg: fe.declination_deg,
                horizontal_nt: fe.horizontal_nt,
                north_nt: fe.north_nt,
                east_nt: fe.east_nt,
                down_nt: fe.down_nt,
                model: fe.model.id(),
                decimal_year: fe.decimal_year,
                date: &a.date.text,
                lat_deg: a.lat,
                lon_deg: a.lon,
                altitude_m: a.altitude_m,
            };
            text.push_str(&String::from_utf8_lossy(
                &magfix_cli::output::to_json_checked(&j)?,
            ));
        }
        RefFormat::Text => {
            outln!(
                text,
                "model        {} (decimal year {:.4})",
                fe.model,
                fe.decimal_year
            );
            outln!(
                text,
                "location     lat {}°, lon {}°, {} m above the WGS84 ellipsoid, {}",
                a.lat,
                a.lon,
                a.altitude_m,
                a.date.text
            );
            outln!(text, "total        {:>12.1} nT", fe.total_nt);
            outln!(
                text,
                "dip          {:>12.4} °   (positive down)",
                fe.dip_deg
            );
            outln!(
                text,
                "declination  {:>12.4} °   (positive east)",
                fe.declination_deg
            );
            outln!(text, "horizontal   {:>12.1} nT", fe.horizontal_nt);
            outln!(text, "north        {:>12.1} nT", fe.north_nt);
            outln!(text, "east         {:>12.1} nT", fe.east_nt);
            outln!(text, "down         {:>12.1} nT", fe.down_nt);
            outln!(text);
            outln!(
                text,
                "use: --field-nt {:.1} --dip-deg {:.4} --declination-deg {:.4}",
                fe.total_nt,
                fe.dip_deg,
                fe.declination_deg
            );
        }
    }
    print_stdout(&text)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_model_by_date() {
        assert_eq!(model_for(None, 2026.0), Model::Wmm2025);
        assert_eq!(model_for(None, 2010.0), Model::Igrf14);
        assert_eq!(model_for(Some(ModelArg::Igrf14), 2026.0), Model::Igrf14);
    }
}
