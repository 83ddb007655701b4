//! The FMI 3.0 Co-Simulation boundary: the same instance, model, FMU state blobs, value checks
//! and logger as FMI 2.0's ([`crate::fmi`]), under FMI 3.0's functions and state machine, in
//! the same binary (FMI 3.0's names do not clash with FMI 2.0's). A row of the variable table
//! with a count is one array here ([`arrays`]).

pub mod arrays;
pub mod exports;
pub mod state;
pub mod types;
pub mod unsupported;
