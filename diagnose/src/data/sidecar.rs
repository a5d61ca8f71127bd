//! The sidecar `<case>.json` beside a record (cosim's, or `diagnose synth`'s):
//! completeness, seed, and the plant as it ran. The plant's rotor file and
//! its true faults are rebuilt from the recorded parameter values by the
//! plant's own encoding (`rotor_core::params`), so a zone placed by its
//! start, an AMB fault, the speed and the noise levels are all known.
//! Without recorded parameters, the `fault` / `faults` fields are read.

use std::path::Path;

use rotor_core::fault::TrueFault;
use rotor_core::params::PlantParameters;
use rotor_core::stepper::Ordering;
use rotor_core::RotorSpec;
use serde_json::Value;

use crate::error::{Error, Result};

#[derive(Debug, Clone)]
pub struct Sidecar {
    pub name: Option<String>,
    /// `false` while the case is running or when it was interrupted.
    pub complete: Option<bool>,
    pub seed: Option<u64>,
    /// The plant's rotor file, rebuilt from `parameters.plant` (faults included).
    pub plant: Option<RotorSpec>,
    /// Communication step of the run [s] (`scenario.step_s` or `step_s`).
    pub step_s: Option<f64>,
    /// How the master exchanged values in a step (`scenario.ordering`;
    /// cosim's default, Gauss-Seidel, when not recorded).
    pub ordering: Ordering,
    /// The faults the plant really had (empty: healthy).
    pub faults: Vec<TrueFault>,
    /// The test current the controller injected (`excitation`), if any.
    pub excitation: Option<TestSignal>,
    /// The controller's coefficients and gains (`parameters.controller`),
    /// when recorded: the model of a test is the loop that ran.
    pub controller: Option<RecordedController>,
}

/// What a run's sidecar says was injected (cosim's `excitation`).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct TestSignal {
    /// Axis name: y1, y4, z1 or z4.
    pub axis: String,
    pub kind: String,
    pub amplitude_a: f64,
    pub band_hz: [f64; 2],
    pub period_s: f64,
    /// Periods at the start the loop needs to settle (not averaged).
    pub settle_periods: u64,
    /// The recorded injected current (`controller.injected_<axis>`).
    pub input_signal: String,
    /// A multisine's lines [Hz] (empty for a sweep or PRBS).
    #[serde(default)]
    pub lines_hz: Vec<f64>,
    /// Every excited axis with its own lines (several when the lines were
    /// dealt to several axes; absent in sidecars older than that).
    #[serde(default)]
    pub axes: Vec<ExcitedAxis>,
}

/// One axis of a test: where its current went in and on which lines.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct ExcitedAxis {
    /// y1, y4, z1 or z4.
    pub axis: String,
    /// The recorded injected current (`controller.injected_<axis>`).
    pub input_signal: String,
    /// The multisine's lines on this axis [Hz].
    #[serde(default)]
    pub lines_hz: Vec<f64>,
}

impl TestSignal {
    /// The excited axes: `axes`, or the one `axis` with all the lines.
    pub fn excited(&self) -> Vec<ExcitedAxis> {
        if self.axes.is_empty() {
            vec![ExcitedAxis {
                axis: self.axis.clone(),
                input_signal: self.input_signal.clone(),
                lines_hz: self.lines_hz.clone(),
            }]
        } else {
            self.axes.clone()
        }
    }
}

/// The controller FMU's transfer function and gains as run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedController {
    pub denominator: [f64; 6],
    pub numerator: [f64; 6],
    pub sensor_gain_v_m: f64,
    pub amplifier_gain_a_v: f64,
}

impl RecordedController {
    fn from_json(m: &serde_json::Map<String, Value>) -> Option<RecordedController> {
        let get = |k: &str| m.get(k).and_then(Value::as_f64);
        let coef = |p: &str| -> Option<[f64; 6]> {
            let v: Option<Vec<f64>> = (0..6).map(|k| get(&format!("{p}{k}"))).collect();
            v?.try_into().ok()
        };
        Some(RecordedController {
            denominator: coef("a")?,
            numerator: coef("c")?,
            sensor_gain_v_m: get("sensor_gain_v_m")?,
            amplifier_gain_a_v: get("amplifier_gain_a_v")?,
        })
    }
}

impl Sidecar {
    pub fn read(path: &Path) -> Result<Sidecar> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| Error::data(path, format!("sidecar JSON: {e}")))?;
        Sidecar::from_json(&v).map_err(|m| Error::data(path, m))
    }

    pub fn from_json(v: &Value) -> std::result::Result<Sidecar, String> {
        let plant = match v.pointer("/parameters/plant") {
            Some(Value::Object(m)) => {
                let p = PlantParameters::from_json(m)
                    .map_err(|e| format!("sidecar `parameters.plant`: {e}"))?;
                Some(
                    p.rotor_spec()
                        .map_err(|e| format!("sidecar `parameters.plant`: {e}"))?,
                )
            }
            _ => None,
        };
        let faults = match &plant {
            Some(spec) => spec
                .true_faults()
                .map_err(|e| format!("sidecar `parameters.plant`: the plant's fault: {e}"))?,
            None => match (v.get("faults"), v.get("fault")) {
                (Some(Value::Array(a)), _) => a
                    .iter()
                    .map(|f| serde_json::from_value(f.clone()))
                    .collect::<std::result::Result<_, _>>()
                    .map_err(|e| format!("sidecar `faults`: {e}"))?,
                (_, Some(f)) if !f.is_null() => vec![serde_json::from_value(f.clone())
                    .map_err(|e| format!("sidecar `fault`: {e}"))?],
                _ => Vec::new(),
            },
        };
        let step_s = v
            .pointer("/scenario/step_s")
            .or_else(|| v.get("step_s"))
            .and_then(Value::as_f64);
        let ordering = match v.pointer("/scenario/ordering") {
            Some(o) => serde_json::from_value(o.clone())
                .map_err(|e| format!("sidecar `scenario.ordering`: {e}"))?,
            None => Ordering::GaussSeidel,
        };
        let excitation = match v.get("excitation") {
            None | Some(Value::Null) => None,
            Some(x) => Some(
                serde_json::from_value(x.clone())
                    .map_err(|e| format!("sidecar `excitation`: {e}"))?,
            ),
        };
        let controller = match v.pointer("/parameters/controller") {
            Some(Value::Object(m)) => RecordedController::from_json(m),
            _ => None,
        };
        Ok(Sidecar {
            ordering,
            excitation,
            controller,
            name: v.get("name").and_then(Value::as_str).map(String::from),
            complete: v.get("complete").and_then(Value::as_bool),
            seed: v.get("seed").and_then(Value::as_u64),
            plant,
            step_s,
            faults,
        })
    }

    /// The fault a single-fault diagnosis compares with (the first one).
    pub fn fault(&self) -> Option<&TrueFault> {
        self.faults.first()
    }
}
