//! Smooth coupling through the C API: inputs ramped over a step by fmi2SetRealInputDerivatives
//! against the same ramp set by fmi2SetReal in fine steps, the outputs' derivatives of
//! fmi2GetRealOutputDerivatives against central differences of the outputs, a derivative of 0
//! against none bit for bit, and the FMU state carrying the derivatives set. The bad calls are
//! in bad_inputs.rs, the calls from each state in call_matrix.rs.

mod capi;

use capi::*;
use dual_rotor_oct::fmi::exports::*;
use dual_rotor_oct::fmi::types::*;
use dual_rotor_oct::fmi::variables::{Causality, VarType, VARIABLES};
use std::ptr;

/// The outputs the comparisons read.
const WATCHED: [&str; 6] = [
    "depth",
    "pitch",
    "power",
    "cable_tension_top",
    "cable_tension_anchor",
    "rotor_speed_1",
];

/// An instance past initialization at t = 0 with the cheap parameters and `reals` set.
fn begin(name: &str, reals: &[(&str, f64)]) -> Fmi2Component {
    let inst = instantiate(name);
    set_cheap(inst);
    for &(n, x) in reals {
        set(inst, n, x);
    }
    enter_initialization(inst);
    ok(unsafe { fmi2ExitInitializationMode(inst) });
    inst
}

fn set(inst: Fmi2Component, name: &str, x: f64) {
    ok(unsafe { fmi2SetReal(inst, &vr_of(name), 1, &x) });
}

fn set_rate(inst: Fmi2Component, name: &str, rate: f64) {
    ok(unsafe { fmi2SetRealInputDerivatives(inst, &vr_of(name), 1, &1, &rate) });
}

fn step(inst: Fmi2Component, t: f64, h: f64) {
    ok(unsafe { fmi2DoStep(inst, t, h, FMI2_TRUE) });
}

fn get(inst: Fmi2Component, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr_of(n)).collect();
    let mut x = vec![0.0; vrs.len()];
    ok(unsafe { fmi2GetReal(inst, vrs.as_ptr(), vrs.len(), x.as_mut_ptr()) });
    x
}

fn rates(inst: Fmi2Component, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr_of(n)).collect();
    let orders = vec![1; vrs.len()];
    let mut x = vec![0.0; vrs.len()];
    ok(unsafe {
        fmi2GetRealOutputDerivatives(
            inst,
            vrs.as_ptr(),
            vrs.len(),
            orders.as_ptr(),
            x.as_mut_ptr(),
        )
    });
    x
}

fn free(inst: Fmi2Component) {
    unsafe { fmi2FreeInstance(inst) };
}

