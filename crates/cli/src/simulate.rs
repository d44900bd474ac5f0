//! `magfix simulate`: argument mapping and the CSV/JSON writers. The
//! numerics are `magfix::simulate`.

use crate::args::{
    EarthFrameChoice, SimCommonArgs, SimErrorArgs, SimRotationArgs, SimWellArgs, SimulateCommand,
};
use crate::terminal::usage;
use anyhow::{Context, Result};
use magfix::core::{GUnit, Reference};
use magfix::simulate::{
    Disturbance, EarthField, EarthFrame, ErrorSpec, RotationSpec, SimError, Simulation, WellSpec,
    simulate_rotation, simulate_well,
};
use magfix_cli::num::{push_angle, push_fixed};
use magfix_cli::opts::Words;
use magfix_cli::output::{Endpoint, Sink, check_distinct};
use magfix_cli::sim_spec;
use std::io::Write;
use std::path::Path;

fn errors(e: &SimErrorArgs, defaults: &ErrorSpec) -> ErrorSpec {
    ErrorSpec {
        hard_iron: sim_spec::hard_iron(
            e.hard_iron_random,
            e.hard_iron_nt,
            e.hard_iron_radial_max_nt,
            e.hard_iron_axial_range_nt,
        ),
        soft_iron_scale: e.soft_iron_scale,
        soft_iron_cross: e.soft_iron_cross,
        noise_nt: e.noise_nt,
        noise_g: e.noise_g,
        spike_fraction: e.spike_fraction.unwrap_or(defaults.spike_fraction),
        spike_nt: e.spike_nt,
        bursts: e.bursts.unwrap_or(defaults.bursts),
        burst_len: e.burst_len,
        burst_nt: e.burst_nt,
    }
}

fn reference(c: &SimCommonArgs) -> Result<Reference> {
    Reference::new(c.field_nt, c.dip_deg).map_err(|e| usage(format!("--field-nt/--dip-deg: {e}")))
}

/// Every simulation parameter comes from an option: a spec the simulator
/// refuses (a combination of options, e.g. bursts that do not fit the rows, or
/// more rows than `MAX_ROWS`) is a usage error.
fn refused(e: SimError, rows_from: &str) -> anyhow::Error {
    usage(sim_spec::refused(e, rows_from, Words::Cli).0)
}

/// Decimals of the G columns: ~1e-7 g in either unit.
fn g_decimals(u: GUnit) -> usize {
    match u {
        GUnit::G => 7,
        GUnit::Mps2 => 6,
        GUnit::Mg => 4,
    }
}

/// The error for a simulated value the formatter refuses (not finite) on
/// data row `row` (0-based) of a file.
fn not_finite(file: &str, row: usize) -> anyhow::Error {
    anyhow::anyhow!(
        "internal error: the simulated {file} has a value that is not a finite number on line {}",
        row + 2
    )
}

/// The readings CSV.
fn readings_csv(sim: &Simulation, g_unit: GUnit, well: bool) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(sim.rows.len() * 96);
    out.extend_from_slice(if well {
        b"group,station,md,gx,gy,gz,bx,by,bz\n"
    } else {
        b"group,station,sample,gx,gy,gz,bx,by,bz\n"
    });
    let gd = g_decimals(g_unit);
    for (i, r) in sim.rows.iter().enumerate() {
        let bad = |_| not_finite("readings", i);
        out.extend_from_slice(sim.groups[r.group].as_bytes());
        out.push(b',');
        out.extend_from_slice(r.station.to_string().as_bytes());
        out.push(b',');
        match (well, r.md) {
            (true, Some(md)) => push_fixed(&mut out, md, 3).map_err(bad)?,
            (true, None) => {}
            (false, _) => out.extend_from_slice(r.sample.to_string().as_bytes()),
        }
        for v in r.reading.g.iter() {
            out.push(b',');
            push_fixed(&mut out, *v, gd).map_err(bad)?;
        }
        for v in r.reading.b.iter() {
            out.push(b',');
            push_fixed(&mut out, *v, 3).map_err(bad)?;
        }
        out.push(b'\n');
    }
    Ok(out)
}

