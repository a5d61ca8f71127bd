//! Binding a scenario's names to the two FMUs' variables: parameter values
//! (typed and range-checked against the model description), recorded
//! columns and couplings. Every unknown name is reported at once, each with
//! the closest valid names, before any simulation starts.

use crate::error::{Error, Result};
use crate::fmu::{ModelDescription, Value, VarType, Variable};
use crate::scenario::Case;

/// The two FMUs of a loop, by role.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Plant,
    Controller,
}

impl Role {
    pub const BOTH: [Role; 2] = [Role::Plant, Role::Controller];
    pub fn name(self) -> &'static str {
        match self {
            Role::Plant => "plant",
            Role::Controller => "controller",
        }
    }
    pub fn index(self) -> usize {
        self as usize
    }
}

#[derive(Debug, Clone)]
pub struct Column {
    /// CSV header and MCAP field: the record entry as written (expanded if a pattern).
    pub header: String,
    pub role: Role,
    pub var: Variable,
}

/// One coupling: `from` output value becomes `to` input value each step.
#[derive(Debug, Clone)]
pub struct Coupling {
    pub from: (Role, Variable),
    pub to: (Role, Variable),
}

#[derive(Debug, Clone)]
pub struct Binding {
    /// Parameter values to set, per role (index = `Role::index`).
    pub params: [Vec<(Variable, Value)>; 2],
    pub columns: Vec<Column>,
    pub couplings: Vec<Coupling>,
}

/// `*` matches any run of characters (possibly empty).
pub fn glob(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || name.len() < first.len() + last.len() || !name.ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

/// `what "name" (closest: a, b, c)`, the candidates sorted by edit distance.
pub fn unknown<'a>(what: &str, name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    let mut c: Vec<(usize, &str)> = candidates
        .map(|v| (strsim::levenshtein(name, v), v))
        .collect();
    c.sort();
    c.dedup();
    let best: Vec<&str> = c.iter().take(3).map(|(_, v)| *v).collect();
    if best.is_empty() {
        format!("unknown {what} \"{name}\"")
    } else {
        format!(
            "unknown {what} \"{name}\" (closest valid names: {})",
            best.join(", ")
        )
    }
}

fn is_output(v: &Variable) -> bool {
    v.causality == "output"
}

/// A TOML value as the variable's FMI type, checked against min/max.
fn typed(var: &Variable, v: &toml::Value, fmi_major: u8) -> std::result::Result<Value, String> {
    let ty = var.ty.name(fmi_major);
    let value = match (var.ty, v) {
        (VarType::Float64, toml::Value::Float(f)) => Value::F64(*f),
        (VarType::Float64, toml::Value::Integer(i)) => Value::F64(*i as f64),
        (VarType::Int32 | VarType::Enumeration, toml::Value::Integer(i))
            if i32::try_from(*i).is_ok() =>
        {
            Value::I64(*i)
        }
        (VarType::Int64, toml::Value::Integer(i)) => Value::I64(*i),
        (VarType::UInt32, toml::Value::Integer(i)) if u32::try_from(*i).is_ok() => {
            Value::U64(*i as u64)
        }
        (VarType::UInt64, toml::Value::Integer(i)) if *i >= 0 => Value::U64(*i as u64),
        (VarType::Boolean, toml::Value::Boolean(b)) => Value::Bool(*b),
        (
            VarType::Int32 | VarType::Enumeration | VarType::UInt32 | VarType::UInt64,
            toml::Value::Integer(i),
        ) => return Err(format!("{i} is out of range for {ty}")),
        (
            VarType::Float64
            | VarType::Int32
            | VarType::Enumeration
            | VarType::Int64
            | VarType::UInt32
            | VarType::UInt64
            | VarType::Boolean,
            other,
        ) => {
            return Err(format!("{other} is not a valid {ty} value"));
        }
        (_, _) => return Err(format!("type {ty} is not supported by cosim")),
    };
    if let Value::F64(f) = value {
        if !f.is_finite() {
            return Err(format!("{f} is not finite"));
        }
    }
    let x = value.as_f64();
    if let Some(min) = var.min.as_deref().and_then(|s| s.parse::<f64>().ok()) {
        if x < min {
            return Err(format!("{v} is below its minimum {min}"));
        }
    }
    if let Some(max) = var.max.as_deref().and_then(|s| s.parse::<f64>().ok()) {
        if x > max {
            return Err(format!("{v} is above its maximum {max}"));
        }
    }
    Ok(value)
}

/// The plant variable the scenario's `seed` sets.
pub const SEED_VARIABLE: &str = "noise_seed";

