//! `diagnose detect`: the MSD of each network on one run, the threshold
//! from the healthy runs, and the verdict (healthy, or the faulty segment
//! and where in it).

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use rotor_core::fault::TrueFault;
use serde_json::{json, Value};

use crate::common::{check_svg_path, emit, emit_json};
use crate::data::Run;
use crate::diagnosis::{bank_for, diagnose, Verdict};
use crate::error::{Error, Result};
use crate::features::extract;
use crate::model::Model;
use crate::plot;
use crate::runargs::{ColumnArgs, LocateArgs};
use crate::table::{e, f, Table};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Model file from `diagnose train`.
    #[arg(long, value_name = "MODEL.json")]
    pub model: PathBuf,
    /// The run to diagnose (CSV or MCAP record).
    pub run: PathBuf,
    /// Family-wise false-alarm rate (default: the model's).
    #[arg(long, value_name = "RATE")]
    pub false_alarm: Option<f64>,
    #[command(flatten)]
    pub columns: ColumnArgs,
    #[command(flatten)]
    pub locate: LocateArgs,
    /// SVG bar chart of the four MSDs with their thresholds.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn check_false_alarm(v: Option<f64>) -> Result<()> {
    match v {
        Some(a) if !(a > 0.0 && a < 1.0) => {
            Err(Error::arg("--false-alarm", a, "must be in (0, 1)"))
        }
        _ => Ok(()),
    }
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(p) = &args.plot {
        check_svg_path(p)?;
    }
    check_false_alarm(args.false_alarm)?;
    let lo = args.locate.options()?;
    let model = Model::load(&args.model)?;
    let map = args.columns.load()?;
    let run = Run::from_file(&args.run)?;
    let feats = extract(&run, &map, &model.features)?;
    model.check_dt(&run.path, feats.dt)?;
    model.check_speed(&run.path, feats.speed_rad_s)?;
    model.check_step(&run.path, feats.step_s, feats.ordering)?;
    let bank = bank_for(&model)?;
    let v = diagnose(&model, &feats, args.false_alarm, &lo, bank.as_ref())?;
    if args.json {
        emit_json(out, &verdict_json(&run, &v))?;
    } else {
        let mut text = format!(
            "Run {} ({} samples after {} s skipped, dt = {:e} s), model {}\n\n",
            run.path.display(),
            feats.n,
            model.features.skip_s,
            feats.dt,
            args.model.display()
        );
        text.push_str(&table(&v).render());
        if let Some(fit) = &v.model_fit {
            text.push_str(&model_fit_table(fit).render());
        }
        text.push_str(&format!("\nverdict: {}\n", v.summary()));
        if let Some(t) = run.true_fault() {
            text.push_str(&format!("sidecar: true fault {}\n", describe_truth(t)));
        } else if run.known_healthy() == Some(true) {
            text.push_str("sidecar: healthy\n");
        }
        text.push_str(&format!(
            "threshold: per network, the upper {:.2} % prediction bound of healthy MSDs ({} over {} runs; Bonferroni over the networks and the model-based test); family-wise false-alarm rate <= {:.1} %\n",
            100.0 * (1.0 - v.false_alarm / (v.networks.len() + usize::from(v.model_fit.is_some())) as f64),
            model.healthy.method,
            model.healthy.runs.len(),
            100.0 * v.false_alarm
        ));
        emit(out, &text)?;
    }
    if let Some(p) = &args.plot {
        draw(p, &run.name, &v)?;
    }
    Ok(())
}

pub fn table(v: &Verdict) -> Table {
    let mut t = Table::new(&[
        ("net", true),
        ("MSD", false),
        ("healthy MSD", false),
        ("threshold", false),
        ("MSD/threshold", false),
        ("p", false),
        ("alarm", true),
    ]);
    for n in &v.networks {
        t.row(vec![
            n.name.clone(),
            f(n.msd, 4),
            f(n.healthy_msd, 4),
            f(n.threshold, 4),
            f(n.msd / n.threshold, 2),
            e(n.p_value, 2),
            if n.alarm { "ALARM".into() } else { "-".into() },
        ]);
    }
    t
}

/// The model-based fit: the best candidates, best first.
pub fn model_fit_table(fit: &crate::signature::ModelFit) -> Table {
    let mut t = Table::new(&[
        ("candidate", true),
        ("misfit", false),
        ("vs healthy", false),
        ("probability", false),
        ("severity (first order)", false),
    ]);
    for h in &fit.hypotheses {
        let severity = match h.suspect {
            crate::signature::Suspect::Shaft { .. } => {
                format!("xi {} (0.02 m)", f(h.severity(), 3))
            }
            crate::signature::Suspect::Bearing { .. } => format!("factor {}", f(h.severity(), 3)),
        };
        t.row(vec![
            h.suspect.describe(),
            f(h.misfit, 1),
            f(h.misfit - fit.misfit_healthy, 1),
            f(h.probability, 3),
            severity,
        ]);
    }
    t.row(vec![
        "healthy".into(),
        f(fit.misfit_healthy, 1),
        f(0.0, 1),
        "-".into(),
        "1".into(),
    ]);
    t
}

