//! The model-based location (`diagnose::signature`) on noise-free
//! correlations: the Ljapunov oracle of a fault, on another mesh than the
//! bank's, at another severity than the candidates', and (for the refined
//! estimate) at a place and of a length no candidate has, must be named and
//! placed with its severity; a bearing fault must be told from a shaft fault
//! next to that bearing, and its axis and part named.

use diagnose::features::{FeatureSpec, RunFeatures};
use diagnose::oracle::{predict, Measurement};
use diagnose::signature::{fit_vector, refine, Bank, Baseline, Component, ModelFit, Suspect};
use rotor_core::fault::{AmbFault, Axis, FaultKind, ShaftFault};
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::stepper::Ordering;
use rotor_core::RotorSpec;

const DT: f64 = 4e-4;
/// 100 s at 2.5 kHz.
const N: usize = 250_000;

fn spec() -> FeatureSpec {
    FeatureSpec {
        lags: 40,
        ..FeatureSpec::default()
    }
}

fn features(rotor: &RotorSpec, fs: &FeatureSpec) -> Vec<f64> {
    predict(rotor, fs, &Measurement::clean(fs, DT), false)
        .unwrap()
        .features
}

fn baseline(rotor: &RotorSpec, mean: Vec<f64>, kappa: f64) -> Baseline {
    Baseline {
        rotor: rotor.clone(),
        noise_var: vec![],
        step_s: None,
        ordering: Ordering::GaussSeidel,
        mean,
        runs: 5,
        j0: vec![],
        kappa,
    }
}

/// A run whose model vector is `model`, for [`refine`].
fn run(model: Vec<f64>) -> RunFeatures {
    RunFeatures {
        name: "oracle".into(),
        dt: DT,
        n: N,
        nets: vec![],
        model,
        speed_rad_s: None,
        step_s: None,
        ordering: Ordering::GaussSeidel,
    }
}

/// The fit (refined) of `faulty` against its healthy twin `twin`.
fn diagnose(bank: &Bank, base: &Baseline, faulty: &RotorSpec, twin: &RotorSpec) -> ModelFit {
    let fs = &bank.spec;
    let b = Baseline {
        mean: features(twin, fs),
        ..base.clone()
    };
    let r = run(features(faulty, fs));
    let mut f = fit_vector(bank, &b, &r.model, N).unwrap();
    refine(bank, &b, &mut f, &r).unwrap();
    f
}

fn near_bearing(case: PaperCase) -> bool {
    matches!(
        case.to_string().as_str(),
        "paper-s1-near-left" | "paper-s3-near-right"
    )
}

fn setup() -> (FeatureSpec, RotorSpec, Bank, Baseline) {
    let fs = spec();
    let rotor = RotorSpec::default();
    let bank = Bank::build(&rotor, &fs, &Measurement::clean(&fs, DT)).unwrap();
    let base = baseline(&rotor, bank.healthy.clone(), 1.0);
    (fs, rotor, bank, base)
}

/// (case, xi, estimate, true centre) of every paper case at xi = 0.8 and
/// 0.9, on the paper's own meshes (`paper_mesh`) or on the bank's.
fn placed(paper_mesh: bool) -> Vec<(PaperCase, f64, diagnose::signature::ShaftEstimate, f64)> {
    let (_, rotor, bank, base) = setup();
    let mut out = Vec::new();
    for xi in [0.8, 0.9] {
        for case in PaperCase::all() {
            let mut s = case.apply(&rotor);
            if !paper_mesh {
                s.shaft.elements_per_segment = [3, 3, 3];
            }
            s.fault = Some(ShaftFault {
                xi_s: xi,
                xi_b: xi,
                ..case.fault()
            });
            let f = diagnose(&bank, &base, &s, &s.healthy_twin());
            assert_eq!(f.kind, FaultKind::Shaft, "{case} at xi {xi}");
            let e = f
                .shaft
                .clone()
                .unwrap_or_else(|| panic!("{case} at xi {xi}: {f:?}"));
            let centre = s.fault.as_ref().unwrap().truth(&s).unwrap().centre_m;
            eprintln!(
                "{case} xi {xi} (paper mesh {paper_mesh}): centre {:.4} +- {:.4} (true {centre:.4}), xi {:.3}",
                e.position_m, e.position_sd_m, e.xi
            );
            assert_eq!(e.segment, case.segment, "{case} at xi {xi}: {e:?}");
            assert!(e.position_sd_m > 0.0 && e.position_sd_m < 0.02, "{e:?}");
            out.push((case, xi, e, centre));
        }
    }
    out
}

