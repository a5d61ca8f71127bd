//! Modal analysis of a state-space model: natural frequency, damping ratio,
//! whirl direction and whether the rotor or the controller owns a mode.

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

/// Whirl sense of a mode relative to the spin (+x).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whirl {
    Forward,
    Backward,
    /// Nodes whirl in both senses, or the orbit is a line (planar mode at
    /// standstill, where y and z decouple).
    Mixed,
    /// No orbit sense: a real eigenvalue, or one that decays (or grows) by
    /// e^10 before its orbit turns one radian, `|Im lambda| <= 0.1 |Re lambda|`
    /// (damping ratio above 0.995, see [`NO_WHIRL_TURN_PER_E_FOLD`]).
    None,
}

/// One eigenvalue of the system, described the way rotordynamics reports do.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// Undamped natural frequency `|lambda| / 2 pi` [Hz].
    pub frequency_hz: f64,
    /// Damped natural frequency `Im(lambda) / 2 pi` [Hz].
    pub damped_frequency_hz: f64,
    /// `-Re(lambda) / |lambda|` (negative: unstable).
    pub damping_ratio: f64,
    /// Logarithmic decrement `2 pi zeta / sqrt(1 - zeta^2)` (inf if overdamped).
    pub log_dec: f64,
    pub whirl: Whirl,
    /// Share of the mode owned by the mechanical states (participation
    /// factors, independent of state scaling): near 1 for rotor modes,
    /// near 0 for controller modes.
    pub rotor_participation: f64,
    pub eigenvalue_re: f64,
    pub eigenvalue_im: f64,
}

/// Largest orbit turn [rad] per e-folding time `1 / |Re lambda|` of a mode
/// reported without whirl. Gyroscopic coupling splits the overdamped
/// controller poles into pairs like `-6.6 +- 0.0067i 1/s` (zeta = 1 - 5e-7):
/// their eigenvectors do have a sense, but the orbit is gone long before it
/// turns visibly, so `forward`/`backward` there would be noise to a reader.
/// Oscillating modes of this system sit far from the limit (rotor modes
/// turn by 5 rad and more, the 150 Hz controller pairs by 1 rad).
pub const NO_WHIRL_TURN_PER_E_FOLD: f64 = 0.1;

/// Whether `lambda` has no meaningful whirl: real to rounding, or turning
/// less than [`NO_WHIRL_TURN_PER_E_FOLD`] per e-folding time.
fn is_non_oscillating(lambda: Complex<f64>) -> bool {
    lambda.im.abs() < 1e-9 * lambda.norm().max(1.0)
        || lambda.im.abs() <= NO_WHIRL_TURN_PER_E_FOLD * lambda.re.abs()
}

fn to_complex(a: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    a.map(|v| Complex::new(v, 0.0))
}

/// Eigenvector of `a` for the eigenvalue `lambda` by two steps of inverse
/// iteration with a slightly perturbed shift (nalgebra has no eigenvectors
/// for general real matrices; this is the textbook remedy and exact to
/// rounding for simple eigenvalues).
fn eigenvector(a: &DMatrix<Complex<f64>>, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = lambda + Complex::new(1.0, 1.0) * (lambda.norm().max(1.0) * 1e-10);
    let mut m = -a.clone();
    for i in 0..n {
        m[(i, i)] += shift;
    }
    let lu = m.lu();
    let mut v = DVector::from_fn(n, |i, _| {
        Complex::new(1.0 + (i as f64 * 0.37).sin(), (i as f64 * 0.71).cos())
    });
    for _ in 0..3 {
        if let Some(x) = lu.solve(&v) {
            let nrm = x.norm();
            v = x / Complex::new(nrm, 0.0);
        }
    }
    v
}

