//! One FMU instance: the logger, and the Core whose snapshot FMU states hold. Every method
//! checks its arguments before it changes anything, so a rejected call leaves the instance as
//! it was.

use super::logger::{Logger, CATEGORY_EVENTS};
use super::snapshot::Core;
use super::state::{Call, State};
use super::types::Status;
use super::values::{output_rate, Values};
use super::variables::vr;
use super::variables::{index_of, Causality, VarType, Variability, VariableInfo, VARIABLES};
use crate::model::{design_values, Files, Origin, Simulation};
use std::ffi::CString;
use std::path::PathBuf;

pub struct Instance {
    pub logger: Logger,
    /// The name of a call's function in the API the instance was made through (FMI 2.0's
    /// [`Call::name`] or FMI 3.0's), for the messages the instance logs itself.
    names: fn(Call) -> &'static str,
    pub resources: Option<PathBuf>,
    pub core: Core,
    /// `design_file` and `current_profile_file` as fmi2GetString hands them out: valid until
    /// the next call that sets them.
    strings_c: [CString; 2],
}

/// How far a communication point may stray from the instance's time `t`, or a step `h`'s end
/// beyond stopTime `t`: the rounding of a master's time, never a real step. Sixteen units in
/// the last place of `t` cover a master that forms its times as t0 + n·h where another adds
/// its steps (at a Unix-epoch start time, 1.7e9 s, that is 4 µs; at 1200 s, 4e-12 s); 1e-9 of
/// the step covers a master that takes times within a relative 1e-9 as equal (FMPy) and so
/// ends a step that much past stopTime.
fn time_tolerance(t: f64, h: f64) -> f64 {
    let a = t.abs();
    16.0 * (a.next_up() - a) + 1e-9 * h
}

/// The longest communication step accepted [s]: one day. The model runs at 2000 to 3000 times
/// real time (docs/performance.md; 1000 at the least), so a day takes 30 to 45 s of wall time
/// (90 s at worst), during which the
/// call cannot be interrupted (fmi2CancelStep needs asynchronous steps). No study of a moored
/// turbine needs a longer single step; a larger one is a wrong unit or an unset variable in
/// the master, and would hang it for hours, or for ever at 1e30 s.
pub const MAX_STEP: f64 = 86_400.0;

/// The fmi2Get call of a type, for the messages `get` logs itself.
fn getter(ty: VarType) -> Call {
    match ty {
        VarType::Real => Call::GetReal,
        VarType::Integer => Call::GetInteger,
        VarType::Boolean => Call::GetBoolean,
        VarType::String => Call::GetString,
    }
}

/// The derivative order `order` of argument k: 1, or an error saying why not (`higher`: why
/// not above 1).
fn check_order(k: usize, order: i32, higher: &str) -> Result<(), String> {
    match order {
        1 => Ok(()),
        0 => Err(format!(
            "order[{k}] is 0, which is not allowed: 1 means the first derivative"
        )),
        _ => Err(format!("order[{k}] is {order}: {higher}")),
    }
}

impl Instance {
    pub fn new(
        logger: Logger,
        resources: Option<PathBuf>,
        names: fn(Call) -> &'static str,
    ) -> Self {
        Instance {
            logger,
            names,
            resources,
            core: Core::new(),
            strings_c: Default::default(),
        }
    }

