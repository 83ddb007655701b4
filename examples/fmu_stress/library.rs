//! The FMU's shared library opened the way an importer opens it: `dlopen` and one `dlsym` per
//! FMI function, plus the callbacks an importer hands to fmi2Instantiate.

use dual_rotor_oct::fmi::types::*;
use libc::{c_char, c_int, size_t};
use libloading::Library;
use std::cell::RefCell;
use std::ffi::{CStr, CString};
use std::path::Path;
use std::ptr;

/// fmi2GetReal, fmi2SetInteger…: component, value references, their count, the values.
type AccessFn<T> =
    unsafe extern "C" fn(Fmi2Component, *const Fmi2ValueReference, size_t, T) -> c_int;

/// The FMI functions the stress runs call, resolved once.
pub struct Fmu {
    pub instantiate: unsafe extern "C" fn(
        Fmi2String,
        c_int,
        Fmi2String,
        Fmi2String,
        *const CallbackFunctions,
        Fmi2Boolean,
        Fmi2Boolean,
    ) -> Fmi2Component,
    pub free_instance: unsafe extern "C" fn(Fmi2Component),
    pub setup_experiment: unsafe extern "C" fn(
        Fmi2Component,
        Fmi2Boolean,
        Fmi2Real,
        Fmi2Real,
        Fmi2Boolean,
        Fmi2Real,
    ) -> c_int,
    pub enter_initialization_mode: unsafe extern "C" fn(Fmi2Component) -> c_int,
    pub exit_initialization_mode: unsafe extern "C" fn(Fmi2Component) -> c_int,
    pub terminate: unsafe extern "C" fn(Fmi2Component) -> c_int,
    pub reset: unsafe extern "C" fn(Fmi2Component) -> c_int,
    pub get_real: AccessFn<*mut Fmi2Real>,
    pub set_real: AccessFn<*const Fmi2Real>,
    pub set_integer: AccessFn<*const Fmi2Integer>,
    pub set_boolean: AccessFn<*const Fmi2Boolean>,
    pub get_string: AccessFn<*mut Fmi2String>,
    pub do_step: unsafe extern "C" fn(Fmi2Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> c_int,
    pub get_fmu_state: unsafe extern "C" fn(Fmi2Component, *mut Fmi2FmuState) -> c_int,
    pub set_fmu_state: unsafe extern "C" fn(Fmi2Component, Fmi2FmuState) -> c_int,
    pub free_fmu_state: unsafe extern "C" fn(Fmi2Component, *mut Fmi2FmuState) -> c_int,
    pub serialized_fmu_state_size:
        unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut size_t) -> c_int,
    pub serialize_fmu_state:
        unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut Fmi2Byte, size_t) -> c_int,
    pub deserialize_fmu_state:
        unsafe extern "C" fn(Fmi2Component, *const Fmi2Byte, size_t, *mut Fmi2FmuState) -> c_int,
    /// Last, and never moved out: the function pointers above are valid while it is loaded.
    _library: Library,
}

impl Fmu {
    pub fn open(path: &Path) -> Result<Fmu, String> {
        // SAFETY: the library is this crate's cdylib, whose initialisers are Rust's own.
        let library = unsafe { Library::new(path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        macro_rules! symbol {
            ($name:literal) => {
                // SAFETY: the type is the function's prototype in fmi2FunctionTypes.h.
                *unsafe { library.get(concat!($name, "\0").as_bytes()) }
                    .map_err(|e| format!("{} lacks {}: {e}", path.display(), $name))?
            };
        }
        Ok(Fmu {
            instantiate: symbol!("fmi2Instantiate"),
            free_instance: symbol!("fmi2FreeInstance"),
            setup_experiment: symbol!("fmi2SetupExperiment"),
            enter_initialization_mode: symbol!("fmi2EnterInitializationMode"),
            exit_initialization_mode: symbol!("fmi2ExitInitializationMode"),
            terminate: symbol!("fmi2Terminate"),
            reset: symbol!("fmi2Reset"),
            get_real: symbol!("fmi2GetReal"),
            set_real: symbol!("fmi2SetReal"),
            set_integer: symbol!("fmi2SetInteger"),
            set_boolean: symbol!("fmi2SetBoolean"),
            get_string: symbol!("fmi2GetString"),
            do_step: symbol!("fmi2DoStep"),
            get_fmu_state: symbol!("fmi2GetFMUstate"),
            set_fmu_state: symbol!("fmi2SetFMUstate"),
            free_fmu_state: symbol!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: symbol!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: symbol!("fmi2SerializeFMUstate"),
            deserialize_fmu_state: symbol!("fmi2DeSerializeFMUstate"),
            _library: library,
        })
    }
}

/// What the logger callback received: (status, category, message), copied out of the FMU's
/// buffers as an importer that keeps a log must do.
pub type Log = RefCell<Vec<(c_int, String, String)>>;

/// The logger, in the fixed form of `variadic_logger`; the format it relies on is checked.
unsafe extern "C" fn copy_message(
    environment: Fmi2ComponentEnvironment,
    _instance_name: Fmi2String,
    status: c_int,
    category: Fmi2String,
    format: Fmi2String,
    text: Fmi2String,
) {
    let copy = |s: *const c_char| CStr::from_ptr(s).to_string_lossy().into_owned();
    // A panic cannot unwind out of an extern "C" function: a mismatch aborts, failing the run.
    assert_eq!(copy(format), "%s", "the FMU logs its text through \"%s\"");
    let log = &*(environment as *const Log);
    log.borrow_mut().push((status, copy(category), copy(text)));
}

/// The callbacks for an instance whose messages go to `log`, which must outlive it.
pub fn callbacks(log: &Log) -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(variadic_logger(copy_message)),
        // FMI 2.0 asks for both; as FMPy does, the C library's. This FMU allocates with Rust's
        // allocator and never calls them.
        allocate_memory: Some(libc::calloc),
        free_memory: Some(libc::free),
        step_finished: None,
        component_environment: log as *const Log as Fmi2ComponentEnvironment,
    }
}

