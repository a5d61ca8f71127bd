//! Steady-state harmonic response to unbalance, and Campbell diagrams.

use super::modal::{modes, Mode, Whirl};
use crate::discrete::{unbalance_force_map, Unbalance};
use nalgebra::{Complex, DMatrix};

/// Complex amplitudes `Y` of the outputs `C x` under the unbalance, so that
/// `y(t) = Re(Y e^{i Ω t})`, for `x' = A x + B_f F(t)`.
///
/// The oscillator `(cos Ωt, sin Ωt) = Re([1, -i] e^{iΩt})` drives the force
/// map of [`unbalance_force_map`]; the response solves `(iΩ - A) X = B_f U [1, -i]^T`.
pub fn unbalance_response(
    a: &DMatrix<f64>,
    b_force: &DMatrix<f64>,
    c: &DMatrix<f64>,
    unbalance: &[Unbalance; 4],
    speed_rad_s: f64,
) -> Vec<Complex<f64>> {
    let n = a.nrows();
    let u = unbalance_force_map(unbalance, speed_rad_s);
    let f = b_force * u; // n x 2
    let rhs = DMatrix::from_fn(n, 1, |i, _| Complex::new(f[(i, 0)], -f[(i, 1)]));
    let mut m = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, speed_rad_s);
    m -= a.map(|v| Complex::new(v, 0.0));
    let x = m
        .lu()
        .solve(&rhs)
        .unwrap_or_else(|| DMatrix::from_element(n, 1, Complex::new(f64::NAN, f64::NAN)));
    let y = c.map(|v| Complex::new(v, 0.0)) * x;
    y.column(0).iter().copied().collect()
}

/// Modes at each speed of a Campbell diagram.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CampbellPoint {
    pub speed_rad_s: f64,
    pub modes: Vec<Mode>,
}

/// A speed at which a forward-whirling rotor mode meets the 1X excitation.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct CriticalSpeed {
    pub speed_rad_s: f64,
    pub frequency_hz: f64,
    /// Index of the mode in frequency order among the rotor modes.
    pub mode_index: usize,
    pub damping_ratio: f64,
}

/// Computes the modes at each speed; `system(speed)` returns the state
/// matrix with `n_mech` mechanical states and `n_dof` displacement DOFs.
pub fn campbell(
    speeds: &[f64],
    n_mech: usize,
    n_dof: usize,
    system: impl Fn(f64) -> DMatrix<f64>,
) -> Vec<CampbellPoint> {
    speeds
        .iter()
        .map(|&s| CampbellPoint {
            speed_rad_s: s,
            modes: modes(&system(s), n_mech, n_dof)
                .into_iter()
                .filter(|m| m.rotor_participation > 0.5)
                .collect(),
        })
        .collect()
}

/// Crossings of the rotor modes (tracked by frequency order) with 1X,
/// refined linearly between speed samples.
pub fn critical_speeds(points: &[CampbellPoint]) -> Vec<CriticalSpeed> {
    let mut out = Vec::new();
    for w in points.windows(2) {
        let (p0, p1) = (&w[0], &w[1]);
        let n = p0.modes.len().min(p1.modes.len());
        for i in 0..n {
            let (m0, m1) = (&p0.modes[i], &p1.modes[i]);
            if m1.whirl == Whirl::Backward || m0.whirl == Whirl::Backward {
                continue;
            }
            let g0 = m0.damped_frequency_hz * 2.0 * std::f64::consts::PI - p0.speed_rad_s;
            let g1 = m1.damped_frequency_hz * 2.0 * std::f64::consts::PI - p1.speed_rad_s;
            if g0 > 0.0 && g1 <= 0.0 {
                let f = g0 / (g0 - g1);
                let speed = p0.speed_rad_s + f * (p1.speed_rad_s - p0.speed_rad_s);
                out.push(CriticalSpeed {
                    speed_rad_s: speed,
                    frequency_hz: speed / (2.0 * std::f64::consts::PI),
                    mode_index: i,
                    damping_ratio: m0.damping_ratio + f * (m1.damping_ratio - m0.damping_ratio),
                });
            }
        }
    }
    out
}