/// flow_speed ramped at 0.4 m/s per minute for 20 s in 1 s steps by its derivative, against
/// the ramp's midpoint value set in every 0.01 s step, and against the ramp held at each 1 s
/// step's start. With solver_step 0.01 s both runs take the same sub-steps, so what differs is
/// how the input reaches them: the derivative's ramp agrees with the fine steps to 1e-3 of
/// each watched output's change over the run (measured 2.8e-4 to 9.6e-4; 2e-3 asserted), where
/// holding the input misses by 50 to 100 times more. What is left is the fine steps' own: each
/// fmi2SetReal of the current is a jump to the model, after which the rotors' loads are held
/// over the next sub-step instead of extrapolated to its middle.
#[test]
fn a_ramp_through_derivatives_is_the_ramp_through_fine_steps() {
    let fine_solver = [("solver_step", 0.01)];
    let rate = 0.4 / 60.0;
    let (ramped, fine, held) = (
        begin("ramped", &fine_solver),
        begin("fine", &fine_solver),
        begin("held", &fine_solver),
    );
    let u0 = get(ramped, &["flow_speed"])[0];
    let start = get(fine, &WATCHED);
    let (mut worst_ramped, mut worst_held) = ([0.0f64; 6], [0.0f64; 6]);
    let mut change = [0.0f64; 6];
    for s in 0..20 {
        let t = s as f64;
        set_rate(ramped, "flow_speed", rate);
        step(ramped, t, 1.0);
        set(held, "flow_speed", u0 + rate * t);
        step(held, t, 1.0);
        for k in 0..100 {
            let tk = t + k as f64 * 0.01;
            set(fine, "flow_speed", u0 + rate * (tk + 0.005));
            step(fine, tk, 0.01);
        }
        // The ramp's end is the input's value after the step, its derivative spent.
        let end = u0 + rate * (t + 1.0);
        assert!((get(ramped, &["flow_speed"])[0] - end).abs() < 1e-12);
        let (a, b, c) = (
            get(ramped, &WATCHED),
            get(fine, &WATCHED),
            get(held, &WATCHED),
        );
        for i in 0..WATCHED.len() {
            worst_ramped[i] = worst_ramped[i].max((a[i] - b[i]).abs());
            worst_held[i] = worst_held[i].max((c[i] - b[i]).abs());
            change[i] = change[i].max((b[i] - start[i]).abs());
        }
    }
    for (i, name) in WATCHED.iter().enumerate() {
        let (r, h, c) = (worst_ramped[i], worst_held[i], change[i]);
        eprintln!(
            "{name}: change {c:.4e}, ramp vs fine {r:.3e} ({:.2e} of the change), held vs fine {h:.3e}",
            r / c
        );
        assert!(
            r <= 2e-3 * c,
            "{name}: ramp vs fine steps {r:e}, change {c:e}"
        );
        assert!(
            r * 20.0 <= h,
            "{name}: ramp {r:e} not far closer than held {h:e}"
        );
    }
    for inst in [ramped, fine, held] {
        free(inst);
    }
}

/// At the default solver_step, over 15 s of the transient after the current jumps from 1.6 to
/// 2.0 m/s, every derivative the FMU gives equals the central difference of its output over
/// the 0.01 s steps on either side: the kinematics (position, attitude, the cable attachment
/// point) to 0.1 % of the largest such difference over the run (measured: 1.2e-4 at most, x),
/// the accelerations, the spin-up and the power to 2 % (1.2e-2 at most, roll_rate), the
/// anchor tension to 2 % (1.6e-2) and the top tension to 8 % (7.0e-2, in the first 0.1 s after
/// the jump, 2.5e-2 from 0.5 s on: its damping part reads the nodes' explicit accelerations,
/// which the cable's implicit steps follow only to their own first order).
#[test]
fn output_derivatives_are_the_outputs_slopes() {
    let names: Vec<&str> = VARIABLES
        .iter()
        .filter(|v| v.derivative)
        .map(|v| v.name)
        .collect();
    let inst = begin("slopes", &[]);
    set(inst, "flow_speed", 2.0);
    let h = 0.01;
    let n = 1500;
    let mut values = Vec::with_capacity(n + 1);
    let mut derivs = Vec::with_capacity(n + 1);
    for k in 0..=n {
        values.push(get(inst, &names));
        derivs.push(rates(inst, &names));
        if k < n {
            step(inst, k as f64 * h, h);
        }
    }
    free(inst);
    for (i, name) in names.iter().enumerate() {
        let mut scale = 0.0f64;
        let mut worst = 0.0f64;
        for k in 1..n {
            let fd = (values[k + 1][i] - values[k - 1][i]) / (2.0 * h);
            scale = scale.max(fd.abs());
            worst = worst.max((derivs[k][i] - fd).abs());
        }
        let tolerance = match *name {
            "depth" | "x" | "y" | "roll" | "pitch" | "yaw" | "anchor_distance" => 1e-3,
            "cap_x" | "cap_y" | "cap_depth" => 1e-3,
            // Measured 7.0e-2, in the first 0.1 s after the jump; 2.5e-2 from 0.5 s on.
            "cable_tension_top" => 0.08,
            _ => 0.02,
        };
        eprintln!(
            "{name}: largest slope {scale:.4e}, worst difference {worst:.3e} ({:.2e})",
            worst / scale
        );
        assert!(
            worst <= tolerance * scale,
            "{name}: derivative off the central difference by {worst:e}, slopes up to {scale:e}"
        );
    }
}

