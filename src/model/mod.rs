//! The assembly: joins the physical parts, evaluates their forces and integrates.
//!
//! Data flows one way per derivative evaluation: state → flow field → component forces →
//! sum → derivatives. Nothing here allocates after [`Simulation::new`].
//!
//! The files of this module:
//! - `mod.rs`: the [`Simulation`], its construction and its stepping;
//! - `interface.rs`: its [`Parameters`] and [`Inputs`] (generated from the variable table) and
//!   their validation;
//! - `design_parameters.rs`: the design a run is of, a design file's or the built-in one with
//!   the design parameters on top;
//! - `layout.rs`: where the cable meets the body;
//! - `loads.rs`: the sum of the parts' loads on the body;
//! - `limits.rs`: the sub-step the rotors need, and the checks that end a step which diverged
//!   or hit the seabed;
//! - `linearize.rs`: the continuous equations behind the step at any state, and the linear
//!   model about the static start ([`Linearization`]), an offline tool that may allocate;
//! - `outputs.rs`: what an engineer reads off the run, [`Outputs`];
//! - `rates.rs`: the first time derivatives of the continuous outputs, [`OutputRates`];
//! - `state.rs`: what an FMU state stores, [`SimulationState`], and the restore from it;
//! - `static_start.rs`: the static equilibrium the run starts from;
//! - `testing.rs` (the `testing` feature, never in the FMU): what only the tests use.
//!
//! Like OpenFAST's modules, every part keeps its constants (p), its state (x) and its scratch
//! (m) apart: the run's constants are shared by its copies, the states are what an FMU state
//! saves, and the scratch is refilled from them.

mod design_parameters;
mod interface;
mod layout;
mod limits;
mod linearize;
mod loads;
mod outputs;
mod rates;
mod state;
mod static_start;
#[cfg(feature = "testing")]
mod testing;

pub use crate::physics::flow::profile::CurrentProfile;
pub use design_parameters::{values as design_values, DesignValue, Origin};
pub use interface::{DesignParameter, GeneratorControl, Inputs, Parameters, DESIGN_PARAMETERS};
pub use linearize::{LinearModel, Linearization, INPUTS as LINEAR_INPUTS};
pub use outputs::{Outputs, RotorOutputs, CABLE_SHAPE_POINTS, PROBES};
pub use rates::OutputRates;
pub use state::SimulationState;
#[cfg(feature = "testing")]
pub use testing::Options;

use crate::design::Design;
use crate::physics::body::frames;
use crate::physics::body::hull::Hull;
use crate::physics::body::kinematics::BodyMotion;
use crate::physics::body::mass::{DryBody, MassProperties};
use crate::physics::body::rigid_body::{self, gyroscopic_moment, BodyState, BodyVector};
use crate::physics::body::tank::BallastTank;
use crate::physics::body::wrench::Wrench;
use crate::physics::controller::DepthController;
use crate::physics::flow::waves::WaveSpec;
use crate::physics::flow::Flow;
use crate::physics::integrator::rk4;
use crate::physics::mooring::cable::{Cable, CableParams, CableState};
use crate::physics::rotor::rated_control::RatedControl;
use crate::physics::rotor::{Rotor, RotorLoads, RotorParams};
use crate::physics::wing::Wing;
use nalgebra::{Matrix6, Vector3};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A run of the moored turbine.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The run's constants, shared by its copies.
    p: Arc<Constants>,
    inputs: Inputs,
    /// The undisturbed water: the mean current of the inputs and the start's turbulence field.
    flow: Flow,
    rotors: [Rotor; 2],
    cable: Cable,
    controller: DepthController,
    /// The assembly's own state.
    x: AssemblyState,
    /// The assembly's caches and buffers.
    m: AssemblyScratch,
}

/// What a run is built from and never changes: its parameters, its design and the body's parts.
#[derive(Debug)]
struct Constants {
    parameters: Parameters,
    /// The design with the design parameters on top.
    design: Design,
    /// The rotor hubs, body frame [m].
    hubs: [Vector3<f64>; 2],
    dry: DryBody,
    tank: BallastTank,
    hull: Hull,
    wing: Wing,
    /// The hull's added mass, the part of the mass matrix that no fill changes.
    added_mass: Matrix6<f64>,
}

