//! Rated-power control (`generator_control` 3), in the manner of NREL's baseline controller for
//! the 5-MW reference turbine (Jonkman et al. 2009, §7; docs/sources.md) and of ROSCO: below
//! rated the generator follows its K·ω|ω| law; where that law's electrical power would pass the
//! rated power P, the torque holds the power instead, τ = P/(η·ω), the two meeting at the rated
//! speed ω_r = (P/(η·K))^(1/3); and a PI on the speed error e = ω − ω_r turns the blades towards
//! feather, θ = Kp(θ)·e + θ_I with θ_I' = Ki(θ)·e, both clamped to [θ_fine, θ_max]. The clamp of
//! the integral is the anti-windup: below rated e < 0 holds θ_I and θ at θ_fine, so the regions
//! meet without a switch (the torque is continuous at ω_r and the pitch leaves θ_fine
//! continuously), and nothing chatters at the boundary.
//!
//! The fine pitch θ_fine is the pitch of the most torque at the rated point, where ∂Q/∂θ = 0
//! (0 if pitching from 0 already sheds torque). The FAU blade's torque peaks at about
//! +0.03 rad: from 0 its first 0.03 rad of pitch add torque (∂Q/∂θ = +5.9e5 N m/rad at 0), so a
//! loop that pitched from 0 met positive feedback at every gust through rated and rang with its
//! own period (15 s). Below rated the fine pitch also gives the most power at the law's speed:
//! at 1.6 m/s 324.2 kW against 313.8 kW at 0 (the FAU blade's Cp is highest there).
//!
//! The gains come from pole placement on the rotor's speed, linearised about the rated operating
//! line: J·Δω' = (∂Q/∂ω − ∂τ/∂ω)·Δω + ∂Q/∂θ·Δθ with τ = P/(η·ω), so A = (∂Q/∂ω + Q_r/ω_r)/J and
//! B = (∂Q/∂θ)/J, and the loop s² − (A + B·Kp)·s − B·Ki = 0 has the natural frequency ω_n and
//! damping ζ for Kp = −(2ζω_n + A)/B and Ki = −ω_n²/B. ∂Q/∂ω and ∂Q/∂θ are central differences
//! of the rotor's own steady loads (the settled wake of its BEM) at ω_r in a uniform current,
//! at every 0.05 rad of pitch from 0 and the current speed that balances the rated torque
//! Q_r = P/(η·ω_r) there: gain scheduling by the pitch, as ROSCO schedules by its operating
//! points. ω_n = 0.6 rad/s and ζ = 0.7 are Jonkman et al.'s (0.6 rad/s, 0.6–0.7).
//!
//! Left out: a low-pass filter on the measured speed (the rotor's speed here carries no
//! drivetrain or sensor noise), set-point smoothing between the torque and pitch loops, and
//! peak shaving: the pitch stays at θ_fine below rated.

use super::bem::brent;
use super::Rotor;
use crate::physics::body::frames;
use crate::physics::body::kinematics::BodyMotion;
use crate::physics::flow::Flow;
use nalgebra::Vector3;

/// The pitch loop's closed-loop natural frequency [rad/s] and damping ratio (Jonkman et al.
/// 2009, §7.3).
const NATURAL_FREQUENCY: f64 = 0.6;
const DAMPING: f64 = 0.7;
/// The schedule's pitch step [rad], and the differences' steps in pitch [rad] and in speed
/// (relative).
const SCHEDULE_STEP: f64 = 0.05;
const PITCH_DELTA: f64 = 0.005;
const SPEED_DELTA: f64 = 0.005;
/// The uniform current speeds the schedule's operating points are searched over [m/s]: the
/// schedule ends at the pitch that needs more than the upper one (4 m/s, above any current the
/// model is for), and its last gains hold beyond.
const SEARCH_SPEEDS: (f64, f64) = (0.05, 4.0);
/// Depth of the rotor's operating points [m]: any depth under water; the current is uniform.
const OPERATING_DEPTH: f64 = 100.0;

/// The rated-power controller of one rotor: its rated point and its gains by pitch.
#[derive(Clone, Debug, PartialEq)]
pub struct RatedControl {
    /// Electrical power per generator [W], and the speed [rad/s] and the torque [N m] where
    /// the generator's law reaches it.
    pub power: f64,
    pub speed: f64,
    pub torque: f64,
    /// The pitch loop's limits [rad]: the fine pitch, held below rated, and the feathered end.
    pub min_pitch: f64,
    pub max_pitch: f64,
    /// (pitch [rad], Kp [s], Ki [1]) at every schedule step, in rising pitch.
    schedule: Vec<(f64, f64, f64)>,
}

