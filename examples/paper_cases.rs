//! The seed paper's open-loop cases (Mokari et al., §3.1 Table 3 and §3.2 Fig. 3) run by the
//! model as it stands, printed next to the paper's values for `docs/validation.md`.
//!
//! Table 3: 1.6 m/s, start at the 50/50 static equilibrium, fills stepped at 120 s, 20 min.
//! Fig. 3: 50/50 fills, flow speed 1.0…2.2 m/s from the start, 20 min. The paper's power is read
//! as one generator's (docs/sources.md §10), so it stands next to `power_1`.

use dual_rotor_oct::model::{Inputs, Outputs, Parameters, Simulation};

/// The FMU's defaults, from the variable table.
fn parameters() -> Parameters {
    Parameters::default()
}

/// Final outputs and the peak power of generator 1 of a 1200 s run from the 50/50 start at
/// `speed`, with the fills stepped to `fills` at 120 s.
fn run(speed: f64, fills: (f64, f64)) -> (Outputs, f64) {
    let start = Inputs {
        flow_speed: speed,
        fill_fore: 0.5,
        fill_aft: 0.5,
        depth_ref: 75.0,
        ..Inputs::default()
    };
    let (mut sim, warning) = Simulation::new(parameters(), start, 0.0).unwrap();
    if let Some(w) = warning {
        eprintln!("{speed} m/s: {w}");
    }
    let mut peak: f64 = 0.0;
    for t in 0..1200 {
        if t == 120 {
            sim.set_inputs(Inputs {
                flow_speed: speed,
                fill_fore: fills.0,
                fill_aft: fills.1,
                depth_ref: 75.0,
                ..Inputs::default()
            })
            .unwrap();
        }
        sim.advance(1.0).unwrap();
        peak = peak.max(sim.outputs().rotors[0].power);
    }
    (sim.outputs(), peak)
}

fn main() {
    // (fore, aft) fills; the paper's final depth [m], pitch [deg], final power [kW].
    let table3 = [
        ((0.0, 0.0), 17.0, -5.0, 306.0),
        ((0.75, 0.25), 211.0, -6.0, 305.0),
        ((0.25, 0.75), 16.0, 6.0, 320.0),
        ((0.0, 1.0), 246.0, 40.0, 230.0),
        ((1.0, 0.0), 320.0, -11.0, 290.0),
        ((0.5, 0.5), 75.0, 0.0, 314.0),
        ((1.0, 1.0), 151.0, 6.0, 313.0),
    ];
    let cases: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = table3
            .iter()
            .map(|c| s.spawn(move || run(1.6, c.0)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    println!("Table 3 (1.6 m/s, fills stepped at 120 s, values at 1200 s)");
    println!("| fills (fore, aft) | depth [m] model / paper | pitch [°] model / paper | power_1 [kW] model / paper | total power [kW] |");
    println!("|---|---|---|---|---|");
    for (c, (o, _)) in table3.iter().zip(&cases) {
        println!(
            "| ({:.0} %, {:.0} %) | {:.1} / {:.0} | {:.1} / {:.0} | {:.0} / {:.0} | {:.0} |",
            c.0 .0 * 100.0,
            c.0 .1 * 100.0,
            o.depth,
            c.1,
            o.pitch.to_degrees(),
            c.2,
            o.rotors[0].power / 1e3,
            c.3,
            (o.rotors[0].power + o.rotors[1].power) / 1e3
        );
    }
    let speeds = [1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2];
    let runs: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = speeds
            .iter()
            .map(|&v| s.spawn(move || run(v, (0.5, 0.5))))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    println!("\nFig. 3 (50/50, constant flow speed, values at 1200 s; paper: ~100 kW at 1.0, ~900 kW at 2.2 m/s)");
    println!("| flow [m/s] | depth [m] | pitch [°] | power_1 [kW] | total power [kW] | λ | Cp | thrust_1 [kN] |");
    println!("|---|---|---|---|---|---|---|---|");
    for (v, (o, _)) in speeds.iter().zip(&runs) {
        let r = &o.rotors[0];
        println!(
            "| {v:.1} | {:.1} | {:.1} | {:.0} | {:.0} | {:.2} | {:.3} | {:.0} |",
            o.depth,
            o.pitch.to_degrees(),
            r.power / 1e3,
            (r.power + o.rotors[1].power) / 1e3,
            r.tip_speed_ratio,
            r.cp,
            r.thrust / 1e3
        );
    }
}
