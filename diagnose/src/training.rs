//! Training the four networks on healthy runs, and the cross-validated
//! healthy MSDs the detection threshold comes from.
//!
//! One sample per lag and run: inputs at `tau_k` -> output at `tau_k`.
//! Per network: z-score inputs and output on the training samples, hold out
//! whole runs for validation (samples of one run are strongly correlated,
//! so a random split of lags would not see overfitting of that run's
//! estimation noise), train `restarts` seeded initialisations by
//! Levenberg-Marquardt with early stopping, keep the best validation error.
//!
//! Threshold: every healthy run gets MSDs from networks trained without it
//! (leave-one-out up to `max_folds` runs, else `max_folds`-fold). A new
//! run's MSD is the geometric mean of its MSDs under these same fold
//! networks ([`Model::msds`]), so that it and the healthy reference come from
//! the same networks. The final networks, trained on all runs, are kept as
//! the paper's single network per node but do not set the verdict: one of
//! them may generalise worse than its folds (a restart landing elsewhere),
//! and then every later run of that machine is scored against a reference
//! it does not belong to. On the robustness study (20 machines, 6 healthy
//! test runs each) this moved the healthy runs alarmed from 10, 7 and 3 of
//! 120 to 10, 5 and 2 at 0, 5 and 20 % sensor noise; the rest are machines
//! whose six training runs happened to leave one network's reference too
//! tight (three test runs of each of two machines alarming on A4).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use nalgebra::{DMatrix, DVector};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::features::{FeatureSpec, RunFeatures};
use crate::model::{CvRun, HealthyStats, Model, MsdStats, Network, TrainingInfo};
use crate::nn::{lm, Data, LmOptions, Mlp, Normalizer};

#[derive(Debug, Clone)]
pub struct TrainOptions {
    pub seed: u64,
    pub restarts: usize,
    pub hidden: Vec<usize>,
    pub lm: LmOptions,
    /// Share of the runs held out for early stopping (at least one run).
    pub validation_fraction: f64,
    /// Leave-one-out up to this many runs, else this many folds.
    pub max_folds: usize,
    /// Family-wise false-alarm rate of the stored thresholds.
    pub false_alarm: f64,
    pub threads: usize,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            seed: 1,
            restarts: 4,
            hidden: vec![10, 10],
            lm: LmOptions::default(),
            validation_fraction: 0.25,
            max_folds: 10,
            false_alarm: 0.05,
            threads: std::thread::available_parallelism()
                .map_or(1, |n| n.get())
                .min(4),
        }
    }
}

/// Fewest healthy runs: each cross-validation fold then trains on two.
pub const MIN_RUNS: usize = 3;

/// splitmix64 of a tuple: independent seeds per fold, network and restart.
pub fn derive_seed(seed: u64, parts: &[u64]) -> u64 {
    let mut x = seed;
    for &p in parts {
        x ^= p
            .wrapping_add(0x9e37_79b9_7f4a_7c15)
            .wrapping_add(x << 6)
            .wrapping_add(x >> 2);
        let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        x = z ^ (z >> 31);
    }
    x
}

fn data(runs: &[&RunFeatures], net: usize, in_norm: &[Normalizer], out_norm: &Normalizer) -> Data {
    let rows: usize = runs.iter().map(|r| r.nets[net].y.len()).sum();
    let ni = in_norm.len();
    let mut x = DMatrix::zeros(rows, ni);
    let mut y = DVector::zeros(rows);
    let mut i = 0;
    for r in runs {
        let s = &r.nets[net];
        for (xs, ys) in s.x.iter().zip(&s.y) {
            for j in 0..ni {
                x[(i, j)] = in_norm[j].apply(xs[j]);
            }
            y[i] = out_norm.apply(*ys);
            i += 1;
        }
    }
    Data { x, y }
}