pub fn verdict_json(run: &Run, v: &Verdict) -> Value {
    let msd: serde_json::Map<String, Value> = v
        .networks
        .iter()
        .map(|n| (n.name.clone(), json!(n.msd)))
        .collect();
    // The model-based fit whose severity is reported.
    let severity_fit = v
        .model_fit
        .as_ref()
        .filter(|_| v.faulty && v.location.is_some());
    json!({
        "run": run.path.display().to_string(),
        "name": run.name,
        "msd": msd,
        "networks": v.networks,
        "verdict": {
            "faulty": v.faulty,
            "kind": v.kind.filter(|_| v.faulty),
            "segment": v.location.as_ref().map(|l| l.segment_name()),
            "position": v.location.as_ref().map(|l| l.position.name()),
            "position_m": v.location.as_ref().and_then(|l| l.position_m),
            "position_sd_m": v.location.as_ref().and_then(|l| l.position_sd_m),
            "axis": v.bearing.as_ref().map(|b| b.axis),
            "component": v.bearing.as_ref().map(|b| b.component),
            "factor": v.bearing.as_ref().map(|b| b.factor),
            "left_share": v.location.as_ref().map(|l| l.left_share),
            "confidence": v.confidence,
            "p_value": v.p_value,
            "alternative": v.alternative.as_ref().map(|a| json!({"segment": a.segment_name(), "position": a.position.name()})),
            "method": v.method,
            "xi_estimate": severity_fit.and_then(|m| m.xi()),
            "xi_sd": severity_fit.and_then(|m| m.xi_sd()),
            "msd_rule": v.msd_location.as_ref().map(|l| json!({"segment": l.segment_name(), "position": l.position.name(), "left_share": l.left_share})),
            "summary": v.summary(),
        },
        "model_fit": v.model_fit,
        "false_alarm": v.false_alarm,
        "true_fault": run.true_fault(),
    })
}

/// Bar chart of the MSDs (as the paper's Figs. 6-14) with each network's
/// threshold and typical healthy MSD.
pub fn draw(path: &Path, name: &str, v: &Verdict) -> Result<()> {
    let pe = plot::err(path);
    let n = v.networks.len();
    let top = v
        .networks
        .iter()
        .flat_map(|x| [x.msd, x.threshold])
        .fold(0.0f64, f64::max)
        .max(1e-12)
        * 1.4;
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(&pe)?;
    let caption = format!(
        "{name}: {}",
        v.location
            .as_ref()
            .map_or("healthy".to_string(), |l| format!(
                "fault in {}",
                l.describe()
            ))
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0.0..top)
        .map_err(&pe)?;
    let names: Vec<String> = v.networks.iter().map(|x| x.name.clone()).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                names[i as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc("network")
        .y_desc("MSD [healthy output std]")
        .draw()
        .map_err(&pe)?;
    chart
        .draw_series(v.networks.iter().enumerate().map(|(i, x)| {
            let c = if x.alarm {
                RED.mix(0.8)
            } else {
                RGBColor(70, 110, 180).mix(0.8)
            };
            Rectangle::new([(i as f64 - 0.3, 0.0), (i as f64 + 0.3, x.msd)], c.filled())
        }))
        .map_err(&pe)?
        .label("MSD (red: above threshold)")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], RED.mix(0.8).filled()));
    chart
        .draw_series(v.networks.iter().enumerate().map(|(i, x)| {
            PathElement::new(
                vec![(i as f64 - 0.4, x.threshold), (i as f64 + 0.4, x.threshold)],
                BLACK.stroke_width(2),
            )
        }))
        .map_err(&pe)?
        .label(format!(
            "threshold (false alarm <= {:.1} %)",
            100.0 * v.false_alarm
        ))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(v.networks.iter().enumerate().map(|(i, x)| {
            PathElement::new(
                vec![
                    (i as f64 - 0.4, x.healthy_msd),
                    (i as f64 + 0.4, x.healthy_msd),
                ],
                RGBColor(0, 150, 0).stroke_width(1),
            )
        }))
        .map_err(&pe)?
        .label("typical healthy MSD")
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 12, y)],
                RGBColor(0, 150, 0).stroke_width(1),
            )
        });
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(&pe)?;
    root.present().map_err(&pe)?;
    Ok(())
}

/// A true fault in one line: where, and how bad.
pub fn describe_truth(t: &TrueFault) -> String {
    match t {
        TrueFault::Shaft(s) => format!(
            "{} (zone {:.4}-{:.4} m, centre {:.4} m; xi_s {}, xi_b {}, L_d {} m)",
            t.describe(),
            s.start_m,
            s.start_m + s.length_m,
            s.centre_m,
            s.xi_s,
            s.xi_b,
            s.length_m
        ),
        TrueFault::Bearing(b) => format!(
            "{} (actuator force factor {}, probe gain {}, probe offset {} m)",
            t.describe(),
            b.force_factor,
            b.sensor_gain,
            b.sensor_offset_m
        ),
    }
}
