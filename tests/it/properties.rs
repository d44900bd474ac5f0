//! Property tests over random interference and geometry: the default method
//! recovers the injected hard iron within its stated uncertainty and the
//! azimuth at the noise floor.

use crate::util::{Score, group, run};
use magfix::Method;
use magfix::core::Reference;
use magfix::simulate::{ErrorSpec, HardIronSpec, RotationSpec, simulate_rotation};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

#[test]
fn default_recovers_interference_over_random_geometry() {
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 10,
            max_shrink_iters: 16,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[42u8; 32]),
    );
    let strategy = (
        20.0f64..=90.0, // inclination
        0.0f64..360.0,  // azimuth
        50.0f64..=75.0, // |dip|
        any::<bool>(),  // southern hemisphere
        0.97f64..=1.03, // sx
        0.97f64..=1.03, // sy
        any::<u64>(),   // simulator seed
    );
    runner
        .run(&strategy, |(inc, azi, dip, south, sx, sy, seed)| {
            let reference = Reference::new(48_000.0, if south { -dip } else { dip }).unwrap();
            let spec = RotationSpec {
                reference,
                inc_deg: inc,
                azimuths_deg: vec![azi],
                samples_per_station: 8,
                errors: ErrorSpec {
                    hard_iron: HardIronSpec::Random {
                        radial_max_nt: 800.0,
                        axial_min_nt: -1500.0,
                        axial_max_nt: 1500.0,
                    },
                    soft_iron_scale: [sx, sy],
                    soft_iron_cross: 0.005,
                    noise_nt: 20.0,
                    spike_fraction: 0.02,
                    bursts: 1,
                    ..ErrorSpec::default()
                },
                ..RotationSpec::default()
            };
            let sim = simulate_rotation(&spec, seed).unwrap();
            let (recs, truth) = group(&sim, 0);
            let out = run(&recs, Method::Auto, Some(reference));
            let b = sim.params.groups[0].hard_iron_nt;
            let rad = out.summary.radial.as_ref().unwrap();
            let sig = rad.centre_sigma_nt.unwrap();
            let ax = out.summary.axial.as_ref().unwrap();
            // Within 4σ per component (3 components × 10 cases: 3σ would fail
            // ~8 % of seeds by chance alone).
            prop_assert!(
                (rad.centre_nt[0] - b[0]).abs() <= 4.0 * sig[0],
                "bx {} ± {} vs {}",
                rad.centre_nt[0],
                sig[0],
                b[0]
            );
            prop_assert!(
                (rad.centre_nt[1] - b[1]).abs() <= 4.0 * sig[1],
                "by {} ± {} vs {}",
                rad.centre_nt[1],
                sig[1],
                b[1]
            );
            prop_assert!(
                (ax.delta_bz_nt - b[2]).abs() <= 4.0 * ax.sigma_nt,
                "bz {} ± {} vs {}",
                ax.delta_bz_nt,
                ax.sigma_nt,
                b[2]
            );
            let mut s = Score::default();
            s.add(&out, &truth);
            match out.summary.azimuth_sigma_deg {
                Some(sa) => {
                    // The corrected azimuth error is the noise floor plus the
                    // group's systematic error from the parameters, whose 1σ
                    // the summary states: RMS² ≤ 1.1·floor² + (4σ_A)².
                    let bound = (1.1 * s.floor().powi(2) + (4.0 * sa).powi(2)).sqrt();
                    prop_assert!(
                        s.rms() <= bound,
                        "azimuth RMS {:.4}° > bound {:.4}° (floor {:.4}°, σ_A {:.4}°)",
                        s.rms(),
                        bound,
                        s.floor(),
                        sa
                    );
                    // No warning means the fit judged its own uncertainty
                    // small against the per-sample noise (≤ 25 %); the floor
                    // here is that noise, so check the judgement (1.2 for the
                    // two noise estimates' scatter at ~500 samples).
                    if out.summary.warnings.is_empty() {
                        prop_assert!(
                            sa <= 0.25 * 1.2 * s.floor(),
                            "σ_A {:.4}° vs floor {:.4}° without a warning",
                            sa,
                            s.floor()
                        );
                    }
                }
                None => {
                    // Only allowed where the fit says why.
                    prop_assert!(
                        out.summary
                            .warnings
                            .iter()
                            .any(|w| matches!(w, magfix::Warning::ScaleNotObservable { .. })),
                        "{:?}",
                        out.summary.warnings
                    );
                }
            }
            Ok(())
        })
        .unwrap();
}
