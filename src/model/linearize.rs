//! Linear models of the moored turbine about its static start: ẋ = A·x + B·u, y = C·x + D·u
//! for deviations from the operating point, by central finite differences of the continuous
//! equations that the step integrates (docs/linear_models.md).
//!
//! The step is a partitioned scheme (the body by RK4 with the rotors' loads held, the cable in
//! implicit sub-steps, the wake updated every `wake_interval`); a linearization needs the
//! differential equations behind it, which [`Linearization::evaluate`] forms from the same
//! force models at any state:
//! - the body: position, Euler angles (roll, pitch, yaw: the outputs' angles), earth-frame
//!   velocity and body-frame rate, under every load with the rotors' and the gyroscopic
//!   moment (what the static start balances);
//! - the cable's free nodes: positions and velocities, each node's force through its mass with
//!   added mass ([`Cable::accelerations`](crate::physics::mooring::cable::Cable::accelerations));
//!   the top node rides on the body;
//! - each rotor's spin, and with the internal torque law the generator torque's lag;
//! - each blade element's wake in the ODE form of Øye's filters ([`rates`]).
//!
//! The blades' azimuth is held: the three-bladed rotors' loads hardly depend on it in the
//! steady current. The fills and the blades' pitch follow their inputs at once (the pumps'
//! and the pitch actuators' rate limits have no linearization; `pump_rate` must be 0), and the
//! generator torques are inputs with `generator_control` external (internal: the law's, and
//! the torque inputs do nothing, as in the FMU).
//!
//! [`rates`]: crate::physics::rotor::dynamic_wake::rates

use super::interface::{GeneratorControl, Inputs};
use super::loads::motion;
use super::{Outputs, Simulation};
use crate::physics::body::frames;
use crate::physics::body::rigid_body::{self, BodyState};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};

/// The linear models' inputs, in the order of B's and D's columns.
pub const INPUTS: [&str; 7] = [
    "flow_speed",
    "fill_fore",
    "fill_aft",
    "generator_torque_1",
    "generator_torque_2",
    "blade_pitch_1",
    "blade_pitch_2",
];

/// The body's states, in order: the outputs of the same names.
pub const BODY_STATES: [&str; 12] = [
    "x",
    "y",
    "depth",
    "roll",
    "pitch",
    "yaw",
    "velocity_x",
    "velocity_y",
    "depth_rate",
    "roll_rate",
    "pitch_rate",
    "yaw_rate",
];

/// Finite-difference steps by kind of variable: small against the operating point's scale and
/// large against the rounding and the BEM solve's tolerance (1e-10 rad of inflow angle).
const STEP_LENGTH: f64 = 1e-4;
const STEP_ANGLE: f64 = 1e-6;
const STEP_SPEED: f64 = 1e-5;
const STEP_RATE: f64 = 1e-6;
const STEP_WAKE: f64 = 1e-5;
/// Relative to the operating torque, with a floor of 1 N m.
const STEP_TORQUE: f64 = 1e-5;
const STEP_FILL: f64 = 1e-5;

/// The continuous equations of a simulation at its static start, ready to be linearized.
pub struct Linearization {
    base: Simulation,
    x0: DVector<f64>,
    u0: DVector<f64>,
    states: Vec<String>,
    steps: Vec<f64>,
    /// Free cable nodes, wake elements per rotor, and whether the generator lag is a state.
    free_nodes: usize,
    elements: usize,
    lag: bool,
}

/// A linear model: names, operating point, matrices, and the equations' residual there.
#[derive(Clone, Debug)]
pub struct LinearModel {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub x0: DVector<f64>,
    pub u0: DVector<f64>,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    /// ẋ at the operating point: zero at an exact equilibrium.
    pub residual: DVector<f64>,
}

