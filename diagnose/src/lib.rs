//! The `diagnose` command tree: one module per command under [`commands`],
//! shared argument types and model construction in [`common`], output
//! helpers in [`table`], [`plot`] and [`npy`].
//!
//! Fault diagnosis (paper Eq. 20-27, Table 3): runs are read by [`data`]
//! (streaming CSV, column map, sidecars), correlated by [`corr`] (FFT
//! blocks, Bartlett standard errors), turned into the samples of the
//! networks A1..A4 by [`features`], learnt by [`nn`] (MLP, Levenberg-
//! Marquardt) in [`training`], stored in a [`model`] file and judged in
//! [`diagnosis`]. [`synth`] writes synthetic runs from the model core.
//!
//! Every failure is an [`Error`]: the binary prints it on stderr and exits
//! with code 2 (clap's own usage errors exit 2 as well). Nothing here
//! panics on user input.

pub mod calibrate;
pub mod commands;
pub mod common;
pub mod compat;
pub mod corr;
pub mod data;
pub mod diagnosis;
pub mod error;
pub mod excitation;
pub mod features;
pub mod frf;
pub mod frf_locate;
pub mod model;
pub mod nn;
pub mod npy;
pub mod oracle;
pub mod plot;
pub mod runargs;
pub mod signature;
pub mod stats;
pub mod synth;
pub mod table;
pub mod training;

use std::ffi::OsString;
use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use error::{Error, Result};

/// Rotordynamic analyses and fault diagnosis of the rotor on active magnetic bearings.
///
/// The analysis commands read the rotor from `--rotor FILE` (default: the
/// shipped rotor, `rotors/default.toml`); the diagnosis commands (correlate,
/// train, detect, report) read recorded runs (CSV). All print a table (or
/// JSON with `--json`) on stdout, and write an SVG with `--plot FILE.svg`
/// where a plot makes sense. Errors go to stderr with exit code 2.
#[derive(Debug, Parser)]
#[command(name = "diagnose", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Natural frequencies, damping, whirl and owner (rotor / controller) of every mode at one speed.
    Modes(commands::modes::Args),
    /// Campbell diagram: rotor modes over a speed range and the critical speeds.
    Campbell(commands::campbell::Args),
    /// Steady-state unbalance response at every disc over a speed range.
    Unbalance(commands::unbalance::Args),
    /// Controller coefficients, design, per-axis margins (ISO 14839-3) and closed-loop eigenvalues.
    Controller(commands::controller::Args),
    /// Write the closed-loop matrices A, B, W, C and the stationary covariance P (JSON or .npy).
    Export(commands::export::Args),
    /// Sample correlations R_ab(tau) = E{a(t) b(t+tau)} of a run's signals, with Bartlett standard errors.
    Correlate(commands::correlate::Args),
    /// Frequency response between two recorded signals of an excitation test: H1, H2, coherence, confidence intervals, the model beside.
    Frf(commands::frf::Args),
    /// ISO 14839-3 test from excitation runs: measured sensitivity peak and zone per axis beside the model's.
    Sensitivity(commands::sensitivity::Args),
    /// Locate a fault from excitation tests: the measured FRF change against healthy excited runs, fitted by the model's candidate faults.
    FrfLocate(commands::frf_locate::Args),
    /// Fit the rotor model to healthy runs (stiffness, masses, AMB constant, damping, noise); write the calibrated rotor file.
    Calibrate(commands::calibrate::Args),
    /// Train the networks A1..A4 (Table 3) on healthy runs; write the model with its detection thresholds.
    Train(commands::train::Args),
    /// MSD of each network on one run, threshold and verdict: healthy, or the faulty segment and position.
    Detect(commands::detect::Args),
    /// Diagnose every case of a campaign directory beside its true fault; one plot per case.
    Report(commands::report::Args),
    /// Coefficients of the compatibility equations Eq. (23)-(26) by least squares, their change and the stiffness loss per segment.
    Compat(commands::compat::Args),
}

/// Runs one parsed command; its output goes to `out`.
pub fn run(cli: Cli, out: &mut dyn Write) -> Result<()> {
    match cli.command {
        Command::Modes(a) => commands::modes::run(&a, out),
        Command::Campbell(a) => commands::campbell::run(&a, out),
        Command::Unbalance(a) => commands::unbalance::run(&a, out),
        Command::Controller(a) => commands::controller::run(&a, out),
        Command::Export(a) => commands::export::run(&a, out),
        Command::Correlate(a) => commands::correlate::run(&a, out),
        Command::Frf(a) => commands::frf::run(&a, out),
        Command::Sensitivity(a) => commands::sensitivity::run(&a, out),
        Command::FrfLocate(a) => commands::frf_locate::run(&a, out),
        Command::Calibrate(a) => commands::calibrate::run(&a, out),
        Command::Train(a) => commands::train::run(&a, out),
        Command::Detect(a) => commands::detect::run(&a, out),
        Command::Report(a) => commands::report::run(&a, out),
        Command::Compat(a) => commands::compat::run(&a, out),
    }
}

/// Parses `args`, runs the command and maps every error to exit code 2.
pub fn main_with_args<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // --help / --version print to stdout and exit 0; usage errors exit 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let result =
        run(cli, &mut out).and_then(|()| out.flush().map_err(|e| Error::io("<stdout>", e)));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`diagnose ... | head`) is not an error worth a message.
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("diagnose: error: {e}");
            ExitCode::from(2)
        }
    }
}
