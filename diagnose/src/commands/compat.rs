//! `diagnose compat`: the coefficients of the compatibility equations
//! Eq. (23)-(26) estimated by least squares on healthy and on test runs,
//! their change, and the stiffness loss per segment it implies
//! (`crate::compat`).

use std::path::PathBuf;

use serde_json::{json, Value};

use crate::common::{emit, emit_json};
use crate::compat::{estimate, feature_spec, stiffness, Equation, Sensitivity};
use crate::error::{Error, Result};
use crate::features::Planes;
use crate::runargs::{collect_runs, extract_all, BaselineArgs, ColumnArgs};
use crate::signature::run_vector;
use crate::table::{f, Table};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Healthy runs (records or directories; at least 2): the coefficients' reference and spread.
    #[arg(long, required = true, num_args = 1.., value_name = "RUN")]
    pub healthy: Vec<PathBuf>,
    /// Runs to examine (records or directories).
    #[arg(value_name = "RUN")]
    pub runs: Vec<PathBuf>,
    /// Lags tau_k = k dt, k = 1..N, written as equations.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub lags: usize,
    #[arg(long, value_enum, default_value_t = Planes::Yz)]
    pub planes: Planes,
    /// Initial transient to skip [s].
    #[arg(long, value_name = "SECONDS", default_value_t = 1.0)]
    pub skip: f64,
    #[command(flatten)]
    pub baseline: BaselineArgs,
    #[command(flatten)]
    pub columns: ColumnArgs,
    #[arg(long)]
    pub json: bool,
}

fn mean_sd(v: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let n = v.len() as f64;
    let m: Vec<f64> = (0..v[0].len())
        .map(|i| v.iter().map(|x| x[i]).sum::<f64>() / n)
        .collect();
    let s = (0..v[0].len())
        .map(|i| (v.iter().map(|x| (x[i] - m[i]).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
        .collect();
    (m, s)
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if args.lags < 2 {
        return Err(Error::arg("--lags", args.lags, "needs at least 2 lags"));
    }
    let spec = feature_spec(args.lags, args.planes, args.skip);
    let map = args.columns.load()?;
    let healthy = collect_runs(&args.healthy)?;
    if healthy.len() < 2 {
        return Err(Error::Diagnosis(format!(
            "{} healthy run(s): the coefficients' spread needs at least 2",
            healthy.len()
        )));
    }
    let tests = collect_runs(&args.runs)?;
    let hf = extract_all(&healthy, &map, &spec)?;
    let tf = extract_all(&tests, &map, &spec)?;
    let dt = hf[0].dt;
    let coef = |x: &crate::features::RunFeatures| -> Result<Vec<Equation>> {
        estimate(&run_vector(&spec, x), args.lags, x.dt)
    };
    let h_eqs: Vec<Vec<Equation>> = hf.iter().map(coef).collect::<Result<_>>()?;
    let (k_mean, k_sd) = mean_sd(&h_eqs.iter().map(|e| stiffness(e)).collect::<Vec<_>>());
    let rotor = args.baseline.rotor()?;
    let sens = match &rotor {
        Some(r) => Some(Sensitivity::build(r, &spec, args.lags, dt)?),
        None => None,
    };
    let mut cases = Vec::new();
    let mut t = Table::new(&[
        ("run", true),
        ("dk_22", false),
        ("dk_33", false),
        ("loss s1", false),
        ("loss s2", false),
        ("loss s3", false),
        ("largest", true),
        ("true loss s1/s2/s3", true),
    ]);
    for (run, x) in tests.iter().zip(&tf) {
        if ((x.dt - dt) / dt).abs() > 1e-6 {
            return Err(Error::data(
                &run.path,
                format!(
                    "sampled every {:e} s, the healthy runs every {dt:e} s",
                    x.dt
                ),
            ));
        }
        let eqs = coef(x)?;
        let k = stiffness(&eqs);
        let change: Vec<f64> = k.iter().zip(&k_mean).map(|(a, b)| a - b).collect();
        let rel = |i: usize| change[i] / k_mean[i].abs();
        let fit = sens.as_ref().map(|s| s.fit(&change, &k_sd));
        let truth = match (run.true_fault().and_then(|t| t.shaft()), &rotor, &sens) {
            (Some(tf), Some(r), Some(s)) => {
                let fault = tf.fault();
                Some(
                    s.fit(
                        &Sensitivity::fault_change(r, fault, &spec, args.lags, dt)?,
                        &k_sd,
                    )
                    .0,
                )
            }
            _ => None,
        };
        let largest = fit.map(|(th, _)| {
            (0..3)
                .max_by(|&a, &b| th[a].total_cmp(&th[b]))
                .map_or(0, |s| s + 1)
        });
        let pct = |v: f64| format!("{:+.2} %", 100.0 * v);
        let cell = |i: usize| {
            fit.map_or("-".into(), |(th, se)| {
                format!("{} +- {:.2}", pct(th[i]), 100.0 * se[i])
            })
        };
        t.row(vec![
            run.name.clone(),
            pct(rel(5)),
            pct(rel(10)),
            cell(0),
            cell(1),
            cell(2),
            largest.map_or("-".into(), |s| format!("s{s}")),
            truth.map_or("-".into(), |th| {
                th.iter()
                    .map(|v| format!("{:.2}", 100.0 * v))
                    .collect::<Vec<_>>()
                    .join(" / ")
                    + " %"
            }),
        ]);
        cases.push(json!({
            "name": run.name,
            "equations": eqs,
            "stiffness_change": change,
            "segment_loss": fit.map(|(th, _)| th),
            "segment_loss_se": fit.map(|(_, se)| se),
            "largest_loss_segment": largest.map(|s| format!("s{s}")),
            "true_segment_loss": truth,
            "true_fault": run.true_fault(),
        }));
    }
    if args.json {
        let v: Value = json!({"healthy": {"runs": healthy.iter().map(|r| r.name.clone()).collect::<Vec<_>>(), "stiffness_mean": k_mean, "stiffness_sd": k_sd, "equations": h_eqs}, "runs": cases});
        return emit_json(out, &v);
    }
    let names: Vec<String> = h_eqs[0]
        .iter()
        .flat_map(|e| e.names[..4].to_vec())
        .collect();
    let mut h = Table::new(&[
        ("coefficient", true),
        ("healthy mean [1/s^2]", false),
        ("sd", false),
        ("sd / |mean|", false),
    ]);
    for ((n, m), s) in names.iter().zip(&k_mean).zip(&k_sd) {
        h.row(vec![
            n.clone(),
            format!("{m:.4e}"),
            format!("{s:.3e}"),
            f(s / m.abs(), 4),
        ]);
    }
    let mut text = format!(
        "Eq. (23)-(26) by least squares over {} lags x 8 references, {} healthy runs (dt = {dt:e} s); residual RMS / RMS of the healthy fits: {}\n\n",
        args.lags,
        healthy.len(),
        h_eqs[0].iter().map(|e| format!("{:.3}", e.residual)).collect::<Vec<_>>().join(", ")
    );
    text.push_str(&h.render());
    if !tests.is_empty() {
        text.push_str("\nChange against the healthy mean (dk_ii relative); loss per segment: equivalent uniform stiffness loss (least squares on the oracle's coefficient change of a 10 % loss of each segment), +- one standard error; true: the same fit to the oracle's change for the sidecar's fault.\n\n");
        text.push_str(&t.render());
    }
    emit(out, &text)
}
