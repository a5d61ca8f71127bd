//! `diagnose train`: the networks A1..A4 of Table 3 on healthy runs, and
//! the healthy MSD statistics of the detection threshold, into a model file.

use std::path::PathBuf;

use serde_json::json;

use crate::common::{emit, emit_json};
use crate::data::Run;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::nn::LmOptions;
use crate::runargs::{
    collect_runs, extract_all, path_string, BaselineArgs, ColumnArgs, FeatureArgs, TrainingArgs,
};
use crate::table::{e, f, Table};
use crate::training::{train_beside, TrainOptions, MIN_RUNS};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Healthy runs: CSV records, or directories of cases (their cases whose
    /// sidecar says `fault: null`, or that have no sidecar).
    #[arg(long, required = true, num_args = 1.., value_name = "RUN")]
    pub healthy: Vec<PathBuf>,
    /// Model file to write (JSON).
    #[arg(long, value_name = "MODEL.json")]
    pub out: PathBuf,
    #[command(flatten)]
    pub features: FeatureArgs,
    #[command(flatten)]
    pub training: TrainingArgs,
    /// Levenberg-Marquardt iterations at most.
    #[arg(long, default_value_t = 300)]
    pub max_iter: usize,
    /// Family-wise false-alarm rate of the detection thresholds.
    #[arg(long, default_value_t = 0.05)]
    pub false_alarm: f64,
    #[command(flatten)]
    pub columns: ColumnArgs,
    #[command(flatten)]
    pub baseline: BaselineArgs,
    /// JSON summary on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// The healthy runs among `args.healthy`: a file given explicitly must not
/// be faulty; in a directory, faulty cases are skipped.
pub fn healthy_runs(paths: &[PathBuf]) -> Result<(Vec<Run>, Vec<String>)> {
    let mut runs = Vec::new();
    let mut skipped = Vec::new();
    for p in paths {
        let dir = p.is_dir();
        for r in collect_runs(std::slice::from_ref(p))? {
            match (r.true_fault(), dir) {
                (None, _) => runs.push(r),
                (Some(_), true) => skipped.push(r.name.clone()),
                (Some(f), false) => {
                    return Err(Error::data(
                        &r.path,
                        format!(
                            "not healthy: its sidecar says {}",
                            crate::commands::detect::describe_truth(f)
                        ),
                    ));
                }
            }
        }
    }
    Ok((runs, skipped))
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    let spec = args.features.spec()?;
    if args.training.restarts == 0 {
        return Err(Error::arg("--restarts", 0, "must be >= 1"));
    }
    if args.max_iter == 0 {
        return Err(Error::arg("--max-iter", 0, "must be >= 1"));
    }
    if !(args.false_alarm > 0.0 && args.false_alarm < 1.0) {
        return Err(Error::arg(
            "--false-alarm",
            args.false_alarm,
            "must be in (0, 1)",
        ));
    }
    let map = args.columns.load()?;
    // The rotor file is read (and refused if bad) before the long feature extraction.
    args.baseline.rotor()?;
    let (runs, skipped) = healthy_runs(&args.healthy)?;
    if runs.len() < MIN_RUNS {
        return Err(Error::Diagnosis(format!(
            "{} healthy run(s) found in {:?}: training needs at least {MIN_RUNS}",
            runs.len(),
            args.healthy
        )));
    }
    let t0 = std::time::Instant::now();
    let feats = extract_all(&runs, &map, &spec)?;
    let t_feat = t0.elapsed().as_secs_f64();
    let opts = TrainOptions {
        seed: args.training.seed,
        restarts: args.training.restarts,
        lm: LmOptions {
            max_iter: args.max_iter,
            ..LmOptions::default()
        },
        false_alarm: args.false_alarm,
        ..TrainOptions::default()
    };
    let paths: Vec<String> = runs.iter().map(|r| path_string(&r.path)).collect();
    // The calibration beside the networks' training.
    let (mut model, _, basis) = train_beside(
        &spec,
        &feats,
        &paths,
        &opts,
        || args.baseline.basis(&spec, &feats, &paths),
        |b| b.as_ref().map(|b| (&b.rotor, &b.measurement)),
    )?;
    model.calibration = basis.and_then(|b| b.calibration);
    let t_train = t0.elapsed().as_secs_f64() - t_feat;
    model.save(&args.out)?;
    if args.json {
        return emit_json(
            out,
            &summary_json(&model, &args.out, skipped, t_feat, t_train),
        );
    }
    let mut text = describe(&model);
    if !skipped.is_empty() {
        text.push_str(&format!(
            "skipped (faulty by their sidecar): {}\n",
            skipped.join(", ")
        ));
    }
    text.push_str(&format!(
        "features {t_feat:.1} s, training {t_train:.1} s; wrote {}\n",
        args.out.display()
    ));
    emit(out, &text)
}

/// What a model is: features, networks, healthy statistics (also used by `report`).
pub fn describe(model: &Model) -> String {
    let fs = &model.features;
    let step = fs.decimate as f64 * model.dt_s;
    let mut text = format!(
        "Model: {} networks (Table 3, planes {:?}) on {} healthy runs, {} samples each after {} s skipped (dt = {:e} s)\nfeatures: {} lags tau_k = k x {} samples = 0 .. {:.4} s, {} estimator, means {}\n\n",
        model.networks.len(),
        fs.planes,
        model.healthy.runs.len(),
        model.training.samples_per_run.iter().min().copied().unwrap_or(0),
        fs.skip_s,
        model.dt_s,
        fs.lags,
        fs.decimate,
        (fs.lags - 1) as f64 * step,
        fs.estimator.name(),
        if fs.remove_mean { "removed" } else { "kept" }
    );
    let alpha = model.healthy.false_alarm;
    // Bonferroni over the networks and, with a baseline, the model-based test.
    let tests = model.networks.len() + usize::from(model.signature.is_some());
    let mut t = Table::new(&[
        ("net", true),
        ("inputs -> output", true),
        ("train MSE", false),
        ("val MSE", false),
        ("iter", false),
        ("stop", true),
        ("healthy MSD (CV)", false),
        ("sd ln", false),
        ("threshold", false),
    ]);
    for ((n, d), st) in model
        .networks
        .iter()
        .zip(&fs.networks)
        .zip(&model.healthy.per_network)
    {
        let ins: Vec<&str> = d.inputs.iter().map(|t| t.label.as_str()).collect();
        t.row(vec![
            n.name.clone(),
            format!("{} -> {}", ins.join(", "), d.output.label),
            e(n.fit.train_mse, 2),
            n.fit.val_mse.map_or("-".into(), |v| e(v, 2)),
            n.fit.iterations.to_string(),
            format!("{:?}", n.fit.stop),
            f(st.typical(), 4),
            f(st.log_sd, 3),
            f(st.threshold(alpha / tests as f64), 4),
        ]);
    }
    text.push_str(&t.render());
    text.push_str(&format!(
        "\nMSD: Eq. (27), RMS over the lags of network output minus measured output correlation, in units of the output's healthy std.\n\
         Healthy MSDs: {} (each run scored by networks trained without it). Threshold: upper {:.2} % prediction bound of ln MSD \
         (Student t, n = {}) per network; a run is faulty if any network exceeds it: family-wise false-alarm rate <= {:.1} % (Bonferroni over {} networks).\n",
        model.healthy.method,
        100.0 * (1.0 - alpha / model.networks.len() as f64),
        model.healthy.runs.len(),
        100.0 * alpha,
        model.networks.len()
    ));
    if let Some(base) = &model.signature {
        text.push_str(&format!(
            "\nModel-based location: oracle of the rotor at {} rad/s (the training runs' speed), {}; {} candidates per segment and 8 bearing candidates; kappa {:.2}.\n",
            base.rotor.operation.speed_rad_s,
            match base.step_s {
                Some(h) => format!("the sampled loop at h = {h:e} s ({:?})", base.ordering),
                None => "the continuous loop".to_string(),
            },
            crate::signature::SHAFT_GRID,
            base.kappa
        ));
        match &model.calibration {
            Some(cal) => {
                text.push_str("Calibrated to the training runs (`--no-calibrate`: the rotor file as it is):\n");
                text.push_str(&crate::commands::calibrate::describe(cal));
            }
            None => text.push_str("Not calibrated: the rotor file as it is.\n"),
        }
    }
    text
}

fn summary_json(
    model: &Model,
    path: &std::path::Path,
    skipped: Vec<String>,
    t_feat: f64,
    t_train: f64,
) -> serde_json::Value {
    let alpha = model.healthy.false_alarm;
    // Bonferroni over the networks and, with a baseline, the model-based test.
    let tests = model.networks.len() + usize::from(model.signature.is_some());
    json!({
        "model": path.display().to_string(),
        "runs": model.training.runs.iter().map(|r| &r.0).collect::<Vec<_>>(),
        "skipped": skipped,
        "dt_s": model.dt_s,
        "features": model.features,
        "networks": model.networks.iter().zip(&model.healthy.per_network).map(|(n, st)| json!({
            "name": n.name,
            "train_mse": n.fit.train_mse,
            "val_mse": n.fit.val_mse,
            "iterations": n.fit.iterations,
            "stop": n.fit.stop,
            "healthy_msd": st.typical(),
            "log_sd": st.log_sd,
            "threshold": st.threshold(alpha / tests as f64),
        })).collect::<Vec<_>>(),
        "healthy": model.healthy,
        "false_alarm": alpha,
        "seconds": {"features": t_feat, "training": t_train},
    })
}
