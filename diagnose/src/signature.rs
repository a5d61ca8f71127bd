//! Model-based location and severity: which fault, where and how bad, best
//! explains the change of a run's correlations against the healthy runs.
//!
//! Why a second path beside the networks. The paper locates a fault from
//! which pair of networks deviates most. On this rotor that rule cannot
//! work for s1 and s3: the bearing discs d1, d4 are held by the AMBs, so a
//! fault anywhere in s1 moves the correlations at d2 and d3 (A2, A3) far more
//! than at d1 (A1), the pattern of a fault in s2 near d2. What tells the
//! segments apart is the *shape* of the change across all correlations and
//! lags, and that shape is what the Ljapunov oracle (Eq. 21) predicts.
//!
//! Method. For each candidate fault `c` (the paper's nine: three segments x
//! near-left, centre, near-right; L_d = 0.02 m, xi = 0.7) the oracle gives
//! the change `delta_c` of every feature (the networks' correlation terms at
//! every lag) against the healthy rotor. A run's change `d` is its features
//! minus the mean of the healthy training runs (so the data, not the model,
//! sets the baseline; the model only sets the direction). Per candidate, a
//! generalised least-squares fit `d ~ s delta_c`, weighted by the inverse of
//! the covariance of the feature estimates (Bartlett's formula on the
//! oracle's correlations, all pairs of features), gives the scale `s >= 0`
//! and the misfit `J_c`. The best candidate has the smallest misfit. Severity: the zone's compliance
//! scales with `1/xi - 1`, so `xi_est = 1 / (1 + s (1/0.7 - 1))` (checked
//! against the oracle at xi = 0.9: the effect is 0.256 of xi = 0.7's,
//! compliance scaling predicts 0.259).
//!
//! With the full covariance the misfits are chi-square: probabilities are
//! `p_c ~ exp(-(J_c - J_min) / 2)`, and `J_0 - J_min` is a detection
//! statistic with a known healthy distribution. What the oracle's covariance
//! misses (the unbalance's synchronous component, the sampled loop, the
//! mesh) the healthy runs measure: `kappa`, their mean leave-one-out misfit
//! per feature, scales the covariance (never below 1).

use nalgebra::{DMatrix, DVector};
use rotor_core::correlation::{output_correlations, stationary_covariance};
use rotor_core::fault::FaultPosition;
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::{Model as FeModel, RotorAmbSystem, RotorSpec};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::features::{FeatureSpec, RunFeatures, Term};

/// xi of the candidate faults (the paper's).
pub const CANDIDATE_XI: f64 = PaperCase::XI;
/// Elements per segment of the oracle's mesh: every candidate zone is an element.
const ORACLE_ELEMENTS: usize = 3;
/// Correlation horizon of the Bartlett sums [s] (the loop's correlation time is ~40 ms).
const BARTLETT_HORIZON_S: f64 = 0.5;

/// The unique correlation terms of the networks, first-seen order, and
/// where each is found in [`RunFeatures`]: `(network, Some(input) | None = output)`.
pub fn terms(spec: &FeatureSpec) -> Vec<(Term, usize, Option<usize>)> {
    let mut out: Vec<(Term, usize, Option<usize>)> = Vec::new();
    for (n, net) in spec.networks.iter().enumerate() {
        let all = net
            .inputs
            .iter()
            .enumerate()
            .map(|(i, t)| (t, Some(i)))
            .chain(std::iter::once((&net.output, None)));
        for (t, at) in all {
            if !out.iter().any(|(u, _, _)| u.label == t.label) {
                out.push((t.clone(), n, at));
            }
        }
    }
    out
}

/// A run's features as one vector: term-major, lags within.
pub fn run_vector(spec: &FeatureSpec, run: &RunFeatures) -> Vec<f64> {
    let mut v = Vec::new();
    for (_, n, at) in terms(spec) {
        let s = &run.nets[n];
        for k in 0..spec.lags {
            v.push(match at {
                Some(i) => s.x[k][i],
                None => s.y[k],
            });
        }
    }
    v
}

/// The oracle's expected feature vector ([`run_vector`] order) of a rotor
/// sampled every `dt` seconds.
pub fn oracle_features(rotor: &RotorSpec, spec: &FeatureSpec, dt: f64) -> Result<Vec<f64>> {
    Ok(oracle(rotor, spec, dt, false)?.0)
}

