//! The reference field from the command line, and `magfix reference`.

use crate::args::{ModelArg, RefFormat, ReferenceArgs, ReferenceCmdArgs};
use anyhow::{Context, Result, anyhow, bail};
use magfix::core::Reference;
use magfix::geomag::{self, FieldElements, GeodeticPoint, Model};

/// Parses `YYYY-MM-DD` into a decimal year.
fn decimal_year(date: &str) -> Result<f64> {
    let bad = || anyhow!("--date '{date}': expected a date as YYYY-MM-DD, e.g. 2025-06-30");
    let parts: Vec<&str> = date.trim().split('-').collect();
    let [y, m, d] = parts.as_slice() else {
        return Err(bad());
    };
    if y.len() != 4 || m.len() != 2 || d.len() != 2 {
        return Err(bad());
    }
    let year: i32 = y.parse().map_err(|_| bad())?;
    let month: u32 = m.parse().map_err(|_| bad())?;
    let day: u32 = d.parse().map_err(|_| bad())?;
    geomag::decimal_year(year, month, day).with_context(|| format!("--date '{date}'"))
}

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
fn model_field(
    lat: f64,
    lon: f64,
    date: &str,
    altitude_m: f64,
    model: Option<ModelArg>,
) -> Result<FieldElements> {
    let year = decimal_year(date)?;
    let model = model_for(model, year);
    geomag::field(model, GeodeticPoint::new(lat, lon, altitude_m), year)
        .with_context(|| format!("geomagnetic model {model} at lat {lat}, lon {lon}, {date}"))
}

/// The reference given on the command line, if any, and a description of
/// where it came from.
pub fn resolve(a: &ReferenceArgs) -> Result<Option<(Reference, String)>> {
    let mut r = match (a.field_nt, a.dip_deg, a.lat, a.lon, a.date.as_deref()) {
        (Some(f), Some(d), None, None, None) => {
            let r = Reference::new(f, d).context("--field-nt/--dip-deg")?;
            (r, format!("given: F {f} nT, dip {d}°"))
        }
        (None, None, Some(lat), Some(lon), Some(date)) => {
            let alt = a.altitude_m.unwrap_or(0.0);
            let fe = model_field(lat, lon, date, alt, a.model)?;
            let r = Reference::new(fe.total_nt, fe.dip_deg)
                .context("the geomagnetic model gave an invalid field")?
                .with_declination(fe.declination_deg);
            let desc = format!(
                "{} at lat {lat}°, lon {lon}°, {alt} m, {date}: F {:.1} nT, dip {:.4}°, declination {:.4}°",
                fe.model, fe.total_nt, fe.dip_deg, fe.declination_deg
            );
            (r, desc)
        }
        (None, None, None, None, None) => {
            if a.declination_deg.is_some() || a.grid_convergence_deg.is_some() {
                bail!(
                    "--declination-deg and --grid-convergence-deg need a reference field: give --field-nt F --dip-deg D, or --lat --lon --date"
                );
            }
            return Ok(None);
        }
        _ => bail!(
            "give the reference either as --field-nt F --dip-deg D, or as --lat --lon --date (not both, and not in part)"
        ),
    };
    for (name, v) in [
        ("--declination-deg", a.declination_deg),
        ("--grid-convergence-deg", a.grid_convergence_deg),
    ] {
        if v.is_some_and(|v| !v.is_finite()) {
            bail!("{name} must be a finite number of degrees");
        }
    }
    if let Some(d) = a.declination_deg {
        r.0 = r.0.with_declination(d);
        r.1.push_str(&format!("; declination {d}° given"));
    }
    if let Some(c) = a.grid_convergence_deg {
        r.0 = r.0.with_grid_convergence(c);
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
                date: &a.date,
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
                a.date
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
    crate::commands::print_stdout(&text)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert!((decimal_year("2025-01-01").unwrap() - 2025.0).abs() < 1e-12);
        assert!(decimal_year("2025-13-01").is_err());
        assert!(decimal_year("25-1-1").is_err());
        assert!(decimal_year("2025/01/01").is_err());
    }

    #[test]
    fn default_model_by_date() {
        assert_eq!(model_for(None, 2026.0), Model::Wmm2025);
        assert_eq!(model_for(None, 2010.0), Model::Igrf14);
        assert_eq!(model_for(Some(ModelArg::Igrf14), 2026.0), Model::Igrf14);
    }
}
