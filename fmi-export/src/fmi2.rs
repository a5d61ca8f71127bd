//! FMI 2.0 Co-Simulation: the generic implementations behind the C symbols
//! that [`crate::export_fmi2!`] defines. Every function checks its pointers,
//! contains panics and reports through the host's logger.
//!
//! # Safety
//! All functions are `unsafe`: they take raw pointers from the importer and
//! trust them as far as the standard obliges the importer to (a non-null
//! array pointer has `n` elements; a component is what `fmi2Instantiate`
//! returned). Null pointers, foreign components (checked by a magic number)
//! and value references not in the table are refused with `fmi2Error`.

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{panic_message, FmiVersion, Instance, Phase, Snapshot};
use crate::log::{Logger, Sink, Status};
use crate::model::FmuModel;
use crate::sys::fmi2::*;
use crate::token::instantiation_token;
use crate::variable::{Value, VarType};

const ERROR: fmi2Status = fmi2Status_fmi2Error;

pub(crate) unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// Runs `body` on the instance behind `c`; refuses null or foreign pointers.
unsafe fn with<M: FmuModel>(
    c: fmi2Component,
    func: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    match Instance::<M>::from_ptr(c, FmiVersion::Fmi2) {
        Some(inst) => inst.guard(func, body).fmi2(),
        None => ERROR,
    }
}

fn null_arg<M: FmuModel>(inst: &Instance<M>, func: &str, what: &str) -> Status {
    inst.log_error(&format!("{func}: `{what}` is a null pointer"));
    Status::Error
}

fn unsupported<M: FmuModel>(inst: &Instance<M>, func: &str, why: &str) -> Status {
    inst.log_error(&format!("{func}: not supported ({why})"));
    Status::Error
}

const MODEL_EXCHANGE: &str = "this FMU implements Co-Simulation only";

// ---------------------------------------------------------------- common

pub unsafe extern "C" fn get_types_platform<M: FmuModel>() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

pub unsafe extern "C" fn get_version<M: FmuModel>() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

pub unsafe extern "C" fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    with::<M>(c, F, |inst| {
        let Some(cats) = slice(categories, n) else {
            return null_arg(inst, F, "categories");
        };
        let mut names = Vec::with_capacity(n);
        for p in cats {
            match cstr(*p) {
                Some(s) => names.push(s.to_string()),
                None => return null_arg(inst, F, "categories[i]"),
            }
        }
        match inst.logger.set_debug_logging(logging_on != 0, &names) {
            Ok(()) => Status::Ok,
            Err(unknown) => {
                inst.log_error(&format!("{F}: unknown log categories {unknown:?}"));
                Status::Error
            }
        }
    })
}

pub unsafe extern "C" fn instantiate<M: FmuModel>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    const F: &str = "fmi2Instantiate";
    let Some(functions) = functions.as_ref() else {
        return std::ptr::null_mut();
    };
    let sink = || Sink::Fmi2 {
        logger: functions.logger,
        env: functions.componentEnvironment,
    };
    let name = cstr(instance_name).unwrap_or("");
    let early = Logger::new(sink(), if name.is_empty() { "?" } else { name }, false);
    let result = catch_unwind(AssertUnwindSafe(|| {
        if name.is_empty() {
            return Err(format!("{F}: instanceName must be a non-empty string"));
        }
        if fmu_type != fmi2Type_fmi2CoSimulation {
            return Err(format!(
                "{F}: fmuType must be fmi2CoSimulation ({MODEL_EXCHANGE})"
            ));
        }
        let token = instantiation_token::<M>();
        match cstr(guid) {
            Some(g) if g == token => {}
            g => {
                return Err(format!(
                    "{F}: GUID {g:?} does not match this binary's {token:?}"
                ))
            }
        }
        let logger = Logger::new(sink(), name, logging_on != 0);
        Instance::<M>::new(FmiVersion::Fmi2, logger).map_err(|e| format!("{F}: {e}"))
    }));
    match result {
        Ok(Ok(inst)) => {
            inst.logger()
                .event(&format!("{F}: {} instantiated", M::MODEL_NAME));
            Box::into_raw(inst) as fmi2Component
        }
        Ok(Err(msg)) => {
            early.error(&msg);
            std::ptr::null_mut()
        }
        Err(e) => {
            early.error(&format!(
                "{F}: internal error (panic): {}",
                panic_message(&*e)
            ));
            std::ptr::null_mut()
        }
    }
}

