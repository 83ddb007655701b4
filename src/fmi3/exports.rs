//! The FMI 3.0 Co-Simulation functions this FMU implements, with the C ABI. Each one that takes
//! an instance goes through [`call`] ([`guard::call`], as FMI 2.0's do): a null check, the
//! allowed-state check of [`Call3`]'s masks, a panic guard, and a log line for every status
//! other than fmi3OK. The functions of FMI 3.0 it has no use for are in `unsupported.rs`.
#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

use super::arrays::{expand, values_of};
use super::state::{name_of, Call3};
use super::types::*;
use crate::fmi::fmu_state;
use crate::fmi::guard::{self, shown_name, slice, slice_mut, text, texts, Outcome};
use crate::fmi::instance::Instance;
use crate::fmi::logger::{echo, Logger, Sink};
use crate::fmi::state::State;
use crate::fmi::types::Status;
use crate::fmi::variables::{index_of, Causality, VarType, FMI3_TIME_VR, GUID, VARIABLES};
use libc::{c_char, c_int, size_t};
use std::panic::catch_unwind;
use std::path::PathBuf;
use std::ptr;

/// Runs `f` on the instance behind `c` if `which` is allowed in its state.
pub(super) unsafe fn call(
    c: Fmi3Instance,
    which: Call3,
    f: impl FnOnce(&mut Instance) -> Outcome,
) -> c_int {
    guard::call(c, which, f)
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// The logger of an instance about to be made, under the name the importer gave
/// ([`shown_name`]).
unsafe fn logger_for(
    instance_name: Fmi3String,
    logging_on: Fmi3Boolean,
    environment: Fmi3InstanceEnvironment,
    log: Option<LogMessage>,
) -> Logger {
    let shown = shown_name(instance_name);
    let sink = Sink::Fmi3 { log, environment };
    Logger::new(sink, &shown, logging_on != FMI3_FALSE)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required_intermediate_variables: *const Fmi3ValueReference,
    n_required_intermediate_variables: size_t,
    environment: Fmi3InstanceEnvironment,
    log_message: Option<LogMessage>,
    _intermediate_update: Option<unsafe extern "C" fn()>,
) -> Fmi3Instance {
    let result = catch_unwind(|| {
        let logger = logger_for(instance_name, logging_on, environment, log_message);
        let refuse = |why: String| {
            logger.status(
                Status::Error,
                &format!("fmi3InstantiateCoSimulation: {why}"),
            );
            ptr::null_mut()
        };
        match text(instance_name) {
            Ok("") => return refuse("instanceName is empty".into()),
            Ok(_) => {}
            Err(why) => return refuse(format!("instanceName {why}")),
        }
        match text(instantiation_token) {
            Ok(g) if g == GUID => {}
            Ok(g) => {
                let g = echo(g);
                return refuse(format!(
                    "instantiationToken {g} does not match this FMU's {GUID}: the model description and binary differ"
                ));
            }
            Err(why) => return refuse(format!("instantiationToken {why}")),
        }
        if event_mode_used != FMI3_FALSE {
            return refuse(
                "eventModeUsed is true, but hasEventMode is false: this FMU has no events".into(),
            );
        }
        if n_required_intermediate_variables != 0 {
            return refuse(format!(
                "{n_required_intermediate_variables} requiredIntermediateVariables, but providesIntermediateUpdate is false"
            ));
        }
        // The model reads no resource files, so an unusable path is only worth a note.
        let resources = match text(resource_path) {
            Ok(path) => Some(PathBuf::from(path)),
            Err(why) => {
                logger.status(
                    Status::Warning,
                    &format!("fmi3InstantiateCoSimulation: resourcePath {why}; not needed"),
                );
                None
            }
        };
        Box::into_raw(Box::new(Instance::new(logger, resources, name_of))) as Fmi3Instance
    });
    result.unwrap_or(ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
    if !c.is_null() {
        drop(Box::from_raw(c as *mut Instance));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n: size_t,
    categories: *const Fmi3String,
) -> c_int {
    call(c, Call3::SetDebugLogging, |inst| {
        let names = texts(slice(categories, n, "categories")?, "categories")?;
        inst.logger
            .set_categories(logging_on != FMI3_FALSE, &names)?;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Fmi3Instance,
    _tolerance_defined: Fmi3Boolean,
    _tolerance: Fmi3Float64,
    start_time: Fmi3Float64,
    stop_time_defined: Fmi3Boolean,
    stop_time: Fmi3Float64,
) -> c_int {
    call(c, Call3::EnterInitializationMode, |inst| {
        let stop = (stop_time_defined != FMI3_FALSE).then_some(stop_time);
        inst.setup_experiment(start_time, stop)?;
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> c_int {
    call(c, Call3::ExitInitializationMode, |inst| {
        inst.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> c_int {
    call(c, Call3::Terminate, |inst| inst.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> c_int {
    call(c, Call3::Reset, |inst| inst.reset())
}

/// Reads the values the `n` value references stand for, each converted from its f64 slot by
/// `put`; written to `value` only when all were read.
#[allow(clippy::too_many_arguments)]
unsafe fn get_values<T>(
    c: Fmi3Instance,
    which: Call3,
    ty: VarType,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *mut T,
    n_values: size_t,
    put: impl Fn(f64) -> T,
) -> c_int {
    call(c, which, |inst| {
        let vrs = expand(slice(vr, n, "valueReferences")?, n_values, ty, false)?;
        let out = slice_mut(value, n_values, "values")?;
        let table: Vec<u32> = vrs.iter().copied().filter(|&v| v != FMI3_TIME_VR).collect();
        if inst.core.state == State::Instantiated {
            let output = table
                .iter()
                .filter_map(|&v| index_of(v).map(|i| &VARIABLES[i]))
                .find(|v| v.causality == Causality::Output);
            if let Some(v) = output {
                return Err(format!(
                    "{} (vr {}) is an output: it has no value before fmi3EnterInitializationMode, only start values can be read in Instantiated",
                    v.name, v.vr
                ));
            }
        }
        let mut got = vec![0.0; table.len()];
        let status = inst.get(ty, &table, &mut got, |x| x)?;
        let time = inst.time().unwrap_or(inst.core.start_time);
        let mut got = got.into_iter();
        for (o, &v) in out.iter_mut().zip(&vrs) {
            *o = put(match v {
                FMI3_TIME_VR => time,
                _ => got.next().expect("one value per table reference"),
            });
        }
        Ok(status)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *mut Fmi3Float64,
    n_values: size_t,
) -> c_int {
    get_values(
        c,
        Call3::GetFloat64,
        VarType::Real,
        vr,
        n,
        value,
        n_values,
        |x| x,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *mut Fmi3Int32,
    n_values: size_t,
) -> c_int {
    get_values(
        c,
        Call3::GetInt32,
        VarType::Integer,
        vr,
        n,
        value,
        n_values,
        |x| x as Fmi3Int32,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *mut Fmi3Boolean,
    n_values: size_t,
) -> c_int {
    get_values(
        c,
        Call3::GetBoolean,
        VarType::Boolean,
        vr,
        n,
        value,
        n_values,
        |x| (x != 0.0) as Fmi3Boolean,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *mut Fmi3String,
    n_values: size_t,
) -> c_int {
    call(c, Call3::GetString, |inst| {
        let vrs = expand(
            slice(vr, n, "valueReferences")?,
            n_values,
            VarType::String,
            false,
        )?;
        let out = slice_mut(value, n_values, "values")?;
        inst.get_strings(&vrs, out)
    })
}

/// Writes the values the `n` value references stand for, converted to f64 by `take`; all or
/// none.
#[allow(clippy::too_many_arguments)]
unsafe fn set_values<T: Copy>(
    c: Fmi3Instance,
    which: Call3,
    ty: VarType,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *const T,
    n_values: size_t,
    take: impl Fn(T) -> f64,
) -> c_int {
    call(c, which, |inst| {
        let vrs = expand(slice(vr, n, "valueReferences")?, n_values, ty, true)?;
        let values = slice(value, n_values, "values")?;
        inst.set(ty, &vrs, values, take)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *const Fmi3Float64,
    n_values: size_t,
) -> c_int {
    set_values(
        c,
        Call3::SetFloat64,
        VarType::Real,
        vr,
        n,
        value,
        n_values,
        |x| x,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *const Fmi3Int32,
    n_values: size_t,
) -> c_int {
    set_values(
        c,
        Call3::SetInt32,
        VarType::Integer,
        vr,
        n,
        value,
        n_values,
        |v| v as f64,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *const Fmi3Boolean,
    n_values: size_t,
) -> c_int {
    // Passed on as the byte it is: Instance::set refuses anything but 1 and 0.
    set_values(
        c,
        Call3::SetBoolean,
        VarType::Boolean,
        vr,
        n,
        value,
        n_values,
        |v| v as f64,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    value: *const Fmi3String,
    n_values: size_t,
) -> c_int {
    call(c, Call3::SetString, |inst| {
        let vrs = expand(
            slice(vr, n, "valueReferences")?,
            n_values,
            VarType::String,
            true,
        )?;
        let values = slice(value, n_values, "values")?;
        let texts = texts(values, "values")?;
        inst.set_strings(&vrs, &texts)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> c_int {
    call(c, Call3::GetFmuState, |inst| fmu_state::get(inst, state))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) -> c_int {
    call(c, Call3::SetFmuState, |inst| fmu_state::set(inst, state))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> c_int {
    call(c, Call3::FreeFmuState, |_| fmu_state::free(state))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut size_t,
) -> c_int {
    call(c, Call3::SerializedFmuStateSize, |_| {
        fmu_state::size(state, size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    bytes: *mut Fmi3Byte,
    size: size_t,
) -> c_int {
    call(c, Call3::SerializeFmuState, |_| {
        fmu_state::serialize(state, bytes, size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Fmi3Instance,
    bytes: *const Fmi3Byte,
    size: size_t,
    state: *mut Fmi3FmuState,
) -> c_int {
    call(c, Call3::DeserializeFmuState, |_| {
        fmu_state::deserialize(bytes, size, state)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n: size_t,
    order: *const Fmi3Int32,
    value: *mut Fmi3Float64,
    n_values: size_t,
) -> c_int {
    call(c, Call3::GetOutputDerivatives, |inst| {
        let given = slice(vr, n, "valueReferences")?;
        let orders = slice(order, n, "orders")?;
        // An array's order applies to each of its elements.
        let mut each = Vec::with_capacity(n_values);
        for (&v, &o) in given.iter().zip(orders) {
            each.extend(std::iter::repeat_n(o, values_of(v)));
        }
        let vrs = expand(given, n_values, VarType::Real, false)?;
        if vrs.contains(&FMI3_TIME_VR) {
            return Err(format!("time (vr {FMI3_TIME_VR}) is not an output"));
        }
        let out = slice_mut(value, n_values, "values")?;
        inst.get_output_derivatives(&vrs, &each, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Fmi3Instance,
    current_communication_point: Fmi3Float64,
    communication_step_size: Fmi3Float64,
    _no_set_fmu_state_prior: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut Fmi3Float64,
) -> c_int {
    call(c, Call3::DoStep, |inst| {
        if event_handling_needed.is_null()
            || terminate_simulation.is_null()
            || early_return.is_null()
            || last_successful_time.is_null()
        {
            return Err(
                "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is a null pointer"
                    .into(),
            );
        }
        let stepped = inst.do_step(current_communication_point, communication_step_size);
        // No events, the model never asks to end the run, and a step is never cut short.
        *event_handling_needed = FMI3_FALSE;
        *terminate_simulation = FMI3_FALSE;
        *early_return = FMI3_FALSE;
        *last_successful_time = inst.time().unwrap_or(inst.core.start_time);
        stepped
    })
}
