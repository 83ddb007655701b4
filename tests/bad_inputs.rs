//! The bad-input battery: every settable variable of the table with values it must refuse,
//! unknown, repeated and mistyped value references, empty and null arrays, bad strings, bad
//! steps, bad FMU states. Each bad case gets fmi2Error (fmi2Warning where the standard allows
//! the request and the call still did its job), one log line for the instance that names the
//! variable or argument and the reason, and changes nothing: serialized FMU state, every value
//! (where the state lets them be read) and the log categories are the same before and after.
//! `cargo test --release --test bad_inputs -- --nocapture` prints the number of cases per class.

mod capi;

use capi::*;
use dual_rotor_oct::fmi::exports::*;
use dual_rotor_oct::fmi::instance::{Instance, MAX_STEP};
use dual_rotor_oct::fmi::snapshot::{self, Core};
use dual_rotor_oct::fmi::state::State;
use dual_rotor_oct::fmi::types::*;
use dual_rotor_oct::fmi::variables::{
    index_of, Causality, Start, VarType, VariableInfo, GUID, LOG_CATEGORIES, VARIABLES,
};
use libc::{c_char, c_int, size_t};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::ptr;

/// An instance under test and what a refused call must leave as it was.
struct Target {
    name: String,
    inst: Fmi2Component,
    /// Whether the instance's state allows fmi2GetReal.
    readable: bool,
}

struct Snapshot {
    fingerprint: Fingerprint,
    /// The log categories, which live outside the FMU state.
    categories: Vec<bool>,
}

impl Target {
    fn new(name: &str, state: State) -> Target {
        let inst = instantiate(name);
        match state {
            State::Instantiated => {}
            State::InitializationMode => {
                set_cheap(inst);
                enter_initialization(inst);
            }
            State::StepComplete => start(inst),
            _ => unreachable!(),
        }
        expect_quiet(name);
        Target {
            name: name.to_string(),
            inst,
            readable: state != State::Instantiated,
        }
    }

    /// See `Fingerprint` for why before and after differ.
    fn snapshot(&self, after: bool) -> Snapshot {
        let logger = unsafe { &(*(self.inst as *const Instance)).logger };
        let fingerprint = if after {
            Fingerprint::after(self.inst, self.readable)
        } else {
            Fingerprint::before(self.inst, self.readable)
        };
        Snapshot {
            fingerprint,
            categories: LOG_CATEGORIES
                .iter()
                .map(|c| logger.is_enabled(c))
                .collect(),
        }
    }
}

impl Drop for Target {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.inst) };
    }
}

/// Cases run and counted per class.
struct Battery {
    test: &'static str,
    counts: BTreeMap<&'static str, usize>,
}

impl Battery {
    fn new(test: &'static str) -> Self {
        Battery {
            test,
            counts: BTreeMap::new(),
        }
    }

    /// One case on `target`: `call` must return `want`, log (unless fmi2OK) exactly one
    /// message of that status carrying the instance name and every one of `words`, and
    /// change nothing.
    #[track_caller]
    fn case(
        &mut self,
        class: &'static str,
        target: &Target,
        want: Status,
        words: &[&str],
        call: impl FnOnce() -> c_int,
    ) {
        expect_quiet(&target.name);
        let before = target.snapshot(false);
        let got = status(call());
        let messages = take_log(&target.name);
        let what = format!("{class} {words:?}");
        assert_eq!(got, want, "{what}: {messages:#?}");
        let loud: Vec<_> = messages
            .iter()
            .filter(|m| m.status != Status::Ok as c_int)
            .collect();
        if want == Status::Ok {
            assert!(loud.is_empty(), "{what} logged {loud:#?}");
        } else {
            assert_eq!(loud.len(), 1, "{what}: one message: {loud:#?}");
            let m = loud[0];
            assert_eq!(m.status, want as c_int, "{what}: {m:?}");
            assert!(
                m.text.starts_with(&format!("[{}] fmi2", target.name))
                    && words.iter().all(|w| m.text.contains(w)),
                "{what}: {:?} lacks the instance, the function or a word",
                m.text
            );
        }
        let after = target.snapshot(true);
        before
            .fingerprint
            .assert_unchanged(&after.fingerprint, &what);
        assert_eq!(
            before.categories, after.categories,
            "{what}: log categories"
        );
        self.count(class);
    }

    fn count(&mut self, class: &'static str) {
        *self.counts.entry(class).or_default() += 1;
    }

    fn report(&self) {
        let total: usize = self.counts.values().sum();
        let lines: Vec<String> = self
            .counts
            .iter()
            .map(|(class, n)| format!("  {class}: {n}"))
            .collect();
        eprintln!("{}: {total} cases\n{}", self.test, lines.join("\n"));
    }
}

fn settable(v: &VariableInfo) -> bool {
    matches!(v.causality, Causality::Input | Causality::Parameter)
}

fn vr_text(v: &VariableInfo) -> String {
    format!("vr {}", v.vr)
}

/// Every Real input and parameter: NaN, ±Inf, the neighbours of its range, ±1e308.
#[test]
fn real_values() {
    let mut b = Battery::new("real_values");
    let init = Target::new("reals in initialization", State::InitializationMode);
    let step = Target::new("reals after a step", State::StepComplete);
    for v in VARIABLES
        .iter()
        .filter(|v| v.ty == VarType::Real && settable(v))
    {
        let mut bad = vec![
            (f64::NAN, "not a finite number"),
            (f64::INFINITY, "not a finite number"),
            (f64::NEG_INFINITY, "not a finite number"),
        ];
        for x in [v.min.next_down(), v.max.next_up(), -1e308, 1e308] {
            if x.is_finite() && !(v.min..=v.max).contains(&x) {
                bad.push((x, "outside"));
            }
        }
        let targets: &[&Target] = if v.causality == Causality::Input {
            &[&init, &step]
        } else {
            // Fixed parameters cannot be set after initialization at all.
            &[&init]
        };
        for t in targets {
            for &(x, reason) in &bad {
                let class = if x.is_finite() {
                    "Real out of range"
                } else {
                    "Real not finite"
                };
                b.case(
                    class,
                    t,
                    Status::Error,
                    &[v.name, &vr_text(v), reason],
                    || unsafe { fmi2SetReal(t.inst, &v.vr, 1, &x) },
                );
            }
        }
    }
    b.report();
}

