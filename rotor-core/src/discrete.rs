//! Exact discretization of the plant, the controller and the closed loop for
//! any step `h`, and the seeded steppers the FMUs and the master share.
//!
//! Why exact: an LTI system sampled with a zero-order hold is reproduced
//! without truncation error by the matrix exponential, the unbalance is an
//! exact harmonic oscillator and the white-noise forces get their exact
//! discrete covariance (Van Loan). Statistics then do not depend on the
//! communication step, only on the sampling of the loop itself.

use crate::closed_loop::Plant;
use crate::controller::ControllerStateSpace;
use crate::error::{Result, RotorError};
use crate::linalg::balance::{balance, scale_in, scale_out};
use crate::linalg::{expm, van_loan, zoh};

/// `(Phi, Qd)` with `Phi = e^{A h}`, `Qd = int_0^h e^{As} Q e^{A^T s} ds`,
/// stable for stiff `A`.
///
/// Van Loan's block exponential contains `e^{-A h}`, which for the heavily
/// damped high modes of a fine mesh grows like `e^{|Re lambda| h}` and
/// wipes out the digits of `Qd`. So it is used only on a step
/// `d = h / 2^s` small enough that `||A d|| <= 1/2`, and the result is
/// doubled back up with the exact recursions `Qd(2d) = Qd(d) + Phi(d)
/// Qd(d) Phi(d)^T`, `Phi(2d) = Phi(d)^2`, where nothing grows.
///
/// Computed on the balanced system ([`crate::linalg::balance`]) and transformed back.
pub fn noise_covariance(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    h: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (ab, dg) = balance(a);
    let (phi, qd) = noise_covariance_unbalanced(&ab, &scale_in(q, &dg), h);
    let phi = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| phi[(i, j)] * dg[i] / dg[j]);
    (phi, scale_out(&qd, &dg))
}

fn noise_covariance_unbalanced(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    h: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let norm = a
        .column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm * h > 0.5 {
        ((norm * h / 0.5).log2().ceil()) as i32
    } else {
        0
    };
    let d = h / 2f64.powi(s);
    let (mut phi, mut qd) = van_loan(a, q, d);
    for _ in 0..s {
        qd = &qd + &phi * &qd * phi.transpose();
        qd = (&qd + qd.transpose()) * 0.5;
        phi = &phi * &phi;
    }
    (phi, qd)
}
use nalgebra::{DMatrix, DVector};

/// Unbalance of one disc: `mass_eccentricity` [kg m] at angle `phase` [rad].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Unbalance {
    pub mass_eccentricity_kg_m: f64,
    pub phase_rad: f64,
}

/// Maps the oscillator state `(cos Ωt, sin Ωt)` to the 8 disc forces: the
/// centrifugal force of a mass eccentricity rotating with the spin (+x).
pub fn unbalance_force_map(unbalance: &[Unbalance; 4], speed_rad_s: f64) -> DMatrix<f64> {
    let mut u = DMatrix::zeros(8, 2);
    for (d, ub) in unbalance.iter().enumerate() {
        let f = ub.mass_eccentricity_kg_m * speed_rad_s * speed_rad_s;
        let (s, c) = ub.phase_rad.sin_cos();
        // F_y = f cos(Ωt + φ), F_z = f sin(Ωt + φ)
        u[(2 * d, 0)] = f * c;
        u[(2 * d, 1)] = -f * s;
        u[(2 * d + 1, 0)] = f * s;
        u[(2 * d + 1, 1)] = f * c;
    }
    u
}

/// Exact one-step matrices of a system `x' = A x + B_u u + B_o o + w` where
/// `u` is held over the step, `o = (cos Ωt, sin Ωt)` is the unbalance
/// oscillator and `w` white noise of intensity `Q = B_w W B_w^T`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactStep {
    pub h: f64,
    /// `e^{A h}`.
    pub phi: DMatrix<f64>,
    /// Response to the held input over one step.
    pub gamma_input: DMatrix<f64>,
    /// Response to the oscillator state at the start of the step.
    pub gamma_osc: DMatrix<f64>,
    /// Exact covariance of the noise accumulated over one step (Van Loan).
    pub noise_cov: DMatrix<f64>,
    /// `L` (`n x r`) with `L L^T = noise_cov` but for a residual of trace
    /// `noise_tail * tr(noise_cov)` ([`noise_factor`]).
    pub noise_factor: DMatrix<f64>,
    /// Fraction of `tr(noise_cov)` that `noise_factor` leaves out (<= [`NOISE_TAIL`]).
    pub noise_tail: f64,
}

