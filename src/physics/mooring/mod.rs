//! The mooring: the lumped-mass cable the body is moored by, and the elastic catenary that gives
//! its first static shape and checks it.

pub mod cable;
pub mod catenary;
