//! `diagnose correlate` against exact small cases and numpy
//! (`tests/data/corr_numpy.json`, from `tests/data/make_corr_fixture.py`).

use crate::util::{json, tmp};

fn write_csv(name: &str, header: &str, rows: &[Vec<f64>]) -> String {
    let p = tmp(name);
    let mut text = format!("{header}\n");
    for r in rows {
        text.push_str(
            &r.iter()
                .map(|v| format!("{v}"))
                .collect::<Vec<_>>()
                .join(","),
        );
        text.push('\n');
    }
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn series(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn exact_four_sample_case() {
    // a = 1 2 3 4, b = 2 0 1 3.
    let rows: Vec<Vec<f64>> = [(1.0, 2.0), (2.0, 0.0), (3.0, 1.0), (4.0, 3.0)]
        .iter()
        .enumerate()
        .map(|(k, &(a, b))| vec![k as f64 * 0.5, a, b])
        .collect();
    let csv = write_csv("exact.csv", "\"time\",\"a\",\"plant.b\"", &rows);
    let cases: [(&[&str], [f64; 3]); 4] = [
        // sum a_t b_{t+k}: 17, 11, 7
        (
            &["--estimator", "biased", "--no-mean-removal"],
            [17.0 / 4.0, 11.0 / 4.0, 7.0 / 4.0],
        ),
        (
            &["--estimator", "unbiased", "--no-mean-removal"],
            [17.0 / 4.0, 11.0 / 3.0, 7.0 / 2.0],
        ),
        // a - 2.5 = -1.5 -.5 .5 1.5, b - 1.5 = .5 -1.5 -.5 1.5: sums 2, 3.25, 0
        (&["--estimator", "biased"], [2.0 / 4.0, 3.25 / 4.0, 0.0]),
        (&["--estimator", "unbiased"], [2.0 / 4.0, 3.25 / 3.0, 0.0]),
    ];
    for (opts, want) in cases {
        let mut args = vec![
            "correlate",
            csv.as_str(),
            "--pairs",
            "a:b",
            "--lags",
            "3",
            "--json",
        ];
        args.extend_from_slice(opts);
        let v = json(&args);
        let r = series(&v["pairs"][0]["r"]);
        for k in 0..3 {
            assert!(
                (r[k] - want[k]).abs() < 1e-14,
                "{opts:?} k {k}: {} vs {}",
                r[k],
                want[k]
            );
        }
        assert_eq!(v["n"], 4);
        assert_eq!(v["dt_s"].as_f64().unwrap(), 0.5);
    }
}

#[test]
fn equals_numpy_to_1e_10() {
    let fx: serde_json::Value =
        serde_json::from_str(include_str!("../data/corr_numpy.json")).unwrap();
    let (t, a, b) = (series(&fx["time"]), series(&fx["a"]), series(&fx["b"]));
    let rows: Vec<Vec<f64>> = (0..t.len()).map(|i| vec![t[i], a[i], b[i]]).collect();
    let csv = write_csv("numpy.csv", "time,sig_a,sig_b", &rows);
    let lags = (fx["max_lag"].as_u64().unwrap() + 1).to_string();
    for case in fx["cases"].as_array().unwrap() {
        let est = case["estimator"].as_str().unwrap();
        let mut args = vec![
            "correlate",
            csv.as_str(),
            "--signals",
            "sig_a,sig_b",
            "--lags",
            lags.as_str(),
            "--estimator",
            est,
            "--json",
        ];
        if !case["remove_mean"].as_bool().unwrap() {
            args.push("--no-mean-removal");
        }
        let v = json(&args);
        let pairs = v["pairs"].as_array().unwrap();
        let find = |x: &str, y: &str| pairs.iter().find(|p| p["a"] == x && p["b"] == y).unwrap();
        for (x, y, key) in [
            ("sig_a", "sig_b", "r_ab"),
            ("sig_b", "sig_a", "r_ba"),
            ("sig_a", "sig_a", "r_aa"),
        ] {
            let (got, want) = (series(&find(x, y)["r"]), series(&case[key]));
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..want.len() {
                assert!(
                    (got[k] - want[k]).abs() <= 1e-10 * scale,
                    "{est} {key} k {k}: {} vs numpy {}",
                    got[k],
                    want[k]
                );
            }
        }
        let (got, want) = (
            series(&find("sig_a", "sig_b")["se"]),
            series(&case["se_ab"]),
        );
        for k in 0..want.len() {
            assert!(
                (got[k] - want[k]).abs() <= 1e-9 * want[k].abs(),
                "{est} se k {k}: {} vs numpy {}",
                got[k],
                want[k]
            );
        }
    }
}
