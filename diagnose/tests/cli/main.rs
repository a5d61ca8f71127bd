//! Integration tests of the `diagnose` binary: each runs the built binary
//! (`CARGO_BIN_EXE_diagnose`) and checks its output against an independent
//! computation where one exists.

mod util;

mod campbell;
mod controller;
mod correlate;
mod data_errors;
mod diagnosis;
mod errors;
mod export;
mod mcap;
mod modes;
mod unbalance;