/// The truth CSV, row by row with the readings.
fn truth_csv(sim: &Simulation, well: bool) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(sim.rows.len() * 110);
    out.extend_from_slice(if well {
        b"group,station,md"
    } else {
        b"group,station,sample"
    });
    out.extend_from_slice(
        b",inc_deg,azi_deg,gtf_deg,outlier,kind,azi_noise_only_deg,offset_x_nt,offset_y_nt,offset_z_nt\n",
    );
    for (i, (r, t)) in sim.rows.iter().zip(&sim.truth).enumerate() {
        let bad = |_| not_finite("truth", i);
        out.extend_from_slice(sim.groups[r.group].as_bytes());
        out.push(b',');
        out.extend_from_slice(r.station.to_string().as_bytes());
        out.push(b',');
        match (well, r.md) {
            (true, Some(md)) => push_fixed(&mut out, md, 3).map_err(bad)?,
            (true, None) => {}
            (false, _) => out.extend_from_slice(r.sample.to_string().as_bytes()),
        }
        out.push(b',');
        push_fixed(&mut out, t.attitude.inc_deg, 6).map_err(bad)?;
        out.push(b',');
        push_angle(&mut out, t.attitude.azi_deg, 6).map_err(bad)?;
        out.push(b',');
        push_angle(&mut out, t.attitude.gtf_deg, 6).map_err(bad)?;
        out.push(b',');
        out.extend_from_slice(if t.kind == magfix::simulate::OutlierKind::None {
            b"false"
        } else {
            b"true"
        });
        out.push(b',');
        out.extend_from_slice(t.kind.as_str().as_bytes());
        out.push(b',');
        if let Some(a) = t.azi_noise_only_deg {
            push_angle(&mut out, a, 6).map_err(bad)?;
        }
        for v in t.offset_nt {
            out.push(b',');
            push_fixed(&mut out, v, 3).map_err(bad)?;
        }
        out.push(b'\n');
    }
    Ok(out)
}

fn create(p: &Path) -> Result<Sink> {
    Sink::create(Some(p)).with_context(|| format!("cannot create {}", p.display()))
}

/// Writes the files of a simulation; each appears only when all were
/// written.
fn write(sim: &Simulation, c: &SimCommonArgs, well: bool) -> Result<()> {
    let mut files = vec![Endpoint::output("-o", c.output.as_deref())];
    if let Some(p) = &c.truth {
        files.push(Endpoint::output("--truth", Some(p)));
    }
    if let Some(p) = &c.params {
        files.push(Endpoint::output("--params", Some(p)));
    }
    check_distinct(&files)?;
    let mut pending = Vec::new();
    if let Some(p) = &c.truth {
        let mut s = create(p)?;
        s.write_all(&truth_csv(sim, well)?)
            .with_context(|| format!("cannot write {}", p.display()))?;
        pending.push((s, p.display().to_string()));
    }
    if let Some(p) = &c.params {
        let mut s = create(p)?;
        let j = magfix_cli::output::to_json_checked(&sim.params)
            .context("cannot encode the parameters")?;
        s.write_all(&j)
            .with_context(|| format!("cannot write {}", p.display()))?;
        pending.push((s, p.display().to_string()));
    }
    let mut s = Sink::create(c.output.as_deref()).context("cannot create the output")?;
    s.write_all(&readings_csv(sim, c.g_unit, well)?)
        .context("cannot write the readings")?;
    s.finish().context("cannot write the readings")?;
    for (s, name) in pending {
        s.finish().with_context(|| format!("cannot write {name}"))?;
    }
    Ok(())
}

/// The spec of `simulate rotation`'s options.
fn rotation_spec(a: &SimRotationArgs) -> Result<RotationSpec> {
    let c = &a.common;
    let d = RotationSpec::default();
    Ok(RotationSpec {
        reference: reference(c)?,
        g_unit: c.g_unit,
        inc_deg: a.inc_deg,
        azimuths_deg: a.azimuths_deg.clone(),
        toolface_step_deg: a.toolface_step_deg,
        toolface_start_deg: a.toolface_start_deg,
        samples_per_station: a.samples_per_station,
        errors: errors(&c.errors, &d.errors),
        earth_field: a.earth_field_nt.map(|nt| EarthField {
            nt,
            frame: match a.earth_field_frame {
                EarthFrameChoice::Bearing => EarthFrame::Bearing,
                EarthFrameChoice::Ned => EarthFrame::Ned,
            },
        }),
    })
}

