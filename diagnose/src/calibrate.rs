//! Calibration: the rotor model fitted to healthy runs, so that the
//! model-based location compares a run with *this* rotor, not with its
//! drawing.
//!
//! A real rotor never matches its model file: Young's modulus, the disc
//! masses, the AMB force constant and the damping are known to a few
//! percent, and the probes add noise. The oracle's features are a smooth
//! function of those parameters, so they can be estimated from what the
//! healthy runs show: generalised least squares of the mean healthy model
//! vector on the oracle's, weighted by the inverse covariance of the
//! estimates (the Bartlett covariance the location uses), minimised by
//! Levenberg-Marquardt over the physical parameters with bounds, Jacobians
//! by finite differences of the oracle (and exactly where the features are
//! linear: the force-noise intensity scales every correlation, a probe's
//! white noise adds to its signal's variance at lag 0 only).
//!
//! Identifiability: the weighted Jacobian at the file's values, in relative
//! units, is reduced by pivoted (greedy) subset selection; a parameter
//! joins only if, with it, every chosen parameter keeps a standard error
//! below its bound ([`Options`]). The others are held at the file's value,
//! and the result says so; the singular values of the weighted Jacobian are
//! reported.
//!
//! Goodness of fit: if the model is right, the misfit of the mean of `m`
//! runs has the expectation the healthy runs' leave-one-out misfits measure
//! (their scatter per feature times `N`: the covariance's ridge makes the
//! effective number of degrees of freedom smaller than `N`), less the
//! parameters fitted; the report gives the misfit, that expectation and the
//! z-score, and a warning when they are far apart, when the iteration did
//! not converge or a parameter ends at a bound.

use nalgebra::{DMatrix, DVector};
use rotor_core::closed_loop::LoopSignal;
use rotor_core::RotorSpec;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::features::{FeatureSpec, RunFeatures};
use crate::oracle::{predict, Measurement, Weight};
use crate::signature::leave_one_out;
use crate::training::parallel;

/// One calibrated quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Knob {
    YoungsModulus,
    Density,
    DiscMass(usize),
    DiscDiametralInertia(usize),
    DiscPolarInertia(usize),
    AmbForceConstant,
    DiscDamping,
    StiffnessDamping,
    ForceNoise,
    /// White measurement noise on signal `i` of [`FeatureSpec::signals`].
    MeasurementNoise(usize),
}

impl Knob {
    /// Every knob for a feature set: the physical ones, then one noise level
    /// per measured signal (disc displacements and velocities; controller
    /// states are computed, not measured).
    pub fn all(spec: &FeatureSpec) -> Vec<Knob> {
        let mut k = vec![Knob::YoungsModulus, Knob::Density];
        for d in 0..4 {
            k.push(Knob::DiscMass(d));
        }
        for d in 0..4 {
            k.push(Knob::DiscDiametralInertia(d));
        }
        for d in 0..4 {
            k.push(Knob::DiscPolarInertia(d));
        }
        k.extend([
            Knob::AmbForceConstant,
            Knob::DiscDamping,
            Knob::StiffnessDamping,
            Knob::ForceNoise,
        ]);
        for (i, s) in spec.signals().iter().enumerate() {
            if LoopSignal::parse(s).is_some_and(LoopSignal::is_measurement) {
                k.push(Knob::MeasurementNoise(i));
            }
        }
        k
    }

    /// The rotor-file field (dotted), or `measurement_noise.<signal>`.
    pub fn field(self, signals: &[String]) -> String {
        match self {
            Knob::YoungsModulus => "shaft.youngs_modulus_pa".into(),
            Knob::Density => "shaft.density_kg_m3".into(),
            Knob::DiscMass(d) => format!("discs[{d}].mass_kg"),
            Knob::DiscDiametralInertia(d) => format!("discs[{d}].diametral_inertia_kg_m2"),
            Knob::DiscPolarInertia(d) => format!("discs[{d}].polar_inertia_kg_m2"),
            Knob::AmbForceConstant => "amb.force_constant_n_m2_a2".into(),
            Knob::DiscDamping => "damping.disc_viscous_n_s_m".into(),
            Knob::StiffnessDamping => "damping.stiffness_proportional_s".into(),
            Knob::ForceNoise => "noise.intensity_n2_s".into(),
            Knob::MeasurementNoise(i) => format!("measurement_noise.{}", signals[i]),
        }
    }

