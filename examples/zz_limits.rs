use dual_rotor_oct::fmi::snapshot::Core;
use dual_rotor_oct::model::Simulation;
fn run(label: &str, fills: (f64, f64), speeds: &[(f64, f64)], dur: f64) {
    let core = Core::new();
    let p = core.values.parameters();
    let mut i = core.values.inputs();
    i.fill_fore = fills.0;
    i.fill_aft = fills.1;
    i.flow_speed = speeds[0].1;
    let (mut sim, w) = match Simulation::new(p, i.clone(), 0.0) {
        Ok(s) => s,
        Err(e) => {
            println!("{label}: new error {e}");
            return;
        }
    };
    if let Some(w) = w {
        println!("{label}: warning {w}");
    }
    let mut t = 0.0;
    let mut maxs = 0f64;
    let mut maxtsr = 0f64;
    let mut mind = f64::MAX;
    let mut maxaoa = 0f64;
    while t < dur {
        for &(ts, v) in speeds {
            if (t - ts).abs() < 1e-9 {
                i.flow_speed = v;
                sim.set_inputs(i.clone());
            }
        }
        if let Err(e) = sim.advance(0.1) {
            println!("{label}: t={t:.1} error {e}");
            return;
        }
        t += 0.1;
        let o = sim.outputs();
        maxs = maxs.max(o.rotors[0].speed.abs());
        maxtsr = maxtsr.max(o.rotors[0].tip_speed_ratio.abs());
        mind = mind.min(o.depth);
        let _ = &mut maxaoa;
        if (t % 100.0) < 0.1 {
            println!("{label} t={t:.0} depth {:.2} pitch {:.2} speed {:.3} tsr {:.2} power {:.0} cp {:.3} nb {:.0} T {:.0}", o.depth, o.pitch, o.rotors[0].speed, o.rotors[0].tip_speed_ratio, o.rotors[0].power, o.rotors[0].cp, o.net_buoyancy, o.cable_tension_top);
        }
    }
    println!("{label}: done max speed {maxs:.3} max tsr {maxtsr:.2} min depth {mind:.2}");
}
fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    if which.contains('s') {
        run("surface", (0.0, 0.0), &[(0.0, 1.6)], 600.0);
    }
    if which.contains('b') {
        run("seabed", (1.0, 1.0), &[(0.0, 1.6)], 1200.0);
    }
    if which.contains('d') {
        run("stall", (0.5, 0.5), &[(0.0, 1.6), (60.0, 10.0)], 400.0);
    }
    if which.contains('z') {
        run("zero", (0.5, 0.5), &[(0.0, 1.6), (60.0, 0.0)], 400.0);
    }
    if which.contains('r') {
        run("fast", (0.5, 0.5), &[(0.0, 10.0)], 400.0);
    }
}
