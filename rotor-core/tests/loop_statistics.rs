//! Stationary statistics of the closed loop: the Ljapunov oracle checked
//! against its own discretization and against a long seeded simulation.

use nalgebra::{DMatrix, DVector};
use rotor_core::correlation::{
    correlation_standard_error, output_correlations_discrete, stationary_covariance,
    stationary_covariance_discrete,
};
use rotor_core::discrete::{force_noise_q, noise_covariance, ExactStep};
use rotor_core::linalg::lyapunov_residual;
use rotor_core::stepper::{sampled_loop_matrices, Ordering};
use rotor_core::{Model, RotorAmbSystem};

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn ljapunov_solution_of_the_closed_loop_has_a_tiny_residual() {
    let sys = RotorAmbSystem::default_rotor().unwrap();
    for model in [Model::Full, Model::Reduced] {
        let cl = sys.closed_loop(model, 315.0).unwrap();
        let q = force_noise_q(&cl.b_force, 1e-5);
        let p = stationary_covariance(&cl.a, &q).unwrap();
        let r = lyapunov_residual(&cl.a, &p, &q);
        assert!(r < 1e-10, "{model:?}: residual {r}");
        assert!(rel(&p, &p.transpose()) < 1e-14);
        // Covariance of the sensor outputs must be positive definite.
        let c = cl.c_sensor();
        let ry = &c * &p * c.transpose();
        assert!(ry.clone().cholesky().is_some(), "{ry}");
    }
}

#[test]
fn exact_discretization_keeps_the_continuous_stationary_covariance() {
    // For the continuous loop sampled exactly, P = Phi P Phi^T + Qd holds
    // identically, so the discrete Ljapunov solution must equal the
    // continuous one for any step.
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let cl = sys.closed_loop(Model::Full, 315.0).unwrap();
    let q = force_noise_q(&cl.b_force, 1e-5);
    let p = stationary_covariance(&cl.a, &q).unwrap();
    for h in [1e-5, 1e-4, 1e-3] {
        let (phi, qd) = noise_covariance(&cl.a, &q, h);
        let pd = stationary_covariance_discrete(&phi, &qd).unwrap();
        let e = rel(&pd, &p);
        assert!(e < 1e-8, "h = {h}: relative difference {e}");
    }
}

#[test]
fn sampled_loop_covariance_approaches_the_continuous_one_as_h_shrinks() {
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let cl = sys.closed_loop(Model::Full, 315.0).unwrap();
    let q = force_noise_q(&cl.b_force, 1e-5);
    let p = stationary_covariance(&cl.a, &q).unwrap();
    let c = cl.c_sensor();
    let ry = &c * &p * c.transpose();
    let mut last = f64::INFINITY;
    for h in [1e-3, 1e-4, 1e-5] {
        let (f, qd) = sampled_loop_matrices(
            &cl.plant,
            &cl.controller,
            &sys.noise(),
            Ordering::GaussSeidel,
            h,
        )
        .unwrap();
        let pd = stationary_covariance_discrete(&f, &qd).unwrap();
        let cs = DMatrix::from_fn(
            4,
            f.nrows(),
            |i, j| if j < c.ncols() { c[(i, j)] } else { 0.0 },
        );
        let e = rel(&(&cs * &pd * cs.transpose()), &ry);
        eprintln!("h = {h:e}: sampled vs continuous sensor covariance {e:.3e}");
        assert!(e < last, "error must shrink with h");
        last = e;
    }
    assert!(last < 1e-3);
}

