//! FMI 3.0 Co-Simulation: the C symbols that [`crate::export_fmi3!`]
//! defines, each a thin layer over a body shared with FMI 2
//! (modules `common`, `instance`), under the same rules as
//! [`crate::fmi2`]: pointers checked, panics contained, errors logged via
//! `logMessage`. Only scalar variables: `nValues` must equal
//! `nValueReferences`. Written here is only what FMI 3 alone has: the
//! refused interface types, the start time at EnterInitializationMode, the
//! DoStep outputs, the integer and binary types, the functions of clocks,
//! events and configuration (all refused).

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::c_char;

use crate::common::{
    self, cstr, not_provided, null_arg, slice, slice_mut, step_status, Api, Instantiate, ValueType,
    CS_ONLY,
};
use crate::instance::{FmiVersion, Instance, Phase};
use crate::log::{Logger, Sink, Status};
use crate::model::FmuModel;
use crate::sys::fmi3::*;
use crate::variable::{Value, VarType};

const API: Api = Api {
    version: FmiVersion::Fmi3,
    vrs: "valueReferences",
    values: "values",
    float64: "Float64",
    state: "FMUState",
};

/// Runs `body` on the instance behind `c` ([`common::with`]).
#[inline]
unsafe fn with<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi3Status {
    common::with(c, &API, func, body).fmi3()
}

/// [`with`] for a get/set, which first checks `nValues` against
/// `nValueReferences` (all variables are scalars).
#[inline]
unsafe fn with_scalars<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    nvr: usize,
    nvalues: usize,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi3Status {
    with::<M>(c, func, |inst| {
        if nvr == nvalues {
            body(inst)
        } else {
            inst.log_error(&format!(
                "{func}: nValues = {nvalues} differs from nValueReferences = {nvr} (all variables are scalars)"
            ));
            Status::Error
        }
    })
}

const NO_EVENT_MODE: &str = "hasEventMode = false";

const INT32: ValueType<fmi3Int32> = ValueType {
    name: "Int32",
    accepted: &[VarType::Int32],
    get: |v| match v {
        Value::I32(x) => Ok(x),
        other => Err(common::model_returned(other)),
    },
    set: |_, x| Ok(Value::I32(x)),
};

const UINT64: ValueType<fmi3UInt64> = ValueType {
    name: "UInt64",
    accepted: &[VarType::UInt64],
    get: |v| match v {
        Value::U64(x) => Ok(x),
        other => Err(common::model_returned(other)),
    },
    set: |_, x| Ok(Value::U64(x)),
};

const BOOLEAN: ValueType<fmi3Boolean> = common::boolean();

// ---------------------------------------------------------------- common

pub unsafe extern "C" fn get_version<M: FmuModel>() -> *const c_char {
    fmi3Version.as_ptr() as *const c_char
}

pub unsafe extern "C" fn set_debug_logging<M: FmuModel>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    with::<M>(c, F, |inst| {
        common::set_debug_logging(inst, F, logging_on, slice(categories, n))
    })
}

pub unsafe extern "C" fn instantiate_co_simulation<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let args = Instantiate {
        func: "fmi3InstantiateCoSimulation",
        version: FmiVersion::Fmi3,
        name: cstr(instance_name),
        refused_type: None,
        token_name: "instantiationToken",
        token,
        logging_on,
        ignored: &[
            (
                event_mode_used,
                "eventModeUsed ignored: the FMU has no event mode",
            ),
            (
                n_required_intermediate > 0,
                "requiredIntermediateVariables ignored: no intermediate update",
            ),
        ],
    };
    common::instantiate::<M>(args, || Sink::Fmi3 {
        log: log_message,
        env,
    })
}

/// The interface types other than Co-Simulation: no instance, an error.
unsafe fn refuse_instantiation(
    func: &str,
    instance_name: fmi3String,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let name = cstr(instance_name).unwrap_or("?");
    Logger::new(
        Sink::Fmi3 {
            log: log_message,
            env,
        },
        name,
        false,
    )
    .error(&format!("{func}: {CS_ONLY}"));
    std::ptr::null_mut()
}

pub unsafe extern "C" fn instantiate_model_exchange<M: FmuModel>(
    instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    refuse_instantiation(
        "fmi3InstantiateModelExchange",
        instance_name,
        env,
        log_message,
    )
}