/// Every Integer parameter: just outside its range and the extremes of fmi2Integer, where
/// they are outside.
#[test]
fn integer_values() {
    let mut b = Battery::new("integer_values");
    let t = Target::new("integers", State::InitializationMode);
    for v in VARIABLES
        .iter()
        .filter(|v| v.ty == VarType::Integer && settable(v))
    {
        let mut bad: Vec<i64> = vec![v.min as i64 - 1, v.max as i64 + 1];
        bad.extend([i32::MIN as i64, i32::MAX as i64]);
        bad.sort();
        bad.dedup();
        for x in bad {
            let Ok(x) = i32::try_from(x) else { continue };
            if (v.min..=v.max).contains(&(x as f64)) {
                continue;
            }
            b.case(
                "Integer out of range",
                &t,
                Status::Error,
                &[v.name, &vr_text(v), "outside"],
                || unsafe { fmi2SetInteger(t.inst, &v.vr, 1, &x) },
            );
        }
    }
    b.report();
}

/// Every Boolean parameter: fmi2Boolean values other than fmi2True (1) and fmi2False (0).
#[test]
fn boolean_values() {
    let mut b = Battery::new("boolean_values");
    let t = Target::new("booleans", State::InitializationMode);
    for v in VARIABLES
        .iter()
        .filter(|v| v.ty == VarType::Boolean && settable(v))
    {
        for x in [2, -1, i32::MIN, i32::MAX] {
            b.case(
                "Boolean neither true nor false",
                &t,
                Status::Error,
                &[v.name, &vr_text(v), "neither true (1) nor false (0)"],
                || unsafe { fmi2SetBoolean(t.inst, &v.vr, 1, &x) },
            );
        }
        // The two valid values are taken.
        for x in [FMI2_TRUE, FMI2_FALSE] {
            ok(unsafe { fmi2SetBoolean(t.inst, &v.vr, 1, &x) });
            let mut back = -7;
            ok(unsafe { fmi2GetBoolean(t.inst, &v.vr, 1, &mut back) });
            assert_eq!(back, x);
        }
    }
    // Back at the start values, so that later cases see the instance as it was built.
    let eq = vr_of("start_at_equilibrium");
    ok(unsafe { fmi2SetBoolean(t.inst, &eq, 1, &FMI2_TRUE) });
    b.report();
}

const TYPES: [VarType; 4] = [
    VarType::Real,
    VarType::Integer,
    VarType::Boolean,
    VarType::String,
];

/// fmi2Get<ty> of `vrs`.
unsafe fn get(c: Fmi2Component, ty: VarType, vrs: *const u32, n: size_t, out: bool) -> c_int {
    let mut reals = [0.0; 8];
    let mut ints = [0; 8];
    let mut strings = [ptr::null(); 8];
    assert!(n <= 8);
    match ty {
        VarType::Real => fmi2GetReal(c, vrs, n, out_ptr(&mut reals, out)),
        VarType::Integer => fmi2GetInteger(c, vrs, n, out_ptr(&mut ints, out)),
        VarType::Boolean => fmi2GetBoolean(c, vrs, n, out_ptr(&mut ints, out)),
        VarType::String => fmi2GetString(c, vrs, n, out_ptr(&mut strings, out)),
    }
}

fn out_ptr<T>(buffer: &mut [T], present: bool) -> *mut T {
    if present {
        buffer.as_mut_ptr()
    } else {
        ptr::null_mut()
    }
}

/// A variable's start value as the FMU stores it (src/fmi/values.rs): NaN for none.
fn start_value(v: &VariableInfo) -> f64 {
    match v.start {
        Start::Real(x) => x,
        Start::Integer(i) => i as f64,
        Start::Boolean(b) => b as i32 as f64,
        Start::None | Start::String(_) => f64::NAN,
    }
}

/// fmi2Set<ty> of `vrs` to each variable's current value (or, for String, to "").
unsafe fn set(c: Fmi2Component, ty: VarType, vrs: *const u32, n: size_t, values: bool) -> c_int {
    let mut reals = [0.0; 8];
    let mut ints = [0; 8];
    assert!(n <= 8);
    if !vrs.is_null() {
        for k in 0..n {
            let Some(i) = index_of(*vrs.add(k)) else {
                continue;
            };
            let x = start_value(&VARIABLES[i]);
            reals[k] = x;
            // NaN (an output's start) becomes 0, which is valid for every Integer.
            ints[k] = x as i32;
        }
    }
    let strings = [c"".as_ptr(); 8];
    match ty {
        VarType::Real => fmi2SetReal(c, vrs, n, in_ptr(&reals, values)),
        VarType::Integer => fmi2SetInteger(c, vrs, n, in_ptr(&ints, values)),
        VarType::Boolean => fmi2SetBoolean(c, vrs, n, in_ptr(&ints, values)),
        VarType::String => fmi2SetString(c, vrs, n, in_ptr(&strings, values)),
    }
}

fn in_ptr<T>(buffer: &[T], present: bool) -> *const T {
    if present {
        buffer.as_ptr()
    } else {
        ptr::null()
    }
}

/// Value references that name no variable: a gap in the table, one past its end, the largest.
fn unknown_vrs() -> Vec<u32> {
    let gap = (0..).find(|&r| index_of(r).is_none()).unwrap();
    let last = VARIABLES.iter().map(|v| v.vr).max().unwrap();
    vec![gap, last + 1, u32::MAX]
}

