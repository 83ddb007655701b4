use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
use std::time::Instant;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|x| x.parse().unwrap()).collect();
    let (v, ff, fa, tend) = (a[0], a[1], a[2], a[3]);
    let p = Parameters { initial_depth: 75.0, solver_step: 0.02, cable_segments: 20, cable_length: 607.0,
        seabed_depth: 325.0, start_at_equilibrium: true, pump_rate: 0.0, blade_elements: 15, rotor_senses: [1.0, -1.0] };
    let t0 = Instant::now();
    let (mut sim, w) = Simulation::new(p, Inputs { flow_speed: v, fill_fore: 0.5, fill_aft: 0.5 }, 0.0).unwrap();
    println!("start {:.2}s warning {:?}", t0.elapsed().as_secs_f64(), w);
    let pr = |sim: &Simulation| { let o = sim.outputs();
        println!("t {:6.0} depth {:7.2} x {:7.2} pitch {:6.2} roll {:6.2} yaw {:6.2} aoa {:5.2} lift {:7.1}k T {:6.1}k P1 {:6.1}k P2 {:6.1}k tsr {:5.2} Ttop {:6.1}k", sim.time(), o.depth, o.x, o.pitch.to_degrees(), o.roll.to_degrees(), o.yaw.to_degrees(), o.wing.angle_of_attack.to_degrees(), o.wing.lift/1e3, o.rotors[0].thrust/1e3, o.rotors[0].power/1e3, o.rotors[1].power/1e3, o.rotors[0].tip_speed_ratio, o.cable_tension_top/1e3); };
    pr(&sim);
    let t0 = Instant::now();
    let mut t = 0.0;
    while t < tend {
        if (t - 120.0).abs() < 1e-9 { sim.set_inputs(Inputs { flow_speed: v, fill_fore: ff, fill_aft: fa }); }
        sim.advance(10.0).unwrap(); t += 10.0;
        if (t as i64) % 60 == 0 { pr(&sim); }
    }
    println!("run {:.2}s for {tend} s", t0.elapsed().as_secs_f64());
}
