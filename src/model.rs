//! The assembly: joins the physical parts, evaluates their forces and integrates.
//!
//! Data flows one way per derivative evaluation: state → flow field → component forces →
//! sum → derivatives. Nothing here allocates after [`Simulation::new`].

use crate::physics::constants::GRAVITY;
use crate::physics::flow::Flow;
use crate::physics::frames;
use crate::physics::hull::Hull;
use crate::physics::integrator::rk4;
use crate::physics::mass::{DryBody, MassProperties};
use crate::physics::rigid_body::{self, BodyState, BodyVector};
use crate::physics::tank::BallastTank;
use crate::physics::wrench::Wrench;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Set before the run starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Parameters {
    /// Start depth of the body origin [m], positive down.
    pub initial_depth: f64,
    /// Longest internal integration step [s].
    pub solver_step: f64,
}

/// Held constant over each communication step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    pub flow_speed: f64,
    pub fill_fore: f64,
    pub fill_aft: f64,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    pub depth: f64,
    pub x: f64,
    pub y: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub velocity_x: f64,
    pub velocity_y: f64,
    pub depth_rate: f64,
    pub net_buoyancy: f64,
}

/// Switches for tests that isolate one effect; the FMU always runs with everything on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Options {
    pub hull_drag: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    parameters: Parameters,
    inputs: Inputs,
    options: Options,
    time: f64,
    state: BodyVector,
    dry: DryBody,
    tank: BallastTank,
    hull: Hull,
    flow: Flow,
    mass: MassProperties,
}

impl Simulation {
    /// A turbine at rest at `initial_depth`, level and facing the current, at time `start`.
    pub fn new(parameters: Parameters, inputs: Inputs, start: f64) -> Result<Self, String> {
        if !(parameters.solver_step.is_finite() && parameters.solver_step > 0.0) {
            return Err(format!(
                "solver_step must be positive and finite, got {}",
                parameters.solver_step
            ));
        }
        if !parameters.initial_depth.is_finite() {
            return Err(format!(
                "initial_depth must be finite, got {}",
                parameters.initial_depth
            ));
        }
        let dry = DryBody::baseline();
        let tank = BallastTank::baseline();
        let mass = MassProperties::new(&dry, &tank, inputs.fill_fore, inputs.fill_aft);
        let body = BodyState {
            position: Vector3::new(0.0, 0.0, parameters.initial_depth),
            attitude: frames::attitude(0.0, 0.0, 0.0),
            velocity: Vector3::zeros(),
            rate: Vector3::zeros(),
        };
        Ok(Simulation {
            flow: Flow {
                speed: inputs.flow_speed,
            },
            parameters,
            inputs,
            options: Options { hull_drag: true },
            time: start,
            state: body.to_vector(),
            dry,
            tank,
            hull: Hull::baseline(),
            mass,
        })
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }

    pub fn mass(&self) -> &MassProperties {
        &self.mass
    }

    pub fn hull(&self) -> &Hull {
        &self.hull
    }

    pub fn body(&self) -> BodyState {
        BodyState::from_vector(&self.state)
    }

    pub fn set_body(&mut self, body: &BodyState) {
        self.state = body.to_vector();
    }

    pub fn set_options(&mut self, options: Options) {
        self.options = options;
    }

    /// New inputs, in force from now on. The caller has checked their ranges.
    pub fn set_inputs(&mut self, inputs: Inputs) {
        if inputs.fill_fore != self.inputs.fill_fore || inputs.fill_aft != self.inputs.fill_aft {
            self.mass =
                MassProperties::new(&self.dry, &self.tank, inputs.fill_fore, inputs.fill_aft);
        }
        self.flow.speed = inputs.flow_speed;
        self.inputs = inputs;
    }

    /// Integrates over `h` in equal RK4 sub-steps no longer than `solver_step`, ending exactly
    /// at t + h. On a non-finite state the simulation is left as it was and an error returned.
    pub fn advance(&mut self, h: f64) -> Result<(), String> {
        let n = (h / self.parameters.solver_step * (1.0 - 1e-12))
            .ceil()
            .max(1.0);
        let dt = h / n;
        let mut x = self.state;
        for i in 0..n as usize {
            let t = self.time + i as f64 * dt;
            x = rk4(|t, x| self.derivative(t, x), t, &x, dt);
            normalise_quaternion(&mut x);
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "the state became non-finite between t = {} s and t = {} s",
                self.time,
                self.time + h
            ));
        }
        self.state = x;
        self.time += h;
        Ok(())
    }

    /// Sum of all loads on the body, body frame, about the origin.
    fn loads(&self, t: f64, s: &BodyState) -> Wrench {
        let rot = frames::body_to_earth(&s.attitude);
        let gravity_earth = Vector3::new(0.0, 0.0, self.mass.mass * GRAVITY);
        let mut total = Wrench::at(&self.mass.cg, rot.inverse_transform_vector(&gravity_earth));
        total += self.hull.buoyancy(&s.position, &rot).0;
        if self.options.hull_drag {
            total += self
                .hull
                .drag(&s.position, &rot, &s.velocity, &s.rate, &self.flow, t);
        }
        total
    }

    fn derivative(&self, t: f64, x: &BodyVector) -> BodyVector {
        let s = BodyState::from_vector(x);
        rigid_body::derivative(&s, &self.mass, &self.loads(t, &s))
    }

    /// Buoyancy minus weight [N], positive up.
    pub fn net_buoyancy(&self) -> f64 {
        let s = self.body();
        let rot = frames::body_to_earth(&s.attitude);
        self.hull.buoyancy(&s.position, &rot).1 - self.mass.mass * GRAVITY
    }

    /// Kinetic plus potential energy of the fully submerged body [J] (potential of weight and
    /// buoyancy with depth positive down; valid while no strip breaches the surface).
    pub fn energy(&self) -> f64 {
        let s = self.body();
        let nu = nalgebra::Vector6::new(
            s.velocity.x,
            s.velocity.y,
            s.velocity.z,
            s.rate.x,
            s.rate.y,
            s.rate.z,
        );
        let kinetic = 0.5 * nu.dot(&(self.mass.matrix * nu));
        let cg_depth = s.position.z + (s.attitude * self.mass.cg).z;
        let buoyancy = self
            .hull
            .buoyancy(&s.position, &frames::body_to_earth(&s.attitude))
            .1;
        kinetic - self.mass.mass * GRAVITY * cg_depth + buoyancy * s.position.z
    }

    pub fn outputs(&self) -> Outputs {
        let s = self.body();
        let (roll, pitch, yaw) = frames::euler_angles(&s.attitude);
        let v = s.earth_velocity();
        Outputs {
            depth: s.position.z,
            x: s.position.x,
            y: s.position.y,
            roll,
            pitch,
            yaw,
            velocity_x: v.x,
            velocity_y: v.y,
            depth_rate: v.z,
            net_buoyancy: self.net_buoyancy(),
        }
    }
}

fn normalise_quaternion(x: &mut BodyVector) {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(x[3], x[4], x[5], x[6]));
    x[3] = q.w;
    x[4] = q.i;
    x[5] = q.j;
    x[6] = q.k;
}
