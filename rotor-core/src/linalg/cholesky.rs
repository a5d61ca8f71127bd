//! Blocked Cholesky factorisation.
//!
//! Why not nalgebra's `cholesky()`: it is left-looking with one `axpy` per
//! pair of columns, memory-bound at a few GFLOP/s; the model-based
//! diagnosis factors the 4400 x 4400 covariance of its correlation features
//! (the default features of both planes) a few times per report, and
//! nalgebra's factorisation of half that size alone took 2 s. Right-looking in 64-column
//! panels, nearly all flops are the trailing update, which goes through the
//! shared product kernel on the lower triangle only.

use nalgebra::{DMatrix, Dyn};

use super::dense::dot_in_nalgebra_order;
use super::product::{gemm, StridedView};

/// Panel width: a 64-column panel of a few thousand rows stays in L2.
const NB: usize = 64;

/// The lower factor `L` of `A = L L^T`, reading only the lower triangle of
/// `A` (its upper triangle is assumed to mirror it), with zeros above the
/// diagonal; `None` if `A` is not positive definite in floating point (a
/// pivot not above zero, or not finite).
pub fn cholesky_lower(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .min(4);
    cholesky_lower_on(a, threads)
}

/// [`cholesky_lower`] with its large trailing updates on `threads` threads.
fn cholesky_lower_on(a: &DMatrix<f64>, threads: usize) -> Option<DMatrix<f64>> {
    assert!(a.is_square(), "cholesky_lower: matrix must be square");
    let n = a.nrows();
    let mut l = a.clone();
    let mut k = 0;
    while k < n {
        let kb = NB.min(n - k);
        let ke = k + kb;
        // The panel's columns, left-looking inside the panel: column j gets
        // the updates of columns k..j (those of columns before k came with
        // the trailing updates), then is scaled by its pivot.
        for j in k..ke {
            for p in k..j {
                let f = l[(j, p)];
                if f != 0.0 {
                    let (dst, src) = columns_pair(&mut l, j, p);
                    for (d, s) in dst[j..].iter_mut().zip(&src[j..]) {
                        *d -= s * f;
                    }
                }
            }
            let d = l[(j, j)];
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let s = d.sqrt();
            let col = &mut l.as_mut_slice()[j * n..(j + 1) * n];
            col[j] = s;
            for v in &mut col[j + 1..] {
                *v /= s;
            }
        }
        if ke < n {
            // A22 -= L21 L21^T, lower triangle, one block column at a time;
            // L21 is copied out because it shares storage with A22.
            let m = n - ke;
            let mut panel = vec![0.0; m * kb];
            for (c, dst) in panel.chunks_exact_mut(m).enumerate() {
                dst.copy_from_slice(&l.as_slice()[(k + c) * n + ke..(k + c + 1) * n]);
            }
            trailing_update(&mut l.as_mut_slice()[ke * n..], n, ke, &panel, kb, threads);
        }
        k = ke;
    }
    l.fill_upper_triangle(0.0, 1);
    Some(l)
}

/// A trailing matrix of at least this many rows has its block columns
/// updated on several threads (below it a thread costs more than it saves).
const PARALLEL_ROWS: usize = 512;