pub unsafe extern "C" fn free_instance<M: FmuModel>(c: fmi2Component) {
    if let Some(inst) = Instance::<M>::from_ptr(c, FmiVersion::Fmi2) {
        inst.invalidate();
        let b = Box::from_raw(inst as *mut Instance<M>);
        let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
    }
}

pub unsafe extern "C" fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetupExperiment";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &[Phase::Instantiated]) {
            return s;
        }
        if !start_time.is_finite()
            || (stop_time_defined != 0
                && stop_time.partial_cmp(&start_time).is_none_or(|o| o.is_lt()))
        {
            inst.log_error(&format!(
                "{F}: startTime = {start_time}, stopTime = {stop_time} are not a valid interval"
            ));
            return Status::Error;
        }
        inst.time = start_time;
        Status::Ok
    })
}

pub unsafe extern "C" fn enter_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterInitializationMode";
    with::<M>(c, F, |inst| {
        let t = inst.time;
        inst.enter_initialization(F, t)
    })
}

pub unsafe extern "C" fn exit_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2ExitInitializationMode";
    with::<M>(c, F, |inst| inst.exit_initialization(F))
}

pub unsafe extern "C" fn terminate<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2Terminate";
    with::<M>(c, F, |inst| {
        inst.terminate(F, &[Phase::Step, Phase::StepFailed])
    })
}

pub unsafe extern "C" fn reset<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2Reset";
    with::<M>(c, F, |inst| inst.reset(F))
}

// ---------------------------------------------------------------- get/set

pub unsafe extern "C" fn get_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetReal";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(out) = slice_mut(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.get_f64_values(F, vrs, out, "Real")
    })
}

pub unsafe extern "C" fn get_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetInteger";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(out) = slice_mut(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.get_values(
            F,
            vrs,
            out,
            &[VarType::Int32, VarType::UInt64],
            "Integer",
            |_, v| match v {
                Value::I32(x) => Ok(x),
                Value::U64(x) => {
                    i32::try_from(x).map_err(|_| format!("value {x} does not fit an fmi2Integer"))
                }
                other => Err(format!("model returned {other:?}")),
            },
        )
    })
}

pub unsafe extern "C" fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBoolean";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(out) = slice_mut(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.get_values(
            F,
            vrs,
            out,
            &[VarType::Boolean],
            "Boolean",
            |_, v| match v {
                Value::Bool(x) => Ok(x as fmi2Boolean),
                other => Err(format!("model returned {other:?}")),
            },
        )
    })
}

pub unsafe extern "C" fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(out) = slice_mut(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.get_values(F, vrs, out, &[], "String", |_, _| {
            Err("no String variables".into())
        })
    })
}

pub unsafe extern "C" fn set_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetReal";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(vals) = slice(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.set_f64_values(F, vrs, vals, "Real")
    })
}

pub unsafe extern "C" fn set_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2SetInteger";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(vals) = slice(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.set_values(
            F,
            vrs,
            vals,
            &[VarType::Int32, VarType::UInt64],
            "Integer",
            |v, x| match v.ty {
                VarType::UInt64 => u64::try_from(x)
                    .map(Value::U64)
                    .map_err(|_| format!("`{}` = {x}: must be >= 0", v.name)),
                _ => Ok(Value::I32(x)),
            },
        )
    })
}

pub unsafe extern "C" fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2SetBoolean";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(vals) = slice(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.set_values(F, vrs, vals, &[VarType::Boolean], "Boolean", |_, x| {
            Ok(Value::Bool(x != 0))
        })
    })
}

pub unsafe extern "C" fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    with::<M>(c, F, |inst| {
        let Some(vrs) = slice(vr, nvr) else {
            return null_arg(inst, F, "vr");
        };
        let Some(vals) = slice(value, nvr) else {
            return null_arg(inst, F, "value");
        };
        inst.set_values(F, vrs, vals, &[], "String", |_, _| {
            Err("no String variables".into())
        })
    })
}

