//! The version-independent bodies of the FMI functions, beneath the thin C
//! layers [`crate::fmi2`] and [`crate::fmi3`] (as the Modelica Reference
//! FMUs' `cosimulation.c` beneath `fmi2Functions.c` and `fmi3Functions.c`).
//!
//! An exported function converts its C arguments (array pointers to
//! `Option`s of slices, out-pointers to `Option<&mut _>`, C booleans to
//! `bool`), calls one body here and converts the returned [`Status`]. The
//! bodies below check the arguments in the order the standards' functions
//! did, with the messages' argument names from the version's [`Api`]; the
//! state machine, stepping, the checks the variable table implies and the
//! Float64 fast path are methods of [`Instance`], called from here or, where
//! nothing else is to do (enter/exit initialization, terminate, reset,
//! do step), directly from the version's layer.
//!
//! # Safety
//! The `unsafe` functions take C strings, FMU state handles or byte buffers
//! and trust them as far as the standard obliges the importer to (see
//! [`crate::fmi2`]).

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{panic_message, FmiVersion, Instance, Snapshot};
use crate::log::{Logger, Sink, Status};
use crate::model::FmuModel;
use crate::token::instantiation_token;
use crate::variable::{Value, ValueReference, VarType, Variable};

/// What the shared bodies need to know of the FMI version: which instance
/// pointers are its own, and the header's argument names for the messages.
pub(crate) struct Api {
    pub(crate) version: FmiVersion,
    /// The value-reference array of get/set (`vr`, `valueReferences`).
    pub(crate) vrs: &'static str,
    /// The value array of get/set (`value`, `values`).
    pub(crate) values: &'static str,
    /// The name of the Float64 type (`Real`, `Float64`).
    pub(crate) float64: &'static str,
    /// The FMU state argument (`FMUstate`, `FMUState`).
    pub(crate) state: &'static str,
}

/// Why every Model Exchange (and Scheduled Execution) function refuses.
pub(crate) const CS_ONLY: &str = "this FMU implements Co-Simulation only";

// ---------------------------------------------------------------- conversions

/// A C string, `None` for a null pointer or text that is not UTF-8.
pub(crate) unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// A C array of `n` elements, `None` for a null pointer (unless `n = 0`).
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// As [`slice`], writable.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// A C boolean: `fmi2Boolean` (an int) or `fmi3Boolean` (a bool).
pub(crate) trait CBoolean: Copy {
    fn from_bool(b: bool) -> Self;
    fn to_bool(self) -> bool;
}

impl CBoolean for c_int {
    #[inline]
    fn from_bool(b: bool) -> Self {
        b as c_int
    }
    #[inline]
    fn to_bool(self) -> bool {
        self != 0
    }
}

impl CBoolean for bool {
    #[inline]
    fn from_bool(b: bool) -> Self {
        b
    }
    #[inline]
    fn to_bool(self) -> bool {
        self
    }
}

// ---------------------------------------------------------------- calls

/// Runs `body` on the instance behind `c` ([`Instance::guard`]: traced,
/// refused in Fatal, panics contained); a null or foreign pointer (of the
/// other version, or freed) is an Error with nobody to tell.
#[inline]
pub(crate) unsafe fn with<M: FmuModel>(
    c: *mut c_void,
    api: &Api,
    func: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    match Instance::<M>::from_ptr(c, api.version) {
        Some(inst) => inst.guard(func, body),
        None => Status::Error,
    }
}

pub(crate) fn null_arg<M: FmuModel>(inst: &Instance<M>, func: &str, what: &str) -> Status {
    inst.log_error(&format!("{func}: `{what}` is a null pointer"));
    Status::Error
}

pub(crate) fn unsupported<M: FmuModel>(inst: &Instance<M>, func: &str, why: &str) -> Status {
    inst.log_error(&format!("{func}: not supported ({why})"));
    Status::Error
}

/// Defines functions of capabilities the FMU does not provide: each checks
/// its instance (through the invoking module's `with`) and refuses with an
/// Error that says why.
macro_rules! not_provided {
    ($inst:ty => $status:ty; $($name:ident = $cname:literal, $why:expr, ( $($arg:ident : $ty:ty),* );)*) => {$(
        pub unsafe extern "C" fn $name<M: FmuModel>(instance: $inst $(, $arg: $ty)*) -> $status {
            $(let _ = $arg;)*
            with::<M>(instance, $cname, |inst| $crate::common::unsupported(inst, $cname, $why))
        }
    )*};
}
pub(crate) use not_provided;

// ---------------------------------------------------------------- instances

