//! `cosim`: run rotor-AMB co-simulation campaigns through the FMI API.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cosim::error::{exit, Error, Result};
use cosim::run::{self, Options};
use cosim::scenario::{self, Format, McapEncoding};
use cosim::{ssp, ui};

const EXIT_CODES: &str =
    "Exit codes: 0 ok; 1 internal error; 2 bad input (command line, scenario, \
variable names or values, missing/corrupt FMU, wrong FMI version); 3 simulation failure \
(FMU error in a step, diverging loop); 4 results could not be written; 130 interrupted (SIGINT or \
SIGTERM; the running cases are left incomplete, rerun to redo them).";

#[derive(Parser)]
#[command(name = "cosim", version, about = "Co-simulation master for the rotor-AMB FMUs (FMI 2.0 / 3.0 Co-Simulation)", after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the cases of a scenario or campaign file.
    #[command(after_help = EXIT_CODES)]
    Run {
        /// Scenario or campaign file (TOML).
        file: PathBuf,
        /// Output directory (created if needed).
        #[arg(long)]
        out: PathBuf,
        /// Run only these scenarios (repeatable; `*` matches anything).
        #[arg(long)]
        only: Vec<String>,
        /// Override every case's duration [s].
        #[arg(long, value_name = "S")]
        duration: Option<f64>,
        /// Override every case's output format.
        #[arg(long)]
        format: Option<Format>,
        /// Override every case's MCAP message encoding (`cdr`: binary, the default; `json`).
        #[arg(long, value_name = "ENCODING")]
        mcap_encoding: Option<McapEncoding>,
        /// Run only cases i (0-based, file order) with i mod N = K-1; K is 1..N.
        #[arg(long, value_name = "K/N", value_parser = run::parse_shard)]
        shard: Option<(usize, usize)>,
        /// Cases run in parallel (default: available cores).
        #[arg(long, value_name = "J")]
        jobs: Option<usize>,
        /// Instantiate with logging on and print every FMU message.
        #[arg(long, short)]
        verbose: bool,
    },
    /// List the cases a run would select (name, steps, status in --out).
    List {
        file: PathBuf,
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        only: Vec<String>,
        #[arg(long, value_name = "K/N", value_parser = run::parse_shard)]
        shard: Option<(usize, usize)>,
    },
    /// Write one scenario as an SSP 1.0 archive (.ssp).
    Ssp {
        /// The .ssp file to write.
        #[arg(long)]
        out: PathBuf,
        /// Scenario name (needed when the campaign has several).
        #[arg(long)]
        scenario: Option<String>,
        /// Scenario or campaign file (e.g. scenarios/paper.toml); default: the
        /// built-in scenario "default" (all FMU defaults).
        #[arg(long)]
        campaign: Option<PathBuf>,
    },
}

fn pick(cases: Vec<scenario::Case>, name: Option<&str>) -> Result<scenario::Case> {
    match name {
        Some(n) => {
            let names: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
            cases.into_iter().find(|c| c.name == n).ok_or_else(|| {
                Error::bad_input(cosim::resolve::unknown(
                    "scenario",
                    n,
                    names.iter().map(String::as_str),
                ))
            })
        }
        None if cases.len() == 1 => Ok(cases.into_iter().next().expect("one case")),
        None => Err(Error::bad_input(format!(
            "the campaign has {} scenarios: choose one with --scenario ({})",
            cases.len(),
            cases
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

fn main_result(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            file,
            out,
            only,
            duration,
            format,
            mcap_encoding,
            shard,
            jobs,
            verbose,
        } => {
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1)
            });
            run::run(
                &file,
                &Options {
                    out,
                    only,
                    duration_s: duration,
                    format,
                    mcap_encoding,
                    shard,
                    jobs,
                    verbose,
                },
            )
        }
        Command::List {
            file,
            out,
            only,
            shard,
        } => {
            let cases = run::select(
                &file,
                &Options {
                    only,
                    shard,
                    ..Options::default()
                },
            )?;
            let mut stdout = std::io::stdout().lock();
            for c in &cases {
                let status = match &out {
                    Some(dir) if cosim::output::sidecar::is_complete(dir, c) => "complete",
                    Some(_) => "todo",
                    None => "-",
                };
                match writeln!(stdout, "{}\t{} steps\t{}", c.name, c.steps(), status) {
                    Ok(()) => {}
                    // `cosim list ... | head`: the reader has what it wanted.
                    Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
                    Err(e) => return Err(Error::output(format!("stdout: {e}"))),
                }
            }
            Ok(())
        }
        Command::Ssp {
            out,
            scenario,
            campaign,
        } => {
            let cases = match &campaign {
                Some(f) => scenario::load(f)?,
                // As `cosim run`, which always takes a file: no campaign is implied.
                None => match scenario.as_deref() {
                    Some(name) if name != "default" => {
                        return Err(Error::bad_input(format!(
                            "--scenario {name}: without --campaign there is only the built-in scenario \"default\"; pass the file that defines {name}, e.g. --campaign scenarios/paper.toml"
                        )))
                    }
                    _ => scenario::parse("name = \"default\"", std::path::Path::new("."), "default")?,
                },
            };
            let case = pick(cases, scenario.as_deref())?;
            if case.ordering != scenario::Ordering::Jacobi {
                ui::eprintln("note: SSP 1.0 has no ordering; ecos steps all FMUs with the start-of-step values (cosim's `ordering = \"jacobi\"`)");
            }
            let mut loaded = run::bind_all(vec![case])?;
            let (case, b, fmus) = loaded.pop().expect("one case");
            ssp::write(&out, &case, &b, [&fmus[0], &fmus[1]])
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                exit::BAD_INPUT
            } else {
                exit::OK
            });
        }
    };
    match std::panic::catch_unwind(|| main_result(cli)) {
        Ok(Ok(())) => ExitCode::from(exit::OK),
        // Its lines already say what happened and what to do.
        Ok(Err(e)) if e.kind == cosim::error::Kind::Interrupted => {
            ui::eprintln(&e.message);
            ExitCode::from(e.kind.exit_code())
        }
        Ok(Err(e)) => {
            ui::eprintln(&format!("error: {}", e.message));
            ExitCode::from(e.kind.exit_code())
        }
        Err(_) => {
            ui::eprintln("error: internal error (a bug in cosim; see the panic message above)");
            ExitCode::from(exit::INTERNAL)
        }
    }
}
