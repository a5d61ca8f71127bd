//! Diagnosis of rotors that are not their model file (no inverse crime):
//! random plants, faults anywhere, measurement noise. Run by
//! `python3 bench/robustness_study.py` (tens of minutes on two cores).
//!
//! Per rotor: every physical parameter the calibration can fit (Young's
//! modulus, density, the four discs' masses and inertias, the AMB force
//! constant, both damping terms, the force-noise intensity) drawn uniformly
//! within +-`--spread` of the file's value, a finer mesh than the model's,
//! and a speed within +-5 % of the file's (read from the runs, as
//! `diagnose` reads it from the sidecars). Healthy training runs, healthy
//! test runs and shaft faults at random places (segment uniform, start
//! uniform inside it, length 0.01-0.04 m, xi 0.6-0.8). Each trajectory is
//! recorded with white measurement noise of 0, 5 % and 20 % of each
//! signal's standard deviation. Three diagnoses of every test run:
//! the paper's MSD rule (networks), the model-based location on the rotor
//! file as it is, and the same after calibration to the training runs.
//!
//!     cargo run --release -p diagnose --example robustness -- --rotors 20 --duration 60 --out study.json

use std::time::Instant;

use diagnose::calibrate::{calibrate, Options as CalibrationOptions};
use diagnose::diagnosis::{diagnose, from_msds, Locate, LocateOptions};
use diagnose::features::{FeaturePlan, FeatureSpec, RunFeatures};
use diagnose::oracle::Measurement;
use diagnose::signature::{Bank, Baseline};
use diagnose::training::{parallel, train, TrainOptions};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotor_core::fault::{ShaftFault, TrueFault};
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::stepper::Ordering;
use rotor_core::system::{Model, RotorAmbSystem};
use rotor_core::RotorSpec;
use serde_json::json;

const H: f64 = 1e-4;
const DECIMATION: u64 = 4;

