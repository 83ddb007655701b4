//! Added mass of the hull by strip theory.
//!
//! Each strip of a member carries the 2-D added mass of its section for motion across the
//! member, and its own rotational added inertia; members add an axial added mass at their
//! centre. With T = [I, −S(r)] mapping ν = [v; ω] to a strip's velocity, each strip adds
//! Tᵀ A T to the 6×6 matrix, so the sum is symmetric and positive semi-definite, and positive
//! definite with the rigid body's.
//!
//! Sections (Newman, *Marine Hydrodynamics*, 1977, §4.13 and table 4.3):
//! - circle of radius R, motion across: ρπR² per length (tank, nacelles);
//! - ellipse with semi-axes a (along the chord) and b (across it): ρπa² for motion across the
//!   chord, ρπb² along it, ρπ(a² − b²)²/8 in rotation about the span (the wing, a = c/2, b = t/2);
//! - axial: the tank as a prolate spheroid of its slenderness, k₁ρV with Lamb's k₁ (Newman
//!   table 4.3 formula via the eccentricity); a nacelle as a disc of its outer radius, (8/3)ρR³.
//! Strip theory neglects the 3-D relief at the ends: it overestimates the transverse added mass
//! of the short nacelles (L/D = 0.67) and of the AR-6 wing.
//!
//! The added mass enters the equations of motion as inertia only, (M_RB + M_A)·ν̇, as in
//! Morison-type strip models (HydroDyn, the FAU model): its Coriolis and Munk terms are left out.
//! The wing's steady potential-flow moment belongs to its section polar, and the slender tank's
//! Munk moment is in practice largely offset by viscous cross-flow lift, which the strip drag does
//! not model either; kept alone, the Munk moment of the wing's 600 t heave added mass would pitch
//! the body over in a minute. Kinetic energy ½νᵀ(M_RB + M_A)ν is still conserved without loads.

use nalgebra::{Matrix3, Matrix6, Vector3};
use std::f64::consts::PI;

/// Adds a translational added-mass tensor `a` (body axes) acting at `r`.
fn add_translational(m: &mut Matrix6<f64>, a: &Matrix3<f64>, r: &Vector3<f64>) {
    let s = r.cross_matrix();
    let coupling = -(a * s);
    let mut block = m.fixed_view_mut::<3, 3>(0, 0);
    block += a;
    let mut block = m.fixed_view_mut::<3, 3>(0, 3);
    block += coupling;
    let mut block = m.fixed_view_mut::<3, 3>(3, 0);
    block += coupling.transpose();
    let mut block = m.fixed_view_mut::<3, 3>(3, 3);
    block -= s * a * s;
}

/// Lamb's longitudinal added-mass coefficient k₁ of a prolate spheroid of length-to-diameter
/// ratio `slenderness` (Newman 1977, table 4.3 formula).
pub fn prolate_spheroid_k1(slenderness: f64) -> f64 {
    let e = (1.0 - 1.0 / (slenderness * slenderness)).sqrt();
    let alpha0 = 2.0 * (1.0 - e * e) / e.powi(3) * (0.5 * ((1.0 + e) / (1.0 - e)).ln() - e);
    alpha0 / (2.0 - alpha0)
}

/// A cylinder along body x: `length`, `diameter`, centred at `centre`, strips of about 1 m.
fn cylinder(
    m: &mut Matrix6<f64>,
    rho: f64,
    centre: Vector3<f64>,
    length: f64,
    diameter: f64,
    axial: f64,
) {
    let n = length.ceil() as usize;
    let dl = length / n as f64;
    let across = rho * PI * diameter * diameter / 4.0 * dl;
    let a = Matrix3::from_diagonal(&Vector3::new(0.0, across, across));
    for i in 0..n {
        let x = -length / 2.0 + (i as f64 + 0.5) * dl;
        add_translational(m, &a, &(centre + Vector3::new(x, 0.0, 0.0)));
    }
    add_translational(
        m,
        &Matrix3::from_diagonal(&Vector3::new(axial, 0.0, 0.0)),
        &centre,
    );
}

