//! Calibration against a plant that is not the rotor file: the model core's
//! sampled loop on a finer mesh, with parameters off the file's, and white
//! measurement noise on the disc signals. The fit must move the identified
//! parameters to the plant's, estimate the noise, and end with a misfit at
//! its chi-square expectation; what it writes must load as a rotor file.

use diagnose::calibrate::{calibrate, Calibration, Options};
use diagnose::features::{FeaturePlan, FeatureSpec, RunFeatures};
use diagnose::oracle::Measurement;
use diagnose::training::parallel;
use rotor_core::stepper::Ordering;
use rotor_core::RotorSpec;

const H: f64 = 1e-4;
const DECIMATION: u64 = 4;

fn fspec() -> FeatureSpec {
    FeatureSpec::default()
}

/// The plant: E +3 %, disc 2 mass +4 %, AMB force constant +5 %, a mesh of 4
/// elements per segment (the file's model has the paper's [1, 3, 1]).
fn plant() -> RotorSpec {
    let mut p = RotorSpec::default();
    p.shaft.youngs_modulus_pa *= 1.03;
    p.discs[1].mass_kg *= 1.04;
    p.amb.force_constant_n_m2_a2 *= 1.05;
    p.shaft.elements_per_segment = [4, 4, 4];
    p
}

/// White noise on the disc displacements: 10 % of their std (about 1.4e-6
/// m on d2/d3, measured from the nominal rotor's sampled loop).
const NOISE_SD_M: f64 = 1.0e-6;

fn runs(spec: &RotorSpec, fs: &FeatureSpec, seeds: &[u64], duration: f64) -> Vec<RunFeatures> {
    let plan = FeaturePlan::new(fs).expect("plan");
    let sd: Vec<f64> = plan
        .signals
        .iter()
        .map(|s| {
            if s.starts_with('d') && !s.contains("_v") {
                NOISE_SD_M
            } else {
                0.0
            }
        })
        .collect();
    parallel(seeds, 2, |&seed| {
        diagnose::synth::simulate_features(
            spec,
            &format!("healthy-{seed}"),
            seed,
            duration,
            H,
            DECIMATION,
            fs,
            &plan,
            std::slice::from_ref(&sd),
        )
        .expect("simulate")
        .remove(0)
    })
}

fn estimate<'a>(c: &'a Calibration, field: &str) -> &'a diagnose::calibrate::Estimate {
    c.estimates
        .iter()
        .find(|e| e.field == field)
        .unwrap_or_else(|| panic!("no estimate of {field}"))
}

#[test]
fn calibration_moves_the_file_to_the_plant_and_writes_a_rotor_file() {
    let fs = fspec();
    let truth = plant();
    let feats = runs(&truth, &fs, &[11, 12, 13, 14], 40.0);
    let file = RotorSpec::default();
    let nominal =
        Measurement::clean(&fs, DECIMATION as f64 * H).sampled(Some(H), Ordering::GaussSeidel);
    let cal = calibrate(&file, &fs, &nominal, &feats, &Options::default()).expect("calibration");
    for e in &cal.estimates {
        eprintln!(
            "{:40} {:>12.5e} -> {:>12.5e} +- {:?} identified {} at bound {}",
            e.field, e.nominal, e.value, e.se, e.identified, e.at_bound
        );
    }
    eprintln!(
        "misfit {:.0} -> {:.0}, expected {:.0}, z {:.2}, warnings {:?}",
        cal.misfit_nominal, cal.misfit, cal.dof, cal.z, cal.warnings
    );
    assert!(cal.converged, "{:?}", cal.warnings);
    // The file's model is far off the plant; the calibrated one within the
    // runs' own scatter (chi-square z within 3).
    assert!(cal.misfit_nominal > 3.0 * cal.dof, "{cal:?}");
    assert!(cal.z.abs() < 3.0, "z = {}", cal.z);
    // The stiffnesses the data see best: E and the force constant, each
    // identified, within 3 standard errors and 1.5 % of the plant's (the
    // finer mesh is a model error of its own, a few tenths of a percent).
    for (field, want) in [
        ("shaft.youngs_modulus_pa", truth.shaft.youngs_modulus_pa),
        (
            "amb.force_constant_n_m2_a2",
            truth.amb.force_constant_n_m2_a2,
        ),
        ("discs[1].mass_kg", truth.discs[1].mass_kg),
    ] {
        let e = estimate(&cal, field);
        assert!(e.identified, "{field}: {e:?}");
        assert!(!e.at_bound, "{field}: {e:?}");
        let se = e.se.expect("identified has a standard error");
        let err = e.value - want;
        assert!(
            (err / want).abs() < 0.015,
            "{field}: {} for {want} (file {})",
            e.value,
            e.nominal
        );
        assert!(
            err.abs() < 3.0 * se + 2e-3 * want.abs(),
            "{field}: {} +- {se} for {want}",
            e.value
        );
        // Closer than the file's value.
        assert!(err.abs() < 0.5 * (e.nominal - want).abs(), "{field}: {e:?}");
    }
    // The measurement noise on d2_y: variance per sample NOISE_SD_M^2.
    let n = estimate(&cal, "measurement_noise.d2_y");
    assert!(n.identified, "{n:?}");
    let want = NOISE_SD_M * NOISE_SD_M;
    assert!(
        (n.value - want).abs() < 0.2 * want,
        "noise variance {} for {want}",
        n.value
    );
    // Velocity signals carry none.
    let v = estimate(&cal, "measurement_noise.d2_vy");
    assert!(
        v.value < 0.05 * want / (DECIMATION as f64 * H).powi(2) || !v.identified,
        "{v:?}"
    );

    // The rotor file written loads, carries the estimates, and names the
    // file's value beside each.
    let text = cal.to_toml("rotors/default.toml");
    let again: RotorSpec =
        RotorSpec::from_toml_str(&text, "calibrated.toml").expect("calibrated file loads");
    let e = estimate(&cal, "shaft.youngs_modulus_pa");
    assert_eq!(again.shaft.youngs_modulus_pa, e.value);
    assert_eq!(
        again.measurement_noise.get("d2_y").copied(),
        Some(n.value),
        "{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.starts_with("youngs_modulus_pa") && l.contains("(file: ")),
        "{text}"
    );
    for h in cal.held() {
        assert!(!h.is_empty());
    }
    // Determinism: the same runs give the same fit.
    let again = calibrate(&file, &fs, &nominal, &feats, &Options::default()).expect("again");
    assert_eq!(again.estimates, cal.estimates);
}

#[test]
fn calibration_refuses_a_single_run() {
    let fs = fspec();
    let feats = runs(&RotorSpec::default(), &fs, &[5], 3.0);
    let nominal =
        Measurement::clean(&fs, DECIMATION as f64 * H).sampled(Some(H), Ordering::GaussSeidel);
    let e = calibrate(
        &RotorSpec::default(),
        &fs,
        &nominal,
        &feats,
        &Options::default(),
    )
    .expect_err("one run");
    assert!(e.to_string().contains("at least 2"), "{e}");
}
