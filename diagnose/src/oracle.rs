//! The Ljapunov oracle (Eq. 21): the correlation features a rotor should
//! show, and the covariance of their estimates from a record.
//!
//! The model vector has two parts. First the networks' unique correlation
//! terms (each averaged over the planes, as the networks see them), then,
//! with two planes, the same terms' y-minus-z halves. The rotor, its
//! bearings, controller and noise are isotropic, so for a healthy rotor and
//! for any shaft damage (Eq. 13 weakens both planes alike) the differences
//! are zero in expectation; a fault of one bearing axis is the one thing
//! that makes them move. That is what tells a bearing fault from a shaft
//! fault next to the bearing, and the y axis from the z axis.
//!
//! Measurement noise: a white noise of variance `sigma_s^2` on a recorded
//! signal `s` adds `sigma_s^2` to `R_ss(0)` and nothing at any other lag;
//! it enters the covariance of the estimates the same way.

use nalgebra::{Complex, DMatrix, DVector};
use rotor_core::analysis::unbalance_response;
use rotor_core::correlation::{
    output_correlations_discrete, stationary_covariance, stationary_covariance_discrete,
};
use rotor_core::linalg::expm;
use rotor_core::stepper::{sampled_loop_matrices, Ordering};
use rotor_core::{Model as FeModel, RotorAmbSystem, RotorSpec};

use crate::corr::Correlations;
use crate::error::{Error, Result};
use crate::features::{FeatureSpec, Planes};

/// Correlation horizon of the Bartlett sums [s] (the loop's correlation time is ~40 ms).
pub const BARTLETT_HORIZON_S: f64 = 0.5;

/// One feature of the model vector at every lag: `sum_i sign_i R_{a_i b_i} / parts`.
#[derive(Debug, Clone, PartialEq)]
pub struct Combo {
    /// `R_y2_y1` (average) or `R_y2_y1 (y-z)` (plane difference).
    pub label: String,
    pub parts: Vec<(String, String, f64)>,
}

/// The model vector's definition for a feature set: combos x lags, combo-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub combos: Vec<Combo>,
    pub lags: usize,
    /// The leading combos that are plane averages (the rest are differences).
    pub n_average: usize,
}

impl Layout {
    pub fn new(spec: &FeatureSpec) -> Layout {
        let mut avg: Vec<Combo> = Vec::new();
        for net in &spec.networks {
            for t in net.inputs.iter().chain(std::iter::once(&net.output)) {
                if !avg.iter().any(|c| c.label == t.label) {
                    avg.push(Combo {
                        label: t.label.clone(),
                        parts: t
                            .pairs
                            .iter()
                            .map(|(a, b)| (a.clone(), b.clone(), 1.0))
                            .collect(),
                    });
                }
            }
        }
        let n_average = avg.len();
        let mut combos = avg.clone();
        if spec.planes == Planes::Yz {
            for c in &avg {
                combos.push(Combo {
                    label: format!("{} (y-z)", c.label),
                    parts: c
                        .parts
                        .iter()
                        .enumerate()
                        .map(|(i, (a, b, _))| {
                            (a.clone(), b.clone(), if i == 0 { 1.0 } else { -1.0 })
                        })
                        .collect(),
                });
            }
        }
        Layout {
            combos,
            lags: spec.lags,
            n_average,
        }
    }

    pub fn len(&self) -> usize {
        self.combos.len() * self.lags
    }

    pub fn is_empty(&self) -> bool {
        self.combos.is_empty()
    }

    /// Features of the plane averages only (the first part).
    pub fn n_average_features(&self) -> usize {
        self.n_average * self.lags
    }

    /// The model vector of a record's correlations (`index`: signal name ->
    /// row of `c`; lag `k` is sample `k * decimate`).
    pub fn of_correlations(
        &self,
        c: &Correlations,
        index: &dyn Fn(&str) -> usize,
        decimate: usize,
    ) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.len());
        for combo in &self.combos {
            let series: Vec<(&[f64], f64)> = combo
                .parts
                .iter()
                .map(|(a, b, s)| (c.get(index(a), index(b)).expect("pair computed"), *s))
                .collect();
            for k in 0..self.lags {
                let sum: f64 = series.iter().map(|(r, s)| s * r[k * decimate]).sum();
                v.push(sum / combo.parts.len() as f64);
            }
        }
        v
    }
}