#[test]
fn paper_faults_on_the_banks_mesh_are_placed_with_their_severity() {
    // A plant on the bank's mesh, at severities that are not the
    // candidates' 0.7: the refinement must find place and xi.
    for (case, xi, e, centre) in placed(false) {
        assert_eq!(e.position, case.position, "{case} at xi {xi}: {e:?}");
        // The golden section stops within a few tenths of a millimetre.
        assert!(
            (e.position_m - centre).abs() < 5e-4,
            "{case} at xi {xi}: {e:?}"
        );
        assert!((e.xi - xi).abs() < 2e-3, "{case} at xi {xi}: xi {}", e.xi);
    }
}

#[test]
fn paper_faults_on_the_paper_meshes_are_placed() {
    // The plant on the paper's 6-node meshes (one element in two of the
    // segments), the bank on three per segment: the plant's own
    // discretisation is a model error the fit must survive. Next to a
    // bearing the fault acts through the high bending modes, which one
    // element per segment represents worst: there the centre is pulled
    // into the segment (measured 14.8 mm at xi 0.8, 11.7 mm at 0.9) and xi
    // comes out 0.025 low; elsewhere the centre is within 1.6 mm (s1 and s3
    // centre, their neighbour segments' single element) and xi within 0.004.
    for (case, xi, e, centre) in placed(true) {
        let (tol_x, tol_xi) = if near_bearing(case) {
            (0.02, 0.03)
        } else {
            assert_eq!(e.position, case.position, "{case} at xi {xi}: {e:?}");
            (2e-3, 0.01)
        };
        assert!(
            (e.position_m - centre).abs() < tol_x,
            "{case} at xi {xi}: {e:?}"
        );
        assert!((e.xi - xi).abs() < tol_xi, "{case} at xi {xi}: xi {}", e.xi);
    }
}

#[test]
fn a_fault_between_the_candidates_is_placed_and_its_equivalent_severity_found() {
    let (_, rotor, bank, base) = setup();
    // Zones no candidate has: other places, lengths and severities, on a
    // finer mesh than the bank's. The severity is compared as the
    // compliance-equivalent xi of a 0.02 m zone: L (1/xi - 1) is what the
    // correlations see of a short zone.
    for (start, length, xi) in [(0.19, 0.03, 0.75), (0.05, 0.015, 0.65), (0.33, 0.025, 0.8)] {
        let mut s = rotor.clone();
        s.shaft.elements_per_segment = [4, 4, 4];
        s.fault = Some(ShaftFault::at_start(start, length, xi));
        let truth = s.fault.as_ref().unwrap().truth(&s).unwrap();
        let f = diagnose(&bank, &base, &s, &s.healthy_twin());
        let e = f.shaft.as_ref().expect("a shaft fault");
        assert_eq!(Some(e.segment), truth.segment, "{truth:?}: {e:?}");
        assert!(
            (e.position_m - truth.centre_m).abs() < 0.004,
            "{truth:?}: centre {} +- {}",
            e.position_m,
            e.position_sd_m
        );
        let c = length * (1.0 / xi - 1.0);
        let xi_eq = if e.length_resolved {
            1.0 / (1.0 + c / e.length_m)
        } else {
            1.0 / (1.0 + c / 0.02)
        };
        assert!(
            (e.xi - xi_eq).abs() < 0.02,
            "{truth:?}: xi {} at {} m for {xi_eq}",
            e.xi,
            e.length_m
        );
    }
}

