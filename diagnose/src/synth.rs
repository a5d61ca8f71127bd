//! Synthetic runs from the model core, for development and tests before
//! (or beside) cosim data: the sampled loop `RotorAmbSystem::sampled_loop(
//! Model::Full, GaussSeidel, h)` that the FMUs reproduce bit for bit,
//! recorded in cosim's column convention (`time`, `d1_y`..`d4_vz`,
//! `controller.x_y1_1`..`controller.x_z4_6`) with a sidecar `<name>.json`
//! holding the seed and the true fault.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use rotor_core::fault::{FaultPosition, ShaftFault};
use rotor_core::params::PlantParameters;
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::stepper::Ordering;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};
use serde_json::json;

use crate::error::{Error, Result};

/// The recorded columns after `time`.
pub fn columns() -> Vec<String> {
    let mut c = Vec::new();
    for q in ["y", "z", "vy", "vz"] {
        for d in 1..=4 {
            c.push(format!("d{d}_{q}"));
        }
    }
    for axis in ["y1", "y4", "z1", "z4"] {
        for k in 1..=6 {
            c.push(format!("controller.x_{axis}_{k}"));
        }
    }
    c
}

/// One synthetic case.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub spec: RotorSpec,
    pub seed: u64,
    pub duration_s: f64,
    /// Communication step [s].
    pub step_s: f64,
    /// Record every `decimation`-th step.
    pub decimation: usize,
}

impl Case {
    /// A healthy run on the paper's s2 mesh twin of `fault` (same mesh as the faulty run).
    pub fn healthy(name: &str, seed: u64, duration_s: f64) -> Case {
        Case {
            name: name.into(),
            spec: PaperCase {
                segment: Segment::S2,
                position: FaultPosition::Centre,
            }
            .apply_healthy(&RotorSpec::default()),
            seed,
            duration_s,
            step_s: 1e-4,
            decimation: 2,
        }
    }

    /// A fault in `segment` at `position` with xi_s = xi_b = `xi`, L_d = 0.02 m, on the paper's mesh.
    pub fn fault(
        name: &str,
        segment: Segment,
        position: FaultPosition,
        xi: f64,
        seed: u64,
        duration_s: f64,
    ) -> Case {
        let mut spec = PaperCase { segment, position }.apply(&RotorSpec::default());
        spec.fault = Some(ShaftFault {
            xi_s: xi,
            xi_b: xi,
            ..PaperCase { segment, position }.fault()
        });
        Case {
            name: name.into(),
            spec,
            seed,
            duration_s,
            step_s: 1e-4,
            decimation: 2,
        }
    }

    /// Simulates and writes `<dir>/<name>.csv` and `<dir>/<name>.json`.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        let mut spec = self.spec.clone();
        spec.noise.seed = self.seed;
        let sys = RotorAmbSystem::from_spec(&spec)?;
        let mut lp = sys.sampled_loop(Model::Full, Ordering::GaussSeidel, self.step_s)?;
        let path = dir.join(format!("{}.csv", self.name));
        let file = std::fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
        let mut w = std::io::BufWriter::with_capacity(1 << 16, file);
        let mut line = String::from("\"time\"");
        for c in columns() {
            let _ = write!(line, ",\"{c}\"");
        }
        line.push('\n');
        let steps = (self.duration_s / self.step_s).round() as u64;
        let dec = self.decimation.max(1) as u64;
        for k in 1..=steps {
            lp.step()?;
            if k % dec != 0 {
                continue;
            }
            let _ = write!(line, "{}", lp.time());
            for v in lp.plant.disc_signals() {
                let _ = write!(line, ",{v}");
            }
            for v in lp.controller.states() {
                let _ = write!(line, ",{v}");
            }
            line.push('\n');
            w.write_all(line.as_bytes())
                .map_err(|e| Error::io(&path, e))?;
            line.clear();
        }
        w.write_all(line.as_bytes())
            .and_then(|()| w.flush())
            .map_err(|e| Error::io(&path, e))?;
        let params = PlantParameters::from_spec(&spec);
        let faults = spec.true_faults()?;
        let side = json!({
            "complete": true,
            "name": self.name,
            "tool": {"name": "diagnose synth", "version": env!("CARGO_PKG_VERSION")},
            "seed": self.seed,
            "step_s": self.step_s,
            "decimation": self.decimation,
            "duration_s": self.duration_s,
            "parameters": {"plant": params.to_json()},
            "fault": faults.first(),
            "faults": faults,
        });
        let sp = dir.join(format!("{}.json", self.name));
        std::fs::write(
            &sp,
            serde_json::to_string_pretty(&side).unwrap_or_default() + "\n",
        )
        .map_err(|e| Error::io(&sp, e))?;
        Ok(path)
    }
}

