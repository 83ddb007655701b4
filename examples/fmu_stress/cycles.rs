//! `fmu_stress cycles LIBRARY`: 1000 instance lives in one process, for valgrind's leak check
//! and invalid-access detection (`cargo xtask stress` runs it under valgrind).
//!
//! Every cycle goes instantiate → fmi2SetupExperiment → set inputs and parameters → enter and
//! exit initialization → [`STEPS`] fmi2DoStep, each followed by fmi2GetReal of every output →
//! fmi2Terminate → fmi2FreeInstance; the cycle number picks what else it does, so that each
//! path is taken many times:
//!
//! - every [`TURBULENT_EVERY`]th: turbulence_intensity 0.1 (the field is generated) and the
//!   static start; the others start at rest at `initial_depth` without turbulence;
//! - every 4th from 1: an FMU state taken, serialized, deserialized (which generates the field
//!   again in the turbulent ones among them), set, overwritten, and both freed;
//! - every [`RESET_EVERY`]th from 2: fmi2Reset after stepping, then a second initialization and
//!   more steps;
//! - every 4th from 3: calls the FMU must refuse, each checked to log an error;
//! - every [`LOGGING_EVERY`]th: logCalls on, so every call is logged;
//! - every 5th from 4: freed in step mode without fmi2Terminate;
//! - every [`WRONG_GUID_EVERY`]th from 7: first an fmi2Instantiate refused for a wrong GUID.
//!
//! Budget: nearly all the time is the start. Each initialization settles the cable and
//! balances the rotors, 8 ms natively at the resolution below (42 ms at the default one, 22 ms
//! with the static start), and a turbulent one also generates the field, 20 ms. So every cycle
//! uses the coarsest resolution the interface allows, one in [`TURBULENT_EVERY`] generates a
//! field, one in [`RESET_EVERY`] initializes twice, and the steps are few and short: 10 s of
//! CPU natively, 3.6 minutes under valgrind as `cargo xtask stress` runs it (22 times slower;
//! 34 times with libm's FMA paths, 55 with uninitialised-value tracking on as well).

use super::library::{expect, ok, Fmu, Instance, Log};
use super::{real_outputs, RESOURCES};
use dual_rotor_oct::fmi::types::{Fmi2FmuState, Status};
use dual_rotor_oct::fmi::variables::{vr, GUID};
use libc::c_int;
use std::ptr;

/// What `cargo xtask stress` promises: 1000 cycles in one process.
const CYCLES: usize = 1000;
/// 40 turbulent cycles with the static start: each path of the field and of the full static
/// solve runs many times, and the field's 20 ms stay a tenth of the budget.
const TURBULENT_EVERY: usize = 25;
/// 100 resets with a second initialization.
const RESET_EVERY: usize = 10;
const LOGGING_EVERY: usize = 8;
const WRONG_GUID_EVERY: usize = 100;
/// The smallest cable and blade resolution the interface allows: the start's cost, the cable's
/// relaxation and the rotors' balance, shrinks with them, and the code paths are the same.
const CABLE_SEGMENTS: i32 = 4;
const BLADE_ELEMENTS: i32 = 5;
/// Communication steps per initialization, of [`STEP`] seconds each: more than one, so the
/// stepping state carried from step to step (wake, cable, controller) is exercised.
const STEPS: usize = 3;
/// The default experiment's communication step [s].
const STEP: f64 = 0.1;

/// What the run exercised, printed at the end.
#[derive(Default)]
struct Counts {
    instances: usize,
    turbulent: usize,
    states: usize,
    resets: usize,
    refused: usize,
    messages: usize,
}

pub fn run(fmu: &Fmu) -> Result<(), String> {
    let outputs = real_outputs();
    let mut counts = Counts::default();
    for i in 0..CYCLES {
        cycle(fmu, i, &outputs, &mut counts).map_err(|e| format!("cycle {i}: {e}"))?;
    }
    println!(
        "{CYCLES} cycles: {} instances ({} turbulent with the static start), {} FMU state round \
         trips, {} resets, {} refused calls, {} log messages copied",
        counts.instances,
        counts.turbulent,
        counts.states,
        counts.resets,
        counts.refused,
        counts.messages
    );
    Ok(())
}