    /// The table row of `vr`, if it has type `ty`.
    fn variable(vr: u32, ty: VarType) -> Result<(usize, &'static VariableInfo), String> {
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
        // fmi2Boolean is an int: anything but the two constants is a master's bug, not "true".
        if v.ty == VarType::Boolean && x != 0.0 && x != 1.0 {
            return Err(format!(
                "{} (vr {}): {x} is neither true (1) nor false (0)",
                v.name, v.vr
            ));
        }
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
            let file = self.core.file_design()?;
            self.core.design = file.clone().map(|d| (self.core.design_file.clone(), d));
            let profile = self.core.file_profile()?;
            self.core.current_profile = profile
                .clone()
                .map(|p| (self.core.current_profile_file.clone(), p));
            let files = Files {
                design: file.as_deref(),
                current_profile: profile.as_ref(),
            };
            let (sim, warning) = Simulation::of_files(
                files,
                self.core.values.parameters()?,
                self.core.values.inputs()?,
                self.core.start_time,
            )?;
            self.core.values.store_outputs(&sim.outputs());
            self.core.values.store_probes(&sim.probes());
            self.core.probes_fresh = true;
            self.core.simulation = Some(sim);
            self.core.start_warning = warning;
            self.core.dirty = false;
        }
        Ok(())
    }

    /// Reads variables of type `ty`, each converted from its f64 slot by `put`. A reference
    /// that appears twice is read twice and answered with fmi2Warning: the standard allows
    /// it, but a master that asks so has probably mixed up its lists. fmi2GetReal runs every
    /// step, so no heap: one flag per table row on the stack.
    pub fn get<T>(
        &mut self,
        ty: VarType,
        vrs: &[u32],
        out: &mut [T],
        put: impl Fn(f64) -> T,
    ) -> Result<Status, String> {
        let (mut outputs, mut probes) = (false, false);
        let mut seen = [false; VARIABLES.len()];
        let mut twice = None;
        for &vr in vrs {
            let (i, v) = Self::variable(vr, ty)?;
            outputs |= v.causality == Causality::Output;
            probes |= Values::is_probe(i);
            if std::mem::replace(&mut seen[i], true) && twice.is_none() {
                twice = Some(v);
            }
        }
        // Only outputs need the model built: parameters and inputs read back as set, even
        // while another parameter is still invalid.
        if outputs && self.core.state == State::InitializationMode {
            self.prepare()?;
        }
        if probes && !self.core.probes_fresh {
            if let Some(sim) = &self.core.simulation {
                self.core.values.store_probes(&sim.probes());
                self.core.probes_fresh = true;
            }
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = put(self.core.values.get(Self::variable(vr, ty)?.0));
        }
        match twice {
            None => Ok(Status::Ok),
            Some(v) => {
                let why = format!(
                    "value reference {} ({}) appears more than once in vr[]; every place got its value",
                    v.vr, v.name
                );
                self.report(Status::Warning, getter(ty), &why);
                Ok(Status::Warning)
            }
        }
    }

    /// Writes variables of type `ty`, each converted to its f64 slot by `take`; all or none.
    pub fn set<T: Copy>(
        &mut self,
        ty: VarType,
        vrs: &[u32],
        values: &[T],
        take: impl Fn(T) -> f64,
    ) -> Result<Status, String> {
        // Nothing to set leaves a simulation built in initialization mode valid.
        if vrs.is_empty() {
            return Ok(Status::Ok);
        }
        let mut seen = [false; VARIABLES.len()];
        for (&vr, &x) in vrs.iter().zip(values) {
            let (i, v) = Self::variable(vr, ty)?;
            // Two values for one variable: whichever won would be a guess.
            if std::mem::replace(&mut seen[i], true) {
                return Err(format!(
                    "value reference {vr} ({}) appears twice in vr[]",
                    v.name
                ));
            }
            self.check_settable(v)?;
            Self::check_value(v, take(x))?;
        }
        // What the values were, so that a simulation refusing the new inputs leaves them so.
        let mut previous = [0.0; VARIABLES.len()];
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = Self::variable(vr, ty)?.0;
            previous[i] = self.core.values.get(i);
            self.core.values.set(i, take(x));
        }
        match (self.core.state, self.core.simulation.as_mut()) {
            (State::StepComplete, Some(sim)) => {
                let taken = self
                    .core
                    .values
                    .inputs()
                    .and_then(|inputs| sim.set_inputs(inputs));
                if let Err(why) = taken {
                    for &vr in vrs {
                        let i = Self::variable(vr, ty)?.0;
                        self.core.values.set(i, previous[i]);
                    }
                    return Err(why);
                }
                self.core.values.store_outputs(&sim.outputs());
                self.core.probes_fresh = false;
            }
            _ => self.core.dirty = true,
        }
        Ok(Status::Ok)
    }

    /// Sets first derivatives of continuous Real inputs (`order` 1), which the next
    /// fmi2DoStep ramps them at; all or none. fmi2SetReal leaves them as they are.
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status, String> {
        let mut seen = [false; VARIABLES.len()];
        for (k, ((&vr, &order), &x)) in vrs.iter().zip(orders).zip(values).enumerate() {
            let (i, v) = Self::variable(vr, VarType::Real)?;
            if v.causality != Causality::Input || v.variability != Variability::Continuous {
                return Err(format!(
                    "{} (vr {vr}) is not a continuous input: only inputs take derivatives",
                    v.name
                ));
            }
            check_order(
                k,
                order,
                "the inputs ramp linearly over a step (canInterpolateInputs), so this FMU takes first derivatives only",
            )?;
            if !x.is_finite() {
                return Err(format!(
                    "{} (vr {vr}): the derivative {x} is not a finite number",
                    v.name
                ));
            }
            if std::mem::replace(&mut seen[i], true) {
                return Err(format!(
                    "value reference {vr} ({}) appears twice in vr[]",
                    v.name
                ));
            }
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = Self::variable(vr, VarType::Real)?.0;
            self.core.input_rates.set(i, x);
        }
        Ok(Status::Ok)
    }

    /// The first derivatives of outputs that have one (`order` 1), at the instance's time,
    /// with the inputs' derivatives as set now.
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Result<Status, String> {
        for (k, (&vr, &order)) in vrs.iter().zip(orders).enumerate() {
            let (_, v) = Self::variable(vr, VarType::Real)?;
            if v.causality != Causality::Output {
                return Err(format!("{} (vr {vr}) is not an output", v.name));
            }
            if !v.derivative {
                return Err(format!(
                    "{} (vr {vr}) has no output derivative; the outputs that have one are listed in the FMU's documentation",
                    v.name
                ));
            }
            check_order(k, order, "maxOutputDerivativeOrder is 1")?;
        }
        if vrs.is_empty() {
            return Ok(Status::Ok);
        }
        if self.core.state == State::Error {
            return Err(
                "the last fmi2DoStep failed: the outputs are those of the step before, whose derivatives the model no longer holds"
                    .into(),
            );
        }
        let sim = self
            .core
            .simulation
            .as_ref()
            .expect("a state after initialization has a simulation");
        let rates = sim.output_rates(&self.core.input_rates.inputs()?);
        for (o, &vr) in out.iter_mut().zip(vrs) {
            let (i, v) = Self::variable(vr, VarType::Real)?;
            let x = output_rate(i, &rates).expect("checked to have a derivative");
            if !x.is_finite() {
                return Err(format!(
                    "the derivative of {} (vr {vr}) is not finite ({x}) at t = {} s",
                    v.name,
                    sim.time()
                ));
            }
            *o = x;
        }
        Ok(Status::Ok)
    }

    /// The String variable of value reference `vr` (checked to be one): its place among the
    /// instance's C strings and its value.
    fn string_of(&mut self, vr: u32) -> (usize, &mut String) {
        match vr {
            vr::DESIGN_FILE => (0, &mut self.core.design_file),
            vr::CURRENT_PROFILE_FILE => (1, &mut self.core.current_profile_file),
            _ => unreachable!("value reference {vr} was checked to be a String's"),
        }
    }

    /// Reads String variables: `design_file` and `current_profile_file`.
    pub fn get_strings(
        &mut self,
        vrs: &[u32],
        out: &mut [*const libc::c_char],
    ) -> Result<Status, String> {
        for &vr in vrs {
            Self::variable(vr, VarType::String)?;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            let name = Self::variable(vr, VarType::String)?.1.name;
            let (k, value) = self.string_of(vr);
            // fmi2SetString cannot pass a NUL; only a forged FMU state could hold one.
            let c = CString::new(value.as_str())
                .map_err(|_| format!("{name} holds a NUL character"))?;
            if self.strings_c[k] != c {
                self.strings_c[k] = c;
            }
            *o = self.strings_c[k].as_ptr();
        }
        Ok(Status::Ok)
    }

    /// Writes String variables (the design and current profile files); all or none. The files
    /// are read when the simulation is built, so that an unreadable one fails
    /// fmi2ExitInitializationMode.
    pub fn set_strings(&mut self, vrs: &[u32], values: &[&str]) -> Result<Status, String> {
        if let Some(k) = (1..vrs.len()).find(|&k| vrs[..k].contains(&vrs[k])) {
            return Err(format!("value reference {} appears twice in vr[]", vrs[k]));
        }
        for &vr in vrs {
            let (_, v) = Self::variable(vr, VarType::String)?;
            self.check_settable(v)?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            let (_, value) = self.string_of(vr);
            if *value != x {
                *value = x.to_string();
                self.core.dirty = true;
            }
        }
        Ok(Status::Ok)
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<Status, String> {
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
        self.core.dirty = true;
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
        self.log_design();
        self.log_ocean();
        self.core.state = State::StepComplete;
        let depth_control = self
            .core
            .simulation
            .as_ref()
            .is_some_and(|sim| sim.parameters().depth_control);
        if depth_control {
            self.logger.log(
                Status::Ok,
                CATEGORY_EVENTS,
                &format!(
                    "{}: depth_control is on: the PI controller sets both fill commands from the depth error from now on, and fill_fore and fill_aft are ignored (the start is their static equilibrium)",
                    self.name_of(Call::ExitInitializationMode)
                ),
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

    /// Logs (logEvents) the measured current profile and the sea the run has, if any.
    fn log_ocean(&self) {
        let Some(sim) = &self.core.simulation else {
            return;
        };
        if let Some(p) = sim.flow().profile() {
            let ((d0, d1), (t0, t1)) = (p.depth_span(), p.time_span());
            let ignored = if p.has_direction() {
                "flow_speed and flow_direction are ignored"
            } else {
                "flow_speed is ignored, flow_direction turns it"
            };
            let span = match p.is_steady() {
                true => "steady".to_string(),
                false => format!("{t0} to {t1} s"),
            };
            let message = format!(
                "{}: the current is the profile of {:?}, {d0} to {d1} m deep, {span}: {ignored}",
                self.name_of(Call::ExitInitializationMode),
                self.core.current_profile_file
            );
            self.logger.log(Status::Ok, CATEGORY_EVENTS, &message);
        }
        if let Some(w) = sim.flow().waves() {
            let s = w.spec();
            let f: Vec<f64> = w.components().map(|c| c.frequency).collect();
            let message = format!(
                "{}: waves: JONSWAP Hs {} m, Tp {} s, gamma {}, heading {} rad, seed {}, {} components from {:.4} to {:.4} Hz over {} m of water",
                self.name_of(Call::ExitInitializationMode),
                s.significant_height,
                s.peak_period,
                s.gamma,
                s.heading,
                s.seed,
                f.len(),
                f.iter().cloned().fold(f64::INFINITY, f64::min),
                f.iter().cloned().fold(0.0, f64::max),
                s.water_depth
            );
            self.logger.log(Status::Ok, CATEGORY_EVENTS, &message);
        }
    }

    /// Logs (logEvents) which design the built simulation is of and where each design
    /// parameter's value came from.
    fn log_design(&self) {
        let Some(sim) = &self.core.simulation else {
            return;
        };
        let (design, from_file) = (sim.design(), !self.core.design_file.is_empty());
        let values = design_values(design, sim.parameters(), from_file);
        let source = match from_file {
            false => "the built-in design (resources/designs/seed.toml)".to_string(),
            true => format!("design file {:?}", self.core.design_file),
        };
        let message = if !from_file && values.iter().all(|v| v.origin == Origin::BuiltIn) {
            format!(
                "{}: design \"{}\" from {source}, every design parameter at its start value",
                self.name_of(Call::ExitInitializationMode),
                design.name
            )
        } else {
            let each: Vec<String> = values
                .iter()
                .map(|v| {
                    let from = match v.origin {
                        Origin::BuiltIn => "built-in",
                        Origin::File => "file",
                        Origin::Parameter => "parameter",
                    };
                    match v.unit {
                        "1" => format!("{} = {} ({from})", v.name, v.value),
                        unit => format!("{} = {} {unit} ({from})", v.name, v.value),
                    }
                })
                .collect();
            format!(
                "{}: design \"{}\" from {source}; design parameters: {}",
                self.name_of(Call::ExitInitializationMode),
                design.name,
                each.join(", ")
            )
        };
        self.logger.log(Status::Ok, CATEGORY_EVENTS, &message);
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communicationStepSize {h} must be positive and finite"
            ));
        }
        if h > MAX_STEP {
            return Err(format!(
                "communicationStepSize {h} s is longer than the {MAX_STEP} s (one day) this FMU takes in one step"
            ));
        }
        let sim = self
            .core
            .simulation
            .as_mut()
            .expect("StepComplete has a simulation");
        let now = sim.time();
        if !t.is_finite() || (t - now).abs() > time_tolerance(now, h) {
            return Err(format!(
                "currentCommunicationPoint {t} does not match the instance time {now}"
            ));
        }
        // FMI 2.0 §2.1.6, fmi2SetupExperiment: "if the environment tries to compute past
        // stopTime the FMU has to return fmi2Status = fmi2Error".
        if let Some(stop) = self.core.stop_time {
            if t + h > stop + time_tolerance(stop, h) {
                return Err(format!(
                    "communicationStepSize {h} s from {t} s would pass the stopTime {stop} s set by fmi2SetupExperiment"
                ));
            }
        }
        // A ramp must stay within its input's range: refused before anything moves.
        let rates = &self.core.input_rates;
        let ramped = (0..VARIABLES.len()).any(|i| rates.get(i) != 0.0);
        if ramped {
            for (i, v) in VARIABLES.iter().enumerate() {
                let (x, rate) = (self.core.values.get(i), rates.get(i));
                let end = x + rate * h;
                if rate != 0.0 && !(end >= v.min && end <= v.max) {
                    return Err(format!(
                        "{} (vr {}) would ramp from {x} at its derivative {rate} to {end} by the step's end, outside [{}, {}]",
                        v.name, v.vr, v.min, v.max
                    ));
                }
            }
        }
        // Refused before anything moves: a step that would run for hours.
        sim.substeps(h)?;
        sim.set_time(t);
        let stepped = match ramped {
            true => sim.advance_ramped(h, &self.core.input_rates.inputs()?),
            false => sim.advance(h),
        };
        if let Err(e) = stepped {
            self.core.state = State::Error;
            return Err(e);
        }
        // The inputs end the step at their ramps' ends, as the simulation took them, and the
        // derivatives were for this step.
        if ramped {
            for i in 0..VARIABLES.len() {
                let rate = self.core.input_rates.get(i);
                if rate != 0.0 {
                    let x = self.core.values.get(i);
                    self.core.values.set(i, x + rate * h);
                    self.core.input_rates.set(i, 0.0);
                }
            }
        }
        let outputs = sim.outputs();
        // Checked before they are stored, so that a non-finite value is never read back.
        if let Some(name) = Values::non_finite_output(&outputs) {
            self.core.state = State::Error;
            return Err(format!(
                "output {name} became non-finite in the step to {} s; the outputs keep their values from the step before",
                sim.time()
            ));
        }
        self.core.values.store_outputs(&outputs);
        self.core.probes_fresh = false;
        let past = sim
            .flow()
            .profile()
            .map(|p| p.time_span().1)
            .filter(|&last| sim.time() > last);
        match past {
            Some(last) if !self.core.profile_end_reported => {
                self.core.profile_end_reported = true;
                let why = format!(
                    "the run passed the current profile's last time ({last} s) in the step to {:.3} s: from there on the current is the profile's last, held",
                    self.core.simulation.as_ref().unwrap().time()
                );
                self.report(Status::Warning, Call::DoStep, &why);
                Ok(Status::Warning)
            }
            _ => Ok(Status::Ok),
        }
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

    /// Logs a message of `status` for `call`, under the name of its function in this
    /// instance's API.
    pub fn report(&self, status: Status, call: Call, message: &str) {
        self.report_as(status, self.name_of(call), message);
    }

    fn name_of(&self, call: Call) -> &'static str {
        (self.names)(call)
    }

    /// Logs a message of `status` for the function `name`.
    pub fn report_as(&self, status: Status, name: &str, message: &str) {
        self.logger.status(status, &format!("{name}: {message}"));
    }
}
