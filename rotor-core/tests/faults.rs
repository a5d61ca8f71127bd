//! The faults end to end: the AMB axis fault in the plant matrices, the
//! broken-loop responses, the stepper and the margins; validation; the
//! shaft fault's truth; the flat FMU encoding; and the disc measurement
//! noise. Every expectation is computed here from first principles (the
//! scaling a gain makes, a static solve of the continuous closed loop, the
//! paper's placements by hand, white-noise statistics), not read back from
//! the code under test.

use std::hash::{DefaultHasher, Hash, Hasher};

use nalgebra::{Complex, DVector};
use rotor_core::closed_loop::{ClosedLoop, Mechanical};
use rotor_core::controller::AXES;
use rotor_core::fault::shaft::SLIVER;
use rotor_core::fault::{AmbFault, Axis, FaultKind, FaultPosition, ShaftFault, TrueFault};
use rotor_core::margins::{axis_margins, log_grid, loop_response};
use rotor_core::params::PlantParameters;
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::stepper::{Ordering, SampledLoop};
use rotor_core::{Model, RotorAmbSystem, RotorError, RotorSpec};
use serde_json::{json, Map, Value};

const SPEED: f64 = 315.0;

fn amb_fault(axis: Axis, force_factor: f64, sensor_gain: f64, sensor_offset_m: f64) -> AmbFault {
    AmbFault {
        axis,
        force_factor,
        sensor_gain,
        sensor_offset_m,
    }
}

fn with_amb_fault(fault: AmbFault) -> RotorSpec {
    RotorSpec {
        amb_fault: Some(fault),
        ..RotorSpec::default()
    }
}

/// Largest `|a_k - s b_k| / max(|s b_k|, 1e-3)` over the grid: relative
/// wherever the loop gain is at least 1e-3 (every frequency a margin is
/// read at; |L| = 1e-3 is 60 dB below crossover), absolute beyond. Far in
/// the roll-off (|L| ~ 3e-7 at 1e5 rad/s) the balanced Hessenberg solve
/// leaves an error of ~1e-15 absolute, 1e-8 relative, whatever the fault.
fn max_rel_scaled(a: &[Complex<f64>], b: &[Complex<f64>], s: f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y * s).norm() / (y * s).norm().max(1e-3))
        .fold(0.0, f64::max)
}

/// Row of the 16 disc outputs holding the displacement of the disc an axis
/// acts on (`y_d1..y_d4, z_d1..z_d4`).
fn disc_row(axis: Axis) -> usize {
    match axis {
        Axis::Y1 => 0,
        Axis::Y4 => 3,
        Axis::Z1 => 4,
        Axis::Z4 => 7,
    }
}

fn same_plane(a: Axis, b: Axis) -> bool {
    (a.index() < 2) == (b.index() < 2)
}

// ---------------------------------------------------------------------------
// 1. The probe gain and the actuator factor scale their own axis' broken loop.
// ---------------------------------------------------------------------------

/// With the loop broken at axis `a`'s current input, that axis' probe and
/// actuator are in series with the break only: the probe feeds controller
/// `a` alone (block-diagonal `B_c`), whose output is the measured one, and
/// the actuator column is the injection input (its column of `B_i C_c` is
/// cut). So `L_fault(a) = g f L_healthy(a)` at every frequency. At another
/// axis the faulty probe/actuator sits inside the closed part of the loop:
/// - in the same plane (y1 vs y4) the rotor couples the axes at any speed,
///   so `L` changes (measured: by 3.6 % or more somewhere on the grid);
/// - in the other plane the only coupling is gyroscopic: at standstill the
///   y and z planes are decoupled (M, K, C are plane-block-diagonal), so `L`
///   is the healthy one to rounding (measured 3e-10); at 315 rad/s it
///   changes, but little (measured 0.3 % to 1 %).
#[test]
fn probe_gain_and_force_factor_scale_the_broken_loop_of_their_own_axis() {
    let w = log_grid(1.0, 2e5, 400);
    let healthy = RotorAmbSystem::default_rotor().unwrap();
    let ctrl = healthy.controller();
    let mut worst_own = 0.0f64;
    // Smallest change in the same plane, largest across planes at
    // standstill, range across planes at speed.
    let (mut same_min, mut still_max) = (f64::INFINITY, 0.0f64);
    let (mut gyro_min, mut gyro_max) = (f64::INFINITY, 0.0f64);
    for speed in [0.0, SPEED] {
        let hp = healthy.plant(Model::Full, speed).unwrap();
        let l_h: Vec<Vec<Complex<f64>>> =
            (0..4).map(|b| loop_response(&hp, &ctrl, b, &w)).collect();
        for axis in Axis::ALL {
            for (f, g) in [(1.0, 1.05), (0.9, 1.0), (0.9, 1.05), (1.3, 0.8)] {
                let sys =
                    RotorAmbSystem::from_spec(&with_amb_fault(amb_fault(axis, f, g, 0.0))).unwrap();
                let fp = sys.plant(Model::Full, speed).unwrap();
                let a = axis.index();
                let own = max_rel_scaled(&loop_response(&fp, &ctrl, a, &w), &l_h[a], g * f);
                worst_own = worst_own.max(own);
                assert!(
                    own < 1e-9,
                    "{speed} rad/s, {} f = {f} g = {g}: L_fault vs g f L_healthy {own:e}",
                    axis.name()
                );
                for other in Axis::ALL.into_iter().filter(|&b| b != axis) {
                    let b = other.index();
                    let d = max_rel_scaled(&loop_response(&fp, &ctrl, b, &w), &l_h[b], 1.0);
                    let label = format!(
                        "{speed} rad/s, fault on {} (f = {f}, g = {g}), loop at {}: {d:.3e}",
                        axis.name(),
                        other.name()
                    );
                    if same_plane(axis, other) {
                        same_min = same_min.min(d);
                        assert!(d > 1e-2, "the rotor couples the plane's axes: {label}");
                    } else if speed == 0.0 {
                        still_max = still_max.max(d);
                        assert!(d < 1e-9, "planes decouple at standstill: {label}");
                    } else {
                        gyro_min = gyro_min.min(d);
                        gyro_max = gyro_max.max(d);
                        assert!(d > 1e-3 && d < 0.03, "gyroscopic coupling only: {label}");
                    }
                }
            }
        }
    }
    eprintln!(
        "own axis: L_fault = g f L_healthy to {worst_own:.1e}; other axis, same plane: changed by \
         >= {same_min:.2e}; other plane at standstill: <= {still_max:.1e}; other plane at \
         {SPEED} rad/s: {gyro_min:.2e}..{gyro_max:.2e}"
    );
}

