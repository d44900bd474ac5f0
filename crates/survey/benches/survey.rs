//! Survey benches: minimum curvature and the MWD+SRGM error model on a
//! synthetic 20,000-station well (and 2,000 / 200,000 for linearity). The
//! same well is built by `benches/welleng_survey.py` for welleng.
//!
//! Run briefly: `cargo bench -p magfix-survey --bench survey -- --warm-up-time 1 --measurement-time 3`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use magfix_survey::{Environment, ErrorModel, LengthUnit, TieOn, minimum_curvature, propagate};
use std::hint::black_box;

#[path = "well.rs"]
mod well;
use well::well;

fn benches(c: &mut Criterion) {
    let env = Environment::new(50_000.0, 72.0, -4.0);
    let model = ErrorModel::builtin("MWD+SRGM").expect("built-in code");
    let mut g = c.benchmark_group("survey");
    for n in [2_000usize, 20_000, 200_000] {
        let stations = well(n);
        let t = minimum_curvature(&stations, &TieOn::default(), LengthUnit::Metre)
            .expect("valid survey");
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(
            BenchmarkId::new("minimum_curvature", n),
            &stations,
            |b, s| b.iter(|| minimum_curvature(black_box(s), &TieOn::default(), LengthUnit::Metre)),
        );
        g.bench_with_input(BenchmarkId::new("propagate_mwd_srgm", n), &t, |b, t| {
            b.iter(|| propagate(black_box(t), &model, &env))
        });
        g.bench_with_input(
            BenchmarkId::new("mincurv_and_propagate", n),
            &stations,
            |b, s| {
                b.iter(|| {
                    let t = minimum_curvature(black_box(s), &TieOn::default(), LengthUnit::Metre)
                        .expect("valid");
                    propagate(&t, &model, &env)
                })
            },
        );
    }
    g.finish();
}

criterion_group!(survey, benches);
criterion_main!(survey);