fn cycle(fmu: &Fmu, i: usize, outputs: &[u32], counts: &mut Counts) -> Result<(), String> {
    let log = Log::default();
    let turbulent = i.is_multiple_of(TURBULENT_EVERY);
    let name = format!("cycle{i}");
    let resources = i.is_multiple_of(2).then_some(RESOURCES);
    if i % WRONG_GUID_EVERY == 7 {
        let wrong = GUID.replace(|c: char| c.is_ascii_hexdigit(), "0");
        if Instance::new(fmu, &name, &wrong, resources, &log, false).is_some() {
            return Err("fmi2Instantiate accepted a wrong GUID".into());
        }
        refused(&log, "fmi2Instantiate with a wrong GUID", counts)?;
    }
    let instance = Instance::new(
        fmu,
        &name,
        GUID,
        resources,
        &log,
        i.is_multiple_of(LOGGING_EVERY),
    )
    .ok_or("fmi2Instantiate refused")?;
    counts.instances += 1;
    counts.turbulent += turbulent as usize;
    if i % 4 == 3 {
        refuse_before_initialization(&instance, &log, counts)?;
    }
    initialize(&instance, i, turbulent)?;
    let t = step(&instance, 0.0, outputs)?;
    match i % 4 {
        1 => round_trip_state(&instance, t, outputs, counts)?,
        3 => refuse_after_initialization(&instance, t, &log, counts)?,
        _ => {}
    }
    if i % RESET_EVERY == 2 {
        ok("fmi2Reset", instance.reset())?;
        counts.resets += 1;
        initialize(&instance, i + 1, false)?;
        step(&instance, 0.0, outputs)?;
    }
    if i % 5 != 4 {
        ok("fmi2Terminate", instance.terminate())?;
    }
    drop(instance);
    counts.messages += log.borrow().len();
    Ok(())
}

/// Setup, start values and initialization: the inputs' defaults but for fills that vary with
/// `i`, the coarse resolution, and turbulence with seed `i` and the static start if
/// `turbulent`, else a start at rest.
fn initialize(instance: &Instance, i: usize, turbulent: bool) -> Result<(), String> {
    ok("fmi2SetupExperiment", instance.setup_experiment(0.0, None))?;
    let fill = 0.3 + 0.4 * (i % 7) as f64 / 6.0;
    ok(
        "fmi2SetReal(fill_fore, fill_aft, turbulence_intensity)",
        instance.set_real(
            &[vr::FILL_FORE, vr::FILL_AFT, vr::TURBULENCE_INTENSITY],
            &[fill, 1.0 - fill, if turbulent { 0.1 } else { 0.0 }],
        ),
    )?;
    ok(
        "fmi2SetInteger(cable_segments, blade_elements, turbulence_seed)",
        instance.set_integer(
            &[vr::CABLE_SEGMENTS, vr::BLADE_ELEMENTS, vr::TURBULENCE_SEED],
            &[CABLE_SEGMENTS, BLADE_ELEMENTS, i as i32],
        ),
    )?;
    ok(
        "fmi2SetBoolean(start_at_equilibrium)",
        instance.set_boolean(&[vr::START_AT_EQUILIBRIUM], &[turbulent]),
    )?;
    instance.initialize()
}

/// [`STEPS`] steps from `t`, each followed by a read of every output; returns the end time.
fn step(instance: &Instance, mut t: f64, outputs: &[u32]) -> Result<f64, String> {
    let mut values = vec![f64::NAN; outputs.len()];
    for _ in 0..STEPS {
        ok("fmi2DoStep", instance.do_step(t, STEP))?;
        t += STEP;
        ok(
            "fmi2GetReal(outputs)",
            instance.get_real(outputs, &mut values),
        )?;
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "output vr {} is {} at t = {t}",
                outputs[k], values[k]
            ));
        }
    }
    Ok(t)
}

