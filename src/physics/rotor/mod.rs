//! One rotor with its generator: blade-element loads from each element's own relative velocity
//! and dynamic induction, the spin degree of freedom (seed eq. 2) and the generator's torque law.
//!
//! Each element of each blade sees the undisturbed flow at its position minus the body's motion
//! there minus the blade's own rotation — the seed slides' V_A/V_T split: V_x is the water's
//! speed through the rotor plane (along the flow, −x of the body), V_y its speed across the blade
//! against the direction of rotation — plus the induced velocity of its wake. The induced
//! velocity is a state: Øye's filters (`dynamic_wake`) drive it towards the quasi-steady BEM
//! solution for the element's own inflow (`bem::solve_element_near`); Glauert's skew
//! correction, a distribution over the disc, scales its axial part by the blade's present
//! azimuth when the disc is misaligned. The loads at any instant need no iteration: they
//! follow from the kinematics and the current induced velocity.
//!
//! Generator (REFERENCE.md §2, FAU `controller_v2.m`): its torque follows the law K·ω·|ω|
//! through a first-order lag dτ/dt = α(K·ω|ω| − τ), α = 700 1/s, with
//! K = ½ρπR⁵·Cp,max/λ*³ (Cp,max 0.55, λ* 10.14), efficiency 0.98. The lag's 1.4 ms is far
//! below the 20 ms step, so it is integrated exactly for the step's end value together with the
//! spin (see [`Rotor::advance_spin`]).
//! Seed eq. 2's −ω_y·ω_z·(I_z^r − I_y^r) vanishes for a three-bladed rotor (I_y^r = I_z^r); the
//! body's roll acceleration is left out of the spin equation (it is the spin rate relative to
//! the body that is integrated, and the body's roll rate stays below 1e-3 of it).

pub mod bem;
pub mod blade;
pub mod dynamic_wake;
pub mod fau_20m;

use crate::physics::body::kinematics::BodyMotion;
use crate::physics::body::rigid_body::Spin;
use crate::physics::body::wrench::Wrench;
use crate::physics::constants::WATER_DENSITY;
use bem::{brent, solve_element, solve_element_near, ElementState};
use blade::{BladeElement, RotorGeometry};
use dynamic_wake::WakeElement;
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::Arc;

/// Rotor inertia about its shaft [kg m²] (seed Table 1, each).
pub const ROTOR_INERTIA: f64 = 1.87e5;
/// The FAU torque law's design point and the generator's lag rate (REFERENCE.md §2).
const CP_MAX: f64 = 0.55;
const TSR_DESIGN: f64 = 10.14;
pub const GENERATOR_LAG_RATE: f64 = 700.0;
pub const GENERATOR_EFFICIENCY: f64 = 0.98;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rotor {
    /// Constant data rebuilt from the element count, not stored in an FMU state.
    #[serde(skip)]
    blade: Arc<[BladeElement]>,
    pub geometry: RotorGeometry,
    /// Hub centre, body frame [m].
    pub hub: Vector3<f64>,
    /// +1 spins about +x of the body (counter-clockwise seen from upstream), −1 the other way.
    pub sense: f64,
    /// Torque-law gain K [N m s²]; zero leaves the rotor free.
    pub gain: f64,
    /// Spin rate relative to the body, in the rotor's own sense [rad/s], and blade 1's
    /// azimuth about the spin vector from body −z (blade 1 up at zero) [rad].
    pub speed: f64,
    pub azimuth: f64,
    /// The generator's braking torque, lagging its law [N m].
    pub generator_torque: f64,
    /// Induced velocity of every element, blade-major.
    wake: Vec<WakeElement>,
    /// Each element's last inflow angle and its BEM residual's slope there, the next solve's
    /// warm start [rad, 1/rad].
    phi: Vec<f64>,
    slope: Vec<f64>,
    /// The disc's mean axial induction at the last wake update.
    a_mean: f64,
    /// Room for the quasi-steady targets, so that an update allocates nothing.
    #[serde(skip)]
    scratch: Vec<Vector2<f64>>,
}

