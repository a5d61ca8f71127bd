//! `diagnose sensitivity`: the ISO 14839-3 test read from excitation runs.
//! Per run, the measured sensitivity `S = current / injected` of the
//! excited axis (loop broken at the current, the other axes closed), its
//! peak and zone, beside the model's: the continuous loop's peak (what
//! `diagnose controller` reports) and the sampled loop's, which is what a
//! run at the master's step can measure.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use rotor_core::controller::AXES;
use rotor_core::margins::{axis_margins, log_grid, loop_response, IsoZone};
use serde::Serialize;
use serde_json::json;

use crate::common::{check_svg_path, emit, emit_json};
use crate::data::{runs_at, Run};
use crate::error::{Error, Result};
use crate::excitation::{
    coil_headroom, injected_axis, measure, model_loop, system_of, test_signal, Measured, Segmenting,
};
use crate::plot;
use crate::runargs::ColumnArgs;
use crate::table::{f, Table};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Excitation runs (records with a test signal in their sidecar) or
    /// directories: a directory's runs without a test signal are skipped.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Lines whose confidence radius exceeds this fraction of |S| are left
    /// out of the peak (too noisy to grade).
    #[arg(long, default_value_t = 0.1, value_name = "FRACTION")]
    pub max_relative_ci: f64,
    /// Confidence level of the intervals.
    #[arg(long, default_value_t = 0.95)]
    pub confidence: f64,
    /// |S| of every axis with the zone limits (SVG).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub columns: ColumnArgs,
    /// JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// One axis' graded sensitivity.
#[derive(Debug, Clone, Serialize)]
pub struct AxisSensitivity {
    pub run: String,
    pub axis: String,
    /// Largest measured |S| over the graded lines.
    pub peak: f64,
    pub peak_frequency_hz: f64,
    /// Confidence interval of the peak's |S|.
    pub peak_low: f64,
    pub peak_high: f64,
    pub zone: IsoZone,
    /// The continuous loop's peak (`diagnose controller`).
    pub model_peak: f64,
    pub model_peak_frequency_hz: f64,
    pub model_zone: IsoZone,
    /// The sampled loop's peak (the run's step and exchange order).
    pub model_peak_sampled: f64,
    /// The sampled model's largest |S| on the graded lines.
    pub model_peak_on_lines: f64,
    /// Lines graded / lines excited.
    pub lines_graded: usize,
    pub lines: usize,
    /// Lines whose model value lies in the measured confidence circle.
    pub model_inside_ci: usize,
    /// The coil current left the bearing's linear range (see
    /// [`crate::excitation::coil_headroom`]).
    pub warning: Option<String>,
    #[serde(skip)]
    pub curve: Vec<(f64, f64, f64, f64)>,
    #[serde(skip)]
    pub model_curve: Vec<(f64, f64)>,
}

pub fn grade(args: &Args) -> Result<Vec<AxisSensitivity>> {
    if !(args.max_relative_ci > 0.0 && args.max_relative_ci.is_finite()) {
        return Err(Error::arg(
            "--max-relative-ci",
            args.max_relative_ci,
            "must be finite and > 0",
        ));
    }
    if !(args.confidence > 0.0 && args.confidence < 1.0) {
        return Err(Error::arg(
            "--confidence",
            args.confidence,
            "must be in (0, 1)",
        ));
    }
    let read = args.columns.load()?;
    let mut runs: Vec<Run> = Vec::new();
    for p in &args.runs {
        let found = runs_at(p)?;
        if p.is_dir() {
            runs.extend(found.into_iter().filter(|r| test_signal(r).is_ok()));
        } else {
            for r in &found {
                test_signal(r)?;
            }
            runs.extend(found);
        }
    }
    if runs.is_empty() {
        return Err(Error::data(
            &args.runs[0],
            "no excitation runs (records whose sidecar has a test signal) here",
        ));
    }
    let seg = Segmenting {
        segment_s: None,
        skip_s: None,
        confidence: args.confidence,
    };
    // A test of several axes at once measures each axis' S on its own lines.
    let mut out = Vec::new();
    for run in &runs {
        let t = test_signal(run)?.clone();
        let warning = coil_headroom(run, &read);
        for x in t.excited() {
            let m = measure(
                run,
                &read,
                &x.input_signal,
                &format!("current_{}", x.axis),
                seg,
            )?;
            let mut a = axis_sensitivity(run, &m, args.max_relative_ci)?;
            a.warning = warning.clone();
            out.push(a);
        }
    }
    Ok(out)
}

