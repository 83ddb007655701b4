//! A run to profile: the FMU's default model with TI 10 % turbulence for 1200 s, in 0.1 s
//! communication steps with every output computed after each, as `fmi2DoStep` does.
//!
//!     cargo build --release --example profile_run
//!     perf record -g target/release/examples/profile_run
//!     perf report --no-children --stdio
//!
//! (`docs/performance.md` lists what it found.) An optional argument sets the simulated span [s].

use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let span: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("the span is a number of seconds"))
        .unwrap_or(1200.0);
    let parameters = Parameters {
        turbulence_intensity: 0.1,
        ..Parameters::default()
    };
    let clock = Instant::now();
    let (mut sim, warning) = Simulation::new(parameters, Inputs::default(), 0.0).unwrap();
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let start = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let steps = (span / 0.1).round() as usize;
    for _ in 0..steps {
        sim.advance(0.1).unwrap();
        black_box(sim.outputs());
    }
    let wall = clock.elapsed().as_secs_f64();
    println!(
        "start {start:.3} s, {span} s simulated in {wall:.3} s: {:.0}× real time (start excluded), depth {:.2} m",
        span / wall,
        sim.outputs().depth
    );
}