/// What a rotor does at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorLoads {
    /// Force and moment on the body: thrust, the blades' in-plane forces and the generator's
    /// reaction (the seed's replacement of the aerodynamic by the electromechanical torque).
    pub wrench: Wrench,
    pub thrust: f64,
    /// Hydrodynamic torque driving the rotor, and the generator's braking torque [N m].
    pub aero_torque: f64,
    pub generator_torque: f64,
    /// Blade 1's out-of-plane and in-plane bending moments at the hub radius [N m].
    pub root_flap: f64,
    pub root_edge: f64,
    /// Disc-averaged axial inflow without induction [m/s].
    pub inflow: f64,
}

impl RotorLoads {
    pub fn electrical_power(&self, speed: f64) -> f64 {
        GENERATOR_EFFICIENCY * self.generator_torque * speed
    }
}

/// K = ½ρπR⁵·Cp,max/λ*³: at λ* the law's torque equals the rotor's at Cp,max.
pub fn torque_gain(tip_radius: f64) -> f64 {
    0.5 * WATER_DENSITY * PI * tip_radius.powi(5) * CP_MAX / TSR_DESIGN.powi(3)
}

/// An element's place and inflow at one instant.
struct ElementInflow {
    /// Body-frame point and the direction the blade moves there.
    at: Vector3<f64>,
    moving: Vector3<f64>,
    /// Axial and tangential speed of the water relative to the element [m/s].
    vx: f64,
    vy: f64,
    /// Cosine of the angle between the blade and the disc's downwind side.
    cos_downwind: f64,
    /// Below the free surface: an element in the air carries no load.
    wet: bool,
}

impl Rotor {
    /// A rotor at rest with no induction.
    pub fn new(
        blade: Arc<[BladeElement]>,
        geometry: RotorGeometry,
        hub: Vector3<f64>,
        sense: f64,
        gain: f64,
    ) -> Self {
        let n = geometry.blades * blade.len();
        Rotor {
            blade,
            geometry,
            hub,
            sense,
            gain,
            speed: 0.0,
            azimuth: 0.0,
            generator_torque: 0.0,
            wake: vec![WakeElement::default(); n],
            phi: vec![0.3; n],
            slope: vec![0.0; n],
            a_mean: 0.0,
            scratch: vec![Vector2::zeros(); n],
        }
    }

    /// Puts back the constant blade data after the state was read from storage.
    pub fn attach_blade(&mut self, blade: Arc<[BladeElement]>) -> Result<(), String> {
        let n = self.geometry.blades * blade.len();
        if self.wake.len() != n
            || self.phi.len() != n
            || self.slope.len() != n
            || self.geometry.blades == 0
        {
            return Err(format!(
                "the stored rotor has {} wake elements, its blades need {n}",
                self.wake.len()
            ));
        }
        self.scratch = vec![Vector2::zeros(); n];
        self.blade = blade;
        Ok(())
    }

    /// Sets the spin where the hydrodynamic torque meets the generator's, with the wake
    /// settled for it: the rotor after a long run in this motion. Brent's method over the
    /// tip-speed ratio 0.5…40 of the hub's axial inflow; a rotor without inflow stands still.
    pub fn balance(&mut self, motion: &BodyMotion) {
        let v = -motion.relative_water(&self.hub).0.x;
        let tip = self.geometry.tip;
        let mut excess = |omega: f64| {
            self.speed = omega;
            self.generator_torque = self.gain * omega * omega;
            self.settle_wake(motion);
            let l = self.loads(motion);
            l.aero_torque - l.generator_torque
        };
        let (lo, hi) = (0.5 * v / tip, 40.0 * v / tip);
        let omega = if v <= 0.0 {
            0.0
        } else {
            let (flo, fhi) = (excess(lo), excess(hi));
            if flo <= 0.0 {
                0.0
            } else if fhi >= 0.0 {
                hi
            } else {
                brent(excess, lo, hi, flo, fhi)
            }
        };
        self.speed = omega;
        self.generator_torque = self.gain * omega * omega;
        self.settle_wake(motion);
    }

    pub fn spin(&self) -> Spin {
        Spin {
            axis: Vector3::x() * self.sense,
            inertia: ROTOR_INERTIA,
            speed: self.speed * self.sense,
        }
    }

