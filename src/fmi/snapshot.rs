//! What an FMU state holds, and its serialized form: a versioned binary blob
//! `MAGIC (8) | format version (u32 LE) | GUID length (u32 LE) | GUID | payload length (u64 LE) |
//! payload (postcard of the Core) | SHA-256 of all that precedes (32)`. Anything else is
//! refused: the digest catches the flipped bit that would otherwise decode into a wrong state,
//! and a well-formed blob of a Core that no instance can have saved is refused too.

use super::state::State;
use super::values::Values;
use super::variables::{Causality, VarType, GUID, VARIABLES};
use crate::model::Simulation;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

const MAGIC: &[u8; 8] = b"DROCTFMU";
const FORMAT_VERSION: u32 = 3;
const DIGEST: usize = 32;
/// No honest payload comes near this; a larger length field is corrupt.
const MAX_PAYLOAD: u64 = 1 << 30;

/// Everything of an instance that fmi2GetFMUstate saves: the FMI state, the values of all
/// variables and the physics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Core {
    pub state: State,
    pub values: Values,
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

impl Core {
    pub fn new() -> Self {
        Core {
            state: State::Instantiated,
            values: Values::start(),
            start_time: 0.0,
            stop_time: None,
            simulation: None,
            dirty: true,
            start_warning: None,
        }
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

    pub fn deserialize(blob: &[u8]) -> Result<Core, String> {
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
        let mut core: Core =
            postcard::from_bytes(payload).map_err(|e| format!("corrupt FMU state payload: {e}"))?;
        core.check_consistent()?;
        if let Some(sim) = core.simulation.as_mut() {
            sim.restore_tables()
                .map_err(|e| format!("corrupt FMU state payload: {e}"))?;
        }
        Ok(core)
    }

    /// What every Core that fmi2GetFMUstate saves satisfies. A digest is no signature: a
    /// blob built by other means can hold anything, and restoring such a Core would make
    /// the instance panic at its next read or step (an index past the values, a step
    /// without a simulation) or accept no call again (Fatal).
    fn check_consistent(&self) -> Result<(), String> {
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
            State::StepComplete
            | State::StepFailed
            | State::StepCanceled
            | State::Terminated
            | State::Error
                if self.simulation.is_none() =>
            {
                Err(format!(
                    "FMU state in state {:?} without a simulation, which initialization builds",
                    self.state
                ))
            }
            _ => Ok(()),
        }?;
        // Every input and parameter within its declared range, and past initialization a
        // simulation built from exactly those parameters: a `solver_step` of 1e-300 would
        // stall the next step.
        for (i, v) in VARIABLES.iter().enumerate() {
            if !matches!(v.causality, Causality::Input | Causality::Parameter) {
                continue;
            }
            let x = self.values.get(i);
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
        match &self.simulation {
            Some(_)
                if self.dirty
                    && !matches!(self.state, State::Instantiated | State::InitializationMode) =>
            {
                Err(format!(
                    "corrupt FMU state payload: changes pending in state {:?}",
                    self.state
                ))
            }
            Some(sim) if !self.dirty && *sim.parameters() != self.values.parameters() => Err(
                "corrupt FMU state payload: the simulation's parameters differ from the variables'"
                    .into(),
            ),
            _ => Ok(()),
        }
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

    #[test]
    fn round_trip_and_every_corruption_refused() {
        let mut core = Core::new();
        let (mut sim, _) =
            Simulation::new(core.values.parameters(), core.values.inputs(), 0.0).unwrap();
        sim.advance(10.0).unwrap();
        core.simulation = Some(sim);
        let blob = core.serialize().unwrap();
        // Bytes, not values: unset outputs are NaN, which never compares equal.
        assert_eq!(Core::deserialize(&blob).unwrap().serialize().unwrap(), blob);
        assert!(Core::deserialize(&blob[..blob.len() - 1]).is_err());
        let mut longer = blob.clone();
        longer.push(0);
        assert!(Core::deserialize(&longer).is_err());
        // A flipped payload bit decodes (a float changes) but the digest refuses it.
        let mut flipped = blob.clone();
        flipped[blob.len() / 2] ^= 4;
        let refused = Core::deserialize(&flipped).unwrap_err();
        assert!(refused.contains("SHA-256"), "{refused}");
        // Each header check, on blobs resealed with a matching digest.
        let reseal = |mut b: Vec<u8>| {
            let n = b.len() - DIGEST;
            let d = Sha256::digest(&b[..n]);
            b[n..].copy_from_slice(&d);
            b
        };
        let refusal = |b: Vec<u8>| Core::deserialize(&reseal(b)).unwrap_err();
        let mut magic = blob.clone();
        magic[0] ^= 1;
        assert!(refusal(magic).contains("magic"));
        let mut version = blob.clone();
        version[8] = 99;
        assert!(refusal(version).contains("version 99"));
        let mut guid = blob.clone();
        guid[17] ^= 1;
        assert!(refusal(guid).contains("GUID"));
        let mut absurd = blob.clone();
        let at = 16 + GUID.len();
        absurd[at..at + 8].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(refusal(absurd).contains("absurd"));
        assert!(Core::deserialize(&[]).is_err());
    }
}
