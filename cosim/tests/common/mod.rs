//! Helpers of the integration tests: the FMUs `cargo xtask fmu` builds,
//! running the `cosim` binary, reading its CSV.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// `target/fmu/fmi<v>/<model>.fmu`; fails with the command that builds it.
pub fn fmu(version: u8, model: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    let p = target
        .join("fmu")
        .join(format!("fmi{version}"))
        .join(format!("{model}.fmu"));
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask fmu` first",
        p.display()
    );
    p
}

/// A scratch directory under the target dir (kept for inspection).
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target").join("cosim-tests").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The scenario text with the FMU paths of `version` in front.
pub fn with_fmus(version: u8, body: &str) -> String {
    format!(
        "fmi_version = {version}\nplant_fmu = {:?}\ncontroller_fmu = {:?}\n{body}",
        fmu(version, "RotorAmb").display().to_string(),
        fmu(version, "AmbController").display().to_string()
    )
}

pub fn cosim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("cosim runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Header (without `time`) and rows (with time first).
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|s| s.trim_matches('"').to_string())
        .collect();
    assert_eq!(header[0], "time");
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (header[1..].to_vec(), rows)
}
