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
        Ok(Sidecar {
            ordering,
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