/// `A22 -= L21 L21^T` on the lower triangle of the columns `ke..n` (their
/// storage `cols`, column-major with `n` rows), `panel` holding rows `ke..n`
/// of the panel's `kb` columns. Each block column of width [`NB`] is one
/// product, the same on any thread, so the factor does not depend on the
/// number of threads; large trailing matrices share their block columns
/// among the cores (the 4400-feature covariance of the model-based
/// diagnosis is factored three times per report).
fn trailing_update(
    cols: &mut [f64],
    n: usize,
    ke: usize,
    panel: &[f64],
    kb: usize,
    threads: usize,
) {
    let m = n - ke;
    let blocks: Vec<(usize, &mut [f64])> = {
        let mut out = Vec::new();
        let mut rest = cols;
        let mut jb = ke;
        while jb < n {
            let w = NB.min(n - jb);
            let (this, tail) = rest.split_at_mut(w * n);
            out.push((jb, this));
            rest = tail;
            jb += w;
        }
        out
    };
    let update = |jb: usize, block: &mut [f64]| {
        let w = block.len() / n;
        let off = jb - ke;
        // rows jb..n of L21, and rows jb..jb+w of it transposed
        let lhs = StridedView::from_slice_with_strides_generic(
            &panel[off..],
            Dyn(n - jb),
            Dyn(kb),
            Dyn(1),
            Dyn(m),
        );
        let rhs = StridedView::from_slice_with_strides_generic(
            &panel[off..],
            Dyn(kb),
            Dyn(w),
            Dyn(m),
            Dyn(1),
        );
        let mut c = nalgebra::DMatrixViewMut::from_slice_with_strides_mut(
            &mut block[jb..],
            n - jb,
            w,
            1,
            n,
        );
        gemm(&mut c, -1.0, &lhs, &rhs, 1.0);
    };
    if m < PARALLEL_ROWS || threads < 2 {
        for (jb, block) in blocks {
            update(jb, block);
        }
        return;
    }
    // Blocks dealt from the widest (first) down, to whichever thread is free.
    let workers = threads.min(blocks.len());
    let queue = std::sync::Mutex::new(blocks.into_iter());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let next = queue.lock().map(|mut q| q.next());
                match next {
                    Ok(Some((jb, block))) => update(jb, block),
                    _ => break,
                }
            });
        }
    });
}

/// The lower factor of `A = L L^T` with nalgebra's `cholesky()` sequence of
/// operations, bit for bit for finite data (a NaN's payload bits may differ, and
/// a NaN ends in `None` in both) (left-looking, `col_j -= l_jk col_k` per earlier
/// column, then the pivot's square root and a division), on slices; `None`
/// where nalgebra gives `None` (a pivot zero, negative or NaN). The upper
/// triangle is zero.
///
/// Why: the networks' Levenberg-Marquardt step factors `J^T J + mu I` (a few
/// hundred weights) once per trial step; nalgebra's generic strided column
/// updates took a fifth of a network's training, and the trained networks
/// must not move (their studies and shipped models are made with them).
pub fn cholesky_in_nalgebra_order(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    cholesky_in_nalgebra_order_with(a, update_column)
}

/// [`cholesky_in_nalgebra_order`] with `update` doing each column's update
/// (the AVX or the portable one).
fn cholesky_in_nalgebra_order_with(
    a: &DMatrix<f64>,
    update: fn(&mut DMatrix<f64>, usize, &[f64]),
) -> Option<DMatrix<f64>> {
    assert!(
        a.is_square(),
        "cholesky_in_nalgebra_order: matrix must be square"
    );
    let mut l = a.clone();
    let n = l.nrows();
    let mut factors = Vec::with_capacity(n);
    for j in 0..n {
        // -l_jk of the columns before j (row j, gathered once).
        factors.clear();
        factors.extend((0..j).map(|k| -l[(j, k)]));
        update(&mut l, j, &factors);
        let d = l[(j, j)];
        // nalgebra: a zero pivot, or one whose square root it cannot take.
        if d == 0.0 || d.is_nan() || d < 0.0 {
            return None;
        }
        let s = d.sqrt();
        let col = &mut l.as_mut_slice()[j * n..(j + 1) * n];
        col[j] = s;
        for v in &mut col[j + 1..] {
            *v /= s;
        }
    }
    l.fill_upper_triangle(0.0, 1);
    Some(l)
}

/// `l[j.., j] += sum_k factors[k] l[j.., k]`, the terms added one at a time
/// in order of `k` to each entry (nalgebra's sequence of `axpy`s).
fn update_column(l: &mut DMatrix<f64>, j: usize, factors: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { update_column_avx(l, j, factors) };
    }
    update_column_portable(l, j, factors)
}

