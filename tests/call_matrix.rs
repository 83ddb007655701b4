//! The call-sequence matrix: each of the 34 exported functions, called with valid arguments
//! from each state an instance can be in, returns what the FMI 2.0.4 Co-Simulation state
//! table (§4.2.4) says, written down below independently of src/fmi/state.rs. A refused call
//! changes nothing (serialized FMU state and, where readable, every value bit for bit) and
//! logs exactly one message that carries the instance name and names the function. Each
//! (state, call) pair starts from an instance of its own, driven into the state afresh.
//!
//! The states of the table this FMU cannot be in:
//! - stepInProgress and stepCanceled: fmi2DoStep never returns fmi2Pending, because steps run
//!   synchronously (canRunAsynchronuously = false), so no step can be in progress or canceled.
//! - stepFailed: fmi2DoStep returns fmi2OK or, when the physics fails (the turbine on the
//!   seabed, a non-finite state), fmi2Error; never fmi2Discard, which would report a step
//!   done only in part: the seabed ends the run whatever the step size. The `error` test
//!   below shows the seabed giving fmi2Error.
//! - fatal: only a panic inside a call (a bug) leads there, so the `fatal` test puts an
//!   instance into it through the library's Instance type.

mod capi;

use capi::*;
use dual_rotor_oct::fmi::exports::*;
use dual_rotor_oct::fmi::instance::Instance;
use dual_rotor_oct::fmi::snapshot::Snapshot;
use dual_rotor_oct::fmi::types::*;
use libc::{c_int, size_t};
use std::ffi::CStr;
use std::ptr;

/// The columns of the table, Start and End left out (there is no instance to call with).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

const COLUMNS: [St; 9] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepComplete,
    St::StepInProgress,
    St::StepFailed,
    St::StepCanceled,
    St::Terminated,
    St::Error,
    St::Fatal,
];

/// FMI 2.0.4 §4.2.4: "x" where the function may be called (the Reference FMUs' masks say
/// the same). fmi2Instantiate is allowed in Start and End only, so in none of these columns;
/// it makes a new instance, so it is tried next to one in each state. fmi2GetTypesPlatform
/// and fmi2GetVersion take no instance, so nothing can refuse them even where the table
/// leaves them out (fatal).
#[rustfmt::skip]
const TABLE: [(&str, &str); 34] = [
    //                                 inst init cmpl prog fail canc term err  fatal
    ("fmi2GetTypesPlatform",          "x    x    x    x    x    x    x    x    ."),
    ("fmi2GetVersion",                "x    x    x    x    x    x    x    x    ."),
    ("fmi2SetDebugLogging",           "x    x    x    x    x    x    x    x    ."),
    ("fmi2Instantiate",               ".    .    .    .    .    .    .    .    ."),
    ("fmi2FreeInstance",              "x    x    x    .    x    x    x    x    ."),
    ("fmi2SetupExperiment",           "x    .    .    .    .    .    .    .    ."),
    ("fmi2EnterInitializationMode",   "x    .    .    .    .    .    .    .    ."),
    ("fmi2ExitInitializationMode",    ".    x    .    .    .    .    .    .    ."),
    ("fmi2Terminate",                 ".    .    x    .    x    .    .    .    ."),
    ("fmi2Reset",                     "x    x    x    .    x    x    x    x    ."),
    ("fmi2GetReal",                   ".    x    x    .    x    x    x    x    ."),
    ("fmi2GetInteger",                ".    x    x    .    x    x    x    x    ."),
    ("fmi2GetBoolean",                ".    x    x    .    x    x    x    x    ."),
    ("fmi2GetString",                 ".    x    x    .    x    x    x    x    ."),
    ("fmi2SetReal",                   "x    x    x    .    .    .    .    .    ."),
    ("fmi2SetInteger",                "x    x    x    .    .    .    .    .    ."),
    ("fmi2SetBoolean",                "x    x    x    .    .    .    .    .    ."),
    ("fmi2SetString",                 "x    x    x    .    .    .    .    .    ."),
    ("fmi2GetFMUstate",               "x    x    x    .    x    x    x    x    ."),
    ("fmi2SetFMUstate",               "x    x    x    .    x    x    x    x    ."),
    ("fmi2FreeFMUstate",              "x    x    x    .    x    x    x    x    ."),
    ("fmi2SerializedFMUstateSize",    "x    x    x    .    x    x    x    x    ."),
    ("fmi2SerializeFMUstate",         "x    x    x    .    x    x    x    x    ."),
    ("fmi2DeSerializeFMUstate",       "x    x    x    .    x    x    x    x    ."),
    ("fmi2GetDirectionalDerivative",  ".    x    x    .    x    x    x    x    ."),
    ("fmi2SetRealInputDerivatives",   "x    x    x    .    .    .    .    .    ."),
    ("fmi2GetRealOutputDerivatives",  ".    .    x    .    x    x    x    x    ."),
    ("fmi2DoStep",                    ".    .    x    .    .    .    .    .    ."),
    ("fmi2CancelStep",                ".    .    .    x    .    .    .    .    ."),
    ("fmi2GetStatus",                 ".    .    x    x    x    .    x    .    ."),
    ("fmi2GetRealStatus",             ".    .    x    x    x    .    x    .    ."),
    ("fmi2GetIntegerStatus",          ".    .    x    x    x    .    x    .    ."),
    ("fmi2GetBooleanStatus",          ".    .    x    x    x    .    x    .    ."),
    ("fmi2GetStringStatus",           ".    .    x    x    x    .    x    .    ."),
];

