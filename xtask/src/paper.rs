//! `cargo xtask paper`: build the FMU and run the seed paper's cases through it with FMPy
//! (`python/paper.py`): Table 3, Fig. 3, Fig. 4 (closed loop) and the slides' turbulence and shear
//! cases. It writes one CSV per case and the figures into target/paper/, copies the figures to
//! docs/figures/ and rewrites the generated `<!-- paper:... -->` blocks of docs/validation.md.

use crate::{exec, root, setup, target_dir, Result};
use std::process::Command;
use std::time::Instant;

/// `extra` are passed on to python/paper.py (e.g. `--jobs 1`).
pub fn run(extra: &[String]) -> Result {
    let started = Instant::now();
    setup::run()?;
    let fmu = crate::fmu::run()?;
    let result = exec(
        Command::new(setup::venv_python())
            .current_dir(root())
            // Headless: never try to open a display.
            .env("MPLBACKEND", "Agg")
            .arg(root().join("python/paper.py"))
            .arg("--fmu")
            .arg(&fmu)
            .arg("--out")
            .arg(target_dir().join("paper"))
            .arg("--doc")
            .arg(root().join("docs/validation.md"))
            .args(extra),
    );
    println!(
        "cargo xtask paper: wall time {:.1} s (setup, FMU build and cases)",
        started.elapsed().as_secs_f64()
    );
    result
}
