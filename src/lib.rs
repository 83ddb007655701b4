//! Moored dual-rotor ocean current turbine: physics modules and their FMI 2.0 Co-Simulation
//! boundary.
//!
//! Data flows one way: state → flow field → component forces → sum → derivatives. The physics
//! (`physics`, `model`) knows nothing of FMI; `fmi` is the one thin layer over it. `design`
//! holds the turbine's constants, which `model` builds the `physics` parts from.

pub mod design;
pub mod fmi;
pub mod fmi3;
pub mod model;
pub mod physics;