pub unsafe extern "C" fn instantiate_scheduled_execution<M: FmuModel>(
    instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback,
    _lock: fmi3LockPreemptionCallback,
    _unlock: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    refuse_instantiation(
        "fmi3InstantiateScheduledExecution",
        instance_name,
        env,
        log_message,
    )
}

pub unsafe extern "C" fn free_instance<M: FmuModel>(c: fmi3Instance) {
    common::free_instance::<M>(c, &API)
}

pub unsafe extern "C" fn enter_initialization_mode<M: FmuModel>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3EnterInitializationMode";
    with::<M>(c, F, |inst| {
        if stop_time_defined && stop_time.partial_cmp(&start_time).is_none_or(|o| o.is_lt()) {
            inst.log_error(&format!(
                "{F}: stopTime = {stop_time} < startTime = {start_time}"
            ));
            return Status::Error;
        }
        inst.enter_initialization(F, start_time)
    })
}

pub unsafe extern "C" fn exit_initialization_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3ExitInitializationMode";
    with::<M>(c, F, |inst| inst.exit_initialization(F))
}

pub unsafe extern "C" fn terminate<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Terminate";
    with::<M>(c, F, |inst| inst.terminate(F, &[Phase::Step]))
}

pub unsafe extern "C" fn reset<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Reset";
    with::<M>(c, F, |inst| inst.reset(F))
}

// ---------------------------------------------------------------- get/set

pub unsafe extern "C" fn get_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetFloat64";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::get_float64(inst, &API, F, slice(vr, nvr), slice_mut(values, nvr))
    })
}

pub unsafe extern "C" fn get_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetInt32";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::get(
            inst,
            &API,
            F,
            slice(vr, nvr),
            slice_mut(values, nvr),
            &INT32,
        )
    })
}

pub unsafe extern "C" fn get_uint64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3UInt64,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetUInt64";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::get(
            inst,
            &API,
            F,
            slice(vr, nvr),
            slice_mut(values, nvr),
            &UINT64,
        )
    })
}

pub unsafe extern "C" fn get_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetBoolean";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::get(
            inst,
            &API,
            F,
            slice(vr, nvr),
            slice_mut(values, nvr),
            &BOOLEAN,
        )
    })
}

pub unsafe extern "C" fn set_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetFloat64";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::set_float64(inst, &API, F, slice(vr, nvr), slice(values, nvr))
    })
}

pub unsafe extern "C" fn set_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetInt32";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::set(inst, &API, F, slice(vr, nvr), slice(values, nvr), &INT32)
    })
}

pub unsafe extern "C" fn set_uint64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3UInt64,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetUInt64";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::set(inst, &API, F, slice(vr, nvr), slice(values, nvr), &UINT64)
    })
}

pub unsafe extern "C" fn set_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBoolean";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        common::set(inst, &API, F, slice(vr, nvr), slice(values, nvr), &BOOLEAN)
    })
}

/// Get/set of a type that no variable of the table has
/// ([`common::get_absent`], [`common::set_absent`]).
macro_rules! no_such_type {
    ($($get:ident, $set:ident, $ty:ty, $gname:literal, $sname:literal, $tname:literal;)*) => {$(
        pub unsafe extern "C" fn $get<M: FmuModel>(
            c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut $ty, nvalues: usize,
        ) -> fmi3Status {
            with_scalars::<M>(c, $gname, nvr, nvalues, |inst| {
                common::get_absent(inst, &API, $gname, slice(vr, nvr), slice_mut(values, nvr), $tname)
            })
        }
        pub unsafe extern "C" fn $set<M: FmuModel>(
            c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const $ty, nvalues: usize,
        ) -> fmi3Status {
            with_scalars::<M>(c, $sname, nvr, nvalues, |inst| {
                common::set_absent(inst, &API, $sname, slice(vr, nvr), slice(values, nvr), $tname)
            })
        }
    )*};
}

