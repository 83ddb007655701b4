//! Cost curves of the full model (both rotors with dynamic wake, wing, hull, cable, TI 10 %
//! turbulence), run by `cargo xtask bench` (also by `cargo bench`; by hand
//! `cargo bench --bench cost_curves [-- cable|blades|turbulence]`):
//!
//! - the real-time factor of 300 simulated seconds against `cable_segments` 10/20/40/80 (at 15
//!   blade elements) and against `blade_elements` 5/10/15/20/30/40 (at 20 segments), with the
//!   cost of one solver step (the default `solver_step`) and the least-squares slope per
//!   segment and per element;
//! - the turbulence field's generation time as a share of the default 20-minute run.
//!
//! Each case starts once (the static start is not timed) and its 300 s run is repeated on
//! clones of the started simulation; the best repeat is kept, the machine being shared.
//! Communication steps of 0.1 s, as the FMPy run of `python/bench.py`.

use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
use dual_rotor_oct::physics::flow::turbulence::TurbulenceField;
use dual_rotor_oct::physics::mooring::cable::IMPLICIT_SUBSTEP;
use std::hint::black_box;
use std::time::Instant;

const SPAN: f64 = 300.0;
const COMMUNICATION_STEP: f64 = 0.1;
const REPEATS: usize = 3;

/// The default FMU parameters with TI 10 %, at `segments` and `elements`.
fn parameters(segments: usize, elements: usize) -> Parameters {
    Parameters {
        cable_segments: segments,
        blade_elements: elements,
        turbulence_intensity: 0.1,
        ..Parameters::default()
    }
}

fn start(p: Parameters) -> (Simulation, f64) {
    let clock = Instant::now();
    let (sim, warning) = Simulation::new(p, Inputs::default(), 0.0).unwrap();
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    (sim, clock.elapsed().as_secs_f64())
}

/// Best wall time of `REPEATS` runs of `span` simulated seconds from `sim`'s state.
fn best_run(sim: &Simulation, span: f64) -> f64 {
    let steps = (span / COMMUNICATION_STEP).round() as usize;
    (0..REPEATS)
        .map(|_| {
            let mut s = sim.clone();
            let clock = Instant::now();
            for _ in 0..steps {
                s.advance(COMMUNICATION_STEP).unwrap();
            }
            black_box(s.outputs());
            clock.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Least-squares line y = a + b x: (a, b, largest |residual| / mean y).
fn fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let worst = points
        .iter()
        .map(|p| (p.1 - a - b * p.0).abs())
        .fold(0.0, f64::max);
    (a, b, worst / my)
}

/// Runs one curve and prints its table; `x` names the varied quantity.
fn curve(title: &str, x: &str, cases: &[(usize, usize)], pick: impl Fn(usize, usize) -> usize) {
    println!("\n{title}");
    println!(
        "{:>9} {:>9} {:>10} {:>12} {:>16} {:>14}",
        x, "start", "simulated", "wall", "real-time factor", "per solver step"
    );
    let solver_step = Parameters::default().solver_step;
    let steps = SPAN / solver_step;
    let mut points = Vec::new();
    // The cable's cost goes as segments × sub-steps (its explicit step shrinks with the
    // segment length), so its curve is also fitted against that product.
    let mut work = Vec::new();
    for &(segments, elements) in cases {
        let (sim, init) = start(parameters(segments, elements));
        let wall = best_run(&sim, SPAN);
        let per_step = wall / steps * 1e6;
        let n = pick(segments, elements);
        points.push((n as f64, per_step));
        let extra = if x == "segments" {
            let substeps = (solver_step / IMPLICIT_SUBSTEP * (1.0 - 1e-12)).ceil();
            work.push((n as f64 * substeps, per_step));
            format!("   ({substeps} cable sub-steps per step)")
        } else {
            String::new()
        };
        println!(
            "{n:>9} {init:>7.2} s {SPAN:>8.0} s {wall:>10.3} s {:>15.0}× {per_step:>11.2} µs{extra}",
            SPAN / wall
        );
    }
    let (a, b, worst) = fit(&points);
    println!(
        "least-squares line: {a:.2} µs + {b:.3} µs per {} (largest residual {:.1} % of the mean step)",
        x.trim_end_matches('s'),
        worst * 100.0
    );
    if !work.is_empty() {
        let (a, b, worst) = fit(&work);
        println!(
            "against segments × cable sub-steps: {a:.2} µs + {:.1} ns per segment sub-step (largest residual {:.1} %)",
            b * 1e3,
            worst * 100.0
        );
    }
}

fn turbulence_share() {
    println!("\nturbulence field generation against the default 20-minute run (TI 10 %, 20 segments, 15 elements)");
    let (sim, init) = start(parameters(20, 15));
    let spec = sim.flow().turbulence().unwrap().spec().clone();
    let generation = (0..5)
        .map(|_| {
            let clock = Instant::now();
            black_box(TurbulenceField::generate(&spec).unwrap());
            clock.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let run = best_run(&sim, 1200.0);
    let total = init + run;
    println!(
        "generation {:.1} ms (best of 5); start with it {:.3} s; 1200 s run {:.3} s ({:.0}× real time)",
        generation * 1e3,
        init,
        run,
        1200.0 / run
    );
    println!(
        "generation share: {:.1} % of start + run ({:.3} s), {:.1} % of the start",
        generation / total * 100.0,
        total,
        generation / init * 100.0
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a bare word picks the parts to run.
    let picks: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let wants = |part: &str| picks.is_empty() || picks.iter().any(|p| p == part);
    println!(
        "full model (both rotors, dynamic wake, wing, hull, cable), TI 10 %, seed 1, 1.6 m/s, 50/50,"
    );
    println!(
        "solver_step {} s, wake_interval {} s, {COMMUNICATION_STEP} s communication steps, {SPAN} s per case, best of {REPEATS}; start not timed",
        Parameters::default().solver_step,
        Parameters::default().wake_interval
    );
    if wants("cable") {
        curve(
            "against cable_segments (blade_elements 15)",
            "segments",
            &[(10, 15), (20, 15), (40, 15), (80, 15)],
            |segments, _| segments,
        );
    }
    if wants("blades") {
        curve(
            "against blade_elements (cable_segments 20)",
            "elements",
            &[(20, 5), (20, 10), (20, 15), (20, 20), (20, 30), (20, 40)],
            |_, elements| elements,
        );
    }
    if wants("turbulence") {
        turbulence_share();
    }
}
