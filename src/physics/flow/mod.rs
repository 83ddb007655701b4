//! The undisturbed water. Every force model samples it only through [`Flow::velocity`] (and
//! the hull's members through [`Flow::acceleration`]), so that the current, its shear, its
//! turbulence and the waves reach each part without touching it.
//!
//! **Mean current.** It flows towards the direction β (from earth +x towards +y about the down
//! axis): the `flow_direction` input, or a measured profile's own direction (`profile.rs`).
//! Its speed falls linearly with depth d (positive down): U(d) = max(0, U_ref(d) −
//! shear·(d − d_ref)), where U_ref is the `flow_speed` input at every depth, or a measured
//! profile's speed at d and t, and d_ref the shear's reference depth. A profile's vertical
//! component is kept as it is.
//!
//! **Turbulence** (`turbulence/`) is a frozen field carried along the direction of the mean
//! current at the start, [`TurbulenceSpec::direction`]: a point is sampled at its coordinates
//! in that frame and the fluctuation, in units of the mean speed, turned back to the earth frame
//! and scaled by the local mean speed. Its fast part follows the rotors: the simulation tells
//! the flow where the hubs' midpoint is ([`Flow::follow`]) after each sub-step.
//!
//! **Waves** (`waves.rs`) add their orbital velocity and, for the members that feel it, their
//! local acceleration; the mean current and the frozen turbulence contribute no local
//! acceleration (the turbulence's ∂u/∂t is left out: its energy is at periods of minutes and
//! its accelerations are a few mm/s², a tenth of a 10 s sea's at 75 m).

#[cfg(any(test, feature = "testing"))]
pub mod field_statistics;
pub mod profile;
pub mod turbulence;
pub mod waves;

use nalgebra::{Vector2, Vector3};
use profile::CurrentProfile;
use std::sync::Arc;
use turbulence::{TurbulenceField, TurbulenceSpec};
use waves::{WaveSpec, Waves};

#[derive(Clone, Debug, PartialEq)]
pub struct Flow {
    /// Mean current speed at `reference_depth` [m/s], without a profile.
    pub speed: f64,
    /// Fall of the mean speed per metre of depth [1/s].
    pub shear: f64,
    pub reference_depth: f64,
    /// The direction the current flows towards as a unit vector (cos β, sin β), and β [rad].
    heading: Vector2<f64>,
    direction: f64,
    /// A measured current profile, if any, shared by the copies of one run.
    profile: Option<Arc<CurrentProfile>>,
    /// The turbulence field, if any, shared by the copies of one run, and the direction it
    /// is carried along as (cos, sin).
    turbulence: Option<Arc<TurbulenceField>>,
    turbulence_axis: Vector2<f64>,
    /// Where the field's fast part is centred: the hubs' midpoint in the field's frame (y, z).
    turbulence_centre: Vector2<f64>,
    /// The share of the fluctuations the water carries: 1, less while a run-in fades them in.
    turbulence_gain: f64,
    /// The sea, if any, shared by the copies of one run.
    waves: Option<Arc<Waves>>,
}

impl Flow {
    /// A uniform current of `speed` [m/s] along +x.
    #[cfg(any(test, feature = "testing"))]
    pub fn uniform(speed: f64) -> Self {
        Flow::sheared(speed, 0.0, 0.0)
    }

    /// A current of `speed` [m/s] along +x at `reference_depth`, falling by `shear` per metre
    /// of depth.
    pub fn sheared(speed: f64, shear: f64, reference_depth: f64) -> Self {
        Flow {
            speed,
            shear,
            reference_depth,
            heading: Vector2::x(),
            direction: 0.0,
            profile: None,
            turbulence: None,
            turbulence_axis: Vector2::x(),
            turbulence_centre: Vector2::zeros(),
            turbulence_gain: 1.0,
            waves: None,
        }
    }

    /// The current flows towards `direction` [rad] from now on (where a profile gives none).
    pub fn set_direction(&mut self, direction: f64) {
        if direction != self.direction {
            self.direction = direction;
            self.heading = Vector2::new(direction.cos(), direction.sin());
        }
    }

