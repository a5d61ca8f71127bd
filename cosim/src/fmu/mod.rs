//! Loading an `.fmu` as a third-party master does: unzip it, read
//! `modelDescription.xml`, dlopen the platform binary and resolve the FMI
//! functions. No model code is linked into `cosim`.

pub mod elf;
pub mod fmi2;
pub mod fmi3;
pub mod log;
pub mod md;

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
pub use md::{ModelDescription, VarType, Variable};

/// A typed scalar value crossing the FMI boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    F64(f64),
    I64(i64),
    U64(u64),
    Bool(bool),
}

impl Value {
    pub fn to_json(self) -> serde_json::Value {
        match self {
            Value::F64(v) => serde_json::json!(v),
            Value::I64(v) => serde_json::json!(v),
            Value::U64(v) => serde_json::json!(v),
            Value::Bool(v) => serde_json::json!(v),
        }
    }

    pub fn as_f64(self) -> f64 {
        match self {
            Value::F64(v) => v,
            Value::I64(v) => v as f64,
            Value::U64(v) => v as f64,
            Value::Bool(v) => f64::from(u8::from(v)),
        }
    }
}

/// A failed FMI call: the function, the status it returned and what the
/// FMU logged meanwhile.
#[derive(Debug, Clone)]
pub struct FmiError {
    pub function: &'static str,
    pub status: &'static str,
    pub messages: Vec<String>,
}

impl std::fmt::Display for FmiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} returned {}", self.function, self.status)?;
        if self.messages.is_empty() {
            write!(f, " (the FMU logged no message)")
        } else {
            write!(f, ": {}", self.messages.join("; "))
        }
    }
}

pub type FmiResult<T> = std::result::Result<T, FmiError>;

/// One instantiated Co-Simulation slave, FMI 2 or 3 alike. Dropping it
/// frees the instance.
pub trait Slave {
    /// FMI 2: `fmi2SetupExperiment` + `fmi2EnterInitializationMode`; FMI 3: `fmi3EnterInitializationMode`.
    fn enter_initialization(&mut self, start: f64, stop: f64) -> FmiResult<()>;
    fn exit_initialization(&mut self) -> FmiResult<()>;
    fn set_value(&mut self, var: &Variable, value: Value) -> FmiResult<()>;
    fn get_value(&mut self, var: &Variable) -> FmiResult<Value>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult<()>;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> FmiResult<()>;
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<()>;
    fn terminate(&mut self) -> FmiResult<()>;
}

enum Binary {
    V2(Box<fmi2::Library>),
    V3(Box<fmi3::Library>),
}

/// An unpacked, loaded FMU, shared by every instance (and thread) of a run.
pub struct Fmu {
    pub path: PathBuf,
    pub md: ModelDescription,
    /// The unzipped archive; removed when the FMU is dropped.
    dir: tempfile::TempDir,
    binary: Binary,
    /// FNV-1a of the archive's bytes: which build produced a result.
    pub digest: String,
}

/// `binaries/<platform>/` for this machine, FMI 2 and FMI 3 spelling.
fn platform(major: u8) -> (String, &'static str) {
    let ext = if cfg!(target_os = "windows") {
        "dll"
    } else if cfg!(target_os = "macos") {
        "dylib"
    } else {
        "so"
    };
    let os = if cfg!(target_os = "windows") {
        "windows"
    } else if cfg!(target_os = "macos") {
        "darwin"
    } else {
        "linux"
    };
    if major == 2 {
        let bits = if cfg!(target_pointer_width = "64") {
            "64"
        } else {
            "32"
        };
        (format!("{os}{bits}"), ext)
    } else {
        let arch = if cfg!(target_arch = "aarch64") {
            "aarch64"
        } else {
            "x86_64"
        };
        (format!("{arch}-{os}"), ext)
    }
}

