//! Prints the last station's MWD+SRGM covariance of the bench well (the
//! figure `benches/welleng_survey.py` prints for welleng) and the time of
//! one minimum curvature + propagation.
//!
//! `cargo run --release -p magfix-survey --example bench_well [n_stations]`

#[path = "../benches/well.rs"]
mod well;

use magfix_survey::{Environment, ErrorModel, LengthUnit, TieOn, minimum_curvature, propagate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse())
        .transpose()?
        .unwrap_or(20_000);
    let stations = well::well(n);
    let env = Environment::new(50_000.0, 72.0, -4.0);
    let model = ErrorModel::builtin("MWD+SRGM")?;
    let t0 = std::time::Instant::now();
    let t = minimum_curvature(&stations, &TieOn::default(), LengthUnit::Metre)?;
    let u = propagate(&t, &model, &env)?;
    let dt = t0.elapsed();
    let c = u.stations.last().map(|s| s.cov).unwrap_or_default();
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "magfix-survey: {n} stations, one run: {:.3} ms",
        dt.as_secs_f64() * 1e3
    )?;
    writeln!(
        out,
        "last station cov nn ee vv ne nv ev (m^2): {:.6} {:.6} {:.6} {:.6} {:.6} {:.6}",
        c.nn, c.ee, c.vv, c.ne, c.nv, c.ev
    )?;
    Ok(())
}
