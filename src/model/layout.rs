//! Where the cable meets the body, in earth coordinates. Where the parts sit on the body (the
//! hubs, the cable attachment point, the rotor axes' depth) is the design's: `Design::hubs`,
//! `body.cable_attachment` and `rotor.axis_depth` of `crate::design`.

use crate::physics::body::rigid_body::BodyState;
use nalgebra::Vector3;

/// Earth-frame position and velocity of the point `cap` of the body (body frame) in `body`.
pub fn attachment(body: &BodyState, cap: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let p = body.position + body.attitude * cap;
    let v = body.attitude * (body.velocity + body.rate.cross(cap));
    (p, v)
}
