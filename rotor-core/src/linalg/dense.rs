//! Small dense kernels shared by the solvers in this module.
//!
//! Why not just nalgebra's LU: its factorisation and triangular solves are
//! unblocked and generic, so an 80x80 solve with 80 right-hand sides runs at
//! a third of the speed of a matrix product. Here the trailing updates go
//! through the shared product kernel (`product::gemm`), and the solve is
//! folded into the factorisation by carrying the right-hand side as extra
//! columns.

use nalgebra::{DMatrix, Dyn, MatrixViewMut};

use super::product::{gemm, StridedView};
type StridedViewMut<'a> = MatrixViewMut<'a, f64, Dyn, Dyn, Dyn, Dyn>;

use crate::error::{Result, RotorError};

/// Panel width of the blocked LU. 16 keeps the panels in L1 for n <= 300.
const NB: usize = 16;

/// Induced 1-norm (largest absolute column sum). Four columns at a time:
/// each sum is still the plain left-to-right one, but four independent add
/// chains run in parallel instead of one.
pub(crate) fn norm1(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    if n == 0 {
        return 0.0;
    }
    let mut best = 0.0f64;
    let mut quads = a.as_slice().chunks_exact(4 * n);
    for q in quads.by_ref() {
        let (c0, rest) = q.split_at(n);
        let (c1, rest) = rest.split_at(n);
        let (c2, c3) = rest.split_at(n);
        let mut s = [0.0f64; 4];
        for i in 0..n {
            s[0] += c0[i].abs();
            s[1] += c1[i].abs();
            s[2] += c2[i].abs();
            s[3] += c3[i].abs();
        }
        best = s.iter().fold(best, |m, &v| m.max(v));
    }
    for c in quads.remainder().chunks_exact(n) {
        best = best.max(c.iter().map(|x| x.abs()).sum::<f64>());
    }
    best
}

/// `(A + A^T) / 2` in place: the solvers' outputs are symmetric in exact
/// arithmetic, and downstream Cholesky/eigen factorisations expect exactly so.
pub(crate) fn symmetrize(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for j in 0..n {
        for i in 0..j {
            let m = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = m;
            a[(j, i)] = m;
        }
    }
}

/// Solves `A X = B` by LU with partial pivoting, blocked so that nearly all
/// flops are matrix products. Errors if a pivot is exactly zero or not finite.
pub(crate) fn solve(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    assert!(a.is_square() && b.nrows() == n, "solve: dimension mismatch");
    if n == 0 {
        return Ok(DMatrix::zeros(0, b.ncols()));
    }
    let mut w = Vec::with_capacity(n * (n + b.ncols()));
    w.extend_from_slice(a.as_slice());
    w.extend_from_slice(b.as_slice());
    solve_augmented(n, w)
}

