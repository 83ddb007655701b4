//! `cargo xtask demo`: the main job. Sets up the runtime venv (FMPy, NumPy, Matplotlib; no
//! libclang, which only the tests need), builds the FMU and runs `python/demo.py` on it with the
//! arguments as they are given: it checks them and says how to use it when one is wrong.

use crate::{run_python, setup::Needs, target_dir, Result};
use std::ffi::OsString;

pub fn run(args: &[String]) -> Result {
    // The default output folder first, so that an --out of the user's comes after and wins.
    let mut all: Vec<OsString> = vec!["--out".into(), target_dir().join("demo").into()];
    all.extend(args.iter().map(OsString::from));
    run_python(Needs::Running, "demo.py", all)
}
