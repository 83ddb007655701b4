//! Findings of an independent FMI audit at the C boundary, each the test that showed it: a
//! forged FMU state with a non-finite output, communication points checked loosely at large
//! start times, a legal step that would run for days, a long instance name repeated in every
//! message, and an FMU state of other fixed parameters.

mod capi;

use capi::*;
use dual_rotor_oct::fmi::exports::*;
use dual_rotor_oct::fmi::types::*;
use dual_rotor_oct::fmi::variables::{vr, Causality, GUID, VARIABLES};
use libc::size_t;
use sha2::{Digest, Sha256};
use std::ptr;
use std::time::Instant;

/// fmi2DeSerializeFMUstate of `blob` into a new state, and its status.
fn deserialize(inst: Fmi2Component, blob: &[u8]) -> (Status, Fmi2FmuState) {
    let mut state: Fmi2FmuState = ptr::null_mut();
    let s = unsafe {
        fmi2DeSerializeFMUstate(
            inst,
            blob.as_ptr() as *const Fmi2Byte,
            blob.len() as size_t,
            &mut state,
        )
    };
    (status(s), state)
}

/// The blob with the value of table row `slot` replaced by `x` and the digest made to match,
/// as a forger would: the values are the payload's second field, after the one-byte FMI state,
/// a postcard sequence (its length as a varint, then each f64 little-endian).
fn forged(blob: &[u8], slot: usize, x: f64) -> Vec<u8> {
    let payload = 8 + 4 + 4 + GUID.len() + 8;
    let varint = if VARIABLES.len() < 128 { 1 } else { 2 };
    let at = payload + 1 + varint + 8 * slot;
    let mut b = blob.to_vec();
    b[at..at + 8].copy_from_slice(&x.to_le_bytes());
    let n = b.len() - 32;
    let digest = Sha256::digest(&b[..n]);
    b[n..].copy_from_slice(&digest);
    b
}

#[test]
fn a_forged_state_with_a_non_finite_output_is_refused() {
    let name = "forged_output";
    let inst = instantiate(name);
    start(inst);
    let blob = serialized(inst);
    let depth = VARIABLES.iter().position(|v| v.name == "depth").unwrap();
    // The forgery changes exactly the value it means to: the same value back is accepted.
    let mut x = 0.0;
    unsafe { ok(fmi2GetReal(inst, &vr::DEPTH, 1, &mut x)) };
    let (same, mut state) = deserialize(inst, &forged(&blob, depth, x));
    assert_eq!(same, Status::Ok);
    unsafe { ok(fmi2FreeFMUstate(inst, &mut state)) };
    for bad in [f64::NAN, f64::INFINITY] {
        let (s, state) = deserialize(inst, &forged(&blob, depth, bad));
        assert_eq!(s, Status::Error, "an output of {bad} was accepted");
        assert!(state.is_null());
        expect_logged(name, Status::Error, &["depth", "not a value it can take"]);
    }
    unsafe { fmi2FreeInstance(inst) };
}

/// A run from `t0` in steps of 0.1 s at t0 + n·h, as FMPy's master computes them: `steps` of
/// them accepted; then the step that skips `skip` seconds refused, and the instance still at
/// its time.
fn communication_points(t0: f64, name: &str, steps: usize, skip: f64) {
    let inst = instantiate(name);
    set_cheap(inst);
    let h = 0.1;
    unsafe {
        ok(fmi2SetupExperiment(
            inst, FMI2_FALSE, 0.0, t0, FMI2_FALSE, 0.0,
        ));
        ok(fmi2EnterInitializationMode(inst));
        ok(fmi2ExitInitializationMode(inst));
        for n in 0..steps {
            let t = t0 + n as f64 * h;
            let next = t0 + (n + 1) as f64 * h;
            assert_eq!(
                status(fmi2DoStep(inst, t, next - t, FMI2_TRUE)),
                Status::Ok,
                "{name}: step {n} at {t}"
            );
        }
        let t = t0 + steps as f64 * h;
        let refused = status(fmi2DoStep(inst, t + skip, h, FMI2_TRUE));
        assert_eq!(refused, Status::Error, "{name}: a skip of {skip} s");
        expect_logged(name, Status::Error, &["currentCommunicationPoint"]);
        let mut last = 0.0;
        ok(fmi2GetRealStatus(
            inst,
            FMI2_LAST_SUCCESSFUL_TIME,
            &mut last,
        ));
        assert!(
            (last - t).abs() <= 1e-6 * t.abs().max(1.0),
            "{name}: {last} vs {t}"
        );
        assert_eq!(status(fmi2DoStep(inst, t, h, FMI2_TRUE)), Status::Ok);
        fmi2FreeInstance(inst);
    }
}

