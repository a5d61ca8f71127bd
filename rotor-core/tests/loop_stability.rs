//! The default closed loop: stable over the speed range with the margins
//! README documents, and the reduced model consistent with the full one.

use nalgebra::{Complex, DMatrix};
use rotor_core::controller::AXES;
use rotor_core::margins::{axis_margins, log_grid, loop_response};
use rotor_core::{Model, RotorAmbSystem, RotorSpec};

#[test]
fn default_loop_is_stable_from_standstill_to_1_5_times_running_speed() {
    let sys = RotorAmbSystem::default_rotor().unwrap();
    for k in 0..=59 {
        let speed = 472.0 * k as f64 / 59.0;
        let cl = sys.closed_loop(Model::Full, speed).unwrap();
        let abscissa = cl.spectral_abscissa().unwrap();
        assert!(
            abscissa < -1.0,
            "speed {speed} rad/s: spectral abscissa {abscissa} 1/s"
        );
    }
}

#[test]
fn default_loop_has_iso_14839_zone_a_margins_on_every_axis() {
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let w = log_grid(1.0, 2e5, 6000);
    for speed in [0.0, 315.0, 472.0] {
        let plant = sys.plant(Model::Full, speed).unwrap();
        let ctrl = sys.controller();
        for (axis, name) in AXES.iter().enumerate() {
            let m = axis_margins(name, &w, &loop_response(&plant, &ctrl, axis, &w));
            assert!(m.phase_margin_deg > 45.0, "{speed} rad/s {m:?}");
            assert!(
                m.gain_margin_up_db > 6.0 && m.gain_margin_down_db > 6.0,
                "{speed} rad/s {m:?}"
            );
            assert!(m.sensitivity_peak < 3.0, "{speed} rad/s {m:?}");
        }
    }
}

#[test]
fn margins_agree_with_eigenvalues_when_the_gain_is_scaled() {
    // Scaling the controller by the reported upper gain margin must bring
    // the loop to the edge of stability: slightly less is stable, slightly
    // more is not. Independent of how the margins were read off the curve.
    let base = RotorAmbSystem::default_rotor().unwrap();
    let w = log_grid(1.0, 2e5, 8000);
    let plant = base.plant(Model::Full, 315.0).unwrap();
    let m = axis_margins("y1", &w, &loop_response(&plant, &base.controller(), 0, &w));
    let up = 10f64.powf(m.gain_margin_up_db / 20.0);
    let down = 10f64.powf(-m.gain_margin_down_db / 20.0);
    for (scale, stable) in [
        (up * 0.97, true),
        (up * 1.03, false),
        (down * 1.03, true),
        (down * 0.97, false),
    ] {
        let mut ctrl = base.controller();
        // Only the broken axis: the margin is measured with the others closed.
        let mut row = ctrl.c.row_mut(0);
        row *= scale;
        let cl = rotor_core::closed_loop::ClosedLoop::new(plant.clone(), ctrl);
        assert_eq!(
            cl.spectral_abscissa().unwrap() < 0.0,
            stable,
            "scale {scale}: abscissa {}",
            cl.spectral_abscissa().unwrap()
        );
    }
}

#[test]
fn closed_loop_has_the_papers_state_counts() {
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let cl = sys.closed_loop(Model::Full, 315.0).unwrap();
    assert_eq!(
        cl.plant.n_states(),
        48,
        "Eq. (12): 48 plant states for 6 nodes"
    );
    assert_eq!(
        cl.with_unbalance_states().nrows(),
        80,
        "Eq. (16): 80 states"
    );
    let red = sys.closed_loop(Model::Reduced, 315.0).unwrap();
    assert_eq!(red.n_states(), 56, "Eq. (19): 56 states");
    assert!(red.spectral_abscissa().unwrap() < 0.0);
}

