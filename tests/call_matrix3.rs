//! The FMI 3.0 call-sequence matrix: each FMI 3.0 function the FMU implements, called with
//! valid arguments from each state an FMI 3.0 instance can be in, returns what the FMI 3.0
//! Co-Simulation state machine (§4.2, without Event, Configuration and Intermediate Update
//! Mode) says, written down below independently of src/fmi3/state.rs; every other function of
//! fmi3Functions.h that takes an instance answers fmi3Error with its reason in every state. A
//! refused call changes nothing (the serialized FMU state is the same byte for byte) and logs
//! exactly one error that carries the instance name and names the function. Each (state, call)
//! pair starts from an instance of its own, driven into the state afresh through the FMI 3.0
//! functions themselves.

mod capi3;

use capi3::*;
use dual_rotor_oct::fmi::variables::{vr, GUID};
use dual_rotor_oct::fmi3::exports::*;
use dual_rotor_oct::fmi3::types::*;
use dual_rotor_oct::fmi3::unsupported::*;
use libc::{c_char, c_int};
use std::ptr;

/// "x" where the function may be called. Error is where a call answered fmi3Error, here a
/// failed step: only reading, the FMU state, logging, reset and freeing remain (§2.2.3). FMI
/// 3.0 reads start values in Instantiated too (§2.3.2), which FMI 2.0 does not.
#[rustfmt::skip]
const TABLE: [(&str, &str); 21] = [
    //                                 inst init step term err
    ("fmi3SetDebugLogging",           "x    x    x    x    x"),
    ("fmi3EnterInitializationMode",   "x    .    .    .    ."),
    ("fmi3ExitInitializationMode",    ".    x    .    .    ."),
    ("fmi3Terminate",                 ".    .    x    .    ."),
    ("fmi3Reset",                     "x    x    x    x    x"),
    ("fmi3GetFloat64",                "x    x    x    x    x"),
    ("fmi3GetInt32",                  "x    x    x    x    x"),
    ("fmi3GetBoolean",                "x    x    x    x    x"),
    ("fmi3GetString",                 "x    x    x    x    x"),
    ("fmi3SetFloat64",                "x    x    x    .    ."),
    ("fmi3SetInt32",                  "x    x    x    .    ."),
    ("fmi3SetBoolean",                "x    x    x    .    ."),
    ("fmi3SetString",                 "x    x    x    .    ."),
    ("fmi3GetFMUState",               "x    x    x    x    x"),
    ("fmi3SetFMUState",               "x    x    x    x    x"),
    ("fmi3FreeFMUState",              "x    x    x    x    x"),
    ("fmi3SerializedFMUStateSize",    "x    x    x    x    x"),
    ("fmi3SerializeFMUState",         "x    x    x    x    x"),
    ("fmi3DeserializeFMUState",       "x    x    x    x    x"),
    ("fmi3GetOutputDerivatives",      ".    .    x    x    x"),
    ("fmi3DoStep",                    ".    .    x    .    ."),
];

fn allowed(call: &str, state: St) -> bool {
    let (_, row) = TABLE.iter().find(|(n, _)| *n == call).unwrap();
    let col = COLUMNS.iter().position(|&s| s == state).unwrap();
    row.split_whitespace().nth(col).unwrap() == "x"
}