/// Oracle features of one rotor, and (if asked) the covariance of their
/// estimates for one sample.
fn oracle(
    rotor: &RotorSpec,
    spec: &FeatureSpec,
    dt: f64,
    with_cov: bool,
) -> Result<(Vec<f64>, Option<DMatrix<f64>>)> {
    let sys = RotorAmbSystem::from_spec(rotor)?;
    let cl = sys.closed_loop(FeModel::Full, rotor.operation.speed_rad_s)?;
    let q = &cl.b_force * sys.noise_intensity() * cl.b_force.transpose();
    // Eq. (21)
    let p = stationary_covariance(&cl.a, &q)?;
    let signals = spec.signals();
    let c = cl.output_matrix(&signals).map_err(|e| {
        Error::Diagnosis(format!(
            "model-based location: {e}: the rotor model has no counterpart"
        ))
    })?;
    let idx = |s: &str| {
        signals
            .iter()
            .position(|x| x == s)
            .expect("term signal listed by FeatureSpec::signals")
    };
    let ts = terms(spec);
    // R(tau) = C P e^{A^T tau} C^T, tau >= 0 (DESIGN-NOTES 4).
    let r = output_correlations(&p, &cl.a, &c, spec.decimate as f64 * dt, spec.lags - 1);
    let mut values = Vec::with_capacity(ts.len() * spec.lags);
    for (t, _, _) in &ts {
        for rk in &r {
            values.push(
                t.pairs
                    .iter()
                    .map(|(a, b)| rk[(idx(a), idx(b))])
                    .sum::<f64>()
                    / t.pairs.len() as f64,
            );
        }
    }
    let cov = if with_cov {
        Some(feature_covariance(&cl.a, &p, &c, spec, dt, &ts, &idx))
    } else {
        None
    };
    Ok((values, cov))
}

/// Covariance of the feature estimates for one sample (divide by n for n
/// samples), Gaussian processes (Bartlett 1946, via Isserlis):
/// `cov(R_ab(k), R_cd(l)) = (1/n) sum_m [R_ac(m) R_bd(m + l - k) + R_ad(m + l + k) R_bc(m)]`,
/// `m` over the correlation horizon; a term's planes are averaged.
fn feature_covariance(
    a: &DMatrix<f64>,
    p: &DMatrix<f64>,
    c: &DMatrix<f64>,
    spec: &FeatureSpec,
    dt: f64,
    ts: &[(Term, usize, Option<usize>)],
    idx: &dyn Fn(&str) -> usize,
) -> DMatrix<f64> {
    let l = spec.lags;
    let dd = spec.decimate as isize;
    let mh = (BARTLETT_HORIZON_S / dt).ceil() as isize;
    let mt = mh + 2 * (l as isize - 1) * dd + 1;
    let ns = c.nrows();
    // seq[x * ns + y][m + mt] = R_xy(m), m in [-mt, mt].
    let width = (2 * mt + 1) as usize;
    let mut seq = vec![vec![0.0; width]; ns * ns];
    for (m, r) in output_correlations(p, a, c, dt, mt as usize)
        .iter()
        .enumerate()
    {
        let m = m as isize;
        for x in 0..ns {
            for y in 0..ns {
                seq[x * ns + y][(mt + m) as usize] = r[(x, y)];
                seq[y * ns + x][(mt - m) as usize] = r[(x, y)];
            }
        }
    }
    let pairs: Vec<Vec<(usize, usize)>> = ts
        .iter()
        .map(|(t, _, _)| t.pairs.iter().map(|(a, b)| (idx(a), idx(b))).collect())
        .collect();
    let nf = ts.len() * l;
    let mut cov = DMatrix::zeros(nf, nf);
    let nl = l as isize;
    for t1 in 0..ts.len() {
        for t2 in t1..ts.len() {
            let mut block = DMatrix::<f64>::zeros(l, l);
            for &(pa, pb) in &pairs[t1] {
                for &(pc, pd) in &pairs[t2] {
                    // c1[j + l - 1] at lag difference j D, c2[i] at lag sum i D.
                    // sum over m = -mh..=mh of R_x(m) R_y(m + shift): a dot
                    // product of two windows of the sequences (most of a
                    // bank's build, hence the vectorised one)
                    let win = |x: usize, y: usize, shift: isize| {
                        &seq[x * ns + y][(mt - mh + shift) as usize..=(mt + mh + shift) as usize]
                    };
                    let c1: Vec<f64> = (-(nl - 1)..nl)
                        .map(|j| rotor_core::linalg::dot(win(pa, pc, 0), win(pb, pd, j * dd)))
                        .collect();
                    let c2: Vec<f64> = (0..2 * nl - 1)
                        .map(|i| rotor_core::linalg::dot(win(pa, pd, i * dd), win(pb, pc, 0)))
                        .collect();
                    for k1 in 0..l {
                        for k2 in 0..l {
                            block[(k1, k2)] += c1[k2 + l - 1 - k1] + c2[k1 + k2];
                        }
                    }
                }
            }
            block /= (pairs[t1].len() * pairs[t2].len()) as f64;
            cov.view_mut((t1 * l, t2 * l), (l, l)).copy_from(&block);
            if t2 != t1 {
                cov.view_mut((t2 * l, t1 * l), (l, l))
                    .copy_from(&block.transpose());
            }
        }
    }
    cov
}