/// `A X = B` from the column-major augmented buffer `[A | B]` (`n` rows),
/// for callers that can assemble it without an extra copy.
///
/// The right-hand side rides along as extra columns, so row swaps and the
/// forward substitution reach it through the same trailing `gemm`. Each
/// finished block row of `[U | Y]` is moved to a row-major buffer: the
/// triangular solves with the 16x16 diagonal blocks then run along rows of
/// length ~n (vectorised) instead of along 16-element column pieces, which
/// made the column-major version spend more time there than in the products.
/// The operation order per element is the textbook one (ascending `j` in the
/// forward, descending in the back substitution, true divisions by the
/// pivots), so the result does not depend on this layout.
pub(crate) fn solve_augmented(n: usize, mut w: Vec<f64>) -> Result<DMatrix<f64>> {
    assert!(
        n > 0 && w.len().is_multiple_of(n) && w.len() >= n * n,
        "solve: bad buffer"
    );
    let tot = w.len() / n;
    let m = tot - n;
    // r[i * tot + c]: row i of [U | Y] once its block row is finished
    let mut r = vec![0.0; n * tot];
    let mut piv = vec![0usize; n];
    let mut k = 0;
    while k < n {
        let kb = NB.min(n - k);
        let ke = k + kb;
        factor_panel(&mut w, n, k, ke, &mut piv)?;
        let (lo, hi) = w.split_at_mut(ke * n);
        let mt = tot - ke;
        // the panel's row swaps on the trailing columns, then rows k..ke out
        for (c, col) in hi.chunks_exact_mut(n).enumerate() {
            for (j, &p) in piv.iter().enumerate().take(ke).skip(k) {
                col.swap(j, p);
            }
            for i in 0..kb {
                r[(k + i) * tot + ke + c] = col[k + i];
            }
        }
        for c in k..ke {
            for i in 0..=(c - k) {
                r[(k + i) * tot + c] = lo[c * n + k + i];
            }
        }
        // U12 = L11^{-1} A12, one row update at a time
        for j in 0..kb {
            let (top, bot) = r.split_at_mut((k + j + 1) * tot);
            let rj = &top[(k + j) * tot + ke..];
            for i in j + 1..kb {
                let f = lo[(k + j) * n + k + i];
                if f != 0.0 {
                    let row = (i - j - 1) * tot;
                    axpy_neg(&mut bot[row + ke..row + tot], rj, f);
                }
            }
        }
        if ke < n && mt > 0 {
            // A22 -= L21 * U12
            let l21 = strided(lo, k * n + ke, (n - ke, kb), (1, n));
            let u12 = strided(&r, k * tot + ke, (kb, mt), (tot, 1));
            gemm_sub(&mut strided_mut(hi, ke, (n - ke, mt), (1, n)), &l21, &u12);
        }
        k = ke;
    }

    // Back substitution U X = Y on the rows of r, block rows from the bottom.
    let mut ucopy = vec![0.0; n * NB];
    let mut end = n;
    while end > 0 {
        let k = end.saturating_sub(NB);
        let kb = end - k;
        for j in (0..kb).rev() {
            let (top, bot) = r.split_at_mut((k + j) * tot);
            let d = bot[k + j];
            let xj = &mut bot[n..tot];
            for v in xj.iter_mut() {
                *v /= d;
            }
            let xj = &bot[n..tot];
            for i in 0..j {
                let f = top[(k + i) * tot + k + j];
                if f != 0.0 {
                    axpy_neg(&mut top[(k + i) * tot + n..(k + i + 1) * tot], xj, f);
                }
            }
        }
        if k > 0 {
            // Y[0..k] -= U[0..k, k..end] X[k..end]; the U block is copied out
            // because it shares rows with the Y being updated.
            for i in 0..k {
                ucopy[i * kb..(i + 1) * kb].copy_from_slice(&r[i * tot + k..i * tot + end]);
            }
            let u = strided(&ucopy, 0, (k, kb), (kb, 1));
            let (top, bot) = r.split_at_mut(k * tot);
            let xk = strided(bot, n, (kb, m), (tot, 1));
            gemm_sub(&mut strided_mut(top, n, (k, m), (tot, 1)), &u, &xk);
        }
        end = k;
    }
    Ok(DMatrix::from_fn(n, m, |i, j| r[i * tot + n + j]))
}

