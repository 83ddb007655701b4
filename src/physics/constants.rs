//! Constants of the environment.

/// Sea water density of the seed paper (slides: ρ = 1030 kg/m³).
pub const WATER_DENSITY: f64 = 1030.0;

/// Standard acceleration of gravity (3rd CGPM, 1901).
pub const GRAVITY: f64 = 9.80665;