/// The arguments of `fmi2Instantiate` / `fmi3InstantiateCoSimulation` that
/// decide whether there is an instance.
pub(crate) struct Instantiate<'a> {
    pub(crate) func: &'static str,
    pub(crate) version: FmiVersion,
    /// `instanceName` (`None`: a null pointer).
    pub(crate) name: Option<&'a str>,
    /// An interface type the importer asked for and the FMU refuses, checked
    /// after the name (FMI 2's `fmuType`); the message adds [`CS_ONLY`].
    pub(crate) refused_type: Option<&'static str>,
    /// What the standard calls the instantiation token (`GUID`,
    /// `instantiationToken`), and the importer's C string (read only once
    /// the checks before it passed).
    pub(crate) token_name: &'static str,
    pub(crate) token: *const c_char,
    pub(crate) logging_on: bool,
    /// Requests the FMU ignores: (requested, warning once instantiated).
    pub(crate) ignored: &'a [(bool, &'static str)],
}

/// A new instance as the C pointer, or null (the reason logged through a
/// logger of `sink`, under the instance name or `?`).
pub(crate) unsafe fn instantiate<M: FmuModel>(
    args: Instantiate,
    sink: impl Fn() -> Sink,
) -> *mut c_void {
    let Instantiate {
        func,
        version,
        name,
        refused_type,
        token_name,
        token,
        logging_on,
        ignored,
    } = args;
    let name = name.unwrap_or("");
    let early = Logger::new(sink(), if name.is_empty() { "?" } else { name }, false);
    let result = catch_unwind(AssertUnwindSafe(|| {
        if name.is_empty() {
            return Err(format!("{func}: instanceName must be a non-empty string"));
        }
        if let Some(what) = refused_type {
            return Err(format!("{func}: {what} ({CS_ONLY})"));
        }
        let expected = instantiation_token::<M>();
        match cstr(token) {
            Some(t) if t == expected => {}
            t => {
                return Err(format!(
                    "{func}: {token_name} {t:?} does not match this binary's {expected:?}"
                ))
            }
        }
        let logger = Logger::new(sink(), name, logging_on);
        let inst = Instance::<M>::new(version, logger).map_err(|e| format!("{func}: {e}"))?;
        for &(requested, warning) in ignored {
            if requested {
                inst.logger().warning(&format!("{func}: {warning}"));
            }
        }
        inst.logger()
            .event(&format!("{func}: {} instantiated", M::MODEL_NAME));
        Ok(inst)
    }));
    match result {
        Ok(Ok(inst)) => Box::into_raw(inst) as *mut c_void,
        Ok(Err(msg)) => {
            early.error(&msg);
            std::ptr::null_mut()
        }
        Err(e) => {
            early.error(&format!(
                "{func}: internal error (panic): {}",
                panic_message(&*e)
            ));
            std::ptr::null_mut()
        }
    }
}

/// Frees the instance behind `c` (nothing for a null or foreign pointer).
pub(crate) unsafe fn free_instance<M: FmuModel>(c: *mut c_void, api: &Api) {
    if let Some(inst) = Instance::<M>::from_ptr(c, api.version) {
        inst.invalidate();
        let b = Box::from_raw(inst as *mut Instance<M>);
        let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
    }
}

/// `fmi*SetDebugLogging`.
pub(crate) unsafe fn set_debug_logging<M: FmuModel>(
    inst: &mut Instance<M>,
    func: &str,
    on: bool,
    categories: Option<&[*const c_char]>,
) -> Status {
    let Some(cats) = categories else {
        return null_arg(inst, func, "categories");
    };
    let mut names = Vec::with_capacity(cats.len());
    for p in cats {
        match cstr(*p) {
            Some(s) => names.push(s.to_string()),
            None => return null_arg(inst, func, "categories[i]"),
        }
    }
    match inst.logger.set_debug_logging(on, &names) {
        Ok(()) => Status::Ok,
        Err(unknown) => {
            inst.log_error(&format!("{func}: unknown log categories {unknown:?}"));
            Status::Error
        }
    }
}

/// What an importer may ask after a step (FMI 2's status getters, FMI 3's
/// DoStep outputs): steps are synchronous and complete, without events,
/// and the FMU never asks to terminate.
pub(crate) struct StepStatus {
    pub(crate) last_successful_time: f64,
    pub(crate) terminate: bool,
    pub(crate) event_handling_needed: bool,
    pub(crate) early_return: bool,
}

#[inline]
pub(crate) fn step_status<M: FmuModel>(inst: &Instance<M>) -> StepStatus {
    StepStatus {
        last_successful_time: inst.time,
        terminate: false,
        event_handling_needed: false,
        early_return: false,
    }
}

// ---------------------------------------------------------------- get/set

