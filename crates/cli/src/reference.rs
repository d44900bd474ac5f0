//! The reference field from the command line, and `magfix reference`.

use crate::args::{ModelArg, RefFormat, ReferenceArgs, ReferenceCmdArgs};
use crate::terminal::{print_stdout, usage};
use anyhow::Result;
use magfix::core::Reference;
use magfix::geomag::Model;
use magfix_cli::refspec::{RefSpecError, ReferenceReport, ReferenceSpec, model_field};

fn model_for(arg: Option<ModelArg>) -> Option<Model> {
    arg.map(|m| match m {
        ModelArg::Igrf14 => Model::Igrf14,
        ModelArg::Wmm2025 => Model::Wmm2025,
    })
}

/// The command line's words for a reference that cannot be resolved: usage
/// errors (status 2) for the combinations and the model's dates, the
/// option as context for the rest.
fn refspec_error(e: RefSpecError) -> anyhow::Error {
    match e {
        RefSpecError::Ambiguous => usage(
            "give the reference either as --field-nt F --dip-deg D, or as --lat --lon --date (not both, and not in part)",
        ),
        RefSpecError::OrientationWithoutField => usage(
            "--declination-deg and --grid-convergence-deg need a reference field: give --field-nt F --dip-deg D, or --lat --lon --date",
        ),
        RefSpecError::DateOutsideModel {
            date,
            model,
            start,
            end,
        } => usage(format!(
            "--date {date}: outside the validity of {model} ({start} to {end}); give --model igrf14 or another date"
        )),
        RefSpecError::Field(e) => anyhow::Error::new(e).context("--field-nt/--dip-deg"),
        RefSpecError::Declination(e) => anyhow::Error::new(e).context("--declination-deg"),
        RefSpecError::GridConvergence(e) => anyhow::Error::new(e).context("--grid-convergence-deg"),
        // The model's failures read "geomagnetic model … at …: why".
        e => anyhow::Error::new(e),
    }
}

/// The reference given on the command line, if any, and a description of
/// where it came from.
pub fn resolve(a: &ReferenceArgs) -> Result<Option<(Reference, String)>> {
    let spec = ReferenceSpec {
        field_nt: a.field_nt,
        dip_deg: a.dip_deg,
        lat: a.lat,
        lon: a.lon,
        date: a.date.clone(),
        altitude_m: a.altitude_m,
        model: model_for(a.model),
        declination_deg: a.declination_deg,
        grid_convergence_deg: a.grid_convergence_deg,
    };
    Ok(spec
        .resolve()
        .map_err(refspec_error)?
        .map(|r| (r.reference, r.description)))
}

/// `magfix reference`.
pub fn command(a: &ReferenceCmdArgs) -> Result<()> {
    let fe = model_field(a.lat, a.lon, &a.date, a.altitude_m, model_for(a.model))
        .map_err(refspec_error)?;
    let mut text = String::new();
    match a.format {
        RefFormat::Json => {
            text.push_str(&String::from_utf8_lossy(
                &magfix_cli::output::to_json_checked(&ReferenceReport::from_elements(
                    &fe,
                    &a.date,
                    a.lat,
                    a.lon,
                    a.altitude_m,
                ))?,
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
    fn model_arg_names_the_model() {
        assert_eq!(model_for(None), None);
        assert_eq!(model_for(Some(ModelArg::Igrf14)), Some(Model::Igrf14));
        assert_eq!(model_for(Some(ModelArg::Wmm2025)), Some(Model::Wmm2025));
    }
}
