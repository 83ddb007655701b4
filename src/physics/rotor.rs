//! One rotor with its generator: blade-element loads from each element's own relative velocity,
//! the spin degree of freedom (seed eq. 2) and the generator's torque law.
//!
//! Each element of each blade sees the undisturbed flow at its position minus the body's motion
//! there minus the blade's own rotation — the seed slides' V_A/V_T split: V_x is the water's
//! speed through the rotor plane (along the flow, −x of the body), V_y its speed across the blade
//! against the direction of rotation. The element's induction is the quasi-steady BEM solution
//! for those (`bem::solve_element`).
//!
//! Generator (REFERENCE.md §2, FAU `controller_v2.m`): τ = K·ω² with
//! K = ½ρπR⁵·Cp,max/λ*³ (Cp,max 0.55, λ* 10.14), efficiency 0.98. The FAU lag of α = 700 1/s
//! (1.4 ms) is far below any step this model takes, so the torque follows the law at once.
//! Seed eq. 2's −ω_y·ω_z·(I_z^r − I_y^r) vanishes for a three-bladed rotor (I_y^r = I_z^r).

use super::bem::{solve_element, RotorGeometry};
use super::constants::WATER_DENSITY;
use super::kinematics::BodyMotion;
use super::rotor_blade::BladeElement;
use super::wrench::Wrench;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Rotor inertia about its shaft [kg m²] (seed Table 1, each).
pub const ROTOR_INERTIA: f64 = 1.87e5;
/// The FAU torque law's design point (REFERENCE.md §2).
const CP_MAX: f64 = 0.55;
const TSR_DESIGN: f64 = 10.14;
pub const GENERATOR_EFFICIENCY: f64 = 0.98;

pub struct Rotor<'a> {
    pub blade: &'a [BladeElement],
    pub geometry: RotorGeometry,
    /// Hub centre, body frame [m].
    pub hub: Vector3<f64>,
    /// +1 spins about +x of the body (right-handed looking aft, from upstream), −1 the other way.
    pub sense: f64,
    /// Torque-law gain K [N m s²].
    pub gain: f64,
}

/// What a rotor does at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorLoads {
    /// Force and moment on the body: thrust, the blades' in-plane forces and the generator's
    /// reaction (the seed's replacement of the aerodynamic by the electromechanical torque).
    pub wrench: Wrench,
    pub thrust: f64,
    /// Aerodynamic torque driving the rotor, and the generator's braking torque [N m].
    pub aero_torque: f64,
    pub generator_torque: f64,
}

/// K = ½ρπR⁵·Cp,max/λ*³: at λ* the law's torque equals the rotor's at Cp,max.
pub fn torque_gain(tip_radius: f64) -> f64 {
    0.5 * WATER_DENSITY * PI * tip_radius.powi(5) * CP_MAX / TSR_DESIGN.powi(3)
}