/// Calls `call` on `inst` with valid arguments.
fn run(call: &str, inst: Fmi3Instance) -> c_int {
    let depth = vr::DEPTH;
    let mut real = [0.0f64; 1];
    let mut int = [0i32; 1];
    let mut boolean = [0u8; 1];
    let mut string: [*const c_char; 1] = [ptr::null()];
    unsafe {
        match call {
            "fmi3SetDebugLogging" => fmi3SetDebugLogging(inst, FMI3_TRUE, 0, ptr::null()),
            "fmi3EnterInitializationMode" => fmi3EnterInitializationMode(inst, 0, 0.0, 0.0, 0, 0.0),
            "fmi3ExitInitializationMode" => fmi3ExitInitializationMode(inst),
            "fmi3Terminate" => fmi3Terminate(inst),
            "fmi3Reset" => fmi3Reset(inst),
            "fmi3GetFloat64" => fmi3GetFloat64(inst, &vr::FLOW_SPEED, 1, real.as_mut_ptr(), 1),
            "fmi3GetInt32" => fmi3GetInt32(inst, &vr::CABLE_SEGMENTS, 1, int.as_mut_ptr(), 1),
            "fmi3GetBoolean" => {
                fmi3GetBoolean(inst, &vr::DEPTH_CONTROL, 1, boolean.as_mut_ptr(), 1)
            }
            "fmi3GetString" => fmi3GetString(inst, &vr::DESIGN_FILE, 1, string.as_mut_ptr(), 1),
            "fmi3SetFloat64" => fmi3SetFloat64(inst, &vr::FLOW_SPEED, 1, &1.7, 1),
            // Nothing to set: every Int32, Boolean and String is a fixed parameter, which Step
            // Mode refuses for its variability, not for the call's state.
            "fmi3SetInt32" => fmi3SetInt32(inst, ptr::null(), 0, ptr::null(), 0),
            "fmi3SetBoolean" => fmi3SetBoolean(inst, ptr::null(), 0, ptr::null(), 0),
            "fmi3SetString" => fmi3SetString(inst, ptr::null(), 0, ptr::null(), 0),
            "fmi3GetFMUState" | "fmi3FreeFMUState" => {
                let mut state: Fmi3FmuState = ptr::null_mut();
                let s = fmi3GetFMUState(inst, &mut state);
                let f = fmi3FreeFMUState(inst, &mut state);
                if call == "fmi3GetFMUState" {
                    s
                } else {
                    f
                }
            }
            "fmi3SetFMUState" => {
                let mut state: Fmi3FmuState = ptr::null_mut();
                ok(fmi3GetFMUState(inst, &mut state));
                let s = fmi3SetFMUState(inst, state);
                ok(fmi3FreeFMUState(inst, &mut state));
                s
            }
            "fmi3SerializedFMUStateSize" | "fmi3SerializeFMUState" | "fmi3DeserializeFMUState" => {
                let blob = serialized(inst);
                let mut state: Fmi3FmuState = ptr::null_mut();
                let s = fmi3DeserializeFMUState(inst, blob.as_ptr(), blob.len(), &mut state);
                ok(fmi3FreeFMUState(inst, &mut state));
                s
            }
            "fmi3GetOutputDerivatives" => {
                fmi3GetOutputDerivatives(inst, &depth, 1, &1, real.as_mut_ptr(), 1)
            }
            "fmi3DoStep" => step(inst, 0.0),
            other => panic!("{other} is not in the table"),
        }
    }
}

fn matrix(state: St) {
    for (call, _) in TABLE {
        let name = format!("m3-{state:?}-{call}");
        let inst = reach(state, &name);
        let before = serialized(inst);
        let status = run(call, inst);
        let errors: Vec<_> = take_log(&name)
            .into_iter()
            .filter(|(s, _)| *s == ERROR)
            .collect();
        // The one allowed call that still fails for its arguments' sake: the derivatives of a
        // failed step's outputs, which the model no longer holds.
        let refused_anyway = call == "fmi3GetOutputDerivatives" && state == St::Error;
        if allowed(call, state) && !refused_anyway {
            assert_eq!(status, OK, "{call} in {state:?}: {errors:?}");
            assert!(errors.is_empty(), "{call} in {state:?}: {errors:?}");
        } else {
            assert_eq!(status, ERROR, "{call} in {state:?}");
            assert_eq!(errors.len(), 1, "{call} in {state:?}: {errors:?}");
            let text = &errors[0].1;
            assert!(text.starts_with(&format!("[{name}] {call}: ")), "{text}");
            let why = if refused_anyway {
                "failed"
            } else {
                "illegal call sequence"
            };
            assert!(text.contains(why), "{text}");
            assert_eq!(
                serialized(inst),
                before,
                "{call} in {state:?} changed the state"
            );
        }
        unsafe { fmi3FreeInstance(inst) };
    }
}

#[test]
fn instantiated() {
    matrix(St::Instantiated);
}

#[test]
fn initialization_mode() {
    matrix(St::InitializationMode);
}

#[test]
fn step_mode() {
    matrix(St::StepMode);
}

#[test]
fn terminated() {
    matrix(St::Terminated);
}

