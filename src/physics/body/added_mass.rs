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
//!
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
    let across = circle_across(rho, diameter) * dl;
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
    cylinder(
        &mut m,
        rho,
        Vector3::zeros(),
        g.tank_length,
        g.tank_diameter,
        tank_axial(g),
    );
    let disc = disc_axial(rho, g.nacelle_diameter);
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

/// 2-D added mass of a circle of `diameter` moving across its axis, per length [kg/m].
fn circle_across(rho: f64, diameter: f64) -> f64 {
    rho * PI * diameter * diameter / 4.0
}

/// Axial added mass of the tank, a prolate spheroid of its slenderness [kg].
fn tank_axial(g: &HullGeometry) -> f64 {
    let tank_volume = PI * g.tank_diameter.powi(2) / 4.0 * g.tank_length;
    prolate_spheroid_k1(g.tank_length / g.tank_diameter) * g.water_density * tank_volume
}

/// Axial added mass of a disc of `diameter` [kg].
fn disc_axial(rho: f64, diameter: f64) -> f64 {
    8.0 / 3.0 * rho * (diameter / 2.0).powi(3)
}

/// A member of the hull as the water's acceleration moves it: its centre (body frame) and
/// its inertia to that acceleration, ρV·I + A (body axes) [kg], the Froude–Krylov term of the
/// displaced water and the added mass of the same strip-theory sections as
/// [`hull_added_mass`]. Morison's equation gives each member (ρV + A)·a_w for a fluid
/// acceleration a_w at its centre; −A·a_body is already the added mass on the body's side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveInertia {
    pub centre: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

/// The tank, the two nacelles and the two wing halves as [`WaveInertia`]s; `wing_section`
/// is the wing's section area [m²] (the hull's, `hull.rs`).
pub fn wave_inertia(g: &HullGeometry, wing_section: f64) -> [WaveInertia; 5] {
    let rho = g.water_density;
    let member = |centre: Vector3<f64>, volume: f64, added: Vector3<f64>| WaveInertia {
        centre,
        inertia: Matrix3::from_diagonal(&(added + Vector3::repeat(rho * volume))),
    };
    let tank_across = circle_across(rho, g.tank_diameter) * g.tank_length;
    let tank = member(
        Vector3::zeros(),
        PI * g.tank_diameter.powi(2) / 4.0 * g.tank_length + g.trim_volume,
        Vector3::new(tank_axial(g), tank_across, tank_across),
    );
    let ring = PI * (g.nacelle_diameter.powi(2) - g.nacelle_inner_diameter.powi(2)) / 4.0;
    let nacelle_across = circle_across(rho, g.nacelle_diameter) * g.nacelle_length;
    let nacelle = |side: f64| {
        member(
            Vector3::new(0.0, side * g.nacelle_y, 0.0),
            ring * g.nacelle_length,
            Vector3::new(
                disc_axial(rho, g.nacelle_diameter),
                nacelle_across,
                nacelle_across,
            ),
        )
    };
    let (a, b) = (g.wing_chord / 2.0, g.wing_thickness / 2.0);
    let half_wing = |side: f64| {
        member(
            Vector3::new(0.0, side * (g.tank_diameter + g.wing_span) / 2.0, 0.0),
            wing_section * g.wing_span,
            Vector3::new(rho * PI * b * b, 0.0, rho * PI * a * a) * g.wing_span,
        )
    };
    [
        tank,
        nacelle(1.0),
        nacelle(-1.0),
        half_wing(1.0),
        half_wing(-1.0),
    ]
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
    fn the_wave_inertia_members_hold_the_hulls_translational_added_mass_and_volume() {
        let g = baseline();
        let members = wave_inertia(&g, 2.0552);
        let sum: Matrix3<f64> = members.iter().map(|m| m.inertia).sum();
        let volume = PI * 1.21 * 15.0 + 2.0 * PI * 5.0 * 4.0 + 2.0 * 2.0552 * 15.0;
        let expected = hull_added_mass(&g).fixed_view::<3, 3>(0, 0).into_owned()
            + Matrix3::identity() * 1030.0 * volume;
        assert!(
            (sum - expected).norm() < 1e-9 * expected.norm(),
            "{sum} {expected}"
        );
        // The members' moments about the origin cancel: the layout is symmetric.
        let first: Vector3<f64> = members.iter().map(|m| m.centre * m.inertia[(2, 2)]).sum();
        assert!(first.norm() < 1e-9);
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