    pub fn unit(self, signals: &[String]) -> &'static str {
        match self {
            Knob::YoungsModulus => "Pa",
            Knob::Density => "kg/m3",
            Knob::DiscMass(_) => "kg",
            Knob::DiscDiametralInertia(_) | Knob::DiscPolarInertia(_) => "kg m2",
            Knob::AmbForceConstant => "N m2/A2",
            Knob::DiscDamping => "N s/m",
            Knob::StiffnessDamping => "s",
            Knob::ForceNoise => "N2 s",
            Knob::MeasurementNoise(i) => {
                if signals[i].contains("_v") {
                    "m2/s2"
                } else {
                    "m2"
                }
            }
        }
    }

    pub fn is_noise(self) -> bool {
        matches!(self, Knob::MeasurementNoise(_))
    }

    fn get(self, s: &RotorSpec, noise: &[f64]) -> f64 {
        match self {
            Knob::YoungsModulus => s.shaft.youngs_modulus_pa,
            Knob::Density => s.shaft.density_kg_m3,
            Knob::DiscMass(d) => s.discs[d].mass_kg,
            Knob::DiscDiametralInertia(d) => s.discs[d].diametral_inertia_kg_m2,
            Knob::DiscPolarInertia(d) => s.discs[d].polar_inertia_kg_m2,
            Knob::AmbForceConstant => s.amb.force_constant_n_m2_a2,
            Knob::DiscDamping => s.damping.disc_viscous_n_s_m,
            Knob::StiffnessDamping => s.damping.stiffness_proportional_s,
            Knob::ForceNoise => s.noise.intensity_n2_s,
            Knob::MeasurementNoise(i) => noise[i],
        }
    }

    fn set(self, s: &mut RotorSpec, noise: &mut [f64], v: f64) {
        match self {
            Knob::YoungsModulus => s.shaft.youngs_modulus_pa = v,
            Knob::Density => s.shaft.density_kg_m3 = v,
            Knob::DiscMass(d) => s.discs[d].mass_kg = v,
            Knob::DiscDiametralInertia(d) => s.discs[d].diametral_inertia_kg_m2 = v,
            Knob::DiscPolarInertia(d) => s.discs[d].polar_inertia_kg_m2 = v,
            Knob::AmbForceConstant => s.amb.force_constant_n_m2_a2 = v,
            Knob::DiscDamping => s.damping.disc_viscous_n_s_m = v,
            Knob::StiffnessDamping => s.damping.stiffness_proportional_s = v,
            Knob::ForceNoise => s.noise.intensity_n2_s = v,
            Knob::MeasurementNoise(i) => noise[i] = v,
        }
    }
}

/// Settings of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Levenberg-Marquardt iterations at most.
    pub max_iter: usize,
    /// A physical parameter is identifiable when its relative standard error
    /// is below this (0.02: known to 2 %).
    pub max_relative_se: f64,
    /// A noise level is identifiable when its standard error, as a fraction
    /// of its signal's variance, is below this.
    pub max_noise_se: f64,
    /// Bounds of a physical parameter, relative to the file's value.
    pub bounds: (f64, f64),
    /// Relative step of the finite-difference Jacobian.
    pub step: f64,
    pub threads: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iter: 25,
            max_relative_se: 0.02,
            max_noise_se: 0.01,
            bounds: (0.5, 2.0),
            step: 1e-4,
            threads: crate::runargs::threads(),
        }
    }
}

