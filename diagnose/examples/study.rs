//! Diagnosis rates over many noise seeds (issue 5): localization rate per
//! paper case, false-alarm rate on healthy runs, and the smallest severity
//! still localized. Run by `bash bench/diagnosis_study.sh` (minutes on two
//! cores; too long for CI).
//!
//! Each run is the model core's sampled loop (`RotorAmbSystem::sampled_loop`,
//! Gauss-Seidel, h = 1e-4 s, recorded every 4th step), which the FMUs under
//! `cosim` reproduce bit for bit (tests/python/test_fmu_equivalence.py), fed
//! straight into the feature extraction instead of through CSV files: 300
//! records of 100 s would be 60 GB of text.
//!
//!     cargo run --release -p diagnose --example study -- --seeds 20 --duration 100

use std::time::Instant;

use diagnose::corr::Estimator;
use diagnose::diagnosis::{bank_for, diagnose, from_msds, msds, Locate, LocateOptions};
use diagnose::features::{table3, FeaturePlan, FeatureSpec, Planes, RunFeatures};
use diagnose::training::{parallel, train, TrainOptions};
use rotor_core::fault::ShaftFault;
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::stepper::Ordering;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};
use serde_json::json;

const H: f64 = 1e-4;
const DECIMATION: u64 = 4;

struct Job {
    name: String,
    spec: RotorSpec,
    seed: u64,
    /// (case, xi) of a fault; None: healthy.
    truth: Option<(PaperCase, f64)>,
    group: &'static str,
}

fn simulate(
    job: &Job,
    duration: f64,
    fspec: &FeatureSpec,
    plan: &FeaturePlan,
) -> Result<RunFeatures, String> {
    let mut s = job.spec.clone();
    s.noise.seed = job.seed;
    let sys = RotorAmbSystem::from_spec(&s).map_err(|e| e.to_string())?;
    let mut lp = sys
        .sampled_loop(Model::Full, Ordering::GaussSeidel, H)
        .map_err(|e| e.to_string())?;
    let cols = diagnose::synth::columns();
    let pick: Vec<usize> = plan
        .signals
        .iter()
        .map(|sig| {
            cols.iter()
                .position(|c| c == sig || c.strip_prefix("controller.") == Some(sig.as_str()))
                .ok_or(format!("no signal {sig}"))
        })
        .collect::<Result<_, _>>()?;
    let mut corr = plan.correlator();
    let steps = (duration / H).round() as u64;
    let mut row = [0.0; 40];
    let mut vals = vec![0.0; pick.len()];
    for k in 1..=steps {
        lp.step().map_err(|e| e.to_string())?;
        if k % DECIMATION != 0 || lp.time() < fspec.skip_s - 1e-9 {
            continue;
        }
        row[..16].copy_from_slice(&lp.plant.disc_signals());
        row[16..].copy_from_slice(lp.controller.states());
        for (v, &i) in vals.iter_mut().zip(&pick) {
            *v = row[i];
        }
        corr.push(&vals);
    }
    let c = corr.finish().map_err(|e| e.to_string())?;
    Ok(plan.features(fspec, &c, &job.name, DECIMATION as f64 * H))
}

fn arg(name: &str, default: f64) -> f64 {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let seeds = arg("--seeds", 20.0) as u64;
    let duration = arg("--duration", 100.0);
    let n_train = arg("--train", 12.0) as u64;
    let sweep_seeds = arg("--sweep-seeds", (seeds / 2).max(2) as f64) as u64;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let fspec = FeatureSpec {
        lags: 100,
        decimate: 4,
        skip_s: 1.0,
        remove_mean: true,
        estimator: Estimator::Unbiased,
        planes: Planes::Yz,
        networks: table3(Planes::Yz),
    };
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
                    position: rotor_core::fault::FaultPosition::Centre,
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
            truth: None,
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
                truth: None,
                group: "paper",
            });
        }
        for case in PaperCase::all() {
            jobs.push(Job {
                name: format!("{case}-{seed}"),
                spec: case.apply(&base),
                seed,
                truth: Some((case, PaperCase::XI)),
                group: "paper",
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
                    truth: Some((*case, xi)),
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
    let feats: Vec<RunFeatures> = parallel(&jobs, threads, |j| {
        let f = simulate(j, duration, &fspec, &plan).unwrap_or_else(|e| panic!("{}: {e}", j.name));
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
    let model = train(&fspec, &train_feats, &names, &opts, Some(&base)).expect("training");
    let bank = bank_for(&model).expect("bank").expect("baseline");
    let by_model = LocateOptions {
        method: Locate::Model,
        ..LocateOptions::default()
    };
    let by_msd = LocateOptions {
        method: Locate::Msd,
        ..LocateOptions::default()
    };
    let mut rows = Vec::new();
    for (j, f) in jobs.iter().zip(&feats).filter(|(j, _)| j.group != "train") {
        let v = diagnose(&model, f, None, &by_model, Some(&bank)).expect("diagnose");
        let rule = from_msds(&model, &msds(&model, f), None, &by_msd, None);
        let loc = v.location.as_ref();
        rows.push(json!({
            "name": j.name, "group": j.group,
            "mesh": j.spec.shaft.elements_per_segment.clone(),
            "true_segment": j.truth.map(|(c, _)| c.segment.index() + 1),
            "true_position": j.truth.map(|(c, _)| c.position.name()),
            "true_xi": j.truth.map(|(_, xi)| xi),
            "detected": v.faulty,
            "segment": loc.map(|l| l.segment),
            "position": loc.map(|l| l.position.name()),
            "xi_estimate": v.model_fit.as_ref().filter(|_| v.faulty).map(|m| m.hypotheses[0].xi),
            "msd_rule_segment": rule.location.as_ref().map(|l| l.segment),
            "msd_rule_position": rule.location.as_ref().map(|l| l.position.name()),
            "msd": v.networks.iter().map(|n| n.msd).collect::<Vec<_>>(),
            "nn_alarm": v.networks.iter().any(|n| n.alarm),
            "model_alarm": v.model_alarm,
            "model_p": v.model_fit.as_ref().map(|m| m.p_value),
            "model_statistic": v.model_fit.as_ref().map(|m| m.statistic),
        }));
    }
    let out = json!({"seeds": seeds, "sweep_seeds": sweep_seeds, "duration_s": duration, "train_runs": n_train, "wall_s": t0.elapsed().as_secs_f64(), "kappa": model.signature.as_ref().map(|s| s.kappa), "runs": rows});
    println!("{}", serde_json::to_string_pretty(&out).expect("json"));
    eprintln!("study: {:.0} s", t0.elapsed().as_secs_f64());
}
