//! `diagnose controller`: coefficients, margins, zones, eigenvalues.

use rotor_core::controller::{ControllerDesign, AXES};
use rotor_core::margins::{log_grid, loop_response};
use rotor_core::{Model, RotorAmbSystem};

use crate::util::{json, run};

#[test]
fn hessenberg_loop_response_equals_a_dense_solve() {
    // The margins come from a balanced Hessenberg evaluation; check it against
    // the textbook dense complex LU of (jw - A) x = b on the same broken loop.
    use nalgebra::{Complex, DMatrix};
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let w = log_grid(1.0, 2e5, 97);
    for speed in [0.0, 315.0] {
        let plant = sys.plant(Model::Full, speed).unwrap();
        let ctrl = sys.controller();
        for axis in 0..4 {
            let fast = loop_response(&plant, &ctrl, axis, &w);
            let (a, b, c) = rotor_core::margins::broken_loop(&plant, &ctrl, axis);
            let n = a.nrows();
            for (k, &wk) in w.iter().enumerate() {
                let mut m = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, wk);
                m -= a.map(|v| Complex::new(v, 0.0));
                let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
                let dense = -(c.map(|v| Complex::new(v, 0.0)) * x)[(0, 0)];
                let got = fast[k];
                assert!(
                    (dense - got).norm() < 1e-7 * dense.norm().max(1e-3),
                    "{speed} rad/s, axis {axis}, w = {wk}: {dense} vs {got}"
                );
            }
        }
    }
}

#[test]
fn controller_report_has_coefficients_margins_and_eigenvalues() {
    let v = json(&["controller", "--speeds", "0:472:5", "--json"]);
    let tf = ControllerDesign::default().transfer_function();
    let num: Vec<f64> = v["transfer_function"]["numerator_c0_to_c5"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let den: Vec<f64> = v["transfer_function"]["denominator_a0_to_a5"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // (serde_json's parser without `float_roundtrip` may be one ulp off.)
    for (got, want) in num
        .iter()
        .zip(tf.numerator)
        .chain(den.iter().zip(tf.denominator))
    {
        assert!(
            (got - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
            "{got} vs {want}"
        );
    }
    assert_eq!(v["design"]["gain"], 0.2);
    let margins = v["margins"].as_array().unwrap();
    assert_eq!(
        margins
            .iter()
            .map(|m| m["speed_rad_s"].as_f64().unwrap())
            .collect::<Vec<_>>(),
        vec![0.0, 315.0, 472.5]
    );
    for m in margins {
        let axes = m["axes"].as_array().unwrap();
        assert_eq!(
            axes.iter()
                .map(|a| a["axis"].as_str().unwrap())
                .collect::<Vec<_>>(),
            AXES.to_vec()
        );
        for a in axes {
            assert_eq!(a["iso_14839_zone"], "A", "{a}");
            assert!(a["phase_margin_deg"].as_f64().unwrap() > 45.0, "{a}");
            let s = a["sensitivity_peak"].as_f64().unwrap();
            assert!((a["sensitivity_peak_db"].as_f64().unwrap() - 20.0 * s.log10()).abs() < 1e-12);
        }
    }
    let eig = v["eigenvalues"].as_array().unwrap();
    assert_eq!(eig.len(), 5);
    assert!(eig
        .iter()
        .all(|e| e["spectral_abscissa"].as_f64().unwrap() < 0.0));
    assert!(eig
        .iter()
        .all(|e| e["least_damped_rotor"]["damping_ratio"].as_f64().unwrap() > 0.0));
    // Zeros of the design: -(eps + wi), -wd, -wl.
    let zeros: Vec<f64> = v["transfer_function"]["zeros_rad_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|z| z["re"].as_f64().unwrap())
        .collect();
    for (z, e) in zeros.iter().zip([-4.5, -100.0, -2000.0]) {
        assert!((z - e).abs() < 1e-6 * e.abs(), "{zeros:?}");
    }
    let r = run(&["controller", "--speeds", "0:472:3"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("zone") && r.stdout.contains("PM [deg]"),
        "{}",
        r.stdout
    );
}

#[test]
fn plots_are_svg_files() {
    for (cmd, extra) in [
        ("modes", &[][..]),
        ("campbell", &["--speeds", "0:400:9"][..]),
        ("unbalance", &["--speeds", "10:400:9"][..]),
        ("controller", &["--speeds", "0:0:1"][..]),
    ] {
        let path = crate::util::tmp(&format!("{cmd}.svg"));
        let mut args = vec![cmd, "--plot", path.to_str().unwrap()];
        args.extend_from_slice(extra);
        let r = run(&args);
        assert_eq!(r.code, 0, "{cmd}: {}", r.stderr);
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{cmd}"
        );
        assert!(svg.contains("<text"), "{cmd}: labels");
    }
}
