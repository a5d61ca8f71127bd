//! `diagnose frf-locate`: a fault located from excitation tests, the test
//! runs' measured frequency responses against healthy excited runs, fitted
//! by the model's candidate faults (`crate::frf_locate`).

use std::path::PathBuf;

use serde_json::json;

use crate::common::{emit, emit_json, RotorArgs};
use crate::data::{runs_at, Run};
use crate::error::{Error, Result};
use crate::excitation::coil_headroom;
use crate::frf_locate::{baseline, fit, measure_set, FrfBank, FrfFit};
use crate::runargs::ColumnArgs;
use crate::signature::Suspect;
use crate::table::{f, Table};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Excitation runs to diagnose (records or directories).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Healthy excitation runs of the same test (records or directories).
    #[arg(long, required = true, num_args = 1.., value_name = "RUN")]
    pub baseline: Vec<PathBuf>,
    /// Responses to fit (default: the excited planes' bearings, inner discs and bearing currents).
    #[arg(long, value_delimiter = ',', value_name = "A,B,..")]
    pub outputs: Vec<String>,
    #[command(flatten)]
    pub common: RotorArgs,
    #[command(flatten)]
    pub columns: ColumnArgs,
}

fn collect(paths: &[PathBuf]) -> Result<Vec<Run>> {
    let mut runs = Vec::new();
    for p in paths {
        runs.extend(runs_at(p)?);
    }
    Ok(runs)
}

/// A test run's fit, its true fault (from the sidecar) and a warning when
/// its coil current left the bearing's linear range.
pub type Located = (FrfFit, Option<String>, Option<String>);

pub fn locate(args: &Args) -> Result<Vec<Located>> {
    let read = args.columns.load()?;
    let outputs = (!args.outputs.is_empty()).then_some(args.outputs.as_slice());
    let base_runs = collect(&args.baseline)?;
    let base_sets = base_runs
        .iter()
        .map(|r| measure_set(r, &read, outputs))
        .collect::<Result<Vec<_>>>()?;
    let base = baseline(&base_sets)?;
    for w in base_runs.iter().filter_map(|r| coil_headroom(r, &read)) {
        eprintln!("warning: baseline {w}");
    }
    let tests = collect(&args.runs)?;
    let first = tests
        .first()
        .ok_or_else(|| Error::arg("RUN", "", "no runs"))?;
    let side = first.sidecar.as_ref().ok_or_else(|| {
        Error::data(
            &first.path,
            "no sidecar: the test's step and speed are unknown",
        )
    })?;
    let step = side
        .step_s
        .ok_or_else(|| Error::data(&first.path, "the sidecar has no `scenario.step_s`"))?;
    // The bank is one sampled loop: every run must share its step and order.
    for r in base_runs.iter().chain(&tests) {
        let same = r
            .sidecar
            .as_ref()
            .is_some_and(|x| x.step_s == Some(step) && x.ordering == side.ordering);
        if !same {
            return Err(Error::data(
                &r.path,
                format!(
                    "another loop than {}'s (step_s {step} s, {:?}): the FRFs of different steps or exchange orders differ by themselves",
                    first.name, side.ordering
                ),
            ));
        }
    }
    let mut rotor = args.common.spec()?;
    if let Some(p) = &side.plant {
        // The running speed is measured on a machine; the rest is the model's.
        rotor.operation.speed_rad_s = p.operation.speed_rad_s;
    }
    let bank = FrfBank::build(&rotor, &base, side.ordering, step)?;
    // The tests on every core (a detected zone's refinement runs the model a
    // few hundred times); the results in the order given.
    crate::training::parallel(&tests, crate::runargs::threads(), |r| -> Result<Located> {
        let set = measure_set(r, &read, outputs)?;
        let truth = r.sidecar.as_ref().map(|s| {
            if s.faults.is_empty() {
                "healthy".to_string()
            } else {
                s.faults
                    .iter()
                    .map(|f| f.describe())
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        });
        Ok((fit(&bank, &base, &set)?, truth, coil_headroom(r, &read)))
    })
    .into_iter()
    .collect()
}

fn verdict(f: &FrfFit) -> String {
    if !f.detected {
        return "healthy".into();
    }
    match f.suspect {
        Suspect::Shaft { .. } => format!("{}, xi {:.3}", f.suspect.describe(), f.severity),
        Suspect::Bearing { .. } => format!("{}, factor {:.3}", f.suspect.describe(), f.severity),
    }
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    let fits = locate(args)?;
    for (_, _, w) in &fits {
        if let Some(w) = w {
            eprintln!("warning: {w}");
        }
    }
    if args.common.json {
        let v: Vec<serde_json::Value> = fits
            .iter()
            .map(|(f, truth, warning)| {
                json!({ "fit": f, "verdict": verdict(f), "truth": truth, "warning": warning })
            })
            .collect();
        return emit_json(out, &json!({ "runs": v }));
    }
    let head = [
        "run",
        "verdict",
        "delta J",
        "threshold",
        "J0",
        "values",
        "runner-up",
        "its delta J",
        "truth",
    ];
    let cols: Vec<(&str, bool)> = head
        .iter()
        .enumerate()
        .map(|(i, h)| (*h, matches!(i, 0 | 1 | 6 | 8)))
        .collect();
    let mut t = Table::new(&cols);
    for (fit, truth, _) in &fits {
        t.row(vec![
            fit.run.clone(),
            verdict(fit),
            f(fit.delta_j, 1),
            f(fit.threshold, 1),
            f(fit.j0, 1),
            fit.n_values.to_string(),
            fit.runner_up.map_or("-".into(), |(s, _)| s.describe()),
            fit.runner_up.map_or("-".into(), |(_, j)| format!("{j:.1}")),
            truth.clone().unwrap_or_else(|| "?".into()),
        ]);
    }
    emit(
        out,
        &format!(
            "Fault location from excitation tests (FRF change against the healthy baseline, fitted by the model's candidates):\n{}",
            t.render()
        ),
    )
}
