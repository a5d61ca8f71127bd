//! Campaign mechanics: shared defaults, `--only`, `--shard`, skipping
//! complete cases, rerunning incomplete or changed ones, parallel jobs.

mod common;

use std::path::Path;

fn campaign(dir: &Path) -> std::path::PathBuf {
    // The FMU lines go under [defaults].
    let mut text = format!(
        "[defaults]\n{}duration_s = 0.002\nformat = \"csv\"\nrecord = [\"d2_y\"]\n",
        common::with_fmus(2, "")
    );
    for s in 1..=5 {
        text.push_str(&format!("\n[[scenario]]\nname = \"c{s}\"\nseed = {s}\n"));
    }
    let f = dir.join("c.toml");
    std::fs::write(&f, text).unwrap();
    f
}

fn run(f: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "run",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ];
    args.extend_from_slice(extra);
    let o = common::cosim(&args);
    assert!(o.status.success(), "{}", common::stderr(&o));
    common::stderr(&o)
}

fn done(log: &str) -> Vec<String> {
    let mut v: Vec<String> = log
        .lines()
        .filter_map(|l| l.strip_prefix("done "))
        .map(|l| l.split(':').next().unwrap().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn shards_partition_the_campaign() {
    let dir = common::scratch("campaign-shards");
    let f = campaign(&dir);
    let a = done(&run(&f, &dir.join("out"), &["--shard", "1/2"]));
    let b = done(&run(&f, &dir.join("out"), &["--shard", "2/2"]));
    assert_eq!(a, ["c1", "c3", "c5"]);
    assert_eq!(b, ["c2", "c4"]);
}

#[test]
fn complete_cases_are_skipped_and_incomplete_ones_rerun() {
    let dir = common::scratch("campaign-skip");
    let f = campaign(&dir);
    let out = dir.join("out");
    assert_eq!(done(&run(&f, &out, &[])).len(), 5);
    let again = run(&f, &out, &[]);
    assert!(
        done(&again).is_empty() && again.matches("skip ").count() == 5,
        "{again}"
    );
    // An interrupted case: its sidecar still says complete = false.
    let side = out.join("c2.json");
    std::fs::write(
        &side,
        std::fs::read_to_string(&side)
            .unwrap()
            .replace("\"complete\": true", "\"complete\": false"),
    )
    .unwrap();
    // A case whose output file went missing.
    std::fs::remove_file(out.join("c4.csv")).unwrap();
    assert_eq!(done(&run(&f, &out, &[])), ["c2", "c4"]);
    // A changed scenario (here: the duration) is not complete either.
    assert_eq!(
        done(&run(&f, &out, &["--duration", "0.001", "--only", "c5"])),
        ["c5"]
    );
    let (_, rows) = common::read_csv(&out.join("c5.csv"));
    assert_eq!(rows.len(), 11);
}

#[test]
fn defaults_apply_and_seeds_differ() {
    let dir = common::scratch("campaign-seeds");
    let f = campaign(&dir);
    let out = dir.join("out");
    run(&f, &out, &["--only", "c1", "--only", "c2"]);
    let (h1, r1) = common::read_csv(&out.join("c1.csv"));
    let (_, r2) = common::read_csv(&out.join("c2.csv"));
    assert_eq!(h1, ["d2_y"]);
    assert_eq!(r1.len(), 21);
    assert_ne!(r1[20][1], r2[20][1], "different seeds, different noise");
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("c2.json")).unwrap()).unwrap();
    assert_eq!(side["parameters"]["plant"]["noise_seed"], 2);
    assert_eq!(side["scenario"]["duration_s"], 0.002);
}

