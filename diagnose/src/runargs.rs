//! Arguments and helpers shared by the diagnosis commands (`correlate`,
//! `train`, `detect`, `report`).

use std::path::{Path, PathBuf};

use rotor_core::RotorSpec;

use crate::corr::Estimator;
use crate::data::{runs_at, ColumnMap, Run};
use crate::diagnosis::{Locate, LocateOptions};
use crate::error::{Error, Result};
use crate::features::{extract, table3, FeatureSpec, Planes, RunFeatures};
use crate::training::parallel;

/// `--columns FILE`.
#[derive(Debug, Clone, clap::Args)]
pub struct ColumnArgs {
    /// Column map (TOML): which CSV column holds which signal, e.g.
    /// `[columns] d1_y = "rotor.d1.y"` and `time = "Time"`. Default: the
    /// FMU variable names, bare or with any `<prefix>.` (SSP masters).
    #[arg(long, value_name = "FILE")]
    pub columns: Option<PathBuf>,
}

impl ColumnArgs {
    pub fn load(&self) -> Result<ColumnMap> {
        ColumnMap::load(self.columns.as_deref())
    }
}

/// How the features are computed (stored in the model at training).
#[derive(Debug, Clone, clap::Args)]
pub struct FeatureArgs {
    /// Lags per correlation: tau_k = k * decimate * dt, k = 0..N.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub lags: usize,
    /// Lag spacing in samples (all samples are still correlated).
    #[arg(long, value_name = "D", default_value_t = 4)]
    pub decimate: usize,
    /// Initial transient to skip [s] (the closed loop's slowest pole is about -6.6 1/s).
    #[arg(long, value_name = "SECONDS", default_value_t = 1.0)]
    pub skip: f64,
    /// `yz`: each correlation of Table 3 averaged with its z-plane twin (the
    /// system is isotropic; halves the estimation variance at best); `y`: Table 3 as printed.
    #[arg(long, value_enum, default_value_t = Planes::Yz)]
    pub planes: Planes,
    #[arg(long, value_enum, default_value_t = Estimator::Unbiased)]
    pub estimator: Estimator,
    /// Keep the signals' means (default: removed).
    #[arg(long)]
    pub no_mean_removal: bool,
}

impl FeatureArgs {
    pub fn spec(&self) -> Result<FeatureSpec> {
        let spec = FeatureSpec {
            lags: self.lags,
            decimate: self.decimate,
            skip_s: self.skip,
            remove_mean: !self.no_mean_removal,
            estimator: self.estimator,
            planes: self.planes,
            networks: table3(self.planes),
        };
        spec.check()?;
        if spec.max_lag() > 1_000_000 {
            return Err(Error::arg(
                "--lags",
                self.lags,
                format!(
                    "(lags - 1) x decimate = {} samples is more than 1e6",
                    spec.max_lag()
                ),
            ));
        }
        Ok(spec)
    }
}

/// Threads for per-run work (the machine has 2 cores; more buys nothing).
pub fn threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(4)
}

/// Runs named on the command line: files or directories of cases.
pub fn collect_runs(paths: &[PathBuf]) -> Result<Vec<Run>> {
    let mut out = Vec::new();
    for p in paths {
        out.extend(runs_at(p)?);
    }
    Ok(out)
}

/// Features of every run, two at a time; the first error (in run order) wins.
pub fn extract_all(runs: &[Run], map: &ColumnMap, spec: &FeatureSpec) -> Result<Vec<RunFeatures>> {
    parallel(runs, threads(), |r| extract(r, map, spec))
        .into_iter()
        .collect()
}

pub fn path_string(p: &Path) -> String {
    p.display().to_string()
}

/// `--locate`, `--near-share`, `--ambiguous` (detect, report).
#[derive(Debug, Clone, clap::Args)]
pub struct LocateArgs {
    /// How a detected fault is located: `model` fits the Ljapunov-predicted
    /// signatures of the nine candidate faults (needs a model trained with a
    /// baseline, the default); `msd` is the paper's rule on the four MSDs.
    #[arg(long, value_enum, default_value_t = Locate::Model)]
    pub locate: Locate,
    /// MSD rule: share of a segment's excess on its left network at or above
    /// which the fault is near the left disc (at or below 1 - this: near the right).
    #[arg(long, value_name = "SHARE", default_value_t = crate::diagnosis::NEAR_SHARE)]
    pub near_share: f64,
    /// MSD rule: a second segment scoring at least this fraction of the best is reported as an alternative.
    #[arg(long, value_name = "FRACTION", default_value_t = crate::diagnosis::AMBIGUOUS)]
    pub ambiguous: f64,
}

impl LocateArgs {
    pub fn options(&self) -> Result<LocateOptions> {
        if !(self.near_share > 0.5 && self.near_share <= 1.0) {
            return Err(Error::arg(
                "--near-share",
                self.near_share,
                "must be in (0.5, 1]",
            ));
        }
        if !(self.ambiguous > 0.0 && self.ambiguous <= 1.0) {
            return Err(Error::arg(
                "--ambiguous",
                self.ambiguous,
                "must be in (0, 1]",
            ));
        }
        Ok(LocateOptions {
            method: self.locate,
            near_share: self.near_share,
            ambiguous: self.ambiguous,
        })
    }
}

/// `--rotor` of the training commands: the rotor model behind the
/// model-based location's baseline.
#[derive(Debug, Clone, clap::Args)]
pub struct BaselineArgs {
    /// Rotor file (TOML) the model-based location predicts from. Default:
    /// the shipped rotor (rotors/default.toml).
    #[arg(long, value_name = "FILE")]
    pub rotor: Option<PathBuf>,
    /// Train the networks only (no model-based location baseline).
    #[arg(long)]
    pub no_baseline: bool,
}

impl BaselineArgs {
    pub fn rotor(&self) -> Result<Option<RotorSpec>> {
        if self.no_baseline {
            return Ok(None);
        }
        crate::common::RotorArgs {
            rotor: self.rotor.clone(),
            json: false,
        }
        .spec()
        .map(Some)
    }
}
