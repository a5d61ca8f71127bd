//! Matrix exponential by scaling and squaring with Padé approximants.
//!
//! This is the Higham (2005) method (Padé degrees 3, 5, 7, 9, 13 chosen by
//! the thresholds theta_m) with the scaling choice of Al-Mohy & Higham (2009),
//! which is what `scipy.linalg.expm` actually runs. The 2009 refinement is
//! not optional for us: a rotor state space `[[0, I], [-K, -C]]` has
//! `||A||_1 ~ omega_max^2` while its spectrum is only `~ omega_max`, so
//! scaling by `||A||_1` (2005) would square 10-20 times too often and lose
//! digits in every extra squaring. Using `||A^k||^(1/k)` (which tends to the
//! spectral radius) plus the backward-error check `ell` avoids that.
//!
//! In addition (unlike scipy) the matrix is balanced first, `e^A = D e^{D^-1 A D} D^-1`
//! with `D` a diagonal of powers of two, whenever that lowers `||A||_1`. For
//! the 80-state reference rotor matrix at `h = 1e-4` this takes `||A h||_1`
//! from 2e4 to 4 and the error against a 34-digit reference from 1.4e-13
//! (unbalanced Padé, left solve) to 5e-16; scipy reaches 4e-16 there only
//! because its row-major layout happens to solve from the right.

// theta_m and the Pade coefficients are quoted digit for digit from the papers.
#![allow(clippy::excessive_precision)]

use nalgebra::DMatrix;

use super::balance::balance;
use super::dense::{norm1, norm1_est_product, solve_augmented, AbsPowers};
use super::product::{gemm, mul};

/// Padé numerator coefficients b_0..b_m for m = 3, 5, 7, 9, 13.
const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const B9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
/// theta_m: largest `||2^-s A||` for which r_m has backward error <= 2^-53.
const THETA: [(usize, f64); 4] = [
    (3, 1.495585217958292e-2),
    (5, 2.539398330063230e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
];
/// Al-Mohy & Higham (2009) use 4.25 rather than 5.37 for degree 13, the
/// `ell` correction then adds squarings only where needed.
const THETA13: f64 = 4.25;

/// `e^A` for a square matrix.
///
/// Accuracy is that of scipy/MATLAB: about `1e-15 * cond` relative. No
/// `Result`: the Padé denominator is provably well conditioned inside the
/// theta bounds, so the only way the inner solve can fail is a non-finite
/// input, and then the output is all NaN.
pub fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    assert!(a.is_square(), "expm: matrix must be square");
    let n = a.nrows();
    if n == 0 {
        return a.clone();
    }
    if !a.as_slice().iter().all(|x| x.is_finite()) {
        return DMatrix::from_element(n, n, f64::NAN);
    }
    if is_diagonal(a) {
        return DMatrix::from_diagonal(&a.diagonal().map(f64::exp));
    }
    let (ab, d) = balance(a);
    let a_norm = norm1(a);
    let ab_norm = norm1(&ab);
    if d.iter().any(|&x| x != 1.0) && ab_norm < a_norm {
        let mut e = expm_unbalanced(&ab, ab_norm);
        // D e D^-1; d[i] * (1 / d[j]) is the exact power of two d[i] / d[j]
        for (col, dj) in e.as_mut_slice().chunks_exact_mut(n).zip(&d) {
            let inv = 1.0 / dj;
            for (v, di) in col.iter_mut().zip(&d) {
                *v *= di * inv;
            }
        }
        return e;
    }
    expm_unbalanced(a, a_norm)
}

/// The even powers of `A`, formed only when a degree test or the chosen
/// approximant needs them, and their exact 1-norms.
struct Powers {
    a2: DMatrix<f64>,
    a4: Option<DMatrix<f64>>,
    a6: Option<DMatrix<f64>>,
    n2: f64,
    d8: Option<f64>,
}