    pub fn direction(&self) -> f64 {
        self.direction
    }

    /// The mean current is `profile`'s from now on.
    pub fn set_profile(&mut self, profile: Option<Arc<CurrentProfile>>) {
        self.profile = profile;
    }

    pub fn profile(&self) -> Option<&CurrentProfile> {
        self.profile.as_deref()
    }

    /// Adds the turbulence field of `spec` (generated here).
    pub fn set_turbulence(&mut self, spec: TurbulenceSpec) -> Result<(), String> {
        let field = TurbulenceField::generate(&spec)?;
        self.turbulence_axis = Vector2::new(spec.direction.cos(), spec.direction.sin());
        self.turbulence = Some(Arc::new(field));
        Ok(())
    }

    /// The water carries `gain` of the turbulence's fluctuations from now on.
    pub fn set_turbulence_gain(&mut self, gain: f64) {
        self.turbulence_gain = gain;
    }

    /// The turbulence's fast part is centred on the earth point `hubs_midpoint` from now on.
    pub fn follow(&mut self, hubs_midpoint: &Vector3<f64>) {
        let (a, p) = (self.turbulence_axis, hubs_midpoint);
        self.turbulence_centre = Vector2::new(a.x * p.y - a.y * p.x, p.z);
    }

    /// Takes the turbulence field away: the mean flow is left.
    pub fn clear_turbulence(&mut self) {
        self.turbulence = None;
    }

    pub fn turbulence(&self) -> Option<&TurbulenceField> {
        self.turbulence.as_deref()
    }

    /// Adds the sea of `spec`.
    pub fn set_waves(&mut self, spec: &WaveSpec) -> Result<(), String> {
        self.waves = Some(Arc::new(Waves::generate(spec)?));
        Ok(())
    }

    pub fn waves(&self) -> Option<&Waves> {
        self.waves.as_deref()
    }

    /// The mean current at depth `depth` and time `t`: its horizontal speed [m/s], the unit
    /// vector it flows along, and its downward component [m/s] (a profile's).
    #[inline]
    fn mean(&self, depth: f64, t: f64) -> (f64, Vector2<f64>, f64) {
        let (speed, along, down) = match &self.profile {
            None => (self.speed, self.heading, 0.0),
            Some(p) => {
                let v = p.velocity(depth, t);
                let h = if p.has_direction() {
                    v.xy()
                } else {
                    v.x * self.heading
                };
                let speed = h.norm();
                let along = if speed > 0.0 { h / speed } else { self.heading };
                (speed, along, v.z)
            }
        };
        let sheared = (speed - self.shear * (depth - self.reference_depth)).max(0.0);
        (sheared, along, down)
    }

    /// The mean current at depth `depth` and time `t`, earth frame [m/s].
    #[inline]
    pub fn mean_velocity(&self, depth: f64, t: f64) -> Vector3<f64> {
        let (speed, along, down) = self.mean(depth, t);
        Vector3::new(speed * along.x, speed * along.y, down)
    }

    /// Mean horizontal speed at depth `depth` and time `t` [m/s].
    #[inline]
    pub fn mean_speed(&self, depth: f64, t: f64) -> f64 {
        self.mean(depth, t).0
    }

    /// Undisturbed water velocity in the earth frame at `position` (earth frame) and `time`.
    #[inline]
    pub fn velocity(&self, position: &Vector3<f64>, time: f64) -> Vector3<f64> {
        let (speed, along, down) = self.mean(position.z, time);
        let mut v = Vector3::new(speed * along.x, speed * along.y, down);
        if let Some(field) = &self.turbulence {
            let a = self.turbulence_axis;
            // Along +x, the field's frame is the earth's: no turn to pay for.
            let turned = a.y != 0.0 || a.x != 1.0;
            let p = if turned {
                Vector3::new(
                    a.x * position.x + a.y * position.y,
                    a.x * position.y - a.y * position.x,
                    position.z,
                )
            } else {
                *position
            };
            let d =
                field.sample(&p, time, &self.turbulence_centre) * (speed * self.turbulence_gain);
            v += if turned {
                Vector3::new(a.x * d.x - a.y * d.y, a.y * d.x + a.x * d.y, d.z)
            } else {
                d
            };
        }
        if let Some(w) = &self.waves {
            v += w.velocity(position, time);
        }
        v
    }