/// How the features were measured: the record's sampling interval and the
/// variance of the white measurement noise on each signal of
/// [`FeatureSpec::signals`] (0 for a controller state, which is computed,
/// not measured).
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub dt: f64,
    pub noise_var: Vec<f64>,
    /// The communication step of the sampled loop that made the record [s]
    /// and its ordering; `None`: the continuous loop (a record of an analog
    /// controller, or of unknown origin).
    pub step_s: Option<f64>,
    pub ordering: Ordering,
}

impl Measurement {
    /// The measurement noise of `rotor`'s `[measurement_noise]` table.
    pub fn of_rotor(spec: &FeatureSpec, rotor: &RotorSpec, dt: f64) -> Measurement {
        Measurement {
            dt,
            step_s: None,
            ordering: Ordering::GaussSeidel,
            noise_var: spec
                .signals()
                .iter()
                .map(|s| rotor.measurement_noise.get(s).copied().unwrap_or(0.0))
                .collect(),
        }
    }

    /// Noise-free signals sampled every `dt` seconds.
    pub fn clean(spec: &FeatureSpec, dt: f64) -> Measurement {
        Measurement {
            dt,
            noise_var: vec![0.0; spec.signals().len()],
            step_s: None,
            ordering: Ordering::GaussSeidel,
        }
    }

    /// The same, for records of the sampled loop with step `step_s` (if known).
    pub fn sampled(mut self, step_s: Option<f64>, ordering: Ordering) -> Measurement {
        self.step_s = step_s;
        self.ordering = ordering;
        self
    }

    /// Record samples per communication step of a sampled loop (`dt / h`),
    /// refused unless a whole number.
    fn steps_per_sample(&self) -> Result<Option<usize>> {
        let Some(h) = self.step_s else {
            return Ok(None);
        };
        let r = self.dt / h;
        let n = r.round();
        if !(n >= 1.0 && (r - n).abs() <= 1e-6 * n) {
            return Err(Error::Diagnosis(format!(
                "the record's interval {:e} s is not a whole number of communication steps {h:e} s",
                self.dt
            )));
        }
        Ok(Some(n as usize))
    }
}

/// The oracle's expectation of the model vector, and (if asked) the
/// covariance of its estimate from one sample (divide by `n` for `n`).
#[derive(Debug, Clone)]
pub struct Prediction {
    pub features: Vec<f64>,
    pub covariance: Option<DMatrix<f64>>,
}

/// The stationary correlations of `rotor` at the operating speed of its
/// file, in the model vector's order.
pub fn predict(
    rotor: &RotorSpec,
    spec: &FeatureSpec,
    m: &Measurement,
    with_covariance: bool,
) -> Result<Prediction> {
    // No separate eigenvalue check of the loop (it cost as much as the rest
    // of a prediction): both Ljapunov solvers below refuse an unstable loop.
    let sys = RotorAmbSystem::without_loop_check(rotor)?;
    let cl = sys.closed_loop(FeModel::Full, rotor.operation.speed_rad_s)?;
    let unstable = |e: rotor_core::RotorError| {
        Error::Diagnosis(format!(
            "model-based location: the rotor model's closed loop at {} rad/s: {e}",
            rotor.operation.speed_rad_s
        ))
    };
    let signals = spec.signals();
    if m.noise_var.len() != signals.len() {
        return Err(Error::Diagnosis(format!(
            "model-based location: {} measurement-noise levels for {} signals",
            m.noise_var.len(),
            signals.len()
        )));
    }
    let c = cl.output_matrix(&signals).map_err(|e| {
        Error::Diagnosis(format!(
            "model-based location: {e}: the rotor model has no counterpart"
        ))
    })?;
    // The state's stationary covariance and its one-sample transition: the
    // continuous loop (Eq. 21) or, for a record of a sampled loop (an FMI
    // master, a digital controller), that loop exactly (at 10 kHz the
    // controller's fast states differ from the continuous loop's).
    let (p, sample_step) = match m.steps_per_sample()? {
        None => {
            let q = &cl.b_force * sys.noise_intensity() * cl.b_force.transpose();
            // Eq. (21)
            let p = stationary_covariance(&cl.a, &q).map_err(unstable)?;
            (p, expm(&(&cl.a * m.dt)))
        }
        Some(r) => {
            let h = m.step_s.expect("steps_per_sample");
            let (f, q) =
                sampled_loop_matrices(&cl.plant, &cl.controller, &sys.noise(), m.ordering, h)?;
            let p = stationary_covariance_discrete(&f, &q).map_err(unstable)?;
            (p, matrix_power(&f, r))
        }
    };
    let idx = |s: &str| {
        signals
            .iter()
            .position(|x| x == s)
            .expect("combo signal listed by FeatureSpec::signals")
    };
    let layout = Layout::new(spec);
    let lag_step = matrix_power(&sample_step, spec.decimate);
    // R(tau_k) = C P (Phi^T)^k C^T, tau >= 0.
    let r = output_correlations_discrete(&p, &lag_step, &c, spec.lags - 1);
    // The unbalance's steady response at 1X is in every record too:
    // R_ab(tau) = Re(Y_a conj(Y_b) e^{-i W tau}) / 2.
    let speed = rotor.operation.speed_rad_s;
    let y = unbalance_response(&cl.a, &cl.b_force, &c, &sys.unbalance(), speed);
    let tau = spec.decimate as f64 * m.dt;
    let mut features = Vec::with_capacity(layout.len());
    for combo in &layout.combos {
        for (k, rk) in r.iter().enumerate() {
            let rot = Complex::from_polar(1.0, -speed * tau * k as f64);
            let sum: f64 = combo
                .parts
                .iter()
                .map(|(a, b, s)| {
                    let (i, j) = (idx(a), idx(b));
                    let noise = if k == 0 && i == j {
                        m.noise_var[i]
                    } else {
                        0.0
                    };
                    let sync = 0.5 * (y[i] * y[j].conj() * rot).re;
                    s * (rk[(i, j)] + sync + noise)
                })
                .sum();
            features.push(sum / combo.parts.len() as f64);
        }
    }
    let covariance =
        with_covariance.then(|| covariance(&sample_step, &p, &c, spec, m, &layout, &idx));
    Ok(Prediction {
        features,
        covariance,
    })
}

