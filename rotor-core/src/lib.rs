//! Model core of a flexible rotor on active magnetic bearings (AMBs) with a
//! shaft fault, after *Mechanical Fault Diagnosis in a Flexible Rotor through
//! Correlations Functions and Artificial Neural Network* (docs/design.md#the-paper;
//! equation numbers in comments refer to it).
//!
//! No FFI lives here: the FMUs, the co-simulation master and `diagnose` all
//! build on these types, so the physics exists exactly once.
//!
//! Layers, bottom up:
//! - [`linalg`]: matrix exponential, Van Loan, continuous and discrete Ljapunov.
//! - [`fe`]: Timoshenko shaft elements, rigid discs, the damage element and
//!   the mesher; a [`spec::RotorSpec`] (TOML) is meshed and assembled into
//!   `M q'' + (C + Ω G) q' + K q = f` (Eq. 9).
//! - [`amb`] and [`controller`]: the bearing force law (Eq. 1-3) and the
//!   6th-order controller per axis (Eq. 4-8).
//! - [`closed_loop`]: plant and controller state spaces (Eq. 11-12, 5-8), the
//!   closed loop (Eq. 15-16) and the reduced 16-DOF model (Eq. 18-19).
//! - [`discrete`]: exact discretization for any step, and the sampled-data loop.
//! - [`correlation`]: stationary correlations from the Ljapunov equation (Eq. 21).

pub mod amb;
pub mod analysis;
pub mod bearing;
pub mod closed_loop;
pub mod controller;
pub mod correlation;
pub mod discrete;
pub mod error;
pub mod excitation;
pub mod fault;
pub mod fe;
pub mod linalg;
pub mod margins;
pub mod params;
pub mod spec;
pub mod stepper;
pub mod system;

pub use error::{Result, RotorError};
pub use spec::RotorSpec;
pub use system::{Model, RotorAmbSystem, StateModel};