/// A variable of each type to mix with bad references; for Set, one settable in the state.
fn sample(ty: VarType) -> Option<u32> {
    match ty {
        VarType::Real => Some(vr_of("flow_speed")),
        VarType::Integer => Some(vr_of("cable_segments")),
        VarType::Boolean => Some(vr_of("depth_control")),
        VarType::String => None,
    }
}

/// fmi2Get<ty> of `vrs`, asserting that every place got what a read of it alone gives.
unsafe fn get_each_checked(c: Fmi2Component, ty: VarType, vrs: &[u32]) -> c_int {
    let n = vrs.len();
    let mut reals = vec![0.0; n];
    let mut ints = vec![-7; n];
    let status = match ty {
        VarType::Real => fmi2GetReal(c, vrs.as_ptr(), n, reals.as_mut_ptr()),
        VarType::Integer => fmi2GetInteger(c, vrs.as_ptr(), n, ints.as_mut_ptr()),
        VarType::Boolean => fmi2GetBoolean(c, vrs.as_ptr(), n, ints.as_mut_ptr()),
        VarType::String => unreachable!("no String variables"),
    };
    for (k, vr) in vrs.iter().enumerate() {
        let mut x = 0.0;
        let mut i = -7;
        match ty {
            VarType::Real => ok(fmi2GetReal(c, vr, 1, &mut x)),
            VarType::Integer => ok(fmi2GetInteger(c, vr, 1, &mut i)),
            _ => ok(fmi2GetBoolean(c, vr, 1, &mut i)),
        }
        assert_eq!(reals[k].to_bits(), x.to_bits(), "vr {vr} at place {k}");
        assert_eq!(ints[k], i, "vr {vr} at place {k}");
    }
    status
}

/// Unknown value references on Get and Set of every type, alone and after a good one.
#[test]
fn unknown_value_references() {
    let mut b = Battery::new("unknown_value_references");
    // Initialization mode: every variable readable and settable.
    let t = Target::new("unknown vrs", State::InitializationMode);
    for ty in TYPES {
        for bad in unknown_vrs() {
            let text = format!("unknown value reference {bad}");
            let mut lists = vec![vec![bad]];
            if let Some(good) = sample(ty) {
                // The good one first: Set is all or none, Get fills nothing in vain.
                lists.push(vec![good, bad]);
            }
            for vrs in lists {
                let n = vrs.len();
                b.case("unknown vr, Get", &t, Status::Error, &[&text], || unsafe {
                    get(t.inst, ty, vrs.as_ptr(), n, true)
                });
                b.case("unknown vr, Set", &t, Status::Error, &[&text], || unsafe {
                    set(t.inst, ty, vrs.as_ptr(), n, true)
                });
            }
        }
    }
    b.report();
}

/// Every variable through the Get and Set of every other type.
#[test]
fn wrong_types() {
    let mut b = Battery::new("wrong_types");
    let t = Target::new("wrong types", State::InitializationMode);
    for v in VARIABLES {
        for ty in TYPES.into_iter().filter(|&ty| ty != v.ty) {
            let text = format!("value reference {} ({}) is a {:?}", v.vr, v.name, v.ty);
            b.case("wrong type, Get", &t, Status::Error, &[&text], || unsafe {
                get(t.inst, ty, &v.vr, 1, true)
            });
            b.case("wrong type, Set", &t, Status::Error, &[&text], || unsafe {
                set(t.inst, ty, &v.vr, 1, true)
            });
        }
    }
    b.report();
}

/// A reference twice in one call: Set refuses (which value is meant?); Get answers both
/// places with fmi2Warning (the standard does not forbid it, but the master probably has a
/// bug).
#[test]
fn duplicate_value_references() {
    let mut b = Battery::new("duplicate_value_references");
    for (state, name) in [
        (State::InitializationMode, "twice in initialization"),
        (State::StepComplete, "twice after a step"),
    ] {
        let t = Target::new(name, state);
        let outputs: Vec<u32> = ["depth", "x", "power"].map(vr_of).to_vec();
        let gets: [(VarType, Vec<u32>); 4] = [
            (VarType::Real, vec![outputs[0], outputs[1], outputs[0]]),
            (VarType::Real, vec![outputs[2], outputs[2]]),
            (
                VarType::Integer,
                ["cable_segments", "blade_elements", "cable_segments"]
                    .map(vr_of)
                    .to_vec(),
            ),
            (
                VarType::Boolean,
                ["depth_control", "depth_control"].map(vr_of).to_vec(),
            ),
        ];
        for (ty, vrs) in &gets {
            let twice = vrs[vrs.len() - 1];
            let text = format!("value reference {twice} (");
            b.case(
                "duplicate vr, Get",
                &t,
                Status::Warning,
                &[&text, "more than once"],
                || unsafe { get_each_checked(t.inst, *ty, vrs) },
            );
        }
        let mut sets: Vec<(VarType, Vec<u32>)> = vec![
            (
                VarType::Real,
                ["flow_speed", "flow_speed"].map(vr_of).to_vec(),
            ),
            (
                VarType::Real,
                ["fill_fore", "flow_speed", "fill_fore"].map(vr_of).to_vec(),
            ),
        ];
        if state == State::InitializationMode {
            // Fixed parameters: settable until initialization ends.
            sets.push((
                VarType::Integer,
                ["blade_elements", "blade_elements"].map(vr_of).to_vec(),
            ));
            sets.push((
                VarType::Boolean,
                ["depth_control", "depth_control"].map(vr_of).to_vec(),
            ));
            sets.push((VarType::Real, ["kp", "ki", "kp"].map(vr_of).to_vec()));
        }
        for (ty, vrs) in &sets {
            let twice = vrs[vrs.len() - 1];
            let text = format!("value reference {twice} (");
            b.case(
                "duplicate vr, Set",
                &t,
                Status::Error,
                &[&text, "appears twice"],
                || unsafe { set(t.inst, *ty, vrs.as_ptr(), vrs.len(), true) },
            );
        }
    }
    b.report();
}