impl Powers {
    fn new(a: &DMatrix<f64>) -> Self {
        let a2 = mul(a, a);
        let n2 = norm1(&a2);
        Self {
            a2,
            a4: None,
            a6: None,
            n2,
            d8: None,
        }
    }
    fn a4(&mut self) -> &DMatrix<f64> {
        if self.a4.is_none() {
            self.a4 = Some(mul(&self.a2, &self.a2));
        }
        self.a4.as_ref().unwrap()
    }
    fn a6(&mut self) -> &DMatrix<f64> {
        if self.a6.is_none() {
            self.a4();
            self.a6 = Some(mul(&self.a2, self.a4.as_ref().unwrap()));
        }
        self.a6.as_ref().unwrap()
    }
    fn d4(&mut self) -> f64 {
        norm1(self.a4()).powf(0.25)
    }
    fn d6(&mut self) -> f64 {
        norm1(self.a6()).powf(1.0 / 6.0)
    }
    /// The Hager estimate of `||A^4 A^4||^(1/8)`, as in the paper.
    fn d8(&mut self) -> f64 {
        if self.d8.is_none() {
            let a4 = self.a4();
            self.d8 = Some(norm1_est_product(&[a4, a4]).powf(0.125));
        }
        self.d8.unwrap()
    }
    /// `eta_1 = max(d4, d6) <= theta` (m = 3, 5), settled by submultiplicative
    /// bounds where they suffice: `d4, d6 <= ||A^2||^(1/2)` and
    /// `d6 <= (||A^4|| ||A^2||)^(1/6)`. A small step (degree 3) then forms
    /// only `A^2` for the test, not `A^2, A^4, A^6`.
    fn eta1_at_most(&mut self, theta: f64) -> bool {
        if self.n2.sqrt() <= theta {
            return true;
        }
        let d4 = self.d4();
        if d4 > theta {
            return false;
        }
        let n4 = norm1(self.a4());
        if (n4 * self.n2).powf(1.0 / 6.0) <= theta {
            return true;
        }
        self.d6() <= theta
    }
    /// `eta_3 = max(d6, d8) <= theta` (m = 7, 9); `d8 <= d4` spares the
    /// estimate when `d4` is already small enough.
    fn eta3_at_most(&mut self, theta: f64) -> bool {
        if self.d6() > theta {
            return false;
        }
        self.d4() <= theta || self.d8() <= theta
    }
}

/// The Padé degree `m` and, for `m = 13`, the number of squarings `s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Choice {
    Low(usize),
    High(i32),
}