fn allowed(call: &str, state: St) -> bool {
    let (_, row) = TABLE
        .iter()
        .find(|(name, _)| *name == call)
        .unwrap_or_else(|| panic!("{call} is in the table"));
    let column = COLUMNS.iter().position(|&s| s == state).unwrap();
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cells.len(), COLUMNS.len(), "{call}: one cell per state");
    cells[column] == "x"
}

/// What the call must return where the table allows it, with valid arguments: fmi2OK, or
/// fmi2Error with this reason in its message where the model description declares the
/// capability absent, the variable not settable there, or the value is not there to give.
fn refusal_where_allowed(call: &str, state: St) -> Option<&'static str> {
    match call {
        "fmi2GetDirectionalDerivative" => Some("providesDirectionalDerivative is false"),
        // After a failed step the outputs are the step before's, and the state that would
        // give their derivatives is gone.
        "fmi2GetRealOutputDerivatives" if state == St::Error => Some("the last fmi2DoStep failed"),
        // Only fmi2DoStepStatus and fmi2PendingStatus have a value here, and only after
        // fmi2Pending, which this FMU never returns.
        "fmi2GetStatus" | "fmi2GetStringStatus" => Some("canRunAsynchronuously is false"),
        // FMI 2.0 defines no fmi2StatusKind with an Integer value.
        "fmi2GetIntegerStatus" => Some("no Integer value"),
        // The Integer and Boolean variables are all fixed parameters, which FMI 2.0 §2.2.7
        // allows to be set only before initialization ends.
        "fmi2SetInteger" | "fmi2SetBoolean" if state == St::StepComplete => Some("fixed parameter"),
        _ => None,
    }
}

/// An instance driven into a state, with what valid arguments need.
struct Ctx {
    name: String,
    inst: Fmi2Component,
    state: St,
    /// The instance time: where fmi2DoStep must start.
    time: f64,
    /// An FMU state of this instance taken on arrival, and its serialized form.
    saved: Fmi2FmuState,
    blob: Vec<u8>,
    /// A second instance that frees FMU states the call under test left over.
    janitor: Fmi2Component,
}

