//! `cargo xtask reference`: build the FMU and rewrite the reference results
//! `tests/reference/<name>_out.csv` of the scenarios in `tests/reference/scenarios.toml`
//! (`python/reference.py`), which `python/tests/test_reference.py` compares every later build
//! against. `names` limits it to those scenarios.

use crate::{run_python, setup::Needs, Result};

pub fn run(names: &[String]) -> Result {
    run_python(Needs::Running, "reference.py", names)
}
