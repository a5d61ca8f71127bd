//! The FRF fit's arithmetic on noise-free model responses: a change made by
//! a known fault is found at its place and severity, no change is no
//! detection, and mismatched tests are refused. (Diagnosis on plants unlike
//! the model: bench/frf_location_study.py.)

use diagnose::frf_locate::{baseline, default_outputs, fit, FrfBank, FrfSet};
use diagnose::signature::{faulty_rotor, shaft_grid, Component, Suspect};
use nalgebra::{Complex, DMatrix};
use rotor_core::fault::Axis;
use rotor_core::spec::Segment;
use rotor_core::stepper::Ordering;
use rotor_core::RotorSpec;

fn set(name: &str, bank: &FrfBank, rotor: &RotorSpec) -> FrfSet {
    let flat = bank.response(rotor).unwrap();
    let n = bank.freq_hz.len();
    let h: Vec<Vec<Complex<f64>>> = flat.chunks(n).map(<[_]>::to_vec).collect();
    // A measurement with 1 % relative standard deviation per value, the
    // outputs' errors independent.
    let cov = (0..n)
        .map(|k| {
            DMatrix::from_fn(h.len(), h.len(), |a, b| {
                Complex::new(
                    if a == b {
                        1e-4 * h[a][k].norm_sqr()
                    } else {
                        0.0
                    },
                    0.0,
                )
            })
        })
        .collect();
    FrfSet {
        run: name.into(),
        line_axis: bank.line_axis.clone(),
        outputs: bank.outputs.clone(),
        freq_hz: bank.freq_hz.clone(),
        h,
        cov,
    }
}

fn bank() -> FrfBank {
    bank_of(&[0])
}

/// A bank of 30 lines dealt to `axes` in turn, as the generator deals them.
fn bank_of(axes: &[usize]) -> FrfBank {
    let freq_hz: Vec<f64> = (0..30)
        .map(|k| 20.0 * 50f64.powf(k as f64 / 29.0))
        .collect();
    let template = FrfSet {
        run: "template".into(),
        line_axis: (0..30).map(|k| axes[k % axes.len()]).collect(),
        outputs: default_outputs(axes),
        freq_hz,
        h: Vec::new(),
        cov: Vec::new(),
    };
    FrfBank::build(
        &RotorSpec::default(),
        &template,
        Ordering::GaussSeidel,
        1e-4,
    )
    .unwrap()
}

/// The fit of `zone` at severity `xi` against the healthy rotor meshed as
/// the zone's (against the unrefined mesh the zone's extra nodes alone move
/// the estimate: 0.855 for 0.85).
fn fit_zone(bank: &FrfBank, zone: &Suspect, xi: f64) -> diagnose::frf_locate::FrfFit {
    let zone_mesh = set(
        "base",
        bank,
        &faulty_rotor(&bank.rotor, zone, Some(1.0), None),
    );
    let base = baseline(&[zone_mesh]).unwrap();
    let test = set("s2", bank, &faulty_rotor(&bank.rotor, zone, Some(xi), None));
    fit(bank, &base, &test).unwrap()
}

/// A zone between two of the grid's candidates is placed between them, at
/// its own centre, not at the nearer candidate; its severity found there.
#[test]
fn a_zone_between_the_candidates_is_placed_at_its_centre() {
    let bank = bank();
    let grid = shaft_grid(&bank.rotor, Segment::S2);
    let step = grid[1] - grid[0];
    let true_centre = grid[4] + 0.4 * step;
    let zone = Suspect::Shaft {
        segment: Segment::S2,
        centre_m: true_centre,
    };
    let f = fit_zone(&bank, &zone, 0.9);
    assert!(f.detected, "{f:?}");
    let Suspect::Shaft { segment, centre_m } = f.suspect else {
        panic!("{f:?}");
    };
    assert_eq!(segment, Segment::S2);
    assert_eq!(f.grid_centre_m, Some(grid[4]), "{f:?}");
    assert!(
        (centre_m - true_centre).abs() < 0.05 * step,
        "centre {centre_m} m for {true_centre} m (grid step {step} m)"
    );
    assert!((f.severity - 0.9).abs() < 2e-3, "{}", f.severity);
}