#[test]
fn reduced_stiffness_gives_the_full_models_static_deflection_at_the_discs() {
    // Static condensation is exact for loads at the master DOFs. Pin the
    // rotor at the bearings by adding a large spring, load each disc, compare.
    let sys = RotorAmbSystem::default_rotor().unwrap();
    let full = sys.mechanical(Model::Full).unwrap();
    let red = sys.mechanical(Model::Reduced).unwrap();
    let mut kf = full.k.clone();
    let mut kr = red.k.clone();
    for i in 0..4 {
        kf[(full.bearing_dofs[i], full.bearing_dofs[i])] += 1e6;
        kr[(red.bearing_dofs[i], red.bearing_dofs[i])] += 1e6;
    }
    let mut ff = nalgebra::DVector::zeros(full.n_dof());
    let mut fr = nalgebra::DVector::zeros(16);
    for (d, (df, dr)) in full.force_dofs().iter().zip(red.force_dofs()).enumerate() {
        ff[*df] = 1.0 + d as f64;
        fr[dr] = 1.0 + d as f64;
    }
    let xf = kf.lu().solve(&ff).unwrap();
    let xr = kr.lu().solve(&fr).unwrap();
    for (df, dr) in full.force_dofs().iter().zip(red.force_dofs()) {
        assert!(
            (xf[*df] - xr[dr]).abs() < 1e-10 * xf.amax(),
            "{} vs {}",
            xf[*df],
            xr[dr]
        );
    }
}

#[test]
fn unstable_controller_in_a_rotor_file_is_refused_naming_the_field() {
    let text = "[controller]\nnumerator = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]\ndenominator = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n";
    // A stable controller that cannot stabilise the AMB: positive feedback.
    let spec = RotorSpec::from_toml_str(text, "bad.toml").unwrap();
    let err = RotorAmbSystem::from_spec(&spec).unwrap_err().to_string();
    assert!(err.contains("controller"), "{err}");
}

/// Open loop of axis `axis` with the loop broken at its current input, the
/// other three closed, built from the mechanical matrices and the
/// controller's transfer function (not from the state space of
/// `margins::broken_loop` and its Hessenberg frequency response):
/// bearing receptance `P = -km_i E^T Z^-1 E` with the dynamic stiffness
/// `Z = K - km_z E E^T - w^2 M + j w (C + Omega G)` (Eq. 3, 11), controller
/// `k(s) = kp ks G(s)` on every axis (Eq. 6-7), `u = Pi k y + e_i u_in`,
/// `y = P u`, so `T = k e_i^T (I - k P Pi)^-1 P e_i` and `L = -T`.
struct IndependentLoop {
    m: DMatrix<Complex<f64>>,
    d: DMatrix<Complex<f64>>,
    k: DMatrix<Complex<f64>>,
    bearings: [usize; 4],
    km_i: f64,
    sys: RotorAmbSystem,
}

impl IndependentLoop {
    fn new(sys: RotorAmbSystem, speed_rad_s: f64) -> IndependentLoop {
        let mech = sys.mechanical(Model::Full).unwrap();
        let c = |a: &DMatrix<f64>| a.map(|v| Complex::new(v, 0.0));
        let mut k = mech.k.clone();
        for &b in &mech.bearing_dofs {
            k[(b, b)] -= sys.spec.amb.displacement_stiffness();
        }
        IndependentLoop {
            m: c(&mech.m),
            d: c(&(&mech.c + &mech.g * speed_rad_s)),
            k: c(&k),
            bearings: mech.bearing_dofs,
            km_i: sys.spec.amb.current_stiffness(),
            sys,
        }
    }