fn axis_sensitivity(run: &Run, m: &Measured, max_rel: f64) -> Result<AxisSensitivity> {
    let axis = injected_axis(&m.input).ok_or_else(|| {
        Error::data(
            &run.path,
            format!(
                "test signal {} is no injected current of y1, y4, z1 or z4",
                m.input
            ),
        )
    })?;
    let sys = system_of(run)?;
    let est = &m.estimate;
    let freqs = m.freq_hz();
    let (plant, lp) = model_loop(run, &sys, m)?.ok_or_else(|| {
        Error::data(
            &run.path,
            format!(
                "the sidecar's test signal `{}` is not an injected current (controller.injected_<axis>)",
                m.input
            ),
        )
    })?;
    let model: Vec<_> = lp.response(&freqs)?.row(0).iter().copied().collect();
    let mut best: Option<(f64, usize)> = None;
    let mut graded = 0;
    let mut inside = 0;
    let mut model_on_lines = 0.0f64;
    let mut curve = Vec::new();
    for (i, &k) in m.bins.iter().enumerate() {
        let s = est.h1[k].norm();
        let r = est.ci_radius[k];
        curve.push((est.freq_hz[k], s, (s - r).max(0.0), s + r));
        inside += ((est.h1[k] - model[i]).norm() <= r) as usize;
        if r.is_finite() && r <= max_rel * s {
            graded += 1;
            model_on_lines = model_on_lines.max(model[i].norm());
            if best.is_none_or(|(b, _)| s > b) {
                best = Some((s, k));
            }
        }
    }
    let (peak, k) = best.ok_or_else(|| {
        Error::data(
            &run.path,
            format!(
                "no line of S on axis {} has a confidence radius within {max_rel} of |S|: raise the test amplitude or the periods",
                AXES[axis]
            ),
        )
    })?;
    let r = est.ci_radius[k];
    // The continuous loop of this axis, on the grid `diagnose controller`
    // grades it on.
    let w = log_grid(1.0, 2e5, 6000);
    let cont = axis_margins(
        AXES[axis],
        &w,
        &loop_response(&plant, &sys.controller(), axis, &w),
    );
    // The sampled loop over its whole band up to Nyquist.
    let grid: Vec<f64> = log_grid(1.0, 0.45 / lp.h, 3000);
    let s_model = lp.response(&grid)?;
    let (mut sampled, mut model_curve) = (0.0f64, Vec::new());
    for (j, fz) in grid.iter().enumerate() {
        let v = s_model[(0, j)].norm();
        sampled = sampled.max(v);
        if *fz >= freqs[0] * 0.8 && *fz <= freqs[freqs.len() - 1] * 1.25 {
            model_curve.push((*fz, v));
        }
    }
    Ok(AxisSensitivity {
        run: m.run.clone(),
        axis: AXES[axis].to_string(),
        peak,
        peak_frequency_hz: est.freq_hz[k],
        peak_low: (peak - r).max(0.0),
        peak_high: peak + r,
        zone: IsoZone::from_sensitivity_peak(peak),
        model_peak: cont.sensitivity_peak,
        model_peak_frequency_hz: cont.sensitivity_peak_hz,
        model_zone: cont.iso_zone(),
        model_peak_sampled: sampled,
        model_peak_on_lines: model_on_lines,
        lines_graded: graded,
        lines: m.bins.len(),
        model_inside_ci: inside,
        warning: None,
        curve,
        model_curve,
    })
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(p) = &args.plot {
        check_svg_path(p)?;
    }
    let axes = grade(args)?;
    for w in axes.iter().filter_map(|a| a.warning.as_ref()) {
        eprintln!("warning: {w}");
    }
    if let Some(p) = &args.plot {
        draw(p, &axes)?;
    }
    if args.json {
        return emit_json(out, &json!({ "axes": axes }));
    }
    emit(out, &render(&axes, args.confidence))
}