/// Trains network `net` of `spec` on `runs`.
pub fn fit_network(
    spec: &FeatureSpec,
    runs: &[&RunFeatures],
    net: usize,
    opts: &TrainOptions,
    seed: u64,
) -> Network {
    let def = &spec.networks[net];
    // Validation runs: a seeded choice, at least one, never all.
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(derive_seed(seed, &[0xa11])));
    let n_val = if runs.len() >= 2 {
        ((runs.len() as f64 * opts.validation_fraction).round() as usize).clamp(1, runs.len() - 1)
    } else {
        0
    };
    let (val_idx, train_idx) = order.split_at(n_val);
    let train: Vec<&RunFeatures> = train_idx.iter().map(|&i| runs[i]).collect();
    let val: Vec<&RunFeatures> = val_idx.iter().map(|&i| runs[i]).collect();
    let ni = def.inputs.len();
    let in_norm: Vec<Normalizer> = (0..ni)
        .map(|j| {
            Normalizer::fit(
                train
                    .iter()
                    .flat_map(|r| r.nets[net].x.iter().map(move |x| x[j])),
            )
        })
        .collect();
    let out_norm = Normalizer::fit(train.iter().flat_map(|r| r.nets[net].y.iter().copied()));
    let dt = data(&train, net, &in_norm, &out_norm);
    let dv = (!val.is_empty()).then(|| data(&val, net, &in_norm, &out_norm));
    let mut sizes = vec![ni];
    sizes.extend(&opts.hidden);
    sizes.push(1);
    let mut best: Option<(f64, Mlp, lm::Fit)> = None;
    let mut losses = Vec::with_capacity(opts.restarts);
    for r in 0..opts.restarts.max(1) {
        let mut mlp = Mlp::init(&sizes, derive_seed(seed, &[0xb22, r as u64]));
        let fit = lm::train(&mut mlp, &dt, dv.as_ref(), &opts.lm);
        let loss = fit.val_mse.unwrap_or(fit.train_mse);
        losses.push(loss);
        if best.as_ref().is_none_or(|b| loss < b.0) {
            best = Some((loss, mlp, fit));
        }
    }
    let (_, mlp, fit) = best.expect("at least one restart");
    Network {
        name: def.name.clone(),
        node: def.node,
        input_norm: in_norm,
        output_norm: out_norm,
        mlp,
        fit,
        restart_losses: losses,
        train_runs: train.iter().map(|r| r.name.clone()).collect(),
        validation_runs: val.iter().map(|r| r.name.clone()).collect(),
    }
}

/// Runs `jobs` on `threads` threads; results in job order (deterministic).
pub fn parallel<T: Send, J: Sync>(
    jobs: &[J],
    threads: usize,
    f: impl Fn(&J) -> T + Sync,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<T>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, jobs.len().max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= jobs.len() {
                    break;
                }
                let r = f(&jobs[i]);
                out.lock().expect("no panics in training")[i] = Some(r);
            });
        }
    });
    out.into_inner()
        .expect("no panics in training")
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}

/// Trains the model: cross-validated healthy MSDs, then the final networks;
/// with `rotor`, also the healthy baseline of the model-based location.
pub fn train(
    spec: &FeatureSpec,
    runs: &[RunFeatures],
    paths: &[String],
    opts: &TrainOptions,
    rotor: Option<(&rotor_core::RotorSpec, &crate::oracle::Measurement)>,
) -> Result<Model> {
    Ok(train_with_bank(spec, runs, paths, opts, rotor)?.0)
}

/// [`train`], and the oracle bank its baseline was built with (what
/// `diagnosis::bank_for` would build again from the model).
pub fn train_with_bank(
    spec: &FeatureSpec,
    runs: &[RunFeatures],
    paths: &[String],
    opts: &TrainOptions,
    rotor: Option<(&rotor_core::RotorSpec, &crate::oracle::Measurement)>,
) -> Result<(Model, Option<crate::signature::Bank>)> {
    let mut model = train_networks(spec, runs, paths, opts)?;
    let bank = attach_baseline(&mut model, spec, runs, rotor)?;
    Ok((model, bank))
}

/// [`train_with_bank`] with the model's rotor from `side`, which runs on its
/// own thread while the networks train: the calibration, which takes as
/// long as the networks and does not need them. Same model, bit for bit, as
/// calling `side` first; its error comes first too.
pub fn train_beside<S: Send>(
    spec: &FeatureSpec,
    runs: &[RunFeatures],
    paths: &[String],
    opts: &TrainOptions,
    side: impl FnOnce() -> Result<S> + Send,
    rotor_of: impl FnOnce(&S) -> Option<(&rotor_core::RotorSpec, &crate::oracle::Measurement)>,
) -> Result<(Model, Option<crate::signature::Bank>, S)> {
    let (side, model) = std::thread::scope(|scope| {
        let h = scope.spawn(side);
        let model = train_networks(spec, runs, paths, opts);
        (h.join().expect("no panics in calibration"), model)
    });
    let side = side?;
    let mut model = model?;
    let bank = attach_baseline(&mut model, spec, runs, rotor_of(&side))?;
    Ok((model, bank, side))
}

