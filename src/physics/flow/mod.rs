//! The undisturbed flow field. Every force model samples the current only through
//! [`Flow::velocity`], so that shear and turbulence reach each part without touching it.
//!
//! Mean current along +x of the earth frame, falling linearly with depth d (positive down):
//! U(d) = max(0, U_ref − shear·(d − d_ref)), with U_ref the `flow_speed` input at the reference
//! depth d_ref. Turbulence, when present, adds a frozen fluctuation field scaled by the local
//! mean speed (`turbulence.rs`).

#[cfg(any(test, feature = "testing"))]
pub mod field_statistics;
pub mod turbulence;

use nalgebra::Vector3;
use std::sync::Arc;
use turbulence::{TurbulenceField, TurbulenceSpec};

#[derive(Clone, Debug, PartialEq)]
pub struct Flow {
    /// Mean current speed at `reference_depth` [m/s].
    pub speed: f64,
    /// Fall of the mean speed per metre of depth [1/s].
    pub shear: f64,
    pub reference_depth: f64,
    /// The turbulence field, if any, shared by the copies of one run.
    turbulence: Option<Arc<TurbulenceField>>,
}

impl Flow {
    /// A uniform current of `speed` [m/s].
    #[cfg(any(test, feature = "testing"))]
    pub fn uniform(speed: f64) -> Self {
        Flow {
            speed,
            shear: 0.0,
            reference_depth: 0.0,
            turbulence: None,
        }
    }

    pub fn sheared(speed: f64, shear: f64, reference_depth: f64) -> Self {
        Flow {
            speed,
            shear,
            reference_depth,
            turbulence: None,
        }
    }

    /// Adds the turbulence field of `spec` (generated here, 60–90 ms for the default grid).
    pub fn set_turbulence(&mut self, spec: TurbulenceSpec) -> Result<(), String> {
        self.turbulence = Some(Arc::new(TurbulenceField::generate(&spec)?));
        Ok(())
    }

    /// Takes the turbulence field away: the mean flow is left.
    pub fn clear_turbulence(&mut self) {
        self.turbulence = None;
    }

    pub fn turbulence(&self) -> Option<&TurbulenceField> {
        self.turbulence.as_deref()
    }

    /// Mean speed at depth `depth` [m/s].
    #[inline]
    pub fn mean_speed(&self, depth: f64) -> f64 {
        (self.speed - self.shear * (depth - self.reference_depth)).max(0.0)
    }

    /// Undisturbed water velocity in the earth frame at `position` (earth frame) and `time`.
    #[inline]
    pub fn velocity(&self, position: &Vector3<f64>, time: f64) -> Vector3<f64> {
        let u = self.mean_speed(position.z);
        match &self.turbulence {
            None => Vector3::new(u, 0.0, 0.0),
            Some(field) => {
                let d = field.sample(position, time) * u;
                Vector3::new(u + d.x, d.y, d.z)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shear_lowers_the_speed_with_depth_and_never_reverses_it() {
        let f = Flow::sheared(1.6, 0.005, 75.0);
        assert_eq!(f.velocity(&Vector3::new(3.0, 1.0, 75.0), 0.0).x, 1.6);
        assert!((f.velocity(&Vector3::zeros(), 0.0).x - (1.6 + 0.375)).abs() < 1e-12);
        assert!((f.velocity(&Vector3::new(0.0, 0.0, 95.0), 0.0).x - 1.5).abs() < 1e-12);
        assert_eq!(f.velocity(&Vector3::new(0.0, 0.0, 500.0), 0.0).x, 0.0);
    }
}
