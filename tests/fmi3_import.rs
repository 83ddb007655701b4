//! Imports the FMI 3.0 FMU with a second, independent FMI 3.0 importer (the `fmi` crate; FMPy is
//! the first, python/tests/test_fmi3.py) and runs the default 20 minutes, laminar and at 10 %
//! turbulence, beside the FMI 2.0 FMU imported by the same crate: the crate's calls through
//! instantiation, initialization and 1200 steps with their out-arguments all answer fmi3OK, the
//! array `cable_depth` reads as the FMI 2.0 scalars `cable_depth_0` … `cable_depth_10`, and the
//! two builds of the one core give the same numbers bit for bit.
//!
//! fmi-schema 0.8, the crate's parser of the model description, refuses the `unit` and
//! `displayUnit` attributes of a Float64 variable, which FMI 3.0 allows (they are in the
//! standard's fmi3Float64 schema type) and FMPy reads; the importer here gets the model
//! description without them (each variable's declaredType still names its unit).

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi2::Fmi2Res;
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::Fmi3Res;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::traits::FmiImport;
mod common;

use common::packaged_fmu;

const STOP: f64 = 1200.0;
const SCALARS: [&str; 5] = ["depth", "pitch", "yaw", "power", "cable_tension_top"];
const CABLE_POINTS: usize = 11;

/// `SCALARS` and then the cable's depths at 1200 s through the FMI 2.0 FMU.
fn fmi2_run(turbulence: f64) -> Vec<f64> {
    let import: Fmi2Import = fmi::import::from_path(packaged_fmu()).expect("import FMI 2.0");
    let md = import.model_description();
    let vr = |name: &str| md.model_variable_by_name(name).unwrap().value_reference;
    let mut refs: Vec<u32> = SCALARS.iter().map(|n| vr(n)).collect();
    refs.extend((0..CABLE_POINTS).map(|k| vr(&format!("cable_depth_{k}"))));
    let ti = vr("turbulence_intensity");
    let mut c = import.instantiate_cs("fmi2", false, true).unwrap();
    let ok =
        |r: Result<Fmi2Res, fmi::fmi2::Fmi2Error>| assert!(matches!(r, Ok(Fmi2Res::OK)), "{r:?}");
    ok(c.setup_experiment(None, 0.0, Some(STOP)));
    ok(c.set_real(&[ti], &[turbulence]));
    ok(c.enter_initialization_mode());
    ok(c.exit_initialization_mode());
    for i in 0..STOP as usize {
        ok(c.do_step(i as f64, 1.0, true));
    }
    let mut values = vec![f64::NAN; refs.len()];
    ok(c.get_real(&refs, &mut values));
    values
}

/// `xml` without the attributes `unit` and `displayUnit` of its Float64 variables.
fn without_variable_units(xml: &str) -> String {
    xml.lines()
        .map(|line| {
            let mut out = line.to_string();
            if line.trim_start().starts_with("<Float64 ") {
                for attribute in [" unit=\"", " displayUnit=\""] {
                    if let Some(at) = out.find(attribute) {
                        let value = at + attribute.len();
                        let end = value + out[value..].find('"').unwrap();
                        out.replace_range(at..=end, "");
                    }
                }
            }
            out
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The FMI 3.0 FMU unpacked as `fmi::import::from_path` unpacks it, its model description
/// without the variables' units.
fn fmi3_import() -> Fmi3Import {
    let path = packaged_fmu()
        .parent()
        .unwrap()
        .join("fmi3/DualRotorOCT.fmu");
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let dir = tempfile::Builder::new()
        .prefix("fmi3_import")
        .tempdir()
        .unwrap();
    zip::ZipArchive::new(file).unwrap().extract(&dir).unwrap();
    let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml")).unwrap();
    assert!(xml.contains("<Float64 name=\"depth\"") && xml.contains(" unit=\"m\""));
    Fmi3Import::new(dir, &without_variable_units(&xml)).expect("import FMI 3.0")
}

/// The same through the FMI 3.0 FMU, the cable's depths read as the one array.
fn fmi3_run(turbulence: f64) -> Vec<f64> {
    let import = fmi3_import();
    let md = import.model_description();
    assert_eq!(md.fmi_version, "3.0");
    let vr = |name: &str| {
        md.model_variables
            .find_by_name(name)
            .unwrap()
            .value_reference()
    };
    let scalars: Vec<u32> = SCALARS.iter().map(|n| vr(n)).collect();
    let (cable, ti) = (vr("cable_depth"), vr("turbulence_intensity"));
    let mut c = import
        .instantiate_cs("fmi3", false, true, false, false, &[])
        .expect("instantiate for Co-Simulation");
    assert_eq!(c.get_version(), "3.0");
    let ok =
        |r: Result<Fmi3Res, fmi::fmi3::Fmi3Error>| assert!(matches!(r, Ok(Fmi3Res::OK)), "{r:?}");
    ok(c.set_float64(&[ti], &[turbulence]));
    ok(c.enter_initialization_mode(None, 0.0, Some(STOP)));
    ok(c.exit_initialization_mode());
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
    for i in 0..STOP as usize {
        let t = i as f64;
        ok(c.do_step(
            t,
            1.0,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        ));
        assert!(!event && !terminate && !early, "at {t} s");
        assert_eq!(last, t + 1.0);
    }
    let mut values = vec![f64::NAN; SCALARS.len() + CABLE_POINTS];
    ok(c.get_float64(&scalars, &mut values[..SCALARS.len()]));
    ok(c.get_float64(&[cable], &mut values[SCALARS.len()..]));
    ok(c.terminate());
    values
}

#[test]
fn the_fmi3_fmu_in_the_fmi_crate_gives_the_fmi2_results_bit_for_bit() {
    for turbulence in [0.0, 0.1] {
        let (two, three) = (fmi2_run(turbulence), fmi3_run(turbulence));
        assert!(two.iter().all(|v| v.is_finite()), "{two:?}");
        // The cable's depths run from the seabed's 325 m at the anchor up to the body's.
        assert!(two[SCALARS.len()] > two[SCALARS.len() + CABLE_POINTS - 1]);
        for (k, (a, b)) in two.iter().zip(&three).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "TI {turbulence}: value {k}: {a} against {b}"
            );
        }
    }
}