/// One candidate fault and the change of the features it causes.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub segment: Segment,
    pub position: FaultPosition,
    pub delta: Vec<f64>,
}

/// The oracle's predictions for a rotor, a feature set and a sampling
/// interval, with the feature covariance factored for generalised least squares.
#[derive(Debug, Clone)]
pub struct Bank {
    pub healthy: Vec<f64>,
    pub candidates: Vec<Candidate>,
    /// Cholesky factor of the one-sample feature covariance (+ a ridge).
    chol: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// `Sigma^-1 delta_c` and `delta_c^T Sigma^-1 delta_c` per candidate.
    g: Vec<DVector<f64>>,
    b: Vec<f64>,
    /// Relative ridge added to the covariance's diagonal.
    pub ridge: f64,
}

impl Bank {
    pub fn build(rotor: &RotorSpec, spec: &FeatureSpec, dt: f64) -> Result<Bank> {
        let mut base = rotor.clone();
        base.fault = None;
        for e in &mut base.shaft.elements_per_segment {
            *e = (*e).max(ORACLE_ELEMENTS);
        }
        let (healthy, cov) = oracle(&base, spec, dt, true)?;
        let cov = cov.expect("asked for");
        let mut candidates = Vec::new();
        for case in PaperCase::all() {
            let mut s = base.clone();
            s.fault = Some(case.fault());
            let (v, _) = oracle(&s, spec, dt, false)?;
            candidates.push(Candidate {
                segment: case.segment,
                position: case.position,
                delta: v.iter().zip(&healthy).map(|(a, b)| a - b).collect(),
            });
        }
        // The features are nearly dependent (neighbouring lags, the same modes
        // in every signal): the smallest ridge that factors, from 1e-8.
        let scale = cov.diagonal().mean();
        let mut ridge = 1e-8;
        let chol = loop {
            let mut m = cov.clone();
            for i in 0..m.nrows() {
                m[(i, i)] += ridge * scale;
            }
            if let Some(l) = rotor_core::linalg::cholesky_lower(&m) {
                break nalgebra::Cholesky::pack_dirty(l);
            }
            ridge *= 10.0;
            if ridge > 1.0 {
                return Err(Error::Diagnosis(
                    "model-based location: the feature covariance does not factor".into(),
                ));
            }
        };
        let g: Vec<DVector<f64>> = candidates
            .iter()
            .map(|c| chol.solve(&DVector::from_column_slice(&c.delta)))
            .collect();
        let b = candidates
            .iter()
            .zip(&g)
            .map(|(c, g)| DVector::from_column_slice(&c.delta).dot(g))
            .collect();
        Ok(Bank {
            healthy,
            candidates,
            chol,
            g,
            b,
            ridge,
        })
    }

    pub fn n_features(&self) -> usize {
        self.healthy.len()
    }

    /// `d^T Sigma1^-1 d` and `g_c^T d` for a change `d`.
    fn project(&self, d: &[f64]) -> (f64, Vec<f64>) {
        let dv = DVector::from_column_slice(d);
        let j = dv.dot(&self.chol.solve(&dv));
        (j, self.g.iter().map(|g| g.dot(&dv)).collect())
    }
}

/// What the training runs contribute: the baseline and the inflation `kappa`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// The rotor the oracle is built from (the shipped one unless `--rotor`).
    pub rotor: RotorSpec,
    /// Mean feature vector of the healthy training runs.
    pub mean: Vec<f64>,
    pub runs: usize,
    /// Leave-one-out misfit `J_0` of each healthy run against the others.
    pub j0: Vec<f64>,
    pub kappa: f64,
}

