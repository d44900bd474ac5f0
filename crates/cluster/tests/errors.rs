//! Every rejected input is a typed error, never a panic.
#![allow(clippy::needless_range_loop)]

use magfix_cluster::{
    ClusterError, Dbscan, EPS_MAX, EPS_MIN, EpsRule, auto_eps, auto_eps_with_rule, k_distances,
};

#[test]
fn bad_eps_is_rejected() {
    for eps in [
        0.0,
        -0.0,
        -1.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e-200,
        1e200,
        f64::MIN_POSITIVE,
    ] {
        match Dbscan::new(eps, 5) {
            Err(ClusterError::InvalidEps { min, max, .. }) => {
                assert_eq!((min, max), (EPS_MIN, EPS_MAX));
            }
            other => panic!("eps {eps}: {other:?}"),
        }
    }
    assert!(Dbscan::new(EPS_MIN, 1).is_ok());
    assert!(Dbscan::new(EPS_MAX, 1).is_ok());
}

#[test]
fn zero_min_samples_is_rejected() {
    assert_eq!(Dbscan::new(1.0, 0), Err(ClusterError::InvalidMinSamples));
}

/// The fields are public: `fit` validates them again.
#[test]
fn fit_revalidates_public_fields() {
    let pts = [[0.0, 0.0]];
    let d = Dbscan {
        eps: -1.0,
        min_samples: 3,
    };
    assert!(matches!(d.fit(&pts), Err(ClusterError::InvalidEps { .. })));
    let d = Dbscan {
        eps: 1.0,
        min_samples: 0,
    };
    assert_eq!(d.fit(&pts), Err(ClusterError::InvalidMinSamples));
    // Even on empty input the parameters are checked.
    let empty: [[f64; 2]; 0] = [];
    assert_eq!(d.fit(&empty), Err(ClusterError::InvalidMinSamples));
}

#[test]
fn non_finite_points_are_rejected_with_location() {
    let d = Dbscan::new(1.0, 2).unwrap();
    for (bad, axis) in [(f64::NAN, 0), (f64::INFINITY, 1), (f64::NEG_INFINITY, 0)] {
        let mut pts = vec![[0.0, 0.0]; 5];
        pts[3][axis] = bad;
        match d.fit(&pts) {
            Err(ClusterError::NonFinite {
                index,
                axis: a,
                value,
            }) => {
                assert_eq!((index, a), (3, axis));
                assert!(value.is_nan() == bad.is_nan());
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            k_distances(&pts, 2),
            Err(ClusterError::NonFinite { index: 3, .. })
        ));
        assert!(matches!(
            auto_eps(&pts, 2),
            Err(ClusterError::NonFinite { index: 3, .. })
        ));
    }
    let pts3 = [[0.0, 0.0, 0.0], [0.0, 0.0, f64::NAN]];
    assert!(matches!(
        d.fit(&pts3),
        Err(ClusterError::NonFinite {
            index: 1,
            axis: 2,
            ..
        })
    ));
}

#[test]
fn k_distance_errors() {
    let pts = [[0.0, 0.0], [1.0, 1.0]];
    assert_eq!(k_distances(&pts, 0), Err(ClusterError::InvalidK));
    assert_eq!(
        k_distances(&pts, 3),
        Err(ClusterError::KTooLarge { k: 3, n: 2 })
    );
    let empty: [[f64; 2]; 0] = [];
    assert_eq!(k_distances(&empty, 3), Ok(vec![]));
    assert_eq!(k_distances(&empty, 0), Err(ClusterError::InvalidK));
}

#[test]
fn auto_eps_errors() {
    let pts = [[0.0, 0.0], [1.0, 1.0]];
    assert_eq!(auto_eps(&pts, 0), Err(ClusterError::InvalidMinSamples));
    assert_eq!(
        auto_eps(&pts, 3),
        Err(ClusterError::KTooLarge { k: 3, n: 2 })
    );
    let empty: [[f64; 2]; 0] = [];
    assert_eq!(
        auto_eps(&empty, 1),
        Err(ClusterError::KTooLarge { k: 1, n: 0 })
    );
    for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            auto_eps_with_rule(&pts, 1, EpsRule::MedianMultiple(f)),
            Err(ClusterError::InvalidEps { .. })
        ));
    }
}

#[test]
fn errors_display_their_cause() {
    let e = Dbscan::new(f64::NAN, 3).unwrap_err().to_string();
    assert!(e.contains("eps"), "{e}");
    let e = ClusterError::NonFinite {
        index: 4,
        axis: 1,
        value: f64::NAN,
    }
    .to_string();
    assert!(e.contains("point 4") && e.contains("axis 1"), "{e}");
    let e = ClusterError::KTooLarge { k: 9, n: 2 }.to_string();
    assert!(e.contains('9') && e.contains('2'), "{e}");
}
