//! What the FMI 3.0 C-API tests (call_matrix3.rs, bad_inputs3.rs) share: a logger callback that
//! keeps every message by the instance name leading it, instances driven into a given state
//! through the FMI 3.0 functions themselves, and the serialized FMU state that shows a refused
//! call changed nothing.
#![allow(dead_code)]

use dual_rotor_oct::fmi::variables::{vr, GUID};
use dual_rotor_oct::fmi3::exports::*;
use dual_rotor_oct::fmi3::types::*;
use libc::{c_int, size_t};
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::Mutex;

pub const OK: c_int = 0;
pub const ERROR: c_int = 3;

/// Every message, by the instance name that leads it ("[name] …"). Tests run on parallel
/// threads, so each uses instance names of its own.
type Log = HashMap<String, Vec<(c_int, String)>>;
static LOG: Mutex<Option<Log>> = Mutex::new(None);

pub unsafe extern "C" fn capture(
    _env: Fmi3InstanceEnvironment,
    status: c_int,
    _category: Fmi3String,
    message: Fmi3String,
) {
    // No assertion here: a panic cannot unwind out of an extern "C" function.
    let text = CStr::from_ptr(message).to_string_lossy().into_owned();
    let name = text
        .strip_prefix('[')
        .and_then(|t| t.split_once(']'))
        .map_or(String::new(), |(n, _)| n.to_string());
    let mut log = LOG.lock().unwrap_or_else(|e| e.into_inner());
    log.get_or_insert_with(HashMap::new)
        .entry(name)
        .or_default()
        .push((status, text));
}

pub fn take_log(name: &str) -> Vec<(c_int, String)> {
    let mut log = LOG.lock().unwrap_or_else(|e| e.into_inner());
    log.as_mut()
        .and_then(|m| m.remove(name))
        .unwrap_or_default()
}

/// The states an FMI 3.0 instance of this FMU can be in; Error is where a call answered
/// fmi3Error, here a failed step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum St {
    Instantiated,
    InitializationMode,
    StepMode,
    Terminated,
    Error,
}

pub const COLUMNS: [St; 5] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepMode,
    St::Terminated,
    St::Error,
];

pub fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

pub fn instantiate(name: &str) -> Fmi3Instance {
    let (name, token) = (c(name), c(GUID));
    let inst = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            FMI3_FALSE,
            FMI3_TRUE,
            FMI3_FALSE,
            FMI3_FALSE,
            ptr::null(),
            0,
            ptr::null_mut(),
            Some(capture),
            None,
        )
    };
    assert!(!inst.is_null());
    inst
}

#[track_caller]
pub fn ok(code: c_int) {
    assert_eq!(code, OK);
}

/// A fresh instance in `state`, cheap to step: few cable segments and blade elements.
pub fn reach(state: St, name: &str) -> Fmi3Instance {
    let inst = instantiate(name);
    unsafe {
        let ints = [vr::CABLE_SEGMENTS, vr::BLADE_ELEMENTS];
        ok(fmi3SetInt32(inst, ints.as_ptr(), 2, [8, 8].as_ptr(), 2));
        if state == St::Error {
            // Tanks full in still water, started 0.8 m above the seabed without the static
            // start: the rotors' rims hit the seabed within the first steps, which fail.
            let reals = [
                vr::FILL_FORE,
                vr::FILL_AFT,
                vr::FLOW_SPEED,
                vr::INITIAL_DEPTH,
                vr::SEABED_DEPTH,
            ];
            let values = [1.0, 1.0, 0.0, 149.2, 150.0];
            ok(fmi3SetFloat64(inst, reals.as_ptr(), 5, values.as_ptr(), 5));
            let eq = vr::START_AT_EQUILIBRIUM;
            ok(fmi3SetBoolean(inst, &eq, 1, &FMI3_FALSE, 1));
        }
        if state != St::Instantiated {
            ok(fmi3EnterInitializationMode(inst, 0, 0.0, 0.0, 0, 0.0));
        }
        if matches!(state, St::StepMode | St::Terminated | St::Error) {
            ok(fmi3ExitInitializationMode(inst));
        }
        if state == St::Terminated {
            ok(fmi3Terminate(inst));
        }
        if state == St::Error {
            let mut t = 0.0;
            while step(inst, t) == OK {
                t += 0.1;
                assert!(t < 10.0, "the turbine did not reach the seabed in 10 s");
            }
        }
    }
    take_log(name);
    inst
}

pub unsafe fn step(inst: Fmi3Instance, t: f64) -> c_int {
    let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
    let s = fmi3DoStep(
        inst,
        t,
        0.1,
        FMI3_TRUE,
        &mut event,
        &mut terminate,
        &mut early,
        &mut last,
    );
    // No events, no end asked for, no early return; a refused call leaves them untouched.
    if s == OK {
        assert_eq!((event, terminate, early), (0, 0, 0));
        assert_eq!(last, t + 0.1);
    }
    s
}

/// The serialized FMU state of `inst` (its calls are allowed in every state).
pub fn serialized(inst: Fmi3Instance) -> Vec<u8> {
    unsafe {
        let mut state: Fmi3FmuState = ptr::null_mut();
        ok(fmi3GetFMUState(inst, &mut state));
        let mut size: size_t = 0;
        ok(fmi3SerializedFMUStateSize(inst, state, &mut size));
        let mut blob = vec![0u8; size];
        ok(fmi3SerializeFMUState(inst, state, blob.as_mut_ptr(), size));
        ok(fmi3FreeFMUState(inst, &mut state));
        blob
    }
}
