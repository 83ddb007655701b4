//! The turbine as data: every physical constant of the moored turbine in one [`Design`], read
//! from a design file (`designs/seed.toml` is the built-in one) or changed by the FMU's design
//! parameters. The physics' parts are built from it; nothing else holds a turbine constant.
//!
//! The files of this module:
//! - `mod.rs`: the [`Design`], its parts, the quantities derived from it and its checks;
//! - `file.rs`: reading a design file and its tables, every error naming the file and the key;
//! - `quantity.rs`: a value with its unit, `"15 m"`, read into SI.

mod file;
pub mod quantity;

pub use file::load;

use crate::physics::body::added_mass::{self, HullGeometry};
use crate::physics::body::hull::Hull;
use crate::physics::body::mass::DryBody;
use crate::physics::body::tank::BallastTank;
use crate::physics::mooring::cable::CableProperties;
use crate::physics::polar::Polar;
use crate::physics::rotor::blade::{BladeTable, RotorGeometry};
use crate::physics::wing::Wing;
use nalgebra::{Matrix6, Vector3};
use std::sync::Arc;

/// The most blades a design's rotor may have.
pub const MAX_BLADES: usize = 20;

/// A turbine: its water, body, tank, nacelles, wing, rotors, generators and cable. SI units;
/// points in the body frame (docs/physics.md, "Frames and signs").
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// The file's `name` and `description`.
    pub name: String,
    pub description: String,
    pub water: Water,
    pub body: Body,
    pub tank: Tank,
    pub nacelle: Nacelle,
    pub wing: WingDesign,
    pub rotor: RotorDesign,
    pub generator: Generator,
    pub cable: CableDesign,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Water {
    /// [kg/m³]
    pub density: f64,
}

