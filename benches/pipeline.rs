//! Per-stage and end-to-end timings of the correction pipeline (issue 5).
//!
//! Data: `simulate_rotation` groups of 72 toolface stations × 140 samples
//! (10 080 samples each, the file layout), 1, 10 and 100 groups for
//! ~10k, ~100k and ~1M samples; MSA on `simulate_well` runs of 10 080
//! stations. Per-group stages run group by group, single-threaded, as the
//! library pipeline does. Run: `cargo bench --bench pipeline`
//! (`-- <filter>` for one stage). See benches/README.md.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use magfix::core::{QcFlags, QcTolerances, Sample, SurveyRecord, attitude, field_components};
use magfix::simulate::{RotationSpec, WellSpec, simulate_rotation, simulate_well};
use magfix::{CorrectOptions, Method, correct_group};
use std::hint::black_box;
use std::time::Duration;

/// Samples per station, as in the 1M-row file.
const SPS: usize = 140;
/// Group counts: 1, 10, 100 groups of 72 × 140 samples.
const GROUPS: [usize; 3] = [1, 10, 100];

fn label(n_groups: usize) -> &'static str {
    match n_groups {
        1 => "10k",
        10 => "100k",
        _ => "1M",
    }
}

/// Records per group of a rotation simulation with `n_groups` azimuths.
fn rotation_groups(n_groups: usize) -> (RotationSpec, Vec<Vec<SurveyRecord>>) {
    let spec = RotationSpec {
        azimuths_deg: (0..n_groups).map(|i| (i as f64 * 3.6 + 1.0) % 360.0).collect(),
        samples_per_station: SPS,
        ..RotationSpec::default()
    };
    let sim = match simulate_rotation(&spec, 5) {
        Ok(s) => s,
        Err(e) => panic!("simulate: {e}"),
    };
    let mut groups = vec![Vec::new(); n_groups];
    for (i, r) in sim.rows.iter().enumerate() {
        groups[r.group].push(SurveyRecord {
            row: i,
            station: Some(r.station as u32),
            md: r.md,
            sample: r.reading,
        });
    }
    (spec, groups)
}

fn samples(groups: &[Vec<SurveyRecord>]) -> Vec<Sample> {
    groups.iter().flatten().map(|r| r.sample).collect()
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .without_plots()
}

fn stages(c: &mut Criterion) {
    for &ng in &GROUPS {
        let (spec, groups) = rotation_groups(ng);
        let all = samples(&groups);
        let n = all.len() as u64;
        let id = label(ng);
        let xy: Vec<Vec<[f64; 2]>> = groups
            .iter()
            .map(|g| g.iter().map(|r| [r.sample.b.x, r.sample.b.y]).collect())
            .collect();
        let gsamples: Vec<Vec<Sample>> =
            groups.iter().map(|g| g.iter().map(|r| r.sample).collect()).collect();

        let mut grp = c.benchmark_group("attitude");
        grp.throughput(Throughput::Elements(n));
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for s in &all {
                    if let Ok(a) = attitude(&s.g, &s.b) {
                        acc += a.inc_deg + a.gtf_deg + a.azi_deg.unwrap_or(0.0);
                    }
                }
                black_box(acc)
            })
        });
        grp.finish();

        let mut grp = c.benchmark_group("qc");
        grp.throughput(Throughput::Elements(n));
        let tol = QcTolerances::default();
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                let mut fails = 0usize;
                for s in &all {
                    if let Ok(f) = field_components(&s.g, &s.b) {
                        let q = QcFlags::check(&f, &spec.reference, spec.g_unit, &tol);
                        fails += usize::from(!q.is_pass());
                    }
                }
                black_box(fails)
            })
        });
        grp.finish();

        // DBSCAN at the pipeline's parameters: min_samples = half a station
        // (70), eps 40 nT (≈ 1.6 σ of the 25 nT noise; the auto rule lands
        // near there on these data).
        let mut grp = c.benchmark_group("dbscan");
        grp.throughput(Throughput::Elements(n));
        let db = match magfix::cluster::Dbscan::new(40.0, SPS / 2) {
            Ok(d) => d,
            Err(e) => panic!("{e}"),
        };
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for p in &xy {
                    black_box(db.fit(p).map(|c| c.n_clusters).ok());
                }
            })
        });
        grp.finish();

        let mut grp = c.benchmark_group("auto_eps");
        grp.throughput(Throughput::Elements(n));
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for p in &xy {
                    black_box(magfix::cluster::auto_eps(p, SPS / 2).map(|a| a.eps).ok());
                }
            })
        });
        grp.finish();

        let mut grp = c.benchmark_group("ellipse");
        grp.throughput(Throughput::Elements(n));
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for p in &xy {
                    black_box(magfix::fit::ellipse::fit_ellipse(p).map(|e| e.centre).ok());
                }
            })
        });
        grp.finish();

        let mut grp = c.benchmark_group("axial");
        grp.throughput(Throughput::Elements(n));
        let reference = magfix::fit::axial::FieldReference::External(spec.reference);
        let aopts = magfix::fit::axial::AxialOptions::default();
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for s in &gsamples {
                    black_box(
                        magfix::fit::axial::fit_axial(s, None, None, &reference, &aopts)
                            .map(|a| a.delta_bz_nt)
                            .ok(),
                    );
                }
            })
        });
        grp.finish();
    }
}

