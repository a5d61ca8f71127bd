//! One module per command. Each has `Args` (clap) and `run`.

pub mod calibrate;
pub mod campbell;
pub mod compat;
pub mod controller;
pub mod correlate;
pub mod detect;
pub mod export;
pub mod frf;
pub mod frf_locate;
pub mod modes;
pub mod report;
pub mod sensitivity;
pub mod train;
pub mod unbalance;
