//! The FMI 2.0 Co-Simulation boundary: one thin layer over [`crate::model`], and what the
//! FMI 3.0 layer ([`crate::fmi3`]) shares with it: the instance, its state machine's states,
//! the FMU state blobs, the value checks and the logger.

pub mod exports;
pub mod fmu_state;
pub mod guard;
pub mod instance;
pub mod logger;
pub mod snapshot;
pub mod state;
pub mod types;
pub mod uri;
pub mod values;
pub mod variables;
