//! The default solver step and wake interval against ones four times smaller: depth, pitch
//! and power agree within 1 % over the baseline with a ballast step and over a turbulent run.

use dual_rotor_oct::model::{Inputs, Parameters, Simulation};

/// Depth, pitch and total power every second of a 300 s run with parameters `p`.
fn run(mut p: Parameters, turbulence: f64, fill_step: bool) -> Vec<[f64; 3]> {
    p.turbulence_intensity = turbulence;
    let inputs = Inputs::default();
    let (mut sim, _) = Simulation::new(p, inputs.clone(), 0.0).unwrap();
    (0..300)
        .map(|t| {
            if fill_step && t == 30 {
                sim.set_inputs(Inputs {
                    fill_fore: 0.6,
                    fill_aft: 0.4,
                    ..inputs.clone()
                })
                .unwrap();
            }
            sim.advance(1.0).unwrap();
            let o = sim.outputs();
            [o.depth, o.pitch, o.rotors[0].power + o.rotors[1].power]
        })
        .collect()
}

/// The default parameters against `finer`, over a run with `turbulence` and maybe a ballast
/// step.
fn compare(finer: Parameters, turbulence: f64, fill_step: bool) {
    let coarse = run(Parameters::default(), turbulence, fill_step);
    let fine = run(finer, turbulence, fill_step);
    let range = |k: usize| {
        let v = fine.iter().map(|r| r[k]);
        v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
    };
    let worst = |k: usize| {
        coarse
            .iter()
            .zip(&fine)
            .map(|(c, f)| (c[k] - f[k]).abs())
            .fold(0.0, f64::max)
    };
    let mean_power = fine.iter().map(|r| r[2]).sum::<f64>() / fine.len() as f64;
    let (depth, pitch, power) = (worst(0), worst(1), worst(2));
    eprintln!(
        "TI {turbulence}, fill step {fill_step}: worst difference depth {depth:.4} m (range {:.2} m), pitch {:.4}° (range {:.2}°), power {:.2} kW (mean {:.1} kW)",
        range(0),
        pitch.to_degrees(),
        range(1).to_degrees(),
        power / 1e3,
        mean_power / 1e3
    );
    // 1 % of the quantity's size: the depth itself, the pitch's excursion over the run, the
    // mean power.
    assert!(depth < 0.01 * fine[0][0], "depth {depth} m");
    assert!(
        pitch < 0.01 * range(1).max(1f64.to_radians()),
        "pitch {pitch} rad"
    );
    assert!(power < 0.01 * mean_power, "power {power} W");
}

fn quarter_step() -> Parameters {
    let mut p = Parameters::default();
    p.solver_step /= 4.0;
    p
}

fn quarter_wake_interval() -> Parameters {
    let mut p = Parameters::default();
    p.wake_interval /= 4.0;
    p
}

#[test]
fn default_step_agrees_with_a_four_times_smaller_one_after_a_ballast_step() {
    compare(quarter_step(), 0.0, true);
}

#[test]
fn default_step_agrees_with_a_four_times_smaller_one_in_turbulence() {
    compare(quarter_step(), 0.1, false);
}

#[test]
fn default_wake_interval_agrees_with_a_four_times_smaller_one_in_turbulence() {
    compare(quarter_wake_interval(), 0.1, false);
}
