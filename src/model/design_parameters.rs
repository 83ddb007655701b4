//! The design a run is of: the built-in one or a design file's, with the design parameters on
//! top, and where each of their values came from.
//!
//! The rule (docs/model.md, "Designs"): with the built-in design a design parameter is taken as
//! it stands, and its start value is the built-in design's own. With a design file, a design
//! parameter overrides the file's value only where it is set to a value other than its
//! declared start. So an importer that sets every parameter to its start before initialising
//! (Simulink and OMSimulator are reported to; so does an SSP or libcosim configuration that
//! lists them all) runs the file as written, as FMPy and libcosimpy do, which set only what
//! they are given. A parameter set to exactly its start cannot override a file: to
//! run the seed's value with a file, write it in the file.

use super::interface::{DesignParameter, Parameters, DESIGN_PARAMETERS};
use crate::design::Design;

/// Where a design parameter's value came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// The built-in design: the parameter is at its start value.
    BuiltIn,
    /// The design file: the parameter is at its start value.
    File,
    /// The parameter, set to a value other than its start.
    Parameter,
}

/// One design parameter's value in the run's design.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignValue {
    pub name: &'static str,
    /// The design file's key it stands for.
    pub key: &'static str,
    pub unit: &'static str,
    pub value: f64,
    pub origin: Origin,
}

/// The design of a run of `parameters` from the design file's `file`, or from the built-in
/// design for none, with each design parameter's value and origin; an error for a
/// combination whose parts do not fit together.
pub fn resolve(
    file: Option<&Design>,
    parameters: &Parameters,
) -> Result<(Design, Vec<DesignValue>), String> {
    let mut design = match file {
        Some(d) => d.clone(),
        None => Design::seed(),
    };
    for d in &DESIGN_PARAMETERS {
        if origin(d, parameters, file.is_some()) != Origin::File {
            (d.set)(&mut design, (d.get)(parameters));
        }
    }
    let values = values(&design, parameters, file.is_some());
    design.check().map_err(|why| {
        let set: Vec<String> = values
            .iter()
            .filter(|v| v.origin == Origin::Parameter)
            .map(|v| format!("{} = {}", v.name, v.value))
            .collect();
        let of = match file {
            Some(d) => format!("the design file's design {:?}", d.name),
            None => "the built-in design".to_string(),
        };
        if set.is_empty() {
            format!("{of}: {why}")
        } else {
            format!("{of} with the parameters {}: {why}", set.join(", "))
        }
    })?;
    Ok((design, values))
}

/// Where the value of `d` in a run of `parameters` comes from, with a design file or without.
fn origin(d: &DesignParameter, parameters: &Parameters, from_file: bool) -> Origin {
    match ((d.get)(parameters) == d.start, from_file) {
        (false, _) => Origin::Parameter,
        (true, true) => Origin::File,
        (true, false) => Origin::BuiltIn,
    }
}

/// Each design parameter's value in `design`, the resolved design of a run of `parameters`,
/// and where it came from.
pub fn values(design: &Design, parameters: &Parameters, from_file: bool) -> Vec<DesignValue> {
    DESIGN_PARAMETERS
        .iter()
        .map(|d| DesignValue {
            name: d.name,
            key: d.key,
            unit: d.unit,
            value: (d.of)(design),
            origin: origin(d, parameters, from_file),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_start_is_the_built_in_value() {
        let seed = Design::seed();
        for d in &DESIGN_PARAMETERS {
            assert_eq!((d.of)(&seed), d.start, "{}", d.name);
            assert_eq!((d.get)(&Parameters::default()), d.start, "{}", d.name);
        }
        let (design, values) = resolve(None, &Parameters::default()).unwrap();
        assert_eq!(design, seed);
        assert!(values.iter().all(|v| v.origin == Origin::BuiltIn));
    }

    #[test]
    fn a_parameter_overrides_a_file_only_away_from_its_start() {
        let mut file = Design::seed();
        file.wing.span = 20.0;
        file.body.mass = 3.0e5;
        let p = Parameters {
            body_mass: 2.5e5,
            ..Parameters::default()
        };
        let (design, values) = resolve(Some(&file), &p).unwrap();
        assert_eq!(design.wing.span, 20.0);
        assert_eq!(design.body.mass, 2.5e5);
        let origin = |n: &str| values.iter().find(|v| v.name == n).unwrap().origin;
        assert_eq!(origin("wing_span"), Origin::File);
        assert_eq!(origin("body_mass"), Origin::Parameter);
        // Without the file the same parameters change the built-in design.
        let (design, _) = resolve(None, &p).unwrap();
        assert_eq!((design.wing.span, design.body.mass), (15.0, 2.5e5));
    }

    #[test]
    fn parts_that_no_longer_fit_are_refused() {
        let p = Parameters {
            wing_chord: 0.5,
            ..Parameters::default()
        };
        let e = resolve(None, &p).unwrap_err();
        assert!(
            e.starts_with(
                "the built-in design with the parameters wing_chord = 0.5: wing.thickness"
            ),
            "{e}"
        );
    }
}