/// Get, serialize, deserialize into a second state, step on, set the second state back, step
/// again, and free both: the path an importer's rollback takes.
fn round_trip_state(
    instance: &Instance,
    t: f64,
    outputs: &[u32],
    counts: &mut Counts,
) -> Result<(), String> {
    let mut saved: Fmi2FmuState = ptr::null_mut();
    ok("fmi2GetFMUstate", instance.get_fmu_state(&mut saved))?;
    let bytes = instance
        .serialize_fmu_state(saved)
        .map_err(|s| format!("serializing the FMU state returned status {s}"))?;
    let mut restored: Fmi2FmuState = ptr::null_mut();
    ok(
        "fmi2DeSerializeFMUstate",
        instance.deserialize_fmu_state(&bytes, &mut restored),
    )?;
    step(instance, t, outputs)?;
    ok("fmi2SetFMUstate", instance.set_fmu_state(restored))?;
    // Overwriting an existing state, the other form of fmi2GetFMUstate.
    ok(
        "fmi2GetFMUstate(existing)",
        instance.get_fmu_state(&mut saved),
    )?;
    step(instance, t, outputs)?;
    ok("fmi2FreeFMUstate", instance.free_fmu_state(&mut saved))?;
    ok("fmi2FreeFMUstate", instance.free_fmu_state(&mut restored))?;
    counts.states += 1;
    Ok(())
}

/// One refused call: it logged an error.
fn refused(log: &Log, what: &str, counts: &mut Counts) -> Result<(), String> {
    let logged = log.borrow().last().is_some_and(|(status, category, _)| {
        *status == Status::Error as c_int && category == "logStatusError"
    });
    if !logged {
        return Err(format!("{what} was refused without an error message"));
    }
    counts.refused += 1;
    Ok(())
}

fn refuse(what: &str, status: c_int, log: &Log, counts: &mut Counts) -> Result<(), String> {
    expect(what, status, Status::Error)?;
    refused(log, what, counts)
}

fn refuse_before_initialization(
    instance: &Instance,
    log: &Log,
    counts: &mut Counts,
) -> Result<(), String> {
    refuse(
        "fmi2DoStep before initialization",
        instance.do_step(0.0, STEP),
        log,
        counts,
    )?;
    let mut value = [0.0];
    refuse(
        "fmi2GetReal before initialization",
        instance.get_real(&[vr::DEPTH], &mut value),
        log,
        counts,
    )?;
    refuse(
        "fmi2SetReal(fill_fore = 2)",
        instance.set_real(&[vr::FILL_FORE], &[2.0]),
        log,
        counts,
    )?;
    refuse(
        "fmi2SetReal of an unknown value reference",
        instance.set_real(&[u32::MAX], &[0.0]),
        log,
        counts,
    )
}

fn refuse_after_initialization(
    instance: &Instance,
    t: f64,
    log: &Log,
    counts: &mut Counts,
) -> Result<(), String> {
    refuse(
        "fmi2SetReal of an output",
        instance.set_real(&[vr::DEPTH], &[50.0]),
        log,
        counts,
    )?;
    refuse(
        "fmi2SetInteger of a fixed parameter after initialization",
        instance.set_integer(&[vr::CABLE_SEGMENTS], &[10]),
        log,
        counts,
    )?;
    refuse(
        "fmi2GetString of a Real",
        instance.get_string(vr::DEPTH),
        log,
        counts,
    )?;
    refuse(
        "fmi2DoStep at the wrong communication point",
        instance.do_step(t + 1.0, STEP),
        log,
        counts,
    )?;
    refuse(
        "fmi2DoStep with a negative step",
        instance.do_step(t, -STEP),
        log,
        counts,
    )
}
