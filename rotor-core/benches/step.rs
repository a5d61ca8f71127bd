//! One exact plant step with noise against a bare dense matrix-vector
//! product of the same size, measured in the same run (ratio printed).
//!
//! `cargo bench -p rotor-core --bench step`

use nalgebra::{DMatrix, DVector};
use rotor_core::{Model, RotorAmbSystem};
use std::hint::black_box;
use std::time::Instant;

fn median_ns(mut f: impl FnMut(), iters: usize) -> f64 {
    let mut samples: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..iters {
                f();
            }
            t.elapsed().as_nanos() as f64 / iters as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

fn main() {
    let sys = RotorAmbSystem::default_rotor().expect("default rotor");
    let h = 1e-4;
    let mut plant = sys.plant_stepper(Model::Full).expect("plant");
    plant.set_currents([1e-3, -1e-3, 2e-3, 0.0]);
    let n = plant.plant().n_states();
    let mut t = 0.0;
    plant.step(t, h).unwrap(); // build the cached matrices
    let start = plant.state();
    // The plant alone is open-loop unstable (negative bearing stiffness):
    // go back to the start state at the beginning of each timed batch.
    let mut k = 0u32;
    let step_ns = median_ns(
        || {
            k += 1;
            if k.is_multiple_of(5_000) {
                plant.set_state(&start).unwrap();
            }
            t += h;
            plant.step(black_box(t), h).unwrap();
        },
        20_000,
    );
    let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 * 1e-3);
    let x = DVector::from_fn(n, |i, _| i as f64);
    let mut y = DVector::zeros(n);
    let mv_ns = median_ns(
        || {
            y.gemv(1.0, black_box(&a), black_box(&x), 0.0);
        },
        20_000,
    );
    black_box(&y);
    println!("operation                         n   time_ns   ratio_to_matvec");
    println!("dense matvec (nalgebra gemv)    {n:3} {mv_ns:9.1}   1.00");
    println!(
        "exact plant step with noise     {n:3} {step_ns:9.1}   {:.2}",
        step_ns / mv_ns
    );
    println!(
        "target: ratio <= 3.0 -> {}",
        if step_ns / mv_ns <= 3.0 {
            "met"
        } else {
            "NOT met"
        }
    );
}
