//! `cargo xtask sweep`: setup + fmu, then `python/sweep.py` with the arguments passed through
//! (the swept values, `--workers N` or `--scheduler ADDRESS`, `--out DIR`; see its `--help`).

use crate::{exec, root, setup, Result};
use std::process::Command;

pub fn run(args: &[String]) -> Result {
    setup::run()?;
    let fmu = crate::fmu::run()?;
    exec(
        Command::new(setup::venv_python())
            .current_dir(root())
            // Headless: the summary plots never try to open a display.
            .env("MPLBACKEND", "Agg")
            .arg(root().join("python/sweep.py"))
            .arg("--fmu")
            .arg(&fmu)
            .args(args),
    )
}
