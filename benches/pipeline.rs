//! Per-stage and end-to-end timings of the correction pipeline (issue 5).
//!
//! Data: `simulate_rotation` groups of 72 toolface stations × 140 samples
//! (10 080 samples each, the file layout), 1, 10 and 100 groups for
//! ~10k, ~100k and ~1M samples; MSA on `simulate_well` runs of 10 080
//! stations. Per-group stages run group by group, single-threaded, as the
//! library pipeline does. Run: `cargo bench --bench pipeline`
//! (`-- <filter>` for one stage). See benches/README.md.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group};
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
        azimuths_deg: (0..n_groups)
            .map(|i| (i as f64 * 3.6 + 1.0) % 360.0)
            .collect(),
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
        let gsamples: Vec<Vec<Sample>> = groups
            .iter()
            .map(|g| g.iter().map(|r| r.sample).collect())
            .collect();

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
        // (70) and eps from the auto rule (computed outside the timing).
        let mut grp = c.benchmark_group("dbscan");
        grp.throughput(Throughput::Elements(n));
        let dbs: Vec<_> = groups
            .iter()
            .map(|g| {
                let eps = magfix::screen("g", g, magfix::EpsChoice::Auto, None)
                    .map_or(160.0, |s| s.summary.eps_nt);
                match magfix_cluster::Dbscan::new(eps, SPS / 2) {
                    Ok(d) => d,
                    Err(e) => panic!("{e}"),
                }
            })
            .collect();
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for (p, db) in xy.iter().zip(&dbs) {
                    black_box(db.fit(p).map(|c| c.n_clusters).ok());
                }
            })
        });
        grp.finish();

        // Screening as the pipeline runs it: auto eps (k-distance curve on
        // a strided subset of ≤ 2048 query points, see src/screen.rs) + DBSCAN.
        let mut grp = c.benchmark_group("screen");
        grp.throughput(Throughput::Elements(n));
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for g in &groups {
                    black_box(
                        magfix::screen("g", g, magfix::EpsChoice::Auto, None)
                            .map(|s| s.summary.n_clusters)
                            .ok(),
                    );
                }
            })
        });
        grp.finish();

        // The library's full k-distance curve (every point's 70-NN distance):
        // what the screening did before it subsampled the queries.
        let mut grp = c.benchmark_group("auto_eps_full");
        grp.throughput(Throughput::Elements(n));
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for p in &xy {
                    black_box(magfix_cluster::auto_eps(p, SPS / 2).map(|a| a.eps).ok());
                }
            })
        });
        grp.finish();

        let mut grp = c.benchmark_group("ellipse");
        grp.throughput(Throughput::Elements(n));
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for p in &xy {
                    black_box(magfix_fit::ellipse::fit_ellipse(p).map(|e| e.centre).ok());
                }
            })
        });
        grp.finish();

        // The default method's fit: robust joint fit of hard iron and the
        // x–y soft-iron block against the reference (two fits per group).
        let mut grp = c.benchmark_group("joint");
        grp.throughput(Throughput::Elements(n));
        let jopts = magfix_fit::joint::JointOptions::default();
        let ropts = magfix_fit::robust::RobustOptions::default();
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for s in &gsamples {
                    black_box(
                        magfix_fit::robust::robust_joint(s, None, &spec.reference, &jopts, &ropts)
                            .map(|r| r.fit.hard_iron)
                            .ok(),
                    );
                }
            })
        });
        grp.finish();

        let mut grp = c.benchmark_group("axial");
        grp.throughput(Throughput::Elements(n));
        let reference = magfix_fit::axial::FieldReference::External(spec.reference);
        let aopts = magfix_fit::axial::AxialOptions::default();
        grp.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                for s in &gsamples {
                    black_box(
                        magfix_fit::axial::fit_axial(s, None, None, &reference, &aopts)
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
        let opts = magfix_fit::msa::MsaOptions::default();
        grp.throughput(Throughput::Elements(sim.rows.len() as u64));
        grp.bench_function(BenchmarkId::from_parameter(label(ng)), |b| {
            b.iter(|| {
                for g in &groups {
                    black_box(
                        magfix_fit::msa::msa_records(g, &spec.reference, &opts)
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
            let opts = CorrectOptions {
                method,
                reference: Some(spec.reference),
                ..CorrectOptions::default()
            };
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
/// `PIPELINE_PROBE=<method>:<groups>:<reps>` runs `correct_group` over that
/// many groups `reps` times and exits, outside criterion: a fixed workload for
/// `perf stat -e instructions:u` (load-independent) or `perf record`.
fn probe(spec: &str) {
    let parts: Vec<&str> = spec.split(':').collect();
    let method: Method = parts
        .first()
        .and_then(|m| m.parse().ok())
        .unwrap_or(Method::Auto);
    let ng = parts.get(1).and_then(|v| v.parse().ok()).unwrap_or(1);
    let reps = parts.get(2).and_then(|v| v.parse().ok()).unwrap_or(10);
    let (spec, groups) = rotation_groups(ng);
    if parts.first() == Some(&"joint") {
        probe_joint(&spec, &groups, reps);
        return;
    }
    if parts.first() == Some(&"screen") {
        probe_screen(&groups, reps);
        return;
    }
    let opts = CorrectOptions {
        method,
        reference: Some(spec.reference),
        ..CorrectOptions::default()
    };
    let t = std::time::Instant::now();
    let c0 = thread_cpu_ns();
    for _ in 0..reps {
        for g in &groups {
            match correct_group("g", g, &opts) {
                Ok(o) => {
                    black_box(o.rows.len());
                }
                Err(e) => panic!("{e}"),
            }
        }
    }
    let cpu = thread_cpu_ns()
        .zip(c0)
        .map(|(a, b)| (a - b) as f64 / 1e6 / reps as f64);
    eprintln!(
        "{method} {ng} groups × {reps}: wall {:?} per pass, thread CPU {} ms per pass",
        t.elapsed() / reps as u32,
        cpu.map_or("?".to_string(), |c| format!("{c:.2}"))
    );
}

/// `fit_joint` on each group (LM iterations reported) against a prototype
/// of its per-iteration pass (`joint::Problem::normal_equations`: residuals
/// Bv − Bv_ref, Bh − Bh_ref and their 6 gradients per sample, accumulated
/// into JᵀJ, Jᵀr) with the parameter count fixed at compile time and the unit
/// G precomputed: an estimate of what a specialised pass would cost.
fn probe_joint(spec: &RotationSpec, groups: &[Vec<SurveyRecord>], reps: usize) {
    use magfix_fit::joint::{JointOptions, fit_joint};
    let r = &spec.reference;
    let gs: Vec<Vec<Sample>> = groups
        .iter()
        .map(|g| g.iter().map(|r| r.sample).collect())
        .collect();
    let mut iters = 0;
    let c0 = thread_cpu_ns();
    for _ in 0..reps {
        for s in &gs {
            if let Ok(f) = fit_joint(s, None, r, &JointOptions::default()) {
                iters += f.iterations;
            }
        }
    }
    let c1 = thread_cpu_ns();
    warm_start(r, &gs);
    let gu: Vec<Vec<[f64; 3]>> = gs
        .iter()
        .map(|g| g.iter().map(|s| (s.g / s.g.norm()).into()).collect())
        .collect();
    let passes = 20;
    let (bv_ref, bh_ref, scale) = (r.bv_nt(), r.bh_nt(), r.total_nt());
    let p = [120.0, -80.0, 650.0, 500.0, 200.0, -500.0];
    let mut sink = 0.0;
    for _ in 0..passes {
        for (s, u) in gs.iter().zip(&gu) {
            sink += proto_normal_equations(s, u, &p, bv_ref, bh_ref, scale);
        }
    }
    let c2 = thread_cpu_ns();
    black_box(sink);
    if let (Some(a), Some(b), Some(c)) = (c0, c1, c2) {
        let ng = (gs.len() * reps) as f64;
        eprintln!(
            "fit_joint {:.2} ms per group ({:.1} LM iterations); prototype pass {:.3} ms per group",
            (b - a) as f64 / 1e6 / ng,
            iters as f64 / ng,
            (c - b) as f64 / 1e6 / (gs.len() * passes) as f64
        );
    }
}

/// The robust loop's refit (on its final inliers) from the ellipse, as
/// `robust_joint` does, against a warm start from the first fit's solution
/// (`fit_joint_from`): LM iterations, time and the largest parameter change.
fn warm_start(r: &magfix::core::Reference, gs: &[Vec<Sample>]) {
    use magfix_fit::joint::{JointInit, JointOptions, fit_joint, fit_joint_from};
    use magfix_fit::robust::{RobustOptions, robust_joint};
    let o = JointOptions::default();
    let (mut cold_ms, mut warm_ms, mut cold_it, mut warm_it, mut dmax) = (0.0, 0.0, 0, 0, 0.0f64);
    for s in gs {
        let Ok(rep) = robust_joint(s, None, r, &o, &RobustOptions::default()) else {
            continue;
        };
        let Ok(first) = fit_joint(s, None, r, &o) else {
            continue;
        };
        let t0 = thread_cpu_ns();
        let Ok(cold) = fit_joint(s, Some(&rep.inliers), r, &o) else {
            continue;
        };
        let t1 = thread_cpu_ns();
        let init = JointInit {
            correction_xy: first.correction_xy,
            hard_iron: first.hard_iron,
        };
        let Ok(warm) = fit_joint_from(s, Some(&rep.inliers), r, &init, &o) else {
            continue;
        };
        let t2 = thread_cpu_ns();
        if let (Some(a), Some(b), Some(c)) = (t0, t1, t2) {
            cold_ms += (b - a) as f64 / 1e6;
            warm_ms += (c - b) as f64 / 1e6;
        }
        cold_it += cold.iterations;
        warm_it += warm.iterations;
        dmax = dmax.max((cold.hard_iron - warm.hard_iron).abs().max());
    }
    let n = gs.len() as f64;
    eprintln!(
        "refit per group: cold (ellipse start) {:.2} ms, {:.1} LM it.; warm start {:.2} ms, {:.1} LM it. (no ellipse refit); max |Δ hard iron| {dmax:.2e} nT",
        cold_ms / n,
        cold_it as f64 / n,
        warm_ms / n,
        warm_it as f64 / n
    );
}

#[inline(never)]
fn proto_normal_equations(
    samples: &[Sample],
    gu: &[[f64; 3]],
    p: &[f64; 6],
    bv_ref: f64,
    bh_ref: f64,
    scale: f64,
) -> f64 {
    let k = 1.0 / scale;
    let (cxx, cxy, cyy) = (1.0 + p[3] * k, p[4] * k, 1.0 + p[5] * k);
    let mut a = [[0.0f64; 6]; 6];
    let mut gr = [0.0f64; 6];
    let mut ss = 0.0;
    for (s, g) in samples.iter().zip(gu) {
        let m = &s.b;
        let b = [
            cxx * m.x + cxy * m.y - p[0],
            cxy * m.x + cyy * m.y - p[1],
            m.z - p[2],
        ];
        let bv = g[0] * b[0] + g[1] * b[1] + g[2] * b[2];
        let h = [b[0] - g[0] * bv, b[1] - g[1] * bv, b[2] - g[2] * bv];
        let bh = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let hu = if bh > 0.0 {
            [h[0] / bh, h[1] / bh, h[2] / bh]
        } else {
            [0.0; 3]
        };
        let col = |u: &[f64; 3]| {
            [
                -u[0],
                -u[1],
                -u[2],
                u[0] * m.x * k,
                (u[0] * m.y + u[1] * m.x) * k,
                u[1] * m.y * k,
            ]
        };
        for (rt, jt) in [(bv - bv_ref, col(g)), (bh - bh_ref, col(&hu))] {
            ss += rt * rt;
            for i in 0..6 {
                gr[i] += jt[i] * rt;
                for j in i..6 {
                    a[i][j] += jt[i] * jt[j];
                }
            }
        }
    }
    ss + a.iter().flatten().sum::<f64>() + gr.iter().sum::<f64>()
}

/// Screening as `magfix::screen` does it now versus the full k-distance
/// curve (`auto_eps` on every point, what `screen` did before) + DBSCAN.
fn probe_screen(groups: &[Vec<SurveyRecord>], reps: usize) {
    let k = SPS / 2;
    let xy: Vec<Vec<[f64; 2]>> = groups
        .iter()
        .map(|g| g.iter().map(|r| [r.sample.b.x, r.sample.b.y]).collect())
        .collect();
    let c0 = thread_cpu_ns();
    for _ in 0..reps {
        for g in groups {
            black_box(
                magfix::screen("g", g, magfix::EpsChoice::Auto, None)
                    .map(|s| s.summary.eps_nt)
                    .ok(),
            );
        }
    }
    let c1 = thread_cpu_ns();
    for _ in 0..reps {
        for p in &xy {
            let a = magfix_cluster::auto_eps(p, k)
                .map(|a| a.eps)
                .unwrap_or(40.0);
            let db = magfix_cluster::Dbscan::new(a, k).ok();
            black_box(db.and_then(|d| d.fit(p).ok()).map(|c| c.n_clusters));
        }
    }
    let c2 = thread_cpu_ns();
    if let (Some(a), Some(b), Some(c)) = (c0, c1, c2) {
        let per = |x: u64| x as f64 / 1e6 / reps as f64;
        eprintln!(
            "screen now {:.2} ms, full-curve auto_eps + DBSCAN {:.2} ms (thread CPU per pass of {} groups)",
            per(b - a),
            per(c - b),
            groups.len()
        );
    }
    for (g, p) in groups.iter().zip(&xy).take(3) {
        let now = magfix::screen("g", g, magfix::EpsChoice::Auto, None).map(|s| s.summary.eps_nt);
        let full = magfix_cluster::auto_eps(p, k).map(|a| a.eps);
        eprintln!("eps sampled {now:?} full {full:?}");
    }
}

/// CPU time of this thread, ns (Linux `/proc/thread-self/schedstat`): on a
/// shared, loaded machine it is steadier than wall time.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() {
    if let Ok(spec) = std::env::var("PIPELINE_PROBE") {
        probe(&spec);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
