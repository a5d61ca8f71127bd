//! `diagnose campbell`: rotor modes over a speed range, the critical speeds
//! where forward modes meet 1X, and where the first bending mode lies
//! relative to the running speed.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use rotor_core::analysis::{CampbellPoint, Shape, ShapeBasis, Whirl};
use rotor_core::RotorAmbSystem;
use serde::Serialize;
use serde_json::json;

use crate::common::{
    check_svg_path, emit, emit_json, report, ModeReport, ModelArg, RotorArgs, SpeedsArg,
    SystemArgs, TWO_PI,
};
use crate::error::{Error, Result};
use crate::plot;
use crate::table::{f, Table};

#[derive(Debug, Clone, clap::Args)]
#[command(mut_arg("speeds", |a| a.help(
    "Speed range FROM:TO:N [rad/s]. Default: 0 to twice the running speed, 101 points"
)))]
pub struct Args {
    #[command(flatten)]
    pub common: RotorArgs,
    #[command(flatten)]
    pub speeds: SpeedsArg,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Only rotor modes up to this natural frequency [Hz]. Default: 3x the 1X frequency at the top speed (at least 50 Hz).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub max_frequency_hz: Option<f64>,
    /// SVG Campbell diagram.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// A critical speed, refined so that the mode's damped frequency equals 1X.
#[derive(Debug, Clone, Serialize)]
pub struct Critical {
    pub speed_rad_s: f64,
    pub speed_rpm: f64,
    /// `speed / 2 pi` [Hz].
    pub frequency_hz: f64,
    /// The mode at that speed (forward whirl).
    pub mode: ModeReport,
    /// Index of the crossing mode among the rotor modes (frequency order) on the grid.
    pub mode_index: usize,
}

/// The first bending mode pair at the running speed.
#[derive(Debug, Clone, Serialize)]
pub struct RunningSpeed {
    pub speed_rad_s: f64,
    pub frequency_hz: f64,
    pub first_bending_backward: Option<ModeReport>,
    pub first_bending_forward: Option<ModeReport>,
    /// Forward first-bending frequency over the running frequency.
    pub forward_ratio_to_running: Option<f64>,
    /// Lowest critical speed of a bending mode [rad/s], if in the range.
    pub first_bending_critical_speed_rad_s: Option<f64>,
    /// `(critical - running) / running` (API 684-style separation margin; negative: runs above it).
    pub separation_margin: Option<f64>,
}

/// The rotor modes at `speed` (the Campbell point) and those of them the
/// table shows: oscillating ones up to `fmax` [Hz], classified (overdamped
/// high-frequency pairs split by the gyroscopic coupling have a tiny
/// imaginary part but |lambda| far above fmax).
fn rotor_modes(
    sys: &RotorAmbSystem,
    model: ModelArg,
    basis: &ShapeBasis,
    speed: f64,
    fmax: f64,
) -> Result<(CampbellPoint, Vec<ModeReport>)> {
    let sm = sys.state_model(model.model(), speed)?;
    let all = sm.rotor_modes();
    let reports = all
        .iter()
        .filter(|m| m.frequency_hz <= fmax && m.whirl != Whirl::None)
        .map(|m| report(*m, &sm, basis))
        .collect();
    Ok((
        CampbellPoint {
            speed_rad_s: speed,
            modes: all,
        },
        reports,
    ))
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(p) = &args.plot {
        check_svg_path(p)?;
    }
    let sys = args.common.load_for(args.system.bearings)?;
    let model = args.system.model;
    let op = sys.spec.operation.speed_rad_s;
    let range = args.speeds.or(0.0, (2.0 * op).max(1.0), 101);
    let fmax = match args.max_frequency_hz {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            return Err(Error::arg(
                "--max-frequency-hz",
                v,
                "must be finite and > 0",
            ))
        }
        Some(v) => v,
        None => (3.0 * range.to / TWO_PI).max(50.0),
    };
    let basis = ShapeBasis::new(&sys, model.model())?;
    let speeds = range.speeds();
    let mut points = Vec::with_capacity(speeds.len());
    let mut table_modes = Vec::with_capacity(speeds.len());
    for &s in &speeds {
        let (p, r) = rotor_modes(&sys, model, &basis, s, fmax)?;
        points.push(p);
        table_modes.push(r);
    }
    let criticals: Vec<Critical> = sys
        .refined_critical_speeds(model.model(), &points, fmax)?
        .into_iter()
        .map(|c| Critical {
            speed_rad_s: c.speed_rad_s,
            speed_rpm: c.speed_rad_s * 60.0 / TWO_PI,
            frequency_hz: c.speed_rad_s / TWO_PI,
            mode: ModeReport::new(c.mode, Some(c.shape)),
            mode_index: c.mode_index,
        })
        .collect();

