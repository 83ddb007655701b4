use dual_rotor_oct::fmi::values::Values;
use dual_rotor_oct::model::{Inputs, Simulation};
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|x| x.parse().unwrap()).collect();
    let mut p = Values::start().parameters();
    p.depth_control = true; p.turbulence_intensity = a[1]; p.pump_rate = a[2];
    let i = Values::start().inputs();
    let (mut sim, w) = Simulation::new(p, i.clone(), 0.0).unwrap();
    if w.is_some() { println!("{w:?}"); }
    for t in 0..1200 {
        if t == 0 { sim.set_inputs(Inputs { flow_speed: a[0], ..i.clone() }); }
        sim.advance(1.0).unwrap();
        if t % 120 == 119 { let o = sim.outputs(); println!("v {} t {} depth {:.2} pitch {:.2} fill {:.3} cmd {:.3} power1 {:.0}", a[0], t+1, o.depth, o.pitch.to_degrees(), o.fill_fore_actual, o.control_command, o.rotors[0].power/1e3); }
    }
}