impl Fmu {
    /// Opens `path` (`role` is `plant` or `controller`, for messages) and
    /// checks that it is FMI `version` Co-Simulation.
    pub fn open(path: &Path, role: &str, version: u8) -> Result<Fmu> {
        let what = format!("{role} FMU {}", path.display());
        let archive = std::fs::read(path).map_err(|e| {
            Error::bad_input(format!(
                "{what}: cannot open ({e}); build the FMUs with `cargo xtask fmu`"
            ))
        })?;
        let digest = crate::digest::fnv1a64(&archive);
        let dir = tempfile::Builder::new()
            .prefix("cosim-fmu-")
            .tempdir()
            .map_err(|e| Error::output(format!("cannot create a temporary directory: {e}")))?;
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(archive))
            .map_err(|e| Error::bad_input(format!("{what}: not a valid FMU (zip archive): {e}")))?;
        zip.extract(dir.path())
            .map_err(|e| Error::bad_input(format!("{what}: cannot unpack: {e}")))?;
        let md_path = dir.path().join("modelDescription.xml");
        let xml = std::fs::read(&md_path)
            .map_err(|_| Error::bad_input(format!("{what}: has no modelDescription.xml")))?;
        let xml = String::from_utf8(xml)
            .map_err(|_| Error::bad_input(format!("{what}: modelDescription.xml is not UTF-8")))?;
        let md = ModelDescription::parse(&xml, &format!("{what}: modelDescription.xml"))?;
        if md.fmi_major != version {
            return Err(Error::bad_input(format!(
                "{what} is FMI {} but the scenario asks for fmi_version = {version} (set fmi_version = {} or use the FMI {version} build under target/fmu/fmi{version}/)",
                md.fmi_version, md.fmi_major
            )));
        }
        let id = md.cs_model_identifier.clone().ok_or_else(|| {
            Error::bad_input(format!(
                "{what}: does not support Co-Simulation (no <CoSimulation> element)"
            ))
        })?;
        let (plat, ext) = platform(version);
        let lib = dir
            .path()
            .join("binaries")
            .join(&plat)
            .join(format!("{id}.{ext}"));
        if !lib.exists() {
            let have: Vec<String> = std::fs::read_dir(dir.path().join("binaries"))
                .map(|d| {
                    d.filter_map(|e| e.ok())
                        .map(|e| e.file_name().to_string_lossy().into_owned())
                        .collect()
                })
                .unwrap_or_default();
            return Err(Error::bad_input(format!("{what}: no binary binaries/{plat}/{id}.{ext} for this platform (platforms in the archive: {})", if have.is_empty() { "none".into() } else { have.join(", ") })));
        }
        // ELF platforms only: a truncated library would SIGBUS inside dlopen.
        if cfg!(all(unix, not(target_os = "macos"))) {
            let bytes = std::fs::read(&lib).map_err(|e| {
                Error::bad_input(format!(
                    "{what}: cannot read binaries/{plat}/{id}.{ext}: {e}"
                ))
            })?;
            elf::check(&bytes)
                .map_err(|m| Error::bad_input(format!("{what}: binaries/{plat}/{id}.{ext} {m}")))?;
        }
        let binary = match version {
            2 => Binary::V2(Box::new(
                fmi2::Library::load(&lib).map_err(|e| Error::bad_input(format!("{what}: {e}")))?,
            )),
            _ => Binary::V3(Box::new(
                fmi3::Library::load(&lib).map_err(|e| Error::bad_input(format!("{what}: {e}")))?,
            )),
        };
        Ok(Fmu {
            path: path.to_path_buf(),
            md,
            dir,
            binary,
            digest,
        })
    }

    pub fn resources_dir(&self) -> PathBuf {
        self.dir.path().join("resources")
    }

    /// A new Co-Simulation instance; `label` prefixes its log messages.
    pub fn instantiate(
        &self,
        instance_name: &str,
        label: String,
        verbose: bool,
    ) -> Result<Box<dyn Slave + '_>> {
        let sink = log::LogSink::new(label, verbose);
        let slave: Box<dyn Slave + '_> = match &self.binary {
            Binary::V2(lib) => Box::new(fmi2::Instance::new(
                lib,
                &self.md,
                instance_name,
                &self.resources_dir(),
                sink,
                verbose,
            )?),
            Binary::V3(lib) => Box::new(fmi3::Instance::new(
                lib,
                &self.md,
                instance_name,
                &self.resources_dir(),
                sink,
                verbose,
            )?),
        };
        Ok(slave)
    }
}
