//! Diagnosis rates over many noise seeds: location rate per paper case,
//! shaft-vs-bearing confusion for AMB axis faults, false-alarm rate on
//! healthy runs, and the smallest severity still located. Run by
//! `python3 bench/diagnosis_study.py` (minutes on two cores; too long for CI).
//!
//! Each run is the model core's sampled loop (`RotorAmbSystem::sampled_loop`,
//! Gauss-Seidel, h = 1e-4 s, recorded every 4th step), which the FMUs under
//! `cosim` reproduce bit for bit, fed straight into the feature extraction
//! (`diagnose::synth::simulate_features`) instead of through CSV files.
//! The model-based location is calibrated to the training runs, as
//! `diagnose report --train-on-healthy` does.
//!
//!     cargo run --release -p diagnose --example study -- --seeds 20 --duration 100

use std::time::Instant;

use diagnose::calibrate::{calibrate, Options as CalibrationOptions};
use diagnose::diagnosis::{bank_for, diagnose, from_msds, Locate, LocateOptions};
use diagnose::features::{FeaturePlan, FeatureSpec, RunFeatures};
use diagnose::oracle::Measurement;
use diagnose::training::{parallel, train, TrainOptions};
use rotor_core::fault::{AmbFault, Axis, FaultPosition, ShaftFault, TrueFault};
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::stepper::Ordering;
use rotor_core::RotorSpec;
use serde_json::json;

const H: f64 = 1e-4;
const DECIMATION: u64 = 4;

struct Job {
    name: String,
    spec: RotorSpec,
    seed: u64,
    group: &'static str,
}

