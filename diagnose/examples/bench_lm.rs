//! Timing of the Levenberg-Marquardt training ([`diagnose::nn::lm`]) for
//! the peer benchmark `bench/diagnose_scipy.py`, which hands the very same
//! problem to `scipy.optimize.least_squares(method="lm")`.
//!
//!     cargo run --release -p diagnose --example bench_lm -- OUT_DIR [--runs 4 --lags 100 --inputs 5]
//!
//! The problem is a Table 3 network at the defaults: `inputs` (A1, A4: 5;
//! A2, A3: 4) -> 10 -> 10 sigmoid -> 1 linear, one sample per lag and run
//! (`--lags 100`, 4 training runs: 5 healthy runs less one held out), on
//! synthetic smooth correlation-like curves (damped cosines of the lag,
//! each run with its own small amplitude errors and estimation noise),
//! z-scored as training does. No validation set: plain LM to `max_iter`.
//!
//! Writes `x.npy` (samples x inputs), `y.npy` (samples x 1) and `w0.npy`
//! (parameters x 1, [`Mlp`]'s order: per layer the weight matrix row-major
//! `out x in`, then the `out` biases) into OUT_DIR, and prints one JSON
//! line: per repeat the total time and, after every accepted step, the
//! elapsed time, training MSE and error evaluations.

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use diagnose::nn::lm::{self, Step};
use diagnose::nn::{Data, LmOptions, Mlp, Normalizer};
use nalgebra::{DMatrix, DVector};

#[derive(Parser)]
struct Args {
    out: PathBuf,
    #[arg(long, default_value_t = 4)]
    runs: usize,
    #[arg(long, default_value_t = 100)]
    lags: usize,
    #[arg(long, default_value_t = 5)]
    inputs: usize,
    #[arg(long, default_value_t = 3)]
    seed: u64,
    #[arg(long, default_value_t = 300)]
    max_iter: usize,
    #[arg(long, default_value_t = 3)]
    repeat: usize,
}

fn problem(runs: usize, lags: usize, ni: usize, seed: u64) -> Data {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let curve = |j: usize, tau: f64| {
        (-(1.0 + 0.5 * j as f64) * tau).exp()
            * (std::f64::consts::TAU * (0.7 + 0.4 * j as f64) * tau + 0.3 * j as f64).cos()
    };
    let n = runs * lags;
    let mut raw_x = vec![vec![0.0; ni]; n];
    let mut raw_y = vec![0.0; n];
    for r in 0..runs {
        let gain: Vec<f64> = (0..=ni).map(|_| 1.0 + 0.06 * u()).collect();
        for k in 0..lags {
            let tau = k as f64 / (lags - 1) as f64;
            let i = r * lags + k;
            for j in 0..ni {
                raw_x[i][j] = gain[j] * curve(j, tau) + 0.004 * u();
            }
            // The output: a smooth nonlinear map of the inputs' curves.
            raw_y[i] =
                gain[ni] * (curve(ni, tau) + 0.3 * curve(0, tau) * curve(1, tau)) + 0.004 * u();
        }
    }
    let xn: Vec<Normalizer> = (0..ni)
        .map(|j| Normalizer::fit(raw_x.iter().map(|x| x[j])))
        .collect();
    let yn = Normalizer::fit(raw_y.iter().copied());
    Data {
        x: DMatrix::from_fn(n, ni, |i, j| xn[j].apply(raw_x[i][j])),
        y: DVector::from_fn(n, |i, _| yn.apply(raw_y[i])),
    }
}

fn main() {
    let a = Args::parse();
    let data = problem(a.runs, a.lags, a.inputs, a.seed);
    let sizes = [a.inputs, 10, 10, 1];
    let init = Mlp::init(&sizes, a.seed);
    std::fs::create_dir_all(&a.out).expect("output directory");
    diagnose::npy::write_npy(&a.out.join("x.npy"), &data.x).expect("x.npy");
    diagnose::npy::write_npy(
        &a.out.join("y.npy"),
        &DMatrix::from_column_slice(data.len(), 1, data.y.as_slice()),
    )
    .expect("y.npy");
    diagnose::npy::write_npy(
        &a.out.join("w0.npy"),
        &DMatrix::from_column_slice(init.weights.len(), 1, &init.weights),
    )
    .expect("w0.npy");
    let opts = LmOptions {
        max_iter: a.max_iter,
        ..LmOptions::default()
    };
    let mut repeats = Vec::new();
    for _ in 0..a.repeat.max(1) {
        let mut net = init.clone();
        let mut trace: Vec<(f64, f64, usize, usize)> = Vec::new();
        let t0 = Instant::now();
        let fit = lm::train_observed(&mut net, &data, None, &opts, &mut |s: Step| {
            trace.push((
                t0.elapsed().as_secs_f64(),
                s.train_mse,
                s.evaluations,
                s.iteration,
            ))
        });
        let total = t0.elapsed().as_secs_f64();
        repeats.push(serde_json::json!({
            "total_s": total, "train_mse": fit.train_mse, "iterations": fit.iterations, "stop": fit.stop,
            "trace": trace,
        }));
    }
    let json = serde_json::json!({
        "sizes": sizes, "samples": data.len(), "params": init.weights.len(),
        "initial_mse": data.mse(&init, &init.weights), "options": opts, "repeats": repeats,
    });
    println!("{json}");
}
