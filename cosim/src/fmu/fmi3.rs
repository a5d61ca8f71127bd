//! FMI 3.0 Co-Simulation through fmi-sys's dynamically loaded bindings
//! (no event mode, no early return: plain fixed communication steps).

use std::ffi::CString;
use std::path::Path;

use fmi_sys::fmi3 as sys;

use super::log::{self, LogSink};
use super::{FmiError, FmiResult, Slave, Value, VarType, Variable};
use crate::error::{Error, Result};

pub struct Library(sys::Fmi3Binding);

impl Library {
    pub fn load(path: &Path) -> std::result::Result<Library, String> {
        // SAFETY: loading an FMU runs its initialisers; that is what an FMU is for.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        let b = unsafe { sys::Fmi3Binding::from_library(lib) }
            .map_err(|e| format!("cannot bind {}: {e}", path.display()))?;
        let required = [
            (
                "fmi3InstantiateCoSimulation",
                b.fmi3InstantiateCoSimulation.is_ok(),
            ),
            ("fmi3FreeInstance", b.fmi3FreeInstance.is_ok()),
            (
                "fmi3EnterInitializationMode",
                b.fmi3EnterInitializationMode.is_ok(),
            ),
            (
                "fmi3ExitInitializationMode",
                b.fmi3ExitInitializationMode.is_ok(),
            ),
            ("fmi3Terminate", b.fmi3Terminate.is_ok()),
            ("fmi3SetFloat64", b.fmi3SetFloat64.is_ok()),
            ("fmi3GetFloat64", b.fmi3GetFloat64.is_ok()),
            ("fmi3SetInt32", b.fmi3SetInt32.is_ok()),
            ("fmi3GetInt32", b.fmi3GetInt32.is_ok()),
            ("fmi3SetInt64", b.fmi3SetInt64.is_ok()),
            ("fmi3GetInt64", b.fmi3GetInt64.is_ok()),
            ("fmi3SetUInt32", b.fmi3SetUInt32.is_ok()),
            ("fmi3GetUInt32", b.fmi3GetUInt32.is_ok()),
            ("fmi3SetUInt64", b.fmi3SetUInt64.is_ok()),
            ("fmi3GetUInt64", b.fmi3GetUInt64.is_ok()),
            ("fmi3SetBoolean", b.fmi3SetBoolean.is_ok()),
            ("fmi3GetBoolean", b.fmi3GetBoolean.is_ok()),
            ("fmi3DoStep", b.fmi3DoStep.is_ok()),
        ];
        let missing: Vec<&str> = required
            .iter()
            .filter(|(_, ok)| !ok)
            .map(|(n, _)| *n)
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "binary {} lacks FMI 3 functions: {}",
                path.display(),
                missing.join(", ")
            ));
        }
        Ok(Library(b))
    }
}

pub struct Instance<'a> {
    lib: &'a sys::Fmi3Binding,
    inst: sys::fmi3Instance,
    sink: Box<LogSink>,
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
        let mut res = std::path::absolute(resources)
            .unwrap_or_else(|_| resources.to_path_buf())
            .to_string_lossy()
            .into_owned();
        res.push(std::path::MAIN_SEPARATOR);
        let cstr = |s: &str, what: &str| {
            CString::new(s)
                .map_err(|_| Error::bad_input(format!("{what} contains a NUL character")))
        };
        let (cname, token, res) = (
            cstr(name, "instance name")?,
            cstr(&md.token, "instantiationToken")?,
            cstr(&res, "resource path")?,
        );
        // SAFETY: valid C strings; the environment (sink) outlives the instance.
        let inst = unsafe {
            lib.fmi3InstantiateCoSimulation(
                cname.as_ptr(),
                token.as_ptr(),
                res.as_ptr(),
                false,
                logging_on,
                false,
                false,
                std::ptr::null(),
                0,
                sink.as_env(),
                Some(log::fmi3_log_message),
                None,
            )
        };
        if inst.is_null() {
            let msgs = sink.take_recent();
            return Err(Error::bad_input(format!(
                "fmi3InstantiateCoSimulation of {} failed{}",
                md.model_name,
                if msgs.is_empty() {
                    String::new()
                } else {
                    format!(": {}", msgs.join("; "))
                }
            )));
        }
        Ok(Instance { lib, inst, sink })
    }

    fn check(&self, function: &'static str, status: sys::fmi3Status) -> FmiResult<()> {
        if status == sys::fmi3Status_fmi3OK || status == sys::fmi3Status_fmi3Warning {
            return Ok(());
        }
        Err(FmiError {
            function,
            status: log::status_name(status),
            messages: self.sink.take_recent(),
        })
    }
}