// ---------------------------------------------------------------------------
// 2. The plant matrices.
// ---------------------------------------------------------------------------

#[test]
fn faulty_axis_scales_its_current_column_and_probe_row_only() {
    let healthy = RotorAmbSystem::default_rotor()
        .unwrap()
        .plant(Model::Full, SPEED)
        .unwrap();
    for axis in Axis::ALL {
        let a = axis.index();
        // f = 0.5: multiplying by a power of two is exact, so the column
        // must be bit-for-bit half the healthy one; f = 0.9 within 1 ulp
        // (the library forms (km_i f) m where we form f (km_i m)).
        for (f, g) in [(0.5, 2.0), (0.9, 1.05)] {
            let sys =
                RotorAmbSystem::from_spec(&with_amb_fault(amb_fault(axis, f, g, 0.0))).unwrap();
            for model in [Model::Full, Model::Reduced] {
                let hp = if model == Model::Full {
                    healthy.clone()
                } else {
                    RotorAmbSystem::default_rotor()
                        .unwrap()
                        .plant(model, SPEED)
                        .unwrap()
                };
                let fp = sys.plant(model, SPEED).unwrap();
                assert_eq!(fp.a, hp.a, "{model:?}: A must not change");
                assert_eq!(fp.b_force, hp.b_force);
                assert_eq!(fp.c_disc, hp.c_disc);
                assert_eq!(fp.sensor_offset_m, [0.0; 4]);
                let mut nonzero = 0;
                for col in 0..4 {
                    for r in 0..hp.n_states() {
                        let (x, y) = (fp.b_current[(r, col)], hp.b_current[(r, col)]);
                        if col != a {
                            assert_eq!(x.to_bits(), y.to_bits(), "b_current[{r}, {col}]");
                        } else if f == 0.5 {
                            assert_eq!(x.to_bits(), (0.5 * y).to_bits(), "b_current[{r}, {col}]");
                        } else {
                            assert!(
                                (x - f * y).abs() <= f64::EPSILON * (f * y).abs(),
                                "b_current[{r}, {col}]: {x:e} vs {:e}",
                                f * y
                            );
                        }
                        nonzero += usize::from(col == a && y != 0.0);
                    }
                }
                assert!(nonzero > 0, "the faulty column is not empty");
                for row in 0..4 {
                    for j in 0..hp.n_states() {
                        let (x, y) = (fp.c_sensor[(row, j)], hp.c_sensor[(row, j)]);
                        let want = if row == a { g * y } else { y };
                        assert_eq!(x.to_bits(), want.to_bits(), "c_sensor[{row}, {j}]");
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 3. The probe offset: read at rest, and the static shift it causes.
// ---------------------------------------------------------------------------

#[test]
fn probe_offset_reads_at_rest_and_pulls_the_rotor_by_the_closed_loop_dc_gain() {
    let offset = 2e-5; // 2 % of the air gap
    for axis in Axis::ALL {
        let sys =
            RotorAmbSystem::from_spec(&with_amb_fault(amb_fault(axis, 1.0, 1.0, offset))).unwrap();
        let stepper = sys.plant_stepper(Model::Full).unwrap();
        let mut want = [0.0; 4];
        want[axis.index()] = offset;
        assert_eq!(stepper.sensor_m(), want, "{} at rest", axis.name());
    }

    // The long run: y1 offset (with a probe gain too, so the reference has
    // to carry it), force noise on, no unbalance (its 50 Hz orbit would
    // leak into 1 s batch means and blur the standard error).
    let (axis, gain) = (Axis::Y1, 1.03);
    let mut spec = with_amb_fault(amb_fault(axis, 1.0, gain, offset));
    spec.unbalance.mass_eccentricity_kg_m = [0.0; 4];
    let sys = RotorAmbSystem::from_spec(&spec).unwrap();

    // Reference: the continuous closed loop with the offset as a constant
    // added to that probe's output, entering through the controller's
    // input: x' = A_cl x + [0; B_c e_a] o. Steady state x = -A_cl^-1 b o.
    // (A zero-order-hold sampled loop has the same DC gain: (I - Phi) x =
    // Gamma u is A x = -B u for the exact step.)
    let cl = sys.closed_loop(Model::Full, SPEED).unwrap();
    let (np, n) = (cl.plant.n_states(), cl.n_states());
    let mut b = DVector::zeros(n);
    for i in 0..cl.controller.a.nrows() {
        b[np + i] = cl.controller.b[(i, axis.index())];
    }
    let x_ss = cl.a.clone().lu().solve(&(-b * offset)).unwrap();
    let disc_ref = cl.c_disc() * &x_ss;
    let probe_ref = (cl.c_sensor() * &x_ss)[axis.index()] + offset;
    // Closed form: with only the two bearing forces acting, a free shaft is
    // in static equilibrium only if both vanish, so the shaft is unloaded
    // and moves rigidly. The bearing force is k_z y - km_i i with the
    // current i = kp ks G(0) (g y + o) at DC. At d4 (g = 1, o = 0):
    // k_z y4 = K y4, so y4 = 0. At d1: k_z y1 = K (g y1 + o) with the controller's DC
    // stiffness K = km_i kp ks G(0) (> 0: kp < 0 and G(0) < 0), so
    // y1 = -o / (g - k_z / K): the controller pulls the rotor toward minus
    // the offset (a little beyond, by the negative stiffness; the leaky
    // integrator leaves the probe reading not quite nulled). d2, d3 lie on
    // the straight line: 2/3 and 1/3 of y1.
    let amb = &sys.spec.amb;
    let g0 = sys.transfer_function.eval(Complex::new(0.0, 0.0)).re;
    let k_dc = amb.current_stiffness() * amb.amplifier_gain_a_v * amb.sensor_gain_v_m * g0;
    let y1 = -offset / (gain - amb.displacement_stiffness() / k_dc);
    eprintln!("DC stiffness K = {k_dc:.1} N/m, closed-form y1 = {y1:.6e} m");
    assert!(k_dc > 0.0 && y1 < -0.95 * offset && y1 > -1.05 * offset);
    let row = disc_row(axis);
    for (k, want) in [(0, y1), (1, y1 * 2.0 / 3.0), (2, y1 / 3.0), (3, 0.0)] {
        let e = (disc_ref[k] - want).abs();
        assert!(
            e < 1e-9 * offset,
            "disc {}: {:e} vs {want:e}",
            k + 1,
            disc_ref[k]
        );
    }
    for k in 4..16 {
        assert!(
            disc_ref[k].abs() < 1e-12 * offset,
            "output {k}: {:e}",
            disc_ref[k]
        );
    }
    assert!((probe_ref - (gain * y1 + offset)).abs() < 1e-9 * offset);

    let h = 1e-4;
    let mut lp = sys
        .sampled_loop(Model::Full, Ordering::GaussSeidel, h)
        .unwrap();
    for _ in 0..(2.0 / h) as usize {
        lp.step().unwrap(); // settle: slowest pole -6.6 1/s, e^-13 left
    }
    let (batches, per_batch) = (20, (1.0 / h) as usize);
    let mut means = vec![[0.0; 9]; batches];
    for m in means.iter_mut() {
        for _ in 0..per_batch {
            lp.step().unwrap();
            let d = lp.plant.disc_signals();
            for k in 0..8 {
                m[k] += d[k];
            }
            m[8] += lp.plant.sensor_m()[axis.index()];
        }
        for v in m.iter_mut() {
            *v /= per_batch as f64;
        }
    }
    let stats = |k: usize| {
        let mean = means.iter().map(|m| m[k]).sum::<f64>() / batches as f64;
        let var = means.iter().map(|m| (m[k] - mean).powi(2)).sum::<f64>() / (batches - 1) as f64;
        (mean, (var / batches as f64).sqrt())
    };
    let mut zs = Vec::new();
    for k in 0..9 {
        let (mean, se) = stats(k);
        let want = if k < 8 { disc_ref[k] } else { probe_ref };
        let z = (mean - want) / se;
        zs.push(format!("{z:.2}"));
        let name = if k < 8 {
            format!("disc output {k}")
        } else {
            "y1 probe".into()
        };
        if k == row || k == 3 || k == 8 {
            eprintln!("{name}: mean {mean:.5e} m, reference {want:.5e} m, SE {se:.2e}, z = {z:.2}");
        }
        assert!(
            z.abs() < 4.0,
            "{name}: mean {mean:e}, reference {want:e}, SE {se:e}"
        );
    }
    eprintln!(
        "z-scores, y_d1..y_d4, z_d1..z_d4, y1 probe: {}",
        zs.join(" ")
    );
    let (mean, se) = stats(row);
    // Not a vacuous comparison: the shift is far beyond the noise.
    assert!(mean.abs() > 100.0 * se, "shift {mean:e} vs SE {se:e}");
}

// ---------------------------------------------------------------------------
// 4. Nominal faults are no faults.
// ---------------------------------------------------------------------------

/// Hash of every output of `steps` steps: probe outputs, disc signals,
/// controller currents and states, bit for bit.
fn run_hash(mut lp: SampledLoop, steps: usize) -> u64 {
    let mut hasher = DefaultHasher::new();
    for _ in 0..steps {
        lp.step().unwrap();
        let p = &lp.plant;
        let c = &lp.controller;
        for v in p
            .sensor_m()
            .iter()
            .chain(p.disc_signals().iter())
            .chain(c.currents_a().iter())
            .chain(c.states())
        {
            v.to_bits().hash(&mut hasher);
        }
    }
    hasher.finish()
}

#[test]
fn nominal_amb_fault_is_bit_identical_to_none_and_not_a_true_fault() {
    let h = 1e-4;
    let base = RotorSpec::default();
    let reference = run_hash(
        RotorAmbSystem::from_spec(&base)
            .unwrap()
            .sampled_loop(Model::Full, Ordering::GaussSeidel, h)
            .unwrap(),
        2000,
    );
    for axis in Axis::ALL {
        for offset in [0.0, -0.0] {
            let spec = with_amb_fault(amb_fault(axis, 1.0, 1.0, offset));
            assert!(spec.true_faults().unwrap().is_empty(), "{spec:?}");
            let lp = RotorAmbSystem::from_spec(&spec)
                .unwrap()
                .sampled_loop(Model::Full, Ordering::GaussSeidel, h)
                .unwrap();
            assert_eq!(run_hash(lp, 2000), reference, "{} {offset}", axis.name());
        }
    }
    // The hash does see a fault (else the comparison above proves nothing).
    let drift = with_amb_fault(amb_fault(Axis::Z4, 1.0, 1.0 + 1e-12, 0.0));
    let lp = RotorAmbSystem::from_spec(&drift)
        .unwrap()
        .sampled_loop(Model::Full, Ordering::GaussSeidel, h)
        .unwrap();
    assert_ne!(run_hash(lp, 2000), reference);
    let faults = drift.true_faults().unwrap();
    assert_eq!(faults.len(), 1);
    assert_eq!(faults[0].kind(), FaultKind::Bearing);
    assert_eq!(faults[0].describe(), "bearing z4");
}

#[test]
fn a_healed_shaft_zone_is_no_fault_but_keeps_its_mesh() {
    let case = PaperCase {
        segment: Segment::S2,
        position: FaultPosition::Centre,
    };
    let faulty = case.apply(&RotorSpec::default());
    let healed = case.apply_healthy(&RotorSpec::default());
    assert_eq!(
        healed.fault.as_ref().map(|f| (f.xi_s, f.xi_b)),
        Some((1.0, 1.0))
    );
    assert!(healed.true_faults().unwrap().is_empty());
    let truth = faulty.true_faults().unwrap();
    assert_eq!(truth.len(), 1);
    assert_eq!(truth[0].describe(), "shaft s2 centre");

    let sf = RotorAmbSystem::from_spec(&faulty).unwrap();
    let sh = RotorAmbSystem::from_spec(&healed).unwrap();
    let plain = RotorAmbSystem::default_rotor().unwrap();
    // Same nodes as the faulty rotor (the zone's ends), not the plain mesh's.
    assert_eq!(sh.rotor.node_positions(), sf.rotor.node_positions());
    assert_eq!(sh.rotor.damaged_element(), sf.rotor.damaged_element());
    assert!(sh.rotor.damaged_element().is_some());
    assert_eq!(
        sh.rotor.node_positions().len(),
        plain.rotor.node_positions().len()
    );
    assert_ne!(sh.rotor.node_positions(), plain.rotor.node_positions());
    // Only the zone's stiffness differs: M and G bit-identical, K (and the
    // stiffness-proportional part of C) only on the 8 DOFs of its two nodes.
    assert_eq!(sh.full.m, sf.full.m);
    assert_eq!(sh.full.g, sf.full.g);
    let e = sh.rotor.damaged_element().unwrap();
    let zone_dofs = (4 * e)..(4 * e + 8);
    let mut differs = false;
    for i in 0..sh.full.k.nrows() {
        for j in 0..sh.full.k.ncols() {
            let same = sh.full.k[(i, j)] == sf.full.k[(i, j)];
            if !(zone_dofs.contains(&i) && zone_dofs.contains(&j)) {
                assert!(same, "K[{i}, {j}] outside the zone");
                assert_eq!(sh.full.c[(i, j)], sf.full.c[(i, j)], "C[{i}, {j}]");
            }
            differs |= !same;
        }
    }
    assert!(differs, "the damaged zone must change K");
    // The healed spec is the faulty rotor's healthy twin.
    assert_eq!(sf.rotor.healthy_twin().assemble().k, sh.full.k);
    // And it is the healthy shaft: Timoshenko elements are statically exact
    // for a uniform beam, so the stiffness condensed onto the 16 disc DOFs
    // does not depend on where the nodes between the discs are.
    let condensed = |s: &RotorAmbSystem| {
        let masters: Vec<usize> = s
            .rotor
            .disc_nodes()
            .iter()
            .flat_map(|&n| (0..4).map(move |k| 4 * n + k))
            .collect();
        Mechanical::condense_stiffness(&s.full.k, &masters).unwrap()
    };
    let (kh, kp, kf) = (condensed(&sh), condensed(&plain), condensed(&sf));
    let e = (&kh - &kp).norm() / kp.norm();
    let d = (&kf - &kp).norm() / kp.norm();
    eprintln!("condensed disc stiffness: healed vs plain mesh {e:.1e}, faulty vs plain {d:.1e}");
    assert!(e < 1e-9, "healed zone vs plain shaft: {e:e}");
    assert!(
        d > 1e-4,
        "the damage must show in the condensed stiffness: {d:e}"
    );
}

// ---------------------------------------------------------------------------
// 5. Small bearing faults: stability and the margins they predict.
// ---------------------------------------------------------------------------

#[test]
fn small_bearing_faults_stay_stable_and_shift_the_gain_margins_as_predicted() {
    let faults = [
        (0.9, 1.0),
        (1.0, 1.05),
        (1.0, 0.95),
        (0.9, 1.05),
        (0.9, 0.95),
    ];
    let top = 1.5 * SPEED;
    let mut worst_abscissa = f64::NEG_INFINITY;
    for axis in Axis::ALL {
        for (f, g) in faults {
            let sys =
                RotorAmbSystem::from_spec(&with_amb_fault(amb_fault(axis, f, g, 0.0))).unwrap();
            for k in 0..=10 {
                let speed = top * k as f64 / 10.0;
                let abscissa = sys
                    .closed_loop(Model::Full, speed)
                    .unwrap()
                    .spectral_abscissa()
                    .unwrap();
                worst_abscissa = worst_abscissa.max(abscissa);
                assert!(
                    abscissa < -1.0,
                    "{} f = {f} g = {g} at {speed} rad/s: abscissa {abscissa}",
                    axis.name()
                );
            }
        }
    }
    eprintln!("largest spectral abscissa over faults and speeds: {worst_abscissa:.3} 1/s");

    // The faulty axis' own margins, read through `RotorAmbSystem::margins`
    // (all four axes) for one fault per axis and through `axis_margins` on
    // that axis' loop for the others (the same reading, less work).
    let w = log_grid(1.0, 2e5, 3000);
    let healthy = RotorAmbSystem::default_rotor()
        .unwrap()
        .margins(Model::Full, SPEED, &w)
        .unwrap();
    let mut worst = 0.0f64;
    for axis in Axis::ALL {
        let a = axis.index();
        let (h_up, h_down) = (
            healthy[a].margins.gain_margin_up_db,
            healthy[a].margins.gain_margin_down_db,
        );
        assert!(
            h_up.is_finite() && h_down.is_finite(),
            "{:?}",
            healthy[a].margins
        );
        for (k, (f, g)) in faults.into_iter().enumerate() {
            let sys =
                RotorAmbSystem::from_spec(&with_amb_fault(amb_fault(axis, f, g, 0.0))).unwrap();
            let m = if k == a {
                sys.margins(Model::Full, SPEED, &w).unwrap()[a].margins
            } else {
                let plant = sys.plant(Model::Full, SPEED).unwrap();
                axis_margins(
                    AXES[a],
                    &w,
                    &loop_response(&plant, &sys.controller(), a, &w),
                )
            };
            let shift = -20.0 * (g * f).log10();
            let (e_up, e_down) = (
                m.gain_margin_up_db - (h_up + shift),
                m.gain_margin_down_db - (h_down - shift),
            );
            worst = worst.max(e_up.abs()).max(e_down.abs());
            // Exact on a common grid (the crossings' interpolation is
            // invariant under a real positive scaling): far below 0.05 dB.
            assert!(
                e_up.abs() < 1e-6 && e_down.abs() < 1e-6,
                "{} f = {f} g = {g}: up {} vs {} + {shift}, down {} vs {} - {shift}",
                axis.name(),
                m.gain_margin_up_db,
                h_up,
                m.gain_margin_down_db,
                h_down
            );
            if (f, g) == (0.9, 1.05) && axis == Axis::Y1 {
                eprintln!(
                    "y1 f = 0.9 g = 1.05: GM up {h_up:.3} -> {:.3} dB, down {h_down:.3} -> {:.3} dB (shift {shift:.4} dB)",
                    m.gain_margin_up_db, m.gain_margin_down_db
                );
            }
        }
    }
    eprintln!("gain margins vs the predicted shift: worst error {worst:.2e} dB");

    // The faulty axis' margins are real margins of the faulty loop: its
    // controller row scaled just inside / outside them is stable / not.
    let sys =
        RotorAmbSystem::from_spec(&with_amb_fault(amb_fault(Axis::Z1, 0.9, 1.05, 0.0))).unwrap();
    let plant = sys.plant(Model::Full, SPEED).unwrap();
    let a = Axis::Z1.index();
    let m = axis_margins(
        AXES[a],
        &w,
        &loop_response(&plant, &sys.controller(), a, &w),
    );
    let up = 10f64.powf(m.gain_margin_up_db / 20.0);
    let down = 10f64.powf(-m.gain_margin_down_db / 20.0);
    for (scale, stable) in [
        (up * 0.98, true),
        (up * 1.02, false),
        (down * 1.02, true),
        (down * 0.98, false),
    ] {
        let mut ctrl = sys.controller();
        let mut row = ctrl.c.row_mut(a);
        row *= scale;
        let abscissa = ClosedLoop::new(plant.clone(), ctrl)
            .spectral_abscissa()
            .unwrap();
        assert_eq!(abscissa < 0.0, stable, "scale {scale}: abscissa {abscissa}");
    }
}

// ---------------------------------------------------------------------------
// 6. Validation.
// ---------------------------------------------------------------------------

fn invalid_message(spec: &RotorSpec) -> String {
    match spec.validate() {
        Err(e @ RotorError::InvalidParameter { .. }) => e.to_string(),
        other => panic!(
            "{:?}: expected an invalid parameter, got {other:?}",
            spec.amb_fault
        ),
    }
}

#[test]
fn amb_fault_values_out_of_range_are_refused_naming_field_and_value() {
    for field in ["force_factor", "sensor_gain"] {
        let set = |v: f64| {
            let mut a = amb_fault(Axis::Y4, 1.0, 1.0, 0.0);
            if field == "force_factor" {
                a.force_factor = v;
            } else {
                a.sensor_gain = v;
            }
            with_amb_fault(a)
        };
        for v in [0.0, -0.5, f64::NAN, 10.5, f64::INFINITY, -1e-300] {
            let e = invalid_message(&set(v));
            let want = format!("`amb_fault.{field}` = {v}");
            assert!(e.contains(&want), "{e} (wanted {want})");
        }
        for v in [10.0, 1e-3, 0.9, 1.05] {
            set(v).validate().unwrap();
        }
        // The file path too, and the system builder (what the FMU calls).
        let text = format!("[amb_fault]\naxis = \"z1\"\n{field} = 0\n");
        let e = RotorSpec::from_toml_str(&text, "r.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("`amb_fault.{field}` = 0")), "{e}");
        let e = RotorAmbSystem::from_spec(&set(-2.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("`amb_fault.{field}` = -2")), "{e}");
    }
    let gap = RotorSpec::default().amb.air_gap_m;
    for v in [gap, -gap, 2.0 * gap, f64::NAN, f64::NEG_INFINITY] {
        let e = invalid_message(&with_amb_fault(amb_fault(Axis::Z4, 1.0, 1.0, v)));
        assert!(
            e.contains(&format!("`amb_fault.sensor_offset_m` = {v}")),
            "{e}"
        );
    }
    with_amb_fault(amb_fault(Axis::Z4, 1.0, 1.0, 0.999 * gap))
        .validate()
        .unwrap();
    // The bound is this rotor's air gap, not a constant.
    let mut wide = with_amb_fault(amb_fault(Axis::Z4, 1.0, 1.0, 1.5 * gap));
    assert!(wide.validate().is_err());
    wide.amb.air_gap_m = 2.0 * gap;
    wide.validate().unwrap();
}

#[test]
fn unknown_axis_or_key_in_the_rotor_file_is_refused_at_its_line_and_column() {
    // Line 4 holds the axis; its value starts at column 8 (after `axis = `).
    let text = "# a rotor with a faulty probe\n\n[amb_fault]\naxis = \"q2\"\nsensor_gain = 1.05\n";
    let e = RotorSpec::from_toml_str(text, "faulty.toml").unwrap_err();
    let RotorError::File { path, message } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(path, "faulty.toml");
    assert!(message.starts_with("line 4, column 8: "), "{message}");
    assert!(
        message.contains("q2") && message.contains("`z4`"),
        "{message}"
    );
    let text = "[amb_fault]\naxis = \"y4\"\nforce_factor = 0.9\ngain = 1.05\n";
    let e = RotorSpec::from_toml_str(text, "faulty.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("line 4, column 1: ") && e.contains("`gain`"),
        "{e}"
    );
    // And the same file with a real axis is accepted as written.
    let text = "[amb_fault]\naxis = \"y4\"\nforce_factor = 0.9\n";
    let spec = RotorSpec::from_toml_str(text, "faulty.toml").unwrap();
    assert_eq!(spec.amb_fault, Some(amb_fault(Axis::Y4, 0.9, 1.0, 0.0)));
}

// ---------------------------------------------------------------------------
// 7. The shaft fault's truth.
// ---------------------------------------------------------------------------

/// The paper place whose zone centre is nearest to `centre`, computed from
/// the definitions (near-left starts at the left disc, centre is centred,
/// near-right ends at the right disc); ties to the first in the order
/// near-left, centre, near-right (the documented rule).
fn nearest_by_hand(l: f64, r: f64, length: f64, centre: f64) -> FaultPosition {
    let centres = [l + 0.5 * length, 0.5 * (l + r), r - 0.5 * length];
    let mut best = 0;
    for k in 1..3 {
        if (centres[k] - centre).abs() < (centres[best] - centre).abs() {
            best = k;
        }
    }
    FaultPosition::ALL[best]
}

#[test]
fn a_zone_placed_by_its_start_reports_its_segment_and_nearest_paper_place() {
    let mut spec = RotorSpec::default();
    spec.shaft.elements_per_segment = [3, 3, 3];
    let length = 0.02;
    use FaultPosition::*;
    for seg in Segment::ALL {
        let (l, r) = (
            spec.discs[seg.index()].position_m,
            spec.discs[seg.index() + 1].position_m,
        );
        // Near the left disc, at the segment's centre, near the right disc,
        // each clear of the discs; then two that end closer than SLIVER x the
        // shaft length to a disc, which the mesher moves against it (length kept) so that
        // no sliver element appears: their truth is the moved zone.
        let gap = SLIVER * spec.shaft.length_m; // 1.1 mm
        for (start, moved_to, expected) in [
            (l + 0.006, None, NearLeft),
            (l + 0.065, None, Centre),
            (r - 0.026, None, NearRight),
            (l + 0.8 * gap, Some(l), NearLeft),
            (r - length - 0.8 * gap, Some(r - length), NearRight),
        ] {
            spec.fault = Some(ShaftFault::at_start(start, length, 0.8));
            let t = spec.fault.as_ref().unwrap().truth(&spec).unwrap();
            let a = moved_to.unwrap_or(start);
            assert_eq!(nearest_by_hand(l, r, length, a + 0.5 * length), expected);
            assert_eq!(t.segment, Some(seg), "start {start}");
            assert_eq!(t.position, Some(expected), "start {start}");
            assert_eq!(t.placed_by, "start");
            assert!((t.start_m - a).abs() < 1e-15, "start {start}: {t:?}");
            assert_eq!(t.length_m, length);
            assert!((t.centre_m - (a + 0.5 * length)).abs() < 1e-15, "{t:?}");
            assert_eq!((t.xi_s, t.xi_b), (0.8, 0.8));
            // The truth, as a rotor-file fault, is the same zone again.
            let again = t.fault();
            assert_eq!(again.start_m, Some(t.start_m));
            assert_eq!(again.zone(&spec), spec.fault.as_ref().unwrap().zone(&spec));
            if moved_to.is_none() {
                assert_eq!(again, *spec.fault.as_ref().unwrap(), "truth -> fault");
            }
            let tf = spec.true_faults().unwrap();
            assert_eq!(tf, vec![TrueFault::Shaft(t.clone())]);
        }
    }

    // Exact ties on a rotor whose stations are dyadic (every sum below is
    // exact in binary): discs at 0, 1/4, 1/2, 3/4 m, zone 1/16 m. In a
    // segment [l, l + 1/4] the paper centres are l + 1/32, l + 1/8 and
    // l + 7/32; starts halfway between two of them tie.
    let mut dy = RotorSpec::default();
    dy.shaft.length_m = 0.75;
    for (d, x) in dy.discs.iter_mut().zip([0.0, 0.25, 0.5, 0.75]) {
        d.position_m = x;
    }
    dy.shaft.elements_per_segment = [3, 3, 3];
    let length = 0.0625;
    for seg in Segment::ALL {
        let l = 0.25 * seg.index() as f64;
        let r = l + 0.25;
        let tie_left = l + 0.5 * (0.03125 + 0.125) - 0.5 * length; // l + 3/64
        let tie_right = l + 0.5 * (0.125 + 0.21875) - 0.5 * length; // l + 9/64
        for (start, expected) in [
            (tie_left, NearLeft),
            (tie_left + 1e-6, Centre),
            (tie_right, Centre),
            (tie_right + 1e-6, NearRight),
        ] {
            dy.fault = Some(ShaftFault::at_start(start, length, 0.7));
            let t = dy.fault.as_ref().unwrap().truth(&dy).unwrap();
            assert_eq!(
                nearest_by_hand(l, r, length, start + 0.5 * length),
                expected
            );
            assert_eq!(
                (t.segment, t.position),
                (Some(seg), Some(expected)),
                "start {start}"
            );
            assert_eq!(t.centre_m, start + 0.5 * length, "{t:?}");
        }
    }
}

#[test]
fn paper_placements_report_their_own_place() {
    for case in PaperCase::all() {
        let spec = case.apply(&RotorSpec::default());
        let t = spec.fault.as_ref().unwrap().truth(&spec).unwrap();
        let (l, r) = (
            spec.discs[case.segment.index()].position_m,
            spec.discs[case.segment.index() + 1].position_m,
        );
        let start = match case.position {
            FaultPosition::NearLeft => l,
            FaultPosition::Centre => 0.5 * (l + r) - 0.01,
            FaultPosition::NearRight => r - 0.02,
        };
        assert_eq!(t.placed_by, "paper", "{case}");
        assert_eq!(
            (t.segment, t.position),
            (Some(case.segment), Some(case.position))
        );
        assert!((t.start_m - start).abs() < 1e-15, "{case}: {t:?}");
        assert!(
            (t.centre_m - (t.start_m + 0.01)).abs() < 1e-15,
            "{case}: {t:?}"
        );
        assert_eq!((t.length_m, t.xi_s, t.xi_b), (0.02, 0.7, 0.7));
        assert_eq!(t.fault(), case.fault(), "{case}: truth -> fault");
        assert_eq!(
            TrueFault::Shaft(t).describe(),
            format!("shaft {} {}", case.segment.name(), case.position.name())
        );
    }
}

#[test]
fn a_zone_on_an_overhang_has_no_segment() {
    // Right overhang: the shaft runs 0.1 m past d4.
    let mut right = RotorSpec::default();
    right.shaft.length_m = 0.55;
    right.shaft.elements_per_overhang = 3;
    right.fault = Some(ShaftFault::at_start(0.48, 0.02, 0.7));
    // Left overhang: every disc 0.05 m further right on a 0.5 m shaft.
    let mut left = RotorSpec::default();
    left.shaft.length_m = 0.5;
    left.shaft.elements_per_overhang = 3;
    for d in &mut left.discs {
        d.position_m += 0.05;
    }
    left.fault = Some(ShaftFault::at_start(0.01, 0.02, 0.7));
    for (spec, start) in [(right, 0.48), (left, 0.01)] {
        spec.validate().unwrap();
        let tf = spec.true_faults().unwrap();
        assert_eq!(tf.len(), 1);
        let t = tf[0].shaft().unwrap();
        assert_eq!((t.segment, t.position), (None, None), "{t:?}");
        assert_eq!(t.placed_by, "start");
        assert!((t.centre_m - (start + 0.01)).abs() < 1e-15);
        assert_eq!(tf[0].describe(), "shaft overhang -");
        // The mesh put the zone where the truth says.
        let sys = RotorAmbSystem::without_loop_check(&spec).unwrap();
        let (a, b) = sys.rotor.damage_zone().unwrap();
        assert!((a - start).abs() < 1e-15 && (b - start - 0.02).abs() < 1e-15);
    }
}

// ---------------------------------------------------------------------------
// 8. The flat FMU parameters.
// ---------------------------------------------------------------------------

fn round_trip(spec: &RotorSpec) -> RotorSpec {
    let map = PlantParameters::from_spec(spec).to_json();
    PlantParameters::from_json(&map)
        .unwrap()
        .rotor_spec()
        .unwrap()
}

/// The same through JSON text, as a run's sidecar stores it.
fn round_trip_text(spec: &RotorSpec) -> RotorSpec {
    let text = serde_json::to_string(&PlantParameters::from_spec(spec).to_json()).unwrap();
    let map: Map<String, Value> = serde_json::from_str(&text).unwrap();
    PlantParameters::from_json(&map)
        .unwrap()
        .rotor_spec()
        .unwrap()
}

#[test]
fn flat_parameters_give_back_the_rotor_file_faults_included() {
    let base = RotorSpec::default();
    let mut specs: Vec<(String, RotorSpec)> = PaperCase::all()
        .iter()
        .map(|c| (c.to_string(), c.apply(&base)))
        .collect();
    for (start, xi_s, xi_b) in [(0.05, 0.8, 0.6), (0.2, 0.5, 1.0), (0.41, 0.95, 0.9)] {
        let mut s = base.clone();
        s.shaft.elements_per_segment = [3, 3, 3];
        s.fault = Some(ShaftFault {
            xi_s,
            xi_b,
            ..ShaftFault::at_start(start, 0.03, 1.0)
        });
        specs.push((format!("start {start}"), s));
    }
    specs.push((
        "amb z4".into(),
        with_amb_fault(amb_fault(Axis::Z4, 0.9, 1.05, 1e-5)),
    ));
    specs.push((
        "amb y1 offset".into(),
        with_amb_fault(amb_fault(Axis::Y1, 1.0, 1.0, -2.5e-5)),
    ));
    let mut discs = base.clone();
    discs.discs[1].mass_kg = 0.1;
    discs.discs[2].mass_kg = 0.123;
    discs.discs[3].diametral_inertia_kg_m2 = 4.2e-5;
    specs.push(("disc masses".into(), discs));
    let mut speed = base.clone();
    speed.operation.speed_rad_s = 211.5;
    specs.push(("speed".into(), speed));
    let mut all = PaperCase::all()[7].apply(&base);
    all.amb_fault = Some(amb_fault(Axis::Y4, 0.85, 0.97, 3e-6));
    all.noise.seed = 0xdead_beef_cafe;
    all.noise.disc_noise_m2_s = 1e-14;
    all.unbalance.phase_rad = [0.0, 1.0, -2.0, 0.5];
    specs.push(("shaft + amb + noise".into(), all));
    for (name, spec) in &specs {
        spec.validate().unwrap();
        assert_eq!(&round_trip(spec), spec, "{name}");
        assert_eq!(&round_trip_text(spec), spec, "{name} through JSON text");
    }
    // A non-trivial check: the encoding carries the faults as flat numbers.
    let p = PlantParameters::from_spec(&specs[9].1).to_json();
    assert_eq!(p["fault_segment"], json!(1));
    assert_eq!(p["fault_position"], json!(0));
    assert_eq!(p["fault_start_m"], json!(0.05));
    let p = PlantParameters::from_spec(&specs[12].1).to_json();
    assert_eq!(p["amb_fault_axis"], json!(4));
    assert_eq!(p["amb_fault_sensor_offset_m"], json!(1e-5));
}

#[test]
fn a_wrong_type_or_range_in_the_flat_parameters_is_refused_naming_it() {
    let good = PlantParameters::from_spec(&RotorSpec::default()).to_json();
    for (name, value, why) in [
        ("d2_mass_kg", json!("heavy"), "type"),
        ("fault_segment", json!(1.5), "type"),
        ("fault_segment", json!(true), "type"),
        ("noise_seed", json!(-1), "type"),
        ("amb_fault_axis", json!(2.0), "type"),
        ("fault_xi_s", json!(1.5), "range"),
        ("fault_segment", json!(4), "range"),
        ("amb_fault_axis", json!(5), "range"),
        ("amb_fault_axis", json!(-1), "range"),
        ("shaft_length_m", json!(-0.45), "range"),
        ("amb_fault_force_factor", json!(11.0), "range"),
        ("amb_fault_sensor_gain", json!(-0.1), "range"),
        ("shaft_elements_s2", json!(0), "range"),
    ] {
        let mut map = good.clone();
        map.insert(name.into(), value.clone());
        let e = PlantParameters::from_json(&map).unwrap_err().to_string();
        let reason = if why == "type" {
            "is not a number of the parameter's type"
        } else {
            "is outside the parameter's range"
        };
        assert!(
            e.contains(&format!("`{name}` = {value}")) && e.contains(reason),
            "{name} = {value}: {e}"
        );
    }
    // Missing parameters keep their defaults; unknown names are ignored.
    let mut map = Map::new();
    map.insert("speed_rad_s".into(), json!(100.0));
    map.insert("not_a_parameter".into(), json!("x"));
    let spec = PlantParameters::from_json(&map)
        .unwrap()
        .rotor_spec()
        .unwrap();
    let mut want = RotorSpec::default();
    want.operation.speed_rad_s = 100.0;
    assert_eq!(spec, want);
}

/// Library bug (params.rs, `shaft_inner_diameter_m` setter): a rotor whose
/// section is given as `area_m2` + `second_moment_m4` (Table 1's form)
/// comes back with `inner_diameter_m = Some(0.0)` and is then refused by
/// validation ("give either diameters or area_m2 + second_moment_m4").
#[test]
fn an_area_and_moment_section_survives_the_flat_parameters() {
    let mut spec = RotorSpec::default();
    spec.shaft.section = rotor_core::spec::SectionSpec {
        area_m2: Some(1.57e-5),
        second_moment_m4: Some(5.10e-11),
        ..Default::default()
    };
    spec.validate().unwrap();
    let back = round_trip(&spec);
    back.validate().unwrap();
    assert_eq!(back, spec);
}

// ---------------------------------------------------------------------------
// 9. Disc measurement noise.
// ---------------------------------------------------------------------------

#[test]
fn disc_measurement_noise_is_white_outside_the_loop_and_from_its_own_stream() {
    let h = 1e-4;
    let n = 40_000;
    let (iy, iv) = (1e-14, 1e-10); // m^2 s and m^2/s: std 1e-5 m, 1e-3 m/s at h
    let clean_spec = RotorSpec::default();
    let mut noisy_spec = clean_spec.clone();
    noisy_spec.noise.disc_noise_m2_s = iy;
    noisy_spec.noise.disc_velocity_noise_m2_per_s = iv;
    let make = |s: &RotorSpec| {
        RotorAmbSystem::from_spec(s)
            .unwrap()
            .sampled_loop(Model::Full, Ordering::GaussSeidel, h)
            .unwrap()
    };
    let (mut clean, mut noisy) = (make(&clean_spec), make(&noisy_spec));
    let mut diff = vec![[0.0f64; 16]; n];
    for d in diff.iter_mut() {
        clean.step().unwrap();
        noisy.step().unwrap();
        let (a, b) = (clean.plant.sensor_m(), noisy.plant.sensor_m());
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        let (a, b) = (clean.controller.states(), noisy.controller.states());
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_eq!(clean.plant.state().x, noisy.plant.state().x);
        let (a, b) = (clean.plant.disc_signals(), noisy.plant.disc_signals());
        for k in 0..16 {
            d[k] = b[k] - a[k];
        }
    }
    let nf = n as f64;
    let mut worst_var_z = 0.0f64;
    let mut worst_lag = 0.0f64;
    let mut ratios = Vec::new();
    for k in 0..16 {
        let want = if k < 8 { iy / h } else { iv / h };
        let mean = diff.iter().map(|d| d[k]).sum::<f64>() / nf;
        let var = diff.iter().map(|d| (d[k] - mean).powi(2)).sum::<f64>() / (nf - 1.0);
        let z_mean = mean / (var / nf).sqrt();
        let z_var = (var / want - 1.0) / (2.0 / nf).sqrt();
        let lag1 = diff
            .windows(2)
            .map(|w| (w[0][k] - mean) * (w[1][k] - mean))
            .sum::<f64>()
            / ((nf - 1.0) * var);
        assert!(
            z_mean.abs() < 4.0,
            "channel {k}: mean {mean:e} (z = {z_mean})"
        );
        assert!(
            z_var.abs() < 4.0,
            "channel {k}: variance {var:e} vs {want:e} (z = {z_var})"
        );
        assert!(
            lag1.abs() < 4.0 / nf.sqrt(),
            "channel {k}: lag-1 correlation {lag1}"
        );
        worst_var_z = worst_var_z.max(z_var.abs());
        worst_lag = worst_lag.max(lag1.abs() * nf.sqrt());
        ratios.push(var / want);
    }
    let mut worst_cross = 0.0f64;
    let sd: Vec<f64> = (0..16)
        .map(|k| (diff.iter().map(|d| d[k] * d[k]).sum::<f64>() / nf).sqrt())
        .collect();
    for i in 0..16 {
        for j in 0..i {
            let r = diff.iter().map(|d| d[i] * d[j]).sum::<f64>() / (nf * sd[i] * sd[j]);
            worst_cross = worst_cross.max(r.abs() * nf.sqrt());
            assert!(
                r.abs() < 4.0 / nf.sqrt(),
                "channels {i}, {j}: correlation {r}"
            );
        }
    }
    let (lo, hi) = ratios
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, u), &r| (l.min(r), u.max(r)));
    eprintln!(
        "disc noise, N = {n}: variance / (I/h) in [{lo:.4}, {hi:.4}], worst |z| {worst_var_z:.2}; \
         worst lag-1 |r| sqrt(N) {worst_lag:.2}; worst cross |r| sqrt(N) {worst_cross:.2}"
    );
}
