//! The FMI 3.0 Co-Simulation state machine (FMI 3.0 §4.2, without Event, Configuration and
//! Intermediate Update Mode, which this FMU does not have) over the states an instance shares
//! with FMI 2.0: FMI 3.0's Step Mode is FMI 2.0's StepComplete, and an FMI 3.0 instance never
//! reaches StepInProgress, StepFailed or StepCanceled. For every call, the states it is
//! allowed in.

use crate::fmi::guard::Checked;
use crate::fmi::state::{Call, State};

/// Every FMI 3.0 call that takes an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call3 {
    SetDebugLogging,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetFloat64,
    GetInt32,
    GetBoolean,
    GetString,
    SetFloat64,
    SetInt32,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeserializeFmuState,
    GetOutputDerivatives,
    DoStep,
    /// A function of FMI 3.0 that this FMU has no use for (`unsupported.rs`), by name: it
    /// answers fmi3Error with the reason in every state, so that the reason is what the
    /// importer reads rather than a call sequence.
    Unsupported(&'static str),
}

use State::*;

const fn mask(states: &[State]) -> u16 {
    let mut m = 0;
    let mut i = 0;
    while i < states.len() {
        m |= 1 << states[i] as u16;
        i += 1;
    }
    m
}

const ALIVE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
]);
/// Unlike FMI 2.0, FMI 3.0 lets Instantiated read the start values (§2.3.2); an output, which
/// has none, is refused there for that reason (`exports.rs`).
const READABLE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
]);
const SETTABLE: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);

impl Call3 {
    const fn allowed(self) -> u16 {
        match self {
            Call3::SetDebugLogging | Call3::Reset | Call3::Unsupported(_) => ALIVE,
            Call3::EnterInitializationMode => mask(&[Instantiated]),
            Call3::ExitInitializationMode => mask(&[InitializationMode]),
            Call3::Terminate | Call3::DoStep => mask(&[StepComplete]),
            Call3::GetFloat64 | Call3::GetInt32 | Call3::GetBoolean | Call3::GetString => READABLE,
            Call3::SetFloat64 | Call3::SetInt32 | Call3::SetBoolean | Call3::SetString => SETTABLE,
            Call3::GetFmuState
            | Call3::SetFmuState
            | Call3::FreeFmuState
            | Call3::SerializedFmuStateSize
            | Call3::SerializeFmuState
            | Call3::DeserializeFmuState => ALIVE,
            Call3::GetOutputDerivatives => mask(&[StepComplete, Terminated, Error]),
        }
    }
}

impl Checked for Call3 {
    fn name(self) -> &'static str {
        match self {
            Call3::SetDebugLogging => "fmi3SetDebugLogging",
            Call3::EnterInitializationMode => "fmi3EnterInitializationMode",
            Call3::ExitInitializationMode => "fmi3ExitInitializationMode",
            Call3::Terminate => "fmi3Terminate",
            Call3::Reset => "fmi3Reset",
            Call3::GetFloat64 => "fmi3GetFloat64",
            Call3::GetInt32 => "fmi3GetInt32",
            Call3::GetBoolean => "fmi3GetBoolean",
            Call3::GetString => "fmi3GetString",
            Call3::SetFloat64 => "fmi3SetFloat64",
            Call3::SetInt32 => "fmi3SetInt32",
            Call3::SetBoolean => "fmi3SetBoolean",
            Call3::SetString => "fmi3SetString",
            Call3::GetFmuState => "fmi3GetFMUState",
            Call3::SetFmuState => "fmi3SetFMUState",
            Call3::FreeFmuState => "fmi3FreeFMUState",
            Call3::SerializedFmuStateSize => "fmi3SerializedFMUStateSize",
            Call3::SerializeFmuState => "fmi3SerializeFMUState",
            Call3::DeserializeFmuState => "fmi3DeserializeFMUState",
            Call3::GetOutputDerivatives => "fmi3GetOutputDerivatives",
            Call3::DoStep => "fmi3DoStep",
            Call3::Unsupported(name) => name,
        }
    }

    fn allowed_in(self, state: State) -> bool {
        self.allowed() & (1 << state as u16) != 0
    }

    fn state_name(state: State) -> String {
        match state {
            StepComplete => "StepMode".into(),
            other => format!("{other:?}"),
        }
    }
}

/// The FMI 3.0 name of an FMI 2.0 call that the shared instance reports under its own name.
pub fn name_of(call: Call) -> &'static str {
    match call {
        Call::GetReal => "fmi3GetFloat64",
        Call::GetInteger => "fmi3GetInt32",
        Call::GetBoolean => "fmi3GetBoolean",
        Call::GetString => "fmi3GetString",
        Call::ExitInitializationMode => "fmi3ExitInitializationMode",
        Call::DoStep => "fmi3DoStep",
        other => unreachable!("{other:?} is not reported by the instance itself"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_follow_the_standard_table() {
        assert!(Call3::DoStep.allowed_in(StepComplete));
        assert!(!Call3::DoStep.allowed_in(InitializationMode));
        assert!(!Call3::DoStep.allowed_in(Terminated));
        assert!(Call3::EnterInitializationMode.allowed_in(Instantiated));
        assert!(!Call3::EnterInitializationMode.allowed_in(StepComplete));
        assert!(Call3::GetFloat64.allowed_in(Instantiated));
        assert!(Call3::SetFloat64.allowed_in(Instantiated));
        assert!(!Call3::SetFloat64.allowed_in(Terminated));
        assert!(!Call3::Terminate.allowed_in(Instantiated));
        assert!(Call3::Reset.allowed_in(Error));
        assert_eq!(Call3::state_name(StepComplete), "StepMode");
        for call in [
            Call3::GetFloat64,
            Call3::DoStep,
            Call3::Reset,
            Call3::Unsupported("x"),
        ] {
            assert!(!call.allowed_in(Fatal), "{call:?} in Fatal");
        }
    }
}
