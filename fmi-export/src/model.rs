//! The one trait a model implements, its error type and the logger it is
//! handed. Nothing here knows about C or a particular FMI version.

use crate::log::Logger;
use crate::variable::{ValueReference, Variable};

/// Why a model call failed. The shims turn it into the FMI status and log
/// the message through the host's callback.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The call is refused (bad value, unknown variable, ...): `fmi*Error`.
    Error(String),
    /// The step could not be completed but the instance is intact:
    /// `fmi*Discard`.
    Discard(String),
    /// The instance is unusable: `fmi*Fatal`.
    Fatal(String),
}

impl ModelError {
    /// Refuses a communication step the model's exact step cannot take:
    /// `max_step_s` is 0 when its matrices are not finite, else the largest
    /// `h` whose matrix exponential does not overflow. `what` names the model
    /// in the message ("plant", "controller").
    pub fn check_step_size(h: f64, max_step_s: f64, what: &str) -> Result<(), ModelError> {
        if max_step_s == 0.0 {
            return Err(ModelError::Error(format!(
                "the {what} matrices are not finite with these parameters: no step is possible"
            )));
        }
        if h > max_step_s {
            return Err(ModelError::Error(format!(
                "communicationStepSize = {h:e} s is too large for the exact step of this {what} \
                 (the matrix exponential of A h would overflow); at most {max_step_s:e} s"
            )));
        }
        Ok(())
    }

    /// A parameter (or input) with an offending value, named by its FMU
    /// variable name.
    pub fn invalid(name: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        ModelError::Error(format!("invalid `{name}` = {value}: {reason}"))
    }

    /// An unknown value reference for the given type.
    pub fn unknown_vr(vr: ValueReference, ty: &str) -> Self {
        ModelError::Error(format!("no {ty} variable with value reference {vr}"))
    }

    pub fn message(&self) -> &str {
        match self {
            ModelError::Error(m) | ModelError::Discard(m) | ModelError::Fatal(m) => m,
        }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.message())
    }
}

impl std::error::Error for ModelError {}

/// `startTime`, `stopTime`, `stepSize`, `tolerance` of `DefaultExperiment`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// A co-simulation model behind the FMI 2.0 and 3.0 shims.
///
/// The shims own the state machine and every check that the variable table
/// allows: value reference known and of the right type, causality and
/// variability permit the set in the current state, value within
/// `[min, max]`, finite reals. By the time `set_*` is called the value has
/// passed those checks; the model validates what only it can (relations
/// between parameters) in [`FmuModel::exit_initialization`].
///
/// After construction (and after every reset) the shims set every
/// parameter and input to its `start` value from the table through the
/// `set_*` methods, so the table is the one source of defaults.
///
/// No method may keep state outside `self` (several instances live in one
/// process), and panics are caught by the shims and reported as `Fatal`.
pub trait FmuModel: Send + Sized + 'static {
    /// `modelName` and `modelIdentifier` (the shared library's file name).
    const MODEL_NAME: &'static str;
    /// One-line description for `modelDescription.xml`.
    const DESCRIPTION: &'static str;
    /// Model version, usually `env!("CARGO_PKG_VERSION")`; part of the token.
    const VERSION: &'static str;

    /// THE table: every variable the FMU exposes, including `time`.
    fn variables() -> &'static [Variable];

    /// Suggested experiment, written to `DefaultExperiment`.
    fn default_experiment() -> Option<DefaultExperiment> {
        None
    }

    /// A fresh instance. Values are then set from the table's start values.
    fn new(log: &Logger) -> Self;

    /// Back to the freshly instantiated state (start values are re-applied
    /// by the shim afterwards).
    fn reset(&mut self, log: &Logger) {
        *self = Self::new(log);
    }

    fn get_f64(&self, vr: ValueReference) -> Result<f64, ModelError>;
    fn set_f64(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError>;

    fn get_i32(&self, vr: ValueReference) -> Result<i32, ModelError> {
        Err(ModelError::unknown_vr(vr, "Int32"))
    }
    fn set_i32(&mut self, vr: ValueReference, _value: i32) -> Result<(), ModelError> {
        Err(ModelError::unknown_vr(vr, "Int32"))
    }
    fn get_u64(&self, vr: ValueReference) -> Result<u64, ModelError> {
        Err(ModelError::unknown_vr(vr, "UInt64"))
    }
    fn set_u64(&mut self, vr: ValueReference, _value: u64) -> Result<(), ModelError> {
        Err(ModelError::unknown_vr(vr, "UInt64"))
    }
    fn get_bool(&self, vr: ValueReference) -> Result<bool, ModelError> {
        Err(ModelError::unknown_vr(vr, "Boolean"))
    }
    fn set_bool(&mut self, vr: ValueReference, _value: bool) -> Result<(), ModelError> {
        Err(ModelError::unknown_vr(vr, "Boolean"))
    }

    /// Entering initialization mode at `start_time`.
    fn enter_initialization(&mut self, _start_time: f64, _log: &Logger) -> Result<(), ModelError> {
        Ok(())
    }

    /// Leaving initialization mode: validate the parameters (report the
    /// offending variable by name), build matrices.
    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError>;

    /// Advance from `t` to `t + h` (`h > 0`, any size: the communication step
    /// is variable), with the inputs set since the last step held constant.
    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), ModelError>;

    /// Called by `fmi*Terminate`.
    fn terminate(&mut self, _log: &Logger) -> Result<(), ModelError> {
        Ok(())
    }

    /// The complete state (parameters, inputs, states, RNG, ...) as bytes, so
    /// that [`FmuModel::deserialize_state`] restores it bit-identically.
    fn serialize_state(&self) -> Vec<u8>;

    /// Restores a state written by [`FmuModel::serialize_state`]; must reject
    /// malformed bytes with an error rather than panic.
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), ModelError>;
}
