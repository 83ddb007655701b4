//! The generator on each rotor and the rotor's spin (seed eq. 2), after the FAU model's
//! `controller_v2.m` (docs/sources.md §4): its torque follows the law K·ω·|ω| through a
//! first-order lag dτ/dt = α(K·ω|ω| − τ); the design gives K, α and the efficiency (the seed's:
//! K = ½ρπR⁵·Cp,max/λ*³ with Cp,max 0.55 and λ* 10.14, α = 700 1/s, efficiency 0.98). The lag
//! (1.4 ms at the seed's α) is integrated exactly over the step, whatever its length, together
//! with the spin (see [`Rotor::advance_spin`]). With the generators external, the torque is an
//! input; with rated control (`rated_control`) the law holds the rated power above its speed.

use super::{Rotor, RotorLoads};
use std::f64::consts::PI;

/// K = ½ρπR⁵·Cp,max/λ*³: at λ* the law's torque equals the rotor's at Cp,max.
#[cfg(test)]
pub fn torque_gain(water_density: f64, tip_radius: f64, cp_max: f64, tip_speed_ratio: f64) -> f64 {
    0.5 * water_density * PI * tip_radius.powi(5) * cp_max / tip_speed_ratio.powi(3)
}

impl Rotor {
    /// Electrical power of the generator with the loads `l` at spin `speed` [W].
    pub fn electrical_power(&self, l: &RotorLoads, speed: f64) -> f64 {
        self.p.efficiency * l.generator_torque * speed
    }

    /// The generator's braking torque on the rotor, positive in the rotor's sense [N m].
    pub fn generator_torque(&self) -> f64 {
        self.x.generator_torque
    }

    /// Sets the generator's torque from outside, as an external generator control does.
    pub fn set_generator_torque(&mut self, torque: f64) {
        self.x.generator_torque = torque;
    }

    /// Advances the spin over `dt` under `hydro_torque` and a generator torque set from outside
    /// (positive braking, in the rotor's own sense), which the generator then reports.
    pub fn advance_spin_driven(&mut self, dt: f64, hydro_torque: f64, generator_torque: f64) {
        let next = self.x.speed + dt * (hydro_torque - generator_torque) / self.p.inertia;
        self.x.azimuth = (self.x.azimuth + 0.5 * dt * (self.x.speed + next)).rem_euclid(2.0 * PI);
        self.x.generator_torque = generator_torque;
        self.x.speed = next;
    }

    /// Advances spin, azimuth and generator torque over `dt` under the hydrodynamic torque
    /// `hydro_torque`, held. Over the step the lag relaxes the generator torque towards its law
    /// by the factor e = exp(−α·dt); both are taken at the step's end (implicit), so that
    /// ω' = ω + dt/J·(Q − e·τ − (1 − e)·K·ω'|ω'|): a quadratic in ω', stable for any step.
    pub fn advance_spin(&mut self, dt: f64, hydro_torque: f64) {
        let e = (-self.p.lag_rate * dt).exp();
        let b = self.x.speed + dt * (hydro_torque - e * self.x.generator_torque) / self.p.inertia;
        let c = (1.0 - e) * self.p.gain * dt / self.p.inertia;
        // ω' = b − c·ω'|ω'|, solved for ω' of the sign of b.
        let root = |b: f64| {
            if c == 0.0 {
                b
            } else {
                (-1.0 + (1.0 + 4.0 * c * b).sqrt()) / (2.0 * c)
            }
        };
        let mut next = b.signum() * root(b.abs());
        // Past the rated speed the law holds the power: ω' = b − d/ω', d = (1 − e)·dt·Q_r·ω_r/J,
        // whose larger root meets the law's at ω_r.
        if let Some(r) = self.p.rated.as_deref().filter(|r| next > r.speed) {
            let d = (1.0 - e) * dt * r.torque * r.speed / self.p.inertia;
            let disc = b * b - 4.0 * d;
            if disc >= 0.0 {
                next = (0.5 * (b + disc.sqrt())).max(r.speed);
            }
        }
        self.x.azimuth = (self.x.azimuth + 0.5 * dt * (self.x.speed + next)).rem_euclid(2.0 * PI);
        let relaxed = match self.p.rated {
            None => (1.0 - e) * self.p.gain * next * next.abs(),
            Some(_) => (1.0 - e) * self.torque_law(next),
        };
        self.x.generator_torque = e * self.x.generator_torque + relaxed;
        self.x.speed = next;
    }
}