fn reach(state: St, name: &str) -> Ctx {
    let inst = instantiate(name);
    let time = match state {
        St::Instantiated => 0.0,
        St::InitializationMode => {
            set_cheap(inst);
            enter_initialization(inst);
            0.0
        }
        St::StepComplete | St::Fatal => {
            start(inst);
            0.1
        }
        St::Terminated => {
            start(inst);
            ok(unsafe { fmi2Terminate(inst) });
            0.1
        }
        St::Error => sink(inst),
        _ => unreachable!("{state:?} cannot be reached (see the module comment)"),
    };
    if state == St::Error {
        expect_logged(name, Status::Error, &["fmi2DoStep", "seabed"]);
    }
    let blob = serialized(inst);
    let mut saved: Fmi2FmuState = ptr::null_mut();
    ok(unsafe { fmi2GetFMUstate(inst, &mut saved) });
    if state == St::Fatal {
        // What a panic inside a call would leave (src/fmi/exports.rs `call`).
        unsafe { (*(inst as *mut Instance)).core.state = dual_rotor_oct::fmi::state::State::Fatal };
    }
    expect_quiet(name);
    Ctx {
        name: name.to_string(),
        inst,
        state,
        time,
        saved,
        blob,
        janitor: instantiate(&format!("{name} janitor")),
    }
}

impl Ctx {
    /// What a refused call must leave unchanged (see `Fingerprint`). fmi2GetFMUstate is
    /// refused in Fatal, so there the serialized state comes straight from the instance.
    fn fingerprint(&self, after: bool) -> Fingerprint {
        let readable = allowed("fmi2GetReal", self.state);
        match (self.state, after) {
            (St::Fatal, _) => {
                let core = unsafe { &(*(self.inst as *const Instance)).core };
                Fingerprint {
                    values: None,
                    blob: Snapshot::of(core).serialize().unwrap(),
                }
            }
            (_, false) => Fingerprint::before(self.inst, readable),
            (_, true) => Fingerprint::after(self.inst, readable),
        }
    }

    fn free_state(&self, mut state: Fmi2FmuState) {
        if !state.is_null() {
            ok(unsafe { fmi2FreeFMUstate(self.janitor, &mut state) });
        }
    }
}

impl Drop for Ctx {
    fn drop(&mut self) {
        self.free_state(self.saved);
        unsafe {
            fmi2FreeInstance(self.inst);
            fmi2FreeInstance(self.janitor);
        }
    }
}