impl ExactStep {
    /// One matrix exponential of `[[A, B_o, B_u], [0, ΩJ, 0], [0, 0, 0]] h`
    /// gives the state transition, the exact oscillator forcing and the
    /// zero-order-hold input matrix at once.
    pub fn new(
        a: &DMatrix<f64>,
        b_input: &DMatrix<f64>,
        b_osc: &DMatrix<f64>,
        noise_q: &DMatrix<f64>,
        speed_rad_s: f64,
        h: f64,
    ) -> Result<ExactStep> {
        check_step(h)?;
        let n = a.nrows();
        let ni = b_input.ncols();
        let big = n + 2 + ni;
        let mut m = DMatrix::zeros(big, big);
        m.view_mut((0, 0), (n, n)).copy_from(a);
        m.view_mut((0, n), (n, 2)).copy_from(b_osc);
        m.view_mut((0, n + 2), (n, ni)).copy_from(b_input);
        m[(n, n + 1)] = -speed_rad_s;
        m[(n + 1, n)] = speed_rad_s;
        let e = expm(&(m * h));
        let phi = e.view((0, 0), (n, n)).into_owned();
        let gamma_osc = e.view((0, n), (n, 2)).into_owned();
        let gamma_input = e.view((0, n + 2), (n, ni)).into_owned();
        let (_, noise_cov) = noise_covariance(a, noise_q, h);
        let (noise_factor, noise_tail) = noise_factor(&noise_cov, NOISE_TAIL);
        Ok(ExactStep {
            h,
            phi,
            gamma_input,
            gamma_osc,
            noise_cov,
            noise_factor,
            noise_tail,
        })
    }
}

/// Fraction of `tr(Qd)` the noise factor may leave out. Measured on the
/// default rotor at `h = 1e-4 s` (full model, 48 states): 34 columns; the
/// stationary covariance of the sampled loop driven by `L L^T` instead of
/// `Qd` differs by 7e-10 (relative, Frobenius) at the bearing sensors and
/// by at most 4e-7 in any state's variance, which is what the symmetric
/// eigen-root used before achieved through its own rounding (7e-11 and
/// 4e-7). At 1e-13 it would take 29 columns, but some rotation states'
/// stationary variances would move by 1e-4.
pub const NOISE_TAIL: f64 = 1e-15;

/// Tie band of the pivot choice in [`noise_factor`], relative to the
/// largest remaining variance.
const PIVOT_BAND: f64 = 1e-6;

/// A low-rank factor `L` (`n x r`) of a covariance `q`: `L L^T = q` up to a
/// positive semidefinite residual whose trace is at most `tail * tr(q)`,
/// and that fraction.
///
/// Why low rank: the noise enters through the 8 disc forces, and in SI
/// units the states the forces reach only through integration (positions,
/// rotations) receive a per-step variance 1e-8..1e-12 times that of the
/// velocities, so a few dozen directions carry all of `tr(Qd)` but
/// `tail`. A step then draws `r` Gaussians and multiplies `n x r`
/// instead of `n x n`.
///
/// Why pivoted Cholesky (largest remaining variance first, the first of
/// near-equal ones): the factor is a continuous function of `q` as long
/// as the pivot order holds, which it does under rounding-level changes
/// (`h` one ulp off) because ties, such as the y/z pairs of the symmetric
/// rotor, are broken by index within a band of [`PIVOT_BAND`]. An
/// eigen-factor `V sqrt(Lambda)` would flip with the signs and rotate
/// within the near-degenerate pairs the eigen-solver returns.
///
/// Non-finite `q` gives a NaN column (the caller's `Qd` was already garbage).
pub fn noise_factor(q: &DMatrix<f64>, tail: f64) -> (DMatrix<f64>, f64) {
    let n = q.nrows();
    assert!(q.is_square(), "noise_factor: matrix must be square");
    if !q.iter().all(|v| v.is_finite()) {
        return (DMatrix::from_element(n, 1, f64::NAN), f64::NAN);
    }
    let mut r = (q + q.transpose()) * 0.5;
    let total: f64 = (0..n).map(|i| r[(i, i)].max(0.0)).sum();
    let mut cols: Vec<DVector<f64>> = Vec::new();
    let mut rest = total;
    while cols.len() < n && rest > tail * total {
        let big = (0..n).map(|i| r[(i, i)]).fold(0.0, f64::max);
        if big <= 0.0 {
            break;
        }
        let Some(p) = (0..n).find(|&i| r[(i, i)] >= big * (1.0 - PIVOT_BAND)) else {
            break;
        };
        let c = r.column(p) / r[(p, p)].sqrt();
        r -= &c * c.transpose();
        // The pivot's row and column are exactly zero in the exact Schur complement.
        r.row_mut(p).fill(0.0);
        r.column_mut(p).fill(0.0);
        cols.push(c);
        rest = (0..n).map(|i| r[(i, i)].max(0.0)).sum();
    }
    let l = if cols.is_empty() {
        DMatrix::zeros(n, 0)
    } else {
        DMatrix::from_columns(&cols)
    };
    (l, if total > 0.0 { rest / total } else { 0.0 })
}

