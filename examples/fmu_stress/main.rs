//! Stress runs of the FMU's shared library, loaded with dlopen as an importer loads it; run by
//! `cargo xtask stress`:
//!
//! - `fmu_stress cycles LIBRARY`: 1000 instance lives in one process, for valgrind (cycles.rs);
//! - `fmu_stress soak LIBRARY`: 24 hours of simulated time with turbulence, every output finite
//!   and the resident memory flat (soak.rs).

mod cycles;
mod library;
mod soak;

use dual_rotor_oct::fmi::variables::{Causality, VarType, VARIABLES};
use library::Fmu;
use std::path::Path;
use std::process::ExitCode;

/// A file URI for the resource location; the model reads no resources, so any directory does.
const RESOURCES: &str = "file:///tmp";

const USAGE: &str = "usage: fmu_stress cycles|soak LIBRARY (target/release/libdual_rotor_oct.so)";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.as_slice() {
        [what, library] => Fmu::open(Path::new(library)).and_then(|fmu| match what.as_str() {
            "cycles" => cycles::run(&fmu),
            "soak" => soak::run(&fmu),
            _ => Err(USAGE.into()),
        }),
        _ => Err(USAGE.into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("fmu_stress: {message}");
            ExitCode::FAILURE
        }
    }
}

/// The value references of every Real output, as an importer reads them after each step.
fn real_outputs() -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .map(|v| v.vr)
        .collect()
}
