//! The JSON sidecar of a case (`<name>.json`): what was run (scenario,
//! every parameter value, FMU identities, seed, tool version, the true
//! fault) and whether the outputs are complete. It is written first with
//! `"complete": false` and rewritten last with `true`, atomically, so an
//! interrupted run is never mistaken for a finished one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rotor_core::fault::TrueFault;
use rotor_core::params::PlantParameters;
use serde_json::{json, Value};

use crate::digest::fnv1a64;
use crate::error::{output_io, Result};
use crate::fmu::Fmu;
use crate::master::Parameters;
use crate::resolve::Role;
use crate::scenario::Case;

pub fn path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.json"))
}

pub fn output_paths(dir: &Path, case: &Case) -> Vec<PathBuf> {
    let mut v = Vec::new();
    if case.format.csv() {
        v.push(dir.join(format!("{}.csv", case.name)));
    }
    if case.format.mcap() {
        v.push(dir.join(format!("{}.mcap", case.name)));
    }
    v
}

/// The faults the plant really has, decoded from its parameter values after
/// initialisation by the plant's own encoding (`rotor_core::params`): a zone
/// placed by its start gets its segment and nearest paper position too.
/// Empty when healthy; an error when the values do not decode (a plant
/// other than RotorAmb, or one the FMU itself refused).
pub fn true_faults(plant: &BTreeMap<String, Value>) -> std::result::Result<Vec<TrueFault>, String> {
    let map: serde_json::Map<String, Value> =
        plant.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    PlantParameters::from_json(&map)
        .and_then(|p| p.rotor_spec())
        .and_then(|s| s.true_faults())
        .map_err(|e| e.to_string())
}

/// The sidecar's `fault` (the first fault, or null), `faults` (all of them)
/// and, when they cannot be decoded, `fault_error`.
fn fault_fields(plant: Option<&BTreeMap<String, Value>>) -> (Value, Value, Value) {
    match plant.map(true_faults) {
        None => (Value::Null, json!([]), Value::Null),
        Some(Ok(f)) => (
            f.first().map_or(Value::Null, |x| json!(x)),
            json!(f),
            Value::Null,
        ),
        Some(Err(e)) => (Value::Null, json!([]), json!(e)),
    }
}

fn fmu_info(f: &Fmu) -> Value {
    let token_key = if f.md.fmi_major == 2 {
        "guid"
    } else {
        "instantiation_token"
    };
    json!({
        "path": f.path.display().to_string(),
        "model_name": f.md.model_name,
        "fmi_version": f.md.fmi_version,
        token_key: f.md.token,
        "generation_tool": f.md.generation_tool,
        "archive_fnv1a64": f.digest,
    })
}

/// FNV-1a of the scenario's compact JSON: compared as a string, so a
/// float that parses back one ulp off cannot make a finished case rerun.
pub fn fingerprint(case: &Case) -> String {
    fnv1a64(serde_json::to_string(case).unwrap_or_default().as_bytes())
}

/// Everything about a case but its progress fields.
pub fn describe(
    case: &Case,
    fmus: [&Fmu; 2],
    columns: &[String],
    params: Option<&Parameters>,
) -> Value {
    let (fault, faults, fault_error) = fault_fields(params.map(|p| &p[Role::Plant.index()]));
    json!({
        "complete": false,
        "name": case.name,
        "tool": {"name": "cosim", "version": env!("CARGO_PKG_VERSION")},
        "scenario": case,
        "scenario_fingerprint": fingerprint(case),
        "seed": case.seed,
        "fmus": {"plant": fmu_info(fmus[0]), "controller": fmu_info(fmus[1])},
        "parameters": params.map(|p| json!({"plant": p[Role::Plant.index()], "controller": p[Role::Controller.index()]})),
        "fault": fault,
        "faults": faults,
        "fault_error": fault_error,
        "excitation": crate::excitation::describe(case),
        "columns": columns,
        "outputs": {
            "csv": case.format.csv().then(|| format!("{}.csv", case.name)),
            "mcap": case.format.mcap().then(|| format!("{}.mcap", case.name)),
        },
    })
}

/// Writes `value` to `<dir>/<name>.json` through a temporary file and a rename.
pub fn write(dir: &Path, name: &str, value: &Value) -> Result<()> {
    let final_path = path(dir, name);
    let tmp = dir.join(format!(".{name}.json.tmp"));
    let text = serde_json::to_string_pretty(value).map_err(|e| output_io(&final_path, e))? + "\n";
    std::fs::write(&tmp, text).map_err(|e| output_io(&tmp, e))?;
    if let Ok(f) = std::fs::File::open(&tmp) {
        let _ = f.sync_all();
    }
    std::fs::rename(&tmp, &final_path).map_err(|e| output_io(&final_path, e))
}

/// Whether `case` already has complete outputs in `dir`: its sidecar says
/// `complete: true`, describes the same scenario, and the files exist.
/// Without the FMUs (`cosim list`) that is all; see [`stale_fmus`].
pub fn is_complete(dir: &Path, case: &Case) -> bool {
    complete_sidecar(dir, case).is_some()
}

/// The sidecar of `case` if [`is_complete`] holds.
pub fn complete_sidecar(dir: &Path, case: &Case) -> Option<Value> {
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(path(dir, &case.name)).ok()?).ok()?;
    let same =
        v.get("scenario_fingerprint").and_then(Value::as_str) == Some(fingerprint(case).as_str());
    (v.get("complete") == Some(&Value::Bool(true))
        && same
        && output_paths(dir, case).iter().all(|p| p.is_file()))
    .then_some(v)
}

/// For a complete case's sidecar: the roles whose FMU archive is not the
/// one the outputs were made with (rebuilt FMUs keep their GUID when only
/// the code changed, so the GUID cannot tell). Sidecars from before the
/// digest was recorded count as stale.
pub fn stale_fmus(sidecar: &Value, fmus: [&Fmu; 2]) -> Vec<&'static str> {
    Role::BOTH
        .into_iter()
        .filter(|r| {
            sidecar
                .pointer(&format!("/fmus/{}/archive_fnv1a64", r.name()))
                .and_then(Value::as_str)
                != Some(fmus[r.index()].digest.as_str())
        })
        .map(|r| r.name())
        .collect()
}
