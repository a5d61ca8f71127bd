//! `diagnose unbalance`: the steady-state response is the frequency response
//! at the spin speed, and symmetric like the rotor.

use nalgebra::{Complex, DMatrix, DVector};
use rotor_core::analysis::frequency_response;
use rotor_core::{Model, RotorAmbSystem};

use crate::util::json;

fn c(v: f64) -> Complex<f64> {
    Complex::new(v, 0.0)
}

/// The response `[y_d1..y_d4, z_d1..z_d4]` as complex amplitudes from the JSON.
fn amplitudes(point: &serde_json::Value) -> Vec<Complex<f64>> {
    let discs = point["discs"].as_array().unwrap();
    let get = |d: &serde_json::Value, k: &str| d[k].as_f64().unwrap();
    let mut out = Vec::new();
    for plane in ["y", "z"] {
        for d in discs {
            out.push(Complex::from_polar(
                get(d, &format!("{plane}_amplitude_m")),
                get(d, &format!("{plane}_phase_deg")).to_radians(),
            ));
        }
    }
    out
}

#[test]
fn response_at_running_speed_is_the_frequency_response_there() {
    let speed = 315.0;
    let v = json(&["unbalance", "--speeds", "315:315:1", "--json"]);
    let got = amplitudes(&v["points"][0]);
    let sys = RotorAmbSystem::default_rotor().unwrap();
    // Complex unbalance forces: F_y = m e W^2 e^{i phase}, F_z = -i F_y
    // (F_z = m e W^2 sin(W t + phase)).
    let u = &sys.spec.unbalance;
    let mut f8 = DVector::<Complex<f64>>::zeros(8);
    for d in 0..4 {
        let fy = Complex::from_polar(u.mass_eccentricity_kg_m[d] * speed * speed, u.phase_rad[d]);
        f8[2 * d] = fy;
        f8[2 * d + 1] = fy * Complex::new(0.0, -1.0);
    }

    // 1. Second-order dynamic stiffness, no state space: the AMB force per
    //    axis is (km_z - km_i kp ks G(i W)) x with G from its coefficients.
    let mech = &sys.full;
    let n = mech.n_dof();
    let mut z = DMatrix::<Complex<f64>>::zeros(n, n);
    let iw = Complex::new(0.0, speed);
    for i in 0..n {
        for j in 0..n {
            z[(i, j)] = c(mech.k[(i, j)]) - c(speed * speed * mech.m[(i, j)])
                + iw * c(mech.c[(i, j)] + speed * mech.g[(i, j)]);
        }
    }
    let amb = sys.amb();
    let bearing = c(amb.displacement_stiffness())
        - c(amb.current_stiffness() * amb.amplifier_gain_a_v * amb.sensor_gain_v_m)
            * sys.transfer_function.eval(iw);
    for &d in &mech.bearing_dofs {
        z[(d, d)] -= bearing;
    }
    let mut f = DVector::<Complex<f64>>::zeros(n);
    for (k, &d) in mech.force_dofs().iter().enumerate() {
        f[d] = f8[k];
    }
    let q = z.lu().solve(&f).unwrap();
    // 2. The closed loop's frequency response H(iW) = C (iW - A)^-1 B_f.
    let cl = sys.closed_loop(Model::Full, speed).unwrap();
    let cd = cl.c_disc().rows(0, 8).into_owned();
    let h = &frequency_response(&cl.a, &cl.b_force, &cd, &[speed])[0];
    let y_h = h * &f8;
    let scale = got.iter().map(|x| x.norm()).fold(0.0, f64::max);
    for d in 0..4 {
        for plane in 0..2 {
            let row = 4 * plane + d;
            let dyn_stiff = q[mech.disc_dofs[d][plane]];
            assert!(
                (got[row] - dyn_stiff).norm() < 1e-9 * scale,
                "disc {d} plane {plane}: {} vs dynamic stiffness {}",
                got[row],
                dyn_stiff
            );
            assert!(
                (got[row] - y_h[row]).norm() < 1e-9 * scale,
                "disc {d} plane {plane}: {} vs H(iW) F {}",
                got[row],
                y_h[row]
            );
        }
    }
}

#[test]
fn response_is_symmetric_like_the_rotor() {
    // Default rotor: mirror-symmetric discs, mesh and bearings, unbalance on
    // d2 and d3 in phase, isotropic: d1 = d4, d2 = d3, circular forward orbits.
    let v = json(&["unbalance", "--speeds", "50:600:12", "--json"]);
    for p in v["points"].as_array().unwrap() {
        let a = amplitudes(p);
        let scale = a.iter().map(|x| x.norm()).fold(0.0, f64::max);
        for plane in 0..2 {
            let o = 4 * plane;
            assert!(
                (a[o] - a[o + 3]).norm() < 1e-9 * scale,
                "d1 vs d4 at {}",
                p["speed_rad_s"]
            );
            assert!(
                (a[o + 1] - a[o + 2]).norm() < 1e-9 * scale,
                "d2 vs d3 at {}",
                p["speed_rad_s"]
            );
        }
        for d in 0..4 {
            // z = -i y: same amplitude, 90 degrees behind (forward circular orbit).
            assert!(
                (a[4 + d] - a[d] * Complex::new(0.0, -1.0)).norm() < 1e-9 * scale,
                "orbit of disc {d} at {}",
                p["speed_rad_s"]
            );
        }
    }
    // Linear bearings too.
    let v = json(&[
        "unbalance",
        "--speeds",
        "100:300:3",
        "--bearings",
        "linear:1e6:10",
        "--json",
    ]);
    let a = amplitudes(&v["points"][1]);
    assert!((a[0] - a[3]).norm() < 1e-9 * a[1].norm() && (a[1] - a[2]).norm() < 1e-9 * a[1].norm());
}