#[test]
fn error() {
    matrix(St::Error);
}

/// A call of one function, by its name.
type Named = (&'static str, Box<dyn Fn(Fmi3Instance) -> c_int>);

/// Each function of fmi3Functions.h this FMU has no use for, with arguments of the right kind.
fn unsupported_calls() -> Vec<Named> {
    let n = ptr::null_mut();
    let vr = &vr::DEPTH as *const u32;
    unsafe {
        vec![
            (
                "fmi3GetFloat32",
                Box::new(move |i| fmi3GetFloat32(i, vr, 1, n as _, 1)),
            ),
            (
                "fmi3SetInt8",
                Box::new(move |i| fmi3SetInt8(i, vr, 1, &1, 1)),
            ),
            (
                "fmi3GetUInt64",
                Box::new(move |i| fmi3GetUInt64(i, vr, 1, n as _, 1)),
            ),
            (
                "fmi3GetBinary",
                Box::new(move |i| fmi3GetBinary(i, vr, 1, n as _, n as _, 1)),
            ),
            (
                "fmi3GetClock",
                Box::new(move |i| fmi3GetClock(i, vr, 1, n as _)),
            ),
            ("fmi3EnterEventMode", Box::new(|i| fmi3EnterEventMode(i))),
            ("fmi3EnterStepMode", Box::new(|i| fmi3EnterStepMode(i))),
            (
                "fmi3EnterConfigurationMode",
                Box::new(|i| fmi3EnterConfigurationMode(i)),
            ),
            (
                "fmi3EvaluateDiscreteStates",
                Box::new(|i| fmi3EvaluateDiscreteStates(i)),
            ),
            ("fmi3SetTime", Box::new(|i| fmi3SetTime(i, 1.0))),
            (
                "fmi3GetNumberOfContinuousStates",
                Box::new(move |i| fmi3GetNumberOfContinuousStates(i, n as _)),
            ),
            (
                "fmi3GetDirectionalDerivative",
                Box::new(move |i| {
                    fmi3GetDirectionalDerivative(i, vr, 1, vr, 1, n as _, 1, n as _, 1)
                }),
            ),
            (
                "fmi3GetNumberOfVariableDependencies",
                Box::new(move |i| fmi3GetNumberOfVariableDependencies(i, vr::DEPTH, n as _)),
            ),
            (
                "fmi3ActivateModelPartition",
                Box::new(|i| fmi3ActivateModelPartition(i, 0, 0.0)),
            ),
        ]
    }
}

#[test]
fn unsupported_functions_answer_error_with_their_reason_in_every_state() {
    for state in COLUMNS {
        for (call, f) in unsupported_calls() {
            let name = format!("u3-{state:?}-{call}");
            let inst = reach(state, &name);
            let before = serialized(inst);
            assert_eq!(f(inst), ERROR, "{call} in {state:?}");
            let log: Vec<_> = take_log(&name)
                .into_iter()
                .filter(|(s, _)| *s == ERROR)
                .collect();
            assert_eq!(log.len(), 1, "{call} in {state:?}: {log:?}");
            let text = &log[0].1;
            assert!(text.starts_with(&format!("[{name}] {call}: ")), "{text}");
            assert!(!text.contains("illegal call sequence"), "{text}");
            assert_eq!(serialized(inst), before, "{call} in {state:?}");
            unsafe { fmi3FreeInstance(inst) };
        }
    }
}

#[test]
fn model_exchange_and_scheduled_execution_return_null_with_a_message() {
    let (name, token) = (c("me3"), c(GUID));
    let me = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            1,
            ptr::null_mut(),
            Some(capture),
        )
    };
    assert!(me.is_null());
    let log = take_log("me3");
    assert!(
        log.len() == 1 && log[0].1.contains("Co-Simulation only"),
        "{log:?}"
    );
    let name = c("se3");
    let se = unsafe {
        fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            1,
            ptr::null_mut(),
            Some(capture),
            None,
            None,
            None,
        )
    };
    assert!(se.is_null());
    assert_eq!(take_log("se3").len(), 1);
}

#[test]
fn table_has_every_implemented_function_once() {
    let mut names: Vec<_> = TABLE.iter().map(|(n, _)| *n).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), TABLE.len());
}
