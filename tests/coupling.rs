//! The coupling ports: the mooring and the generators driven from outside. Fed with what the
//! internal models would give, the external runs must reproduce the internal ones, which
//! checks the ports' axes, signs and timing; a generator that lets go must leave its rotor
//! free-wheeling at a finite speed.

use dual_rotor_oct::design::Design;
use dual_rotor_oct::model::{GeneratorControl, Inputs, Parameters, Simulation};
use dual_rotor_oct::physics::mooring::cable::Cable;

const STEP: f64 = 0.1;

fn internal() -> Simulation {
    Simulation::new(Parameters::default(), Inputs::default(), 0.0)
        .unwrap()
        .0
}

/// The default case with the cable external, started where `reference` starts.
fn external(reference: &Simulation, change: impl FnOnce(&mut Parameters)) -> Simulation {
    let o = reference.outputs();
    let mut p = Parameters {
        internal_cable: false,
        initial_x: o.x,
        initial_depth: o.depth,
        ..Parameters::default()
    };
    change(&mut p);
    Simulation::new(p, Inputs::default(), 0.0).unwrap().0
}

#[test]
fn the_internal_cable_run_outside_through_the_ports_gives_the_same_motion() {
    // The master's loop of a co-simulation: each step, the partner cable takes the attachment
    // point's motion over the step and hands back its top force, which the body then holds
    // over the next step (a first-order, explicit coupling, as a master does it).
    let mut reference = internal();
    let mut sim = external(&reference, |_| {});
    let mut cable: Cable = reference.cable().clone();
    let flow = reference.flow().clone();
    let mut inputs = Inputs::default();
    let (mut worst_depth, mut worst_tension) = (0.0f64, 0.0f64);
    for k in 0..1200 {
        let t = k as f64 * STEP;
        let before = sim.outputs();
        inputs.set_cable_force(cable.top_force(&before.cap, &before.cap_velocity, 0.0, &flow, t));
        sim.set_inputs(inputs.clone()).unwrap();
        sim.advance(STEP).unwrap();
        let after = sim.outputs();
        cable.advance(STEP, &before.cap, &after.cap, &flow, t);
        reference.advance(STEP).unwrap();
        let r = reference.outputs();
        worst_depth = worst_depth.max((after.depth - r.depth).abs());
        worst_tension =
            worst_tension.max((after.cable_tension_top / r.cable_tension_top - 1.0).abs());
    }
    let (o, r) = (sim.outputs(), reference.outputs());
    println!(
        "after 120 s: depth {:.3} / {:.3} m, pitch {:.4} / {:.4}°, top tension {:.0} / {:.0} N, x {:.3} / {:.3} m; worst depth gap {worst_depth:.4} m, worst tension gap {:.3} %",
        o.depth, r.depth, o.pitch.to_degrees(), r.pitch.to_degrees(),
        o.cable_tension_top, r.cable_tension_top, o.x, r.x, worst_tension * 100.0
    );
    assert!((o.cap - r.cap).norm() < 0.05, "{:?} vs {:?}", o.cap, r.cap);
    assert!(worst_depth < 0.05, "{worst_depth}");
    assert!(worst_tension < 0.01, "{worst_tension}");
    assert!((o.pitch - r.pitch).abs() < 0.2f64.to_radians());
}

#[test]
fn the_torque_law_applied_from_outside_gives_the_internal_run() {
    // K·ω² from the rotor speed each step, held over the step (the internal law lags it by
    // 1.4 ms): the power and the speed must follow the internal generator's.
    let mut reference = internal();
    let p = Parameters {
        generator_control: GeneratorControl::External,
        ..Parameters::default()
    };
    let mut sim = Simulation::new(p, Inputs::default(), 0.0).unwrap().0;
    let gain = Design::seed().generator.gain;
    let mut inputs = Inputs::default();
    for _ in 0..600 {
        let o = sim.outputs();
        inputs.set_generator_torques(o.rotors.map(|r| gain * r.speed * r.speed.abs()));
        sim.set_inputs(inputs.clone()).unwrap();
        sim.advance(STEP).unwrap();
        reference.advance(STEP).unwrap();
    }
    let (o, r) = (sim.outputs(), reference.outputs());
    let power = |o: &dual_rotor_oct::model::Outputs| o.rotors[0].power + o.rotors[1].power;
    println!(
        "after 60 s: power {:.1} / {:.1} kW, rotor 1 speed {:.4} / {:.4} rad/s",
        power(&o) / 1e3,
        power(&r) / 1e3,
        o.rotors[0].speed,
        r.rotors[0].speed
    );
    assert!((power(&o) / power(&r) - 1.0).abs() < 0.01);
    assert!((o.rotors[0].speed / r.rotors[0].speed - 1.0).abs() < 0.005);
}

#[test]
fn a_generator_that_lets_go_leaves_its_rotor_free_wheeling_at_a_finite_speed() {
    // Zero torque on both generators (a grid loss): the rotors run up to the tip-speed ratio
    // where their hydrodynamic torque vanishes, above the design ratio, and stay there.
    let p = Parameters {
        generator_control: GeneratorControl::External,
        ..Parameters::default()
    };
    let mut sim = Simulation::new(p, Inputs::default(), 0.0).unwrap().0;
    let design = sim.outputs().rotors[0].tip_speed_ratio;
    let mut ratios = Vec::new();
    for _ in 0..1200 {
        sim.advance(STEP).unwrap();
        ratios.push(sim.outputs().rotors[0].tip_speed_ratio);
    }
    let o = sim.outputs();
    let last_minute = &ratios[ratios.len() - 600..];
    let (lo, hi) = last_minute
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    println!(
        "design ratio {design:.2}; free-wheeling after 120 s: ratio {:.2} (last minute {lo:.2}–{hi:.2}), aero torque {:.0} N m, power {:.0} W, depth {:.2} m",
        o.rotors[0].tip_speed_ratio, o.rotors[0].hydro_torque, o.rotors[0].power, o.depth
    );
    assert!(lo > 1.2 * design && hi < 40.0, "{lo}–{hi}");
    assert!((hi - lo) < 0.02 * hi, "still running up: {lo}–{hi}");
    assert_eq!(o.rotors[0].power, 0.0);
    assert!(
        o.rotors[0].hydro_torque.abs() < 0.02 * 3.0e5,
        "{}",
        o.rotors[0].hydro_torque
    );
}

#[test]
fn an_external_generator_torque_shows_in_the_outputs_as_soon_as_it_is_set() {
    // The model description declares the generator torque and the power as depending directly
    // on the torque input: a read after a set must see it, from the start on.
    let p = Parameters {
        generator_control: GeneratorControl::External,
        ..Parameters::default()
    };
    let mut sim = Simulation::new(p, Inputs::default(), 0.0).unwrap().0;
    assert_eq!(sim.outputs().rotors[0].generator_torque, 0.0);
    assert_eq!(sim.outputs().rotors[0].power, 0.0);
    let mut inputs = Inputs::default();
    inputs.set_generator_torques([123_456.0, 654_321.0]);
    sim.set_inputs(inputs).unwrap();
    let o = sim.outputs();
    assert_eq!(o.rotors.map(|r| r.generator_torque), [123_456.0, 654_321.0]);
    for r in o.rotors {
        assert!((r.power - 0.98 * r.generator_torque * r.speed).abs() < 1e-6 * r.power);
    }
}
