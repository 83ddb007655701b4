//! Mass properties of the body: the dry structure of seed Table 1 plus the ballast water.

use super::tank::BallastTank;
use nalgebra::{Matrix3, Matrix6, Vector3};

/// The structure without ballast water (seed Table 1 read as dry: its total mass and CG–CB
/// offset describe the turbine before water is let into the tank).
#[derive(Clone, Debug, PartialEq)]
pub struct DryBody {
    /// Total mass [kg] (Table 1: 218 680 kg).
    pub mass: f64,
    /// Centre of gravity relative to the centre of buoyancy, body frame [m]
    /// (Table 1: CG − CB = [−0.0023, 0, 0.057]; positive z puts the CG below the CB).
    pub cg: Vector3<f64>,
    /// Principal moments of inertia about the CG [kg m²] (Table 1: Ix, Iy, Iz).
    pub inertia: Vector3<f64>,
}

/// Mass properties about the body origin for one ballast state.
#[derive(Clone, Debug, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    /// Centre of gravity, body frame [m].
    pub cg: Vector3<f64>,
    /// Inertia tensor about the body origin [kg m²].
    pub inertia: Matrix3<f64>,
    /// The 6×6 mass matrix for ν = [v; ω] about the body origin: rigid body plus added mass.
    pub matrix: Matrix6<f64>,
    /// Its inverse, formed once per ballast change rather than per derivative evaluation.
    pub inverse: Matrix6<f64>,
}

/// Inertia of a point mass `m` at `r` about the origin.
fn point_inertia(m: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m
}

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    a.cross_matrix()
}

impl MassProperties {
    pub fn new(
        dry: &DryBody,
        tank: &BallastTank,
        fill_fore: f64,
        fill_aft: f64,
        added: &Matrix6<f64>,
    ) -> Self {
        let mut mass = dry.mass;
        let mut first_moment = dry.cg * dry.mass;
        let mut inertia = Matrix3::from_diagonal(&dry.inertia) + point_inertia(dry.mass, &dry.cg);
        for (m, r) in tank.water(fill_fore, fill_aft) {
            mass += m;
            first_moment += r * m;
            inertia += point_inertia(m, &r);
        }
        let cg = first_moment / mass;
        let mut matrix = Matrix6::zeros();
        matrix
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * mass));
        matrix
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-skew(&cg) * mass));
        matrix
            .fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&cg) * mass));
        matrix.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
        matrix += added;
        let inverse = matrix
            .try_inverse()
            .expect("a rigid-body mass matrix with positive mass and inertia is invertible");
        MassProperties {
            mass,
            cg,
            inertia,
            matrix,
            inverse,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::test_fixtures::WATER_DENSITY;

    fn dry() -> DryBody {
        DryBody {
            mass: 218_680.0,
            cg: Vector3::new(-0.0023, 0.0, 0.057),
            inertia: Vector3::new(4.66e7, 1.46e6, 4.72e7),
        }
    }

    fn tank() -> BallastTank {
        BallastTank {
            chamber_volume: 20.0,
            fore_centre: Vector3::new(4.5, 0.0, 0.0),
            aft_centre: Vector3::new(-4.5, 0.0, 0.0),
            water_density: WATER_DENSITY,
        }
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite() {
        let p = MassProperties::new(&dry(), &tank(), 0.75, 0.25, &Matrix6::zeros());
        assert!((p.matrix - p.matrix.transpose()).norm() < 1e-9);
        assert!(p.matrix.cholesky().is_some());
        assert!((p.matrix * p.inverse - Matrix6::identity()).norm() < 1e-9);
    }

    #[test]
    fn water_moves_the_cg_towards_the_fuller_chamber() {
        let dry = dry();
        let tank = tank();
        let p = MassProperties::new(&dry, &tank, 1.0, 0.0, &Matrix6::zeros());
        // 20 600 kg at x = +4.5 m against 218 680 kg at x = −0.0023 m.
        let water = WATER_DENSITY * 20.0;
        let expected_x = (dry.mass * -0.0023 + water * 4.5) / (dry.mass + water);
        assert!((p.cg.x - expected_x).abs() < 1e-12);
        assert!((p.mass - (dry.mass + water)).abs() < 1e-9);
    }
}
