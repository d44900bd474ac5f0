//! A small, deterministic Levenberg–Marquardt least-squares solver.
//!
//! Minimises `½ Σ rᵢ(p)²` for problems with a handful of parameters (3–10)
//! and any number of residuals. Hand-written on nalgebra: Marquardt's
//! diagonal scaling (the running maximum of `diag(JᵀJ)`, as in MINPACK), a
//! gain-ratio step acceptance and Nielsen's damping update. No randomness,
//! no threads: the same input gives the same bits.
//!
//! The solver works on the normal equations `JᵀJ δ = −Jᵀr`. A problem
//! implements [`LeastSquaresProblem::eval`] (residuals and Jacobian); a
//! problem with very many residuals may also override
//! [`LeastSquaresProblem::normal_equations`] to accumulate `JᵀJ` and `Jᵀr`
//! without storing `J`.
//!
//! ```
//! use magfix_fit::lm::{solve, LeastSquaresProblem, LmOptions, Termination};
//! use magfix_fit::FitError;
//! use nalgebra::{DMatrix, DVector};
//!
//! /// Rosenbrock as least squares: r = (10 (y − x²), 1 − x).
//! struct Rosenbrock;
//! impl LeastSquaresProblem for Rosenbrock {
//!     fn n_params(&self) -> usize { 2 }
//!     fn n_residuals(&self) -> usize { 2 }
//!     fn eval(&self, p: &DVector<f64>, r: &mut DVector<f64>, j: &mut DMatrix<f64>) -> Result<(), FitError> {
//!         r[0] = 10.0 * (p[1] - p[0] * p[0]);
//!         r[1] = 1.0 - p[0];
//!         j[(0, 0)] = -20.0 * p[0]; j[(0, 1)] = 10.0;
//!         j[(1, 0)] = -1.0;         j[(1, 1)] = 0.0;
//!         Ok(())
//!     }
//! }
//! let rep = solve(&Rosenbrock, DVector::from_vec(vec![-1.2, 1.0]), &LmOptions::default())?;
//! assert!(matches!(rep.termination, Termination::Converged { .. }));
//! assert!((rep.params[0] - 1.0).abs() < 1e-8 && (rep.params[1] - 1.0).abs() < 1e-8);
//! # Ok::<(), FitError>(())
//! ```

use crate::FitError;
use nalgebra::{DMatrix, DVector};

