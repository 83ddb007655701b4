//! `cargo xtask stress`: the FMU's memory under load, both runs of `examples/fmu_stress` on the
//! binary of a freshly packaged FMU, unpacked and loaded with dlopen as an importer loads it:
//!
//! 1. 1000 instantiate … free cycles in one process under valgrind's memcheck, which must
//!    report 0 bytes definitely and indirectly lost and no error (no invalid read or write);
//! 2. 24 hours of simulated time with turbulence, natively, every output finite and the
//!    resident memory flat after the first hour.
//!
//! The soak runs while valgrind does (it needs one core for about 40 s, valgrind one for about
//! 5 minutes: 281 s on this machine). valgrind is installed with apt-get when missing and we
//! are root, as CI is, or have password-less sudo; otherwise the error says what to install.

use crate::{all_ok, cargo, exec, section, setup, target_dir, Result};
use dual_rotor_oct::fmi::variables::MODEL_IDENTIFIER;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

pub fn run() -> Result {
    let clock = Instant::now();
    // The example links the dev-dependencies, which need libclang to build.
    setup::ensure_libclang()?;
    ensure_valgrind()?;
    exec(cargo().args([
        "build",
        "--release",
        "--package",
        "dual_rotor_oct",
        "--example",
        "fmu_stress",
    ]))?;
    let program = target_dir().join("release/examples/fmu_stress");
    let dir = target_dir().join("stress");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let library = unpack_binary(&crate::fmu::run(crate::fmu::Binaries::Available)?, &dir)?;
    eprintln!("xtask: built in {:.0} s", clock.elapsed().as_secs_f64());

    let soak = Command::new(&program)
        .arg("soak")
        .arg(&library)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", program.display()))?;

    let valgrind_clock = Instant::now();
    section("1000 FMU instance cycles under valgrind (examples/fmu_stress/cycles.rs)");
    let cycles = cycles_under_valgrind(&program, &library, &dir.join("valgrind.log"));
    eprintln!(
        "xtask: valgrind run took {:.0} s",
        valgrind_clock.elapsed().as_secs_f64()
    );

    section("24 hours of simulated time with turbulence (examples/fmu_stress/soak.rs)");
    let soak = soak
        .wait_with_output()
        .map_err(|e| format!("soak run: {e}"))
        .and_then(|out| {
            print!("{}", String::from_utf8_lossy(&out.stdout));
            eprint!("{}", String::from_utf8_lossy(&out.stderr));
            if out.status.success() {
                Ok(())
            } else {
                Err(format!("the soak run failed ({})", out.status))
            }
        });
    eprintln!("xtask: stress took {:.0} s", clock.elapsed().as_secs_f64());
    all_ok([cycles, soak])
}

/// Extracts the FMU's Linux binary into `dir`, as an importer unpacks the archive before it
/// loads the library, and returns its path.
fn unpack_binary(fmu: &Path, dir: &Path) -> Result<PathBuf> {
    let name = format!("binaries/linux64/{MODEL_IDENTIFIER}.so");
    let path = dir.join(format!("{MODEL_IDENTIFIER}.so"));
    let fail =
        |e: &dyn std::fmt::Display| format!("cannot unpack {name} of {}: {e}", fmu.display());
    let file = std::fs::File::open(fmu).map_err(|e| fail(&e))?;
    let mut archive = zip::ZipArchive::new(file).map_err(|e| fail(&e))?;
    let mut entry = archive.by_name(&name).map_err(|e| fail(&e))?;
    let mut out = std::fs::File::create(&path).map_err(|e| fail(&e))?;
    std::io::copy(&mut entry, &mut out).map_err(|e| fail(&e))?;
    Ok(path)
}

/// Runs the cycles under memcheck and checks its summary, which goes to `log`.
fn cycles_under_valgrind(program: &Path, library: &Path, log: &Path) -> Result {
    let status = exec(
        Command::new("valgrind")
            // Leaks and invalid accesses are what is asked; tracking uninitialised values
            // would make the run 1.6 times longer.
            .arg("--undef-value-errors=no")
            .args([
                "--leak-check=full",
                "--show-leak-kinds=definite,indirect",
                "--errors-for-leak-kinds=definite,indirect",
                "--error-exitcode=1",
                // The library is unloaded before the leak check: keep its symbols for the
                // report's stacks.
                "--keep-debuginfo=yes",
            ])
            .arg(format!("--log-file={}", log.display()))
            // valgrind emulates each FMA instruction with a helper call, and glibc's libm
            // picks its FMA variants of sin, exp, log… where the CPU has them: hiding FMA
            // from glibc's dispatch makes the run a third shorter and changes no allocation.
            .env("GLIBC_TUNABLES", "glibc.cpu.hwcaps=-FMA")
            .arg(program)
            .arg("cycles")
            .arg(library),
    );
    let text = match (std::fs::read_to_string(log), &status) {
        (Ok(text), _) => text,
        // valgrind did not get as far as its log: its failure says why.
        (Err(_), Err(e)) => return Err(e.clone()),
        (Err(e), Ok(())) => {
            return Err(format!("cannot read valgrind's log {}: {e}", log.display()))
        }
    };
    let summary = summary(&text);
    for line in &summary {
        println!("{line}");
    }
    status.map_err(|e| format!("{e}; valgrind's report is in {}", log.display()))?;
    let clean = |needle: &str| summary.iter().any(|l| l.starts_with(needle));
    // Without any block left at exit valgrind says so instead of giving the leak summary.
    let no_leaks = clean("All heap blocks were freed")
        || (clean("definitely lost: 0 bytes in 0 blocks")
            && clean("indirectly lost: 0 bytes in 0 blocks"));
    if no_leaks && clean("ERROR SUMMARY: 0 errors") {
        Ok(())
    } else {
        Err(format!(
            "valgrind found leaks or errors; its report is in {}",
            log.display()
        ))
    }
}

/// The leak and error summary lines of a memcheck log, without the `==pid==` prefix.
fn summary(log: &str) -> Vec<String> {
    log.lines()
        .map(|line| match line.strip_prefix("==") {
            Some(rest) => rest.split_once("==").map_or(rest, |(_, l)| l).trim(),
            None => line.trim(),
        })
        .filter(|l| {
            [
                "definitely lost:",
                "indirectly lost:",
                "possibly lost:",
                "still reachable:",
                "All heap blocks were freed",
                "ERROR SUMMARY:",
            ]
            .iter()
            .any(|start| l.starts_with(start))
        })
        .map(str::to_string)
        .collect()
}

fn ensure_valgrind() -> Result {
    setup::ensure_debian_packages(
        "the leak check",
        &["valgrind"],
        || {
            Command::new("valgrind")
                .arg("--version")
                .output()
                .is_ok_and(|out| out.status.success())
        },
        "",
    )
}