impl Baseline {
    /// The mean of the healthy runs, and `kappa`: the mean leave-one-out
    /// `J_0` per feature (1 if the oracle's covariance is the truth).
    pub fn from_runs(
        rotor: &RotorSpec,
        spec: &FeatureSpec,
        bank: &Bank,
        runs: &[RunFeatures],
    ) -> Baseline {
        let vs: Vec<Vec<f64>> = runs.iter().map(|r| run_vector(spec, r)).collect();
        let m = vs.len();
        let nf = bank.n_features();
        let mean: Vec<f64> = (0..nf)
            .map(|f| vs.iter().map(|v| v[f]).sum::<f64>() / m as f64)
            .collect();
        let j0: Vec<f64> = (0..m)
            .map(|i| {
                let d: Vec<f64> = (0..nf)
                    .map(|f| vs[i][f] - (mean[f] * m as f64 - vs[i][f]) / (m - 1) as f64)
                    .collect();
                let w = runs[i].n as f64 / (1.0 + 1.0 / (m - 1) as f64);
                w * bank.project(&d).0
            })
            .collect();
        let kappa = (j0.iter().sum::<f64>() / m as f64 / nf as f64).max(1.0);
        Baseline {
            rotor: rotor.clone(),
            mean,
            runs: m,
            j0,
            kappa,
        }
    }
}

/// One explanation of a run's change.
#[derive(Debug, Clone, Serialize)]
pub struct Hypothesis {
    pub segment: Segment,
    pub position: FaultPosition,
    /// Fitted multiple of the candidate's change (1 = the candidate's xi).
    pub scale: f64,
    /// Equivalent xi_s = xi_b of a 0.02 m zone.
    pub xi: f64,
    /// Generalised least-squares misfit (chi-square units after `kappa`).
    pub misfit: f64,
    pub probability: f64,
}

/// The result of the model-based fit, best hypothesis first.
#[derive(Debug, Clone, Serialize)]
pub struct ModelFit {
    /// Misfit of "no change" (the healthy hypothesis).
    pub misfit_healthy: f64,
    /// Detection statistic: `misfit_healthy - best misfit`.
    pub statistic: f64,
    /// `P(statistic >= observed)` for a healthy run: each candidate's
    /// reduction is a half chi-square(1), Bonferroni over the candidates.
    pub p_value: f64,
    pub kappa: f64,
    pub features: usize,
    pub hypotheses: Vec<Hypothesis>,
}

pub fn fit(
    bank: &Bank,
    base: &Baseline,
    spec: &FeatureSpec,
    run: &RunFeatures,
) -> Result<ModelFit> {
    fit_vector(bank, base, &run_vector(spec, run), run.n)
}

/// [`fit`] on a feature vector ([`run_vector`] order) estimated from `n` samples.
pub fn fit_vector(bank: &Bank, base: &Baseline, x: &[f64], n: usize) -> Result<ModelFit> {
    if x.len() != base.mean.len() || x.len() != bank.n_features() {
        return Err(Error::Diagnosis(format!(
            "model-based location: {} features in the run, {} in the model",
            x.len(),
            base.mean.len()
        )));
    }
    // Covariance of d = x - mean: Sigma1 (1 + 1/m) kappa / n.
    let w = n as f64 / ((1.0 + 1.0 / base.runs.max(1) as f64) * base.kappa);
    let d: Vec<f64> = x.iter().zip(&base.mean).map(|(a, b)| a - b).collect();
    let (jd, gd) = bank.project(&d);
    let misfit_healthy = w * jd;
    let k_xi = 1.0 / CANDIDATE_XI - 1.0;
    let mut hyps: Vec<Hypothesis> = bank
        .candidates
        .iter()
        .zip(gd.iter().zip(&bank.b))
        .map(|(c, (&gd, &b))| {
            let (a, b) = (w * gd, w * b);
            let s = if b > 0.0 { (a / b).max(0.0) } else { 0.0 };
            let misfit = misfit_healthy - s * (2.0 * a - s * b);
            Hypothesis {
                segment: c.segment,
                position: c.position,
                scale: s,
                xi: 1.0 / (1.0 + s * k_xi),
                misfit,
                probability: 0.0,
            }
        })
        .collect();
    hyps.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
    let jmin = hyps[0].misfit;
    let z: f64 = hyps.iter().map(|h| (-(h.misfit - jmin) / 2.0).exp()).sum();
    for h in &mut hyps {
        h.probability = (-(h.misfit - jmin) / 2.0).exp() / z;
    }
    let statistic = (misfit_healthy - jmin).max(0.0);
    let p_value = (hyps.len() as f64 * crate::stats::t_sf(statistic.sqrt(), 1e12)).min(1.0);
    Ok(ModelFit {
        misfit_healthy,
        statistic,
        p_value,
        kappa: base.kappa,
        features: x.len(),
        hypotheses: hyps,
    })
}