fn update_column_portable(l: &mut DMatrix<f64>, j: usize, factors: &[f64]) {
    for (k, &f) in factors.iter().enumerate() {
        let (dst, src) = columns_pair(l, j, k);
        for (y, x) in dst[j..].iter_mut().zip(&src[j..]) {
            *y += f * x;
        }
    }
}

/// [`update_column_portable`] with up to thirty-two rows of column `j` held
/// in AVX registers while the columns before it stream past: each entry gets
/// the same additions in the same order (no FMA), so the same bits, with a
/// load and a store per row block instead of per column.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn update_column_avx(l: &mut DMatrix<f64>, j: usize, factors: &[f64]) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd,
        _mm256_storeu_pd,
    };
    let n = l.nrows();
    assert!(factors.len() == j && j < n, "update_column_avx: shapes");
    let (before, rest) = l.as_mut_slice().split_at_mut(j * n);
    let dst = &mut rest[..n];
    let mut i = j;
    // Thirty-two rows in eight registers (eight independent addition chains
    // keep both adders busy), then four at a time, then one.
    while i + 32 <= n {
        // SAFETY: rows i..i + 32 exist in column j and in every column k < j.
        unsafe {
            let y = dst.as_mut_ptr().add(i);
            let mut acc = [_mm256_setzero_pd(); 8];
            for (q, a) in acc.iter_mut().enumerate() {
                *a = _mm256_loadu_pd(y.add(4 * q));
            }
            for (k, &f) in factors.iter().enumerate() {
                let fv = _mm256_set1_pd(f);
                let x = before.as_ptr().add(k * n + i);
                for (q, a) in acc.iter_mut().enumerate() {
                    *a = _mm256_add_pd(*a, _mm256_mul_pd(fv, _mm256_loadu_pd(x.add(4 * q))));
                }
            }
            for (q, a) in acc.iter().enumerate() {
                _mm256_storeu_pd(y.add(4 * q), *a);
            }
        }
        i += 32;
    }
    while i + 4 <= n {
        // SAFETY: rows i..i + 4 exist in column j and in every column k < j.
        unsafe {
            let y = dst.as_mut_ptr().add(i);
            let mut a = _mm256_loadu_pd(y);
            for (k, &f) in factors.iter().enumerate() {
                let x = before.as_ptr().add(k * n + i);
                a = _mm256_add_pd(a, _mm256_mul_pd(_mm256_set1_pd(f), _mm256_loadu_pd(x)));
            }
            _mm256_storeu_pd(y, a);
        }
        i += 4;
    }
    for r in i..n {
        let mut y = dst[r];
        for (k, &f) in factors.iter().enumerate() {
            y += f * before[k * n + r];
        }
        dst[r] = y;
    }
}

/// Solves `L X = B` in place for a lower factor `L` (as [`cholesky_lower`]
/// gives it) and any number of right-hand sides.
///
/// Why not nalgebra's `solve_lower_triangular_mut`: it walks `L` once per
/// right-hand side through strided generic code; the 4400-feature covariance's
/// lower factor is 77 MB, so that is memory-bound many times over. Here `L` is
/// read once for all columns. Each column gets exactly nalgebra's sequence
/// of operations (divide by the pivot, then `b -= x_i L[i+1.., i]`), so the
/// result is bit-identical to it (tested): diagnoses made before do not move.
pub fn solve_lower_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let n = l.nrows();
    assert!(
        l.is_square() && b.nrows() == n,
        "solve_lower_in_place: shapes"
    );
    let ls = l.as_slice();
    let bs = b.as_mut_slice();
    for i in 0..n {
        let diag = ls[i * n + i];
        let below = &ls[i * n + i + 1..(i + 1) * n];
        for col in bs.chunks_exact_mut(n) {
            let coeff = col[i] / diag;
            col[i] = coeff;
            let neg = -coeff;
            for (y, x) in col[i + 1..].iter_mut().zip(below) {
                *y += neg * x;
            }
        }
    }
}

