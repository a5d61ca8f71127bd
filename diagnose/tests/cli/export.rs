//! `diagnose export`: NPY and JSON files with the closed-loop matrices.

use std::path::Path;

use nalgebra::DMatrix;
use rotor_core::correlation::stationary_covariance;
use rotor_core::{Model, RotorAmbSystem};

use crate::util::{refused, rotor_with, run, tmp};

/// Reads a 2-D `<f8` C-order NPY 1.0 file, checking the format strictly.
fn read_npy(path: &Path) -> DMatrix<f64> {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..6], b"\x93NUMPY", "{path:?}: magic");
    assert_eq!(&b[6..8], &[1, 0], "{path:?}: version 1.0");
    let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
    assert_eq!((10 + hlen) % 64, 0, "{path:?}: data aligned to 64 bytes");
    let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
    assert!(
        header.ends_with('\n')
            && header.contains("'descr': '<f8'")
            && header.contains("'fortran_order': False"),
        "{header}"
    );
    let shape = header
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let dims: Vec<usize> = shape
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect();
    assert_eq!(dims.len(), 2, "{header}");
    let data = &b[10 + hlen..];
    assert_eq!(data.len(), 8 * dims[0] * dims[1], "{path:?}: data length");
    DMatrix::from_fn(dims[0], dims[1], |i, j| {
        let k = 8 * (i * dims[1] + j);
        f64::from_le_bytes(data[k..k + 8].try_into().unwrap())
    })
}

fn read_json(path: &Path) -> DMatrix<f64> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let rows = v["data"].as_array().unwrap();
    let (r, c) = (
        v["shape"][0].as_u64().unwrap() as usize,
        v["shape"][1].as_u64().unwrap() as usize,
    );
    assert_eq!(rows.len(), r);
    DMatrix::from_fn(r, c, |i, j| rows[i][j].as_f64().unwrap())
}