    /// Calls `f` with each element's index, data and inflow.
    fn each_element(
        &self,
        motion: &BodyMotion,
        mut f: impl FnMut(usize, usize, &BladeElement, &ElementInflow),
    ) {
        let axis = Vector3::x() * self.sense;
        let downstream = -Vector3::x();
        let b = self.geometry.blades;
        // The downwind side of the disc: where the water crossing the disc goes.
        let (hub_flow, _) = motion.relative_water(&self.hub);
        let across = Vector3::new(0.0, hub_flow.y, hub_flow.z);
        let across = across / across.norm().max(1e-12);
        for k in 0..b {
            let psi = self.azimuth + 2.0 * PI * k as f64 / b as f64;
            // Radial unit vector of blade k in the rotor plane (y–z of the body).
            let radial = Vector3::new(0.0, self.sense * psi.sin(), -psi.cos());
            let moving = axis.cross(&radial);
            for (i, e) in self.blade.iter().enumerate() {
                let at = self.hub + radial * e.radius;
                let (u, earth) = motion.relative_water(&at);
                let u = u - moving * (self.speed * e.radius);
                let inflow = ElementInflow {
                    at,
                    moving,
                    vx: u.dot(&downstream),
                    vy: -u.dot(&moving),
                    cos_downwind: radial.dot(&across),
                    wet: earth.z > 0.0,
                };
                f(k, k * self.blade.len() + i, e, &inflow);
            }
        }
    }

    /// The hub's misalignment with the relative flow [rad].
    fn misalignment(&self, motion: &BodyMotion) -> f64 {
        let (u, _) = motion.relative_water(&self.hub);
        (u.y.hypot(u.z)).atan2((-u.x).max(0.0))
    }

    /// Quasi-steady induced velocities of every element (to `out`, by element index), and the
    /// wetted disc's mean axial induction and inflow (weighted by annulus area).
    fn quasi_steady(
        &mut self,
        motion: &BodyMotion,
        warm: bool,
        mut out: impl FnMut(usize, Vector2<f64>),
    ) -> (f64, f64) {
        let (mut a_sum, mut v_sum, mut w_sum) = (0.0, 0.0, 0.0);
        let geometry = self.geometry;
        let mut phi = std::mem::take(&mut self.phi);
        let mut slope = std::mem::take(&mut self.slope);
        self.each_element(motion, |_, j, e, f| {
            if !f.wet {
                out(j, Vector2::zeros());
                return;
            }
            let weight = e.radius * e.width;
            w_sum += weight;
            v_sum += weight * f.vx;
            if f.vx <= 0.0 || f.vy <= 0.0 {
                out(j, Vector2::zeros());
                return;
            }
            // Settling starts warm too when the last solution lies where the bracketed search
            // looks first, (0, π/2): the root there is unique (Ning 2014), so both find it, and
            // the static start's many settles get cheap. Elsewhere it starts cold.
            let s: ElementState = if warm || (phi[j] > 0.0 && phi[j] < FRAC_PI_2) {
                let (s, k) = solve_element_near(e, &geometry, f.vx, f.vy, 0.0, phi[j], slope[j]);
                slope[j] = k;
                s
            } else {
                slope[j] = 0.0;
                solve_element(e, &geometry, f.vx, f.vy, 0.0)
            };
            phi[j] = s.phi;
            a_sum += weight * s.a;
            out(j, Vector2::new(-s.a * f.vx, s.a_prime * f.vy));
        });
        self.phi = phi;
        self.slope = slope;
        if w_sum == 0.0 {
            return (0.0, 0.0);
        }
        (a_sum / w_sum, v_sum / w_sum)
    }

    /// Advances the induced velocities over `dt` towards the quasi-steady solution for the
    /// present motion.
    pub fn update_wake(&mut self, motion: &BodyMotion, dt: f64) {
        self.apply_wake(motion, Some(dt));
    }

    /// Sets the induced velocities to the quasi-steady solution for the present motion: the
    /// wake of a rotor that has run a long time in this state.
    pub fn settle_wake(&mut self, motion: &BodyMotion) {
        self.apply_wake(motion, None);
    }