/// `m^k` by repeated squaring.
fn matrix_power(m: &DMatrix<f64>, k: usize) -> DMatrix<f64> {
    let mut result = DMatrix::identity(m.nrows(), m.ncols());
    let mut base = m.clone();
    let mut e = k;
    while e > 0 {
        if e & 1 == 1 {
            result = &result * &base;
        }
        e >>= 1;
        if e > 0 {
            base = &base * &base;
        }
    }
    result
}

/// Covariance of the feature estimates for one sample (divide by n for n
/// samples), Gaussian processes (Bartlett 1946, via Isserlis):
/// `cov(R_ab(k), R_cd(l)) = (1/n) sum_m [R_ac(m) R_bd(m + l - k) + R_ad(m + l + k) R_bc(m)]`,
/// `m` over the correlation horizon; a combo's parts are summed with their
/// signs and divided by their number.
fn covariance(
    sample_step: &DMatrix<f64>,
    p: &DMatrix<f64>,
    c: &DMatrix<f64>,
    spec: &FeatureSpec,
    meas: &Measurement,
    layout: &Layout,
    idx: &dyn Fn(&str) -> usize,
) -> DMatrix<f64> {
    let l = spec.lags;
    let dt = meas.dt;
    let dd = spec.decimate as isize;
    let mh = (BARTLETT_HORIZON_S / dt).ceil() as isize;
    let mt = mh + 2 * (l as isize - 1) * dd + 1;
    let ns = c.nrows();
    // seq[x * ns + y][m + mt] = R_xy(m), m in [-mt, mt].
    let width = (2 * mt + 1) as usize;
    let mut seq = vec![vec![0.0; width]; ns * ns];
    for (m, r) in output_correlations_discrete(p, sample_step, c, mt as usize)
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
    // White measurement noise: R_xx(0) only.
    for (x, &v) in meas.noise_var.iter().enumerate() {
        if v != 0.0 {
            seq[x * ns + x][mt as usize] += v;
        }
    }
    let parts: Vec<Vec<(usize, usize, f64)>> = layout
        .combos
        .iter()
        .map(|t| {
            t.parts
                .iter()
                .map(|(a, b, s)| (idx(a), idx(b), *s))
                .collect()
        })
        .collect();
    let nt = layout.combos.len();
    let nl = l as isize;
    // The blocks of row t1 of the block triangle, t2 = t1..nt.
    let row = |&t1: &usize| -> Vec<DMatrix<f64>> {
        (t1..nt)
            .map(|t2| {
                let mut block = DMatrix::<f64>::zeros(l, l);
                for &(pa, pb, s1) in &parts[t1] {
                    for &(pc, pd, s2) in &parts[t2] {
                        // c1[j + l - 1] at lag difference j D, c2[i] at lag sum i D.
                        // sum over m = -mh..=mh of R_x(m) R_y(m + shift): a dot
                        // product of two windows of the sequences (most of a
                        // bank's build, hence the vectorised one)
                        let win = |x: usize, y: usize, shift: isize| {
                            &seq[x * ns + y]
                                [(mt - mh + shift) as usize..=(mt + mh + shift) as usize]
                        };
                        let c1: Vec<f64> = (-(nl - 1)..nl)
                            .map(|j| rotor_core::linalg::dot(win(pa, pc, 0), win(pb, pd, j * dd)))
                            .collect();
                        let c2: Vec<f64> = (0..2 * nl - 1)
                            .map(|i| rotor_core::linalg::dot(win(pa, pd, i * dd), win(pb, pc, 0)))
                            .collect();
                        let s = s1 * s2;
                        for k1 in 0..l {
                            for k2 in 0..l {
                                let v = c1[k2 + l - 1 - k1] + c2[k1 + k2];
                                block[(k1, k2)] += if s > 0.0 { v } else { -v };
                            }
                        }
                    }
                }
                block /= (parts[t1].len() * parts[t2].len()) as f64;
                block
            })
            .collect()
    };
    // Rows of blocks on every core (each block the same arithmetic on any
    // thread): with the covariance the oracle's prediction costs most of a
    // second for the default features, three times in a report.
    let rows: Vec<usize> = (0..nt).collect();
    let blocks = crate::training::parallel(&rows, crate::runargs::threads(), row);
    let mut cov = DMatrix::zeros(nt * l, nt * l);
    for (t1, row) in blocks.into_iter().enumerate() {
        for (t2, block) in (t1..nt).zip(row) {
            cov.view_mut((t1 * l, t2 * l), (l, l)).copy_from(&block);
            if t2 != t1 {
                cov.view_mut((t2 * l, t1 * l), (l, l))
                    .copy_from(&block.transpose());
            }
        }
    }
    cov
}