/// The hull's added-mass matrix about the body origin, for ν = [v; ω] in body axes.
pub fn hull_added_mass(geometry: &HullGeometry) -> Matrix6<f64> {
    let g = geometry;
    let rho = g.water_density;
    let mut m = Matrix6::zeros();
    let tank_volume = PI * g.tank_diameter.powi(2) / 4.0 * g.tank_length;
    let k1 = prolate_spheroid_k1(g.tank_length / g.tank_diameter);
    cylinder(
        &mut m,
        rho,
        Vector3::zeros(),
        g.tank_length,
        g.tank_diameter,
        k1 * rho * tank_volume,
    );
    let disc = 8.0 / 3.0 * rho * (g.nacelle_diameter / 2.0).powi(3);
    for side in [-1.0, 1.0] {
        cylinder(
            &mut m,
            rho,
            Vector3::new(0.0, side * g.nacelle_y, 0.0),
            g.nacelle_length,
            g.nacelle_diameter,
            disc,
        );
    }
    // Wing: strips along y, chord along x, thickness along z.
    let (a, b) = (g.wing_chord / 2.0, g.wing_thickness / 2.0);
    let n = g.wing_span.ceil() as usize;
    let dl = g.wing_span / n as f64;
    let strip = Matrix3::from_diagonal(&Vector3::new(
        rho * PI * b * b * dl,
        0.0,
        rho * PI * a * a * dl,
    ));
    let rotation = rho * PI * (a * a - b * b).powi(2) / 8.0 * dl;
    for side in [-1.0, 1.0] {
        for i in 0..n {
            let y = side * (g.tank_diameter / 2.0 + (i as f64 + 0.5) * dl);
            add_translational(&mut m, &strip, &Vector3::new(0.0, y, 0.0));
            m[(4, 4)] += rotation;
        }
    }
    m
}

/// The hull's members as the design gives them (see `hull.rs` for the layout): dimensions [m],
/// drag coefficients, the trim volume [m³] and the water's density [kg/m³].
#[derive(Clone, Copy, Debug)]
pub struct HullGeometry {
    pub tank_length: f64,
    pub tank_diameter: f64,
    pub trim_volume: f64,
    pub tank_axial_drag: f64,
    pub tank_cross_drag: f64,
    pub nacelle_length: f64,
    /// Outer diameter; the inner one is the flooded bore's.
    pub nacelle_diameter: f64,
    pub nacelle_inner_diameter: f64,
    pub nacelle_axial_drag: f64,
    pub nacelle_cross_drag: f64,
    pub nacelle_y: f64,
    pub wing_span: f64,
    pub wing_chord: f64,
    pub wing_thickness: f64,
    pub water_density: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seed Table 2's hull (its drag coefficients and trim volume do not enter here).
    fn baseline() -> HullGeometry {
        HullGeometry {
            tank_length: 15.0,
            tank_diameter: 2.2,
            trim_volume: 0.0,
            tank_axial_drag: 0.0,
            tank_cross_drag: 0.0,
            nacelle_length: 4.0,
            nacelle_diameter: 6.0,
            nacelle_inner_diameter: 4.0,
            nacelle_axial_drag: 0.0,
            nacelle_cross_drag: 0.0,
            nacelle_y: 19.1,
            wing_span: 15.0,
            wing_chord: 5.0,
            wing_thickness: 0.6,
            water_density: 1030.0,
        }
    }

    #[test]
    fn matrix_is_symmetric_positive_definite() {
        let m = hull_added_mass(&baseline());
        assert!((m - m.transpose()).norm() < 1e-6 * m.norm());
        assert!(m.cholesky().is_some());
    }

    #[test]
    fn tank_values_by_hand() {
        // The tank alone: across, ρπR²L = 1030·π·1.21·15 = 58 731 kg; pitch about its middle,
        // ρπR²·L³/12 = 1 101 210 kg m² (strips of 1 m: Σx² = 15·(15² − 1)/12 per metre).
        let g = HullGeometry {
            nacelle_diameter: 0.0,
            wing_chord: 0.0,
            wing_thickness: 0.0,
            ..baseline()
        };
        let m = hull_added_mass(&g);
        let across = 1030.0 * PI * 1.21 * 15.0;
        assert!((m[(1, 1)] - across).abs() < 1e-6 * across);
        assert!((m[(2, 2)] - across).abs() < 1e-6 * across);
        let pitch = 1030.0 * PI * 1.21 * (15.0 * (225.0 - 1.0) / 12.0);
        assert!((m[(4, 4)] - pitch).abs() < 1e-6 * pitch, "{}", m[(4, 4)]);
    }

    #[test]
    fn spheroid_coefficient_matches_lambs_table() {
        // Lamb, *Hydrodynamics*, §373 table: k₁ = 0.5 for the sphere, 0.209 at L/D 2, 0.082 at
        // 3.99, 0.045 at 6.01, 0.036 at 6.97.
        for (ratio, k1) in [
            (1.0001, 0.5),
            (2.0, 0.209),
            (3.99, 0.082),
            (6.01, 0.045),
            (6.97, 0.036),
        ] {
            let ours = prolate_spheroid_k1(ratio);
            assert!(
                (ours - k1).abs() < 0.0015,
                "L/D {ratio}: {ours} against {k1}"
            );
        }
    }
}
