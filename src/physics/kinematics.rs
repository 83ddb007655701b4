//! The body's motion as the force models see it, and the water's velocity relative to a point
//! of the body: the one place where the flow field and the body's kinematics meet.

use super::flow::Flow;
use nalgebra::{Rotation3, Vector3};

pub struct BodyMotion<'a> {
    /// Body origin, earth frame [m].
    pub position: Vector3<f64>,
    /// Body to earth.
    pub rot: Rotation3<f64>,
    /// Velocity of the body origin and angular rate, body frame.
    pub velocity: Vector3<f64>,
    pub rate: Vector3<f64>,
    pub flow: &'a Flow,
    pub time: f64,
}

impl BodyMotion<'_> {
    /// The undisturbed water's velocity relative to the body point `c` (body frame), in the body
    /// frame, and that point in the earth frame.
    #[inline]
    pub fn relative_water(&self, c: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let p = self.position + self.rot * c;
        let water = self
            .rot
            .inverse_transform_vector(&self.flow.velocity(&p, self.time));
        (water - self.velocity - self.rate.cross(c), p)
    }
}
