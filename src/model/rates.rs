//! The first time derivatives of the continuous outputs at the present state
//! ([`Simulation::output_rates`]), for a coupling master's fmi2GetRealOutputDerivatives.
//!
//! Analytic where the output is the state's kinematics or the spin equation's: the position's
//! rates are the earth-frame velocity, the Euler angles' follow from the body rates, the
//! accelerations are the rigid body's state derivative under the loads of the present state
//! (the one the integrator's stages evaluate), the rotors' spin-up is the spin equation's and
//! the power's follows from it. The cable's tensions are smooth functions of the nodes'
//! positions and velocities: their rates are those functions differenced centrally along the
//! state's own rates (`Cable::top_force_rate`).

use super::{GeneratorControl, Inputs, Part, Simulation};
use crate::physics::body::frames;
use crate::physics::body::rigid_body::{self, gyroscopic_moment};
use nalgebra::Vector3;

/// d/dt of the outputs of the same names, per second.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OutputRates {
    pub depth: f64,
    pub x: f64,
    pub y: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub velocity_x: f64,
    pub velocity_y: f64,
    pub depth_rate: f64,
    pub roll_rate: f64,
    pub pitch_rate: f64,
    pub yaw_rate: f64,
    pub anchor_distance: f64,
    pub cable_tension_top: f64,
    pub cable_tension_anchor: f64,
    /// The cable attachment point's velocity, earth frame (cap_x, cap_y, cap_depth).
    pub cap: Vector3<f64>,
    /// Each rotor's spin acceleration and the rate of its electrical power.
    pub rotor_speed: [f64; 2],
    pub power: [f64; 2],
}

impl Simulation {
    /// The outputs' first derivatives now, with the inputs changing at `input_rates` (per
    /// second): only the outputs that read an input straight through see them, the power of
    /// external generators (`generator_torque_k`) and the tension of an external mooring
    /// (`cable_force_*`).
    pub fn output_rates(&self, input_rates: &Inputs) -> OutputRates {
        let s = self.body();
        let t = self.x.time;
        let loads = self
            .m
            .rotor_loads_now
            .unwrap_or_else(|| self.rotor_loads(t, &s));
        // The state derivative the integrator's stages form, with the rotors' present loads.
        let mut w = self.body_loads(t, &s, 0.0, None);
        w += loads[0].wrench;
        w += loads[1].wrench;
        let spins = [self.rotors[0].spin(), self.rotors[1].spin()];
        w.moment += gyroscopic_moment(&s.rate, &spins);
        let dx = rigid_body::derivative(&s, &self.m.mass, &w);
        let (acc, rate_dot) = rigid_body::accelerations(&dx);
        let (v, omega) = (s.velocity, s.rate);
        let v_earth = s.earth_velocity();
        let a_earth = s.attitude * (acc + omega.cross(&v));
        // ZYX Euler angles (frames::euler_angles) from the body rates.
        let (roll, pitch, _) = frames::euler_angles(&s.attitude);
        let (sr, cr) = roll.sin_cos();
        let turn = omega.y * sr + omega.z * cr;
        let cap = &self.p.design.body.cable_attachment;
        let (top, top_vel) = self.p.attachment(&s);
        let top_acc =
            s.attitude * (acc + rate_dot.cross(cap) + omega.cross(&(v + omega.cross(cap))));
        let internal = self.p.parameters.internal_cable;
        let (tension_top, tension_anchor) = if !self.includes(Part::Mooring) {
            (0.0, 0.0)
        } else if internal {
            let f = self.cable_force(&top, &top_vel, 0.0, t);
            let df = self
                .cable
                .top_force_rate(&top, &top_vel, &top_acc, &self.flow, t);
            (
                f.dot(&df) / f.norm(),
                self.cable.anchor_tension_rate(&self.flow, t),
            )
        } else {
            let f = self.inputs.cable_force();
            let df = input_rates.cable_force();
            let norm = f.norm();
            (if norm > 0.0 { f.dot(&df) / norm } else { 0.0 }, 0.0)
        };
        let external = self.p.parameters.generator_control == GeneratorControl::External;
        let torque_rates = input_rates.generator_torques();
        let mut rotor_speed = [0.0; 2];
        let mut power = [0.0; 2];
        if self.includes(Part::Rotors) {
            for k in 0..2 {
                let (r, l) = (&self.rotors[k], &loads[k]);
                let p = r.params();
                let speed = r.speed();
                // The spin equation, as the step integrates it.
                let spin_up = (l.hydro_torque - l.generator_torque) / p.inertia;
                // The internal law's lag (1.4 ms at the seed's rate) settles within every
                // sub-step: its torque follows the law, K·ω|ω| or the rated power's.
                let torque_rate = if external {
                    torque_rates[k]
                } else {
                    r.torque_law_rate(speed, spin_up)
                };
                rotor_speed[k] = spin_up;
                power[k] = p.efficiency * (torque_rate * speed + l.generator_torque * spin_up);
            }
        }
        let distance = s.position.xy().norm();
        OutputRates {
            depth: v_earth.z,
            x: v_earth.x,
            y: v_earth.y,
            roll: omega.x + turn * pitch.tan(),
            pitch: omega.y * cr - omega.z * sr,
            yaw: turn / pitch.cos(),
            velocity_x: a_earth.x,
            velocity_y: a_earth.y,
            depth_rate: a_earth.z,
            roll_rate: rate_dot.x,
            pitch_rate: rate_dot.y,
            yaw_rate: rate_dot.z,
            anchor_distance: if distance > 0.0 {
                s.position.xy().dot(&v_earth.xy()) / distance
            } else {
                0.0
            },
            cable_tension_top: tension_top,
            cable_tension_anchor: tension_anchor,
            cap: top_vel,
            rotor_speed,
            power,
        }
    }
}
