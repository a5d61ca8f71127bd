//! Continuous and discrete Ljapunov equations, Bartels-Stewart style:
//! exact power-of-two balancing (see `balance`: worth ~100x in accuracy on
//! graded rotor matrices), one real Schur decomposition, a quasi-triangular
//! back substitution, and two products back to the original coordinates.
//!
//! Sign convention (ours, not scipy's): the continuous equation is
//! `A X + X A^T + Q = 0` with `Q = B W B^T >= 0`, so `X` is the stationary
//! covariance of `x' = A x + B w`. scipy's `solve_continuous_lyapunov(a, q)`
//! solves `A X + X A^H = q`, i.e. ours is scipy's with `-q`.
//!
//! Why Schur for the discrete equation too (rather than Smith doubling): for
//! `Phi = e^{A h}` with small `h` the spectral radius is `1 - O(h)`; doubling
//! would need ~25 products of growing rounding error, while the Schur route
//! has a fixed cost, a backward-stable core, and reads the spectral radius
//! off the Schur form for the stability check. The Stein equation is then
//! mapped to a continuous one by the Cayley transform in Schur coordinates
//! (see `cayley_solve`), which avoids the cancellation of the direct
//! substitution as `h -> 0`; what remains is the conditioning of the data
//! `Phi` itself (`eps / (1 - rho)`).

use nalgebra::DMatrix;

use super::balance::{balance, scale_in, scale_out};
use super::dense::{solve, symmetrize};
use super::product::{mul, mul_nt, mul_tn};
use super::schur::real_schur;
use super::sylvester::{solve_schur_form, Kind};
use crate::error::{Result, RotorError};

/// Solves `A X + X A^T + Q = 0` for symmetric `X`. `Q` is taken as symmetric
/// (its symmetric part is used). Errors if `A` has an eigenvalue with real
/// part `>= 0` (no stationary covariance) or the Schur iteration fails.
pub fn solve_continuous_lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_dims("solve_continuous_lyapunov", a, q)?;
    let (ab, d) = balance(a);
    let sch = real_schur(&ab)?;
    if let Some(&(re, im)) = sch
        .eigenvalues()
        .iter()
        .find(|(re, _)| re.partial_cmp(&0.0) != Some(std::cmp::Ordering::Less))
    {
        return Err(RotorError::Numerical(format!(
            "continuous Ljapunov: A is not stable (eigenvalue {re:e} {im:+e}i has real part >= 0)"
        )));
    }
    let mut c = -mul_tn(&sch.u, &mul(&scale_in(q, &d), &sch.u));
    symmetrize(&mut c);
    let y = solve_schur_form(&sch.t, &sch.blocks(), &c, Kind::Continuous);
    back_transform(&sch.u, &y, &d, "continuous")
}

/// Solves `X = Phi X Phi^T + Q` for symmetric `X` (the stationary covariance
/// of `x_{k+1} = Phi x_k + w_k`, `E{w w^T} = Q`). Errors if the spectral
/// radius of `Phi` is `>= 1` or the Schur iteration fails.
pub fn solve_discrete_lyapunov(phi: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_dims("solve_discrete_lyapunov", phi, q)?;
    let (pb, d) = balance(phi);
    let sch = real_schur(&pb)?;
    let ev = sch.eigenvalues();
    let rho = ev.iter().map(|(re, im)| re.hypot(*im)).fold(0.0, f64::max);
    if rho.partial_cmp(&1.0) != Some(std::cmp::Ordering::Less) {
        return Err(RotorError::Numerical(format!(
            "discrete Ljapunov: Phi is not stable (spectral radius {rho} >= 1)"
        )));
    }
    let mut c = mul_tn(&sch.u, &mul(&scale_in(q, &d), &sch.u));
    symmetrize(&mut c);
    let blocks = sch.blocks();
    let min_dist_to_minus_one = ev
        .iter()
        .map(|(re, im)| (re + 1.0).hypot(*im))
        .fold(f64::INFINITY, f64::min);
    let y = if min_dist_to_minus_one >= CAYLEY_MIN_DIST {
        cayley_solve(&sch.t, &blocks, &c)?
    } else {
        solve_schur_form(&sch.t, &blocks, &c, Kind::Discrete)
    };
    back_transform(&sch.u, &y, &d, "discrete")
}

