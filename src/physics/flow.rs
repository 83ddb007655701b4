//! The undisturbed flow field. Every force model samples the current only through
//! [`Flow::velocity`], so that shear and turbulence reach each part without touching it.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Flow {
    /// Mean current speed along +x of the earth frame [m/s].
    pub speed: f64,
}

impl Flow {
    /// Undisturbed water velocity in the earth frame at `position` (earth frame) and `time`.
    #[inline]
    pub fn velocity(&self, _position: &Vector3<f64>, _time: f64) -> Vector3<f64> {
        Vector3::new(self.speed, 0.0, 0.0)
    }
}
