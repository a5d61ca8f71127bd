//! MCAP records: the same correlations as the CSV of the same run, bit for
//! bit, and bad MCAP input refused with exit code 2 and a message naming the
//! file and the problem.

use std::path::PathBuf;
use std::process::Command;

#[path = "../support/mcapgen.rs"]
mod mcapgen;

use mcapgen::{payload, twin, write, Options};

use crate::util::{run, tmp};

fn correlate(path: &str) -> String {
    correlate_signals(path, "d1_y,d2_y,x_y1_1")
}

fn correlate_signals(path: &str, signals: &str) -> String {
    let r = run(&[
        "correlate",
        path,
        "--signals",
        signals,
        "--lags",
        "20",
        "--decimate",
        "2",
        "--json",
    ]);
    assert_eq!(r.code, 0, "diagnose correlate {path}: {}", r.stderr);
    r.stdout.replace(path, "<run>")
}

fn save(name: &str, bytes: &[u8]) -> String {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn csv_and_mcap_of_one_run_correlate_identically() {
    for (zstd, chunk) in [(true, None), (false, Some(4096))] {
        let tw = twin(
            3000,
            4e-4,
            11,
            Options {
                zstd,
                chunk_size: chunk,
                crcs: true,
            },
        );
        let dir = tmp(&format!("twin-{zstd}"));
        std::fs::create_dir_all(&dir).unwrap();
        let (csv, mcap) = (dir.join("run.csv"), dir.join("run.mcap"));
        std::fs::write(&csv, &tw.csv).unwrap();
        std::fs::write(&mcap, &tw.mcap).unwrap();
        let (a, b) = (
            correlate(csv.to_str().unwrap()),
            correlate(mcap.to_str().unwrap()),
        );
        assert!(a.contains("\"n\": 3000"), "{a}");
        // The whole JSON output, every correlation and standard error, as text.
        assert_eq!(
            a, b,
            "CSV and MCAP of the same values must correlate bit for bit"
        );
    }
}

/// cosim's binary beside this test's target directory, if built.
fn cosim_binary() -> Option<PathBuf> {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_diagnose"));
    let dir = exe.parent()?;
    let p = dir.join("cosim");
    p.is_file().then_some(p)
}

#[test]
fn cosim_run_in_both_formats_correlates_identically() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let (plant, ctrl) = (
        target.join("fmu/fmi2/RotorAmb.fmu"),
        target.join("fmu/fmi2/AmbController.fmu"),
    );
    let (Some(cosim), true, true) = (cosim_binary(), plant.is_file(), ctrl.is_file()) else {
        // The synthetic twin above covers the reader; this one needs `cargo xtask fmu` and cosim built.
        eprintln!("skipped: no cosim binary or FMUs in {} (cargo xtask fmu; cargo build --release -p cosim)", target.display());
        return;
    };
    // Binary (ROS 2 CDR, the default) and JSON messages.
    for encoding in ["cdr", "json"] {
        let dir = tmp(&format!("cosim-both-{encoding}"));
        std::fs::create_dir_all(&dir).unwrap();
        let scenario = dir.join("s.toml");
        std::fs::write(
            &scenario,
            format!(
                "name = \"both\"\nfmi_version = 2\nplant_fmu = {:?}\ncontroller_fmu = {:?}\nstep_s = 1e-4\nduration_s = 0.4\nseed = 3\nformat = \"both\"\nmcap_encoding = \"{encoding}\"\ndecimation = 2\nrecord = [\"d1_y\", \"d2_y\", \"controller.x_y1_1\", \"current_y1\", \"plant.current_y1\"]\n",
                plant.display().to_string(),
                ctrl.display().to_string()
            ),
        )
        .unwrap();
        let out = dir.join("out");
        let r = Command::new(&cosim)
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "cosim run: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let (a, b) = (
            correlate(out.join("both.csv").to_str().unwrap()),
            correlate(out.join("both.mcap").to_str().unwrap()),
        );
        assert!(a.contains("\"n\": 2001"), "{a}");
        assert_eq!(
            a, b,
            "{encoding}: cosim's CSV and MCAP of one run must correlate bit for bit"
        );
        // One name in both FMUs: the controller's output and the plant's input
        // (`plant.current_y1`; nested `/cosim.plant.current_y1` in the binary record).
        let signals = "current_y1,plant.current_y1,x_y1_1";
        let (a, b) = (
            correlate_signals(out.join("both.csv").to_str().unwrap(), signals),
            correlate_signals(out.join("both.mcap").to_str().unwrap(), signals),
        );
        assert_eq!(a, b, "{encoding}: the same name in both FMUs");
    }
}

