//! What an FMU state holds, and its serialized form: a versioned binary blob
//! `MAGIC (8) | format version (u32 LE) | GUID length (u32 LE) | GUID | payload length (u64 LE) |
//! payload (postcard of the [`Snapshot`]) | SHA-256 of all that precedes (32)`. The snapshot
//! holds the values of the variables and the simulation's state, no constant: those the
//! parameters rebuild. Anything else is
//! refused: the digest catches the flipped bit that would otherwise decode into a wrong state,
//! and a well-formed blob of a snapshot that no instance can have saved is refused too.

use super::state::State;
use super::values::Values;
use super::variables::{index_of, Causality, VarType, Variability, GUID, VARIABLES};
use crate::design::{self, Design};
use crate::model::{CurrentProfile, Files, Simulation, SimulationState};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::sync::Arc;

const MAGIC: &[u8; 8] = b"DROCTFMU";
/// The payload's format: 11 holds the rated control's one integral in the assembly instead of
/// one per rotor; 10 adds the input derivatives set for the next step; 9 each rotor's
/// rated-control integral; 8 the turbulence field's record and the rotors' layout in its spec;
/// 7 each rotor's actual blade pitch and, since 5, the current profile file's name and the
/// turbulence field's direction; 5 added the design file's name to 4, which holds each part's
/// state and none of their constants, which the parameters and the files rebuild (3 held the
/// whole simulation).
const FORMAT_VERSION: u32 = 11;
const DIGEST: usize = 32;
/// No honest payload comes near this; a larger length field is corrupt.
const MAX_PAYLOAD: u64 = 1 << 30;

/// Everything of an instance that its calls change: the FMI state, the values of all
/// variables, the experiment and the simulation.
#[derive(Clone, Debug)]
pub struct Core {
    pub state: State,
    pub values: Values,
    /// The derivative fmi2SetRealInputDerivatives set for each input (0 for the others and
    /// for none), slot by slot as `values`: the next fmi2DoStep ramps the inputs at them and
    /// then sets them back to 0.
    pub input_rates: Values,
    /// The String parameter `design_file` ("" for the built-in design).
    pub design_file: String,
    /// The design of the file `design_file` named when it was last read, with that name.
    pub design: Option<(String, Arc<Design>)>,
    /// The String parameter `current_profile_file` ("" for none).
    pub current_profile_file: String,
    /// The profile of the file `current_profile_file` named when it was last read, with that
    /// name.
    pub current_profile: Option<(String, Arc<CurrentProfile>)>,
    /// The run passed the current profile's last time and said so.
    pub profile_end_reported: bool,
    /// The probes' velocities in `values` are those of the present state and inputs: they
    /// are sampled when read, and only then.
    pub probes_fresh: bool,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Built in initialization mode when first needed, present from
    /// fmi2ExitInitializationMode on.
    pub simulation: Option<Simulation>,
    /// A parameter or input changed since `simulation` was built.
    pub dirty: bool,
    /// Why the requested start could not be had, once per build.
    pub start_warning: Option<String>,
}

impl Default for Core {
    fn default() -> Self {
        Self::new()
    }
}

impl Core {
    pub fn new() -> Self {
        Core {
            state: State::Instantiated,
            values: Values::start(),
            input_rates: Values::zeros(),
            design_file: String::new(),
            design: None,
            current_profile_file: String::new(),
            current_profile: None,
            profile_end_reported: false,
            probes_fresh: false,
            start_time: 0.0,
            stop_time: None,
            simulation: None,
            dirty: true,
            start_warning: None,
        }
    }

    /// The design `design_file` names, none for the built-in design: the one read before if
    /// the name is the same, else read now.
    pub fn file_design(&self) -> Result<Option<Arc<Design>>, String> {
        design_named(&self.design_file, &self.design)
    }

    /// The profile `current_profile_file` names, if any: the one read before if the name is
    /// the same, else read now.
    pub fn file_profile(&self) -> Result<Option<Arc<CurrentProfile>>, String> {
        profile_named(&self.current_profile_file, &self.current_profile)
    }
}