    // The running speed and the first bending mode pair there.
    let (_, at_op) = rotor_modes(&sys, model, &basis, op, f64::INFINITY)?;
    let bending = |w: Whirl| {
        at_op
            .iter()
            .find(|m| m.shape == Some(Shape::Bending) && m.whirl == w)
            .cloned()
    };
    let fb_fwd = bending(Whirl::Forward);
    let fb_crit = criticals
        .iter()
        .find(|c| c.mode.shape == Some(Shape::Bending))
        .map(|c| c.speed_rad_s);
    let running = RunningSpeed {
        speed_rad_s: op,
        frequency_hz: op / TWO_PI,
        first_bending_backward: bending(Whirl::Backward),
        forward_ratio_to_running: fb_fwd
            .as_ref()
            .filter(|_| op > 0.0)
            .map(|m| m.damped_frequency_hz * TWO_PI / op),
        first_bending_forward: fb_fwd,
        first_bending_critical_speed_rad_s: fb_crit,
        separation_margin: fb_crit.filter(|_| op > 0.0).map(|c| (c - op) / op),
    };

    if args.common.json {
        let pts: Vec<_> = speeds
            .iter()
            .zip(&table_modes)
            .map(|(s, m)| json!({ "speed_rad_s": s, "modes": m }))
            .collect();
        emit_json(
            out,
            &json!({
                "rotor": args.common.label(),
                "bearings": sys.spec.bearings.describe(),
                "model": model.name(),
                "max_frequency_hz": fmax,
                "points": pts,
                "critical_speeds": criticals,
                "running_speed": running,
            }),
        )?;
    } else {
        emit(
            out,
            &human(
                args,
                &sys,
                &speeds,
                &table_modes,
                &criticals,
                &running,
                fmax,
            ),
        )?;
    }
    if let Some(path) = &args.plot {
        draw(path, &speeds, &table_modes, &criticals, op, fmax)?;
    }
    Ok(())
}

fn letter(w: Whirl) -> &'static str {
    match w {
        Whirl::Forward => "F",
        Whirl::Backward => "B",
        Whirl::Mixed => "M",
        Whirl::None => "-",
    }
}

fn human(
    args: &Args,
    sys: &RotorAmbSystem,
    speeds: &[f64],
    table_modes: &[Vec<ModeReport>],
    criticals: &[Critical],
    running: &RunningSpeed,
    fmax: f64,
) -> String {
    let mut s = format!(
        "Campbell diagram of {}: {}, {} model; rotor modes (participation > 0.5) up to {fmax:.1} Hz\n\
         damped frequency [Hz] per rotor mode in frequency order, whirl F forward / B backward / M mixed (standstill: y, z degenerate)\n\n",
        args.common.label(),
        sys.spec.bearings.describe(),
        args.system.model.name()
    );
    let n = table_modes.iter().map(Vec::len).max().unwrap_or(0);
    let headers: Vec<String> = [
        "speed [rad/s]".to_string(),
        "speed [rpm]".into(),
        "1X [Hz]".into(),
    ]
    .into_iter()
    .chain((1..=n).map(|i| format!("mode {i} [Hz]")))
    .collect();
    let cols: Vec<(&str, bool)> = headers.iter().map(|h| (h.as_str(), false)).collect();
    let mut t = Table::new(&cols);
    for (sp, ms) in speeds.iter().zip(table_modes) {
        let mut row = vec![f(*sp, 2), f(sp * 60.0 / TWO_PI, 1), f(sp / TWO_PI, 3)];
        for i in 0..n {
            row.push(ms.get(i).map_or(String::new(), |m| {
                format!("{} {}", f(m.damped_frequency_hz, 3), letter(m.whirl))
            }));
        }
        t.row(row);
    }
    s.push_str(&t.render());
    s.push_str("\nCritical speeds (forward rotor mode = 1X):\n");
    if criticals.is_empty() {
        s.push_str("  none in the speed range\n");
    } else {
        let mut t = Table::new(&[
            ("speed [rad/s]", false),
            ("speed [rpm]", false),
            ("frequency [Hz]", false),
            ("shape", true),
            ("bending [%]", false),
            ("zeta [-]", false),
            ("mode f_d at that speed [Hz]", false),
        ]);
        for c in criticals {
            t.row(vec![
                f(c.speed_rad_s, 3),
                f(c.speed_rpm, 1),
                f(c.frequency_hz, 4),
                c.mode.shape.map_or("-".into(), |x| x.name().into()),
                c.mode.bending_share.map_or("-".into(), |v| f(100.0 * v, 1)),
                f(c.mode.damping_ratio, 4),
                f(c.mode.damped_frequency_hz, 4),
            ]);
        }
        s.push_str(&t.render());
    }
    s.push_str(&format!("\nFirst bending mode vs running speed (operation.speed_rad_s = {} rad/s = {:.3} Hz = {:.0} rpm):\n", running.speed_rad_s, running.frequency_hz, running.speed_rad_s * 60.0 / TWO_PI));
    let line = |name: &str, m: &Option<ModeReport>| {
        match m {
        Some(m) => format!(
            "  {name}: {:.3} Hz = {:.1} rad/s = {:.3} x running speed, zeta {:.4}, {:.1} % of its modal stiffness in shaft bending\n",
            m.damped_frequency_hz,
            m.damped_frequency_hz * TWO_PI,
            if running.speed_rad_s > 0.0 { m.damped_frequency_hz * TWO_PI / running.speed_rad_s } else { f64::NAN },
            m.damping_ratio,
            100.0 * m.bending_share.unwrap_or(f64::NAN)
        ),
        None => format!("  {name}: none found\n"),
    }
    };
    s.push_str(&line("backward", &running.first_bending_backward));
    s.push_str(&line("forward ", &running.first_bending_forward));
    match (running.first_bending_critical_speed_rad_s, running.separation_margin) {
        (Some(c), Some(sm)) => s.push_str(&format!(
            "  first bending critical speed {c:.2} rad/s ({:.3} Hz): the rotor runs {} it, separation margin {:+.1} %\n",
            c / TWO_PI,
            if sm < 0.0 { "ABOVE (supercritical)" } else { "below" },
            100.0 * sm
        )),
        _ => s.push_str("  no bending critical speed in the speed range\n"),
    }
    s.push_str("  (The paper's remark on the unbalance suggests first bending modes near the running speed, docs/design.md#first-bending-mode; the lines above are what this model gives.)\n");
    s
}