// ---------------------------------------------------------------- FMU state

pub unsafe extern "C" fn get_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &Instance::<M>::STATE_PHASES) {
            return s;
        }
        let Some(slot) = state.as_mut() else {
            return null_arg(inst, F, "FMUstate");
        };
        if slot.is_null() {
            *slot = Box::into_raw(inst.save_state(None).unwrap()) as fmi2FMUstate;
        } else {
            match Snapshot::from_ptr(*slot) {
                Some(s) => {
                    inst.save_state(Some(s));
                }
                None => {
                    inst.log_error(&format!(
                        "{F}: *FMUstate is neither NULL nor an FMU state of this FMU"
                    ));
                    return Status::Error;
                }
            }
        }
        Status::Ok
    })
}

pub unsafe extern "C" fn set_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &Instance::<M>::STATE_PHASES) {
            return s;
        }
        match Snapshot::from_ptr(state) {
            Some(s) => inst.restore_state(F, s),
            None => {
                inst.log_error(&format!("{F}: FMUstate is not an FMU state of this FMU"));
                Status::Error
            }
        }
    })
}

pub unsafe extern "C" fn free_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    with::<M>(c, F, |inst| {
        let Some(slot) = state.as_mut() else {
            return null_arg(inst, F, "FMUstate");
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
            None => {
                inst.log_error(&format!("{F}: *FMUstate is not an FMU state of this FMU"));
                Status::Error
            }
        }
    })
}

pub unsafe extern "C" fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &Instance::<M>::STATE_PHASES) {
            return s;
        }
        let Some(size) = size.as_mut() else {
            return null_arg(inst, F, "size");
        };
        let Some(s) = Snapshot::from_ptr(state) else {
            inst.log_error(&format!("{F}: FMUstate is not an FMU state of this FMU"));
            return Status::Error;
        };
        *size = Instance::<M>::serialize(s).len();
        Status::Ok
    })
}

pub unsafe extern "C" fn serialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &Instance::<M>::STATE_PHASES) {
            return s;
        }
        let Some(s) = Snapshot::from_ptr(state) else {
            inst.log_error(&format!("{F}: FMUstate is not an FMU state of this FMU"));
            return Status::Error;
        };
        let data = Instance::<M>::serialize(s);
        if size < data.len() {
            inst.log_error(&format!(
                "{F}: size = {size}, the state needs {} bytes",
                data.len()
            ));
            return Status::Error;
        }
        let Some(out) = slice_mut(bytes as *mut u8, data.len()) else {
            return null_arg(inst, F, "serializedState");
        };
        out.copy_from_slice(&data);
        Status::Ok
    })
}

pub unsafe extern "C" fn de_serialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &Instance::<M>::STATE_PHASES) {
            return s;
        }
        let Some(data) = slice(bytes as *const u8, size) else {
            return null_arg(inst, F, "serializedState");
        };
        let Some(slot) = state.as_mut() else {
            return null_arg(inst, F, "FMUstate");
        };
        match inst.deserialize(data) {
            Ok(s) => {
                *slot = Box::into_raw(s) as fmi2FMUstate;
                Status::Ok
            }
            Err(m) => {
                inst.log_error(&format!("{F}: {m}"));
                Status::Error
            }
        }
    })
}

// ---------------------------------------------------------------- not provided

pub unsafe extern "C" fn get_directional_derivative<M: FmuModel>(
    c: fmi2Component,
    _unknown: *const fmi2ValueReference,
    _n_unknown: usize,
    _known: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    with::<M>(c, F, |inst| {
        unsupported(inst, F, "providesDirectionalDerivative = false")
    })
}

pub unsafe extern "C" fn set_real_input_derivatives<M: FmuModel>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    with::<M>(c, F, |inst| {
        unsupported(
            inst,
            F,
            "canInterpolateInputs = false: inputs are held over the step",
        )
    })
}

pub unsafe extern "C" fn get_real_output_derivatives<M: FmuModel>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    with::<M>(c, F, |inst| {
        unsupported(inst, F, "maxOutputDerivativeOrder = 0")
    })
}