impl Linearization {
    /// The equations of `sim` about its present state, which must be a steady start: an error
    /// for what a linear model about a steady operating point cannot hold.
    pub fn new(sim: &Simulation) -> Result<Self, String> {
        let p = sim.parameters();
        let refuse = |what: &str| Err(format!("no linear model {what}"));
        if p.turbulence_intensity > 0.0 {
            return refuse(
                "in turbulence: set turbulence_intensity=0 (the model is of the mean flow)",
            );
        }
        if p.wave_height > 0.0 {
            return refuse("in waves: set wave_height=0");
        }
        if sim.flow().profile().is_some() {
            return refuse("in a measured current profile, which changes in time: leave current_profile_file empty");
        }
        if !p.internal_cable {
            return refuse("of an external mooring: its force is the master's");
        }
        if p.depth_control {
            return refuse("of the closed depth loop: linearize with depth_control=false and close the loop on the model (docs/linear_models.md)");
        }
        if p.pump_rate > 0.0 {
            return refuse(
                "with pumps at a rate limit, which has no linearization: set pump_rate=0",
            );
        }
        if p.generator_control == GeneratorControl::Rated {
            return refuse("with rated control (its pitch loop and the law's cap are not in the equations): use generator_control internal or external and close the pitch loop on the model");
        }
        if !p.start_at_equilibrium {
            return refuse("away from the static equilibrium: start_at_equilibrium must be true");
        }
        let lag = p.generator_control == GeneratorControl::Internal;
        let free_nodes = sim.cable.segments() - 1;
        let elements = sim.rotors[0].state().elements();
        let blade_elements = sim.rotors[0].params().blade.len();
        let mut states: Vec<String> = BODY_STATES.iter().map(|s| s.to_string()).collect();
        let mut steps = vec![STEP_LENGTH; 3];
        steps.extend([STEP_ANGLE; 3]);
        steps.extend([STEP_SPEED; 3]);
        steps.extend([STEP_RATE; 3]);
        for (what, step) in [
            (["x", "y", "depth"], STEP_LENGTH),
            (["vx", "vy", "vdown"], STEP_SPEED),
        ] {
            for i in 1..=free_nodes {
                for axis in what {
                    states.push(format!("cable_node_{i}_{axis}"));
                    steps.push(step);
                }
            }
        }
        for k in 1..=2 {
            states.push(format!("rotor_speed_{k}"));
            steps.push(STEP_SPEED);
        }
        if lag {
            for (k, r) in sim.rotors.iter().enumerate() {
                states.push(format!("generator_torque_actual_{}", k + 1));
                steps.push((STEP_TORQUE * r.generator_torque().abs()).max(1.0));
            }
        }
        for k in 1..=2 {
            for j in 0..elements {
                let (blade, element) = (j / blade_elements + 1, j % blade_elements + 1);
                for filter in ["z", "w"] {
                    for part in ["axial", "tangential"] {
                        states.push(format!(
                            "wake_{k}_blade_{blade}_element_{element}_{filter}_{part}"
                        ));
                        steps.push(STEP_WAKE);
                    }
                }
            }
        }
        let mut lin = Linearization {
            base: sim.clone(),
            x0: DVector::zeros(states.len()),
            u0: DVector::zeros(INPUTS.len()),
            states,
            steps,
            free_nodes,
            elements,
            lag,
        };
        lin.x0 = lin.state_of(sim);
        lin.u0 = inputs_vector(&sim.inputs);
        Ok(lin)
    }

    pub fn states(&self) -> &[String] {
        &self.states
    }