    /// The quasi-steady solution, and with it the filters advanced over `dt` (warm-started
    /// from the last solution), or, without `dt`, the wake settled on it.
    fn apply_wake(&mut self, motion: &BodyMotion, dt: Option<f64>) {
        // The filters' time constant needs the whole disc's mean induction first.
        let mut targets = std::mem::take(&mut self.scratch);
        let (a_mean, v0) = self.quasi_steady(motion, dt.is_some(), |j, w| targets[j] = w);
        self.a_mean = a_mean;
        let n = self.blade.len();
        let b = self.geometry.blades;
        match dt {
            Some(dt) => {
                // τ1 is the disc's and τ2 a radius's: one decay factor each.
                let tau1 = dynamic_wake::tau1(a_mean, self.geometry.tip, v0);
                let e1 = (-dt / tau1).exp();
                for i in 0..n {
                    let tau2 = dynamic_wake::tau2(tau1, self.blade[i].radius / self.geometry.tip);
                    let e2 = (-dt / tau2).exp();
                    for k in 0..b {
                        let j = k * n + i;
                        self.wake[j].advance_by(dt, targets[j], tau1, e1, e2);
                    }
                }
            }
            None => {
                // A settled wake is the rotating steady state: the filters pass little of
                // what a blade meets once per turn (shear, misalignment), so each radius takes
                // the mean over the blades, which cancels any once-per-turn part exactly for
                // three blades.
                for i in 0..n {
                    let mean = (0..b).map(|k| targets[k * n + i]).sum::<Vector2<f64>>() / b as f64;
                    for k in 0..b {
                        self.wake[k * n + i] = WakeElement::settled(mean);
                    }
                }
            }
        }
        self.scratch = targets;
    }

    /// Loads at the present spin, azimuth and induction: no iteration.
    pub fn loads(&self, motion: &BodyMotion) -> RotorLoads {
        let downstream = -Vector3::x();
        let hub = self.geometry.hub;
        let mut out = RotorLoads::default();
        let mut weights = 0.0;
        let skew = dynamic_wake::Skew::new(self.misalignment(motion), self.a_mean);
        let tip = self.geometry.tip;
        self.each_element(motion, |k, j, e, f| {
            if !f.wet {
                return;
            }
            let weight = e.radius * e.width;
            weights += weight;
            out.inflow += weight * f.vx;
            if f.vx <= 0.0 || f.vy <= 0.0 {
                return;
            }
            let w = self.wake[j].induced;
            // Glauert's skew acts on the disc, so it follows the blade's present azimuth.
            let (vx, vy) = (
                f.vx + w.x * skew.factor(e.radius / tip, f.cos_downwind),
                f.vy + w.y,
            );
            let phi = vx.atan2(vy);
            let (cl, cd) = e.coefficients(phi - e.twist);
            let w2 = vx * vx + vy * vy;
            let speed = w2.sqrt();
            let (sp, cp) = (vx / speed, vy / speed);
            let q = 0.5 * WATER_DENSITY * w2 * e.chord * e.width;
            let (normal, tangential) = (q * (cl * cp + cd * sp), q * (cl * sp - cd * cp));
            out.wrench += Wrench::at(&f.at, downstream * normal + f.moving * tangential);
            out.thrust += normal;
            out.aero_torque += tangential * e.radius;
            if k == 0 {
                out.root_flap += normal * (e.radius - hub);
                out.root_edge += tangential * (e.radius - hub);
            }
        });
        // The disc-averaged axial inflow of the wetted elements.
        if weights > 0.0 {
            out.inflow /= weights;
        }
        out.generator_torque = self.generator_torque;
        // The shaft passes the hydrodynamic torque to the generator, not to the body: the body
        // feels the generator's reaction instead (seed §2.2).
        out.wrench.moment += Vector3::x() * (self.sense * (out.generator_torque - out.aero_torque));
        out
    }

    /// Advances spin, azimuth and generator torque over `dt` under the hydrodynamic torque
    /// `aero_torque`, held. Over the step the lag relaxes the generator torque towards its law
    /// by the factor e = exp(−α·dt); both are taken at the step's end (implicit), so that
    /// ω' = ω + dt/J·(Q − e·τ − (1 − e)·K·ω'|ω'|): a quadratic in ω', stable for any step.
    /// Advances the spin over `dt` under `aero_torque` and a generator torque set from outside
    /// (positive braking, in the rotor's own sense), which the generator then reports.
    pub fn advance_spin_driven(&mut self, dt: f64, aero_torque: f64, generator_torque: f64) {
        let next = self.speed + dt * (aero_torque - generator_torque) / ROTOR_INERTIA;
        self.azimuth = (self.azimuth + 0.5 * dt * (self.speed + next)).rem_euclid(2.0 * PI);
        self.generator_torque = generator_torque;
        self.speed = next;
    }