    fn l(&self, axis: usize, w: f64) -> Complex<f64> {
        let s = Complex::new(0.0, w);
        let z = &self.k + &self.m * (s * s) + &self.d * s;
        let n = z.nrows();
        let e = DMatrix::from_fn(n, 4, |r, col| {
            Complex::new(if r == self.bearings[col] { 1.0 } else { 0.0 }, 0.0)
        });
        let x = z.lu().solve(&e).unwrap();
        let p = DMatrix::from_fn(4, 4, |r, col| x[(self.bearings[r], col)] * (-self.km_i));
        let amb = &self.sys.spec.amb;
        let ks =
            self.sys.transfer_function.eval(s) * (amb.sensor_gain_v_m * amb.amplifier_gain_a_v);
        let mut pi = DMatrix::<Complex<f64>>::identity(4, 4);
        pi[(axis, axis)] = Complex::new(0.0, 0.0);
        let lhs = DMatrix::<Complex<f64>>::identity(4, 4) - &p * &pi * ks;
        let y = lhs.lu().solve(&p.column(axis).into_owned()).unwrap();
        -(y[axis] * ks)
    }
}

/// Root of `f` in `[a, b]` (signs differ) by bisection to machine precision.
fn bisect(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let fa = f(a);
    while b - a > 1e-13 * b {
        let mid = 0.5 * (a + b);
        if f(mid).signum() == fa.signum() {
            a = mid;
        } else {
            b = mid;
        }
    }
    0.5 * (a + b)
}

#[test]
fn documented_margins_are_recomputed_by_an_independent_route() {
    // README "Margins" table (from `diagnose controller`, which runs at 0,
    // the running speed and 1.5 times it): phase margin [deg] at [Hz], gain
    // margins up / down [dB], sensitivity peak. Every axis alike.
    let documented = [
        (0.0, 56.9, 134.0, 19.5, 10.0, 1.34),
        (315.0, 57.9, 134.0, 19.8, 10.0, 1.34),
        (472.5, 59.1, 134.0, 20.0, 10.0, 1.34),
    ];
    let sys = RotorAmbSystem::default_rotor().unwrap();
    assert_eq!(sys.spec.operation.speed_rad_s, 315.0);
    let w = log_grid(1.0, 2e5, 8000);
    for (speed, pm_doc, pm_hz_doc, up_doc, down_doc, s_doc) in documented {
        let lp = IndependentLoop::new(sys.clone(), speed);
        for (axis, name) in AXES.iter().enumerate() {
            let l: Vec<Complex<f64>> = w.iter().map(|&wk| lp.l(axis, wk)).collect();
            let (mut pm, mut pm_w) = (f64::INFINITY, f64::NAN);
            let (mut up, mut down) = (f64::INFINITY, f64::INFINITY);
            let (mut s_peak, mut s_k) = (0.0, 0);
            for k in 1..w.len() {
                let (l0, l1) = (l[k - 1], l[k]);
                if (l0.norm() - 1.0).signum() != (l1.norm() - 1.0).signum() {
                    let wc = bisect(w[k - 1], w[k], |x| lp.l(axis, x).norm().ln());
                    let margin = 180.0 - lp.l(axis, wc).arg().to_degrees().abs();
                    if margin < pm {
                        (pm, pm_w) = (margin, wc);
                    }
                }
                if l0.im.signum() != l1.im.signum() && l0.re < 0.0 && l1.re < 0.0 {
                    let wc = bisect(w[k - 1], w[k], |x| lp.l(axis, x).im);
                    let g = -20.0 * (-lp.l(axis, wc).re).log10();
                    if g > 0.0 {
                        up = up.min(g);
                    } else {
                        down = down.min(-g);
                    }
                }
                let s = 1.0 / (l1 + 1.0).norm();
                if s > s_peak {
                    (s_peak, s_k) = (s, k);
                }
            }
            // The sensitivity peak between its grid neighbours, by golden section.
            let sens = |x: f64| 1.0 / (lp.l(axis, x) + 1.0).norm();
            let (mut a, mut b) = (w[s_k - 1], w[(s_k + 1).min(w.len() - 1)]);
            let g = (5f64.sqrt() - 1.0) / 2.0;
            while b - a > 1e-10 * b {
                let (c, d) = (b - g * (b - a), a + g * (b - a));
                if sens(c) > sens(d) {
                    b = d;
                } else {
                    a = c;
                }
            }
            let s_peak = sens(0.5 * (a + b)).max(s_peak);
            let pm_hz = pm_w / (2.0 * std::f64::consts::PI);
            eprintln!("{speed} rad/s {name}: PM {pm:.3} deg at {pm_hz:.2} Hz, GM +{up:.3} / -{down:.3} dB, S peak {s_peak:.4}");
            let ctx = format!("{speed} rad/s {name}: PM {pm} deg at {pm_hz} Hz, GM +{up} / -{down} dB, S peak {s_peak}");
            assert!(
                (pm - pm_doc).abs() <= 0.1,
                "phase margin: documented {pm_doc} deg; {ctx}"
            );
            assert!(
                (pm_hz - pm_hz_doc).abs() <= 0.5,
                "crossover: documented {pm_hz_doc} Hz; {ctx}"
            );
            assert!(
                (up - up_doc).abs() <= 0.05,
                "upper gain margin: documented +{up_doc} dB; {ctx}"
            );
            assert!(
                (down - down_doc).abs() <= 0.05,
                "lower gain margin: documented -{down_doc} dB; {ctx}"
            );
            assert!(
                (s_peak - s_doc).abs() <= 0.005,
                "sensitivity peak: documented {s_doc}; {ctx}"
            );
            // And the library's grid reading agrees with the refined one.
            let lib = axis_margins(
                name,
                &w,
                &loop_response(
                    &sys.plant(Model::Full, speed).unwrap(),
                    &sys.controller(),
                    axis,
                    &w,
                ),
            );
            assert!(
                (lib.phase_margin_deg - pm).abs() < 0.01
                    && (lib.gain_margin_up_db - up).abs() < 0.01
                    && (lib.gain_margin_down_db - down).abs() < 0.01,
                "library {lib:?}; {ctx}"
            );
        }
    }
}