/// nvr = 0 is a valid request for nothing, with or without arrays: fmi2OK, nothing changed.
/// nvr > 0 with a null array is refused, naming the array.
#[test]
fn empty_and_null_arrays() {
    let mut b = Battery::new("empty_and_null_arrays");
    // The simulation is built at the first read of an output (in the first snapshot); an
    // empty Set must leave it valid.
    let init = Target::new("arrays in initialization", State::InitializationMode);
    let step = Target::new("arrays after a step", State::StepComplete);
    for t in [&init, &step] {
        for ty in TYPES {
            let vr = sample(ty).unwrap_or(vr_of("depth"));
            for present in [true, false] {
                let vrs = if present {
                    &vr as *const u32
                } else {
                    ptr::null()
                };
                b.case("nvr = 0, Get", t, Status::Ok, &[], || unsafe {
                    get(t.inst, ty, vrs, 0, present)
                });
                b.case("nvr = 0, Set", t, Status::Ok, &[], || unsafe {
                    set(t.inst, ty, vrs, 0, present)
                });
            }
            b.case(
                "null vr[], Get",
                t,
                Status::Error,
                &["vr[]", "null"],
                || unsafe { get(t.inst, ty, ptr::null(), 1, true) },
            );
            b.case(
                "null vr[], Set",
                t,
                Status::Error,
                &["vr[]", "null"],
                || unsafe { set(t.inst, ty, ptr::null(), 1, true) },
            );
            b.case(
                "null value[], Get",
                t,
                Status::Error,
                &["value[]", "null"],
                || unsafe { get(t.inst, ty, &vr, 1, false) },
            );
            b.case(
                "null value[], Set",
                t,
                Status::Error,
                &["value[]", "null"],
                || unsafe { set(t.inst, ty, &vr, 1, false) },
            );
        }
    }
    b.report();
}

/// fmi2GetString and fmi2SetString of every other reference; `design_file` and
/// `current_profile_file`, the Strings, read back and, fixed parameters, cannot be set after
/// initialization.
#[test]
fn strings_of_any_reference() {
    let mut b = Battery::new("strings_of_any_reference");
    let t = Target::new("strings", State::StepComplete);
    use dual_rotor_oct::fmi::variables::vr::{CURRENT_PROFILE_FILE, DESIGN_FILE};
    for (name, get_class, set_class, vr) in [
        (
            "design_file",
            "fmi2GetString design_file",
            "fmi2SetString design_file",
            DESIGN_FILE,
        ),
        (
            "current_profile_file",
            "fmi2GetString current_profile_file",
            "fmi2SetString current_profile_file",
            CURRENT_PROFILE_FILE,
        ),
    ] {
        b.case(get_class, &t, Status::Ok, &[], || unsafe {
            get(t.inst, VarType::String, &vr, 1, true)
        });
        b.case(
            set_class,
            &t,
            Status::Error,
            &[name, "fixed parameter", "after initialization"],
            || unsafe { set(t.inst, VarType::String, &vr, 1, true) },
        );
    }
    let known = VARIABLES
        .iter()
        .filter(|v| v.ty != VarType::String)
        .map(|v| (v.vr, format!("({}) is a", v.name)));
    let unknown = unknown_vrs()
        .into_iter()
        .map(|r| (r, format!("unknown value reference {r}")));
    for (vr, text) in known.chain(unknown) {
        b.case("fmi2GetString", &t, Status::Error, &[&text], || unsafe {
            get(t.inst, VarType::String, &vr, 1, true)
        });
        b.case("fmi2SetString", &t, Status::Error, &[&text], || unsafe {
            set(t.inst, VarType::String, &vr, 1, true)
        });
    }
    b.report();
}

