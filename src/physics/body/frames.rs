//! Attitude of the body (docs/physics.md, "Frames and signs"): Euler angles and the unit
//! quaternion the integrator carries (no gimbal lock at ±90° pitch, which the extreme fill
//! cases can approach); the tests check it against the seed's transformation matrix L_OB.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

/// The fixed half turn about z from the earth frame O (x downstream) to the heading frame H
/// (x upstream): v_O = HEADING v_H.
fn heading() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
}

/// The attitude quaternion q (v_O = q v_B) for the given Euler angles.
pub fn attitude(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    heading() * UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

/// (roll, pitch, yaw) of the attitude q; pitch in [-π/2, π/2].
pub fn euler_angles(q: &UnitQuaternion<f64>) -> (f64, f64, f64) {
    (heading().inverse() * q).euler_angles()
}

/// The rotation matrix of q, B to O.
pub fn body_to_earth(q: &UnitQuaternion<f64>) -> Rotation3<f64> {
    q.to_rotation_matrix()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// The seed slides' L_OB, mapping heading-frame vectors into the body frame (v_B = L v_H), for
    /// roll φ, pitch θ and yaw ψ. The slides print two entries wrongly: (3,1) must be
    /// cψ sθ cφ + sψ sφ (printed with a minus) and (3,3) must be cθ cφ (printed cθ sφ); both follow
    /// from L_OB = R_x(φ)ᵀ R_y(θ)ᵀ R_z(ψ)ᵀ.
    fn l_ob(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
        let (sf, cf) = roll.sin_cos();
        let (st, ct) = pitch.sin_cos();
        let (sa, ca) = yaw.sin_cos();
        Matrix3::new(
            ca * ct,
            sa * ct,
            -st,
            ca * st * sf - sa * cf,
            ca * cf + sa * st * sf,
            ct * sf,
            ca * st * cf + sa * sf,
            -ca * sf + sa * st * cf,
            ct * cf,
        )
    }

    const CASES: [(f64, f64, f64); 5] = [
        (0.0, 0.0, 0.0),
        (0.1, -0.2, 0.3),
        (-1.2, 0.7, 2.5),
        (2.9, -1.4, -3.0),
        (0.5, 1.5, -0.9),
    ];

    #[test]
    fn l_ob_is_orthonormal_with_unit_determinant() {
        for (r, p, y) in CASES {
            let l = l_ob(r, p, y);
            assert!((l * l.transpose() - Matrix3::identity()).norm() < 1e-14);
            assert!((l.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn l_ob_equals_independent_rotation() {
        for (r, p, y) in CASES {
            let independent = Rotation3::from_euler_angles(r, p, y).inverse();
            assert!((l_ob(r, p, y) - independent.matrix()).norm() < 1e-14);
        }
    }

    #[test]
    fn euler_angles_round_trip_through_the_quaternion() {
        for (r, p, y) in CASES {
            let (r2, p2, y2) = euler_angles(&attitude(r, p, y));
            assert!((r - r2).abs() < 1e-12 && (p - p2).abs() < 1e-12 && (y - y2).abs() < 1e-12);
        }
    }

    #[test]
    fn zero_attitude_faces_the_current_and_pitch_lifts_the_nose() {
        let level = body_to_earth(&attitude(0.0, 0.0, 0.0));
        // Body x (nose) points upstream, −x of the earth frame; body z stays down.
        assert!((level * Vector3::x() + Vector3::x()).norm() < 1e-15);
        assert!((level * Vector3::z() - Vector3::z()).norm() < 1e-15);
        // 10° nose up: the nose rises, so its earth z (depth) becomes negative.
        let up = body_to_earth(&attitude(0.0, 10f64.to_radians(), 0.0));
        assert!((up * Vector3::x()).z < -0.17);
        // Starboard down for positive roll: body y gains depth.
        let rolled = body_to_earth(&attitude(0.2, 0.0, 0.0));
        assert!((rolled * Vector3::y()).z > 0.19);
    }

    #[test]
    fn quaternion_matches_l_ob_and_the_heading_turn() {
        for (r, p, y) in CASES {
            let q = body_to_earth(&attitude(r, p, y));
            let flip = Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0));
            // L_OB maps H into B, so B→O is flip · L_OBᵀ.
            assert!((q.matrix() - flip * l_ob(r, p, y).transpose()).norm() < 1e-14);
        }
    }
}
