//! `diagnose modes`: JSON shape, and the physics of the rotor on stiff
//! linear bearings against an independent pinned-pinned Timoshenko solution.

use nalgebra::{DMatrix, SymmetricEigen};

use crate::util::{json, mode_rows, rel, rotor_with, run};

#[test]
fn json_parses_is_sorted_and_counts_every_state() {
    for (model, states) in [("full", 72), ("reduced", 56)] {
        let v = json(&["modes", "--json", "--model", model]);
        let obj = v.as_object().unwrap();
        assert_eq!(
            obj.keys().collect::<Vec<_>>(),
            vec!["modes"],
            "top level is exactly {{\"modes\": [...]}}"
        );
        let modes = v["modes"].as_array().unwrap();
        let mut count = 0;
        let mut last = 0.0;
        for m in modes {
            let f = m["frequency_hz"].as_f64().unwrap();
            assert!(f >= last, "sorted by frequency: {f} after {last}");
            last = f;
            assert!(
                m["damping_ratio"].as_f64().unwrap() > 0.0,
                "default loop is stable: {m}"
            );
            assert!(
                ["forward", "backward", "mixed", "none"].contains(&m["whirl"].as_str().unwrap()),
                "{m}"
            );
            assert!(
                ["rotor", "controller"].contains(&m["kind"].as_str().unwrap()),
                "{m}"
            );
            count += if m["eigenvalue_im"].as_f64().unwrap() > 0.0 {
                2
            } else {
                1
            };
        }
        assert_eq!(
            count, states,
            "{model}: every eigenvalue is reported once per conjugate pair"
        );
    }
    // The human table has units in the header.
    let r = run(&["modes"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("f_n [Hz]") && r.stdout.contains("zeta [-]"),
        "{}",
        r.stdout
    );
}

/// Pinned-pinned Timoshenko beam with rigid discs by Rayleigh-Ritz, written
/// here from scratch: `w = sum a_n sin(n pi x / L)`, cross-section rotation
/// `psi = sum b_n cos(n pi x / L)` (both natural for simple supports),
/// `U = 1/2 int EI psi'^2 + kappa G A (w' - psi)^2`, `T = 1/2 int rho A w'^2 +
/// rho I psi'^2 + sum_discs m w(x_d)^2 + Id psi(x_d)^2`. Natural frequencies [Hz].
fn pinned_pinned_ritz(n_terms: usize) -> Vec<f64> {
    let (e, rho, nu, l) = (2.1e11, 7850.0, 0.3, 0.45);
    let g = e / (2.0 * (1.0 + nu));
    let (d_o, d_i) = (0.006f64, 0.004f64);
    let pi = std::f64::consts::PI;
    let area = pi / 4.0 * (d_o.powi(2) - d_i.powi(2));
    let inertia = pi / 64.0 * (d_o.powi(4) - d_i.powi(4));
    // Cowper (1966), hollow circle with m = d_i / d_o.
    let m2 = (d_i / d_o).powi(2);
    let s = (1.0 + m2).powi(2);
    let kappa = 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m2);
    let (md, id) = (0.088, 3.1e-5);
    let discs = [0.0, 0.15, 0.30, 0.45];
    let n = n_terms;
    let mut k = DMatrix::zeros(2 * n, 2 * n);
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    let kga = kappa * g * area;
    for j in 0..n {
        let kn = (j + 1) as f64 * pi / l;
        let (a, b) = (j, n + j);
        k[(a, a)] = kga * kn * kn * l / 2.0;
        k[(a, b)] = -kga * kn * l / 2.0;
        k[(b, a)] = -kga * kn * l / 2.0;
        k[(b, b)] = (e * inertia * kn * kn + kga) * l / 2.0;
        m[(a, a)] = rho * area * l / 2.0;
        m[(b, b)] = rho * inertia * l / 2.0;
    }
    for x in discs {
        for i in 0..n {
            for j in 0..n {
                let (ki, kj) = ((i + 1) as f64 * pi / l, (j + 1) as f64 * pi / l);
                m[(i, j)] += md * (ki * x).sin() * (kj * x).sin();
                m[(n + i, n + j)] += id * (ki * x).cos() * (kj * x).cos();
            }
        }
    }
    let chol = m.cholesky().expect("M > 0");
    let linv = chol.l().try_inverse().unwrap();
    let a = &linv * k * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut w2: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    w2.iter().map(|x| x.sqrt() / (2.0 * pi)).collect()
}