#[test]
fn bearing_faults_are_told_from_shaft_faults_and_their_axis_named() {
    let (_, rotor, bank, base) = setup();
    for (axis, component, factor) in [
        (Axis::Y1, Component::Probe, 1.05),
        (Axis::Z4, Component::Actuator, 0.9),
        (Axis::Y4, Component::Actuator, 0.93),
        (Axis::Z1, Component::Probe, 0.97),
    ] {
        let mut s = rotor.clone();
        s.shaft.elements_per_segment = [1, 3, 1];
        s.amb_fault = Some(match component {
            Component::Actuator => AmbFault::actuator(axis, factor),
            Component::Probe => AmbFault::probe(axis, factor),
        });
        let f = diagnose(&bank, &base, &s, &s.healthy_twin());
        assert_eq!(f.kind, FaultKind::Bearing, "{axis:?} {component:?}: {f:?}");
        let b = f.bearing.as_ref().unwrap();
        assert_eq!((b.axis, b.component), (axis, component), "{b:?}");
        assert!((b.factor - factor).abs() < 0.005, "{b:?} for {factor}");
        assert!(f.shaft_probability < 1e-3, "{}", f.shaft_probability);
    }
    // And a shaft fault next to each bearing stays a shaft fault.
    for name in ["paper-s1-near-left", "paper-s3-near-right"] {
        let case: PaperCase = name.parse().unwrap();
        let f = diagnose(
            &bank,
            &base,
            &case.apply(&rotor),
            &case.apply_healthy(&rotor),
        );
        assert_eq!(f.kind, FaultKind::Shaft, "{case}: {:?}", f.hypotheses[0]);
        assert!(
            f.shaft_probability > 0.999,
            "{case}: {}",
            f.shaft_probability
        );
    }
}

#[test]
fn probabilities_sum_to_one_and_shaft_scales_are_never_negative() {
    let (fs, rotor, bank, _) = setup();
    let base = baseline(&rotor, bank.healthy.clone(), 3.0);
    // A change opposite to every shaft candidate's (a stiffer shaft): no
    // damage explains it.
    let mut stiff = rotor.clone();
    stiff.shaft.elements_per_segment = [3, 3, 3];
    stiff.shaft.youngs_modulus_pa *= 1.02;
    let x = features(&stiff, &fs);
    let f = fit_vector(&bank, &base, &x, N).unwrap();
    let top: f64 = f.hypotheses.iter().map(|h| h.probability).sum();
    assert!(top <= 1.0 + 1e-12, "{top}");
    for h in &f.hypotheses {
        assert!(h.misfit <= f.misfit_healthy * (1.0 + 1e-12), "{h:?}");
        if let Suspect::Shaft { segment, .. } = h.suspect {
            assert!(h.scale >= 0.0 && h.severity() <= 1.0, "{segment:?}: {h:?}");
        }
    }
    // A feature count mismatch is an error, not a panic.
    assert!(fit_vector(&bank, &base, &x[1..], N).is_err());
    let _ = Segment::ALL;
}

#[test]
fn the_reported_standard_errors_are_the_spread_of_noisy_runs() {
    // Independent reference: the spread of the refined estimates over runs
    // whose model vectors carry the estimation noise the fit assumes
    // (covariance `Sigma1 (1 + 1/m) / n` about the plant's oracle features,
    // drawn here with nalgebra's own Cholesky factor), against the standard
    // errors each fit reports from its misfit's curvature. The severity's
    // error includes its trade-off with the place, which the place's
    // curvature alone does not show.
    let (fs, rotor, bank, base) = setup();
    // 50 mm from an inner disc (d2) and 50 mm from a bearing disc (d1).
    for start in [0.19, 0.04] {
        let mut plant = rotor.clone();
        plant.shaft.elements_per_segment = [4, 4, 4];
        plant.fault = Some(ShaftFault::at_start(start, 0.02, 0.75));
        spread_against_reported(&fs, &bank, &base, &plant);
    }
}

