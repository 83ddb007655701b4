//! Imports the packaged FMU with an independent FMI 2.0 importer (the `fmi` crate) and runs two
//! minutes of the default scenario: the archive, the model description and the exported C API
//! have to work together the way a third-party master uses them.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi2::Fmi2Res;
use fmi::traits::FmiImport;
mod common;

use common::packaged_fmu;

fn assert_ok(what: &str, result: Result<Fmi2Res, fmi::fmi2::Fmi2Error>) {
    match result {
        Ok(Fmi2Res::OK) => {}
        other => panic!("{what} returned {other:?}, expected OK"),
    }
}

#[test]
fn imported_fmu_runs_120_s_and_stays_in_range() {
    let path = packaged_fmu();
    let import: Fmi2Import = fmi::import::from_path(&path).expect("import the FMU");

    let description = import.model_description();
    assert_eq!(description.fmi_version, "2.0");
    let depth_vr = description
        .model_variable_by_name("depth")
        .expect("the model description declares `depth`")
        .value_reference;

    let mut instance = import
        .instantiate_cs("fmi_import", false, true)
        .expect("instantiate for Co-Simulation");
    assert_eq!(Common::get_version(&instance), "2.0");
    assert_ok(
        "setup_experiment",
        Common::setup_experiment(&mut instance, None, 0.0, Some(120.0)),
    );
    assert_ok(
        "enter_initialization_mode",
        Common::enter_initialization_mode(&mut instance),
    );
    assert_ok(
        "exit_initialization_mode",
        Common::exit_initialization_mode(&mut instance),
    );
    for i in 0..120 {
        assert_ok(
            &format!("do_step at {i} s"),
            instance.do_step(f64::from(i), 1.0, true),
        );
    }

    let mut depth = [f64::NAN];
    assert_ok(
        "get_real(depth)",
        Common::get_real(&mut instance, &[depth_vr], &mut depth),
    );
    assert!(
        depth[0].is_finite() && (0.0..=1000.0).contains(&depth[0]),
        "depth after 120 s is {} m, expected a finite value in 0..1000 m",
        depth[0]
    );
    assert_ok("terminate", Common::terminate(&mut instance));
}
