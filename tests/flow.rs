//! The flow field as the turbine sees it: shear between the hubs.

use dual_rotor_oct::design::Design;
use dual_rotor_oct::model::{Files, Inputs, Parameters, Simulation};
use dual_rotor_oct::physics::body::frames;

/// The FMU's default parameters (the variable table's start values) with `shear`.
fn sheared(shear: f64) -> Simulation {
    let p = Parameters {
        current_shear: shear,
        ..Parameters::default()
    };
    Simulation::new(p, Inputs::default(), 0.0).unwrap().0
}

#[test]
fn hub_speeds_differ_by_the_shear_times_their_depth_difference() {
    let shear = 0.005;
    let mut sim = sheared(shear);
    for (roll, pitch) in [(10f64, 0f64), (0.0, 8.0), (-6.0, -4.0)] {
        let mut b = sim.body();
        b.attitude = frames::attitude(roll.to_radians(), pitch.to_radians(), 0.0);
        sim.place_body(&b);
        let o = sim.outputs();
        let depth = Design::seed()
            .hubs()
            .map(|h| (b.position + b.attitude * h).z);
        let expected = -shear * (depth[0] - depth[1]);
        let measured = o.hub_flow_speed[0] - o.hub_flow_speed[1];
        assert!(
            (measured - expected).abs() < 1e-12,
            "roll {roll}°, pitch {pitch}°: {measured} vs {expected}"
        );
        // Rolling starboard down puts hub 1 deeper, in slower water.
        if roll > 0.0 {
            assert!(measured < -0.03);
        }
        // The mean speed at each hub is the profile's.
        for (d, speed) in depth.iter().zip(o.hub_flow_speed) {
            let u = 1.6 - shear * (d - 75.0);
            assert!((speed - u).abs() < 1e-12);
        }
    }
}

#[test]
fn sheared_equilibrium_sits_where_the_profile_says() {
    // A current slowing with depth gives less thrust and less lift below 75 m, more above; the
    // static start
    // accounts for it (with the rotors' wake in its rotating steady state, each radius averaged
    // over the blades), so a minute of constant inputs leaves the body where it started
    // (measured: 3 mm and 0.02°).
    let mut sim = sheared(0.002);
    let start = sim.outputs();
    sim.advance(60.0).unwrap();
    let end = sim.outputs();
    assert!(
        (end.depth - start.depth).abs() < 0.1,
        "{} → {}",
        start.depth,
        end.depth
    );
    assert!((end.pitch - start.pitch).abs() < 0.1f64.to_radians());
    // The shear moves the equilibrium (72.95 m against 75.15 m without it: the hubs sit above
    // the reference depth, in faster water), and the hubs see the profile's speed there.
    let level = Simulation::new(Parameters::default(), Inputs::default(), 0.0)
        .unwrap()
        .0
        .outputs();
    assert!((start.depth - level.depth).abs() > 1.0);
    let hub = Design::seed().hubs()[0];
    let hub_depth = start.depth + hub.z * start.pitch.cos() - hub.x * start.pitch.sin();
    let u = 1.6 - 0.002 * (hub_depth - 75.0);
    assert!(
        (start.hub_flow_speed[0] - u).abs() < 1e-9,
        "{} vs {u}",
        start.hub_flow_speed[0]
    );
}

fn turbulent(seed: u64) -> Simulation {
    let p = Parameters {
        turbulence_intensity: 0.1,
        turbulence_seed: seed,
        ..Parameters::default()
    };
    Simulation::new(p, Inputs::default(), 0.0).unwrap().0
}

/// Depth, pitch and total power every second for `seconds`.
fn record(sim: &mut Simulation, seconds: usize) -> Vec<[f64; 3]> {
    (0..seconds)
        .map(|_| {
            sim.advance(1.0).unwrap();
            let o = sim.outputs();
            [o.depth, o.pitch, o.rotors[0].power + o.rotors[1].power]
        })
        .collect()
}

#[test]
fn a_seed_fixes_the_turbulent_run_and_another_seed_changes_it() {
    let a = record(&mut turbulent(7), 60);
    let b = record(&mut turbulent(7), 60);
    let c = record(&mut turbulent(8), 60);
    assert_eq!(a, b, "same seed, same run, bit for bit");
    let power_difference = (a[59][2] - c[59][2]).abs();
    assert!(power_difference > 1e3, "seed 8 vs 7: {power_difference} W");
    // And the field does reach the rotors: the power fluctuates.
    let p: Vec<f64> = a.iter().map(|r| r[2]).collect();
    let (lo, hi) = p
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
    // (measured: 4.9 % of the top value within this first minute)
    assert!(hi - lo > 0.02 * hi, "power range {lo}..{hi} W");
}

#[test]
fn a_stored_turbulent_run_resumes_bit_for_bit() {
    // What an FMU state holds: the simulation's state serialised, the field named by its spec
    // and regenerated when the simulation is rebuilt from the parameters.
    let mut sim = turbulent(3);
    record(&mut sim, 30);
    let blob = postcard::to_stdvec(&sim.state()).unwrap();
    let state = postcard::from_bytes(&blob).unwrap();
    let mut restored = Simulation::restore(
        Files::default(),
        sim.parameters().clone(),
        Inputs::default(),
        state,
    )
    .unwrap();
    assert!(
        blob.len() < 100_000,
        "the state carries the spec, not the field: {} B",
        blob.len()
    );
    assert_eq!(record(&mut sim, 30), record(&mut restored, 30));
}