    /// The operating point: its state and its inputs.
    pub fn operating_point(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.x0, &self.u0)
    }

    /// Where the cable's, the spins', the lag's and the wakes' states start.
    fn offsets(&self) -> (usize, usize, usize, usize) {
        let cable = BODY_STATES.len();
        let spin = cable + 6 * self.free_nodes;
        let lag = spin + 2;
        let wake = lag + if self.lag { 2 } else { 0 };
        (cable, spin, lag, wake)
    }

    /// The state vector of `sim` (of the same run as the base).
    fn state_of(&self, sim: &Simulation) -> DVector<f64> {
        let mut x = DVector::zeros(self.states.len());
        let b = sim.body();
        let (roll, pitch, yaw) = frames::euler_angles(&b.attitude);
        let v = b.earth_velocity();
        let body = [
            b.position.x,
            b.position.y,
            b.position.z,
            roll,
            pitch,
            yaw,
            v.x,
            v.y,
            v.z,
            b.rate.x,
            b.rate.y,
            b.rate.z,
        ];
        x.rows_mut(0, 12).copy_from_slice(&body);
        let (cable, spin, lag, wake) = self.offsets();
        let m = self.free_nodes;
        let state = sim.cable.state();
        for i in 1..=m {
            for a in 0..3 {
                x[cable + 3 * (i - 1) + a] = state.pos[i][a];
                x[cable + 3 * m + 3 * (i - 1) + a] = state.vel[i][a];
            }
        }
        for (k, r) in sim.rotors.iter().enumerate() {
            x[spin + k] = r.speed();
            if self.lag {
                x[lag + k] = r.generator_torque();
            }
            for (j, (z, w)) in r.wake_filters().enumerate() {
                let at = wake + 4 * (k * self.elements + j);
                x.rows_mut(at, 4).copy_from_slice(&[z.x, z.y, w.x, w.y]);
            }
        }
        x
    }

    /// A simulation of the base's run in state `x` with inputs `u`, from which the step goes
    /// on as from any state, and the continuous equations' ẋ there.
    pub fn place(&self, x: &[f64], u: &[f64]) -> Result<(Simulation, DVector<f64>), String> {
        let mut sim = self.base.clone();
        let mut inputs = sim.inputs.clone();
        set_inputs(&mut inputs, u);
        sim.set_inputs(inputs)?;
        let attitude = frames::attitude(x[3], x[4], x[5]);
        let body = BodyState {
            position: Vector3::new(x[0], x[1], x[2]),
            attitude,
            velocity: attitude.inverse_transform_vector(&Vector3::new(x[6], x[7], x[8])),
            rate: Vector3::new(x[9], x[10], x[11]),
        };
        sim.set_body(&body);
        let (cable, spin, lag, wake) = self.offsets();
        let m = self.free_nodes;
        let (top, top_vel) = sim.p.attachment(&body);
        let mut pos = sim.cable.state().pos.clone();
        let mut vel = vec![Vector3::zeros(); m + 2];
        for i in 1..=m {
            let at = cable + 3 * (i - 1);
            pos[i] = Vector3::new(x[at], x[at + 1], x[at + 2]);
            let at = at + 3 * m;
            vel[i] = Vector3::new(x[at], x[at + 1], x[at + 2]);
        }
        pos[m + 1] = top;
        vel[m + 1] = top_vel;
        sim.cable.set_motion(&pos, &vel);
        let mut dx = DVector::zeros(x.len());
        let t = sim.x.time;
        let (mut z, mut w) = (
            vec![Vector2::zeros(); self.elements],
            vec![Vector2::zeros(); self.elements],
        );
        let (mut dz, mut dw) = (z.clone(), w.clone());
        {
            let flow = sim.flow.clone();
            let mo = motion(&flow, t, &body);
            for k in 0..2 {
                let r = &mut sim.rotors[k];
                r.set_speed(x[spin + k]);
                r.set_pitch(u[5 + k]);
                if self.lag {
                    r.set_generator_torque(x[lag + k]);
                }
                for j in 0..self.elements {
                    let at = wake + 4 * (k * self.elements + j);
                    z[j] = Vector2::new(x[at], x[at + 1]);
                    w[j] = Vector2::new(x[at + 2], x[at + 3]);
                }
                r.set_wake_filters(&mo, &z, &w, &mut dz, &mut dw);
                for j in 0..self.elements {
                    let at = wake + 4 * (k * self.elements + j);
                    dx.rows_mut(at, 4)
                        .copy_from_slice(&[dz[j].x, dz[j].y, dw[j].x, dw[j].y]);
                }
            }
        }
        sim.m.rotor_loads_now = None;
        sim.x.previous_rotor_loads = None;
        sim.x.wake_clock = 0.0;
        // The body.
        let loads = sim.total_loads(t, &body);
        let (dv, dw_body) =
            rigid_body::accelerations(&rigid_body::derivative(&body, &sim.m.mass, &loads));
        let (roll, pitch) = (x[3], x[4]);
        let (p, q, r) = (body.rate.x, body.rate.y, body.rate.z);
        let (sr, cr) = roll.sin_cos();
        let turn = q * sr + r * cr;
        let earth_acceleration = attitude * (dv + body.rate.cross(&body.velocity));
        let body_rates = [
            x[6],
            x[7],
            x[8],
            p + turn * pitch.tan(),
            q * cr - r * sr,
            turn / pitch.cos(),
            earth_acceleration.x,
            earth_acceleration.y,
            earth_acceleration.z,
            dw_body.x,
            dw_body.y,
            dw_body.z,
        ];
        dx.rows_mut(0, 12).copy_from_slice(&body_rates);
        // The cable's free nodes.
        let mut acc = vec![Vector3::zeros(); m + 2];
        let flow = sim.flow.clone();
        sim.cable.accelerations(&flow, t, &mut acc);
        for i in 1..=m {
            for a in 0..3 {
                dx[cable + 3 * (i - 1) + a] = vel[i][a];
                dx[cable + 3 * m + 3 * (i - 1) + a] = acc[i][a];
            }
        }
        // The spins and the generators' lag.
        let rotor_loads = sim.rotor_loads(t, &body);
        for k in 0..2 {
            let (spin_rate, torque_rate) = sim.rotors[k].spin_rates(rotor_loads[k].hydro_torque);
            dx[spin + k] = spin_rate;
            if self.lag {
                dx[lag + k] = torque_rate;
            }
        }
        sim.m.rotor_loads_now = Some(rotor_loads);
        Ok((sim, dx))
    }

    /// ẋ and the outputs at state `x` with inputs `u`.
    pub fn evaluate(&self, x: &[f64], u: &[f64]) -> Result<(DVector<f64>, Outputs), String> {
        let (sim, dx) = self.place(x, u)?;
        Ok((dx, sim.outputs()))
    }

    /// The linear model with the outputs `outputs` picks from the model's outputs, by central
    /// differences with steps scaled per kind of variable (one-sided for an input at a bound).
    pub fn linearize<F>(&self, outputs: F) -> Result<LinearModel, String>
    where
        F: Fn(&Outputs) -> Vec<f64>,
    {
        let (x0, u0) = (self.x0.as_slice(), self.u0.as_slice());
        let (residual, o0) = self.evaluate(x0, u0)?;
        let y0 = outputs(&o0);
        let (n, m, p) = (x0.len(), u0.len(), y0.len());
        let column = |x: &[f64], u: &[f64]| -> Result<(DVector<f64>, DVector<f64>), String> {
            let (dx, o) = self.evaluate(x, u)?;
            Ok((dx, DVector::from_vec(outputs(&o))))
        };
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(p, n);
        for j in 0..n {
            let h = self.steps[j];
            let (mut up, mut down) = (x0.to_vec(), x0.to_vec());
            up[j] += h;
            down[j] -= h;
            let (fu, yu) = column(&up, u0)?;
            let (fd, yd) = column(&down, u0)?;
            a.set_column(j, &((fu - fd) / (2.0 * h)));
            c.set_column(j, &((yu - yd) / (2.0 * h)));
        }
        let mut b = DMatrix::zeros(n, m);
        let mut d = DMatrix::zeros(p, m);
        let y0 = DVector::from_vec(y0);
        for j in 0..m {
            let h = input_step(j, u0[j]);
            let (mut up, mut down) = (u0.to_vec(), u0.to_vec());
            up[j] += h;
            down[j] -= h;
            let (fu, yu, fd, yd, span) = match (column(x0, &up), column(x0, &down)) {
                (Ok((fu, yu)), Ok((fd, yd))) => (fu, yu, fd, yd, 2.0 * h),
                (Ok((fu, yu)), Err(_)) => (fu, yu, residual.clone(), y0.clone(), h),
                (Err(_), Ok((fd, yd))) => (residual.clone(), y0.clone(), fd, yd, h),
                (Err(e), Err(_)) => return Err(e),
            };
            b.set_column(j, &((fu - fd) / span));
            d.set_column(j, &((yu - yd) / span));
        }
        Ok(LinearModel {
            states: self.states.clone(),
            inputs: INPUTS.iter().map(|s| s.to_string()).collect(),
            x0: self.x0.clone(),
            u0: self.u0.clone(),
            a,
            b,
            c,
            d,
            residual,
        })
    }
}

