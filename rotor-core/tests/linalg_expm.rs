//! expm against closed forms. Tolerances are relative Frobenius errors.

use nalgebra::{DMatrix, DVector};
use rotor_core::linalg::testsys::{lightly_damped_system, random_orthogonal, Rng};
use rotor_core::linalg::{expm, real_schur};

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn rotation_generator_gives_cos_sin() {
    for &w in &[1e-6f64, 0.3, 1.0, 2.5, 10.0, 100.0] {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
        let e = DMatrix::from_row_slice(2, 2, &[w.cos(), w.sin(), -w.sin(), w.cos()]);
        let err = rel(&expm(&a), &e);
        // e^A of a large rotation inherits the rounding of w itself (|w| eps)
        assert!(err < 1e-13 * w.max(1.0), "w = {w}: rel err {err:e}");
    }
}

#[test]
fn nilpotent_series_terminates() {
    // strictly upper triangular 4x4: e^N = I + N + N^2/2 + N^3/6 exactly
    let n = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0, 1.0, 2.0, -3.0, //
            0.0, 0.0, 4.0, 0.5, //
            0.0, 0.0, 0.0, 7.0, //
            0.0, 0.0, 0.0, 0.0,
        ],
    );
    let n2 = &n * &n;
    let n3 = &n2 * &n;
    let e = DMatrix::identity(4, 4) + &n + &n2 / 2.0 + &n3 / 6.0;
    let err = rel(&expm(&n), &e);
    assert!(err < 1e-14, "rel err {err:e}");
}

#[test]
fn jordan_block() {
    // [[l, 1], [0, l]] -> e^l [[1, 1], [0, 1]]
    for &l in &[-5.0f64, -0.1, 0.0, 0.7, 3.0] {
        let a = DMatrix::from_row_slice(2, 2, &[l, 1.0, 0.0, l]);
        let e = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]) * f64::exp(l);
        let err = rel(&expm(&a), &e);
        assert!(err < 1e-13, "lambda = {l}: rel err {err:e}");
    }
}

#[test]
fn diagonalizable_with_known_eigen_decomposition() {
    // A = V D V^T with orthogonal V: e^A = V e^D V^T, well conditioned
    let mut rng = Rng::new(7);
    let n = 12;
    let v = random_orthogonal(n, &mut rng);
    let d: Vec<f64> = (0..n).map(|k| -3.0 + 0.5 * k as f64).collect();
    let a = &v * DMatrix::from_diagonal(&DVector::from_vec(d.clone())) * v.transpose();
    let e = &v
        * DMatrix::from_diagonal(&DVector::from_iterator(n, d.iter().map(|x| x.exp())))
        * v.transpose();
    let err = rel(&expm(&a), &e);
    assert!(err < 1e-13, "rel err {err:e}");
}

#[test]
fn diagonalizable_nonnormal() {
    // A = S D S^{-1} with a mildly non-orthogonal S (cond ~ 10)
    let s = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0]);
    let si = s.clone().try_inverse().unwrap();
    let d = [-1.0f64, 0.5, 2.0];
    let a = &s * DMatrix::from_diagonal(&DVector::from_row_slice(&d)) * &si;
    let e =
        &s * DMatrix::from_diagonal(&DVector::from_iterator(3, d.iter().map(|x| x.exp()))) * &si;
    let err = rel(&expm(&a), &e);
    assert!(err < 1e-13, "rel err {err:e}");
}

#[test]
fn zero_diagonal_and_empty() {
    let z = DMatrix::<f64>::zeros(5, 5);
    assert_eq!(expm(&z), DMatrix::identity(5, 5));
    let d = DMatrix::from_diagonal(&DVector::from_row_slice(&[1.0, -2.0, 0.5]));
    let e = DMatrix::from_diagonal(&DVector::from_row_slice(&[
        1f64.exp(),
        (-2f64).exp(),
        0.5f64.exp(),
    ]));
    assert!(rel(&expm(&d), &e) < 1e-15);
    assert_eq!(expm(&DMatrix::<f64>::zeros(0, 0)).nrows(), 0);
}

