//! Bad runs, column maps and model files: exit code 2 and a message that
//! names the file, the column or the line, never a panic.

use crate::util::{refused, run, tmp};

fn file(name: &str, text: &str) -> String {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// The `pairs` of `correlate --json` output (its `run` names the file).
fn pairs(out: &str) -> serde_json::Value {
    serde_json::from_str::<serde_json::Value>(out).unwrap()["pairs"].clone()
}

/// A clean record of `n` rows: time, d1_y, d2_y.
fn rows(n: usize) -> String {
    let mut s = String::from("time,d1_y,plant.d2_y\n");
    for k in 0..n {
        s.push_str(&format!(
            "{},{},{}\n",
            k as f64 * 1e-3,
            (k as f64 * 0.3).sin(),
            (k as f64 * 0.7).cos()
        ));
    }
    s
}

#[test]
fn bad_records_name_the_column_or_the_line() {
    let good = rows(200);
    let corr = |path: &str| {
        vec![
            "correlate".to_string(),
            path.to_string(),
            "--pairs".into(),
            "d1_y:d2_y".into(),
            "--lags".into(),
            "10".into(),
        ]
    };
    let check = |name: &str, text: &str, needles: &[&str]| {
        let p = file(name, text);
        let args = corr(&p);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let mut n = needles.to_vec();
        n.push(p.as_str());
        refused(&a, &n);
    };
    // Missing column: named, with the columns found.
    check(
        "missing.csv",
        &good.replace("plant.d2_y", "plant.d3_y"),
        &[
            "signal `d2_y`",
            "no column `d2_y` or `<prefix>.d2_y`",
            "columns found are: time, d1_y, plant.d3_y",
        ],
    );
    check(
        "no-time.csv",
        &good.replacen("time", "t", 1),
        &["time column", "no column `time`"],
    );
    // NaN / Inf / garbage: the line (the header is line 1).
    let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
    lines[5] = "0.004,NaN,1.0".into();
    check(
        "nan.csv",
        &(lines.join("\n") + "\n"),
        &["line 6", "column `d1_y`", "not finite"],
    );
    lines[5] = "0.004,0.1,inf".into();
    check(
        "inf.csv",
        &(lines.join("\n") + "\n"),
        &["line 6", "column `plant.d2_y`", "not finite"],
    );
    lines[5] = "0.004,0.1,abc".into();
    check(
        "garbage.csv",
        &(lines.join("\n") + "\n"),
        &["line 6", "`abc` is not a number"],
    );
    // Time: decreasing, repeated, non-uniform.
    let mut l = good.lines().map(str::to_string).collect::<Vec<_>>();
    l[10] = "0.001,0.1,0.2".into();
    check(
        "decreasing.csv",
        &(l.join("\n") + "\n"),
        &["line 11", "time decreases"],
    );
    l[10] = "0.008,0.1,0.2".into();
    check(
        "repeated.csv",
        &(l.join("\n") + "\n"),
        &["line 11", "time repeats"],
    );
    l[10] = "0.0095,0.1,0.2".into();
    check(
        "nonuniform.csv",
        &(l.join("\n") + "\n"),
        &["line 11", "non-uniform time step"],
    );
    // Ragged row.
    let mut l = good.lines().map(str::to_string).collect::<Vec<_>>();
    l[7] = "0.006,0.1".into();
    check(
        "ragged.csv",
        &(l.join("\n") + "\n"),
        &["line 8", "2 fields where the header has 3"],
    );
    // Too short for the lags.
    check(
        "short.csv",
        &rows(9),
        &[
            "record too short",
            "9 samples",
            "lags up to 9 samples",
            "at least 10",
        ],
    );
    check("empty.csv", "", &["empty file"]);
    check("one-row.csv", &rows(1), &["1 data row(s)"]);
}

#[test]
fn column_maps_models_and_arguments() {
    let csv = file("ok.csv", &rows(200).replace("d1_y", "disc1"));
    let map = file("map.toml", "[columns]\nd1_y = \"disc1\"\n");
    let r = run(&[
        "correlate",
        &csv,
        "--pairs",
        "d1_y:d2_y",
        "--lags",
        "5",
        "--columns",
        &map,
        "--json",
    ]);
    assert_eq!(r.code, 0, "a column map renames: {}", r.stderr);
    let bad_map = file("bad-map.toml", "[columns]\nd1_y = \"nowhere\"\n");
    refused(
        &[
            "correlate",
            &csv,
            "--pairs",
            "d1_y:d2_y",
            "--columns",
            &bad_map,
        ],
        &[
            "no column `nowhere` (named by the column map)",
            "bad-map.toml",
        ],
    );
    let typo = file("typo-map.toml", "[column]\nd1_y = \"disc1\"\n");
    refused(
        &[
            "correlate",
            &csv,
            "--pairs",
            "d1_y:d2_y",
            "--columns",
            &typo,
        ],
        &["typo-map.toml", "column"],
    );
    // The networks need signals this record lacks.
    let runs: Vec<String> = (0..3)
        .map(|i| file(&format!("h{i}.csv"), &rows(3000)))
        .collect();
    let out = tmp("never.json");
    refused(
        &[
            "train",
            "--healthy",
            &runs[0],
            &runs[1],
            &runs[2],
            "--out",
            out.to_str().unwrap(),
        ],
        &[
            "signal `d3_y`",
            "signal `x_y1_1`",
            "columns found are: time, d1_y, plant.d2_y",
        ],
    );
    assert!(!out.exists());
    refused(
        &[
            "train",
            "--healthy",
            &runs[0],
            &runs[1],
            "--out",
            out.to_str().unwrap(),
        ],
        &["2 healthy run(s)", "at least 3"],
    );
    // Model files.
    let not_model = file("not-model.json", "{\"format\": \"something\"}");
    refused(
        &["detect", "--model", &not_model, &csv],
        &["not-model.json", "not a diagnose model"],
    );
    let old = file(
        "old-model.json",
        "{\"format\": \"rotor-amb-diagnose-model\", \"version\": 99}",
    );
    refused(
        &["detect", "--model", &old, &csv],
        &["old-model.json", "version 99"],
    );
    refused(
        &["detect", "--model", "/no/such/model.json", &csv],
        &["/no/such/model.json"],
    );
    // Runs that are not records, or not finished.
    let mcap = file("case.mcap", "");
    refused(
        &["correlate", &mcap, "--pairs", "a:b"],
        &["case.mcap", "empty file"],
    );
    let unfinished = file("unfinished.csv", &rows(100));
    std::fs::write(
        tmp("unfinished.json"),
        "{\"complete\": false, \"fault\": null}",
    )
    .unwrap();
    refused(
        &["correlate", &unfinished, "--pairs", "d1_y:d2_y"],
        &["unfinished.json", "incomplete"],
    );
    refused(
        &["report", &csv, "--train-on-healthy"],
        &["not a directory"],
    );
    refused(
        &["correlate", &csv, "--pairs", "d1_y"],
        &["--pairs", "expected A:B"],
    );
    refused(
        &[
            "train",
            "--healthy",
            &runs[0],
            "--out",
            "x.json",
            "--lags",
            "1",
        ],
        &["--lags"],
    );
    refused(
        &[
            "detect",
            "--model",
            &not_model,
            &csv,
            "--false-alarm",
            "1.5",
        ],
        &["--false-alarm"],
    );
}

/// OMSimulator's result CSV (`"sep=,"`, quoted header, `", "` between
/// fields, `MODEL.SYSTEM.COMPONENT.name` columns, every communication time
/// after the first written twice, before and after the exchange) reads as
/// the record of the later rows; a stray repeat or a time written three
/// times is refused.
#[test]
fn omsimulator_records_read_as_the_values_after_the_exchange() {
    let n = 200;
    let value = |k: usize, after: bool| {
        let (a, b) = ((k as f64 * 0.3).sin(), (k as f64 * 0.7).cos());
        if after {
            (a, b)
        } else {
            (a + 1.0, b - 1.0)
        }
    };
    let mut plain = String::from("time,d1_y,d2_y\n");
    let mut oms =
        String::from("\"sep=,\"\n\"time\",\"rotor.root.plant.d1_y\",\"rotor.root.plant.d2_y\"\n");
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let (a, b) = value(k, true);
        plain.push_str(&format!("{t},{a},{b}\n"));
        if k > 0 {
            let (a0, b0) = value(k, false);
            oms.push_str(&format!("{t}, {a0}, {b0}\n"));
        }
        oms.push_str(&format!("{t}, {a}, {b}\n"));
    }
    // As it ends the run, OMSimulator writes the last time again, after a
    // sliver of a step: not the record's.
    let t_end = (n - 1) as f64 * 1e-3;
    oms.push_str(&format!("{t_end}, 7.0, 8.0\n{t_end}, 7.5, 8.5\n"));
    let corr = |p: &str| {
        run(&[
            "correlate",
            p,
            "--pairs",
            "d1_y:d2_y",
            "--lags",
            "10",
            "--json",
        ])
    };
    let want = corr(&file("plain.csv", &plain));
    assert_eq!(want.code, 0, "{}", want.stderr);
    let got = corr(&file("oms.csv", &oms));
    assert_eq!(got.code, 0, "{}", got.stderr);
    assert_eq!(
        pairs(&got.stdout),
        pairs(&want.stdout),
        "the later row of each time"
    );
    assert_eq!(
        got.stderr.matches("written twice").count(),
        1,
        "said once: {}",
        got.stderr
    );
    assert!(
        got.stderr.contains("199 of 200 times") && got.stderr.contains("4 times"),
        "{}",
        got.stderr
    );

    // A stray repeat in an otherwise single-written record.
    let mut lines: Vec<String> = plain.lines().map(str::to_string).collect();
    let dup = lines[50].clone();
    lines.insert(51, dup);
    let p = file("stray.csv", &(lines.join("\n") + "\n"));
    refused(
        &["correlate", &p, "--pairs", "d1_y:d2_y", "--lags", "10"],
        &[&p, "line 52", "time repeats", "a stray repeat is not"],
    );
    // A time written once among doubled ones.
    let mut lines: Vec<String> = oms.lines().map(str::to_string).collect();
    lines.remove(60);
    let p = file("once.csv", &(lines.join("\n") + "\n"));
    refused(
        &["correlate", &p, "--pairs", "d1_y:d2_y", "--lags", "10"],
        &[
            &p,
            "written once in a record that writes every other time twice",
        ],
    );
    // Three times.
    let mut lines: Vec<String> = oms.lines().map(str::to_string).collect();
    let dup = lines[40].clone();
    lines.insert(41, dup);
    let p = file("thrice.csv", &(lines.join("\n") + "\n"));
    refused(
        &["correlate", &p, "--pairs", "d1_y:d2_y", "--lags", "10"],
        &[
            &p,
            "line 42",
            "written 3 times",
            "only at the record's last time",
        ],
    );
}

