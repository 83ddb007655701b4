//! Constants of nature. The water's density is the design's (`crate::design`).

/// Standard acceleration of gravity (3rd CGPM, 1901).
pub const GRAVITY: f64 = 9.80665;