/// A nonlinear least-squares problem `min ½ Σ rᵢ(p)²`.
///
/// ```
/// use magfix_fit::{lm::LeastSquaresProblem, FitError};
/// use nalgebra::{DMatrix, DVector};
///
/// /// Straight line `y = a + b x` through four points.
/// struct Line;
/// const X: [f64; 4] = [0.0, 1.0, 2.0, 3.0];
/// // 1 + 2x plus a perturbation orthogonal to both 1 and x.
/// const Y: [f64; 4] = [1.1, 2.9, 4.9, 7.1];
/// impl LeastSquaresProblem for Line {
///     fn n_params(&self) -> usize { 2 }
///     fn n_residuals(&self) -> usize { 4 }
///     fn eval(&self, p: &DVector<f64>, r: &mut DVector<f64>, j: &mut DMatrix<f64>) -> Result<(), FitError> {
///         for i in 0..4 {
///             r[i] = p[0] + p[1] * X[i] - Y[i];
///             j[(i, 0)] = 1.0;
///             j[(i, 1)] = X[i];
///         }
///         Ok(())
///     }
/// }
/// // At the least-squares solution (1, 2) the gradient Jᵀr vanishes.
/// let (mut jtj, mut jtr) = (DMatrix::zeros(2, 2), DVector::zeros(2));
/// let ss = Line.normal_equations(&DVector::from_vec(vec![1.0, 2.0]), &mut jtj, &mut jtr)?;
/// assert!((ss - 0.04).abs() < 1e-12 && jtr.norm() < 1e-12);
/// assert_eq!(jtj[(1, 1)], 14.0); // Σ x²
/// # Ok::<(), FitError>(())
/// ```
pub trait LeastSquaresProblem {
    /// Number of parameters `n`.
    fn n_params(&self) -> usize;
    /// Number of residuals `m`.
    fn n_residuals(&self) -> usize;
    /// Fills the residuals `r` (length `n_residuals`) and the Jacobian
    /// `j` (`n_residuals × n_params`, `j[(i, k)] = ∂rᵢ/∂p_k`) at `p`.
    ///
    /// The buffers arrive with the right sizes; their previous contents are
    /// unspecified, so every entry must be written.
    fn eval(
        &self,
        p: &DVector<f64>,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<(), FitError>;

    /// Normal equations at `p`: writes `JᵀJ` into `jtj` (`n × n`) and `Jᵀr`
    /// into `jtr` (`n`), returns `Σ rᵢ²`.
    ///
    /// The provided implementation calls [`eval`](Self::eval) with freshly
    /// allocated buffers. Override it to accumulate over residuals without
    /// storing the Jacobian (millions of residuals, few parameters).
    fn normal_equations(
        &self,
        p: &DVector<f64>,
        jtj: &mut DMatrix<f64>,
        jtr: &mut DVector<f64>,
    ) -> Result<f64, FitError> {
        let (m, n) = (self.n_residuals(), self.n_params());
        let mut r = DVector::zeros(m);
        let mut j = DMatrix::zeros(m, n);
        self.eval(p, &mut r, &mut j)?;
        if !r.iter().all(|v| v.is_finite()) {
            return Err(FitError::NonFinite {
                what: "residual".into(),
            });
        }
        if !j.iter().all(|v| v.is_finite()) {
            return Err(FitError::NonFinite {
                what: "Jacobian".into(),
            });
        }
        j.tr_mul_to(&j, jtj);
        j.tr_mul_to(&r, jtr);
        Ok(r.norm_squared())
    }
}

/// Options of [`solve`]. All tolerances are relative and dimensionless.
///
/// ```
/// use magfix_fit::lm::LmOptions;
/// let o = LmOptions { max_iterations: 50, ..LmOptions::default() };
/// assert_eq!(o.max_iterations, 50);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmOptions {
    /// Maximum number of iterations (accepted or rejected steps). Default 200.
    pub max_iterations: usize,
    /// Converged when both the actual and the predicted relative reduction of
    /// the cost of an accepted step are ≤ `ftol`. Default 1e-12.
    pub ftol: f64,
    /// Converged when an accepted step satisfies `‖δ‖ ≤ xtol (‖p‖ + xtol)`.
    /// Default 1e-10.
    pub xtol: f64,
    /// Converged when the largest cosine between the residual vector and a
    /// Jacobian column, `max_k |(Jᵀr)_k| / (‖r‖ ‖J_k‖)`, is ≤ `gtol`.
    /// Default 1e-10.
    pub gtol: f64,
    /// Initial damping λ, relative to the scaled diagonal of `JᵀJ`.
    /// Default 1e-3.
    pub initial_lambda: f64,
    /// Damping above which the solver gives up ([`Termination::Stalled`]):
    /// no step along the gradient reduces the cost any more. Default 1e16.
    pub max_lambda: f64,
    /// Converged when an accepted step moves every parameter by at most
    /// `sigma_tol` times its own standard error at the new point,
    /// `|δ_k| ≤ sigma_tol · σ_k`, `σ_k² = s² [(JᵀJ)⁻¹]_kk`,
    /// `s² = ‖r‖² / (m − n)` ([`Criterion::StepWithinSigma`]). For problems
    /// whose residuals are measurement noise: iterating further moves the
    /// answer by a fraction of its own uncertainty. `0` (the default) turns
    /// it off; it never fires on exact (zero-noise) data, where σ is 0.
    pub sigma_tol: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            ftol: 1e-12,
            xtol: 1e-10,
            gtol: 1e-10,
            initial_lambda: 1e-3,
            max_lambda: 1e16,
            sigma_tol: 0.0,
        }
    }
}

/// Which convergence test was met.
///
/// ```
/// use magfix_fit::lm::{solve, Criterion, LeastSquaresProblem, LmOptions, Termination};
/// # use magfix_fit::FitError;
/// # use nalgebra::{DMatrix, DVector};
/// /// r = p − 3: the residual can be driven to zero.
/// struct Shift;
/// impl LeastSquaresProblem for Shift {
///     fn n_params(&self) -> usize { 1 }
///     fn n_residuals(&self) -> usize { 1 }
///     fn eval(&self, p: &DVector<f64>, r: &mut DVector<f64>, j: &mut DMatrix<f64>) -> Result<(), FitError> {
///         r[0] = p[0] - 3.0;
///         j[(0, 0)] = 1.0;
///         Ok(())
///     }
/// }
/// let rep = solve(&Shift, DVector::from_vec(vec![0.0]), &LmOptions::default())?;
/// // On this linear problem the relative step test (`xtol`) is the one met
/// // (the solver is deterministic: same input, same bits).
/// assert_eq!(rep.termination, Termination::Converged { criterion: Criterion::Step });
/// assert!((rep.params[0] - 3.0).abs() < 1e-9);
/// # Ok::<(), FitError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Criterion {
    /// The residuals are exactly zero.
    ZeroResidual,
    /// The gradient is orthogonal to the residuals within `gtol`.
    Gradient,
    /// The relative cost reduction fell below `ftol`.
    CostChange,
    /// The relative step fell below `xtol`.
    Step,
    /// Every parameter's step fell below `sigma_tol` of its standard error.
    StepWithinSigma,
}