fn arg(name: &str, default: f64) -> f64 {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A plant unlike the file: each physical knob within +-`spread`, the mesh
/// finer, the speed within +-5 %.
fn random_plant(base: &RotorSpec, rng: &mut ChaCha8Rng, spread: f64) -> RotorSpec {
    let mut s = base.clone();
    let mut f = |v: &mut f64| *v *= 1.0 + rng.random_range(-spread..=spread);
    f(&mut s.shaft.youngs_modulus_pa);
    f(&mut s.shaft.density_kg_m3);
    for d in &mut s.discs {
        f(&mut d.mass_kg);
        f(&mut d.diametral_inertia_kg_m2);
        f(&mut d.polar_inertia_kg_m2);
    }
    f(&mut s.amb.force_constant_n_m2_a2);
    f(&mut s.damping.disc_viscous_n_s_m);
    f(&mut s.damping.stiffness_proportional_s);
    f(&mut s.noise.intensity_n2_s);
    s.operation.speed_rad_s *= 1.0 + rng.random_range(-0.05..=0.05);
    let e = rng.random_range(4..=6);
    s.shaft.elements_per_segment = [e; 3];
    s
}

/// A shaft fault at a random place: segment uniform, start uniform inside it.
fn random_fault(plant: &RotorSpec, rng: &mut ChaCha8Rng) -> ShaftFault {
    let seg = Segment::ALL[rng.random_range(0..3)];
    let (l, r) = (
        plant.discs[seg.index()].position_m,
        plant.discs[seg.index() + 1].position_m,
    );
    let length = rng.random_range(0.01..=0.04);
    let start = rng.random_range(l..=r - length);
    let xi = rng.random_range(0.6..=0.8);
    ShaftFault::at_start(start, length, xi)
}

/// Standard deviation of each recorded signal of the nominal rotor (a 20 s
/// pilot run of the sampled loop): the scale of the measurement noise.
fn signal_std(base: &RotorSpec, plan: &FeaturePlan) -> Vec<f64> {
    let sys = RotorAmbSystem::from_spec(base).expect("nominal rotor");
    let mut lp = sys
        .sampled_loop(Model::Full, Ordering::GaussSeidel, H)
        .expect("sampled loop");
    let pick = diagnose::synth::loop_columns(plan).expect("signals of the loop");
    let (mut s1, mut s2, mut n) = (vec![0.0; pick.len()], vec![0.0; pick.len()], 0.0);
    let mut row = [0.0; 40];
    for k in 1..=200_000u64 {
        lp.step().expect("step");
        if k < 10_000 || k % DECIMATION != 0 {
            continue;
        }
        row[..16].copy_from_slice(&lp.plant.disc_signals());
        row[16..].copy_from_slice(lp.controller.states());
        for (j, &i) in pick.iter().enumerate() {
            s1[j] += row[i];
            s2[j] += row[i] * row[i];
        }
        n += 1.0;
    }
    s1.iter()
        .zip(&s2)
        .map(|(a, b)| (b / n - (a / n) * (a / n)).max(0.0).sqrt())
        .collect()
}

struct Job {
    rotor: usize,
    name: String,
    spec: RotorSpec,
    seed: u64,
    group: &'static str,
}

fn main() {
    let rotors = arg("--rotors", 20.0) as usize;
    let duration = arg("--duration", 100.0);
    let n_train = arg("--train", 6.0) as usize;
    let n_healthy = arg("--healthy", 3.0) as usize;
    let n_faults = arg("--faults", 6.0) as usize;
    let spread = arg("--spread", 0.05);
    let seed0 = arg("--seed", 1.0) as u64;
    let model_elements = arg("--model-elements", 0.0) as usize;
    let out_path: Option<String> = std::env::args().skip_while(|a| a != "--out").nth(1);
    let levels: Vec<f64> = std::env::args()
        .skip_while(|a| a != "--noise")
        .nth(1)
        .map(|v| {
            v.split(',')
                .map(|x| x.parse().expect("--noise: comma-separated fractions"))
                .collect()
        })
        .unwrap_or_else(|| vec![0.0, 0.05, 0.2]);
    // `--resume`: keep the rotors an earlier run of the same study wrote to
    // `--out` and go on from the next (every rotor's runs and seeds are
    // fixed by its index, so the result is the one an unbroken run gives).
    let resume = std::env::args().any(|a| a == "--resume");
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let fspec = FeatureSpec::default();
    let plan = FeaturePlan::new(&fspec).expect("feature plan");
    assert_eq!(plan.signals, fspec.signals(), "one signal order");
    let base = RotorSpec::default();
    let std = signal_std(&base, &plan);
    let noise_sd: Vec<Vec<f64>> = levels
        .iter()
        .map(|&l| std.iter().map(|s| l * s).collect())
        .collect();

    let mut jobs = Vec::new();
    let mut plants = Vec::new();
    for r in 0..rotors {
        let mut rng = ChaCha8Rng::seed_from_u64(seed0.wrapping_mul(7919).wrapping_add(r as u64));
        let plant = random_plant(&base, &mut rng, spread);
        let mut push = |name: String, spec: RotorSpec, group| {
            let seed = 10_000 * (r as u64 + 1) + jobs.len() as u64;
            jobs.push(Job {
                rotor: r,
                name,
                spec,
                seed,
                group,
            });
        };
        for k in 0..n_train {
            push(format!("rotor{r}-train-{k}"), plant.clone(), "train");
        }
        for k in 0..n_healthy {
            push(format!("rotor{r}-healthy-{k}"), plant.clone(), "healthy");
        }
        for k in 0..n_faults {
            let mut spec = plant.clone();
            spec.fault = Some(random_fault(&plant, &mut rng));
            push(format!("rotor{r}-fault-{k}"), spec, "fault");
        }
        plants.push(plant);
    }
    let mut rows = Vec::new();
    let mut calibrations = Vec::new();
    let mut first = 0;
    let mut wall_before = 0.0;
    if let (true, Some(p)) = (resume, &out_path) {
        if let Ok(text) = std::fs::read_to_string(p) {
            let prev: serde_json::Value =
                serde_json::from_str(&text).expect("--resume: --out is not JSON");
            let same = prev["duration_s"] == json!(duration)
                && prev["train_runs"] == json!(n_train)
                && prev["healthy_runs"] == json!(n_healthy)
                && prev["fault_runs"] == json!(n_faults)
                && prev["spread"] == json!(spread)
                && prev["noise_levels"] == json!(levels)
                && prev.get("seed").is_none_or(|s| *s == json!(seed0))
                && prev
                    .get("model_elements")
                    .map_or(0, |m| m.as_u64().unwrap_or(0))
                    == model_elements as u64;
            assert!(same, "--resume: {p} is a study with other settings");
            first = prev["rotors"].as_u64().expect("rotors") as usize;
            wall_before = prev["wall_s"].as_f64().unwrap_or(0.0);
            rows = prev["runs"].as_array().expect("runs").clone();
            calibrations = prev["calibrations"]
                .as_array()
                .expect("calibrations")
                .clone();
            eprintln!("robustness: resuming after {first} rotors of {p}");
        }
    }
    // Jobs are in rotor order: the ones still to run are a tail.
    let offset = jobs
        .iter()
        .position(|j| j.rotor >= first)
        .unwrap_or(jobs.len());
    eprintln!(
        "robustness: {rotors} rotors, {} runs of {duration} s, noise {levels:?} of each signal's std, {threads} threads",
        jobs.len() - offset
    );
    let t0 = Instant::now();
    let done = std::sync::atomic::AtomicUsize::new(0);
    // feats[job - offset][level]
    let feats: Vec<Vec<RunFeatures>> = parallel(&jobs[offset..], threads, |j| {
        let f = diagnose::synth::simulate_features(
            &j.spec, &j.name, j.seed, duration, H, DECIMATION, &fspec, &plan, &noise_sd,
        )
        .unwrap_or_else(|e| panic!("{}: {e}", j.name));
        let d = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        if d.is_multiple_of(20) || d == jobs.len() - offset {
            eprintln!(
                "  {d}/{} runs, {:.0} s",
                jobs.len() - offset,
                t0.elapsed().as_secs_f64()
            );
        }
        f
    });
    let opts = TrainOptions {
        threads,
        ..TrainOptions::default()
    };
    let by_model = LocateOptions {
        method: Locate::Model,
        ..LocateOptions::default()
    };
    let by_msd = LocateOptions {
        method: Locate::Msd,
        ..LocateOptions::default()
    };
    let dt = DECIMATION as f64 * H;
    for (r, plant) in plants.iter().enumerate().skip(first) {
        for (li, &level) in levels.iter().enumerate() {
            let idx: Vec<usize> = (0..jobs.len()).filter(|&i| jobs[i].rotor == r).collect();
            let train_feats: Vec<RunFeatures> = idx
                .iter()
                .filter(|&&i| jobs[i].group == "train")
                .map(|&i| feats[i - offset][li].clone())
                .collect();
            let names: Vec<String> = train_feats.iter().map(|f| f.name.clone()).collect();
            let model0 = train(&fspec, &train_feats, &names, &opts, None).expect("training");
            // The operating point from the runs, the rest from the file.
            let mut file = base.clone();
            file.operation.speed_rad_s = plant.operation.speed_rad_s;
            // `--model-elements N`: the model's rotor file meshed finer (the
            // oracle takes at least its 3 per segment); the plants keep theirs.
            if model_elements > 0 {
                file.shaft.elements_per_segment = [model_elements; 3];
            }
            let nominal = Measurement::clean(&fspec, dt).sampled(Some(H), Ordering::GaussSeidel);
            let t_cal = Instant::now();
            let cal = calibrate(
                &file,
                &fspec,
                &nominal,
                &train_feats,
                &CalibrationOptions::default(),
            )
            .expect("calibration");
            let cal_s = t_cal.elapsed().as_secs_f64();
            let mut cal_rotor = cal.rotor.clone();
            cal_rotor.measurement_noise.clear();
            let cal_measurement = Measurement {
                noise_var: cal.noise_var.clone(),
                ..nominal.clone()
            };
            let variant = |rotor: &RotorSpec, m: &Measurement| {
                let bank = Bank::build(rotor, &fspec, m).expect("bank");
                let mut model = model0.clone();
                model.signature = Some(Baseline::from_runs(&bank, &train_feats));
                (model, bank)
            };
            let (m_file, b_file) = variant(&file, &nominal);
            let (mut m_cal, b_cal) = variant(&cal_rotor, &cal_measurement);
            m_cal.calibration = Some(cal.clone());
            // How far the calibrated values are from the plant's.
            let truth_of = |field: &str| -> Option<f64> {
                Some(match field {
                    "shaft.youngs_modulus_pa" => plant.shaft.youngs_modulus_pa,
                    "shaft.density_kg_m3" => plant.shaft.density_kg_m3,
                    "amb.force_constant_n_m2_a2" => plant.amb.force_constant_n_m2_a2,
                    "damping.disc_viscous_n_s_m" => plant.damping.disc_viscous_n_s_m,
                    "damping.stiffness_proportional_s" => plant.damping.stiffness_proportional_s,
                    "noise.intensity_n2_s" => plant.noise.intensity_n2_s,
                    f if f.starts_with("discs[") => {
                        let d: usize = f[6..7].parse().ok()?;
                        let disc = &plant.discs[d];
                        match &f[9..] {
                            "mass_kg" => disc.mass_kg,
                            "diametral_inertia_kg_m2" => disc.diametral_inertia_kg_m2,
                            "polar_inertia_kg_m2" => disc.polar_inertia_kg_m2,
                            _ => return None,
                        }
                    }
                    _ => return None,
                })
            };
            let estimates: Vec<serde_json::Value> = cal
                .estimates
                .iter()
                .filter_map(|e| {
                    let t = truth_of(&e.field)?;
                    Some(json!({
                        "field": e.field, "identified": e.identified, "at_bound": e.at_bound,
                        "nominal": e.nominal, "value": e.value, "se": e.se, "plant": t,
                        "error_file": (e.nominal - t) / t, "error_calibrated": (e.value - t) / t,
                    }))
                })
                .collect();
            calibrations.push(json!({
                "rotor": r, "noise": level, "seconds": cal_s, "z": cal.z,
                "misfit": cal.misfit, "misfit_nominal": cal.misfit_nominal, "dof": cal.dof,
                "converged": cal.converged, "warnings": cal.warnings, "estimates": estimates,
                // The networks' healthy reference (ln MSD mean, sd, count per
                // network; each training run's cross-validated MSDs): what the
                // false alarms are measured against.
                "healthy_reference": model0.healthy.per_network,
                "healthy_cv_msd": model0.healthy.runs.iter().map(|r| &r.msd).collect::<Vec<_>>(),
            }));
            eprintln!(
                "  rotor {r} noise {level}: calibration {cal_s:.1} s, misfit {:.0} -> {:.0} (expected {:.0}), {:.0} s",
                cal.misfit_nominal,
                cal.misfit,
                cal.dof,
                t0.elapsed().as_secs_f64()
            );
            let tests: Vec<usize> = idx
                .iter()
                .copied()
                .filter(|&i| jobs[i].group != "train")
                .collect();
            let part: Vec<serde_json::Value> = parallel(&tests, threads, |&i| {
                let j = &jobs[i];
                let f = &feats[i - offset][li];
                let truth = j.spec.true_faults().expect("truth");
                let shaft = truth.first().and_then(TrueFault::shaft);
                let rule = from_msds(&m_file, &m_file.msds(f), None, &by_msd, None);
                let rule_centre = rule.location.as_ref().map(|l| {
                    PaperCase {
                        segment: l.segment,
                        position: l.position,
                    }
                    .fault()
                    .truth(&file)
                    .expect("paper case")
                    .centre_m
                });
                let one = |model: &diagnose::model::Model, bank: &Bank| {
                    let v = diagnose(model, f, None, &by_model, Some(bank)).expect("diagnose");
                    let est = v.model_fit.as_ref().and_then(|m| m.shaft.clone());
                    json!({
                        "detected": v.faulty,
                        "kind": v.kind.filter(|_| v.faulty),
                        "segment": v.location.as_ref().map(|l| l.segment.index() + 1),
                        "position_m": v.location.as_ref().and_then(|l| l.position_m),
                        "position_sd_m": v.location.as_ref().and_then(|l| l.position_sd_m),
                        "xi_estimate": est.as_ref().filter(|_| v.faulty).map(|e| e.xi),
                        "xi_sd": est.as_ref().filter(|_| v.faulty).map(|e| e.xi_sd),
                        "length_m": est.as_ref().filter(|_| v.faulty).map(|e| e.length_m),
                        "alternative_segment": v.alternative.as_ref().map(|l| l.segment.index() + 1),
                        "alternative_position_m": v.alternative.as_ref().and_then(|l| l.position_m),
                        "p": v.model_fit.as_ref().map(|m| m.p_value),
                        "model_alarm": v.model_alarm,
                        // Each network's MSD as P(healthy MSD > msd): which test alarmed.
                        "network_p": v.networks.iter().map(|n| n.p_value).collect::<Vec<_>>(),
                        "network_msd": v.networks.iter().map(|n| n.msd).collect::<Vec<_>>(),
                    })
                };
                json!({
                    "rotor": r, "noise": level, "name": j.name, "group": j.group,
                    "mesh": j.spec.shaft.elements_per_segment,
                    "speed_rad_s": j.spec.operation.speed_rad_s,
                    "true_segment": shaft.and_then(|s| s.segment).map(|s| s.index() + 1),
                    "true_centre_m": shaft.map(|s| s.centre_m),
                    "true_start_m": shaft.map(|s| s.start_m),
                    "true_length_m": shaft.map(|s| s.length_m),
                    "true_xi": shaft.map(|s| s.xi_b),
                    "msd_rule": {
                        "detected": rule.faulty,
                        "segment": rule.location.as_ref().map(|l| l.segment.index() + 1),
                        "position_m": rule_centre,
                    },
                    "file": one(&m_file, &b_file),
                    "calibrated": one(&m_cal, &b_cal),
                })
            });
            rows.extend(part);
        }
        // Written after every rotor: a study cut short keeps what it has.
        let out = json!({
            "rotors": r + 1, "rotors_planned": rotors, "duration_s": duration, "train_runs": n_train,
            "healthy_runs": n_healthy, "fault_runs": n_faults, "spread": spread,
            "noise_levels": levels, "signal_std": std, "signals": plan.signals,
            "seed": seed0, "model_elements": model_elements,
            "wall_s": wall_before + t0.elapsed().as_secs_f64(),
            "calibrations": calibrations,
            "runs": rows,
        });
        let text = serde_json::to_string_pretty(&out).expect("json");
        match &out_path {
            Some(p) => std::fs::write(p, text + "\n").expect("write --out"),
            None if r + 1 == rotors => println!("{text}"),
            None => {}
        }
    }
    eprintln!("robustness: {:.0} s", t0.elapsed().as_secs_f64());
}