/// Unblocked LU with partial pivoting of the panel `w[k.., k..ke]`
/// (column-major, `n` rows); row swaps are applied inside the panel only.
fn factor_panel(w: &mut [f64], n: usize, k: usize, ke: usize, piv: &mut [usize]) -> Result<()> {
    for j in k..ke {
        let col = &w[j * n..(j + 1) * n];
        let mut p = j;
        let mut pmax = col[j].abs();
        for (i, v) in col.iter().enumerate().skip(j + 1) {
            if v.abs() > pmax {
                pmax = v.abs();
                p = i;
            }
        }
        if pmax == 0.0 || !pmax.is_finite() {
            return Err(RotorError::Numerical(format!(
                "solve: matrix is singular or not finite (pivot {j} of {n} is {pmax})"
            )));
        }
        piv[j] = p;
        if p != j {
            for c in k..ke {
                w.swap(c * n + j, c * n + p);
            }
        }
        let inv = 1.0 / w[j * n + j];
        for v in &mut w[j * n + j + 1..(j + 1) * n] {
            *v *= inv;
        }
        let (lo, hi) = w.split_at_mut((j + 1) * n);
        let lcol = &lo[j * n + j + 1..];
        for ccol in hi.chunks_exact_mut(n).take(ke - j - 1) {
            let f = ccol[j];
            if f != 0.0 {
                axpy_neg(&mut ccol[j + 1..], lcol, f);
            }
        }
    }
    Ok(())
}

/// `y -= f x` over the common length.
#[inline]
fn axpy_neg(y: &mut [f64], x: &[f64], f: f64) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi -= xi * f;
    }
}

/// `C -= A B` on strided views.
fn gemm_sub(c: &mut StridedViewMut<'_>, a: &StridedView<'_>, b: &StridedView<'_>) {
    gemm(c, -1.0, a, b, 1.0);
}

/// `(rows, cols)` view of `d[off..]` with `(row, column)` strides.
fn strided(d: &[f64], off: usize, shape: (usize, usize), st: (usize, usize)) -> StridedView<'_> {
    StridedView::from_slice_with_strides_generic(
        &d[off..],
        Dyn(shape.0),
        Dyn(shape.1),
        Dyn(st.0),
        Dyn(st.1),
    )
}

fn strided_mut(
    d: &mut [f64],
    off: usize,
    shape: (usize, usize),
    st: (usize, usize),
) -> StridedViewMut<'_> {
    StridedViewMut::from_slice_with_strides_generic(
        &mut d[off..],
        Dyn(shape.0),
        Dyn(shape.1),
        Dyn(st.0),
        Dyn(st.1),
    )
}

/// Lower estimate of `||B||_1` for `B = mats[0] * mats[1] * ...` without forming
/// the product: Hager's (1984) power method on the 1-norm (Higham's LAPACK
/// dlacon variant, t = 1). Used only to pick the expm scaling, where an
/// estimate within a small factor is all that matters.
pub(crate) fn norm1_est_product(mats: &[&DMatrix<f64>]) -> f64 {
    let n = mats[0].ncols();
    // matrix-vector products on slices with two reused buffers
    let mut buf = vec![0.0; n];
    let mut apply = |x: &nalgebra::DVector<f64>| {
        let mut y = x.clone();
        for m in mats.iter().rev() {
            buf.fill(0.0);
            for (col, &xj) in m.as_slice().chunks_exact(n).zip(y.iter()) {
                axpy_neg(&mut buf, col, -xj);
            }
            y.as_mut_slice().copy_from_slice(&buf);
        }
        y
    };
    let mut buf_t = vec![0.0; n];
    let mut apply_t = |x: &nalgebra::DVector<f64>| {
        let mut y = x.clone();
        for m in mats.iter() {
            for (bj, col) in buf_t.iter_mut().zip(m.as_slice().chunks_exact(n)) {
                *bj = dot(col, y.as_slice());
            }
            y.as_mut_slice().copy_from_slice(&buf_t);
        }
        y
    };
    let mut x = nalgebra::DVector::from_element(n, 1.0 / n as f64);
    let mut est = 0.0;
    let mut last_j = usize::MAX;
    for _ in 0..5 {
        let y = apply(&x);
        let e = y.iter().map(|v| v.abs()).sum::<f64>();
        if e <= est {
            break;
        }
        est = e;
        let xi = y.map(|v| if v >= 0.0 { 1.0 } else { -1.0 });
        let z = apply_t(&xi);
        let (j, zmax) = z
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |acc, (i, v)| {
                if v.abs() > acc.1 {
                    (i, v.abs())
                } else {
                    acc
                }
            });
        if zmax <= z.dot(&x) || j == last_j {
            break;
        }
        last_j = j;
        x.fill(0.0);
        x[j] = 1.0;
    }
    // Higham's alternative vector guards against the power method's worst cases.
    let alt = nalgebra::DVector::from_fn(n, |i, _| {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        s * (1.0 + i as f64 / (n.max(2) - 1) as f64)
    });
    let y = apply(&alt);
    let e2 = 2.0 * y.iter().map(|v| v.abs()).sum::<f64>() / (3.0 * n as f64);
    est.max(e2)
}

