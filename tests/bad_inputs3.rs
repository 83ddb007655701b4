//! The bad-input battery through the FMI 3.0 functions: every settable Float64 and Int32 of
//! the variable table (an array's element through its array) with the values it must refuse,
//! and bad value references (unknown, an array's inner element, time written, wrong type,
//! twice), wrong nValues, null arrays, bad strings, steps, FMU states, log categories and
//! fmi3DoStep's out pointers. Each gets fmi3Error, one error logged for the instance that names
//! the function and the variable or argument, and changes nothing: the serialized FMU state is
//! the same byte for byte.

mod capi3;

use capi3::*;
use dual_rotor_oct::fmi::variables::{
    index_of, vr, Causality, VarType, FMI3_ARRAYS, FMI3_TIME_VR, VARIABLES,
};
use dual_rotor_oct::fmi3::exports::*;
use dual_rotor_oct::fmi3::types::*;
use libc::{c_char, c_int};
use std::ptr;

/// Runs `call` on a fresh instance in `state` and checks that it was refused as it must be.
fn refused(state: St, case: &str, call: impl FnOnce(Fmi3Instance) -> c_int, words: &[&str]) {
    let name = format!("b3-{case}");
    let inst = reach(state, &name);
    let before = serialized(inst);
    assert_eq!(call(inst), ERROR, "{case}");
    let errors: Vec<_> = take_log(&name)
        .into_iter()
        .filter(|(s, _)| *s == ERROR)
        .collect();
    assert_eq!(errors.len(), 1, "{case}: {errors:?}");
    let text = &errors[0].1;
    assert!(
        text.starts_with(&format!("[{name}] fmi3")),
        "{case}: {text}"
    );
    for w in words {
        assert!(text.contains(w), "{case}: {text:?} lacks {w:?}");
    }
    assert_eq!(serialized(inst), before, "{case} changed the FMU state");
    unsafe { fmi3FreeInstance(inst) };
}

/// The FMI 3.0 variable of table row `i`: its value reference, its length, and the element
/// the row is.
fn fmi3_variable(i: usize) -> (u32, usize, usize) {
    let vr = VARIABLES[i].vr;
    match FMI3_ARRAYS
        .iter()
        .find(|&&(first, n)| (first..first + n).contains(&vr))
    {
        Some(&(first, n)) => (first, n as usize, (vr - first) as usize),
        None => (vr, 1, 0),
    }
}

/// The values of the FMI 3.0 variable of row `i` at their starts, with row `i`'s set to `x`.
fn with_value(i: usize, x: f64) -> (u32, Vec<f64>) {
    let (vr, n, k) = fmi3_variable(i);
    let first = index_of(vr).unwrap();
    let mut values: Vec<f64> = (0..n)
        .map(|j| match VARIABLES[first + j].start {
            dual_rotor_oct::fmi::variables::Start::Real(x) => x,
            dual_rotor_oct::fmi::variables::Start::Integer(v) => v as f64,
            _ => 0.0,
        })
        .collect();
    values[k] = x;
    (vr, values)
}

#[test]
fn every_settable_number_refuses_what_it_must() {
    let mut cases = 0;
    for (i, v) in VARIABLES.iter().enumerate() {
        let settable = matches!(v.causality, Causality::Input | Causality::Parameter);
        if !settable || !matches!(v.ty, VarType::Real | VarType::Integer) {
            continue;
        }
        let mut bad = vec![v.min - 1.0, v.max + 1.0];
        if v.ty == VarType::Real {
            bad.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e308, 1e308]);
        }
        for (j, x) in bad.into_iter().enumerate() {
            // An Int32 cannot carry a value beyond i32's range, nor a Float64 outside its own.
            let representable = v.ty == VarType::Real || x.abs() <= i32::MAX as f64;
            let outside = x.is_nan() || x < v.min || x > v.max;
            if !representable || !outside {
                continue;
            }
            let (vr, values) = with_value(i, x);
            let n = values.len();
            // Short: the log leads with the instance name only up to 80 characters.
            let case = format!("{}-{j}", v.name);
            let name = format!("{} (vr {})", v.name, v.vr);
            refused(
                St::Instantiated,
                &case,
                |inst| unsafe {
                    match v.ty {
                        VarType::Real => fmi3SetFloat64(inst, &vr, 1, values.as_ptr(), n),
                        _ => {
                            let ints: Vec<i32> = values.iter().map(|&x| x as i32).collect();
                            fmi3SetInt32(inst, &vr, 1, ints.as_ptr(), n)
                        }
                    }
                },
                &[&name],
            );
            cases += 1;
        }
    }
    println!("{cases} out-of-range cases");
    assert!(cases > 300, "{cases}");
}

