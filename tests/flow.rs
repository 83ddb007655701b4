//! The flow field as the turbine sees it: shear between the hubs.

use dual_rotor_oct::fmi::values::Values;
use dual_rotor_oct::model::{Simulation, HUBS};
use dual_rotor_oct::physics::frames;

/// The FMU's default parameters (the variable table's start values) with `shear`.
fn sheared(shear: f64) -> Simulation {
    let mut p = Values::start().parameters();
    p.current_shear = shear;
    let inputs = Values::start().inputs();
    Simulation::new(p, inputs, 0.0).unwrap().0
}

#[test]
fn hub_speeds_differ_by_the_shear_times_their_depth_difference() {
    let shear = 0.005;
    let mut sim = sheared(shear);
    for (roll, pitch) in [(10f64, 0f64), (0.0, 8.0), (-6.0, -4.0)] {
        let mut b = sim.body();
        b.attitude = frames::attitude(roll.to_radians(), pitch.to_radians(), 0.0);
        sim.set_body(&b);
        let o = sim.outputs();
        let depth = HUBS.map(|h| (b.position + b.attitude * h).z);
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
        for k in 0..2 {
            let u = 1.6 - shear * (depth[k] - 75.0);
            assert!((o.hub_flow_speed[k] - u).abs() < 1e-12);
        }
    }
}

#[test]
fn sheared_equilibrium_sits_where_the_profile_says() {
    // A current slowing with depth gives less thrust and less lift below 75 m; the static start
    // accounts for it (with the rotors' wake in its rotating steady state, each radius averaged
    // over the blades), so a minute of constant inputs leaves the body where it started
    // (measured: 3 mm and 0.02°).
    let mut sim = sheared(0.002);
    let start = sim.outputs();
    sim.advance(60.0).unwrap();
    let end = sim.outputs();
    assert!((end.depth - start.depth).abs() < 0.1, "{} → {}", start.depth, end.depth);
    assert!((end.pitch - start.pitch).abs() < 0.1f64.to_radians());
    // The hubs sit below 75 m, so they see less than 1.6 m/s.
    assert!(start.hub_flow_speed[0] < 1.6);
}