no_such_type! {
    get_float32, set_float32, fmi3Float32, "fmi3GetFloat32", "fmi3SetFloat32", "Float32";
    get_int8, set_int8, fmi3Int8, "fmi3GetInt8", "fmi3SetInt8", "Int8";
    get_uint8, set_uint8, fmi3UInt8, "fmi3GetUInt8", "fmi3SetUInt8", "UInt8";
    get_int16, set_int16, fmi3Int16, "fmi3GetInt16", "fmi3SetInt16", "Int16";
    get_uint16, set_uint16, fmi3UInt16, "fmi3GetUInt16", "fmi3SetUInt16", "UInt16";
    get_uint32, set_uint32, fmi3UInt32, "fmi3GetUInt32", "fmi3SetUInt32", "UInt32";
    get_int64, set_int64, fmi3Int64, "fmi3GetInt64", "fmi3SetInt64", "Int64";
    get_string, set_string, fmi3String, "fmi3GetString", "fmi3SetString", "String";
}

pub unsafe extern "C" fn get_binary<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    sizes: *mut usize,
    values: *mut fmi3Binary,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetBinary";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        let vrs = slice(vr, nvr);
        // `valueSizes` is checked between the two arrays.
        if vrs.is_some() && slice_mut(sizes, nvr).is_none() {
            return null_arg(inst, F, "valueSizes");
        }
        common::get_absent(inst, &API, F, vrs, slice_mut(values, nvr), "Binary")
    })
}

pub unsafe extern "C" fn set_binary<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    sizes: *const usize,
    values: *const fmi3Binary,
    nvalues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBinary";
    with_scalars::<M>(c, F, nvr, nvalues, |inst| {
        let vrs = slice(vr, nvr);
        if vrs.is_some() && slice(sizes, nvr).is_none() {
            return null_arg(inst, F, "valueSizes");
        }
        common::set_absent(inst, &API, F, vrs, slice(values, nvr), "Binary")
    })
}

// ---------------------------------------------------------------- FMU state

pub unsafe extern "C" fn get_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3GetFMUState";
    with::<M>(c, F, |inst| {
        common::get_state(inst, &API, F, state.as_mut())
    })
}

pub unsafe extern "C" fn set_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3SetFMUState";
    with::<M>(c, F, |inst| common::set_state(inst, &API, F, state))
}

pub unsafe extern "C" fn free_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3FreeFMUState";
    with::<M>(c, F, |inst| {
        common::free_state(inst, &API, F, state.as_mut())
    })
}

pub unsafe extern "C" fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    with::<M>(c, F, |inst| {
        common::serialized_state_size(inst, &API, F, state, size.as_mut())
    })
}

pub unsafe extern "C" fn serialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    with::<M>(c, F, |inst| {
        common::serialize_state(inst, &API, F, state, bytes, size)
    })
}

pub unsafe extern "C" fn deserialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    with::<M>(c, F, |inst| {
        common::deserialize_state(inst, &API, F, slice(bytes, size), state.as_mut())
    })
}

// ---------------------------------------------------------------- stepping

pub unsafe extern "C" fn do_step<M: FmuModel>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    with::<M>(c, F, |inst| {
        let (Some(ev), Some(term), Some(early), Some(last)) = (
            event_handling_needed.as_mut(),
            terminate_simulation.as_mut(),
            early_return.as_mut(),
            last_successful_time.as_mut(),
        ) else {
            return null_arg(
                inst,
                F,
                "eventHandlingNeeded/terminateSimulation/earlyReturn/lastSuccessfulTime",
            );
        };
        let status = inst.do_step(F, t, h);
        let s = step_status(inst);
        *ev = s.event_handling_needed;
        *term = s.terminate;
        *early = s.early_return;
        *last = s.last_successful_time;
        status
    })
}

// ---------------------------------------------------------------- not provided

