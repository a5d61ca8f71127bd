//! `diagnose calibrate`: the rotor file fitted to healthy runs
//! ([`crate::calibrate`]), written as a rotor file with each estimate, its
//! standard error and the file's value.

use std::path::PathBuf;

use serde_json::json;

use crate::calibrate::{calibrate, Calibration, Options};
use crate::common::{emit, emit_json};
use crate::error::{Error, Result};
use crate::runargs::{
    extract_all, operating_speed, path_string, sampled_loop, BaselineArgs, ColumnArgs, FeatureArgs,
};
use crate::table::{e, f, Table};

use super::train::healthy_runs;

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Healthy runs (records, or directories: their healthy cases).
    #[arg(long, required = true, num_args = 1.., value_name = "RUN")]
    pub healthy: Vec<PathBuf>,
    /// Calibrated rotor file to write (TOML, accepted by `--rotor`).
    #[arg(long, value_name = "CALIBRATED.toml")]
    pub out: PathBuf,
    #[command(flatten)]
    pub features: FeatureArgs,
    #[command(flatten)]
    pub baseline: BaselineArgs,
    #[command(flatten)]
    pub columns: ColumnArgs,
    /// JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    let spec = args.features.spec()?;
    if args.baseline.no_baseline || args.baseline.no_calibrate {
        return Err(Error::arg(
            if args.baseline.no_baseline {
                "--no-baseline"
            } else {
                "--no-calibrate"
            },
            "given",
            "calibrate needs the rotor model",
        ));
    }
    let mut rotor = args
        .baseline
        .rotor()?
        .expect("a rotor unless --no-baseline");
    let map = args.columns.load()?;
    let (runs, _) = healthy_runs(&args.healthy)?;
    let feats = extract_all(&runs, &map, &spec)?;
    let paths: Vec<String> = runs.iter().map(|r| path_string(&r.path)).collect();
    rotor.operation.speed_rad_s = operating_speed(&feats, &paths, args.baseline.speed)?;
    let measurement = crate::oracle::Measurement::of_rotor(&spec, &rotor, feats[0].dt)
        .sampled(sampled_loop(&feats, &paths)?, feats[0].ordering);
    let cal = calibrate(&rotor, &spec, &measurement, &feats, &Options::default())?;
    let source = args
        .baseline
        .rotor
        .as_ref()
        .map_or("rotors/default.toml (shipped)".to_string(), |p| {
            p.display().to_string()
        });
    std::fs::write(&args.out, cal.to_toml(&source)).map_err(|e| Error::io(&args.out, e))?;
    if args.json {
        return emit_json(
            out,
            &json!({ "out": args.out.display().to_string(), "calibration": cal }),
        );
    }
    let mut text = format!(
        "Calibration of {source} on {} healthy runs at {} rad/s ({} features)\n\n",
        cal.runs, rotor.operation.speed_rad_s, cal.features
    );
    text.push_str(&describe(&cal));
    text.push_str(&format!("wrote {}\n", args.out.display()));
    emit(out, &text)
}

/// The estimates beside the file's values, the fit's statistics and warnings
/// (also in `train` and `report`).
pub fn describe(cal: &Calibration) -> String {
    let mut t = Table::new(&[
        ("parameter", true),
        ("unit", true),
        ("file", false),
        ("estimate", false),
        ("+- se", false),
        ("change", false),
        ("", true),
    ]);
    for est in &cal.estimates {
        let noise = est.field.starts_with("measurement_noise.");
        if noise && !est.identified {
            continue;
        }
        t.row(vec![
            est.field.clone(),
            est.unit.clone(),
            if noise { "0".into() } else { e(est.nominal, 4) },
            e(est.value, 4),
            est.se.map_or("-".into(), |v| e(v, 2)),
            if noise || !est.identified {
                "".into()
            } else {
                format!("{:+.2} %", 100.0 * (est.value / est.nominal - 1.0))
            },
            if !est.identified {
                "held (not identifiable)".into()
            } else if est.at_bound {
                "AT BOUND".into()
            } else {
                "".into()
            },
        ]);
    }
    let mut s = t.render();
    let held_noise = cal
        .estimates
        .iter()
        .filter(|e| e.field.starts_with("measurement_noise.") && !e.identified)
        .count();
    s.push_str(&format!(
        "\nMeasurement noise: variance per sample of white noise on each recorded signal; {held_noise} signal(s) not identifiable (held at the file's value, 0 unless its [measurement_noise] says otherwise; not listed).\n\
         Misfit of the mean of the healthy runs (chi-square units, covariance x kappa = {:.2}): file {} -> calibrated {} for {} expected (z = {:.1}); {} iterations{}, {:.1} s.\n\
         Singular values of the weighted Jacobian (relative units): {}\n",
        cal.kappa,
        f(cal.misfit_nominal, 1),
        f(cal.misfit, 1),
        f(cal.dof, 0),
        cal.z,
        cal.iterations,
        if cal.converged { ", converged" } else { ", NOT converged" },
        cal.seconds,
        cal.singular_values
            .iter()
            .map(|v| e(*v, 1))
            .collect::<Vec<_>>()
            .join(" "),
    ));
    for w in &cal.warnings {
        s.push_str(&format!("WARNING: {w}\n"));
    }
    s
}
