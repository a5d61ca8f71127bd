//! The part of `modelDescription.xml` a co-simulation master needs (FMI 2.0
//! and 3.0): identity, the Co-Simulation model identifier and the scalar
//! variables. Parsed with quick-xml into plain structs so that every later
//! check (names, types, ranges) works on data and can explain itself.

use std::collections::HashMap;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{Error, Result};

/// Scalar types of FMI 3 (FMI 2 `Real`, `Integer`, `Boolean`, `String`,
/// `Enumeration` map onto `Float64`, `Int32`, `Boolean`, `String`, `Enumeration`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Float64,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Enumeration,
    Binary,
    Clock,
}

impl VarType {
    fn from_fmi2(tag: &str) -> Option<VarType> {
        Some(match tag {
            "Real" => VarType::Float64,
            "Integer" => VarType::Int32,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            _ => return None,
        })
    }

    fn from_fmi3(tag: &str) -> Option<VarType> {
        use VarType::*;
        Some(match tag {
            "Float64" => Float64,
            "Float32" => Float32,
            "Int8" => Int8,
            "UInt8" => UInt8,
            "Int16" => Int16,
            "UInt16" => UInt16,
            "Int32" => Int32,
            "UInt32" => UInt32,
            "Int64" => Int64,
            "UInt64" => UInt64,
            "Boolean" => Boolean,
            "String" => String,
            "Enumeration" => Enumeration,
            "Binary" => Binary,
            "Clock" => Clock,
            _ => return None,
        })
    }

    /// The type's name in the FMU's own FMI version (for messages).
    pub fn name(self, fmi_major: u8) -> &'static str {
        match (self, fmi_major) {
            (VarType::Float64, 2) => "Real",
            (VarType::Int32, 2) => "Integer",
            (t, _) => match t {
                VarType::Float64 => "Float64",
                VarType::Float32 => "Float32",
                VarType::Int8 => "Int8",
                VarType::UInt8 => "UInt8",
                VarType::Int16 => "Int16",
                VarType::UInt16 => "UInt16",
                VarType::Int32 => "Int32",
                VarType::UInt32 => "UInt32",
                VarType::Int64 => "Int64",
                VarType::UInt64 => "UInt64",
                VarType::Boolean => "Boolean",
                VarType::String => "String",
                VarType::Enumeration => "Enumeration",
                VarType::Binary => "Binary",
                VarType::Clock => "Clock",
            },
        }
    }
}

#[derive(Debug, Clone)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    /// `parameter`, `calculatedParameter`, `input`, `output`, `local`, `independent`, ...
    pub causality: String,
    pub variability: String,
    pub start: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    pub unit: Option<String>,
    pub description: Option<String>,
    /// FMI 3 array variable (has `<Dimension>`): not supported by this master.
    pub is_array: bool,
}

#[derive(Debug, Clone, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct ModelDescription {
    /// As written, e.g. `2.0` or `3.0`.
    pub fmi_version: String,
    /// 2 or 3.
    pub fmi_major: u8,
    pub model_name: String,
    /// FMI 2 `guid` or FMI 3 `instantiationToken`.
    pub token: String,
    pub generation_tool: Option<String>,
    /// `modelIdentifier` of the `<CoSimulation>` element, if any.
    pub cs_model_identifier: Option<String>,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<Variable>,
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// Parses the XML text; `what` names the file in messages.
    pub fn parse(xml: &str, what: &str) -> Result<ModelDescription> {
        parse(xml).map_err(|m| Error::bad_input(format!("{what}: {m}")))
    }
}

fn attrs(e: &BytesStart) -> std::result::Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("bad attribute: {e}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|e| format!("bad attribute {key}: {e}"))?;
        out.insert(key, value.into_owned());
    }
    Ok(out)
}

fn float_attr(a: &HashMap<String, String>, key: &str) -> std::result::Result<Option<f64>, String> {
    a.get(key)
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("DefaultExperiment {key}=\"{s}\" is not a number"))
        })
        .transpose()
}

