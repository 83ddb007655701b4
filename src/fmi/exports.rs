//! The 34 functions of an FMI 2.0 Co-Simulation FMU with the C ABI. Each one goes through
//! [`call`] ([`guard::call`]): a null check, the allowed-state check of the state machine in
//! one place, a panic guard, and a log line for every status other than fmi2OK.
#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

use super::fmu_state;
use super::guard::{self, shown_name, slice, slice_mut, text, texts, Outcome};
use super::instance::Instance;
use super::logger::{echo, Logger, Sink};
use super::state::{Call, State};
use super::types::*;
use super::uri::resource_path;
use super::variables::{VarType, GUID};
use libc::{c_char, c_int, size_t};
use std::panic::catch_unwind;
use std::ptr;

/// FMI 2.0's state machine in [`guard::call`]'s terms.
impl guard::Checked for Call {
    fn name(self) -> &'static str {
        Call::name(self)
    }

    fn allowed_in(self, state: State) -> bool {
        Call::allowed_in(self, state)
    }

    fn state_name(state: State) -> String {
        format!("{state:?}")
    }
}

/// Runs `f` on the instance behind `c` if `which` is allowed in its state.
unsafe fn call(c: Fmi2Component, which: Call, f: impl FnOnce(&mut Instance) -> Outcome) -> c_int {
    guard::call(c, which, f)
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(|| {
        if functions.is_null() || (*functions).logger.is_none() {
            return ptr::null_mut();
        }
        let name = text(instance_name);
        let shown = shown_name(instance_name);
        let logger = Logger::new(Sink::Fmi2(*functions), &shown, logging_on != FMI2_FALSE);
        let refuse = |why: String| {
            logger.status(Status::Error, &format!("fmi2Instantiate: {why}"));
            ptr::null_mut()
        };
        match name {
            Ok("") => return refuse("instanceName is empty".into()),
            Ok(_) => {}
            Err(why) => return refuse(format!("instanceName {why}")),
        }
        if fmu_type != FMI2_COSIMULATION {
            return refuse("this FMU supports Co-Simulation only, not Model Exchange".into());
        }
        match text(guid) {
            Ok(g) if g == GUID => {}
            Ok(g) => {
                let g = echo(g);
                return refuse(format!(
                    "GUID {g} does not match this FMU's {GUID}: the model description and binary differ"
                ));
            }
            Err(why) => return refuse(format!("GUID {why}")),
        }
        let resources = match text(resource_location) {
            Ok(uri) => resource_path(uri).ok_or_else(|| echo(uri) + " is not a file URI"),
            Err(why) => Err(why.to_string()),
        };
        if let Err(why) = &resources {
            // The model reads no resource files, so an unusable location is only worth a note.
            logger.status(
                Status::Warning,
                &format!("fmi2Instantiate: resourceLocation {why}; not needed"),
            );
        }
        Box::into_raw(Box::new(Instance::new(logger, resources.ok(), Call::name))) as Fmi2Component
    });
    result.unwrap_or(ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if !c.is_null() {
        drop(Box::from_raw(c as *mut Instance));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: size_t,
    categories: *const Fmi2String,
) -> c_int {
    call(c, Call::SetDebugLogging, |inst| {
        let names = texts(slice(categories, n, "categories")?, "categories")?;
        inst.logger
            .set_categories(logging_on != FMI2_FALSE, &names)?;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> c_int {
    call(c, Call::SetupExperiment, |inst| {
        let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
        inst.setup_experiment(start_time, stop)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> c_int {
    call(c, Call::EnterInitializationMode, |inst| {
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> c_int {
    call(c, Call::ExitInitializationMode, |inst| {
        inst.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> c_int {
    call(c, Call::Terminate, |inst| inst.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> c_int {
    call(c, Call::Reset, |inst| inst.reset())
}

/// Reads `n` values of type `ty`, converting each from f64 with `put`.
unsafe fn get_values<T>(
    c: Fmi2Component,
    which: Call,
    ty: VarType,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *mut T,
    put: impl Fn(f64) -> T,
) -> c_int {
    call(c, which, |inst| {
        let vrs = slice(vr, n, "vr[]")?;
        let out = slice_mut(value, n, "value[]")?;
        inst.get(ty, vrs, out, put)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *mut Fmi2Real,
) -> c_int {
    get_values(c, Call::GetReal, VarType::Real, vr, n, value, |x| x)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *mut Fmi2Integer,
) -> c_int {
    get_values(c, Call::GetInteger, VarType::Integer, vr, n, value, |x| {
        x as Fmi2Integer
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *mut Fmi2Boolean,
) -> c_int {
    get_values(c, Call::GetBoolean, VarType::Boolean, vr, n, value, |x| {
        (x != 0.0) as Fmi2Boolean
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *mut Fmi2String,
) -> c_int {
    call(c, Call::GetString, |inst| {
        let vrs = slice(vr, n, "vr[]")?;
        let out = slice_mut(value, n, "value[]")?;
        inst.get_strings(vrs, out)
    })
}

/// Writes `n` values of type `ty`, converted to f64 by `take`; all or none.
unsafe fn set_values<T: Copy>(
    c: Fmi2Component,
    which: Call,
    ty: VarType,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *const T,
    take: impl Fn(T) -> f64,
) -> c_int {
    call(c, which, |inst| {
        let vrs = slice(vr, n, "vr[]")?;
        let values = slice(value, n, "value[]")?;
        inst.set(ty, vrs, values, take)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *const Fmi2Real,
) -> c_int {
    set_values(c, Call::SetReal, VarType::Real, vr, n, value, |x| x)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *const Fmi2Integer,
) -> c_int {
    set_values(c, Call::SetInteger, VarType::Integer, vr, n, value, |v| {
        v as f64
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *const Fmi2Boolean,
) -> c_int {
    // Passed on as given: Instance::set refuses anything but true (1) and false (0).
    set_values(c, Call::SetBoolean, VarType::Boolean, vr, n, value, |v| {
        v as f64
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    value: *const Fmi2String,
) -> c_int {
    call(c, Call::SetString, |inst| {
        let vrs = slice(vr, n, "vr[]")?;
        let values = slice(value, n, "value[]")?;
        let texts = texts(values, "value")?;
        inst.set_strings(vrs, &texts)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> c_int {
    call(c, Call::GetFmuState, |inst| fmu_state::get(inst, state))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> c_int {
    call(c, Call::SetFmuState, |inst| fmu_state::set(inst, state))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> c_int {
    call(c, Call::FreeFmuState, |_| fmu_state::free(state))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut size_t,
) -> c_int {
    call(c, Call::SerializedFmuStateSize, |_| {
        fmu_state::size(state, size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: size_t,
) -> c_int {
    call(c, Call::SerializeFmuState, |_| {
        fmu_state::serialize(state, bytes as *mut u8, size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: size_t,
    state: *mut Fmi2FmuState,
) -> c_int {
    call(c, Call::DeserializeFmuState, |_| {
        fmu_state::deserialize(bytes as *const u8, size, state)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: size_t,
    _known: *const Fmi2ValueReference,
    _n_known: size_t,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> c_int {
    call(c, Call::GetDirectionalDerivative, |_| {
        Err("providesDirectionalDerivative is false: no directional derivatives".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    order: *const Fmi2Integer,
    value: *const Fmi2Real,
) -> c_int {
    call(c, Call::SetRealInputDerivatives, |inst| {
        let vrs = slice(vr, n, "vr[]")?;
        let orders = slice(order, n, "order[]")?;
        let values = slice(value, n, "value[]")?;
        inst.set_input_derivatives(vrs, orders, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: size_t,
    order: *const Fmi2Integer,
    value: *mut Fmi2Real,
) -> c_int {
    call(c, Call::GetRealOutputDerivatives, |inst| {
        let vrs = slice(vr, n, "vr[]")?;
        let orders = slice(order, n, "order[]")?;
        let out = slice_mut(value, n, "value[]")?;
        inst.get_output_derivatives(vrs, orders, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: Fmi2Real,
    communication_step_size: Fmi2Real,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> c_int {
    call(c, Call::DoStep, |inst| {
        inst.do_step(current_communication_point, communication_step_size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> c_int {
    // Steps are synchronous (canRunAsynchronuously is false), so no state allows this call.
    call(c, Call::CancelStep, |_| Ok(Status::Ok))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    _kind: c_int,
    _value: *mut c_int,
) -> c_int {
    call(c, Call::GetStatus, |_| {
        Err("canRunAsynchronuously is false: there is no pending step status".into())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Real,
) -> c_int {
    call(c, Call::GetRealStatus, |inst| {
        if kind != FMI2_LAST_SUCCESSFUL_TIME {
            return Err(format!("status kind {kind} has no Real value"));
        }
        if value.is_null() {
            return Err("value is a null pointer".into());
        }
        *value = inst.time().unwrap_or(inst.core.start_time);
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut Fmi2Integer,
) -> c_int {
    call(c, Call::GetIntegerStatus, |_| {
        Err(format!(
            "status kind {kind} has no Integer value in FMI 2.0"
        ))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> c_int {
    call(c, Call::GetBooleanStatus, |_| {
        if kind != FMI2_TERMINATED {
            return Err(format!("status kind {kind} has no Boolean value"));
        }
        if value.is_null() {
            return Err("value is a null pointer".into());
        }
        // The model never asks to end the simulation.
        *value = FMI2_FALSE;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut Fmi2String,
) -> c_int {
    call(c, Call::GetStringStatus, |_| {
        let why = if kind == FMI2_PENDING_STATUS {
            "canRunAsynchronuously is false: there is no pending status"
        } else {
            "this status kind has no String value"
        };
        Err(why.to_string())
    })
}
