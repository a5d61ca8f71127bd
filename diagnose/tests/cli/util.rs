//! Running the binary and writing rotor files.

use std::path::PathBuf;
use std::process::Command;

pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// `diagnose args` must exit 2 with every needle on stderr, nothing on stdout, no panic.
pub fn refused(args: &[&str], needles: &[&str]) {
    let r = run(args);
    assert_eq!(
        r.code, 2,
        "diagnose {args:?} must exit 2; stdout: {} stderr: {}",
        r.stdout, r.stderr
    );
    assert!(!r.stderr.contains("panicked"), "no panic: {}", r.stderr);
    for n in needles {
        assert!(
            r.stderr.contains(n),
            "diagnose {args:?}: stderr should name `{n}`: {}",
            r.stderr
        );
    }
    assert!(r.stdout.is_empty(), "nothing on stdout: {}", r.stdout);
}

pub fn run(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_diagnose"))
        .args(args)
        .output()
        .expect("the diagnose binary runs");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs a command that must succeed and parses its JSON output.
pub fn json(args: &[&str]) -> serde_json::Value {
    let r = run(args);
    assert_eq!(r.code, 0, "diagnose {args:?} failed: {}", r.stderr);
    serde_json::from_str(&r.stdout)
        .unwrap_or_else(|e| panic!("diagnose {args:?}: not JSON ({e}): {}", r.stdout))
}

/// A fresh path under cargo's per-test temporary directory.
pub fn tmp(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("diagnose-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    let _ = std::fs::remove_file(&p);
    p
}

/// Writes a rotor file and returns its path as a string.
pub fn rotor_file(name: &str, text: &str) -> String {
    let p = tmp(&format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// The default rotor file with `edit` applied to the spec.
pub fn rotor_with(name: &str, edit: impl FnOnce(&mut rotor_core::RotorSpec)) -> String {
    let mut spec = rotor_core::RotorSpec::default();
    edit(&mut spec);
    rotor_file(name, &spec.to_toml_string())
}

/// The `modes` array of `diagnose modes ... --json`, as (frequency, damped frequency, whirl, kind) tuples.
pub struct ModeRow {
    pub f: f64,
    pub fd: f64,
    pub zeta: f64,
    pub whirl: String,
    pub kind: String,
}

pub fn mode_rows(v: &serde_json::Value) -> Vec<ModeRow> {
    v["modes"]
        .as_array()
        .expect("modes array")
        .iter()
        .map(|m| ModeRow {
            f: m["frequency_hz"].as_f64().unwrap(),
            fd: m["damped_frequency_hz"].as_f64().unwrap(),
            zeta: m["damping_ratio"].as_f64().unwrap(),
            whirl: m["whirl"].as_str().unwrap().to_string(),
            kind: m["kind"].as_str().unwrap().to_string(),
        })
        .collect()
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
