//! The turbine driven to its physical limits: to the surface, into deep stall by a sudden
//! fast current, to flows beyond any ocean's, and a diverged solution. Each either keeps
//! finite, physical outputs or stops with a message that says what happened. (The seabed is
//! `body_dynamics.rs`'s `reaching_the_seabed_stops_the_run_with_the_reason`; through the FMI,
//! such a stop is fmi2Error and the error state, `tests/call_matrix.rs`.)

use dual_rotor_oct::fmi::values::Values;
use dual_rotor_oct::model::{Inputs, Outputs, Parameters, Simulation};
use nalgebra::Vector3;

/// Every output finite, by the check fmi2DoStep makes before it stores them.
fn assert_finite(o: &Outputs, t: f64) {
    if let Some(name) = Values::non_finite_output(o) {
        panic!("output {name} is not finite at t = {t} s");
    }
}

/// Runs in 0.1 s steps to `end`, with the flow speed changed to `speed` at `at`, calling
/// `each` with the time and outputs after every step.
fn run(
    sim: &mut Simulation,
    end: f64,
    change: Option<(f64, f64)>,
    mut each: impl FnMut(f64, &Outputs),
) {
    let mut inputs = Inputs::default();
    while sim.time() < end - 1e-9 {
        if let Some((at, speed)) = change {
            if (sim.time() - at).abs() < 1e-6 {
                inputs.flow_speed = speed;
                sim.set_inputs(inputs.clone()).unwrap();
            }
        }
        sim.advance(0.1).unwrap_or_else(|e| panic!("{e}"));
        let o = sim.outputs();
        assert_finite(&o, sim.time());
        each(sim.time(), &o);
    }
}

fn default_start() -> Simulation {
    Simulation::new(Parameters::default(), Inputs::default(), 0.0)
        .unwrap()
        .0
}

#[test]
fn current_stopping_floats_the_turbine_to_the_surface_with_its_buoyancy_reduced() {
    // With the current gone the wing and rotors no longer hold the positively buoyant body
    // down: it rises until part of it is out of the water, where the net buoyancy falls to what
    // the hanging cable's weight takes, instead of the submerged value.
    let mut sim = default_start();
    let submerged = sim.outputs().net_buoyancy;
    let (mut shallowest, mut last) = (f64::INFINITY, None);
    run(&mut sim, 400.0, Some((10.0, 0.0)), |_, o| {
        shallowest = shallowest.min(o.depth);
        last = Some(o.clone());
    });
    let o = last.unwrap();
    println!(
        "submerged net buoyancy {submerged:.0} N; after 400 s: depth {:.2} m (shallowest {shallowest:.2}), net buoyancy {:.0} N, top tension {:.0} N",
        o.depth, o.net_buoyancy, o.cable_tension_top
    );
    // The tank's radius is 1.1 m and the rotor rims reach 10.6 m above the body origin: at a
    // few metres' depth the rotors and the wing's tips are through the surface.
    assert!(o.depth < 5.0 && shallowest > -2.0, "{o:?}");
    assert!(
        o.net_buoyancy < 0.5 * submerged,
        "{} vs {submerged}",
        o.net_buoyancy
    );
    // Floating, the buoyancy left over carries the cable: vertical balance within the cable's
    // top tension (the body is nearly still: its vertical rate under 2 cm/s).
    assert!(o.depth_rate.abs() < 0.02, "{}", o.depth_rate);
    assert!(o.net_buoyancy <= o.cable_tension_top * 1.05, "{o:?}");
}

#[test]
fn a_sudden_fast_current_stalls_the_rotors_and_they_recover() {
    // From 1.6 to 10 m/s in one step: the rotors, still turning at their 1.6 m/s speed, see a
    // tip-speed ratio near 1.5, the blades in deep stall, and the driving torque spins them up
    // within a few steps while the body surges downstream on the stretching cable; under the
    // generator's Kω² law they settle back at their design ratio.
    let mut sim = default_start();
    let design = sim.outputs().rotors[0].tip_speed_ratio;
    let (mut lowest, mut fastest) = (f64::INFINITY, 0.0f64);
    run(&mut sim, 150.0, Some((10.0, 10.0)), |t, o| {
        if t > 10.0 {
            lowest = lowest.min(o.rotors[0].tip_speed_ratio);
            fastest = fastest.max(o.velocity_x.hypot(o.depth_rate));
        }
    });
    let o = sim.outputs();
    println!(
        "design ratio {design:.2}; lowest after the jump {lowest:.2}; after 140 s at 10 m/s {:.2}, power {:.0} kW, cp {:.3}, body speed at most {fastest:.2} m/s",
        o.rotors[0].tip_speed_ratio,
        o.rotors[0].power / 1e3,
        o.rotors[0].cp
    );
    assert!(
        lowest < 0.6 * design,
        "the jump did not stall the rotor: {lowest}"
    );
    assert!(
        (o.rotors[0].tip_speed_ratio / design - 1.0).abs() < 0.05,
        "{}",
        o.rotors[0].tip_speed_ratio
    );
    // Betz's bound on a steady power coefficient.
    assert!(
        o.rotors[0].cp > 0.0 && o.rotors[0].cp < 16.0 / 27.0,
        "{}",
        o.rotors[0].cp
    );
}

#[test]
fn flows_up_to_the_interface_limit_stay_stable() {
    // The rotors' held loads make their spin explicit with a rate growing with the flow speed:
    // without the flow-dependent sub-step, 0.1 s steps diverged from 5.5 m/s. With it, every
    // accepted flow_speed runs; 10 m/s is beyond any ocean current.
    for speed in [4.0, 7.0, 10.0] {
        let inputs = Inputs {
            flow_speed: speed,
            ..Inputs::default()
        };
        let (mut sim, _) = Simulation::new(Parameters::default(), inputs, 0.0).unwrap();
        let design = sim.outputs().rotors[0].tip_speed_ratio;
        run(&mut sim, 60.0, None, |_, _| {});
        let o = sim.outputs();
        println!(
            "{speed} m/s: depth {:.1} m, tip-speed ratio {:.2} (start {design:.2}), top tension {:.3e} N",
            o.depth, o.rotors[0].tip_speed_ratio, o.cable_tension_top
        );
        assert!((o.rotors[0].tip_speed_ratio / design - 1.0).abs() < 0.02);
    }
}

#[test]
fn a_diverged_motion_is_stopped_with_what_diverged() {
    // A motion no flow can drive, set by hand: the next step must say it diverged, not pass
    // it on as a position or a seabed contact.
    for (label, kick) in [
        (
            "body speed",
            BodyKick::Velocity(Vector3::new(400.0, 0.0, 0.0)),
        ),
        (
            "body rotation rate",
            BodyKick::Rate(Vector3::new(0.0, 300.0, 0.0)),
        ),
    ] {
        let mut sim = default_start();
        let mut b = sim.body();
        match kick {
            BodyKick::Velocity(v) => b.velocity = v,
            BodyKick::Rate(w) => b.rate = w,
        }
        sim.place_body(&b);
        let why = sim.advance(0.1).expect_err(label);
        println!("{label} kicked: {why}");
        assert!(
            why.contains("diverged") && why.contains("solver_step"),
            "{why}"
        );
    }
}

enum BodyKick {
    Velocity(Vector3<f64>),
    Rate(Vector3<f64>),
}