/// What a run reads from files besides its parameters: the design (the built-in one for
/// none) and the measured current profile (none: the `flow_speed` input's current).
#[derive(Clone, Copy, Debug, Default)]
pub struct Files<'a> {
    pub design: Option<&'a Design>,
    pub current_profile: Option<&'a Arc<CurrentProfile>>,
}

/// The parts of a run of some parameters and inputs, before they are given a state.
struct Parts {
    constants: Constants,
    rotors: [RotorParams; 2],
    cable: CableParams,
    flow: Flow,
    controller: DepthController,
}

/// The assembly's own state: time, the body, the fills, and the clocks and histories of its
/// coupling scheme.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct AssemblyState {
    time: f64,
    body: BodyVector,
    /// Actual fore and aft fill fractions.
    fills: [f64; 2],
    /// Time since the dynamic wake was last updated [s].
    wake_clock: f64,
    /// The rotors' loads at the start of the previous solver step, for the next step's
    /// extrapolation; none after a start, a flow-speed jump or a change of what is included.
    previous_rotor_loads: Option<HeldRotorLoads>,
    /// The rated control's integral part of the pitch command [rad], one for both rotors
    /// (0 without rated control).
    pitch_integral: f64,
}

/// Functions of the state and the constants, kept so that neither the step nor the outputs
/// compute them twice, and buffers that spare the step an allocation.
#[derive(Clone, Debug)]
struct AssemblyScratch {
    /// The mass properties of the present fills.
    mass: MassProperties,
    /// Both rotors' loads at the present state, as the last step left them: the next step
    /// starts from them and the outputs read them; none after anything changes what they
    /// depend on.
    rotor_loads_now: Option<[RotorLoads; 2]>,
    /// The undisturbed water at the hull's drag points and then the wing's, earth frame,
    /// sampled once per solver step at its middle for all four RK4 stages: the points move
    /// millimetres in a step, and the field's own time step is 0.25 s.
    body_water: Vec<Vector3<f64>>,
    /// The water at each rotor's points at a sub-step's end (`Rotor::sample_water`).
    rotor_water: [Vec<Vector3<f64>>; 2],
    /// The tests' switches of what is included.
    #[cfg(feature = "testing")]
    options: Options,
}

/// What a solver step holds of the rotors: their summed wrench on the body and each one's
/// hydrodynamic torque, with the step's length.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct HeldRotorLoads {
    wrench: Wrench,
    hydro_torque: [f64; 2],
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
            hydro_torque: [0, 1]
                .map(|k| self.hydro_torque[k] + f * (self.hydro_torque[k] - p.hydro_torque[k])),
            dt,
        }
    }
}

