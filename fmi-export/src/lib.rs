//! Thin FMI 2.0 and FMI 3.0 Co-Simulation layer shared by the project's FMUs.
//!
//! A model implements [`FmuModel`] (one table of variables, get/set by value
//! reference, `exit_initialization`, `do_step`, state (de)serialization);
//! an FMU crate then invokes [`export_fmi2!`] and [`export_fmi3!`] with its
//! model type, which define every C function of both standards. The same
//! table generates `modelDescription.xml` ([`xml`]) and the variable docs
//! ([`docs`]).
//!
//! The shims enforce the standards' state machines, check every pointer and
//! value reference, keep all state per instance (no globals), contain panics
//! (`catch_unwind` on every entry; a panic makes the instance Fatal) and log
//! through the host's callback with the standard's categories. Each C
//! function of [`fmi2`] and [`fmi3`] only converts its arguments and status
//! around one version-independent body (`common`, `instance`).

mod common;
pub mod docs;
pub mod fmi2;
pub mod fmi3;
mod instance;
pub mod log;
mod model;
pub mod token;
pub mod units;
mod unload;
pub mod variable;
pub mod xml;

/// Raw bindings of the standards' headers (types and function types).
pub use fmi_sys as sys;

pub use instance::{FmiVersion, Phase};
pub use log::{Category, Logger, Message, Status};
pub use model::{DefaultExperiment, FmuModel, ModelError};
pub use token::instantiation_token;
pub use unload::StaticTable;
pub use variable::{Causality, Initial, Value, ValueReference, VarType, Variability, Variable};

/// Compares a generated file with the committed one; the error message
/// names the command that regenerates it.
pub fn check_generated(
    committed: &std::path::Path,
    generated: &str,
    regenerate: &str,
) -> Result<(), String> {
    match std::fs::read_to_string(committed) {
        Ok(text) if text == generated => Ok(()),
        Ok(text) => {
            let line = text
                .lines()
                .zip(generated.lines())
                .position(|(a, b)| a != b)
                .map(|i| i + 1)
                .unwrap_or_else(|| text.lines().count().min(generated.lines().count()) + 1);
            Err(format!(
                "{} is out of date with the variable table (first difference at line {line}); run `{regenerate}` and commit the result",
                committed.display()
            ))
        }
        Err(e) => Err(format!("{}: {e}; run `{regenerate}`", committed.display())),
    }
}

/// One C entry point: an `extern "C"` function with the standard's name
/// (unmangled when the invoking crate's feature `fmu` is on) forwarding to
/// the generic implementation, and a compile-time check of its type
/// against the header's function type.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_wrap {
    ($model:ty, $ver:ident, $name:ident : $tyname:ident = $imp:ident ( $($arg:ident : $argty:ty),* ) $(-> $ret:ty)?) => {
        #[cfg_attr(feature = "fmu", unsafe(no_mangle))]
        pub unsafe extern "C" fn $name($($arg: $argty),*) $(-> $ret)? {
            unsafe { $crate::$ver::$imp::<$model>($($arg),*) }
        }
        const _: $tyname = Some($name);
    };
}
