//! The compatibility equations Eq. (23)-(26), coefficients by least squares.
//!
//! For a stationary state `x' = A x + w`, `d/dtau R_xx(tau) = R_xx(tau) A^T`
//! for `tau > 0` (docs/design.md#ljapunov-oracle): for the velocity `ydot_i` of disc `i` and
//! any measured reference signal `a`,
//! `d/dtau R_{a ydot_i}(tau) = sum_j k_ij R_{a y_j}(tau) + sum_j c_ij R_{a ydot_j}(tau) + bearing terms`,
//! the noise dropping out because future forces are uncorrelated with past
//! states. At `tau = 0` with `a = y_i` this is Eq. (23)-(26) (`R_{y ydot}(0) = 0`,
//! `R_{y yddot}(0) = -R_{ydot ydot}`). Written for every lag `tau_k` (k = 1..K)
//! and every reference (the four displacements and velocities of the plane)
//! it is an overdetermined linear system in the coefficients, solved by least
//! squares (SVD) per disc: `k_ij` and `c_ij` are the stiffness and damping
//! terms of `A_m*` (Eq. 19) seen through the measurements, the derivative a
//! central difference of the recorded lags. Equations (23) and (26) add the
//! bearing force through the recorded controller states `x_i1c..x_i3c` (the
//! three of Table 3; the other three are not recorded, so those coefficients
//! are effective ones).
//!
//! The rotations `phi` of Eq. (24)-(25) are not measured: the estimated
//! `k_ij` belong to the translational model that condenses them, and are
//! biased against Fig. 4's model alike for a healthy and a faulty rotor. What
//! the method reads is the *change* of the coefficients against healthy runs
//! (Eq. 24-25 "only sensitive to shaft stiffness associated to nodes 2 and 3").
//! The change is turned into a stiffness loss per segment by least squares on
//! the oracle's coefficient changes for a uniform 10 % loss of each segment.

use nalgebra::{DMatrix, DVector};
use rotor_core::fault::ShaftFault;
use rotor_core::spec::Segment;
use rotor_core::RotorSpec;
use serde::Serialize;

use crate::corr::Estimator;
use crate::error::{Error, Result};
use crate::features::{term, FeatureSpec, NetworkDef, Planes, Sig, Term};
use crate::signature::oracle_features;

fn refs() -> Vec<Sig> {
    (1..=4).map(Sig::Y).chain((1..=4).map(Sig::V)).collect()
}

fn targets() -> Vec<Sig> {
    let mut t: Vec<Sig> = (1..=4).map(Sig::Y).chain((1..=4).map(Sig::V)).collect();
    for i in [1, 4] {
        t.extend((1..=3).map(|j| Sig::X(i, j)));
    }
    t
}

/// The correlations the equations need, as a feature set: `R_{a b}` for every
/// reference `a` and target `b`, lags `0..=K+1` at every sample.
pub fn feature_spec(lags: usize, planes: Planes, skip_s: f64) -> FeatureSpec {
    let inputs: Vec<Term> = refs()
        .into_iter()
        .flat_map(|a| targets().into_iter().map(move |b| term(a, b, planes)))
        .collect();
    let output = inputs[0].clone();
    FeatureSpec {
        lags: lags + 2,
        decimate: 1,
        skip_s,
        remove_mean: true,
        estimator: Estimator::Unbiased,
        planes,
        networks: vec![NetworkDef {
            name: "compat".into(),
            node: 0,
            inputs,
            output,
        }],
    }
}

/// The estimated coefficients of one disc's equation.
#[derive(Debug, Clone, Serialize)]
pub struct Equation {
    /// Paper number of the equation (23..26) and its disc.
    pub equation: usize,
    pub disc: usize,
    /// `k_i1..k_i4` [1/s^2], `c_i1..c_i4` [1/s], then the bearing terms.
    pub names: Vec<String>,
    pub values: Vec<f64>,
    /// RMS residual / RMS left side.
    pub residual: f64,
}