/// The parts a run of `parameters` is made of, with the design and the current profile of
/// `files` and the flow of `inputs`: the body's, the rotors' and the cable's constants, the
/// mean current with its waves and the controller's gains; an error for parameters or inputs
/// no simulation can be built from.
fn parts(files: Files, parameters: Parameters, inputs: &Inputs) -> Result<Parts, String> {
    let (design, _) = design_parameters::resolve(files.design, &parameters)?;
    interface::validate(&parameters, inputs, &design)?;
    let geometry = design.rotor_geometry();
    let blade: Arc<[_]> = design
        .rotor
        .table
        .elements(&geometry, parameters.blade_elements)?
        .into();
    let senses = [parameters.rotor_sense_1, parameters.rotor_sense_2];
    let hubs = design.hubs();
    let rotors = [0, 1].map(|k| RotorParams {
        blade: blade.clone(),
        geometry,
        hub: hubs[k],
        sense: f64::from(senses[k]),
        inertia: design.rotor.inertia,
        gain: design.generator.gain,
        efficiency: design.generator.efficiency,
        lag_rate: design.generator.lag_rate,
        water_density: design.water.density,
        rated: None,
    });
    // One schedule for both: the rotors differ only in their sense and place.
    let rotors = if parameters.generator_control == GeneratorControl::Rated {
        let control = RatedControl::design(
            &Rotor::new(rotors[0].clone()),
            parameters.rated_power,
            RATED_MAX_PITCH,
        )?;
        let control = Some(Arc::new(control));
        rotors.map(|r| RotorParams {
            rated: control.clone(),
            ..r
        })
    } else {
        rotors
    };
    let cable = CableParams::new(
        design.cable_properties(parameters.cable_length),
        parameters.cable_segments,
        parameters.seabed_depth,
    );
    let p = &parameters;
    let mut flow = Flow::sheared(inputs.flow_speed, p.current_shear, p.shear_reference_depth);
    flow.set_direction(inputs.flow_direction);
    flow.set_profile(files.current_profile.cloned());
    let controller = DepthController::new(p.kp, p.ki);
    let constants = Constants {
        dry: design.dry_body(),
        tank: design.ballast_tank(),
        hull: design.hull(),
        wing: design.wing()?,
        added_mass: design.added_mass(),
        hubs,
        design,
        parameters,
    };
    Ok(Parts {
        constants,
        rotors,
        cable,
        flow,
        controller,
    })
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
        Self::of_design(None, parameters, inputs, start)
    }

    /// [`Simulation::new`] of the design `file` (the built-in design for none) with the
    /// design parameters on top (`design_parameters.rs`).
    pub fn of_design(
        file: Option<&Design>,
        parameters: Parameters,
        inputs: Inputs,
        start: f64,
    ) -> Result<(Self, Option<String>), String> {
        let files = Files {
            design: file,
            current_profile: None,
        };
        Self::of_files(files, parameters, inputs, start)
    }

    /// [`Simulation::new`] of the design and the current profile of `files`. The turbine
    /// starts facing the mean current at `initial_depth`, downstream of the anchor.
    pub fn of_files(
        files: Files,
        parameters: Parameters,
        inputs: Inputs,
        start: f64,
    ) -> Result<(Self, Option<String>), String> {
        let Parts {
            constants,
            rotors,
            cable,
            flow,
            controller,
        } = parts(files, parameters, &inputs)?;
        let p = &constants.parameters;
        if let Some(profile) = flow.profile() {
            let (first, last) = profile.time_span();
            if start < first {
                return Err(format!(
                    "the run starts at {start} s, before the current profile's first time ({first} s): nothing to interpolate from; the profile holds {first} to {last} s"
                ));
            }
        }
        let anchor = Vector3::new(0.0, 0.0, p.seabed_depth);
        let heading = static_start::heading(&flow, p.initial_depth, start);
        let x = if p.internal_cable {
            static_start::first_guess_x(p.cable_length, p.seabed_depth, p.initial_depth)
        } else {
            p.initial_x
        };
        let position = Vector3::new(x * heading.cos(), x * heading.sin(), p.initial_depth);
        let body = BodyState {
            position,
            attitude: frames::attitude(0.0, 0.0, heading),
            velocity: Vector3::zeros(),
            rate: Vector3::zeros(),
        };
        let top = constants.attachment(&body).0;
        let n = p.cable_segments;
        let nodes = Cable::catenary_shape(cable.properties(), &anchor, &top, n)
            .unwrap_or_else(|| straight_line(&anchor, &top, n));
        let cable = Cable::with_state(
            cable,
            CableState {
                pos: nodes,
                vel: vec![Vector3::zeros(); n + 1],
            },
        )?;
        let state = AssemblyState {
            time: start,
            body: body.to_vector(),
            fills: [inputs.fill_fore, inputs.fill_aft],
            wake_clock: 0.0,
            previous_rotor_loads: None,
            pitch_integral: 0.0,
        };
        // The blades start at their commanded pitch: the static start balances the rotors
        // at it.
        let pitches = inputs.blade_pitches();
        let mut rotors = rotors.map(Rotor::new);
        for (r, pitch) in rotors.iter_mut().zip(pitches) {
            r.set_pitch(pitch);
        }
        let mut sim =
            Simulation::assemble(constants, inputs, flow, rotors, cable, controller, state);
        // An external mooring's force is known only from the first step: no static solve, the
        // body starts where it is put, its rotors balanced in the start flow.
        let internal = sim.p.parameters.internal_cable;
        let at_equilibrium = sim.p.parameters.start_at_equilibrium;
        let warning = if !internal {
            sim.set_body(&body);
            sim.balance_rotors(&body);
            None
        } else if at_equilibrium {
            static_start::settle(&mut sim, true).err().map(|why| {
                format!(
                    "no static equilibrium of the moored turbine found for the start inputs ({why}); the run starts instead at initial_depth ({} m), level, at the x where the horizontal forces balance",
                    sim.p.parameters.initial_depth
                )
            })
        } else {
            None
        };
        if internal && (warning.is_some() || !at_equilibrium) {
            sim.set_body(&body);
            static_start::settle(&mut sim, false).map_err(|why| {
                format!(
                    "no static balance of the moored turbine at initial_depth ({} m), level: {why}",
                    sim.p.parameters.initial_depth
                )
            })?;
        }
        let still = sim.start_turbulence()?;
        sim.start_waves()?;
        sim.start_controller();
        sim.fill_instantly();
        sim.apply_generator_inputs();
        if internal {
            sim.run_in()?;
        }
        let warning = match (warning, still) {
            (Some(a), Some(b)) => Some(format!("{a}; {b}")),
            (a, b) => a.or(b),
        };
        Ok((sim, warning))
    }

    /// The simulation of these parts in `state`, with its scratch formed from it.
    fn assemble(
        constants: Constants,
        inputs: Inputs,
        flow: Flow,
        rotors: [Rotor; 2],
        cable: Cable,
        controller: DepthController,
        state: AssemblyState,
    ) -> Simulation {
        let m = AssemblyScratch {
            mass: mass_properties(&constants, state.fills),
            rotor_loads_now: None,
            body_water: Vec::with_capacity(
                constants.hull.drag_points().count() + constants.wing.points().len(),
            ),
            rotor_water: rotors
                .each_ref()
                .map(|r| Vec::with_capacity(r.water_points())),
            #[cfg(feature = "testing")]
            options: Options::ALL,
        };
        let mut sim = Simulation {
            p: Arc::new(constants),
            inputs,
            flow,
            rotors,
            cable,
            controller,
            x: state,
            m,
        };
        sim.follow_body();
        sim
    }

    /// The controller takes over from the start fills: its integral starts where, at the
    /// reference depth, its command is their mean. (Matching the command at the start's depth
    /// error instead would, with the seed's tiny Ki, bury that error in the integral for good:
    /// the controller would hold the start depth.) Away from the reference the proportional
    /// part acts at once.
    fn start_controller(&mut self) {
        let error = rigid_body::depth(&self.x.body) - self.inputs.depth_ref;
        let air = 1.0 - 0.5 * (self.x.fills[0] + self.x.fills[1]);
        let c = &mut self.controller;
        if self.p.parameters.depth_control {
            if c.ki > 0.0 {
                c.x.integral = air / c.ki;
            }
            c.x.last = c.command(error);
        }
    }

    /// Turbulence joins after the static start, which balances the mean flow: that is the
    /// body's place (a static balance in the frozen field of one instant, tried, found none
    /// for 4 of seeds 1–8 at TI 10 %, Newton stopping 10–100 m from the mean's depth: that
    /// instant's flow, gone a minute later, would carry the body far). The rotors are then
    /// balanced again, spin and wake, in the flow they meet at t = 0, so that the run starts
    /// without the jump of rotors turning for water they do not meet. The field is
    /// generated for the mean current at the start's rotor axis depth, carried along its
    /// direction, centred there and frozen from the body's start position. Without a mean current at the start there is no speed
    /// to advect it with: the run goes on without turbulence, and the reason comes back as a
    /// warning.
    fn start_turbulence(&mut self) -> Result<Option<String>, String> {
        let p = &self.p.parameters;
        if p.turbulence_intensity <= 0.0 {
            return Ok(None);
        }
        let b = self.body();
        let centre_depth = b.position.z + self.p.design.rotor.axis_depth;
        let mean = self.flow.mean_velocity(centre_depth, self.x.time);
        let mean_speed = mean.xy().norm();
        if mean_speed <= 0.0 {
            return Ok(Some(format!(
                "turbulence_intensity {} is ignored: the mean current at the start hub depth is 0, so the frozen field has no speed to be advected with",
                p.turbulence_intensity
            )));
        }
        let direction = mean.y.atan2(mean.x);
        let spec = crate::physics::flow::turbulence::TurbulenceSpec {
            intensity: p.turbulence_intensity,
            seed: p.turbulence_seed,
            mean_speed,
            x0: b.position.x * direction.cos() + b.position.y * direction.sin(),
            centre_depth,
            direction,
            record: p.turbulence_record,
            hub_offset: self.p.hubs[0].y.abs(),
            rotor_radius: self.p.design.rotor.tip_radius,
        };
        self.flow.set_turbulence(spec)?;
        self.follow_body();
        let body = self.body();
        self.balance_rotors(&body);
        Ok(None)
    }

    /// With turbulence, the turbine meets the field for `turbulence_run_in` seconds before
    /// the start time, the fluctuations faded in as sin² over the first half: the run starts
    /// with the body, cable, rotors and controller in motion with the flow they met, not
    /// balanced for a mean flow that no instant has. Rotors balanced in the flow of t = 0 alone
    /// still left a change of power over the first 5 s up to 2.4 times the run's 99th
    /// percentile of 5 s changes (seeds 1–8 at TI 10 %), from the body's surge under the thrust
    /// of that instant. A measured current profile holds its first time through the run-in.
    fn run_in(&mut self) -> Result<(), String> {
        let span = self.p.parameters.turbulence_run_in;
        if self.flow.turbulence().is_none() || span <= 0.0 {
            return Ok(());
        }
        let start = self.x.time;
        let steps = (span / RUN_IN_STEP).ceil() as usize;
        let h = span / steps as f64;
        self.x.time = start - span;
        for i in 0..steps {
            let ramp = (2.0 * i as f64 / steps as f64).min(1.0);
            self.flow
                .set_turbulence_gain((0.5 * std::f64::consts::PI * ramp).sin().powi(2));
            self.advance(h)
                .map_err(|why| format!("the turbulence run-in before the start failed: {why}"))?;
        }
        self.flow.set_turbulence_gain(1.0);
        self.x.time = start;
        self.m.rotor_loads_now = None;
        self.x.previous_rotor_loads = None;
        Ok(())
    }

    /// The waves join after the static start too, which balances the mean current, not the
    /// sea of one instant.
    fn start_waves(&mut self) -> Result<(), String> {
        if let Some(spec) = wave_spec(&self.p.parameters) {
            self.flow.set_waves(&spec)?;
            self.m.rotor_loads_now = None;
        }
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.x.time
    }

    /// The master's time, which the FMI layer has checked to be within rounding of this one,
    /// becomes this one: so that the two never drift apart, however each forms its sums.
    pub fn set_time(&mut self, t: f64) {
        self.x.time = t;
    }

    pub fn body(&self) -> BodyState {
        BodyState::from_vector(&self.x.body)
    }

    /// Puts the body in `body`; what the rotors' loads were is forgotten.
    fn set_body(&mut self, body: &BodyState) {
        self.x.body = body.to_vector();
        self.m.rotor_loads_now = None;
        self.follow_body();
    }

    /// The turbulence's fast part is centred on the hubs' midpoint where the body is now.
    fn follow_body(&mut self) {
        let b = BodyState::from_vector(&self.x.body);
        let midpoint = 0.5 * (self.p.hubs[0] + self.p.hubs[1]);
        self.flow.follow(&(b.position + b.attitude * midpoint));
    }

    pub fn parameters(&self) -> &Parameters {
        &self.p.parameters
    }

    /// The run's design, with the design parameters on top.
    pub fn design(&self) -> &Design {
        &self.p.design
    }

    #[cfg(feature = "testing")]
    pub fn cable(&self) -> &Cable {
        &self.cable
    }

    fn cable_mut(&mut self) -> &mut Cable {
        &mut self.cable
    }

    pub fn flow(&self) -> &Flow {
        &self.flow
    }

    /// New inputs, in force from now on; an error, and nothing changed, for one outside its
    /// declared range.
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), String> {
        inputs.check_ranges()?;
        // The rotors' loads jump with the current: no trend to extrapolate across.
        if inputs.flow_speed != self.inputs.flow_speed
            || inputs.flow_direction != self.inputs.flow_direction
        {
            self.x.previous_rotor_loads = None;
            self.m.rotor_loads_now = None;
        }
        self.follow_inputs(inputs);
        Ok(())
    }

    /// Takes `inputs` without the reset of a jump: the inputs of a ramp's sub-step.
    fn follow_inputs(&mut self, inputs: Inputs) {
        self.flow.speed = inputs.flow_speed;
        self.flow.set_direction(inputs.flow_direction);
        self.inputs = inputs;
        self.fill_instantly();
        self.apply_generator_inputs();
    }

    /// [`Simulation::advance`] over `h` with every input ramping from its present value at
    /// `rates` (per second; the master's fmi2SetRealInputDerivatives): the step is cut into
    /// the sub-steps `advance` would take, each holding the inputs at their value at its
    /// middle, the ramp's mean over it; the ramp is continuous, so the rotors' loads keep
    /// their extrapolation across the sub-steps. At the end the inputs are taken at their
    /// value at t + h, `x + rate·h`, as [`Simulation::set_inputs`] takes them: an error, and
    /// nothing changed, if one would leave its declared range by then.
    pub fn advance_ramped(&mut self, h: f64, rates: &Inputs) -> Result<(), String> {
        let start = self.inputs.clone();
        let end = start.ramped(rates, h);
        end.check_ranges()?;
        let n = self.substeps(h)?;
        let dt = h / n as f64;
        let t0 = self.x.time;
        // The loads the first sub-step starts from are those of the start's inputs, whether
        // the last step left them or an FMU state's restore forgot them.
        if self.m.rotor_loads_now.is_none() {
            let body = self.body();
            self.m.rotor_loads_now = Some(self.rotor_loads(t0, &body));
        }
        for i in 0..n {
            self.follow_inputs(start.ramped(rates, (i as f64 + 0.5) * dt));
            // The last sub-step ends at exactly t + h, as in `advance`.
            let to = if i + 1 == n {
                t0 + h
            } else {
                t0 + (i + 1) as f64 * dt
            };
            self.advance(to - self.x.time)?;
            self.x.time = to;
        }
        // The loads at the end are those of the inputs at the end; the trend that the next
        // step extrapolates goes on.
        let (speed, direction) = (self.inputs.flow_speed, self.inputs.flow_direction);
        self.follow_inputs(end);
        if self.inputs.flow_speed != speed || self.inputs.flow_direction != direction {
            self.m.rotor_loads_now = None;
        }
        Ok(())
    }

    /// With instant pumps (`pump_rate` 0) the fills are the commands of the present state and
    /// inputs, at a communication point as within a step: set at the end of every step and
    /// with every input, so that what a master reads never depends on whether it set something.
    fn fill_instantly(&mut self) {
        if self.p.parameters.pump_rate <= 0.0 {
            self.pump(0.0);
        }
    }

    /// With the generators external, their torque is the input from the moment it is set:
    /// the generator torque, its reaction on the body and the power follow it at once (the
    /// model description declares them as depending on it).
    fn apply_generator_inputs(&mut self) {
        if self.p.parameters.generator_control != GeneratorControl::External {
            return;
        }
        let torques = self.inputs.generator_torques();
        if self
            .rotors
            .iter()
            .zip(torques)
            .any(|(r, g)| r.generator_torque() != g)
        {
            for (r, g) in self.rotors.iter_mut().zip(torques) {
                r.set_generator_torque(g);
            }
            self.m.rotor_loads_now = None;
        }
    }

    /// Moves the actual fills towards the commands over `dt` and updates the mass properties
    /// when they changed.
    fn pump(&mut self, dt: f64) {
        let p = &self.p;
        let rate = p.parameters.pump_rate;
        let commands = if p.parameters.depth_control {
            let error = rigid_body::depth(&self.x.body) - self.inputs.depth_ref;
            [self.controller.update(error, dt); 2]
        } else {
            [self.inputs.fill_fore, self.inputs.fill_aft]
        };
        let fills = [0, 1].map(|k| p.tank.pump(self.x.fills[k], commands[k], rate, dt));
        if fills != self.x.fills {
            self.x.fills = fills;
            self.m.mass = mass_properties(p, fills);
        }
    }

    /// Integrates over `h` in equal sub-steps no longer than `solver_step`, ending exactly at
    /// t + h. Each sub-step advances the body by RK4 with the cable's free nodes carried along
    /// their velocities, then the cable (sub-cycled) with its top moving along the attachment
    /// point: a partitioned coupling, as an OpenFAST glue code couples MoorDyn. At the step's
    /// end the dynamic wake takes its quasi-steady update when `wake_interval` has passed, and
    /// the rotors' loads are evaluated for the next step and the outputs. A non-finite state,
    /// a diverged motion or the seabed reached is an error after which the simulation cannot
    /// go on.
    pub fn advance(&mut self, h: f64) -> Result<(), String> {
        let n = self.substeps(h)?;
        let dt = h / n as f64;
        let rotors_on = self.includes(Part::Rotors);
        for i in 0..n {
            let t = self.x.time + i as f64 * dt;
            self.pump(dt);
            // The last sub-step ends at exactly t + h, where the next call starts.
            let end = if i + 1 == n {
                self.x.time + h
            } else {
                self.x.time + (i + 1) as f64 * dt
            };
            let start = BodyState::from_vector(&self.x.body);
            let top_start = self.p.attachment(&start).0;
            // The rotors' loads are held over the step at their value extrapolated to its
            // middle: they change with the induction state and the spin, both integrated
            // below, and their iteration-free evaluation is still the dearest force model.
            let now = match self.m.rotor_loads_now.take() {
                Some(l) => l,
                None => self.rotor_loads(t, &start),
            };
            let mut wrench = now[0].wrench;
            wrench += now[1].wrench;
            let now = HeldRotorLoads {
                wrench,
                hydro_torque: [now[0].hydro_torque, now[1].hydro_torque],
                dt,
            };
            let held = now.at_middle(&self.x.previous_rotor_loads, dt);
            self.x.previous_rotor_loads = Some(now);
            let spins = [self.rotors[0].spin(), self.rotors[1].spin()];
            self.hold_body_water(t + 0.5 * dt, &start);
            let mut x = rk4(
                |stage, x| {
                    let s = BodyState::from_vector(x);
                    let mut w = self.body_loads(stage, &s, stage - t, Some(&self.m.body_water));
                    w += held.wrench;
                    w.moment += gyroscopic_moment(&s.rate, &spins);
                    rigid_body::derivative(&s, &self.m.mass, &w)
                },
                t,
                &self.x.body,
                dt,
            );
            rigid_body::normalise_attitude(&mut x);
            self.x.body = x;
            self.follow_body();
            if rotors_on {
                let external = self.p.parameters.generator_control == GeneratorControl::External;
                for ((r, q), g) in self
                    .rotors
                    .iter_mut()
                    .zip(held.hydro_torque)
                    .zip(self.inputs.generator_torques())
                {
                    if external {
                        r.advance_spin_driven(dt, q, g);
                    } else {
                        r.advance_spin(dt, q);
                    }
                }
                // The pitch actuators move over the sub-step; the loads held over it were
                // those of the pitch at its start, and the wake and the loads at its end see
                // the new pitch.
                // Rated control pitches both rotors alike, on their mean speed: pitch apart,
                // the rotor in the stronger flow would shed thrust and the pair yaw away.
                let rate = self.p.parameters.blade_pitch_rate;
                let rated = self.rotors[0].params().rated.as_deref().map(|c| {
                    let speed = 0.5 * (self.rotors[0].speed() + self.rotors[1].speed());
                    let pitch = 0.5 * (self.rotors[0].pitch() + self.rotors[1].pitch());
                    c.pitch_command(&mut self.x.pitch_integral, speed, pitch, dt)
                });
                for (r, input) in self.rotors.iter_mut().zip(self.inputs.blade_pitches()) {
                    r.advance_pitch(rated.unwrap_or(input), rate, dt);
                }
            }
            if self.includes(Part::Mooring) && self.p.parameters.internal_cable {
                let top_end = self.p.attachment(&BodyState::from_vector(&x)).0;
                self.cable.advance(dt, &top_start, &top_end, &self.flow, t);
            }
            let body = BodyState::from_vector(&self.x.body);
            self.x.wake_clock += dt;
            if rotors_on {
                let wake_due = self.x.wake_clock >= self.p.parameters.wake_interval * (1.0 - 1e-9);
                // The wake update and the loads at the sub-step's end read one sample of the
                // water at the rotors' points.
                let motion = loads::motion(&self.flow, end, &body);
                let mut now = [RotorLoads::default(); 2];
                for ((r, water), l) in self
                    .rotors
                    .iter_mut()
                    .zip(&mut self.m.rotor_water)
                    .zip(&mut now)
                {
                    r.sample_water(&motion, water);
                    let at = BodyMotion {
                        held_water: Some(water),
                        ..motion
                    };
                    if wake_due {
                        r.update_wake(&at, self.x.wake_clock);
                    }
                    *l = r.loads(&at);
                }
                if wake_due {
                    self.x.wake_clock = 0.0;
                }
                self.m.rotor_loads_now = Some(now);
            } else {
                self.m.rotor_loads_now = Some(self.rotor_loads(end, &body));
            }
        }
        self.check_step(h, n)?;
        self.x.time += h;
        self.fill_instantly();
        Ok(())
    }
}