#[test]
fn a_known_change_is_found_at_its_place_and_severity() {
    let bank = bank();
    let healthy = set("base", &bank, &bank.rotor);
    let base = baseline(std::slice::from_ref(&healthy)).unwrap();
    // No change: nothing detected.
    let none = fit(&bank, &base, &set("healthy", &bank, &bank.rotor)).unwrap();
    assert!(!none.detected && none.delta_j < 1e-20, "{none:?}");
    // A candidate of the bank at another severity: its place, its severity.
    let suspect = bank
        .candidates
        .iter()
        .map(|(s, _)| *s)
        .filter(|s| {
            matches!(
                s,
                Suspect::Shaft {
                    segment: Segment::S2,
                    ..
                }
            )
        })
        .nth(4)
        .unwrap();
    // Against the zone's own mesh healthy (`fit_zone`).
    let f = fit_zone(&bank, &suspect, 0.85);
    assert!(f.detected, "{f:?}");
    assert_eq!(f.suspect, suspect);
    assert!((f.severity - 0.85).abs() < 1e-3, "{}", f.severity);
    // A bearing actuator 8 % weak.
    let actuator = Suspect::Bearing {
        axis: Axis::Y1,
        component: Component::Actuator,
    };
    let test = set(
        "act",
        &bank,
        &faulty_rotor(&bank.rotor, &actuator, Some(0.92), None),
    );
    let f = fit(&bank, &base, &test).unwrap();
    assert!(f.detected && f.suspect == actuator, "{f:?}");
    assert!((f.severity - 0.92).abs() < 0.002, "{}", f.severity);
}

#[test]
fn tests_of_another_signal_are_refused() {
    let bank = bank();
    let healthy = set("base", &bank, &bank.rotor);
    let mut other = healthy.clone();
    other.line_axis[3] = 1;
    other.run = "other".into();
    let e = baseline(&[healthy.clone(), other.clone()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("other") && e.contains("another test"), "{e}");
    let base = baseline(&[healthy]).unwrap();
    let e = fit(&bank, &base, &other).unwrap_err().to_string();
    assert!(e.contains("other") && e.contains("not the baseline"), "{e}");
    assert!(baseline(&[]).is_err());
}

#[test]
fn a_test_of_several_axes_takes_each_line_from_its_own_axis() {
    // y1 and y4 at once: each line's responses are those of a test of its
    // axis alone.
    let both = bank_of(&[0, 1]);
    let r = both.response(&both.rotor).unwrap();
    let n = both.freq_hz.len();
    for axis in [0, 1] {
        let alone = bank_of(&[axis]);
        let a = alone.response(&alone.rotor).unwrap();
        for k in (0..n).filter(|k| both.line_axis[*k] == axis) {
            for o in 0..both.outputs.len() {
                assert_eq!(
                    r[o * n + k],
                    a[o * n + k],
                    "axis {axis} line {k} output {o}"
                );
            }
        }
    }
    // A y4 actuator fault seen by a test of all four axes (both planes'
    // outputs): found, its factor too, and told from the y1 actuator.
    let all = bank_of(&[0, 1, 2, 3]);
    assert_eq!(all.outputs.len(), 12);
    let base = baseline(&[set("base", &all, &all.rotor)]).unwrap();
    let actuator = Suspect::Bearing {
        axis: Axis::Y4,
        component: Component::Actuator,
    };
    let test = set(
        "act",
        &all,
        &faulty_rotor(&all.rotor, &actuator, Some(0.95), None),
    );
    let f = fit(&all, &base, &test).unwrap();
    assert!(f.detected && f.suspect == actuator, "{f:?}");
    assert!((f.severity - 0.95).abs() < 0.002, "{}", f.severity);
}
