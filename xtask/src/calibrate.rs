//! `cargo xtask calibrate`: setup + fmu, then `python/calibrate.py`: named design-file constants
//! fitted to targets on the seed paper's cases through the FMU (scipy's least squares, the cases
//! on a Dask LocalCluster). By default the calibration of designs/paper_fit.calibration.toml,
//! which rewrites designs/paper_fit.toml; the report goes to target/calibrate/report.md.

use crate::{python_on_fmu, target_dir, Result};
use std::ffi::OsString;
use std::time::Instant;

/// `extra` are passed on to python/calibrate.py (`--config FILE`, `--output FILE`,
/// `--workers N`; a later `--report DIR` replaces the default).
pub fn run(extra: &[String]) -> Result {
    let started = Instant::now();
    let mut args: Vec<OsString> = vec!["--report".into(), target_dir().join("calibrate").into()];
    args.extend(extra.iter().map(OsString::from));
    let result = python_on_fmu("calibrate.py", args);
    println!(
        "cargo xtask calibrate: wall time {:.1} s (setup, FMU build and fit)",
        started.elapsed().as_secs_f64()
    );
    result
}
