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
//! The generator and the spin's integration are in [`generator`]. Seed eq. 2's −ω_y·ω_z·(I_z^r − I_y^r) vanishes for a three-bladed rotor (I_y^r = I_z^r); the
//! body's roll acceleration is left out of the spin equation (it is the spin rate relative to
//! the body that is integrated, and the body's roll rate stays below 1e-3 of it).

pub mod bem;
pub mod blade;
pub mod dynamic_wake;
pub mod generator;
pub mod rated_control;
#[cfg(test)]
mod tests;

use crate::physics::body::kinematics::BodyMotion;
use crate::physics::body::rigid_body::Spin;
use crate::physics::body::wrench::Wrench;
use bem::{brent, solve_element, solve_element_near, ElementState};
use blade::{BladeElement, RotorGeometry};
use dynamic_wake::WakeElement;
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::Arc;

/// One rotor with its generator: its constants, its state and its scratch.
#[derive(Clone, Debug, PartialEq)]
pub struct Rotor {
    p: RotorParams,
    x: RotorState,
    m: RotorScratch,
}

/// What a rotor is: its blade, where it sits and which way it turns, its inertia, its
/// generator, and the water it turns in.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorParams {
    /// The blade elements, shared by the rotors and the copies of a run.
    pub blade: Arc<[BladeElement]>,
    pub geometry: RotorGeometry,
    /// Hub centre, body frame [m].
    pub hub: Vector3<f64>,
    /// +1 spins about +x of the body (counter-clockwise seen from upstream), −1 the other way.
    pub sense: f64,
    /// About the shaft [kg m²].
    pub inertia: f64,
    /// Torque-law gain K [N m s²]; zero leaves the rotor free.
    pub gain: f64,
    /// The generator's efficiency and its torque's lag rate [1/s].
    pub efficiency: f64,
    pub lag_rate: f64,
    /// [kg/m³]
    pub water_density: f64,
    /// The rated-power controller (`generator_control` 3), shared by the copies of a run;
    /// none: the law alone, the pitch as commanded.
    pub rated: Option<Arc<rated_control::RatedControl>>,
}

/// What a rotor carries from one step to the next.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RotorState {
    /// Spin rate relative to the body, in the rotor's own sense [rad/s], and blade 1's
    /// azimuth about the spin vector from body −z (blade 1 up at zero) [rad].
    pub speed: f64,
    pub azimuth: f64,
    /// The generator's braking torque [N m]: lagging its law, or the input with the
    /// generators external.
    pub generator_torque: f64,
    /// The blades' actual collective pitch [rad], positive towards feather: every element's
    /// chord stands at its pretwist plus this, so its angle of attack is φ − (twist + pitch).
    pub pitch: f64,
    /// Induced velocity of every element, blade-major.
    wake: Vec<WakeElement>,
    /// Each element's last inflow angle and its BEM residual's slope there, the next solve's
    /// warm start [rad, 1/rad].
    phi: Vec<f64>,
    slope: Vec<f64>,
    /// The disc's mean axial induction at the last wake update.
    a_mean: f64,
}

impl RotorState {
    /// An error unless the state is of a rotor with `n` blade elements in all.
    /// The number of elements over all blades this state holds.
    pub fn elements(&self) -> usize {
        self.wake.len()
    }

    pub fn check_elements(&self, n: usize) -> Result<(), String> {
        if self.wake.len() != n || self.phi.len() != n || self.slope.len() != n {
            return Err(format!(
                "a rotor state of {} wake elements, the rotor's blades have {n}",
                self.wake.len()
            ));
        }
        Ok(())
    }
}

/// Room for the quasi-steady targets, so that a wake update allocates nothing.
#[derive(Clone, Debug, PartialEq)]
struct RotorScratch {
    targets: Vec<Vector2<f64>>,
}

