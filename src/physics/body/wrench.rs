//! A force and a moment, resolved in the body frame, the moment about the body origin.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::ops::AddAssign;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

impl Wrench {
    /// The wrench of `force` acting at `point` (both in the body frame).
    pub fn at(point: &Vector3<f64>, force: Vector3<f64>) -> Self {
        Wrench {
            force,
            moment: point.cross(&force),
        }
    }

    /// The linear extrapolation `self + f·(self − earlier)`.
    pub fn extrapolated(&self, earlier: &Wrench, f: f64) -> Wrench {
        Wrench {
            force: self.force + (self.force - earlier.force) * f,
            moment: self.moment + (self.moment - earlier.moment) * f,
        }
    }
}

impl AddAssign for Wrench {
    fn add_assign(&mut self, rhs: Self) {
        self.force += rhs.force;
        self.moment += rhs.moment;
    }
}
