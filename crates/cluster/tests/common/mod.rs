//! Shared test/bench helpers: seeded synthetic magnetometer data and a literal
//! port of scikit-learn's DBSCAN (brute-force neighbourhoods + `dbscan_inner`).
//!
//! `bench_shape`, `well_arc` and `rotation_test` are the x–y readings of
//! tools simulated by magfix-sim, outliers put in at known samples.
#![allow(dead_code, clippy::needless_range_loop)]

use magfix_core::{Reference, Sample, TrueAttitude};
use magfix_sim::{StationSpec, simulate_stations};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Total field of the simulations, nT.
const FIELD_NT: f64 = 50_000.0;

/// A reference field whose horizontal component is `radius` nT: a vertical
/// tool reads it as a circle of that radius in the x–y plane.
fn reference_with_horizontal(radius: f64) -> Reference {
    let dip = (radius / FIELD_NT).clamp(-1.0, 1.0).acos().to_degrees();
    Reference::new(FIELD_NT, dip).expect("a horizontal field below the total")
}

/// The x–y readings of `attitudes` in `reference` (magfix-sim), `per`
/// samples each, Gaussian noise `sigma` nT per axis, no interference.
fn xy_readings(
    attitudes: &[TrueAttitude],
    reference: Reference,
    per: usize,
    sigma: f64,
    seed: u64,
) -> Vec<[f64; 2]> {
    let spec = StationSpec {
        noise_nt: sigma,
        samples_per_station: per,
        ..StationSpec::new(reference)
    };
    let sim = simulate_stations(attitudes, &spec, seed).expect("a valid simulation");
    sim.meas.iter().map(|s: &Sample| [s.b.x, s.b.y]).collect()
}

/// Literal port of sklearn's `DBSCAN.fit`: neighbourhoods by brute force with
/// the inclusive squared test (`radius_neighbors`, the point itself included),
/// `is_core = len >= min_samples`, then `dbscan_inner` verbatim: a stack,
/// neighbours pushed in neighbour-list order.
pub fn sklearn_dbscan<const D: usize>(
    x: &[[f64; D]],
    eps: f64,
    min_samples: usize,
) -> (Vec<i32>, Vec<bool>) {
    let n = x.len();
    let eps2 = eps * eps;
    let neighborhoods: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| {
                    let mut s = 0.0;
                    for d in 0..D {
                        let t = x[i][d] - x[j][d];
                        s += t * t;
                    }
                    s <= eps2
                })
                .collect()
        })
        .collect();
    let is_core: Vec<bool> = neighborhoods
        .iter()
        .map(|nb| nb.len() >= min_samples)
        .collect();
    let mut labels = vec![-1i32; n];
    let mut label_num = 0;
    let mut stack: Vec<usize> = Vec::new();
    for start in 0..n {
        if labels[start] != -1 || !is_core[start] {
            continue;
        }
        let mut i = start;
        loop {
            if labels[i] == -1 {
                labels[i] = label_num;
                if is_core[i] {
                    for &v in &neighborhoods[i] {
                        if labels[v] == -1 {
                            stack.push(v);
                        }
                    }
                }
            }
            match stack.pop() {
                Some(v) => i = v,
                None => break,
            }
        }
        label_num += 1;
    }
    (labels, is_core)
}

/// Synthetic rotation test: a vertical tool (magfix-sim) read at `stations`
/// toolface stations on a circle of `radius` nT (5° apart for 72),
/// `per_station` consecutive samples each with Gaussian noise `sigma` nT per
/// axis, isolated spikes on a fraction of samples
/// and bursts of 5-15 consecutive spiked samples. A spike adds a vector of
/// uniform magnitude 200-3000 nT in a uniform direction.
pub struct Synthetic {
    pub points: Vec<[f64; 2]>,
    /// True for spiked samples.
    pub bad: Vec<bool>,
}

pub fn spike(rng: &mut ChaCha8Rng) -> [f64; 2] {
    let m = rng.random_range(200.0..3000.0);
    let a = rng.random_range(0.0..std::f64::consts::TAU);
    [m * a.cos(), m * a.sin()]
}