/// fmi2Instantiate with bad strings and arguments: no instance, and an fmi2Error under the
/// instance name (as far as it can be read) that says what is wrong; a bad resource location
/// only earns a warning, since the model reads no resources.
#[test]
fn instantiate_arguments() {
    let mut b = Battery::new("instantiate_arguments");
    let guid = c(GUID);
    let long_name = "n".repeat(100_000);
    let not_utf8: &[u8] = b"bad \xff\xfe name\0";
    let functions = callbacks();
    type Args = (*const c_char, c_int, *const c_char, *const c_char);
    let instantiate_with = |(name, kind, guid, resources): Args| unsafe {
        fmi2Instantiate(
            name, kind, guid, resources, &functions, FMI2_FALSE, FMI2_FALSE,
        )
    };
    let res = RESOURCES.as_ptr();
    let long_guid = c(&"g".repeat(100_000));
    // (case, logged under, arguments, words)
    let refused: Vec<(&'static str, String, Args, Vec<&str>)> = vec![
        (
            "instanceName null",
            String::new(),
            (ptr::null(), FMI2_COSIMULATION, guid.as_ptr(), res),
            vec!["instanceName", "null"],
        ),
        (
            "instanceName empty",
            String::new(),
            (c"".as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), res),
            vec!["instanceName", "empty"],
        ),
        (
            "instanceName not UTF-8",
            String::from_utf8_lossy(&not_utf8[..not_utf8.len() - 1]).into_owned(),
            (
                not_utf8.as_ptr() as *const c_char,
                FMI2_COSIMULATION,
                guid.as_ptr(),
                res,
            ),
            vec!["instanceName", "not UTF-8"],
        ),
        (
            "GUID null",
            "guid null".into(),
            (c"guid null".as_ptr(), FMI2_COSIMULATION, ptr::null(), res),
            vec!["GUID", "null"],
        ),
        (
            "GUID not UTF-8",
            "guid bytes".into(),
            (
                c"guid bytes".as_ptr(),
                FMI2_COSIMULATION,
                not_utf8.as_ptr() as *const c_char,
                res,
            ),
            vec!["GUID", "not UTF-8"],
        ),
        (
            "GUID wrong",
            "guid wrong".into(),
            (
                c"guid wrong".as_ptr(),
                FMI2_COSIMULATION,
                c"{123}".as_ptr(),
                res,
            ),
            vec!["GUID \"{123}\"", "does not match"],
        ),
        (
            "GUID 100 kB",
            "guid long".into(),
            (
                c"guid long".as_ptr(),
                FMI2_COSIMULATION,
                long_guid.as_ptr(),
                res,
            ),
            vec!["GUID \"ggg", "(100000 bytes)", "does not match"],
        ),
        (
            "fmuType Model Exchange",
            "model exchange".into(),
            (c"model exchange".as_ptr(), 0, guid.as_ptr(), res),
            vec!["Co-Simulation only"],
        ),
    ];
    for (case, logged, args, words) in refused {
        let inst = instantiate_with(args);
        assert!(inst.is_null(), "{case}: instantiated");
        let messages = take_log(&logged);
        assert_eq!(messages.len(), 1, "{case}: {messages:#?}");
        let m = &messages[0];
        assert_eq!(m.status, Status::Error as c_int);
        assert!(
            m.text.starts_with(&format!("[{logged}] fmi2Instantiate: "))
                && words.iter().all(|w| m.text.contains(w)),
            "{case}: {:?}",
            m.text
        );
        // A long argument is cut in the message, not repeated in full.
        assert!(
            m.text.len() < 1000,
            "{case}: a {} byte message",
            m.text.len()
        );
        b.count("refused: no instance");
    }
    // No callbacks, or no logger: nothing to report to, so just no instance.
    let none = unsafe {
        fmi2Instantiate(
            c"x".as_ptr(),
            FMI2_COSIMULATION,
            guid.as_ptr(),
            res,
            ptr::null(),
            0,
            0,
        )
    };
    assert!(none.is_null());
    let mut silent = callbacks();
    silent.logger = None;
    let none = unsafe {
        fmi2Instantiate(
            c"x".as_ptr(),
            FMI2_COSIMULATION,
            guid.as_ptr(),
            res,
            &silent,
            0,
            0,
        )
    };
    assert!(none.is_null());
    b.count("refused: no instance");
    b.count("refused: no instance");

    // A resource location the FMU cannot use: an instance all the same, and a warning.
    let locations: [(&str, *const c_char, &[&str]); 3] = [
        ("resources null", ptr::null(), &["resourceLocation", "null"]),
        (
            "resources not UTF-8",
            not_utf8.as_ptr() as *const c_char,
            &["resourceLocation", "not UTF-8"],
        ),
        (
            "resources not a URI",
            c"C:\\fmu\\resources".as_ptr(),
            &["resourceLocation", "not a file URI"],
        ),
    ];
    for (case, location, words) in locations {
        let name = c(case);
        let inst = instantiate_with((name.as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), location));
        assert!(!inst.is_null(), "{case}: no instance");
        let messages = expect_logged(case, Status::Warning, words);
        assert_eq!(messages.len(), 1, "{case}: {messages:#?}");
        // And it works.
        start(inst);
        expect_quiet(case);
        unsafe { fmi2FreeInstance(inst) };
        b.count("warning: instance made");
    }

    // A 100 kB name is a name: the instance works and reports under all of it.
    let name = c(&long_name);
    let inst = instantiate_with((name.as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), res));
    assert!(!inst.is_null());
    assert_eq!(
        status(unsafe { fmi2DoStep(inst, 0.0, 1.0, FMI2_TRUE) }),
        Status::Error
    );
    expect_logged(
        &long_name,
        Status::Error,
        &["fmi2DoStep", "illegal call sequence"],
    );
    start(inst);
    unsafe { fmi2FreeInstance(inst) };
    b.count("accepted: 100 kB instanceName");
    b.report();
}

/// fmi2SetDebugLogging with category names it must refuse: all are checked before any takes
/// effect, so a refused call turns nothing on or off.
#[test]
fn log_categories() {
    let mut b = Battery::new("log_categories");
    let t = Target::new("categories", State::StepComplete);
    let long = c(&"c".repeat(100_000));
    let not_utf8: &[u8] = b"log\xffCalls\0";
    let bad: [(&str, Vec<*const c_char>, &[&str]); 6] = [
        (
            "empty",
            vec![c"".as_ptr()],
            &["categories[0] \"\"", "not a log category"],
        ),
        (
            "100 kB",
            vec![long.as_ptr()],
            &[
                "categories[0] \"ccc",
                "(100000 bytes)",
                "not a log category",
            ],
        ),
        (
            "not UTF-8",
            vec![not_utf8.as_ptr() as *const c_char],
            &["categories[0]", "not UTF-8"],
        ),
        ("null entry", vec![ptr::null()], &["categories[0]", "null"]),
        (
            "unknown",
            vec![c"logEverything".as_ptr()],
            &["categories[0] \"logEverything\"", "not a log category"],
        ),
        // A good name first: it must not take effect either.
        (
            "good then bad",
            vec![c"logCalls".as_ptr(), c"nope".as_ptr()],
            &["categories[1] \"nope\""],
        ),
    ];
    for (_, categories, words) in &bad {
        for on in [FMI2_TRUE, FMI2_FALSE] {
            b.case("bad category", &t, Status::Error, words, || unsafe {
                fmi2SetDebugLogging(t.inst, on, categories.len(), categories.as_ptr())
            });
        }
    }
    b.case(
        "null categories[]",
        &t,
        Status::Error,
        &["categories", "null"],
        || unsafe { fmi2SetDebugLogging(t.inst, FMI2_TRUE, 2, ptr::null()) },
    );
    // With logCalls still off, a successful call logs nothing.
    let mut x = 0.0;
    let depth = vr_of("depth");
    ok(unsafe { fmi2GetReal(t.inst, &depth, 1, &mut x) });
    assert!(take_log(&t.name).is_empty());
    b.report();
}

