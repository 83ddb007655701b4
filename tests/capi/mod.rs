//! What the C-API tests (call_matrix.rs, bad_inputs.rs) share: a logger callback that keeps
//! every message per instance name, instances driven into a given FMI state through the
//! exported functions themselves, and a fingerprint of an instance to show that a refused call
//! changed nothing.
#![allow(dead_code)]

use dual_rotor_oct::fmi::exports::*;
use dual_rotor_oct::fmi::types::*;
use dual_rotor_oct::fmi::variables::{Causality, VarType, GUID, VARIABLES};
use libc::{c_char, c_int, size_t};
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::{Mutex, MutexGuard};

/// One message the FMU sent to the logger callback.
#[derive(Clone, Debug)]
pub struct Message {
    pub status: c_int,
    pub category: String,
    pub text: String,
}

/// Every message, by the instance name the FMU passed with it. Tests run on parallel threads,
/// so each one uses instance names of its own and reads only those.
static LOG: Mutex<Option<HashMap<String, Vec<Message>>>> = Mutex::new(None);

fn log() -> MutexGuard<'static, Option<HashMap<String, Vec<Message>>>> {
    // A failed test thread may poison the lock; the map itself stays consistent.
    LOG.lock().unwrap_or_else(|e| e.into_inner())
}

unsafe fn lossy(s: *const c_char) -> String {
    if s.is_null() {
        "(null)".into()
    } else {
        CStr::from_ptr(s).to_string_lossy().into_owned()
    }
}

/// The logger, in the fixed form of `variadic_logger`.
unsafe extern "C" fn capture(
    _env: Fmi2ComponentEnvironment,
    instance: Fmi2String,
    status: c_int,
    category: Fmi2String,
    format: Fmi2String,
    text: Fmi2String,
) {
    // No assertion here: a panic cannot unwind out of an extern "C" function.
    let format = lossy(format);
    let text = if format == "%s" {
        lossy(text)
    } else {
        format!("(format {format:?} instead of \"%s\")")
    };
    let message = Message {
        status,
        category: lossy(category),
        text,
    };
    log()
        .get_or_insert_with(HashMap::new)
        .entry(lossy(instance))
        .or_default()
        .push(message);
}

pub fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(variadic_logger(capture)),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: ptr::null_mut(),
    }
}

/// Takes (and forgets) everything logged so far for `instance`.
pub fn take_log(instance: &str) -> Vec<Message> {
    log()
        .as_mut()
        .and_then(|m| m.remove(instance))
        .unwrap_or_default()
}

/// How a message shows the instance's name: whole, or its first 80 characters and its length.
fn shown_name(instance: &str) -> String {
    match instance.char_indices().nth(80) {
        None => instance.to_string(),
        Some((at, _)) => format!("{}... ({} bytes)", &instance[..at], instance.len()),
    }
}

/// Asserts that the log of `instance` since the last `take_log` holds a message of `status`
/// that carries the instance name and contains every one of `words`; returns the messages.
#[track_caller]
pub fn expect_logged(instance: &str, status: Status, words: &[&str]) -> Vec<Message> {
    let messages = take_log(instance);
    let prefix = format!("[{}]", shown_name(instance));
    let found = messages.iter().any(|m| {
        m.status == status as c_int
            && m.text.starts_with(&prefix)
            && words.iter().all(|w| m.text.contains(w))
    });
    assert!(
        found,
        "{instance}: no {status:?} message containing {words:?}; got {messages:#?}"
    );
    messages
}

/// Asserts that nothing of status Warning or worse was logged for `instance`.
#[track_caller]
pub fn expect_quiet(instance: &str) {
    let loud: Vec<_> = take_log(instance)
        .into_iter()
        .filter(|m| m.status != Status::Ok as c_int)
        .collect();
    assert!(loud.is_empty(), "{instance}: unexpected messages {loud:#?}");
}

pub fn status(code: c_int) -> Status {
    match code {
        0 => Status::Ok,
        1 => Status::Warning,
        2 => Status::Discard,
        3 => Status::Error,
        4 => Status::Fatal,
        5 => Status::Pending,
        _ => panic!("{code} is not an fmi2Status"),
    }
}

pub fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

/// A resource location that is a valid file URI (the model reads no resources).
pub const RESOURCES: &CStr = c"file:///tmp/dual_rotor_oct_resources";

/// A new Co-Simulation instance, debug logging off.
pub fn instantiate(name: &str) -> Fmi2Component {
    let name = c(name);
    let guid = c(GUID);
    let functions = callbacks();
    let inst = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_COSIMULATION,
            guid.as_ptr(),
            RESOURCES.as_ptr(),
            &functions,
            FMI2_FALSE,
            FMI2_FALSE,
        )
    };
    assert!(!inst.is_null(), "fmi2Instantiate({name:?}) failed");
    inst
}

pub fn vr_of(name: &str) -> u32 {
    VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name} is in the variable table"))
        .vr
}

#[track_caller]
pub fn ok(code: c_int) {
    assert_eq!(status(code), Status::Ok);
}

/// Parameters under which the turbulence-free default scenario runs cheaply: fewer cable
/// segments and blade elements than the defaults, inside their ranges.
pub fn set_cheap(inst: Fmi2Component) {
    unsafe {
        let vrs = [vr_of("cable_segments"), vr_of("blade_elements")];
        ok(fmi2SetInteger(inst, vrs.as_ptr(), 2, [8, 8].as_ptr()));
    }
}

/// Setup and fmi2EnterInitializationMode.
pub fn enter_initialization(inst: Fmi2Component) {
    unsafe {
        ok(fmi2SetupExperiment(
            inst, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0,
        ));
        ok(fmi2EnterInitializationMode(inst));
    }
}

