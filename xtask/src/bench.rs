//! `cargo xtask bench`: the model's real-time factors, in release.

use crate::{cargo, exec, Result};

pub fn run() -> Result {
    exec(cargo().args([
        "run",
        "--release",
        "--quiet",
        "--example",
        "realtime_factor",
    ]))
}
