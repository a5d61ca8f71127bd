//! Arguments and helpers shared by the diagnosis commands (`correlate`,
//! `train`, `detect`, `report`).

use std::path::{Path, PathBuf};

use rotor_core::RotorSpec;

use crate::calibrate::{calibrate, Calibration, Options as CalibrationOptions};
use crate::oracle::Measurement;

use crate::corr::Estimator;
use crate::data::{runs_at, ColumnMap, ReadOptions, Run};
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
    /// Refuse a CSV record cut short (its last line without a line end: the
    /// recorder stopped mid-write) instead of reading it without that row.
    #[arg(long)]
    pub strict: bool,
}

impl ColumnArgs {
    /// How the records are read.
    pub fn load(&self) -> Result<ReadOptions> {
        Ok(ReadOptions {
            columns: ColumnMap::load(self.columns.as_deref())?,
            strict: self.strict,
        })
    }
}

/// How the features are computed (stored in the model at training).
#[derive(Debug, Clone, clap::Args)]
pub struct FeatureArgs {
    /// Lags per correlation: tau_k = k * decimate * dt, k = 0..N-1.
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
pub fn extract_all(
    runs: &[Run],
    read: &ReadOptions,
    spec: &FeatureSpec,
) -> Result<Vec<RunFeatures>> {
    parallel(runs, threads(), |r| extract(r, read, spec))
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
    /// signatures of the candidate shaft and AMB axis faults and refines the
    /// best over place and severity (needs a model trained with a baseline,
    /// the default); `msd` is the paper's rule on the four MSDs.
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

/// `--rotor`, `--no-baseline`, `--no-calibrate`, `--speed` of the training
/// commands: the rotor model behind the model-based location's baseline,
/// calibrated to the healthy runs and at their speed.
#[derive(Debug, Clone, clap::Args)]
pub struct BaselineArgs {
    /// Rotor file (TOML) the model-based location predicts from. Default:
    /// the shipped rotor (rotors/default.toml).
    #[arg(long, value_name = "FILE")]
    pub rotor: Option<PathBuf>,
    /// Train the networks only (no model-based location baseline).
    #[arg(long)]
    pub no_baseline: bool,
    /// Use the rotor file as it is: no calibration to the healthy runs.
    #[arg(long)]
    pub no_calibrate: bool,
    /// Spin speed of the runs [rad/s], for runs whose sidecar does not record
    /// it (a recorded speed that differs is refused).
    #[arg(long, value_name = "RAD_S", value_parser = crate::common::parse_speed)]
    pub speed: Option<f64>,
}

/// The oracle's rotor and measurement, and the calibration that made them.
pub struct Basis {
    pub rotor: RotorSpec,
    pub measurement: Measurement,
    pub calibration: Option<Calibration>,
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

    /// The basis of the model-based location for training runs `runs`
    /// (`paths` name them in messages): the rotor file at the runs' speed
    /// (never silently the file's), calibrated to them unless `--no-calibrate`.
    pub fn basis(
        &self,
        spec: &FeatureSpec,
        runs: &[RunFeatures],
        paths: &[String],
    ) -> Result<Option<Basis>> {
        let Some(mut rotor) = self.rotor()? else {
            return Ok(None);
        };
        rotor.operation.speed_rad_s = operating_speed(runs, paths, self.speed)?;
        let base = Measurement::of_rotor(spec, &rotor, runs[0].dt)
            .sampled(sampled_loop(runs, paths)?, runs[0].ordering);
        if self.no_calibrate {
            return Ok(Some(Basis {
                measurement: base,
                rotor,
                calibration: None,
            }));
        }
        let cal = calibrate(&rotor, spec, &base, runs, &CalibrationOptions::default())?;
        let mut rotor = cal.rotor.clone();
        rotor.measurement_noise.clear();
        Ok(Some(Basis {
            measurement: Measurement {
                noise_var: cal.noise_var.clone(),
                ..base
            },
            rotor,
            calibration: Some(cal),
        }))
    }
}

/// Relative difference below which two speeds are the same operating point.
const SAME_SPEED: f64 = 1e-9;

/// The one spin speed of `runs` [rad/s]: what their sidecars recorded, or
/// `given` (`--speed`) for runs without. Runs at different speeds, a
/// `--speed` that contradicts a record, or no speed at all are refused,
/// naming the runs.
pub fn operating_speed(runs: &[RunFeatures], paths: &[String], given: Option<f64>) -> Result<f64> {
    let mut first: Option<(f64, &str)> = None;
    for (r, p) in runs.iter().zip(paths) {
        let speed = match (r.speed_rad_s, given) {
            (Some(s), Some(g)) if ((s - g) / g.max(1.0)).abs() > SAME_SPEED => {
                return Err(Error::Diagnosis(format!(
                    "{p}: its sidecar records the plant at {s} rad/s, but --speed {g} was given"
                )))
            }
            (Some(s), _) => s,
            (None, Some(g)) => g,
            (None, None) => {
                return Err(Error::Diagnosis(format!(
                    "{p}: no sidecar records the plant's speed; give it with --speed RAD_S (the model-based location is built for the runs' operating point, not the rotor file's)"
                )))
            }
        };
        match first {
            None => first = Some((speed, p)),
            Some((s0, p0)) if ((speed - s0) / s0.max(1.0)).abs() > SAME_SPEED => {
                return Err(Error::Diagnosis(format!(
                    "the runs are at different speeds: {p0} at {s0} rad/s, {p} at {speed} rad/s; train one model per operating point"
                )))
            }
            _ => {}
        }
    }
    first
        .map(|(s, _)| s)
        .ok_or_else(|| Error::Diagnosis("no runs".into()))
}

/// The communication step of the sampled loop that made `runs`, if their
/// sidecars record it (`None`: the oracle predicts the continuous loop).
/// Runs of different steps or orderings are refused, naming them.
pub fn sampled_loop(runs: &[RunFeatures], paths: &[String]) -> Result<Option<f64>> {
    let (h0, o0, p0) = (runs[0].step_s, runs[0].ordering, &paths[0]);
    for (r, p) in runs.iter().zip(paths).skip(1) {
        let same = match (r.step_s, h0) {
            (Some(a), Some(b)) => ((a - b) / b).abs() <= 1e-9,
            (None, None) => true,
            _ => false,
        };
        if !same || r.ordering != o0 {
            return Err(Error::Diagnosis(format!(
                "the runs come from different loops: {p0} with step {h0:?} s ({o0:?}), {p} with step {:?} s ({:?})",
                r.step_s, r.ordering
            )));
        }
    }
    Ok(h0)
}

/// `--seed` and `--restarts` of the commands that train networks.
#[derive(Debug, Clone, clap::Args)]
pub struct TrainingArgs {
    /// Seed of the networks' initialisations and of the validation split.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Initialisations per network; the best validation error is kept.
    #[arg(long, default_value_t = 4)]
    pub restarts: usize,
}
