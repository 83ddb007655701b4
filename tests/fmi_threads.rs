//! Many instances at once: eight turbulent runs of the packaged FMU, each with its own seed, on
//! eight threads give bit-identical results to the same eight run one after another (no shared
//! mutable state in the library). Imported through the `fmi` crate, as a third-party master does.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
mod common;

use common::packaged_fmu;

/// Depth, pitch and power after each of 60 one-second steps at TI 10 % with `seed`.
fn run(import: &Fmi2Import, seed: i32) -> Vec<[f64; 3]> {
    let d = import.model_description();
    let vr = |name: &str| {
        d.model_variable_by_name(name)
            .unwrap_or_else(|_| panic!("{name} is declared"))
            .value_reference
    };
    let (depth, pitch, power) = (vr("depth"), vr("pitch"), vr("power"));
    let mut instance = import
        .instantiate_cs(&format!("seed{seed}"), false, true)
        .expect("instantiate");
    Common::setup_experiment(&mut instance, None, 0.0, None).unwrap();
    Common::set_real(&mut instance, &[vr("turbulence_intensity")], &[0.1]).unwrap();
    Common::set_integer(&mut instance, &[vr("turbulence_seed")], &[seed]).unwrap();
    Common::enter_initialization_mode(&mut instance).unwrap();
    Common::exit_initialization_mode(&mut instance).unwrap();
    (0..60)
        .map(|i| {
            instance.do_step(f64::from(i), 1.0, true).unwrap();
            let mut v = [0.0; 3];
            Common::get_real(&mut instance, &[depth, pitch, power], &mut v).unwrap();
            v
        })
        .collect()
}

#[test]
fn eight_threads_match_eight_runs_in_turn() {
    let path = packaged_fmu();
    let import: Fmi2Import = fmi::import::from_path(&path).expect("import the FMU");
    let seeds: Vec<i32> = (1..=8).collect();
    let serial: Vec<_> = seeds.iter().map(|&s| run(&import, s)).collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = seeds
            .iter()
            .map(|&s| {
                let path = &path;
                scope.spawn(move || {
                    let import: Fmi2Import = fmi::import::from_path(path).expect("import");
                    run(&import, s)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(serial, parallel);
    // And the seeds do differ, so the comparison means something.
    assert_ne!(serial[0], serial[1]);
}
