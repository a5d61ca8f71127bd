//! `cosim run`: select the cases of a campaign (`--only`, `--shard`),
//! validate all of them against the FMUs before the first step, skip the
//! complete ones, and run the rest on `--jobs` threads sharing the loaded
//! FMUs, with one progress bar over all steps.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::sync::{Arc, Mutex};

use indicatif::{ProgressBar, ProgressStyle};

use crate::error::{Error, Kind, Result};
use crate::fmu::Fmu;
use crate::resolve::{self, Binding, Role};
use crate::scenario::{self, Case, Format, McapEncoding};
use crate::{case, ui};

#[derive(Debug, Clone, Default)]
pub struct Options {
    pub out: PathBuf,
    pub only: Vec<String>,
    pub duration_s: Option<f64>,
    pub format: Option<Format>,
    pub mcap_encoding: Option<McapEncoding>,
    /// (k, n), 1 <= k <= n: run cases i (0-based) with i % n == k - 1.
    pub shard: Option<(usize, usize)>,
    pub jobs: usize,
    pub verbose: bool,
}

/// `K/N` with 1 <= K <= N.
pub fn parse_shard(s: &str) -> std::result::Result<(usize, usize), String> {
    let bad = || format!("--shard {s}: expected K/N with 1 <= K <= N, e.g. 1/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The cases of `file` after overrides, `--only` and `--shard`, in file order.
pub fn select(file: &Path, opts: &Options) -> Result<Vec<Case>> {
    let mut cases = scenario::load(file)?;
    for c in &mut cases {
        if let Some(d) = opts.duration_s {
            c.duration_s = d;
        }
        if let Some(f) = opts.format {
            c.format = f;
        }
        if let Some(e) = opts.mcap_encoding {
            c.mcap_encoding = e;
        }
        scenario::check(c).map_err(|e| {
            e.context(format!(
                "scenario \"{}\" with the command-line overrides",
                c.name
            ))
        })?;
    }
    if !opts.only.is_empty() {
        for pattern in &opts.only {
            if !cases.iter().any(|c| resolve::glob(pattern, &c.name)) {
                return Err(Error::bad_input(resolve::unknown(
                    "scenario (--only)",
                    pattern,
                    cases.iter().map(|c| c.name.as_str()),
                )));
            }
        }
        cases.retain(|c| opts.only.iter().any(|p| resolve::glob(p, &c.name)));
    }
    if let Some((k, n)) = opts.shard {
        cases = cases
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % n == k - 1)
            .map(|(_, c)| c)
            .collect();
    }
    Ok(cases)
}

/// Loads every FMU the cases name, once each, checking role and version.
pub fn load_fmus(cases: &[Case]) -> Result<HashMap<(PathBuf, u8), Arc<Fmu>>> {
    let mut fmus = HashMap::new();
    for c in cases {
        for (role, path) in [
            (Role::Plant, &c.plant_fmu),
            (Role::Controller, &c.controller_fmu),
        ] {
            let key = (path.clone(), c.fmi_version);
            if let std::collections::hash_map::Entry::Vacant(slot) = fmus.entry(key) {
                let f = Fmu::open(path, role.name(), c.fmi_version)
                    .map_err(|e| e.context(format!("scenario \"{}\"", c.name)))?;
                slot.insert(Arc::new(f));
            }
        }
    }
    Ok(fmus)
}

pub type Loaded = Vec<(Case, Binding, [Arc<Fmu>; 2])>;

/// Binds every case to its FMUs; all errors of all cases at once.
pub fn bind_all(cases: Vec<Case>) -> Result<Loaded> {
    let fmus = load_fmus(&cases)?;
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for c in cases {
        let pair = [
            fmus[&(c.plant_fmu.clone(), c.fmi_version)].clone(),
            fmus[&(c.controller_fmu.clone(), c.fmi_version)].clone(),
        ];
        match resolve::bind(&c, [&pair[0].md, &pair[1].md]) {
            Ok(b) => out.push((c, b, pair)),
            Err(e) => errors.push(format!("scenario \"{}\":\n  {}", c.name, e.message)),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(Error::bad_input(errors.join("\n")))
    }
}

fn bar(total: u64, cases: usize) -> ProgressBar {
    let pb = ProgressBar::new(total);
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent:>3}% {msg} ETA {eta}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(format!("0/{cases} cases"));
    pb
}

pub fn run(file: &Path, opts: &Options) -> Result<()> {
    let cases = select(file, opts)?;
    if cases.is_empty() {
        ui::eprintln("no case selected (this shard is empty)");
        return Ok(());
    }
    let loaded = bind_all(cases)?;
    std::fs::create_dir_all(&opts.out)
        .map_err(|e| Error::output(format!("--out {}: {e}", opts.out.display())))?;
    let (todo, done): (Vec<_>, Vec<_>) = loaded.into_iter().partition(|(c, _, f)| {
        use crate::output::sidecar::{complete_sidecar, stale_fmus};
        let Some(sidecar) = complete_sidecar(&opts.out, c) else {
            return true;
        };
        let stale = stale_fmus(&sidecar, [&f[0], &f[1]]);
        if !stale.is_empty() {
            ui::eprintln(&format!(
                "rerun {}: its outputs were made with another {} FMU build",
                c.name,
                stale.join(" and ")
            ));
        }
        !stale.is_empty()
    });
    for (c, _, _) in &done {
        ui::eprintln(&format!("skip {}: complete outputs exist", c.name));
    }
    if todo.is_empty() {
        return Ok(());
    }
    let total: u64 = todo.iter().map(|(c, _, _)| c.steps()).sum();
    let pb = bar(total, todo.len());
    ui::set_bar(Some(pb.clone()));
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let failures: Mutex<Vec<(String, Error)>> = Mutex::new(Vec::new());
    let jobs = opts.jobs.clamp(1, todo.len());
    crate::interrupt::install();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                if crate::interrupt::received().is_some() {
                    break;
                }
                let i = next.fetch_add(1, AtomicOrdering::Relaxed);
                let Some((c, b, fmus)) = todo.get(i) else {
                    break;
                };
                let progress = |n: u64| pb.inc(n);
                let r = case::run(
                    c,
                    b,
                    [&fmus[0], &fmus[1]],
                    &opts.out,
                    opts.verbose,
                    &progress,
                );
                let n = finished.fetch_add(1, AtomicOrdering::Relaxed) + 1;
                pb.set_message(format!("{n}/{} cases", todo.len()));
                match r {
                    Ok(d) => ui::eprintln(&format!(
                        "done {}: {} steps, {} rows, {:.2} s ({:.1} simulated s per wall s)",
                        c.name,
                        d.steps,
                        d.rows,
                        d.total_s,
                        d.steps as f64 * c.step_s / d.loop_s.max(1e-9)
                    )),
                    // Reported once, at the end, with the cases never started.
                    Err(e) if e.kind == Kind::Interrupted => {
                        if let Ok(mut f) = failures.lock() {
                            f.push((c.name.clone(), e));
                        }
                    }
                    Err(e) => {
                        ui::eprintln(&format!("FAILED {}: {}", c.name, e.message));
                        if let Ok(mut f) = failures.lock() {
                            f.push((c.name.clone(), e));
                        }
                    }
                }
            });
        }
    });
    pb.finish_and_clear();
    ui::set_bar(None);
    let failures = failures.into_inner().unwrap_or_default();
    let not_started = todo.len().saturating_sub(finished.into_inner());
    if let Some(signal) = crate::interrupt::received()
        .filter(|_| not_started > 0 || failures.iter().any(|(_, e)| e.kind == Kind::Interrupted))
    {
        return Err(interrupted(signal, &failures, not_started));
    }
    if failures.is_empty() {
        return Ok(());
    }
    let kind = failures
        .iter()
        .map(|(_, e)| e.kind)
        .max()
        .unwrap_or(Kind::Simulation);
    let list: Vec<String> = failures
        .iter()
        .map(|(n, e)| format!("  {n}: {}", e.message))
        .collect();
    Err(Error {
        kind,
        message: format!(
            "{} of {} cases failed:\n{}",
            failures.len(),
            todo.len(),
            list.join("\n")
        ),
    })
}

/// One line per case the signal stopped (their sidecars say incomplete),
/// then the other failures and the cases never started, if any.
fn interrupted(signal: &str, failures: &[(String, Error)], not_started: usize) -> Error {
    let mut lines: Vec<String> = failures
        .iter()
        .filter(|(_, e)| e.kind == Kind::Interrupted)
        .map(|(n, _)| format!("interrupted: case {n} left incomplete; rerun to redo it"))
        .collect();
    if lines.is_empty() {
        lines.push(format!("interrupted by {signal} between cases"));
    }
    let other: Vec<String> = failures
        .iter()
        .filter(|(_, e)| e.kind != Kind::Interrupted)
        .map(|(n, e)| format!("  {n}: {}", e.message))
        .collect();
    if !other.is_empty() {
        lines.push(format!(
            "{} other cases failed:\n{}",
            other.len(),
            other.join("\n")
        ));
    }
    if not_started > 0 {
        lines.push(format!(
            "interrupted: {not_started} cases not started; rerun to run them"
        ));
    }
    Error::interrupted(lines.join("\n"))
}
