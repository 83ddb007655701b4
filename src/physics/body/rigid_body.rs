//! Newton–Euler equations of the 6-DOF main body about the body origin (the centre of
//! buoyancy), with the centre of gravity offset by the ballast water: the seed's eq. (1) in the
//! general form for an origin other than the CG (Fossen, *Handbook of Marine Craft
//! Hydrodynamics*, 2011, eq. 3.43–3.45). With the CG at the origin it reduces to the seed's
//! m v̇ = F − m ω×v and I ω̇ = M − ω×(Iω).

use super::mass::MassProperties;
use super::wrench::Wrench;
use nalgebra::{Quaternion, SVector, UnitQuaternion, Vector3, Vector6};

/// Length of the body state vector: position (3), attitude quaternion (4), velocity (3) and
/// angular rate (3), at the offsets below.
pub const BODY_STATES: usize = 13;
const POSITION: usize = 0;
const ATTITUDE: usize = 3;
const VELOCITY: usize = 7;
const RATE: usize = 10;
/// The position's earth z, the depth.
const DEPTH: usize = POSITION + 2;
const _: () = assert!(RATE == VELOCITY + 3);

pub type BodyVector = SVector<f64, BODY_STATES>;

/// The depth of the body origin in a state vector [m], positive down.
#[inline]
pub fn depth(x: &BodyVector) -> f64 {
    x[DEPTH]
}

/// The attitude quaternion (w, i, j, k) of a state vector, as it stands.
#[inline]
fn quaternion(x: &BodyVector) -> Quaternion<f64> {
    Quaternion::new(
        x[ATTITUDE],
        x[ATTITUDE + 1],
        x[ATTITUDE + 2],
        x[ATTITUDE + 3],
    )
}

#[inline]
fn set_quaternion(x: &mut BodyVector, q: &Quaternion<f64>) {
    x[ATTITUDE] = q.w;
    x[ATTITUDE + 1] = q.i;
    x[ATTITUDE + 2] = q.j;
    x[ATTITUDE + 3] = q.k;
}

/// Puts a state vector's attitude back on the unit sphere, where an RK4 step leaves it off by
/// O(h⁵).
pub fn normalise_attitude(x: &mut BodyVector) {
    let q = UnitQuaternion::from_quaternion(quaternion(x));
    set_quaternion(x, q.quaternion());
}

/// The body's state. Position in the earth frame; attitude q maps body vectors to earth;
/// velocity and rate in the body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    pub position: Vector3<f64>,
    pub attitude: UnitQuaternion<f64>,
    pub velocity: Vector3<f64>,
    pub rate: Vector3<f64>,
}

impl BodyState {
    pub fn to_vector(&self) -> BodyVector {
        let mut x = BodyVector::zeros();
        x.fixed_rows_mut::<3>(POSITION).copy_from(&self.position);
        set_quaternion(&mut x, self.attitude.quaternion());
        x.fixed_rows_mut::<3>(VELOCITY).copy_from(&self.velocity);
        x.fixed_rows_mut::<3>(RATE).copy_from(&self.rate);
        x
    }

    /// Reads a state vector; the quaternion is normalised (RK4 stages drift off the unit
    /// sphere at O(h⁵)).
    pub fn from_vector(x: &BodyVector) -> Self {
        BodyState {
            position: x.fixed_rows::<3>(POSITION).into_owned(),
            attitude: UnitQuaternion::from_quaternion(quaternion(x)),
            velocity: x.fixed_rows::<3>(VELOCITY).into_owned(),
            rate: x.fixed_rows::<3>(RATE).into_owned(),
        }
    }

    /// Velocity of the body origin in the earth frame.
    pub fn earth_velocity(&self) -> Vector3<f64> {
        self.attitude * self.velocity
    }
}

/// Time derivative of the body state under `load` (body frame, about the origin).
pub fn derivative(s: &BodyState, mass: &MassProperties, load: &Wrench) -> BodyVector {
    let (v, w) = (&s.velocity, &s.rate);
    let m = mass.mass;
    let rg = &mass.cg;
    // Coriolis and centripetal terms of the rigid body, C(ν)ν.
    let coriolis_force = w.cross(v) * m + w.cross(&w.cross(rg)) * m;
    let coriolis_moment = w.cross(&(mass.inertia * w)) + rg.cross(&w.cross(v)) * m;
    let rhs = Vector6::new(
        load.force.x - coriolis_force.x,
        load.force.y - coriolis_force.y,
        load.force.z - coriolis_force.z,
        load.moment.x - coriolis_moment.x,
        load.moment.y - coriolis_moment.y,
        load.moment.z - coriolis_moment.z,
    );
    let acc = mass.inverse * rhs;
    let q_dot = s.attitude.quaternion() * Quaternion::from_imag(*w) * 0.5;
    let mut dx = BodyVector::zeros();
    dx.fixed_rows_mut::<3>(POSITION)
        .copy_from(&s.earth_velocity());
    set_quaternion(&mut dx, &q_dot);
    // Velocity and rate follow each other: ν̇ = [v̇; ω̇].
    dx.fixed_rows_mut::<6>(VELOCITY).copy_from(&acc);
    dx
}

/// The body-frame acceleration and angular acceleration, ν̇ = [v̇; ω̇], of a state's derivative.
pub fn accelerations(dx: &BodyVector) -> (Vector3<f64>, Vector3<f64>) {
    (
        dx.fixed_rows::<3>(VELOCITY).into_owned(),
        dx.fixed_rows::<3>(RATE).into_owned(),
    )
}

/// A rotor spinning about a body-fixed axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spin {
    /// Unit spin axis, body frame.
    pub axis: Vector3<f64>,
    /// Polar moment of inertia about the axis [kg m²] (seed Table 1: 1.87e5 each).
    pub inertia: f64,
    /// Spin rate about the axis relative to the body [rad/s].
    pub speed: f64,
}

/// Gyroscopic moment of any number of spinning rotors on the body turning at `rate`: the
/// seed slides' F_G = I_x^r [ω_x^r, 0, 0] × [ω_x, ω_y, ω_z], summed, i.e. h × ω with h the
/// rotors' angular momentum relative to the body.
pub fn gyroscopic_moment(rate: &Vector3<f64>, rotors: &[Spin]) -> Vector3<f64> {
    let h: Vector3<f64> = rotors.iter().map(|r| r.axis * (r.inertia * r.speed)).sum();
    h.cross(rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gyroscopic_moment_follows_the_precession_law() {
        // A rotor spinning at 1.6 rad/s about body x while the body yaws at 0.01 rad/s feels a
        // pitch moment of I·Ω·ω_z = 1.87e5 · 1.6 · 0.01 = 2992 N m about −y (h × ω).
        let rotor = Spin {
            axis: Vector3::x(),
            inertia: 1.87e5,
            speed: 1.6,
        };
        let m = gyroscopic_moment(&Vector3::new(0.0, 0.0, 0.01), &[rotor]);
        assert!((m - Vector3::new(0.0, -2992.0, 0.0)).norm() < 1e-9);
        // Two counter-rotating rotors cancel; a rate about the spin axis gives none.
        let counter = Spin {
            speed: -1.6,
            ..rotor
        };
        assert!(gyroscopic_moment(&Vector3::new(0.1, 0.2, 0.3), &[rotor, counter]).norm() < 1e-12);
        assert!(gyroscopic_moment(&Vector3::new(0.3, 0.0, 0.0), &[rotor]).norm() < 1e-12);
    }
}
