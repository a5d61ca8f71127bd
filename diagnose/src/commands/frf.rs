//! `diagnose frf`: a frequency response measured between two recorded
//! signals of an excitation test, H1 and H2 with coherence and confidence
//! intervals, beside the model's response of the same sampled loop.

use std::path::{Path, PathBuf};

use nalgebra::Complex;
use plotters::prelude::*;
use serde_json::json;

use crate::common::{check_svg_path, emit, emit_json};
use crate::data::{runs_at, Run};
use crate::error::{Error, Result};
use crate::excitation::{coil_headroom, measure, model_response, system_of, Measured, Segmenting};
use crate::plot;
use crate::runargs::ColumnArgs;
use crate::table::{e, f, Table};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Records (CSV or MCAP) or directories of them; each gives one estimate.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// The excitation signal (e.g. controller.injected_y1).
    #[arg(long, value_name = "SIGNAL")]
    pub input: String,
    /// The response (e.g. current_y1 for the sensitivity, bearing_y1 for the compliance).
    #[arg(long, value_name = "SIGNAL")]
    pub output: String,
    /// Segment length [s]. Default: the test signal's period (from the sidecar).
    #[arg(long, value_name = "SECONDS")]
    pub segment: Option<f64>,
    /// Transient skipped [s]. Default: the test's settling periods, else 0.
    #[arg(long, value_name = "SECONDS")]
    pub skip: Option<f64>,
    /// Confidence level of the intervals.
    #[arg(long, default_value_t = 0.95)]
    pub confidence: f64,
    /// Without the model's response (also when the sidecar cannot give it).
    #[arg(long)]
    pub no_model: bool,
    /// Bode plot (magnitude, phase, coherence) of the first run.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub columns: ColumnArgs,
    /// JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// One run's estimate with the model beside it.
pub struct RunFrf {
    pub measured: Measured,
    pub model: Option<Vec<Complex<f64>>>,
    /// The coil current left the bearing's linear range (see
    /// [`crate::excitation::coil_headroom`]).
    pub warning: Option<String>,
}

impl RunFrf {
    /// Lines whose model value lies in the measured confidence circle, and
    /// the lines that have a circle.
    pub fn model_inside(&self) -> Option<(usize, usize)> {
        let model = self.model.as_ref()?;
        let est = &self.measured.estimate;
        let mut inside = 0;
        let mut total = 0;
        for (&k, m) in self.measured.bins.iter().zip(model) {
            let r = est.ci_radius[k];
            if r.is_finite() {
                total += 1;
                inside += ((est.h1[k] - m).norm() <= r) as usize;
            }
        }
        Some((inside, total))
    }
}

pub fn estimate_runs(args: &Args) -> Result<Vec<RunFrf>> {
    if !(args.confidence > 0.0 && args.confidence < 1.0) {
        return Err(Error::arg(
            "--confidence",
            args.confidence,
            "must be in (0, 1)",
        ));
    }
    for (name, v) in [("--segment", args.segment), ("--skip", args.skip)] {
        if let Some(v) = v {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::arg(name, v, "must be finite and >= 0 [s]"));
            }
        }
    }
    let read = args.columns.load()?;
    let mut runs: Vec<Run> = Vec::new();
    for p in &args.runs {
        runs.extend(runs_at(p)?);
    }
    let seg = Segmenting {
        segment_s: args.segment,
        skip_s: args.skip,
        confidence: args.confidence,
    };
    runs.iter()
        .map(|run| {
            let measured = measure(run, &read, &args.input, &args.output, seg)?;
            let model = if args.no_model {
                None
            } else {
                let sys = system_of(run)?;
                model_response(run, &sys, &measured, &measured.freq_hz())?
            };
            let warning = coil_headroom(run, &read);
            Ok(RunFrf {
                measured,
                model,
                warning,
            })
        })
        .collect()
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(p) = &args.plot {
        check_svg_path(p)?;
    }
    let frfs = estimate_runs(args)?;
    for w in frfs.iter().filter_map(|r| r.warning.as_ref()) {
        eprintln!("warning: {w}");
    }
    if let (Some(p), Some(first)) = (&args.plot, frfs.first()) {
        draw(p, first)?;
    }
    if args.json {
        let runs: Vec<serde_json::Value> = frfs.iter().map(to_json).collect();
        return emit_json(out, &json!({ "runs": runs }));
    }
    let mut s = String::new();
    for r in &frfs {
        s.push_str(&render(r, args.confidence));
    }
    emit(out, &s)
}

fn cplx(z: Complex<f64>) -> serde_json::Value {
    json!({ "re": z.re, "im": z.im })
}

fn to_json(r: &RunFrf) -> serde_json::Value {
    let m = &r.measured;
    let est = &m.estimate;
    let lines: Vec<serde_json::Value> = m
        .bins
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            json!({
                "freq_hz": est.freq_hz[k],
                "h1": cplx(est.h1[k]),
                "h2": cplx(est.h2[k]),
                "coherence": est.coherence[k],
                "ci_radius": est.ci_radius[k],
                "model": r.model.as_ref().map(|v| cplx(v[i])),
            })
        })
        .collect();
    let inside = r.model_inside();
    json!({
        "run": m.run,
        "input": m.input,
        "output": m.output,
        "n_averages": est.n_averages,
        "window": format!("{:?}", m.window).to_lowercase(),
        "model_inside_ci": inside.map(|(a, b)| json!({"inside": a, "lines": b})),
        "warning": r.warning,
        "lines": lines,
    })
}

