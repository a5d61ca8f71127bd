//! `diagnose controller`: the controller's coefficients and design, its
//! equivalent bearing stiffness and damping, the per-axis stability margins
//! with the ISO 14839-3 zone, and the closed-loop eigenvalues over speed.

use std::path::{Path, PathBuf};

use nalgebra::Complex;
use plotters::prelude::*;
use rotor_core::analysis::{EquivalentBearing, LoopStability};
use rotor_core::controller::TransferFunction6;
use rotor_core::margins::{log_grid, AxisMargins, IsoZone};
use rotor_core::RotorAmbSystem;
use serde::Serialize;
use serde_json::json;

use crate::common::{
    check_svg_path, emit, emit_json, whirl_name, ModelArg, RotorArgs, SpeedsArg, TWO_PI,
};
use crate::error::Result;
use crate::plot;
use crate::table::{e, f, Table};

#[derive(Debug, Clone, clap::Args)]
#[command(mut_arg("speeds", |a| a.help(
    "Speeds FROM:TO:N [rad/s] of the closed-loop eigenvalue sweep. Default: 0 to 1.5x the running speed, 31 points"
)))]
pub struct Args {
    #[command(flatten)]
    pub common: RotorArgs,
    #[command(flatten)]
    pub speeds: SpeedsArg,
    /// Mechanical model of the plant.
    #[arg(long, value_enum, default_value_t = ModelArg::Full)]
    pub model: ModelArg,
    /// SVG of the open loop of axis y1 (|L|, phase L) and the sensitivity |S| with the ISO zone limits.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// One axis' margins as the report shows them, with the sensitivity peak in
/// dB and its ISO 14839-3 zone.
#[derive(Debug, Clone, Serialize)]
pub struct AxisReport {
    #[serde(flatten)]
    pub margins: AxisMargins,
    pub sensitivity_peak_db: f64,
    pub iso_14839_zone: IsoZone,
}

/// The four axes' margins at one speed.
#[derive(Debug, Clone, Serialize)]
pub struct MarginsAtSpeed {
    pub speed_rad_s: f64,
    pub axes: Vec<AxisReport>,
}

fn cplx(v: &[Complex<f64>]) -> Vec<serde_json::Value> {
    v.iter()
        .map(|z| json!({ "re": z.re, "im": z.im }))
        .collect()
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    if let Some(p) = &args.plot {
        check_svg_path(p)?;
    }
    let sys = args.common.load()?;
    let op = sys.spec.operation.speed_rad_s;
    let tf = sys.transfer_function;
    let design = match (
        sys.spec.controller.numerator,
        sys.spec.controller.denominator,
    ) {
        (Some(_), Some(_)) => None,
        _ => Some(sys.spec.controller.design.unwrap_or_default()),
    };
    let source = match (&design, sys.spec.controller.design) {
        (None, _) => "raw coefficients from the rotor file ([controller] numerator, denominator)",
        (Some(_), Some(_)) => "design from the rotor file ([controller.design]), multiplied out",
        (Some(_), None) => {
            "default design (rotor_core::controller::ControllerDesign::default()), multiplied out"
        }
    };
    let poles = tf.poles();
    let zeros = tf.zeros();
    let eq_freqs = [0.1, 1.0, 10.0, op / TWO_PI, 100.0, 300.0, 1000.0];
    let eq: Vec<EquivalentBearing> = eq_freqs
        .iter()
        .filter(|v| **v > 0.0)
        .map(|&fz| sys.equivalent_bearing(fz))
        .collect();

    // Margins at standstill, running speed and 1.5x running speed; the open
    // loop of axis y1 for the plot.
    let w = log_grid(1.0, 2e5, 6000);
    let mut margins = Vec::new();
    let mut loops = Vec::new();
    for speed in [0.0, op, 1.5 * op] {
        let mut axes = sys.margins(args.model.model(), speed, &w)?;
        margins.push(MarginsAtSpeed {
            speed_rad_s: speed,
            axes: axes
                .iter()
                .map(|a| AxisReport {
                    margins: a.margins,
                    sensitivity_peak_db: a.margins.sensitivity_peak_db(),
                    iso_14839_zone: a.margins.iso_zone(),
                })
                .collect(),
        });
        loops.push((speed, axes.swap_remove(0).open_loop));
    }

    // Closed-loop eigenvalues over speed.
    let eig: Vec<LoopStability> = args
        .speeds
        .or(0.0, 1.5 * op, 31)
        .speeds()
        .into_iter()
        .map(|speed| sys.loop_stability(args.model.model(), speed))
        .collect::<rotor_core::Result<_>>()?;

    let amb = sys.amb();
    if args.common.json {
        emit_json(
            out,
            &json!({
                "rotor": args.common.label(),
                "source": source,
                "transfer_function": {
                    "form": "G(s) = (c5 s^5 + ... + c0) / (s^6 + a5 s^5 + ... + a0), sensor voltage [V] -> amplifier command [V]",
                    "numerator_c0_to_c5": tf.numerator,
                    "denominator_a0_to_a5": tf.denominator,
                    "time_scale_rad_s": tf.time_scale(),
                    "poles_rad_s": cplx(&poles),
                    "zeros_rad_s": cplx(&zeros),
                },
                "design": design,
                "amb": {
                    "displacement_stiffness_n_m": amb.displacement_stiffness(),
                    "current_stiffness_n_a": amb.current_stiffness(),
                    "sensor_gain_v_m": amb.sensor_gain_v_m,
                    "amplifier_gain_a_v": amb.amplifier_gain_a_v,
                },
                "equivalent_bearing": eq,
                "margins": margins,
                "eigenvalues": eig,
            }),
        )?;
    } else {
        emit(
            out,
            &human(
                args, &sys, source, &tf, &design, &poles, &zeros, &eq, &margins, &eig,
            ),
        )?;
    }
    if let Some(path) = &args.plot {
        draw(path, &w, &loops)?;
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn human(
    args: &Args,
    sys: &RotorAmbSystem,
    source: &str,
    tf: &TransferFunction6,
    design: &Option<rotor_core::controller::ControllerDesign>,
    poles: &[Complex<f64>],
    zeros: &[Complex<f64>],
    eq: &[EquivalentBearing],
    margins: &[MarginsAtSpeed],
    eig: &[LoopStability],
) -> String {
    let mut s = format!("Controller of {} ({source})\n\nG(s) = (c5 s^5 + ... + c0) / (s^6 + a5 s^5 + ... + a0), sensor voltage [V] -> amplifier command [V], same on all four axes\n", args.common.label());
    let mut t = Table::new(&[
        ("k", false),
        ("a_k [(rad/s)^(6-k)]", false),
        ("c_k [(rad/s)^(6-k)]", false),
    ]);
    for k in 0..6 {
        t.row(vec![
            k.to_string(),
            e(tf.denominator[k], 6),
            e(tf.numerator[k], 6),
        ]);
    }
    s.push_str(&t.render());
    let fmt = |v: &[Complex<f64>]| {
        v.iter()
            .map(|z| format!("{:.2}{:+.2}i", z.re, z.im))
            .collect::<Vec<_>>()
            .join(", ")
    };
    s.push_str(&format!(
        "poles [rad/s]: {}\nzeros [rad/s]: {}\n",
        fmt(poles),
        fmt(zeros)
    ));
    if let Some(d) = design {
        s.push_str("\nDesign: G(s) = -K (1 + wi/(s + eps)) (1 + s/wd)/(1 + s/(n wd)) (1 + s/wl)/(1 + s/(m wl)) wf^2/(s^2 + 2 zf wf s + wf^2) wb/(s + wb)\n");
        let mut t = Table::new(&[("parameter", true), ("value", false), ("unit", true)]);
        for (name, v, unit) in [
            ("gain K", d.gain, "V/V"),
            ("integral corner wi", d.integral_corner_rad_s, "rad/s"),
            ("integrator leak eps", d.integrator_leak_rad_s, "rad/s"),
            ("derivative corner wd", d.derivative_corner_rad_s, "rad/s"),
            ("derivative filter ratio n", d.derivative_filter_ratio, "-"),
            ("lead corner wl", d.lead_corner_rad_s, "rad/s"),
            ("lead ratio m", d.lead_ratio, "-"),
            ("roll-off wf", d.rolloff_rad_s, "rad/s"),
            ("roll-off damping zf", d.rolloff_damping, "-"),
            ("bandwidth wb", d.bandwidth_rad_s, "rad/s"),
        ] {
            t.row(vec![name.into(), format!("{v}"), unit.into()]);
        }
        s.push_str(&t.render());
    }
    let amb = sys.amb();
    s.push_str(&format!(
        "\nAMB: km_z = {:.1} N/m (the rotor sees -km_z), km_i = {:.3} N/A, ks = {} V/m, kp = {} A/V\n\
         Equivalent bearing of one axis, f = -(k_eq + i w c_eq) x with k_eq + i w c_eq = km_i kp ks G(i w) - km_z:\n",
        amb.displacement_stiffness(),
        amb.current_stiffness(),
        amb.sensor_gain_v_m,
        amb.amplifier_gain_a_v
    ));
    let mut t = Table::new(&[
        ("f [Hz]", false),
        ("k_eq [N/m]", false),
        ("c_eq [N s/m]", false),
    ]);
    for b in eq {
        t.row(vec![
            f(b.frequency_hz, 3),
            f(b.stiffness_n_m, 1),
            f(b.damping_n_s_m, 3),
        ]);
    }
    s.push_str(&t.render());
    s.push_str("\nMargins per axis (loop broken at the axis' current input, others closed; ISO 14839-3 zone from the sensitivity peak: A < 3 (9.5 dB), B < 4 (12 dB), C < 5 (14 dB), D above):\n");
    let mut t = Table::new(&[
        ("speed [rad/s]", false),
        ("axis", true),
        ("PM [deg]", false),
        ("at [Hz]", false),
        ("GM up [dB]", false),
        ("GM down [dB]", false),
        ("S peak [-]", false),
        ("S peak [dB]", false),
        ("at [Hz]", false),
        ("zone", true),
    ]);
    for m in margins {
        for a in &m.axes {
            let x = &a.margins;
            t.row(vec![
                f(m.speed_rad_s, 1),
                x.axis.into(),
                f(x.phase_margin_deg, 2),
                f(x.phase_crossover_hz, 2),
                f(x.gain_margin_up_db, 2),
                f(x.gain_margin_down_db, 2),
                f(x.sensitivity_peak, 3),
                f(a.sensitivity_peak_db, 2),
                f(x.sensitivity_peak_hz, 2),
                a.iso_14839_zone.name().into(),
            ]);
        }
    }
    s.push_str(&t.render());
    s.push_str(&format!("\nClosed-loop eigenvalues over speed ({} model): spectral abscissa and the least damped oscillating modes\n", args.model.name()));
    let mut t = Table::new(&[
        ("speed [rad/s]", false),
        ("abscissa [1/s]", false),
        ("rotor f_d [Hz]", false),
        ("rotor zeta [-]", false),
        ("rotor whirl", true),
        ("ctrl f_d [Hz]", false),
        ("ctrl zeta [-]", false),
    ]);
    for p in eig {
        let (rf, rz, rw) = p
            .least_damped_rotor
            .map_or(("-".into(), "-".into(), "-"), |m| {
                (
                    f(m.damped_frequency_hz, 3),
                    f(m.damping_ratio, 5),
                    whirl_name(m.whirl),
                )
            });
        let (cf, cz) = p
            .least_damped_controller
            .map_or(("-".into(), "-".into()), |m| {
                (f(m.damped_frequency_hz, 3), f(m.damping_ratio, 5))
            });
        t.row(vec![
            f(p.speed_rad_s, 2),
            f(p.spectral_abscissa, 4),
            rf,
            rz,
            rw.into(),
            cf,
            cz,
        ]);
    }
    s.push_str(&t.render());
    let worst = eig
        .iter()
        .map(|p| p.spectral_abscissa)
        .fold(f64::NEG_INFINITY, f64::max);
    s.push_str(&format!(
        "largest spectral abscissa over the sweep: {worst:.4} 1/s ({})\n",
        if worst < 0.0 { "stable" } else { "UNSTABLE" }
    ));
    s
}

fn draw(path: &Path, w: &[f64], loops: &[(f64, Vec<Complex<f64>>)]) -> Result<()> {
    let pe = plot::err(path);
    let hz: Vec<f64> = w.iter().map(|x| x / TWO_PI).collect();
    let (x0, x1) = (hz[0], hz[hz.len() - 1]);
    let root = SVGBackend::new(path, (1000, 1100)).into_drawing_area();
    root.fill(&WHITE).map_err(&pe)?;
    let root = root
        .titled(
            "Open loop L(jw) and sensitivity S = 1/(1+L) of axis y1",
            ("sans-serif", 22),
        )
        .map_err(&pe)?;
    let panels = root.split_evenly((3, 1));
    let colors = [BLUE, RED, RGBColor(0, 140, 0)];
    type Curve = fn(Complex<f64>) -> f64;
    let curves: [(&str, Curve); 3] = [
        ("|L| [dB]", |l| 20.0 * l.norm().log10()),
        ("phase L [deg]", |l| l.arg().to_degrees()),
        ("|S| [-]", |l| 1.0 / (Complex::new(1.0, 0.0) + l).norm()),
    ];
    for (panel, (ylabel, curve)) in panels.iter().zip(curves) {
        let ys: Vec<f64> = loops
            .iter()
            .flat_map(|(_, l)| l.iter().map(|v| curve(*v)))
            .collect();
        let (mut y0, mut y1) = plot::range(ys.iter().copied(), 0.05);
        if ylabel.starts_with("|S|") {
            y0 = 0.0;
            y1 = y1.max(5.5);
        }
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(&pe)?;
        chart
            .configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc(ylabel)
            .draw()
            .map_err(&pe)?;
        for ((speed, l), color) in loops.iter().zip(colors) {
            chart
                .draw_series(LineSeries::new(
                    hz.iter().zip(l).map(|(x, v)| (*x, curve(*v))),
                    color.stroke_width(2),
                ))
                .map_err(&pe)?
                .label(format!("{speed} rad/s"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        if ylabel.starts_with("|S|") {
            plot::iso_zone_limits(&mut chart, x0, x1, path)?;
        }
        if ylabel.starts_with("|L|") {
            chart
                .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.5)))
                .map_err(&pe)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(&pe)?;
    }
    root.present().map_err(&pe)?;
    Ok(())
}
