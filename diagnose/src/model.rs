//! The model file (versioned JSON): feature definitions, normalizers and
//! weights of the four networks, and the healthy-run MSD statistics the
//! detection threshold comes from.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::features::{FeatureSpec, NetSamples};
use crate::nn::{Fit, LmOptions, Mlp, Normalizer};
use crate::stats;

pub const FORMAT: &str = "rotor-amb-diagnose-model";
/// 2: the model-based location's model vector gained the plane differences,
/// bearing candidates and a calibrated, measured basis.
pub const VERSION: u32 = 2;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub format: String,
    pub version: u32,
    pub created_by: String,
    pub features: FeatureSpec,
    /// Sampling interval of the training records [s]; runs must match it.
    pub dt_s: f64,
    /// The networks trained on all healthy runs (the paper's one per node).
    pub networks: Vec<Network>,
    /// The cross-validation's networks, `[fold][network]`: each healthy run's
    /// reference MSD came from the fold that did not see it, and a new run's
    /// MSD is the geometric mean over the folds ([`Model::msds`]). Empty in
    /// models written before them: then the final networks' MSDs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub folds: Vec<Vec<Network>>,
    pub healthy: HealthyStats,
    pub training: TrainingInfo,
    /// Healthy baseline of the model-based location (`signature`); absent in
    /// models written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signature: Option<crate::signature::Baseline>,
    /// How the baseline's rotor was calibrated to the training runs
    /// (`None`: the rotor file as it is).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<crate::calibrate::Calibration>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Network {
    pub name: String,
    pub node: usize,
    pub input_norm: Vec<Normalizer>,
    /// Its `std` is the output's healthy scale: MSDs are in units of it.
    pub output_norm: Normalizer,
    pub mlp: Mlp,
    /// The kept restart's fit (normalized units).
    pub fit: Fit,
    /// Validation (or training) MSE of every restart.
    pub restart_losses: Vec<f64>,
    pub train_runs: Vec<String>,
    pub validation_runs: Vec<String>,
}

impl Network {
    /// Network output for raw inputs, in normalized output units.
    pub fn predict_normalized(&self, x: &[f64]) -> f64 {
        let z: Vec<f64> = x
            .iter()
            .zip(&self.input_norm)
            .map(|(v, n)| n.apply(*v))
            .collect();
        self.mlp.forward(&z)
    }

    /// Eq. (27): RMS over the lags of network output minus measured output
    /// correlation, in units of the output's healthy standard deviation.
    pub fn msd(&self, s: &NetSamples) -> f64 {
        let n = s.y.len().max(1) as f64;
        let ss: f64 =
            s.x.iter()
                .zip(&s.y)
                .map(|(x, y)| (self.predict_normalized(x) - self.output_norm.apply(*y)).powi(2))
                .sum();
        (ss / n).sqrt()
    }
}

/// Cross-validated MSDs of the healthy runs and their log-normal model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthyStats {
    /// `leave-one-out` or `k-fold(K)`: each run's MSDs come from networks not trained on it.
    pub method: String,
    pub runs: Vec<CvRun>,
    /// Per network (order of `networks`).
    pub per_network: Vec<MsdStats>,
    /// Family-wise false-alarm rate the stored thresholds are set for.
    pub false_alarm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CvRun {
    pub name: String,
    pub msd: Vec<f64>,
}

/// `ln MSD` of healthy runs: mean, standard deviation (n - 1), count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MsdStats {
    pub log_mean: f64,
    pub log_sd: f64,
    pub n: usize,
}

impl MsdStats {
    pub fn from_msds(v: &[f64]) -> MsdStats {
        let logs: Vec<f64> = v.iter().map(|x| x.max(1e-300).ln()).collect();
        let n = logs.len();
        let m = logs.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            logs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        MsdStats {
            log_mean: m,
            log_sd: var.sqrt(),
            n,
        }
    }

    /// Typical (geometric-mean) healthy MSD.
    pub fn typical(&self) -> f64 {
        self.log_mean.exp()
    }

    /// Scale of the prediction bound: `s sqrt(1 + 1/n)`, never 0.
    fn scale(&self) -> f64 {
        (self.log_sd * (1.0 + 1.0 / self.n as f64).sqrt()).max(1e-9)
    }

    /// Upper prediction bound for one new healthy run's MSD at one-sided
    /// level `alpha`: `exp(m + t_{1-alpha, n-1} s sqrt(1 + 1/n))`
    /// (ln MSD Gaussian; Student's t for the estimated mean and spread).
    pub fn threshold(&self, alpha: f64) -> f64 {
        (self.log_mean + stats::t_quantile(1.0 - alpha, (self.n - 1) as f64) * self.scale()).exp()
    }