/// Calls `call` on the instance with valid arguments; its fmi2Status.
fn run(call: &str, ctx: &mut Ctx) -> c_int {
    let c = ctx.inst;
    let depth = [vr_of("depth")];
    let flow_speed = [vr_of("flow_speed")];
    let mut real = [0.0];
    let mut int: [c_int; 1] = [0];
    unsafe {
        match call {
            "fmi2SetDebugLogging" => {
                // A category that is on already: allowed, the call changes nothing.
                let categories = [c"logStatusError".as_ptr()];
                fmi2SetDebugLogging(c, FMI2_TRUE, 1, categories.as_ptr())
            }
            "fmi2SetupExperiment" => fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            "fmi2EnterInitializationMode" => fmi2EnterInitializationMode(c),
            "fmi2ExitInitializationMode" => fmi2ExitInitializationMode(c),
            "fmi2Terminate" => fmi2Terminate(c),
            "fmi2Reset" => fmi2Reset(c),
            "fmi2GetReal" => fmi2GetReal(c, depth.as_ptr(), 1, real.as_mut_ptr()),
            "fmi2GetInteger" => {
                let vr = [vr_of("cable_segments")];
                fmi2GetInteger(c, vr.as_ptr(), 1, int.as_mut_ptr())
            }
            "fmi2GetBoolean" => {
                let vr = [vr_of("depth_control")];
                fmi2GetBoolean(c, vr.as_ptr(), 1, int.as_mut_ptr())
            }
            // The interface has no String variable: the one valid request is for none.
            "fmi2GetString" => {
                let mut s = [ptr::null()];
                fmi2GetString(c, depth.as_ptr(), 0, s.as_mut_ptr())
            }
            "fmi2SetReal" => fmi2SetReal(c, flow_speed.as_ptr(), 1, [1.5].as_ptr()),
            "fmi2SetInteger" => {
                let vr = [vr_of("blade_elements")];
                fmi2SetInteger(c, vr.as_ptr(), 1, [10].as_ptr())
            }
            "fmi2SetBoolean" => {
                let vr = [vr_of("depth_control")];
                fmi2SetBoolean(c, vr.as_ptr(), 1, [FMI2_FALSE].as_ptr())
            }
            "fmi2SetString" => {
                let s = [c"".as_ptr()];
                fmi2SetString(c, depth.as_ptr(), 0, s.as_ptr())
            }
            "fmi2GetFMUstate" => {
                let mut state: Fmi2FmuState = ptr::null_mut();
                let status = fmi2GetFMUstate(c, &mut state);
                ctx.free_state(state);
                status
            }
            "fmi2SetFMUstate" => fmi2SetFMUstate(c, ctx.saved),
            "fmi2FreeFMUstate" => fmi2FreeFMUstate(c, &mut ctx.saved),
            "fmi2SerializedFMUstateSize" => {
                let mut size: size_t = 0;
                let status = fmi2SerializedFMUstateSize(c, ctx.saved, &mut size);
                if status == Status::Ok as c_int {
                    assert_eq!(size, ctx.blob.len());
                }
                status
            }
            "fmi2SerializeFMUstate" => {
                let mut bytes = vec![0 as Fmi2Byte; ctx.blob.len()];
                fmi2SerializeFMUstate(c, ctx.saved, bytes.as_mut_ptr(), bytes.len())
            }
            "fmi2DeSerializeFMUstate" => {
                let mut state: Fmi2FmuState = ptr::null_mut();
                let bytes = ctx.blob.as_ptr() as *const Fmi2Byte;
                let status = fmi2DeSerializeFMUstate(c, bytes, ctx.blob.len(), &mut state);
                ctx.free_state(state);
                status
            }
            "fmi2GetDirectionalDerivative" => fmi2GetDirectionalDerivative(
                c,
                depth.as_ptr(),
                1,
                flow_speed.as_ptr(),
                1,
                [1.0].as_ptr(),
                real.as_mut_ptr(),
            ),
            "fmi2SetRealInputDerivatives" => fmi2SetRealInputDerivatives(
                c,
                flow_speed.as_ptr(),
                1,
                [1].as_ptr(),
                [0.01].as_ptr(),
            ),
            "fmi2GetRealOutputDerivatives" => {
                fmi2GetRealOutputDerivatives(c, depth.as_ptr(), 1, [1].as_ptr(), real.as_mut_ptr())
            }
            "fmi2DoStep" => fmi2DoStep(c, ctx.time, 0.1, FMI2_TRUE),
            "fmi2CancelStep" => fmi2CancelStep(c),
            "fmi2GetStatus" => fmi2GetStatus(c, FMI2_DO_STEP_STATUS, int.as_mut_ptr()),
            "fmi2GetRealStatus" => {
                let status = fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, real.as_mut_ptr());
                if status == Status::Ok as c_int {
                    assert_eq!(real[0], ctx.time, "fmi2LastSuccessfulTime");
                }
                status
            }
            "fmi2GetIntegerStatus" => {
                fmi2GetIntegerStatus(c, FMI2_DO_STEP_STATUS, int.as_mut_ptr())
            }
            "fmi2GetBooleanStatus" => {
                let status = fmi2GetBooleanStatus(c, FMI2_TERMINATED, int.as_mut_ptr());
                if status == Status::Ok as c_int {
                    assert_eq!(int[0], FMI2_FALSE, "the model never asks to stop");
                }
                status
            }
            "fmi2GetStringStatus" => {
                let mut s = [ptr::null()];
                fmi2GetStringStatus(c, FMI2_PENDING_STATUS, s.as_mut_ptr())
            }
            _ => unreachable!("{call} returns no fmi2Status"),
        }
    }
}