not_provided! { fmi3Instance => fmi3Status;
    enter_step_mode = "fmi3EnterStepMode",
        "hasEventMode = false: ExitInitializationMode leads directly to Step Mode", ();
    get_output_derivatives = "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder = 0", (
        _vr: *const fmi3ValueReference, _nvr: usize, _orders: *const fmi3Int32,
        _values: *mut fmi3Float64, _nvalues: usize);
    get_clock = "fmi3GetClock", "no clocks", (
        _vr: *const fmi3ValueReference, _nvr: usize, _values: *mut fmi3Clock);
    set_clock = "fmi3SetClock", "no clocks", (
        _vr: *const fmi3ValueReference, _nvr: usize, _values: *const fmi3Clock);
    enter_configuration_mode = "fmi3EnterConfigurationMode", "no structural parameters", ();
    exit_configuration_mode = "fmi3ExitConfigurationMode", "no structural parameters", ();
    enter_event_mode = "fmi3EnterEventMode", NO_EVENT_MODE, ();
    update_discrete_states = "fmi3UpdateDiscreteStates", NO_EVENT_MODE, (
        _a: *mut fmi3Boolean, _b: *mut fmi3Boolean, _c: *mut fmi3Boolean, _d: *mut fmi3Boolean,
        _e: *mut fmi3Boolean, _f: *mut fmi3Float64);
    evaluate_discrete_states = "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates = false", ();
    get_number_of_variable_dependencies = "fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies = false", (
        _vr: fmi3ValueReference, _n: *mut usize);
    get_variable_dependencies = "fmi3GetVariableDependencies", "providesPerElementDependencies = false", (
        _dep: fmi3ValueReference, _a: *mut usize, _b: *mut fmi3ValueReference, _c: *mut usize,
        _d: *mut fmi3DependencyKind, _n: usize);
    get_directional_derivative = "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives = false", (
        _u: *const fmi3ValueReference, _nu: usize, _k: *const fmi3ValueReference, _nk: usize,
        _s: *const fmi3Float64, _ns: usize, _o: *mut fmi3Float64, _no: usize);
    get_adjoint_derivative = "fmi3GetAdjointDerivative", "providesAdjointDerivatives = false", (
        _u: *const fmi3ValueReference, _nu: usize, _k: *const fmi3ValueReference, _nk: usize,
        _s: *const fmi3Float64, _ns: usize, _o: *mut fmi3Float64, _no: usize);
    get_interval_decimal = "fmi3GetIntervalDecimal", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _i: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier);
    get_interval_fraction = "fmi3GetIntervalFraction", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _c: *mut fmi3UInt64, _r: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier);
    get_shift_decimal = "fmi3GetShiftDecimal", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _s: *mut fmi3Float64);
    get_shift_fraction = "fmi3GetShiftFraction", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _c: *mut fmi3UInt64, _r: *mut fmi3UInt64);
    set_interval_decimal = "fmi3SetIntervalDecimal", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _i: *const fmi3Float64);
    set_interval_fraction = "fmi3SetIntervalFraction", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _c: *const fmi3UInt64, _r: *const fmi3UInt64);
    set_shift_decimal = "fmi3SetShiftDecimal", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _s: *const fmi3Float64);
    set_shift_fraction = "fmi3SetShiftFraction", "no clocks", (
        _vr: *const fmi3ValueReference, _n: usize, _c: *const fmi3UInt64, _r: *const fmi3UInt64);
    enter_continuous_time_mode = "fmi3EnterContinuousTimeMode", CS_ONLY, ();
    completed_integrator_step = "fmi3CompletedIntegratorStep", CS_ONLY, (
        _n: fmi3Boolean, _e: *mut fmi3Boolean, _t: *mut fmi3Boolean);
    set_time = "fmi3SetTime", CS_ONLY, (_t: fmi3Float64);
    set_continuous_states = "fmi3SetContinuousStates", CS_ONLY, (_x: *const fmi3Float64, _n: usize);
    get_continuous_state_derivatives = "fmi3GetContinuousStateDerivatives", CS_ONLY, (_x: *mut fmi3Float64, _n: usize);
    get_event_indicators = "fmi3GetEventIndicators", CS_ONLY, (_x: *mut fmi3Float64, _n: usize);
    get_continuous_states = "fmi3GetContinuousStates", CS_ONLY, (_x: *mut fmi3Float64, _n: usize);
    get_nominals_of_continuous_states = "fmi3GetNominalsOfContinuousStates", CS_ONLY, (_x: *mut fmi3Float64, _n: usize);
    get_number_of_event_indicators = "fmi3GetNumberOfEventIndicators", CS_ONLY, (_n: *mut usize);
    get_number_of_continuous_states = "fmi3GetNumberOfContinuousStates", CS_ONLY, (_n: *mut usize);
    activate_model_partition = "fmi3ActivateModelPartition", CS_ONLY, (_c: fmi3ValueReference, _t: fmi3Float64);
}

