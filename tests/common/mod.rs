//! What the import-side tests share.

use std::path::PathBuf;

/// The FMU `cargo xtask fmu` writes (DUAL_ROTOR_OCT_FMU overrides it, as for the Python tests).
pub fn fmu_path() -> PathBuf {
    match std::env::var_os("DUAL_ROTOR_OCT_FMU") {
        Some(path) => PathBuf::from(path),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fmu/DualRotorOCT.fmu"),
    }
}