/// A record cut mid-number: without a line end its last row is dropped (and
/// said), never read as a sample; `--strict` refuses it. One sample far
/// outside its signal's range refuses the record with its line and signal.
#[test]
fn cut_records_and_corrupt_samples() {
    let good = rows(400);
    let p_good = file("whole.csv", &good);
    let args = |p: &str, extra: &[&'static str]| {
        let mut a = vec![
            "correlate".to_string(),
            p.to_string(),
            "--pairs".into(),
            "d1_y:d2_y".into(),
            "--lags".into(),
            "10".into(),
            "--json".into(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let call = |a: Vec<String>| run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    // The record without its last row, and the same cut inside that row's last number.
    let whole_lines: Vec<&str> = good.lines().collect();
    let without_last = whole_lines[..whole_lines.len() - 1].join("\n") + "\n";
    let last = whole_lines[whole_lines.len() - 1];
    let cut = format!("{without_last}{}", &last[..last.len() - 6]);
    let want = call(args(&file("without-last.csv", &without_last), &[]));
    assert_eq!(want.code, 0, "{}", want.stderr);
    let p_cut = file("cut.csv", &cut);
    let got = call(args(&p_cut, &[]));
    assert_eq!(got.code, 0, "{}", got.stderr);
    assert_eq!(
        pairs(&got.stdout),
        pairs(&want.stdout),
        "the cut row is not read"
    );
    assert!(
        got.stderr.contains("cut record") && got.stderr.contains("line 401"),
        "{}",
        got.stderr
    );
    let a = args(&p_cut, &["--strict"]);
    refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &[&p_cut, "line 401", "cut record", "no line end"],
    );
    assert_eq!(call(args(&p_good, &["--strict"])).code, 0);

    // One corrupt sample: 1e3 x the signal's scale.
    let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
    lines[300] = format!("{},{},{}", 299.0 * 1e-3, 0.2, 5e3);
    let p = file("spike.csv", &(lines.join("\n") + "\n"));
    refused(
        &["correlate", &p, "--pairs", "d1_y:d2_y", "--lags", "10"],
        &[
            &p,
            "line 301",
            "signal `d2_y`",
            "robust standard deviations",
            "5e3",
        ],
    );
}

/// The result file OMSimulator wrote (tests/data/omsimulator/README.md):
/// read as the record of its rows after the exchange, the same numbers a
/// plain CSV of those rows gives, with a note saying so.
#[test]
fn omsimulators_own_result_file_reads() {
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/omsimulator/paper_s2_centre_res.csv");
    let text = std::fs::read_to_string(&fixture).unwrap();
    // The rows after the exchange, by hand: the second of each time.
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| {
            h.trim()
                .trim_matches('"')
                .rsplit('.')
                .next()
                .unwrap()
                .to_string()
        })
        .collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(", ").collect()).collect();
    let mut plain = header.join(",") + "\n";
    let mut k = 0;
    while k < rows.len() {
        let n = rows[k..].iter().take_while(|r| r[0] == rows[k][0]).count();
        plain.push_str(&rows[k + n.min(2) - 1].join(","));
        plain.push('\n');
        k += n;
    }
    let fixture = fixture.to_string_lossy().into_owned();
    let plain = file("oms-plain.csv", &plain);
    let corr = |p: &str| {
        run(&[
            "correlate",
            p,
            "--pairs",
            "d1_y:d2_y,d3_z:x_z4_3",
            "--lags",
            "20",
            "--skip",
            "0",
            "--json",
        ])
    };
    let got = corr(&fixture);
    assert_eq!(got.code, 0, "{}", got.stderr);
    let want = corr(&plain);
    assert_eq!(want.code, 0, "{}", want.stderr);
    assert_eq!(pairs(&got.stdout), pairs(&want.stdout));
    let n = serde_json::from_str::<serde_json::Value>(&got.stdout).unwrap()["n"].clone();
    assert_eq!(n, 201);
    assert!(
        got.stderr.contains("200 of 201 times are written twice") && got.stderr.contains("5 times"),
        "{}",
        got.stderr
    );
}
