//! FMI 2.0 Co-Simulation through fmi-sys's dynamically loaded bindings.
//!
//! fmi-sys calls `expect` on a missing symbol, so [`Library::load`] checks
//! every function this master uses up front and names the missing ones.

use std::ffi::CString;
use std::path::Path;

use fmi_sys::fmi2 as sys;

use super::log::{self, LogSink};
use super::{FmiError, FmiResult, Slave, Value, VarType, Variable};
use crate::error::{Error, Result};

pub struct Library(sys::Fmi2Binding);

impl Library {
    pub fn load(path: &Path) -> std::result::Result<Library, String> {
        // SAFETY: loading an FMU runs its initialisers; that is what an FMU is for.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        let b = unsafe { sys::Fmi2Binding::from_library(lib) }
            .map_err(|e| format!("cannot bind {}: {e}", path.display()))?;
        let required = [
            ("fmi2Instantiate", b.fmi2Instantiate.is_ok()),
            ("fmi2FreeInstance", b.fmi2FreeInstance.is_ok()),
            ("fmi2SetupExperiment", b.fmi2SetupExperiment.is_ok()),
            (
                "fmi2EnterInitializationMode",
                b.fmi2EnterInitializationMode.is_ok(),
            ),
            (
                "fmi2ExitInitializationMode",
                b.fmi2ExitInitializationMode.is_ok(),
            ),
            ("fmi2Terminate", b.fmi2Terminate.is_ok()),
            ("fmi2SetReal", b.fmi2SetReal.is_ok()),
            ("fmi2GetReal", b.fmi2GetReal.is_ok()),
            ("fmi2SetInteger", b.fmi2SetInteger.is_ok()),
            ("fmi2GetInteger", b.fmi2GetInteger.is_ok()),
            ("fmi2SetBoolean", b.fmi2SetBoolean.is_ok()),
            ("fmi2GetBoolean", b.fmi2GetBoolean.is_ok()),
            ("fmi2DoStep", b.fmi2DoStep.is_ok()),
        ];
        let missing: Vec<&str> = required
            .iter()
            .filter(|(_, ok)| !ok)
            .map(|(n, _)| *n)
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "binary {} lacks FMI 2 functions: {}",
                path.display(),
                missing.join(", ")
            ));
        }
        Ok(Library(b))
    }
}

pub struct Instance<'a> {
    lib: &'a sys::Fmi2Binding,
    c: sys::fmi2Component,
    // Kept alive for the component's lifetime (FMI 2 requires both).
    _callbacks: Box<sys::fmi2CallbackFunctions>,
    sink: Box<LogSink>,
}

fn file_uri(dir: &Path) -> String {
    let abs = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
    let mut uri = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                uri.push(b as char)
            }
            _ => uri.push_str(&format!("%{b:02X}")),
        }
    }
    uri
}

fn c_string(s: &str, what: &str) -> Result<CString> {
    CString::new(s).map_err(|_| Error::bad_input(format!("{what} contains a NUL character")))
}

impl<'a> Instance<'a> {
    pub fn new(
        lib: &'a Library,
        md: &super::ModelDescription,
        name: &str,
        resources: &Path,
        sink: Box<LogSink>,
        logging_on: bool,
    ) -> Result<Instance<'a>> {
        let lib = &lib.0;
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(log::cosim_fmi2_logger),
            allocateMemory: Some(log::cosim_fmi2_calloc),
            freeMemory: Some(log::cosim_fmi2_free),
            stepFinished: None,
            componentEnvironment: sink.as_env(),
        });
        let (cname, guid, uri) = (
            c_string(name, "instance name")?,
            c_string(&md.token, "guid")?,
            c_string(&file_uri(resources), "resource path")?,
        );
        // SAFETY: valid C strings and callbacks that outlive the component.
        let c = unsafe {
            lib.fmi2Instantiate(
                cname.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                0,
                i32::from(logging_on),
            )
        };
        if c.is_null() {
            let msgs = sink.take_recent();
            return Err(Error::bad_input(format!(
                "fmi2Instantiate of {} failed{}",
                md.model_name,
                if msgs.is_empty() {
                    String::new()
                } else {
                    format!(": {}", msgs.join("; "))
                }
            )));
        }
        Ok(Instance {
            lib,
            c,
            _callbacks: callbacks,
            sink,
        })
    }

    fn check(&self, function: &'static str, status: sys::fmi2Status) -> FmiResult<()> {
        if status == sys::fmi2Status_fmi2OK || status == sys::fmi2Status_fmi2Warning {
            return Ok(());
        }
        Err(FmiError {
            function,
            status: log::status_name(status),
            messages: self.sink.take_recent(),
        })
    }
}