fn parse(xml: &str) -> std::result::Result<ModelDescription, String> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut md: Option<ModelDescription> = None;
    let mut in_model_variables = false;
    // FMI 2: the ScalarVariable being read (its type comes from a child).
    let mut scalar: Option<HashMap<String, String>> = None;
    let mut last_fmi3: Option<usize> = None;
    loop {
        let ev = reader.read_event().map_err(|e| {
            format!(
                "not well-formed XML at byte {}: {e}",
                reader.error_position()
            )
        })?;
        let (start, empty) = match &ev {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            Event::End(e) => {
                match e.local_name().as_ref() {
                    b"ModelVariables" => in_model_variables = false,
                    b"ScalarVariable" => scalar = None,
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let Some(e) = start else { continue };
        let tag = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
        let a = attrs(&e)?;
        if tag == "fmiModelDescription" {
            let fmi_version = a
                .get("fmiVersion")
                .cloned()
                .ok_or("fmiModelDescription has no fmiVersion")?;
            let fmi_major = match fmi_version.split('.').next() {
                Some("2") => 2,
                Some("3") => 3,
                _ => {
                    return Err(format!(
                        "fmiVersion \"{fmi_version}\" is not supported (FMI 2.0 and 3.0 are)"
                    ))
                }
            };
            let token_key = if fmi_major == 2 {
                "guid"
            } else {
                "instantiationToken"
            };
            md = Some(ModelDescription {
                token: a
                    .get(token_key)
                    .cloned()
                    .ok_or_else(|| format!("fmiModelDescription has no {token_key}"))?,
                model_name: a.get("modelName").cloned().unwrap_or_default(),
                generation_tool: a.get("generationTool").cloned(),
                fmi_version,
                fmi_major,
                cs_model_identifier: None,
                default_experiment: DefaultExperiment::default(),
                variables: Vec::new(),
                by_name: HashMap::new(),
            });
            continue;
        }
        let Some(m) = md.as_mut() else {
            return Err(format!(
                "root element is <{tag}>, expected <fmiModelDescription>"
            ));
        };
        match tag.as_str() {
            "CoSimulation" => m.cs_model_identifier = a.get("modelIdentifier").cloned(),
            "DefaultExperiment" => {
                m.default_experiment = DefaultExperiment {
                    start_time: float_attr(&a, "startTime")?,
                    stop_time: float_attr(&a, "stopTime")?,
                    step_size: float_attr(&a, "stepSize")?,
                }
            }
            "ModelVariables" => in_model_variables = !empty,
            "ScalarVariable" if m.fmi_major == 2 => scalar = Some(a),
            "Dimension" if m.fmi_major == 3 => {
                if let Some(i) = last_fmi3 {
                    m.variables[i].is_array = true;
                }
            }
            t => {
                let (ty, base) = if m.fmi_major == 2 {
                    match (&scalar, VarType::from_fmi2(t)) {
                        (Some(sv), Some(ty)) => (ty, sv.clone()),
                        _ => continue,
                    }
                } else {
                    match (in_model_variables, VarType::from_fmi3(t)) {
                        (true, Some(ty)) => (ty, a.clone()),
                        _ => continue,
                    }
                };
                let v = variable(ty, &base, &a, m.fmi_major)?;
                if m.by_name
                    .insert(v.name.clone(), m.variables.len())
                    .is_some()
                {
                    return Err(format!("variable \"{}\" is declared twice", v.name));
                }
                m.variables.push(v);
                last_fmi3 = (m.fmi_major == 3 && !empty).then(|| m.variables.len() - 1);
            }
        }
    }
    md.ok_or_else(|| "no <fmiModelDescription> element".to_string())
}

/// `base` holds name, causality, ...; `ty_attrs` start, min, max, unit
/// (the same map in FMI 3, the type child's in FMI 2).
fn variable(
    ty: VarType,
    base: &HashMap<String, String>,
    ty_attrs: &HashMap<String, String>,
    major: u8,
) -> std::result::Result<Variable, String> {
    let name = base.get("name").cloned().ok_or("a variable has no name")?;
    let vr = base
        .get("valueReference")
        .and_then(|s| s.trim().parse::<u32>().ok())
        .ok_or_else(|| format!("variable \"{name}\" has no valid valueReference"))?;
    let default_variability = if major == 3 && !matches!(ty, VarType::Float64 | VarType::Float32) {
        "discrete"
    } else {
        "continuous"
    };
    Ok(Variable {
        vr,
        ty,
        causality: base
            .get("causality")
            .cloned()
            .unwrap_or_else(|| "local".into()),
        variability: base
            .get("variability")
            .cloned()
            .unwrap_or_else(|| default_variability.into()),
        start: ty_attrs.get("start").cloned(),
        min: ty_attrs.get("min").cloned(),
        max: ty_attrs.get("max").cloned(),
        unit: ty_attrs.get("unit").cloned(),
        description: base.get("description").cloned(),
        is_array: false,
        name,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_versions_of_the_committed_descriptions() {
        for (dir, major) in [("fmi2", 2), ("fmi3", 3)] {
            let path = format!(
                "{}/../modelDescription/{dir}/RotorAmb.xml",
                env!("CARGO_MANIFEST_DIR")
            );
            let md =
                ModelDescription::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
            assert_eq!(md.fmi_major, major);
            assert_eq!(md.cs_model_identifier.as_deref(), Some("RotorAmb"));
            let v = md.variable("current_y1").unwrap();
            assert_eq!(
                (v.vr, v.causality.as_str(), v.ty),
                (100, "input", VarType::Float64)
            );
            let seed = md.variable("noise_seed").unwrap();
            assert_eq!(
                seed.ty,
                if major == 2 {
                    VarType::Int32
                } else {
                    VarType::UInt64
                }
            );
            assert_eq!(
                md.variable("fault_segment").unwrap().max.as_deref(),
                Some("3")
            );
        }
    }

    #[test]
    fn reports_broken_xml_without_panicking() {
        for bad in ["", "<a/>", "<fmiModelDescription fmiVersion=\"1.0\" guid=\"x\"/>", "<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\"><ModelVariables><ScalarVariable name=\"a\"><Real/></ScalarVariable>"] {
            assert!(ModelDescription::parse(bad, "t").is_err(), "{bad}");
        }
    }
}