/// Frequency response `C (i w - A)^-1 B` at every `w` [rad/s] (one
/// `C.nrows() x B.ncols()` matrix per frequency).
///
/// `A` is first balanced (an exact diagonal similarity by powers of two,
/// [`crate::linalg::balance::balance`]) and reduced once to upper Hessenberg form
/// `A = Q H Q^T`; each frequency is then an `O(n^2)` elimination of
/// `(i w - H)` with partial pivoting between neighbouring rows, instead of an
/// `O(n^3)` dense LU. Margins on thousands of frequencies stay fast.
/// A frequency that is an eigenvalue gives NaN entries.
pub fn frequency_response(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    w: &[f64],
) -> Vec<DMatrix<Complex<f64>>> {
    let n = a.nrows();
    let (ab, d) = crate::linalg::balance::balance(a);
    let bb = DMatrix::from_fn(n, b.ncols(), |i, j| b[(i, j)] / d[i]);
    let cb = DMatrix::from_fn(c.nrows(), n, |i, j| c[(i, j)] * d[j]);
    // H from Q itself, so that A = Q H Q^T holds to rounding whatever sign
    // convention the packed factorization uses; entries below the first
    // subdiagonal are rounding noise and are not used.
    let q = ab.clone().hessenberg().q();
    let h = q.transpose() * &ab * &q;
    let qb = q.transpose() * bb;
    let cq = (cb * q).map(|v| Complex::new(v, 0.0));
    let m = qb.ncols();
    // Row-major -H (zero below the first subdiagonal) and Q^T B.
    let mut minus_h = vec![Complex::new(0.0, 0.0); n * n];
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            minus_h[i * n + j] = Complex::new(-h[(i, j)], 0.0);
        }
    }
    let rhs0: Vec<Complex<f64>> = (0..n * m)
        .map(|k| Complex::new(qb[(k / m, k % m)], 0.0))
        .collect();
    w.iter()
        .map(|&wk| {
            // (i w - H) X = Q^T B.
            let mut mat = minus_h.clone();
            for i in 0..n {
                mat[i * n + i].im += wk;
            }
            let mut rhs = rhs0.clone();
            for k in 0..n.saturating_sub(1) {
                // Only row k + 1 has an entry below the diagonal in column k.
                if mat[(k + 1) * n + k].norm() > mat[k * n + k].norm() {
                    for j in k..n {
                        mat.swap(k * n + j, (k + 1) * n + j);
                    }
                    for j in 0..m {
                        rhs.swap(k * m + j, (k + 1) * m + j);
                    }
                }
                let piv = mat[k * n + k];
                if piv.norm() == 0.0 {
                    continue;
                }
                let f = mat[(k + 1) * n + k] / piv;
                if f.norm() != 0.0 {
                    for j in k..n {
                        let v = mat[k * n + j];
                        mat[(k + 1) * n + j] -= f * v;
                    }
                    for j in 0..m {
                        let v = rhs[k * m + j];
                        rhs[(k + 1) * m + j] -= f * v;
                    }
                }
            }
            for i in (0..n).rev() {
                let piv = mat[i * n + i];
                for j in 0..m {
                    let mut acc = rhs[i * m + j];
                    for l in i + 1..n {
                        acc -= mat[i * n + l] * rhs[l * m + j];
                    }
                    rhs[i * m + j] = if piv.norm() == 0.0 {
                        Complex::new(f64::NAN, f64::NAN)
                    } else {
                        acc / piv
                    };
                }
            }
            let x = DMatrix::from_fn(n, m, |i, j| rhs[i * m + j]);
            &cq * x
        })
        .collect()
}
