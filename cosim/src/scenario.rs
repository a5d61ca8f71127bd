//! Scenario and campaign files (TOML). A campaign is `[defaults]` plus a
//! list of `[[scenario]]` tables; a file without `[[scenario]]` is a single
//! scenario. Every table refuses unknown keys, so a typo is an error and
//! not a silently ignored setting.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::excitation::{self, Excitation};

/// The order of the exchange within a communication step: the core's, so
/// that a case and `rotor_core::stepper::SampledLoop` mean the same thing.
pub use rotor_core::stepper::Ordering;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Csv,
    Mcap,
    Both,
}

impl Format {
    pub fn csv(self) -> bool {
        matches!(self, Format::Csv | Format::Both)
    }
    pub fn mcap(self) -> bool {
        matches!(self, Format::Mcap | Format::Both)
    }
}

/// How MCAP messages are encoded: ROS 2 CDR with a `ros2msg` schema
/// (little-endian f64 per field; Foxglove decodes it) or JSON with a JSON
/// Schema (readable as text, about 13 bytes per value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum McapEncoding {
    Cdr,
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compression {
    Zstd,
    None,
}

/// One table of settings: `[defaults]` or one `[[scenario]]` (or a whole
/// single-scenario file). Everything is optional here; [`Case`] is the
/// merged, complete form.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    pub name: Option<String>,
    pub description: Option<String>,
    pub fmi_version: Option<u8>,
    pub plant_fmu: Option<PathBuf>,
    pub controller_fmu: Option<PathBuf>,
    pub duration_s: Option<f64>,
    pub step_s: Option<f64>,
    pub seed: Option<u64>,
    pub ordering: Option<Ordering>,
    /// Variables to record: `name` (the FMU that outputs it), `plant.name`,
    /// `controller.name`; `*` matches any run of characters.
    pub record: Option<Vec<String>>,
    pub format: Option<Format>,
    /// Record every n-th communication point (t = 0 always).
    pub decimation: Option<u64>,
    pub mcap_compression: Option<Compression>,
    pub mcap_encoding: Option<McapEncoding>,
    /// Write MCAP's chunk and message indexes (unset: only for records
    /// too large for a reader to load whole, see [`crate::output::mcap`]).
    pub mcap_index: Option<bool>,
    /// Stop when an exchanged or recorded value exceeds this magnitude.
    pub abort_above: Option<f64>,
    /// Explicit couplings `"plant.a -> controller.b"`; default: by equal names.
    pub connections: Option<Vec<String>>,
    /// A test current injected by the controller (ISO 14839-3).
    pub excitation: Option<Excitation>,
    /// Parameter values by FMU variable name.
    #[serde(default)]
    pub plant: BTreeMap<String, toml::Value>,
    #[serde(default)]
    pub controller: BTreeMap<String, toml::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    description: Option<String>,
    #[serde(default)]
    defaults: Entry,
    scenario: Vec<Entry>,
}

/// A complete scenario: what one case runs, as written to its sidecar.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    pub name: String,
    pub description: Option<String>,
    pub fmi_version: u8,
    pub plant_fmu: PathBuf,
    pub controller_fmu: PathBuf,
    pub duration_s: f64,
    pub step_s: f64,
    pub seed: u64,
    pub ordering: Ordering,
    pub record: Vec<String>,
    pub format: Format,
    pub decimation: u64,
    pub mcap_compression: Compression,
    pub mcap_encoding: McapEncoding,
    /// `None`: decided by the record's size. Absent from the sidecar when
    /// unset, so cases without one keep their fingerprints.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mcap_index: Option<bool>,
    pub abort_above: f64,
    pub connections: Option<Vec<String>>,
    /// Absent from the sidecar when there is none, so cases without one keep
    /// their fingerprints.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub excitation: Option<Excitation>,
    pub plant: BTreeMap<String, toml::Value>,
    pub controller: BTreeMap<String, toml::Value>,
}

impl Case {
    /// Communication steps: `duration_s / step_s`, which must be whole.
    pub fn steps(&self) -> u64 {
        (self.duration_s / self.step_s).round() as u64
    }
}

pub const DEFAULT_RECORD: [&str; 4] = ["d*_y", "d*_z", "bearing_*", "current_*"];

/// `$CARGO_TARGET_DIR/fmu/fmi<v>/<model>.fmu`, else `target/fmu/...` under the working directory.
pub fn default_fmu(version: u8, model: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    target
        .join("fmu")
        .join(format!("fmi{version}"))
        .join(format!("{model}.fmu"))
}

/// Parses a scenario or campaign file into complete cases, in file order.
pub fn load(path: &Path) -> Result<Vec<Case>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::bad_input(format!("{}: cannot read ({e})", path.display())))?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    parse(&text, &base, &stem).map_err(|e| e.context(path.display()))
}

