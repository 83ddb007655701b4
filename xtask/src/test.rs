//! `cargo xtask test`: every test the project has, Rust and Python, against a fresh FMU.

use crate::{all_ok, cargo, exec, root, setup, Result};
use std::process::Command;

pub fn run() -> Result {
    setup::everything()?;
    // tests/fmi_import.rs and python/tests both load target/fmu/DualRotorOCT.fmu, the win64
    // tests its binaries/win64 under Wine.
    let fmu = crate::fmu::run(crate::fmu::Binaries::Every)?;
    eprintln!("xtask: FMU at {}", fmu.display());
    // Run both suites even if the first fails, so one run reports everything.
    let rust = exec(
        cargo()
            .env("DUAL_ROTOR_OCT_FMU", &fmu)
            // Release: the physics tests integrate minutes of simulated time.
            .args(["test", "--release", "--workspace"]),
    );
    let python = exec(
        Command::new(setup::venv_python())
            .current_dir(root())
            .env("MPLBACKEND", "Agg")
            .env("DUAL_ROTOR_OCT_FMU", &fmu)
            .args(["-m", "pytest", "python/tests", "-q"]),
    );
    all_ok([rust, python])
}