fn draw(
    path: &Path,
    speeds: &[f64],
    table_modes: &[Vec<ModeReport>],
    criticals: &[Critical],
    op: f64,
    fmax: f64,
) -> Result<()> {
    let pe = plot::err(path);
    let x1 = speeds.last().copied().unwrap_or(1.0).max(1e-9);
    let x0 = speeds.first().copied().unwrap_or(0.0);
    let ytop = table_modes
        .iter()
        .flatten()
        .map(|m| m.damped_frequency_hz)
        .fold(x1 / TWO_PI, f64::max)
        .min(fmax)
        * 1.05;
    let root = SVGBackend::new(path, (1100, 750)).into_drawing_area();
    root.fill(&WHITE).map_err(&pe)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Campbell diagram (rotor modes)", ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1 + (x1 - x0) * 0.02, 0.0..ytop)
        .map_err(&pe)?;
    chart
        .configure_mesh()
        .x_desc("spin speed [rad/s]")
        .y_desc("damped natural frequency [Hz]")
        .draw()
        .map_err(&pe)?;
    let pts = |w: Whirl| -> Vec<(f64, f64)> {
        speeds
            .iter()
            .zip(table_modes)
            .flat_map(|(s, ms)| {
                ms.iter()
                    .filter(move |m| m.whirl == w)
                    .map(move |m| (*s, m.damped_frequency_hz))
            })
            .collect()
    };
    chart
        .draw_series(
            pts(Whirl::Forward)
                .into_iter()
                .map(|p| TriangleMarker::new(p, 5, RED.filled())),
        )
        .map_err(&pe)?
        .label("forward whirl")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 5, RED.filled()));
    chart
        .draw_series(
            pts(Whirl::Backward)
                .into_iter()
                .map(|p| Circle::new(p, 4, BLUE.filled())),
        )
        .map_err(&pe)?
        .label("backward whirl")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLUE.filled()));
    let mixed: Vec<(f64, f64)> = pts(Whirl::Mixed)
        .into_iter()
        .chain(pts(Whirl::None))
        .collect();
    chart
        .draw_series(mixed.into_iter().map(|p| Cross::new(p, 4, BLACK.mix(0.6))))
        .map_err(&pe)?
        .label("mixed (standstill: degenerate y/z pair)")
        .legend(|(x, y)| Cross::new((x + 10, y), 4, BLACK.mix(0.6)));
    chart
        .draw_series(LineSeries::new(
            [(x0, x0 / TWO_PI), (x1, x1 / TWO_PI)],
            BLACK.stroke_width(2),
        ))
        .map_err(&pe)?
        .label("1X")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    if op >= x0 && op <= x1 {
        let green = RGBColor(0, 140, 0);
        chart
            .draw_series(LineSeries::new(
                [(op, 0.0), (op, ytop)],
                green.stroke_width(2),
            ))
            .map_err(&pe)?
            .label(format!("running speed {op} rad/s"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(2))
            });
    }
    let magenta = RGBColor(200, 0, 200);
    chart
        .draw_series(
            criticals
                .iter()
                .map(|c| Circle::new((c.speed_rad_s, c.frequency_hz), 9, magenta.stroke_width(3))),
        )
        .map_err(&pe)?
        .label("critical speed")
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, magenta.stroke_width(2)));
    chart
        .draw_series(criticals.iter().map(|c| {
            Text::new(
                format!("{:.1} rad/s", c.speed_rad_s),
                (c.speed_rad_s, c.frequency_hz + ytop * 0.03),
                ("sans-serif", 15).into_font().color(&magenta),
            )
        }))
        .map_err(&pe)?;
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