#[test]
fn long_seeded_simulation_matches_the_ljapunov_prediction_within_3_standard_errors() {
    let h = 1e-4;
    let seconds = 200.0;
    let n = (seconds / h) as usize;
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let mut spec = sys.spec.clone();
    spec.unbalance.mass_eccentricity_kg_m = [0.0; 4];
    let sys = RotorAmbSystem::from_spec(&spec).unwrap();
    let mut lp = sys
        .sampled_loop(Model::Full, Ordering::GaussSeidel, h)
        .unwrap();
    let cl = sys.closed_loop(Model::Full, 315.0).unwrap();
    let (f, qd) = sampled_loop_matrices(
        &cl.plant,
        &cl.controller,
        &sys.noise(),
        Ordering::GaussSeidel,
        h,
    )
    .unwrap();
    let pd = stationary_covariance_discrete(&f, &qd).unwrap();
    let c = DMatrix::from_fn(4, f.nrows(), |i, j| {
        if j < cl.plant.n_states() {
            cl.plant.c_sensor[(i, j)]
        } else {
            0.0
        }
    });
    let max_lag = 40_000; // 4 s: the slowest closed-loop pole decays in ~0.15 s
    let r = output_correlations_discrete(&pd, &f, &c, max_lag);
    // Start in the stationary distribution's neighbourhood: burn in 5 s.
    for _ in 0..(5.0 / h) as usize {
        lp.step().unwrap();
    }
    let lags = [0usize, 5, 20, 100];
    let mut y: Vec<[f64; 4]> = Vec::with_capacity(n);
    for _ in 0..n {
        lp.step().unwrap();
        y.push(lp.plant.sensor_m());
    }
    let checks: Vec<(usize, usize, usize)> = (0..4)
        .map(|a| (a, a, 0))
        .chain(lags[1..].iter().flat_map(|&l| [(0, 0, l), (1, 1, l)]))
        .chain([(0, 1, 0), (0, 2, 0)])
        .collect();
    for (a, b, lag) in checks {
        let est: f64 = (0..n - lag).map(|k| y[k][a] * y[k + lag][b]).sum::<f64>() / n as f64;
        let model = r[lag][(a, b)] * (n - lag) as f64 / n as f64; // biased estimator's mean
        let se = correlation_standard_error(&r, a, b, lag, n);
        let z = (est - model) / se;
        eprintln!("R[{a}{b}]({lag}) est {est:.4e} model {model:.4e} se {se:.2e} z {z:+.2}");
        assert!(
            z.abs() < 3.0,
            "R[{a},{b}](lag {lag}): estimate {est:e}, model {model:e}, {z:.2} standard errors off"
        );
    }
}

#[test]
fn unbalance_steady_state_in_time_equals_the_frequency_response() {
    use rotor_core::analysis::unbalance_response;
    use rotor_core::discrete::{oscillator, unbalance_force_map};
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let speed = sys.spec.operation.speed_rad_s;
    let cl = sys.closed_loop(Model::Full, speed).unwrap();
    let unb = sys.unbalance();
    let cd = cl.c_disc();
    let freq = unbalance_response(&cl.a, &cl.b_force, &cd, &unb, speed);
    // Continuous loop stepped exactly with the unbalance oscillator, no noise.
    let h = 1e-4;
    let b_osc = &cl.b_force * unbalance_force_map(&unb, speed);
    let none = DMatrix::zeros(cl.n_states(), 1);
    let zero_q = DMatrix::zeros(cl.n_states(), cl.n_states());
    let step = ExactStep::new(&cl.a, &none, &b_osc, &zero_q, speed, h).unwrap();
    let mut x = nalgebra::DVector::zeros(cl.n_states());
    let steps = (4.0 / h) as usize;
    for k in 0..steps {
        x = &step.phi * &x + &step.gamma_osc * oscillator(speed, k as f64 * h);
    }
    let t = steps as f64 * h;
    let y = &cd * &x;
    for i in 0..8 {
        // Displacement outputs: Re(Y e^{i w t}).
        let expected = (freq[i] * nalgebra::Complex::from_polar(1.0, speed * t)).re;
        let amp = freq[i].norm();
        assert!(
            (y[i] - expected).abs() < 1e-3 * amp,
            "output {i}: {} vs {expected} (amplitude {amp})",
            y[i]
        );
    }
}

#[test]
fn plant_state_round_trips_and_restores_bit_identical_noise() {
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let mut lp = sys
        .sampled_loop(Model::Full, Ordering::GaussSeidel, 1e-4)
        .unwrap();
    for _ in 0..100 {
        lp.step().unwrap();
    }
    let saved = lp.plant.state();
    let bytes = saved.to_bytes();
    let restored = rotor_core::stepper::PlantState::from_bytes(&bytes).unwrap();
    assert_eq!(restored, saved);
    assert!(rotor_core::stepper::PlantState::from_bytes(&bytes[..bytes.len() - 1]).is_err());
    let ctrl = lp.controller.states().to_vec();
    let k = lp.k;
    let run = |lp: &mut rotor_core::stepper::SampledLoop| -> Vec<[f64; 4]> {
        (0..50)
            .map(|_| {
                lp.step().unwrap();
                lp.plant.sensor_m()
            })
            .collect()
    };
    let first = run(&mut lp);
    lp.plant.set_state(&restored).unwrap();
    lp.controller.set_states(&ctrl).unwrap();
    lp.k = k;
    let second = run(&mut lp);
    assert_eq!(first, second);
}