/// What a rotor does at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorLoads {
    /// Force and moment on the body: thrust, the blades' in-plane forces and the generator's
    /// reaction (the seed's replacement of the aerodynamic by the electromechanical torque).
    pub wrench: Wrench,
    pub thrust: f64,
    /// Hydrodynamic torque driving the rotor, and the generator's braking torque [N m].
    pub hydro_torque: f64,
    pub generator_torque: f64,
    /// Blade 1's out-of-plane and in-plane bending moments at the hub radius [N m].
    pub root_flap: f64,
    pub root_edge: f64,
    /// Disc-averaged axial inflow without induction [m/s].
    pub inflow: f64,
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
    pub fn new(p: RotorParams) -> Self {
        let n = p.geometry.blades * p.blade.len();
        let state = RotorState {
            speed: 0.0,
            azimuth: 0.0,
            generator_torque: 0.0,
            pitch: 0.0,
            wake: vec![WakeElement::default(); n],
            phi: vec![0.3; n],
            slope: vec![0.0; n],
            a_mean: 0.0,
        };
        Self::with_state(p, state).expect("a state of the rotor's own element count")
    }

    /// The rotor of `p` in `state`; an error if the state has another number of elements.
    pub fn with_state(p: RotorParams, state: RotorState) -> Result<Self, String> {
        let n = p.geometry.blades * p.blade.len();
        state.check_elements(n)?;
        Ok(Rotor {
            p,
            x: state,
            m: RotorScratch {
                targets: vec![Vector2::zeros(); n],
            },
        })
    }

    pub fn params(&self) -> &RotorParams {
        &self.p
    }

    pub fn state(&self) -> &RotorState {
        &self.x
    }

    /// Spin rate relative to the body, in the rotor's own sense [rad/s].
    pub fn speed(&self) -> f64 {
        self.x.speed
    }

    /// The blades' actual collective pitch [rad], positive towards feather.
    pub fn pitch(&self) -> f64 {
        self.x.pitch
    }

    /// Puts the blades at collective pitch `pitch` [rad] at once: the start's.
    pub fn set_pitch(&mut self, pitch: f64) {
        self.x.pitch = pitch;
    }

    /// Moves the actual pitch towards `command` over `dt` at `rate` [rad/s], exactly and
    /// without overshoot (as the ballast pumps move the fills). Whether it moved.
    pub fn advance_pitch(&mut self, command: f64, rate: f64, dt: f64) -> bool {
        let step = rate * dt;
        let gap = command - self.x.pitch;
        // Within a step of the command: the command itself, not a rounding off it.
        let next = if gap.abs() <= step {
            command
        } else {
            self.x.pitch + step.copysign(gap)
        };
        let moved = next != self.x.pitch;
        self.x.pitch = next;
        moved
    }

    /// Stops the spin, wake and generator as they are.
    #[cfg(feature = "testing")]
    pub fn stop(&mut self) {
        self.x.speed = 0.0;
    }

    /// Turns the blades on by `angle` [rad], outside the dynamics: a new azimuth for a
    /// benchmark's every call.
    #[cfg(feature = "testing")]
    pub fn turn(&mut self, angle: f64) {
        self.x.azimuth += angle;
    }

    /// Sets the spin where the hydrodynamic torque meets the generator's, with the wake
    /// settled for it: the rotor after a long run in this motion. Brent's method over the
    /// tip-speed ratio 0.5…40 of the hub's axial inflow; a rotor without inflow stands still.
    pub fn balance(&mut self, motion: &BodyMotion) {
        // Every trial reads the same water: sampled once.
        let mut water = Vec::with_capacity(self.water_points());
        self.sample_water(motion, &mut water);
        let motion = &BodyMotion {
            held_water: Some(&water),
            ..*motion
        };
        // Rated control finds its pitch in `balance_rated`, from the blades at fine pitch.
        if let Some(r) = &self.p.rated {
            self.x.pitch = r.min_pitch;
        }
        let v = -self.hub_flow(motion).x;
        let tip = self.p.geometry.tip;
        let mut excess = |omega: f64| {
            self.x.speed = omega;
            self.x.generator_torque = self.torque_law(omega);
            self.settle_wake(motion);
            let l = self.loads(motion);
            l.hydro_torque - l.generator_torque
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
        self.x.speed = omega;
        self.x.generator_torque = self.torque_law(omega);
        self.settle_wake(motion);
        self.balance_rated(motion);
    }

    pub fn spin(&self) -> Spin {
        Spin {
            axis: Vector3::x() * self.p.sense,
            inertia: self.p.inertia,
            speed: self.x.speed * self.p.sense,
        }
    }

    /// The points this rotor samples the water at: its hub, then every element of every blade,
    /// blade-major. [`Rotor::sample_water`] fills a buffer of this length.
    pub fn water_points(&self) -> usize {
        1 + self.x.wake.len()
    }

    /// Samples the undisturbed water (earth frame) at this rotor's points at its present
    /// azimuth, in [`Rotor::water_points`]' order, into `out`: passed back as the
    /// [`BodyMotion::held_water`] of the same motion, a wake update and the loads at one
    /// instant read the field once.
    pub fn sample_water(&self, motion: &BodyMotion, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        out.push(motion.water(&self.p.hub));
        for k in 0..self.p.geometry.blades {
            let radial = self.radial(k);
            out.extend(
                self.p
                    .blade
                    .iter()
                    .map(|e| motion.water(&(self.p.hub + radial * e.radius))),
            );
        }
    }

    /// The radial unit vector of blade `k` in the rotor plane (y–z of the body).
    #[inline]
    fn radial(&self, k: usize) -> Vector3<f64> {
        let b = self.p.geometry.blades;
        let psi = self.x.azimuth + 2.0 * PI * k as f64 / b as f64;
        Vector3::new(0.0, self.p.sense * psi.sin(), -psi.cos())
    }

    /// The water's velocity relative to the hub, body frame: the held sample if the motion
    /// holds this rotor's.
    #[inline]
    fn hub_flow(&self, motion: &BodyMotion) -> Vector3<f64> {
        debug_assert!(motion
            .held_water
            .is_none_or(|w| w.len() == self.water_points()));
        motion.relative_water_at(0, &self.p.hub).0
    }

    /// Calls `f` with each element's index, data and inflow, for the relative flow
    /// `hub_flow` at the hub ([`Rotor::hub_flow`]).
    fn each_element(
        &self,
        motion: &BodyMotion,
        hub_flow: &Vector3<f64>,
        mut f: impl FnMut(usize, usize, &BladeElement, &ElementInflow),
    ) {
        let axis = Vector3::x() * self.p.sense;
        let downstream = -Vector3::x();
        let n = self.p.blade.len();
        // The downwind side of the disc: where the water crossing the disc goes.
        let across = Vector3::new(0.0, hub_flow.y, hub_flow.z);
        let across = across / across.norm().max(1e-12);
        for k in 0..self.p.geometry.blades {
            let radial = self.radial(k);
            let moving = axis.cross(&radial);
            for (i, e) in self.p.blade.iter().enumerate() {
                let j = k * n + i;
                let at = self.p.hub + radial * e.radius;
                let (u, earth) = motion.relative_water_at(1 + j, &at);
                let u = u - moving * (self.x.speed * e.radius);
                let inflow = ElementInflow {
                    at,
                    moving,
                    vx: u.dot(&downstream),
                    vy: -u.dot(&moving),
                    cos_downwind: radial.dot(&across),
                    wet: earth.z > 0.0,
                };
                f(k, j, e, &inflow);
            }
        }
    }

    /// The hub's misalignment with the relative flow `hub_flow` there [rad].
    fn misalignment(hub_flow: &Vector3<f64>) -> f64 {
        let u = hub_flow;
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
        let geometry = self.p.geometry;
        let pitch = self.x.pitch;
        let mut phi = std::mem::take(&mut self.x.phi);
        let mut slope = std::mem::take(&mut self.x.slope);
        let hub_flow = self.hub_flow(motion);
        self.each_element(motion, &hub_flow, |_, j, e, f| {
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
                let (s, k) = solve_element_near(e, &geometry, f.vx, f.vy, pitch, phi[j], slope[j]);
                slope[j] = k;
                s
            } else {
                slope[j] = 0.0;
                solve_element(e, &geometry, f.vx, f.vy, pitch)
            };
            phi[j] = s.phi;
            a_sum += weight * s.a;
            out(j, Vector2::new(-s.a * f.vx, s.a_prime * f.vy));
        });
        self.x.phi = phi;
        self.x.slope = slope;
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
        let mut targets = std::mem::take(&mut self.m.targets);
        let (a_mean, v0) = self.quasi_steady(motion, dt.is_some(), |j, w| targets[j] = w);
        self.x.a_mean = a_mean;
        let n = self.p.blade.len();
        let b = self.p.geometry.blades;
        match dt {
            Some(dt) => {
                // τ1 is the disc's and τ2 a radius's: one decay factor each.
                let tau1 = dynamic_wake::tau1(a_mean, self.p.geometry.tip, v0);
                let e1 = (-dt / tau1).exp();
                for i in 0..n {
                    let tau2 =
                        dynamic_wake::tau2(tau1, self.p.blade[i].radius / self.p.geometry.tip);
                    let e2 = (-dt / tau2).exp();
                    for k in 0..b {
                        let j = k * n + i;
                        self.x.wake[j].advance_by(dt, targets[j], tau1, e1, e2);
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
                        self.x.wake[k * n + i] = WakeElement::settled(mean);
                    }
                }
            }
        }
        self.m.targets = targets;
    }

    /// Sets the spin rate relative to the body, in the rotor's own sense [rad/s]: a
    /// linearization's perturbed state.
    pub fn set_speed(&mut self, speed: f64) {
        self.x.speed = speed;
    }

    /// The spin's acceleration under the hydrodynamic torque `hydro_torque` against the
    /// generator's present torque [rad/s²], and the generator torque's rate under its lag
    /// towards the law K·ω|ω| [N m/s]: the continuous equations that
    /// [`Rotor::advance_spin`] integrates.
    pub fn spin_rates(&self, hydro_torque: f64) -> (f64, f64) {
        let w = self.x.speed;
        (
            (hydro_torque - self.x.generator_torque) / self.p.inertia,
            self.p.lag_rate * (self.p.gain * w * w.abs() - self.x.generator_torque),
        )
    }

    /// Each element's wake in the continuous form of Øye's filters ([`dynamic_wake::rates`]):
    /// z = W_int − k·W_qs with the quasi-steady value of the last update, and W.
    pub fn wake_filters(&self) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>)> + '_ {
        self.x.wake.iter().map(|e| {
            (
                e.intermediate - e.quasi_steady * dynamic_wake::OYE_K,
                e.induced,
            )
        })
    }

    /// Puts every element's wake in the continuous filters' state (`z`, `w`) at `motion` and
    /// writes their rates to `dz`, `dw`: the quasi-steady solution for the present motion
    /// becomes the last update's (so W_int = z + k·W_qs, and an update from here steps on
    /// from this state), with the disc's mean induction and τ1, τ2 of that solution.
    pub fn set_wake_filters(
        &mut self,
        motion: &BodyMotion,
        z: &[Vector2<f64>],
        w: &[Vector2<f64>],
        dz: &mut [Vector2<f64>],
        dw: &mut [Vector2<f64>],
    ) {
        let mut targets = std::mem::take(&mut self.m.targets);
        let (a_mean, v0) = self.quasi_steady(motion, true, |j, w| targets[j] = w);
        self.x.a_mean = a_mean;
        let n = self.p.blade.len();
        let tau1 = dynamic_wake::tau1(a_mean, self.p.geometry.tip, v0);
        for (j, target) in targets.iter().enumerate() {
            let tau2 = dynamic_wake::tau2(tau1, self.p.blade[j % n].radius / self.p.geometry.tip);
            self.x.wake[j] = WakeElement {
                intermediate: z[j] + target * dynamic_wake::OYE_K,
                induced: w[j],
                quasi_steady: *target,
            };
            (dz[j], dw[j]) = dynamic_wake::rates(z[j], w[j], *target, tau1, tau2);
        }
        self.m.targets = targets;
    }

    /// Loads at the present spin, azimuth and induction: no iteration.
    pub fn loads(&self, motion: &BodyMotion) -> RotorLoads {
        let downstream = -Vector3::x();
        let hub = self.p.geometry.hub;
        let mut out = RotorLoads::default();
        let mut weights = 0.0;
        let hub_flow = self.hub_flow(motion);
        let skew = dynamic_wake::Skew::new(Rotor::misalignment(&hub_flow), self.x.a_mean);
        let tip = self.p.geometry.tip;
        let pitch = self.x.pitch;
        self.each_element(motion, &hub_flow, |k, j, e, f| {
            if !f.wet {
                return;
            }
            let weight = e.radius * e.width;
            weights += weight;
            out.inflow += weight * f.vx;
            if f.vx <= 0.0 || f.vy <= 0.0 {
                return;
            }
            let w = self.x.wake[j].induced;
            // Glauert's skew acts on the disc, so it follows the blade's present azimuth.
            let (vx, vy) = (
                f.vx + w.x * skew.factor(e.radius / tip, f.cos_downwind),
                f.vy + w.y,
            );
            let phi = vx.atan2(vy);
            let (cl, cd) = e.coefficients(phi - (e.twist + pitch));
            let w2 = vx * vx + vy * vy;
            let speed = w2.sqrt();
            let (sp, cp) = (vx / speed, vy / speed);
            let q = 0.5 * self.p.water_density * w2 * e.chord * e.width;
            let (normal, tangential) = (q * (cl * cp + cd * sp), q * (cl * sp - cd * cp));
            out.wrench += Wrench::at(&f.at, downstream * normal + f.moving * tangential);
            out.thrust += normal;
            out.hydro_torque += tangential * e.radius;
            if k == 0 {
                out.root_flap += normal * (e.radius - hub);
                out.root_edge += tangential * (e.radius - hub);
            }
        });
        // The disc-averaged axial inflow of the wetted elements.
        if weights > 0.0 {
            out.inflow /= weights;
        }
        out.generator_torque = self.x.generator_torque;
        // The shaft passes the hydrodynamic torque to the generator, not to the body: the body
        // feels the generator's reaction instead (seed §2.2).
        out.wrench.moment +=
            Vector3::x() * (self.p.sense * (out.generator_torque - out.hydro_torque));
        out
    }
}
