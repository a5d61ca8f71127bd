//! Criterion benchmarks of the 80-state linear algebra, on the matrices that
//! `bench/linalg_scipy.py` times against scipy (through
//! `examples/linalg_timing.rs`, which writes them to `bench/data/` from the
//! same deterministic generators and times both sides interleaved).
//!
//! Run: `cargo bench -p rotor-core --bench linalg`, or
//! `python3 bench/linalg_scipy.py` for the Rust/scipy ratio table.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use rotor_core::linalg::testsys::{lightly_damped_system, noise_input};
use rotor_core::linalg::{expm, solve_continuous_lyapunov, solve_discrete_lyapunov, van_loan};

/// Step of the exact discretisation that is timed (the paper's loop runs at 10 kHz).
const H: f64 = 1e-4;

fn bench_linalg(c: &mut Criterion) {
    let a = lightly_damped_system(80, 1);
    let b = noise_input(80, 4, 1);
    let q = &b * b.transpose();
    let (phi, qd) = van_loan(&a, &q, H);

    let mut g = c.benchmark_group("linalg");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let ah = &a * H;
    g.bench_function("expm_80", |bn| bn.iter(|| expm(black_box(&ah))));
    g.bench_function("lyap_c_80", |bn| {
        bn.iter(|| solve_continuous_lyapunov(black_box(&a), black_box(&q)).unwrap())
    });
    g.bench_function("lyap_d_80", |bn| {
        bn.iter(|| solve_discrete_lyapunov(black_box(&phi), black_box(&qd)).unwrap())
    });
    g.bench_function("van_loan_80", |bn| {
        bn.iter(|| van_loan(black_box(&a), black_box(&q), H))
    });

    // The project's own matrices: the paper's 80-state A_f (closed loop with
    // the unbalance-force states) for expm, and its asymptotically stable
    // 72-state part with the disc-noise intensity for the Ljapunov equation.
    let sys = rotor_core::RotorAmbSystem::default_rotor().expect("default rotor");
    let cl = sys
        .closed_loop(rotor_core::Model::Full, 315.0)
        .expect("closed loop");
    let af80 = cl.with_unbalance_states();
    let qf = rotor_core::discrete::force_noise_q(&cl.b_force, 1e-5);
    let af80h = &af80 * H;
    g.bench_function("rotor_expm_80", |bn| bn.iter(|| expm(black_box(&af80h))));
    g.bench_function("rotor_lyap_c_72", |bn| {
        bn.iter(|| solve_continuous_lyapunov(black_box(&cl.a), black_box(&qf)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_linalg);
criterion_main!(benches);
