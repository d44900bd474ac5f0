//! Coverage of the short-collar azimuth σ (issue 14 §4): over independent
//! simulated stations — each seed one station of the repository's
//! simulator, at its own inclination, azimuth, toolface and hemisphere,
//! with cross-axial biases and a reference error drawn from the priors the
//! σ states, and the simulator's sensor noise — the corrected azimuth's
//! error against the truth is within 2σ for ≈ 95.45 % and within 3σ for
//! ≥ 99 % of the stations.
//!
//! Tolerances are the binomial spread of the number of stations `m` with a
//! σ (one per seed, so independent): the fraction within kσ of a correct σ
//! has standard deviation `√(p(1 − p)/m)`; the test allows 3.5 of them
//! about `p` (a false failure about once in 2 000 runs per bound). 1 500
//! seeds give m ≈ 1 135 (the rest are forbidden near east–west, or
//! vertical): ±2.2 % at 2σ (p = 95.45 %; a σ 15 % too large gives 97.9 %,
//! 15 % too small 91.8 %, both fail) and ±4.8 % at 1σ; the 3σ floor of
//! 99 % lies 4.7 standard deviations below p = 99.73 %. Measured: 69.5 /
//! 95.9 / 99.7 % within 1/2/3σ (20 000 seeds, ignored test: 68.1 / 95.4 /
//! 99.8 %); without the bias prior 46.8 % within 1σ, with an
//! independent 150 nT per reference component instead of the total/dip
//! prior 73.5 %: both fail.

use magfix_core::{Reference, azimuth_deg};
use magfix_fit::owsg::{MBXY_NT, ReferenceKind};
use magfix_fit::short_collar::{ShortCollarOptions, short_collar};
use magfix_sim::{ErrorSpec, FieldOffset, HardIronSpec, WellSpec, simulate_well};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const NOISE_NT: f64 = 25.0;
const NOISE_G: f64 = 0.0005;

/// (error ÷ σ) of every station whose correction is applied, one per seed.
fn normalised_errors(n: u64) -> Vec<f64> {
    let prior = ReferenceKind::StandardModel.prior();
    let opts = ShortCollarOptions {
        sigma_sensor_nt: NOISE_NT,
        sigma_gravity: NOISE_G,
        reference_prior: Some(prior),
        ..ShortCollarOptions::default()
    };
    let std = Normal::new(0.0, 1.0).unwrap();
    let mut out = Vec::new();
    for seed in 0..n {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5c_0000 + seed);
        let inc: f64 = rng.random_range(3.0..90.0);
        let azi: f64 = rng.random_range(0.0..360.0);
        let dip_abs: f64 = rng.random_range(20.0..80.0);
        let dip = if rng.random_bool(0.5) {
            dip_abs
        } else {
            -dip_abs
        };
        let total: f64 = rng.random_range(30_000.0..60_000.0);
        let given = Reference::new(total, dip).unwrap();
        let bias = [
            MBXY_NT * std.sample(&mut rng),
            MBXY_NT * std.sample(&mut rng),
            rng.random_range(-2000.0..2000.0),
        ];
        let offset = FieldOffset {
            total_nt: prior.sigma_total_nt * std.sample(&mut rng),
            dip_deg: prior.sigma_dip_deg * std.sample(&mut rng),
        };
        let spec = WellSpec {
            reference: given,
            stations: 1,
            start_inc_deg: inc,
            build_deg_per_30m: 0.0,
            max_inc_deg: inc,
            start_azi_deg: azi,
            turn_deg_per_30m: 0.0,
            true_field_offset: offset,
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Fixed(bias),
                noise_nt: NOISE_NT,
                noise_g: NOISE_G,
                ..ErrorSpec::none()
            },
            ..WellSpec::default()
        };
        let sim = simulate_well(&spec, seed).unwrap();
        let (row, truth) = (&sim.rows[0], &sim.truth[0]);
        let sc = short_collar(&row.reading, &given, &opts).unwrap();
        if let (Some(a), Some(s)) = (sc.azi_deg, sc.azi_sigma_deg) {
            let e = (a - truth.attitude.azi_deg + 540.0).rem_euclid(360.0) - 180.0;
            out.push(e / s);
        } else {
            // Forbidden (near east–west) or vertical: no σ is stated, and the
            // azimuth is the raw one.
            assert!(sc.azi_sigma_deg.is_none());
            assert_eq!(sc.azi_deg, azimuth_deg(&row.reading.g, &row.reading.b));
        }
    }
    out
}

fn check(n: u64) {
    let z = normalised_errors(n);
    let m = z.len() as f64;
    // Most seeds fall outside the forbidden bands (about 22 % of azimuths
    // at high inclination are forbidden).
    assert!(m > 0.6 * n as f64, "{m} of {n} stations corrected");
    for (k, p, lower_only) in [
        (1.0, 0.682_689, false),
        (2.0, 0.954_500, false),
        (3.0, 0.997_300, true),
    ] {
        let frac = z.iter().filter(|v| v.abs() <= k).count() as f64 / m;
        eprintln!("within {k}σ: {:.2} % of {m}", 100.0 * frac);
        let tol = 3.5 * (p * (1.0 - p) / m).sqrt();
        if lower_only {
            assert!(frac >= 0.99, "within 3σ: {:.2} % of {m}", 100.0 * frac);
        } else {
            assert!(
                (frac - p).abs() <= tol,
                "within {k}σ: {:.2} % of {m}, expected {:.2} ± {:.2} %",
                100.0 * frac,
                100.0 * p,
                100.0 * tol
            );
        }
    }
}

#[test]
fn short_collar_azimuth_sigma_covers_the_error() {
    check(1_500);
}

#[test]
#[ignore = "heavy sweep: 20 000 seeds"]
fn short_collar_azimuth_sigma_covers_the_error_20k() {
    check(20_000);
}
