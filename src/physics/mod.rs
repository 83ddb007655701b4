//! Physical parts of the turbine, each with its own parameters and force evaluation.
//! None of these modules knows about FMI.
//!
//! Frames (documented once, here):
//! - **O**, earth: origin on the sea surface above the anchor; x downstream (the current flows
//!   along +x), y to the right looking downstream, z down. Depth is z.
//! - **H**, heading: O turned 180° about z, so x points upstream and y to the left looking
//!   downstream. Euler angles are measured from H so that a turbine facing the current has
//!   zero yaw.
//! - **B**, body: origin at the centre of buoyancy of the fully submerged hull; x forward
//!   (towards the rotors, into the current), y to starboard, z down. Roll, pitch, yaw are the
//!   Z-Y-X Euler angles of B relative to H: pitch positive nose up, roll positive starboard
//!   down, yaw positive nose to starboard.
//! Forces and moments are resolved in B, moments about the B origin.

pub mod body;
pub mod constants;
pub mod controller;
pub mod flow;
pub mod integrator;
pub mod mooring;
pub mod polar;
pub mod rotor;
pub mod wing;
