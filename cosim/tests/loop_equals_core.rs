//! The closed loop through the FMUs (FMI 2 and FMI 3, Gauss-Seidel and
//! Jacobi, with a fault, unbalance, force and sensor noise) equals
//! `rotor_core`'s `SampledLoop` with the same seed, step and ordering, also
//! with the controller's test signal on.
//! Needs the real FMUs: `cargo xtask fmu`.

mod common;

use rotor_core::excitation::{ExcitationKind, ExcitationSpec};
use rotor_core::fault::{FaultPosition, ShaftFault};
use rotor_core::spec::Segment;
use rotor_core::stepper::{Ordering, SampledLoop};
use rotor_core::{Model, RotorAmbSystem, RotorSpec};

const AXES: [&str; 4] = ["y1", "y4", "z1", "z4"];

/// The test signal of a run: none, the generator on y4, or on y4 and z1 at once.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Test {
    Quiet,
    Y4,
    Y4Z1,
}

impl Test {
    /// Axes whose injected current is recorded.
    fn axes(self) -> &'static [usize] {
        match self {
            Test::Quiet => &[],
            Test::Y4 => &[1],
            Test::Y4Z1 => &[1, 2],
        }
    }
}

fn columns(test: Test) -> Vec<String> {
    let mut c = Vec::new();
    for q in ["y", "z", "vy", "vz"] {
        for d in 1..=4 {
            c.push(format!("d{d}_{q}"));
        }
    }
    c.extend(AXES.iter().map(|a| format!("bearing_{a}")));
    c.extend(AXES.iter().map(|a| format!("current_{a}")));
    for a in AXES {
        for k in 1..=6 {
            c.push(format!("controller.x_{a}_{k}"));
        }
    }
    c.extend(
        test.axes()
            .iter()
            .map(|&a| format!("controller.injected_{}", AXES[a])),
    );
    c
}

/// The reference's values in the order of `columns()`.
fn reference_row(l: &SampledLoop, test: Test) -> Vec<f64> {
    let mut r = l.plant.disc_signals().to_vec();
    r.extend(l.plant.sensor_m());
    r.extend(l.currents_a());
    r.extend_from_slice(l.controller.states());
    r.extend(test.axes().iter().map(|&a| l.injected_a()[a]));
    r
}

/// The test signal of [`check`]'s excited runs, as the scenario states it.
fn excitation(test: Test) -> ExcitationSpec {
    ExcitationSpec {
        kind: ExcitationKind::Multisine,
        axis: 1,
        axes: if test == Test::Y4Z1 { 0b0110 } else { 0 },
        amplitude_a: 0.05,
        f_min_hz: 10.0,
        f_max_hz: 1000.0,
        period_s: 0.01,
        lines: 200,
        seed: 7,
    }
}

const EXCITATION: &str = "excitation = { axis = \"y4\", kind = \"multisine\", amplitude_a = 0.05, band_hz = [10.0, 1000.0], period_s = 0.01 }\n";
const EXCITATION_Y4Z1: &str = "excitation = { axes = [\"z1\", \"y4\"], kind = \"multisine\", amplitude_a = 0.05, band_hz = [10.0, 1000.0], period_s = 0.01 }\n";

fn spec() -> RotorSpec {
    let mut s = RotorSpec::default();
    s.noise.seed = 7;
    s.noise.sensor_noise_m2_s = 1e-14;
    s.shaft.elements_per_segment = [3, 1, 1];
    s.fault = Some(ShaftFault {
        segment: Some(Segment::S1),
        position: Some(FaultPosition::NearLeft),
        start_m: None,
        length_m: 0.02,
        xi_s: 0.7,
        xi_b: 0.7,
    });
    s
}

fn check(version: u8, ordering: &str, core_ordering: Ordering, test: Test) {
    let h = 1e-4;
    let steps = 600;
    let dir = common::scratch(&format!("core-fmi{version}-{ordering}-{test:?}"));
    let record: Vec<String> = columns(test).iter().map(|c| format!("{c:?}")).collect();
    let body = format!(
        "name = \"eq\"\n{}duration_s = {}\nstep_s = {h:?}\nseed = 7\nordering = \"{ordering}\"\nformat = \"csv\"\nrecord = [{}]\n[plant]\nsensor_noise_m2_s = 1e-14\nshaft_elements_s1 = 3\nshaft_elements_s2 = 1\nfault_segment = 1\nfault_position = 1\nfault_xi_s = 0.7\nfault_xi_b = 0.7\nfault_length_m = 0.02\n",
        match test {
            Test::Quiet => "",
            Test::Y4 => EXCITATION,
            Test::Y4Z1 => EXCITATION_Y4Z1,
        },
        steps as f64 * h,
        record.join(", ")
    );
    let file = dir.join("eq.toml");
    std::fs::write(&file, common::with_fmus(version, &body)).unwrap();
    let out = common::cosim(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let (header, rows) = common::read_csv(&dir.join("eq.csv"));
    assert_eq!(header, columns(test));
    assert_eq!(rows.len(), steps + 1);

    let sys = RotorAmbSystem::from_spec(&spec()).unwrap();
    let mut reference = sys.sampled_loop(Model::Full, core_ordering, h).unwrap();
    if test != Test::Quiet {
        reference = reference.with_excitation(excitation(test).generator(0.307).unwrap());
    }
    let scale: Vec<f64> = (0..header.len())
        .map(|j| rows.iter().map(|r| r[j + 1].abs()).fold(0.0, f64::max))
        .collect();
    let mut identical = 0usize;
    for (k, row) in rows.iter().enumerate() {
        if k > 0 {
            reference.step().unwrap();
        }
        assert_eq!(row[0], reference.time(), "time at step {k}");
        for (j, want) in reference_row(&reference, test).into_iter().enumerate() {
            let got = row[j + 1];
            identical += usize::from(got == want);
            let tol = 1e-12 * scale[j].max(f64::MIN_POSITIVE);
            assert!(
                (got - want).abs() <= tol,
                "fmi{version} {ordering}: {} at step {k}: cosim {got:e}, rotor_core {want:e}",
                header[j]
            );
        }
    }
    let total = rows.len() * header.len();
    eprintln!("fmi{version} {ordering}: {identical} of {total} values bit-identical");
}

#[test]
fn fmi2_gauss_seidel_equals_sampled_loop() {
    check(2, "gauss-seidel", Ordering::GaussSeidel, Test::Quiet);
}

#[test]
fn fmi2_gauss_seidel_with_a_test_signal_equals_sampled_loop() {
    check(2, "gauss-seidel", Ordering::GaussSeidel, Test::Y4);
}

#[test]
fn fmi3_jacobi_with_a_test_signal_equals_sampled_loop() {
    check(3, "jacobi", Ordering::Jacobi, Test::Y4);
}

#[test]
fn fmi2_jacobi_with_a_test_on_two_axes_equals_sampled_loop() {
    check(2, "jacobi", Ordering::Jacobi, Test::Y4Z1);
}

#[test]
fn fmi2_jacobi_equals_sampled_loop() {
    check(2, "jacobi", Ordering::Jacobi, Test::Quiet);
}

#[test]
fn fmi3_gauss_seidel_equals_sampled_loop() {
    check(3, "gauss-seidel", Ordering::GaussSeidel, Test::Quiet);
}

#[test]
fn fmi3_jacobi_equals_sampled_loop() {
    check(3, "jacobi", Ordering::Jacobi, Test::Quiet);
}