/// What the file parameter `what` = `name` (a path or a file: URI) holds, none for "": `read`
/// if it was read under that name, else `load`ed now.
fn file_named<T>(
    what: &str,
    name: &str,
    read: &Option<(String, Arc<T>)>,
    load: impl FnOnce(&std::path::Path) -> Result<T, String>,
) -> Result<Option<Arc<T>>, String> {
    if name.is_empty() {
        return Ok(None);
    }
    if let Some((read_as, x)) = read {
        if read_as == name {
            return Ok(Some(x.clone()));
        }
    }
    let path = if name.starts_with("file:") {
        super::uri::resource_path(name)
            .ok_or_else(|| format!("{what} {name:?} is not a file URI this FMU can read"))?
    } else {
        std::path::PathBuf::from(name)
    };
    Ok(Some(Arc::new(load(&path)?)))
}

/// The design of the file `name`, none for "" (the built-in design).
fn design_named(
    name: &str,
    read: &Option<(String, Arc<Design>)>,
) -> Result<Option<Arc<Design>>, String> {
    file_named("design_file", name, read, design::load)
}

/// The current profile of the file `name`, none for "".
fn profile_named(
    name: &str,
    read: &Option<(String, Arc<CurrentProfile>)>,
) -> Result<Option<Arc<CurrentProfile>>, String> {
    file_named("current_profile_file", name, read, CurrentProfile::read)
}

/// An FMU state, as fmi2GetFMUstate hands it to the importer and the blob holds it: a Core
/// whose simulation is reduced to its state, present only when it is current.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    state: State,
    values: Values,
    /// The input derivatives that are set, by value reference: none, mostly.
    input_derivatives: Vec<(u32, f64)>,
    design_file: String,
    current_profile_file: String,
    start_time: f64,
    stop_time: Option<f64>,
    simulation: Option<SimulationState>,
    start_warning: Option<String>,
}

impl Snapshot {
    /// The FMU state of `core`. A simulation built before a parameter changed is left out:
    /// the next read or initialization rebuilds it anyway.
    pub fn of(core: &Core) -> Snapshot {
        Snapshot {
            state: core.state,
            values: core.values.clone(),
            input_derivatives: VARIABLES
                .iter()
                .enumerate()
                .map(|(i, v)| (v.vr, core.input_rates.get(i)))
                .filter(|&(_, rate)| rate != 0.0)
                .collect(),
            design_file: core.design_file.clone(),
            current_profile_file: core.current_profile_file.clone(),
            start_time: core.start_time,
            stop_time: core.stop_time,
            simulation: match &core.simulation {
                Some(sim) if !core.dirty => Some(sim.state()),
                _ => None,
            },
            start_warning: core.start_warning.clone(),
        }
    }