/// Solves `L^T X = B` in place (the second half of a Cholesky solve), with
/// nalgebra's order of operations, bit for bit: its 8-accumulator dot
/// product of `L[i+1.., i]` with the solved part, then `(b_i - dot) / L_ii`.
pub fn solve_lower_transposed_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let n = l.nrows();
    assert!(
        l.is_square() && b.nrows() == n,
        "solve_lower_transposed_in_place: shapes"
    );
    let ls = l.as_slice();
    let bs = b.as_mut_slice();
    for i in (0..n).rev() {
        let diag = ls[i * n + i];
        let below = &ls[i * n + i + 1..(i + 1) * n];
        for col in bs.chunks_exact_mut(n) {
            let dot = dot_in_nalgebra_order(below, &col[i + 1..]);
            col[i] = (col[i] - dot) / diag;
        }
    }
}

/// `Sigma^-1 B` for `Sigma = L L^T`, in place.
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    solve_lower_in_place(l, b);
    solve_lower_transposed_in_place(l, b);
}

/// Column `j` mutably and column `p < j` shared, of a column-major matrix.
fn columns_pair(l: &mut DMatrix<f64>, j: usize, p: usize) -> (&mut [f64], &[f64]) {
    let n = l.nrows();
    let (lo, hi) = l.as_mut_slice().split_at_mut(j * n);
    (&mut hi[..n], &lo[p * n..(p + 1) * n])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut x = seed;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let g = DMatrix::from_fn(n, n, |_, _| next());
        // well away from singular, but with a spread of scales
        &g * g.transpose()
            + DMatrix::from_fn(n, n, |i, j| {
                if i == j {
                    1e-2 * (1 + i % 7) as f64
                } else {
                    0.0
                }
            })
    }

    /// Against nalgebra's unblocked factorisation, for sizes around the
    /// panel width and a few panels, and `L L^T` against `A`.
    #[test]
    fn equals_the_unblocked_factor_and_reproduces_the_matrix() {
        for (n, seed) in [
            (1, 1),
            (2, 2),
            (5, 3),
            (63, 4),
            (64, 5),
            (65, 6),
            (130, 7),
            (300, 8),
        ] {
            let a = spd(n, seed);
            let l = cholesky_lower(&a).expect("positive definite");
            let want = a.clone().cholesky().expect("nalgebra").l();
            let scale = want.abs().max();
            let err = (&l - &want).abs().max() / scale;
            assert!(err < 1e-11, "n = {n}: factor differs by {err:e}");
            let rec = (&l * l.transpose() - &a).abs().max() / a.abs().max();
            assert!(rec < 1e-13, "n = {n}: L L^T - A = {rec:e}");
            assert!(
                (0..n).all(|j| (0..j).all(|i| l[(i, j)] == 0.0)),
                "n = {n}: upper triangle not zero"
            );
        }
    }

    /// Bit for bit nalgebra's triangular solves, for sizes around the dot
    /// product's unrolling (8) and several right-hand sides at once.
    #[test]
    fn triangular_solves_are_nalgebras_bit_for_bit() {
        for (n, seed) in [
            (1, 21),
            (7, 22),
            (8, 23),
            (9, 24),
            (17, 25),
            (130, 26),
            (301, 27),
        ] {
            let a = spd(n, seed);
            let l = cholesky_lower(&a).unwrap();
            let mut rhs = spd(n, seed + 100).columns(0, n.min(3)).into_owned();
            rhs[(0, 0)] = -0.0;
            let mut fwd = rhs.clone();
            solve_lower_in_place(&l, &mut fwd);
            let mut want = rhs.clone();
            assert!(l.solve_lower_triangular_mut(&mut want));
            let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fwd), bits(&want), "n = {n}: forward solve");
            let mut full = rhs.clone();
            cholesky_solve_in_place(&l, &mut full);
            let chol = nalgebra::Cholesky::pack_dirty(l.clone());
            assert_eq!(
                bits(&full),
                bits(&chol.solve(&rhs)),
                "n = {n}: Cholesky solve"
            );
            let res = (&a * &full - &rhs).abs().max();
            assert!(res < 1e-8 * a.abs().max(), "n = {n}: residual {res:e}");
        }
    }

    /// Bit for bit nalgebra's `cholesky()` (its lower triangle), for sizes
    /// around the vector widths, on the AVX and the portable column update,
    /// and `None` where nalgebra refuses.
    #[test]
    fn nalgebra_order_factor_is_nalgebras_bit_for_bit() {
        let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for (n, seed) in [
            (1, 31),
            (2, 32),
            (3, 39),
            (4, 40),
            (5, 42),
            (7, 33),
            (8, 34),
            (9, 35),
            (31, 43),
            (33, 36),
            (37, 44),
            (70, 45),
            (257, 37),
        ] {
            let a = spd(n, seed);
            let got = cholesky_in_nalgebra_order(&a).expect("positive definite");
            let want = a.clone().cholesky().expect("nalgebra").l();
            assert_eq!(bits(&got), bits(&want), "n = {n}");
            // The portable update, whatever this CPU has.
            let portable = cholesky_in_nalgebra_order_with(&a, update_column_portable)
                .expect("positive definite");
            assert_eq!(bits(&portable), bits(&want), "n = {n}, portable");
        }
        let refused = |a: &DMatrix<f64>| {
            (
                cholesky_in_nalgebra_order(a).is_none(),
                a.clone().cholesky().is_none(),
            )
        };
        // A pivot negative, zero, -0, NaN; an off-diagonal NaN; a 1 x 1 of each.
        for bad in [-1.0, 0.0, -0.0, f64::NAN] {
            let mut a = spd(40, 38);
            a[(20, 20)] = bad;
            assert_eq!(refused(&a), (true, true), "pivot {bad}");
            let one = DMatrix::from_element(1, 1, bad);
            assert_eq!(refused(&one), (true, true), "1 x 1 {bad}");
        }
        let mut a = spd(40, 46);
        a[(30, 10)] = f64::NAN;
        assert_eq!(refused(&a), (true, true), "off-diagonal NaN");
        // +inf and a subnormal pivot: nalgebra takes them; so does this.
        for v in [f64::INFINITY, 1e-310] {
            let one = DMatrix::from_element(1, 1, v);
            let got = cholesky_in_nalgebra_order(&one).expect("taken");
            let want = one.clone().cholesky().expect("nalgebra").l();
            assert_eq!(bits(&got), bits(&want), "1 x 1 {v}");
        }
    }

    /// The factor does not depend on the number of threads, bit for bit,
    /// for a matrix large enough that its trailing updates are shared.
    #[test]
    fn factor_is_the_same_on_any_number_of_threads() {
        let a = spd(PARALLEL_ROWS + 2 * NB + 37, 41);
        let one = cholesky_lower_on(&a, 1).expect("positive definite");
        let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for threads in [2, 3, 4] {
            let many = cholesky_lower_on(&a, threads).expect("positive definite");
            assert_eq!(bits(&many), bits(&one), "{threads} threads");
        }
        let rec = (&one * one.transpose() - &a).abs().max() / a.abs().max();
        assert!(rec < 1e-13, "L L^T - A = {rec:e}");
    }

    #[test]
    fn refuses_indefinite_and_non_finite_matrices() {
        let mut a = spd(100, 9);
        a[(70, 70)] = -1.0;
        assert!(cholesky_lower(&a).is_none());
        let mut b = spd(100, 10);
        b[(3, 3)] = f64::NAN;
        assert!(cholesky_lower(&b).is_none());
        // only the lower triangle is read
        let mut c = spd(80, 11);
        let l = cholesky_lower(&c).unwrap();
        c[(0, 79)] = 1e30;
        assert_eq!(cholesky_lower(&c).unwrap(), l);
    }
}