/// nalgebra's `dot` of two vectors (eight partial sums combined as
/// `res += a0 + a4; res += a1 + a5; ...`, then the tail), reproduced bit for
/// bit on slices: nalgebra's generic version walks strided views one
/// element at a time, several times slower, and results made with it
/// (studies, trained networks) must not move.
pub fn dot_in_nalgebra_order(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = a.len() / 8;
    for (ca, cb) in a.chunks_exact(8).zip(b.chunks_exact(8)) {
        for k in 0..8 {
            acc[k] += ca[k] * cb[k];
        }
    }
    let mut res = nalgebra_partial_sums(&acc);
    for k in chunks * 8..a.len() {
        res += a[k] * b[k];
    }
    res
}

/// nalgebra's combination of a dot product's eight partial sums
/// (`res += a0 + a4; res += a1 + a5; ...`), before the tail is added.
#[inline(always)]
fn nalgebra_partial_sums(acc: &[f64; 8]) -> f64 {
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    res
}

/// `M^T M`, every entry bit for bit nalgebra's `m.tr_mul(&m)` for finite data (the same dot
/// product of two columns, [`dot_in_nalgebra_order`]), each computed once and
/// mirrored.
///
/// Why: the networks' Levenberg-Marquardt forms `J^T J` of a 400 x 180
/// Jacobian at every iteration, thousands of times per training. Here four
/// columns are held while a fifth streams past them (a quarter of the loads
/// of one dot product at a time), and with AVX the same additions and
/// multiplications (no FMA) run four wide instead of two, so the trained
/// networks do not move.
pub fn gram_in_nalgebra_order(m: &DMatrix<f64>) -> DMatrix<f64> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { gram_avx(m) };
    }
    gram_portable(m)
}

/// [`gram_portable`] with its four-column dot products in AVX registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn gram_avx(m: &DMatrix<f64>) -> DMatrix<f64> {
    gram_with(m, |a, b| {
        // SAFETY: this function runs only where the CPU has AVX.
        unsafe { dots4_avx(a, b) }
    })
}

fn gram_portable(m: &DMatrix<f64>) -> DMatrix<f64> {
    gram_with(m, dots4_in_nalgebra_order)
}

/// The Gram matrix in blocks of four columns, `dots4` giving the four dot
/// products of a block with one column.
#[inline(always)]
fn gram_with(m: &DMatrix<f64>, dots4: impl Fn([&[f64]; 4], &[f64]) -> [f64; 4]) -> DMatrix<f64> {
    let (n, p) = m.shape();
    let col = |j: usize| &m.as_slice()[j * n..(j + 1) * n];
    let mut out = DMatrix::<f64>::zeros(p, p);
    let mut put = |i: usize, j: usize, v: f64| {
        out[(i, j)] = v;
        out[(j, i)] = v;
    };
    let mut j = 0;
    while j < p {
        let w = 4.min(p - j);
        // The block's own triangle, one dot product at a time.
        for jj in j..j + w {
            for i in jj..j + w {
                put(i, jj, dot_in_nalgebra_order(col(i), col(jj)));
            }
        }
        if w == 4 {
            for i in j + 4..p {
                let v = dots4([col(j), col(j + 1), col(j + 2), col(j + 3)], col(i));
                for (k, v) in v.into_iter().enumerate() {
                    put(i, j + k, v);
                }
            }
        }
        j += w;
    }
    out
}