/// Modes of `x' = A x`, sorted by natural frequency; one entry per complex
/// conjugate pair. `n_mech` leading states are mechanical, of which the
/// first `n_dof` are displacements in the DOF order of docs/conventions.md
/// (y at `4 i`, z at `4 i + 1`).
///
/// Eigenvalues and eigenvectors are computed on the balanced matrix
/// `D^-1 A D` ([`crate::linalg::balance::balance`], exact): rotor state
/// matrices reach `||A|| ~ 1e11` and more with fine meshes or stiff
/// bearings, and an unbalanced eigensolver then loses the low modes'
/// digits (errors of `eps ||A||` rad/s, per mille on the first bending mode).
/// Right eigenvectors are mapped back (`v = D v~`), left ones by `D^-1`,
/// so participations and whirl refer to the original states.
pub fn modes(a: &DMatrix<f64>, n_mech: usize, n_dof: usize) -> Vec<Mode> {
    let (ab, d) = crate::linalg::balance::balance(a);
    let ac = to_complex(&ab);
    let at = to_complex(&ab.transpose());
    let mut out = Vec::new();
    for lambda in ab.complex_eigenvalues().iter() {
        if lambda.im < 0.0 {
            continue;
        }
        let mut v = eigenvector(&ac, *lambda);
        let mut w = eigenvector(&at, *lambda);
        for i in 0..a.nrows() {
            v[i] *= Complex::new(d[i], 0.0);
            w[i] /= Complex::new(d[i], 0.0);
        }
        let part: Vec<f64> = (0..a.nrows()).map(|i| (v[i] * w[i]).norm()).collect();
        let total: f64 = part.iter().sum();
        let rotor_participation = part[..n_mech].iter().sum::<f64>() / total;
        let whirl = if is_non_oscillating(*lambda) {
            Whirl::None
        } else {
            whirl_of(&v, n_dof)
        };
        let wn = lambda.norm();
        let zeta = if wn > 0.0 { -lambda.re / wn } else { 0.0 };
        out.push(Mode {
            frequency_hz: wn / (2.0 * std::f64::consts::PI),
            damped_frequency_hz: lambda.im / (2.0 * std::f64::consts::PI),
            damping_ratio: zeta,
            log_dec: if zeta.abs() < 1.0 {
                2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()
            } else {
                f64::INFINITY
            },
            whirl,
            rotor_participation,
            eigenvalue_re: lambda.re,
            eigenvalue_im: lambda.im,
        });
    }
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    out
}

/// Displacement part (the first `n_dof` states) of the right eigenvector of
/// `a` for the eigenvalue `lambda`, scaled so that its largest entry is 1
/// (real): the complex mode shape in the DOF order of docs/conventions.md.
pub fn mode_shape(a: &DMatrix<f64>, lambda: Complex<f64>, n_dof: usize) -> DVector<Complex<f64>> {
    // On the balanced matrix, as in [`modes`], then back: v = D v~.
    let (ab, d) = crate::linalg::balance::balance(a);
    let vb = eigenvector(&to_complex(&ab), lambda);
    let q = DVector::from_fn(n_dof, |i, _| vb[i] * d[i]);
    let (imax, _) = q.iter().enumerate().fold((0, 0.0), |(bi, bv), (i, x)| {
        if x.norm() > bv {
            (i, x.norm())
        } else {
            (bi, bv)
        }
    });
    let pivot = q[imax];
    if pivot.norm() == 0.0 {
        return q;
    }
    q / pivot
}

/// Orbit sense from `sum Im(conj(Y) Z)` over the nodes: for `Im(lambda) > 0`
/// a forward orbit has `Z = -i Y`, i.e. a negative sum.
fn whirl_of(v: &DVector<Complex<f64>>, n_dof: usize) -> Whirl {
    let (mut fwd, mut bwd) = (0.0, 0.0);
    for node in 0..n_dof / 4 {
        let (y, z) = (v[4 * node], v[4 * node + 1]);
        let h = (y.conj() * z).im;
        if h < 0.0 {
            fwd -= h;
        } else {
            bwd += h;
        }
    }
    let scale: f64 = (0..n_dof / 4)
        .map(|i| v[4 * i].norm() * v[4 * i + 1].norm())
        .sum();
    if scale == 0.0 || (fwd + bwd) < 0.5 * scale {
        Whirl::Mixed
    } else if bwd < 0.05 * fwd {
        Whirl::Forward
    } else if fwd < 0.05 * bwd {
        Whirl::Backward
    } else {
        Whirl::Mixed
    }
}