/// The finite-difference step of input `j` at `value`.
fn input_step(j: usize, value: f64) -> f64 {
    match INPUTS[j] {
        "flow_speed" => STEP_LENGTH,
        "fill_fore" | "fill_aft" => STEP_FILL,
        "generator_torque_1" | "generator_torque_2" => (STEP_TORQUE * value.abs()).max(1.0),
        _ => STEP_ANGLE,
    }
}

fn inputs_vector(i: &Inputs) -> DVector<f64> {
    DVector::from_vec(vec![
        i.flow_speed,
        i.fill_fore,
        i.fill_aft,
        i.generator_torque_1,
        i.generator_torque_2,
        i.blade_pitch_1,
        i.blade_pitch_2,
    ])
}

fn set_inputs(i: &mut Inputs, u: &[f64]) {
    i.flow_speed = u[0];
    i.fill_fore = u[1];
    i.fill_aft = u[2];
    i.generator_torque_1 = u[3];
    i.generator_torque_2 = u[4];
    i.blade_pitch_1 = u[5];
    i.blade_pitch_2 = u[6];
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Parameters;
    use nalgebra::UnitQuaternion;

    #[test]
    fn the_euler_rates_follow_the_attitude_quaternion() {
        // The body turning at a body-frame rate for a moment moves the Euler angles by the
        // rates the body's derivative uses.
        let (roll, pitch, yaw) = (0.1, -0.3, 0.7);
        let rate = Vector3::new(0.02, -0.05, 0.03);
        let q = frames::attitude(roll, pitch, yaw);
        let dt = 1e-6;
        let turned = q * UnitQuaternion::from_scaled_axis(rate * dt);
        let (r1, p1, y1) = frames::euler_angles(&turned);
        let (sr, cr) = f64::sin_cos(roll);
        let turn = rate.y * sr + rate.z * cr;
        let expected = [
            rate.x + turn * pitch.tan(),
            rate.y * cr - rate.z * sr,
            turn / pitch.cos(),
        ];
        let got = [(r1 - roll) / dt, (p1 - pitch) / dt, (y1 - yaw) / dt];
        for (g, e) in got.iter().zip(expected) {
            assert!((g - e).abs() < 1e-6, "{got:?} against {expected:?}");
        }
    }

    #[test]
    fn what_has_no_steady_operating_point_is_refused() {
        let refused = |p: Parameters| {
            let (sim, _) = Simulation::new(p, Inputs::default(), 0.0).unwrap();
            Linearization::new(&sim).err().unwrap()
        };
        let e = refused(Parameters {
            depth_control: true,
            ..Parameters::default()
        });
        assert!(e.contains("depth_control=false"), "{e}");
        let e = refused(Parameters {
            pump_rate: 0.023,
            ..Parameters::default()
        });
        assert!(e.contains("pump_rate=0"), "{e}");
        let e = refused(Parameters {
            generator_control: GeneratorControl::Rated,
            ..Parameters::default()
        });
        assert!(e.contains("rated control"), "{e}");
    }
}
