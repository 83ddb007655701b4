//! A force and a moment, resolved in the body frame, the moment about the body origin.

use nalgebra::Vector3;
use std::ops::AddAssign;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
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
}

impl AddAssign for Wrench {
    fn add_assign(&mut self, rhs: Self) {
        self.force += rhs.force;
        self.moment += rhs.moment;
    }
}
