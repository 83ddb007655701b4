//! The main wing by strip theory: two spans between the tank and the nacelles, rigidly set at an
//! incidence to the body x axis (the seed's: 15 m each, 5 m chord, +4°; Table 2 and §3).
//!
//! Each strip sees its own relative water velocity — the undisturbed flow at the strip's
//! quarter chord minus the body's motion there (translation and rotation) — of which only the
//! components in the section's plane count (the seed slides' V^i). Its angle of attack is the
//! flow's incidence on the chord line; lift acts normal to that flow, drag along it, and the
//! section moment about the quarter chord, from the design's finite-span polar (Cl, Cd, Cm over
//! ±180°; the seed's is `data/wing_polar.csv`). Lift and drag resolved on the chord give the
//! slides' tangential and axial coefficients C_t = C_D cos α − C_L sin α and C_a = C_D sin α −
//! C_L cos α (signs as the slides', forces opposite to the coefficients); the sum is the same.
//! Near the surface each strip's loads scale with its submerged fraction, as the hull's do.

use super::body::hull::submerged_fraction;
use super::body::kinematics::BodyMotion;
use super::body::wrench::Wrench;
use super::polar::Polar;
use nalgebra::Vector3;

/// Strips per side: ten of 1.5 m.
const STRIPS_PER_SIDE: usize = 10;

#[derive(Clone, Debug, PartialEq)]
pub struct Wing {
    polar: Polar,
    /// Quarter-chord points of the strips, body frame [m].
    points: Vec<Vector3<f64>>,
    /// Strip span [m].
    span: f64,
    chord: f64,
    thickness: f64,
    /// Static pitch of the chord line to body x [rad].
    incidence: f64,
    water_density: f64,
}

/// The wing's loads and what it saw.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WingLoads {
    pub wrench: Wrench,
    /// Angle of attack averaged over the strips [rad].
    pub angle_of_attack: f64,
    /// Total lift, positive towards the section's upper side [N], and drag [N].
    pub lift: f64,
    pub drag: f64,
}

impl Wing {
    /// A wing from the tank wall (y = ±`root`) outwards over `span` per side, its chord set at
    /// `incidence` to body x, in water of `water_density`.
    pub fn new(
        polar: Polar,
        root: f64,
        span: f64,
        chord: f64,
        thickness: f64,
        incidence: f64,
        water_density: f64,
    ) -> Self {
        let ds = span / STRIPS_PER_SIDE as f64;
        // Chord centred on x = 0, leading edge forward: the quarter chord at x = +c/4.
        let quarter = chord / 4.0;
        let mut points = Vec::with_capacity(2 * STRIPS_PER_SIDE);
        for side in [-1.0, 1.0] {
            for i in 0..STRIPS_PER_SIDE {
                let y = side * (root + (i as f64 + 0.5) * ds);
                points.push(Vector3::new(quarter, y, 0.0));
            }
        }
        Wing {
            polar,
            points,
            span: ds,
            chord,
            thickness,
            incidence,
            water_density,
        }
    }

    /// The strips' points, in the order of `BodyMotion::held_water`.
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// Loads on the wing, body frame about the origin.
    pub fn loads(&self, motion: &BodyMotion) -> WingLoads {
        let area = self.chord * self.span;
        let mut out = WingLoads::default();
        for (i, p) in self.points.iter().enumerate() {
            let (u, at) = motion.relative_water_at(i, p);
            // In the section's plane (x–z of the body): the spanwise component does not count.
            let (ux, uz) = (u.x, u.z);
            let speed2 = ux * ux + uz * uz;
            if speed2 == 0.0 {
                continue;
            }
            // Water arriving from ahead and below (−x, −z) meets the chord at a positive angle.
            let alpha = (-uz).atan2(-ux) + self.incidence;
            let (cl, cd, cm) = self.polar.coefficients(alpha);
            let q =
                0.5 * self.water_density * speed2 * area * submerged_fraction(at.z, self.thickness);
            let speed = speed2.sqrt();
            let along = Vector3::new(ux, 0.0, uz) / speed;
            // Normal to the flow, towards the upper side for positive lift.
            let normal = Vector3::new(-along.z, 0.0, along.x);
            let force = along * (q * cd) + normal * (q * cl);
            out.wrench += Wrench::at(p, force);
            out.wrench.moment.y += q * self.chord * cm;
            out.angle_of_attack += alpha;
            out.lift += q * cl;
            out.drag += q * cd;
        }
        out.angle_of_attack /= self.points.len() as f64;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::body::frames;
    use crate::physics::flow::Flow;
    use nalgebra::Rotation3;

    /// The wing on a body at rest at 75 m with attitude `rot` and angular rate `rate`.
    fn at_rest(rot: Rotation3<f64>, rate: Vector3<f64>, flow: &Flow) -> WingLoads {
        wing().loads(&BodyMotion {
            position: Vector3::new(0.0, 0.0, 75.0),
            rot,
            velocity: Vector3::zeros(),
            rate,
            flow,
            time: 0.0,
            held_water: None,
        })
    }

    const WING_PITCH: f64 = 4.0 * std::f64::consts::PI / 180.0;

    fn polar() -> Polar {
        crate::physics::test_fixtures::wing_polar()
    }

    fn wing() -> Wing {
        Wing::new(polar(), 1.1, 15.0, 5.0, 0.6, WING_PITCH, 1030.0)
    }

    #[test]
    fn level_wing_in_the_current_sees_its_static_pitch_and_lifts() {
        let rot = frames::body_to_earth(&frames::attitude(0.0, 0.0, 0.0));
        let flow = Flow::uniform(1.6);
        let l = at_rest(rot, Vector3::zeros(), &flow);
        assert!((l.angle_of_attack - WING_PITCH).abs() < 1e-12);
        // Lift up (−z in the level body), drag aft (−x: the water flows towards the tail).
        let (cl, cd, _) = polar().coefficients(WING_PITCH);
        let q = 0.5 * 1030.0 * 1.6 * 1.6 * 150.0;
        assert!((l.wrench.force.z + q * cl).abs() < 1e-6 * q);
        assert!((l.wrench.force.x + q * cd).abs() < 1e-6 * q);
        assert!((l.lift - q * cl).abs() < 1e-6 * q);
    }

    #[test]
    fn pitching_the_body_nose_up_raises_the_angle_of_attack() {
        let flow = Flow::uniform(1.6);
        let at = |pitch: f64| {
            let rot = frames::body_to_earth(&frames::attitude(0.0, pitch, 0.0));
            at_rest(rot, Vector3::zeros(), &flow)
        };
        let up = at(5f64.to_radians());
        assert!((up.angle_of_attack - (WING_PITCH + 5f64.to_radians())).abs() < 1e-9);
        assert!(up.lift > at(0.0).lift);
        // Rolling rate: the descending starboard strips see more incidence than the port ones.
        let rot = frames::body_to_earth(&frames::attitude(0.0, 0.0, 0.0));
        let rolling = at_rest(rot, Vector3::new(0.05, 0.0, 0.0), &flow);
        // Roll damping: the moment opposes the roll rate.
        assert!(rolling.wrench.moment.x < 0.0, "{:?}", rolling.wrench);
    }
}
