//! The FMI 2.0 Co-Simulation boundary: one thin layer over [`crate::model`].

pub mod exports;
pub mod instance;
pub mod logger;
pub mod snapshot;
pub mod state;
pub mod types;
pub mod uri;
pub mod values;
pub mod variables;