/// Why [`solve`] stopped. A value, not an error: the caller decides whether a
/// non-converged result is usable.
///
/// ```
/// use magfix_fit::lm::{solve, LeastSquaresProblem, LmOptions, Termination};
/// # use magfix_fit::FitError;
/// # use nalgebra::{DMatrix, DVector};
/// /// r = (10 (y − x²), 1 − x): Rosenbrock, which needs many iterations from (−1.2, 1).
/// struct Rosenbrock;
/// impl LeastSquaresProblem for Rosenbrock {
///     fn n_params(&self) -> usize { 2 }
///     fn n_residuals(&self) -> usize { 2 }
///     fn eval(&self, p: &DVector<f64>, r: &mut DVector<f64>, j: &mut DMatrix<f64>) -> Result<(), FitError> {
///         r[0] = 10.0 * (p[1] - p[0] * p[0]);
///         r[1] = 1.0 - p[0];
///         j[(0, 0)] = -20.0 * p[0]; j[(0, 1)] = 10.0;
///         j[(1, 0)] = -1.0;         j[(1, 1)] = 0.0;
///         Ok(())
///     }
/// }
/// let start = DVector::from_vec(vec![-1.2, 1.0]);
/// let short = solve(&Rosenbrock, start.clone(), &LmOptions { max_iterations: 2, ..LmOptions::default() })?;
/// assert_eq!(short.termination, Termination::MaxIterations);
/// assert!(!short.termination.is_converged());
/// assert!(solve(&Rosenbrock, start, &LmOptions::default())?.termination.is_converged());
/// # Ok::<(), FitError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Termination {
    /// A convergence test was met.
    Converged {
        /// Which test.
        criterion: Criterion,
    },
    /// `max_iterations` reached before any convergence test was met.
    MaxIterations,
    /// The damping reached `max_lambda` without an acceptable step: the
    /// cost cannot be reduced further at working precision.
    Stalled,
}

/// In words, as the summaries print it.
///
/// ```
/// use magfix_fit::lm::{Criterion, Termination};
/// assert_eq!(Termination::Converged { criterion: Criterion::Step }.to_string(), "converged: step below tolerance");
/// assert_eq!(Termination::MaxIterations.to_string(), "stopped: iteration limit reached");
/// ```
impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Termination::Converged { criterion } => match criterion {
                Criterion::ZeroResidual => "converged: zero residual",
                Criterion::Gradient => "converged: gradient below tolerance",
                Criterion::CostChange => "converged: cost change below tolerance",
                Criterion::Step => "converged: step below tolerance",
                Criterion::StepWithinSigma => {
                    "converged: step a small fraction of every parameter's σ"
                }
            },
            Termination::MaxIterations => "stopped: iteration limit reached",
            Termination::Stalled => "stopped: no step reduced the cost",
        })
    }
}

impl Termination {
    /// `true` for [`Termination::Converged`].
    ///
    /// ```
    /// # use magfix_fit::lm::Termination;
    /// assert!(!Termination::MaxIterations.is_converged());
    /// ```
    pub fn is_converged(&self) -> bool {
        matches!(self, Termination::Converged { .. })
    }
}

