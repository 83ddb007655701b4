//! What the tests need of a simulation and the FMU never does (the `testing` feature): the
//! switches that isolate one effect, placing the body by hand, and the body's energy.

use super::{mass_properties, Part, Simulation};
use crate::physics::body::frames;
use crate::physics::body::rigid_body::BodyState;
use crate::physics::constants::GRAVITY;

/// Switches for tests that isolate one effect; the FMU always runs with everything on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    pub hull_drag: bool,
    /// The cable acts on the body and moves; off, the body is free.
    pub mooring: bool,
    pub wing: bool,
    /// The rotors load the body and spin; off, they stand still and carry nothing.
    pub rotors: bool,
}

impl Options {
    pub const ALL: Options = Options {
        hull_drag: true,
        mooring: true,
        wing: true,
        rotors: true,
    };
}

impl Simulation {
    #[inline]
    pub(super) fn includes(&self, part: Part) -> bool {
        let o = &self.m.options;
        match part {
            Part::HullDrag => o.hull_drag,
            Part::Mooring => o.mooring,
            Part::Wing => o.wing,
            Part::Rotors => o.rotors,
        }
    }

    pub fn set_options(&mut self, options: Options) {
        self.x.previous_rotor_loads = None;
        self.m.rotor_loads_now = None;
        if !options.rotors {
            for r in &mut self.rotors {
                r.stop();
            }
        }
        self.m.options = options;
    }

    /// Commands and holds fills of any size, past the 0 to 1 of the inputs: more water than
    /// the chambers hold makes the body of the calibrated hull neutrally buoyant, which the
    /// tests of the free body's dynamics need.
    pub fn overfill(&mut self, fills: [f64; 2]) {
        [self.inputs.fill_fore, self.inputs.fill_aft] = fills;
        self.x.fills = fills;
        self.m.mass = mass_properties(&self.p, fills);
        self.m.rotor_loads_now = None;
    }

    /// Puts the body in `body`, as the static start does.
    pub fn place_body(&mut self, body: &BodyState) {
        self.set_body(body);
    }

    /// Kinetic plus potential energy of the fully submerged body [J] (potential of weight and
    /// buoyancy with depth positive down; valid while no strip breaches the surface).
    pub fn energy(&self) -> f64 {
        let s = self.body();
        let nu = nalgebra::Vector6::new(
            s.velocity.x,
            s.velocity.y,
            s.velocity.z,
            s.rate.x,
            s.rate.y,
            s.rate.z,
        );
        let mass = &self.m.mass;
        let kinetic = 0.5 * nu.dot(&(mass.matrix * nu));
        let cg_depth = s.position.z + (s.attitude * mass.cg).z;
        let buoyancy = self
            .p
            .hull
            .buoyancy(&s.position, &frames::body_to_earth(&s.attitude))
            .1;
        kinetic - mass.mass * GRAVITY * cg_depth + buoyancy * s.position.z
    }
}
