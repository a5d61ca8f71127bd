//! `diagnose report`: every case of a campaign directory diagnosed, the true
//! fault (from the sidecars) beside the verdict, one MSD plot per case.

use std::path::PathBuf;

use rotor_core::fault::{FaultPosition, ShaftTruth, TrueFault};
use serde_json::{json, Value};

use crate::common::{emit, emit_json};
use crate::data::{runs_at, Run};
use crate::diagnosis::{bank_for, diagnose, Locate, Verdict};
use crate::error::{Error, Result};
use crate::features::RunFeatures;
use crate::model::Model;
use crate::nn::LmOptions;
use crate::runargs::threads;
use crate::runargs::{
    extract_all, path_string, BaselineArgs, ColumnArgs, FeatureArgs, LocateArgs, TrainingArgs,
};
use crate::table::{f, Table};
use crate::training::{parallel, train_beside, TrainOptions, MIN_RUNS};

use super::detect::{check_false_alarm, draw};
use super::train::describe;

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Campaign directory: `<case>.csv` records with `<case>.json` sidecars.
    pub dir: PathBuf,
    /// Model file from `diagnose train`.
    #[arg(
        long,
        value_name = "MODEL.json",
        required_unless_present = "train_on_healthy",
        conflicts_with = "train_on_healthy"
    )]
    pub model: Option<PathBuf>,
    /// Train on the campaign's healthy cases (sidecar `fault: null`) except
    /// those sharing their seed with a faulty case (the test twins, which
    /// are diagnosed instead); the training cases are reported with their
    /// cross-validated MSDs.
    #[arg(long)]
    pub train_on_healthy: bool,
    /// With --train-on-healthy: write the model there.
    #[arg(long, value_name = "MODEL.json")]
    pub save_model: Option<PathBuf>,
    #[command(flatten)]
    pub features: FeatureArgs,
    /// With --train-on-healthy: the networks' training.
    #[command(flatten)]
    pub training: TrainingArgs,
    /// Family-wise false-alarm rate (default: the model's, or 0.05 when training).
    #[arg(long, value_name = "RATE")]
    pub false_alarm: Option<f64>,
    /// Directory of the per-case plots (default: DIR/diagnose-plots).
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// No plots.
    #[arg(long)]
    pub no_plots: bool,
    #[command(flatten)]
    pub columns: ColumnArgs,
    #[command(flatten)]
    pub locate: LocateArgs,
    #[command(flatten)]
    pub baseline: BaselineArgs,
    /// JSON on stdout: {"cases": [{"name", "true_segment", "verdict_segment", "position", "msd": {"A1".."A4"}}]}.
    #[arg(long)]
    pub json: bool,
}

struct CaseResult {
    run: Run,
    verdict: Verdict,
    /// Training case (MSDs cross-validated).
    trained: bool,
}

/// The disc (1..4) a true shaft fault is next to, if not central.
fn true_near_disc(t: &ShaftTruth) -> Option<usize> {
    let s = t.segment?.index() + 1;
    match t.position? {
        FaultPosition::NearLeft => Some(s),
        FaultPosition::NearRight => Some(s + 1),
        FaultPosition::Centre => None,
    }
}

