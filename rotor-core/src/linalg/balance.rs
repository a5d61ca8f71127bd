//! Diagonal balancing `A -> D^{-1} A D` with `D` a diagonal of powers of two
//! (Parlett & Reinsch 1969, as in LAPACK dgebal with job 'S').
//!
//! Why: rotor state spaces mix positions and velocities, so `A` is graded
//! (`||A||_1 ~ omega_max^2`, spectrum `~ omega_max`). Backward-stable
//! algorithms make errors of size `eps ||A||`, which for a graded matrix are
//! huge compared with its small entries. Balancing is exact in binary
//! arithmetic and the Ljapunov equations transform covariantly
//! (`X = D X~ D`, `Q~ = D^{-1} Q D^{-1}`), so it costs nothing in accuracy and
//! on the reference rotor matrix it improves the covariance from ~1e-6 to
//! ~1e-8 relative error (scipy, which does not balance, gets 1e-6).

use nalgebra::DMatrix;

/// Balanced copy of `a` and the scaling `d` (so that `result = D^{-1} a D`).
///
/// The norms are summed exactly as nalgebra's `column(i).norm()` and
/// `row(i).norm()` do (eight accumulators down a column, a plain running sum
/// along a row), so the scaling decisions, and with them every balanced
/// solver's result, are those of the straightforward version. What is
/// cheaper: all row sums of a sweep come from one column-major pass, valid
/// until the sweep's first rescaling (which touches every row) and, in the
/// final sweeps that change little or nothing, for the whole sweep.
pub fn balance(a: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
    let n = a.nrows();
    assert!(a.is_square(), "balance: matrix must be square");
    let mut b = a.clone();
    let mut d = vec![1.0; n];
    const RADIX: f64 = 2.0;
    let big = 2f64.powi(500);
    let small = 2f64.powi(-500);
    let mut row_sq = vec![0.0; n];
    for _sweep in 0..200 {
        let mut changed = false;
        row_sq.fill(0.0);
        for col in b.as_slice().chunks_exact(n) {
            for (s, x) in row_sq.iter_mut().zip(col) {
                *s += x * x;
            }
        }
        for i in 0..n {
            let m = b.as_mut_slice();
            let c = col_sq(&m[i * n..(i + 1) * n]).sqrt();
            let r = if changed {
                m.iter().skip(i).step_by(n).fold(0.0, |s, x| s + x * x)
            } else {
                row_sq[i]
            }
            .sqrt();
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let s = c + r;
            let (mut c, mut r, mut f) = (c, r, 1.0);
            let mut g = r / RADIX;
            while c < g && f < big {
                f *= RADIX;
                c *= RADIX;
                r /= RADIX;
                g /= RADIX;
            }
            g = c / RADIX;
            while g >= r && f > small {
                f /= RADIX;
                c /= RADIX;
                g /= RADIX;
                r *= RADIX;
            }
            if c + r >= 0.95 * s {
                continue;
            }
            d[i] *= f;
            changed = true;
            let inv = 1.0 / f;
            for x in m.iter_mut().skip(i).step_by(n) {
                *x *= inv;
            }
            for x in &mut m[i * n..(i + 1) * n] {
                *x *= f;
            }
        }
        if !changed {
            break;
        }
    }
    (b, d)
}

/// Sum of squares in nalgebra's `dotc` order: eight strided partial sums,
/// combined pairwise, then the tail one by one.
fn col_sq(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = x.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            acc[k] += c[k] * c[k];
        }
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for v in tail {
        res += v * v;
    }
    res
}

/// `D^{-1} Q D^{-1}` for a symmetric `Q` (the right-hand side of the
/// balanced Ljapunov equation).
pub fn scale_in(q: &DMatrix<f64>, d: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(q.nrows(), q.ncols(), |i, j| q[(i, j)] / (d[i] * d[j]))
}

/// `D X D` (back from balanced coordinates).
pub fn scale_out(x: &DMatrix<f64>, d: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] * d[i] * d[j])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::testsys::{lightly_damped_system, Rng};

    /// The textbook sweep on nalgebra views, as the oracle for the cheaper loop.
    fn balance_views(a: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
        let n = a.nrows();
        let mut b = a.clone();
        let mut d = vec![1.0; n];
        for _sweep in 0..200 {
            let mut changed = false;
            for i in 0..n {
                let (c, r) = (b.column(i).norm(), b.row(i).norm());
                if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                    continue;
                }
                let s = c + r;
                let (mut c, mut r, mut f) = (c, r, 1.0);
                let mut g = r / 2.0;
                while c < g && f < 2f64.powi(500) {
                    (f, c, r, g) = (f * 2.0, c * 2.0, r / 2.0, g / 2.0);
                }
                g = c / 2.0;
                while g >= r && f > 2f64.powi(-500) {
                    (f, c, g, r) = (f / 2.0, c / 2.0, g / 2.0, r * 2.0);
                }
                if c + r >= 0.95 * s {
                    continue;
                }
                d[i] *= f;
                changed = true;
                b.row_mut(i).scale_mut(1.0 / f);
                b.column_mut(i).scale_mut(f);
            }
            if !changed {
                break;
            }
        }
        (b, d)
    }

    #[test]
    fn cheap_sweep_matches_view_sweep_bit_for_bit() {
        // graded matrices (entries spread over ~2^-40..2^40, zero rows and
        // columns, sizes with and without an 8-element tail) and the rotor
        // benchmark system
        let mut rng = Rng::new(3);
        let mut cases = vec![lightly_damped_system(80, 1), lightly_damped_system(18, 2)];
        for &n in &[1usize, 2, 7, 8, 13, 40, 81] {
            let g: Vec<f64> = (0..n)
                .map(|_| 2f64.powf(40.0 * (rng.uniform() - 0.5)))
                .collect();
            let mut m = DMatrix::from_fn(n, n, |i, j| (rng.uniform() - 0.5) * g[i] / g[j]);
            if n > 3 {
                m.row_mut(1).fill(0.0);
                m.column_mut(2).fill(0.0);
            }
            cases.push(m);
        }
        let mut moved = 0;
        for m in &cases {
            let (b, d) = balance(m);
            let (b0, d0) = balance_views(m);
            assert_eq!(d, d0, "n = {}", m.nrows());
            let same = b
                .iter()
                .zip(b0.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(same, "n = {}: balanced matrices differ", m.nrows());
            moved += d.iter().filter(|&&x| x != 1.0).count();
        }
        assert!(moved > 100, "the cases must actually be rescaled ({moved})");
    }
}