/// The rated control's highest pitch [rad]: feathered.
const RATED_MAX_PITCH: f64 = std::f64::consts::FRAC_PI_2;

/// The run-in's communication step [s].
const RUN_IN_STEP: f64 = 0.1;

/// The parts the tests can switch off to isolate one effect (`testing.rs`); in the FMU all are
/// always included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    HullDrag,
    Mooring,
    Wing,
    Rotors,
}

#[cfg(not(feature = "testing"))]
impl Simulation {
    #[inline(always)]
    fn includes(&self, _part: Part) -> bool {
        true
    }
}

/// The mass properties of the body of `constants` with its chambers `fills` full.
impl Constants {
    /// Earth-frame position and velocity of the cable attachment point of the body in `body`.
    fn attachment(&self, body: &BodyState) -> (Vector3<f64>, Vector3<f64>) {
        layout::attachment(body, &self.design.body.cable_attachment)
    }
}

fn mass_properties(constants: &Constants, fills: [f64; 2]) -> MassProperties {
    MassProperties::new(
        &constants.dry,
        &constants.tank,
        fills[0],
        fills[1],
        &constants.added_mass,
    )
}

/// The sea of `parameters`, if they ask for one.
fn wave_spec(p: &Parameters) -> Option<WaveSpec> {
    (p.wave_height > 0.0).then_some(WaveSpec {
        significant_height: p.wave_height,
        peak_period: p.wave_period,
        gamma: p.wave_gamma,
        heading: p.wave_heading,
        seed: p.wave_seed,
        water_depth: p.seabed_depth,
    })
}

/// N + 1 evenly spaced points from `a` to `b`.
pub fn straight_line(a: &Vector3<f64>, b: &Vector3<f64>, segments: usize) -> Vec<Vector3<f64>> {
    (0..=segments)
        .map(|i| a + (b - a) * (i as f64 / segments as f64))
        .collect()
}
