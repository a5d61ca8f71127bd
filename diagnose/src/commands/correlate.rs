//! `diagnose correlate`: sample correlation functions of a run's signals,
//! with Bartlett standard errors.

use std::path::PathBuf;

use serde_json::json;

use crate::common::{emit, emit_json};
use crate::corr::{with_standard_error_pairs, CorrOptions, Estimator};
use crate::data::Run;
use crate::error::{Error, Result};
use crate::features::correlate_run;
use crate::runargs::ColumnArgs;
use crate::table::{e, Table};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The record (CSV).
    pub run: PathBuf,
    /// Signals: every ordered pair among them is correlated (e.g. d1_y,d2_y,x_y1_1).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "A,B,..",
        required_unless_present = "pairs"
    )]
    pub signals: Vec<String>,
    /// Ordered pairs A:B for R_AB(tau) = E{A(t) B(t + tau)} (instead of --signals).
    #[arg(long, value_delimiter = ',', value_name = "A:B,..")]
    pub pairs: Vec<String>,
    /// Lags: tau_k = k * decimate * dt, k = 0..N-1.
    #[arg(long, value_name = "N", default_value_t = 50)]
    pub lags: usize,
    /// Lag spacing in samples.
    #[arg(long, value_name = "D", default_value_t = 1)]
    pub decimate: usize,
    /// Initial transient to skip [s].
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    pub skip: f64,
    #[arg(long, value_enum, default_value_t = Estimator::Unbiased)]
    pub estimator: Estimator,
    /// Keep the signals' means (default: removed).
    #[arg(long)]
    pub no_mean_removal: bool,
    #[command(flatten)]
    pub columns: ColumnArgs,
    /// JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if args.lags == 0 {
        return Err(Error::arg("--lags", 0, "must be >= 1"));
    }
    if args.decimate == 0 {
        return Err(Error::arg("--decimate", 0, "must be >= 1"));
    }
    if !(args.skip.is_finite() && args.skip >= 0.0) {
        return Err(Error::arg(
            "--skip",
            args.skip,
            "must be finite and >= 0 [s]",
        ));
    }
    let mut signals: Vec<String> = Vec::new();
    let mut named: Vec<(String, String)> = Vec::new();
    if args.pairs.is_empty() {
        for a in &args.signals {
            for b in &args.signals {
                named.push((a.clone(), b.clone()));
            }
        }
    } else {
        for p in &args.pairs {
            let (a, b) = p
                .split_once(':')
                .ok_or_else(|| Error::arg("--pairs", p, "expected A:B"))?;
            named.push((a.to_string(), b.to_string()));
        }
    }
    for (a, b) in &named {
        for s in [a, b] {
            if s.is_empty() {
                return Err(Error::arg("--signals/--pairs", "", "empty signal name"));
            }
            if !signals.contains(s) {
                signals.push(s.clone());
            }
        }
    }
    let idx = |s: &str| signals.iter().position(|x| x == s).expect("collected");
    let wanted: Vec<(usize, usize)> = named.iter().map(|(a, b)| (idx(a), idx(b))).collect();
    let max_lag = (args.lags - 1) * args.decimate;
    let options = CorrOptions {
        max_lag,
        remove_mean: !args.no_mean_removal,
        estimator: args.estimator,
    };
    let run = Run::from_file(&args.run)?;
    let map = args.columns.load()?;
    let (c, axis) = correlate_run(
        &run,
        &map,
        &signals,
        &with_standard_error_pairs(&wanted),
        options,
        args.skip,
        max_lag + 1,
    )?;
    let lags: Vec<usize> = (0..args.lags).map(|k| k * args.decimate).collect();
    let rows: Vec<(String, String, Vec<f64>, Vec<f64>)> = named
        .iter()
        .zip(&wanted)
        .map(|((a, b), &(i, j))| {
            let r = c.get(i, j).expect("computed");
            let se = c
                .standard_error(i, j)
                .expect("pairs for the standard error computed");
            (
                a.clone(),
                b.clone(),
                lags.iter().map(|&k| r[k]).collect(),
                lags.iter().map(|&k| se[k]).collect(),
            )
        })
        .collect();
    if args.json {
        let pairs: Vec<_> = rows
            .iter()
            .map(|(a, b, r, se)| json!({"a": a, "b": b, "r": r, "se": se}))
            .collect();
        return emit_json(
            out,
            &json!({
                "run": run.path.display().to_string(),
                "n": c.n,
                "dt_s": axis.dt,
                "lags_samples": lags,
                "lags_s": lags.iter().map(|&k| k as f64 * axis.dt).collect::<Vec<_>>(),
                "estimator": args.estimator.name(),
                "remove_mean": !args.no_mean_removal,
                "pairs": pairs,
            }),
        );
    }
    let mut text = format!(
        "Correlations R_ab(tau) = E{{a(t) b(t + tau)}} of {} ({} samples after {} s skipped, dt = {:e} s), {} estimator, means {}; se: Bartlett, truncated at {} samples\n\n",
        run.path.display(),
        c.n,
        args.skip,
        axis.dt,
        args.estimator.name(),
        if args.no_mean_removal { "kept" } else { "removed" },
        max_lag
    );
    let heads: Vec<String> = std::iter::once("tau [s]".to_string())
        .chain(
            rows.iter()
                .flat_map(|(a, b, _, _)| [format!("R_{a}_{b}"), "se".to_string()]),
        )
        .collect();
    let cols: Vec<(&str, bool)> = heads.iter().map(|h| (h.as_str(), false)).collect();
    let mut t = Table::new(&cols);
    for (k, &lag) in lags.iter().enumerate() {
        let mut cells = vec![e(lag as f64 * axis.dt, 4)];
        for (_, _, r, se) in &rows {
            cells.push(e(r[k], 5));
            cells.push(e(se[k], 2));
        }
        t.row(cells);
    }
    text.push_str(&t.render());
    emit(out, &text)
}
