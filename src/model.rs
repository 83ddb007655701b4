//! The assembly: joins the physical parts, evaluates their forces and integrates.
//!
//! Data flows one way per derivative evaluation: state → flow field → component forces →
//! sum → derivatives. Nothing here allocates after [`Simulation::new`].

use crate::physics::added_mass;
use crate::physics::cable::{Cable, CableProperties};
use crate::physics::constants::GRAVITY;
use crate::physics::flow::Flow;
use crate::physics::frames;
use crate::physics::hull::Hull;
use crate::physics::integrator::rk4;
use crate::physics::kinematics::BodyMotion;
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
    /// Number of cable segments.
    pub cable_segments: usize,
    /// Unstretched cable length [m].
    pub cable_length: f64,
    /// Depth of the seabed and the anchor [m].
    pub seabed_depth: f64,
    /// Start from the static equilibrium of the moored system rather than at `initial_depth`.
    pub start_at_equilibrium: bool,
    /// Volume rate of each chamber's pump [m³/s]; zero fills instantly.
    pub pump_rate: f64,
}

/// The cable attachment point on the body, body frame [m] (seed Table 1: CAP = [2.72, 0, 2]).
pub const CABLE_ATTACHMENT: Vector3<f64> = Vector3::new(2.72, 0.0, 2.0);

/// Allowed range of `cable_segments`.
pub const CABLE_SEGMENTS: std::ops::RangeInclusive<usize> = 4..=200;

/// Held constant over each communication step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    pub flow_speed: f64,
    /// Commanded fill fractions; the pumps move the actual fills towards them.
    pub fill_fore: f64,
    pub fill_aft: f64,
}

/// Points along the cable reported as outputs: every tenth of its unstretched length.
pub const CABLE_SHAPE_POINTS: usize = 11;

#[derive(Clone, Debug, PartialEq)]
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
    /// Angular velocity of the body about its own x, y, z axes [rad/s].
    pub roll_rate: f64,
    pub pitch_rate: f64,
    pub yaw_rate: f64,
    /// Fill fractions the chambers actually hold.
    pub fill_fore_actual: f64,
    pub fill_aft_actual: f64,
    /// Magnitude of the cable's force on the body [N].
    pub cable_tension_top: f64,
    /// Tension of the cable's anchor segment [N].
    pub cable_tension_anchor: f64,
    /// Elevation of the cable's top segment above the horizontal, rising towards the body [rad].
    pub cable_angle_top: f64,
    /// Horizontal distance of the body origin from the anchor [m].
    pub anchor_distance: f64,
    /// Earth-frame points of the cable at fractions 0, 0.1, …, 1 of its length from the anchor.
    pub cable_shape: [Vector3<f64>; CABLE_SHAPE_POINTS],
}

/// Switches for tests that isolate one effect; the FMU always runs with everything on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Options {
    pub hull_drag: bool,
    /// The cable acts on the body and moves; off, the body is free.
    pub mooring: bool,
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
    cable: Cable,
    flow: Flow,
    /// Actual fore and aft fill fractions.
    fills: [f64; 2],
    mass: MassProperties,
}

