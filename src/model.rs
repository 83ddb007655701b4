//! The assembly: joins the physical parts, evaluates their forces and integrates.
//!
//! Data flows one way per derivative evaluation: state → flow field → component forces →
//! sum → derivatives. Nothing here allocates after [`Simulation::new`].

use crate::physics::body::added_mass;
use crate::physics::body::frames;
use crate::physics::body::hull::{
    Hull, NACELLE_Y, TANK_DIAMETER, WING_CHORD, WING_SPAN, WING_THICKNESS,
};
use crate::physics::body::kinematics::BodyMotion;
use crate::physics::body::mass::{DryBody, MassProperties};
use crate::physics::body::rigid_body::{self, gyroscopic_moment, BodyState, BodyVector};
use crate::physics::body::tank::BallastTank;
use crate::physics::body::wrench::Wrench;
use crate::physics::constants::GRAVITY;
use crate::physics::controller::DepthController;
use crate::physics::flow::turbulence::TurbulenceSpec;
use crate::physics::flow::Flow;
use crate::physics::integrator::rk4;
use crate::physics::mooring::cable::{Cable, CableProperties};
use crate::physics::polar::Polar;
use crate::physics::rotor::blade::BladeElement;
use crate::physics::rotor::fau_20m::{self, FAU_ROTOR, TIP_RADIUS};
use crate::physics::rotor::{torque_gain, Rotor, RotorLoads};
use crate::physics::wing::{Wing, WingLoads};
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Set before the run starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Parameters {
    /// Start depth of the body origin [m], positive down.
    pub initial_depth: f64,
    /// Longest internal integration step [s].
    pub solver_step: f64,
    /// Interval of the quasi-steady solutions that drive the dynamic wake [s].
    pub wake_interval: f64,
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
    /// Elements per blade.
    pub blade_elements: usize,
    /// Spin sense of rotor 1 (starboard) and rotor 2 (port): +1 about body +x, −1 about −x.
    pub rotor_senses: [f64; 2],
    /// Fall of the mean current speed per metre of depth [1/s] and the depth where the speed
    /// is `flow_speed` [m].
    pub current_shear: f64,
    pub shear_reference_depth: f64,
    /// FAU three-component turbulence intensity (0 for none) and the seed of its field.
    pub turbulence_intensity: f64,
    pub turbulence_seed: u64,
    /// The PI depth controller drives the fills, with its gains on the air fraction.
    pub depth_control: bool,
    pub kp: f64,
    pub ki: f64,
    /// The internal cable moors the body; off, the input `cable_force` does, and the body
    /// starts at (`initial_x`, 0, `initial_depth`) without a static solve.
    pub internal_cable: bool,
    /// Start x of the body origin with the cable external [m].
    pub initial_x: f64,
    /// The generators' torque is the input `generator_torque`, not the K·ω² law.
    pub external_generator: bool,
}

/// The cable attachment point on the body, body frame [m] (seed Table 1: CAP = [2.72, 0, 2]).
pub const CABLE_ATTACHMENT: Vector3<f64> = Vector3::new(2.72, 0.0, 2.0);

/// Allowed range of `cable_segments`.
pub const CABLE_SEGMENTS: std::ops::RangeInclusive<usize> = 4..=200;
/// Allowed range of `blade_elements`.
pub const BLADE_ELEMENTS: std::ops::RangeInclusive<usize> = 5..=40;

/// Flow speed × sub-step below which the rotors' spin stays stable under their held loads [m].
/// The hydrodynamic torque is held over a sub-step, so the spin is integrated explicitly
/// against it, and its rate of decay, ∂Q/∂ω over the inertia, grows with the flow speed.
/// CALIBRATED: with the default rotor and 50/50 fills, a sub-step of dt at a steady speed U
/// stayed stable over 200 s for U·dt up to 0.50 m and diverged, the spin flipping sign every
/// step, from 0.54 m (U = 5, 5.5, 6, 8, 10 m/s; dt 0.05–0.1 s); 0.35 m keeps a 1.5× margin.
/// At the default 1.6 m/s and TI 10 % it allows 0.19 s, so the default 0.1 s is untouched.
pub const HELD_LOAD_REACH: f64 = 0.35;
/// The shortest sub-step [s], `solver_step`'s declared minimum: the accepted ranges of flow
/// speed, shear and turbulence never ask for less (510 m/s at TI 1 gives 0.25 ms); only a corrupt state
/// could, and it would stall the step.
const MIN_SUBSTEP: f64 = 1e-5;