/// fmi2DoStep with step sizes and communication points it must refuse, steps past stopTime,
/// and a step after an error.
#[test]
fn steps() {
    let mut b = Battery::new("steps");
    let t = Target::new("steps", State::StepComplete);
    let now = 0.1;
    let sizes = [
        0.0,
        -0.0,
        -0.1,
        -1e30,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e30,
        MAX_STEP.next_up(),
        f64::MAX,
    ];
    for h in sizes {
        b.case(
            "communicationStepSize",
            &t,
            Status::Error,
            &["communicationStepSize"],
            || unsafe { fmi2DoStep(t.inst, now, h, FMI2_TRUE) },
        );
    }
    for point in [
        0.0,
        now + 0.1,
        now - 1e-6,
        -now,
        1e30,
        f64::NAN,
        f64::INFINITY,
    ] {
        b.case(
            "currentCommunicationPoint",
            &t,
            Status::Error,
            &["currentCommunicationPoint", "instance time"],
            || unsafe { fmi2DoStep(t.inst, point, 0.1, FMI2_TRUE) },
        );
    }
    // Within rounding of the instance time is the instance time.
    ok(unsafe { fmi2DoStep(t.inst, now * (1.0 + 1e-12), 0.1, FMI2_TRUE) });

    // With stopTime 1 s: up to it (and within rounding of it) yes, past it no.
    let mut s = Target::new("stop time", State::Instantiated);
    set_cheap(s.inst);
    unsafe {
        ok(fmi2SetupExperiment(
            s.inst, FMI2_FALSE, 0.0, 0.0, FMI2_TRUE, 1.0,
        ));
        ok(fmi2EnterInitializationMode(s.inst));
        ok(fmi2ExitInitializationMode(s.inst));
    }
    s.readable = true;
    for (from, h) in [(0.0, 1.5), (0.0, 1.0 + 1e-6), (0.0, MAX_STEP)] {
        b.case(
            "past stopTime",
            &s,
            Status::Error,
            &["stopTime 1 s"],
            || unsafe { fmi2DoStep(s.inst, from, h, FMI2_TRUE) },
        );
    }
    ok(unsafe { fmi2DoStep(s.inst, 0.0, 0.5, FMI2_TRUE) });
    // FMPy takes times within a relative 1e-9 as equal, so it may step to just past stopTime.
    ok(unsafe { fmi2DoStep(s.inst, 0.5, 0.5 * (1.0 + 1e-9), FMI2_TRUE) });
    let end = 0.5 + 0.5 * (1.0 + 1e-9);
    b.case(
        "past stopTime",
        &s,
        Status::Error,
        &["stopTime 1 s"],
        || unsafe { fmi2DoStep(s.inst, end, 0.1, FMI2_TRUE) },
    );

    // After the turbine reached the seabed the instance is in the Error state.
    let mut e = Target::new("after an error", State::Instantiated);
    let failed_at = sink(e.inst);
    e.readable = true;
    expect_logged(&e.name, Status::Error, &["fmi2DoStep", "seabed"]);
    for h in [0.1, 1.0] {
        b.case(
            "step after an error",
            &e,
            Status::Error,
            &["fmi2DoStep", "Error"],
            || unsafe { fmi2DoStep(e.inst, failed_at, h, FMI2_TRUE) },
        );
    }
    b.report();
}

/// fmi2SetupExperiment with times it must refuse.
#[test]
fn setup_experiment() {
    let mut b = Battery::new("setup_experiment");
    let t = Target::new("setup", State::Instantiated);
    for start in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        b.case("startTime", &t, Status::Error, &["startTime"], || unsafe {
            fmi2SetupExperiment(t.inst, FMI2_FALSE, 0.0, start, FMI2_FALSE, 0.0)
        });
    }
    for stop in [f64::NAN, f64::INFINITY, -1.0, 5.0f64.next_down()] {
        b.case("stopTime", &t, Status::Error, &["stopTime"], || unsafe {
            fmi2SetupExperiment(t.inst, FMI2_FALSE, 0.0, 5.0, FMI2_TRUE, stop)
        });
    }
    b.report();
}