impl Simulation {
    /// A moored turbine at time `start`: in static equilibrium for the start inputs, or at rest
    /// at `initial_depth`, level and facing the current, with the cable in its static shape.
    /// When no equilibrium is found for the requested start, the second form is used and the
    /// reason comes back as a warning next to the simulation.
    pub fn new(
        parameters: Parameters,
        inputs: Inputs,
        start: f64,
    ) -> Result<(Self, Option<String>), String> {
        validate(&parameters)?;
        let dry = DryBody::baseline();
        let tank = BallastTank::baseline();
        let fills = [inputs.fill_fore, inputs.fill_aft];
        let geometry = Hull::geometry();
        let added_mass = added_mass::hull_added_mass(&geometry);
        let mass = MassProperties::new(&dry, &tank, fills[0], fills[1], &added_mass);
        let anchor = Vector3::new(0.0, 0.0, parameters.seabed_depth);
        let body = BodyState {
            position: Vector3::new(
                crate::equilibrium::first_guess_x(
                    parameters.cable_length,
                    parameters.seabed_depth,
                    parameters.initial_depth,
                ),
                0.0,
                parameters.initial_depth,
            ),
            attitude: frames::attitude(0.0, 0.0, 0.0),
            velocity: Vector3::zeros(),
            rate: Vector3::zeros(),
        };
        let top = body.position + body.attitude * CABLE_ATTACHMENT;
        let props = CableProperties::baseline(parameters.cable_length);
        let n = parameters.cable_segments;
        let nodes = Cable::catenary_shape(&props, &anchor, &top, n)
            .unwrap_or_else(|| straight_line(&anchor, &top, n));
        let cable = Cable::new(props, &nodes, parameters.seabed_depth);
        let mut sim = Simulation {
            flow: Flow {
                speed: inputs.flow_speed,
            },
            parameters,
            inputs,
            options: Options {
                hull_drag: true,
                mooring: true,
            },
            time: start,
            state: body.to_vector(),
            dry,
            tank,
            hull: Hull::baseline(),
            cable,
            fills,
            mass,
        };
        let warning = if sim.parameters.start_at_equilibrium {
            crate::equilibrium::settle(&mut sim, true).err().map(|why| {
                format!("{why}; starting at initial_depth, level, with the cable in its static shape instead")
            })
        } else {
            None
        };
        if warning.is_some() || !sim.parameters.start_at_equilibrium {
            sim.set_body(&body);
            crate::equilibrium::settle(&mut sim, false)?;
        }
        Ok((sim, warning))
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn body(&self) -> BodyState {
        BodyState::from_vector(&self.state)
    }

    pub fn set_body(&mut self, body: &BodyState) {
        self.state = body.to_vector();
    }

    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    pub fn cable(&self) -> &Cable {
        &self.cable
    }

    pub fn cable_mut(&mut self) -> &mut Cable {
        &mut self.cable
    }

    pub fn flow(&self) -> &Flow {
        &self.flow
    }

    /// Earth-frame position and velocity of the cable attachment point.
    pub fn attachment(body: &BodyState) -> (Vector3<f64>, Vector3<f64>) {
        let p = body.position + body.attitude * CABLE_ATTACHMENT;
        let v = body.attitude * (body.velocity + body.rate.cross(&CABLE_ATTACHMENT));
        (p, v)
    }

    pub fn set_options(&mut self, options: Options) {
        self.options = options;
    }

    /// New inputs, in force from now on. The caller has checked their ranges.
    pub fn set_inputs(&mut self, inputs: Inputs) {
        self.flow.speed = inputs.flow_speed;
        self.inputs = inputs;
        if self.parameters.pump_rate <= 0.0 {
            self.pump(0.0);
        }
    }

    /// Moves the actual fills towards the commands over `dt` and updates the mass properties
    /// when they changed.
    fn pump(&mut self, dt: f64) {
        let rate = self.parameters.pump_rate;
        let commands = [self.inputs.fill_fore, self.inputs.fill_aft];
        let fills = [0, 1].map(|k| self.tank.pump(self.fills[k], commands[k], rate, dt));
        if fills != self.fills {
            self.fills = fills;
            self.mass =
                MassProperties::new(&self.dry, &self.tank, fills[0], fills[1], &self.mass.added);
        }
    }

    /// Integrates over `h` in equal sub-steps no longer than `solver_step`, ending exactly at
    /// t + h. Each sub-step advances the body by RK4 with the cable's free nodes held, then the
    /// cable (sub-cycled) with its top moving along the attachment point: a first-order
    /// partitioned coupling, as an OpenFAST glue code couples MoorDyn. A non-finite state is an
    /// error after which the simulation cannot go on.
    pub fn advance(&mut self, h: f64) -> Result<(), String> {
        let n = (h / self.parameters.solver_step * (1.0 - 1e-12))
            .ceil()
            .max(1.0);
        let dt = h / n;
        for i in 0..n as usize {
            let t = self.time + i as f64 * dt;
            self.pump(dt);
            let top_start = Self::attachment(&BodyState::from_vector(&self.state)).0;
            let mut x = rk4(|t, x| self.derivative(t, x), t, &self.state, dt);
            normalise_quaternion(&mut x);
            self.state = x;
            if self.options.mooring {
                let top_end = Self::attachment(&BodyState::from_vector(&x)).0;
                self.cable.advance(dt, &top_start, &top_end, &self.flow, t);
            }
        }
        let finite = self.state.iter().all(|v| v.is_finite())
            && self
                .cable
                .nodes()
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(format!(
                "the state became non-finite between t = {} s and t = {} s",
                self.time,
                self.time + h
            ));
        }
        self.time += h;
        Ok(())
    }

