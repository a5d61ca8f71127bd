//! The error of every command: a message that names the file, field and
//! value at fault. The binary turns any of them into exit code 2.

use std::path::{Path, PathBuf};

use rotor_core::RotorError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A problem with a rotor file (`path`), e.g. an invalid field.
    #[error("rotor file `{path}`: {source}")]
    RotorFile { path: PathBuf, source: RotorError },
    /// A model error not tied to a file (the shipped rotor, a numerical failure).
    #[error("{0}")]
    Rotor(#[from] RotorError),
    /// A bad command-line argument.
    #[error("invalid argument `{arg}` = {value}: {reason}")]
    Arg {
        arg: String,
        value: String,
        reason: String,
    },
    /// Reading or writing a file (or stdout).
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A data file (a run's CSV, sidecar or column map) is unusable.
    #[error("{path}: {message}")]
    Data { path: PathBuf, message: String },
    /// A model file is unusable (wrong format, version or contents).
    #[error("model `{path}`: {message}")]
    Model { path: PathBuf, message: String },
    /// The diagnosis cannot proceed (e.g. too few healthy runs, a failed fit).
    #[error("{0}")]
    Diagnosis(String),
    /// Drawing an SVG failed.
    #[error("plot `{path}`: {message}")]
    Plot { path: PathBuf, message: String },
}

impl Error {
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }

    pub fn data(path: impl AsRef<Path>, message: impl Into<String>) -> Error {
        Error::Data {
            path: path.as_ref().to_path_buf(),
            message: message.into(),
        }
    }

    pub fn model(path: impl AsRef<Path>, message: impl Into<String>) -> Error {
        Error::Model {
            path: path.as_ref().to_path_buf(),
            message: message.into(),
        }
    }

    pub fn arg(arg: &str, value: impl ToString, reason: impl Into<String>) -> Error {
        Error::Arg {
            arg: arg.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
