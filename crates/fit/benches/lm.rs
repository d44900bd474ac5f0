//! `magfix_fit::lm` against the crates it stands in for, in one run, on the
//! same problem from the same start: the `levenberg-marquardt` crate (a
//! MINPACK port on nalgebra, QR of the stored Jacobian) and argmin 0.11's
//! Gauss–Newton (argmin has no Levenberg–Marquardt).
//!
//! The problem is a magnetometer calibration of the kind the joint fit
//! solves: readings `m = S u F + b + noise` of a field of `F = 50 000 nT` in
//! directions `u` spread over the sphere, fitted by `rᵢ = |T (mᵢ − b)| − F`
//! with the hard iron `b` (3 parameters) or `b` and a symmetric x–y
//! correction `T = [[1 + a, c, 0], [c, 1 + d, 0], [0, 0, 1]]` (6 parameters),
//! on 300 readings (an MSA-sized problem) and 10 080 (one rotation test).
//! magfix's solver runs twice: on the stored Jacobian (`eval`, as the crate
//! does) and with the normal equations accumulated over the residuals
//! without storing `J` (`normal_equations`, as the joint fit does).
//!
//! Before timing, every solver's answer is checked against magfix's to
//! within 1e-3 of each parameter's standard error (the fits agree far
//! below their own uncertainty, so they solved the same problem).
//!
//! ```text
//! cargo bench -p magfix-fit --bench lm -- --warm-up-time 1 --measurement-time 3
//! ```

use argmin::core::{Executor, Jacobian, Operator};
use argmin::solver::gaussnewton::GaussNewton;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use levenberg_marquardt::{LeastSquaresProblem as CrateProblem, LevenbergMarquardt};
use magfix_fit::FitError;
use magfix_fit::lm::{LeastSquaresProblem, LmOptions, solve};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::hint::black_box;

const F: f64 = 50_000.0;

/// Readings and the number of fitted parameters (3: `b`; 6: `b, a, d, c`).
#[derive(Clone)]
struct Calib {
    m: Vec<[f64; 3]>,
    n_params: usize,
}

impl Calib {
    fn new(n: usize, n_params: usize) -> Self {
        let (b, a, d, c) = ([780.0, -640.0, 1500.0], 0.03, 0.02, 0.012);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let noise = Normal::new(0.0, 20.0).expect("valid σ");
        // Fibonacci sphere: directions spread evenly over all attitudes.
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let m = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let t = golden * i as f64;
                let u = [r * t.cos(), r * t.sin(), z];
                // S = T⁻¹ for the 6-parameter case; the identity for 3.
                let (sx, sy) = if n_params == 6 {
                    let (txx, tyy, txy) = (1.0 + a, 1.0 + d, c);
                    let det = txx * tyy - txy * txy;
                    (
                        (tyy * u[0] - txy * u[1]) / det,
                        (-txy * u[0] + txx * u[1]) / det,
                    )
                } else {
                    (u[0], u[1])
                };
                [
                    F * sx + b[0] + noise.sample(&mut rng),
                    F * sy + b[1] + noise.sample(&mut rng),
                    F * u[2] + b[2] + noise.sample(&mut rng),
                ]
            })
            .collect();
        Calib { m, n_params }
    }

    /// Residual and Jacobian row of reading `i` at `p`.
    #[inline]
    fn row(&self, p: &[f64], i: usize) -> (f64, [f64; 6]) {
        let v = [
            self.m[i][0] - p[0],
            self.m[i][1] - p[1],
            self.m[i][2] - p[2],
        ];
        let (txx, tyy, txy) = if self.n_params == 6 {
            (1.0 + p[3], 1.0 + p[4], p[5])
        } else {
            (1.0, 1.0, 0.0)
        };
        let w = [txx * v[0] + txy * v[1], txy * v[0] + tyy * v[1], v[2]];
        let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let (ux, uy, uz) = (w[0] / n, w[1] / n, w[2] / n);
        // ∂r/∂b = −Tᵀ w / |w|; ∂r/∂a = ŵx vx; ∂r/∂d = ŵy vy; ∂r/∂c = ŵx vy + ŵy vx.
        let jrow = [
            -(txx * ux + txy * uy),
            -(txy * ux + tyy * uy),
            -uz,
            ux * v[0],
            uy * v[1],
            ux * v[1] + uy * v[0],
        ];
        (n - F, jrow)
    }

    fn start(&self) -> DVector<f64> {
        DVector::zeros(self.n_params)
    }
}