/// One estimate beside the file's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub field: String,
    pub unit: String,
    pub nominal: f64,
    pub value: f64,
    /// Standard error (`None` when held).
    pub se: Option<f64>,
    /// `false`: the data cannot determine it; held at the file's value.
    pub identified: bool,
    pub at_bound: bool,
}

/// The calibrated model and how well it fits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    #[serde(skip)]
    pub rotor: RotorSpec,
    /// Variance per sample of the white measurement noise on each signal of
    /// [`FeatureSpec::signals`].
    pub noise_var: Vec<f64>,
    pub estimates: Vec<Estimate>,
    pub runs: usize,
    pub features: usize,
    /// Misfit of the file's model and of the calibrated one (chi-square
    /// units for the mean of the runs, covariance scaled by `kappa`).
    pub misfit_nominal: f64,
    pub misfit: f64,
    /// Its expectation if the calibrated model were right: the healthy runs'
    /// own scatter per feature times `N`, less the parameters fitted.
    pub dof: f64,
    /// `(misfit - dof) / sqrt(2 dof)`.
    pub z: f64,
    pub kappa: f64,
    pub iterations: usize,
    pub converged: bool,
    /// Singular values of the weighted Jacobian (relative units), largest first.
    pub singular_values: Vec<f64>,
    pub warnings: Vec<String>,
    /// Wall time [s] (not written: a model file depends on its inputs only).
    #[serde(skip)]
    pub seconds: f64,
}

/// The vector of the knobs' scaled values: relative to the file's value for
/// the physical ones, fraction of the signal's variance for noise levels.
struct Scaling {
    knobs: Vec<Knob>,
    nominal: Vec<f64>,
    /// The variance of each signal in the file's model (noise scale).
    variance: Vec<f64>,
}

impl Scaling {
    fn apply(&self, base: &RotorSpec, noise0: &[f64], x: &[f64]) -> (RotorSpec, Vec<f64>) {
        let mut s = base.clone();
        let mut noise = noise0.to_vec();
        for (k, (&knob, &v)) in self.knobs.iter().zip(x).enumerate() {
            let value = match knob {
                Knob::MeasurementNoise(i) => v * self.variance[i],
                _ => v * self.nominal[k],
            };
            knob.set(&mut s, &mut noise, value);
        }
        (s, noise)
    }
}