macro_rules! model_exchange_only {
    ($($name:ident = $cname:literal ( $($arg:ident : $ty:ty),* );)*) => {$(
        pub unsafe extern "C" fn $name<M: FmuModel>(c: fmi2Component $(, $arg: $ty)*) -> fmi2Status {
            $(let _ = $arg;)*
            with::<M>(c, $cname, |inst| unsupported(inst, $cname, MODEL_EXCHANGE))
        }
    )*};
}

model_exchange_only! {
    enter_event_mode = "fmi2EnterEventMode"();
    new_discrete_states = "fmi2NewDiscreteStates"(_info: *mut fmi2EventInfo);
    enter_continuous_time_mode = "fmi2EnterContinuousTimeMode"();
    completed_integrator_step = "fmi2CompletedIntegratorStep"(_no_set: fmi2Boolean, _enter: *mut fmi2Boolean, _term: *mut fmi2Boolean);
    set_time = "fmi2SetTime"(_time: fmi2Real);
    set_continuous_states = "fmi2SetContinuousStates"(_x: *const fmi2Real, _nx: usize);
    get_derivatives = "fmi2GetDerivatives"(_dx: *mut fmi2Real, _nx: usize);
    get_event_indicators = "fmi2GetEventIndicators"(_z: *mut fmi2Real, _nz: usize);
    get_continuous_states = "fmi2GetContinuousStates"(_x: *mut fmi2Real, _nx: usize);
    get_nominals_of_continuous_states = "fmi2GetNominalsOfContinuousStates"(_x: *mut fmi2Real, _nx: usize);
}

// ---------------------------------------------------------------- stepping

pub unsafe extern "C" fn do_step<M: FmuModel>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2DoStep";
    with::<M>(c, F, |inst| inst.do_step(F, t, h))
}

pub unsafe extern "C" fn cancel_step<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2CancelStep";
    with::<M>(c, F, |inst| {
        inst.log_error(&format!(
            "{F}: no asynchronous step is in progress (canRunAsynchronuously = false)"
        ));
        Status::Error
    })
}

const STATUS_PHASES: [Phase; 3] = [Phase::Step, Phase::StepFailed, Phase::Terminated];

fn no_status<M: FmuModel>(inst: &Instance<M>, func: &str, kind: fmi2StatusKind) -> Status {
    inst.logger.log(
        Status::Discard,
        crate::log::Category::StatusDiscard,
        &format!("{func}: status kind {kind} is not available (no asynchronous steps)"),
    );
    Status::Discard
}

pub unsafe extern "C" fn get_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &STATUS_PHASES) {
            return s;
        }
        if value.is_null() {
            return null_arg(inst, F, "value");
        }
        no_status(inst, F, kind)
    })
}

pub unsafe extern "C" fn get_real_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &STATUS_PHASES) {
            return s;
        }
        let Some(value) = value.as_mut() else {
            return null_arg(inst, F, "value");
        };
        if kind == fmi2StatusKind_fmi2LastSuccessfulTime {
            *value = inst.time;
            Status::Ok
        } else {
            no_status(inst, F, kind)
        }
    })
}

pub unsafe extern "C" fn get_integer_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &STATUS_PHASES) {
            return s;
        }
        if value.is_null() {
            return null_arg(inst, F, "value");
        }
        no_status(inst, F, kind)
    })
}

pub unsafe extern "C" fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &STATUS_PHASES) {
            return s;
        }
        let Some(value) = value.as_mut() else {
            return null_arg(inst, F, "value");
        };
        if kind == fmi2StatusKind_fmi2Terminated {
            *value = 0; // the FMU never asks to terminate
            Status::Ok
        } else {
            no_status(inst, F, kind)
        }
    })
}

pub unsafe extern "C" fn get_string_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.allow(F, &STATUS_PHASES) {
            return s;
        }
        if value.is_null() {
            return null_arg(inst, F, "value");
        }
        no_status(inst, F, kind)
    })
}