fn check_step(h: f64) -> Result<()> {
    if !(h.is_finite() && h > 0.0) {
        return Err(RotorError::invalid(
            "step size h",
            h,
            "must be finite and > 0 s",
        ));
    }
    Ok(())
}

/// `||M h||` beyond which a step is refused: the exact step's matrix
/// exponential (scaling and squaring, which forms `(M h)^6`) and the Van
/// Loan integral would overflow, and [`expm`] then never ends (found by
/// fuzzing the FMUs with `h = 1e308`). Far above any meaningful step: the
/// largest entries of the rotor's `A` are ~1e9 1/s.
pub const MAX_EXPONENT_NORM: f64 = 1e30;

/// Largest absolute entry; infinite if any entry is not finite.
fn max_abs<'a>(m: impl IntoIterator<Item = &'a f64>) -> f64 {
    m.into_iter().fold(0.0f64, |a, &x| {
        if x.is_finite() {
            a.max(x.abs())
        } else {
            f64::INFINITY
        }
    })
}

fn limit(scale: f64) -> f64 {
    if scale.is_finite() {
        MAX_EXPONENT_NORM / scale
    } else {
        0.0
    }
}

/// The largest `h` [s] the plant's exact step ([`plant_step`]) can take:
/// the block matrix of [`ExactStep::new`] (state matrix, input, oscillator
/// and noise-intensity blocks) times `h` stays below [`MAX_EXPONENT_NORM`]
/// in a crude norm (dimension times largest entry). 0 when the matrices
/// are not finite: then no step is possible.
pub fn plant_step_limit(plant: &Plant, unbalance: &[Unbalance; 4], noise: &NoiseSpec) -> f64 {
    let speed = plant.speed_rad_s.abs();
    let b_force = max_abs(plant.b_force.as_slice());
    let unbalance = max_abs(unbalance.iter().map(|u| &u.mass_eccentricity_kg_m)) * speed * speed;
    let entries = [
        max_abs(plant.a.as_slice()),
        max_abs(plant.b_current.as_slice()),
        b_force * unbalance,
        speed,
        8.0 * b_force * b_force * noise.force_intensity_n2_s.abs(),
    ];
    limit(entries.iter().fold(0.0f64, |a, &x| a.max(x)) * (plant.a.nrows() + 6) as f64)
}

/// The largest `h` [s] the controller's zero-order hold ([`ControllerStep`])
/// can take: `[A B] h` below [`MAX_EXPONENT_NORM`] in the same crude norm.
pub fn controller_step_limit(ctrl: &ControllerStateSpace) -> f64 {
    limit(max_abs(ctrl.a.iter().chain(ctrl.b.iter())) * (ctrl.a.nrows() + ctrl.b.ncols()) as f64)
}

/// Refuses a step `h` above `limit` (from [`plant_step_limit`] or
/// [`controller_step_limit`]); `what` names the model.
pub fn check_step_limit(h: f64, limit: f64, what: &str) -> Result<()> {
    check_step(h)?;
    if h > limit {
        return Err(RotorError::invalid(
            "step size h",
            h,
            format!("is too large for the exact step of this {what} (the matrix exponential of A h would overflow); at most {limit:e} s"),
        ));
    }
    Ok(())
}