/// The structure without ballast water.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// [kg]
    pub mass: f64,
    /// Relative to the centre of buoyancy, the body origin [m].
    pub centre_of_gravity: Vector3<f64>,
    /// Principal moments about the centre of gravity [kg m²].
    pub inertia: Vector3<f64>,
    /// The cable attachment point [m].
    pub cable_attachment: Vector3<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Tank {
    /// [m]
    pub length: f64,
    pub diameter: f64,
    /// Both ballast chambers together, half each [m³].
    pub volume: f64,
    /// The chambers' centres at x = ±offset [m].
    pub chamber_offset: f64,
    /// Sealed volume beyond the cylinders', spread along the tank [m³].
    pub trim_volume: f64,
    /// Drag coefficients on the frontal disc and in cross flow.
    pub axial_drag: f64,
    pub cross_drag: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Nacelle {
    /// [m]
    pub length: f64,
    pub outer_diameter: f64,
    pub inner_diameter: f64,
    pub axial_drag: f64,
    pub cross_drag: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct WingDesign {
    /// Each side, from the tank wall to the nacelle [m].
    pub span: f64,
    pub chord: f64,
    pub thickness: f64,
    /// The chord's static pitch to body x [rad].
    pub incidence: f64,
    /// The finite wing's polar as the file gives it, made for `polar_aspect_ratio`.
    pub polar: Arc<Polar>,
    pub polar_aspect_ratio: f64,
    /// The lifting line's span efficiency e the polar was made with.
    pub span_efficiency: f64,
    /// Effective aspect ratio over geometric (end plates raise it).
    pub end_plate_factor: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RotorDesign {
    pub blades: usize,
    /// [m]
    pub hub_radius: f64,
    pub tip_radius: f64,
    /// About the shaft, each [kg m²].
    pub inertia: f64,
    /// The hub's distance ahead of the nacelle's front face [m].
    pub overhang: f64,
    /// The rotor axes' depth below the tank axis [m].
    pub axis_depth: f64,
    /// The blade's stations and their polars.
    pub table: Arc<BladeTable>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Generator {
    /// K of the torque law K·ω|ω| [N m s²].
    pub gain: f64,
    /// Electrical power over shaft power.
    pub efficiency: f64,
    /// The torque's first-order lag rate [1/s].
    pub lag_rate: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct CableDesign {
    /// [m]
    pub diameter: f64,
    /// [kg/m]
    pub mass_per_length: f64,
    /// EA [N]
    pub axial_stiffness: f64,
    pub normal_drag: f64,
    pub tangential_drag: f64,
    pub normal_added_mass: f64,
    pub tangential_added_mass: f64,
    /// Internal damping as a fraction of one segment's critical damping.
    pub damping_ratio: f64,
    /// Seabed contact per unit area [Pa/m] and its damping [Pa s/m].
    pub seabed_stiffness: f64,
    pub seabed_damping: f64,
}

impl Design {
    /// The built-in design, `designs/seed.toml` with its tables, compiled in. Read at each
    /// call (a few milliseconds, as the tables' parse at every start always was): a copy held
    /// in a static would outlive an importer's dlclose of the FMU as a leak.
    pub fn seed() -> Design {
        file::seed().expect("designs/seed.toml is a valid design")
    }

    /// Lateral position of the nacelle axes [m]: the tank's radius, a wing span and a
    /// nacelle's outer radius out.
    pub fn nacelle_y(&self) -> f64 {
        self.tank.diameter / 2.0 + self.wing.span + self.nacelle.outer_diameter / 2.0
    }

    /// Rotor hubs [m]: rotor 1 starboard, rotor 2 port, `overhang` ahead of the nacelles'
    /// front faces and `axis_depth` below the tank axis.
    pub fn hubs(&self) -> [Vector3<f64>; 2] {
        let x = self.nacelle.length / 2.0 + self.rotor.overhang;
        let y = self.nacelle_y();
        [1.0, -1.0].map(|side| Vector3::new(x, side * y, self.rotor.axis_depth))
    }

    /// The wing's effective aspect ratio: the geometric one of both spans over the chord,
    /// times the end-plate factor.
    pub fn wing_aspect_ratio(&self) -> f64 {
        self.wing.end_plate_factor * 2.0 * self.wing.span / self.wing.chord
    }

    pub fn rotor_geometry(&self) -> RotorGeometry {
        RotorGeometry {
            blades: self.rotor.blades,
            hub: self.rotor.hub_radius,
            tip: self.rotor.tip_radius,
        }
    }

    pub fn dry_body(&self) -> DryBody {
        DryBody {
            mass: self.body.mass,
            cg: self.body.centre_of_gravity,
            inertia: self.body.inertia,
        }
    }

    pub fn ballast_tank(&self) -> BallastTank {
        let x = self.tank.chamber_offset;
        BallastTank {
            chamber_volume: self.tank.volume / 2.0,
            fore_centre: Vector3::new(x, 0.0, 0.0),
            aft_centre: Vector3::new(-x, 0.0, 0.0),
            water_density: self.water.density,
        }
    }

    pub fn hull_geometry(&self) -> HullGeometry {
        let (t, n, w) = (&self.tank, &self.nacelle, &self.wing);
        HullGeometry {
            tank_length: t.length,
            tank_diameter: t.diameter,
            trim_volume: t.trim_volume,
            tank_axial_drag: t.axial_drag,
            tank_cross_drag: t.cross_drag,
            nacelle_length: n.length,
            nacelle_diameter: n.outer_diameter,
            nacelle_inner_diameter: n.inner_diameter,
            nacelle_axial_drag: n.axial_drag,
            nacelle_cross_drag: n.cross_drag,
            nacelle_y: self.nacelle_y(),
            wing_span: w.span,
            wing_chord: w.chord,
            wing_thickness: w.thickness,
            water_density: self.water.density,
        }
    }

    pub fn hull(&self) -> Hull {
        Hull::new(&self.hull_geometry())
    }

    /// The hull's added mass, which no fill changes.
    pub fn added_mass(&self) -> Matrix6<f64> {
        added_mass::hull_added_mass(&self.hull_geometry())
    }

    /// The wing, its polar carried from the table's aspect ratio to this design's.
    pub fn wing(&self) -> Result<Wing, String> {
        let w = &self.wing;
        let polar = w.polar.with_aspect_ratio(
            w.polar_aspect_ratio,
            self.wing_aspect_ratio(),
            w.span_efficiency,
        )?;
        Ok(Wing::new(
            polar,
            self.tank.diameter / 2.0,
            w.span,
            w.chord,
            w.thickness,
            w.incidence,
            self.water.density,
        ))
    }

    /// The cable of `length` [m].
    pub fn cable_properties(&self, length: f64) -> CableProperties {
        let c = &self.cable;
        CableProperties {
            length,
            diameter: c.diameter,
            mass_per_length: c.mass_per_length,
            axial_stiffness: c.axial_stiffness,
            cd_normal: c.normal_drag,
            cd_tangential: c.tangential_drag,
            ca_normal: c.normal_added_mass,
            ca_tangential: c.tangential_added_mass,
            segment_damping_ratio: c.damping_ratio,
            seabed_stiffness: c.seabed_stiffness,
            seabed_damping: c.seabed_damping,
            water_density: self.water.density,
        }
    }

    /// What no single key's range can say: the parts fit together.
    pub fn check(&self) -> Result<(), String> {
        let (t, n, r) = (&self.tank, &self.nacelle, &self.rotor);
        if n.inner_diameter >= n.outer_diameter {
            return Err(format!(
                "nacelle.inner_diameter {} m must be less than nacelle.outer_diameter {} m",
                n.inner_diameter, n.outer_diameter
            ));
        }
        if t.chamber_offset >= t.length / 2.0 {
            return Err(format!(
                "tank.chamber_offset {} m puts the chambers outside the {} m tank",
                t.chamber_offset, t.length
            ));
        }
        let bore = std::f64::consts::PI * t.diameter * t.diameter / 4.0 * t.length;
        if t.volume >= bore {
            return Err(format!(
                "tank.volume {} m3 does not fit in the bore of {bore:.2} m3 that tank.diameter {} m and tank.length {} m give",
                t.volume, t.diameter, t.length
            ));
        }
        if self.wing.thickness >= self.wing.chord {
            return Err(format!(
                "wing.thickness {} m must be less than wing.chord {} m",
                self.wing.thickness, self.wing.chord
            ));
        }
        if r.hub_radius >= r.tip_radius {
            return Err(format!(
                "rotor.hub_radius {} m must be less than rotor.tip_radius {} m",
                r.hub_radius, r.tip_radius
            ));
        }
        // The blades must not reach the body's centre line from the nacelle they sit on.
        if r.tip_radius >= self.nacelle_y() {
            return Err(format!(
                "rotor.tip_radius {} m reaches past the body's centre line from the nacelle at {} m",
                r.tip_radius,
                self.nacelle_y()
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::rotor::generator::torque_gain;
    use crate::physics::test_fixtures as seed_parts;

    #[test]
    fn the_physics_tests_parts_are_the_built_in_designs() {
        let d = Design::seed();
        assert_eq!(d.water.density, seed_parts::WATER_DENSITY);
        assert_eq!(d.rotor_geometry(), seed_parts::ROTOR);
        assert_eq!(*d.rotor.table, seed_parts::blade_table());
        assert_eq!(*d.wing.polar, seed_parts::wing_polar());
        assert_eq!(
            format!("{:?}", d.hull_geometry()),
            format!("{:?}", seed_parts::hull_geometry())
        );
        // The torque law's gain is the FAU design point's, K = ½ρπR⁵·Cp/λ³, to the bit.
        assert_eq!(d.generator.gain, torque_gain(1030.0, 10.0, 0.55, 10.14));
    }

    #[test]
    fn what_follows_from_the_span_follows() {
        let mut d = Design::seed();
        assert_eq!(d.nacelle_y(), 19.1);
        assert_eq!(d.hubs()[0], Vector3::new(3.0, 19.1, 0.57));
        assert_eq!(d.wing_aspect_ratio(), 6.0);
        d.wing.span = 20.0;
        assert_eq!(d.hubs()[1].y, -24.1);
        assert_eq!(d.wing_aspect_ratio(), 8.0);
        let (seed, longer) = (Design::seed().hull(), d.hull());
        let wing_section = 0.68505 * 0.6 * 5.0;
        assert!((longer.volume() - seed.volume() - 2.0 * 5.0 * wing_section).abs() < 1e-9);
        // A longer wing lifts more per area at the same angle (higher aspect ratio).
        let area = |d: &Design| 2.0 * d.wing.span * d.wing.chord;
        let cl = |d: &Design| {
            let w = &d.wing;
            let p = w.polar.with_aspect_ratio(
                w.polar_aspect_ratio,
                d.wing_aspect_ratio(),
                w.span_efficiency,
            );
            p.unwrap().coefficients(0.1).0
        };
        assert!(cl(&d) > cl(&Design::seed()) && area(&d) > area(&Design::seed()));
    }
}
