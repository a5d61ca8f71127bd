//! Lagged (cross-)covariances of a stationary linear system.
//!
//! For `x' = A x + w` in steady state with covariance `P`, the state at
//! `t + tau` is `e^{A tau} x(t)` plus noise injected after `t`, which is
//! uncorrelated with `x(t)`. Hence, with the paper's convention
//! `R_ab(tau) = E{a(t) b(t + tau)}`,
//! `R(tau) = E{x(t) x(t + tau)^T} = P e^{A^T tau}` for `tau >= 0`
//! (and `R(-tau) = R(tau)^T`). Entry `(i, j)` is `E{x_i(t) x_j(t + tau)}`.

use nalgebra::DMatrix;

use super::balance::balance;
use super::expm::expm;
use super::product::{mul, mul_nt};

/// `E{x(t) x(t + tau)^T} = P e^{A^T tau}` for `tau >= 0`.
pub fn lagged_covariance(p: &DMatrix<f64>, a: &DMatrix<f64>, tau: f64) -> DMatrix<f64> {
    assert!(
        tau >= 0.0,
        "lagged_covariance: tau must be >= 0 (use R(-tau) = R(tau)^T)"
    );
    mul_nt(p, &expm(&(a * tau)))
}

/// `R(k dtau)` for `k = 0 .. count-1`, from one `expm`: `R_{k+1} = R_k E^T`
/// with `E = e^{A dtau}`.
///
/// The recursion runs in balanced coordinates (`E = D E~ D^{-1}`, powers of
/// two, so `R_k = (P D^{-1}) (E~^T)^k D` exactly): for a graded rotor matrix
/// `||E||` is ~1e4 while `||E~||` is ~1, and the rounding of repeated
/// products scales with the norm of the factor.
pub fn lagged_covariances(
    p: &DMatrix<f64>,
    a: &DMatrix<f64>,
    dtau: f64,
    count: usize,
) -> Vec<DMatrix<f64>> {
    assert!(dtau >= 0.0, "lagged_covariances: dtau must be >= 0");
    let n = a.nrows();
    let mut out = Vec::with_capacity(count);
    if count == 0 {
        return out;
    }
    let (ab, d) = balance(a);
    let et = expm(&(ab * dtau)).transpose();
    out.push(p.clone());
    let mut s = DMatrix::from_fn(n, n, |i, j| p[(i, j)] / d[j]);
    for _ in 1..count {
        s = mul(&s, &et);
        out.push(DMatrix::from_fn(n, n, |i, j| s[(i, j)] * d[j]));
    }
    out
}
