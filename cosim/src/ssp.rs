//! `cosim ssp`: one scenario as an SSP 1.0 archive that other masters
//! (ecos/ecospy, OMSimulator, ...) can run: `SystemStructure.ssd` with the
//! two components and their connections, the FMUs under `resources/`, and
//! the scenario's parameter values as a parameter set per component
//! (`resources/<scenario>-<role>.ssv`, both sets named after the scenario:
//! ecos applies them with `init(parameter_set = "<scenario>")`).
//!
//! OMSimulator's command line (`OMSimulator file.ssp`) needs two more
//! things, both harmless to the other masters: model and system names that
//! are identifiers (the scenario's name, `-` and all, stays in the
//! system's description), and OpenModelica's vendor annotation on the
//! system naming its fixed-step master with the scenario's step; its
//! annotation on the default experiment names the result file
//! (`<model>_res.csv`). Plain SSP 1.0 otherwise.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use quick_xml::escape::escape;
use zip::write::SimpleFileOptions;

use crate::error::{output_io, Error, Result};
use crate::fmu::{Fmu, Value, VarType, Variable};
use crate::resolve::{Binding, Role};
use crate::scenario::Case;

const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// OpenModelica's namespace for its vendor annotations (as OMSimulator writes it).
const OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

fn ssc_type(v: &Variable) -> &'static str {
    match v.ty {
        VarType::Float64 | VarType::Float32 => "Real",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
        _ => "Integer",
    }
}

fn value_text(v: Value) -> String {
    match v {
        Value::F64(x) => format!("{x:?}"),
        Value::I64(x) => x.to_string(),
        Value::U64(x) => x.to_string(),
        Value::Bool(x) => x.to_string(),
    }
}

fn ssv_name(case: &Case, role: Role) -> String {
    format!("resources/{}-{}.ssv", case.name, role.name())
}

/// `resources/<file name>` of a role's FMU (prefixed if both share a name).
fn fmu_entry(fmus: [&Fmu; 2], role: Role) -> String {
    let name = |f: &Fmu| {
        f.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "model.fmu".into())
    };
    let (a, b) = (name(fmus[0]), name(fmus[1]));
    let own = name(fmus[role.index()]);
    if a == b {
        format!("resources/{}-{own}", role.name())
    } else {
        format!("resources/{own}")
    }
}

/// The connectors of a role: coupled inputs/outputs, recorded outputs, set parameters.
fn connectors(role: Role, b: &Binding) -> Vec<(Variable, &'static str)> {
    let mut out: Vec<(Variable, &'static str)> = Vec::new();
    let mut add = |v: &Variable, kind: &'static str| {
        if !out.iter().any(|(w, _)| w.vr == v.vr && w.name == v.name) {
            out.push((v.clone(), kind));
        }
    };
    for c in &b.couplings {
        if c.from.0 == role {
            add(&c.from.1, "output");
        }
        if c.to.0 == role {
            add(&c.to.1, "input");
        }
    }
    for c in b
        .columns
        .iter()
        .filter(|c| c.role == role && c.var.causality == "output")
    {
        add(&c.var, "output");
    }
    for (v, _) in &b.params[role.index()] {
        add(v, "parameter");
    }
    out
}

/// The name of the system inside the model (`<model>.rotor_amb.plant.d1_y`
/// in OMSimulator's results).
pub const SYSTEM_NAME: &str = "rotor_amb";

/// `name` as an identifier (`[A-Za-z_][A-Za-z0-9_]*`): other characters
/// become `_`, and a leading digit gets a `_` before it.
pub fn identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if id.chars().next().is_none_or(|c| c.is_ascii_digit()) {
        id.insert(0, '_');
    }
    id
}

