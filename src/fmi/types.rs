//! The C types of the FMI 2.0 API (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

use libc::{c_char, c_double, c_int, c_uint, c_void, size_t};

pub type Fmi2Component = *mut c_void;
pub type Fmi2ComponentEnvironment = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2ValueReference = c_uint;
pub type Fmi2Real = c_double;
pub type Fmi2Integer = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2String = *const c_char;
pub type Fmi2Byte = c_char;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// fmi2Type: fmi2ModelExchange = 0, fmi2CoSimulation = 1.
pub const FMI2_COSIMULATION: c_int = 1;

/// fmi2StatusKind.
pub const FMI2_DO_STEP_STATUS: c_int = 0;
pub const FMI2_PENDING_STATUS: c_int = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
pub const FMI2_TERMINATED: c_int = 3;

/// fmi2CallbackLogger: the message is a printf format, so it is always passed as "%s".
pub type LoggerFn =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String, ...);

/// fmi2CallbackLogger with its five fixed arguments and the one variadic argument this FMU
/// passes, its text through the format "%s" (`logger.rs`): what a test's logger written in
/// stable Rust, which cannot define a C-variadic function, can be.
#[cfg(feature = "testing")]
pub type FixedLogger = unsafe extern "C" fn(
    Fmi2ComponentEnvironment,
    Fmi2String,
    c_int,
    Fmi2String,
    Fmi2String,
    Fmi2String,
);

/// `logger` as the variadic fmi2CallbackLogger. Sound only where a variadic pointer argument
/// arrives where the next fixed one would: the x86-64 System V and AArch64 Linux calling
/// conventions (not Apple's arm64, which puts variadic arguments on the stack), which are
/// those the tests run on.
#[cfg(feature = "testing")]
pub fn variadic_logger(logger: FixedLogger) -> LoggerFn {
    // SAFETY: the FMU's only call of its logger passes exactly these six arguments, and on
    // the platforms above they travel in the same registers either way.
    unsafe { std::mem::transmute::<FixedLogger, LoggerFn>(logger) }
}

/// fmi2CallbackFunctions.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(size_t, size_t) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, c_int)>,
    pub component_environment: Fmi2ComponentEnvironment,
}
