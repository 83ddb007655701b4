//! One FMU instance: the logger, and the Core that FMU states save. Every method checks its
//! arguments before it changes anything, so a rejected call leaves the instance as it was.

use super::logger::{Logger, CATEGORY_EVENTS};
use super::snapshot::Core;
use super::state::{Call, State};
use super::types::Status;
use super::variables::{index_of, Causality, VarType, Variability, VariableInfo, VARIABLES};
use crate::model::Simulation;
use std::path::PathBuf;

pub struct Instance {
    pub logger: Logger,
    pub resources: Option<PathBuf>,
    pub core: Core,
}

/// How far a communication point may stray from the instance's time: accumulated rounding of
/// the importer's time, never a real step.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

impl Instance {
    pub fn new(logger: Logger, resources: Option<PathBuf>) -> Self {
        Instance {
            logger,
            resources,
            core: Core::new(),
        }
    }

    /// The table row of `vr`, if it has type `ty`.
    fn variable(&self, vr: u32, ty: VarType) -> Result<(usize, &'static VariableInfo), String> {
        let i = index_of(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        let v = &VARIABLES[i];
        if v.ty != ty {
            return Err(format!(
                "value reference {vr} ({}) is a {:?}, not a {ty:?}",
                v.name, v.ty
            ));
        }
        Ok((i, v))
    }

    /// Whether `v` may be set now (FMI 2.0 §2.2.7 and the causality/variability table).
    fn check_settable(&self, v: &VariableInfo) -> Result<(), String> {
        let state = self.core.state;
        let before_init = matches!(state, State::Instantiated | State::InitializationMode);
        match (v.causality, v.variability) {
            (Causality::Input, _) => Ok(()),
            (Causality::Parameter, Variability::Tunable) => Ok(()),
            (Causality::Parameter, Variability::Fixed) if before_init => Ok(()),
            (Causality::Parameter, _) => Err(format!(
                "{} (vr {}) is a fixed parameter and cannot be set after initialization",
                v.name, v.vr
            )),
            _ => Err(format!(
                "{} (vr {}) is an output and cannot be set",
                v.name, v.vr
            )),
        }
    }

    fn check_value(v: &VariableInfo, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!(
                "{} (vr {}): {x} is not a finite number",
                v.name, v.vr
            ));
        }
        if x < v.min || x > v.max {
            return Err(format!(
                "{} (vr {}): {x} is outside [{}, {}]",
                v.name, v.vr, v.min, v.max
            ));
        }
        Ok(())
    }

    /// Builds the simulation from the current parameters and inputs if they changed since it
    /// was last built, and stores its outputs: the moored start is a static solution, so it is
    /// solved once per change, not once per read.
    fn prepare(&mut self) -> Result<(), String> {
        if self.core.dirty || self.core.simulation.is_none() {
            let (sim, warning) = Simulation::new(
                self.core.values.parameters(),
                self.core.values.inputs(),
                self.core.start_time,
            )?;
            self.core.values.store_outputs(&sim.outputs());
            self.core.simulation = Some(sim);
            self.core.start_warning = warning;
            self.core.dirty = false;
        }
        Ok(())
    }

    /// Reads variables of type `ty` as f64.
    pub fn get(&mut self, ty: VarType, vrs: &[u32], out: &mut [f64]) -> Result<Status, String> {
        let mut outputs = false;
        for &vr in vrs {
            outputs |= self.variable(vr, ty)?.1.causality == Causality::Output;
        }
        // Only outputs need the model built: parameters and inputs read back as set, even
        // while another parameter is still invalid.
        if outputs && self.core.state == State::InitializationMode {
            self.prepare()?;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.core.values.get(self.variable(vr, ty)?.0);
        }
        Ok(Status::Ok)
    }

    /// Writes variables of type `ty`; all or none.
    pub fn set(&mut self, ty: VarType, vrs: &[u32], values: &[f64]) -> Result<Status, String> {
        for (&vr, &x) in vrs.iter().zip(values) {
            let (_, v) = self.variable(vr, ty)?;
            self.check_settable(v)?;
            Self::check_value(v, x)?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.variable(vr, ty)?.0;
            self.core.values.set(i, x);
        }
        match (self.core.state, self.core.simulation.as_mut()) {
            (State::StepComplete, Some(sim)) => {
                sim.set_inputs(self.core.values.inputs());
                self.core.values.store_outputs(&sim.outputs());
            }
            _ => self.core.dirty = true,
        }
        Ok(Status::Ok)
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<Status, String> {
        self.core.dirty = true;
        if !start.is_finite() {
            return Err(format!("startTime {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(format!(
                    "stopTime {stop} is not a finite time after startTime {start}"
                ));
            }
        }
        self.core.start_time = start;
        self.core.stop_time = stop;
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<Status, String> {
        self.core.state = State::InitializationMode;
        Ok(Status::Ok)
    }

    /// Leaves initialization with the simulation built; fmi2Warning, logged, when the static
    /// start had to fall back.
    pub fn exit_initialization_mode(&mut self) -> Result<Status, String> {
        self.prepare()?;
        self.core.state = State::StepComplete;
        if self.core.values.parameters().depth_control {
            self.logger.log(
                Status::Ok,
                CATEGORY_EVENTS,
                "fmi2ExitInitializationMode: depth_control is on: the PI controller sets both fill commands from the depth error from now on, and fill_fore and fill_aft are ignored (the start is their static equilibrium)",
            );
        }
        match self.core.start_warning.take() {
            Some(why) => {
                self.report(Status::Warning, Call::ExitInitializationMode, &why);
                Ok(Status::Warning)
            }
            None => Ok(Status::Ok),
        }
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communicationStepSize {h} must be positive and finite"
            ));
        }
        let sim = self
            .core
            .simulation
            .as_mut()
            .expect("StepComplete has a simulation");
        let now = sim.time();
        if !t.is_finite() || (t - now).abs() > time_tolerance(now) {
            return Err(format!(
                "currentCommunicationPoint {t} does not match the instance time {now}"
            ));
        }
        if let Err(e) = sim.advance(h) {
            self.core.state = State::Error;
            return Err(e);
        }
        self.core.values.store_outputs(&sim.outputs());
        Ok(Status::Ok)
    }

    pub fn terminate(&mut self) -> Result<Status, String> {
        self.core.state = State::Terminated;
        Ok(Status::Ok)
    }

    pub fn reset(&mut self) -> Result<Status, String> {
        self.core = Core::new();
        Ok(Status::Ok)
    }

    pub fn time(&self) -> Option<f64> {
        self.core.simulation.as_ref().map(|s| s.time())
    }

    /// Logs a message of `status` for `call`.
    pub fn report(&self, status: Status, call: Call, message: &str) {
        self.logger
            .status(status, &format!("{}: {message}", call.name()));
    }
}