#[test]
fn stiff_linear_bearings_give_the_pinned_pinned_timoshenko_frequencies() {
    // The Ritz series converges slowly where the disc forces kink the shear
    // (error ~ 1/N): extrapolate from two sizes.
    let (r1, r2) = (pinned_pinned_ritz(100), pinned_pinned_ritz(300));
    let exact: Vec<f64> = (0..3)
        .map(|i| r2[i] - (r1[i] - r2[i]) * (1.0 / 300.0) / (1.0 / 100.0 - 1.0 / 300.0))
        .collect();
    // Sanity of the reference itself: the first mode is the 30 Hz hand estimate
    // (EI (pi/L)^4 L/2 over rho A L/2 + 2 md sin^2(60 deg)).
    assert!((exact[0] - 29.76).abs() < 0.05, "{exact:?}");

    // A fine mesh without damping: the FE converges onto the reference.
    let fine = rotor_with("pinned-fine", |s| {
        s.shaft.elements_per_segment = [8, 8, 8];
        s.damping.disc_viscous_n_s_m = 0.0;
        s.damping.stiffness_proportional_s = 0.0;
    });
    let rows = mode_rows(&json(&[
        "modes",
        "--rotor",
        &fine,
        "--bearings",
        "linear:1e9:0",
        "--speed",
        "0",
        "--json",
    ]));
    for (i, (ex, tol)) in exact.iter().zip([1e-5, 5e-5, 5e-4]).enumerate() {
        for f in [rows[2 * i].f, rows[2 * i + 1].f] {
            assert!(
                rel(f, *ex) < tol,
                "fine mesh, mode {}: FE {f} Hz vs pinned-pinned {ex} Hz",
                i + 1
            );
        }
    }
    // The shipped 6-node mesh (with its light damping): the first bending
    // modes to 0.05 %, the third (coarse 0.15 m elements) to 0.6 %.
    let rows = mode_rows(&json(&[
        "modes",
        "--bearings",
        "linear:1e9:0",
        "--speed",
        "0",
        "--json",
    ]));
    for (i, (ex, tol)) in exact.iter().zip([5e-4, 5e-4, 6e-3]).enumerate() {
        for f in [rows[2 * i].f, rows[2 * i + 1].f] {
            assert!(
                rel(f, *ex) < tol,
                "default mesh, mode {}: FE {f} Hz vs pinned-pinned {ex} Hz",
                i + 1
            );
        }
    }
    assert!(
        rows.iter().all(|m| m.kind == "rotor"),
        "no controller on linear bearings"
    );
}

#[test]
fn standstill_pairs_are_degenerate_and_split_backward_below_forward_with_speed() {
    let still = mode_rows(&json(&[
        "modes",
        "--bearings",
        "linear:1e9:0",
        "--speed",
        "0",
        "--json",
    ]));
    let spin = mode_rows(&json(&[
        "modes",
        "--bearings",
        "linear:1e9:0",
        "--speed",
        "315",
        "--json",
    ]));
    for k in 0..4 {
        let (a, b) = (&still[2 * k], &still[2 * k + 1]);
        assert!(
            rel(a.f, b.f) < 1e-6,
            "standstill: y and z modes coincide: {} vs {}",
            a.f,
            b.f
        );
        let (bw, fw) = (&spin[2 * k], &spin[2 * k + 1]);
        assert_eq!(
            (bw.whirl.as_str(), fw.whirl.as_str()),
            ("backward", "forward"),
            "pair {k} at 315 rad/s"
        );
        assert!(
            bw.fd < a.fd && fw.fd > a.fd,
            "pair {k}: gyroscopic split {} < {} < {}",
            bw.fd,
            a.fd,
            fw.fd
        );
        assert!(
            rel(fw.fd, bw.fd) > 1e-3,
            "pair {k}: visible split {} vs {}",
            bw.fd,
            fw.fd
        );
    }
}

#[test]
fn amb_loop_modes_include_rotor_and_controller_modes() {
    let rows = mode_rows(&json(&["modes", "--speed", "315", "--json"]));
    let rotor: Vec<_> = rows
        .iter()
        .filter(|m| m.kind == "rotor" && m.zeta < 0.99)
        .collect();
    assert!(rows.iter().any(|m| m.kind == "controller"));
    // The first rotor pair of the AMB-supported rotor is the first bending pair,
    // split by the gyroscopic effect into backward below forward.
    assert_eq!(
        (rotor[0].whirl.as_str(), rotor[1].whirl.as_str()),
        ("backward", "forward")
    );
    assert!(rotor[0].fd < rotor[1].fd);
    let v = json(&["modes", "--speed", "315", "--json"]);
    let first = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["kind"] == "rotor")
        .unwrap()
        .clone();
    assert_eq!(first["shape"], "bending", "{first}");
}

#[test]
fn linear_bearing_model_is_assembled_like_the_amb_system() {
    // `diagnose` builds the mechanical model for linear bearings without the
    // AMB loop check; it must be the very same assembly.
    for spec in [
        rotor_core::RotorSpec::default(),
        rotor_core::spec::PaperCase::all()[4].apply(&rotor_core::RotorSpec::default()),
    ] {
        let a = rotor_core::RotorAmbSystem::from_spec(&spec).unwrap();
        let b = rotor_core::RotorAmbSystem::without_loop_check(&spec).unwrap();
        assert_eq!(a.full, b.full);
        assert_eq!(a.rotor, b.rotor);
        assert_eq!(a.transfer_function, b.transfer_function);
    }
    // And a rotor whose AMB loop is unstable (no material damping) is refused
    // on the AMBs but analysed on linear bearings.
    let undamped = rotor_with("undamped", |s| {
        s.damping.disc_viscous_n_s_m = 0.0;
        s.damping.stiffness_proportional_s = 0.0;
    });
    let r = run(&["modes", "--rotor", &undamped]);
    assert_eq!(r.code, 2, "{}", r.stdout);
    assert!(
        r.stderr.contains("controller") && r.stderr.contains("unstable"),
        "{}",
        r.stderr
    );
    let rows = mode_rows(&json(&[
        "modes",
        "--rotor",
        &undamped,
        "--bearings",
        "linear:1e6:0",
        "--json",
    ]));
    assert!(
        rows.iter().all(|m| m.zeta.abs() < 1e-6),
        "undamped rotor on undamped bearings: purely imaginary eigenvalues"
    );
}