/// A covariance factored for generalised least squares: the smallest ridge
/// (relative to the mean variance, from 1e-8 up by decades) that factors.
/// The features are nearly dependent (neighbouring lags, the same modes in
/// every signal), so some ridge is always needed.
#[derive(Debug, Clone)]
pub struct Weight {
    /// The lower factor `L`, `Sigma + ridge = L L^T`.
    l: DMatrix<f64>,
    pub ridge: f64,
}

impl Weight {
    pub fn new(cov: &DMatrix<f64>) -> Result<Weight> {
        let scale = cov.diagonal().mean();
        let mut ridge = 1e-8;
        loop {
            let mut m = cov.clone();
            for i in 0..m.nrows() {
                m[(i, i)] += ridge * scale;
            }
            if let Some(l) = rotor_core::linalg::cholesky_lower(&m) {
                return Ok(Weight { l, ridge });
            }
            ridge *= 10.0;
            if ridge > 1.0 {
                return Err(Error::Diagnosis(
                    "model-based location: the feature covariance does not factor".into(),
                ));
            }
        }
    }

    /// `Sigma^-1 v`.
    pub fn solve(&self, v: &DVector<f64>) -> DVector<f64> {
        let mut x = DMatrix::from_column_slice(v.len(), 1, v.as_slice());
        rotor_core::linalg::cholesky_solve_in_place(&self.l, &mut x);
        DVector::from_column_slice(x.as_slice())
    }

    /// `L^-1 v` with `Sigma = L L^T`: whitened residuals (`|L^-1 v|^2 = v^T Sigma^-1 v`).
    pub fn whiten(&self, v: &DVector<f64>) -> DVector<f64> {
        let mut x = DMatrix::from_column_slice(v.len(), 1, v.as_slice());
        rotor_core::linalg::solve_lower_in_place(&self.l, &mut x);
        DVector::from_column_slice(x.as_slice())
    }

    /// `L^-1 M`, all columns in one pass over `L`.
    pub fn whiten_matrix(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let mut x = m.clone();
        rotor_core::linalg::solve_lower_in_place(&self.l, &mut x);
        x
    }

    pub fn n(&self) -> usize {
        self.l.nrows()
    }
}
