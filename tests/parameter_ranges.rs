//! Every declared range works: each parameter at its `min` and at its `max` (a Boolean at
//! both values), alone with the others at their defaults, initializes (fmi2OK, or fmi2Warning
//! where no static equilibrium exists and the run starts at `initial_depth`) and takes a first
//! step. A range that promises what the model cannot do fails here.

mod capi;

use capi::*;
use dual_rotor_oct::fmi::exports::*;
use dual_rotor_oct::fmi::types::*;
use dual_rotor_oct::fmi::variables::{Causality, VarType, VARIABLES};

/// Status of fmi2ExitInitializationMode and of a 1 s step, with `vr` set to `x` alone.
fn start_with(name: &str, vr: u32, ty: VarType, x: f64) -> (Status, Status) {
    let inst = instantiate(name);
    unsafe {
        let set = match ty {
            VarType::Real => fmi2SetReal(inst, &vr, 1, &x),
            VarType::Integer => fmi2SetInteger(inst, &vr, 1, &(x as i32)),
            VarType::Boolean => fmi2SetBoolean(inst, &vr, 1, &(x as Fmi2Boolean)),
            VarType::String => unreachable!("the String parameter has no range"),
        };
        assert_eq!(status(set), Status::Ok, "{name}: the set itself");
        enter_initialization(inst);
        let init = status(fmi2ExitInitializationMode(inst));
        let step = if init <= Status::Warning {
            status(fmi2DoStep(inst, 0.0, 1.0, FMI2_TRUE))
        } else {
            Status::Error
        };
        fmi2FreeInstance(inst);
        (init, step)
    }
}

#[test]
fn every_parameter_initializes_at_both_ends_of_its_range() {
    let mut failed = Vec::new();
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter && v.ty != VarType::String)
    {
        let ends = match v.ty {
            VarType::Boolean => [0.0, 1.0],
            _ => [v.min, v.max],
        };
        for x in ends {
            let name = format!("{}={x}", v.name);
            let (init, step) = start_with(&name, v.vr, v.ty, x);
            let messages = take_log(&name);
            if init > Status::Warning || step != Status::Ok {
                let why: Vec<&str> = messages.iter().map(|m| m.text.as_str()).collect();
                failed.push(format!(
                    "{name}: initialization {init:?}, step {step:?}: {why:?}"
                ));
            }
        }
    }
    assert!(
        failed.is_empty(),
        "ranges that do not work:\n{}",
        failed.join("\n")
    );
}
