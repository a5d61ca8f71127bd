//! One error type for every bad input, so that a CLI or an FMU can report
//! *which* field had *which* value and why it was refused.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum RotorError {
    /// A parameter outside its physical range. `field` is the dotted path in
    /// the rotor file (or the FMU variable name), `value` its offending value.
    #[error("invalid `{field}` = {value}: {reason}")]
    InvalidParameter {
        field: String,
        value: String,
        reason: String,
    },
    /// The rotor file could not be read or parsed.
    #[error("{path}: {message}")]
    File { path: String, message: String },
    /// A numerical procedure failed (singular matrix, unstable loop, ...).
    #[error("{0}")]
    Numerical(String),
}

impl RotorError {
    pub fn invalid(
        field: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        RotorError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

pub type Result<T> = std::result::Result<T, RotorError>;