/// One instance: freed by its drop, in whatever state it is; its log and callbacks outlive it,
/// as FMI requires of the importer.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    component: Fmi2Component,
    _callbacks: Box<CallbackFunctions>,
    _log: &'a Log,
}

impl<'a> Instance<'a> {
    /// A Co-Simulation instance logging to `log`, or None when fmi2Instantiate refuses.
    pub fn new(
        fmu: &'a Fmu,
        name: &str,
        guid: &str,
        resource_location: Option<&str>,
        log: &'a Log,
        logging_on: bool,
    ) -> Option<Instance<'a>> {
        let callbacks = Box::new(callbacks(log));
        let c = |s: &str| CString::new(s).expect("no NUL inside");
        let (name, guid) = (c(name), c(guid));
        let resources = resource_location.map(c);
        // SAFETY: valid C strings for the duration of the call; the callbacks and their
        // environment outlive the instance (they are dropped after fmi2FreeInstance).
        let component = unsafe {
            (fmu.instantiate)(
                name.as_ptr(),
                FMI2_COSIMULATION,
                guid.as_ptr(),
                resources.as_ref().map_or(ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                FMI2_FALSE,
                logging_on as Fmi2Boolean,
            )
        };
        (!component.is_null()).then_some(Instance {
            fmu,
            component,
            _callbacks: callbacks,
            _log: log,
        })
    }
}

// SAFETY for every call below: the component is live until drop, and every array passed is
// valid for the length given.
impl Instance<'_> {
    pub fn setup_experiment(&self, start: f64, stop: Option<f64>) -> c_int {
        let defined = stop.is_some() as Fmi2Boolean;
        let stop = stop.unwrap_or(0.0);
        unsafe {
            (self.fmu.setup_experiment)(self.component, FMI2_FALSE, 0.0, start, defined, stop)
        }
    }

    pub fn enter_initialization_mode(&self) -> c_int {
        unsafe { (self.fmu.enter_initialization_mode)(self.component) }
    }

    pub fn exit_initialization_mode(&self) -> c_int {
        unsafe { (self.fmu.exit_initialization_mode)(self.component) }
    }

    /// fmi2EnterInitializationMode and fmi2ExitInitializationMode, each to return fmi2OK.
    pub fn initialize(&self) -> Result<(), String> {
        ok(
            "fmi2EnterInitializationMode",
            self.enter_initialization_mode(),
        )?;
        ok(
            "fmi2ExitInitializationMode",
            self.exit_initialization_mode(),
        )
    }

    pub fn terminate(&self) -> c_int {
        unsafe { (self.fmu.terminate)(self.component) }
    }

    pub fn reset(&self) -> c_int {
        unsafe { (self.fmu.reset)(self.component) }
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.fmu.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.fmu.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        let values: Vec<Fmi2Boolean> = values.iter().map(|&b| b as Fmi2Boolean).collect();
        unsafe { (self.fmu.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.fmu.get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
    }

    pub fn get_string(&self, vr: u32) -> c_int {
        let mut value: Fmi2String = ptr::null();
        unsafe { (self.fmu.get_string)(self.component, &vr, 1, &mut value) }
    }

    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        unsafe { (self.fmu.do_step)(self.component, t, h, FMI2_TRUE) }
    }

    /// fmi2GetFMUstate into `state` (null: a new one).
    pub fn get_fmu_state(&self, state: &mut Fmi2FmuState) -> c_int {
        unsafe { (self.fmu.get_fmu_state)(self.component, state) }
    }

    pub fn set_fmu_state(&self, state: Fmi2FmuState) -> c_int {
        unsafe { (self.fmu.set_fmu_state)(self.component, state) }
    }

    pub fn free_fmu_state(&self, state: &mut Fmi2FmuState) -> c_int {
        unsafe { (self.fmu.free_fmu_state)(self.component, state) }
    }

    /// fmi2SerializedFMUstateSize, then fmi2SerializeFMUstate into a buffer of that size.
    pub fn serialize_fmu_state(&self, state: Fmi2FmuState) -> Result<Vec<u8>, c_int> {
        let mut size = 0;
        let status =
            unsafe { (self.fmu.serialized_fmu_state_size)(self.component, state, &mut size) };
        if status != Status::Ok as c_int {
            return Err(status);
        }
        let mut bytes = vec![0u8; size];
        let status = unsafe {
            (self.fmu.serialize_fmu_state)(self.component, state, bytes.as_mut_ptr().cast(), size)
        };
        if status != Status::Ok as c_int {
            return Err(status);
        }
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate into `state` (null: a new one).
    pub fn deserialize_fmu_state(&self, bytes: &[u8], state: &mut Fmi2FmuState) -> c_int {
        unsafe {
            (self.fmu.deserialize_fmu_state)(
                self.component,
                bytes.as_ptr().cast(),
                bytes.len(),
                state,
            )
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: the component came from fmi2Instantiate and is freed once.
        unsafe { (self.fmu.free_instance)(self.component) }
    }
}

/// `Ok` if a call returned `wanted`, else what it returned.
pub fn expect(what: &str, status: c_int, wanted: Status) -> Result<(), String> {
    if status == wanted as c_int {
        Ok(())
    } else {
        Err(format!(
            "{what} returned status {status}, expected {wanted:?}"
        ))
    }
}

pub fn ok(what: &str, status: c_int) -> Result<(), String> {
    expect(what, status, Status::Ok)
}