/// Fits `nominal` (at the runs' speed) to the healthy `runs` (module doc).
pub fn calibrate(
    nominal: &RotorSpec,
    spec: &FeatureSpec,
    measurement: &Measurement,
    runs: &[RunFeatures],
    opts: &Options,
) -> Result<Calibration> {
    let t0 = std::time::Instant::now();
    if runs.len() < 2 {
        return Err(Error::Diagnosis(format!(
            "calibration: {} healthy run(s); it needs at least 2 (their scatter scales the covariance)",
            runs.len()
        )));
    }
    // On the candidate bank's mesh: the fit must not absorb a coarser mesh's
    // error into parameters that the bank then applies to a finer one.
    let mut on_mesh = nominal.clone();
    for e in &mut on_mesh.shaft.elements_per_segment {
        *e = (*e).max(crate::signature::ORACLE_ELEMENTS);
    }
    let nominal = &on_mesh;
    let signals = spec.signals();
    let knobs = Knob::all(spec);
    // The file's measurement noise (its `[measurement_noise]` table) is the
    // start and the value of a level held as unidentifiable.
    let noise0 = if measurement.noise_var.len() == signals.len() {
        measurement.noise_var.clone()
    } else {
        vec![0.0; signals.len()]
    };
    let start = predict(
        nominal,
        spec,
        &Measurement {
            noise_var: noise0.clone(),
            ..measurement.clone()
        },
        true,
    )?;
    let variance: Vec<f64> = {
        // R_ss(0) of each signal in the file's model: the noise levels' scale.
        let sys = rotor_core::RotorAmbSystem::from_spec(nominal)?;
        let cl = sys.closed_loop(rotor_core::Model::Full, nominal.operation.speed_rad_s)?;
        let q = &cl.b_force * sys.noise_intensity() * cl.b_force.transpose();
        let p = rotor_core::correlation::stationary_covariance(&cl.a, &q)?;
        let c = cl.output_matrix(&signals)?;
        let r = &c * p * c.transpose();
        (0..signals.len()).map(|i| r[(i, i)]).collect()
    };
    let scaling = Scaling {
        nominal: knobs.iter().map(|k| k.get(nominal, &noise0)).collect(),
        knobs: knobs.clone(),
        variance,
    };
    let mut weight = Weight::new(start.covariance.as_ref().expect("asked for"))?;
    let (mean, j0) = leave_one_out(&weight, runs);
    let nf = mean.len();
    if nf != start.features.len() {
        return Err(Error::Diagnosis(format!(
            "calibration: {} features in the runs, {} in the model",
            nf,
            start.features.len()
        )));
    }
    let n_samples = runs.iter().map(|r| r.n as f64).sum::<f64>() / runs.len() as f64;
    // The healthy runs' own scatter per feature (1 if the oracle's
    // covariance were exact; less: the ridge makes it conservative).
    let mut scatter = j0.iter().sum::<f64>() / runs.len() as f64 / nf as f64;
    let mut kappa = scatter.max(1.0);
    let mvec = DVector::from_column_slice(&mean);
    let p = knobs.len();
    let mut x: Vec<f64> = knobs
        .iter()
        .map(|k| match k {
            Knob::MeasurementNoise(i) => (noise0[*i] / scaling.variance[*i]).clamp(0.0, 1.0),
            _ => 1.0,
        })
        .collect();
    let lower: Vec<f64> = knobs
        .iter()
        .map(|k| if k.is_noise() { 0.0 } else { opts.bounds.0 })
        .collect();
    let upper: Vec<f64> = knobs
        .iter()
        .map(|k| if k.is_noise() { 1.0 } else { opts.bounds.1 })
        .collect();

    // The prediction, and the residual whitened to chi-square units.
    let predict_at = |x: &[f64]| -> Result<Vec<f64>> {
        let (s, noise) = scaling.apply(nominal, &noise0, x);
        let m = Measurement {
            noise_var: noise,
            ..measurement.clone()
        };
        Ok(predict(&s, spec, &m, false)?.features)
    };
    let wscale = |kappa: f64| (n_samples * runs.len() as f64 / kappa).sqrt();
    let residual = |w: &Weight, kappa: f64, f: &[f64]| -> DVector<f64> {
        w.whiten(&(&mvec - DVector::from_column_slice(f))) * wscale(kappa)
    };
    // Columns of the Jacobian of the prediction in the scaled units.
    let layout = crate::oracle::Layout::new(spec);
    let jacobian = |x: &[f64], f: &[f64], free: &[usize]| -> Result<DMatrix<f64>> {
        let cols: Vec<Result<Vec<f64>>> = parallel(free, opts.threads, |&k| match knobs[k] {
            Knob::MeasurementNoise(i) => {
                // d f / d(sigma_i^2 / var_i): lag 0 of every combo with the auto part (i, i).
                let mut col = vec![0.0; nf];
                for (ci, combo) in layout.combos.iter().enumerate() {
                    let w: f64 = combo
                        .parts
                        .iter()
                        .filter(|(a, b, _)| a == b && *a == signals[i])
                        .map(|(_, _, s)| *s)
                        .sum();
                    col[ci * layout.lags] = w / combo.parts.len() as f64 * scaling.variance[i];
                }
                Ok(col)
            }
            _ => {
                let h = opts.step * x[k].abs().max(1e-3);
                let mut xp = x.to_vec();
                xp[k] += h;
                let fp = predict_at(&xp)?;
                Ok(fp.iter().zip(f).map(|(a, b)| (a - b) / h).collect())
            }
        });
        let mut jm = DMatrix::zeros(nf, free.len());
        for (c, col) in cols.into_iter().enumerate() {
            jm.column_mut(c).copy_from_slice(&col?);
        }
        Ok(jm)
    };

    // Identifiability at the file's values.
    let all: Vec<usize> = (0..p).collect();
    let f_nom = start.features.clone();
    let r_nom = residual(&weight, kappa, &f_nom);
    let misfit_nominal = r_nom.norm_squared();
    let jw_all = weight.whiten_matrix(&jacobian(&x, &f_nom, &all)?) * wscale(kappa);
    let singular_values = {
        let mut sv: Vec<f64> = jw_all
            .clone()
            .svd(false, false)
            .singular_values
            .iter()
            .copied()
            .collect();
        sv.sort_by(|a, b| b.total_cmp(a));
        sv
    };
    let free = select_identifiable(&jw_all, &knobs, opts);
    let held: Vec<usize> = (0..p).filter(|k| !free.contains(k)).collect();

    // Levenberg-Marquardt over the identifiable knobs, projected on the bounds.
    let mut warnings = Vec::new();
    let mut iterations = 0;
    let mut converged = false;
    let mut cov_final: Option<DMatrix<f64>> = None;
    for pass in 0..2 {
        let mut f = predict_at(&x)?;
        let mut r = residual(&weight, kappa, &f);
        let mut cost = r.norm_squared();
        let mut mu = 1e-3;
        converged = false;
        for _ in 0..opts.max_iter {
            iterations += 1;
            let jw = weight.whiten_matrix(&jacobian(&x, &f, &free)?) * wscale(kappa);
            let jtj = jw.transpose() * &jw;
            // r = m - f(x): r(x + d) ~ r - J d, so d = (J^T J)^-1 J^T r.
            let g = jw.transpose() * &r;
            let mut accepted = false;
            while mu < 1e10 {
                let mut a = jtj.clone();
                for i in 0..free.len() {
                    a[(i, i)] += mu * jtj[(i, i)].max(1e-12);
                }
                let Some(step) = a.cholesky().map(|c| c.solve(&g)) else {
                    mu *= 10.0;
                    continue;
                };
                let mut xt = x.clone();
                for (i, &k) in free.iter().enumerate() {
                    xt[k] = (x[k] + step[i]).clamp(lower[k], upper[k]);
                }
                let ft = predict_at(&xt);
                let Ok(ft) = ft else {
                    // A parameter set the closed loop cannot take (unstable): a smaller step.
                    mu *= 10.0;
                    continue;
                };
                let rt = residual(&weight, kappa, &ft);
                let ct = rt.norm_squared();
                if ct < cost {
                    // A decrease of the misfit by less than 0.01 (chi-square
                    // units) changes no estimate by a hundredth of its
                    // standard error: done.
                    let gain = cost - ct;
                    x = xt;
                    f = ft;
                    r = rt;
                    cost = ct;
                    mu = (mu * 0.3).max(1e-12);
                    accepted = true;
                    if gain < 0.01 {
                        converged = true;
                    }
                    break;
                }
                mu *= 10.0;
            }
            if !accepted {
                // No step lowers the misfit: a minimum (to the model's resolution).
                converged = true;
            }
            if converged {
                break;
            }
        }
        if pass == 0 {
            // The covariance (and kappa) at the calibrated model, then polish.
            let (s, noise) = scaling.apply(nominal, &noise0, &x);
            let m = Measurement {
                noise_var: noise,
                ..measurement.clone()
            };
            let pr = predict(&s, spec, &m, true)?;
            weight = Weight::new(pr.covariance.as_ref().expect("asked for"))?;
            let (_, j0) = leave_one_out(&weight, runs);
            scatter = j0.iter().sum::<f64>() / runs.len() as f64 / nf as f64;
            kappa = scatter.max(1.0);
            cov_final = pr.covariance;
        }
    }
    let _ = cov_final;
    let f = predict_at(&x)?;
    let r = residual(&weight, kappa, &f);
    let misfit = r.norm_squared();
    let jw = weight.whiten_matrix(&jacobian(&x, &f, &free)?) * wscale(kappa);
    let cov_x = (jw.transpose() * &jw).try_inverse();
    if !converged {
        warnings.push(format!(
            "the fit did not converge in {} iterations: the estimates are the last iterate",
            opts.max_iter
        ));
    }
    let (spec_out, noise_var) = scaling.apply(nominal, &noise0, &x);
    let mut estimates = Vec::with_capacity(p);
    for (k, &knob) in knobs.iter().enumerate() {
        let identified = free.contains(&k);
        let scale = match knob {
            Knob::MeasurementNoise(i) => scaling.variance[i],
            _ => scaling.nominal[k],
        };
        let se = match (&cov_x, free.iter().position(|&j| j == k)) {
            (Some(c), Some(i)) => Some(c[(i, i)].max(0.0).sqrt() * scale),
            _ => None,
        };
        let at_bound =
            identified && !knob.is_noise() && (x[k] <= lower[k] + 1e-9 || x[k] >= upper[k] - 1e-9);
        if at_bound {
            warnings.push(format!(
                "{} ended at its bound ({:.3} x the file's value): the model cannot explain the runs within +-{:.0} %",
                knob.field(&signals),
                x[k],
                100.0 * (opts.bounds.1 - 1.0)
            ));
        }
        estimates.push(Estimate {
            field: knob.field(&signals),
            unit: knob.unit(&signals).into(),
            nominal: if knob.is_noise() {
                0.0
            } else {
                scaling.nominal[k]
            },
            value: knob.get(&spec_out, &noise_var),
            se,
            identified,
            at_bound,
        });
    }
    // Its expectation if the model were right: the healthy runs' scatter
    // measures tr(Sigma_ridge^-1 Sigma_true) (the covariance's ridge makes it
    // less than N), less the parameters fitted.
    let dof = (scatter / kappa * nf as f64 - free.len() as f64).max(1.0);
    let z = (misfit - dof) / (2.0 * dof).sqrt();
    if z.abs() > 5.0 {
        warnings.push(format!(
            "misfit {misfit:.0} against {dof:.0} expected (z = {z:.1}): {}",
            if z > 0.0 {
                "the model does not explain the runs to their precision (a structural difference: mesh, bearings, a fault in a healthy run?)"
            } else {
                "the runs scatter less than the covariance allows (it is conservative: its ridge and kappa >= 1)"
            }
        ));
    }
    if !held.is_empty() {
        let names: Vec<String> = held.iter().map(|&k| knobs[k].field(&signals)).collect();
        let _ = names;
    }
    Ok(Calibration {
        rotor: spec_out,
        noise_var,
        estimates,
        runs: runs.len(),
        features: nf,
        misfit_nominal,
        misfit,
        dof,
        z,
        kappa,
        iterations,
        converged,
        singular_values,
        warnings,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Greedy pivoted subset selection on the weighted Jacobian (columns in
/// scaled units): take the column with the most information left after
/// projecting out the chosen ones; keep it if every chosen parameter's
/// standard error stays below its bound with it, else hold it.
fn select_identifiable(jw: &DMatrix<f64>, knobs: &[Knob], opts: &Options) -> Vec<usize> {
    let p = knobs.len();
    let bound = |k: usize| {
        if knobs[k].is_noise() {
            opts.max_noise_se
        } else {
            opts.max_relative_se
        }
    };
    let mut chosen: Vec<usize> = Vec::new();
    let mut rest: Vec<usize> = (0..p).collect();
    while !rest.is_empty() {
        // Residual norms of the remaining columns after projection on the chosen.
        let q = if chosen.is_empty() {
            None
        } else {
            let m =
                DMatrix::from_columns(&chosen.iter().map(|&k| jw.column(k)).collect::<Vec<_>>());
            Some(m.qr().q())
        };
        let residual_norm = |k: usize| {
            let c = jw.column(k).into_owned();
            match &q {
                Some(q) => (&c - q * (q.transpose() * &c)).norm(),
                None => c.norm(),
            }
        };
        let (pos, &k) = rest
            .iter()
            .enumerate()
            .max_by(|a, b| residual_norm(*a.1).total_cmp(&residual_norm(*b.1)))
            .expect("non-empty");
        rest.remove(pos);
        let mut trial = chosen.clone();
        trial.push(k);
        let m = DMatrix::from_columns(&trial.iter().map(|&j| jw.column(j)).collect::<Vec<_>>());
        let ok = (m.transpose() * &m).try_inverse().is_some_and(|c| {
            trial
                .iter()
                .enumerate()
                .all(|(i, &j)| c[(i, i)] >= 0.0 && c[(i, i)].sqrt() <= bound(j))
        });
        if ok {
            chosen.push(k);
        }
    }
    chosen.sort_unstable();
    chosen
}

impl Calibration {
    /// The held parameters' fields.
    pub fn held(&self) -> Vec<&str> {
        self.estimates
            .iter()
            .filter(|e| !e.identified)
            .map(|e| e.field.as_str())
            .collect()
    }

    /// The calibrated rotor as a rotor file that `--rotor` accepts, each
    /// estimate commented with its standard error and the file's value.
    pub fn to_toml(&self, source: &str) -> String {
        let mut out = format!(
            "# Calibrated by `diagnose calibrate` from {} healthy runs of the rotor {source}.\n\
             # Misfit {:.1} for {:.0} expected (z = {:.1}; the file's values: {:.1}); {} iterations{}.\n\
             # Each estimated value: +- its standard error, and the file's value. Held at the\n\
             # file's value (the runs cannot determine them): {}.\n",
            self.runs,
            self.misfit,
            self.dof,
            self.z,
            self.misfit_nominal,
            self.iterations,
            if self.converged { "" } else { ", NOT converged" },
            {
                let h = self.held();
                if h.is_empty() {
                    "none".to_string()
                } else {
                    h.join(", ")
                }
            }
        );
        for w in &self.warnings {
            out.push_str(&format!("# WARNING: {w}\n"));
        }
        out.push('\n');
        let mut spec = self.rotor.clone();
        spec.measurement_noise = self
            .estimates
            .iter()
            .zip(self.noise_var_by_field())
            .filter_map(|(e, v)| v.map(|(name, var)| (e, name, var)))
            .filter(|(e, _, _)| e.identified)
            .map(|(_, name, var)| (name, var))
            .collect();
        let text = spec.to_toml_string();
        // Comment every estimated field where it is written.
        let mut table = String::new();
        let mut disc: Option<usize> = None;
        for line in text.lines() {
            let t = line.trim();
            if t.starts_with("[[") {
                table = t.trim_matches(|c| c == '[' || c == ']').to_string();
                disc = Some(disc.map_or(0, |d| d + 1));
            } else if t.starts_with('[') {
                table = t.trim_matches(|c| c == '[' || c == ']').to_string();
            }
            let comment = t.split_once(" = ").and_then(|(key, _)| {
                let field = match (table.as_str(), disc) {
                    ("discs", Some(d)) => format!("discs[{d}].{key}"),
                    ("", _) => key.to_string(),
                    (tb, _) => format!("{tb}.{key}"),
                };
                self.estimates.iter().find(|e| e.field == field).map(|e| {
                    if e.identified {
                        format!(
                            "  # +- {:.3e} (file: {:e})",
                            e.se.unwrap_or(f64::NAN),
                            e.nominal
                        )
                    } else {
                        "  # held at the file's value".to_string()
                    }
                })
            });
            out.push_str(line);
            if let Some(c) = comment {
                out.push_str(&c);
            }
            out.push('\n');
        }
        out
    }

    /// `(signal name, variance)` for each estimate that is a noise level.
    fn noise_var_by_field(&self) -> Vec<Option<(String, f64)>> {
        self.estimates
            .iter()
            .map(|e| {
                e.field
                    .strip_prefix("measurement_noise.")
                    .map(|s| (s.to_string(), e.value))
            })
            .collect()
    }
}