/// magfix's solver on the stored Jacobian (the trait's provided
/// `normal_equations`).
struct Stored<'a>(&'a Calib);

impl LeastSquaresProblem for Stored<'_> {
    fn n_params(&self) -> usize {
        self.0.n_params
    }
    fn n_residuals(&self) -> usize {
        self.0.m.len()
    }
    fn eval(
        &self,
        p: &DVector<f64>,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<(), FitError> {
        for i in 0..self.0.m.len() {
            let (ri, jrow) = self.0.row(p.as_slice(), i);
            r[i] = ri;
            for k in 0..self.0.n_params {
                j[(i, k)] = jrow[k];
            }
        }
        Ok(())
    }
}

/// magfix's solver with `JᵀJ` and `Jᵀr` accumulated row by row.
struct Accumulated<'a>(&'a Calib);

impl LeastSquaresProblem for Accumulated<'_> {
    fn n_params(&self) -> usize {
        self.0.n_params
    }
    fn n_residuals(&self) -> usize {
        self.0.m.len()
    }
    fn eval(
        &self,
        p: &DVector<f64>,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<(), FitError> {
        Stored(self.0).eval(p, r, j)
    }
    fn normal_equations(
        &self,
        p: &DVector<f64>,
        jtj: &mut DMatrix<f64>,
        jtr: &mut DVector<f64>,
    ) -> Result<f64, FitError> {
        let np = self.0.n_params;
        let mut a = [[0.0; 6]; 6];
        let mut g = [0.0; 6];
        let mut ss = 0.0;
        for i in 0..self.0.m.len() {
            let (ri, jr) = self.0.row(p.as_slice(), i);
            ss += ri * ri;
            for k in 0..np {
                g[k] += jr[k] * ri;
                for l in 0..=k {
                    a[k][l] += jr[k] * jr[l];
                }
            }
        }
        for k in 0..np {
            jtr[k] = g[k];
            for l in 0..=k {
                jtj[(k, l)] = a[k][l];
                jtj[(l, k)] = a[k][l];
            }
        }
        Ok(ss)
    }
}

/// The `levenberg-marquardt` crate's view: the problem holds its parameters.
struct ForCrate<'a> {
    c: &'a Calib,
    p: DVector<f64>,
}

impl CrateProblem<f64, Dyn, Dyn> for ForCrate<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.p.copy_from(x);
    }
    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        Some(DVector::from_fn(self.c.m.len(), |i, _| {
            self.c.row(self.p.as_slice(), i).0
        }))
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let np = self.c.n_params;
        let mut j = DMatrix::zeros(self.c.m.len(), np);
        for i in 0..self.c.m.len() {
            let jrow = self.c.row(self.p.as_slice(), i).1;
            for k in 0..np {
                j[(i, k)] = jrow[k];
            }
        }
        Some(j)
    }
}

/// argmin's view: residuals as the operator, its Jacobian.
struct ForArgmin<'a>(&'a Calib);

impl Operator for ForArgmin<'_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, p: &DVector<f64>) -> Result<DVector<f64>, argmin::core::Error> {
        Ok(DVector::from_fn(self.0.m.len(), |i, _| {
            self.0.row(p.as_slice(), i).0
        }))
    }
}