#[test]
fn eigenvalues_of_a_loop_where_nalgebras_schur_cycles_end_and_are_the_loops() {
    // A plant of the robustness study (tests/data/schur_cycles.toml) on which
    // `RotorAmbSystem::from_spec` never returned: the closed loop's
    // unbalanced matrix made nalgebra's Schur iteration cycle. The stability
    // check must end, and what it reads must be the loop's eigenvalues.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/schur_cycles.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let spec = RotorSpec::from_toml_str(&text, path).unwrap();
    let sys = RotorAmbSystem::from_spec(&spec).expect("a stable loop");
    let cl = sys
        .closed_loop(Model::Full, spec.operation.speed_rad_s)
        .unwrap();
    let ev = cl.eigenvalues().unwrap();
    let capped = nalgebra::linalg::Schur::try_new(cl.a.clone(), 1e-15, 100_000).is_some();
    eprintln!("nalgebra's Schur ends within 1e5 sweeps: {capped}");
    let n = cl.a.nrows();
    assert_eq!(ev.len(), n);
    // Each eigenvalue makes A - lambda I singular: its smallest singular
    // value is tiny against the matrix's norm; and the trace is their sum.
    let a = cl.a.map(|x| Complex::new(x, 0.0));
    let scale = cl.a.norm();
    for l in ev.iter().filter(|l| l.im >= 0.0).step_by(5) {
        let m = &a - DMatrix::<Complex<f64>>::identity(n, n) * *l;
        let smin = m
            .singular_values()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert!(
            smin < 1e-8 * scale,
            "lambda {l}: sigma_min {smin:e} of {scale:e}"
        );
    }
    let sum: f64 = ev.iter().map(|l| l.re).sum();
    assert!(
        (sum - cl.a.trace()).abs() < 1e-9 * cl.a.trace().abs(),
        "{sum} vs {}",
        cl.a.trace()
    );
    assert!(ev.iter().all(|l| l.re < 0.0));
}
