//! Tests of the joint fit's internals: the blocked normal equations
//! against a dense Jacobian, warm starts and the refit cache.

use super::points::{Points, prepare, prepare_into};
use super::problem::Problem;
use super::report::v_before;
use super::*;
use crate::FitError;
use crate::ellipse::{
    EllipseChecks, finish_ellipse_samples, fit_ellipse_samples, fit_ellipse_samples_impl,
    wrapped_toolfaces,
};
use crate::lm::LeastSquaresProblem;
use magfix_core::{Interference, Matrix3, Reference, Sample, Vector3};
use nalgebra::{DMatrix, DVector};

/// A rotation test from magfix-sim with hard and soft iron and 25 nT
/// Gaussian noise per axis.
fn noisy_rotation(n: usize) -> (Vec<Sample>, Reference) {
    let r = Reference::new(50_000.0, 65.0).unwrap();
    let s = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.99, 0.0, 0.0, 0.0, 1.0);
    let spec = magfix_sim::StationSpec {
        interference: Interference::new(Vector3::new(120.0, -80.0, 650.0), s),
        noise_nt: 25.0,
        ..magfix_sim::StationSpec::new(r)
    };
    let att = magfix_sim::rotation_attitudes(30.0, 120.0, n);
    let samples = magfix_sim::simulate_stations(&att, &spec, 0x2545_f491_4f6c_dd1d)
        .unwrap()
        .meas;
    (samples, r)
}

#[test]
fn normal_equations_match_the_dense_jacobian() {
    // 1000 used samples: not a multiple of the block size, so the
    // zero-padded tail of the last block is exercised.
    let (samples, r) = noisy_rotation(1100);
    let mask: Vec<bool> = (0..samples.len()).map(|i| i % 11 != 4).collect();
    let pts = prepare(&samples, Some(&mask)).unwrap();
    assert_eq!(pts.len(), 1000);
    for fixed in [None, Some(300.0)] {
        let pr = Problem::new(&pts, &r, fixed);
        let np = pr.n_params();
        // Away from the minimum, so Jᵀr is not near zero.
        let full = [100.0, -50.0, 600.0, 400.0, 150.0, -300.0];
        let p = DVector::from_column_slice(&full[..np]);
        let (mut jtj, mut jtr) = (DMatrix::zeros(np, np), DVector::zeros(np));
        let ss = pr.normal_equations(&p, &mut jtj, &mut jtr).unwrap();
        let (mut res, mut jac) = (
            DVector::zeros(2 * pts.len()),
            DMatrix::zeros(2 * pts.len(), np),
        );
        pr.eval(&p, &mut res, &mut jac).unwrap();
        // Same per-sample values, different summation order: each sum
        // of n terms agrees to n·ε of the sum of the terms' magnitudes
        // (2000 terms: 4.4e-13); 1e-12 leaves a margin.
        let tol = |abs_sum: f64| 1e-12 * abs_sum;
        let ss_dense: f64 = res.iter().map(|x| x * x).sum();
        assert!(
            (ss - ss_dense).abs() <= tol(ss_dense),
            "ss {ss} vs {ss_dense}"
        );
        let (ja, ra) = (jac.abs(), res.abs());
        let (jtj_d, jtr_d) = (jac.transpose() * &jac, jac.transpose() * &res);
        let (jtj_m, jtr_m) = (ja.transpose() * &ja, ja.transpose() * &ra);
        for a in 0..np {
            let d = (jtr[a] - jtr_d[a]).abs();
            assert!(d <= tol(jtr_m[a]), "Jᵀr[{a}] {} vs {}", jtr[a], jtr_d[a]);
            for b in 0..np {
                let d = (jtj[(a, b)] - jtj_d[(a, b)]).abs();
                assert!(
                    d <= tol(jtj_m[(a, b)]),
                    "JᵀJ[{a},{b}] {} vs {}",
                    jtj[(a, b)],
                    jtj_d[(a, b)]
                );
            }
        }
    }
    // v_before: the mean squared residual at zero parameters.
    let pr = Problem::new(&pts, &r, None);
    let (mut res, mut jac) = (
        DVector::zeros(2 * pts.len()),
        DMatrix::zeros(2 * pts.len(), 6),
    );
    pr.eval(&DVector::zeros(6), &mut res, &mut jac).unwrap();
    let dense = res.iter().map(|x| x * x).sum::<f64>() / pts.len() as f64;
    let vb = v_before(&pts, &r).unwrap();
    assert!((vb - dense).abs() <= 1e-12 * dense, "{vb} vs {dense}");
}

