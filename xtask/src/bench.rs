//! `cargo xtask bench`: the model's real-time factors, in release (about a minute on two cores
//! once built, 3–4 minutes from a cold target directory; `docs/performance.md` records and reads
//! the numbers):
//!
//! 1. `examples/realtime_factor.rs`: the whole model at 10/20/40 cable segments and with
//!    turbulence, the start's cost and the cable's own cost per simulated second;
//! 2. `benches/cost_curves.rs`: the real-time factor of the turbulent model against
//!    `cable_segments` and `blade_elements`, the cost per solver step and its fitted slopes, and
//!    the turbulence field's generation as a share of a 20-minute run;
//! 3. `python/bench.py`: 20 minutes of the turbulent model through FMPy's simulate_fmu on the
//!    packaged FMU, the figure the performance targets are stated for.
//!
//! The per-module costs are criterion benchmarks of their own: `cargo bench --bench modules`.

use crate::setup::{self, Needs};
use crate::{cargo, exec, python_on_fmu, section, Result};
use std::time::Instant;

pub fn run() -> Result {
    let clock = Instant::now();
    // The example and the benches build the dev-dependencies, which need libclang.
    setup::run(Needs::Developing)?;
    section("real-time factors (examples/realtime_factor.rs)");
    exec(cargo().args([
        "run",
        "--release",
        "--quiet",
        "--example",
        "realtime_factor",
    ]))?;

    section("cost curves (benches/cost_curves.rs)");
    exec(cargo().args(["bench", "--quiet", "--bench", "cost_curves"]))?;

    section("through the FMU with FMPy (python/bench.py)");
    python_on_fmu("bench.py", std::iter::empty::<&str>())?;
    eprintln!("xtask: bench took {:.0} s", clock.elapsed().as_secs_f64());
    Ok(())
}
