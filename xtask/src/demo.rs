//! `cargo xtask demo`: build the FMU and simulate the default scenario with FMPy.

use crate::{exec, root, setup, target_dir, Result};
use std::process::Command;

pub fn run() -> Result {
    setup::run()?;
    let fmu = crate::fmu::run()?;
    let out = target_dir().join("demo");
    exec(
        Command::new(setup::venv_python())
            .current_dir(root())
            // Headless: never try to open a display.
            .env("MPLBACKEND", "Agg")
            .arg(root().join("python/demo.py"))
            .arg("--fmu")
            .arg(&fmu)
            .arg("--out")
            .arg(&out),
    )
}
