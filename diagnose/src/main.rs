//! `diagnose`: rotordynamic analyses and the fault diagnosis (calibration,
//! detection, location of shaft and AMB axis faults) of the rotor-AMB system. The command tree lives in the library; this is only
//! the process boundary: every error becomes a message on stderr and exit 2.

fn main() -> std::process::ExitCode {
    diagnose::main_with_args(std::env::args_os())
}
