//! `cosim`: a co-simulation master for the rotor-AMB FMUs (issue 4).
//!
//! It loads `.fmu` archives through the FMI C API like any third-party
//! master (no model code is linked: `rotor_core` is used only to decode the
//! plant's recorded parameters into the true fault of the sidecar and to
//! check a test signal against the run), couples the plant and the
//! controller by variable name with a fixed communication step, runs
//! scenario campaigns in parallel and writes CSV, MCAP and a JSON sidecar
//! per case; `cosim ssp` packs a scenario as an SSP 1.0 archive.
//!
//! Modules, in the order a run uses them: [`scenario`] (files) ->
//! [`fmu`] (load) -> [`resolve`] (names) -> [`run`] (campaign) ->
//! [`case`] (one case) -> [`master`] (the loop) -> [`output`] (files).

pub mod case;
pub mod digest;
pub mod error;
pub mod excitation;
pub mod fmu;
pub mod interrupt;
pub mod master;
pub mod output;
pub mod resolve;
pub mod run;
pub mod scenario;
pub mod ssp;
pub mod ui;
