//! What every call that takes an instance goes through, in either API: a null check, the
//! allowed-state check of the state machine in one place, a panic guard, and a log line for
//! every status other than OK; and the checked views of the C arrays and strings it is passed.
//!
//! Safety, for every function here: each pointer is null or what the standard says it is (an
//! instance of this FMU, an array of the given length, a NUL-terminated string), as the exports
//! receive them.
#![allow(clippy::missing_safety_doc)]

use super::instance::Instance;
use super::logger::CATEGORY_CALLS;
use super::state::State;
use super::types::Status;
use libc::{c_char, c_int, c_void, size_t};
use std::ffi::CStr;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub type Outcome = Result<Status, String>;

/// A call of one API's state machine.
pub trait Checked: Copy {
    /// The C function's name, for messages.
    fn name(self) -> &'static str;
    fn allowed_in(self, state: State) -> bool;
    /// The state as this API's standard names it.
    fn state_name(state: State) -> String;
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the instance behind `c` if `which` is allowed in its state.
pub unsafe fn call<C: Checked>(
    c: *mut c_void,
    which: C,
    f: impl FnOnce(&mut Instance) -> Outcome,
) -> c_int {
    if c.is_null() {
        return Status::Error as c_int;
    }
    let inst = &mut *(c as *mut Instance);
    if !which.allowed_in(inst.core.state) {
        let msg = format!(
            "illegal call sequence: not allowed in state {}",
            C::state_name(inst.core.state)
        );
        inst.report_as(Status::Error, which.name(), &msg);
        return Status::Error as c_int;
    }
    if inst.logger.is_enabled(CATEGORY_CALLS) {
        inst.logger.log(Status::Ok, CATEGORY_CALLS, which.name());
    }
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(Ok(status)) => status as c_int,
        Ok(Err(msg)) => {
            inst.report_as(Status::Error, which.name(), &msg);
            Status::Error as c_int
        }
        Err(p) => {
            inst.core.state = State::Fatal;
            inst.report_as(
                Status::Fatal,
                which.name(),
                &format!("internal error: {}", panic_text(&p)),
            );
            Status::Fatal as c_int
        }
    }
}

/// A slice from a C array, which may be null only when empty.
pub unsafe fn slice<'a, T>(p: *const T, n: size_t, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what} is a null pointer"))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

pub unsafe fn slice_mut<'a, T>(p: *mut T, n: size_t, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(format!("{what} is a null pointer"))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

/// A C string as UTF-8, or what is wrong with it, for "<argument> <reason>" messages.
pub unsafe fn text<'a>(s: *const c_char) -> Result<&'a str, &'static str> {
    if s.is_null() {
        Err("is a null pointer")
    } else {
        CStr::from_ptr(s).to_str().map_err(|_| "is not UTF-8")
    }
}

/// The C strings of `ptrs` as UTF-8, or which one is wrong and why (`what[k] <reason>`).
pub unsafe fn texts<'a>(ptrs: &[*const c_char], what: &str) -> Result<Vec<&'a str>, String> {
    let mut out = Vec::with_capacity(ptrs.len());
    for (k, &p) in ptrs.iter().enumerate() {
        out.push(text(p).map_err(|why| format!("{what}[{k}] {why}"))?);
    }
    Ok(out)
}

/// The instance name an importer passed, as far as it can be read: even a refused
/// instantiation is logged under it, so that the importer can tell which of its instances
/// failed.
pub unsafe fn shown_name<'a>(name: *const c_char) -> std::borrow::Cow<'a, str> {
    match text(name) {
        Ok(n) => n.into(),
        Err(_) if name.is_null() => "".into(),
        Err(_) => CStr::from_ptr(name).to_string_lossy(),
    }
}
