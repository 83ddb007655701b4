//! `cargo xtask paper`: build the FMU and run the seed paper's cases through it with FMPy
//! (`python/paper.py`): Table 3, Fig. 3, Fig. 4 (closed loop) and the slides' turbulence and shear
//! cases. It writes one CSV per case and the figures into target/paper/, copies the figures to
//! docs/figures/ and rewrites the generated `<!-- paper:... -->` blocks of docs/validation.md.

use crate::{python_on_fmu, root, target_dir, Result};
use std::ffi::OsString;
use std::time::Instant;

/// `extra` are passed on to python/paper.py (e.g. `--jobs 1`).
pub fn run(extra: &[String]) -> Result {
    let started = Instant::now();
    let mut args: Vec<OsString> = vec![
        "--out".into(),
        target_dir().join("paper").into(),
        "--doc".into(),
        root().join("docs/validation.md").into(),
    ];
    args.extend(extra.iter().map(OsString::from));
    let result = python_on_fmu("paper.py", args);
    println!(
        "cargo xtask paper: wall time {:.1} s (setup, FMU build and cases)",
        started.elapsed().as_secs_f64()
    );
    result
}
