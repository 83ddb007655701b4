//! Messages to the importer's logger callback, filtered by the enabled log categories: one
//! core for both APIs, which differ only in the callback's signature ([`Sink`]).

use super::types::{CallbackFunctions, Status};
use super::variables::LOG_CATEGORIES;
use crate::fmi3::types::LogMessage;
use std::ffi::CString;

pub const CATEGORY_EVENTS: &str = "logEvents";
pub const CATEGORY_WARNING: &str = "logStatusWarning";
pub const CATEGORY_ERROR: &str = "logStatusError";
pub const CATEGORY_FATAL: &str = "logStatusFatal";
pub const CATEGORY_CALLS: &str = "logCalls";

/// At most this many characters of a string the importer passed are repeated in a message:
/// enough to recognise it, while a 100 kB argument does not make a 100 kB log line.
const ECHO_CHARS: usize = 80;

/// `s` cut after ECHO_CHARS characters, and what was cut off: "... (N bytes)" or nothing.
fn cut(s: &str) -> (&str, String) {
    match s.char_indices().nth(ECHO_CHARS) {
        None => (s, String::new()),
        Some((at, _)) => (&s[..at], format!("... ({} bytes)", s.len())),
    }
}

/// `s` quoted for a message, cut after ECHO_CHARS characters with its full length noted.
pub fn echo(s: &str) -> String {
    let (shown, rest) = cut(s);
    format!("{shown:?}{rest}")
}

/// Where messages go: FMI 2.0's variadic fmi2CallbackLogger, or FMI 3.0's
/// fmi3LogMessageCallback, which takes the message as it is and no instance name.
#[derive(Clone, Copy)]
pub enum Sink {
    Fmi2(CallbackFunctions),
    Fmi3 {
        log: Option<LogMessage>,
        environment: *mut libc::c_void,
    },
}

pub struct Logger {
    sink: Sink,
    /// The name the importer gave, passed back as the callback's instanceName, and as it
    /// leads every message: cut, so that a long name does not lengthen every line.
    instance_name: CString,
    shown_name: String,
    /// One flag per entry of LOG_CATEGORIES.
    enabled: [bool; LOG_CATEGORIES.len()],
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("NULs were replaced")
}

impl Logger {
    /// The status categories (warnings, errors, fatal) are on from the start; `logEvents`, whose
    /// messages are fmi2OK, and the debug category `logCalls` follow `logging_on`, as the
    /// Reference FMUs' do: an importer that asks for no logging sees only what went wrong.
    pub fn new(sink: Sink, instance_name: &str, logging_on: bool) -> Self {
        let mut logger = Logger {
            sink,
            instance_name: c_string(instance_name),
            shown_name: {
                let (shown, rest) = cut(instance_name);
                format!("{shown}{rest}")
            },
            enabled: [true; LOG_CATEGORIES.len()],
        };
        logger.set_category(CATEGORY_EVENTS, logging_on);
        logger.set_category(CATEGORY_CALLS, logging_on);
        logger
    }

    fn category_index(name: &str) -> Option<usize> {
        LOG_CATEGORIES.iter().position(|c| *c == name)
    }

    /// Turns one category on or off; false if the category is unknown.
    pub fn set_category(&mut self, name: &str, on: bool) -> bool {
        match Self::category_index(name) {
            Some(i) => {
                self.enabled[i] = on;
                true
            }
            None => false,
        }
    }

    /// fmi2SetDebugLogging and fmi3SetDebugLogging: the named categories on or off, or all of
    /// them if none is named. Every name is checked before any takes effect, so that a refused
    /// call changes nothing.
    pub fn set_categories(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        if let Some((k, name)) = names
            .iter()
            .enumerate()
            .find(|(_, n)| Self::category_index(n).is_none())
        {
            return Err(format!(
                "categories[{k}] {} is not a log category of this FMU",
                echo(name)
            ));
        }
        if names.is_empty() {
            self.set_all(on);
        }
        for name in names {
            self.set_category(name, on);
        }
        Ok(())
    }

    pub fn set_all(&mut self, on: bool) {
        self.enabled = [on; LOG_CATEGORIES.len()];
    }

    pub fn is_enabled(&self, category: &str) -> bool {
        Self::category_index(category).is_some_and(|i| self.enabled[i])
    }

    /// Sends `message` under `category` if that category is enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let category = c_string(category);
        let text = c_string(&format!("[{}] {}", self.shown_name, message));
        match self.sink {
            Sink::Fmi2(callbacks) => {
                let Some(logger) = callbacks.logger else {
                    return;
                };
                // SAFETY: the importer handed us this callback for the lifetime of the
                // instance; all strings are NUL-terminated and outlive the call, and the
                // format consumes one string.
                unsafe {
                    logger(
                        callbacks.component_environment,
                        self.instance_name.as_ptr(),
                        status as i32,
                        category.as_ptr(),
                        c"%s".as_ptr(),
                        text.as_ptr(),
                    );
                }
            }
            Sink::Fmi3 { log, environment } => {
                let Some(log) = log else {
                    return;
                };
                // SAFETY: as above; FMI 3.0's callback takes the message itself, no format.
                unsafe { log(environment, status as i32, category.as_ptr(), text.as_ptr()) }
            }
        }
    }

    /// Logs under the category that belongs to `status`.
    pub fn status(&self, status: Status, message: &str) {
        let category = match status {
            Status::Warning | Status::Discard => CATEGORY_WARNING,
            Status::Error => CATEGORY_ERROR,
            Status::Fatal => CATEGORY_FATAL,
            _ => CATEGORY_CALLS,
        };
        self.log(status, category, message);
    }
}
