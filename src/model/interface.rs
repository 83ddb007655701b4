//! The simulation's interface types, [`Parameters`] and [`Inputs`]: one field per parameter and
//! input of `modelDescription/variables.toml`, generated from it by build.rs with their start
//! values as `Default`, their declared ranges ([`range`]) and enumerations, and the design
//! parameters ([`DESIGN_PARAMETERS`]); and the checks of what the ranges cannot say.

use crate::design::Design;
use serde::{Deserialize, Serialize};

/// A parameter that sets one constant of the design: its name, the design file's key, its
/// unit, its start value (the built-in design's), and how to read it from the parameters and
/// read or write it in a design.
pub struct DesignParameter {
    pub name: &'static str,
    pub key: &'static str,
    pub unit: &'static str,
    pub start: f64,
    pub get: fn(&Parameters) -> f64,
    pub set: fn(&mut Design, f64),
    pub of: fn(&Design) -> f64,
}

include!(concat!(env!("OUT_DIR"), "/interface.rs"));

impl Inputs {
    /// With the cable external: the mooring's force on the body at the attachment point,
    /// earth frame [N].
    pub fn cable_force(&self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(
            self.cable_force_x,
            self.cable_force_y,
            self.cable_force_down,
        )
    }

    #[cfg(feature = "testing")]
    pub fn set_cable_force(&mut self, force: nalgebra::Vector3<f64>) {
        (
            self.cable_force_x,
            self.cable_force_y,
            self.cable_force_down,
        ) = (force.x, force.y, force.z);
    }

    /// With the generators external: each one's torque on its rotor, positive braking [N m].
    pub fn generator_torques(&self) -> [f64; 2] {
        [self.generator_torque_1, self.generator_torque_2]
    }

    /// Each rotor's commanded collective blade pitch, positive towards feather [rad].
    pub fn blade_pitches(&self) -> [f64; 2] {
        [self.blade_pitch_1, self.blade_pitch_2]
    }

    #[cfg(feature = "testing")]
    pub fn set_generator_torques(&mut self, torques: [f64; 2]) {
        [self.generator_torque_1, self.generator_torque_2] = torques;
    }
}

/// Parameters and inputs a simulation of `design` can be built from: each within its declared
/// range, and together a turbine that fits its site.
pub fn validate(p: &Parameters, inputs: &Inputs, design: &Design) -> Result<(), String> {
    p.check_ranges()?;
    inputs.check_ranges()?;
    if p.rotor_sense_1 == 0 || p.rotor_sense_2 == 0 {
        return Err(format!(
            "rotor_sense_1 and rotor_sense_2 must be +1 or -1, got {} and {}",
            p.rotor_sense_1, p.rotor_sense_2
        ));
    }
    let steps = p.turbulence_record / crate::physics::flow::turbulence::COARSE_DT;
    if steps != steps.round() {
        return Err(format!(
            "turbulence_record {} s must be a whole number of 10 s, the field's coarse step",
            p.turbulence_record
        ));
    }
    if p.initial_depth >= p.seabed_depth {
        return Err(format!(
            "initial_depth {} m must be above the seabed at {} m",
            p.initial_depth, p.seabed_depth
        ));
    }
    let reach = p.seabed_depth - p.initial_depth - design.body.cable_attachment.z;
    if p.internal_cable && p.cable_length <= reach {
        return Err(format!(
            "cable_length {} m is shorter than the {reach} m from the anchor up to the body at initial_depth",
            p.cable_length
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_every_range_is_checked() {
        let (p, i) = (Parameters::default(), Inputs::default());
        let d = Design::seed();
        validate(&p, &i, &d).unwrap();
        let refused = |p: Parameters| validate(&p, &Inputs::default(), &d).unwrap_err();
        let e = refused(Parameters {
            cable_segments: *range::CABLE_SEGMENTS.end() + 1,
            ..Parameters::default()
        });
        assert_eq!(e, "cable_segments must lie in [4, 200], got 201");
        let e = refused(Parameters {
            solver_step: f64::NAN,
            ..Parameters::default()
        });
        assert!(e.starts_with("solver_step must lie in"), "{e}");
        let e = refused(Parameters {
            rotor_sense_2: 0,
            ..Parameters::default()
        });
        assert!(e.contains("+1 or -1"), "{e}");
        let e = validate(
            &Parameters::default(),
            &Inputs {
                fill_aft: 1.5,
                ..Inputs::default()
            },
            &d,
        )
        .unwrap_err();
        assert_eq!(e, "fill_aft must lie in [0, 1], got 1.5");
    }
}