pub fn ssd(case: &Case, b: &Binding, fmus: [&Fmu; 2]) -> String {
    let mut x = String::new();
    let e = |s: &str| escape(s).into_owned();
    let model = identifier(&case.name);
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(x, "<ssd:SystemStructureDescription xmlns:ssd=\"{SSD}\" xmlns:ssc=\"{SSC}\" xmlns:ssv=\"{SSV}\" xmlns:oms=\"{OMS}\" version=\"1.0\" name=\"{model}\" generationTool=\"cosim {}\">", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(
        x,
        "  <ssd:System name=\"{SYSTEM_NAME}\" description=\"{}: {}\">",
        e(&case.name),
        e(case
            .description
            .as_deref()
            .unwrap_or("rotor-AMB closed loop"))
    );
    let _ = writeln!(x, "    <ssd:Elements>");
    for role in Role::BOTH {
        let _ = writeln!(x, "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\">", role.name(), e(&fmu_entry(fmus, role)));
        let _ = writeln!(x, "        <ssd:Connectors>");
        for (v, kind) in connectors(role, b) {
            let _ = writeln!(
                x,
                "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{}/></ssd:Connector>",
                e(&v.name),
                ssc_type(&v)
            );
        }
        let _ = writeln!(x, "        </ssd:Connectors>");
        if !b.params[role.index()].is_empty() {
            let _ = writeln!(x, "        <ssd:ParameterBindings>");
            let _ = writeln!(x, "          <ssd:ParameterBinding type=\"application/x-ssp-parameter-set\" source=\"{}\"/>", e(&ssv_name(case, role)));
            let _ = writeln!(x, "        </ssd:ParameterBindings>");
        }
        let _ = writeln!(x, "      </ssd:Component>");
    }
    let _ = writeln!(x, "    </ssd:Elements>");
    let _ = writeln!(x, "    <ssd:Connections>");
    for c in &b.couplings {
        let _ = writeln!(x, "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>", c.from.0.name(), e(&c.from.1.name), c.to.0.name(), e(&c.to.1.name));
    }
    let _ = writeln!(x, "    </ssd:Connections>");
    // OMSimulator: its fixed-step (Jacobi) master at the scenario's step.
    let _ = writeln!(x, "    <ssd:Annotations>");
    let _ = writeln!(x, "      <ssc:Annotation type=\"org.openmodelica\"><oms:Annotations><oms:SimulationInformation><oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{:?}\" relativeTolerance=\"0.0001\"/></oms:SimulationInformation></oms:Annotations></ssc:Annotation>", case.step_s);
    let _ = writeln!(x, "    </ssd:Annotations>");
    let _ = writeln!(x, "  </ssd:System>");
    let ordering = serde_json::to_value(case.ordering)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let _ = writeln!(
        x,
        "  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{:?}\">",
        case.duration_s
    );
    let _ = writeln!(x, "    <ssd:Annotations>");
    let _ = writeln!(x, "      <ssc:Annotation type=\"org.openmodelica\"><oms:Annotations><oms:SimulationInformation resultFile=\"{model}_res.csv\" loggingInterval=\"0\" bufferSize=\"10\" signalFilter=\"{SIGNAL_FILTER}\"/></oms:Annotations></ssc:Annotation>");
    let _ = writeln!(x, "      <ssc:Annotation type=\"org.rotor-amb.cosim\"><cosim:Experiment xmlns:cosim=\"urn:rotor-amb:cosim\" stepSize=\"{:?}\" ordering=\"{ordering}\" seed=\"{}\"/></ssc:Annotation>", case.step_s, case.seed);
    let _ = writeln!(x, "    </ssd:Annotations>");
    let _ = writeln!(x, "  </ssd:DefaultExperiment>");
    let _ = writeln!(x, "</ssd:SystemStructureDescription>");
    x
}

/// OMSimulator's list of the signals to write to its result file.
const SIGNAL_FILTER: &str = "resources/signalFilter.xml";

/// The scenario's recorded signals as OMSimulator's signal filter, so that
/// its result file holds the columns cosim's record has (`MODEL.SYSTEM.`
/// before each).
pub fn signal_filter(case: &Case, b: &Binding) -> String {
    let model = identifier(&case.name);
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(x, "<oms:SignalFilter xmlns:oms=\"{OMS}\" version=\"1.0\">");
    for c in &b.columns {
        let _ = writeln!(
            x,
            "  <oms:Variable name=\"{model}.{SYSTEM_NAME}.{}.{}\" type=\"{}\" kind=\"{}\"/>",
            c.role.name(),
            escape(c.var.name.as_str()),
            ssc_type(&c.var),
            escape(c.var.causality.as_str())
        );
    }
    let _ = writeln!(x, "</oms:SignalFilter>");
    x
}

pub fn ssv(case: &Case, params: &[(Variable, Value)]) -> String {
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        x,
        "<ssv:ParameterSet xmlns:ssv=\"{SSV}\" version=\"1.0\" name=\"{}\">",
        escape(case.name.as_str())
    );
    let _ = writeln!(x, "  <ssv:Parameters>");
    for (v, value) in params {
        let _ = writeln!(
            x,
            "    <ssv:Parameter name=\"{}\"><ssv:{} value=\"{}\"/></ssv:Parameter>",
            escape(v.name.as_str()),
            ssc_type(v),
            value_text(*value)
        );
    }
    let _ = writeln!(x, "  </ssv:Parameters>");
    let _ = writeln!(x, "</ssv:ParameterSet>");
    x
}

pub fn write(out: &Path, case: &Case, b: &Binding, fmus: [&Fmu; 2]) -> Result<()> {
    let io = |e: &dyn std::fmt::Display| output_io(out, e);
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| output_io(dir, e))?;
    }
    let file = std::fs::File::create(out).map_err(|e| io(&e))?;
    let mut z = zip::ZipWriter::new(file);
    let deflate = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let stored = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .large_file(true);
    let mut put = |name: &str, data: &[u8], opts: SimpleFileOptions| -> Result<()> {
        z.start_file(name, opts).map_err(|e| io(&e))?;
        z.write_all(data).map_err(|e| io(&e))
    };
    put(
        "SystemStructure.ssd",
        ssd(case, b, fmus).as_bytes(),
        deflate,
    )?;
    put(SIGNAL_FILTER, signal_filter(case, b).as_bytes(), deflate)?;
    for role in Role::BOTH {
        let f = fmus[role.index()];
        let bytes = std::fs::read(&f.path)
            .map_err(|e| Error::bad_input(format!("{}: {e}", f.path.display())))?;
        put(&fmu_entry(fmus, role), &bytes, stored)?;
        if !b.params[role.index()].is_empty() {
            put(
                &ssv_name(case, role),
                ssv(case, &b.params[role.index()]).as_bytes(),
                deflate,
            )?;
        }
    }
    z.finish().map_err(|e| io(&e))?;
    Ok(())
}
