//! One timing round of the linalg peer benchmark, as JSON on stdout
//! (`{"op": microseconds, ...}`, the median of a few repeats per op).
//!
//! Why not criterion: `bench/linalg_scipy.py` alternates this binary with
//! scipy's timeit several times, so that both sides see the same machine
//! load (the criterion bench runs for minutes before scipy starts). The
//! matrices are those of `benches/linalg.rs` and are written to
//! `bench/data/*.txt` (only when changed) for scipy to read back.
//!
//! Run: `cargo run --release -p rotor-core --example linalg_timing [budget_s] [ops]`
//! (`budget_s`, default 0.3, is the time spent per op; `ops` a comma-separated
//! subset of the op names, default all).

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use nalgebra::DMatrix;
use rotor_core::linalg::testsys::{lightly_damped_system, noise_input};
use rotor_core::linalg::{expm, solve_continuous_lyapunov, solve_discrete_lyapunov, van_loan};

/// Step of the exact discretisation (must match `benches/linalg.rs` and the script).
const H: f64 = 1e-4;
/// Repeats per op; the reported time is their median.
const REPEATS: usize = 5;
const OPS: [&str; 6] = [
    "expm_80",
    "lyap_c_80",
    "lyap_d_80",
    "van_loan_80",
    "rotor_expm_80",
    "rotor_lyap_c_72",
];

fn write_matrix(path: &Path, m: &DMatrix<f64>) {
    let mut s = String::new();
    for i in 0..m.nrows() {
        let row: Vec<String> = (0..m.ncols())
            .map(|j| format!("{:.17e}", m[(i, j)]))
            .collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    if std::fs::read_to_string(path).ok().as_deref() != Some(s.as_str()) {
        std::fs::write(path, s).expect("write bench data");
    }
}

/// Median over `REPEATS` of the mean time per call, in microseconds, each
/// repeat running for about `budget / REPEATS`.
fn time_op(budget: Duration, f: &mut dyn FnMut()) -> f64 {
    // calibrate: calls per repeat from a short warm-up
    let t0 = Instant::now();
    let mut calls = 0u64;
    while t0.elapsed() < budget / 10 || calls < 2 {
        f();
        calls += 1;
    }
    let per_call = t0.elapsed().as_secs_f64() / calls as f64;
    let slice = budget.as_secs_f64() / REPEATS as f64;
    let n = ((slice / per_call).ceil() as u64).max(1);
    let mut ts: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() / n as f64 * 1e6
        })
        .collect();
    ts.sort_by(f64::total_cmp);
    ts[REPEATS / 2]
}

fn main() {
    let budget_s: f64 = match std::env::args().nth(1) {
        None => 0.3,
        Some(s) => match s.parse() {
            Ok(v) if v > 0.0 && f64::is_finite(v) => v,
            _ => {
                eprintln!(
                    "linalg_timing: budget_s must be a positive number of seconds, got {s:?}"
                );
                std::process::exit(2);
            }
        },
    };
    let budget = Duration::from_secs_f64(budget_s);
    let only: Option<Vec<String>> = std::env::args()
        .nth(2)
        .map(|s| s.split(',').map(str::to_owned).collect());
    let wanted = |op: &str| only.as_ref().is_none_or(|o| o.iter().any(|x| x == op));
    if let Some(o) = &only {
        if let Some(bad) = o.iter().find(|x| !OPS.contains(&x.as_str())) {
            eprintln!(
                "linalg_timing: unknown op {bad:?}; known: {}",
                OPS.join(",")
            );
            std::process::exit(2);
        }
    }

    let a = lightly_damped_system(80, 1);
    let b = noise_input(80, 4, 1);
    let q = &b * b.transpose();
    let sys = rotor_core::RotorAmbSystem::default_rotor().expect("default rotor");
    let cl = sys
        .closed_loop(rotor_core::Model::Full, 315.0)
        .expect("closed loop");
    let af80 = cl.with_unbalance_states();
    let qf = rotor_core::discrete::force_noise_q(&cl.b_force, 1e-5);
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../bench/data");
    std::fs::create_dir_all(&dir).expect("create bench/data");
    write_matrix(&dir.join("a80.txt"), &a);
    write_matrix(&dir.join("q80.txt"), &q);
    write_matrix(&dir.join("rotor_af80.txt"), &af80);
    write_matrix(&dir.join("rotor_a72.txt"), &cl.a);
    write_matrix(&dir.join("rotor_q72.txt"), &qf);

    let (phi, qd) = van_loan(&a, &q, H);
    let ah = &a * H;
    let af80h = &af80 * H;
    let mut out: Vec<(&str, f64)> = Vec::new();
    let mut run = |op: &'static str, f: &mut dyn FnMut()| {
        if wanted(op) {
            out.push((op, time_op(budget, f)));
        }
    };
    run("expm_80", &mut || {
        black_box(expm(black_box(&ah)));
    });
    run("lyap_c_80", &mut || {
        black_box(solve_continuous_lyapunov(black_box(&a), black_box(&q)).unwrap());
    });
    run("lyap_d_80", &mut || {
        black_box(solve_discrete_lyapunov(black_box(&phi), black_box(&qd)).unwrap());
    });
    run("van_loan_80", &mut || {
        black_box(van_loan(black_box(&a), black_box(&q), H));
    });
    run("rotor_expm_80", &mut || {
        black_box(expm(black_box(&af80h)));
    });
    run("rotor_lyap_c_72", &mut || {
        black_box(solve_continuous_lyapunov(black_box(&cl.a), black_box(&qf)).unwrap());
    });
    let body: Vec<String> = out
        .iter()
        .map(|(k, v)| format!("\"{k}\": {v:.3}"))
        .collect();
    println!("{{{}}}", body.join(", "));
}