#[test]
fn bad_value_references_and_counts_are_refused() {
    let mut out = [0.0f64; 32];
    let p = out.as_mut_ptr();
    let (cable, probe) = (vr::CABLE_X_0, vr::PROBE_X_0);
    type Case = (
        &'static str,
        Box<dyn Fn(Fmi3Instance) -> c_int>,
        Vec<&'static str>,
    );
    let cases: Vec<Case> = unsafe {
        vec![
            (
                "unknown",
                Box::new(move |i| fmi3GetFloat64(i, &99_999, 1, p, 1)),
                vec!["fmi3GetFloat64", "unknown value reference 99999"],
            ),
            (
                "inner",
                Box::new(move |i| fmi3GetFloat64(i, &(cable + 4), 1, p, 1)),
                vec!["element 4 of the array cable_x"],
            ),
            (
                "short",
                Box::new(move |i| fmi3GetFloat64(i, &cable, 1, p, 10)),
                vec!["nValues is 10", "stand for 11"],
            ),
            (
                "long",
                Box::new(move |i| fmi3GetFloat64(i, &cable, 1, p, 12)),
                vec!["nValues is 12"],
            ),
            (
                "type",
                Box::new(move |i| fmi3GetInt32(i, &vr::DEPTH, 1, p as *mut i32, 1)),
                vec!["fmi3GetInt32", "depth"],
            ),
            (
                "time-int",
                Box::new(move |i| fmi3GetInt32(i, &FMI3_TIME_VR, 1, p as *mut i32, 1)),
                vec!["time", "Float64"],
            ),
            (
                "time-set",
                Box::new(|i| fmi3SetFloat64(i, &FMI3_TIME_VR, 1, &1.0, 1)),
                vec!["fmi3SetFloat64", "independent variable"],
            ),
            (
                "set-inner",
                Box::new(move |i| fmi3SetFloat64(i, &(probe + 1), 1, &1.0, 1)),
                vec!["element 1 of the array probe_x"],
            ),
            (
                "set-output",
                Box::new(|i| fmi3SetFloat64(i, &vr::DEPTH, 1, &70.0, 1)),
                vec!["depth", "output"],
            ),
            (
                "set-twice",
                Box::new(|i| {
                    fmi3SetFloat64(i, [vr::FLOW_SPEED; 2].as_ptr(), 2, [1.5, 1.6].as_ptr(), 2)
                }),
                vec!["twice"],
            ),
            (
                "null-vrs",
                Box::new(move |i| fmi3GetFloat64(i, ptr::null(), 1, p, 1)),
                vec!["valueReferences is a null pointer"],
            ),
            (
                "null-values",
                Box::new(|i| fmi3GetFloat64(i, &vr::DEPTH, 1, ptr::null_mut(), 1)),
                vec!["values is a null pointer"],
            ),
            (
                "step-size",
                Box::new(|i| fmi3DoStep(i, 0.0, -1.0, 1, &mut 0, &mut 0, &mut 0, &mut 0.0)),
                vec!["fmi3DoStep", "positive"],
            ),
            (
                "step-nan",
                Box::new(|i| fmi3DoStep(i, 0.0, f64::NAN, 1, &mut 0, &mut 0, &mut 0, &mut 0.0)),
                vec!["positive"],
            ),
            (
                "step-huge",
                Box::new(|i| fmi3DoStep(i, 0.0, 1e30, 1, &mut 0, &mut 0, &mut 0, &mut 0.0)),
                vec!["one day"],
            ),
            (
                "step-time",
                Box::new(|i| fmi3DoStep(i, 7.0, 0.1, 1, &mut 0, &mut 0, &mut 0, &mut 0.0)),
                vec!["does not match the instance time"],
            ),
            (
                "step-null",
                Box::new(|i| fmi3DoStep(i, 0.0, 0.1, 1, ptr::null_mut(), &mut 0, &mut 0, &mut 0.0)),
                vec!["null pointer"],
            ),
            (
                "category",
                Box::new(|i| {
                    let name = c("logNothing");
                    fmi3SetDebugLogging(i, 1, 1, &name.as_ptr())
                }),
                vec!["fmi3SetDebugLogging", "logNothing"],
            ),
            (
                "blob",
                Box::new(|i| {
                    let mut state: Fmi3FmuState = ptr::null_mut();
                    let mut blob = serialized(i);
                    let last = blob.len() - 1;
                    blob[last] ^= 1;
                    fmi3DeserializeFMUState(i, blob.as_ptr(), blob.len(), &mut state)
                }),
                vec!["fmi3DeserializeFMUState", "damaged"],
            ),
            (
                "blob-size",
                Box::new(|i| {
                    let mut state: Fmi3FmuState = ptr::null_mut();
                    ok(fmi3GetFMUState(i, &mut state));
                    let mut small = [0u8; 8];
                    let s = fmi3SerializeFMUState(i, state, small.as_mut_ptr(), 8);
                    ok(fmi3FreeFMUState(i, &mut state));
                    s
                }),
                vec!["buffer of 8 bytes"],
            ),
        ]
    };
    for (case, call, words) in &cases {
        refused(St::StepMode, case, call, words);
    }
}

#[test]
fn bad_strings_are_refused() {
    let bad = [0xffu8, 0xfe, 0];
    let name = vr::DESIGN_FILE;
    refused(
        St::Instantiated,
        "string-utf8",
        |i| unsafe { fmi3SetString(i, &name, 1, &(bad.as_ptr() as *const c_char), 1) },
        &["fmi3SetString", "values[0] is not UTF-8"],
    );
    refused(
        St::Instantiated,
        "string-null",
        |i| unsafe { fmi3SetString(i, &name, 1, &ptr::null(), 1) },
        &["values[0] is a null pointer"],
    );
}

#[test]
fn a_boolean_byte_other_than_0_or_1_is_refused() {
    for (i, v) in VARIABLES.iter().enumerate() {
        if v.ty != VarType::Boolean || v.causality != Causality::Parameter {
            continue;
        }
        let (vr, name) = (v.vr, format!("{} (vr {})", v.name, v.vr));
        refused(
            St::Instantiated,
            &format!("bool-{i}"),
            |inst| unsafe { fmi3SetBoolean(inst, &vr, 1, &2, 1) },
            &["fmi3SetBoolean", &name, "neither true (1) nor false (0)"],
        );
    }
}
