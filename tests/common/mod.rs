//! What the import-side tests share.

use std::path::PathBuf;

/// The FMU `cargo xtask fmu` writes (DUAL_ROTOR_OCT_FMU overrides it, as for the Python tests),
/// which must exist.
pub fn packaged_fmu() -> PathBuf {
    let path = match std::env::var_os("DUAL_ROTOR_OCT_FMU") {
        Some(path) => PathBuf::from(path),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fmu/DualRotorOCT.fmu"),
    };
    assert!(
        path.is_file(),
        "{} is missing: run `cargo xtask fmu` first",
        path.display()
    );
    path
}