/// The functions without an fmi2Status, tried next to an instance in `state`: they must
/// work and leave that instance as it was.
fn statusless(state: St, counts: &mut Counts) {
    let ctx = reach(state, &format!("{state:?} statusless"));
    let before = ctx.fingerprint(false);
    let platform = unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) };
    assert_eq!(platform, c"default");
    let version = unsafe { CStr::from_ptr(fmi2GetVersion()) };
    assert_eq!(version, c"2.0");
    // Instances are independent: a new one may be made while this one is in any state.
    let other = instantiate(&format!("{state:?} other"));
    expect_quiet(&format!("{state:?} other"));
    unsafe { fmi2FreeInstance(other) };
    before.assert_unchanged(
        &ctx.fingerprint(true),
        &format!("{state:?}: a second instance"),
    );
    expect_quiet(&ctx.name);
    counts.statusless += 3;
    // fmi2FreeInstance returns nothing to check; the table leaves fatal out, but freeing is
    // the one useful thing to do with a fatal instance, and nothing else can release it.
    drop(ctx);
    counts.statusless += 1;
}

#[derive(Default, Debug)]
struct Counts {
    statusless: usize,
    ok: usize,
    refused_by_state: usize,
    refused_by_capability: usize,
}

/// All 34 functions from `state`, each on an instance of its own.
fn matrix(state: St) {
    let mut counts = Counts::default();
    statusless(state, &mut counts);
    for (call, _) in TABLE {
        if matches!(
            call,
            "fmi2GetTypesPlatform" | "fmi2GetVersion" | "fmi2Instantiate" | "fmi2FreeInstance"
        ) {
            continue;
        }
        let name = format!("{state:?} {call}");
        let mut ctx = reach(state, &name);
        let refusal = if allowed(call, state) {
            refusal_where_allowed(call, state)
        } else {
            Some("illegal call sequence")
        };
        let before = refusal.map(|_| ctx.fingerprint(false));
        let got = status(run(call, &mut ctx));
        let messages = take_log(&name);
        let loud: Vec<_> = messages
            .iter()
            .filter(|m| m.status != Status::Ok as c_int)
            .collect();
        match refusal {
            None => {
                assert_eq!(got, Status::Ok, "{state:?} {call}: {messages:#?}");
                assert!(loud.is_empty(), "{state:?} {call} logged {loud:#?}");
                counts.ok += 1;
            }
            Some(reason) => {
                assert_eq!(got, Status::Error, "{state:?} {call}: {messages:#?}");
                assert_eq!(loud.len(), 1, "{state:?} {call}: one message: {loud:#?}");
                let m = loud[0];
                assert_eq!(m.status, Status::Error as c_int);
                assert_eq!(m.category, "logStatusError");
                let text = &m.text;
                assert!(
                    text.starts_with(&format!("[{name}] {call}: ")) && text.contains(reason),
                    "{state:?} {call}: {text:?} lacks the instance, the function or {reason:?}"
                );
                before
                    .unwrap()
                    .assert_unchanged(&ctx.fingerprint(true), &format!("refused {state:?} {call}"));
                expect_quiet(&name);
                if allowed(call, state) {
                    counts.refused_by_capability += 1;
                } else {
                    counts.refused_by_state += 1;
                }
            }
        }
    }
    let total =
        counts.statusless + counts.ok + counts.refused_by_state + counts.refused_by_capability;
    assert_eq!(total, 34);
    eprintln!(
        "{state:?}: {total} functions: {} without a status, {} fmi2OK, {} refused by the state, {} refused by a capability or variability",
        counts.statusless, counts.ok, counts.refused_by_state, counts.refused_by_capability
    );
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
fn step_complete() {
    matrix(St::StepComplete);
}

#[test]
fn terminated() {
    matrix(St::Terminated);
}

/// The turbine on the seabed: fmi2DoStep returns fmi2Error (not fmi2Discard: see the module
/// comment), and the instance is in the Error state.
#[test]
fn error() {
    matrix(St::Error);
}

#[test]
fn fatal() {
    matrix(St::Fatal);
}

/// The table itself: one row per exported function, none twice.
#[test]
fn table_has_every_function_once() {
    let mut names: Vec<&str> = TABLE.iter().map(|(n, _)| *n).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 34);
    for (call, _) in TABLE {
        for state in COLUMNS {
            allowed(call, state);
        }
    }
}
