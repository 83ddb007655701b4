//! The FMI 3.0 functions this Co-Simulation FMU has no use for, exported because an importer
//! may look up every function of the standard: each answers fmi3Error (or NULL) with a logged
//! reason. It has only Float64, Int32, Boolean and String variables, no events, clocks,
//! structural parameters or directional derivatives, and no Model Exchange or Scheduled
//! Execution interface.
#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

use super::exports::call;
use super::state::Call3;
use super::types::*;
use crate::fmi::logger::{Logger, Sink};
use crate::fmi::types::Status;
use libc::{c_int, size_t};
use std::ptr;

const NO_BINARY: &str =
    "this FMU has no Binary variables: its types are Float64, Int32, Boolean and String";
const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_DEPENDENCIES: &str =
    "providesPerElementDependencies is false: the dependencies are the model description's";
const NO_EVENTS: &str = "hasEventMode is false: this FMU has no events";
const NO_ME: &str = "a Model Exchange function; this FMU supports Co-Simulation only";

/// fmi3Error for the instance behind `c`, logged under `name` with `why`.
unsafe fn refuse(c: Fmi3Instance, name: &'static str, why: &str) -> c_int {
    call(c, Call3::Unsupported(name), |_| Err(why.to_string()))
}

/// NULL for an interface this FMU does not have, logged if the importer gave a logger.
unsafe fn no_instance(
    name: &str,
    instance_name: Fmi3String,
    environment: Fmi3InstanceEnvironment,
    log: Option<LogMessage>,
    why: &str,
) -> Fmi3Instance {
    let shown = crate::fmi::guard::shown_name(instance_name);
    let logger = Logger::new(Sink::Fmi3 { log, environment }, &shown, false);
    logger.status(Status::Error, &format!("{name}: {why}"));
    ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: Fmi3String,
    _instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    environment: Fmi3InstanceEnvironment,
    log_message: Option<LogMessage>,
) -> Fmi3Instance {
    std::panic::catch_unwind(|| {
        no_instance(
            "fmi3InstantiateModelExchange",
            instance_name,
            environment,
            log_message,
            "this FMU supports Co-Simulation only, not Model Exchange",
        )
    })
    .unwrap_or(ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: Fmi3String,
    _instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    environment: Fmi3InstanceEnvironment,
    log_message: Option<LogMessage>,
    _clock_update: Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>,
    _lock_preemption: Option<unsafe extern "C" fn()>,
    _unlock_preemption: Option<unsafe extern "C" fn()>,
) -> Fmi3Instance {
    std::panic::catch_unwind(|| {
        no_instance(
            "fmi3InstantiateScheduledExecution",
            instance_name,
            environment,
            log_message,
            "this FMU supports Co-Simulation only, not Scheduled Execution",
        )
    })
    .unwrap_or(ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat32(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut f32,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetFloat32",
        "this FMU has no Float32 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat32(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const f32,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetFloat32",
        "this FMU has no Float32 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt8(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut i8,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetInt8",
        "this FMU has no Int8 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt8(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const i8,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetInt8",
        "this FMU has no Int8 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt8(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut u8,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetUInt8",
        "this FMU has no UInt8 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt8(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const u8,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetUInt8",
        "this FMU has no UInt8 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt16(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut i16,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetInt16",
        "this FMU has no Int16 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt16(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const i16,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetInt16",
        "this FMU has no Int16 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt16(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut u16,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetUInt16",
        "this FMU has no UInt16 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt16(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const u16,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetUInt16",
        "this FMU has no UInt16 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt32(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut u32,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetUInt32",
        "this FMU has no UInt32 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt32(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const u32,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetUInt32",
        "this FMU has no UInt32 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut i64,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetInt64",
        "this FMU has no Int64 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const i64,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetInt64",
        "this FMU has no Int64 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt64(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut u64,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetUInt64",
        "this FMU has no UInt64 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt64(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const u64,
    _n_values: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3SetUInt64",
        "this FMU has no UInt64 variables: its types are Float64, Int32, Boolean and String",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _sizes: *mut size_t,
    _values: *mut *const u8,
    _n_values: size_t,
) -> c_int {
    refuse(c, "fmi3GetBinary", NO_BINARY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _sizes: *const size_t,
    _values: *const *const u8,
    _n_values: size_t,
) -> c_int {
    refuse(c, "fmi3SetBinary", NO_BINARY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *mut Fmi3Boolean,
) -> c_int {
    refuse(c, "fmi3GetClock", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _values: *const Fmi3Boolean,
) -> c_int {
    refuse(c, "fmi3SetClock", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _intervals: *mut f64,
    _qualifiers: *mut c_int,
) -> c_int {
    refuse(c, "fmi3GetIntervalDecimal", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _counters: *mut u64,
    _resolutions: *mut u64,
    _qualifiers: *mut c_int,
) -> c_int {
    refuse(c, "fmi3GetIntervalFraction", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _shifts: *mut f64,
) -> c_int {
    refuse(c, "fmi3GetShiftDecimal", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _counters: *mut u64,
    _resolutions: *mut u64,
) -> c_int {
    refuse(c, "fmi3GetShiftFraction", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _intervals: *const f64,
) -> c_int {
    refuse(c, "fmi3SetIntervalDecimal", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _counters: *const u64,
    _resolutions: *const u64,
) -> c_int {
    refuse(c, "fmi3SetIntervalFraction", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _shifts: *const f64,
) -> c_int {
    refuse(c, "fmi3SetShiftDecimal", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n: size_t,
    _counters: *const u64,
    _resolutions: *const u64,
) -> c_int {
    refuse(c, "fmi3SetShiftFraction", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    c: Fmi3Instance,
    _clock: Fmi3ValueReference,
    _time: f64,
) -> c_int {
    refuse(c, "fmi3ActivateModelPartition", NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: Fmi3Instance,
    _vr: Fmi3ValueReference,
    _n: *mut size_t,
) -> c_int {
    refuse(c, "fmi3GetNumberOfVariableDependencies", NO_DEPENDENCIES)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: Fmi3Instance,
    _dependent: Fmi3ValueReference,
    _element_indices_of_dependent: *mut size_t,
    _independents: *mut Fmi3ValueReference,
    _element_indices_of_independents: *mut size_t,
    _kinds: *mut c_int,
    _n: size_t,
) -> c_int {
    refuse(c, "fmi3GetVariableDependencies", NO_DEPENDENCIES)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: Fmi3Instance,
    _unknowns: *const Fmi3ValueReference,
    _n_unknowns: size_t,
    _knowns: *const Fmi3ValueReference,
    _n_knowns: size_t,
    _seed: *const f64,
    _n_seed: size_t,
    _sensitivity: *mut f64,
    _n_sensitivity: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetDirectionalDerivative",
        "providesDirectionalDerivatives and providesAdjointDerivatives are false",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: Fmi3Instance,
    _unknowns: *const Fmi3ValueReference,
    _n_unknowns: size_t,
    _knowns: *const Fmi3ValueReference,
    _n_knowns: size_t,
    _seed: *const f64,
    _n_seed: size_t,
    _sensitivity: *mut f64,
    _n_sensitivity: size_t,
) -> c_int {
    refuse(
        c,
        "fmi3GetAdjointDerivative",
        "providesDirectionalDerivatives and providesAdjointDerivatives are false",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Fmi3Instance) -> c_int {
    refuse(
        c,
        "fmi3EnterConfigurationMode",
        "this FMU has no structural parameters, so no Configuration Mode",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Fmi3Instance) -> c_int {
    refuse(
        c,
        "fmi3ExitConfigurationMode",
        "this FMU has no structural parameters, so no Configuration Mode",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> c_int {
    refuse(c, "fmi3EnterEventMode", NO_EVENTS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> c_int {
    refuse(
        c,
        "fmi3EnterStepMode",
        "hasEventMode is false: an instance is in Step Mode from fmi3ExitInitializationMode on",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Fmi3Instance) -> c_int {
    refuse(c, "fmi3EvaluateDiscreteStates", NO_EVENTS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Fmi3Instance,
    _discrete_states_need_update: *mut Fmi3Boolean,
    _terminate_simulation: *mut Fmi3Boolean,
    _nominals_changed: *mut Fmi3Boolean,
    _values_changed: *mut Fmi3Boolean,
    _next_event_time_defined: *mut Fmi3Boolean,
    _next_event_time: *mut f64,
) -> c_int {
    refuse(c, "fmi3UpdateDiscreteStates", NO_EVENTS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> c_int {
    refuse(c, "fmi3EnterContinuousTimeMode", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: Fmi3Instance,
    _no_set_prior: Fmi3Boolean,
    _enter_event_mode: *mut Fmi3Boolean,
    _terminate_simulation: *mut Fmi3Boolean,
) -> c_int {
    refuse(c, "fmi3CompletedIntegratorStep", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, _time: f64) -> c_int {
    refuse(c, "fmi3SetTime", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    c: Fmi3Instance,
    _values: *const f64,
    _n: size_t,
) -> c_int {
    refuse(c, "fmi3SetContinuousStates", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: Fmi3Instance,
    _values: *mut f64,
    _n: size_t,
) -> c_int {
    refuse(c, "fmi3GetContinuousStateDerivatives", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    c: Fmi3Instance,
    _values: *mut f64,
    _n: size_t,
) -> c_int {
    refuse(c, "fmi3GetEventIndicators", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    c: Fmi3Instance,
    _values: *mut f64,
    _n: size_t,
) -> c_int {
    refuse(c, "fmi3GetContinuousStates", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: Fmi3Instance,
    _values: *mut f64,
    _n: size_t,
) -> c_int {
    refuse(c, "fmi3GetNominalsOfContinuousStates", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Fmi3Instance, _n: *mut size_t) -> c_int {
    refuse(c, "fmi3GetNumberOfEventIndicators", NO_ME)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    c: Fmi3Instance,
    _n: *mut size_t,
) -> c_int {
    refuse(c, "fmi3GetNumberOfContinuousStates", NO_ME)
}