    pub fn advance_spin(&mut self, dt: f64, aero_torque: f64) {
        let e = (-GENERATOR_LAG_RATE * dt).exp();
        let b = self.speed + dt * (aero_torque - e * self.generator_torque) / ROTOR_INERTIA;
        let c = (1.0 - e) * self.gain * dt / ROTOR_INERTIA;
        // ω' = b − c·ω'|ω'|, solved for ω' of the sign of b.
        let root = |b: f64| {
            if c == 0.0 {
                b
            } else {
                (-1.0 + (1.0 + 4.0 * c * b).sqrt()) / (2.0 * c)
            }
        };
        let next = b.signum() * root(b.abs());
        self.azimuth = (self.azimuth + 0.5 * dt * (self.speed + next)).rem_euclid(2.0 * PI);
        self.generator_torque =
            e * self.generator_torque + (1.0 - e) * self.gain * next * next.abs();
        self.speed = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::body::frames;
    use crate::physics::flow::Flow;
    use bem::steady_rotor;
    use fau_20m::{blade, FAU_ROTOR, HUB_RADIUS, TIP_RADIUS};

    const G: RotorGeometry = FAU_ROTOR;

    fn motion(flow: &Flow) -> BodyMotion<'_> {
        BodyMotion {
            position: Vector3::new(0.0, 0.0, 75.0),
            rot: frames::body_to_earth(&frames::attitude(0.0, 0.0, 0.0)),
            velocity: Vector3::zeros(),
            rate: Vector3::zeros(),
            flow,
            time: 0.0,
            held_water: None,
        }
    }

    fn rotor(sense: f64, gain: f64) -> Rotor {
        let blade: Arc<[BladeElement]> = blade(15).unwrap().into();
        Rotor::new(blade, G, Vector3::new(4.0, 19.1, 0.0), sense, gain)
    }

    /// Spins a rotor on a body held still until its speed settles; returns the speed.
    fn settle(flow_speed: f64, gain: f64) -> f64 {
        let flow = Flow::uniform(flow_speed);
        let m = motion(&flow);
        let mut r = rotor(1.0, gain);
        r.speed = 0.5 * flow_speed;
        r.settle_wake(&m);
        let dt = 0.05;
        for _ in 0..8_000 {
            r.update_wake(&m, dt);
            let l = r.loads(&m);
            r.advance_spin(dt, l.aero_torque);
        }
        r.speed
    }

    #[test]
    fn aligned_rotor_with_a_settled_wake_matches_the_steady_bem() {
        // In a uniform axial stream every blade sees the same inflow, so the sum over blades is
        // the steady BEM of the annuli.
        let flow = Flow::uniform(1.6);
        let omega = 9.0 * 1.6 / TIP_RADIUS;
        let blade = blade(15).unwrap();
        let steady = steady_rotor(&blade, &G, WATER_DENSITY, 1.6, omega, 0.0);
        let mut r = rotor(1.0, torque_gain(TIP_RADIUS));
        r.speed = omega;
        r.generator_torque = r.gain * omega * omega;
        r.azimuth = 0.3;
        r.settle_wake(&motion(&flow));
        let l = r.loads(&motion(&flow));
        assert!((l.thrust - steady.thrust).abs() < 1e-9 * steady.thrust);
        assert!((l.aero_torque - steady.torque).abs() < 1e-9 * steady.torque);
        assert!((l.inflow - 1.6).abs() < 1e-12);
        // Thrust pushes the body downstream (−x).
        assert!((l.wrench.force.x + steady.thrust).abs() < 1e-6 * steady.thrust);
        // About the shaft the body feels the generator's reaction, in the sense of the spin,
        // and counter-rotating rotors mirror each other.
        let mut other = rotor(-1.0, torque_gain(TIP_RADIUS));
        other.speed = omega;
        other.generator_torque = r.generator_torque;
        other.azimuth = 0.3;
        other.settle_wake(&motion(&flow));
        let o = other.loads(&motion(&flow));
        assert!((l.wrench.moment.x - l.generator_torque).abs() < 1e-6 * l.generator_torque);
        assert!((o.wrench.moment.x + l.wrench.moment.x).abs() < 1e-6 * l.generator_torque);
        // Blade 1 carries a third of the thrust; its flap moment is that thrust's moment arm.
        assert!(l.root_flap > 0.0 && l.root_flap < l.thrust / 3.0 * (TIP_RADIUS - HUB_RADIUS));
        // Its edgewise moment about the root is less than a third of the shaft torque, which
        // also carries the hub radius's arm.
        assert!(l.root_edge > 0.0 && 3.0 * l.root_edge < l.aero_torque);
    }