/// The healthy cases to train on: no fault, seed not shared with a faulty case.
fn training_split(runs: &[Run]) -> Vec<bool> {
    let fault_seeds: Vec<u64> = runs
        .iter()
        .filter(|r| r.true_fault().is_some())
        .filter_map(|r| r.sidecar.as_ref().and_then(|s| s.seed))
        .collect();
    runs.iter()
        .map(|r| {
            r.known_healthy() == Some(true)
                && !r
                    .sidecar
                    .as_ref()
                    .and_then(|s| s.seed)
                    .is_some_and(|s| fault_seeds.contains(&s))
        })
        .collect()
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    check_false_alarm(args.false_alarm)?;
    let lo = args.locate.options()?;
    if !args.dir.is_dir() {
        return Err(Error::data(
            &args.dir,
            "not a directory (report reads a campaign directory)",
        ));
    }
    let map = args.columns.load()?;
    let runs = runs_at(&args.dir)?;
    let t0 = std::time::Instant::now();
    let (model, feats, trained, bank): (Model, Vec<RunFeatures>, Vec<bool>, _) = if args
        .train_on_healthy
    {
        let spec = args.features.spec()?;
        let trained = training_split(&runs);
        let n = trained.iter().filter(|&&t| t).count();
        if n < MIN_RUNS {
            return Err(Error::Diagnosis(format!(
                "{}: {n} healthy training case(s) (sidecar fault null, seed not shared with a faulty case); --train-on-healthy needs at least {MIN_RUNS}",
                args.dir.display()
            )));
        }
        let feats = extract_all(&runs, &map, &spec)?;
        let tr: Vec<RunFeatures> = feats
            .iter()
            .zip(&trained)
            .filter(|(_, &t)| t)
            .map(|(f, _)| f.clone())
            .collect();
        let paths: Vec<String> = runs
            .iter()
            .zip(&trained)
            .filter(|(_, &t)| t)
            .map(|(r, _)| path_string(&r.path))
            .collect();
        let opts = TrainOptions {
            seed: args.training.seed,
            restarts: args.training.restarts.max(1),
            lm: LmOptions::default(),
            false_alarm: args.false_alarm.unwrap_or(0.05),
            ..TrainOptions::default()
        };
        // The calibration beside the networks' training.
        let (mut model, bank, basis) = train_beside(
            &spec,
            &tr,
            &paths,
            &opts,
            || args.baseline.basis(&spec, &tr, &paths),
            |b| b.as_ref().map(|b| (&b.rotor, &b.measurement)),
        )?;
        model.calibration = basis.and_then(|b| b.calibration);
        if let Some(p) = &args.save_model {
            model.save(p)?;
        }
        (model, feats, trained, bank)
    } else {
        let path = args
            .model
            .as_ref()
            .expect("clap: --model or --train-on-healthy");
        let model = Model::load(path)?;
        let feats = extract_all(&runs, &map, &model.features)?;
        let train_paths: Vec<PathBuf> = model
            .training
            .runs
            .iter()
            .filter_map(|(_, p)| std::fs::canonicalize(p).ok())
            .collect();
        let trained = runs
            .iter()
            .map(|r| std::fs::canonicalize(&r.path).is_ok_and(|p| train_paths.contains(&p)))
            .collect();
        let bank = bank_for(&model)?;
        (model, feats, trained, bank)
    };
    for (r, x) in runs.iter().zip(&feats) {
        model.check_dt(&r.path, x.dt)?;
        model.check_speed(&r.path, x.speed_rad_s)?;
        model.check_step(&r.path, x.step_s, x.ordering)?;
    }
    // Each case diagnosed on its own thread (the model-based refinement of a
    // faulty case runs the oracle a few hundred times).
    let cases: Vec<(Run, RunFeatures, bool)> = runs
        .into_iter()
        .zip(feats)
        .zip(trained)
        .map(|((r, f), t)| (r, f, t))
        .collect();
    let verdicts: Vec<Result<Verdict>> = parallel(&cases, threads(), |(run, feat, trained)| {
        let mut verdict = diagnose(&model, feat, args.false_alarm, &lo, bank.as_ref())?;
        // Training cases trained in this call: their honest MSDs are the cross-validated ones.
        if *trained && args.train_on_healthy {
            if let Some(cv) = model.healthy.runs.iter().find(|c| c.name == run.name) {
                verdict = crate::diagnosis::from_msds(
                    &model,
                    &cv.msd,
                    args.false_alarm,
                    &lo,
                    verdict.model_fit.take(),
                );
            }
        }
        Ok(verdict)
    });
    let mut results = Vec::with_capacity(cases.len());
    for ((run, _, trained), verdict) in cases.into_iter().zip(verdicts) {
        results.push(CaseResult {
            run,
            verdict: verdict?,
            trained,
        });
    }
    let seconds = t0.elapsed().as_secs_f64();
    if !args.no_plots {
        let dir = args
            .plots
            .clone()
            .unwrap_or_else(|| args.dir.join("diagnose-plots"));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        for c in &results {
            draw(
                &dir.join(format!("{}.svg", c.run.name)),
                &c.run.name,
                &c.verdict,
            )?;
        }
    }
    if args.json {
        let cases: Vec<Value> = results
            .iter()
            .map(|c| {
                let msd: serde_json::Map<String, Value> = c.verdict.networks.iter().map(|n| (n.name.clone(), json!(n.msd))).collect();
                let truth = c.run.true_fault();
                let shaft = truth.and_then(|t| t.shaft());
                // The model-based fit whose severity is reported.
                let severity_fit = c.verdict.model_fit.as_ref().filter(|_| c.verdict.faulty && c.verdict.location.is_some() && c.verdict.method == Locate::Model);
                json!({
                    "name": c.run.name,
                    "true_kind": truth.map(|t| t.kind()),
                    "true_segment": shaft.and_then(|t| t.segment),
                    "true_position": shaft.and_then(|t| t.position),
                    "true_start_m": shaft.map(|t| t.start_m),
                    "true_length_m": shaft.map(|t| t.length_m),
                    "true_xi_b": shaft.map(|t| t.xi_b),
                    "true_axis": truth.and_then(|t| t.bearing()).map(|b| b.axis),
                    "verdict_segment": c.verdict.location.as_ref().map(|l| l.segment_name()),
                    "position": c.verdict.location.as_ref().map(|l| l.position.name()),
                    "xi_estimate": severity_fit.and_then(|m| m.xi()),
                    "xi_sd": severity_fit.and_then(|m| m.xi_sd()),
                    "verdict_kind": c.verdict.kind.filter(|_| c.verdict.faulty),
                    "verdict_axis": c.verdict.bearing.as_ref().map(|b| b.axis),
                    "verdict_component": c.verdict.bearing.as_ref().map(|b| b.component),
                    "verdict_factor": c.verdict.bearing.as_ref().map(|b| b.factor),
                    "position_m": c.verdict.location.as_ref().and_then(|l| l.position_m),
                    "position_sd_m": c.verdict.location.as_ref().and_then(|l| l.position_sd_m),
                    "length_m": c.verdict.model_fit.as_ref().and_then(|m| m.shaft.as_ref()).filter(|s| s.length_resolved).map(|s| s.length_m),
                    "alternative": c.verdict.model_fit.as_ref().and_then(|m| m.alternative.as_ref()),
                    "method": c.verdict.method,
                    "msd_rule_segment": c.verdict.msd_location.as_ref().map(|l| l.segment_name()),
                    "msd": msd,
                })
            })
            .collect();
        return emit_json(out, &json!({ "cases": cases }));
    }
    let mut text = format!(
        "Report on {} ({} cases, {seconds:.1} s)\n",
        args.dir.display(),
        results.len()
    );
    text.push_str(&describe(&model));
    text.push('\n');
    let names: Vec<String> = model
        .networks
        .iter()
        .map(|n| format!("{} MSD", n.name))
        .collect();
    let mut cols: Vec<(&str, bool)> = vec![
        ("case", true),
        ("true fault", true),
        ("verdict", true),
        ("xi est", false),
        ("conf", false),
        ("p", false),
    ];
    cols.extend(names.iter().map(|n| (n.as_str(), false)));
    cols.push(("", true));
    let mut t = Table::new(&cols);
    let (mut hits, mut faulty, mut seg_ok, mut disc_ok, mut false_alarms, mut healthy_tests) =
        (0, 0, 0, 0, 0, 0);
    let (mut kind_ok, mut axis_ok) = (0, 0);
    for c in &results {
        let truth = c.run.true_fault().map(|t| match t.shaft() {
            Some(s) => format!(
                "{} {}",
                s.segment.map_or("?", |x| x.name()),
                s.position.map_or("?", |x| x.name())
            ),
            None => t.describe(),
        });
        let verdict = match (&c.verdict.bearing, &c.verdict.location) {
            (Some(b), _) => format!("bearing {} {}", b.axis.name(), b.component.name()),
            (None, Some(l)) => match l.position_m {
                Some(x) => format!("{} {} ({x:.3} m)", l.segment_name(), l.position.name()),
                None => format!("{} {}", l.segment_name(), l.position.name()),
            },
            (None, None) => "healthy".to_string(),
        };
        let mut cells = vec![
            format!(
                "{}{}",
                c.run.name,
                match (c.trained, args.train_on_healthy) {
                    (true, true) => " (train, CV)",
                    (true, false) => " (training run, in-sample)",
                    _ => "",
                }
            ),
            truth.clone().unwrap_or_else(|| {
                if c.run.known_healthy() == Some(true) {
                    "healthy".into()
                } else {
                    "?".into()
                }
            }),
            verdict,
            c.verdict
                .model_fit
                .as_ref()
                .filter(|_| c.verdict.faulty && c.verdict.method == crate::diagnosis::Locate::Model)
                .and_then(|m| {
                    m.xi()
                        .filter(|_| c.verdict.location.is_some())
                        .map(|xi| (xi, m.xi_sd()))
                })
                .map_or("-".into(), |(xi, sd)| match sd {
                    Some(sd) => format!("{} +- {}", f(xi, 2), f(sd, 2)),
                    None => f(xi, 2),
                }),
            if c.verdict.faulty {
                f(c.verdict.confidence, 2)
            } else {
                "-".into()
            },
            crate::table::e(c.verdict.p_value, 1),
        ];
        cells.extend(
            c.verdict
                .networks
                .iter()
                .map(|n| format!("{}{}", f(n.msd, 4), if n.alarm { "*" } else { " " })),
        );
        let said = match (c.verdict.faulty, &c.verdict.bearing, &c.verdict.location) {
            (false, _, _) => None,
            (true, Some(b), _) => Some(Err(b)),
            (true, None, Some(l)) => Some(Ok(l)),
            (true, None, None) => None,
        };
        let mark = match (c.run.true_fault(), said) {
            (Some(TrueFault::Shaft(t)), Some(Ok(l))) => {
                faulty += 1;
                hits += 1;
                kind_ok += 1;
                let true_disc = true_near_disc(t);
                if t.segment == Some(l.segment) {
                    seg_ok += 1;
                    if t.position == Some(l.position) {
                        "ok"
                    } else {
                        "segment ok"
                    }
                } else if true_disc.is_some() && true_disc == l.near_disc() {
                    disc_ok += 1;
                    "right disc, other segment"
                } else {
                    "wrong segment"
                }
            }
            (Some(TrueFault::Shaft(_)), Some(Err(_))) => {
                faulty += 1;
                hits += 1;
                "shaft fault named a bearing fault"
            }
            (Some(TrueFault::Bearing(t)), Some(Err(b))) => {
                faulty += 1;
                hits += 1;
                kind_ok += 1;
                if t.axis == b.axis {
                    axis_ok += 1;
                    "ok"
                } else {
                    "wrong axis"
                }
            }
            (Some(TrueFault::Bearing(_)), Some(Ok(_))) => {
                faulty += 1;
                hits += 1;
                "bearing fault named a shaft fault"
            }
            (Some(_), None) => {
                faulty += 1;
                "missed"
            }
            (None, _) if c.trained && !args.train_on_healthy => "",
            (None, Some(_)) if c.run.known_healthy() == Some(true) => {
                healthy_tests += 1;
                false_alarms += 1;
                "FALSE ALARM"
            }
            (None, None) if c.run.known_healthy() == Some(true) => {
                healthy_tests += 1;
                "ok"
            }
            _ => "",
        };
        cells.push(mark.into());
        t.row(cells);
    }
    text.push_str(&t.render());
    text.push_str(&format!(
        "\n*: above the threshold. Faulty cases detected {hits}/{faulty}, kind (shaft or bearing) right {kind_ok}/{faulty}, shaft segment right {seg_ok} (+{disc_ok} next to the right inner disc, other segment), bearing axis right {axis_ok}; healthy cases flagged {false_alarms}/{healthy_tests} (training cases count only when scored by cross-validation).\n"
    ));
    if !args.no_plots {
        text.push_str(&format!(
            "plots: {}\n",
            args.plots
                .clone()
                .unwrap_or_else(|| args.dir.join("diagnose-plots"))
                .display()
        ));
    }
    emit(out, &text)
}