/// The FMU-state functions with null pointers, wrong sizes and blobs that are no state of
/// this FMU, including well-formed ones (their digest resealed) that no instance could have
/// saved.
#[test]
fn fmu_states() {
    let mut b = Battery::new("fmu_states");
    let t = Target::new("fmu states", State::StepComplete);
    let c = t.inst;
    let blob = serialized(c);
    let mut state: Fmi2FmuState = ptr::null_mut();
    ok(unsafe { fmi2GetFMUstate(c, &mut state) });
    let n = blob.len();
    let bytes = |b: &[u8]| b.as_ptr() as *const Fmi2Byte;
    unsafe {
        b.case(
            "null pointer",
            &t,
            Status::Error,
            &["FMUstate", "null"],
            || fmi2GetFMUstate(c, ptr::null_mut()),
        );
        b.case(
            "null pointer",
            &t,
            Status::Error,
            &["FMUstate", "null"],
            || fmi2SetFMUstate(c, ptr::null_mut()),
        );
        b.case(
            "null pointer",
            &t,
            Status::Error,
            &["FMUstate", "null"],
            || fmi2FreeFMUstate(c, ptr::null_mut()),
        );
        let mut size = 0;
        b.case("null pointer", &t, Status::Error, &["null"], || {
            fmi2SerializedFMUstateSize(c, ptr::null_mut(), &mut size)
        });
        b.case("null pointer", &t, Status::Error, &["null"], || {
            fmi2SerializedFMUstateSize(c, state, ptr::null_mut())
        });
        let mut out = vec![0u8; n + 1];
        b.case(
            "null pointer",
            &t,
            Status::Error,
            &["FMUstate", "null"],
            || fmi2SerializeFMUstate(c, ptr::null_mut(), out.as_mut_ptr() as *mut Fmi2Byte, n),
        );
        b.case(
            "null pointer",
            &t,
            Status::Error,
            &["serializedState", "null"],
            || fmi2SerializeFMUstate(c, state, ptr::null_mut(), n),
        );
        for size in [0, n - 1, n + 1] {
            b.case(
                "wrong buffer size",
                &t,
                Status::Error,
                &["buffer", "bytes"],
                || fmi2SerializeFMUstate(c, state, out.as_mut_ptr() as *mut Fmi2Byte, size),
            );
        }
        let mut fresh: Fmi2FmuState = ptr::null_mut();
        b.case(
            "null pointer",
            &t,
            Status::Error,
            &["FMUstate", "null"],
            || fmi2DeSerializeFMUstate(c, bytes(&blob), n, ptr::null_mut()),
        );
        b.case(
            "null pointer",
            &t,
            Status::Error,
            &["serializedState", "null"],
            || fmi2DeSerializeFMUstate(c, ptr::null(), n, &mut fresh),
        );
        // Blobs no instance saved: the checks of src/fmi/snapshot.rs, through the C API.
        let mut flipped = blob.clone();
        flipped[n / 2] ^= 1;
        let mut longer = blob.clone();
        longer.push(0);
        let corrupt: [(&str, &[u8]); 5] = [
            ("empty", &[]),
            ("truncated", &blob[..n - 1]),
            ("a bit flipped", &flipped),
            ("a byte appended", &longer),
            (
                "foreign",
                b"<fmiModelDescription/> is no FMU state at all, but it is long enough",
            ),
        ];
        for (_, damaged) in corrupt {
            b.case("damaged blob", &t, Status::Error, &["FMU state"], || {
                fmi2DeSerializeFMUstate(c, bytes(damaged), damaged.len(), &mut fresh)
            });
            assert!(fresh.is_null());
        }
        // Well-formed blobs of states no instance can be in when fmi2GetFMUstate is called,
        // or that contradict themselves: restoring one would leave an instance that panics
        // at its next step or accepts no call.
        let mut inconsistent = Vec::new();
        for s in [State::Fatal, State::StepInProgress] {
            let mut core = Core::new();
            core.state = s;
            inconsistent.push((
                format!("{s:?}"),
                snapshot::Snapshot::of(&core).serialize().unwrap(),
            ));
        }
        for s in [
            State::StepComplete,
            State::Terminated,
            State::Error,
            State::StepFailed,
        ] {
            let mut core = Core::new();
            core.state = s;
            inconsistent.push((
                format!("{s:?} without a simulation"),
                snapshot::Snapshot::of(&core).serialize().unwrap(),
            ));
        }
        // And one with fewer values than the table has rows.
        let mut short = Forged::new();
        short.values.pop();
        inconsistent.push(("a value short".into(), short.seal(&blob)));
        // And input derivatives no fmi2SetRealInputDerivatives can set: of an output, a
        // parameter, an unknown reference, twice, not finite, or 0 (which a state leaves out).
        let flow = vr_of("flow_speed");
        for derivatives in [
            vec![(vr_of("depth"), 0.1)],
            vec![(vr_of("solver_step"), 0.1)],
            vec![(unknown_vrs()[0], 0.1)],
            vec![(flow, 0.1), (flow, 0.2)],
            vec![(flow, f64::NAN)],
            vec![(flow, f64::INFINITY)],
            vec![(flow, 0.0)],
        ] {
            let mut forged = Forged::new();
            let what = format!("input derivatives {derivatives:?}");
            forged.input_derivatives = derivatives;
            inconsistent.push((what, forged.seal(&blob)));
        }
        // And a design file name no fmi2SetString can give, which fmi2GetString could not hand out.
        let mut nul = Forged::new();
        nul.design_file = "seed\0.toml".into();
        inconsistent.push(("a NUL in design_file".into(), nul.seal(&blob)));
        let mut nul = Forged::new();
        nul.current_profile_file = "day\0.csv".into();
        inconsistent.push(("a NUL in current_profile_file".into(), nul.seal(&blob)));
        for (what, forged) in &inconsistent {
            b.case(
                "inconsistent blob",
                &t,
                Status::Error,
                &["FMU state"],
                || fmi2DeSerializeFMUstate(c, bytes(forged), forged.len(), &mut fresh),
            );
            assert!(fresh.is_null(), "{what} was accepted");
        }
        ok(fmi2FreeFMUstate(c, &mut state));
    }
    b.report();
}

/// The payload layout of src/fmi/snapshot.rs's Snapshot, to forge what a Snapshot itself
/// cannot hold.
#[derive(Serialize)]
struct Forged {
    state: State,
    values: Vec<f64>,
    input_derivatives: Vec<(u32, f64)>,
    design_file: String,
    current_profile_file: String,
    start_time: f64,
    stop_time: Option<f64>,
    simulation: Option<()>,
    start_warning: Option<String>,
}

impl Forged {
    /// What the snapshot of Core::new() holds; `forged_layout_is_the_snapshots` checks the two
    /// agree.
    fn new() -> Self {
        Forged {
            state: State::Instantiated,
            values: VARIABLES.iter().map(start_value).collect(),
            input_derivatives: Vec::new(),
            design_file: String::new(),
            current_profile_file: String::new(),
            start_time: 0.0,
            stop_time: None,
            simulation: None,
            start_warning: None,
        }
    }

    /// A blob with this payload: the header of `real` (magic, version, GUID), the payload
    /// length, the payload, and the SHA-256 of all that.
    fn seal(&self, real: &[u8]) -> Vec<u8> {
        let payload = postcard::to_stdvec(self).unwrap();
        let mut blob = real[..16 + GUID.len()].to_vec();
        blob.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        blob.extend_from_slice(&payload);
        let digest = Sha256::digest(&blob);
        blob.extend_from_slice(&digest);
        blob
    }
}

#[test]
fn forged_layout_is_the_snapshots() {
    let real = snapshot::Snapshot::of(&Core::new()).serialize().unwrap();
    assert_eq!(Forged::new().seal(&real), real);
}

