//! Table 3 as data: the four networks A1..A4, each mapping correlations at
//! one lag to the output correlation at the same lag, and their extraction
//! from a run.
//!
//! Reading of Table 3 (docs/design.md#table-3): A2's and A3's last inputs are the
//! velocity autocorrelations `R_y2dot y2dot`, `R_y3dot y3dot` (Eq. 24-25);
//! `x_ijc` is controller state `j` of axis `y_i` (FMU `x_y1_j`, `x_y4_j`).
//! `R_ab(tau) = E{a(t) b(t + tau)}`. With planes `yz`, every correlation is
//! the mean of the y-plane one and its z-plane twin (`d*_z`, `d*_vz`,
//! `x_z1_*`, `x_z4_*`): the rotor, bearings, controller and noise are
//! isotropic, so both planes estimate the same function.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::corr::{CorrOptions, Correlations, Correlator, Estimator};
use crate::data::{ReadOptions, Run, TimeAxis};
use crate::error::{Error, Result};

/// One correlation feature: the mean of `R_ab` over `pairs` (one per plane).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Term {
    /// Paper notation, e.g. `R_y2y1`.
    pub label: String,
    /// `(a, b)` signal names (FMU variables).
    pub pairs: Vec<(String, String)>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetworkDef {
    /// `A1`..`A4`.
    pub name: String,
    /// Disc node 1..4 the network watches.
    pub node: usize,
    pub inputs: Vec<Term>,
    pub output: Term,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Planes {
    /// The y plane only (Table 3).
    Y,
    /// Mean of the y- and z-plane correlations.
    Yz,
}

/// What a model computes from a run: fixed at training, stored in the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeatureSpec {
    /// Lags per correlation: `tau_k = k * decimate * dt`, `k = 0..lags`.
    pub lags: usize,
    /// Lag spacing in samples (the correlations use every sample).
    pub decimate: usize,
    /// Initial transient skipped [s] from the first row.
    pub skip_s: f64,
    pub remove_mean: bool,
    pub estimator: Estimator,
    pub planes: Planes,
    pub networks: Vec<NetworkDef>,
}

/// One plane of the (isotropic) rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    Y,
    Z,
}

impl Plane {
    fn letter(self) -> &'static str {
        match self {
            Plane::Y => "y",
            Plane::Z => "z",
        }
    }
}

impl Planes {
    /// The planes whose correlations a feature averages.
    pub fn planes(self) -> &'static [Plane] {
        match self {
            Planes::Y => &[Plane::Y],
            Planes::Yz => &[Plane::Y, Plane::Z],
        }
    }
}

/// A signal of disc node `i`, named independently of the plane: its
/// displacement, its velocity, or state `j` of the controller axis at it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sig {
    Y(usize),
    V(usize),
    X(usize, usize),
}

impl Sig {
    /// The FMU variable of this signal in plane `p` (`d2_y`, `d2_vz`, `x_y1_3`).
    pub fn name(self, p: Plane) -> String {
        let q = p.letter();
        match self {
            Sig::Y(i) => format!("d{i}_{q}"),
            Sig::V(i) => format!("d{i}_v{q}"),
            Sig::X(i, j) => format!("x_{q}{i}_{j}"),
        }
    }

    /// Paper notation: `y2`, `y2dot`, `x13c`.
    pub fn label(self) -> String {
        match self {
            Sig::Y(i) => format!("y{i}"),
            Sig::V(i) => format!("y{i}dot"),
            Sig::X(i, j) => format!("x{i}{j}c"),
        }
    }
}

/// The feature `R_ab`, averaged over `planes`.
pub fn term(a: Sig, b: Sig, planes: Planes) -> Term {
    Term {
        label: format!("R_{}_{}", a.label(), b.label()),
        pairs: planes
            .planes()
            .iter()
            .map(|&p| (a.name(p), b.name(p)))
            .collect(),
    }
}

