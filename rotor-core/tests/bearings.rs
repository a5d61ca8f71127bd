//! Linear bearings instead of the AMBs: the rotor file's `[bearings]`, the
//! command-line form, the state model they give, and the pinned-pinned
//! limit of very stiff bearings against closed-form and transfer-matrix
//! beam frequencies computed here.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use rotor_core::bearing::Bearings;
use rotor_core::{Model, RotorAmbSystem, RotorError, RotorSpec};

fn file_error(text: &str) -> String {
    match RotorSpec::from_toml_str(text, "rotor.toml") {
        Err(RotorError::File { path, message }) => {
            assert_eq!(path, "rotor.toml");
            message
        }
        other => panic!("{text:?}: expected a file error, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// 10a. The rotor file.
// ---------------------------------------------------------------------------

#[test]
fn linear_bearings_parse_from_the_rotor_file() {
    let want = Bearings::Linear {
        stiffness_n_m: 1e6,
        damping_n_s_m: 0.0,
    };
    for text in [
        // `0` is a TOML integer: accepted for a real field.
        "[bearings]\nkind = \"linear\"\nstiffness_n_m = 1e6\ndamping_n_s_m = 0\n",
        "bearings = { kind = \"linear\", stiffness_n_m = 1e6, damping_n_s_m = 0.0 }\n",
    ] {
        let spec = RotorSpec::from_toml_str(text, "rotor.toml").unwrap();
        assert_eq!(spec.bearings, want, "{text}");
        // The rest of the file keeps its defaults.
        assert_eq!(
            RotorSpec {
                bearings: Bearings::Amb,
                ..spec.clone()
            },
            RotorSpec::default()
        );
        // And it round-trips through the TOML writer.
        let back = RotorSpec::from_toml_str(&spec.to_toml_string(), "back.toml").unwrap();
        assert_eq!(back, spec);
    }
    let spec = RotorSpec::from_toml_str("[bearings]\nkind = \"amb\"\n", "rotor.toml").unwrap();
    assert_eq!(spec.bearings, Bearings::Amb);
    assert_eq!(RotorSpec::default().bearings, Bearings::Amb);
}

#[test]
fn unknown_bearing_keys_or_kinds_are_refused_with_line_and_column() {
    // An unknown kind: the table is read as a whole (so that keys of another
    // kind are refused too), so at its header (line 2), naming the kind.
    let m = file_error("# rotor\n[bearings]\nkind = \"magnetic\"\n");
    assert!(m.starts_with("line 2, column 1: "), "{m}");
    assert!(m.contains("`magnetic`") && m.contains("\"linear\""), "{m}");
    // An unknown key of a linear bearing: at its line, naming the key and
    // the expected ones.
    let m = file_error(
        "# rotor\n[bearings]\nkind = \"linear\"\nstiffness_n_m = 1e6\ndamping_n_s_m = 0\nmass_kg = 1\n",
    );
    assert!(m.starts_with("line 6, column 1: "), "{m}");
    assert!(
        m.contains("`mass_kg`") && m.contains("`stiffness_n_m`"),
        "{m}"
    );
    // A missing field or kind.
    let m = file_error("[bearings]\nkind = \"linear\"\nstiffness_n_m = 1e6\n");
    assert!(
        m.starts_with("line 1, column 1: ") && m.contains("`damping_n_s_m`"),
        "{m}"
    );
    let m = file_error("[bearings]\nstiffness_n_m = 1e6\ndamping_n_s_m = 0\n");
    assert!(
        m.starts_with("line 1, column 1: ") && m.contains("`kind`"),
        "{m}"
    );
    // A wrong type.
    let m =
        file_error("[bearings]\nkind = \"linear\"\nstiffness_n_m = \"stiff\"\ndamping_n_s_m = 0\n");
    assert!(m.starts_with("line ") && m.contains("column "), "{m}");
    // Parsed but physically impossible: refused by validation, naming the field.
    for (field, text) in [
        (
            "`bearings.stiffness_n_m` = -1",
            "[bearings]\nkind = \"linear\"\nstiffness_n_m = -1\ndamping_n_s_m = 0\n",
        ),
        (
            "`bearings.damping_n_s_m` = inf",
            "[bearings]\nkind = \"linear\"\nstiffness_n_m = 1e6\ndamping_n_s_m = inf\n",
        ),
        (
            "`bearings.stiffness_n_m` = NaN",
            "[bearings]\nkind = \"linear\"\nstiffness_n_m = nan\ndamping_n_s_m = 0\n",
        ),
    ] {
        let e = RotorSpec::from_toml_str(text, "rotor.toml").unwrap_err();
        assert!(
            matches!(e, RotorError::InvalidParameter { .. }) && e.to_string().contains(field),
            "{e}"
        );
    }
}

/// Library bug (bearing.rs, `Bearings`): `deny_unknown_fields` on an
/// internally tagged enum does not reach the unit variant, so keys under
/// `kind = "amb"` are silently dropped, although the rotor file "rejects
/// unknown keys" (spec.rs). A file that meant linear bearings but wrote
/// the wrong kind runs on AMBs without a word.
#[test]
fn keys_under_amb_bearings_are_refused() {
    let text = "[bearings]\nkind = \"amb\"\nstiffness_n_m = 1e6\ndamping_n_s_m = 0\n";
    let e = RotorSpec::from_toml_str(text, "rotor.toml");
    assert!(e.is_err(), "accepted as {:?}", e.map(|s| s.bearings));
}

// ---------------------------------------------------------------------------
// 10b. The system and its state model.
// ---------------------------------------------------------------------------

fn undamped(mut spec: RotorSpec) -> RotorSpec {
    spec.damping.disc_viscous_n_s_m = 0.0;
    spec.damping.stiffness_proportional_s = 0.0;
    spec
}

#[test]
fn a_rotor_on_linear_bearings_is_built_without_the_amb_loop_check() {
    // Without damping of its own the default rotor is not stable on its
    // AMBs (a bending mode near 800 Hz grows at 315 rad/s): refused. On
    // linear bearings the controller is not in the loop and it builds.
    let linear = Bearings::Linear {
        stiffness_n_m: 1e6,
        damping_n_s_m: 0.0,
    };
    let mut spec = undamped(RotorSpec::default());
    let e = RotorAmbSystem::from_spec(&spec).unwrap_err().to_string();
    assert!(e.contains("unstable") && e.contains("at 315 rad/s"), "{e}");
    spec.bearings = linear;
    let sys = RotorAmbSystem::from_spec(&spec).unwrap();
    // Likewise a controller of the wrong sign (positive feedback).
    let mut wrong = RotorSpec::default();
    wrong.amb.amplifier_gain_a_v = 0.25;
    assert!(RotorAmbSystem::from_spec(&wrong).is_err());
    wrong.bearings = linear;
    RotorAmbSystem::from_spec(&wrong).unwrap();

    let (k, c) = (1e6, 0.0);
    for speed in [0.0, 200.0, 472.5] {
        let sm = sys.state_model(Model::Full, speed).unwrap();
        let lib = sys
            .full
            .state_matrix_with_linear_bearings(k, c, speed)
            .unwrap();
        assert_eq!(sm.a, lib, "{speed} rad/s");
        assert_eq!((sm.n_dof, sm.n_mech, sm.speed), (24, 48, speed));
        // Independently: x = [q; q'], q'' = M^-1 (-(K + k E) q - (C + W G + c E) q').
        let mech = &sys.full;
        let n = mech.n_dof();
        let mut kk = mech.k.clone();
        let mut cc = &mech.c + &mech.g * speed;
        for &d in &mech.bearing_dofs {
            kk[(d, d)] += k;
            cc[(d, d)] += c;
        }
        let lu = mech.m.clone().lu();
        let mk = lu.solve(&kk).unwrap();
        let mc = lu.solve(&cc).unwrap();
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -mk[(i, j)];
                a[(n + i, n + j)] = -mc[(i, j)];
            }
        }
        let e = (&sm.a - &a).norm() / a.norm();
        assert!(e < 1e-12, "{speed} rad/s: state matrix vs by hand {e:e}");
        // Forces enter at the disc DOFs through M^-1; outputs read them.
        let minv = lu.try_inverse().unwrap();
        for (col, &d) in mech.force_dofs().iter().enumerate() {
            for r in 0..n {
                assert_eq!(sm.b_force[(r, col)], 0.0);
                let want = minv[(r, d)];
                assert!((sm.b_force[(n + r, col)] - want).abs() <= 1e-12 * minv.amax());
            }
        }
        assert_eq!(sm.c_disc.shape(), (16, 2 * n));
        assert_eq!(sm.c_disc[(0, mech.disc_dofs[0][0])], 1.0);
        assert_eq!(sm.c_disc[(15, n + mech.disc_dofs[3][1])], 1.0);
    }
    // No controller states and all modes undamped (purely imaginary: no
    // damping anywhere, gyroscopics conserve energy) at any speed.
    for speed in [0.0, 315.0] {
        let sm = sys.state_model(Model::Full, speed).unwrap();
        for m in sm.modes() {
            assert!(m.damping_ratio.abs() < 1e-6, "{speed} rad/s: {m:?}");
            assert!(m.is_rotor_mode());
        }
    }
}

// ---------------------------------------------------------------------------
// 10c. Very stiff bearings: the pinned-pinned rotor.
// ---------------------------------------------------------------------------

/// Lowest natural frequency [rad/s] of the rotor on linear bearings of
/// stiffness `k` at standstill, from its state model.
fn first_frequency(spec: &RotorSpec, k: f64) -> f64 {
    let mut spec = undamped(spec.clone());
    spec.bearings = Bearings::Linear {
        stiffness_n_m: k,
        damping_n_s_m: 0.0,
    };
    let sys = RotorAmbSystem::from_spec(&spec).unwrap();
    let modes = sys.state_model(Model::Full, 0.0).unwrap().modes();
    // At standstill the y and z planes give the same frequency twice.
    let (a, b) = (modes[0].frequency_hz, modes[1].frequency_hz);
    assert!((a - b).abs() < 1e-9 * a, "{a} vs {b}");
    2.0 * PI * a
}

fn bare(mut spec: RotorSpec) -> RotorSpec {
    for d in &mut spec.discs {
        d.mass_kg = 0.0;
        d.diametral_inertia_kg_m2 = 0.0;
        d.polar_inertia_kg_m2 = 0.0;
    }
    spec
}

struct Beam {
    ei: f64,
    rho_a: f64,
    rho_i: f64,
    kappa_ga: f64,
    length: f64,
}

fn beam_of(spec: &RotorSpec) -> Beam {
    let sys = RotorAmbSystem::without_loop_check(spec).unwrap();
    let el = &sys.rotor.elements()[0];
    let (s, m) = (el.section, el.material);
    // The section from the spec's diameters, by hand.
    let (d, di) = (0.006f64, 0.004f64);
    let area = PI / 4.0 * (d * d - di * di);
    let second = PI / 64.0 * (d.powi(4) - di.powi(4));
    assert!((s.area_m2 - area).abs() < 1e-15 * area.max(1.0));
    assert!((s.second_moment_m4 - second).abs() < 1e-25);
    let e = spec.shaft.youngs_modulus_pa;
    let g = e / (2.0 * (1.0 + spec.shaft.poisson_ratio));
    let rho = spec.shaft.density_kg_m3;
    assert_eq!(m.shear_modulus_pa, g);
    Beam {
        ei: e * second,
        rho_a: rho * area,
        rho_i: rho * second,
        kappa_ga: s.shear_coefficient * g * area,
        length: spec.shaft.length_m,
    }
}

/// First pinned-pinned frequency of a uniform Euler-Bernoulli beam:
/// (pi / L)^2 sqrt(EI / rho A).
fn euler_bernoulli_pinned(b: &Beam) -> f64 {
    (PI / b.length).powi(2) * (b.ei / b.rho_a).sqrt()
}

/// First pinned-pinned frequency of a uniform Timoshenko beam (shear and
/// rotary inertia), exact: with w = W sin(kx), psi = Psi cos(kx),
/// k = pi / L, the equations
///   kGA (w'' - psi') = rho A w_tt,  EI psi'' + kGA (w' - psi) = rho I psi_tt
/// give det [[kGA k^2 - rho A W2, -kGA k], [-kGA k, EI k^2 + kGA - rho I W2]] = 0,
/// a quadratic in W2 = omega^2 whose smaller root is the bending mode.
fn timoshenko_pinned(b: &Beam) -> f64 {
    let k = PI / b.length;
    let (s, ra, ri) = (b.kappa_ga, b.rho_a, b.rho_i);
    let qa = ra * ri;
    let qb = -(ra * (b.ei * k * k + s) + ri * s * k * k);
    let qc = s * k * k * (b.ei * k * k + s) - (s * k).powi(2);
    let disc = qb * qb - 4.0 * qa * qc;
    ((-qb - disc.sqrt()) / (2.0 * qa)).sqrt()
}

/// Transfer-matrix (exact Euler-Bernoulli field, point discs with mass `m`
/// and diametral inertia `j`) frequency determinant of the beam pinned at
/// both ends (discs at the ends included: their inertia turns the free end
/// slope). State `[w, w', w'', w''']`; across a disc (from the weak form of
/// EI w'''' = rho A omega^2 w with the point kinetic energy
/// omega^2 (m w^2 + j w'^2) / 2): w''' jumps by m omega^2 w / EI, w'' by
/// -j omega^2 w' / EI.
fn pinned_determinant(b: &Beam, discs: &[(f64, f64, f64)], omega: f64) -> f64 {
    let beta = (b.rho_a * omega * omega / b.ei).powf(0.25);
    let field = |s: [f64; 4], l: f64| -> [f64; 4] {
        let z = beta * l;
        let (ch, sh, c, sn) = (z.cosh(), z.sinh(), z.cos(), z.sin());
        let (ks, kt, ku, kv) = (
            0.5 * (ch + c),
            0.5 * (sh + sn),
            0.5 * (ch - c),
            0.5 * (sh - sn),
        );
        let [w, w1, w2, w3] = s;
        let bt = beta;
        [
            w * ks + w1 * kt / bt + w2 * ku / (bt * bt) + w3 * kv / bt.powi(3),
            w * bt * kv + w1 * ks + w2 * kt / bt + w3 * ku / (bt * bt),
            w * bt * bt * ku + w1 * bt * kv + w2 * ks + w3 * kt / bt,
            w * bt.powi(3) * kt + w1 * bt * bt * ku + w2 * bt * kv + w3 * ks,
        ]
    };
    let disc = |s: [f64; 4], m: f64, j: f64| -> [f64; 4] {
        let o2 = omega * omega / b.ei;
        [s[0], s[1], s[2] - j * o2 * s[1], s[3] + m * o2 * s[0]]
    };
    // Pinned at x = 0: w = 0 and zero moment left of the first disc; the
    // slope and the shear (support reaction) are the unknowns.
    let mut ends = Vec::new();
    for start in [[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]] {
        let mut s = start;
        let mut x = 0.0;
        for &(xd, m, j) in discs {
            s = field(s, xd - x);
            s = disc(s, m, j);
            x = xd;
        }
        s = field(s, b.length - x);
        ends.push(s);
    }
    // Pinned at x = L: w = 0 and zero moment right of the last disc.
    ends[0][0] * ends[1][2] - ends[1][0] * ends[0][2]
}

/// Smallest root [rad/s] of the determinant, by a scan and bisection.
fn transfer_matrix_first(b: &Beam, discs: &[(f64, f64, f64)]) -> f64 {
    let f = |w: f64| pinned_determinant(b, discs, w);
    let (mut lo, mut step) = (1.0, 0.5);
    while f(lo).signum() == f(lo + step).signum() {
        lo += step;
        assert!(lo < 1e5, "no root");
        step = 0.5;
    }
    let mut hi = lo + step;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid).signum() == f(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn very_stiff_bearings_approach_the_pinned_pinned_beam() {
    let mut fine = RotorSpec::default();
    fine.shaft.elements_per_segment = [4, 4, 4];

    // The bare shaft (discs of zero mass and inertia).
    let beam = beam_of(&bare(fine.clone()));
    let eb = euler_bernoulli_pinned(&beam);
    let ti = timoshenko_pinned(&beam);
    // Timoshenko below Euler-Bernoulli by about (1/2) (pi r / L)^2 (1 + E / kG)
    // with r^2 = I / A: the shear and rotary-inertia correction.
    let r2 = beam.rho_i / beam.rho_a; // I / A
    let e_over_kg = beam.ei / (beam.kappa_ga * r2); // E / (kappa G)
    let correction = 0.5 * (PI / beam.length).powi(2) * r2 * (1.0 + e_over_kg);
    let ti_drop = 1.0 - ti / eb;
    assert!(
        (ti_drop / correction - 1.0).abs() < 0.02,
        "Timoshenko drop {ti_drop:e} vs estimate {correction:e}"
    );
    let mut rows = Vec::new();
    for (label, spec) in [
        ("[1, 3, 1]", RotorSpec::default()),
        ("[4, 4, 4]", fine.clone()),
    ] {
        let fe = first_frequency(&bare(spec.clone()), 1e12);
        let (e_ti, e_eb) = (fe / ti - 1.0, fe / eb - 1.0);
        rows.push(format!(
            "bare {label}: FE {fe:.4} rad/s, Timoshenko {ti:.4} ({e_ti:+.2e}), EB {eb:.4} ({e_eb:+.2e})"
        ));
        // Against the exact Timoshenko beam: discretization error only
        // (cubic elements, converging from above).
        // Against the exact Timoshenko beam: discretization error only
        // (conforming cubic elements converge from above; measured 2.9e-4
        // on the paper's 5 uneven elements, 5.3e-6 on 12).
        let tol = if label == "[4, 4, 4]" { 2e-5 } else { 5e-4 };
        assert!(e_ti > -1e-7 && e_ti < tol, "{}", rows.last().unwrap());
        // Against Euler-Bernoulli, on the fine mesh: lower by the shear and
        // rotary-inertia correction (on the coarse mesh the discretization
        // error is of the same size).
        if label == "[4, 4, 4]" {
            assert!(
                e_eb < 0.0 && (-e_eb / correction - 1.0).abs() < 0.05,
                "{}",
                rows.last().unwrap()
            );
        }
    }
    // The bearing stiffness sets the limit: at 1e12 N/m (shaft bending
    // stiffness 48 EI / L^3 ~ 6e3 N/m) pinned to 1e-8; soft bearings are
    // far lower.
    let soft = first_frequency(&bare(fine.clone()), 1e3);
    assert!(soft < 0.8 * ti, "{soft} vs {ti}");
    let stiffer = first_frequency(&bare(fine.clone()), 1e13);
    let stiff = first_frequency(&bare(fine.clone()), 1e12);
    assert!(
        stiffer >= stiff && (stiffer / stiff - 1.0) < 1e-7,
        "{stiff} {stiffer}"
    );

    // With the four discs: Euler-Bernoulli transfer matrix with point
    // masses and diametral inertias. The FE model adds shear and the
    // shaft's rotary inertia, so it lies below. By how much: the same
    // half-wave over the same span as the bare shaft, so about the bare
    // shaft's correction. The shear part can be somewhat larger (point
    // loads at the third points give a shear-to-bending energy ratio
    // 10.8 / L^2 instead of the sine's pi^2 / L^2, +9 %) and the shaft's
    // rotary-inertia part smaller (the discs dominate the inertia and are in
    // both models): so between a quarter of and 1.2 times the bare
    // correction, with the mesh's discretization error (< 2e-5) on top.
    let discs: Vec<(f64, f64, f64)> = fine
        .discs
        .iter()
        .map(|d| (d.position_m, d.mass_kg, d.diametral_inertia_kg_m2))
        .collect();
    let tm = transfer_matrix_first(&beam, &discs);
    // The transfer matrix of the bare shaft reproduces the closed form.
    let tm_bare = transfer_matrix_first(&beam, &[]);
    assert!((tm_bare / eb - 1.0).abs() < 1e-10, "{tm_bare} vs {eb}");
    for (label, spec) in [
        ("[1, 3, 1]", RotorSpec::default()),
        ("[4, 4, 4]", fine.clone()),
    ] {
        let fe = first_frequency(&spec, 1e12);
        let e = fe / tm - 1.0;
        rows.push(format!(
            "discs {label}: FE {fe:.4} rad/s, EB transfer matrix {tm:.4} ({e:+.2e})"
        ));
        assert!(
            -e > 0.25 * correction && -e < 1.2 * correction,
            "{}",
            rows.last().unwrap()
        );
    }
    for r in rows {
        eprintln!("{r}");
    }
    eprintln!(
        "shear + rotary inertia estimate {correction:.3e}; bearings 1e3 N/m: {soft:.2} rad/s"
    );
}

// ---------------------------------------------------------------------------
// 11. The command-line form.
// ---------------------------------------------------------------------------

#[test]
fn bearings_from_the_command_line() {
    assert_eq!("amb".parse::<Bearings>(), Ok(Bearings::Amb));
    assert_eq!(
        "linear:1e6:0".parse::<Bearings>(),
        Ok(Bearings::Linear {
            stiffness_n_m: 1e6,
            damping_n_s_m: 0.0
        })
    );
    assert_eq!(
        "linear:2.5e7:12.5".parse::<Bearings>(),
        Ok(Bearings::Linear {
            stiffness_n_m: 2.5e7,
            damping_n_s_m: 12.5
        })
    );
    for (arg, names) in [
        ("linear:-1:0", &["stiffness K [N/m]", "-1", ">= 0"][..]),
        (
            "linear:x:0",
            &["stiffness K [N/m]", "`x`", "not a number"][..],
        ),
        ("linear:1e6:-3", &["damping C [N s/m]", "-3", ">= 0"][..]),
        (
            "linear:1e6:fast",
            &["damping C [N s/m]", "`fast`", "not a number"][..],
        ),
        ("linear:inf:0", &["stiffness K [N/m]", "inf", "finite"][..]),
        ("linear:NaN:0", &["stiffness K [N/m]", "NaN"][..]),
        ("foo", &["`amb`", "`linear:K:C`"][..]),
        ("linear:1e6", &["`linear:K:C`"][..]),
        ("linear:1:2:3", &["`linear:K:C`"][..]),
        ("AMB", &["`amb`"][..]),
    ] {
        let e = arg.parse::<Bearings>().unwrap_err();
        for n in names {
            assert!(e.contains(n), "{arg}: {e} (wanted {n})");
        }
    }
}
