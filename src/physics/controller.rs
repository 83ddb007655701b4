//! The seed paper's PI depth controller (eq. 3): u(t) = Kp·e(t) + Ki·∫e dt, clamped to 0–100 %,
//! driving both ballast chambers.
//!
//! How the paper's numbers are read. The error is e = z − z_ref with z the depth (positive
//! down), and the controller's output u is the chambers' **air** fraction, as in the FAU
//! predecessor model whose depth controller sets the air-fill fraction from e = Z − 75 m
//! (docs/sources.md §8): too deep (e > 0) lets air in, so the turbine rises. The water fill each
//! chamber is commanded is 1 − u. Kp = 150 and Ki = 1e-6 are percent of air fill per metre and
//! per metre-second, i.e. 1.5 1/m and 1e-8 1/(m·s) as fractions (the FMU's SI values; their
//! display units show the paper's numbers). With Kp = 150 %/m the output spans its whole range
//! over 0.67 m of depth error: nearly on–off, softened by the pumps' rate when `pump_rate` > 0.
//!
//! Anti-windup by conditional integration: the integral stops while the output is saturated and
//! the error would drive it further into saturation.

use serde::{Deserialize, Serialize};

/// The controller: its gains and its state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthController {
    /// Proportional gain [1/m] and integral gain [1/(m·s)], on the air fraction.
    pub kp: f64,
    pub ki: f64,
    pub x: ControllerState,
}

/// What the controller carries from one update to the next.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerState {
    /// ∫e dt [m·s].
    pub integral: f64,
    /// The water fill command of the last update.
    pub last: f64,
}

impl DepthController {
    pub fn new(kp: f64, ki: f64) -> Self {
        DepthController {
            kp,
            ki,
            x: ControllerState {
                integral: 0.0,
                last: 0.5,
            },
        }
    }

    fn air(&self, error: f64) -> f64 {
        self.kp * error + self.ki * self.x.integral
    }

    /// Advances the integral over `dt` with the depth error `error` [m] and returns the water
    /// fill command for both chambers, in [0, 1].
    pub fn update(&mut self, error: f64, dt: f64) -> f64 {
        let unclamped = self.air(error);
        let saturated_high = unclamped >= 1.0 && error > 0.0;
        let saturated_low = unclamped <= 0.0 && error < 0.0;
        if !(saturated_high || saturated_low) {
            self.x.integral += error * dt;
        }
        self.x.last = self.command(error);
        self.x.last
    }

    /// The water fill command for the present integral.
    pub fn command(&self, error: f64) -> f64 {
        1.0 - self.air(error).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_deep_empties_the_tanks_and_too_shallow_fills_them() {
        let mut c = DepthController::new(1.5, 1e-8);
        // Half a metre too deep: 75 % air, 25 % water.
        assert!((c.update(0.5, 0.02) - 0.25).abs() < 1e-6);
        // A metre too deep saturates: no water; a metre too shallow: full.
        assert_eq!(DepthController::new(1.5, 1e-8).update(1.0, 0.02), 0.0);
        assert_eq!(DepthController::new(1.5, 1e-8).update(-1.0, 0.02), 1.0);
    }

    #[test]
    fn the_integral_winds_up_only_while_the_output_can_move() {
        let mut c = DepthController::new(1.5, 1e-3);
        // Far too deep: saturated at full air, the integral must not grow.
        for _ in 0..1000 {
            c.update(10.0, 1.0);
        }
        assert_eq!(c.x.integral, 0.0);
        // Inside the band it integrates the error exactly.
        let mut c = DepthController::new(1.5, 1e-3);
        for _ in 0..100 {
            c.update(0.2, 0.5);
        }
        assert!((c.x.integral - 10.0).abs() < 1e-9);
        // Ki·∫e adds air: 1.5·0.2 + 1e-3·10 = 0.31 air, 0.69 water.
        assert!((c.command(0.2) - 0.69).abs() < 1e-12);
        // Coming back from saturation is immediate: after the unwound phase, a shallow error
        // fills at once.
        assert_eq!(c.update(-1.0, 0.02), 1.0);
    }
}