/// Defines the C symbols of the FMI 2.0 Co-Simulation API for a model type,
/// in a module `fmi2_exports` of the invoking crate. Each symbol is checked
/// at compile time against the function type of the standard's header.
///
/// The symbols get their unmangled C names only when the invoking crate's
/// feature `fmu` is on (the xtask builds the shared libraries so), so that
/// several FMU crates can be linked into one Rust program (tests, tools)
/// without clashing. Tests call the same functions through their paths.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_exports {
            use super::*;
            use $crate::sys::fmi2::*;
            type Model = $model;
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE = get_types_platform() -> *const ::std::ffi::c_char);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetVersion: fmi2GetVersionTYPE = get_version() -> *const ::std::ffi::c_char);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE = set_debug_logging(c: fmi2Component, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2Instantiate: fmi2InstantiateTYPE = instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String, res: fmi2String, f: *const fmi2CallbackFunctions, vis: fmi2Boolean, log: fmi2Boolean) -> fmi2Component);
            $crate::__fmi_wrap!(Model, fmi2, fmi2FreeInstance: fmi2FreeInstanceTYPE = free_instance(c: fmi2Component));
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetupExperiment: fmi2SetupExperimentTYPE = setup_experiment(c: fmi2Component, td: fmi2Boolean, tol: fmi2Real, t0: fmi2Real, sd: fmi2Boolean, t1: fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE = enter_initialization_mode(c: fmi2Component) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE = exit_initialization_mode(c: fmi2Component) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2Terminate: fmi2TerminateTYPE = terminate(c: fmi2Component) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2Reset: fmi2ResetTYPE = reset(c: fmi2Component) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetReal: fmi2GetRealTYPE = get_real(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetInteger: fmi2GetIntegerTYPE = get_integer(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetBoolean: fmi2GetBooleanTYPE = get_boolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetString: fmi2GetStringTYPE = get_string(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetReal: fmi2SetRealTYPE = set_real(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetInteger: fmi2SetIntegerTYPE = set_integer(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetBoolean: fmi2SetBooleanTYPE = set_boolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetString: fmi2SetStringTYPE = set_string(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetFMUstate: fmi2GetFMUstateTYPE = get_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetFMUstate: fmi2SetFMUstateTYPE = set_fmu_state(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2FreeFMUstate: fmi2FreeFMUstateTYPE = free_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE = serialized_fmu_state_size(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE = serialize_fmu_state(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE = de_serialize_fmu_state(c: fmi2Component, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE = get_directional_derivative(c: fmi2Component, u: *const fmi2ValueReference, nu: usize, k: *const fmi2ValueReference, nk: usize, dk: *const fmi2Real, du: *mut fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2EnterEventMode: fmi2EnterEventModeTYPE = enter_event_mode(c: fmi2Component) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE = new_discrete_states(c: fmi2Component, e: *mut fmi2EventInfo) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE = enter_continuous_time_mode(c: fmi2Component) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE = completed_integrator_step(c: fmi2Component, n: fmi2Boolean, e: *mut fmi2Boolean, t: *mut fmi2Boolean) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetTime: fmi2SetTimeTYPE = set_time(c: fmi2Component, t: fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE = set_continuous_states(c: fmi2Component, x: *const fmi2Real, n: usize) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetDerivatives: fmi2GetDerivativesTYPE = get_derivatives(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE = get_event_indicators(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE = get_continuous_states(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE = get_nominals_of_continuous_states(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE = set_real_input_derivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, o: *const fmi2Integer, v: *const fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE = get_real_output_derivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, o: *const fmi2Integer, v: *mut fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2DoStep: fmi2DoStepTYPE = do_step(c: fmi2Component, t: fmi2Real, h: fmi2Real, n: fmi2Boolean) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2CancelStep: fmi2CancelStepTYPE = cancel_step(c: fmi2Component) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetStatus: fmi2GetStatusTYPE = get_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetRealStatus: fmi2GetRealStatusTYPE = get_real_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE = get_integer_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE = get_boolean_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status);
            $crate::__fmi_wrap!(Model, fmi2, fmi2GetStringStatus: fmi2GetStringStatusTYPE = get_string_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status);
        }
    };
}
