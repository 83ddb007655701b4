//! Project tasks: `cargo xtask fmu | setup | demo | test | stress | bench | paper | sweep |
//! calibrate | reference | linearize`.
//!
//! Everything that a developer or CI runs goes through here, so a fresh machine needs nothing but
//! `cargo xtask test` (or `cargo xtask demo`).

mod bench;
mod calibrate;
mod demo;
mod fmu;
mod linearize;
mod paper;
mod reference;
mod setup;
mod stress;
mod sweep;
mod test;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// What a task returns: failures carry a message for the user.
pub type Result<T = ()> = std::result::Result<T, String>;

const USAGE: &str = "usage: cargo xtask <command>

commands:
  fmu     build the release library for linux64 (glibc 2.28 and later, linked by zig) and
          win64 (Debian's rustc-web and mingw-w64; installed with apt-get as root) and package
          target/fmu/DualRotorOCT.fmu; --linux64-only leaves win64 out
  setup   install libclang, the win64 toolchain and wine64 if needed and create the Python
          venv .venv with everything
  demo    the runtime venv (FMPy, NumPy, Matplotlib) + fmu, then the default scenario into
          target/demo/: the depth controller in 10 % turbulence, depth_ref 75 -> 65 m at 400 s.
          NAME=VALUE sets a start value, NAME=T:V,T:V an input from time T, --stop-time S,
          --out DIR; `demo --help` says more
  test    setup + fmu, then cargo test --workspace and pytest python/tests (the win64 DLL
          under Wine among them)
  stress  fmu, then 1000 instance cycles of its binary under valgrind (no leak, no invalid
          access) and a 24-hour soak with turbulence (finite outputs, flat memory);
          installs valgrind if needed
  bench   real-time factors (Rust and through FMPy, 20 min at TI 10 %), cost curves against
          cable_segments and blade_elements, the turbulence field's share (docs/performance.md)
  paper   setup + fmu, then the seed paper's cases (Table 3, Fig. 3, Fig. 4, slides) through
          FMPy into target/paper/; rewrites the generated blocks of docs/validation.md
  reference
          the runtime venv + fmu, then python/reference.py: rewrites the reference results
          tests/reference/<name>_out.csv of the scenarios in tests/reference/scenarios.toml
          (NAME arguments: only those scenarios)
  sweep   setup + fmu, then python/sweep.py: the Cartesian product of the given values on a
          Dask LocalCluster (--workers N) or a running cluster (--scheduler ADDRESS), into
          target/sweep/ (--out DIR); a rerun skips finished cases. `sweep --help` lists the
          options, e.g. --speeds 1.0,1.6,2.2 --fills 0.5:0.5,1:1 --seeds 1,2 --set NAME=V1,V2
  calibrate
          setup + fmu, then python/calibrate.py: design-file constants fitted to targets on the
          paper's cases (scipy least_squares, the cases on a Dask LocalCluster, --workers N);
          by default designs/paper_fit.calibration.toml, which rewrites designs/paper_fit.toml,
          and the report target/calibrate/report.md. --config FILE, --output FILE; `calibrate
          --help` says more
  linearize
          the turbine trimmed at its static equilibrium for NAME=VALUE start values and
          linearized there: target/linearize/linear_model.json and .mat (--out DIR) with A, B,
          C, D, the operating point and the eigenvalues (docs/linear_models.md); `linearize
          --help` says more";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("fmu") => fmu_task(&args[1..]),
        Some("setup") => setup::everything(),
        Some("demo") => demo::run(&args[1..]),
        Some("test") => test::run(),
        Some("stress") => stress::run(),
        Some("bench") => bench::run(),
        Some("paper") => paper::run(&args[1..]),
        Some("reference") => reference::run(&args[1..]),
        Some("sweep") => sweep::run(&args[1..]),
        Some("calibrate") => calibrate::run(&args[1..]),
        Some("linearize") => linearize::run(&args[1..]),
        Some("-h" | "--help" | "help") => {
            println!("{USAGE}");
            Ok(())
        }
        _ => Err(USAGE.to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}

/// `cargo xtask fmu [--linux64-only]`.
fn fmu_task(args: &[String]) -> Result {
    let binaries = match args {
        [] => fmu::Binaries::Every,
        [only] if only == "--linux64-only" => fmu::Binaries::Linux64,
        _ => return Err(USAGE.to_string()),
    };
    fmu::run(binaries).map(|path| println!("{}", path.display()))
}

/// The workspace root: xtask's manifest directory is `<root>/xtask`, independent of the caller's
/// working directory.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent directory")
        .to_path_buf()
}

/// Cargo's target directory (honours CARGO_TARGET_DIR like cargo itself does).
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root().join(dir),
        None => root().join("target"),
    }
}

/// The cargo that runs us, so nested builds use the same toolchain.
pub fn cargo() -> Command {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root());
    cmd
}

/// A heading between the parts of a task's output.
pub fn section(title: &str) {
    // Flushed by println's line buffering before a child process writes.
    println!("\n== {title}");
}

/// [`run_python`] with everything the project's Python side needs.
pub fn python_on_fmu<S: AsRef<OsStr>>(script: &str, args: impl IntoIterator<Item = S>) -> Result {
    run_python(setup::Needs::Developing, script, args)
}

/// Sets up the machine for `needs`, builds the FMU and runs `python/<script> --fmu <the FMU>
/// <args>` with the venv's interpreter, headless (Matplotlib never tries to open a display).
pub fn run_python<S: AsRef<OsStr>>(
    needs: setup::Needs,
    script: &str,
    args: impl IntoIterator<Item = S>,
) -> Result {
    setup::run(needs)?;
    let fmu = fmu::run(fmu::Binaries::Available)?;
    exec(
        Command::new(setup::venv_python())
            .current_dir(root())
            .env("MPLBACKEND", "Agg")
            .arg(root().join("python").join(script))
            .arg("--fmu")
            .arg(&fmu)
            .args(args),
    )
}

/// Ok if every one of `results` is, else their errors joined: for tasks that run all their
/// parts even when one fails, so that one run reports everything.
pub fn all_ok(results: impl IntoIterator<Item = Result>) -> Result {
    let errors: Vec<String> = results.into_iter().filter_map(|r| r.err()).collect();
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("; "))
    }
}

/// Runs a command to completion with inherited stdio; a non-zero exit is an error.
pub fn exec(cmd: &mut Command) -> Result {
    let shown = format!("{cmd:?}");
    eprintln!("xtask: running {shown}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot start {shown}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{shown} failed ({status})"))
    }
}
