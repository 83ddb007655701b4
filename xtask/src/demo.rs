//! `cargo xtask demo`: build the FMU and simulate the default scenario with FMPy.

use crate::{exec, root, setup, target_dir, Result};
use std::process::Command;

/// `starts` are NAME=VALUE start values for the FMU's inputs and parameters.
pub fn run(starts: &[String]) -> Result {
    if let Some(bad) = starts.iter().find(|s| !s.contains('=')) {
        return Err(format!(
            "demo arguments are NAME=VALUE start values, got {bad:?}"
        ));
    }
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
            .arg(&out)
            .args(starts.iter().flat_map(|s| ["--start", s.as_str()])),
    )
}
