//! Logging through the host's callback, with the standard's categories.
//!
//! Messages with status Error or Fatal are always passed to the host. All
//! other messages only when debug logging is on (`loggingOn` at
//! instantiation or `fmi*SetDebugLogging`) and their category is enabled
//! (all categories when `SetDebugLogging` names none).

use std::ffi::{c_char, CString};
use std::sync::{Arc, Mutex};

use crate::sys::{fmi2, fmi3};

/// Status of a message (and of an FMI call), common to both versions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Status {
    pub fn fmi2(self) -> fmi2::fmi2Status {
        match self {
            Status::Ok => fmi2::fmi2Status_fmi2OK,
            Status::Warning => fmi2::fmi2Status_fmi2Warning,
            Status::Discard => fmi2::fmi2Status_fmi2Discard,
            Status::Error => fmi2::fmi2Status_fmi2Error,
            Status::Fatal => fmi2::fmi2Status_fmi2Fatal,
        }
    }
    pub fn fmi3(self) -> fmi3::fmi3Status {
        match self {
            Status::Ok => fmi3::fmi3Status_fmi3OK,
            Status::Warning => fmi3::fmi3Status_fmi3Warning,
            Status::Discard => fmi3::fmi3Status_fmi3Discard,
            Status::Error => fmi3::fmi3Status_fmi3Error,
            Status::Fatal => fmi3::fmi3Status_fmi3Fatal,
        }
    }
}

/// The log categories declared in `LogCategories` (same names for FMI 2 and 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Model events: initialization done, parameters derived, resets.
    Events,
    /// Messages that accompany a Warning status.
    StatusWarning,
    /// Messages that accompany a Discard status.
    StatusDiscard,
    /// Messages that accompany an Error status.
    StatusError,
    /// Messages that accompany a Fatal status.
    StatusFatal,
    /// A trace of every FMI call (debugging the importer).
    Calls,
    /// Not a message category: naming it in `SetDebugLogging` enables all.
    All,
}

impl Category {
    pub const ALL: [Category; 7] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
        Category::Calls,
        Category::All,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::Calls => "logCalls",
            Category::All => "logAll",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Category::Events => "Model events: initialization, derived parameters, reset",
            Category::StatusWarning => "Messages with status Warning",
            Category::StatusDiscard => "Messages with status Discard",
            Category::StatusError => "Messages with status Error (always reported)",
            Category::StatusFatal => "Messages with status Fatal (always reported)",
            Category::Calls => "Trace of every FMI function call",
            Category::All => "All categories",
        }
    }

    fn index(self) -> usize {
        Category::ALL.iter().position(|c| *c == self).unwrap()
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The category a message of this status belongs to.
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::Ok => Category::Events,
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
        }
    }
}

/// A captured message (for Rust-side tests without a C host).
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    pub status: Status,
    pub category: &'static str,
    pub text: String,
}

/// Where messages go.
pub(crate) enum Sink {
    None,
    Fmi2 {
        logger: fmi2::fmi2CallbackLogger,
        env: fmi2::fmi2ComponentEnvironment,
    },
    Fmi3 {
        log: fmi3::fmi3LogMessageCallback,
        env: fmi3::fmi3InstanceEnvironment,
    },
    Capture(Arc<Mutex<Vec<Message>>>),
}

/// The logger of one instance, handed to every model method that may log.
pub struct Logger {
    pub(crate) sink: Sink,
    instance_name: CString,
    debug: bool,
    enabled: [bool; Category::ALL.len()],
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default()
}

impl Logger {
    pub(crate) fn new(sink: Sink, instance_name: &str, debug: bool) -> Self {
        Logger {
            sink,
            instance_name: c_string(instance_name),
            debug,
            enabled: [true; Category::ALL.len()],
        }
    }

    /// A logger that keeps its messages in memory (tests of models).
    pub fn capture(debug: bool) -> (Self, Arc<Mutex<Vec<Message>>>) {
        let store = Arc::new(Mutex::new(Vec::new()));
        (
            Logger::new(Sink::Capture(store.clone()), "test", debug),
            store,
        )
    }

    /// A logger that drops every message.
    pub fn silent() -> Self {
        Logger::new(Sink::None, "silent", false)
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// `fmi*SetDebugLogging`: `categories` empty enables all of them.
    /// Returns the unknown category names (and changes nothing) if any.
    pub(crate) fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[String],
    ) -> Result<(), Vec<String>> {
        let unknown: Vec<String> = categories
            .iter()
            .filter(|c| Category::from_name(c).is_none())
            .cloned()
            .collect();
        if !unknown.is_empty() {
            return Err(unknown);
        }
        self.debug = on;
        if categories.is_empty() || categories.iter().any(|c| c == Category::All.name()) {
            self.enabled = [true; Category::ALL.len()];
        } else {
            self.enabled = [false; Category::ALL.len()];
            for c in categories {
                self.enabled[Category::from_name(c).unwrap().index()] = true;
            }
        }
        Ok(())
    }

    /// Whether a message of this category would reach the host now. Inline:
    /// every FMI call asks it once (the `Calls` trace).
    #[inline]
    pub fn enabled(&self, category: Category) -> bool {
        matches!(category, Category::StatusError | Category::StatusFatal)
            || (self.debug && self.enabled[category.index()])
    }

    pub fn log(&self, status: Status, category: Category, text: &str) {
        if !self.enabled(category) {
            return;
        }
        match &self.sink {
            Sink::None => {}
            Sink::Capture(store) => {
                if let Ok(mut v) = store.lock() {
                    v.push(Message {
                        status,
                        category: category.name(),
                        text: text.to_string(),
                    });
                }
            }
            Sink::Fmi2 { logger, env } => {
                if let Some(f) = logger {
                    // The FMI 2 message is a printf format: escape '%'.
                    let msg = c_string(&text.replace('%', "%%"));
                    let cat = c_string(category.name());
                    // SAFETY: the host's callback, called with valid
                    // NUL-terminated strings that outlive the call.
                    unsafe {
                        f(
                            *env,
                            self.instance_name.as_ptr(),
                            status.fmi2(),
                            cat.as_ptr(),
                            msg.as_ptr() as *const c_char,
                        )
                    };
                }
            }
            Sink::Fmi3 { log, env } => {
                if let Some(f) = log {
                    let msg = c_string(text);
                    let cat = c_string(category.name());
                    // SAFETY: as above.
                    unsafe { f(*env, status.fmi3(), cat.as_ptr(), msg.as_ptr()) };
                }
            }
        }
    }

    /// A model event (category `logEvents`, status OK).
    pub fn event(&self, text: &str) {
        self.log(Status::Ok, Category::Events, text);
    }
    pub fn warning(&self, text: &str) {
        self.log(Status::Warning, Category::StatusWarning, text);
    }
    pub fn error(&self, text: &str) {
        self.log(Status::Error, Category::StatusError, text);
    }
}
