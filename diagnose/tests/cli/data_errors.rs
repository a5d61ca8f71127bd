//! Bad runs, column maps and model files: exit code 2 and a message that
//! names the file, the column or the line, never a panic.

use crate::util::{refused, run, tmp};

fn file(name: &str, text: &str) -> String {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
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
