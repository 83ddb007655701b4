//! `fmu_stress soak LIBRARY`: 24 hours of simulated time of the default model with turbulence
//! (TI 0.1) through the FMI functions, in the default experiment's 0.1 s communication steps:
//! every output finite after every step, and the process's resident memory flat from the end of
//! the first hour on.
//!
//! Why the first hour: the turbulence field is periodic with a period of one hour, so by then
//! the run has read every part of it and touched every page it will touch. Why
//! [`MAX_GROWTH`]: the step loop allocates nothing (tests/allocation.rs), so afterwards the
//! resident set can only move by a few pages of stack and allocator bookkeeping, while a leak
//! of one heap block (32 bytes at least, glibc's smallest chunk) every 25 steps would add
//! 828 000 / 25 × 32 B = 1.0 MiB over the remaining 23 hours.

use super::library::{ok, Fmu, Instance, Log};
use super::{real_outputs, RESOURCES};
use dual_rotor_oct::fmi::variables::{vr, GUID};
use std::time::Instant;

const HOUR: f64 = 3600.0;
const DURATION: f64 = 24.0 * HOUR;
/// The default experiment's communication step [s], as FMPy and most importers use it.
const STEP: f64 = 0.1;
const KIB: usize = 1 << 10;
/// Allowed growth of the resident set after the first hour (see the module comment): 1 MiB.
const MAX_GROWTH: usize = 1024 * KIB;

pub fn run(fmu: &Fmu) -> Result<(), String> {
    let clock = Instant::now();
    let log = Log::default();
    let instance = Instance::new(fmu, "soak", GUID, Some(RESOURCES), &log, false)
        .ok_or("fmi2Instantiate refused")?;
    ok(
        "fmi2SetupExperiment",
        instance.setup_experiment(0.0, Some(DURATION)),
    )?;
    ok(
        "fmi2SetReal(turbulence_intensity)",
        instance.set_real(&[vr::TURBULENCE_INTENSITY], &[0.1]),
    )?;
    instance.initialize()?;

    let outputs = real_outputs();
    let mut values = vec![f64::NAN; outputs.len()];
    let steps_per_hour = (HOUR / STEP).round() as usize;
    let hours = (DURATION / HOUR).round() as usize;
    let mut rss = vec![resident_bytes()?];
    println!("hour  resident [KiB]  depth [m]  power [kW]");
    for hour in 1..=hours {
        for k in 0..steps_per_hour {
            // From the step count, not summed, so the communication points carry no drift.
            let t = ((hour - 1) * steps_per_hour + k) as f64 * STEP;
            ok(&format!("fmi2DoStep at {t} s"), instance.do_step(t, STEP))?;
            ok(
                "fmi2GetReal(outputs)",
                instance.get_real(&outputs, &mut values),
            )?;
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "output vr {} is {} after the step from {t} s",
                    outputs[i], values[i]
                ));
            }
        }
        rss.push(resident_bytes()?);
        let at = |r: u32| values[outputs.iter().position(|&o| o == r).expect("an output")];
        println!(
            "{hour:4}  {:14}  {:9.2}  {:10.1}",
            rss[hour] / KIB,
            at(vr::DEPTH),
            at(vr::POWER) / 1e3
        );
    }
    ok("fmi2Terminate", instance.terminate())?;
    drop(instance);
    if !log.borrow().is_empty() {
        return Err(format!("the FMU logged {:?}", log.borrow()));
    }

    let after_first_hour = rss[1..].iter().max().unwrap() - rss[1];
    println!(
        "{hours} h simulated in {:.1} s; resident {} KiB after initialization, {} KiB after the \
         first hour, at most {} KiB more after it (bound {} KiB)",
        clock.elapsed().as_secs_f64(),
        rss[0] / KIB,
        rss[1] / KIB,
        after_first_hour / KIB,
        MAX_GROWTH / KIB
    );
    if after_first_hour >= MAX_GROWTH {
        return Err(format!(
            "resident memory grew by {after_first_hour} bytes after the first hour"
        ));
    }
    Ok(())
}

/// The resident set size, from /proc/self/statm (its second field, in pages).
fn resident_bytes() -> Result<usize, String> {
    let statm = std::fs::read_to_string("/proc/self/statm")
        .map_err(|e| format!("cannot read /proc/self/statm: {e}"))?;
    let pages: usize = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .ok_or_else(|| format!("unexpected /proc/self/statm: {statm:?}"))?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as usize;
    Ok(pages * page)
}
