//! What an FMU state stores of a simulation: the state of every part and of the assembly, and
//! the turbulence field's spec. The constants are rebuilt from the parameters, the field from
//! its spec and the scratch from the state, so that a restored simulation steps on bit for bit
//! as the saved one would have.

use super::{mass_properties, parts, wave_spec, AssemblyState, Files, Parts, Simulation};
use crate::model::interface::{Inputs, Parameters};
use crate::physics::controller::ControllerState;
use crate::physics::flow::turbulence::TurbulenceSpec;
use crate::physics::mooring::cable::{Cable, CableState};
use crate::physics::rotor::{Rotor, RotorState};
use serde::{Deserialize, Serialize};

/// Everything of a simulation that evolves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationState {
    assembly: AssemblyState,
    rotors: [RotorState; 2],
    cable: CableState,
    controller: ControllerState,
    /// What the start generated the turbulence field for, if it did.
    turbulence: Option<TurbulenceSpec>,
}

impl SimulationState {
    /// An error if this cannot be the state of a simulation of `parameters`, of any design:
    /// its rotors' elements are not `blade_elements` on each of as many blades as a design may
    /// have, or not as many on both, or its cable has another number of segments. The restore
    /// checks the elements against the design's blades.
    pub fn check_fits(&self, parameters: &Parameters) -> Result<(), String> {
        let per_blade = parameters.blade_elements;
        let elements = self.rotors[0].elements();
        let blades = elements / per_blade;
        if !elements.is_multiple_of(per_blade) || !(1..=crate::design::MAX_BLADES).contains(&blades)
        {
            return Err(format!(
                "a rotor state of {elements} elements is not {per_blade} on each of 1 to {} blades",
                crate::design::MAX_BLADES
            ));
        }
        for r in &self.rotors {
            r.check_elements(elements)?;
        }
        self.cable.check_segments(parameters.cable_segments)
    }
}

impl Simulation {
    /// The state an FMU state stores.
    pub fn state(&self) -> SimulationState {
        SimulationState {
            assembly: self.x.clone(),
            rotors: [0, 1].map(|k| self.rotors[k].state().clone()),
            cable: self.cable.state().clone(),
            controller: self.controller.x,
            turbulence: self.flow.turbulence().map(|f| f.spec().clone()),
        }
    }

    /// The simulation of `parameters` and `inputs` in `state`, which a simulation of the same
    /// parameters gave; an error if the state does not fit them.
    pub fn restore(
        files: Files,
        parameters: Parameters,
        inputs: Inputs,
        state: SimulationState,
    ) -> Result<Simulation, String> {
        let Parts {
            constants,
            rotors: [r0, r1],
            cable,
            mut flow,
            mut controller,
        } = parts(files, parameters, &inputs)?;
        let [s0, s1] = state.rotors;
        let rotors = [Rotor::with_state(r0, s0)?, Rotor::with_state(r1, s1)?];
        let cable = Cable::with_state(cable, state.cable)?;
        if let Some(spec) = state.turbulence {
            flow.set_turbulence(spec)?;
        }
        if let Some(spec) = wave_spec(&constants.parameters) {
            flow.set_waves(&spec)?;
        }
        controller.x = state.controller;
        Ok(Simulation::assemble(
            constants,
            inputs,
            flow,
            rotors,
            cable,
            controller,
            state.assembly,
        ))
    }

    /// This simulation, of the same parameters as the one that gave `state`, put back into it
    /// with `inputs`: its constants and, for the same spec, its turbulence field are kept. An
    /// error, and nothing changed, if the state does not fit.
    pub fn set_state(&mut self, inputs: Inputs, state: SimulationState) -> Result<(), String> {
        inputs.check_ranges()?;
        let [s0, s1] = state.rotors;
        let rotors = [
            Rotor::with_state(self.rotors[0].params().clone(), s0)?,
            Rotor::with_state(self.rotors[1].params().clone(), s1)?,
        ];
        let cable = Cable::with_state(self.cable.params().clone(), state.cable)?;
        let mut flow = self.flow.clone();
        flow.speed = inputs.flow_speed;
        flow.set_direction(inputs.flow_direction);
        let spec = flow.turbulence().map(|f| f.spec());
        if spec != state.turbulence.as_ref() {
            match state.turbulence {
                Some(spec) => flow.set_turbulence(spec)?,
                None => flow.clear_turbulence(),
            }
        }
        self.m.mass = mass_properties(&self.p, state.assembly.fills);
        self.m.rotor_loads_now = None;
        self.rotors = rotors;
        self.cable = cable;
        self.flow = flow;
        self.controller.x = state.controller;
        self.inputs = inputs;
        self.x = state.assembly;
        self.follow_body();
        Ok(())
    }
}
