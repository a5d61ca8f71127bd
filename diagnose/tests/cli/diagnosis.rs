//! The diagnosis chain: Levenberg-Marquardt on a known function, and
//! end to end on synthetic runs of the model core (healthy training runs,
//! a held-out healthy run, a strong fault at the centre of s2).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use diagnose::nn::{lm, Data, LmOptions, Mlp};
use diagnose::synth::Case;
use nalgebra::{DMatrix, DVector};
use rotor_core::fault::FaultPosition;
use rotor_core::spec::Segment;

use crate::util::{json, run};

fn smooth_data(n: usize, offset: f64) -> Data {
    let mut x = DMatrix::zeros(n, 2);
    let mut y = DVector::zeros(n);
    for i in 0..n {
        let (u, v) = (
            ((i as f64 * 0.618_034 + offset) % 1.0) * 2.0 - 1.0,
            ((i as f64 * 0.414_214 + offset) % 1.0) * 2.0 - 1.0,
        );
        x[(i, 0)] = u;
        x[(i, 1)] = v;
        y[i] = (2.0 * u).sin() + 0.5 * v * v - 0.3 * u * v;
    }
    Data { x, y }
}

#[test]
fn levenberg_marquardt_fits_a_smooth_function_and_is_reproducible() {
    let train = smooth_data(300, 0.0);
    let val = smooth_data(100, 0.5);
    let opts = LmOptions {
        max_iter: 200,
        ..LmOptions::default()
    };
    let mut a = Mlp::init(&[2, 10, 10, 1], 42);
    let fa = lm::train(&mut a, &train, Some(&val), &opts);
    // The target's variance is about 0.4: a 1e-4 MSE is a relative error of ~1.5 %.
    assert!(fa.train_mse < 1e-4 && fa.val_mse.unwrap() < 1e-4, "{fa:?}");
    let mut b = Mlp::init(&[2, 10, 10, 1], 42);
    let fb = lm::train(&mut b, &train, Some(&val), &opts);
    assert_eq!(fa, fb);
    assert!(
        a.weights
            .iter()
            .zip(&b.weights)
            .all(|(x, y)| x.to_bits() == y.to_bits()),
        "same seed, same bits"
    );
    let mut c = Mlp::init(&[2, 10, 10, 1], 43);
    lm::train(&mut c, &train, Some(&val), &opts);
    assert_ne!(a.weights, c.weights, "another seed, other weights");
}

const DURATION_S: f64 = 20.0;

/// The synthetic campaign, simulated once for all tests of this file.
fn campaign() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        // One fixed directory (about 0.7 GB of CSV), replaced on every run
        // rather than one per process id left behind.
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("diagnose-synthetic-campaign");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut cases: Vec<Case> = (1..=5)
            .map(|s| Case::healthy(&format!("healthy-seed{s}"), s, DURATION_S))
            .collect();
        cases.push(Case::healthy("healthy-test", 100, DURATION_S));
        cases.push(Case::fault(
            "fault-s2-centre-xi0.3",
            Segment::S2,
            FaultPosition::Centre,
            0.3,
            100,
            DURATION_S,
        ));
        std::thread::scope(|s| {
            for chunk in cases.chunks(cases.len().div_ceil(2)) {
                let dir = &dir;
                s.spawn(move || chunk.iter().for_each(|c| drop(c.write(dir).unwrap())));
            }
        });
        dir
    })
}

