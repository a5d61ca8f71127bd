//! Levenberg-Marquardt training of an [`Mlp`] on a sum of squared errors,
//! with validation-based early stopping (the scheme of MATLAB's `trainlm`,
//! which the paper used): each iteration solves `(J^T J + mu I) d = -J^T r`,
//! accepts `w + d` if the training error falls (then `mu *= mu_dec`), else
//! raises `mu *= mu_inc` and retries. Training stops at `max_iter`, when
//! `mu > mu_max`, when the gradient is below `min_grad`, or after
//! `max_fail` accepted steps without a better validation error; the
//! weights with the best validation error are kept.
//!
//! Hand-written: the `levenberg-marquardt` crate (0.15) is built on
//! nalgebra 0.34, the workspace pins 0.35.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::mlp::Mlp;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LmOptions {
    pub max_iter: usize,
    pub mu0: f64,
    pub mu_dec: f64,
    pub mu_inc: f64,
    pub mu_max: f64,
    pub min_grad: f64,
    /// Accepted steps without a validation improvement before stopping.
    pub max_fail: usize,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iter: 300,
            mu0: 1e-3,
            mu_dec: 0.1,
            mu_inc: 10.0,
            mu_max: 1e10,
            min_grad: 1e-9,
            max_fail: 8,
        }
    }
}

/// Samples as rows of `x` with targets `y`.
#[derive(Debug, Clone)]
pub struct Data {
    pub x: DMatrix<f64>,
    pub y: DVector<f64>,
}

impl Data {
    pub fn len(&self) -> usize {
        self.y.len()
    }

    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Mean squared error of `net` with weights `w`.
    pub fn mse(&self, net: &Mlp, w: &[f64]) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        let mut row = vec![0.0; self.x.ncols()];
        let mut s = 0.0;
        for i in 0..self.len() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = self.x[(i, j)];
            }
            let e = net.forward_with(w, &row) - self.y[i];
            s += e * e;
        }
        s / self.len() as f64
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stop {
    MaxIter,
    MuMax,
    MinGrad,
    Validation,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    pub train_mse: f64,
    /// `None` without validation data.
    pub val_mse: Option<f64>,
    pub iterations: usize,
    pub stop: Stop,
}

/// Trains `net` in place; returns the errors of the kept weights.
pub fn train(net: &mut Mlp, train: &Data, val: Option<&Data>, o: &LmOptions) -> Fit {
    train_observed(net, train, val, o, &mut |_| {})
}

/// Progress after an accepted step, for benchmarks and traces.
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// 1-based; one Jacobian evaluation each.
    pub iteration: usize,
    pub train_mse: f64,
    /// Training-error evaluations so far (the initial one and every trial step).
    pub evaluations: usize,
}

/// [`train`], calling `observe` after every accepted step.
pub fn train_observed(
    net: &mut Mlp,
    train: &Data,
    val: Option<&Data>,
    o: &LmOptions,
    observe: &mut dyn FnMut(Step),
) -> Fit {
    let p = net.weights.len();
    let n = train.len();
    let mut w = net.weights.clone();
    let mut mu = o.mu0;
    let mut jac = DMatrix::<f64>::zeros(n, p);
    let mut r = DVector::<f64>::zeros(n);
    let mut grad = vec![0.0; p];
    let mut row = vec![0.0; train.x.ncols()];
    let mut err = train.mse(net, &w);
    let mut evaluations = 1;
    let mut best = (val.map_or(err, |v| v.mse(net, &w)), w.clone(), err);
    let mut fails = 0;
    let mut stop = Stop::MaxIter;
    let mut iterations = 0;
    'outer: for it in 0..o.max_iter {
        iterations = it + 1;
        for i in 0..n {
            for (j, v) in row.iter_mut().enumerate() {
                *v = train.x[(i, j)];
            }
            r[i] = net.forward_grad(&w, &row, &mut grad) - train.y[i];
            for (k, g) in grad.iter().enumerate() {
                jac[(i, k)] = *g;
            }
        }
        let jtj = rotor_core::linalg::gram_in_nalgebra_order(&jac);
        let g = jac.tr_mul(&r);
        if g.amax() / n as f64 <= o.min_grad {
            stop = Stop::MinGrad;
            break;
        }
        loop {
            let mut a = jtj.clone();
            for k in 0..p {
                a[(k, k)] += mu;
            }
            // nalgebra's `a.cholesky()` and its `solve`, bit for bit, on slices.
            if let Some(l) = rotor_core::linalg::cholesky_in_nalgebra_order(&a) {
                let mut d = DMatrix::from_iterator(p, 1, g.iter().map(|v| -v));
                rotor_core::linalg::cholesky_solve_in_place(&l, &mut d);
                let trial: Vec<f64> = w.iter().zip(d.iter()).map(|(a, b)| a + b).collect();
                let e = train.mse(net, &trial);
                evaluations += 1;
                if e.is_finite() && e < err {
                    w = trial;
                    err = e;
                    mu = (mu * o.mu_dec).max(1e-20);
                    observe(Step {
                        iteration: iterations,
                        train_mse: err,
                        evaluations,
                    });
                    break;
                }
            }
            mu *= o.mu_inc;
            if mu > o.mu_max {
                stop = Stop::MuMax;
                break 'outer;
            }
        }
        match val {
            Some(v) => {
                let ve = v.mse(net, &w);
                if ve < best.0 {
                    best = (ve, w.clone(), err);
                    fails = 0;
                } else {
                    fails += 1;
                    if fails >= o.max_fail {
                        stop = Stop::Validation;
                        break;
                    }
                }
            }
            None => best = (err, w.clone(), err),
        }
    }
    net.weights = best.1;
    Fit {
        train_mse: best.2,
        val_mse: val.is_some().then_some(best.0),
        iterations,
        stop,
    }
}
