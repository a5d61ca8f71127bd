//! One error type whose kind decides the process exit code, so that a
//! script (Slurm, GNU parallel, CI) can tell a typo in a scenario from a
//! diverging simulation without parsing messages.

use std::fmt;

/// Exit codes of `cosim` (also listed in `cosim --help` and the README).
pub mod exit {
    /// Every selected case finished (or was already complete).
    pub const OK: u8 = 0;
    /// Unexpected internal failure (a bug in cosim).
    pub const INTERNAL: u8 = 1;
    /// Bad input: command line, scenario file, variable names or values,
    /// missing or corrupt FMU, wrong FMI version, FMU refusing parameters.
    pub const BAD_INPUT: u8 = 2;
    /// A simulation failed: an FMU step returned an error, or the loop
    /// diverged (non-finite or huge values).
    pub const SIMULATION: u8 = 3;
    /// Results could not be written (output directory, disk full, ...).
    pub const OUTPUT: u8 = 4;
    /// Interrupted (SIGINT or SIGTERM): the running cases are left
    /// incomplete and a rerun redoes them (128 + SIGINT, as a shell reports it).
    pub const INTERRUPTED: u8 = 130;
}

/// What went wrong, as far as the caller of `cosim` is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    Internal,
    BadInput,
    Simulation,
    Output,
    /// Last: it decides the exit code when other cases also failed.
    Interrupted,
}

impl Kind {
    pub fn exit_code(self) -> u8 {
        match self {
            Kind::Internal => exit::INTERNAL,
            Kind::BadInput => exit::BAD_INPUT,
            Kind::Simulation => exit::SIMULATION,
            Kind::Output => exit::OUTPUT,
            Kind::Interrupted => exit::INTERRUPTED,
        }
    }
}

#[derive(Debug, Clone)]
pub struct Error {
    pub kind: Kind,
    pub message: String,
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn bad_input(message: impl Into<String>) -> Error {
        Error {
            kind: Kind::BadInput,
            message: message.into(),
        }
    }
    pub fn simulation(message: impl Into<String>) -> Error {
        Error {
            kind: Kind::Simulation,
            message: message.into(),
        }
    }
    pub fn output(message: impl Into<String>) -> Error {
        Error {
            kind: Kind::Output,
            message: message.into(),
        }
    }
    pub fn interrupted(message: impl Into<String>) -> Error {
        Error {
            kind: Kind::Interrupted,
            message: message.into(),
        }
    }
    pub fn internal(message: impl Into<String>) -> Error {
        Error {
            kind: Kind::Internal,
            message: message.into(),
        }
    }
    /// The same error with `context: ` in front of its message.
    pub fn context(self, context: impl fmt::Display) -> Error {
        Error {
            kind: self.kind,
            message: format!("{context}: {}", self.message),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

/// `path: what happened` for an I/O error while writing results.
pub fn output_io(path: &std::path::Path, e: impl fmt::Display) -> Error {
    Error::output(format!("{}: {e}", path.display()))
}