fn model() -> &'static str {
    static MODEL: OnceLock<String> = OnceLock::new();
    MODEL.get_or_init(|| {
        let dir = campaign();
        let out = dir.join("model.json").to_string_lossy().into_owned();
        let healthy: Vec<String> = (1..=5)
            .map(|s| {
                dir.join(format!("healthy-seed{s}.csv"))
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        let mut args = vec![
            "train",
            "--out",
            out.as_str(),
            "--restarts",
            "2",
            "--seed",
            "7",
            "--healthy",
        ];
        args.extend(healthy.iter().map(String::as_str));
        let r = run(&args);
        assert_eq!(r.code, 0, "train failed: {}", r.stderr);
        assert!(
            r.stdout.contains("leave-one-out") && r.stdout.contains("A4"),
            "{}",
            r.stdout
        );
        out
    })
}

fn msd(v: &serde_json::Value, net: &str) -> f64 {
    v["msd"][net].as_f64().unwrap()
}

#[test]
fn healthy_run_passes_and_strong_s2_fault_is_found_in_s2() {
    let dir = campaign();
    let m = model();
    let healthy = json(&[
        "detect",
        "--model",
        m,
        dir.join("healthy-test.csv").to_str().unwrap(),
        "--json",
    ]);
    // The held-out healthy run stays below the thresholds of the networks that
    // watch s2 (A1 and A4 fit less tightly; their false alarms are the
    // stated rate's business, not this test's).
    for net in healthy["networks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|n| n["name"] == "A2" || n["name"] == "A3")
    {
        assert_eq!(net["alarm"], false, "held-out healthy run: {healthy:#}");
    }
    let plot = dir.join("fault.svg");
    let fault = json(&[
        "detect",
        "--model",
        m,
        dir.join("fault-s2-centre-xi0.3.csv").to_str().unwrap(),
        "--json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(fault["verdict"]["faulty"], true, "{fault:#}");
    assert_eq!(fault["verdict"]["segment"], "s2", "{fault:#}");
    for net in ["A2", "A3"] {
        let (h, f) = (msd(&healthy, net), msd(&fault, net));
        assert!(f > 3.0 * h, "{net}: fault MSD {f} vs healthy {h}");
        let n = fault["networks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|n| n["name"] == net)
            .unwrap();
        assert_eq!(n["alarm"], true, "{net} alarms: {n}");
    }
    assert_eq!(fault["true_fault"]["segment"], "s2");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("A3"),
        "an SVG bar chart"
    );
    // The table form names the verdict.
    let text = run(&[
        "detect",
        "--model",
        m,
        dir.join("fault-s2-centre-xi0.3.csv").to_str().unwrap(),
    ]);
    assert!(text.stdout.contains("FAULT in s2"), "{}", text.stdout);
    // Model-based location (default): centre of s2, a strong statistic, the
    // healthy run's statistic unremarkable; the MSD rule is reported beside it.
    assert_eq!(fault["verdict"]["method"], "model");
    assert_eq!(fault["verdict"]["position"], "centre", "{fault:#}");
    assert!(
        fault["model_fit"]["p_value"].as_f64().unwrap() < 1e-6,
        "{:#}",
        fault["model_fit"]
    );
    assert!(
        healthy["model_fit"]["p_value"].as_f64().unwrap() > 1e-3,
        "{:#}",
        healthy["model_fit"]
    );
    assert_eq!(fault["verdict"]["msd_rule"]["segment"], "s2");
    let by_rule = json(&[
        "detect",
        "--model",
        m,
        dir.join("fault-s2-centre-xi0.3.csv").to_str().unwrap(),
        "--json",
        "--locate",
        "msd",
    ]);
    assert_eq!(
        (
            by_rule["verdict"]["method"].as_str(),
            by_rule["verdict"]["segment"].as_str()
        ),
        (Some("msd"), Some("s2"))
    );
    let bad = run(&[
        "detect",
        "--model",
        m,
        dir.join("fault-s2-centre-xi0.3.csv").to_str().unwrap(),
        "--near-share",
        "0.4",
    ]);
    assert_eq!(bad.code, 2);
    assert!(
        bad.stderr.contains("--near-share") && bad.stderr.contains("0.4"),
        "{}",
        bad.stderr
    );
}

#[test]
fn report_lists_every_case_with_its_true_fault() {
    let dir = campaign();
    let m = model();
    let plots = dir.join("plots");
    let v = json(&[
        "report",
        dir.to_str().unwrap(),
        "--model",
        m,
        "--json",
        "--plots",
        plots.to_str().unwrap(),
    ]);
    let top: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(top, ["cases"]);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 7);
    for c in cases {
        // The keys, plus the model-based fields.
        let keys: Vec<&String> = c.as_object().unwrap().keys().collect();
        for k in [
            "msd",
            "name",
            "position",
            "true_segment",
            "verdict_segment",
            "true_position",
            "xi_estimate",
            "xi_sd",
            "method",
        ] {
            assert!(keys.iter().any(|x| *x == k), "{k} missing in {c}");
        }
        let nets: Vec<&String> = c["msd"].as_object().unwrap().keys().collect();
        assert_eq!(nets, ["A1", "A2", "A3", "A4"]);
        assert!(plots
            .join(format!("{}.svg", c["name"].as_str().unwrap()))
            .is_file());
    }
    let case = |n: &str| cases.iter().find(|c| c["name"] == n).unwrap();
    let f = case("fault-s2-centre-xi0.3");
    assert_eq!(
        (
            f["true_segment"].as_str(),
            f["verdict_segment"].as_str(),
            f["position"].as_str()
        ),
        (Some("s2"), Some("s2"), Some("centre"))
    );
    assert_eq!(f["method"], "model");
    // xi = 0.3 is far outside the first-order range of the bank (0.7): the
    // estimate only has to say "severe".
    assert!(f["xi_estimate"].as_f64().unwrap() < 0.6, "{f}");
    // The refined estimate carries its standard error.
    let sd = f["xi_sd"].as_f64().unwrap_or(f64::NAN);
    assert!(sd > 0.0 && sd < 0.3, "{f}");
    let h = case("healthy-test");
    assert!(h["true_segment"].is_null(), "{h}");
    if h["verdict_segment"].is_null() {
        assert!(h["xi_sd"].is_null(), "{h}");
    }
    assert_eq!(
        h["verdict_segment"].is_null(),
        h["position"].is_null(),
        "{h}"
    );
    let text = run(&["report", dir.to_str().unwrap(), "--model", m, "--no-plots"]);
    assert_eq!(text.code, 0, "{}", text.stderr);
    assert!(
        text.stdout.contains("fault-s2-centre-xi0.3")
            && text
                .stdout
                .contains("healthy-seed1 (training run, in-sample)"),
        "{}",
        text.stdout
    );
}

#[test]
fn training_is_bit_identical_for_the_same_seed() {
    let dir = campaign();
    let runs: Vec<String> = (1..=3)
        .map(|s| {
            dir.join(format!("healthy-seed{s}.csv"))
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let train = |name: &str, seed: &str| -> Vec<u8> {
        let out = dir.join(name);
        let mut args = vec![
            "train",
            "--out",
            out.to_str().unwrap(),
            "--restarts",
            "1",
            "--max-iter",
            "20",
            "--lags",
            "40",
            "--seed",
            seed,
            "--healthy",
        ];
        args.extend(runs.iter().map(String::as_str));
        let r = run(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        std::fs::read(out).unwrap()
    };
    let (a, b, c) = (
        train("m-a.json", "3"),
        train("m-b.json", "3"),
        train("m-c.json", "4"),
    );
    assert!(a == b, "same seed, same model file");
    assert!(a != c, "another seed, another model");
}

#[test]
fn calibrate_writes_a_rotor_file_that_loads_and_refuses_one_run() {
    let dir = campaign();
    let out = dir.join("calibrated.toml");
    let healthy: Vec<String> = (1..=5)
        .map(|s| {
            dir.join(format!("healthy-seed{s}.csv"))
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let mut args = vec![
        "calibrate",
        "--out",
        out.to_str().unwrap(),
        "--json",
        "--healthy",
    ];
    args.extend(healthy.iter().map(String::as_str));
    let v = json(&args);
    let cal = &v["calibration"];
    // The runs are the rotor file's own model (synthetic, no measurement
    // noise): the fit stays at the file's values within its errors, and the
    // misfit is at its chi-square expectation.
    assert!(cal["converged"].as_bool().unwrap(), "{cal}");
    assert!(cal["z"].as_f64().unwrap().abs() < 3.0, "{cal}");
    let est = cal["estimates"].as_array().unwrap();
    let e = est
        .iter()
        .find(|e| e["field"] == "shaft.youngs_modulus_pa")
        .unwrap();
    if e["identified"].as_bool().unwrap() {
        let (value, nominal, se) = (
            e["value"].as_f64().unwrap(),
            e["nominal"].as_f64().unwrap(),
            e["se"].as_f64().unwrap(),
        );
        assert!((value - nominal).abs() < 4.0 * se, "{e}");
    }
    // The file loads wherever a rotor file does.
    let m = run(&[
        "modes",
        "--rotor",
        out.to_str().unwrap(),
        "--speed",
        "315",
        "--json",
    ]);
    assert_eq!(m.code, 0, "{}", m.stderr);
    // One run cannot scale the covariance: refused, not guessed.
    let one = run(&[
        "calibrate",
        "--out",
        dir.join("one.toml").to_str().unwrap(),
        "--healthy",
        healthy[0].as_str(),
    ]);
    assert_eq!(one.code, 2, "{}", one.stderr);
    assert!(one.stderr.contains("at least 2"), "{}", one.stderr);
}

#[test]
fn a_run_at_another_speed_than_the_model_is_refused_naming_both() {
    let dir = campaign();
    let m = model();
    let mut c = Case::healthy("healthy-fast", 200, 3.0);
    c.spec.operation.speed_rad_s = 250.0;
    // Its own folder: the campaign's is read whole by the report test.
    let other = dir.with_file_name("diagnose-other-speed");
    std::fs::create_dir_all(&other).unwrap();
    let path = c.write(&other).unwrap();
    let r = run(&["detect", "--model", m, path.to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("250") && r.stderr.contains("315"),
        "{}",
        r.stderr
    );
}

/// A run's MSD, for detection, comes from the same networks as the healthy
/// reference: each training run's stored reference MSD is its fold
/// network's (the one not trained on it), and a new run's MSD is the
/// geometric mean over the folds. A model file without folds (written before
/// them) still loads and scores with its final networks.
#[test]
fn a_run_is_scored_by_the_networks_the_reference_came_from() {
    use diagnose::data::{ReadOptions, Run};
    use diagnose::features::extract;
    use diagnose::model::Model;
    let dir = campaign();
    let m = Model::load(Path::new(model())).unwrap();
    let nn = m.networks.len();
    assert_eq!(m.healthy.method, "leave-one-out");
    assert_eq!(
        m.folds.len(),
        m.healthy.runs.len(),
        "one fold per training run"
    );
    let features = |name: &str| {
        let run = Run::from_file(&dir.join(format!("{name}.csv"))).unwrap();
        extract(&run, &ReadOptions::default(), &m.features).unwrap()
    };
    for (i, cv) in m.healthy.runs.iter().enumerate() {
        // Leave-one-out without shuffling: fold i left out run i.
        let f = features(&cv.name);
        for j in 0..nn {
            let own = m.folds[i][j].msd(&f.nets[j]);
            assert_eq!(own.to_bits(), cv.msd[j].to_bits(), "{} {}", cv.name, j);
            assert!(m.folds[i][j].train_runs.iter().all(|r| r != &cv.name));
            assert!(m.folds[i][j].validation_runs.iter().all(|r| r != &cv.name));
        }
    }
    let test = features("healthy-test");
    let got = m.msds(&test);
    for (j, &g) in got.iter().enumerate() {
        let logs: Vec<f64> = m
            .folds
            .iter()
            .map(|fold| fold[j].msd(&test.nets[j]).ln())
            .collect();
        let want = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
        assert!(
            (g - want).abs() <= 1e-12 * want,
            "network {j}: {g} vs {want}"
        );
        // Not the final network's (the case the fold networks exist for).
        assert_ne!(g, m.networks[j].msd(&test.nets[j]));
    }
    // An older model file (no folds): the final networks.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(model()).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("folds");
    let old = dir.join("model-without-folds.json");
    std::fs::write(&old, serde_json::to_string(&v).unwrap()).unwrap();
    let m_old = Model::load(&old).unwrap();
    assert!(m_old.folds.is_empty());
    for (j, g) in m_old.msds(&test).into_iter().enumerate() {
        assert_eq!(g.to_bits(), m.networks[j].msd(&test.nets[j]).to_bits());
    }
}