/// `fmi3Set<T>` / `fmi3Get<T>` of one scalar.
macro_rules! one {
    (set $self:ident, $f:ident, $vr:expr, $v:expr) => {{
        let (vr, v) = ([$vr], [$v]);
        let s = unsafe { $self.lib.$f($self.inst, vr.as_ptr(), 1, v.as_ptr(), 1) };
        $self.check(stringify!($f), s)
    }};
    (get $self:ident, $f:ident, $vr:expr, $zero:expr) => {{
        let (vr, mut v) = ([$vr], [$zero]);
        let s = unsafe { $self.lib.$f($self.inst, vr.as_ptr(), 1, v.as_mut_ptr(), 1) };
        $self.check(stringify!($f), s).map(|_| v[0])
    }};
}

impl Slave for Instance<'_> {
    fn enter_initialization(&mut self, start: f64, stop: f64) -> FmiResult<()> {
        let s = unsafe {
            self.lib
                .fmi3EnterInitializationMode(self.inst, false, 0.0, start, true, stop)
        };
        self.check("fmi3EnterInitializationMode", s)
    }

    fn exit_initialization(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3ExitInitializationMode(self.inst) };
        self.check("fmi3ExitInitializationMode", s)
    }

    fn set_value(&mut self, var: &Variable, value: Value) -> FmiResult<()> {
        match (var.ty, value) {
            (VarType::Float64, v) => one!(set self, fmi3SetFloat64, var.vr, v.as_f64()),
            (VarType::Int32 | VarType::Enumeration, Value::I64(v)) => {
                one!(set self, fmi3SetInt32, var.vr, v as i32)
            }
            (VarType::Int64, Value::I64(v)) => one!(set self, fmi3SetInt64, var.vr, v),
            (VarType::UInt32, Value::U64(v)) => one!(set self, fmi3SetUInt32, var.vr, v as u32),
            (VarType::UInt64, Value::U64(v)) => one!(set self, fmi3SetUInt64, var.vr, v),
            (VarType::Boolean, Value::Bool(v)) => one!(set self, fmi3SetBoolean, var.vr, v),
            _ => Err(FmiError {
                function: "fmi3Set*",
                status: "not attempted",
                messages: vec![format!("{} cannot take {value:?}", var.name)],
            }),
        }
    }

    fn get_value(&mut self, var: &Variable) -> FmiResult<Value> {
        match var.ty {
            VarType::Float64 => one!(get self, fmi3GetFloat64, var.vr, 0.0).map(Value::F64),
            VarType::Int32 | VarType::Enumeration => {
                one!(get self, fmi3GetInt32, var.vr, 0).map(|v| Value::I64(v.into()))
            }
            VarType::Int64 => one!(get self, fmi3GetInt64, var.vr, 0).map(Value::I64),
            VarType::UInt32 => {
                one!(get self, fmi3GetUInt32, var.vr, 0).map(|v| Value::U64(v.into()))
            }
            VarType::UInt64 => one!(get self, fmi3GetUInt64, var.vr, 0).map(Value::U64),
            VarType::Boolean => one!(get self, fmi3GetBoolean, var.vr, false).map(Value::Bool),
            _ => Err(FmiError {
                function: "fmi3Get*",
                status: "not attempted",
                messages: vec![format!("type of {} not supported", var.name)],
            }),
        }
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult<()> {
        let s = unsafe {
            self.lib.fmi3SetFloat64(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.check("fmi3SetFloat64", s)
    }

    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> FmiResult<()> {
        let s = unsafe {
            self.lib.fmi3GetFloat64(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        };
        self.check("fmi3GetFloat64", s)
    }

    fn do_step(&mut self, t: f64, h: f64) -> FmiResult<()> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
        let s = unsafe {
            self.lib.fmi3DoStep(
                self.inst,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        self.check("fmi3DoStep", s)?;
        if terminate {
            return Err(FmiError {
                function: "fmi3DoStep",
                status: "OK with terminateSimulation",
                messages: self.sink.take_recent(),
            });
        }
        Ok(())
    }

    fn terminate(&mut self) -> FmiResult<()> {
        let s = unsafe { self.lib.fmi3Terminate(self.inst) };
        self.check("fmi3Terminate", s)
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: the instance came from fmi3InstantiateCoSimulation and is freed once.
        unsafe { self.lib.fmi3FreeInstance(self.inst) };
    }
}