#[test]
fn overdamped_modes_have_no_whirl_and_oscillating_ones_keep_theirs() {
    // At 315 rad/s the gyroscopic coupling turns the controller's integrator
    // poles near -6.6 1/s into pairs with Im(lambda) ~ 7e-3 rad/s (zeta
    // 1 - 5e-7): an orbit that is gone long before it turns. Their whirl is
    // `none` by the documented rule |Im| <= 0.1 |Re|; everything that
    // oscillates keeps forward/backward/mixed.
    let v = json(&["modes", "--speed", "315", "--json"]);
    let modes = v["modes"].as_array().unwrap();
    let mut near_real_pairs = 0;
    for m in modes {
        let (re, im) = (
            m["eigenvalue_re"].as_f64().unwrap(),
            m["eigenvalue_im"].as_f64().unwrap(),
        );
        let whirl = m["whirl"].as_str().unwrap();
        if im.abs() <= 0.1 * re.abs() {
            assert_eq!(whirl, "none", "overdamped: {m}");
            assert!(m["damping_ratio"].as_f64().unwrap() > 0.995, "{m}");
            if im > 1e-6 * re.abs() {
                near_real_pairs += 1;
            }
        } else {
            assert_ne!(whirl, "none", "oscillating: {m}");
        }
    }
    assert!(
        near_real_pairs >= 1,
        "the case in question exists: a complex pair with a tiny imaginary part"
    );
    // The 1.05 Hz integrator modes in particular, both of them.
    let slow: Vec<_> = modes
        .iter()
        .filter(|m| m["frequency_hz"].as_f64().unwrap() < 2.0)
        .collect();
    assert!(
        slow.len() >= 2
            && slow
                .iter()
                .all(|m| m["whirl"] == "none" && m["kind"] == "controller"),
        "{slow:?}"
    );
    // Oscillating controller modes (zeta ~ 0.7 near 150 Hz) still whirl.
    assert!(
        modes.iter().any(|m| m["kind"] == "controller"
            && m["damping_ratio"].as_f64().unwrap() < 0.9
            && (m["whirl"] == "forward" || m["whirl"] == "backward")),
        "oscillating controller modes keep their sense"
    );
    // The human table says what `none` means.
    let r = run(&["modes", "--speed", "315"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("whirl `none`: real or overdamped"),
        "{}",
        r.stdout
    );
}

#[test]
fn bearings_come_from_the_rotor_file_unless_given_on_the_command_line() {
    use rotor_core::bearing::Bearings;
    let linear = Bearings::Linear {
        stiffness_n_m: 1e6,
        damping_n_s_m: 0.0,
    };
    let on_linear = rotor_with("file-linear", |s| s.bearings = linear);
    let modes = |args: &[&str]| {
        let mut a = vec!["modes", "--speed", "315", "--json"];
        a.extend_from_slice(args);
        json(&a)
    };
    // The file's `[bearings]` is the default ...
    assert_eq!(
        modes(&["--rotor", &on_linear]),
        modes(&["--bearings", "linear:1e6:0"])
    );
    // ... and `--bearings` overrides it, both ways.
    assert_eq!(
        modes(&["--rotor", &on_linear, "--bearings", "amb"]),
        modes(&[])
    );
    assert_eq!(
        modes(&["--rotor", &on_linear, "--bearings", "linear:1e7:3"]),
        modes(&["--bearings", "linear:1e7:3"])
    );
    for cmd in [
        &["campbell", "--speeds", "0:400:5"][..],
        &["unbalance", "--speeds", "100:300:3"],
    ] {
        let mut a = cmd.to_vec();
        a.extend_from_slice(&["--rotor", &on_linear, "--json"]);
        assert_eq!(json(&a)["bearings"], linear.describe(), "{cmd:?}");
    }
    let r = run(&["modes", "--rotor", &on_linear]);
    assert!(r.stdout.contains(&linear.describe()), "{}", r.stdout);
    // A rotor whose AMB loop is unstable loads on the linear bearings of its
    // file, and is refused when `--bearings amb` asks for the loop.
    let undamped = rotor_with("undamped-linear", |s| {
        s.bearings = linear;
        s.damping.disc_viscous_n_s_m = 0.0;
        s.damping.stiffness_proportional_s = 0.0;
    });
    assert_eq!(run(&["modes", "--rotor", &undamped]).code, 0);
    let r = run(&["modes", "--rotor", &undamped, "--bearings", "amb"]);
    assert_eq!(r.code, 2, "{}", r.stdout);
    assert!(r.stderr.contains("unstable"), "{}", r.stderr);
}
