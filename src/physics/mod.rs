//! Physical parts of the turbine, each with its own parameters, state and force evaluation,
//! grouped as `docs/physics.md` reads: the body, the rotors, the mooring and the flow, with the
//! wing, the depth controller and what they share. None of these modules knows about FMI.
//!
//! Frames and signs are stated once, in `docs/physics.md` ("Frames and signs"): the earth frame
//! O (x downstream, z down, depth positive down), the heading frame H and the body frame B;
//! forces and moments on the body are resolved in B, about its origin.

pub mod body;
pub mod constants;
pub mod controller;
pub mod flow;
pub mod integrator;
pub mod mooring;
pub mod numeric;
pub mod polar;
pub mod rotor;
#[cfg(test)]
pub mod test_fixtures;
pub mod wing;