pub fn bind(case: &Case, mds: [&ModelDescription; 2]) -> Result<Binding> {
    let mut errors = Vec::new();
    let mut params: [Vec<(Variable, Value)>; 2] = [Vec::new(), Vec::new()];
    for role in Role::BOTH {
        let md = mds[role.index()];
        let given = if role == Role::Plant {
            &case.plant
        } else {
            &case.controller
        };
        let parameters = || {
            md.variables
                .iter()
                .filter(|v| v.causality == "parameter")
                .map(|v| v.name.as_str())
        };
        for (name, value) in given {
            match md.variable(name) {
                None => errors.push(unknown(
                    &format!("{} parameter", role.name()),
                    name,
                    parameters(),
                )),
                // An input nothing feeds may be held at a value given here.
                Some(v) if v.causality != "parameter" && v.causality != "input" => {
                    errors.push(format!(
                        "{} variable \"{name}\" is an {}, not a parameter",
                        role.name(),
                        v.causality
                    ))
                }
                Some(_) if role == Role::Plant && name == SEED_VARIABLE => errors.push(format!(
                    "set the seed with `seed = ...`, not plant.{SEED_VARIABLE}"
                )),
                Some(v) => match typed(v, value, md.fmi_major) {
                    Ok(x) => params[role.index()].push((v.clone(), x)),
                    Err(m) => errors.push(format!("{} parameter {name}: {m}", role.name())),
                },
            }
        }
    }
    if let Some(v) = mds[0].variable(SEED_VARIABLE) {
        match typed(
            v,
            &toml::Value::Integer(i64::try_from(case.seed).unwrap_or(i64::MAX)),
            mds[0].fmi_major,
        ) {
            Ok(x) => params[0].push((v.clone(), x)),
            Err(m) => errors.push(format!("seed: {m}")),
        }
    }
    let columns = columns(case, mds, &mut errors);
    let couplings = couplings(case, mds, &mut errors);
    check_inputs(case, mds, &couplings, &params, &mut errors);
    if errors.is_empty() {
        Ok(Binding {
            params,
            columns,
            couplings,
        })
    } else {
        Err(Error::bad_input(errors.join("\n  ")))
    }
}

fn split_role(s: &str) -> (Option<Role>, &str) {
    for role in Role::BOTH {
        if let Some(rest) = s
            .strip_prefix(role.name())
            .and_then(|r| r.strip_prefix('.'))
        {
            return (Some(role), rest);
        }
    }
    (None, s)
}

fn columns(case: &Case, mds: [&ModelDescription; 2], errors: &mut Vec<String>) -> Vec<Column> {
    let mut out: Vec<Column> = Vec::new();
    for entry in &case.record {
        let (role, pattern) = split_role(entry);
        let mut found = Vec::new();
        for r in Role::BOTH {
            if role.is_some_and(|x| x != r) {
                continue;
            }
            for v in &mds[r.index()].variables {
                // A bare name means the FMU that outputs it.
                if glob(pattern, &v.name) && (role.is_some() || is_output(v)) {
                    let header = if pattern.contains('*') {
                        format!(
                            "{}{}",
                            role.map(|r| format!("{}.", r.name())).unwrap_or_default(),
                            v.name
                        )
                    } else {
                        entry.clone()
                    };
                    found.push(Column {
                        header,
                        role: r,
                        var: v.clone(),
                    });
                }
            }
        }
        if found.is_empty() {
            let all = mds.iter().zip(Role::BOTH).flat_map(|(md, r)| {
                md.variables
                    .iter()
                    .filter(move |v| {
                        role.is_some_and(|x| x == r) || (role.is_none() && is_output(v))
                    })
                    .map(|v| v.name.as_str())
            });
            errors.push(unknown(
                if role.is_some() {
                    "recorded variable"
                } else {
                    "recorded output (prefix plant. or controller. for other variables)"
                },
                pattern,
                all,
            ));
        } else if !pattern.contains('*') && found.len() > 1 {
            errors.push(format!("record \"{entry}\" is an output of both FMUs: write plant.{pattern} or controller.{pattern}"));
        }
        for c in found {
            if c.var.ty != VarType::Float64 || c.var.is_array {
                errors.push(format!(
                    "record \"{}\": only scalar Real/Float64 variables can be recorded",
                    c.header
                ));
            } else if !out.iter().any(|o| o.role == c.role && o.var.vr == c.var.vr) {
                out.push(c);
            }
        }
    }
    out
}

fn lookup(
    spec: &str,
    mds: [&ModelDescription; 2],
    errors: &mut Vec<String>,
) -> Option<(Role, Variable)> {
    match split_role(spec.trim()) {
        (Some(r), name) => match mds[r.index()].variable(name) {
            Some(v) => Some((r, v.clone())),
            None => {
                errors.push(unknown(
                    &format!("{} variable", r.name()),
                    name,
                    mds[r.index()].variables.iter().map(|v| v.name.as_str()),
                ));
                None
            }
        },
        (None, _) => {
            errors.push(format!(
                "connection end \"{spec}\" must start with plant. or controller."
            ));
            None
        }
    }
}