/// Defines the C symbols of the FMI 3.0 API (Co-Simulation; the other
/// interface types refuse) for a model type, in a module `fmi3_exports`.
/// Same conventions as [`crate::export_fmi2!`] (feature `fmu` for the
/// unmangled names, compile-time check against the header's types).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi3_exports {
            use super::*;
            use $crate::sys::fmi3::*;
            type Model = $model;
            type VR = *const fmi3ValueReference;
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetVersion: fmi3GetVersionTYPE = get_version() -> *const ::std::ffi::c_char);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE = set_debug_logging(c: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE = instantiate_model_exchange(name: fmi3String, tok: fmi3String, res: fmi3String, vis: fmi3Boolean, log: fmi3Boolean, env: fmi3InstanceEnvironment, cb: fmi3LogMessageCallback) -> fmi3Instance);
            $crate::__fmi_wrap!(Model, fmi3, fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE = instantiate_co_simulation(name: fmi3String, tok: fmi3String, res: fmi3String, vis: fmi3Boolean, log: fmi3Boolean, ev: fmi3Boolean, early: fmi3Boolean, req: VR, nreq: usize, env: fmi3InstanceEnvironment, cb: fmi3LogMessageCallback, iu: fmi3IntermediateUpdateCallback) -> fmi3Instance);
            $crate::__fmi_wrap!(Model, fmi3, fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE = instantiate_scheduled_execution(name: fmi3String, tok: fmi3String, res: fmi3String, vis: fmi3Boolean, log: fmi3Boolean, env: fmi3InstanceEnvironment, cb: fmi3LogMessageCallback, cu: fmi3ClockUpdateCallback, l: fmi3LockPreemptionCallback, u: fmi3UnlockPreemptionCallback) -> fmi3Instance);
            $crate::__fmi_wrap!(Model, fmi3, fmi3FreeInstance: fmi3FreeInstanceTYPE = free_instance(c: fmi3Instance));
            $crate::__fmi_wrap!(Model, fmi3, fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE = enter_initialization_mode(c: fmi3Instance, td: fmi3Boolean, tol: fmi3Float64, t0: fmi3Float64, sd: fmi3Boolean, t1: fmi3Float64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE = exit_initialization_mode(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3EnterEventMode: fmi3EnterEventModeTYPE = enter_event_mode(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3Terminate: fmi3TerminateTYPE = terminate(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3Reset: fmi3ResetTYPE = reset(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetFloat32: fmi3GetFloat32TYPE = get_float32(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Float32, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetFloat64: fmi3GetFloat64TYPE = get_float64(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Float64, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetInt8: fmi3GetInt8TYPE = get_int8(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Int8, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetUInt8: fmi3GetUInt8TYPE = get_uint8(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3UInt8, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetInt16: fmi3GetInt16TYPE = get_int16(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Int16, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetUInt16: fmi3GetUInt16TYPE = get_uint16(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3UInt16, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetInt32: fmi3GetInt32TYPE = get_int32(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Int32, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetUInt32: fmi3GetUInt32TYPE = get_uint32(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3UInt32, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetInt64: fmi3GetInt64TYPE = get_int64(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Int64, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetUInt64: fmi3GetUInt64TYPE = get_uint64(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3UInt64, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetBoolean: fmi3GetBooleanTYPE = get_boolean(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Boolean, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetString: fmi3GetStringTYPE = get_string(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3String, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetBinary: fmi3GetBinaryTYPE = get_binary(c: fmi3Instance, vr: VR, n: usize, s: *mut usize, v: *mut fmi3Binary, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetClock: fmi3GetClockTYPE = get_clock(c: fmi3Instance, vr: VR, n: usize, v: *mut fmi3Clock) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetFloat32: fmi3SetFloat32TYPE = set_float32(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Float32, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetFloat64: fmi3SetFloat64TYPE = set_float64(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Float64, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetInt8: fmi3SetInt8TYPE = set_int8(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Int8, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetUInt8: fmi3SetUInt8TYPE = set_uint8(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3UInt8, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetInt16: fmi3SetInt16TYPE = set_int16(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Int16, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetUInt16: fmi3SetUInt16TYPE = set_uint16(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3UInt16, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetInt32: fmi3SetInt32TYPE = set_int32(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Int32, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetUInt32: fmi3SetUInt32TYPE = set_uint32(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3UInt32, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetInt64: fmi3SetInt64TYPE = set_int64(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Int64, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetUInt64: fmi3SetUInt64TYPE = set_uint64(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3UInt64, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetBoolean: fmi3SetBooleanTYPE = set_boolean(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Boolean, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetString: fmi3SetStringTYPE = set_string(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3String, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetBinary: fmi3SetBinaryTYPE = set_binary(c: fmi3Instance, vr: VR, n: usize, s: *const usize, v: *const fmi3Binary, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetClock: fmi3SetClockTYPE = set_clock(c: fmi3Instance, vr: VR, n: usize, v: *const fmi3Clock) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE = get_number_of_variable_dependencies(c: fmi3Instance, vr: fmi3ValueReference, n: *mut usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE = get_variable_dependencies(c: fmi3Instance, d: fmi3ValueReference, a: *mut usize, b: *mut fmi3ValueReference, e: *mut usize, k: *mut fmi3DependencyKind, n: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetFMUState: fmi3GetFMUStateTYPE = get_fmu_state(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetFMUState: fmi3SetFMUStateTYPE = set_fmu_state(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3FreeFMUState: fmi3FreeFMUStateTYPE = free_fmu_state(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE = serialized_fmu_state_size(c: fmi3Instance, s: fmi3FMUState, n: *mut usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE = serialize_fmu_state(c: fmi3Instance, s: fmi3FMUState, b: *mut fmi3Byte, n: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE = deserialize_fmu_state(c: fmi3Instance, b: *const fmi3Byte, n: usize, s: *mut fmi3FMUState) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE = get_directional_derivative(c: fmi3Instance, u: VR, nu: usize, k: VR, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE = get_adjoint_derivative(c: fmi3Instance, u: VR, nu: usize, k: VR, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE = enter_configuration_mode(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE = exit_configuration_mode(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE = get_interval_decimal(c: fmi3Instance, vr: VR, n: usize, i: *mut fmi3Float64, q: *mut fmi3IntervalQualifier) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE = get_interval_fraction(c: fmi3Instance, vr: VR, n: usize, k: *mut fmi3UInt64, r: *mut fmi3UInt64, q: *mut fmi3IntervalQualifier) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE = get_shift_decimal(c: fmi3Instance, vr: VR, n: usize, s: *mut fmi3Float64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetShiftFraction: fmi3GetShiftFractionTYPE = get_shift_fraction(c: fmi3Instance, vr: VR, n: usize, k: *mut fmi3UInt64, r: *mut fmi3UInt64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE = set_interval_decimal(c: fmi3Instance, vr: VR, n: usize, i: *const fmi3Float64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE = set_interval_fraction(c: fmi3Instance, vr: VR, n: usize, k: *const fmi3UInt64, r: *const fmi3UInt64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE = set_shift_decimal(c: fmi3Instance, vr: VR, n: usize, s: *const fmi3Float64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetShiftFraction: fmi3SetShiftFractionTYPE = set_shift_fraction(c: fmi3Instance, vr: VR, n: usize, k: *const fmi3UInt64, r: *const fmi3UInt64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE = evaluate_discrete_states(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE = update_discrete_states(c: fmi3Instance, a: *mut fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Boolean, g: *mut fmi3Float64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE = enter_continuous_time_mode(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE = completed_integrator_step(c: fmi3Instance, n: fmi3Boolean, e: *mut fmi3Boolean, t: *mut fmi3Boolean) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetTime: fmi3SetTimeTYPE = set_time(c: fmi3Instance, t: fmi3Float64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE = set_continuous_states(c: fmi3Instance, x: *const fmi3Float64, n: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE = get_continuous_state_derivatives(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE = get_event_indicators(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE = get_continuous_states(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE = get_nominals_of_continuous_states(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE = get_number_of_event_indicators(c: fmi3Instance, n: *mut usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE = get_number_of_continuous_states(c: fmi3Instance, n: *mut usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3EnterStepMode: fmi3EnterStepModeTYPE = enter_step_mode(c: fmi3Instance) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE = get_output_derivatives(c: fmi3Instance, vr: VR, n: usize, o: *const fmi3Int32, v: *mut fmi3Float64, nv: usize) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3DoStep: fmi3DoStepTYPE = do_step(c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, n: fmi3Boolean, e: *mut fmi3Boolean, term: *mut fmi3Boolean, er: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status);
            $crate::__fmi_wrap!(Model, fmi3, fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE = activate_model_partition(c: fmi3Instance, k: fmi3ValueReference, t: fmi3Float64) -> fmi3Status);
        }
    };
}
