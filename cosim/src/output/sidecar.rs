//! The JSON sidecar of a case (`<name>.json`): what was run (scenario,
//! every parameter value, FMU identities, seed, tool version, the true
//! fault) and whether the outputs are complete. It is written first with
//! `"complete": false` and rewritten last with `true`, atomically, so an
//! interrupted run is never mistaken for a finished one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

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

/// The fault the plant really has, from its parameter values after
/// initialisation (RotorAmb's `fault_*` variables); None if healthy.
pub fn true_fault(plant: &BTreeMap<String, Value>) -> Value {
    let num = |k: &str| plant.get(k).and_then(Value::as_f64);
    let segment = num("fault_segment").unwrap_or(0.0) as i64;
    let (xi_s, xi_b) = (
        num("fault_xi_s").unwrap_or(1.0),
        num("fault_xi_b").unwrap_or(1.0),
    );
    if segment == 0 || (xi_s == 1.0 && xi_b == 1.0) {
        return Value::Null;
    }
    let position = match num("fault_position").unwrap_or(0.0) as i64 {
        1 => "near-left",
        2 => "centre",
        3 => "near-right",
        _ => "by-start",
    };
    json!({
        "segment": if position == "by-start" { Value::Null } else { json!(format!("s{segment}")) },
        "position": position,
        "start_m": if position == "by-start" { json!(num("fault_start_m")) } else { Value::Null },
        "length_m": num("fault_length_m"),
        "xi_s": xi_s,
        "xi_b": xi_b,
    })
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

/// FNV-1a (64 bit) of `bytes`, as 16 hex digits.
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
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
    json!({
        "complete": false,
        "name": case.name,
        "tool": {"name": "cosim", "version": env!("CARGO_PKG_VERSION")},
        "scenario": case,
        "scenario_fingerprint": fingerprint(case),
        "seed": case.seed,
        "fmus": {"plant": fmu_info(fmus[0]), "controller": fmu_info(fmus[1])},
        "parameters": params.map(|p| json!({"plant": p[Role::Plant.index()], "controller": p[Role::Controller.index()]})),
        "fault": params.map(|p| true_fault(&p[Role::Plant.index()])).unwrap_or(Value::Null),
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