/// [`dot_in_nalgebra_order`] of each of four vectors with `b`, in one pass
/// over `b`: each result bit for bit the single dot product (the same eight
/// partial sums per vector; `x * y` and `y * x` are the same number).
fn dots4_in_nalgebra_order(a: [&[f64]; 4], b: &[f64]) -> [f64; 4] {
    a.map(|v| dot_in_nalgebra_order(v, b))
}

/// [`dots4_in_nalgebra_order`] with each vector's eight partial sums in two
/// AVX registers (lanes 0-3 and 4-7): the same multiplications and
/// additions, in the same order, so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn dots4_avx(a: [&[f64]; 4], b: &[f64]) -> [f64; 4] {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let len = b.len();
    assert!(a.iter().all(|v| v.len() == len), "dots4_avx: lengths");
    let mut lo: [__m256d; 4] = [_mm256_setzero_pd(); 4];
    let mut hi: [__m256d; 4] = [_mm256_setzero_pd(); 4];
    let tail = len / 8 * 8;
    let mut o = 0;
    while o < tail {
        // SAFETY: o + 8 <= len for `b` and for every `a[m]` (lengths checked).
        unsafe {
            let bl = _mm256_loadu_pd(b.as_ptr().add(o));
            let bh = _mm256_loadu_pd(b.as_ptr().add(o + 4));
            for m in 0..4 {
                let p = a[m].as_ptr().add(o);
                lo[m] = _mm256_add_pd(lo[m], _mm256_mul_pd(_mm256_loadu_pd(p), bl));
                hi[m] = _mm256_add_pd(hi[m], _mm256_mul_pd(_mm256_loadu_pd(p.add(4)), bh));
            }
        }
        o += 8;
    }
    let mut out = [0.0; 4];
    for m in 0..4 {
        let mut acc = [0.0f64; 8];
        // SAFETY: `acc` holds eight f64.
        unsafe {
            _mm256_storeu_pd(acc.as_mut_ptr(), lo[m]);
            _mm256_storeu_pd(acc.as_mut_ptr().add(4), hi[m]);
        }
        let mut res = nalgebra_partial_sums(&acc);
        for k in tail..len {
            res += a[m][k] * b[k];
        }
        out[m] = res;
    }
    out
}

/// Dot product with eight independent accumulators: a plain `.sum()` is a
/// serial chain of dependent adds that the compiler may not reorder, four
/// times slower than this on the Schur and expm inner loops.
#[inline]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let mut acc = [0.0f64; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for k in 0..8 {
            acc[k] += a[k] * b[k];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]));
    for (a, b) in xr.iter().zip(yr) {
        s += a * b;
    }
    s
}

/// `|| |A|^p ||_1` exactly, as the largest entry of `1^T |A|^p`, for the
/// backward-error test of every Padé degree. `|A|` is formed once, and the
/// unscaled row vectors `1^T |A|^k` are kept, so that the tests for
/// p = 7, 11, 15, 19 in turn cost 19 matrix-vector products, not 52.
pub(crate) struct AbsPowers<'a> {
    a: &'a DMatrix<f64>,
    abs: Vec<f64>,
    /// `1^T |A|^k` for `k = self.k`
    v: Vec<f64>,
    k: usize,
    next: Vec<f64>,
}

impl<'a> AbsPowers<'a> {
    /// Nothing is allocated until the first norm is asked for.
    pub(crate) fn new(a: &'a DMatrix<f64>) -> Self {
        Self {
            a,
            abs: Vec::new(),
            v: Vec::new(),
            k: 0,
            next: Vec::new(),
        }
    }