    /// The Core this FMU state restores, in place of `current`: its simulation rebuilt from
    /// the parameters and the design, or, when `current`'s simulation is of the same
    /// parameters and files, that one's constants put into the saved state. `current` is not
    /// changed. Each file is read again unless `current` read the same one.
    pub fn restore(&self, current: &Core) -> Result<Core, String> {
        let same_file = self.design_file == current.design_file
            && self.current_profile_file == current.current_profile_file;
        let file = design_named(&self.design_file, &current.design)?;
        let profile = profile_named(&self.current_profile_file, &current.current_profile)?;
        let simulation = match &self.simulation {
            None => None,
            Some(x) => {
                let parameters = self.values.parameters()?;
                let inputs = self.values.inputs()?;
                Some(match &current.simulation {
                    Some(sim) if same_file && *sim.parameters() == parameters => {
                        let mut sim = sim.clone();
                        sim.set_state(inputs, x.clone())?;
                        sim
                    }
                    _ => {
                        let files = Files {
                            design: file.as_deref(),
                            current_profile: profile.as_ref(),
                        };
                        Simulation::restore(files, parameters, inputs, x.clone())?
                    }
                })
            }
        };
        let mut input_rates = Values::zeros();
        for &(vr, rate) in &self.input_derivatives {
            let i = index_of(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
            input_rates.set(i, rate);
        }
        Ok(Core {
            state: self.state,
            values: self.values.clone(),
            input_rates,
            design_file: self.design_file.clone(),
            design: file.map(|d| (self.design_file.clone(), d)),
            current_profile_file: self.current_profile_file.clone(),
            current_profile: profile.map(|p| (self.current_profile_file.clone(), p)),
            profile_end_reported: false,
            probes_fresh: false,
            start_time: self.start_time,
            stop_time: self.stop_time,
            dirty: simulation.is_none(),
            simulation,
            start_warning: self.start_warning.clone(),
        })
    }

    pub fn serialize(&self) -> Result<Vec<u8>, String> {
        let payload = postcard::to_stdvec(self)
            .map_err(|e| format!("cannot serialize the FMU state: {e}"))?;
        let mut blob = Vec::with_capacity(8 + 4 + 4 + GUID.len() + 8 + payload.len());
        blob.extend_from_slice(MAGIC);
        blob.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        blob.extend_from_slice(&(GUID.len() as u32).to_le_bytes());
        blob.extend_from_slice(GUID.as_bytes());
        blob.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        blob.extend_from_slice(&payload);
        let digest = Sha256::digest(&blob);
        blob.extend_from_slice(&digest);
        Ok(blob)
    }

    pub fn deserialize(blob: &[u8]) -> Result<Snapshot, String> {
        if blob.len() < MAGIC.len() + DIGEST {
            return Err("FMU state is truncated".into());
        }
        let (body, digest) = blob.split_at(blob.len() - DIGEST);
        let mut r = Reader(body);
        if r.take(8)? != MAGIC {
            return Err("not an FMU state of DualRotorOCT (wrong magic)".into());
        }
        if Sha256::digest(body).as_slice() != digest {
            return Err("FMU state is damaged (its SHA-256 does not match)".into());
        }
        let version = u32::from_le_bytes(r.take(4)?.try_into().unwrap());
        if version < FORMAT_VERSION {
            return Err(format!(
                "FMU state format version {version} was written by an older build of DualRotorOCT; this build reads version {FORMAT_VERSION} only"
            ));
        }
        if version != FORMAT_VERSION {
            return Err(format!(
                "FMU state format version {version}, this FMU reads {FORMAT_VERSION}"
            ));
        }
        let guid_len = u32::from_le_bytes(r.take(4)?.try_into().unwrap()) as usize;
        if guid_len > 256 {
            return Err(format!("GUID length {guid_len} is absurd"));
        }
        let guid = r.take(guid_len)?;
        if guid != GUID.as_bytes() {
            return Err(format!(
                "FMU state of another model interface (GUID {}), this FMU is {GUID}",
                String::from_utf8_lossy(guid)
            ));
        }
        let len = u64::from_le_bytes(r.take(8)?.try_into().unwrap());
        if len > MAX_PAYLOAD {
            return Err(format!("payload length {len} is absurd"));
        }
        let payload = r.take(len as usize)?;
        if !r.0.is_empty() {
            return Err(format!("{} trailing bytes after the FMU state", r.0.len()));
        }
        let snapshot: Snapshot =
            postcard::from_bytes(payload).map_err(|e| format!("corrupt FMU state payload: {e}"))?;
        snapshot.check_consistent()?;
        Ok(snapshot)
    }

    /// What every FMU state that fmi2GetFMUstate saves satisfies. A digest is no signature: a
    /// blob built by other means can hold anything, and restoring such a state would make the
    /// instance panic at its next read or step (an index past the values, a step without a
    /// simulation) or accept no call again (Fatal).
    fn check_consistent(&self) -> Result<(), String> {
        for (name, value) in [
            ("design_file", &self.design_file),
            ("current_profile_file", &self.current_profile_file),
        ] {
            if value.contains('\0') {
                return Err(format!(
                    "corrupt FMU state payload: {name} holds a NUL character"
                ));
            }
        }
        if self.values.slots() != VARIABLES.len() {
            return Err(format!(
                "FMU state holds {} values, this FMU has {} variables",
                self.values.slots(),
                VARIABLES.len()
            ));
        }
        match self.state {
            State::Fatal | State::StepInProgress => Err(format!(
                "FMU state in state {:?}, where fmi2GetFMUstate cannot be called",
                self.state
            )),
            State::Instantiated | State::InitializationMode => Ok(()),
            _ if self.simulation.is_none() => Err(format!(
                "FMU state in state {:?} without a simulation, which initialization builds",
                self.state
            )),
            _ => Ok(()),
        }?;
        // Every input and parameter within its declared range (a `solver_step` of 1e-300
        // would stall the next step), as strictly as fmi2Set checks them; every output
        // finite, as fmi2DoStep stores them, or not yet computed (NaN) while there is no
        // simulation.
        for (i, v) in VARIABLES.iter().enumerate() {
            let x = self.values.get(i);
            if v.causality == Causality::Output {
                if !(x.is_finite() || (x.is_nan() && self.simulation.is_none())) {
                    return Err(format!(
                        "corrupt FMU state payload: output {} = {x} is not a value it can take",
                        v.name
                    ));
                }
                continue;
            }
            // A file's name is a string of any value; its slot holds no number.
            if !matches!(v.causality, Causality::Input | Causality::Parameter)
                || v.ty == VarType::String
            {
                continue;
            }
            let typed = match v.ty {
                VarType::Integer => x.fract() == 0.0,
                VarType::Boolean => x == 0.0 || x == 1.0,
                _ => true,
            };
            if !(x.is_finite() && typed && x >= v.min && x <= v.max) {
                return Err(format!(
                    "corrupt FMU state payload: {} = {x} is not a value it can take",
                    v.name
                ));
            }
        }
        // Each input derivative of a continuous Real input, once, finite and not 0 (which
        // fmi2GetFMUstate leaves out).
        for (k, &(vr, rate)) in self.input_derivatives.iter().enumerate() {
            let input = index_of(vr).map(|i| &VARIABLES[i]).filter(|v| {
                v.causality == Causality::Input
                    && v.ty == VarType::Real
                    && v.variability == Variability::Continuous
            });
            let again = self.input_derivatives[..k].iter().any(|&(w, _)| w == vr);
            if input.is_none() || again || !rate.is_finite() || rate == 0.0 {
                return Err(format!(
                    "corrupt FMU state payload: a derivative {rate} of value reference {vr} is not one an input can have"
                ));
            }
        }
        if let Some(x) = &self.simulation {
            x.check_fits(&self.values.parameters()?)
                .map_err(|e| format!("corrupt FMU state payload: {e}"))?;
        }
        Ok(())
    }
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err("FMU state is truncated".into());
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Inputs, Parameters};