#[test]
fn the_paper_campaign_is_valid_and_runs() {
    let o = common::cosim(&["list", "scenarios/paper.toml"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let list = String::from_utf8_lossy(&o.stdout);
    let names: Vec<&str> = list
        .lines()
        .map(|l| l.split('\t').next().unwrap())
        .collect();
    assert!(
        names
            .iter()
            .filter(|n| n.starts_with("healthy-seed"))
            .count()
            >= 3,
        "{list}"
    );
    for s in 1..=3 {
        for p in ["near-left", "centre", "near-right"] {
            assert!(
                names.contains(&format!("paper-s{s}-{p}").as_str()),
                "{list}"
            );
        }
    }
    // Every case binds to the FMUs and initialises (a 1 ms run of each).
    let _ = common::fmu(2, "RotorAmb");
    let dir = common::scratch("campaign-paper");
    let out = dir.join("out");
    let o = common::cosim(&[
        "run",
        "scenarios/paper.toml",
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "0.001",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let side: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("paper-s3-near-left.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(side["fault"]["segment"], "s3");
    assert_eq!(side["fault"]["position"], "near-left");
    assert_eq!(side["parameters"]["plant"]["shaft_elements_s3"], 3);
    let healthy: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("healthy-seed2.json")).unwrap())
            .unwrap();
    assert!(healthy["fault"].is_null());
}

/// A case long enough to be interrupted (600 s simulated, several wall
/// seconds), writing little: one column, every 100th step.
#[cfg(unix)]
fn long_case(dir: &Path) -> std::path::PathBuf {
    let f = dir.join("long.toml");
    std::fs::write(&f, common::with_fmus(2, "name = \"long\"\nduration_s = 600.0\nformat = \"csv\"\nrecord = [\"d2_y\"]\ndecimation = 100\n")).unwrap();
    f
}

/// Starts `cosim run`, waits until its CSV exists and has grown (the loop
/// is stepping), then sends `signal`; returns the finished process.
#[cfg(unix)]
fn run_and_signal(f: &Path, out: &Path, signal: i32) -> std::process::Output {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    // The unpacked FMUs go to a folder of the test's: a killed cosim cannot
    // remove them, and they should not pile up in the machine's /tmp.
    let tmp = out.with_extension("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .env("TMPDIR", &tmp)
        .current_dir(common::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let csv = out.join("long.csv");
    let size = || std::fs::metadata(&csv).map(|m| m.len()).unwrap_or(0);
    let start = Instant::now();
    let mut first = 0;
    loop {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{} never grew",
            csv.display()
        );
        let n = size();
        if first == 0 {
            first = n;
        } else if n > first {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: a signal to the child we spawned (and have not yet waited for).
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
    child.wait_with_output().unwrap()
}

#[cfg(unix)]
fn status(f: &Path, out: &Path) -> String {
    let o = common::cosim(&["list", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

#[cfg(unix)]
fn sidecar(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("long.json")).unwrap()).unwrap()
}

#[cfg(unix)]
#[test]
fn a_run_stopped_by_sigint_is_left_incomplete_and_rerun() {
    let dir = common::scratch("campaign-sigint");
    let (f, out) = (long_case(&dir), dir.join("out"));
    let o = run_and_signal(&f, &out, libc::SIGINT);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted: case long left incomplete; rerun to redo it")
            && !err.contains("panicked"),
        "{err}"
    );
    let side = sidecar(&out);
    assert_eq!(side["complete"], false);
    assert!(
        side["error"]
            .as_str()
            .unwrap()
            .starts_with("interrupted by SIGINT at t = "),
        "{side}"
    );
    assert_eq!(status(&f, &out), "long\t6000000 steps\ttodo");
    // The rerun (shortened: the same case at 10 ms) redoes it.
    let o = common::cosim(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "0.01",
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert_eq!(done(&common::stderr(&o)), ["long"]);
    assert_eq!(sidecar(&out)["complete"], true);
    assert_eq!(
        common::read_csv(&out.join("long.csv")).1.len(),
        2,
        "t = 0 and t = 10 ms (decimation 100)"
    );
}

#[cfg(unix)]
#[test]
fn a_run_killed_by_sigkill_is_not_taken_as_complete() {
    use std::os::unix::process::ExitStatusExt;
    let dir = common::scratch("campaign-sigkill");
    let (f, out) = (long_case(&dir), dir.join("out"));
    let o = run_and_signal(&f, &out, libc::SIGKILL);
    assert_eq!(o.status.signal(), Some(libc::SIGKILL));
    std::fs::remove_dir_all(out.with_extension("tmp")).unwrap();
    assert_eq!(sidecar(&out)["complete"], false);
    assert_eq!(status(&f, &out), "long\t6000000 steps\ttodo");
}
