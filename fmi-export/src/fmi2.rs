//! FMI 2.0 Co-Simulation: the C symbols that [`crate::export_fmi2!`]
//! defines, each a thin layer over a body shared with FMI 3
//! (modules `common`, `instance`): convert the C arguments, call
//! the body, convert the status. Only what FMI 2 alone has is written here
//! (`fmi2SetupExperiment`, `fmi2CancelStep`, the status getters, `fmuType`,
//! the Integer type).
//!
//! # Safety
//! All functions are `unsafe`: they take raw pointers from the importer and
//! trust them as far as the standard obliges the importer to (a non-null
//! array pointer has `n` elements; a component is what `fmi2Instantiate`
//! returned). Null pointers, foreign components (checked by a magic number)
//! and value references not in the table are refused with `fmi2Error`.

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::c_char;

use crate::common::{
    self, cstr, not_provided, null_arg, slice, slice_mut, step_status, Api, CBoolean, Instantiate,
    StepStatus, ValueType, CS_ONLY,
};
use crate::instance::{FmiVersion, Instance, Phase};
use crate::log::{Category, Sink, Status};
use crate::model::FmuModel;
use crate::sys::fmi2::*;
use crate::variable::{Value, VarType};

const API: Api = Api {
    version: FmiVersion::Fmi2,
    vrs: "vr",
    values: "value",
    float64: "Real",
    state: "FMUstate",
};

/// Runs `body` on the instance behind `c` ([`common::with`]).
#[inline]
unsafe fn with<M: FmuModel>(
    c: fmi2Component,
    func: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    common::with(c, &API, func, body).fmi2()
}

/// `fmi2Integer`: the Int32 and the UInt64 variables (a UInt64 that fits;
/// set to a value >= 0).
const INTEGER: ValueType<fmi2Integer> = ValueType {
    name: "Integer",
    accepted: &[VarType::Int32, VarType::UInt64],
    get: |v| match v {
        Value::I32(x) => Ok(x),
        Value::U64(x) => {
            i32::try_from(x).map_err(|_| format!("value {x} does not fit an fmi2Integer"))
        }
        other => Err(common::model_returned(other)),
    },
    set: |v, x| match v.ty {
        VarType::UInt64 => u64::try_from(x)
            .map(Value::U64)
            .map_err(|_| format!("`{}` = {x}: must be >= 0", v.name)),
        _ => Ok(Value::I32(x)),
    },
};

const BOOLEAN: ValueType<fmi2Boolean> = common::boolean();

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
        common::set_debug_logging(inst, F, logging_on.to_bool(), slice(categories, n))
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
    // Without the callbacks there is nobody to tell why.
    let Some(functions) = functions.as_ref() else {
        return std::ptr::null_mut();
    };
    let args = Instantiate {
        func: "fmi2Instantiate",
        version: FmiVersion::Fmi2,
        name: cstr(instance_name),
        refused_type: (fmu_type != fmi2Type_fmi2CoSimulation)
            .then_some("fmuType must be fmi2CoSimulation"),
        token_name: "GUID",
        token: guid,
        logging_on: logging_on.to_bool(),
        ignored: &[],
    };
    common::instantiate::<M>(args, || Sink::Fmi2 {
        logger: functions.logger,
        env: functions.componentEnvironment,
    })
}

pub unsafe extern "C" fn free_instance<M: FmuModel>(c: fmi2Component) {
    common::free_instance::<M>(c, &API)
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
        let t = inst.time; // from fmi2SetupExperiment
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
        common::get_float64(inst, &API, F, slice(vr, nvr), slice_mut(value, nvr))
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
        common::get(
            inst,
            &API,
            F,
            slice(vr, nvr),
            slice_mut(value, nvr),
            &INTEGER,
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
        common::get(
            inst,
            &API,
            F,
            slice(vr, nvr),
            slice_mut(value, nvr),
            &BOOLEAN,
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
        common::get_absent(
            inst,
            &API,
            F,
            slice(vr, nvr),
            slice_mut(value, nvr),
            "String",
        )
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
        common::set_float64(inst, &API, F, slice(vr, nvr), slice(value, nvr))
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
        common::set(inst, &API, F, slice(vr, nvr), slice(value, nvr), &INTEGER)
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
        common::set(inst, &API, F, slice(vr, nvr), slice(value, nvr), &BOOLEAN)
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
        common::set_absent(inst, &API, F, slice(vr, nvr), slice(value, nvr), "String")
    })
}

// ---------------------------------------------------------------- FMU state

pub unsafe extern "C" fn get_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    with::<M>(c, F, |inst| {
        common::get_state(inst, &API, F, state.as_mut())
    })
}