/// The oracle bank of `rotor` and the healthy baseline of `runs` under it, set in `model`.
fn attach_baseline(
    model: &mut Model,
    spec: &FeatureSpec,
    runs: &[RunFeatures],
    rotor: Option<(&rotor_core::RotorSpec, &crate::oracle::Measurement)>,
) -> Result<Option<crate::signature::Bank>> {
    let bank = match rotor {
        Some((rotor, measurement)) => {
            Some(crate::signature::Bank::build(rotor, spec, measurement)?)
        }
        None => None,
    };
    model.signature = bank
        .as_ref()
        .map(|b| crate::signature::Baseline::from_runs(b, runs));
    Ok(bank)
}

/// The networks and their cross-validated healthy MSDs (no baseline).
fn train_networks(
    spec: &FeatureSpec,
    runs: &[RunFeatures],
    paths: &[String],
    opts: &TrainOptions,
) -> Result<Model> {
    let r = runs.len();
    if r < MIN_RUNS {
        return Err(Error::Diagnosis(format!(
            "{r} healthy run(s): training needs at least {MIN_RUNS} (the threshold comes from each run's MSD under networks trained on the others)"
        )));
    }
    if !(opts.false_alarm > 0.0 && opts.false_alarm < 1.0) {
        return Err(Error::arg(
            "--false-alarm",
            opts.false_alarm,
            "must be in (0, 1)",
        ));
    }
    let dt = runs[0].dt;
    for x in runs {
        if ((x.dt - dt) / dt).abs() > 1e-6 {
            return Err(Error::Diagnosis(format!(
                "healthy runs sampled differently: `{}` every {:e} s, `{}` every {:e} s",
                runs[0].name, dt, x.name, x.dt
            )));
        }
    }
    // Folds: leave-one-out, or max_folds folds of a seeded permutation.
    let k = r.min(opts.max_folds.max(2));
    let mut perm: Vec<usize> = (0..r).collect();
    if k < r {
        perm.shuffle(&mut ChaCha8Rng::seed_from_u64(derive_seed(
            opts.seed,
            &[0xf01d],
        )));
    }
    let fold_of: Vec<usize> = {
        let mut f = vec![0; r];
        for (pos, &i) in perm.iter().enumerate() {
            f[i] = pos % k;
        }
        f
    };
    let nn = spec.networks.len();
    // Jobs (fold, network); fold k = the final model on all runs.
    let jobs: Vec<(usize, usize)> = (0..=k).flat_map(|f| (0..nn).map(move |j| (f, j))).collect();
    let nets = parallel(&jobs, opts.threads, |&(f, j)| {
        let subset: Vec<&RunFeatures> = (0..r)
            .filter(|&i| f == k || fold_of[i] != f)
            .map(|i| &runs[i])
            .collect();
        fit_network(
            spec,
            &subset,
            j,
            opts,
            derive_seed(opts.seed, &[f as u64, j as u64]),
        )
    });
    let mut cv = vec![vec![f64::NAN; nn]; r];
    for (&(f, j), net) in jobs.iter().zip(&nets) {
        if f < k {
            for i in (0..r).filter(|&i| fold_of[i] == f) {
                cv[i][j] = net.msd(&runs[i].nets[j]);
            }
        }
    }
    let per_network: Vec<MsdStats> = (0..nn)
        .map(|j| MsdStats::from_msds(&cv.iter().map(|m| m[j]).collect::<Vec<_>>()))
        .collect();
    let mut folds: Vec<Vec<Network>> = vec![Vec::with_capacity(nn); k];
    let mut finals: Vec<Network> = Vec::with_capacity(nn);
    for (&(f, _), net) in jobs.iter().zip(nets) {
        if f < k {
            folds[f].push(net);
        } else {
            finals.push(net);
        }
    }
    Ok(Model {
        format: crate::model::FORMAT.into(),
        version: crate::model::VERSION,
        created_by: format!("diagnose {}", env!("CARGO_PKG_VERSION")),
        features: spec.clone(),
        dt_s: dt,
        networks: finals,
        folds,
        healthy: HealthyStats {
            method: if k == r {
                "leave-one-out".into()
            } else {
                format!("{k}-fold")
            },
            runs: runs
                .iter()
                .zip(cv)
                .map(|(x, m)| CvRun {
                    name: x.name.clone(),
                    msd: m,
                })
                .collect(),
            per_network,
            false_alarm: opts.false_alarm,
        },
        training: TrainingInfo {
            seed: opts.seed,
            restarts: opts.restarts,
            hidden: opts.hidden.clone(),
            lm: opts.lm,
            validation_fraction: opts.validation_fraction,
            runs: runs
                .iter()
                .zip(paths)
                .map(|(x, p)| (x.name.clone(), p.clone()))
                .collect(),
            samples_per_run: runs.iter().map(|x| x.n).collect(),
        },
        signature: None,
        calibration: None,
    })
}