/// Result of [`solve`].
///
/// ```
/// use magfix_fit::lm::{solve, LeastSquaresProblem, LmOptions};
/// # use magfix_fit::FitError;
/// # use nalgebra::{DMatrix, DVector};
/// # struct Line;
/// # const X: [f64; 4] = [0.0, 1.0, 2.0, 3.0];
/// # const Y: [f64; 4] = [1.1, 2.9, 4.9, 7.1];
/// # impl LeastSquaresProblem for Line {
/// #     fn n_params(&self) -> usize { 2 }
/// #     fn n_residuals(&self) -> usize { 4 }
/// #     fn eval(&self, p: &DVector<f64>, r: &mut DVector<f64>, j: &mut DMatrix<f64>) -> Result<(), FitError> {
/// #         for i in 0..4 { r[i] = p[0] + p[1] * X[i] - Y[i]; j[(i, 0)] = 1.0; j[(i, 1)] = X[i]; }
/// #         Ok(())
/// #     }
/// # }
/// // Line fit y = a + b x to four points whose least-squares line is 1 + 2x
/// // with Σ r² = 0.04.
/// let rep = solve(&Line, DVector::from_vec(vec![0.0, 0.0]), &LmOptions::default())?;
/// assert!((rep.params[0] - 1.0).abs() < 1e-8 && (rep.params[1] - 2.0).abs() < 1e-8);
/// assert!((rep.cost - 0.02).abs() < 1e-10); // ½ Σ r²
/// assert_eq!(rep.n_residuals, 4);
/// // Covariance of the slope: s² (JᵀJ)⁻¹ with s² = 0.04 / (4 − 2), (JᵀJ)⁻¹₁₁ = 0.2.
/// let cov = rep.covariance.as_ref().map(|c| c[(1, 1)]);
/// let var_b = rep.residual_variance().zip(cov).map(|(s2, c)| s2 * c);
/// assert!(var_b.is_some_and(|v| (v - 0.004).abs() < 1e-9));
/// # Ok::<(), FitError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LmReport {
    /// Parameters at the end.
    pub params: DVector<f64>,
    /// Cost at `params`: **½ Σ rᵢ²** (half the sum of squares).
    pub cost: f64,
    /// Iterations done (accepted plus rejected steps).
    pub iterations: usize,
    /// Problem evaluations (normal-equation builds), including the first.
    pub evaluations: usize,
    /// Why the solver stopped.
    pub termination: Termination,
    /// `JᵀJ` at `params`.
    pub jtj: DMatrix<f64>,
    /// `(JᵀJ)⁻¹`, **not** scaled by the residual variance; `None` when
    /// `JᵀJ` is singular (reciprocal condition below 1e-14 or the Cholesky
    /// factorisation fails). Multiply by [`LmReport::residual_variance`] for
    /// the usual covariance estimate when the residuals are not whitened.
    pub covariance: Option<DMatrix<f64>>,
    /// Number of residuals `m` of the problem.
    pub n_residuals: usize,
}

impl LmReport {
    /// Residual variance `Σ rᵢ² / (m − n)`; `None` when `m ≤ n`.
    ///
    /// ```
    /// # use magfix_fit::lm::{LmReport, Termination, Criterion};
    /// # use nalgebra::{DMatrix, DVector};
    /// let rep = LmReport { params: DVector::zeros(1), cost: 2.0, iterations: 0, evaluations: 1,
    ///     termination: Termination::Converged { criterion: Criterion::Gradient },
    ///     jtj: DMatrix::identity(1, 1), covariance: None, n_residuals: 5 };
    /// assert_eq!(rep.residual_variance(), Some(1.0));
    /// ```
    pub fn residual_variance(&self) -> Option<f64> {
        let n = self.params.len();
        (self.n_residuals > n).then(|| 2.0 * self.cost / (self.n_residuals - n) as f64)
    }
}

/// `|δ_k| ≤ tol · σ_k` for every k, `σ_k² = s2 [(JᵀJ)⁻¹]_kk`; `false` when
/// `JᵀJ` is not positive definite (σ unknown).
fn step_within_sigma(jtj: &DMatrix<f64>, delta: &DVector<f64>, s2: f64, tol: f64) -> bool {
    let Some(chol) = jtj.clone().cholesky() else {
        return false;
    };
    let inv = chol.inverse();
    (0..delta.len()).all(|k| {
        let var = s2 * inv[(k, k)];
        var.is_finite() && var > 0.0 && delta[k] * delta[k] <= tol * tol * var
    })
}

/// `(A)⁻¹` for a symmetric positive semi-definite `A`; `None` when it is
/// singular to working precision (reciprocal condition < 1e-14).
pub(crate) fn spd_inverse(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n || !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eig = a.clone().symmetric_eigen();
    let max = eig.eigenvalues.iter().cloned().fold(0.0_f64, f64::max);
    let min = eig
        .eigenvalues
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    if max.is_nan() || max <= 0.0 || min.is_nan() || min <= 1e-14 * max {
        return None;
    }
    let inv = a.clone().cholesky()?.inverse();
    inv.iter().all(|v| v.is_finite()).then_some(inv)
}