    /// `P(healthy MSD > msd)` under the same model.
    pub fn p_value(&self, msd: f64) -> f64 {
        stats::t_sf(
            (msd.max(1e-300).ln() - self.log_mean) / self.scale(),
            (self.n - 1) as f64,
        )
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingInfo {
    pub seed: u64,
    pub restarts: usize,
    pub hidden: Vec<usize>,
    pub lm: LmOptions,
    pub validation_fraction: f64,
    /// Training runs: name and path as given.
    pub runs: Vec<(String, String)>,
    /// Samples correlated per run (after the skipped transient).
    pub samples_per_run: Vec<usize>,
}

impl Model {
    pub fn load(path: &Path) -> Result<Model> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::model(path, format!("not JSON: {e}")))?;
        if v.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
            return Err(Error::model(path, format!("not a diagnose model (`format` must be \"{FORMAT}\"; write one with `diagnose train`)")));
        }
        match v.get("version").and_then(|f| f.as_u64()) {
            Some(x) if x == u64::from(VERSION) => {}
            other => {
                return Err(Error::model(
                    path,
                    format!(
                        "version {}: this diagnose reads version {VERSION}",
                        other.map_or("missing".to_string(), |v| v.to_string())
                    ),
                ))
            }
        }
        let m: Model = serde_json::from_value(v).map_err(|e| Error::model(path, e.to_string()))?;
        m.check().map_err(|msg| Error::model(path, msg))?;
        Ok(m)
    }

    fn check(&self) -> std::result::Result<(), String> {
        if self.networks.len() != self.features.networks.len()
            || self.healthy.per_network.len() != self.networks.len()
        {
            return Err(
                "networks, feature definitions and healthy statistics disagree in number".into(),
            );
        }
        for (n, d) in self.networks.iter().zip(&self.features.networks) {
            if n.input_norm.len() != d.inputs.len()
                || n.mlp.n_inputs() != d.inputs.len()
                || n.mlp.weights.len() != crate::nn::mlp::n_params(&n.mlp.sizes)
            {
                return Err(format!("network {}: inconsistent sizes", n.name));
            }
        }
        for (f, fold) in self.folds.iter().enumerate() {
            if fold.len() != self.networks.len()
                || fold.iter().zip(&self.networks).any(|(a, b)| {
                    a.name != b.name
                        || a.input_norm.len() != b.input_norm.len()
                        || a.mlp.sizes != b.mlp.sizes
                        || a.mlp.weights.len() != b.mlp.weights.len()
                })
            {
                return Err(format!(
                    "cross-validation fold {f}: its networks differ from the final ones in number or size"
                ));
            }
        }
        if self.healthy.per_network.iter().any(|s| s.n < 2) {
            return Err("healthy statistics need at least 2 runs".into());
        }
        if self.dt_s.is_nan() || self.dt_s <= 0.0 {
            return Err(format!("dt_s = {} must be > 0", self.dt_s));
        }
        Ok(())
    }

    /// Every network's MSD on one run: the geometric mean over the
    /// cross-validation folds' networks (the same networks the healthy
    /// reference MSDs came from), or the final network's in a model without
    /// folds.
    pub fn msds(&self, run: &crate::features::RunFeatures) -> Vec<f64> {
        self.networks
            .iter()
            .zip(&run.nets)
            .enumerate()
            .map(|(j, (net, s))| {
                if self.folds.is_empty() {
                    return net.msd(s);
                }
                let logs: f64 = self
                    .folds
                    .iter()
                    .map(|fold| fold[j].msd(s).max(1e-300).ln())
                    .sum();
                (logs / self.folds.len() as f64).exp()
            })
            .collect()
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| Error::model(path, e.to_string()))?
            + "\n";
        std::fs::write(path, text).map_err(|e| Error::io(path, e))
    }

    /// The spin speed the model-based location was built for [rad/s].
    pub fn speed_rad_s(&self) -> Option<f64> {
        self.signature
            .as_ref()
            .map(|b| b.rotor.operation.speed_rad_s)
    }

    /// Refuses a run whose sidecar records another speed than the model's
    /// training runs (its oracle is built for one operating point).
    pub fn check_speed(&self, run: &Path, speed: Option<f64>) -> Result<()> {
        match (speed, self.speed_rad_s()) {
            (Some(s), Some(m)) if ((s - m) / m.max(1.0)).abs() > 1e-9 => Err(Error::data(
                run,
                format!("the plant ran at {s} rad/s, the model was built for {m} rad/s (its training runs' speed): train a model at this operating point"),
            )),
            _ => Ok(()),
        }
    }

    /// Refuses a run of a sampled loop with another communication step or
    /// ordering than the one the model-based baseline was built for (its
    /// correlations differ by the discretisation, which reads as a fault).
    pub fn check_step(
        &self,
        run: &Path,
        step: Option<f64>,
        ordering: rotor_core::stepper::Ordering,
    ) -> Result<()> {
        let Some(base) = &self.signature else {
            return Ok(());
        };
        if let (Some(h), Some(m)) = (step, base.step_s) {
            if ((h - m) / m).abs() > 1e-9 {
                return Err(Error::data(
                    run,
                    format!("the loop ran with a {h:e} s communication step, the model was built for {m:e} s: train a model on runs of this step"),
                ));
            }
            if ordering != base.ordering {
                return Err(Error::data(
                    run,
                    format!("the loop ran {ordering:?}, the model was built for {:?}: train a model on runs of this ordering", base.ordering),
                ));
            }
        }
        Ok(())
    }

    /// Refuses a run sampled at another rate than the training runs.
    pub fn check_dt(&self, run: &Path, dt: f64) -> Result<()> {
        if ((dt - self.dt_s) / self.dt_s).abs() > 1e-6 {
            return Err(Error::data(
                run,
                format!(
                    "sampled every {dt:e} s, the model was trained on {:e} s (lags would differ)",
                    self.dt_s
                ),
            ));
        }
        Ok(())
    }
}