    /// The water's local acceleration ∂u/∂t at `position` and `time`, earth frame [m/s²]: the
    /// waves'.
    #[inline]
    pub fn acceleration(&self, position: &Vector3<f64>, time: f64) -> Vector3<f64> {
        match &self.waves {
            None => Vector3::zeros(),
            Some(w) => w.acceleration(position, time),
        }
    }

    /// Three standard deviations of the waves' horizontal orbital speed at `depth` [m/s] (0
    /// without waves): what the sub-step and the divergence checks allow for above the mean
    /// current.
    pub fn wave_speed_bound(&self, depth: f64) -> f64 {
        self.waves
            .as_ref()
            .map_or(0.0, |w| 3.0 * w.speed_rms(depth))
    }

    /// The sea surface's elevation above its mean at (x, y), positive up [m].
    pub fn elevation(&self, x: f64, y: f64, time: f64) -> f64 {
        self.waves.as_ref().map_or(0.0, |w| w.elevation(x, y, time))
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

    #[test]
    fn the_wave_speed_bound_is_three_deviations_of_the_orbital_speed() {
        let mut f = Flow::uniform(0.0);
        f.set_waves(&WaveSpec {
            significant_height: 2.0,
            peak_period: 10.0,
            gamma: 3.3,
            heading: 0.0,
            seed: 1,
            water_depth: 325.0,
        })
        .unwrap();
        for depth in [0.0, 25.0, 75.0] {
            let p = Vector3::new(0.0, 0.0, depth);
            let u: Vec<f64> = (0..12_000)
                .map(|i| f.velocity(&p, 0.1 * i as f64).x)
                .collect();
            let sigma = (u.iter().map(|x| x * x).sum::<f64>() / u.len() as f64).sqrt();
            let bound = f.wave_speed_bound(depth);
            assert!(
                (bound / (3.0 * sigma) - 1.0).abs() < 0.05,
                "{depth} m: {bound} {sigma}"
            );
        }
        assert!(f.wave_speed_bound(75.5) == f.wave_speed_bound(75.0));
        assert!(f.wave_speed_bound(76.0) < f.wave_speed_bound(75.0));
        assert_eq!(f.wave_speed_bound(1e9), f.wave_speed_bound(325.0));
        assert_eq!(Flow::uniform(1.0).wave_speed_bound(0.0), 0.0);
    }

    #[test]
    fn a_turned_current_is_the_same_current_turned() {
        let mut f = Flow::sheared(1.6, 0.005, 75.0);
        f.set_turbulence(TurbulenceSpec {
            intensity: 0.1,
            seed: 3,
            mean_speed: 1.6,
            x0: 0.0,
            centre_depth: 75.0,
            direction: 0.0,
            record: 3600.0,
            hub_offset: 19.1,
            rotor_radius: 10.0,
        })
        .unwrap();
        let beta = 0.3_f64;
        let mut g = Flow::sheared(1.6, 0.005, 75.0);
        g.set_direction(beta);
        g.set_turbulence(TurbulenceSpec {
            direction: beta,
            ..f.turbulence().unwrap().spec().clone()
        })
        .unwrap();
        let turn = |v: Vector3<f64>| {
            Vector3::new(
                beta.cos() * v.x - beta.sin() * v.y,
                beta.sin() * v.x + beta.cos() * v.y,
                v.z,
            )
        };
        let hubs = Vector3::new(5.0, 8.0, 77.0);
        f.follow(&hubs);
        g.follow(&turn(hubs));
        for (p, t) in [
            (Vector3::new(10.0, -7.0, 80.0), 12.3),
            (Vector3::new(-2.0, 20.0, 70.0), 300.0),
            (Vector3::new(-40.0, 25.0, 60.0), 700.0),
        ] {
            let (a, b) = (turn(f.velocity(&p, t)), g.velocity(&turn(p), t));
            assert!((a - b).norm() < 1e-12, "{a} {b}");
        }
    }
}
