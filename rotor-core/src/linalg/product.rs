//! Matrix products for the solvers, through the `gemm` crate.
//!
//! Why not nalgebra's own `gemm` (matrixmultiply): at the sizes of this
//! project (80x80 to 160x160, the closed loop and its Van Loan block) the
//! `gemm` crate's AVX/FMA kernels ran an 80x80 product in 49 us against
//! matrixmultiply's 75 us and OpenBLAS's 68 us on the same machine, and the
//! products are two thirds of `expm`. It also takes any pair of strides for
//! every size, where nalgebra's fallback for dimensions <= 5 mishandled a
//! non-unit row stride (memory corruption seen at n = 19 in the blocked LU).
//!
//! Every product is serial: the callers run one per core already (campaign
//! cases, FMU instances), and a result must not depend on a thread count.

use nalgebra::{DMatrix, Dyn, Matrix, MatrixView, RawStorage, RawStorageMut};

/// A view with arbitrary row and column strides.
pub(crate) type StridedView<'a> = MatrixView<'a, f64, Dyn, Dyn, Dyn, Dyn>;

/// `C = alpha A B + beta C` (nalgebra's `gemm` argument order); with
/// `beta == 0` the old `C` is not read, so it may hold anything, NaN included.
///
/// Panics if the shapes do not chain: that is a programming error in this
/// crate, never reachable from user input.
pub(crate) fn gemm<SC, SA, SB>(
    c: &mut Matrix<f64, Dyn, Dyn, SC>,
    alpha: f64,
    a: &Matrix<f64, Dyn, Dyn, SA>,
    b: &Matrix<f64, Dyn, Dyn, SB>,
    beta: f64,
) where
    SC: RawStorageMut<f64, Dyn, Dyn>,
    SA: RawStorage<f64, Dyn, Dyn>,
    SB: RawStorage<f64, Dyn, Dyn>,
{
    let (m, k) = a.shape();
    let n = b.ncols();
    assert!(
        b.nrows() == k && c.shape() == (m, n),
        "gemm: shapes {:?} x {:?} -> {:?}",
        a.shape(),
        b.shape(),
        c.shape()
    );
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        // the product is zero; `gemm` would scale by `beta` anyway, but do
        // not hand it empty operands
        if beta == 0.0 {
            c.fill(0.0);
        } else {
            c.iter_mut().for_each(|x| *x *= beta);
        }
        return;
    }
    let st = |s: (usize, usize)| (s.0 as isize, s.1 as isize);
    let ((c_rs, c_cs), (a_rs, a_cs), (b_rs, b_cs)) =
        (st(c.strides()), st(a.strides()), st(b.strides()));
    // SAFETY: the three pointers come from live nalgebra storages whose
    // shapes and strides were just read, so every element the kernel visits,
    // (i * rs + j * cs) for i < rows and j < cols, lies inside its storage.
    // `c` is borrowed mutably while `a` and `b` are shared borrows, so the
    // destination cannot overlap an operand.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            c_cs,
            c_rs,
            beta != 0.0,
            a.as_ptr(),
            a_cs,
            a_rs,
            b.as_ptr(),
            b_cs,
            b_rs,
            beta,
            alpha,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// `C = A * B`.
pub(crate) fn mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut c = DMatrix::zeros(a.nrows(), b.ncols());
    gemm(&mut c, 1.0, a, b, 0.0);
    c
}

/// Transposed view of a column-major matrix without copying (strides swapped).
pub(crate) fn tview(a: &DMatrix<f64>) -> StridedView<'_> {
    let (r, c) = a.shape();
    // element (i, j) of the view is a[(j, i)] = data[j + i * r]
    StridedView::from_slice_with_strides_generic(a.as_slice(), Dyn(c), Dyn(r), Dyn(r), Dyn(1))
}

/// `A * B^T`.
pub(crate) fn mul_nt(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut c = DMatrix::zeros(a.nrows(), b.nrows());
    gemm(&mut c, 1.0, a, &tview(b), 0.0);
    c
}

/// `A^T * B`.
pub(crate) fn mul_tn(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut c = DMatrix::zeros(a.ncols(), b.ncols());
    gemm(&mut c, 1.0, &tview(a), b, 0.0);
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(a.nrows(), b.ncols(), |i, j| {
            (0..a.ncols()).map(|l| a[(i, l)] * b[(l, j)]).sum()
        })
    }

    fn filled(r: usize, c: usize, seed: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |i, j| {
            ((i * 31 + j * 17 + seed * 7) % 23) as f64 / 23.0 - 0.45
        })
    }

    /// Every small shape (the kernels' edge cases) and the blocked sizes,
    /// plain, transposed and strided sub-views, against the triple loop.
    #[test]
    fn products_match_the_triple_loop_for_every_shape_and_stride() {
        let dims = [0usize, 1, 2, 3, 4, 5, 6, 7, 9, 16, 19, 33, 80];
        for &m in &dims {
            for &k in &dims {
                for &n in &[0usize, 1, 3, 5, 6, 19, 80] {
                    let a = filled(m, k, 1);
                    let b = filled(k, n, 2);
                    let want = naive(&a, &b);
                    let tol = 1e-13 * (k.max(1) as f64);
                    assert!((mul(&a, &b) - &want).abs().max() <= tol, "mul {m}x{k}x{n}");
                    let at = a.transpose();
                    assert!(
                        (mul_tn(&at, &b) - &want).abs().max() <= tol,
                        "mul_tn {m}x{k}x{n}"
                    );
                    let bt = b.transpose();
                    assert!(
                        (mul_nt(&a, &bt) - &want).abs().max() <= tol,
                        "mul_nt {m}x{k}x{n}"
                    );
                    // alpha, beta and a destination that is a strided view
                    // into a larger buffer whose other entries must not move
                    let mut big = filled(m + 3, 2 * n + 1, 3);
                    let before = big.clone();
                    let old = DMatrix::from_fn(m, n, |i, j| before[(i + 1, 2 * j)]);
                    {
                        let ld = 2 * (m + 3);
                        let mut v = nalgebra::MatrixViewMut::<f64, Dyn, Dyn, Dyn, Dyn>::from_slice_with_strides_generic(
                            &mut big.as_mut_slice()[1..], Dyn(m), Dyn(n), Dyn(1), Dyn(ld),
                        );
                        gemm(&mut v, -2.0, &a, &b, 0.5);
                    }
                    for i in 0..m + 3 {
                        for j in 0..2 * n + 1 {
                            let inside = (1..=m).contains(&i) && j % 2 == 0 && j / 2 < n;
                            if inside {
                                let w = -2.0 * want[(i - 1, j / 2)] + 0.5 * old[(i - 1, j / 2)];
                                assert!(
                                    (big[(i, j)] - w).abs() <= 2.0 * tol,
                                    "view {m}x{k}x{n} at ({i},{j})"
                                );
                            } else {
                                assert_eq!(
                                    big[(i, j)],
                                    before[(i, j)],
                                    "outside {m}x{k}x{n} at ({i},{j})"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn beta_zero_ignores_nan_in_the_destination() {
        let a = filled(7, 6, 1);
        let b = filled(6, 9, 2);
        let mut c = DMatrix::from_element(7, 9, f64::NAN);
        gemm(&mut c, 1.0, &a, &b, 0.0);
        assert!((c - naive(&a, &b)).abs().max() <= 1e-13);
    }
}