/// Brooks MSA on well runs of 10 080 single-sample stations each.
fn msa(c: &mut Criterion) {
    let mut grp = c.benchmark_group("msa");
    for &ng in &GROUPS {
        let spec = WellSpec {
            stations: ng * 72 * SPS,
            runs: ng,
            md_step_m: 0.1,
            build_deg_per_30m: 30.0,
            turn_deg_per_30m: 10.0,
            ..WellSpec::default()
        };
        let sim = match simulate_well(&spec, 9) {
            Ok(s) => s,
            Err(e) => panic!("simulate: {e}"),
        };
        let mut groups = vec![Vec::new(); ng];
        for (i, r) in sim.rows.iter().enumerate() {
            groups[r.group].push(SurveyRecord {
                row: i,
                station: Some(r.station as u32),
                md: r.md,
                sample: r.reading,
            });
        }
        let opts = magfix::fit::msa::MsaOptions::default();
        grp.throughput(Throughput::Elements(sim.rows.len() as u64));
        grp.bench_function(BenchmarkId::from_parameter(label(ng)), |b| {
            b.iter(|| {
                for g in &groups {
                    black_box(
                        magfix::fit::msa::msa_records(g, &spec.reference, &opts)
                            .map(|r| r.rounds)
                            .ok(),
                    );
                }
            })
        });
    }
    grp.finish();
}

/// `correct_group` over every group, single-threaded.
fn end_to_end(c: &mut Criterion) {
    for method in [Method::Auto, Method::Paper, Method::None] {
        let mut grp = c.benchmark_group(format!("correct_group/{method}"));
        for &ng in &GROUPS {
            let (spec, groups) = rotation_groups(ng);
            let n: usize = groups.iter().map(Vec::len).sum();
            let opts = CorrectOptions { method, reference: Some(spec.reference), ..CorrectOptions::default() };
            grp.throughput(Throughput::Elements(n as u64));
            grp.bench_function(BenchmarkId::from_parameter(label(ng)), |b| {
                b.iter(|| {
                    for (k, g) in groups.iter().enumerate() {
                        match correct_group("g", g, &opts) {
                            Ok(o) => {
                                black_box(o.rows.len());
                            }
                            Err(e) => panic!("group {k}: {e}"),
                        }
                    }
                })
            });
        }
        grp.finish();
    }
}

criterion_group! {
    name = benches;
    config = config();
    targets = end_to_end, stages, msa
}
criterion_main!(benches);