impl Rotor<'_> {
    /// Loads at spin rate `speed` [rad/s, ≥ 0] and blade-1 azimuth `azimuth` [rad] (measured
    /// about the spin vector from body −z, i.e. blade 1 up at zero).
    pub fn loads(
        &self,
        motion: &BodyMotion,
        speed: f64,
        azimuth: f64,
        generator: bool,
    ) -> RotorLoads {
        let axis = Vector3::x() * self.sense;
        let downstream = -Vector3::x();
        let b = self.geometry.blades;
        let mut out = RotorLoads::default();
        for k in 0..b {
            let psi = azimuth + 2.0 * PI * k as f64 / b as f64;
            // Radial unit vector of blade k in the rotor plane (y–z of the body).
            let radial = Vector3::new(0.0, self.sense * psi.sin(), -psi.cos());
            let moving = axis.cross(&radial);
            for e in self.blade {
                let at = self.hub + radial * e.radius;
                let (u, _) = motion.relative_water(&at);
                let u = u - moving * (speed * e.radius);
                let vx = u.dot(&downstream);
                let vy = -u.dot(&moving);
                if vx <= 0.0 || vy <= 0.0 {
                    continue;
                }
                let s = solve_element(e, &self.geometry, vx, vy, 0.0);
                let q = 0.5 * WATER_DENSITY * s.w2 * e.chord * e.width;
                let force = downstream * (q * s.cn) + moving * (q * s.ct);
                out.wrench += Wrench::at(&at, force);
                out.thrust += q * s.cn;
                out.aero_torque += q * s.ct * e.radius;
            }
        }
        out.generator_torque = if generator {
            self.gain * speed * speed
        } else {
            0.0
        };
        // The shaft passes the aerodynamic torque to the generator, not to the body: the body
        // feels the generator's reaction instead (seed §2.2).
        out.wrench.moment += axis * (out.generator_torque - out.aero_torque);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::bem::steady_rotor;
    use crate::physics::flow::Flow;
    use crate::physics::frames;
    use crate::physics::rotor_blade::{fau_20m_blade, HUB_RADIUS, TIP_RADIUS};

    fn motion(flow: &Flow) -> BodyMotion<'_> {
        BodyMotion {
            position: Vector3::new(0.0, 0.0, 75.0),
            rot: frames::body_to_earth(&frames::attitude(0.0, 0.0, 0.0)),
            velocity: Vector3::zeros(),
            rate: Vector3::zeros(),
            flow,
            time: 0.0,
        }
    }

    fn rotor(blade: &[BladeElement], sense: f64) -> Rotor<'_> {
        Rotor {
            blade,
            geometry: RotorGeometry {
                blades: 3,
                hub: HUB_RADIUS,
                tip: TIP_RADIUS,
            },
            hub: Vector3::new(4.0, 19.1, 0.0),
            sense,
            gain: torque_gain(TIP_RADIUS),
        }
    }

    /// Spins a rotor on a body held still until its speed settles; returns the speed.
    fn settle(blade: &[BladeElement], flow_speed: f64, generator: bool) -> f64 {
        let flow = Flow { speed: flow_speed };
        let m = motion(&flow);
        let r = rotor(blade, 1.0);
        let (mut speed, mut azimuth) = (0.5 * flow_speed, 0.0);
        let dt = 0.05;
        for _ in 0..40_000 {
            let l = r.loads(&m, speed, azimuth, generator);
            speed += dt * (l.aero_torque - l.generator_torque) / ROTOR_INERTIA;
            azimuth += dt * speed;
        }
        speed
    }

    #[test]
    fn aligned_rotor_matches_the_steady_bem() {
        // In a uniform axial stream every blade sees the same inflow, so the sum over blades is
        // the steady BEM of the annuli.
        let blade = fau_20m_blade(15).unwrap();
        let flow = Flow { speed: 1.6 };
        let omega = 9.0 * 1.6 / TIP_RADIUS;
        let l = rotor(&blade, 1.0).loads(&motion(&flow), omega, 0.3, false);
        let g = RotorGeometry {
            blades: 3,
            hub: HUB_RADIUS,
            tip: TIP_RADIUS,
        };
        let steady = steady_rotor(&blade, &g, WATER_DENSITY, 1.6, omega, 0.0);
        assert!((l.thrust - steady.thrust).abs() < 1e-9 * steady.thrust);
        assert!((l.aero_torque - steady.torque).abs() < 1e-9 * steady.torque);
        // Thrust pushes the body downstream (−x).
        assert!((l.wrench.force.x + steady.thrust).abs() < 1e-6 * steady.thrust);
        // About the shaft the body feels the generator's reaction, in the sense of the spin,
        // and counter-rotating rotors mirror each other.
        let on = rotor(&blade, 1.0).loads(&motion(&flow), omega, 0.3, true);
        let other = rotor(&blade, -1.0).loads(&motion(&flow), omega, 0.3, true);
        assert!((on.wrench.moment.x - on.generator_torque).abs() < 1e-6 * on.generator_torque);
        assert!((other.wrench.moment.x + on.wrench.moment.x).abs() < 1e-6 * on.generator_torque);
    }

    #[test]
    fn free_rotor_runs_up_to_its_runaway_speed() {
        // With no generator torque the rotor accelerates until its aerodynamic torque vanishes.
        let blade = fau_20m_blade(15).unwrap();
        let speed = settle(&blade, 1.6, false);
        let g = RotorGeometry {
            blades: 3,
            hub: HUB_RADIUS,
            tip: TIP_RADIUS,
        };
        let torque = |tsr: f64| {
            steady_rotor(&blade, &g, WATER_DENSITY, 1.6, tsr * 1.6 / TIP_RADIUS, 0.0).torque
        };
        // The runaway λ by bisection on the steady torque.
        let (mut lo, mut hi) = (10.0, 40.0);
        assert!(torque(lo) > 0.0 && torque(hi) < 0.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if torque(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let tsr = speed * TIP_RADIUS / 1.6;
        eprintln!("runaway: λ = {tsr:.3} simulated, {lo:.3} from the steady torque");
        assert!((tsr - lo).abs() < 0.01 * lo);
    }

    #[test]
    fn generator_law_holds_one_tip_speed_ratio_at_every_flow_speed() {
        let blade = fau_20m_blade(15).unwrap();
        let tsr: Vec<f64> = [1.0, 1.6, 2.2]
            .iter()
            .map(|&v| settle(&blade, v, true) * TIP_RADIUS / v)
            .collect();
        eprintln!("generator law: λ = {tsr:.4?} at 1.0, 1.6, 2.2 m/s");
        assert!(
            tsr.iter().all(|t| (t - tsr[1]).abs() < 0.002 * tsr[1]),
            "{tsr:?}"
        );
        assert!(tsr[1] > 7.0 && tsr[1] < 12.0);
    }
}