/// Noise intensities of the excitation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseSpec {
    /// Two-sided intensity of the white force at each disc axis [N^2 s].
    pub force_intensity_n2_s: f64,
    /// Two-sided intensity of white sensor noise [m^2 s]; a sample held over
    /// the step `h` has variance `intensity / h` (what an ideal
    /// anti-aliasing filter plus sampler delivers).
    pub sensor_intensity_m2_s: f64,
    /// Two-sided intensities of white measurement noise on the disc
    /// displacement \[m^2 s\] and velocity \[m^2/s\] outputs (not in the loop).
    pub disc_intensity_m2_s: f64,
    pub disc_velocity_intensity_m2_per_s: f64,
}

/// Plant disturbance intensity matrix `B_f W B_f^T`.
pub fn force_noise_q(b_force: &DMatrix<f64>, intensity_n2_s: f64) -> DMatrix<f64> {
    b_force * b_force.transpose() * intensity_n2_s
}

/// The controller's exact zero-order-hold step.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerStep {
    pub h: f64,
    pub phi: DMatrix<f64>,
    pub gamma: DMatrix<f64>,
}

impl ControllerStep {
    /// A plain zero-order hold ([`zoh`]): the controller has no noise and
    /// no oscillator, so [`ExactStep`]'s Van Loan and noise factor would be
    /// work on zero matrices.
    pub fn new(ctrl: &ControllerStateSpace, h: f64) -> Result<ControllerStep> {
        check_step(h)?;
        let (phi, gamma) = zoh(&ctrl.a, &ctrl.b, h);
        Ok(ControllerStep { h, phi, gamma })
    }
}

/// `(cos Ωt, sin Ωt)` evaluated from the absolute time, so that the phase
/// never drifts however many steps are taken.
pub fn oscillator(speed_rad_s: f64, t: f64) -> DVector<f64> {
    let (s, c) = (speed_rad_s * t).sin_cos();
    DVector::from_vec(vec![c, s])
}