impl RatedControl {
    /// The controller of `rotor` (its blade, generator and inertia; its state is not used) for
    /// `power` [W] per generator, pitching up to `max_pitch` [rad]. An error if the rotor's law
    /// or its loads give no rated point.
    pub fn design(rotor: &Rotor, power: f64, max_pitch: f64) -> Result<RatedControl, String> {
        let p = &rotor.p;
        if !(power > 0.0 && p.gain > 0.0 && p.efficiency > 0.0) {
            return Err(format!(
                "rated control needs a positive rated power ({power} W), torque-law gain and efficiency"
            ));
        }
        let speed = (power / (p.efficiency * p.gain)).cbrt();
        let torque = power / (p.efficiency * speed);
        let mut r = rotor.clone();
        r.p.rated = None;
        let unreachable = || {
            format!(
                "rated control: no current speed within {}–{} m/s brings the rotor to {:.0} kW at \
                 {speed:.3} rad/s with a blade pitch that sheds torque as it grows",
                SEARCH_SPEEDS.0,
                SEARCH_SPEEDS.1,
                power / 1e3
            )
        };
        let min_pitch = r
            .fine_pitch(speed, torque, max_pitch)
            .ok_or_else(unreachable)?;
        let mut schedule = Vec::new();
        let mut pitch = 0.0;
        while pitch <= max_pitch + 1e-12 {
            // Just above the fine pitch ∂Q/∂θ is near 0 and the gains would be unbounded: the
            // first point's gains hold down to θ_fine instead.
            if pitch < min_pitch + 0.5 * SCHEDULE_STEP {
                pitch += SCHEDULE_STEP;
                continue;
            }
            let Some(current) = r.rated_current(speed, pitch, torque) else {
                break;
            };
            let dq_dtheta = r.pitch_sensitivity(current, speed, pitch);
            let dw = SPEED_DELTA * speed;
            let dq_domega = (r.steady_torque(current, speed + dw, pitch)
                - r.steady_torque(current, speed - dw, pitch))
                / (2.0 * dw);
            let a = (dq_domega + torque / speed) / p.inertia;
            let b = dq_dtheta / p.inertia;
            if b.is_nan() || b >= 0.0 {
                // Past the fine pitch pitching sheds torque until the blade stalls the
                // other way: there the schedule ends.
                break;
            }
            let kp = -(2.0 * DAMPING * NATURAL_FREQUENCY + a) / b;
            let ki = -NATURAL_FREQUENCY * NATURAL_FREQUENCY / b;
            schedule.push((pitch, kp.max(0.0), ki));
            pitch += SCHEDULE_STEP;
        }
        if schedule.is_empty() {
            return Err(unreachable());
        }
        Ok(RatedControl {
            power,
            speed,
            torque,
            min_pitch,
            max_pitch,
            schedule,
        })
    }

    /// Kp [s] and Ki [1] at pitch `pitch`: linear between the schedule's points, held beyond.
    pub fn gains(&self, pitch: f64) -> (f64, f64) {
        let s = &self.schedule;
        let i = s.partition_point(|g| g.0 <= pitch);
        if i == 0 {
            return (s[0].1, s[0].2);
        }
        if i == s.len() {
            let last = s[s.len() - 1];
            return (last.1, last.2);
        }
        let (lo, hi) = (s[i - 1], s[i]);
        let t = (pitch - lo.0) / (hi.0 - lo.0);
        (lo.1 + t * (hi.1 - lo.1), lo.2 + t * (hi.2 - lo.2))
    }

    /// The schedule's points: (pitch [rad], Kp [s], Ki [1]).
    pub fn schedule(&self) -> &[(f64, f64, f64)] {
        &self.schedule
    }

    /// The pitch command [rad] after `dt` [s] of the speed `speed` [rad/s], with the gains of
    /// the pitch `pitch` [rad], the PI's `integral` [rad] advanced: one for both rotors.
    pub fn pitch_command(&self, integral: &mut f64, speed: f64, pitch: f64, dt: f64) -> f64 {
        let error = speed - self.speed;
        let (kp, ki) = self.gains(pitch);
        *integral = (*integral + ki * error * dt).clamp(self.min_pitch, self.max_pitch);
        (kp * error + *integral).clamp(self.min_pitch, self.max_pitch)
    }

    /// The generator law's torque at spin `omega` [rad/s]: K·ω|ω| below the rated speed, the
    /// rated power's above it.
    #[inline]
    pub fn torque_law(&self, gain: f64, omega: f64) -> f64 {
        if omega > self.speed {
            self.torque * self.speed / omega
        } else {
            gain * omega * omega.abs()
        }
    }
}

impl Rotor {
    /// The generator law's torque at spin `omega` [rad/s], with the rated control's cap.
    #[inline]
    pub(super) fn torque_law(&self, omega: f64) -> f64 {
        match &self.p.rated {
            None => self.p.gain * omega * omega.abs(),
            Some(r) => r.torque_law(self.p.gain, omega),
        }
    }