fn refused(path: &str, needles: &[&str]) {
    let r = run(&["correlate", path, "--pairs", "d1_y:x_y1_1", "--lags", "5"]);
    assert_eq!(
        r.code, 2,
        "{path} must be refused; stdout {} stderr {}",
        r.stdout, r.stderr
    );
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    assert!(r.stdout.is_empty());
    for n in needles.iter().chain(std::iter::once(&path)) {
        assert!(
            r.stderr.contains(n),
            "{path}: stderr should contain `{n}`: {}",
            r.stderr
        );
    }
}

/// The twin's messages with payloads edited by `edit(row, channel, payload)`.
fn edited(name: &str, edit: impl Fn(usize, usize, String) -> Option<String>) -> String {
    let tw = twin(50, 1e-3, 5, Options::default());
    let mut messages = Vec::new();
    for (k, (t, v)) in tw.rows.iter().enumerate() {
        let ns = (t * 1e9).round() as u64;
        for (c, vals) in [(0, &v[..2]), (1, &v[2..])] {
            if let Some(p) = edit(k, c, payload(*t, &tw.chans[c].fields, vals)) {
                messages.push((c, ns, p));
            }
        }
    }
    save(name, &write(&tw.chans, &messages, Options::default()))
}

/// `{"time":t0,rest` -> `{"time":t,rest`.
fn retime(p: &str, t: f64) -> String {
    let (_, rest) = p.split_once(',').unwrap();
    format!("{{\"time\":{t:e},{rest}")
}