fn render(r: &RunFrf, confidence: f64) -> String {
    let m = &r.measured;
    let est = &m.estimate;
    let mut s = format!(
        "{}: H = {} / {}, {} averages ({} window), {} lines; {:.0} % intervals\n",
        m.run,
        m.output,
        m.input,
        est.n_averages,
        format!("{:?}", m.window).to_lowercase(),
        m.bins.len(),
        100.0 * confidence
    );
    let mut head = vec![
        "f [Hz]",
        "|H1|",
        "phase [deg]",
        "|H2|",
        "coherence",
        "|H1| low",
        "|H1| high",
        "+- phase [deg]",
    ];
    if r.model.is_some() {
        head.extend(["model |H|", "model phase", "in CI"]);
    }
    let cols: Vec<(&str, bool)> = head.iter().map(|h| (*h, false)).collect();
    let mut t = Table::new(&cols);
    for (i, &k) in m.bins.iter().enumerate() {
        let (lo, hi) = est.magnitude_ci(k);
        let mut row = vec![
            f(est.freq_hz[k], 2),
            e(est.h1[k].norm(), 5),
            f(est.h1[k].arg().to_degrees(), 2),
            e(est.h2[k].norm(), 5),
            f(est.coherence[k], 4),
            e(lo, 4),
            e(hi, 4),
            f(est.phase_ci_rad(k).to_degrees(), 2),
        ];
        if let Some(model) = &r.model {
            let z = model[i];
            row.push(e(z.norm(), 5));
            row.push(f(z.arg().to_degrees(), 2));
            row.push(
                if (est.h1[k] - z).norm() <= est.ci_radius[k] {
                    "yes"
                } else {
                    "no"
                }
                .into(),
            );
        }
        t.row(row);
    }
    s.push_str(&t.render());
    if let Some((a, b)) = r.model_inside() {
        s.push_str(&format!(
            "model inside the measured {:.0} % interval on {a} of {b} lines\n\n",
            100.0 * confidence
        ));
    }
    s
}

fn draw(path: &Path, r: &RunFrf) -> Result<()> {
    let pe = plot::err(path);
    let m = &r.measured;
    let est = &m.estimate;
    let fr = m.freq_hz();
    if fr.is_empty() {
        return Err(Error::data(path, "no lines to plot"));
    }
    let (x0, x1) = plot::log_range(fr.iter().copied(), 1.2);
    let root = SVGBackend::new(path, (1000, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(&pe)?;
    let root = root
        .titled(
            &format!("{}: {} / {}", m.run, m.output, m.input),
            ("sans-serif", 20),
        )
        .map_err(&pe)?;
    let panels = root.split_evenly((3, 1));
    type Curve = fn(Complex<f64>) -> f64;
    let db: Curve = |z| 20.0 * z.norm().log10();
    let deg: Curve = |z| z.arg().to_degrees();
    for (p, (label, curve)) in panels
        .iter()
        .take(2)
        .zip([("|H| [dB]", db), ("phase [deg]", deg)])
    {
        let meas: Vec<(f64, f64)> = m
            .bins
            .iter()
            .map(|&k| (est.freq_hz[k], curve(est.h1[k])))
            .collect();
        let model: Vec<(f64, f64)> = r
            .model
            .iter()
            .flat_map(|v| fr.iter().zip(v).map(|(x, z)| (*x, curve(*z))))
            .collect();
        let (y0, y1) = plot::range(meas.iter().chain(&model).map(|p| p.1), 0.08);
        let mut chart = ChartBuilder::on(p)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(&pe)?;
        chart
            .configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc(label)
            .draw()
            .map_err(&pe)?;
        if label.starts_with("|H|") {
            // The confidence interval of the magnitude.
            chart
                .draw_series(m.bins.iter().map(|&k| {
                    let (lo, hi) = est.magnitude_ci(k);
                    let lo = if lo > 0.0 { 20.0 * lo.log10() } else { y0 };
                    PathElement::new(
                        vec![
                            (est.freq_hz[k], lo.max(y0)),
                            (est.freq_hz[k], (20.0 * hi.log10()).min(y1)),
                        ],
                        BLUE.mix(0.4),
                    )
                }))
                .map_err(&pe)?;
        }
        chart
            .draw_series(meas.iter().map(|&p| Circle::new(p, 3, BLUE.filled())))
            .map_err(&pe)?
            .label("measured H1")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, BLUE.filled()));
        if !model.is_empty() {
            chart
                .draw_series(LineSeries::new(model.clone(), RED.stroke_width(2)))
                .map_err(&pe)?
                .label("model (sampled loop)")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(&pe)?;
    }
    let mut chart = ChartBuilder::on(&panels[2])
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), 0.0..1.05)
        .map_err(&pe)?;
    chart
        .configure_mesh()
        .x_desc("frequency [Hz]")
        .y_desc("coherence [-]")
        .draw()
        .map_err(&pe)?;
    chart
        .draw_series(
            m.bins
                .iter()
                .map(|&k| Circle::new((est.freq_hz[k], est.coherence[k]), 3, BLACK.filled())),
        )
        .map_err(&pe)?;
    root.present().map_err(&pe)?;
    Ok(())
}