/// Where each signal of `plan` is in a row of the sampled loop
/// ([`columns`]: the disc signals, then the controller states).
pub fn loop_columns(plan: &crate::features::FeaturePlan) -> Result<Vec<usize>> {
    let cols = columns();
    plan.signals
        .iter()
        .map(|sig| {
            cols.iter()
                .position(|c| c == sig || c.strip_prefix("controller.") == Some(sig.as_str()))
                .ok_or_else(|| Error::Diagnosis(format!("no signal {sig} in the sampled loop")))
        })
        .collect()
}

/// Features of one run of the sampled loop (Gauss-Seidel, step `h`, every
/// `decimation`-th step recorded) fed straight into the correlators, as
/// the studies do (a campaign of CSV files would be tens of GB). One set of
/// features per entry of `noise_sd`: that level of white measurement noise
/// (standard deviation per signal of `plan.signals`, 0 for none) added to
/// the same trajectory, from a stream seeded by the run's seed and the level.
#[allow(clippy::too_many_arguments)]
pub fn simulate_features(
    spec: &RotorSpec,
    name: &str,
    seed: u64,
    duration_s: f64,
    h: f64,
    decimation: u64,
    fspec: &crate::features::FeatureSpec,
    plan: &crate::features::FeaturePlan,
    noise_sd: &[Vec<f64>],
) -> Result<Vec<crate::features::RunFeatures>> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut s = spec.clone();
    s.noise.seed = seed;
    let sys = RotorAmbSystem::from_spec(&s)?;
    let mut lp = sys.sampled_loop(Model::Full, Ordering::GaussSeidel, h)?;
    let pick = loop_columns(plan)?;
    let mut corr: Vec<_> = noise_sd.iter().map(|_| plan.correlator()).collect();
    let mut rng: Vec<rand_chacha::ChaCha8Rng> = (0..noise_sd.len())
        .map(|k| {
            rand_chacha::ChaCha8Rng::seed_from_u64(
                seed.wrapping_mul(1_000_003).wrapping_add(k as u64),
            )
        })
        .collect();
    let steps = (duration_s / h).round() as u64;
    let mut row = [0.0; 40];
    let mut vals = vec![0.0; pick.len()];
    for k in 1..=steps {
        lp.step()?;
        if k % decimation != 0 || lp.time() < fspec.skip_s - 1e-9 {
            continue;
        }
        row[..16].copy_from_slice(&lp.plant.disc_signals());
        row[16..].copy_from_slice(lp.controller.states());
        for ((c, sd), r) in corr.iter_mut().zip(noise_sd).zip(&mut rng) {
            for ((v, &i), &sd) in vals.iter_mut().zip(&pick).zip(sd) {
                *v = row[i];
                if sd != 0.0 {
                    let e: f64 = StandardNormal.sample(r);
                    *v += sd * e;
                }
            }
            c.push(&vals);
        }
    }
    let dt = decimation as f64 * h;
    corr.into_iter()
        .map(|c| {
            let c = c.finish().map_err(|e| Error::Diagnosis(e.to_string()))?;
            let mut f = plan.features(fspec, &c, name, dt);
            f.speed_rad_s = Some(s.operation.speed_rad_s);
            f.step_s = Some(h);
            f.ordering = Ordering::GaussSeidel;
            Ok(f)
        })
        .collect()
}