    #[test]
    fn free_rotor_runs_up_to_its_runaway_speed() {
        // With no generator torque the rotor accelerates until its hydrodynamic torque vanishes.
        let speed = settle(1.6, 0.0);
        let blade = blade(15).unwrap();
        let torque = |tsr: f64| {
            steady_rotor(&blade, &G, WATER_DENSITY, 1.6, tsr * 1.6 / TIP_RADIUS, 0.0).torque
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
        let k = torque_gain(TIP_RADIUS);
        let tsr: Vec<f64> = [1.0, 1.6, 2.2]
            .iter()
            .map(|&v| settle(v, k) * TIP_RADIUS / v)
            .collect();
        eprintln!("generator law: λ = {tsr:.4?} at 1.0, 1.6, 2.2 m/s");
        assert!(
            tsr.iter().all(|t| (t - tsr[1]).abs() < 0.002 * tsr[1]),
            "{tsr:?}"
        );
        assert!(tsr[1] > 7.0 && tsr[1] < 12.0);
    }

    #[test]
    fn generator_torque_lags_its_law_by_alpha() {
        // A rotor held at constant speed by a matching hydrodynamic torque, its generator
        // starting from zero: τ(t) = Kω²(1 − e^(−αt)), sampled at 0.1 ms steps.
        let mut r = rotor(1.0, torque_gain(TIP_RADIUS));
        r.speed = 1.5;
        let law = r.gain * 1.5 * 1.5;
        let dt = 1e-4;
        let mut t = 0.0;
        while t < 2.0 / GENERATOR_LAG_RATE - 1e-12 {
            // The hydrodynamic torque that keeps the speed: J·0 = Q − τ at the step's end.
            let e = (-GENERATOR_LAG_RATE * dt).exp();
            let next = e * r.generator_torque + (1.0 - e) * law;
            r.advance_spin(dt, next);
            t += dt;
        }
        let expected = law * (1.0 - (-GENERATOR_LAG_RATE * t).exp());
        assert!((r.speed - 1.5).abs() < 1e-9);
        assert!(
            (r.generator_torque - expected).abs() < 1e-3 * law,
            "{} vs {expected}",
            r.generator_torque
        );
    }

    #[test]
    fn induction_relaxes_after_a_flow_step_with_oyes_tau1() {
        // Rotor held at a fixed speed; the flow steps from 1.6 to 1.8 m/s. Thrust first jumps
        // (the kinematics change at once), then follows the induction: its slow tail decays
        // with τ1 = 1.1/(1 − 1.3ā)·R/V0 of the new state.
        let omega = 9.0 * 1.6 / TIP_RADIUS;
        let mut r = rotor(1.0, 0.0);
        r.speed = omega;
        r.settle_wake(&motion(&Flow::uniform(1.6)));
        let after = Flow::uniform(1.8);
        let m = motion(&after);
        let dt = 0.02;
        let mut thrust = Vec::new();
        for _ in 0..(120.0 / dt) as usize {
            r.update_wake(&m, dt);
            thrust.push(r.loads(&m).thrust);
        }
        let blade = blade(15).unwrap();
        let steady = steady_rotor(&blade, &G, WATER_DENSITY, 1.8, omega, 0.0);
        let last = *thrust.last().unwrap();
        assert!(
            (last - steady.thrust).abs() < 1e-4 * steady.thrust,
            "{last} vs {}",
            steady.thrust
        );
        // Disc-mean induction of the settled new state, for τ1.
        let mut settled = rotor(1.0, 0.0);
        settled.speed = omega;
        let (a_mean, v0) = settled.quasi_steady(&m, false, |_, _| {});
        let tau1 = dynamic_wake::tau1(a_mean, TIP_RADIUS, v0);
        let at = |t: f64| thrust[(t / dt) as usize - 1] - last;
        let (t0, t1) = (3.0 * tau1, 5.0 * tau1);
        let measured = (t1 - t0) / (at(t0) / at(t1)).ln();
        eprintln!("τ1 {tau1:.3} s (ā {a_mean:.3}), measured {measured:.3} s");
        assert!((measured - tau1).abs() < 0.03 * tau1);
    }
}