/// Bounds past which the motion counts as diverged ([`Simulation::advance`]). Body speed: this
/// many times the fastest water it meets (at least 10 m/s); the unmoored body drifts with the
/// current at its speed, and no case of `tests/physical_limits.rs` moves it faster than that.
const DIVERGED_SPEEDS: f64 = 10.0;
/// Body rotation rate [rad/s]: a turn in 0.6 s, for a body whose free pitch period is 36 s.
const DIVERGED_BODY_RATE: f64 = 10.0;
/// Rotor tip-speed ratio: the rotor balance searches up to 40; a free-wheeling rotor (no
/// generator torque) settles near its zero-torque ratio, well below.
const DIVERGED_TIP_SPEED_RATIO: f64 = 40.0;

/// Rotor hubs, body frame [m]: on the nacelle axes at the outer ends of the wing (seed §2.1),
/// rotor 1 starboard, rotor 2 port, one metre ahead of the 4 m nacelles' front faces.
/// The seed gives no vertical position: see `HUB_DEPTH`.
pub const HUBS: [Vector3<f64>; 2] = [
    Vector3::new(3.0, NACELLE_Y, HUB_DEPTH),
    Vector3::new(3.0, -NACELLE_Y, HUB_DEPTH),
];
/// Depth of the rotor axes below the body origin [m]. CALIBRATED: the seed gives no vertical
/// position for the rotors (its Fig. 1 is not to scale). The thrust line's depth against the
/// cable's pull at the CAP (2 m below) sets the pitch trim: on the tank axis (0 m) the body
/// trims 15–20° nose up at 50/50 and 1.6 m/s on the bare hull, at the CAP's depth 23° nose
/// down, at 1.28 m level; with the trim volume, 0.57 m puts the static equilibrium of that
/// case level (pitch +0.05°), as the seed's Table 3 has it (0°). The nacelles' hull strips
/// stay on the tank axis, where Table 1's inertia puts them; the shafts sit 0.57 m low inside
/// the 6 m generator rings. See docs/validation.md.
pub const HUB_DEPTH: f64 = 0.57;

/// Held constant over each communication step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    pub flow_speed: f64,
    /// Commanded fill fractions; the pumps move the actual fills towards them.
    pub fill_fore: f64,
    pub fill_aft: f64,
    /// Depth the controller holds [m].
    pub depth_ref: f64,
    /// With the cable external: the force of the mooring on the body at the attachment point,
    /// earth frame [N].
    pub cable_force: Vector3<f64>,
    /// With the generators external: each one's torque on its rotor, positive braking [N m].
    pub generator_torque: [f64; 2],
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
    /// The cable attachment point's position and velocity, earth frame [m, m/s].
    pub cap: Vector3<f64>,
    pub cap_velocity: Vector3<f64>,
    pub wing: WingLoads,
    pub rotors: [RotorOutputs; 2],
    /// Undisturbed current speed at each hub [m/s].
    pub hub_flow_speed: [f64; 2],
    /// The controller's water fill command and its integral [m s].
    pub control_command: f64,
    pub control_integral: f64,
}

/// What an engineer reads off one rotor and its generator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorOutputs {
    /// Electrical power [W].
    pub power: f64,
    pub thrust: f64,
    pub aero_torque: f64,
    pub generator_torque: f64,
    /// Spin rate relative to the body, in the rotor's own sense [rad/s].
    pub speed: f64,
    pub tip_speed_ratio: f64,
    pub cp: f64,
    pub ct: f64,
    pub root_flap: f64,
    pub root_edge: f64,
}