fn rotation(a: &SimRotationArgs) -> Result<()> {
    let spec = rotation_spec(a)?;
    let sim = simulate_rotation(&spec, a.common.seed)
        .map_err(|e| refused(e, sim_spec::ROTATION_ROWS_FROM))?;
    write(&sim, &a.common, false)
}

/// The spec of `simulate well`'s options.
fn well_spec(a: &SimWellArgs) -> Result<WellSpec> {
    let c = &a.common;
    // Combinations of options, named as options (the simulator checks them
    // too, in its own words).
    sim_spec::check_well(
        a.stations,
        a.runs,
        a.disturbed_start,
        a.disturbed_stations,
        Words::Cli,
    )
    .map_err(|e| usage(e.0))?;
    let d = WellSpec::default();
    Ok(WellSpec {
        reference: reference(c)?,
        g_unit: c.g_unit,
        stations: a.stations,
        runs: a.runs,
        md_start_m: a.md_start_m,
        md_step_m: a.md_step_m,
        start_inc_deg: a.start_inc_deg,
        build_deg_per_30m: a.build_deg_per_30m,
        max_inc_deg: a.max_inc_deg,
        start_azi_deg: a.start_azi_deg,
        turn_deg_per_30m: a.turn_deg_per_30m,
        disturbance: (a.disturbed_stations > 0).then_some(Disturbance {
            start: a.disturbed_start,
            count: a.disturbed_stations,
            ned_nt: a.disturbed_ned_nt,
        }),
        errors: errors(&c.errors, &d.errors),
        ..d
    })
}

fn well(a: &SimWellArgs) -> Result<()> {
    let spec = well_spec(a)?;
    let sim =
        simulate_well(&spec, a.common.seed).map_err(|e| refused(e, sim_spec::WELL_ROWS_FROM))?;
    write(&sim, &a.common, true)
}

/// `magfix simulate`.
pub fn command(c: &SimulateCommand) -> Result<()> {
    match c {
        SimulateCommand::Rotation(a) => rotation(a),
        SimulateCommand::Well(a) => well(a),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::{Cli, Command};
    use clap::Parser;

    fn parse(args: &[&str]) -> SimulateCommand {
        match Cli::parse_from(args).command {
            Command::Simulate(c) => c,
            _ => unreachable!("a simulate command"),
        }
    }

    /// The command's defaults are the simulator's and `sim_spec`'s (which
    /// the Python binding uses): `simulate rotation` and `simulate well`
    /// without options give the specs' defaults.
    #[test]
    fn the_defaults_are_the_specs_and_sim_specs() {
        let SimulateCommand::Rotation(r) = parse(&["magfix", "simulate", "rotation"]) else {
            unreachable!()
        };
        assert_eq!(rotation_spec(&r).unwrap(), RotationSpec::default());
        assert_eq!(r.common.seed, sim_spec::DEFAULT_SEED);
        let SimulateCommand::Well(w) = parse(&["magfix", "simulate", "well"]) else {
            unreachable!()
        };
        assert_eq!(well_spec(&w).unwrap(), WellSpec::default());
        assert_eq!(w.disturbed_ned_nt, sim_spec::DEFAULT_DISTURBED_NED_NT);
        let SimulateCommand::Rotation(r) =
            parse(&["magfix", "simulate", "rotation", "--hard-iron-random"])
        else {
            unreachable!()
        };
        assert_eq!(
            rotation_spec(&r).unwrap().errors.hard_iron,
            magfix::simulate::HardIronSpec::Random {
                radial_max_nt: sim_spec::DEFAULT_HARD_IRON_RADIAL_MAX_NT,
                axial_min_nt: sim_spec::DEFAULT_HARD_IRON_AXIAL_RANGE_NT[0],
                axial_max_nt: sim_spec::DEFAULT_HARD_IRON_AXIAL_RANGE_NT[1],
            }
        );
    }
}