/// Relative residual of the continuous equation,
/// `||A X + X A^T + Q||_F / (2 ||A||_F ||X||_F + ||Q||_F)`: of order machine
/// epsilon for a backward-stable solve, whatever the conditioning.
pub fn lyapunov_residual(a: &DMatrix<f64>, x: &DMatrix<f64>, q: &DMatrix<f64>) -> f64 {
    let ax = mul(a, x);
    let r = &ax + ax.transpose() + q;
    let den = 2.0 * a.norm() * x.norm() + q.norm();
    if den == 0.0 {
        0.0
    } else {
        r.norm() / den
    }
}

/// Relative residual of the discrete equation,
/// `||Phi X Phi^T + Q - X||_F / (||Phi||_F^2 ||X||_F + ||Q||_F + ||X||_F)`.
pub fn discrete_lyapunov_residual(phi: &DMatrix<f64>, x: &DMatrix<f64>, q: &DMatrix<f64>) -> f64 {
    let r = mul_nt(&mul(phi, x), phi) + q - x;
    let den = phi.norm().powi(2) * x.norm() + q.norm() + x.norm();
    if den == 0.0 {
        0.0
    } else {
        r.norm() / den
    }
}

/// Eigenvalues of `Phi` closer than this to -1 make the Cayley transform
/// `(T + I)^{-1}` lose more than it gains; the direct Stein substitution is
/// then used (such eigenvalues only occur for modes turning > 2 rad a step).
const CAYLEY_MIN_DIST: f64 = 0.5;

/// Stein equation `Y = T Y T^T + C` through the Cayley transform, in Schur
/// coordinates: with `W = T + I`, `T_c = W^{-1} (T - I)` is quasi-triangular
/// with the blocks of `T`, and `T_c Y + Y T_c^T + 2 W^{-1} C W^{-T} = 0`.
///
/// Why: for `Phi = e^{A h}` with small `h` every eigenvalue is `1 - O(h)`,
/// and the direct substitution evaluates `Y - T Y T^T`, a difference of
/// nearly equal terms, losing `log10(1 / h)` digits (1e-9 instead of 1e-11
/// at `h = 1e-5` on a 100 rad/s system). `T - I` is formed once, exactly in
/// the diagonal (Sterbenz), and the continuous solve has no such cancellation.
fn cayley_solve(
    t: &DMatrix<f64>,
    blocks: &[(usize, usize)],
    c: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let n = t.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let w = t + &id;
    let mut rhs = DMatrix::zeros(n, 2 * n);
    rhs.columns_mut(0, n).copy_from(&(t - &id));
    rhs.columns_mut(n, n).copy_from(c);
    let sol = solve(&w, &rhs)?;
    let mut tc = sol.columns(0, n).clone_owned();
    // exact quasi-triangular structure (the solve keeps it up to rounding zeros)
    let mut in_block = vec![false; n];
    for &(i, size) in blocks {
        if size == 2 {
            in_block[i] = true;
        }
    }
    for j in 0..n {
        for i in j + 1..n {
            if !(i == j + 1 && in_block[j]) {
                tc[(i, j)] = 0.0;
            }
        }
    }
    let z = sol.columns(n, n).clone_owned(); // W^{-1} C
    let mut cc = solve(&w, &z.transpose())?.transpose() * -2.0; // -2 W^{-1} C W^{-T}
    symmetrize(&mut cc);
    Ok(solve_schur_form(&tc, blocks, &cc, Kind::Continuous))
}

fn back_transform(
    u: &DMatrix<f64>,
    y: &DMatrix<f64>,
    d: &[f64],
    which: &str,
) -> Result<DMatrix<f64>> {
    let mut x = mul_nt(&mul(u, y), u);
    symmetrize(&mut x);
    let x = scale_out(&x, d);
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(RotorError::Numerical(format!(
            "{which} Ljapunov: solution is not finite (A too close to unstable)"
        )))
    }
}

fn check_dims(what: &str, a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<()> {
    if !a.is_square() || q.shape() != a.shape() {
        return Err(RotorError::Numerical(format!(
            "{what}: need square matrices of equal size, got {:?} and {:?}",
            a.shape(),
            q.shape()
        )));
    }
    Ok(())
}