/// How a C type of get/set reaches the table: its name in messages, the
/// variable types it accepts and the conversions (Float64 has its own path,
/// [`get_float64`], [`set_float64`]).
pub(crate) struct ValueType<T> {
    pub(crate) name: &'static str,
    pub(crate) accepted: &'static [VarType],
    pub(crate) get: fn(Value) -> Result<T, String>,
    pub(crate) set: fn(&Variable, T) -> Result<Value, String>,
}

/// The message of a model that returned a value of another type.
pub(crate) fn model_returned(v: Value) -> String {
    format!("model returned {v:?}")
}

/// Boolean, as `fmi2Boolean` or `fmi3Boolean`.
pub(crate) const fn boolean<T: CBoolean>() -> ValueType<T> {
    fn get<T: CBoolean>(v: Value) -> Result<T, String> {
        match v {
            Value::Bool(x) => Ok(T::from_bool(x)),
            other => Err(model_returned(other)),
        }
    }
    fn set<T: CBoolean>(_: &Variable, x: T) -> Result<Value, String> {
        Ok(Value::Bool(x.to_bool()))
    }
    ValueType {
        name: "Boolean",
        accepted: &[VarType::Boolean],
        get: get::<T>,
        set: set::<T>,
    }
}

/// The two arrays of a get/set, or the Error for the first null pointer.
#[inline(always)]
fn arrays<'a, M: FmuModel, V>(
    inst: &Instance<M>,
    api: &Api,
    func: &str,
    vrs: Option<&'a [ValueReference]>,
    values: Option<V>,
) -> Result<(&'a [ValueReference], V), Status> {
    let Some(vrs) = vrs else {
        return Err(null_arg(inst, func, api.vrs));
    };
    let Some(values) = values else {
        return Err(null_arg(inst, func, api.values));
    };
    Ok((vrs, values))
}

/// `fmi2GetReal` / `fmi3GetFloat64` ([`Instance::get_f64_values`]).
/// Always inlined, as [`set_float64`]: in the C function's closure the
/// checks cost what they did before there was a shared body (callgrind on
/// fmu-rotor/examples/fmi_overhead.rs: the same instructions per call).
#[inline(always)]
pub(crate) fn get_float64<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    vrs: Option<&[ValueReference]>,
    out: Option<&mut [f64]>,
) -> Status {
    match arrays(inst, api, func, vrs, out) {
        Ok((vrs, out)) => inst.get_f64_values(func, vrs, out, api.float64),
        Err(s) => s,
    }
}

/// `fmi2SetReal` / `fmi3SetFloat64` ([`Instance::set_f64_values`]).
#[inline(always)]
pub(crate) fn set_float64<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    vrs: Option<&[ValueReference]>,
    vals: Option<&[f64]>,
) -> Status {
    match arrays(inst, api, func, vrs, vals) {
        Ok((vrs, vals)) => inst.set_f64_values(func, vrs, vals, api.float64),
        Err(s) => s,
    }
}

/// Get of a type other than Float64.
pub(crate) fn get<M: FmuModel, T>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    vrs: Option<&[ValueReference]>,
    out: Option<&mut [T]>,
    ty: &ValueType<T>,
) -> Status {
    match arrays(inst, api, func, vrs, out) {
        Ok((vrs, out)) => inst.get_values(func, vrs, out, ty.accepted, ty.name, |_, v| (ty.get)(v)),
        Err(s) => s,
    }
}

/// Set of a type other than Float64.
pub(crate) fn set<M: FmuModel, T: Copy>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    vrs: Option<&[ValueReference]>,
    vals: Option<&[T]>,
    ty: &ValueType<T>,
) -> Status {
    match arrays(inst, api, func, vrs, vals) {
        Ok((vrs, vals)) => inst.set_values(func, vrs, vals, ty.accepted, ty.name, ty.set),
        Err(s) => s,
    }
}

/// Get of a type that no variable of the table has: any value reference is
/// unknown (an empty request is fine in a valid state).
pub(crate) fn get_absent<M: FmuModel, T>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    vrs: Option<&[ValueReference]>,
    out: Option<&mut [T]>,
    type_name: &str,
) -> Status {
    match arrays(inst, api, func, vrs, out) {
        Ok((vrs, out)) => inst.get_values(func, vrs, out, &[], type_name, |_, _| {
            Err(format!("no {type_name} variables"))
        }),
        Err(s) => s,
    }
}

/// Set of a type that no variable of the table has.
pub(crate) fn set_absent<M: FmuModel, T: Copy>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    vrs: Option<&[ValueReference]>,
    vals: Option<&[T]>,
    type_name: &str,
) -> Status {
    match arrays(inst, api, func, vrs, vals) {
        Ok((vrs, vals)) => inst.set_values(func, vrs, vals, &[], type_name, |_, _| {
            Err(format!("no {type_name} variables"))
        }),
        Err(s) => s,
    }
}

