//! The C types of the FMI 3.0 API that differ from FMI 2.0's (fmi3PlatformTypes.h,
//! fmi3FunctionTypes.h); fmi3Status has fmi2Status's values without fmi2Pending.

use libc::{c_char, c_int, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
pub type Fmi3Float64 = f64;
pub type Fmi3Int32 = i32;
/// C's `bool`, taken as its byte: a value other than 0 or 1 from a master is refused, where a
/// Rust `bool` holding it would be undefined behaviour.
pub type Fmi3Boolean = u8;
pub type Fmi3String = *const c_char;
pub type Fmi3Byte = u8;

pub const FMI3_TRUE: Fmi3Boolean = 1;
pub const FMI3_FALSE: Fmi3Boolean = 0;

/// fmi3LogMessageCallback.
pub type LogMessage = unsafe extern "C" fn(Fmi3InstanceEnvironment, c_int, Fmi3String, Fmi3String);
