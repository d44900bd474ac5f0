//! fitA benches: ellipse fit, axial (single-axis MSA) fit and joint fit on a
//! synthetic rotation test (72 toolface stations, 20 nT noise, hard and soft
//! iron) of 10k / 100k / 1M samples.
//!
//! Run briefly: `cargo bench -p magfix-fit --bench fit_a -- --warm-up-time 1 --measurement-time 3`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use magfix_core::{Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
use magfix_fit::axial::{AxialOptions, FieldReference, fit_axial};
use magfix_fit::ellipse::{EllipseChecks, RadialCorrection, RadialTarget, fit_ellipse_samples};
use magfix_fit::joint::{JointOptions, fit_joint};
use magfix_sim::{StationSpec, simulate_stations};
use std::hint::black_box;

const SIZES: [usize; 3] = [10_000, 100_000, 1_000_000];

/// `n` samples of a 72-station rotation test (magfix-sim), the stations
/// `n/72` consecutive samples each.
fn rotation(n: usize, reference: &Reference) -> Vec<Sample> {
    let spec = StationSpec {
        interference: Interference::new(
            Vector3::new(780.0, -640.0, 1500.0),
            Matrix3::new(1.03, 0.012, 0.0, 0.012, 1.02, 0.0, 0.0, 0.0, 1.0),
        ),
        noise_nt: 20.0,
        ..StationSpec::new(*reference)
    };
    let att: Vec<TrueAttitude> = (0..n)
        .map(|i| TrueAttitude {
            inc_deg: 60.0,
            azi_deg: 30.0,
            gtf_deg: 5.0 * (i * 72 / n) as f64,
        })
        .collect();
    simulate_stations(&att, &spec, 7)
        .expect("a valid simulation")
        .meas
}

fn benches(c: &mut Criterion) {
    let reference = Reference::new(50_000.0, 62.0).expect("valid reference");
    let checks = EllipseChecks::default();
    let mut g = c.benchmark_group("fit_a");
    g.sample_size(10);
    for &n in &SIZES {
        let samples = rotation(n, &reference);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("ellipse", n), &samples, |b, s| {
            b.iter(|| black_box(fit_ellipse_samples(black_box(s), None, &checks).expect("fit")))
        });
        let e = fit_ellipse_samples(&samples, None, &checks).expect("fit");
        let rc = RadialCorrection::from_ellipse(&e, RadialTarget::GeometricMean).expect("map");
        let r = FieldReference::External(reference);
        let opts = AxialOptions::default();
        g.bench_with_input(BenchmarkId::new("axial", n), &samples, |b, s| {
            b.iter(|| black_box(fit_axial(black_box(s), None, Some(&rc), &r, &opts).expect("fit")))
        });
        let no_curve = AxialOptions {
            curve_points: 0,
            ..opts
        };
        g.bench_with_input(BenchmarkId::new("axial_no_curve", n), &samples, |b, s| {
            b.iter(|| {
                black_box(fit_axial(black_box(s), None, Some(&rc), &r, &no_curve).expect("fit"))
            })
        });
        let jopts = JointOptions::default();
        g.bench_with_input(BenchmarkId::new("joint", n), &samples, |b, s| {
            b.iter(|| black_box(fit_joint(black_box(s), None, &reference, &jopts).expect("fit")))
        });
    }
    g.finish();
}

criterion_group!(fit_a, benches);
criterion_main!(fit_a);
