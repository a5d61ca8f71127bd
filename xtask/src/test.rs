//! `cargo xtask test`: every test of the project, Rust and Python, in the
//! order that lets each stage use what the previous one built.
//!
//! The Python venv lives in `.venv/` and is rebuilt when
//! `tests/python/requirements.txt` changes (a copy of it marks the venv).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs a command, echoing it; a non-zero exit is an error.
pub fn run(cmd: &mut Command) -> Result<(), String> {
    println!("\n==> {cmd:?}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{cmd:?} failed: {status}"))
    }
}

fn cargo(root: &Path) -> Command {
    let mut c = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    c.current_dir(root);
    c
}

/// Creates or refreshes `.venv` from the pinned requirements.
pub fn ensure_venv(root: &Path) -> Result<PathBuf, String> {
    let venv = root.join(".venv");
    let python = venv.join("bin/python");
    let req = root.join("tests/python/requirements.txt");
    let stamp = venv.join("requirements.installed");
    let wanted = std::fs::read_to_string(&req).map_err(|e| format!("{}: {e}", req.display()))?;
    if python.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return Ok(python);
    }
    run(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
    run(Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "-r",
        ])
        .arg(&req))?;
    std::fs::write(&stamp, wanted).map_err(|e| format!("{}: {e}", stamp.display()))?;
    Ok(python)
}

/// Prints the free space where the build and the tests write: the tests need
/// a few GiB (the FMUs, two build profiles, the records of the Python tests),
/// and a full disk shows up as scattered "No space left on device" errors.
fn disk_space(root: &Path) {
    if let Ok(out) = Command::new("df")
        .args(["-h", "."])
        .current_dir(root)
        .output()
    {
        print!("{}", String::from_utf8_lossy(&out.stdout));
    }
}

pub fn run_tests(
    root: &Path,
    target: &Path,
    build_fmus: impl Fn() -> Result<(), String>,
) -> Result<(), String> {
    disk_space(root);
    // Style first: a formatting or lint failure should not wait for the
    // long tests (the README's test command is CI's).
    run(cargo(root).args(["fmt", "--all", "--check"]))?;
    run(cargo(root).args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--release",
        "--",
        "-D",
        "warnings",
    ]))?;
    let python = ensure_venv(root)?;
    build_fmus()?;
    run(cargo(root).args(["build", "--release", "--workspace", "--bins"]))?;
    run(cargo(root)
        .args(["test", "--release", "--workspace"])
        .env("ROTOR_PYTHON", &python))?;
    // pytest's temporary files under the target directory, emptied at each
    // run, not piling up in /tmp (a full /tmp once failed every test there).
    let basetemp = target.join("pytest");
    let mut pytest = Command::new(&python);
    pytest
        .current_dir(root)
        .args(["-m", "pytest", "-q", "tests/python", "--basetemp"])
        .arg(&basetemp)
        .env("ROTOR_PYTHON", &python)
        .env("FMU_DIR", target.join("fmu"))
        .env("DIAGNOSE_BIN", target.join("release/diagnose"))
        .env("COSIM_BIN", target.join("release/cosim"));
    run(&mut pytest)
}