#[test]
fn every_pade_degree_matches_scaled_rotation() {
    // norms from 1e-4 (degree 3) to 50 (degree 13 + squarings), block diag of
    // rotations with decay: e^{(-s + i w) t} in real form.
    for &scale in &[1e-4f64, 1e-2, 0.2, 0.8, 2.0, 5.0, 50.0] {
        let (sg, w) = (-0.3 * scale, scale);
        let a = DMatrix::from_row_slice(2, 2, &[sg, w, -w, sg]);
        let m = sg.exp();
        let e =
            DMatrix::from_row_slice(2, 2, &[m * w.cos(), m * w.sin(), -m * w.sin(), m * w.cos()]);
        let err = rel(&expm(&a), &e);
        assert!(
            err < 2e-14 * scale.max(1.0),
            "scale {scale}: rel err {err:e}"
        );
    }
}

#[test]
fn stiff_rotor_matrix_semigroup_and_spectrum() {
    // 80 states, ||A||_1 ~ 1e8, spectrum up to 1e4 rad/s.
    let a = lightly_damped_system(80, 1);
    let h = 1e-4;
    let e1 = expm(&(&a * h));
    let e8 = expm(&(&a * (8.0 * h)));
    let mut p = e1.clone();
    for _ in 0..3 {
        p = &p * &p;
    }
    let err = rel(&p, &e8);
    assert!(err < 1e-10, "e^(8Ah) vs (e^(Ah))^8: rel err {err:e}");
    // eigenvalues of e^{Ah} are e^{lambda h}: compare spectral radii
    let rho_a = real_schur(&a)
        .unwrap()
        .eigenvalues()
        .iter()
        .map(|(re, _)| (re * h).exp())
        .fold(0.0, f64::max);
    let rho_e = real_schur(&e1)
        .unwrap()
        .eigenvalues()
        .iter()
        .map(|(re, im)| re.hypot(*im))
        .fold(0.0, f64::max);
    assert!(
        (rho_a - rho_e).abs() < 1e-12,
        "spectral radius {rho_a} vs {rho_e}"
    );
    // e^{A h} e^{-A h} = I
    let inv = expm(&(&a * -h));
    // relative to the attainable eps ||E|| ||E^-1|| (both ~1e4 here: the
    // position/velocity scaling makes E far from orthogonal)
    let err = (&e1 * &inv - DMatrix::identity(80, 80)).norm() / (e1.norm() * inv.norm());
    assert!(
        err < 1e-14,
        "e^(Ah) e^(-Ah) - I: {err:e} relative to ||E|| ||E^-1||"
    );
}

#[test]
fn non_finite_input_gives_nan() {
    let a = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, 0.0, 1.0]);
    assert!(expm(&a).iter().all(|x| x.is_nan()));
}

#[test]
fn every_pade_degree_on_rotated_damped_oscillators() {
    // A = Q R Q^T with R block diagonal [[s, w], [-w, s]] (plus one 1x1 block
    // for odd n), so e^A = Q e^R Q^T with e^R in closed form. n = 19 and 24
    // leave ragged last blocks in the blocked LU of the Padé solve; the
    // scales take ||A|| from 1e-4 (degree 3) to 60 (degree 13, squarings).
    let mut rng = Rng::new(3);
    for &n in &[19usize, 24] {
        let q = random_orthogonal(n, &mut rng);
        for &scale in &[1e-4f64, 3e-3, 0.05, 0.3, 1.0, 3.0, 60.0] {
            let mut r = DMatrix::<f64>::zeros(n, n);
            let mut er = DMatrix::<f64>::zeros(n, n);
            for b in 0..n / 2 {
                let (s, w) = (
                    -scale * (0.05 + 0.03 * b as f64),
                    scale * (1.0 - 0.04 * b as f64),
                );
                let k = 2 * b;
                r[(k, k)] = s;
                r[(k + 1, k + 1)] = s;
                r[(k, k + 1)] = w;
                r[(k + 1, k)] = -w;
                let m = s.exp();
                er[(k, k)] = m * w.cos();
                er[(k + 1, k + 1)] = m * w.cos();
                er[(k, k + 1)] = m * w.sin();
                er[(k + 1, k)] = -m * w.sin();
            }
            if n % 2 == 1 {
                r[(n - 1, n - 1)] = -0.5 * scale;
                er[(n - 1, n - 1)] = (-0.5 * scale).exp();
            }
            let a = &q * &r * q.transpose();
            let e = &q * &er * q.transpose();
            let err = rel(&expm(&a), &e);
            // rounding of A itself (eps ||A||) is amplified by e^A's condition ~ ||A||
            assert!(
                err < 1e-14 * scale.max(1.0),
                "n = {n}, scale {scale}: rel err {err:e}"
            );
        }
    }
}
