//! Stationary correlations predicted by the Ljapunov equation (Eq. 20-21):
//! the oracle that simulated and measured correlations are checked against.
//!
//! Convention of the paper: `R_ab(tau) = E{a(t) b(t + tau)}`. For a state
//! `x` with stationary covariance `P` and `x' = A x + noise`, this gives
//! `R_xx(tau) = P e^{A^T tau}` for `tau >= 0`.

use crate::error::Result;
use crate::linalg::{expm, solve_continuous_lyapunov, solve_discrete_lyapunov};
use nalgebra::DMatrix;

/// Stationary covariance `P` of `x' = A x + w`, `E[w w^T] = Q delta`:
/// `A P + P A^T + Q = 0` (Eq. 21 with `Q = B_f W B_f^T`).
///
/// The solver balances `A` first ([`crate::linalg::balance`]): the rotor's
/// state mixes metres and radians with mass-normalised stiffnesses up to
/// 1e11 1/s^2 while the slowest pole is a few 1/s, and without balancing
/// the solution carries only ~5 correct digits.
pub fn stationary_covariance(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    // Eq. (21)
    solve_continuous_lyapunov(a, q)
}

/// Stationary covariance of `z_{k+1} = F z_k + e_k`, `E[e e^T] = Q`
/// (balanced like [`stationary_covariance`]).
pub fn stationary_covariance_discrete(f: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    solve_discrete_lyapunov(f, q)
}

/// Output correlations `R_yy(tau_j) = C P (e^{A^T dtau})^j C^T` for lags
/// `j = 0..n_lags` spaced `dtau` apart (continuous system).
pub fn output_correlations(
    p: &DMatrix<f64>,
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    dtau: f64,
    n_lags: usize,
) -> Vec<DMatrix<f64>> {
    let step = expm(&(a.transpose() * dtau));
    lagged(p, &step, c, n_lags)
}

/// Output correlations of a discrete system at lags of `j` samples.
pub fn output_correlations_discrete(
    p: &DMatrix<f64>,
    f: &DMatrix<f64>,
    c: &DMatrix<f64>,
    n_lags: usize,
) -> Vec<DMatrix<f64>> {
    lagged(p, &f.transpose(), c, n_lags)
}

fn lagged(
    p: &DMatrix<f64>,
    step_t: &DMatrix<f64>,
    c: &DMatrix<f64>,
    n_lags: usize,
) -> Vec<DMatrix<f64>> {
    let mut out = Vec::with_capacity(n_lags + 1);
    // Carry C P (step^T)^j, then multiply C^T on the right.
    let mut cp = c * p;
    let ct = c.transpose();
    for j in 0..=n_lags {
        if j > 0 {
            cp = &cp * step_t;
        }
        out.push(&cp * &ct);
    }
    out
}

/// Standard error of the biased sample estimate of `R_ab(lag)` from `n`
/// samples of a stationary Gaussian process (Bartlett 1946):
/// `var = (1/n) sum_k [R_aa(k) R_bb(k) + R_ab(k + lag) R_ba(k - lag)]`,
/// with the sum running over the lags the model provides (`r[j]` is the
/// output correlation matrix at lag `j`; `R(-j) = R(j)^T`).
pub fn correlation_standard_error(
    r: &[DMatrix<f64>],
    a: usize,
    b: usize,
    lag: usize,
    n: usize,
) -> f64 {
    let at = |k: isize, i: usize, j: usize| -> f64 {
        let m = k.unsigned_abs();
        if m >= r.len() {
            return 0.0;
        }
        if k >= 0 {
            r[m][(i, j)]
        } else {
            r[m][(j, i)]
        }
    };
    let kmax = r.len() as isize - 1;
    let lag = lag as isize;
    let mut s = 0.0;
    for k in -kmax..=kmax {
        s += at(k, a, a) * at(k, b, b) + at(k + lag, a, b) * at(k - lag, b, a);
    }
    (s / n as f64).max(0.0).sqrt()
}