    /// A core past initialization whose simulation has run `seconds`.
    fn stepped(parameters: Parameters, seconds: f64) -> Core {
        let mut core = Core::new();
        let (mut sim, _) = Simulation::new(parameters, Inputs::default(), 0.0).unwrap();
        sim.advance(seconds).unwrap();
        core.values.store_outputs(&sim.outputs());
        core.values.store_probes(&sim.probes());
        core.simulation = Some(sim);
        core.state = State::StepComplete;
        core.dirty = false;
        core
    }

    #[test]
    fn round_trip_and_every_corruption_refused() {
        let blob = Snapshot::of(&stepped(Parameters::default(), 10.0))
            .serialize()
            .unwrap();
        // Bytes, not values: unset outputs are NaN, which never compares equal.
        assert_eq!(
            Snapshot::deserialize(&blob).unwrap().serialize().unwrap(),
            blob
        );
        assert!(Snapshot::deserialize(&blob[..blob.len() - 1]).is_err());
        let mut longer = blob.clone();
        longer.push(0);
        assert!(Snapshot::deserialize(&longer).is_err());
        // A flipped payload bit decodes (a float changes) but the digest refuses it.
        let mut flipped = blob.clone();
        flipped[blob.len() / 2] ^= 4;
        let refused = Snapshot::deserialize(&flipped).unwrap_err();
        assert!(refused.contains("SHA-256"), "{refused}");
        // Each header check, on blobs resealed with a matching digest.
        let reseal = |mut b: Vec<u8>| {
            let n = b.len() - DIGEST;
            let d = Sha256::digest(&b[..n]);
            b[n..].copy_from_slice(&d);
            b
        };
        let refusal = |b: Vec<u8>| Snapshot::deserialize(&reseal(b)).unwrap_err();
        let mut magic = blob.clone();
        magic[0] ^= 1;
        assert!(refusal(magic).contains("magic"));
        let mut version = blob.clone();
        version[8] = 99;
        assert!(refusal(version).contains("version 99"));
        let mut older = blob.clone();
        older[8] = 3;
        let why = refusal(older);
        assert!(
            why.contains("version 3 was written by an older build"),
            "{why}"
        );
        let mut guid = blob.clone();
        guid[17] ^= 1;
        assert!(refusal(guid).contains("GUID"));
        let mut absurd = blob.clone();
        let at = 16 + GUID.len();
        absurd[at..at + 8].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(refusal(absurd).contains("absurd"));
        assert!(Snapshot::deserialize(&[]).is_err());
    }

