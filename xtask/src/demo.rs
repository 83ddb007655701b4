//! `cargo xtask demo`: build the FMU and simulate the default scenario with FMPy.

use crate::{python_on_fmu, target_dir, Result};

/// `starts` are NAME=VALUE start values for the FMU's inputs and parameters.
pub fn run(starts: &[String]) -> Result {
    if let Some(bad) = starts.iter().find(|s| !s.contains('=')) {
        return Err(format!(
            "demo arguments are NAME=VALUE start values, got {bad:?}"
        ));
    }
    let out = target_dir().join("demo");
    let mut args = vec!["--out".into(), out.into_os_string()];
    for s in starts {
        args.extend(["--start".into(), s.into()]);
    }
    python_on_fmu("demo.py", args)
}
