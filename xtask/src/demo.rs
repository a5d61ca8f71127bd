//! `cargo xtask demo`: the main job end to end. Builds the FMUs and the
//! tools, prints the rotordynamic picture of the default machine, runs the
//! paper's campaign (and two AMB axis faults) through the FMUs, calibrates
//! the rotor file to the healthy runs and diagnoses the campaign; then the
//! active part: the ISO 14839-3 sensitivity test of the four axes, one FRF
//! plot, and every case again with the test signal, located from its
//! frequency responses. Everything lands in `out/demo/`.

use std::path::Path;
use std::process::Command;

use crate::test::run;

pub fn run_demo(
    root: &Path,
    target: &Path,
    build_fmus: impl Fn() -> Result<(), String>,
) -> Result<(), String> {
    let out = root.join("out/demo");
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    build_fmus()?;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    run(Command::new(&cargo).current_dir(root).args([
        "build",
        "--release",
        "-p",
        "diagnose",
        "-p",
        "cosim",
    ]))?;
    let diagnose = target.join("release/diagnose");
    let cosim = target.join("release/cosim");
    let svg = |name: &str| out.join(name).display().to_string();
    run(Command::new(&diagnose).args(["controller", "--plot", &svg("controller.svg")]))?;
    run(Command::new(&diagnose).args([
        "campbell",
        "--speeds",
        "0:472:48",
        "--plot",
        &svg("campbell.svg"),
    ]))?;
    run(Command::new(&diagnose).args([
        "unbalance",
        "--speeds",
        "20:472:114",
        "--plot",
        &svg("unbalance.svg"),
    ]))?;
    let runs = out.join("runs");
    // 60 s records keep the demo in minutes on two cores; the campaign file's
    // own 100 s (or --duration 500) sharpen the statistics (README).
    run(Command::new(&cosim)
        .current_dir(root)
        .arg("run")
        .arg("scenarios/paper.toml")
        .arg("--out")
        .arg(&runs)
        .args(["--duration", "60"]))?;
    // The rotor file fitted to the healthy runs (estimates beside the file's
    // values, standard errors, what the data cannot determine); `report`
    // below does the same fit before it builds the candidate bank.
    let healthy: Vec<_> = (1..=6)
        .map(|k| runs.join(format!("healthy-seed{k}.csv")))
        .collect();
    run(Command::new(&diagnose)
        .arg("calibrate")
        .arg("--healthy")
        .args(&healthy)
        .arg("--out")
        .arg(out.join("calibrated.toml")))?;
    run(Command::new(&diagnose)
        .arg("report")
        .arg(&runs)
        .arg("--train-on-healthy")
        .arg("--plots")
        .arg(out.join("msd")))?;
    // Past the paper: Eq. (23)-(26) by least squares, stiffness loss per segment.
    let mut tests: Vec<_> = [
        "healthy-test",
        "healthy-test-mesh-s1",
        "healthy-test-mesh-s3",
    ]
    .iter()
    .map(|n| runs.join(format!("{n}.csv")))
    .collect();
    for seg in ["s1", "s2", "s3"] {
        for pos in ["near-left", "centre", "near-right"] {
            tests.push(runs.join(format!("paper-{seg}-{pos}.csv")));
        }
    }
    run(Command::new(&diagnose)
        .arg("compat")
        .arg("--healthy")
        .args(&healthy)
        .arg("--")
        .args(&tests))?;
    // The AMB as exciter: the ISO 14839-3 test of the four axes, one
    // frequency response, and the cases again with the test signal.
    let sensitivity = out.join("sensitivity");
    run(Command::new(&cosim)
        .current_dir(root)
        .arg("run")
        .arg("scenarios/sensitivity.toml")
        .arg("--out")
        .arg(&sensitivity))?;
    run(Command::new(&diagnose)
        .arg("sensitivity")
        .arg(&sensitivity)
        .arg("--plot")
        .arg(out.join("sensitivity.svg")))?;
    run(Command::new(&diagnose)
        .arg("frf")
        .arg(sensitivity.join("sensitivity-y1.csv"))
        .args([
            "--input",
            "controller.injected_y1",
            "--output",
            "bearing_y1",
            "--plot",
        ])
        .arg(out.join("frf-y1.svg")))?;
    let excited = out.join("excited");
    run(Command::new(&cosim)
        .current_dir(root)
        .arg("run")
        .arg("scenarios/excited.toml")
        .arg("--out")
        .arg(&excited))?;
    let tests: Vec<_> = std::fs::read_dir(&excited)
        .map_err(|e| format!("{}: {e}", excited.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "csv")
                && !p
                    .file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("excited-healthy-"))
        })
        .collect();
    let mut tests = tests;
    tests.sort();
    tests.insert(0, excited.join("excited-healthy-test.csv"));
    run(Command::new(&diagnose)
        .arg("frf-locate")
        .arg("--baseline")
        .arg(excited.join("excited-healthy-1.csv"))
        .arg(excited.join("excited-healthy-2.csv"))
        .arg("--")
        .args(&tests))?;
    println!("\nplots and results in {}", out.display());
    Ok(())
}
