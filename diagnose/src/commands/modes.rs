//! `diagnose modes`: every mode of the system at one speed.
//!
//! Whirl is `none` for a real eigenvalue and for an overdamped one whose
//! orbit decays by e^10 before it turns one radian (`|Im lambda| <= 0.1
//! |Re lambda|`, zeta > 0.995; `rotor_core::analysis::modal::NO_WHIRL_TURN_PER_E_FOLD`):
//! gyroscopic coupling gives the controller's integrator poles tiny
//! imaginary parts, and a forward/backward label there would mean nothing.

use std::path::PathBuf;

use plotters::prelude::*;
use serde_json::json;

use rotor_core::analysis::ShapeBasis;

use crate::common::{
    check_svg_path, emit, emit_json, mode_reports, parse_speed, whirl_name, Kind, ModeReport,
    RotorArgs, SystemArgs, TWO_PI,
};
use crate::error::Result;
use crate::plot;
use crate::table::{e, f, Table};

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: RotorArgs,
    /// Spin speed [rad/s]. Default: `operation.speed_rad_s` of the rotor file.
    #[arg(long, value_name = "RAD_S", value_parser = parse_speed, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Table and plot only: hide modes above this natural frequency [Hz] (JSON always has all).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub max_frequency_hz: Option<f64>,
    /// SVG of the eigenvalues: damping ratio over natural frequency.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(p) = &args.plot {
        check_svg_path(p)?;
    }
    if let Some(fmax) = args.max_frequency_hz {
        if !(fmax.is_finite() && fmax > 0.0) {
            return Err(crate::Error::arg(
                "--max-frequency-hz",
                fmax,
                "must be finite and > 0",
            ));
        }
    }
    let sys = args.common.load_for(args.system.bearings)?;
    let model = args.system.model;
    let speed = args.speed.unwrap_or(sys.spec.operation.speed_rad_s);
    let sm = sys.state_model(model.model(), speed)?;
    let basis = ShapeBasis::new(&sys, model.model())?;
    let modes = mode_reports(&sm, &basis);
    if args.common.json {
        emit_json(out, &json!({ "modes": modes }))?;
    } else {
        let shown: Vec<&ModeReport> = modes
            .iter()
            .filter(|m| args.max_frequency_hz.is_none_or(|fm| m.frequency_hz <= fm))
            .collect();
        let mut text = format!(
            "Modes of {} at {} rad/s ({:.3} Hz): {}, {} model, {} states\n\n",
            args.common.label(),
            speed,
            speed / TWO_PI,
            sys.spec.bearings.describe(),
            model.name(),
            sm.a.nrows()
        );
        text.push_str(&table(&shown).render());
        let unstable = modes.iter().filter(|m| m.eigenvalue_re >= 0.0).count();
        text.push_str(&format!(
            "\n{} modes ({} rotor, {} controller){}; spectral abscissa {:.4} 1/s{}\n",
            modes.len(),
            modes.iter().filter(|m| m.kind == Kind::Rotor).count(),
            modes.iter().filter(|m| m.kind == Kind::Controller).count(),
            if shown.len() < modes.len() {
                format!(
                    ", {} shown below {} Hz",
                    shown.len(),
                    args.max_frequency_hz.unwrap_or(f64::INFINITY)
                )
            } else {
                String::new()
            },
            modes
                .iter()
                .map(|m| m.eigenvalue_re)
                .fold(f64::NEG_INFINITY, f64::max),
            if unstable > 0 {
                format!(" -- UNSTABLE: {unstable} mode(s) with Re(lambda) >= 0")
            } else {
                String::new()
            },
        ));
        if speed == 0.0 {
            text.push_str("whirl at standstill: y and z decouple (degenerate pairs), so `mixed`/`forward`/`backward` there only reflects the eigenvector chosen in the pair\n");
        }
        text.push_str("whirl `none`: real or overdamped eigenvalue (|Im(lambda)| <= 0.1 |Re(lambda)|, the orbit decays by e^10 before it turns 1 rad)\n");
        text.push_str("shape: `bending` if at least half of the modal stiffness is shaft strain energy (column `bending [%]`), else rigid cylindrical/conical on the bearings\n");
        emit(out, &text)?;
    }
    if let Some(path) = &args.plot {
        draw(path, &modes, args.max_frequency_hz, speed)?;
    }
    Ok(())
}

/// The aligned table of modes.
pub fn table(modes: &[&ModeReport]) -> Table {
    let mut t = Table::new(&[
        ("#", false),
        ("kind", true),
        ("shape", true),
        ("whirl", true),
        ("f_n [Hz]", false),
        ("f_d [Hz]", false),
        ("zeta [-]", false),
        ("log dec [-]", false),
        ("bending [%]", false),
        ("Re(lambda) [1/s]", false),
        ("Im(lambda) [rad/s]", false),
    ]);
    for (i, m) in modes.iter().enumerate() {
        t.row(vec![
            (i + 1).to_string(),
            match m.kind {
                Kind::Rotor => "rotor".into(),
                Kind::Controller => "controller".into(),
            },
            m.shape.map_or("-".into(), |s| s.name().to_string()),
            whirl_name(m.whirl).into(),
            f(m.frequency_hz, 3),
            f(m.damped_frequency_hz, 3),
            f(m.damping_ratio, 5),
            m.log_dec.map_or("inf".into(), |v| f(v, 4)),
            m.bending_share.map_or("-".into(), |v| f(100.0 * v, 1)),
            e(m.eigenvalue_re, 4),
            e(m.eigenvalue_im, 4),
        ]);
    }
    t
}

fn draw(path: &std::path::Path, modes: &[ModeReport], fmax: Option<f64>, speed: f64) -> Result<()> {
    let pe = plot::err(path);
    let shown: Vec<&ModeReport> = modes
        .iter()
        .filter(|m| m.frequency_hz > 0.0 && fmax.is_none_or(|fm| m.frequency_hz <= fm))
        .collect();
    let (x0, x1) = plot::log_range(shown.iter().map(|m| m.frequency_hz), 1.5);
    let (y0, y1) = plot::range(shown.iter().map(|m| m.damping_ratio.clamp(-1.0, 1.0)), 0.08);
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(&pe)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Modes at {speed} rad/s: damping ratio over natural frequency"),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), y0.min(0.0)..y1)
        .map_err(&pe)?;
    chart
        .configure_mesh()
        .x_desc("natural frequency f_n [Hz]")
        .y_desc("damping ratio zeta [-]")
        .draw()
        .map_err(&pe)?;
    let series = [
        (Kind::Rotor, RED, "rotor modes"),
        (Kind::Controller, BLUE, "controller modes"),
    ];
    for (kind, color, label) in series {
        chart
            .draw_series(shown.iter().filter(|m| m.kind == kind).map(|m| {
                Circle::new(
                    (m.frequency_hz, m.damping_ratio.clamp(-1.0, 1.0)),
                    4,
                    color.filled(),
                )
            }))
            .map_err(&pe)?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
    }
    chart
        .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.5)))
        .map_err(&pe)?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(&pe)?;
    root.present().map_err(&pe)?;
    Ok(())
}