impl RotorOutputs {
    fn new(l: &RotorLoads, speed: f64) -> Self {
        let area = std::f64::consts::PI * TIP_RADIUS * TIP_RADIUS;
        let v = l.inflow;
        let q = 0.5 * crate::physics::constants::WATER_DENSITY * area * v * v;
        let (cp, ct, tsr) = if v > 0.0 {
            (
                l.aero_torque * speed / (q * v),
                l.thrust / q,
                speed * TIP_RADIUS / v,
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        RotorOutputs {
            power: l.electrical_power(speed),
            thrust: l.thrust,
            aero_torque: l.aero_torque,
            generator_torque: l.generator_torque,
            speed,
            tip_speed_ratio: tsr,
            cp,
            ct,
            root_flap: l.root_flap,
            root_edge: l.root_edge,
        }
    }
}

/// Switches for tests that isolate one effect; the FMU always runs with everything on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Options {
    pub hull_drag: bool,
    /// The cable acts on the body and moves; off, the body is free.
    pub mooring: bool,
    pub wing: bool,
    /// The rotors load the body and spin; off, they stand still and carry nothing.
    pub rotors: bool,
}

impl Options {
    pub const ALL: Options = Options {
        hull_drag: true,
        mooring: true,
        wing: true,
        rotors: true,
    };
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
    wing: Wing,
    rotors: [Rotor; 2],
    /// Time since the dynamic wake was last updated [s].
    wake_clock: f64,
    controller: DepthController,
    flow: Flow,
    /// Actual fore and aft fill fractions.
    fills: [f64; 2],
    mass: MassProperties,
    /// The rotors' loads at the start of the previous solver step, for the next step's
    /// extrapolation; none after a start, a flow-speed jump or a change of options.
    previous_rotor_loads: Option<HeldRotorLoads>,
    /// Both rotors' loads at the present state, as the last step left them: the next step
    /// starts from them and the outputs read them. A function of the state, so not stored;
    /// none after anything changes what they depend on.
    #[serde(skip)]
    rotor_loads_now: Option<[RotorLoads; 2]>,
    /// The undisturbed water at the hull's drag points and then the wing's, earth frame,
    /// sampled once per solver step at its middle for all four RK4 stages: the points move
    /// millimetres in a step, and the field's own time step is 0.25 s. Scratch, refilled by
    /// every step.
    #[serde(skip)]
    body_water: Vec<Vector3<f64>>,
}

/// What a solver step holds of the rotors: their summed wrench on the body and each one's
/// hydrodynamic torque, with the step's length.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct HeldRotorLoads {
    wrench: Wrench,
    aero_torque: [f64; 2],
    dt: f64,
}

impl HeldRotorLoads {
    /// The loads extrapolated from `self`, at a step's start, to the middle of that step of
    /// length `dt`, through the previous step's start: second order in the step, where
    /// holding the start's loads over the step is first order (`tests/step_accuracy.rs`).
    fn at_middle(&self, previous: &Option<HeldRotorLoads>, dt: f64) -> HeldRotorLoads {
        let Some(p) = previous else {
            return *self;
        };
        let f = 0.5 * dt / p.dt;
        HeldRotorLoads {
            wrench: self.wrench.extrapolated(&p.wrench, f),
            aero_torque: [0, 1]
                .map(|k| self.aero_torque[k] + f * (self.aero_torque[k] - p.aero_torque[k])),
            dt,
        }
    }
}