#[test]
fn sampled_loop_matrix_is_one_noise_free_step_of_the_stepper() {
    // `sampled_loop_matrices` (the oracle's F) and `SampledLoop::step` (what
    // the FMUs and the master run) are written separately; without noise and
    // unbalance, one communication step must be z -> F z for both orderings.
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;
    use rotor_core::discrete::{NoiseSpec, Unbalance};
    use rotor_core::stepper::{ControllerStepper, PlantStepper, SampledLoop};
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let quiet = NoiseSpec {
        force_intensity_n2_s: 0.0,
        sensor_intensity_m2_s: 0.0,
        disc_intensity_m2_s: 0.0,
        disc_velocity_intensity_m2_per_s: 0.0,
    };
    let plant = sys.plant(Model::Full, 315.0).unwrap();
    let ctrl = sys.controller();
    let (np, nc) = (plant.n_states(), ctrl.a.nrows());
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(20240607);
    for ordering in [Ordering::GaussSeidel, Ordering::Jacobi] {
        for h in [1e-4, 1e-3] {
            let (f, _) = sampled_loop_matrices(&plant, &ctrl, &quiet, ordering, h).unwrap();
            let other = if ordering == Ordering::Jacobi {
                Ordering::GaussSeidel
            } else {
                Ordering::Jacobi
            };
            let (f_other, _) = sampled_loop_matrices(&plant, &ctrl, &quiet, other, h).unwrap();
            let stepper = PlantStepper::new(plant.clone(), [Unbalance::default(); 4], quiet, 7);
            let mut lp =
                SampledLoop::new(stepper, ControllerStepper::new(ctrl.clone()), ordering, h);
            for trial in 0..3 {
                // Displacements and rotations ~1e-5 (m, rad), their rates ~1e-3,
                // controller states scaled to give currents ~10 mA.
                let c_scale = 1e-2 / ctrl.c.amax();
                let z0 = DVector::from_fn(np + nc, |i, _| {
                    let e: f64 = rng.sample(StandardNormal);
                    e * if i < np / 2 {
                        1e-5
                    } else if i < np {
                        1e-3
                    } else {
                        c_scale
                    }
                });
                let mut state = lp.plant.state();
                state.x = z0.rows(0, np).iter().copied().collect();
                state.sensor_noise_m = [0.0; 4];
                lp.plant.set_state(&state).unwrap();
                lp.controller
                    .set_states(z0.rows(np, nc).as_slice())
                    .unwrap();
                let mut expected = z0.clone();
                for step in 1..=3 {
                    lp.step().unwrap();
                    // Componentwise bound of a rounded product: |F| |z|.
                    let bound = f.abs() * expected.abs();
                    expected = &f * &expected;
                    let got = DVector::from_iterator(
                        np + nc,
                        lp.plant
                            .state()
                            .x
                            .iter()
                            .chain(lp.controller.states())
                            .copied(),
                    );
                    let worst = (0..np + nc)
                        .map(|i| (got[i] - expected[i]).abs() / bound[i].max(f64::MIN_POSITIVE))
                        .fold(0.0, f64::max);
                    let normwise = (&got - &expected).norm() / expected.norm();
                    let blocks = [(0, np / 2), (np / 2, np / 2), (np, nc)].map(|(o, n)| {
                        (got.rows(o, n) - expected.rows(o, n)).norm() / expected.rows(o, n).norm()
                    });
                    eprintln!("{ordering:?} h = {h:e}, state {trial}, step {step}: componentwise {worst:.1e}, normwise {normwise:.1e}, per block {:.1e} {:.1e} {:.1e}", blocks[0], blocks[1], blocks[2]);
                    assert!(worst < 1e-12, "{ordering:?} h = {h}, state {trial}, step {step}: componentwise error {worst:e} of |F| |z|");
                    assert!(blocks.iter().all(|&e| e < 1e-12), "{ordering:?} h = {h}, state {trial}, step {step}: relative error per block {blocks:?}");
                    if step == 1 {
                        // The check can fail: the other ordering's matrix is far off.
                        let wrong = &f_other * &z0;
                        let e = (got.rows(np, nc) - wrong.rows(np, nc)).norm()
                            / expected.rows(np, nc).norm();
                        assert!(
                            e > 1e-6,
                            "{ordering:?} h = {h}: {other:?} matrix also fits ({e:e})"
                        );
                    }
                }
            }
        }
    }
}