fn spread_against_reported(fs: &FeatureSpec, bank: &Bank, base: &Baseline, plant: &RotorSpec) {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let centre = plant.fault.as_ref().unwrap().truth(plant).unwrap().centre_m;
    let x = features(plant, fs);
    let b = Baseline {
        mean: features(&plant.healthy_twin(), fs),
        ..base.clone()
    };
    let mut cov = predict(&bank.rotor, fs, &Measurement::clean(fs, DT), true)
        .unwrap()
        .covariance
        .unwrap();
    let d = cov.diagonal().mean() * bank.ridge;
    for i in 0..cov.nrows() {
        cov[(i, i)] += d;
    }
    // A 60 s record, the demo's.
    let n = N * 6 / 10;
    cov *= (1.0 + 1.0 / base.runs as f64) / n as f64;
    let l = nalgebra::Cholesky::new(cov)
        .expect("covariance factors")
        .l();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let start = plant.fault.as_ref().unwrap().truth(plant).unwrap().start_m;
    let (mut xs, mut xis, mut sd_x, mut sd_xi) = (vec![], vec![], vec![], vec![]);
    for _ in 0..40 {
        let z = nalgebra::DVector::from_fn(x.len(), |_, _| StandardNormal.sample(&mut rng));
        let noisy: Vec<f64> = (&l * z).iter().zip(&x).map(|(e, v)| v + e).collect();
        let mut f = fit_vector(bank, &b, &noisy, n).unwrap();
        let r = RunFeatures { n, ..run(noisy) };
        refine(bank, &b, &mut f, &r).unwrap();
        let e = f.shaft.expect("a shaft fault");
        assert!(!e.length_resolved, "{e:?}");
        xs.push(e.position_m);
        xis.push(e.xi);
        sd_x.push(e.position_sd_m);
        sd_xi.push(e.xi_sd);
    }
    let spread = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let s = (v.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
        (m, s)
    };
    let rms = |v: &[f64]| (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt();
    let (mx, sx) = spread(&xs);
    let (mxi, sxi) = spread(&xis);
    let (rx, rxi) = (rms(&sd_x), rms(&sd_xi));
    eprintln!("centre {mx:.4} (true {centre:.4}) spread {sx:.4}, reported {rx:.4}");
    eprintln!("xi {mxi:.4} (true 0.75) spread {sxi:.4}, reported {rxi:.4}");
    // 40 runs: a sample standard deviation within about 11 % (one sd) of
    // the truth, so a third either way is three of its own errors.
    for (what, spread, reported) in [("centre", sx, rx), ("xi", sxi, rxi)] {
        let ratio = reported / spread;
        assert!(
            (0.75..1.33).contains(&ratio),
            "zone from {start} m, {what}: reported standard error {reported:.4} against a spread of {spread:.4}"
        );
    }
    // Unbiased within the error of the mean of 40 (three of them), beside
    // the plant's finer mesh.
    assert!(
        (mx - centre).abs() < 3.0 * sx / 40f64.sqrt() + 1e-3,
        "centre {mx} for {centre}"
    );
    assert!(
        (mxi - 0.75).abs() < 3.0 * sxi / 40f64.sqrt() + 5e-3,
        "xi {mxi}"
    );
}

#[test]
fn a_change_nothing_fits_has_no_standard_errors() {
    // No change at all: every shaft candidate's scale is 0 (damage only
    // weakens), so the refined severity stays at xi = 1, where the misfit
    // cannot be probed. The errors must say "unknown", not a false +- 0.
    let (_, rotor, bank, base) = setup();
    let e = diagnose(&bank, &base, &rotor, &rotor)
        .shaft
        .expect("refined");
    assert_eq!(e.xi, 1.0, "{e:?}");
    assert!(
        e.xi_sd.is_infinite() && e.position_sd_m.is_infinite(),
        "{e:?}"
    );
    assert!(!e.length_resolved, "{e:?}");
}