fn blade(elements: usize) -> Result<Arc<[BladeElement]>, String> {
    Ok(fau_20m::blade(elements)?.into())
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
        let x = if parameters.internal_cable {
            crate::equilibrium::first_guess_x(
                parameters.cable_length,
                parameters.seabed_depth,
                parameters.initial_depth,
            )
        } else {
            parameters.initial_x
        };
        let body = BodyState {
            position: Vector3::new(x, 0.0, parameters.initial_depth),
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
        let wing = Wing::new(
            Polar::wing()?,
            TANK_DIAMETER / 2.0,
            WING_SPAN,
            WING_CHORD,
            WING_THICKNESS,
        );
        let blade = blade(parameters.blade_elements)?;
        let rotors = [0, 1].map(|k| {
            Rotor::new(
                blade.clone(),
                FAU_ROTOR,
                HUBS[k],
                parameters.rotor_senses[k],
                torque_gain(TIP_RADIUS),
            )
        });
        let controller = DepthController::new(parameters.kp, parameters.ki);
        let mut sim = Simulation {
            flow: Flow::sheared(
                inputs.flow_speed,
                parameters.current_shear,
                parameters.shear_reference_depth,
            ),
            parameters,
            inputs,
            options: Options::ALL,
            time: start,
            state: body.to_vector(),
            dry,
            tank,
            hull: Hull::baseline(),
            cable,
            wing,
            rotors,
            wake_clock: 0.0,
            controller,
            fills,
            mass,
            previous_rotor_loads: None,
            rotor_loads_now: None,
            body_water: Vec::new(),
        };
        sim.body_water = Vec::with_capacity(sim.body_water_points());
        // An external mooring's force is known only from the first step: no static solve, the
        // body starts where it is put, its rotors balanced in the start flow.
        let warning = if !sim.parameters.internal_cable {
            sim.set_body(&body);
            sim.balance_rotors(&body);
            None
        } else if sim.parameters.start_at_equilibrium {
            crate::equilibrium::settle(&mut sim, true).err().map(|why| {
                format!("{why}; starting at initial_depth, level, with the cable in its static shape instead")
            })
        } else {
            None
        };
        if sim.parameters.internal_cable
            && (warning.is_some() || !sim.parameters.start_at_equilibrium)
        {
            sim.set_body(&body);
            crate::equilibrium::settle(&mut sim, false)?;
        }
        let still = sim.start_turbulence()?;
        sim.start_controller();
        sim.apply_generator_inputs();
        let warning = match (warning, still) {
            (Some(a), Some(b)) => Some(format!("{a}; {b}")),
            (a, b) => a.or(b),
        };
        Ok((sim, warning))
    }

    /// The controller takes over from the start fills: its integral starts where, at the
    /// reference depth, its command is their mean. (Matching the command at the start's depth
    /// error instead would, with the seed's tiny Ki, bury that error in the integral for good:
    /// the controller would hold the start depth.) Away from the reference the proportional
    /// part acts at once.
    fn start_controller(&mut self) {
        let error = self.body().position.z - self.inputs.depth_ref;
        let air = 1.0 - 0.5 * (self.fills[0] + self.fills[1]);
        let c = &mut self.controller;
        if self.parameters.depth_control {
            if c.ki > 0.0 {
                c.integral = air / c.ki;
            }
            c.last = c.command(error);
        }
    }

    /// Turbulence joins after the static start, which balances the mean flow: the field is
    /// generated for the mean speed at the start hub depth, centred there and frozen from the
    /// body's start position. Without a mean current at the start there is no speed to advect
    /// it with: the run goes on without turbulence, and the reason comes back as a warning.
    fn start_turbulence(&mut self) -> Result<Option<String>, String> {
        let p = &self.parameters;
        if p.turbulence_intensity <= 0.0 {
            return Ok(None);
        }
        let b = self.body();
        let centre_depth = b.position.z + HUB_DEPTH;
        let mean_speed = self.flow.mean_speed(centre_depth);
        if mean_speed <= 0.0 {
            return Ok(Some(format!(
                "turbulence_intensity {} is ignored: the mean current at the start hub depth is 0, so the frozen field has no speed to be advected with",
                p.turbulence_intensity
            )));
        }
        let spec = TurbulenceSpec {
            intensity: p.turbulence_intensity,
            seed: p.turbulence_seed,
            mean_speed,
            x0: b.position.x,
            centre_depth,
        };
        self.flow.set_turbulence(spec)?;
        Ok(None)
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn body(&self) -> BodyState {
        BodyState::from_vector(&self.state)
    }

    pub fn set_body(&mut self, body: &BodyState) {
        self.state = body.to_vector();
        self.rotor_loads_now = None;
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
        self.previous_rotor_loads = None;
        self.rotor_loads_now = None;
        if !options.rotors {
            for r in &mut self.rotors {
                r.speed = 0.0;
            }
        }
        self.options = options;
    }

    /// New inputs, in force from now on. The caller has checked their ranges.
    pub fn set_inputs(&mut self, inputs: Inputs) {
        // The rotors' loads jump with the current: no trend to extrapolate across.
        if inputs.flow_speed != self.inputs.flow_speed {
            self.previous_rotor_loads = None;
            self.rotor_loads_now = None;
        }
        self.flow.speed = inputs.flow_speed;
        self.inputs = inputs;
        if self.parameters.pump_rate <= 0.0 {
            self.pump(0.0);
        }
        self.apply_generator_inputs();
    }

    /// With the generators external, their torque is the input from the moment it is set:
    /// the generator torque, its reaction on the body and the power follow it at once (the
    /// model description declares them as depending on it).
    fn apply_generator_inputs(&mut self) {
        if !self.parameters.external_generator {
            return;
        }
        let torques = self.inputs.generator_torque;
        if self
            .rotors
            .iter()
            .zip(torques)
            .any(|(r, g)| r.generator_torque != g)
        {
            for (r, g) in self.rotors.iter_mut().zip(torques) {
                r.generator_torque = g;
            }
            self.rotor_loads_now = None;
        }
    }

    /// Moves the actual fills towards the commands over `dt` and updates the mass properties
    /// when they changed.
    fn pump(&mut self, dt: f64) {
        let rate = self.parameters.pump_rate;
        let commands = if self.parameters.depth_control {
            let error = self.state[2] - self.inputs.depth_ref;
            [self.controller.update(error, dt); 2]
        } else {
            [self.inputs.fill_fore, self.inputs.fill_aft]
        };
        let fills = [0, 1].map(|k| self.tank.pump(self.fills[k], commands[k], rate, dt));
        if fills != self.fills {
            self.fills = fills;
            self.mass =
                MassProperties::new(&self.dry, &self.tank, fills[0], fills[1], &self.mass.added);
        }
    }

    /// The longest sub-step: `solver_step`, shortened in fast flow to keep the rotors' spin
    /// stable under their held loads (see [`HELD_LOAD_REACH`]). The flow is its mean at the
    /// body's depth raised by three standard deviations of the turbulence's u-component.
    fn substep_limit(&self) -> f64 {
        let sigma_u = self.parameters.turbulence_intensity / 3f64.sqrt();
        let speed = self.flow.mean_speed(self.state[2]) * (1.0 + 3.0 * sigma_u);
        self.parameters.solver_step.min(HELD_LOAD_REACH / speed)
    }

    /// Integrates over `h` in equal sub-steps no longer than `solver_step`, ending exactly at
    /// t + h. Each sub-step advances the body by RK4 with the cable's free nodes carried along
    /// their velocities, then the cable (sub-cycled) with its top moving along the attachment
    /// point: a partitioned coupling, as an OpenFAST glue code couples MoorDyn. At the step's
    /// end the dynamic wake takes its quasi-steady update when `wake_interval` has passed, and
    /// the rotors' loads are evaluated for the next step and the outputs. A non-finite state is
    /// an error after which the simulation cannot go on.
    pub fn advance(&mut self, h: f64) -> Result<(), String> {
        let limit = self.substep_limit();
        if !(limit >= MIN_SUBSTEP) {
            return Err(format!(
                "a sub-step of {limit:.3e} s (the flow the body meets is {:.3e} m/s) is below the {MIN_SUBSTEP} s of the shortest solver_step",
                self.flow.mean_speed(self.state[2])
            ));
        }
        let n = (h / limit * (1.0 - 1e-12)).ceil().max(1.0);
        let dt = h / n;
        for i in 0..n as usize {
            let t = self.time + i as f64 * dt;
            self.pump(dt);
            // The last sub-step ends at exactly t + h, where the next call starts.
            let end = if i + 1 == n as usize {
                self.time + h
            } else {
                self.time + (i + 1) as f64 * dt
            };
            let start = BodyState::from_vector(&self.state);
            let top_start = Self::attachment(&start).0;
            // The rotors' loads are held over the step at their value extrapolated to its
            // middle: they change with the induction state and the spin, both integrated
            // below, and their iteration-free evaluation is still the dearest force model.
            let now = match self.rotor_loads_now.take() {
                Some(l) => l,
                None => self.rotor_loads(t, &start),
            };
            let mut wrench = now[0].wrench;
            wrench += now[1].wrench;
            let now = HeldRotorLoads {
                wrench,
                aero_torque: [now[0].aero_torque, now[1].aero_torque],
                dt,
            };
            let held = now.at_middle(&self.previous_rotor_loads, dt);
            self.previous_rotor_loads = Some(now);
            let spins = [self.rotors[0].spin(), self.rotors[1].spin()];
            self.hold_body_water(t + 0.5 * dt, &start);
            let mut x = rk4(
                |stage, x| {
                    let s = BodyState::from_vector(x);
                    let mut w = self.body_loads(stage, &s, stage - t, Some(&self.body_water));
                    w += held.wrench;
                    w.moment += gyroscopic_moment(&s.rate, &spins);
                    rigid_body::derivative(&s, &self.mass, &w)
                },
                t,
                &self.state,
                dt,
            );
            normalise_quaternion(&mut x);
            self.state = x;
            if self.options.rotors {
                let external = self.parameters.external_generator;
                for ((r, q), g) in self
                    .rotors
                    .iter_mut()
                    .zip(held.aero_torque)
                    .zip(self.inputs.generator_torque)
                {
                    if external {
                        r.advance_spin_driven(dt, q, g);
                    } else {
                        r.advance_spin(dt, q);
                    }
                }
            }
            if self.options.mooring && self.parameters.internal_cable {
                let top_end = Self::attachment(&BodyState::from_vector(&x)).0;
                self.cable.advance(dt, &top_start, &top_end, &self.flow, t);
            }
            let body = BodyState::from_vector(&self.state);
            self.wake_clock += dt;
            if self.wake_clock >= self.parameters.wake_interval * (1.0 - 1e-9)
                && self.options.rotors
            {
                let motion = motion(&self.flow, end, &body);
                for r in &mut self.rotors {
                    r.update_wake(&motion, self.wake_clock);
                }
                self.wake_clock = 0.0;
            }
            self.rotor_loads_now = Some(self.rotor_loads(end, &body));
        }
        let finite = self.state.iter().all(|v| v.is_finite())
            && self.rotors.iter().all(|r| r.spin().speed.is_finite())
            && self
                .cable
                .nodes()
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(format!(
                "the state became non-finite between t = {} s and t = {} s (solver sub-step {:.4} s)",
                self.time,
                self.time + h,
                h / n
            ));
        }
        self.check_bounded(self.time + h, h / n)?;
        let lowest = self.lowest_point();
        if lowest > self.parameters.seabed_depth {
            return Err(format!(
                "the turbine reached the seabed between t = {} s and t = {} s (its lowest point at {lowest:.2} m, the seabed at {} m): contact of the body with the seabed is not modelled",
                self.time,
                self.time + h,
                self.parameters.seabed_depth
            ));
        }
        self.time += h;
        Ok(())
    }

    /// Motion far beyond anything the flow, the buoyancy or the rotors can drive is a diverged
    /// solution, not physics: stopped here, with what diverged, before it reads as a position.
    fn check_bounded(&self, t: f64, dt: f64) -> Result<(), String> {
        let body = self.body();
        // The fastest water the body meets, or the largest flow_speed the interface takes.
        let flow = self.flow.mean_speed(body.position.z).max(10.0);
        let limits = [
            (
                "body speed",
                body.velocity.norm(),
                DIVERGED_SPEEDS * flow,
                "m/s",
            ),
            (
                "body rotation rate",
                body.rate.norm(),
                DIVERGED_BODY_RATE,
                "rad/s",
            ),
            (
                "rotor 1 speed",
                self.rotors[0].spin().speed.abs(),
                DIVERGED_TIP_SPEED_RATIO * flow / TIP_RADIUS,
                "rad/s",
            ),
            (
                "rotor 2 speed",
                self.rotors[1].spin().speed.abs(),
                DIVERGED_TIP_SPEED_RATIO * flow / TIP_RADIUS,
                "rad/s",
            ),
        ];
        for (what, value, limit, unit) in limits {
            if value > limit {
                return Err(format!(
                    "the solution diverged by t = {t} s: the {what} reached {value:.3e} {unit}, beyond the {limit:.3e} {unit} no flow of at most {flow} m/s can drive; the solver sub-step was {dt:.4} s, try a shorter solver_step"
                ));
            }
        }
        Ok(())
    }

    /// Depth of the body's lowest point [m]: the hull strips' bottoms and the rotor discs' rims.
    pub fn lowest_point(&self) -> f64 {
        let s = self.body();
        let rot = frames::body_to_earth(&s.attitude);
        let hull = self
            .hull
            .strips
            .iter()
            .map(|st| s.position.z + (rot * st.centre).z + 0.5 * st.height)
            .fold(f64::MIN, f64::max);
        // A disc of radius R about the shaft a reaches R·√(1 − a_z²) below its hub.
        let a_z = (rot * Vector3::x()).z;
        let rim = TIP_RADIUS * (1.0 - a_z * a_z).max(0.0).sqrt();
        HUBS.iter()
            .map(|h| s.position.z + (rot * h).z + rim)
            .fold(hull, f64::max)
    }

    /// Both rotors' loads at body state `s` with their present spin and induction.
    pub fn rotor_loads(&self, t: f64, s: &BodyState) -> [RotorLoads; 2] {
        if !self.options.rotors {
            return [RotorLoads::default(); 2];
        }
        let motion = motion(&self.flow, t, s);
        [self.rotors[0].loads(&motion), self.rotors[1].loads(&motion)]
    }

    pub fn rotors(&self) -> &[Rotor; 2] {
        &self.rotors
    }

    /// Every load on the body with the rotors included: what the static start balances.
    pub fn total_loads(&self, t: f64, s: &BodyState) -> Wrench {
        let mut w = self.loads(t, s);
        for l in self.rotor_loads(t, s) {
            w += l.wrench;
        }
        let spins = [self.rotors[0].spin(), self.rotors[1].spin()];
        w.moment += gyroscopic_moment(&s.rate, &spins);
        w
    }

    /// Sets each rotor at body state `s` to the spin where its hydrodynamic torque meets the
    /// generator's, with the wake settled: a rotor that has run long in this state.
    pub fn balance_rotors(&mut self, s: &BodyState) {
        self.previous_rotor_loads = None;
        self.rotor_loads_now = None;
        let motion = motion(&self.flow, self.time, s);
        for r in &mut self.rotors {
            r.balance(&motion);
        }
        self.wake_clock = 0.0;
    }

    /// Puts back the constant tables an FMU state does not carry, checking that the stored
    /// state fits them.
    pub fn restore_tables(&mut self) -> Result<(), String> {
        validate(&self.parameters)?;
        self.body_water = Vec::with_capacity(self.body_water_points());
        let blade = blade(self.parameters.blade_elements)?;
        for r in &mut self.rotors {
            r.attach_blade(blade.clone())?;
        }
        self.flow.restore_turbulence()
    }

    /// Loads on the body without the rotors, body frame, about the origin.
    pub fn loads(&self, t: f64, s: &BodyState) -> Wrench {
        self.body_loads(t, s, 0.0, None)
    }

    fn body_water_points(&self) -> usize {
        self.hull.drag_points().count() + self.wing.points().len()
    }

    /// Samples the water at the hull's drag points and the wing's, at body state `s` and time
    /// `t`, into `body_water`.
    fn hold_body_water(&mut self, t: f64, s: &BodyState) {
        let m = motion(&self.flow, t, s);
        self.body_water.clear();
        let points = self.hull.drag_points().chain(self.wing.points());
        self.body_water.extend(points.map(|c| m.water(c)));
    }

    /// [`Simulation::loads`] `cable_ahead` seconds after the cable's free nodes were advanced,
    /// with the hull and the wing in `held_water` (in `hold_body_water`'s order) if given.
    fn body_loads(
        &self,
        t: f64,
        s: &BodyState,
        cable_ahead: f64,
        held_water: Option<&[Vector3<f64>]>,
    ) -> Wrench {
        let rot = frames::body_to_earth(&s.attitude);
        let gravity_earth = Vector3::new(0.0, 0.0, self.mass.mass * GRAVITY);
        let mut total = Wrench::at(&self.mass.cg, rot.inverse_transform_vector(&gravity_earth));
        total += self.hull.buoyancy(&s.position, &rot).0;
        let motion = motion(&self.flow, t, s);
        let hull_points = held_water.map_or(0, |w| w.len() - self.wing.points().len());
        if self.options.hull_drag {
            total += self.hull.drag(&BodyMotion {
                held_water: held_water.map(|w| &w[..hull_points]),
                ..motion
            });
        }
        if self.options.wing {
            let wing = BodyMotion {
                held_water: held_water.map(|w| &w[hull_points..]),
                ..motion
            };
            total += self.wing.loads(&wing).wrench;
        }
        if self.options.mooring {
            let (top, top_vel) = Self::attachment(s);
            let cable = self.cable_force(&top, &top_vel, cable_ahead, t);
            total += Wrench::at(&CABLE_ATTACHMENT, rot.inverse_transform_vector(&cable));
        }
        total
    }

    /// The mooring's force on the body at the attachment point `top` moving at `top_vel`,
    /// earth frame: the internal cable's, `cable_ahead` seconds after its free nodes were
    /// advanced, or the input's.
    fn cable_force(
        &self,
        top: &Vector3<f64>,
        top_vel: &Vector3<f64>,
        cable_ahead: f64,
        t: f64,
    ) -> Vector3<f64> {
        if self.parameters.internal_cable {
            self.cable
                .top_force(top, top_vel, cable_ahead, &self.flow, t)
        } else {
            self.inputs.cable_force
        }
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
        let internal = self.parameters.internal_cable;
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
            cable_tension_top: self.cable_force(&top, &top_vel, 0.0, self.time).norm(),
            // Without the internal cable only its top force is known: the shape and the
            // anchor's tension read 0.
            cable_tension_anchor: if internal {
                self.cable.anchor_tension()
            } else {
                0.0
            },
            cable_angle_top: if internal {
                self.cable.top_angle()
            } else {
                let f = self.inputs.cable_force;
                f.z.atan2(f.xy().norm())
            },
            anchor_distance: s.position.xy().norm(),
            cable_shape: std::array::from_fn(|k| {
                if internal {
                    self.cable
                        .point_at(k as f64 / (CABLE_SHAPE_POINTS - 1) as f64)
                } else {
                    Vector3::zeros()
                }
            }),
            cap: top,
            cap_velocity: top_vel,
            wing: if self.options.wing {
                self.wing.loads(&motion(&self.flow, self.time, &s))
            } else {
                WingLoads::default()
            },
            rotors: {
                let l = self
                    .rotor_loads_now
                    .unwrap_or_else(|| self.rotor_loads(self.time, &s));
                [0, 1].map(|k| RotorOutputs::new(&l[k], self.rotors[k].speed))
            },
            control_command: if self.parameters.depth_control {
                self.controller.last
            } else {
                0.5 * (self.inputs.fill_fore + self.inputs.fill_aft)
            },
            control_integral: self.controller.integral,
            hub_flow_speed: HUBS.map(|h| {
                let p = s.position + s.attitude * h;
                self.flow.velocity(&p, self.time).norm()
            }),
        }
    }
}

