//! Exact discretisation of `x' = A x + B u + w` over a step `h` with Van
//! Loan's (1978) block-triangular exponentials: every integral of the form
//! `int_0^h e^{A s} (.) e^{A^T s} ds` is a block of one `expm`, so `Phi`,
//! the zero-order-hold input matrix `Gamma` and the noise covariance `Qd`
//! are exact to rounding for any step, stiff or not.
//!
//! The blocks `Q` and `B` are scaled by a power of two to the size of `A`
//! before the exponential and unscaled afterwards (exact, the integrals are
//! linear in them): a large `Q` would otherwise inflate the norm that picks
//! the number of squarings and cost accuracy in `Phi`.

use nalgebra::DMatrix;

use super::dense::{norm1, symmetrize};
use super::expm::expm;
use super::product::mul_tn;

/// `(Phi, Qd)` with `Phi = e^{A h}` and
/// `Qd = int_0^h e^{A s} Q e^{A^T s} ds` (covariance of the discrete noise
/// for white noise of intensity `Q`), from one `expm` of
/// `[[-A, Q], [0, A^T]] h`: its blocks are `F22 = Phi^T`, `F12 = Phi^{-1} Qd`.
/// `Qd` is symmetrised.
pub fn van_loan(a: &DMatrix<f64>, q: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    assert!(
        a.is_square() && q.shape() == (n, n),
        "van_loan: A and Q must be n x n"
    );
    let sq = pow2_balance(a, q);
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(-a * h));
    m.view_mut((0, n), (n, n)).copy_from(&(q * (h * sq)));
    m.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * h));
    let f = expm(&m);
    let f22 = f.view((n, n), (n, n)).clone_owned();
    let f12 = f.view((0, n), (n, n)).clone_owned();
    let phi = f22.transpose();
    let mut qd = mul_tn(&f22, &f12) / sq;
    symmetrize(&mut qd);
    (phi, qd)
}

/// `(Phi, Gamma)` for a zero-order hold: `Phi = e^{A h}`,
/// `Gamma = int_0^h e^{A s} ds B`, from one `expm` of `[[A, B], [0, 0]] h`.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let p = b.ncols();
    assert!(
        a.is_square() && b.nrows() == n,
        "zoh: A must be n x n and B n x p"
    );
    let sb = pow2_balance(a, b);
    let mut m = DMatrix::zeros(n + p, n + p);
    m.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    m.view_mut((0, n), (n, p)).copy_from(&(b * (h * sb)));
    let f = expm(&m);
    let phi = f.view((0, 0), (n, n)).clone_owned();
    let gamma = f.view((0, n), (n, p)).clone_owned() / sb;
    (phi, gamma)
}

/// Everything a sampled-data loop needs for one step `h`.
#[derive(Debug, Clone)]
pub struct Discretization {
    /// `e^{A h}`
    pub phi: DMatrix<f64>,
    /// `int_0^h e^{A s} ds B` (zero-order hold)
    pub gamma: DMatrix<f64>,
    /// `int_0^h e^{A s} Q e^{A^T s} ds` (symmetric)
    pub qd: DMatrix<f64>,
}

/// `Phi`, `Gamma` and `Qd` from a single `expm` of the 3-block matrix
/// `[[-A, 0, Q], [0, 0, B^T], [0, 0, A^T]] h` (sizes n, p, n). Its blocks are
/// `F33 = Phi^T`, `F23 = Gamma^T`, `F13 = Phi^{-1} Qd`: the path through the
/// middle block vanishes because the (1,2) block is zero.
pub fn discretize(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, h: f64) -> Discretization {
    let n = a.nrows();
    let p = b.ncols();
    assert!(
        a.is_square() && b.nrows() == n && q.shape() == (n, n),
        "discretize: dimension mismatch"
    );
    let sq = pow2_balance(a, q);
    let sb = pow2_balance(a, b);
    let k = 2 * n + p;
    let mut m = DMatrix::zeros(k, k);
    m.view_mut((0, 0), (n, n)).copy_from(&(-a * h));
    m.view_mut((0, n + p), (n, n)).copy_from(&(q * (h * sq)));
    m.view_mut((n, n + p), (p, n))
        .copy_from(&(b.transpose() * (h * sb)));
    m.view_mut((n + p, n + p), (n, n))
        .copy_from(&(a.transpose() * h));
    let f = expm(&m);
    let f33 = f.view((n + p, n + p), (n, n)).clone_owned();
    let f13 = f.view((0, n + p), (n, n)).clone_owned();
    let gamma = f.view((n, n + p), (p, n)).transpose() / sb;
    let mut qd = mul_tn(&f33, &f13) / sq;
    symmetrize(&mut qd);
    Discretization {
        phi: f33.transpose(),
        gamma,
        qd,
    }
}

/// Power of two `s` with `||s X||_1 ~ ||A||_1` (1 if either is zero).
fn pow2_balance(a: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let (na, nx) = (norm1(a), norm1(x));
    if na == 0.0 || nx == 0.0 || !na.is_finite() || !nx.is_finite() {
        return 1.0;
    }
    2f64.powi((na / nx).log2().round().clamp(-1000.0, 1000.0) as i32)
}
