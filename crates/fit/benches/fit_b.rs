//! fitB benches: Brooks MSA (300 stations; 10k/100k/1M repeated samples)
//! and per-station short-collar.
//!
//! Run briefly: `cargo bench -p magfix-fit --bench fit_b -- --warm-up-time 1 --measurement-time 3`

#[path = "../tests/fitB_sim.rs"]
mod sim;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use magfix_core::{Interference, Matrix3, Reference, SurveyRecord, Vector3};
use magfix_fit::msa::{MsaOptions, MsaTerms, Station, msa, msa_records};
use magfix_fit::short_collar::{ShortCollarOptions, short_collar};
use std::hint::black_box;

fn acceptance_well() -> (Reference, sim::Well) {
    let reference = Reference::new(50_000.0, 72.0).expect("valid");
    let interf = Interference::new(Vector3::new(95.0, -110.0, 850.0), Matrix3::identity());
    let mut rng = sim::rng(2024);
    let path = sim::build_and_turn(300, 5.0, 88.0, 30.0, 120.0, &mut rng);
    let dist = [
        (40, Vector3::new(800.0, 0.0, 1200.0)),
        (41, Vector3::new(-1500.0, 200.0, 600.0)),
        (150, Vector3::new(300.0, 300.0, -2000.0)),
        (260, Vector3::new(1000.0, -500.0, 500.0)),
    ];
    (
        reference,
        sim::simulate(path, &reference, &interf, 30.0, &dist, &mut rng),
    )
}

fn bench_msa_300(c: &mut Criterion) {
    let (reference, well) = acceptance_well();
    let st: Vec<Station> = well.meas.iter().map(|s| Station::new(s.g, s.b)).collect();
    let mut g = c.benchmark_group("msa_300_stations");
    for (name, terms) in [
        ("biases", MsaTerms::Biases),
        ("biases_and_scales", MsaTerms::BiasesAndScales),
    ] {
        let opts = MsaOptions {
            terms,
            ..MsaOptions::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| msa(black_box(&st), &reference, &opts).expect("solves"))
        });
    }
    g.finish();
}

fn bench_msa_samples(c: &mut Criterion) {
    let reference = Reference::new(50_000.0, 72.0).expect("valid");
    let interf = Interference::new(Vector3::new(95.0, -110.0, 850.0), Matrix3::identity());
    let n_st = 500;
    let mut rng = sim::rng(99);
    let path = sim::build_and_turn(n_st, 5.0, 88.0, 30.0, 120.0, &mut rng);
    let mut g = c.benchmark_group("msa_records");
    g.sample_size(10);
    for per in [20usize, 200, 2000] {
        let mut records = Vec::with_capacity(n_st * per);
        for r in 0..per {
            let w = sim::simulate(path.clone(), &reference, &interf, 30.0, &[], &mut rng);
            for (i, s) in w.meas.iter().enumerate() {
                records.push(SurveyRecord {
                    row: r * n_st + i,
                    station: Some(i as u32),
                    md: None,
                    sample: *s,
                });
            }
        }
        g.throughput(Throughput::Elements(records.len() as u64));
        let opts = MsaOptions::default();
        g.bench_with_input(
            BenchmarkId::from_parameter(records.len()),
            &records,
            |b, rec| b.iter(|| msa_records(black_box(rec), &reference, &opts).expect("solves")),
        );
    }
    g.finish();
}

fn bench_short_collar(c: &mut Criterion) {
    let (reference, well) = acceptance_well();
    let opts = ShortCollarOptions::default();
    let mut g = c.benchmark_group("short_collar");
    g.throughput(Throughput::Elements(well.meas.len() as u64));
    g.bench_function("300_stations", |b| {
        b.iter(|| {
            well.meas
                .iter()
                .map(|s| {
                    short_collar(black_box(s), &reference, &opts)
                        .expect("ok")
                        .bz_corrected
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_msa_300,
    bench_msa_samples,
    bench_short_collar
);
criterion_main!(benches);