fn validate(p: &Parameters) -> Result<(), String> {
    if !(p.turbulence_intensity.is_finite() && (0.0..=1.0).contains(&p.turbulence_intensity)) {
        return Err(format!(
            "turbulence_intensity must lie in [0, 1], got {}",
            p.turbulence_intensity
        ));
    }
    let finite = [
        p.current_shear,
        p.shear_reference_depth,
        p.solver_step,
        p.wake_interval,
        p.initial_depth,
        p.initial_x,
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
    if p.wake_interval <= 0.0 {
        return Err(format!(
            "wake_interval must be positive, got {}",
            p.wake_interval
        ));
    }
    if !(p.pump_rate.is_finite() && p.pump_rate >= 0.0) {
        return Err(format!(
            "pump_rate must be finite and not negative, got {}",
            p.pump_rate
        ));
    }
    if !BLADE_ELEMENTS.contains(&p.blade_elements) {
        return Err(format!(
            "blade_elements must lie in {BLADE_ELEMENTS:?}, got {}",
            p.blade_elements
        ));
    }
    if p.rotor_senses.iter().any(|s| s.abs() != 1.0) {
        return Err(format!(
            "rotor_sense_1 and rotor_sense_2 must be +1 or -1, got {} and {}",
            p.rotor_senses[0], p.rotor_senses[1]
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
    if p.internal_cable && p.cable_length <= reach {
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

/// The body's motion at state `s` as the force models see it.
fn motion<'a>(flow: &'a Flow, t: f64, s: &BodyState) -> BodyMotion<'a> {
    BodyMotion {
        position: s.position,
        rot: frames::body_to_earth(&s.attitude),
        velocity: s.velocity,
        rate: s.rate,
        flow,
        time: t,
        held_water: None,
    }
}

fn normalise_quaternion(x: &mut BodyVector) {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(x[3], x[4], x[5], x[6]));
    x[3] = q.w;
    x[4] = q.i;
    x[5] = q.j;
    x[6] = q.k;
}