#[test]
fn bad_mcap_is_refused_with_file_and_problem() {
    let good = twin(50, 1e-3, 5, Options::default()).mcap;
    let ok = save("ok.mcap", &good);
    assert_eq!(
        run(&["correlate", &ok, "--pairs", "d1_y:x_y1_1", "--lags", "5"]).code,
        0
    );
    // Truncated at a few places (every cut is checked in tests/fuzz_readers.rs).
    for cut in [
        0usize,
        5,
        8,
        100,
        good.len() / 2,
        good.len() - 9,
        good.len() - 1,
    ] {
        let p = save(&format!("cut{cut}.mcap"), &good[..cut]);
        refused(
            &p,
            &[if cut == 0 {
                "empty file"
            } else {
                "truncated MCAP"
            }],
        );
    }
    let mut bad = good.clone();
    bad[1] = b'X';
    refused(&save("magic.mcap", &bad), &["not an MCAP file", "magic"]);
    refused(
        &save("csv-named.mcap", b"time,d1_y\n0,1\n"),
        &["not an MCAP file"],
    );
    // Schema and message encodings.
    let tw = twin(20, 1e-3, 5, Options::default());
    let mut chans = tw.chans.clone();
    chans[1].schema_encoding = "protobuf".into();
    let messages: Vec<(usize, u64, String)> = tw
        .rows
        .iter()
        .flat_map(|(t, v)| {
            [
                (0, 0, payload(*t, &tw.chans[0].fields, &v[..2])),
                (1, 0, payload(*t, &tw.chans[1].fields, &v[2..])),
            ]
        })
        .collect();
    refused(
        &save("proto.mcap", &write(&chans, &messages, Options::default())),
        &["channel `/controller`", "encoding `protobuf`", "jsonschema"],
    );
    let mut chans = tw.chans.clone();
    chans[0].message_encoding = "cdr".into();
    refused(
        &save("cdr.mcap", &write(&chans, &messages, Options::default())),
        &[
            "channel `/plant`",
            "encoding `jsonschema`",
            "CDR channels with a `ros2msg` schema",
        ],
    );
    let mut chans = tw.chans.clone();
    chans[0].message_encoding = "ros1".into();
    refused(
        &save("ros1.mcap", &write(&chans, &messages, Options::default())),
        &[
            "channel `/plant`",
            "message encoding `ros1` is not supported",
        ],
    );
    // One sample far outside its signal's range (a recorder's corrupt
    // number): refused with its message, as the CSV with its line.
    refused(
        &edited("spike.mcap", |k, c, p| {
            Some(if (k, c) == (30, 1) {
                let (head, _) = p.rsplit_once(':').unwrap();
                format!("{head}:5e3}}")
            } else {
                p
            })
        }),
        &[
            "message 62",
            "signal `x_y1_1`",
            "robust standard deviations",
        ],
    );
    // Messages: not JSON, a field missing, NaN / null / overflow, no time.
    refused(
        &edited("notjson.mcap", |k, c, p| {
            Some(if (k, c) == (7, 0) {
                p.replace(',', ";")
            } else {
                p
            })
        }),
        &["message 15", "channel `/plant`", "not valid JSON"],
    );
    refused(
        &edited("nofield.mcap", |k, c, p| {
            Some(if (k, c) == (9, 1) {
                "{\"time\":0.009}".into()
            } else {
                p
            })
        }),
        &[
            "message 20",
            "channel `/controller`",
            "t = 0.009 s",
            "misses field `x_y1_1`",
        ],
    );
    let nan = |v: &'static str| {
        move |k: usize, c: usize, p: String| {
            Some(if (k, c) == (12, 0) {
                format!("{{\"time\":0.012,\"d1_y\":{v},\"d2_y\":0.5}}")
            } else {
                p
            })
        }
    };
    refused(
        &edited("nan.mcap", nan("NaN")),
        &[
            "message 25",
            "t = 0.012 s",
            "field `d1_y`",
            "`NaN` is not finite",
        ],
    );
    refused(
        &edited("null.mcap", nan("null")),
        &["message 25", "`null` is not finite"],
    );
    refused(
        &edited("inf.mcap", nan("1e999")),
        &["message 25", "`1e999` is not finite"],
    );
    refused(
        &edited("notime.mcap", |k, c, p| {
            Some(if (k, c) == (3, 1) {
                "{\"x_y1_1\":1.0}".into()
            } else {
                p
            })
        }),
        &["message 8", "misses field `time`"],
    );
    refused(
        &edited("string.mcap", |k, c, p| {
            Some(if (k, c) == (3, 1) {
                "{\"time\":0.003,\"x_y1_1\":\"1.0\"}".into()
            } else {
                p
            })
        }),
        &["field `x_y1_1`: a string is not a number"],
    );
    // Time: decreasing, non-uniform, channels disagreeing; a channel skipping a step.
    let at = |t: f64| {
        move |k: usize, _c: usize, p: String| Some(if k == 10 { retime(&p, t) } else { p })
    };
    refused(
        &edited("decreasing.mcap", at(0.005)),
        &["message 22", "time decreases: 0.005 s after 0.009"],
    );
    refused(
        &edited("nonuniform.mcap", at(0.0105)),
        &["message 22", "non-uniform time step"],
    );
    refused(
        &edited("disagree.mcap", |k, c, p| {
            Some(if (k, c) == (10, 1) {
                retime(&p, 0.011)
            } else {
                p
            })
        }),
        &["message 22", "the other channels published t = 0.01 s"],
    );
    refused(
        &edited(
            "skip.mcap",
            |k, c, p| if (k, c) == (10, 1) { None } else { Some(p) },
        ),
        &[
            "message 22",
            "a second message on this channel before `/controller` published for t = 0.01 s",
        ],
    );
    // A channel missing from the first time step: its columns are missing; if not needed, its later messages are refused.
    let late = edited(
        "late.mcap",
        |k, c, p| if k == 0 && c == 1 { None } else { Some(p) },
    );
    refused(
        &late,
        &[
            "signal `x_y1_1`",
            "the 3 columns found are: time, d1_y, d2_y",
        ],
    );
    let r = run(&["correlate", &late, "--pairs", "d1_y:d2_y", "--lags", "5"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("message 3 (channel `/controller`")
            && r.stderr.contains("did not publish at the first time step"),
        "{}",
        r.stderr
    );
    // Missing columns: named, with the columns found (the CSV's names).
    let r = run(&["correlate", &ok, "--pairs", "d1_y:d4_vy", "--lags", "5"]);
    assert_eq!(r.code, 2);
    for n in [
        "signal `d4_vy`",
        "no column `d4_vy` or `<prefix>.d4_vy`",
        "the 4 columns found are: time, d1_y, d2_y, controller.x_y1_1",
        ok.as_str(),
    ] {
        assert!(r.stderr.contains(n), "{n}: {}", r.stderr);
    }
    // A column map applies to MCAP columns as to CSV headers.
    let map = save("mcap-map.toml", b"[columns]\nd1_y = \"d2_y\"\n");
    let r = run(&[
        "correlate",
        &ok,
        "--pairs",
        "d1_y:x_y1_1",
        "--lags",
        "5",
        "--columns",
        &map,
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let direct = run(&[
        "correlate",
        &ok,
        "--pairs",
        "d2_y:x_y1_1",
        "--lags",
        "5",
        "--json",
    ]);
    let v =
        |s: &str| serde_json::from_str::<serde_json::Value>(s).unwrap()["pairs"][0]["r"].clone();
    assert_eq!(
        v(&r.stdout),
        v(&direct.stdout),
        "the map renames d1_y to the column d2_y"
    );
}

#[test]
fn a_directory_with_both_formats_counts_each_case_once() {
    let dir = tmp("both-dir");
    std::fs::create_dir_all(&dir).unwrap();
    let tw = twin(400, 1e-3, 2, Options::default());
    std::fs::write(dir.join("a.csv"), &tw.csv).unwrap();
    std::fs::write(dir.join("a.mcap"), &tw.mcap).unwrap();
    std::fs::write(dir.join("b.mcap"), &tw.mcap).unwrap();
    let runs = diagnose::data::runs_at(&dir).unwrap();
    let names: Vec<String> = runs
        .iter()
        .map(|r| r.path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["a.csv", "b.mcap"]);
}