    /// The time derivative of [`Rotor::torque_law`] at spin `omega` [rad/s] spinning up at
    /// `spin_up` [rad/s²]: 2K|ω|·ω̇ on the K·ω|ω| law, −Q·ω̇/ω on the rated power's.
    pub fn torque_law_rate(&self, omega: f64, spin_up: f64) -> f64 {
        match &self.p.rated {
            Some(r) if omega > r.speed => -r.torque_law(self.p.gain, omega) / omega * spin_up,
            _ => 2.0 * self.p.gain * omega.abs() * spin_up,
        }
    }

    /// With rated control, after [`Rotor::balance`] at the fine pitch: if the law's balance
    /// lies above the rated speed, the pitch where the rotor holds the rated speed and torque
    /// in `motion`; a rotor below rated keeps its balance.
    pub(super) fn balance_rated(&mut self, motion: &BodyMotion) {
        let Some(r) = self.p.rated.clone() else {
            return;
        };
        if self.x.speed <= r.speed {
            return;
        }
        let mut excess = |pitch: f64| {
            self.x.pitch = pitch;
            self.x.speed = r.speed;
            self.settle_wake(motion);
            self.loads(motion).hydro_torque - r.torque
        };
        let (lo, hi) = (r.min_pitch, r.max_pitch);
        let (flo, fhi) = (excess(lo), excess(hi));
        let pitch = if fhi >= 0.0 {
            hi
        } else if flo <= 0.0 {
            lo
        } else {
            brent(excess, lo, hi, flo, fhi)
        };
        self.x.pitch = pitch;
        self.x.speed = r.speed;
        self.x.generator_torque = r.torque;
        self.settle_wake(motion);
    }

    /// With rated control, the blades at `pitch` and the wake settled for them in `motion`:
    /// the start both rotors share.
    pub fn hold_rated_pitch(&mut self, pitch: f64, motion: &BodyMotion) {
        if self.p.rated.is_some() && pitch != self.x.pitch {
            self.x.pitch = pitch;
            self.settle_wake(motion);
        }
    }

    /// The hydrodynamic torque [N m] of this rotor at rest in a uniform `current` [m/s] along
    /// its axis, spinning at `speed` with its blades at `pitch`, the wake settled.
    fn steady_torque(&mut self, current: f64, speed: f64, pitch: f64) -> f64 {
        let flow = Flow::sheared(current, 0.0, 0.0);
        let motion = BodyMotion {
            position: Vector3::new(0.0, 0.0, OPERATING_DEPTH),
            // Level, facing the current (the body's x points upstream).
            rot: frames::body_to_earth(&frames::attitude(0.0, 0.0, 0.0)),
            velocity: Vector3::zeros(),
            rate: Vector3::zeros(),
            flow: &flow,
            time: 0.0,
            held_water: None,
        };
        self.x.speed = speed;
        self.x.pitch = pitch;
        self.x.azimuth = 0.0;
        self.settle_wake(&motion);
        self.loads(&motion).hydro_torque
    }

    /// ∂Q/∂θ [N m/rad] of this rotor in a uniform `current` [m/s] at `speed` and `pitch`.
    fn pitch_sensitivity(&mut self, current: f64, speed: f64, pitch: f64) -> f64 {
        (self.steady_torque(current, speed, pitch + PITCH_DELTA)
            - self.steady_torque(current, speed, pitch - PITCH_DELTA))
            / (2.0 * PITCH_DELTA)
    }

    /// The fine pitch [rad] for the rated `speed` and `torque`: the pitch within
    /// [0, `max_pitch`] of the most torque in the current that gives `torque` there, where
    /// ∂Q/∂θ = 0; 0 if pitching from 0 sheds torque already; none if no pitch does.
    fn fine_pitch(&mut self, speed: f64, torque: f64, max_pitch: f64) -> Option<f64> {
        let mut slope = |pitch: f64| {
            let current = self.rated_current(speed, pitch, torque)?;
            Some(self.pitch_sensitivity(current, speed, pitch))
        };
        let mut lo = (0.0, slope(0.0)?);
        if lo.1 < 0.0 {
            return Some(0.0);
        }
        while lo.0 < max_pitch {
            let pitch = (lo.0 + SCHEDULE_STEP).min(max_pitch);
            let s = slope(pitch)?;
            if s < 0.0 {
                return Some(brent(
                    |p| slope(p).unwrap_or(f64::NAN),
                    lo.0,
                    pitch,
                    lo.1,
                    s,
                ));
            }
            lo = (pitch, s);
        }
        None
    }

