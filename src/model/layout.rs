//! Where the parts sit on the body, in body coordinates (docs/physics.md, "Frames and signs"):
//! the rotor hubs and the cable attachment point. The hull's own layout (tank, wing, nacelles)
//! is `physics::body::hull`'s.

use crate::physics::body::hull::NACELLE_Y;
use crate::physics::body::rigid_body::BodyState;
use nalgebra::Vector3;

/// The cable attachment point (CAP) on the body [m] (seed Table 1: CAP = [2.72, 0, 2]).
pub const CABLE_ATTACHMENT: Vector3<f64> = Vector3::new(2.72, 0.0, 2.0);

/// Depth of the rotor axes below the body origin [m]. CALIBRATED: the seed gives no vertical
/// position for the rotors (its Fig. 1 is not to scale). The thrust line's depth against the
/// cable's pull at the CAP (2 m below) sets the pitch trim: on the tank axis (0 m) the body
/// trims 15–20° nose up at 50/50 and 1.6 m/s on the bare hull, at the CAP's depth 23° nose
/// down, at 1.28 m level; with the trim volume, 0.57 m puts the static equilibrium of that
/// case level (pitch +0.05°), as the seed's Table 3 has it (0°). The nacelles' hull strips
/// stay on the tank axis, where Table 1's inertia puts them; the shafts sit 0.57 m low inside
/// the 6 m generator rings. See docs/validation.md.
pub const ROTOR_AXIS_DEPTH: f64 = 0.57;

/// Rotor hubs [m]: on the nacelle axes at the outer ends of the wing (seed §2.1), rotor 1
/// starboard, rotor 2 port, one metre ahead of the 4 m nacelles' front faces, and
/// [`ROTOR_AXIS_DEPTH`] below the tank axis.
pub const HUBS: [Vector3<f64>; 2] = [
    Vector3::new(3.0, NACELLE_Y, ROTOR_AXIS_DEPTH),
    Vector3::new(3.0, -NACELLE_Y, ROTOR_AXIS_DEPTH),
];

/// Earth-frame position and velocity of the cable attachment point of the body in `body`.
pub fn attachment(body: &BodyState) -> (Vector3<f64>, Vector3<f64>) {
    let p = body.position + body.attitude * CABLE_ATTACHMENT;
    let v = body.attitude * (body.velocity + body.rate.cross(&CABLE_ATTACHMENT));
    (p, v)
}