    /// Sum of all loads on the body, body frame, about the origin.
    pub fn loads(&self, t: f64, s: &BodyState) -> Wrench {
        let rot = frames::body_to_earth(&s.attitude);
        let gravity_earth = Vector3::new(0.0, 0.0, self.mass.mass * GRAVITY);
        let mut total = Wrench::at(&self.mass.cg, rot.inverse_transform_vector(&gravity_earth));
        total += self.hull.buoyancy(&s.position, &rot).0;
        if self.options.hull_drag {
            total += self.hull.drag(&BodyMotion {
                position: s.position,
                rot,
                velocity: s.velocity,
                rate: s.rate,
                flow: &self.flow,
                time: t,
            });
        }
        if self.options.mooring {
            let (top, top_vel) = Self::attachment(s);
            let cable = self.cable.top_force(&top, &top_vel, &self.flow, t);
            total += Wrench::at(&CABLE_ATTACHMENT, rot.inverse_transform_vector(&cable));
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
        let (top, top_vel) = Self::attachment(&s);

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
            roll_rate: s.rate.x,
            pitch_rate: s.rate.y,
            yaw_rate: s.rate.z,
            fill_fore_actual: self.fills[0],
            fill_aft_actual: self.fills[1],
            cable_tension_top: self
                .cable
                .top_force(&top, &top_vel, &self.flow, self.time)
                .norm(),
            cable_tension_anchor: self.cable.anchor_tension(),
            cable_angle_top: self.cable.top_angle(),
            anchor_distance: (s.position.xy() - self.cable.nodes()[0].xy()).norm(),
            cable_shape: std::array::from_fn(|k| {
                self.cable
                    .point_at(k as f64 / (CABLE_SHAPE_POINTS - 1) as f64)
            }),
        }
    }
}

fn validate(p: &Parameters) -> Result<(), String> {
    let finite = [
        p.solver_step,
        p.initial_depth,
        p.cable_length,
        p.seabed_depth,
    ];
    if finite.iter().any(|v| !v.is_finite()) {
        return Err(format!("parameters must be finite: {p:?}"));
    }
    if p.solver_step <= 0.0 {
        return Err(format!(
            "solver_step must be positive, got {}",
            p.solver_step
        ));
    }
    if !(p.pump_rate.is_finite() && p.pump_rate >= 0.0) {
        return Err(format!(
            "pump_rate must be finite and not negative, got {}",
            p.pump_rate
        ));
    }
    if !CABLE_SEGMENTS.contains(&p.cable_segments) {
        return Err(format!(
            "cable_segments must lie in {CABLE_SEGMENTS:?}, got {}",
            p.cable_segments
        ));
    }
    if p.initial_depth >= p.seabed_depth {
        return Err(format!(
            "initial_depth {} m must be above the seabed at {} m",
            p.initial_depth, p.seabed_depth
        ));
    }
    let reach = p.seabed_depth - p.initial_depth - CABLE_ATTACHMENT.z;
    if p.cable_length <= reach {
        return Err(format!(
            "cable_length {} m is shorter than the {reach} m from the anchor up to the body at initial_depth",
            p.cable_length
        ));
    }
    Ok(())
}

/// N + 1 evenly spaced points from `a` to `b`.
pub fn straight_line(a: &Vector3<f64>, b: &Vector3<f64>, segments: usize) -> Vec<Vector3<f64>> {
    (0..=segments)
        .map(|i| a + (b - a) * (i as f64 / segments as f64))
        .collect()
}

fn normalise_quaternion(x: &mut BodyVector) {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(x[3], x[4], x[5], x[6]));
    x[3] = q.w;
    x[4] = q.i;
    x[5] = q.j;
    x[6] = q.k;
}
