//! The conventions' test vector and the forward-model round trip.

use magfix_core::{
    G_STANDARD, Interference, Matrix3, Reference, TrueAttitude, Vector3, attitude, attitude_with,
    field_components, forward, wrap_deg,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// The ISCWSA example well #1 field of conventions.md.
fn iscwsa() -> Reference {
    Reference::new(50_000.0, 72.0)
        .unwrap()
        .with_declination(-4.0)
        .unwrap()
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

#[test]
fn test_vector_forward() {
    let s = forward(
        &TrueAttitude {
            inc_deg: 60.0,
            azi_deg: 79.0,
            gtf_deg: 30.0,
        },
        &iscwsa(),
        G_STANDARD,
    );
    // The conventions print 6 decimals (m/s²) and 3 decimals (nT): half a unit
    // of the last printed digit is the tolerance.
    for (got, want) in s.g.iter().zip([-4.246404, -7.354988, 4.903325]) {
        assert!((got - want).abs() <= 0.5e-6, "{got} vs {want}");
    }
    for (got, want) in s.b.iter().zip([-6718.952, -41971.515, 26329.595]) {
        assert!((got - want).abs() <= 0.5e-3, "{got} vs {want}");
    }
}

#[test]
fn test_vector_inverse() {
    let g = Vector3::new(-4.246404, -7.354988, 4.903325);
    let b = Vector3::new(-6718.952, -41971.515, 26329.595);
    let a = attitude(&g, &b).unwrap();
    // Inputs are rounded to 1e-6 m/s² and 1e-3 nT: the angles they imply move
    // by at most ~1e-3 nT / 15 450 nT rad ≈ 4e-6°; the forward-model vector
    // in full precision must give the angles to 1e-9°.
    let exact = forward(
        &TrueAttitude {
            inc_deg: 60.0,
            azi_deg: 79.0,
            gtf_deg: 30.0,
        },
        &iscwsa(),
        G_STANDARD,
    );
    let e = attitude(&exact.g, &exact.b).unwrap();
    assert!((e.inc_deg - 60.0).abs() < 1e-9);
    assert!(angle_diff(e.azi_deg.unwrap(), 79.0).abs() < 1e-9);
    assert!(angle_diff(e.gtf_deg, 30.0).abs() < 1e-9);
    // The printed vector to 1e-6° per the issue (and well within the rounding bound).
    assert!((a.inc_deg - 60.0).abs() < 1e-5);
    assert!(angle_diff(a.azi_deg.unwrap(), 79.0).abs() < 1e-5);
    assert!(angle_diff(a.gtf_deg, 30.0).abs() < 1e-5);
    let f = field_components(&exact.g, &exact.b).unwrap();
    assert!((f.bv - 47_552.826).abs() < 1e-3);
    assert!((f.bh - 15_450.850).abs() < 1e-3);
    assert!((f.dip_deg - 72.0).abs() < 1e-9);
    assert!((f.b_total - 50_000.0).abs() < 1e-6);
    assert!((f.g_total - G_STANDARD).abs() < 1e-12);
    assert_eq!(
        iscwsa()
            .true_azimuth_deg(e.azi_deg.unwrap())
            .map(|t| (t - 75.0).abs() < 1e-9),
        Some(true)
    );
}

#[test]
fn test_vector_axial_bias() {
    let exact = forward(
        &TrueAttitude {
            inc_deg: 60.0,
            azi_deg: 79.0,
            gtf_deg: 30.0,
        },
        &iscwsa(),
        G_STANDARD,
    );
    let biased =
        Interference::new(Vector3::new(0.0, 0.0, 500.0), Matrix3::identity()).apply(&exact.b);
    let a = attitude(&exact.g, &biased).unwrap();
    let f = field_components(&exact.g, &biased).unwrap();
    // Printed to 2 decimals (nT) and 4 decimals (degrees).
    assert!((f.b_total - 50_265.09).abs() <= 0.005, "{}", f.b_total);
    assert!((f.dip_deg - 71.9922).abs() <= 0.00005, "{}", f.dip_deg);
    assert!(angle_diff(a.azi_deg.unwrap(), 77.4326).abs() <= 0.00005);
}

#[test]
fn vertical_tool_has_no_azimuth() {
    for b in [
        Vector3::new(15_000.0, 0.0, 45_000.0),
        Vector3::new(-3.0, 7.0, 1.0),
    ] {
        let up = attitude(&Vector3::new(0.0, 0.0, 1.0), &b).unwrap();
        assert_eq!(up.azi_deg, None);
        // Exactly vertical: toolface reported as 0, not atan2(−0, −0) = 180°.
        assert_eq!(up.gtf_deg, 0.0);
        let down = attitude(&Vector3::new(0.0, 0.0, -1.0), &b).unwrap();
        assert_eq!(down.inc_deg, 180.0);
        assert_eq!(down.azi_deg, None);
    }
    // Just inside the default threshold (0.25°) the azimuth is undefined; at 0.3° defined.
    let g = |inc: f64| Vector3::new(0.0, -inc.to_radians().sin(), inc.to_radians().cos());
    let b = Vector3::new(0.0, 15_000.0, 45_000.0);
    assert_eq!(attitude(&g(0.2), &b).unwrap().azi_deg, None);
    assert!(attitude(&g(0.3), &b).unwrap().azi_deg.is_some());
    assert!(attitude_with(&g(0.3), &b, 1.0).unwrap().azi_deg.is_none());
}

#[test]
fn bad_vectors_are_errors() {
    assert!(attitude(&Vector3::zeros(), &Vector3::x()).is_err());
    assert!(attitude(&Vector3::new(f64::NAN, 0.0, 1.0), &Vector3::x()).is_err());
    assert!(attitude(&Vector3::z(), &Vector3::new(0.0, f64::INFINITY, 1.0)).is_err());
    assert!(field_components(&Vector3::z(), &Vector3::zeros()).is_err());
}

#[test]
fn wrap_is_half_open() {
    for x in [
        -720.0,
        -360.0,
        -1e-300,
        0.0,
        359.999_999_999_999_9,
        360.0,
        1e6,
    ] {
        let w = wrap_deg(x);
        assert!((0.0..360.0).contains(&w), "{x} -> {w}");
    }
}

/// Round trip over the whole sphere: forward model → inverse formulas recovers
/// inclination, azimuth and toolface. Exact arithmetic would give zero error;
/// the tolerance 1e-7° covers double rounding through trig functions, which is
/// worst near the poles of the parametrisation (I = 0.5°, where azimuth and
/// toolface are separated by a 1/sin I ≈ 115 amplification of ~1e-14 errors).
#[test]
fn round_trip_whole_sphere() {
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 512,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]),
    );
    let strategy = (
        0.5f64..=179.5,
        0.0f64..360.0,
        0.0f64..360.0,
        20_000.0f64..70_000.0,
        -89.0f64..89.0,
        prop_oneof![Just(1.0), Just(G_STANDARD)],
    );
    runner
        .run(&strategy, |(inc, azi, tf, total, dip, g)| {
            let r = Reference::new(total, dip).unwrap();
            let s = forward(
                &TrueAttitude {
                    inc_deg: inc,
                    azi_deg: azi,
                    gtf_deg: tf,
                },
                &r,
                g,
            );
            let a = attitude(&s.g, &s.b).unwrap();
            prop_assert!(
                (a.inc_deg - inc).abs() < 1e-7,
                "inc {} vs {}",
                a.inc_deg,
                inc
            );
            let az = a.azi_deg.expect("azimuth defined above the threshold");
            prop_assert!(angle_diff(az, azi).abs() < 1e-7, "azi {} vs {}", az, azi);
            prop_assert!(
                angle_diff(a.gtf_deg, tf).abs() < 1e-7,
                "gtf {} vs {}",
                a.gtf_deg,
                tf
            );
            let f = field_components(&s.g, &s.b).unwrap();
            prop_assert!((f.dip_deg - dip).abs() < 1e-7);
            prop_assert!((f.b_total - total).abs() < 1e-6 * total);
            // Magnetic toolface: the angle of the horizontal field's projection,
            // exactly atan2(cosI cosA sinT + sinA cosT, cosI cosA cosT − sinA sinT)
            // (the forward model with Bv = 0); it tends to GTF + A as I → 0.
            let ci = inc.to_radians().cos();
            let (sa, ca) = azi.to_radians().sin_cos();
            let (st, ct) = tf.to_radians().sin_cos();
            let mtf = (ci * ca * st + sa * ct)
                .atan2(ci * ca * ct - sa * st)
                .to_degrees();
            // Ill-defined only where the horizontal field lies along the tool axis
            // (|H_xy| → 0): skip those measure-zero neighbourhoods.
            if (ci * ca * st + sa * ct).hypot(ci * ca * ct - sa * st) > 1e-3 {
                prop_assert!(
                    angle_diff(a.mtf_deg, mtf).abs() < 1e-6,
                    "mtf {} vs {}",
                    a.mtf_deg,
                    mtf
                );
            }
            Ok(())
        })
        .unwrap();
}

/// At low inclination magnetic toolface ≈ gravity toolface + azimuth.
#[test]
fn magnetic_toolface_near_vertical() {
    let r = Reference::new(50_000.0, 72.0).unwrap();
    let s = forward(
        &TrueAttitude {
            inc_deg: 0.01,
            azi_deg: 79.0,
            gtf_deg: 30.0,
        },
        &r,
        1.0,
    );
    let a = attitude(&s.g, &s.b).unwrap();
    // The departure is of order tan(I)·tan(D) rad = 1.7e-4·3.08 rad ≈ 0.03°.
    assert!(angle_diff(a.mtf_deg, 109.0).abs() < 0.05, "{}", a.mtf_deg);
}