fn arg(name: &str, default: f64) -> f64 {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The bearing faults of the study: the two commonest AMB faults, a 10 %
/// actuator loss and a 5 % probe gain drift, each on two axes.
fn bearing_faults() -> Vec<AmbFault> {
    vec![
        AmbFault::actuator(Axis::Y1, 0.9),
        AmbFault::actuator(Axis::Z4, 0.9),
        AmbFault::probe(Axis::Y4, 1.05),
        AmbFault::probe(Axis::Z1, 1.05),
    ]
}

fn main() {
    let seeds = arg("--seeds", 20.0) as u64;
    let duration = arg("--duration", 100.0);
    let n_train = arg("--train", 12.0) as u64;
    let sweep_seeds = arg("--sweep-seeds", (seeds / 2).max(2) as f64) as u64;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let fspec = FeatureSpec::default();
    let plan = FeaturePlan::new(&fspec).expect("feature plan");
    let base = RotorSpec::default();
    // The paper's three meshes (3 elements in the faulted segment): each
    // fault runs on its segment's, so the healthy runs cover all three, the
    // training runs in turn (as scenarios/paper.toml does), lest the
    // detector learn one mesh and flag the others.
    let meshes: Vec<(Segment, RotorSpec)> = [Segment::S2, Segment::S1, Segment::S3]
        .into_iter()
        .map(|segment| {
            (
                segment,
                PaperCase {
                    segment,
                    position: FaultPosition::Centre,
                }
                .apply_healthy(&base),
            )
        })
        .collect();
    let mesh_of = |k: u64| &meshes[((k - 1) / 2 % 3) as usize];
    let mut jobs: Vec<Job> = (1..=n_train)
        .map(|k| Job {
            name: format!("train-{k}-mesh-{}", mesh_of(k).0.name()),
            spec: mesh_of(k).1.clone(),
            seed: k,
            group: "train",
        })
        .collect();
    for k in 0..seeds {
        let seed = 1000 + k;
        for (segment, spec) in &meshes {
            jobs.push(Job {
                name: format!("healthy-mesh-{}-{seed}", segment.name()),
                spec: spec.clone(),
                seed,
                group: "paper",
            });
        }
        for case in PaperCase::all() {
            jobs.push(Job {
                name: format!("{case}-{seed}"),
                spec: case.apply(&base),
                seed,
                group: "paper",
            });
        }
        for a in bearing_faults() {
            let mut spec = meshes[0].1.clone();
            spec.amb_fault = Some(a.clone());
            let what = if a.force_factor != 1.0 {
                "actuator"
            } else {
                "probe"
            };
            jobs.push(Job {
                name: format!("bearing-{}-{what}-{seed}", a.axis.name()),
                spec,
                seed,
                group: "bearing",
            });
        }
    }
    let sweep_cases: Vec<PaperCase> = ["paper-s1-near-left", "paper-s2-centre", "paper-s3-centre"]
        .iter()
        .map(|c| c.parse().expect("case"))
        .collect();
    let sweep_xi: Vec<f64> = std::env::args()
        .skip_while(|a| a != "--sweep-xi")
        .nth(1)
        .map(|v| {
            v.split(',')
                .map(|x| x.parse().expect("--sweep-xi: comma-separated numbers"))
                .collect()
        })
        .unwrap_or_else(|| vec![0.99, 0.98, 0.95, 0.9]);
    for &xi in &sweep_xi {
        for case in &sweep_cases {
            for k in 0..sweep_seeds {
                let seed = 2000 + k;
                let mut spec = case.apply(&base);
                spec.fault = Some(ShaftFault {
                    xi_s: xi,
                    xi_b: xi,
                    ..case.fault()
                });
                jobs.push(Job {
                    name: format!("{case}-xi{xi}-{seed}"),
                    spec,
                    seed,
                    group: "sweep",
                });
            }
        }
    }
    eprintln!(
        "study: {} runs of {duration} s on {threads} threads",
        jobs.len()
    );
    let t0 = Instant::now();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let clean = vec![vec![0.0; plan.signals.len()]];
    let feats: Vec<RunFeatures> = parallel(&jobs, threads, |j| {
        let f = diagnose::synth::simulate_features(
            &j.spec, &j.name, j.seed, duration, H, DECIMATION, &fspec, &plan, &clean,
        )
        .unwrap_or_else(|e| panic!("{}: {e}", j.name))
        .remove(0);
        let d = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        if d.is_multiple_of(10) || d == jobs.len() {
            eprintln!(
                "  {d}/{} runs, {:.0} s",
                jobs.len(),
                t0.elapsed().as_secs_f64()
            );
        }
        f
    });
    let train_feats: Vec<RunFeatures> = jobs
        .iter()
        .zip(&feats)
        .filter(|(j, _)| j.group == "train")
        .map(|(_, f)| f.clone())
        .collect();
    let names: Vec<String> = train_feats.iter().map(|f| f.name.clone()).collect();
    let opts = TrainOptions {
        threads,
        ..TrainOptions::default()
    };
    let nominal =
        Measurement::clean(&fspec, DECIMATION as f64 * H).sampled(Some(H), Ordering::GaussSeidel);
    let t_cal = Instant::now();
    let cal = calibrate(
        &base,
        &fspec,
        &nominal,
        &train_feats,
        &CalibrationOptions::default(),
    )
    .expect("calibration");
    eprintln!(
        "calibration: {:.1} s, z = {:.1}",
        t_cal.elapsed().as_secs_f64(),
        cal.z
    );
    let mut rotor = cal.rotor.clone();
    rotor.measurement_noise.clear();
    let measurement = Measurement {
        noise_var: cal.noise_var.clone(),
        ..nominal
    };
    let mut model = train(
        &fspec,
        &train_feats,
        &names,
        &opts,
        Some((&rotor, &measurement)),
    )
    .expect("training");
    model.calibration = Some(cal);
    let bank = bank_for(&model).expect("bank").expect("baseline");
    let by_model = LocateOptions {
        method: Locate::Model,
        ..LocateOptions::default()
    };
    let by_msd = LocateOptions {
        method: Locate::Msd,
        ..LocateOptions::default()
    };
    let tests: Vec<(&Job, &RunFeatures)> = jobs
        .iter()
        .zip(&feats)
        .filter(|(j, _)| j.group != "train")
        .collect();
    let rows: Vec<serde_json::Value> = parallel(&tests, threads, |(j, f)| {
        let v = diagnose(&model, f, None, &by_model, Some(&bank)).expect("diagnose");
        let rule = from_msds(&model, &model.msds(f), None, &by_msd, None);
        let truth = j.spec.true_faults().expect("truth");
        let shaft = truth.first().and_then(TrueFault::shaft);
        let bearing = truth.first().and_then(TrueFault::bearing);
        let loc = v.location.as_ref();
        let severity_fit = v.model_fit.as_ref().filter(|_| v.faulty && loc.is_some());
        json!({
            "name": j.name, "group": j.group,
            "mesh": j.spec.shaft.elements_per_segment,
            "true_kind": truth.first().map(TrueFault::kind),
            "true_segment": shaft.and_then(|s| s.segment).map(|s| s.index() + 1),
            "true_position": shaft.and_then(|s| s.position).map(|p| p.name()),
            "true_centre_m": shaft.map(|s| s.centre_m),
            "true_xi": shaft.map(|s| s.xi_b),
            "true_axis": bearing.map(|b| b.axis),
            "detected": v.faulty,
            "kind": v.kind.filter(|_| v.faulty),
            "segment": loc.map(|l| l.segment.index() + 1),
            "position": loc.map(|l| l.position.name()),
            "position_m": loc.and_then(|l| l.position_m),
            "position_sd_m": loc.and_then(|l| l.position_sd_m),
            "xi_estimate": severity_fit.and_then(|m| m.xi()),
            "xi_sd": severity_fit.and_then(|m| m.xi_sd()),
            "axis": v.bearing.as_ref().map(|b| b.axis),
            "component": v.bearing.as_ref().map(|b| b.component),
            "factor": v.bearing.as_ref().map(|b| b.factor),
            "msd_rule_segment": rule.location.as_ref().map(|l| l.segment.index() + 1),
            "msd_rule_position": rule.location.as_ref().map(|l| l.position.name()),
            "msd": v.networks.iter().map(|n| n.msd).collect::<Vec<_>>(),
            "nn_alarm": v.networks.iter().any(|n| n.alarm),
            "model_alarm": v.model_alarm,
            "model_p": v.model_fit.as_ref().map(|m| m.p_value),
            "model_statistic": v.model_fit.as_ref().map(|m| m.statistic),
        })
    });
    let out = json!({
        "seeds": seeds, "sweep_seeds": sweep_seeds, "duration_s": duration, "train_runs": n_train,
        "wall_s": t0.elapsed().as_secs_f64(),
        "kappa": model.signature.as_ref().map(|s| s.kappa),
        "calibration": model.calibration,
        "runs": rows,
    });
    println!("{}", serde_json::to_string_pretty(&out).expect("json"));
    eprintln!("study: {:.0} s", t0.elapsed().as_secs_f64());
}