impl Jacobian for ForArgmin<'_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, p: &DVector<f64>) -> Result<DMatrix<f64>, argmin::core::Error> {
        let np = self.0.n_params;
        let mut j = DMatrix::zeros(self.0.m.len(), np);
        for i in 0..self.0.m.len() {
            let jrow = self.0.row(p.as_slice(), i).1;
            for k in 0..np {
                j[(i, k)] = jrow[k];
            }
        }
        Ok(j)
    }
}

fn run_magfix_stored(c: &Calib) -> DVector<f64> {
    solve(&Stored(c), c.start(), &LmOptions::default())
        .expect("magfix lm")
        .params
}

fn run_magfix_accumulated(c: &Calib) -> DVector<f64> {
    solve(&Accumulated(c), c.start(), &LmOptions::default())
        .expect("magfix lm")
        .params
}

/// MINPACK's tolerances set to magfix's defaults (ftol 1e-12, xtol 1e-10,
/// gtol 1e-10).
fn run_crate(c: &Calib) -> DVector<f64> {
    let lm = LevenbergMarquardt::new()
        .with_ftol(1e-12)
        .with_xtol(1e-10)
        .with_gtol(1e-10);
    let (p, report) = lm.minimize(ForCrate { c, p: c.start() });
    assert!(
        report.termination.was_successful(),
        "levenberg-marquardt: {:?}",
        report.termination
    );
    p.p
}

/// Gauss–Newton stops when the residual norm changes by less than `tol`
/// (nT); 1e-9 nT on a norm of ~20·√m nT is a relative 1e-12, magfix's ftol.
fn run_argmin(c: &Calib) -> DVector<f64> {
    let solver = GaussNewton::new().with_tolerance(1e-9).expect("tolerance");
    let res = Executor::new(ForArgmin(c), solver)
        .configure(|s| s.param(c.start()).max_iters(100))
        .run()
        .expect("argmin Gauss–Newton");
    res.state.best_param.expect("argmin: a parameter")
}

/// Every solver's answer within 1e-3 σ of magfix's, per parameter.
fn check_same(c: &Calib) {
    let rep = solve(&Stored(c), c.start(), &LmOptions::default()).expect("magfix lm");
    let cov = rep.covariance.clone().expect("well conditioned");
    let s2 = rep.residual_variance().expect("m > n");
    let sigma: Vec<f64> = (0..c.n_params).map(|k| (s2 * cov[(k, k)]).sqrt()).collect();
    for (name, p) in [
        ("magfix accumulated", run_magfix_accumulated(c)),
        ("levenberg-marquardt", run_crate(c)),
        ("argmin Gauss–Newton", run_argmin(c)),
    ] {
        for k in 0..c.n_params {
            let dev = (p[k] - rep.params[k]).abs() / sigma[k];
            assert!(
                dev < 1e-3,
                "{name}: parameter {k} differs by {dev:.2e} σ (m = {}, n = {})",
                c.m.len(),
                c.n_params
            );
        }
    }
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("lm");
    for (m, n) in [(300usize, 3usize), (300, 6), (10_080, 6)] {
        let calib = Calib::new(m, n);
        check_same(&calib);
        let id = |who: &str| BenchmarkId::new(who, format!("m{m}_n{n}"));
        g.bench_with_input(id("magfix_stored_j"), &calib, |b, c| {
            b.iter(|| run_magfix_stored(black_box(c)))
        });
        g.bench_with_input(id("magfix_normal_eq"), &calib, |b, c| {
            b.iter(|| run_magfix_accumulated(black_box(c)))
        });
        g.bench_with_input(id("levenberg_marquardt"), &calib, |b, c| {
            b.iter(|| run_crate(black_box(c)))
        });
        g.bench_with_input(id("argmin_gauss_newton"), &calib, |b, c| {
            b.iter(|| run_argmin(black_box(c)))
        });
    }
    g.finish();
}

criterion_group!(lm_benches, benches);
criterion_main!(lm_benches);
