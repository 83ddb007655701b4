//! The two-chamber variable-buoyancy tank.
//!
//! The chambers' volume and places are the design's; the seed's (Table 2): the 15 m tank holds a 6 m ballast section, a 3 m electronics section
//! and a second 6 m ballast section, fore to aft; the 40 m³ tank volume is two chambers of
//! 20 m³ (a 6 m section of the 2.2 m bore holds 22.8 m³ gross). The tank's middle is the body
//! origin, so the chamber centres sit at x = ±(3/2 + 6/2) = ±4.5 m on the tank axis.
//!
//! Pumps fill and empty each chamber at a fixed volume rate (`pump_rate`; the FAU pump moves
//! 0.023 m³/s, Hasankhani et al. 2021), or instantly as in the seed paper's open-loop cases.
//!
//! The hull displaces the same volume whatever the fill: water let into a chamber adds mass,
//! not buoyancy. Neglected: the free surface inside a part-filled chamber (the water is a point
//! mass at the chamber centre), sloshing, and the momentum of water entering or leaving.

use nalgebra::Vector3;

#[derive(Clone, Debug, PartialEq)]
pub struct BallastTank {
    /// Volume of each chamber [m³].
    pub chamber_volume: f64,
    /// Centre of the fore chamber, body frame [m].
    pub fore_centre: Vector3<f64>,
    /// Centre of the aft chamber, body frame [m].
    pub aft_centre: Vector3<f64>,
    /// Of the water let in [kg/m³].
    pub water_density: f64,
}

impl BallastTank {
    /// The fill fraction after pumping for `dt` from `actual` towards `command` at
    /// `pump_rate` [m³/s per chamber]; a rate of zero fills instantly.
    pub fn pump(&self, actual: f64, command: f64, pump_rate: f64, dt: f64) -> f64 {
        if pump_rate <= 0.0 {
            return command;
        }
        let step = pump_rate * dt / self.chamber_volume;
        actual + (command - actual).clamp(-step, step)
    }

    /// Water masses [kg] and their positions for fill fractions in [0, 1].
    pub fn water(&self, fill_fore: f64, fill_aft: f64) -> [(f64, Vector3<f64>); 2] {
        let m = self.water_density * self.chamber_volume;
        [
            (m * fill_fore, self.fore_centre),
            (m * fill_aft, self.aft_centre),
        ]
    }
}