impl Slave for Instance<'_> {
    fn enter_initialization(&mut self, start: f64, stop: f64) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2SetupExperiment(self.c, 0, 0.0, start, 1, stop) };
        self.check("fmi2SetupExperiment", s)?;
        let s = unsafe { self.lib.fmi2EnterInitializationMode(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }

    fn exit_initialization(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2ExitInitializationMode(self.c) };
        self.check("fmi2ExitInitializationMode", s)
    }

    fn set_value(&mut self, var: &Variable, value: Value) -> FmiResult<()> {
        let vr = [var.vr];
        // SAFETY (all three): one value reference, one value.
        match (var.ty, value) {
            (VarType::Float64, v) => {
                let s = unsafe { self.lib.fmi2SetReal(self.c, vr.as_ptr(), 1, &v.as_f64()) };
                self.check("fmi2SetReal", s)
            }
            (VarType::Int32 | VarType::Enumeration, Value::I64(v)) => {
                let s = unsafe { self.lib.fmi2SetInteger(self.c, vr.as_ptr(), 1, &(v as i32)) };
                self.check("fmi2SetInteger", s)
            }
            (VarType::Boolean, Value::Bool(v)) => {
                let s = unsafe {
                    self.lib
                        .fmi2SetBoolean(self.c, vr.as_ptr(), 1, &i32::from(v))
                };
                self.check("fmi2SetBoolean", s)
            }
            _ => Err(FmiError {
                function: "fmi2Set*",
                status: "not attempted",
                messages: vec![format!("{} cannot take {value:?}", var.name)],
            }),
        }
    }

    fn get_value(&mut self, var: &Variable) -> FmiResult<Value> {
        let vr = [var.vr];
        match var.ty {
            VarType::Float64 => {
                let mut v = 0.0;
                let s = unsafe { self.lib.fmi2GetReal(self.c, vr.as_ptr(), 1, &mut v) };
                self.check("fmi2GetReal", s).map(|_| Value::F64(v))
            }
            VarType::Int32 | VarType::Enumeration => {
                let mut v = 0;
                let s = unsafe { self.lib.fmi2GetInteger(self.c, vr.as_ptr(), 1, &mut v) };
                self.check("fmi2GetInteger", s)
                    .map(|_| Value::I64(v.into()))
            }
            VarType::Boolean => {
                let mut v = 0;
                let s = unsafe { self.lib.fmi2GetBoolean(self.c, vr.as_ptr(), 1, &mut v) };
                self.check("fmi2GetBoolean", s).map(|_| Value::Bool(v != 0))
            }
            _ => Err(FmiError {
                function: "fmi2Get*",
                status: "not attempted",
                messages: vec![format!("type of {} not supported", var.name)],
            }),
        }
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult<()> {
        debug_assert_eq!(vrs.len(), values.len());
        let s = unsafe {
            self.lib
                .fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }

    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> FmiResult<()> {
        debug_assert_eq!(vrs.len(), values.len());
        let s = unsafe {
            self.lib
                .fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetReal", s)
    }

    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2DoStep(self.c, t, h, 1) };
        self.check("fmi2DoStep", s)
    }

    fn terminate(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi2Terminate(self.c) };
        self.check("fmi2Terminate", s)
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: the component came from fmi2Instantiate and is freed once.
        unsafe { self.lib.fmi2FreeInstance(self.c) };
    }
}