pub fn render(axes: &[AxisSensitivity], confidence: f64) -> String {
    let mut s = format!(
        "Sensitivity S = current / injected per excited axis (ISO 14839-3 zones: A < 3, B < 4, C < 5, D above); peak over the lines whose {:.0} % confidence radius is within the limit:\n",
        100.0 * confidence
    );
    let head = [
        "run",
        "axis",
        "S peak",
        "95% low",
        "95% high",
        "at [Hz]",
        "zone",
        "model peak",
        "at [Hz]",
        "zone",
        "sampled model",
        "on lines",
        "lines",
        "model in CI",
    ];
    let cols: Vec<(&str, bool)> = head.iter().enumerate().map(|(i, h)| (*h, i < 2)).collect();
    let mut t = Table::new(&cols);
    for a in axes {
        t.row(vec![
            a.run.clone(),
            a.axis.clone(),
            f(a.peak, 3),
            f(a.peak_low, 3),
            f(a.peak_high, 3),
            f(a.peak_frequency_hz, 1),
            a.zone.name().into(),
            f(a.model_peak, 3),
            f(a.model_peak_frequency_hz, 1),
            a.model_zone.name().into(),
            f(a.model_peak_sampled, 3),
            f(a.model_peak_on_lines, 3),
            format!("{}/{}", a.lines_graded, a.lines),
            format!("{}/{}", a.model_inside_ci, a.lines),
        ]);
    }
    s.push_str(&t.render());
    s
}

fn draw(path: &Path, axes: &[AxisSensitivity]) -> Result<()> {
    let pe = plot::err(path);
    let xs = axes.iter().flat_map(|a| a.curve.iter().map(|c| c.0));
    let (x0, x1) = plot::log_range(xs, 1.2);
    let ymax = axes
        .iter()
        .flat_map(|a| a.curve.iter().map(|c| c.1))
        .fold(5.5f64, f64::max);
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(&pe)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Measured sensitivity |S| per axis (points, 95 % interval) and the sampled model (lines)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x0..x1).log_scale(), 0.0..ymax)
        .map_err(&pe)?;
    chart
        .configure_mesh()
        .x_desc("frequency [Hz]")
        .y_desc("|S| [-]")
        .draw()
        .map_err(&pe)?;
    let colors = [BLUE, RED, RGBColor(0, 140, 0), RGBColor(160, 0, 160)];
    for (a, color) in axes.iter().zip(colors.iter().cycle()) {
        let c = *color;
        chart
            .draw_series(a.curve.iter().map(|&(fz, _, lo, hi)| {
                PathElement::new(vec![(fz, lo), (fz, hi.min(ymax))], c.mix(0.4))
            }))
            .map_err(&pe)?;
        chart
            .draw_series(
                a.curve
                    .iter()
                    .map(|&(fz, s, _, _)| Circle::new((fz, s), 3, c.filled())),
            )
            .map_err(&pe)?
            .label(format!("{} ({}): peak {:.3}", a.axis, a.run, a.peak))
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
        chart
            .draw_series(LineSeries::new(a.model_curve.clone(), c.stroke_width(1)))
            .map_err(&pe)?;
    }
    plot::iso_zone_limits(&mut chart, x0, x1, path)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(&pe)?;
    root.present().map_err(&pe)?;
    Ok(())
}