/// A derivative of 0 is none: the run is bit for bit the run without one. A step spends the
/// derivatives set: the next one holds the input at the ramp's end.
#[test]
fn a_zero_derivative_is_none_and_a_step_spends_them() {
    let outputs: Vec<&str> = VARIABLES
        .iter()
        .filter(|v| v.ty == VarType::Real && v.causality == Causality::Output)
        .map(|v| v.name)
        .collect();
    let (plain, zero) = (begin("plain", &[]), begin("zero", &[]));
    for s in 0..5 {
        let t = s as f64;
        set_rate(zero, "flow_speed", 0.0);
        step(zero, t, 1.0);
        step(plain, t, 1.0);
        let (a, b) = (get(plain, &outputs), get(zero, &outputs));
        for (name, (x, y)) in outputs.iter().zip(a.iter().zip(&b)) {
            assert_eq!(x.to_bits(), y.to_bits(), "{name} at {} s", t + 1.0);
        }
    }
    assert_eq!(serialized(plain), serialized(zero));
    // Ramped once, then held where the ramp ended.
    set_rate(zero, "flow_speed", 0.1);
    step(zero, 5.0, 1.0);
    let end = get(zero, &["flow_speed"])[0];
    assert_eq!(end.to_bits(), (1.6f64 + 0.1 * 1.0).to_bits());
    // Spent: a derivative that stayed would carry the input on to 1.8 m/s.
    step(zero, 6.0, 1.0);
    assert_eq!(get(zero, &["flow_speed"])[0].to_bits(), end.to_bits());
    free(plain);
    free(zero);
}

/// An FMU state taken with a derivative set holds it: restored, in the same instance or
/// deserialized into another, the next step ramps again, bit for bit.
#[test]
fn the_fmu_state_carries_the_derivatives() {
    let outputs: Vec<&str> = VARIABLES
        .iter()
        .filter(|v| v.ty == VarType::Real && v.causality == Causality::Output)
        .map(|v| v.name)
        .collect();
    let inst = begin("carrier", &[]);
    step(inst, 0.0, 1.0);
    set_rate(inst, "flow_speed", 0.05);
    set_rate(inst, "fill_fore", -0.01);
    let mut state: Fmi2FmuState = ptr::null_mut();
    ok(unsafe { fmi2GetFMUstate(inst, &mut state) });
    let blob = serialized(inst);
    step(inst, 1.0, 2.0);
    let expected = get(inst, &outputs);
    let speed = get(inst, &["flow_speed", "fill_fore"]);
    assert!((speed[0] - 1.7).abs() < 1e-12 && (speed[1] - 0.48).abs() < 1e-12);
    ok(unsafe { fmi2SetFMUstate(inst, state) });
    step(inst, 1.0, 2.0);
    let again = get(inst, &outputs);
    let other = begin("carrier's copy", &[]);
    let mut copy: Fmi2FmuState = ptr::null_mut();
    ok(unsafe {
        fmi2DeSerializeFMUstate(
            other,
            blob.as_ptr() as *const Fmi2Byte,
            blob.len(),
            &mut copy,
        )
    });
    ok(unsafe { fmi2SetFMUstate(other, copy) });
    step(other, 1.0, 2.0);
    let copied = get(other, &outputs);
    for (i, name) in outputs.iter().enumerate() {
        assert_eq!(
            again[i].to_bits(),
            expected[i].to_bits(),
            "restored: {name}"
        );
        assert_eq!(
            copied[i].to_bits(),
            expected[i].to_bits(),
            "deserialized: {name}"
        );
    }
    ok(unsafe { fmi2FreeFMUstate(inst, &mut state) });
    ok(unsafe { fmi2FreeFMUstate(other, &mut copy) });
    free(inst);
    free(other);
}