#[test]
fn communication_points_are_checked_tightly_at_every_start_time() {
    for (t0, name) in [(0.0, "t0_zero"), (1e6, "t0_1e6"), (1.7e9, "t0_epoch")] {
        // 300 steps of FMPy's master at t0 + n·h, whose rounding differs from a sum of steps
        // at these magnitudes; then a skipped second, and a skipped millisecond.
        communication_points(t0, &format!("{name}_s"), 300, 1.0);
        communication_points(t0, &format!("{name}_ms"), 10, 1e-3);
    }
}

#[test]
fn a_step_past_stop_time_is_refused_at_an_epoch_start() {
    let name = "epoch_stop";
    let inst = instantiate(name);
    set_cheap(inst);
    let t0 = 1.7e9;
    unsafe {
        ok(fmi2SetupExperiment(
            inst,
            FMI2_FALSE,
            0.0,
            t0,
            FMI2_TRUE,
            t0 + 1.0,
        ));
        ok(fmi2EnterInitializationMode(inst));
        ok(fmi2ExitInitializationMode(inst));
        assert_eq!(status(fmi2DoStep(inst, t0, 1.5, FMI2_TRUE)), Status::Error);
        expect_logged(name, Status::Error, &["stopTime"]);
        ok(fmi2DoStep(inst, t0, 1.0, FMI2_TRUE));
        fmi2FreeInstance(inst);
    }
}

#[test]
fn a_step_that_would_run_for_hours_is_refused_up_front() {
    let name = "days";
    let inst = instantiate(name);
    set_cheap(inst);
    unsafe {
        let step = [1e-5];
        ok(fmi2SetReal(inst, &vr::SOLVER_STEP, 1, step.as_ptr()));
        enter_initialization(inst);
        ok(fmi2ExitInitializationMode(inst));
        let before = all_values(inst);
        let clock = Instant::now();
        // One day at the shortest solver step: 8.64e9 sub-steps, two days of wall time.
        assert_eq!(
            status(fmi2DoStep(inst, 0.0, 86_400.0, FMI2_TRUE)),
            Status::Error
        );
        assert!(
            clock.elapsed().as_secs_f64() < 1.0,
            "refused only after {:?}",
            clock.elapsed()
        );
        expect_logged(
            name,
            Status::Error,
            &["sub-steps", "solver_step", "at most"],
        );
        assert_eq!(all_values(inst), before, "the refused step changed nothing");
        // A step within the bound runs.
        ok(fmi2DoStep(inst, 0.0, 0.5, FMI2_TRUE));
        fmi2FreeInstance(inst);
    }
}

#[test]
fn a_long_instance_name_is_cut_in_every_message() {
    let name = "n".repeat(1 << 20);
    let inst = instantiate(&name);
    // fmi2DoStep before initialization: refused, with a message.
    unsafe {
        assert_eq!(status(fmi2DoStep(inst, 0.0, 0.1, FMI2_TRUE)), Status::Error);
    }
    let messages = take_log(&name);
    assert!(!messages.is_empty());
    for m in &messages {
        assert!(m.text.len() < 500, "a message of {} bytes", m.text.len());
        assert!(m.text.contains("(1048576 bytes)"), "{}", m.text);
    }
    unsafe { fmi2FreeInstance(inst) };
}

/// Outputs of `inst` after `steps` more steps of 0.1 s from `t`.
fn outputs_after(inst: Fmi2Component, t: f64, steps: usize) -> Vec<u64> {
    unsafe {
        for k in 0..steps {
            ok(fmi2DoStep(inst, t + k as f64 * 0.1, 0.1, FMI2_TRUE));
        }
    }
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| {
            let mut x = 0.0;
            unsafe { ok(fmi2GetReal(inst, &v.vr, 1, &mut x)) };
            x.to_bits()
        })
        .collect()
}

#[test]
fn a_state_of_other_fixed_parameters_brings_them_along() {
    // FMI 2.0 §2.1.8: an FMU state is everything of the instance, its fixed parameters too.
    let source = instantiate("other_parameters_source");
    set_cheap(source);
    unsafe {
        ok(fmi2SetInteger(
            source,
            &vr::CABLE_SEGMENTS,
            1,
            [12].as_ptr(),
        ));
        enter_initialization(source);
        ok(fmi2ExitInitializationMode(source));
    }
    let t = 0.0;
    outputs_after(source, t, 5);
    let blob = serialized(source);
    let target = instantiate("other_parameters_target");
    start(target);
    let (s, mut state) = deserialize(target, &blob);
    assert_eq!(s, Status::Ok);
    unsafe {
        ok(fmi2SetFMUstate(target, state));
        ok(fmi2FreeFMUstate(target, &mut state));
        let mut segments = 0;
        ok(fmi2GetInteger(
            target,
            &vr::CABLE_SEGMENTS,
            1,
            &mut segments,
        ));
        assert_eq!(segments, 12, "the state's cable_segments came along");
    }
    assert_eq!(
        outputs_after(target, 0.5, 10),
        outputs_after(source, 0.5, 10),
        "the restored instance runs on as the one the state came from"
    );
    unsafe {
        fmi2FreeInstance(source);
        fmi2FreeInstance(target);
    }
}