pub unsafe extern "C" fn set_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    with::<M>(c, F, |inst| common::set_state(inst, &API, F, state))
}

pub unsafe extern "C" fn free_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    with::<M>(c, F, |inst| {
        common::free_state(inst, &API, F, state.as_mut())
    })
}

pub unsafe extern "C" fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    with::<M>(c, F, |inst| {
        common::serialized_state_size(inst, &API, F, state, size.as_mut())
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
        common::serialize_state(inst, &API, F, state, bytes as *mut u8, size)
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
        common::deserialize_state(
            inst,
            &API,
            F,
            slice(bytes as *const u8, size),
            state.as_mut(),
        )
    })
}

// ---------------------------------------------------------------- not provided

not_provided! { fmi2Component => fmi2Status;
    get_directional_derivative = "fmi2GetDirectionalDerivative", "providesDirectionalDerivative = false", (
        _unknown: *const fmi2ValueReference, _n_unknown: usize, _known: *const fmi2ValueReference,
        _n_known: usize, _dv_known: *const fmi2Real, _dv_unknown: *mut fmi2Real);
    set_real_input_derivatives = "fmi2SetRealInputDerivatives",
        "canInterpolateInputs = false: inputs are held over the step", (
        _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *const fmi2Real);
    get_real_output_derivatives = "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder = 0", (
        _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *mut fmi2Real);
    enter_event_mode = "fmi2EnterEventMode", CS_ONLY, ();
    new_discrete_states = "fmi2NewDiscreteStates", CS_ONLY, (_info: *mut fmi2EventInfo);
    enter_continuous_time_mode = "fmi2EnterContinuousTimeMode", CS_ONLY, ();
    completed_integrator_step = "fmi2CompletedIntegratorStep", CS_ONLY, (
        _no_set: fmi2Boolean, _enter: *mut fmi2Boolean, _term: *mut fmi2Boolean);
    set_time = "fmi2SetTime", CS_ONLY, (_time: fmi2Real);
    set_continuous_states = "fmi2SetContinuousStates", CS_ONLY, (_x: *const fmi2Real, _nx: usize);
    get_derivatives = "fmi2GetDerivatives", CS_ONLY, (_dx: *mut fmi2Real, _nx: usize);
    get_event_indicators = "fmi2GetEventIndicators", CS_ONLY, (_z: *mut fmi2Real, _nz: usize);
    get_continuous_states = "fmi2GetContinuousStates", CS_ONLY, (_x: *mut fmi2Real, _nx: usize);
    get_nominals_of_continuous_states = "fmi2GetNominalsOfContinuousStates", CS_ONLY, (_x: *mut fmi2Real, _nx: usize);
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

/// The status getters: what [`step_status`] answers for the kinds that
/// `known` picks, Discard for the others (there are no asynchronous steps).
fn status<M: FmuModel, T>(
    inst: &mut Instance<M>,
    func: &str,
    kind: fmi2StatusKind,
    value: Option<&mut T>,
    known: impl FnOnce(&StepStatus, fmi2StatusKind) -> Option<T>,
) -> Status {
    if let Err(s) = inst.allow(func, &[Phase::Step, Phase::StepFailed, Phase::Terminated]) {
        return s;
    }
    let Some(value) = value else {
        return null_arg(inst, func, "value");
    };
    match known(&step_status(inst), kind) {
        Some(x) => {
            *value = x;
            Status::Ok
        }
        None => {
            inst.logger.log(
                Status::Discard,
                Category::StatusDiscard,
                &format!("{func}: status kind {kind} is not available (no asynchronous steps)"),
            );
            Status::Discard
        }
    }
}

pub unsafe extern "C" fn get_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    with::<M>(c, F, |inst| {
        status(inst, F, kind, value.as_mut(), |_, _| None)
    })
}

pub unsafe extern "C" fn get_real_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    with::<M>(c, F, |inst| {
        status(inst, F, kind, value.as_mut(), |s, k| {
            (k == fmi2StatusKind_fmi2LastSuccessfulTime).then_some(s.last_successful_time)
        })
    })
}

pub unsafe extern "C" fn get_integer_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    with::<M>(c, F, |inst| {
        status(inst, F, kind, value.as_mut(), |_, _| None)
    })
}

pub unsafe extern "C" fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    with::<M>(c, F, |inst| {
        status(inst, F, kind, value.as_mut(), |s, k| {
            (k == fmi2StatusKind_fmi2Terminated).then_some(fmi2Boolean::from_bool(s.terminate))
        })
    })
}

pub unsafe extern "C" fn get_string_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    with::<M>(c, F, |inst| {
        status(inst, F, kind, value.as_mut(), |_, _| None)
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
