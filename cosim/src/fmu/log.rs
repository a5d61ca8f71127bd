//! The FMUs' log messages: printed with instance, category and status, and
//! the errors kept so that a failing call can quote the FMU's own words.
//!
//! Each instance gets a boxed [`LogSink`] whose address is the FMI
//! component/instance environment; the callbacks find it there, so messages
//! of cases running in parallel never mix.

use std::collections::VecDeque;
use std::ffi::{c_char, c_uint, c_void, CStr};
use std::sync::Mutex;

/// How many error/warning messages an instance keeps for error reports.
const KEEP: usize = 8;

pub struct LogSink {
    /// `case/instance`, printed in front of every message.
    pub label: String,
    /// Print OK and Discard messages too (the FMU is instantiated with logging on).
    pub verbose: bool,
    recent: Mutex<VecDeque<String>>,
}

/// FMI status codes (equal in FMI 2 and 3 up to Fatal).
pub fn status_name(status: c_uint) -> &'static str {
    match status {
        0 => "OK",
        1 => "Warning",
        2 => "Discard",
        3 => "Error",
        4 => "Fatal",
        5 => "Pending",
        _ => "?",
    }
}

impl LogSink {
    pub fn new(label: String, verbose: bool) -> Box<LogSink> {
        Box::new(LogSink {
            label,
            verbose,
            recent: Mutex::new(VecDeque::new()),
        })
    }

    pub fn message(&self, status: c_uint, category: &str, text: &str) {
        let line = format!(
            "[{}] {category} ({}): {text}",
            self.label,
            status_name(status)
        );
        let serious = status == 1 || status >= 3;
        if serious {
            if let Ok(mut q) = self.recent.lock() {
                if q.len() == KEEP {
                    q.pop_front();
                }
                q.push_back(format!("{category} ({}): {text}", status_name(status)));
            }
        }
        // Errors are quoted by the failing call's report; print them only
        // when asked for everything, warnings always.
        if self.verbose || status == 1 {
            crate::ui::eprintln(&line);
        }
    }

    /// The kept messages (oldest first), emptied.
    pub fn take_recent(&self) -> Vec<String> {
        self.recent
            .lock()
            .map(|mut q| q.drain(..).collect())
            .unwrap_or_default()
    }

    pub fn as_env(&self) -> *mut c_void {
        self as *const LogSink as *mut c_void
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the FMU passes NUL-terminated strings valid during the call.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// # Safety
/// `env` is null or the address of a live [`LogSink`].
unsafe fn deliver(
    env: *mut c_void,
    status: c_uint,
    category: *const c_char,
    message: *const c_char,
) {
    let (category, message) = (text(category), text(message));
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| match unsafe { (env as *const LogSink).as_ref() } {
        Some(sink) => sink.message(status, &category, &message),
        None => crate::ui::eprintln(&format!(
            "[fmu] {category} ({}): {message}",
            status_name(status)
        )),
    });
}

/// Called by `cosim_fmi2_logger` (logger.c) with the formatted message.
///
/// # Safety
/// Called by the FMU through the C shim with the environment we gave it.
#[no_mangle]
pub unsafe extern "C" fn cosim_fmi2_log_sink(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_uint,
    category: *const c_char,
    message: *const c_char,
) {
    unsafe { deliver(env, status, category, message) }
}

/// The FMI 3 `logMessage` callback (not variadic: plain Rust).
///
/// # Safety
/// Called by the FMU with the instance environment we gave it.
pub unsafe extern "C" fn fmi3_log_message(
    env: *mut c_void,
    status: c_uint,
    category: *const c_char,
    message: *const c_char,
) {
    unsafe { deliver(env, status, category, message) }
}

extern "C" {
    /// The variadic FMI 2 logger of logger.c.
    pub fn cosim_fmi2_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_uint,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    pub fn cosim_fmi2_calloc(n: usize, size: usize) -> *mut c_void;
    pub fn cosim_fmi2_free(p: *mut c_void);
}