// ---------------------------------------------------------------- FMU state

/// `fmi2FMUstate` / `fmi3FMUState`: null or a [`Snapshot`].
pub(crate) type StateHandle = *mut c_void;

fn not_a_state<M: FmuModel>(inst: &Instance<M>, func: &str, what: &str) -> Status {
    inst.log_error(&format!("{func}: {what} is not an FMU state of this FMU"));
    Status::Error
}

/// `fmi*GetFMUstate`: a new state in `*slot` if null, else the one there
/// overwritten.
pub(crate) unsafe fn get_state<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    slot: Option<&mut StateHandle>,
) -> Status {
    if let Err(s) = inst.allow(func, &Instance::<M>::STATE_PHASES) {
        return s;
    }
    let Some(slot) = slot else {
        return null_arg(inst, func, api.state);
    };
    if slot.is_null() {
        *slot = Box::into_raw(inst.save_state(None).unwrap()) as StateHandle;
    } else {
        match Snapshot::from_ptr(*slot) {
            Some(s) => {
                inst.save_state(Some(s));
            }
            None => {
                inst.log_error(&format!(
                    "{func}: *{} is neither NULL nor an FMU state of this FMU",
                    api.state
                ));
                return Status::Error;
            }
        }
    }
    Status::Ok
}

/// `fmi*SetFMUstate`.
pub(crate) unsafe fn set_state<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    state: StateHandle,
) -> Status {
    if let Err(s) = inst.allow(func, &Instance::<M>::STATE_PHASES) {
        return s;
    }
    match Snapshot::from_ptr(state) {
        Some(s) => inst.restore_state(func, s),
        None => not_a_state(inst, func, api.state),
    }
}

/// `fmi*FreeFMUstate`: frees `*slot` (if not null) and nulls it.
pub(crate) unsafe fn free_state<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    slot: Option<&mut StateHandle>,
) -> Status {
    let Some(slot) = slot else {
        return null_arg(inst, func, api.state);
    };
    if slot.is_null() {
        return Status::Ok;
    }
    match Snapshot::from_ptr(*slot) {
        Some(s) => {
            s.invalidate();
            drop(Box::from_raw(s as *mut Snapshot));
            *slot = std::ptr::null_mut();
            Status::Ok
        }
        None => not_a_state(inst, func, &format!("*{}", api.state)),
    }
}

/// `fmi*SerializedFMUstateSize`.
pub(crate) unsafe fn serialized_state_size<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    state: StateHandle,
    size: Option<&mut usize>,
) -> Status {
    if let Err(s) = inst.allow(func, &Instance::<M>::STATE_PHASES) {
        return s;
    }
    let Some(size) = size else {
        return null_arg(inst, func, "size");
    };
    let Some(s) = Snapshot::from_ptr(state) else {
        return not_a_state(inst, func, api.state);
    };
    *size = Instance::<M>::serialize(s).len();
    Status::Ok
}

/// `fmi*SerializeFMUstate` into the importer's `size` bytes at `bytes`.
pub(crate) unsafe fn serialize_state<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    state: StateHandle,
    bytes: *mut u8,
    size: usize,
) -> Status {
    if let Err(s) = inst.allow(func, &Instance::<M>::STATE_PHASES) {
        return s;
    }
    let Some(s) = Snapshot::from_ptr(state) else {
        return not_a_state(inst, func, api.state);
    };
    let data = Instance::<M>::serialize(s);
    if size < data.len() {
        inst.log_error(&format!(
            "{func}: size = {size}, the state needs {} bytes",
            data.len()
        ));
        return Status::Error;
    }
    let Some(out) = slice_mut(bytes, data.len()) else {
        return null_arg(inst, func, "serializedState");
    };
    out.copy_from_slice(&data);
    Status::Ok
}

/// `fmi*DeSerializeFMUstate`: a new state in `*slot`.
pub(crate) fn deserialize_state<M: FmuModel>(
    inst: &mut Instance<M>,
    api: &Api,
    func: &str,
    bytes: Option<&[u8]>,
    slot: Option<&mut StateHandle>,
) -> Status {
    if let Err(s) = inst.allow(func, &Instance::<M>::STATE_PHASES) {
        return s;
    }
    let Some(data) = bytes else {
        return null_arg(inst, func, "serializedState");
    };
    let Some(slot) = slot else {
        return null_arg(inst, func, api.state);
    };
    match inst.deserialize(data) {
        Ok(s) => {
            *slot = Box::into_raw(s) as StateHandle;
            Status::Ok
        }
        Err(m) => {
            inst.log_error(&format!("{func}: {m}"));
            Status::Error
        }
    }
}