#[test]
fn warm_start_reaches_the_cold_start_minimum() {
    let (samples, r) = noisy_rotation(2000);
    let opts = JointOptions::default();
    let all = vec![true; samples.len()];
    let first = fit_joint_impl(&samples, Some(&all), &r, &opts, false, None).unwrap();
    // A refit on a slightly different mask, as the robust loop makes.
    let mask: Vec<bool> = (0..samples.len()).map(|i| i % 97 != 3).collect();
    let cold = fit_joint_impl(&samples, Some(&mask), &r, &opts, false, None).unwrap();
    let warm = fit_joint_impl(&samples, Some(&mask), &r, &opts, false, Some(&first)).unwrap();
    assert!(
        warm.iterations < cold.iterations,
        "{} vs {}",
        warm.iterations,
        cold.iterations
    );
    // Each run stops within 0.001 σ of the same minimum (sigma_tol), so
    // the two differ by at most 0.002 σ per parameter.
    for k in 0..3 {
        let d = (warm.hard_iron[k] - cold.hard_iron[k]).abs();
        let sigma = cold.sigma_hard_iron_nt[k];
        assert!(d <= 2e-3 * sigma, "b[{k}]: {d:e} nT vs σ {sigma:e}");
    }
    let (cw, cc) = (warm.correction_xy, cold.correction_xy);
    let pairs = [((0, 0), 0), ((0, 1), 1), ((1, 1), 2)];
    for (ij, k) in pairs {
        let d = (cw[ij] - cc[ij]).abs();
        let sigma = cold.sigma_correction_xy[k];
        assert!(d <= 2e-3 * sigma, "C{ij:?}: {d:e} vs σ {sigma:e}");
    }
}

#[test]
fn cached_refit_is_the_plain_refit_bit_for_bit() {
    let (mut samples, r) = noisy_rotation(3000);
    // A vertical sample (toolface undefined) and a
    // non-finite one: the first switches the coverage to the centre
    // gap, the second must be excluded by the mask and never read.
    samples[10].g = Vector3::new(0.0, 0.0, 1.0);
    samples[20].b.x = f64::NAN;
    let g_norm: Vec<f64> = samples.iter().map(|s| s.g.norm()).collect();
    let mut cache = RefitCache::new(&samples, &g_norm);
    let opts = JointOptions::default();
    let mut prev: Option<JointFit> = None;
    let masks = [
        (0..samples.len())
            .map(|i| i != 20 && i != 10)
            .collect::<Vec<_>>(),
        (0..samples.len()).map(|i| i != 20 && i % 53 != 1).collect(),
    ];
    for mask in &masks {
        let mut plain =
            fit_joint_impl(&samples, Some(mask), &r, &opts, false, prev.as_ref()).unwrap();
        let mut cached =
            fit_joint_refit(&samples, mask, &r, &opts, prev.as_ref(), &mut cache).unwrap();
        complete_report(&mut plain, &samples, Some(mask), &r, &opts).unwrap();
        complete_report_cached(&mut cached, &samples, mask, &r, &opts, &cache).unwrap();
        // The same inputs through the same arithmetic: equal, not close.
        assert_eq!(plain, cached);
        prev = Some(cached);
    }
    assert_eq!(
        prev.as_ref()
            .and_then(|f| f.ellipse.as_ref())
            .map(|e| e.gap_source),
        Some(crate::ellipse::GapSource::Centre)
    );
    // Another mask than the cache's last fit: its points are prepared
    // again, with the same result as `complete_report`.
    let (mut a, mut b) = (prev.clone().unwrap(), prev.unwrap());
    complete_report(&mut a, &samples, Some(&masks[0]), &r, &opts).unwrap();
    complete_report_cached(&mut b, &samples, &masks[0], &r, &opts, &cache).unwrap();
    assert_eq!(a, b);
    // A selected non-finite sample is the same error either way.
    let all = vec![true; samples.len()];
    let e1 = prepare(&samples, Some(&all)).err();
    let mut pts = Points {
        chunks: Vec::new(),
        n: 0,
    };
    let e2 = prepare_into(&samples, Some(&all), Some(&cache.ghat), &mut pts).err();
    assert!(e1.is_some());
    assert_eq!(e1, e2);
}

#[test]
fn cached_toolfaces_give_the_same_ellipse() {
    let (samples, _) = noisy_rotation(1500);
    let tf = wrapped_toolfaces(&samples);
    let mask: Vec<bool> = (0..samples.len()).map(|i| i % 7 != 0).collect();
    let checks = EllipseChecks::default();
    let plain = fit_ellipse_samples(&samples, Some(&mask), &checks).unwrap();
    let (full, none) =
        fit_ellipse_samples_impl(&samples, Some(&mask), &checks, Some(&tf), false).unwrap();
    assert_eq!(plain, full);
    assert!(none.is_none());
    assert_eq!(plain.gap_source, crate::ellipse::GapSource::Gravity);
    // Light: pass 3 left out, then done by `finish_ellipse_samples`.
    let (mut light, shape) =
        fit_ellipse_samples_impl(&samples, Some(&mask), &checks, Some(&tf), true).unwrap();
    assert!(light.rms_residual_nt.is_nan() && light.centre_sigma_nt[0].is_nan());
    finish_ellipse_samples(&mut light, &shape.unwrap(), &samples, Some(&mask));
    assert_eq!(plain, light);
    let short = fit_ellipse_samples_impl(&samples, Some(&mask), &checks, Some(&tf[1..]), true);
    assert!(matches!(short, Err(FitError::Dimension { .. })));
}