/// Minimises `½ Σ rᵢ(p)²` from `p0` by Levenberg–Marquardt.
///
/// Errors: `p0` of the wrong length or not finite; the residuals or Jacobian
/// at `p0` not finite; an error returned by the problem. At a *trial* point a
/// non-finite cost or gradient is not an error: the step is rejected and the
/// damping increased. Not converging is not an error either: see
/// [`LmReport::termination`].
///
/// ```
/// use magfix_fit::lm::{solve, LeastSquaresProblem, LmOptions};
/// use magfix_fit::FitError;
/// use nalgebra::{DMatrix, DVector};
/// /// Straight line y = a + b t through three points.
/// struct Line;
/// impl LeastSquaresProblem for Line {
///     fn n_params(&self) -> usize { 2 }
///     fn n_residuals(&self) -> usize { 3 }
///     fn eval(&self, p: &DVector<f64>, r: &mut DVector<f64>, j: &mut DMatrix<f64>) -> Result<(), FitError> {
///         for (i, (t, y)) in [(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)].into_iter().enumerate() {
///             r[i] = p[0] + p[1] * t - y;
///             j[(i, 0)] = 1.0;
///             j[(i, 1)] = t;
///         }
///         Ok(())
///     }
/// }
/// let rep = solve(&Line, DVector::zeros(2), &LmOptions::default())?;
/// assert!((rep.params[0] - 1.0).abs() < 1e-9 && (rep.params[1] - 2.0).abs() < 1e-9);
/// assert!(rep.covariance.is_some());
/// # Ok::<(), FitError>(())
/// ```
pub fn solve(
    problem: &impl LeastSquaresProblem,
    p0: DVector<f64>,
    opts: &LmOptions,
) -> Result<LmReport, FitError> {
    let n = problem.n_params();
    let m = problem.n_residuals();
    if n == 0 {
        return Err(FitError::InvalidInput(
            "least-squares problem has no parameters".into(),
        ));
    }
    if m == 0 {
        return Err(FitError::InvalidInput(
            "least-squares problem has no residuals".into(),
        ));
    }
    if p0.len() != n {
        return Err(FitError::Dimension {
            what: "initial parameters".into(),
            expected: n,
            got: p0.len(),
        });
    }
    if !p0.iter().all(|v| v.is_finite()) {
        return Err(FitError::NonFinite {
            what: "initial parameters".into(),
        });
    }
    let valid = |x: f64| x.is_finite() && x >= 0.0;
    let options_ok = valid(opts.ftol)
        && valid(opts.xtol)
        && valid(opts.sigma_tol)
        && valid(opts.gtol)
        && opts.initial_lambda.is_finite()
        && opts.initial_lambda > 0.0
        && opts.max_lambda.is_finite()
        && opts.max_lambda > opts.initial_lambda;
    if !options_ok {
        return Err(FitError::InvalidInput(format!(
            "invalid LM options {opts:?}"
        )));
    }

    let mut p = p0;
    let mut jtj = DMatrix::zeros(n, n);
    let mut jtr = DVector::zeros(n);
    let mut ss = problem.normal_equations(&p, &mut jtj, &mut jtr)?;
    let mut evaluations = 1;
    if !ss.is_finite() || !jtj.iter().chain(jtr.iter()).all(|v| v.is_finite()) {
        return Err(FitError::NonFinite {
            what: "cost or gradient at the initial point".into(),
        });
    }

    // Marquardt scaling: running maximum of diag(JᵀJ), floored so that a
    // parameter with a zero column still gets a positive damping.
    let mut diag = DVector::from_fn(n, |k, _| jtj[(k, k)]);
    let floor = |d: &mut DVector<f64>| {
        let max = d.iter().cloned().fold(0.0_f64, f64::max);
        let f = if max > 0.0 { max * 1e-15 } else { 1.0 };
        d.iter_mut().for_each(|v| *v = v.max(f));
    };
    floor(&mut diag);

    let mut lambda = opts.initial_lambda;
    let mut nu = 2.0;
    let mut iterations = 0;
    let mut p_trial = p.clone();
    let mut jtj_trial = DMatrix::zeros(n, n);
    let mut jtr_trial = DVector::zeros(n);

    let gradient_converged = |jtj: &DMatrix<f64>, jtr: &DVector<f64>, ss: f64| {
        let rn = ss.sqrt();
        (0..n).all(|k| {
            let cn = jtj[(k, k)].max(0.0).sqrt();
            cn == 0.0 || jtr[k].abs() <= opts.gtol * rn * cn
        })
    };

    let termination = loop {
        if ss == 0.0 {
            break Termination::Converged {
                criterion: Criterion::ZeroResidual,
            };
        }
        if gradient_converged(&jtj, &jtr, ss) {
            break Termination::Converged {
                criterion: Criterion::Gradient,
            };
        }
        if iterations >= opts.max_iterations {
            break Termination::MaxIterations;
        }
        if lambda > opts.max_lambda {
            break Termination::Stalled;
        }
        iterations += 1;

        let mut a = jtj.clone();
        for k in 0..n {
            a[(k, k)] += lambda * diag[k];
        }
        let Some(chol) = a.cholesky() else {
            lambda *= nu;
            nu *= 2.0;
            continue;
        };
        let delta = chol.solve(&(-&jtr));
        // Predicted reduction of ½‖r‖²: −(gᵀδ + ½ δᵀ JᵀJ δ).
        let pred = -(jtr.dot(&delta) + 0.5 * delta.dot(&(&jtj * &delta)));
        p_trial.copy_from(&p);
        p_trial += &delta;

        let trial = if p_trial.iter().all(|v| v.is_finite()) {
            match problem.normal_equations(&p_trial, &mut jtj_trial, &mut jtr_trial) {
                Ok(s) => Some(s),
                Err(FitError::NonFinite { .. }) => None,
                Err(e) => return Err(e),
            }
        } else {
            None
        };
        evaluations += trial.is_some() as usize;
        let trial = trial.filter(|s| {
            s.is_finite()
                && jtj_trial
                    .iter()
                    .chain(jtr_trial.iter())
                    .all(|v| v.is_finite())
        });

        let cost = 0.5 * ss;
        let accepted = match trial {
            Some(ss_new) if pred > 0.0 && ss_new <= ss => {
                let actual = cost - 0.5 * ss_new;
                let rho = actual / pred;
                (rho > 1e-4 || actual == 0.0).then_some((ss_new, actual, rho))
            }
            _ => None,
        };
        match accepted {
            Some((ss_new, actual, rho)) => {
                let step_small = delta.norm() <= opts.xtol * (p.norm() + opts.xtol);
                let cost_small = actual <= opts.ftol * cost && pred <= opts.ftol * cost;
                std::mem::swap(&mut p, &mut p_trial);
                std::mem::swap(&mut jtj, &mut jtj_trial);
                std::mem::swap(&mut jtr, &mut jtr_trial);
                ss = ss_new;
                for k in 0..n {
                    diag[k] = diag[k].max(jtj[(k, k)]);
                }
                floor(&mut diag);
                lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                if cost_small {
                    break Termination::Converged {
                        criterion: Criterion::CostChange,
                    };
                }
                if step_small {
                    break Termination::Converged {
                        criterion: Criterion::Step,
                    };
                }
                if opts.sigma_tol > 0.0
                    && m > n
                    && step_within_sigma(&jtj, &delta, ss / (m - n) as f64, opts.sigma_tol)
                {
                    break Termination::Converged {
                        criterion: Criterion::StepWithinSigma,
                    };
                }
            }
            None => {
                lambda *= nu;
                nu *= 2.0;
            }
        }
    };

    let covariance = spd_inverse(&jtj);
    Ok(LmReport {
        params: p,
        cost: 0.5 * ss,
        iterations,
        evaluations,
        termination,
        jtj,
        covariance,
        n_residuals: m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rosenbrock;
    impl LeastSquaresProblem for Rosenbrock {
        fn n_params(&self) -> usize {
            2
        }
        fn n_residuals(&self) -> usize {
            2
        }
        fn eval(
            &self,
            p: &DVector<f64>,
            r: &mut DVector<f64>,
            j: &mut DMatrix<f64>,
        ) -> Result<(), FitError> {
            r[0] = 10.0 * (p[1] - p[0] * p[0]);
            r[1] = 1.0 - p[0];
            j[(0, 0)] = -20.0 * p[0];
            j[(0, 1)] = 10.0;
            j[(1, 0)] = -1.0;
            j[(1, 1)] = 0.0;
            Ok(())
        }
    }

    /// y = a + b t + c t² with a fixed, non-trivial residual pattern.
    struct Quadratic {
        t: Vec<f64>,
        y: Vec<f64>,
    }
    impl LeastSquaresProblem for Quadratic {
        fn n_params(&self) -> usize {
            3
        }
        fn n_residuals(&self) -> usize {
            self.t.len()
        }
        fn eval(
            &self,
            p: &DVector<f64>,
            r: &mut DVector<f64>,
            j: &mut DMatrix<f64>,
        ) -> Result<(), FitError> {
            for (i, (&t, &y)) in self.t.iter().zip(&self.y).enumerate() {
                r[i] = p[0] + p[1] * t + p[2] * t * t - y;
                j[(i, 0)] = 1.0;
                j[(i, 1)] = t;
                j[(i, 2)] = t * t;
            }
            Ok(())
        }
    }

    fn quadratic() -> Quadratic {
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.5 - 3.0).collect();
        // Deterministic "noise": a sine that is not in the model's span.
        let y = t
            .iter()
            .map(|&t| 2.0 - 0.5 * t + 0.25 * t * t + 0.1 * (3.7 * t).sin())
            .collect();
        Quadratic { t, y }
    }

    #[test]
    fn rosenbrock_converges_to_minimum() {
        for p0 in [[-1.2, 1.0], [2.0, -2.0], [0.0, 0.0], [10.0, 10.0]] {
            let rep = solve(
                &Rosenbrock,
                DVector::from_row_slice(&p0),
                &LmOptions::default(),
            )
            .unwrap();
            assert!(
                rep.termination.is_converged(),
                "{p0:?}: {:?}",
                rep.termination
            );
            // The minimum is exact (zero residual) and well conditioned
            // (cond(JᵀJ) ≈ 2.5e3 at (1,1)): 1e-8 is ~1e4 × machine epsilon
            // amplified by the condition number, with room to spare.
            assert!((rep.params[0] - 1.0).abs() < 1e-8, "{p0:?}: {}", rep.params);
            assert!((rep.params[1] - 1.0).abs() < 1e-8, "{p0:?}: {}", rep.params);
            assert!(rep.cost < 1e-20);
            assert!(rep.iterations < 100);
        }
    }

    #[test]
    fn linear_problem_matches_normal_equations() {
        let q = quadratic();
        let m = q.t.len();
        let a = DMatrix::from_fn(m, 3, |i, k| q.t[i].powi(k as i32));
        let y = DVector::from_row_slice(&q.y);
        let ata = a.transpose() * &a;
        let exact = ata.clone().cholesky().unwrap().solve(&(a.transpose() * &y));
        let rep = solve(&q, DVector::zeros(3), &LmOptions::default()).unwrap();
        assert!(rep.termination.is_converged());
        // Linear problem: one Gauss–Newton step is exact; LM's damping makes
        // it a few steps. Agreement to 1e-9 relative is far above the
        // cond(AᵀA)·ε ≈ 1e-12 floor and far below the 0.1 residual scale.
        for k in 0..3 {
            assert!((rep.params[k] - exact[k]).abs() < 1e-9 * (1.0 + exact[k].abs()));
        }
        let cov = rep.covariance.as_ref().unwrap();
        let inv = ata.try_inverse().unwrap();
        assert!((cov - &inv).norm() < 1e-9 * inv.norm());
        // Residual variance equals the closed-form Σr²/(m−n).
        let r = &a * &exact - &y;
        let var = r.norm_squared() / (m - 3) as f64;
        assert!((rep.residual_variance().unwrap() - var).abs() < 1e-9 * var);
    }

    #[test]
    fn non_finite_inputs_are_errors() {
        let q = quadratic();
        let e = solve(
            &q,
            DVector::from_vec(vec![f64::NAN, 0.0, 0.0]),
            &LmOptions::default(),
        );
        assert!(matches!(e, Err(FitError::NonFinite { .. })));
        let e = solve(&q, DVector::zeros(2), &LmOptions::default());
        assert!(matches!(e, Err(FitError::Dimension { .. })));
        let bad = Quadratic {
            t: vec![0.0, 1.0, f64::INFINITY],
            y: vec![0.0; 3],
        };
        assert!(matches!(
            solve(&bad, DVector::zeros(3), &LmOptions::default()),
            Err(FitError::NonFinite { .. })
        ));
        let opts = LmOptions {
            initial_lambda: f64::NAN,
            ..LmOptions::default()
        };
        assert!(matches!(
            solve(&q, DVector::zeros(3), &opts),
            Err(FitError::InvalidInput(_))
        ));
    }

    #[test]
    fn rank_deficient_gives_no_covariance() {
        // Two identical columns: p0 + p1 is determined, p0 − p1 is not.
        struct Dup;
        impl LeastSquaresProblem for Dup {
            fn n_params(&self) -> usize {
                2
            }
            fn n_residuals(&self) -> usize {
                3
            }
            fn eval(
                &self,
                p: &DVector<f64>,
                r: &mut DVector<f64>,
                j: &mut DMatrix<f64>,
            ) -> Result<(), FitError> {
                for i in 0..3 {
                    r[i] = p[0] + p[1] - i as f64;
                    j[(i, 0)] = 1.0;
                    j[(i, 1)] = 1.0;
                }
                Ok(())
            }
        }
        let rep = solve(&Dup, DVector::zeros(2), &LmOptions::default()).unwrap();
        assert!(rep.termination.is_converged());
        assert!(rep.covariance.is_none());
        // The determined combination is the mean of 0, 1, 2.
        assert!((rep.params[0] + rep.params[1] - 1.0).abs() < 1e-9);
    }

    #[test]
    fn trial_nan_is_rejected_not_fatal() {
        // r = sqrt(p) − 2 is NaN for p < 0: a big first step into p < 0 must
        // be rejected and retried, ending at p = 0.01.
        struct Sqrt;
        impl LeastSquaresProblem for Sqrt {
            fn n_params(&self) -> usize {
                1
            }
            fn n_residuals(&self) -> usize {
                1
            }
            fn eval(
                &self,
                p: &DVector<f64>,
                r: &mut DVector<f64>,
                j: &mut DMatrix<f64>,
            ) -> Result<(), FitError> {
                r[0] = p[0].sqrt() - 0.1;
                j[(0, 0)] = 0.5 / p[0].sqrt();
                Ok(())
            }
        }
        let rep = solve(&Sqrt, DVector::from_vec(vec![100.0]), &LmOptions::default()).unwrap();
        assert!(rep.termination.is_converged(), "{:?}", rep.termination);
        assert!((rep.params[0] - 0.01).abs() < 1e-10);
    }

    #[test]
    fn max_iterations_is_reported() {
        let opts = LmOptions {
            max_iterations: 2,
            ..LmOptions::default()
        };
        let rep = solve(&Rosenbrock, DVector::from_vec(vec![-1.2, 1.0]), &opts).unwrap();
        assert_eq!(rep.termination, Termination::MaxIterations);
        assert_eq!(rep.iterations, 2);
    }

    /// `y = a·exp(b·x)` with deterministic pseudo-noise of known spread.
    struct Exponential {
        x: Vec<f64>,
        y: Vec<f64>,
    }
    impl LeastSquaresProblem for Exponential {
        fn n_params(&self) -> usize {
            2
        }
        fn n_residuals(&self) -> usize {
            self.x.len()
        }
        fn eval(
            &self,
            p: &DVector<f64>,
            r: &mut DVector<f64>,
            j: &mut DMatrix<f64>,
        ) -> Result<(), FitError> {
            for (i, (&x, &y)) in self.x.iter().zip(&self.y).enumerate() {
                let e = (p[1] * x).exp();
                r[i] = p[0] * e - y;
                j[(i, 0)] = e;
                j[(i, 1)] = p[0] * x * e;
            }
            Ok(())
        }
    }

    fn exponential(noise: f64) -> Exponential {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let x: Vec<f64> = (0..400).map(|i| i as f64 / 100.0).collect();
        let y = x
            .iter()
            .map(|&x| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                3.0 * (-0.7 * x).exp() + noise * u
            })
            .collect();
        Exponential { x, y }
    }

    #[test]
    fn sigma_tol_stops_within_a_fraction_of_sigma() {
        let problem = exponential(0.05);
        let start = DVector::from_vec(vec![1.0, 0.0]);
        let exact = solve(&problem, start.clone(), &LmOptions::default()).unwrap();
        let opts = LmOptions {
            sigma_tol: 1e-3,
            ..LmOptions::default()
        };
        let rep = solve(&problem, start, &opts).unwrap();
        assert_eq!(
            rep.termination,
            Termination::Converged {
                criterion: Criterion::StepWithinSigma
            }
        );
        assert!(
            rep.iterations < exact.iterations,
            "{} vs {}",
            rep.iterations,
            exact.iterations
        );
        let cov = exact.covariance.as_ref().unwrap() * exact.residual_variance().unwrap();
        for k in 0..2 {
            let sigma = cov[(k, k)].sqrt();
            // The last step was ≤ 0.001 σ; near the minimum Gauss–Newton
            // contracts the error by well over 2 per step on this
            // small-residual problem, so what is left is below the last
            // step: ≤ 0.001 σ.
            let off = (rep.params[k] - exact.params[k]).abs();
            assert!(off <= 1e-3 * sigma, "parameter {k}: {off:e} vs σ {sigma:e}");
        }
    }

    #[test]
    fn sigma_tol_never_fires_on_exact_data() {
        // No noise: σ is 0, so only the classic tolerances can end the run.
        let problem = exponential(0.0);
        let opts = LmOptions {
            sigma_tol: 1e-3,
            ..LmOptions::default()
        };
        let rep = solve(&problem, DVector::from_vec(vec![1.0, 0.0]), &opts).unwrap();
        assert!(rep.termination.is_converged());
        assert_ne!(
            rep.termination,
            Termination::Converged {
                criterion: Criterion::StepWithinSigma
            }
        );
        assert!((rep.params[0] - 3.0).abs() < 1e-9 && (rep.params[1] + 0.7).abs() < 1e-9);
    }

    #[test]
    fn negative_sigma_tol_is_invalid() {
        let opts = LmOptions {
            sigma_tol: -1.0,
            ..LmOptions::default()
        };
        let e = solve(&exponential(0.0), DVector::from_vec(vec![1.0, 0.0]), &opts);
        assert!(matches!(e, Err(FitError::InvalidInput(_))), "{e:?}");
    }
}
