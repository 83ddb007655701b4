//! The seed turbine's parts for the physics' own tests, from the shipped tables and the values
//! of `designs/seed.toml` written out: the physics knows no design (the design builds the
//! physics), so its tests state what they test. `crate::design`'s tests check that these are
//! the built-in design's parts.

use super::body::added_mass::HullGeometry;
use super::polar::Polar;
use super::rotor::blade::{BladeElement, BladeTable, RotorGeometry};

pub const WATER_DENSITY: f64 = 1030.0;

/// The FAU 20 m rotor: three blades, hub 1.5 m, tip 10 m.
pub const ROTOR: RotorGeometry = RotorGeometry {
    blades: 3,
    hub: 1.5,
    tip: 10.0,
};

pub fn blade_table() -> BladeTable {
    BladeTable::from_csv(
        include_str!("../../data/fau_20m_rotor_blade.csv"),
        include_str!("../../data/fau_20m_rotor_polars.csv"),
    )
    .unwrap()
}

/// The FAU blade cut into `count` elements.
pub fn blade(count: usize) -> Result<Vec<BladeElement>, String> {
    blade_table().elements(&ROTOR, count)
}

pub fn wing_polar() -> Polar {
    Polar::from_csv(include_str!("../../data/wing_polar.csv")).unwrap()
}

/// The hull of seed Table 2 with the calibrated trim volume.
pub fn hull_geometry() -> HullGeometry {
    HullGeometry {
        tank_length: 15.0,
        tank_diameter: 2.2,
        trim_volume: 19.6,
        tank_axial_drag: 0.2,
        tank_cross_drag: 1.0,
        nacelle_length: 4.0,
        nacelle_diameter: 6.0,
        nacelle_inner_diameter: 4.0,
        nacelle_axial_drag: 0.4,
        nacelle_cross_drag: 1.0,
        nacelle_y: 1.1 + 15.0 + 3.0,
        wing_span: 15.0,
        wing_chord: 5.0,
        wing_thickness: 0.6,
        water_density: WATER_DENSITY,
    }
}