/// The status queries with kinds that have no value of their type, and null pointers.
#[test]
fn status_queries() {
    let mut b = Battery::new("status_queries");
    let t = Target::new("status", State::StepComplete);
    let c = t.inst;
    let mut real = 0.0;
    let mut boolean = 0;
    unsafe {
        for kind in [
            FMI2_DO_STEP_STATUS,
            FMI2_PENDING_STATUS,
            FMI2_TERMINATED,
            -1,
            99,
        ] {
            b.case(
                "fmi2GetRealStatus kind",
                &t,
                Status::Error,
                &["kind"],
                || fmi2GetRealStatus(c, kind, &mut real),
            );
        }
        for kind in [
            FMI2_DO_STEP_STATUS,
            FMI2_PENDING_STATUS,
            FMI2_LAST_SUCCESSFUL_TIME,
            -1,
            99,
        ] {
            b.case(
                "fmi2GetBooleanStatus kind",
                &t,
                Status::Error,
                &["kind"],
                || fmi2GetBooleanStatus(c, kind, &mut boolean),
            );
        }
        b.case("null value", &t, Status::Error, &["value", "null"], || {
            fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, ptr::null_mut())
        });
        b.case("null value", &t, Status::Error, &["value", "null"], || {
            fmi2GetBooleanStatus(c, FMI2_TERMINATED, ptr::null_mut())
        });
    }
    b.report();
}

/// fmi2SetRealInputDerivatives and fmi2GetRealOutputDerivatives with what they must refuse, in
/// each state that allows them: an order other than 1 (FMI 2.0 does not allow 0, and this FMU
/// ramps to first order), a non-finite derivative, an unknown, non-input, non-Real or repeated
/// value reference, null arrays, an output without a derivative; and both outside the states
/// that allow them. A derivative set before is there in every case: the serialized state holds
/// it, so "changes nothing" includes the ramp. A ramp that would take its input outside its
/// range by the step's end refuses the step.
#[test]
fn derivatives() {
    let mut b = Battery::new("derivatives");
    let (flow, depth) = (vr_of("flow_speed"), vr_of("depth"));
    let others = [
        (vr_of("depth"), "is not a continuous input"),
        (vr_of("solver_step"), "is not a continuous input"),
        (vr_of("cable_segments"), "is a Integer, not a Real"),
        (unknown_vrs()[0], "unknown value reference"),
        (flow, "appears twice"),
    ];
    let mut out = [0.0; 2];
    for state in [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
    ] {
        let t = Target::new(&format!("derivatives in {state:?}"), state);
        ok(unsafe { fmi2SetRealInputDerivatives(t.inst, &flow, 1, &1, &0.01) });
        for (order, word) in [
            (0, "order[0] is 0"),
            (2, "order[0] is 2"),
            (-1, "order[0] is -1"),
        ] {
            b.case("order", &t, Status::Error, &[word], || unsafe {
                fmi2SetRealInputDerivatives(t.inst, &flow, 1, &order, &0.02)
            });
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            b.case(
                "non-finite",
                &t,
                Status::Error,
                &["not a finite number"],
                || unsafe { fmi2SetRealInputDerivatives(t.inst, &flow, 1, &1, &x) },
            );
        }
        for (other, word) in others {
            // The good one first: all or none.
            let vrs = [flow, other];
            b.case("value reference", &t, Status::Error, &[word], || unsafe {
                fmi2SetRealInputDerivatives(
                    t.inst,
                    vrs.as_ptr(),
                    2,
                    [1, 1].as_ptr(),
                    [0.02, 0.0].as_ptr(),
                )
            });
        }
        b.case(
            "null arrays",
            &t,
            Status::Error,
            &["order[]", "null"],
            || unsafe { fmi2SetRealInputDerivatives(t.inst, &flow, 1, ptr::null(), &0.02) },
        );
        b.case(
            "null arrays",
            &t,
            Status::Error,
            &["value[]", "null"],
            || unsafe { fmi2SetRealInputDerivatives(t.inst, &flow, 1, &1, ptr::null()) },
        );
        if state == State::StepComplete {
            for (vrs, order, word) in [
                ([depth, depth], 0, "order[1] is 0"),
                ([depth, depth], 2, "maxOutputDerivativeOrder is 1"),
                ([depth, flow], 1, "is not an output"),
                ([depth, vr_of("thrust_1")], 1, "has no output derivative"),
                ([depth, unknown_vrs()[0]], 1, "unknown value reference"),
            ] {
                b.case("output derivative", &t, Status::Error, &[word], || unsafe {
                    fmi2GetRealOutputDerivatives(
                        t.inst,
                        vrs.as_ptr(),
                        2,
                        [1, order].as_ptr(),
                        out.as_mut_ptr(),
                    )
                });
            }
            b.case(
                "null arrays",
                &t,
                Status::Error,
                &["value[]", "null"],
                || unsafe { fmi2GetRealOutputDerivatives(t.inst, &depth, 1, &1, ptr::null_mut()) },
            );
            // fill_fore at 0.5 would pass 1 within the step.
            let fill = vr_of("fill_fore");
            ok(unsafe { fmi2SetRealInputDerivatives(t.inst, &fill, 1, &1, &1.0) });
            b.case(
                "ramp out of range",
                &t,
                Status::Error,
                &["fill_fore", "would ramp"],
                || unsafe { fmi2DoStep(t.inst, 0.1, 1.0, FMI2_TRUE) },
            );
        } else {
            b.case(
                "state",
                &t,
                Status::Error,
                &["illegal call sequence"],
                || unsafe { fmi2GetRealOutputDerivatives(t.inst, &depth, 1, &1, out.as_mut_ptr()) },
            );
        }
    }
    let t = Target::new("derivatives terminated", State::StepComplete);
    ok(unsafe { fmi2Terminate(t.inst) });
    b.case(
        "state",
        &t,
        Status::Error,
        &["illegal call sequence"],
        || unsafe { fmi2SetRealInputDerivatives(t.inst, &flow, 1, &1, &0.01) },
    );
    b.report();
}