#[test]
fn export_writes_the_closed_loop_matrices_and_the_covariance() {
    let npy = tmp("export-npy");
    let js = tmp("export-json");
    for (dir, format) in [(&npy, "npy"), (&js, "json")] {
        let r = run(&["export", "--out", dir.to_str().unwrap(), "--format", format]);
        assert_eq!(r.code, 0, "{}", r.stderr);
    }
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let cl = sys.closed_loop(Model::Full, 315.0).unwrap();
    let b = cl.b_force.clone();
    let w = sys.noise_intensity();
    let p = stationary_covariance(&cl.a, &(&b * &w * b.transpose())).unwrap();
    let expected: [(&str, DMatrix<f64>); 7] = [
        ("A", cl.a.clone()),
        ("A_with_unbalance", cl.with_unbalance_states()),
        ("B", b),
        ("W", w),
        ("C_sensor", cl.c_sensor()),
        ("C_disc", cl.c_disc()),
        ("P", p),
    ];
    for (name, m) in &expected {
        let a = read_npy(&npy.join(format!("{name}.npy")));
        assert_eq!(a.shape(), m.shape(), "{name}");
        let bad = a
            .iter()
            .zip(m.iter())
            .position(|(x, y)| x.to_bits() != y.to_bits() && !(*x == 0.0 && *y == 0.0));
        assert!(
            bad.is_none(),
            "{name}.npy holds the matrix bit for bit; first difference at {bad:?}"
        );
        // JSON holds shortest round-trip decimals; serde_json's own parser
        // (without `float_roundtrip`) may land one ulp off, numpy's does not.
        let j = read_json(&js.join(format!("{name}.json")));
        assert_eq!(j.shape(), m.shape(), "{name}");
        let bad = j
            .iter()
            .zip(m.iter())
            .position(|(x, y)| (x - y).abs() > 4.0 * f64::EPSILON * y.abs());
        assert!(bad.is_none(), "{name}.json: first difference at {bad:?}");
    }
    let shapes: Vec<_> = expected.iter().map(|(n, m)| (*n, m.shape())).collect();
    assert_eq!(shapes[0].1, (72, 72));
    assert_eq!(shapes[1].1, (80, 80));
    assert_eq!(shapes[2].1, (72, 8));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(npy.join("metadata.json")).unwrap()).unwrap();
    assert_eq!(meta["n_states"], 72);
    assert_eq!(meta["states"].as_array().unwrap().len(), 72);
    assert_eq!(meta["states"][0]["name"], "y_node0");
    assert_eq!(meta["states"][0]["unit"], "m");
    assert_eq!(meta["states"][24]["name"], "dy_node0/dt");
    assert_eq!(meta["states"][48]["name"], "xc_y1_1");
    assert_eq!(meta["unbalance_states"][0]["name"], "F_y_d1");
    assert!(meta["lyapunov_relative_residual"].as_f64().unwrap() < 1e-6);
    // The reduced model: 56 states.
    let red = tmp("export-reduced");
    let r = run(&[
        "export",
        "--out",
        red.to_str().unwrap(),
        "--model",
        "reduced",
        "--speed",
        "0",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(read_npy(&red.join("A.npy")).shape(), (56, 56));
    assert_eq!(
        read_npy(&red.join("A_with_unbalance.npy")).shape(),
        (64, 64)
    );
}

/// Exports the sampled-loop prediction at step `h` into a fresh directory.
fn export_sampled(name: &str, h: &str, extra: &[&str]) -> std::path::PathBuf {
    let dir = tmp(name);
    let mut args = vec![
        "export",
        "--out",
        dir.to_str().unwrap(),
        "--sampled-step",
        h,
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    dir
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn sampled_loop_prediction_tends_to_the_continuous_covariance_and_is_a_stationary_solution() {
    // The continuous reference: the independent continuous Ljapunov solve.
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let cl = sys.closed_loop(Model::Full, 315.0).unwrap();
    let b = cl.b_force.clone();
    let p = stationary_covariance(&cl.a, &(&b * sys.noise_intensity() * b.transpose())).unwrap();
    let mut last = f64::INFINITY;
    for (h, stride) in [("1e-3", 1), ("1e-4", 10), ("1e-5", 100)] {
        let lags = 20;
        let dir = export_sampled(
            &format!("export-sampled-{h}"),
            h,
            &[
                "--lags",
                &lags.to_string(),
                "--lag-stride",
                &stride.to_string(),
            ],
        );
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("metadata.json")).unwrap())
                .unwrap();
        let s = &meta["sampled_loop"];
        let names: Vec<&str> = s["signals"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(names.len(), 20);
        assert_eq!(&names[..4], ["d1_y", "d2_y", "d3_y", "d4_y"]);
        assert_eq!(
            &names[16..],
            ["bearing_y1", "bearing_y4", "bearing_z1", "bearing_z4"]
        );
        let c = read_npy(&dir.join("C_signals.npy"));
        let f = read_npy(&dir.join("F_sampled.npy"));
        let q = read_npy(&dir.join("Q_sampled.npy"));
        let pd = read_npy(&dir.join("P_sampled.npy"));
        let stacked = read_npy(&dir.join("R_sampled.npy"));
        assert_eq!(stacked.shape(), (20 * (lags + 1), 20));
        let r = |k: usize| stacked.rows(20 * k, 20).into_owned();
        // P_sampled solves F P F^T + Q = P, and the exported signal map is
        // the continuous C_disc / C_sensor rows (d2_y is y_d2, bearing_y4 is y4).
        assert!(rel(&(&f * &pd * f.transpose() + &q), &pd) < 1e-9, "h = {h}");
        assert_eq!(c.row(1), cl.c_disc().row(1));
        assert_eq!(c.row(17), cl.c_sensor().row(1));
        let r0 = r(0);
        assert!(rel(&r0, &r0.transpose()) < 1e-14, "h = {h}: R(0) symmetric");
        // The 16 disc signals are linearly independent; the bearing sensors
        // sit at discs d1 and d4 (y1 = y_d1, ..., z4 = z_d4).
        assert!(
            r0.view((0, 0), (16, 16)).into_owned().cholesky().is_some(),
            "h = {h}: disc signals' covariance positive definite"
        );
        for (sensor, disc) in [(16, 0), (17, 3), (18, 4), (19, 7)] {
            assert!(
                (r0[(sensor, sensor)] / r0[(disc, disc)] - 1.0).abs() < 1e-12,
                "h = {h}: {} vs {}",
                names[sensor],
                names[disc]
            );
        }
        // R(k) = C P (F^T)^(k stride) C^T, lags of the decimated samples.
        let fk = (0..stride * 7).fold(DMatrix::identity(f.nrows(), f.ncols()), |acc, _| acc * &f);
        assert!(
            rel(&r(7), &(&c * &pd * fk.transpose() * c.transpose())) < 1e-9,
            "h = {h}: R(7)"
        );
        // Disc displacements y_d1..y_d4, z_d1..z_d4 against the continuous P.
        let cd = cl.c_disc().rows(0, 8).into_owned();
        let cont = &cd * &p * cd.transpose();
        let samp = r0.view((0, 0), (8, 8)).into_owned();
        let var_err: Vec<f64> = (0..8).map(|i| samp[(i, i)] / cont[(i, i)] - 1.0).collect();
        let e = rel(&samp, &cont);
        eprintln!(
            "h = {h}: sampled vs continuous disc covariance {e:.3e}, variances {:?}",
            var_err
                .iter()
                .map(|v| format!("{v:+.2e}"))
                .collect::<Vec<_>>()
        );
        assert!(
            e < last,
            "h = {h}: the discretization error must shrink with h ({e} after {last})"
        );
        last = e;
        match h {
            "1e-3" => assert!(
                var_err.iter().all(|v| *v > 0.5),
                "h = 1e-3 is far from the continuous loop: {var_err:?}"
            ),
            "1e-5" => assert!(
                e < 1e-4 && var_err.iter().all(|v| v.abs() < 1e-4),
                "h = 1e-5: {e}, {var_err:?}"
            ),
            _ => {}
        }
    }
}

#[test]
fn sampled_loop_lag_stride_picks_every_stride_th_lag() {
    let one = export_sampled(
        "export-stride-1",
        "1e-4",
        &["--lags", "30", "--format", "json"],
    );
    let three = export_sampled(
        "export-stride-3",
        "1e-4",
        &["--lags", "10", "--lag-stride", "3", "--format", "json"],
    );
    let (r1, r3) = (
        read_json(&one.join("R_sampled.json")),
        read_json(&three.join("R_sampled.json")),
    );
    for k in 0..=10 {
        let (a, b) = (
            r1.rows(20 * 3 * k, 20).into_owned(),
            r3.rows(20 * k, 20).into_owned(),
        );
        assert!(rel(&b, &a) < 1e-10, "lag {k} x 3");
    }
}

#[test]
fn sampled_loop_with_sensor_noise_leaves_the_bearing_outputs_out() {
    let rotor = rotor_with("export-sensor-noise", |s| s.noise.sensor_noise_m2_s = 1e-14);
    let dir = export_sampled("export-sampled-sensor", "1e-4", &["--rotor", &rotor]);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metadata.json")).unwrap()).unwrap();
    assert_eq!(meta["sampled_loop"]["bearing_sensors_included"], false);
    assert_eq!(
        meta["sampled_loop"]["signals"].as_array().unwrap().len(),
        16
    );
    assert_eq!(read_npy(&dir.join("C_signals.npy")).nrows(), 16);
}

#[test]
fn sampled_loop_arguments_are_checked() {
    let dir = tmp("export-bad");
    let d = dir.to_str().unwrap();
    refused(
        &["export", "--out", d, "--sampled-step", "0"],
        &["--sampled-step", "> 0"],
    );
    refused(
        &["export", "--out", d, "--sampled-step", "-1e-4"],
        &["--sampled-step"],
    );
    refused(
        &["export", "--out", d, "--sampled-step", "nan"],
        &["--sampled-step"],
    );
    refused(&["export", "--out", d, "--lags", "5"], &["--sampled-step"]);
    refused(
        &[
            "export",
            "--out",
            d,
            "--sampled-step",
            "1e-4",
            "--lag-stride",
            "0",
        ],
        &["--lag-stride", "0"],
    );
    // A step the sampled loop is unstable at: no stationary statistics.
    refused(
        &["export", "--out", d, "--sampled-step", "0.05"],
        &["--sampled-step", "0.05"],
    );
}
