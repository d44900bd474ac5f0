//! The synthetic well of the survey bench, shared with `examples/bench_well.rs`.

use magfix_survey::Station;

/// Stations every 1 m: vertical to 500 m, build 3°/30 m to 60°, hold, a
/// slow turn from 75° to 120° between 4 and 14 km, a build to 90° after
/// 8 km. The Python script writes the same formula.
pub fn well(n: usize) -> Vec<Station> {
    (0..n)
        .map(|k| {
            let md = k as f64;
            let mut inc = ((md - 500.0) * 0.1).clamp(0.0, 60.0);
            if md > 8000.0 {
                inc = (60.0 + (md - 8000.0) * 0.01).min(90.0);
            }
            let azi = 75.0 + 45.0 * ((md - 4000.0) / 10_000.0).clamp(0.0, 1.0);
            Station::new(md, inc, azi)
        })
        .collect()
}
