//! Dense linear algebra for the exact closed loop and the correlation
//! analysis: matrix exponential, Van Loan discretisation, continuous and
//! discrete Ljapunov equations, PSD factors for noise, lagged covariances.
//!
//! Everything is `DMatrix<f64>` and pure Rust (no LAPACK): the FMUs must
//! build without system libraries. The kernels are written for the model
//! sizes of this project (tens to a few hundred states): unblocked where
//! that is fastest, with the O(n^3) bulk routed through one product kernel
//! (`product.rs`, the `gemm` crate). Sign convention for Ljapunov: `A X + X A^T + Q = 0`.
//!
//! Rotor state matrices are graded (`||A||_1 ~ omega_max^2`, spectrum
//! `~ omega_max`), so `expm`, the Ljapunov solvers and the lag recursion all
//! balance first with an exact diagonal power-of-two similarity.

pub mod balance;
mod cholesky;
mod dense;
mod expm;
mod hessenberg;
mod lagged;
mod lanv2;
mod lyapunov;
mod product;
mod psd;
mod schur;
mod sylvester;
pub mod testsys;
mod vanloan;

pub use cholesky::{
    cholesky_in_nalgebra_order, cholesky_lower, cholesky_solve_in_place, solve_lower_in_place,
    solve_lower_transposed_in_place,
};
pub use dense::{dot, dot_in_nalgebra_order, gram_in_nalgebra_order};
pub use expm::expm;
pub use lagged::{lagged_covariance, lagged_covariances};
pub use lyapunov::{
    discrete_lyapunov_residual, lyapunov_residual, solve_continuous_lyapunov,
    solve_discrete_lyapunov,
};
pub use psd::psd_factor;
pub use schur::{real_schur, RealSchur};

/// Eigenvalues of a real matrix: balanced, then our real Schur form, which
/// ends with an error where nalgebra's `complex_eigenvalues` can cycle
/// forever (it did, on an unbalanced 120-state closed loop).
pub fn eigenvalues(
    a: &nalgebra::DMatrix<f64>,
) -> crate::error::Result<Vec<nalgebra::Complex<f64>>> {
    let (ab, _) = balance::balance(a);
    Ok(real_schur(&ab)?
        .eigenvalues()
        .into_iter()
        .map(|(re, im)| nalgebra::Complex::new(re, im))
        .collect())
}
pub use vanloan::{discretize, van_loan, zoh, Discretization};