/// Al-Mohy & Higham (2009), Algorithm 5.1 with exact norms of the even
/// powers up to `A^6` (bounds first, see [`Powers`]) and estimates beyond.
/// Leaves in `p` the powers the chosen approximant needs.
fn choose(a: &DMatrix<f64>, a_norm: f64, p: &mut Powers) -> Choice {
    let mut abs = AbsPowers::new(a);
    let abs = &mut abs;
    if p.eta1_at_most(THETA[0].1) && ell(abs, a_norm, 3, 1.0) == 0 {
        return Choice::Low(3);
    }
    if p.eta1_at_most(THETA[1].1) && ell(abs, a_norm, 5, 1.0) == 0 {
        p.a4();
        return Choice::Low(5);
    }
    p.a6();
    if p.eta3_at_most(THETA[2].1) && ell(abs, a_norm, 7, 1.0) == 0 {
        return Choice::Low(7);
    }
    if p.eta3_at_most(THETA[3].1) && ell(abs, a_norm, 9, 1.0) == 0 {
        return Choice::Low(9);
    }
    let eta3 = p.d6().max(p.d8());
    let d8 = p.d8();
    let (a4, a6) = (p.a4.as_ref().unwrap(), p.a6.as_ref().unwrap());
    let d10 = norm1_est_product(&[a4, a6]).powf(0.1);
    let eta5 = eta3.min(d8.max(d10));
    let s = if eta5 > 0.0 {
        (eta5 / THETA13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    Choice::High(s + ell(abs, a_norm, 13, 0.5f64.powi(s)) as i32)
}

/// `a_norm` is `norm1(a)`, already known to the caller.
fn expm_unbalanced(a: &DMatrix<f64>, a_norm: f64) -> DMatrix<f64> {
    let n = a.nrows();
    let mut p = Powers::new(a);
    let s = match choose(a, a_norm, &mut p) {
        Choice::Low(3) => return pade_low(a, &[&p.a2], &B3),
        Choice::Low(5) => return pade_low(a, &[&p.a2, p.a4.as_ref().unwrap()], &B5),
        Choice::Low(m) => {
            let (a4, a6) = (p.a4.as_ref().unwrap(), p.a6.as_ref().unwrap());
            if m == 7 {
                return pade_low(a, &[&p.a2, a4, a6], &B7);
            }
            let a8 = mul(a4, a4);
            return pade_low(a, &[&p.a2, a4, a6, &a8], &B9);
        }
        Choice::High(s) => s,
    };
    let (a2, a4, a6) = (&p.a2, p.a4.as_ref().unwrap(), p.a6.as_ref().unwrap());

    // Degree 13 at 2^-s A. The powers of two c^k are folded into the
    // coefficients and the gemm factors instead of scaling the matrices:
    // exact, so the result is that of scaling first.
    let c = 0.5f64.powi(s);
    let (c2, c4, c6) = (c.powi(2), c.powi(4), c.powi(6));
    let b = &B13;
    let mut u_in = DMatrix::zeros(n, n);
    let mut v_in = DMatrix::zeros(n, n);
    let mut u_low = DMatrix::zeros(n, n);
    let mut v_low = DMatrix::zeros(n, n);
    let it = a6.as_slice().iter().zip(a4.as_slice()).zip(a2.as_slice());
    let outs = u_in
        .as_mut_slice()
        .iter_mut()
        .zip(v_in.as_mut_slice())
        .zip(u_low.as_mut_slice().iter_mut().zip(v_low.as_mut_slice()));
    let (k13, k11, k9) = (b[13] * c6, b[11] * c4, b[9] * c2);
    let (k12, k10, k8) = (b[12] * c6, b[10] * c4, b[8] * c2);
    let (k7, k5, k3) = (b[7] * c6, b[5] * c4, b[3] * c2);
    let (k6, k4, k2) = (b[6] * c6, b[4] * c4, b[2] * c2);
    for (((x6, x4), x2), ((ui, vi), (ul, vl))) in it.zip(outs) {
        *ui = x6 * k13 + x4 * k11 + x2 * k9;
        *vi = x6 * k12 + x4 * k10 + x2 * k8;
        *ul = x6 * k7 + x4 * k5 + x2 * k3;
        *vl = x6 * k6 + x4 * k4 + x2 * k2;
    }
    for i in 0..n {
        u_low[(i, i)] += b[1];
        v_low[(i, i)] += b[0];
    }
    // U = A (A6 u_in + u_low), V = A6 v_in + v_low (all at scale c), the
    // low terms accumulated by the products themselves (beta = 1).
    let mut u_inner = u_low;
    gemm(&mut u_inner, c6, a6, &u_in, 1.0);
    let mut v = v_low;
    gemm(&mut v, c6, a6, &v_in, 1.0);
    let mut u = u_in;
    gemm(&mut u, c, a, &u_inner, 0.0);
    let mut r = pade_solve(u, v);
    let mut tmp = v_in;
    for _ in 0..s {
        gemm(&mut tmp, 1.0, &r, &r, 0.0);
        std::mem::swap(&mut r, &mut tmp);
    }
    r
}

/// r_m(A) for m <= 9 from the even powers `[A^2, A^4, ...]` (the identity
/// is implicit).
fn pade_low(a: &DMatrix<f64>, pows: &[&DMatrix<f64>], b: &[f64]) -> DMatrix<f64> {
    let n = a.nrows();
    let mut u_inner = DMatrix::zeros(n, n);
    let mut v = DMatrix::zeros(n, n);
    for i in 0..n {
        u_inner[(i, i)] = b[1];
        v[(i, i)] = b[0];
    }
    for (k, p) in pows.iter().enumerate() {
        let (bu, bv) = (b[2 * k + 3], b[2 * k + 2]);
        let ui_vi = u_inner.as_mut_slice().iter_mut().zip(v.as_mut_slice());
        for ((ui, vi), x) in ui_vi.zip(p.as_slice()) {
            *ui += x * bu;
            *vi += x * bv;
        }
    }
    let mut u = DMatrix::zeros(n, n);
    gemm(&mut u, 1.0, a, &u_inner, 0.0);
    pade_solve(u, v)
}

/// `(V - U)^{-1} (V + U)`, with `[V - U | V + U]` assembled straight into
/// the solver's buffer.
fn pade_solve(u: DMatrix<f64>, v: DMatrix<f64>) -> DMatrix<f64> {
    let n = u.nrows();
    let mut w = vec![0.0; 2 * n * n];
    let (q, p) = w.split_at_mut(n * n);
    let uv = u.as_slice().iter().zip(v.as_slice());
    for ((qi, pi), (ui, vi)) in q.iter_mut().zip(p.iter_mut()).zip(uv) {
        *qi = vi - ui;
        *pi = vi + ui;
    }
    solve_augmented(n, w).unwrap_or_else(|_| DMatrix::from_element(n, n, f64::NAN))
}

/// Al-Mohy & Higham (2009) eq. (5.1): how many extra squarings the backward
/// error of r_m at `scale * A` asks for (0 when the theta bound is not
/// pessimistic). `1 / |c_{2m+1}|` are the leading coefficients of the
/// backward error series.
fn ell(abs: &mut AbsPowers<'_>, a_norm: f64, m: usize, scale: f64) -> u32 {
    let inv_c = match m {
        3 => 100800.0,
        5 => 10059033600.0,
        7 => 4487938430976000.0,
        9 => 5914384781877411840000.0,
        _ => 113250775606021113483283660800000000.0,
    };
    let p = abs.norm1(2 * m + 1, scale);
    if p == 0.0 || a_norm == 0.0 {
        return 0;
    }
    let alpha = p / (scale * a_norm * inv_c);
    let u = 2f64.powi(-53);
    let v = ((alpha / u).log2() / (2 * m) as f64).ceil();
    if v > 0.0 {
        v as u32
    } else {
        0
    }
}

fn is_diagonal(a: &DMatrix<f64>) -> bool {
    let n = a.nrows();
    a.as_slice()
        .chunks_exact(n)
        .enumerate()
        .all(|(j, col)| col.iter().enumerate().all(|(i, &x)| i == j || x == 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::testsys::{random_orthogonal, Rng};

    /// The degree choice as before the lazy powers: every `A^2, A^4, A^6`
    /// formed and `d4, d6` taken exactly, no bounds.
    fn choose_eager(a: &DMatrix<f64>) -> Choice {
        let a_norm = norm1(a);
        let mut abs = AbsPowers::new(a);
        let abs = &mut abs;
        let a2 = mul(a, a);
        let a4 = mul(&a2, &a2);
        let a6 = mul(&a2, &a4);
        let d4 = norm1(&a4).powf(0.25);
        let d6 = norm1(&a6).powf(1.0 / 6.0);
        let eta1 = d4.max(d6);
        if eta1 <= THETA[0].1 && ell(abs, a_norm, 3, 1.0) == 0 {
            return Choice::Low(3);
        }
        if eta1 <= THETA[1].1 && ell(abs, a_norm, 5, 1.0) == 0 {
            return Choice::Low(5);
        }
        let d8 = norm1_est_product(&[&a4, &a4]).powf(0.125);
        let eta3 = d6.max(d8);
        if eta3 <= THETA[2].1 && ell(abs, a_norm, 7, 1.0) == 0 {
            return Choice::Low(7);
        }
        if eta3 <= THETA[3].1 && ell(abs, a_norm, 9, 1.0) == 0 {
            return Choice::Low(9);
        }
        let d10 = norm1_est_product(&[&a4, &a6]).powf(0.1);
        let eta5 = eta3.min(d8.max(d10));
        let s = if eta5 > 0.0 {
            (eta5 / THETA13).log2().ceil().max(0.0) as i32
        } else {
            0
        };
        Choice::High(s + ell(abs, a_norm, 13, 0.5f64.powi(s)) as i32)
    }

    #[test]
    fn lazy_powers_choose_like_eager_powers_for_every_degree() {
        // normal (orthogonal similarity) and non-normal (triangular coupling,
        // where ||A^2||^(1/2) overestimates d4 and d6 and the exact powers are
        // needed) matrices over norms spanning every degree
        let mut rng = Rng::new(11);
        let mut seen = std::collections::BTreeSet::new();
        for &n in &[6usize, 19, 40] {
            let q = random_orthogonal(n, &mut rng);
            let base = DMatrix::from_fn(n, n, |i, j| {
                let g = (((3 * i + 7 * j) % 11) as f64 - 5.0) / 5.0;
                if j > i {
                    4.0 * g
                } else if i == j {
                    -0.5 + g
                } else {
                    0.1 * g
                }
            });
            let normal = &q * DMatrix::from_diagonal(&base.diagonal()) * q.transpose()
                + (&q * (&base - base.transpose()) * q.transpose()) * 0.5;
            for m in [&base, &normal] {
                let m = m / norm1(m);
                for k in -40..=24 {
                    let a = &m * 2f64.powf(k as f64 / 4.0);
                    let lazy = choose(&a, norm1(&a), &mut Powers::new(&a));
                    let eager = choose_eager(&a);
                    assert_eq!(lazy, eager, "n = {n}, ||A||_1 = 2^({k}/4)");
                    seen.insert(match lazy {
                        Choice::Low(m) => m,
                        Choice::High(_) => 13,
                    });
                }
            }
        }
        assert_eq!(seen.into_iter().collect::<Vec<_>>(), vec![3, 5, 7, 9, 13]);
    }
}