/// `base` resolves relative FMU paths; `stem` names a nameless single scenario.
pub fn parse(text: &str, base: &Path, stem: &str) -> Result<Vec<Case>> {
    let table: toml::Table = toml::from_str(text).map_err(|e| Error::bad_input(e.to_string()))?;
    let (defaults, entries) = if table.contains_key("scenario") {
        let c: CampaignFile = toml::from_str(text).map_err(|e| Error::bad_input(e.to_string()))?;
        let _ = c.description;
        if c.defaults.name.is_some() {
            return Err(Error::bad_input("[defaults] cannot have a name"));
        }
        (c.defaults, c.scenario)
    } else {
        let mut e: Entry = toml::from_str(text).map_err(|e| Error::bad_input(e.to_string()))?;
        e.name.get_or_insert_with(|| stem.to_string());
        (Entry::default(), vec![e])
    };
    if entries.is_empty() {
        return Err(Error::bad_input("the campaign has no [[scenario]]"));
    }
    let mut cases = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let case = merge(&defaults, e, base).map_err(|err| {
            err.context(format!(
                "scenario {}",
                e.name
                    .as_deref()
                    .map(|n| format!("\"{n}\""))
                    .unwrap_or_else(|| format!("#{}", i + 1))
            ))
        })?;
        if cases.iter().any(|c: &Case| c.name == case.name) {
            return Err(Error::bad_input(format!(
                "scenario name \"{}\" is used twice",
                case.name
            )));
        }
        cases.push(case);
    }
    Ok(cases)
}

fn valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphanumeric())
        && chars.all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
}

fn merge(d: &Entry, e: &Entry, base: &Path) -> Result<Case> {
    let name = e
        .name
        .clone()
        .ok_or_else(|| Error::bad_input("has no name"))?;
    if !valid_name(&name) {
        return Err(Error::bad_input(format!(
            "name \"{name}\" must be letters, digits, '.', '_' or '-' (it names the output files)"
        )));
    }
    let fmi_version = e.fmi_version.or(d.fmi_version).unwrap_or(2);
    if !matches!(fmi_version, 2 | 3) {
        return Err(Error::bad_input(format!(
            "fmi_version = {fmi_version}: must be 2 or 3"
        )));
    }
    let fmu = |own: &Option<PathBuf>, def: &Option<PathBuf>, model: &str| match own
        .as_ref()
        .or(def.as_ref())
    {
        Some(p) if p.is_relative() => base.join(p),
        Some(p) => p.clone(),
        None => default_fmu(fmi_version, model),
    };
    let mut plant = d.plant.clone();
    plant.extend(e.plant.clone());
    let mut controller = d.controller.clone();
    controller.extend(e.controller.clone());
    let case = Case {
        name,
        description: e.description.clone().or(d.description.clone()),
        fmi_version,
        plant_fmu: fmu(&e.plant_fmu, &d.plant_fmu, "RotorAmb"),
        controller_fmu: fmu(&e.controller_fmu, &d.controller_fmu, "AmbController"),
        duration_s: e.duration_s.or(d.duration_s).unwrap_or(1.0),
        step_s: e.step_s.or(d.step_s).unwrap_or(1e-4),
        seed: e.seed.or(d.seed).unwrap_or(1),
        ordering: e.ordering.or(d.ordering).unwrap_or(Ordering::GaussSeidel),
        record: e
            .record
            .clone()
            .or(d.record.clone())
            .unwrap_or_else(|| DEFAULT_RECORD.iter().map(|s| s.to_string()).collect()),
        format: e.format.or(d.format).unwrap_or(Format::Both),
        decimation: e.decimation.or(d.decimation).unwrap_or(1),
        mcap_compression: e
            .mcap_compression
            .or(d.mcap_compression)
            .unwrap_or(Compression::Zstd),
        mcap_encoding: e
            .mcap_encoding
            .or(d.mcap_encoding)
            .unwrap_or(McapEncoding::Cdr),
        mcap_index: e.mcap_index.or(d.mcap_index),
        abort_above: e.abort_above.or(d.abort_above).unwrap_or(1e3),
        connections: e.connections.clone().or(d.connections.clone()),
        excitation: e.excitation.clone().or(d.excitation.clone()),
        plant,
        controller,
    };
    let mut case = case;
    excitation::apply(&mut case, e.duration_s.or(d.duration_s).is_some())?;
    check(&case)?;
    Ok(case)
}

/// Value checks that need no FMU (also re-run after command-line overrides).
pub fn check(c: &Case) -> Result<()> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(c.step_s) {
        return Err(Error::bad_input(format!(
            "step_s = {}: must be finite and > 0",
            c.step_s
        )));
    }
    if !positive(c.duration_s) {
        return Err(Error::bad_input(format!(
            "duration_s = {}: must be finite and > 0",
            c.duration_s
        )));
    }
    let n = (c.duration_s / c.step_s).round();
    if n < 1.0 || (n * c.step_s - c.duration_s).abs() > 1e-9 * c.duration_s || n > 1e13 {
        return Err(Error::bad_input(format!(
            "duration_s = {} is not a whole number of steps step_s = {}",
            c.duration_s, c.step_s
        )));
    }
    if c.decimation == 0 {
        return Err(Error::bad_input("decimation = 0: must be >= 1"));
    }
    if !positive(c.abort_above) {
        return Err(Error::bad_input(format!(
            "abort_above = {}: must be finite and > 0",
            c.abort_above
        )));
    }
    excitation::check(c)
}