/// Table 3, read as docs/design.md#table-3 says.
pub fn table3(planes: Planes) -> Vec<NetworkDef> {
    use Sig::{V, X, Y};
    let t = |a, b| term(a, b, planes);
    vec![
        NetworkDef {
            name: "A1".into(),
            node: 1,
            inputs: vec![
                t(Y(2), Y(1)),
                t(Y(1), V(1)),
                t(X(1, 1), Y(1)),
                t(X(1, 2), Y(1)),
                t(X(1, 3), Y(1)),
            ],
            output: t(Y(1), Y(1)),
        },
        NetworkDef {
            name: "A2".into(),
            node: 2,
            inputs: vec![t(Y(1), Y(2)), t(Y(3), Y(2)), t(Y(2), V(2)), t(V(2), V(2))],
            output: t(Y(2), Y(2)),
        },
        NetworkDef {
            name: "A3".into(),
            node: 3,
            inputs: vec![t(Y(2), Y(3)), t(Y(4), Y(3)), t(Y(3), V(3)), t(V(3), V(3))],
            output: t(Y(3), Y(3)),
        },
        NetworkDef {
            name: "A4".into(),
            node: 4,
            inputs: vec![
                t(Y(3), Y(4)),
                t(Y(4), V(4)),
                t(X(4, 1), Y(4)),
                t(X(4, 2), Y(4)),
                t(X(4, 3), Y(4)),
            ],
            output: t(Y(4), Y(4)),
        },
    ]
}

impl Default for FeatureSpec {
    /// The command line's defaults: 100 lags 4 samples apart, 1 s skipped,
    /// means removed, unbiased estimates, Table 3 in both planes.
    fn default() -> Self {
        FeatureSpec {
            lags: 100,
            decimate: 4,
            skip_s: 1.0,
            remove_mean: true,
            estimator: crate::corr::Estimator::Unbiased,
            planes: Planes::Yz,
            networks: table3(Planes::Yz),
        }
    }
}

impl FeatureSpec {
    /// Largest lag in samples.
    pub fn max_lag(&self) -> usize {
        (self.lags - 1) * self.decimate
    }

    /// Every signal the networks read, in a fixed order.
    pub fn signals(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for net in &self.networks {
            for t in net.inputs.iter().chain(std::iter::once(&net.output)) {
                for (a, b) in &t.pairs {
                    for s in [a, b] {
                        if !out.contains(s) {
                            out.push(s.clone());
                        }
                    }
                }
            }
        }
        out
    }

    pub fn check(&self) -> Result<()> {
        if self.lags < 2 {
            return Err(Error::arg("--lags", self.lags, "needs at least 2 lags"));
        }
        if self.decimate == 0 {
            return Err(Error::arg("--decimate", self.decimate, "must be >= 1"));
        }
        if !(self.skip_s.is_finite() && self.skip_s >= 0.0) {
            return Err(Error::arg(
                "--skip",
                self.skip_s,
                "must be finite and >= 0 [s]",
            ));
        }
        Ok(())
    }
}

/// The samples of one network from one run: `x[k]` (inputs) -> `y[k]` at lag `k`.
#[derive(Debug, Clone)]
pub struct NetSamples {
    pub x: Vec<Vec<f64>>,
    pub y: Vec<f64>,
}

/// Everything the diagnosis needs from one run.
#[derive(Debug, Clone)]
pub struct RunFeatures {
    pub name: String,
    /// Sampling interval of the record [s].
    pub dt: f64,
    /// Samples correlated (after the skipped transient).
    pub n: usize,
    /// Per network, in the order of [`FeatureSpec::networks`].
    pub nets: Vec<NetSamples>,
    /// The model-based location's vector ([`crate::oracle::Layout`]): the
    /// networks' terms averaged over the planes, then their y-z differences.
    pub model: Vec<f64>,
    /// The plant's spin speed [rad/s] as its sidecar recorded it (`None`
    /// without one): the operating point the oracle must be built for.
    pub speed_rad_s: Option<f64>,
    /// The master's communication step [s] and ordering, as recorded (the
    /// oracle then predicts the sampled loop, not the continuous one).
    pub step_s: Option<f64>,
    pub ordering: rotor_core::stepper::Ordering,
}

