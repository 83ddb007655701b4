//! `cargo xtask sweep`: setup + fmu, then `python/sweep.py` with the arguments passed through
//! (the swept values, `--workers N` or `--scheduler ADDRESS`, `--out DIR`; see its `--help`).

use crate::{python_on_fmu, Result};

pub fn run(args: &[String]) -> Result {
    python_on_fmu("sweep.py", args)
}