    /// `|| |scale A|^p ||_1`. The scale is applied on the fly (not as
    /// `scale^p` at the end) so that large norms cannot overflow; only the
    /// unscaled sequence is kept (products with 1.0 are exact, so it is the
    /// same as a fresh computation).
    pub(crate) fn norm1(&mut self, p: usize, scale: f64) -> f64 {
        let n = self.a.nrows();
        if self.abs.is_empty() {
            self.abs = self.a.iter().map(|x| x.abs()).collect();
            self.v = vec![1.0; n];
            self.next = vec![0.0; n];
        }
        if scale != 1.0 {
            let mut v = vec![1.0; n];
            let mut next = vec![0.0; n];
            for _ in 0..p {
                for (nj, col) in next.iter_mut().zip(self.abs.chunks_exact(n)) {
                    *nj = scale * dot(col, &v);
                }
                std::mem::swap(&mut v, &mut next);
            }
            return v.into_iter().fold(0.0, f64::max);
        }
        if p < self.k {
            self.v.fill(1.0);
            self.k = 0;
        }
        while self.k < p {
            for (nj, col) in self.next.iter_mut().zip(self.abs.chunks_exact(n)) {
                *nj = dot(col, &self.v);
            }
            std::mem::swap(&mut self.v, &mut self.next);
            self.k += 1;
        }
        self.v.iter().copied().fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::testsys::{random_orthogonal, Rng};

    /// The Gram matrix is nalgebra's `tr_mul`, bit for bit, for lengths
    /// around the eight partial sums and widths around the four-column blocks.
    #[test]
    fn gram_is_nalgebras_tr_mul_bit_for_bit() {
        let mut x: u64 = 7;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (n, p) in [
            (0, 3),
            (0, 5),
            (1, 1),
            (3, 6),
            (7, 4),
            (7, 9),
            (8, 5),
            (9, 8),
            (37, 23),
            (100, 9),
            (400, 18),
        ] {
            let m = DMatrix::from_fn(n, p, |_, _| 1e3 * next());
            let got = gram_in_nalgebra_order(&m);
            let want = m.tr_mul(&m);
            let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "{n} x {p}");
            assert_eq!(bits(&gram_portable(&m)), bits(&want), "{n} x {p}, portable");
        }
    }

    #[test]
    fn solve_recovers_known_solution_for_every_block_shape() {
        // A = Q1 diag(1..2) Q2^T has cond 2, so X is recoverable to ~eps;
        // n runs over full and ragged last blocks (1..5 rows take the
        // non-gemm path of `gemm_sub`), m over 1, few and many columns.
        let mut rng = Rng::new(5);
        for n in (1..=40).chain([79, 80, 81, 97]) {
            let q1 = random_orthogonal(n, &mut rng);
            let q2 = random_orthogonal(n, &mut rng);
            let d = DMatrix::from_fn(n, n, |i, j| {
                if i == j {
                    1.0 + i as f64 / n as f64
                } else {
                    0.0
                }
            });
            let a = &q1 * d * q2.transpose();
            for m in [1, 3, n, n + 7] {
                let x = DMatrix::from_fn(n, m, |i, j| ((3 * i + 5 * j) % 7) as f64 - 3.0 + 0.25);
                let b = &a * &x;
                let got = solve(&a, &b).unwrap();
                let err = (&got - &x).norm() / x.norm();
                assert!(err < 1e-14, "n = {n}, m = {m}: rel err {err:e}");
            }
        }
    }

    #[test]
    fn solve_needs_pivoting_and_reports_singularity() {
        // zero diagonal: only row interchanges make the elimination possible
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 0.0, 3.0, 4.0, 1.0, 0.0]);
        let x = DMatrix::from_row_slice(3, 2, &[1.0, -2.0, 0.5, 3.0, -1.0, 0.25]);
        let got = solve(&a, &(&a * &x)).unwrap();
        assert!((&got - &x).norm() < 1e-15);
        let mut s = DMatrix::from_fn(20, 20, |i, j| (i + 2 * j) as f64);
        s.column_mut(17).fill(0.0);
        assert!(solve(&s, &DMatrix::identity(20, 20)).is_err());
    }
}