/// Plant step for a given `h`, built from the plant and its excitation.
pub fn plant_step(
    plant: &Plant,
    unbalance: &[Unbalance; 4],
    noise: &NoiseSpec,
    h: f64,
) -> Result<ExactStep> {
    let b_osc = &plant.b_force * unbalance_force_map(unbalance, plant.speed_rad_s);
    let q = force_noise_q(&plant.b_force, noise.force_intensity_n2_s);
    ExactStep::new(&plant.a, &plant.b_current, &b_osc, &q, plant.speed_rad_s, h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::correlation::stationary_covariance_discrete;
    use crate::{Model, RotorAmbSystem};

    fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        (a - b).norm() / b.norm()
    }

    #[test]
    fn factor_reproduces_the_exact_noise_covariance() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        for model in [Model::Full, Model::Reduced] {
            let plant = sys.plant(model, sys.spec.operation.speed_rad_s).unwrap();
            for h in [1e-5, 1e-4, 1e-3] {
                let s = plant_step(&plant, &sys.unbalance(), &sys.noise(), h).unwrap();
                let (n, r) = s.noise_factor.shape();
                let e = rel(
                    &(&s.noise_factor * s.noise_factor.transpose()),
                    &s.noise_cov,
                );
                eprintln!(
                    "{model:?} h = {h:e}: rank {r} of {n}, tail {:.1e}, L L^T vs Qd {e:.1e}",
                    s.noise_tail
                );
                assert!(e < 1e-12, "{model:?} h = {h}: L L^T vs Qd {e:e}");
                assert!(
                    s.noise_tail <= NOISE_TAIL,
                    "{model:?} h = {h}: tail {}",
                    s.noise_tail
                );
                let residual = &s.noise_cov - &s.noise_factor * s.noise_factor.transpose();
                let tail = residual.trace() / s.noise_cov.trace();
                assert!(
                    (tail - s.noise_tail).abs() < 1e-14,
                    "reported tail {} vs residual trace {tail}",
                    s.noise_tail
                );
                if model == Model::Full && h == 1e-4 {
                    assert!(
                        r < n,
                        "the factor should drop the rounding-level directions: rank {r}"
                    );
                }
            }
        }
    }

    /// The sampled loop (Gauss-Seidel, no sensor noise) driven by `L L^T`
    /// instead of `Qd`: its stationary covariance must not move beyond the
    /// level the previous full eigen-root reached through rounding.
    #[test]
    fn loop_covariance_with_the_factor_equals_the_exact_one() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let (ctrl, h) = (sys.controller(), 1e-4);
        let noise = NoiseSpec {
            force_intensity_n2_s: sys.spec.noise.intensity_n2_s,
            sensor_intensity_m2_s: 0.0,
            disc_intensity_m2_s: 0.0,
            disc_velocity_intensity_m2_per_s: 0.0,
        };
        let plant = sys
            .plant(Model::Full, sys.spec.operation.speed_rad_s)
            .unwrap();
        let p = plant_step(&plant, &[Unbalance::default(); 4], &noise, h).unwrap();
        let c = ControllerStep::new(&ctrl, h).unwrap();
        let (np, nc) = (plant.n_states(), ctrl.a.nrows());
        let gc_cs = &c.gamma * &plant.c_sensor;
        let mut f = DMatrix::zeros(np + nc, np + nc);
        let mut g = DMatrix::zeros(np + nc, np);
        f.view_mut((0, 0), (np, np)).copy_from(&p.phi);
        f.view_mut((0, np), (np, nc))
            .copy_from(&(&p.gamma_input * &ctrl.c));
        f.view_mut((np, 0), (nc, np)).copy_from(&(&gc_cs * &p.phi));
        f.view_mut((np, np), (nc, nc))
            .copy_from(&(&c.phi + &gc_cs * &p.gamma_input * &ctrl.c));
        g.view_mut((0, 0), (np, np)).fill_with_identity();
        g.view_mut((np, 0), (nc, np)).copy_from(&gc_cs);
        let stationary = |qd: &DMatrix<f64>| {
            let q = &g * qd * g.transpose();
            stationary_covariance_discrete(&f, &((&q + q.transpose()) * 0.5)).unwrap()
        };
        let exact = stationary(&p.noise_cov);
        let got = stationary(&(&p.noise_factor * p.noise_factor.transpose()));
        let cs = DMatrix::from_fn(4, np + nc, |i, j| {
            if j < np {
                plant.c_sensor[(i, j)]
            } else {
                0.0
            }
        });
        let e_sensor = rel(
            &(&cs * &got * cs.transpose()),
            &(&cs * &exact * cs.transpose()),
        );
        let e_var = (0..np + nc)
            .map(|i| ((got[(i, i)] - exact[(i, i)]) / exact[(i, i)]).abs())
            .fold(0.0, f64::max);
        eprintln!("sensor covariance {e_sensor:.1e}, largest state variance change {e_var:.1e}");
        assert!(
            e_sensor < 1e-8 && e_var < 1e-5,
            "sensor covariance {e_sensor:e}, state variance {e_var:e}"
        );
    }

    #[test]
    fn factor_of_a_known_low_rank_covariance() {
        // Q = G G^T with G 10 x 3 of widely spread scales: rank 3 exactly.
        let g = DMatrix::from_fn(10, 3, |i, j| {
            ((i * 7 + j * 5) % 11) as f64 - 5.0 + 1e-3 * i as f64
        }) * 1e-4;
        let q = &g * g.transpose();
        let (l, tail) = noise_factor(&q, NOISE_TAIL);
        assert_eq!(l.ncols(), 3);
        assert!(rel(&(&l * l.transpose()), &q) < 1e-14 && tail < 1e-15);
        let (l0, t0) = noise_factor(&DMatrix::zeros(5, 5), NOISE_TAIL);
        assert_eq!((l0.shape(), t0), ((5, 0), 0.0));
        let mut bad = q.clone();
        bad[(2, 3)] = f64::NAN;
        assert!(noise_factor(&bad, NOISE_TAIL).0.iter().all(|v| v.is_nan()));
    }

    /// Masters that keep time in integer nanoseconds may build the step from
    /// an `h` a few ulps off: the factor, hence the noise, must follow
    /// continuously (the pivot order must not flip between the y/z pairs).
    #[test]
    fn factor_is_continuous_in_the_step() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let plant = sys
            .plant(Model::Full, sys.spec.operation.speed_rad_s)
            .unwrap();
        let factor = |h: f64| {
            plant_step(&plant, &sys.unbalance(), &sys.noise(), h)
                .unwrap()
                .noise_factor
        };
        for h in [1e-4, 5e-5, 2e-4] {
            let l = factor(h);
            for ulps in [1i64, -1, 1000] {
                let l2 = factor(f64::from_bits((h.to_bits() as i64 + ulps) as u64));
                assert_eq!(l.shape(), l2.shape(), "h = {h}, {ulps} ulps");
                let e = rel(&l2, &l);
                assert!(e < 1e-9, "h = {h}, {ulps} ulps: factor moved by {e:e}");
            }
        }
    }
}