    /// Steps `core`'s simulation by `h` and returns every output.
    fn outputs_after(core: &mut Core, h: f64) -> Values {
        let sim = core.simulation.as_mut().unwrap();
        sim.advance(h).unwrap();
        let mut values = Values::start();
        values.store_outputs(&sim.outputs());
        values.store_probes(&sim.probes());
        values
    }

    #[test]
    fn a_restored_state_steps_on_bit_for_bit() {
        // Turbulent, so that the field is rebuilt from its spec on the fresh path.
        let parameters = Parameters {
            turbulence_intensity: 0.1,
            ..Parameters::default()
        };
        let mut original = stepped(parameters.clone(), 30.0);
        let snapshot = Snapshot::of(&original);
        let blob = snapshot.serialize().unwrap();
        // Into the instance it came from (its constants kept), and into a fresh one (all
        // rebuilt from the blob).
        let mut same = snapshot.restore(&original).unwrap();
        let fresh = Snapshot::deserialize(&blob).unwrap();
        let mut rebuilt = fresh.restore(&Core::new()).unwrap();
        let expected = outputs_after(&mut original, 20.0);
        for (name, core) in [("same", &mut same), ("rebuilt", &mut rebuilt)] {
            let got = outputs_after(core, 20.0);
            for (i, v) in VARIABLES.iter().enumerate() {
                if v.causality == Causality::Output {
                    assert_eq!(
                        got.get(i).to_bits(),
                        expected.get(i).to_bits(),
                        "{name}: {}",
                        v.name
                    );
                }
            }
        }
    }

    #[test]
    fn a_state_that_does_not_fit_its_parameters_is_refused() {
        let snapshot = Snapshot::of(&stepped(Parameters::default(), 1.0));
        let mut other = snapshot.clone();
        other
            .values
            .set(crate::fmi::variables::slot::BLADE_ELEMENTS, 16.0);
        let blob = other.serialize().unwrap();
        let why = Snapshot::deserialize(&blob).unwrap_err();
        assert!(why.contains("45 elements is not 16"), "{why}");
        // 45 elements could be 5 on each of 9 blades of some design, not of this one's 3.
        other
            .values
            .set(crate::fmi::variables::slot::BLADE_ELEMENTS, 5.0);
        let blob = other.serialize().unwrap();
        let why = Snapshot::deserialize(&blob)
            .unwrap()
            .restore(&Core::new())
            .unwrap_err();
        assert!(why.contains("wake elements"), "{why}");
    }
}