fn couplings(case: &Case, mds: [&ModelDescription; 2], errors: &mut Vec<String>) -> Vec<Coupling> {
    let mut out = Vec::new();
    if let Some(list) = &case.connections {
        for c in list {
            let Some((a, b)) = c.split_once("->") else {
                errors.push(format!(
                    "connection \"{c}\" must read \"plant.output -> controller.input\""
                ));
                continue;
            };
            if let (Some(from), Some(to)) = (lookup(a, mds, errors), lookup(b, mds, errors)) {
                if from.0 == to.0
                    || !is_output(&from.1)
                    || to.1.causality != "input"
                    || from.1.ty != VarType::Float64
                    || to.1.ty != VarType::Float64
                {
                    errors.push(format!("connection \"{c}\" must go from a Real output of one FMU to a Real input of the other"));
                } else {
                    out.push(Coupling { from, to });
                }
            }
        }
    } else {
        for (src, dst) in [
            (Role::Plant, Role::Controller),
            (Role::Controller, Role::Plant),
        ] {
            for v in mds[src.index()]
                .variables
                .iter()
                .filter(|v| is_output(v) && v.ty == VarType::Float64)
            {
                if let Some(w) = mds[dst.index()]
                    .variable(&v.name)
                    .filter(|w| w.causality == "input" && w.ty == VarType::Float64)
                {
                    out.push(Coupling {
                        from: (src, v.clone()),
                        to: (dst, w.clone()),
                    });
                }
            }
        }
        if out.is_empty() {
            errors.push("no plant output has the name of a controller input, or vice versa: nothing to couple (give `connections`)".into());
        }
    }
    out
}

/// The model names of the FMUs this master is written for, by role.
const MODEL_NAMES: [&str; 2] = ["RotorAmb", "AmbController"];

/// Inputs that may stay at their start value: the controller's external
/// test currents (`excitation_<axis>`, 0 A), which only a master with its
/// own signal source drives.
fn optional_input(name: &str) -> bool {
    name.starts_with("excitation_")
}

/// Every input must be fed by a coupling or held at a value the scenario
/// gives (but the [`optional_input`]s): an input left at its start value opens the loop, and the run
/// would "succeed" with a free-floating rotor. Swapped FMUs are named as
/// such, since they also put the seed and the `[plant]` values on the
/// wrong model.
fn check_inputs(
    case: &Case,
    mds: [&ModelDescription; 2],
    couplings: &[Coupling],
    set: &[Vec<(Variable, Value)>; 2],
    errors: &mut Vec<String>,
) {
    let mut open = Vec::new();
    for r in Role::BOTH {
        let i = r.index();
        for v in mds[i].variables.iter().filter(|v| v.causality == "input") {
            let connected = couplings.iter().any(|c| c.to.0 == r && c.to.1.vr == v.vr);
            let given = set[i].iter().any(|(w, _)| w.vr == v.vr);
            if connected && given {
                errors.push(format!(
                    "{} input {} is connected, so [{}] cannot also set it",
                    r.name(),
                    v.name,
                    r.name()
                ));
            } else if !(connected || given || (r == Role::Controller && optional_input(&v.name))) {
                open.push(format!("{}.{}", r.name(), v.name));
            }
        }
    }
    let swapped = mds[0].model_name == MODEL_NAMES[1] || mds[1].model_name == MODEL_NAMES[0];
    if swapped {
        errors.push(format!(
            "plant_fmu and controller_fmu look swapped: plant_fmu {} is model {} and controller_fmu {} is model {} (the plant is {}, the controller {})",
            case.plant_fmu.display(),
            mds[0].model_name,
            case.controller_fmu.display(),
            mds[1].model_name,
            MODEL_NAMES[0],
            MODEL_NAMES[1]
        ));
    }
    if !open.is_empty() {
        errors.push(format!(
            "{} input{} neither connected nor set by the scenario: {} (couple {} with `connections`, or hold {} at a value in [plant] / [controller])",
            open.len(),
            if open.len() == 1 { " is" } else { "s are" },
            open.join(", "),
            if open.len() == 1 { "it" } else { "them" },
            if open.len() == 1 { "it" } else { "them" },
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(
            glob("d*_y", "d1_y")
                && glob("*", "x")
                && glob("x_y1_*", "x_y1_6")
                && glob("a*b*c", "abc")
        );
        assert!(
            !glob("d*_y", "d1_vy_z")
                && !glob("d*_y", "d1_z")
                && !glob("ab", "abc")
                && !glob("a*a", "a")
        );
    }

    #[test]
    fn suggestions_are_nearest_first() {
        let m = unknown(
            "parameter",
            "fault_xi",
            ["speed_rad_s", "fault_xi_s", "fault_xi_b"].into_iter(),
        );
        assert!(
            m.contains("closest valid names: fault_xi_b, fault_xi_s, speed_rad_s"),
            "{m}"
        );
    }
}