pub fn rotation_test(
    seed: u64,
    stations: usize,
    per_station: usize,
    radius: f64,
    sigma: f64,
    spike_frac: f64,
    burst_frac: f64,
) -> Synthetic {
    let attitudes: Vec<TrueAttitude> = (0..stations)
        .map(|s| TrueAttitude {
            inc_deg: 0.0,
            azi_deg: 0.0,
            gtf_deg: 360.0 * s as f64 / stations as f64,
        })
        .collect();
    let mut points = xy_readings(
        &attitudes,
        reference_with_horizontal(radius),
        per_station,
        sigma,
        seed,
    );
    let n = stations * per_station;
    assert_eq!(points.len(), n);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bad = vec![false; n];
    // Bursts: runs of 5..=15 consecutive samples inside one station.
    let mut burst_target = (burst_frac * n as f64).round() as usize;
    while burst_target > 0 {
        let len = rng
            .random_range(5..=15usize)
            .min(per_station)
            .min(burst_target);
        let s = rng.random_range(0..stations);
        let off = rng.random_range(0..=per_station - len);
        for i in s * per_station + off..s * per_station + off + len {
            bad[i] = true;
        }
        burst_target = burst_target.saturating_sub(len);
    }
    // Isolated spikes.
    let n_spikes = (spike_frac * n as f64).round() as usize;
    let mut placed = 0;
    while placed < n_spikes {
        let i = rng.random_range(0..n);
        if !bad[i] {
            bad[i] = true;
            placed += 1;
        }
    }
    for i in 0..n {
        if bad[i] {
            let d = spike(&mut rng);
            points[i][0] += d[0];
            points[i][1] += d[1];
        }
    }
    Synthetic { points, bad }
}

/// The benchmark shape: `n` points, 98% in 72 Gaussian clusters (sigma 20 nT)
/// on a circle of radius 20 000 nT (a vertical tool's rotation test from
/// magfix-sim, the clusters `(n − n/50)/72` consecutive samples), 2% uniform
/// over [-22 000, 22 000]².
pub fn bench_shape(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let n_out = n / 50;
    let attitudes: Vec<TrueAttitude> = (0..n - n_out)
        .map(|i| TrueAttitude {
            inc_deg: 0.0,
            azi_deg: 0.0,
            gtf_deg: 5.0 * ((i * 72) / (n - n_out)) as f64,
        })
        .collect();
    let mut pts = xy_readings(
        &attitudes,
        reference_with_horizontal(20_000.0),
        1,
        20.0,
        seed,
    );
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..n_out {
        pts.push([
            rng.random_range(-22000.0..22000.0),
            rng.random_range(-22000.0..22000.0),
        ]);
    }
    pts
}

/// Well-survey-like data: one sample per station (magfix-sim), toolface
/// random over a 120° arc, cross-axial field 15 000-25 000 nT varying along
/// the well (the tool heads east, its inclination set for that field),
/// noise 20 nT, plus `spike_frac` spikes. Returns points and spike flags.
pub fn well_arc(seed: u64, n: usize, spike_frac: f64) -> Synthetic {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Heading east, the axial field is Bv cos I: the cross-axial field
    // √(F² − Bv² cos² I) is r for cos I = √(F² − r²) / Bv.
    let reference = Reference::new(FIELD_NT, 75.0).expect("a valid field");
    let attitudes: Vec<TrueAttitude> = (0..n)
        .map(|i| {
            let r = 15000.0 + 10000.0 * i as f64 / n as f64;
            let cos_i = (FIELD_NT * FIELD_NT - r * r).sqrt() / reference.bv_nt();
            TrueAttitude {
                inc_deg: cos_i.acos().to_degrees(),
                azi_deg: 90.0,
                gtf_deg: rng.random_range(0.0..120.0),
            }
        })
        .collect();
    let mut points = xy_readings(&attitudes, reference, 1, 20.0, seed);
    let mut bad = vec![false; n];
    for i in 0..n {
        if rng.random_bool(spike_frac) {
            let d = spike(&mut rng);
            points[i][0] += d[0];
            points[i][1] += d[1];
            bad[i] = true;
        }
    }
    Synthetic { points, bad }
}