/// Through initialization and one step of 0.1 s: StepComplete at t = 0.1 s.
pub fn start(inst: Fmi2Component) {
    set_cheap(inst);
    enter_initialization(inst);
    unsafe {
        ok(fmi2ExitInitializationMode(inst));
        ok(fmi2DoStep(inst, 0.0, 0.1, FMI2_TRUE));
    }
}

/// Ballast tanks full, in still water, the seabed at 150 m and the body started 0.8 m above
/// it without the static start: its rotor rims reach 10 m below the shafts, so the first
/// fmi2DoStep finds them on the seabed and fails with fmi2Error, which puts the instance in
/// the Error state. Returns the instance time, where that failed step began.
pub fn sink(inst: Fmi2Component) -> f64 {
    set_cheap(inst);
    unsafe {
        let vrs = [
            vr_of("fill_fore"),
            vr_of("fill_aft"),
            vr_of("flow_speed"),
            vr_of("initial_depth"),
            vr_of("seabed_depth"),
        ];
        let values = [1.0, 1.0, 0.0, 149.2, 150.0];
        ok(fmi2SetReal(inst, vrs.as_ptr(), 5, values.as_ptr()));
        let eq = vr_of("start_at_equilibrium");
        ok(fmi2SetBoolean(inst, &eq, 1, &FMI2_FALSE));
        enter_initialization(inst);
        ok(fmi2ExitInitializationMode(inst));
        let mut t = 0.0;
        loop {
            let s = status(fmi2DoStep(inst, t, 0.1, FMI2_TRUE));
            if s == Status::Error {
                return t;
            }
            assert_eq!(s, Status::Ok);
            t += 0.1;
            assert!(t < 10.0, "the turbine did not reach the seabed in 10 s");
        }
    }
}

/// The serialized FMU state of `inst`, through fmi2GetFMUstate and fmi2SerializeFMUstate
/// (both allowed in every state but Fatal).
pub fn serialized(inst: Fmi2Component) -> Vec<u8> {
    unsafe {
        let mut state: Fmi2FmuState = ptr::null_mut();
        ok(fmi2GetFMUstate(inst, &mut state));
        let mut size: size_t = 0;
        ok(fmi2SerializedFMUstateSize(inst, state, &mut size));
        let mut blob = vec![0u8; size];
        ok(fmi2SerializeFMUstate(
            inst,
            state,
            blob.as_mut_ptr() as *mut Fmi2Byte,
            size,
        ));
        ok(fmi2FreeFMUstate(inst, &mut state));
        blob
    }
}

/// Every Real, Integer and Boolean value of the table, as bits (NaN outputs compare equal).
pub fn all_values(inst: Fmi2Component) -> Vec<u64> {
    let mut bits = Vec::with_capacity(VARIABLES.len());
    unsafe {
        for v in VARIABLES {
            match v.ty {
                VarType::Real => {
                    let mut x = 0.0;
                    ok(fmi2GetReal(inst, &v.vr, 1, &mut x));
                    bits.push(x.to_bits());
                }
                VarType::Integer => {
                    let mut x = 0;
                    ok(fmi2GetInteger(inst, &v.vr, 1, &mut x));
                    bits.push(x as u32 as u64);
                }
                VarType::Boolean => {
                    let mut x = 0;
                    ok(fmi2GetBoolean(inst, &v.vr, 1, &mut x));
                    bits.push(x as u32 as u64);
                }
                VarType::String => {}
            }
        }
    }
    bits
}

/// What a refused call must leave as it was: the serialized FMU state and, where the state
/// allows reading, every value.
#[derive(Debug, PartialEq, Eq)]
pub struct Fingerprint {
    pub values: Option<Vec<u64>>,
    pub blob: Vec<u8>,
}

impl Fingerprint {
    /// Before the call: values first. In initialization mode the first read of an output
    /// builds the simulation, which the serialized state then includes.
    pub fn before(inst: Fmi2Component, readable: bool) -> Self {
        let values = readable.then(|| all_values(inst));
        Fingerprint {
            values,
            blob: serialized(inst),
        }
    }

    /// Panics, naming the variables or the first byte that differ, if `after` is not `self`.
    #[track_caller]
    pub fn assert_unchanged(&self, after: &Fingerprint, what: &str) {
        if let (Some(a), Some(b)) = (&self.values, &after.values) {
            let changed: Vec<&str> = VARIABLES
                .iter()
                .filter(|v| v.ty != VarType::String)
                .zip(a.iter().zip(b))
                .filter(|(_, (x, y))| x != y)
                .map(|(v, _)| v.name)
                .collect();
            assert!(changed.is_empty(), "{what} changed {changed:?}");
        }
        if self.blob != after.blob {
            let at = self
                .blob
                .iter()
                .zip(&after.blob)
                .take_while(|(x, y)| x == y);
            panic!(
                "{what} changed the serialized FMU state: {} bytes before, {} after, first difference at byte {}",
                self.blob.len(),
                after.blob.len(),
                at.count()
            );
        }
    }

    /// After the call: the serialized state first, before a read could rebuild a
    /// simulation the call marked out of date.
    pub fn after(inst: Fmi2Component, readable: bool) -> Self {
        let blob = serialized(inst);
        Fingerprint {
            values: readable.then(|| all_values(inst)),
            blob,
        }
    }
}

/// The value references of the table by type and causality.
pub fn vrs_where(f: impl Fn(VarType, Causality) -> bool) -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v| f(v.ty, v.causality))
        .map(|v| v.vr)
        .collect()
}