/// Streams a run once and computes the correlations of `pairs`. A record
/// with fewer than `min_samples` samples after the skip is refused.
pub fn correlate_run(
    run: &Run,
    read: &ReadOptions,
    signals: &[String],
    pairs: &[(usize, usize)],
    options: CorrOptions,
    skip_s: f64,
    min_samples: usize,
) -> Result<(Correlations, TimeAxis)> {
    let mut corr = Correlator::new(signals.len(), pairs, options);
    let mut start: Option<f64> = None;
    let axis = run.read(read, signals, &mut |row| {
        let t0 = *start.get_or_insert(row.t);
        // A tolerance of half a sample against the rounding of t = k h.
        if row.t - t0 >= skip_s - 1e-9 * skip_s.max(1.0) {
            corr.push(row.values);
        }
        Ok(())
    })?;
    let need = min_samples.max(options.max_lag + 1);
    if corr.len() < need {
        return Err(Error::data(
            &run.path,
            format!(
                "record too short: {} samples after skipping {skip_s} s of transient ({} rows, dt = {:e} s); lags up to {} samples ({:.4} s) need at least {need}",
                corr.len(),
                axis.rows,
                axis.dt,
                options.max_lag,
                options.max_lag as f64 * axis.dt
            ),
        ));
    }
    let c = corr
        .finish()
        .map_err(|e| Error::data(&run.path, e.to_string()))?;
    Ok((c, axis))
}

/// The signals, pairs and correlator options a feature set needs.
pub struct FeaturePlan {
    pub signals: Vec<String>,
    index: BTreeMap<String, usize>,
    pub pairs: Vec<(usize, usize)>,
    pub options: CorrOptions,
}

impl FeaturePlan {
    pub fn new(spec: &FeatureSpec) -> Result<FeaturePlan> {
        spec.check()?;
        let signals = spec.signals();
        let index: BTreeMap<String, usize> = signals
            .iter()
            .enumerate()
            .map(|(i, s)| (s.clone(), i))
            .collect();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for net in &spec.networks {
            for t in net.inputs.iter().chain(std::iter::once(&net.output)) {
                for (a, b) in &t.pairs {
                    let p = (index[a], index[b]);
                    if !pairs.contains(&p) {
                        pairs.push(p);
                    }
                }
            }
        }
        let options = CorrOptions {
            max_lag: spec.max_lag(),
            remove_mean: spec.remove_mean,
            estimator: spec.estimator,
        };
        Ok(FeaturePlan {
            signals,
            index,
            pairs,
            options,
        })
    }

    /// A fresh streaming correlator for the plan's signals (row order = `signals`).
    pub fn correlator(&self) -> Correlator {
        Correlator::new(self.signals.len(), &self.pairs, self.options)
    }

    /// The networks' samples from finished correlations.
    pub fn features(
        &self,
        spec: &FeatureSpec,
        c: &Correlations,
        name: &str,
        dt: f64,
    ) -> RunFeatures {
        let value = |t: &Term, k: usize| -> f64 {
            let s: f64 = t
                .pairs
                .iter()
                .map(|(a, b)| {
                    c.get(self.index[a], self.index[b]).expect("pair computed")[k * spec.decimate]
                })
                .sum();
            s / t.pairs.len() as f64
        };
        let nets = spec
            .networks
            .iter()
            .map(|net| NetSamples {
                x: (0..spec.lags)
                    .map(|k| net.inputs.iter().map(|t| value(t, k)).collect())
                    .collect(),
                y: (0..spec.lags).map(|k| value(&net.output, k)).collect(),
            })
            .collect();
        let index = |s: &str| self.index[s];
        RunFeatures {
            name: name.to_string(),
            dt,
            n: c.n,
            nets,
            model: crate::oracle::Layout::new(spec).of_correlations(c, &index, spec.decimate),
            speed_rad_s: None,
            step_s: None,
            ordering: rotor_core::stepper::Ordering::GaussSeidel,
        }
    }
}

pub fn extract(run: &Run, read: &ReadOptions, spec: &FeatureSpec) -> Result<RunFeatures> {
    let plan = FeaturePlan::new(spec)?;
    // The networks see every lag: at least twice the largest lag of data.
    let (c, axis) = correlate_run(
        run,
        read,
        &plan.signals,
        &plan.pairs,
        plan.options,
        spec.skip_s,
        2 * (plan.options.max_lag + 1),
    )?;
    let mut f = plan.features(spec, &c, &run.name, axis.dt);
    if let Some(side) = &run.sidecar {
        f.speed_rad_s = side.plant.as_ref().map(|p| p.operation.speed_rad_s);
        f.step_s = side.step_s;
        f.ordering = side.ordering;
    }
    Ok(f)
}