/// Least squares of Eq. (23)-(26) on a feature vector of [`feature_spec`]
/// (run_vector order), sampled every `dt` seconds.
pub fn estimate(x: &[f64], lags: usize, dt: f64) -> Result<Vec<Equation>> {
    let l = lags + 2;
    let tg = targets();
    let nt = tg.len();
    if x.len() != refs().len() * nt * l {
        return Err(Error::Diagnosis(format!(
            "compatibility equations: {} correlation values, expected {}",
            x.len(),
            refs().len() * nt * l
        )));
    }
    let r = |a: usize, b: Sig, k: usize| {
        x[(a * nt + tg.iter().position(|t| *t == b).expect("target")) * l + k]
    };
    (1..=4)
        .map(|i| {
            let mut cols: Vec<(String, Sig)> = (1..=4)
                .map(|j| (format!("k_{i}{j}"), Sig::Y(j)))
                .chain((1..=4).map(|j| (format!("c_{i}{j}"), Sig::V(j))))
                .collect();
            if i == 1 || i == 4 {
                cols.extend((1..=3).map(|j| (format!("b_{i} c_y{i}{j}"), Sig::X(i, j))));
            }
            let rows = refs().len() * lags;
            let mut m = DMatrix::zeros(rows, cols.len());
            let mut y = DVector::zeros(rows);
            for a in 0..refs().len() {
                for k in 1..=lags {
                    let row = a * lags + k - 1;
                    // Eq. (23)-(26) at lag tau_k: the derivative of R_{a ydot_i}.
                    y[row] = (r(a, Sig::V(i), k + 1) - r(a, Sig::V(i), k - 1)) / (2.0 * dt);
                    for (c, (_, s)) in cols.iter().enumerate() {
                        m[(row, c)] = r(a, *s, k);
                    }
                }
            }
            let scale: Vec<f64> = (0..cols.len())
                .map(|c| m.column(c).amax().max(f64::MIN_POSITIVE))
                .collect();
            for (c, s) in scale.iter().enumerate() {
                m.column_mut(c).scale_mut(1.0 / s);
            }
            let sol = m.clone().svd(true, true).solve(&y, 1e-12).map_err(|e| {
                Error::Diagnosis(format!("compatibility equation of disc {i}: {e}"))
            })?;
            let res = (&m * &sol - &y).norm() / y.norm().max(f64::MIN_POSITIVE);
            Ok(Equation {
                equation: 22 + i,
                disc: i,
                names: cols.into_iter().map(|(n, _)| n).collect(),
                values: sol.iter().zip(&scale).map(|(v, s)| v / s).collect(),
                residual: res,
            })
        })
        .collect()
}

/// The stiffness coefficients `k_ij` of all four equations, in order.
pub fn stiffness(eqs: &[Equation]) -> Vec<f64> {
    eqs.iter().flat_map(|e| e.values[..4].to_vec()).collect()
}

/// Coefficient changes of a uniform 10 % stiffness loss of each segment,
/// from the oracle (zone = the segment less 5 mm at each disc).
pub struct Sensitivity {
    pub per_segment: [Vec<f64>; 3],
}

impl Sensitivity {
    pub const LOSS: f64 = 0.1;

    pub fn build(rotor: &RotorSpec, fs: &FeatureSpec, lags: usize, dt: f64) -> Result<Sensitivity> {
        let base = oracle_rotor(rotor, None);
        let k0 = stiffness(&estimate(&oracle_features(&base, fs, dt)?, lags, dt)?);
        let mut per = Vec::new();
        for seg in Segment::ALL {
            let (a, b) = (
                rotor.discs[seg.index()].position_m,
                rotor.discs[seg.index() + 1].position_m,
            );
            let f = ShaftFault {
                segment: None,
                position: None,
                start_m: Some(a + 0.005),
                length_m: b - a - 0.01,
                xi_s: 1.0 - Self::LOSS,
                xi_b: 1.0 - Self::LOSS,
            };
            let k = stiffness(&estimate(
                &oracle_features(&oracle_rotor(rotor, Some(f)), fs, dt)?,
                lags,
                dt,
            )?);
            per.push(k.iter().zip(&k0).map(|(a, b)| a - b).collect());
        }
        let [s1, s2, s3]: [Vec<f64>; 3] = per.try_into().expect("three segments");
        Ok(Sensitivity {
            per_segment: [s1, s2, s3],
        })
    }

    /// Oracle coefficient change of a given fault (the "true" change of a simulated run).
    pub fn fault_change(
        rotor: &RotorSpec,
        fault: ShaftFault,
        fs: &FeatureSpec,
        lags: usize,
        dt: f64,
    ) -> Result<Vec<f64>> {
        let k0 = stiffness(&estimate(
            &oracle_features(&oracle_rotor(rotor, None), fs, dt)?,
            lags,
            dt,
        )?);
        let k = stiffness(&estimate(
            &oracle_features(&oracle_rotor(rotor, Some(fault)), fs, dt)?,
            lags,
            dt,
        )?);
        Ok(k.iter().zip(&k0).map(|(a, b)| a - b).collect())
    }

    /// Stiffness loss per segment (fraction, equivalent uniform) and its
    /// standard error, weighted least squares with the healthy spread `sd`.
    pub fn fit(&self, change: &[f64], sd: &[f64]) -> ([f64; 3], [f64; 3]) {
        let n = change.len();
        let w: Vec<f64> = sd.iter().map(|s| 1.0 / s.max(f64::MIN_POSITIVE)).collect();
        let j = DMatrix::from_fn(n, 3, |r, c| self.per_segment[c][r] * w[r] / Self::LOSS);
        let y = DVector::from_iterator(n, change.iter().zip(&w).map(|(d, w)| d * w));
        let jtj = j.transpose() * &j;
        let Some(inv) = jtj.clone().try_inverse() else {
            return ([f64::NAN; 3], [f64::NAN; 3]);
        };
        let th = &inv * j.transpose() * y;
        (
            [th[0], th[1], th[2]],
            [inv[(0, 0)].sqrt(), inv[(1, 1)].sqrt(), inv[(2, 2)].sqrt()],
        )
    }
}

fn oracle_rotor(rotor: &RotorSpec, fault: Option<ShaftFault>) -> RotorSpec {
    let mut s = rotor.clone();
    for e in &mut s.shaft.elements_per_segment {
        *e = (*e).max(3);
    }
    s.fault = fault;
    s
}
