//! The body's motion as the force models see it, and the water's velocity relative to a point
//! of the body: the one place where the flow field and the body's kinematics meet.

use crate::physics::flow::Flow;
use nalgebra::{Rotation3, Vector3};

#[derive(Clone, Copy)]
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
    /// The undisturbed water at a force model's points, earth frame, by point index, when the
    /// caller sampled it already; otherwise the flow is sampled at each point.
    pub held_water: Option<&'a [Vector3<f64>]>,
}

impl BodyMotion<'_> {
    /// The undisturbed water's velocity relative to the body point `c` (body frame), in the body
    /// frame, and that point in the earth frame.
    #[inline]
    pub fn relative_water(&self, c: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let p = self.position + self.rot * c;
        self.relative(c, p, self.flow.velocity(&p, self.time))
    }

    /// [`BodyMotion::relative_water`] at the force model's point number `i`, with the held
    /// water there when there is some.
    #[inline]
    pub fn relative_water_at(&self, i: usize, c: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let p = self.position + self.rot * c;
        let water = match self.held_water {
            Some(w) => w[i],
            None => self.flow.velocity(&p, self.time),
        };
        self.relative(c, p, water)
    }

    /// The undisturbed water at body point `c`, earth frame.
    #[inline]
    pub fn water(&self, c: &Vector3<f64>) -> Vector3<f64> {
        self.flow
            .velocity(&(self.position + self.rot * c), self.time)
    }

    #[inline]
    fn relative(
        &self,
        c: &Vector3<f64>,
        p: Vector3<f64>,
        water: Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let water = self.rot.inverse_transform_vector(&water);
        (water - self.velocity - self.rate.cross(c), p)
    }
}
