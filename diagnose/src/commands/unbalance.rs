//! `diagnose unbalance`: steady-state unbalance response at every disc over
//! a speed range (the rotor file's unbalance, the speed varying).

use std::path::{Path, PathBuf};

use nalgebra::Complex;
use plotters::prelude::*;
use rotor_core::analysis::unbalance_response;
use serde::Serialize;
use serde_json::json;

use crate::common::{check_svg_path, emit, emit_json, RotorArgs, SpeedsArg, SystemArgs, TWO_PI};
use crate::error::Result;
use crate::plot;
use crate::table::{e, f, Table};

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
    /// SVG of the amplitude over speed (log scale), per disc.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// Response of one disc: `y(t) = A_y cos(Omega t + phase_y)`, same for z.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DiscResponse {
    pub y_amplitude_m: f64,
    pub y_phase_deg: f64,
    pub z_amplitude_m: f64,
    pub z_phase_deg: f64,
}

impl DiscResponse {
    fn new(y: Complex<f64>, z: Complex<f64>) -> DiscResponse {
        DiscResponse {
            y_amplitude_m: y.norm(),
            y_phase_deg: y.arg().to_degrees(),
            z_amplitude_m: z.norm(),
            z_phase_deg: z.arg().to_degrees(),
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Point {
    pub speed_rad_s: f64,
    /// Whether the system is asymptotically stable at this speed (otherwise
    /// the steady state is not reached and the numbers are only formal).
    pub stable: bool,
    /// d1..d4.
    pub discs: Vec<DiscResponse>,
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(p) = &args.plot {
        check_svg_path(p)?;
    }
    let sys = args.common.load_for(args.system.bearings)?;
    let model = args.system.model;
    let op = sys.spec.operation.speed_rad_s;
    let range = args.speeds.or(0.0, (2.0 * op).max(1.0), 101);
    let names: Vec<String> = sys.spec.discs.iter().map(|d| d.name.clone()).collect();
    let unbalance = sys.unbalance();
    let response = |speed: f64| -> Result<Point> {
        let sm = sys.state_model(model.model(), speed)?;
        // Rows y_d1..y_d4, z_d1..z_d4 of the disc outputs.
        let c = sm.c_disc.rows(0, 8).into_owned();
        let y = unbalance_response(&sm.a, &sm.b_force, &c, &unbalance, speed);
        let stable = rotor_core::linalg::eigenvalues(&sm.a)?
            .iter()
            .all(|l| l.re < 0.0);
        Ok(Point {
            speed_rad_s: speed,
            stable,
            discs: (0..4).map(|d| DiscResponse::new(y[d], y[4 + d])).collect(),
        })
    };
    let points: Vec<Point> = range
        .speeds()
        .into_iter()
        .map(response)
        .collect::<Result<_>>()?;
    let at_running = response(op)?;
    // Peak of each disc's larger amplitude over the grid.
    let peaks: Vec<_> = (0..4)
        .map(|d| {
            let best = points.iter().max_by(|a, b| a.discs[d].y_amplitude_m.max(a.discs[d].z_amplitude_m).total_cmp(&b.discs[d].y_amplitude_m.max(b.discs[d].z_amplitude_m)));
            best.map(|p| json!({ "disc": names[d], "speed_rad_s": p.speed_rad_s, "amplitude_m": p.discs[d].y_amplitude_m.max(p.discs[d].z_amplitude_m) }))
        })
        .collect();
    let u = &sys.spec.unbalance;
    let unstable: Vec<f64> = points
        .iter()
        .filter(|p| !p.stable)
        .map(|p| p.speed_rad_s)
        .collect();
    if !unstable.is_empty() {
        eprintln!("diagnose: warning: the system is unstable at {} of the speeds (first {} rad/s): no steady state there", unstable.len(), unstable[0]);
    }
    if args.common.json {
        emit_json(
            out,
            &json!({
                "rotor": args.common.label(),
                "bearings": sys.spec.bearings.describe(),
                "model": model.name(),
                "convention": "y(t) = amplitude cos(speed t + phase); unbalance force F_y = m e speed^2 cos(speed t + phase_rad), F_z = m e speed^2 sin(speed t + phase_rad)",
                "unbalance": { "mass_eccentricity_kg_m": u.mass_eccentricity_kg_m, "phase_rad": u.phase_rad },
                "discs": names,
                "points": points,
                "running_speed": at_running,
                "peaks": peaks,
            }),
        )?;
    } else {
        let mut s = format!(
            "Unbalance response of {}: {}, {} model\nunbalance m e = {:?} kg m at phase {:?} rad (d1..d4); y(t) = |y| cos(speed t + phase)\n\n",
            args.common.label(),
            sys.spec.bearings.describe(),
            model.name(),
            u.mass_eccentricity_kg_m,
            u.phase_rad
        );
        let header = [
            ("speed [rad/s]", false),
            ("1X [Hz]", false),
            ("disc", true),
            ("|y| [m]", false),
            ("phase y [deg]", false),
            ("|z| [m]", false),
            ("phase z [deg]", false),
        ];
        let block = |pts: &[&Point]| {
            let mut t = Table::new(&header);
            for p in pts {
                for (d, r) in p.discs.iter().enumerate() {
                    t.row(vec![
                        f(p.speed_rad_s, 2),
                        f(p.speed_rad_s / TWO_PI, 3),
                        names[d].clone(),
                        e(r.y_amplitude_m, 4),
                        f(r.y_phase_deg, 2),
                        e(r.z_amplitude_m, 4),
                        f(r.z_phase_deg, 2),
                    ]);
                }
            }
            t.render()
        };
        s.push_str(&block(&points.iter().collect::<Vec<_>>()));
        s.push_str(&format!(
            "\nAt the running speed (operation.speed_rad_s = {op} rad/s):\n"
        ));
        s.push_str(&block(&[&at_running]));
        s.push_str("\nPeak amplitude over the range:\n");
        for p in peaks.iter().flatten() {
            s.push_str(&format!(
                "  {}: {:.4e} m at {} rad/s\n",
                p["disc"].as_str().unwrap_or("?"),
                p["amplitude_m"].as_f64().unwrap_or(f64::NAN),
                p["speed_rad_s"].as_f64().unwrap_or(f64::NAN)
            ));
        }
        emit(out, &s)?;
    }
    if let Some(path) = &args.plot {
        draw(path, &points, &names, op)?;
    }
    Ok(())
}

fn draw(path: &Path, points: &[Point], names: &[String], op: f64) -> Result<()> {
    let pe = plot::err(path);
    let x0 = points.first().map_or(0.0, |p| p.speed_rad_s);
    let x1 = points.last().map_or(1.0, |p| p.speed_rad_s).max(x0 + 1e-9);
    let (y0, y1) = plot::log_range(
        points.iter().flat_map(|p| {
            p.discs
                .iter()
                .flat_map(|d| [d.y_amplitude_m, d.z_amplitude_m])
        }),
        2.0,
    );
    let root = SVGBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(&pe)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Unbalance response amplitude per disc", ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
        .map_err(&pe)?;
    chart
        .configure_mesh()
        .x_desc("spin speed [rad/s]")
        .y_desc("amplitude [m]")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(&pe)?;
    let colors = [RED, BLUE, RGBColor(0, 140, 0), RGBColor(200, 0, 200)];
    // d1, d2 wide and d3, d4 narrow on top: a symmetric rotor's mirror discs stay visible.
    let widths = [5, 5, 2, 2];
    for (d, name) in names.iter().enumerate().take(4) {
        let color = colors[d];
        let width = widths[d];
        let ys: Vec<(f64, f64)> = points
            .iter()
            .map(|p| (p.speed_rad_s, p.discs[d].y_amplitude_m))
            .filter(|p| p.1 > 0.0)
            .collect();
        chart
            .draw_series(LineSeries::new(ys, color.stroke_width(width)))
            .map_err(&pe)?
            .label(format!("{name} y (line), z (dots)"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width))
            });
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| p.discs[d].z_amplitude_m > 0.0)
                    .map(|p| {
                        Circle::new((p.speed_rad_s, p.discs[d].z_amplitude_m), 2, color.filled())
                    }),
            )
            .map_err(&pe)?;
    }
    if op >= x0 && op <= x1 {
        chart
            .draw_series(LineSeries::new(
                [(op, y0), (op, y1)],
                BLACK.mix(0.5).stroke_width(1),
            ))
            .map_err(&pe)?
            .label(format!("running speed {op} rad/s"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(&pe)?;
    root.present().map_err(&pe)?;
    Ok(())
}