    /// The uniform current [m/s] in which this rotor at `speed` and `pitch` turns with the
    /// hydrodynamic torque `torque`; none if none within the search range does.
    fn rated_current(&mut self, speed: f64, pitch: f64, torque: f64) -> Option<f64> {
        let mut excess = |v: f64| self.steady_torque(v, speed, pitch) - torque;
        let (lo, hi) = SEARCH_SPEEDS;
        let (flo, fhi) = (excess(lo), excess(hi));
        (flo < 0.0 && fhi > 0.0).then(|| brent(excess, lo, hi, flo, fhi))
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{rotor as test_rotor, seed_gain};
    use super::*;

    fn rotor() -> Rotor {
        test_rotor(1.0, seed_gain())
    }

    #[test]
    fn the_law_is_continuous_at_rated_and_holds_the_power_above() {
        let mut r = rotor();
        let c = RatedControl::design(&r, 500e3, 1.4).unwrap();
        r.p.rated = Some(std::sync::Arc::new(c.clone()));
        let (k, eta) = (r.p.gain, r.p.efficiency);
        let below = r.torque_law(c.speed * (1.0 - 1e-12));
        let above = r.torque_law(c.speed * (1.0 + 1e-12));
        assert!((below - above).abs() < 1e-6 * c.torque, "{below} {above}");
        assert!((k * c.speed.powi(3) * eta - 500e3).abs() < 1e-6);
        for w in [1.1, 1.5, 3.0] {
            let omega = w * c.speed;
            assert!((eta * r.torque_law(omega) * omega - 500e3).abs() < 1e-6);
        }
        assert_eq!(r.torque_law(0.5 * c.speed), k * (0.5 * c.speed).powi(2));
    }

    #[test]
    fn the_schedule_places_the_poles() {
        let r = rotor();
        let c = RatedControl::design(&r, 500e3, 1.4).unwrap();
        assert!(c.schedule().len() >= 4, "{:?}", c.schedule());
        // Each point's loop, rebuilt from its own differences, has the asked roots.
        let mut probe = r.clone();
        for &(pitch, kp, ki) in c.schedule().iter().take(4) {
            let v = probe.rated_current(c.speed, pitch, c.torque).unwrap();
            let q = probe.steady_torque(v, c.speed, pitch);
            assert!((q - c.torque).abs() < 1e-6 * c.torque, "{q} at {v} m/s");
            let b = (probe.steady_torque(v, c.speed, pitch + PITCH_DELTA)
                - probe.steady_torque(v, c.speed, pitch - PITCH_DELTA))
                / (2.0 * PITCH_DELTA)
                / r.p.inertia;
            assert!(b < 0.0 && kp >= 0.0 && ki > 0.0);
            // s² − (A + B·Kp)s − B·Ki: the constant term is ω_n².
            assert!((-b * ki - NATURAL_FREQUENCY.powi(2)).abs() < 1e-9);
        }
        // The FAU blade's torque peaks a little above 0: the schedule starts half a step past it.
        assert!(c.schedule()[0].0 >= c.min_pitch + 0.5 * SCHEDULE_STEP);
        assert!(c.schedule()[0].0 <= 0.1);
        // Feathering takes more current to hold the rated torque.
        let v0 = probe.rated_current(c.speed, 0.1, c.torque).unwrap();
        let v1 = probe.rated_current(c.speed, 0.2, c.torque).unwrap();
        assert!(v1 > v0 + 0.2, "{v0} {v1}");
        let (kp0, _) = c.gains(0.0);
        let (kp_mid, _) = c.gains(0.5 * (c.schedule()[0].0 + c.schedule()[1].0));
        let (kp1, _) = (c.schedule()[1].1, ());
        assert!((kp_mid - 0.5 * (kp0 + kp1)).abs() < 1e-9 * kp0.abs().max(1.0));
    }

    #[test]
    fn the_fine_pitch_is_the_torque_peak_at_rated() {
        let mut r = rotor();
        let c = RatedControl::design(&r, 500e3, 1.4).unwrap();
        // From the table of ∂Q/∂θ at the rated point: +2.8e5 N m/rad at 0.02, −1.0e5 at 0.03.
        assert!(c.min_pitch > 0.02 && c.min_pitch < 0.03, "{}", c.min_pitch);
        let v = r.rated_current(c.speed, c.min_pitch, c.torque).unwrap();
        let peak = r.steady_torque(v, c.speed, c.min_pitch);
        for d in [-0.01, -0.002, 0.002, 0.01] {
            assert!(r.steady_torque(v, c.speed, c.min_pitch + d) < peak, "{d}");
        }
        assert!(r.pitch_sensitivity(v, c.speed, c.min_pitch).abs() < 1e-6 * c.torque);
        // Its gains are those of the schedule's first point.
        assert_eq!(c.gains(c.min_pitch), (c.schedule()[0].1, c.schedule()[0].2));
    }
}
