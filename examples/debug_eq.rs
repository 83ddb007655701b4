use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
fn main() {
    for n in [4usize, 10, 20, 40, 80, 200] {
        for eq in [false, true] {
            let p = Parameters {
                initial_depth: 75.0,
                solver_step: 0.02,
                cable_segments: n,
                cable_length: 607.0,
                seabed_depth: 325.0,
                start_at_equilibrium: eq,
            };
            let i = Inputs {
                flow_speed: 1.6,
                fill_fore: 0.5,
                fill_aft: 0.5,
            };
            let t = std::time::Instant::now();
            match Simulation::new(p, i, 0.0) {
                Ok((s, w)) => {
                    if let Some(w) = w {
                        println!("warning: {w}");
                    }
                    let o = s.outputs();
                    println!(
                        "n={n} eq={eq} depth {:.4} x {:.3} pitch {:.4} Ttop {:.2} in {:?}",
                        o.depth,
                        o.x,
                        o.pitch.to_degrees(),
                        o.cable_tension_top,
                        t.elapsed()
                    )
                }
                Err(e) => println!("n={n} eq={eq} err {e}"),
            }
        }
    }
}
