//! Real-time factors of the model, run by `cargo xtask bench`: simulated seconds per wall-clock
//! second for the whole turbine at several cable resolutions and with turbulence, the cost of
//! the start (static equilibrium, plus the turbulence field when on), and the cable's own cost
//! per simulated second. Wall-clock figures: run on a quiet
//! machine and compare ratios, not absolute times, between machines.

use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
use dual_rotor_oct::physics::flow::Flow;
use dual_rotor_oct::physics::mooring::cable::{Cable, IMPLICIT_SUBSTEP};
use nalgebra::Vector3;
use std::time::Instant;

/// The FMU's defaults (the variable table's start values) with `segments` and `turbulence`.
fn parameters(segments: usize, turbulence: f64) -> Parameters {
    Parameters {
        cable_segments: segments,
        turbulence_intensity: turbulence,
        ..Parameters::default()
    }
}

fn main() {
    let inputs = Inputs {
        flow_speed: 1.6,
        fill_fore: 0.5,
        fill_aft: 0.5,
        depth_ref: 75.0,
        ..Inputs::default()
    };
    println!(
        "whole model (two rotors of 15 elements per blade with dynamic wake, wing, hull, cable),"
    );
    let defaults = Parameters::default();
    println!(
        "1.6 m/s, 50/50, solver_step {} s, wake_interval {} s, 1 s communication steps",
        defaults.solver_step, defaults.wake_interval
    );
    println!(
        "{:>9} {:>6} {:>14} {:>16} {:>16}",
        "segments", "TI", "start", "simulated", "real-time factor"
    );
    for (segments, turbulence) in [(10, 0.0), (20, 0.0), (40, 0.0), (20, 0.1)] {
        let start = Instant::now();
        let (mut sim, _) =
            Simulation::new(parameters(segments, turbulence), inputs.clone(), 0.0).unwrap();
        let init = start.elapsed().as_secs_f64();
        let span = 600.0;
        let start = Instant::now();
        for _ in 0..span as usize {
            sim.advance(1.0).unwrap();
        }
        let wall = start.elapsed().as_secs_f64();
        println!(
            "{segments:>9} {:>5.0}% {:>12.3} s {:>14.0} s {:>15.0}×",
            turbulence * 100.0,
            init,
            span,
            span / wall
        );
    }

    // The cable alone, top held still: its share of a simulated second.
    let step = defaults.solver_step;
    println!("\ncable alone, 20 segments, sub-cycled over {step} s body steps");
    let props = dual_rotor_oct::design::Design::seed().cable_properties(607.0);
    let anchor = Vector3::new(0.0, 0.0, 325.0);
    let top = Vector3::new(500.0, 0.0, 77.0);
    let nodes = Cable::catenary_shape(&props, &anchor, &top, 20).unwrap();
    let mut cable = Cable::new(props, &nodes, 325.0);
    let flow = Flow::uniform(1.6);
    cable.solve_static(&flow, 0.0, 1e-9).unwrap();
    let steps = (600.0 / step).round() as usize;
    let start = Instant::now();
    for k in 0..steps {
        cable.advance(step, &top, &top, &flow, k as f64 * step);
    }
    let per_second = start.elapsed().as_secs_f64() / (steps as f64 * step);
    let substeps = (step / IMPLICIT_SUBSTEP * (1.0 - 1e-12)).ceil();
    println!(
        "{:.1} µs of wall time per simulated second ({:.0} sub-steps of {:.2} ms each)",
        per_second * 1e6,
        substeps / step,
        step / substeps * 1e3
    );
}
