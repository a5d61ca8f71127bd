//! Fault location from measured frequency responses (the AMB as exciter).
//!
//! The same idea as the correlation path's model bank ([`crate::signature`]),
//! on FRFs: the model gives each candidate fault's change of the responses a
//! test measures (the sampled loop's `output / injected` on the test's
//! lines, [`rotor_core::analysis::injection`]); the measured change, a test
//! run's FRFs minus those of healthy excited runs, is fitted by each
//! candidate's change scaled by one real factor, weighted by the estimates'
//! variances. The measured healthy baseline carries what the model gets
//! wrong about the healthy machine (its stiffnesses, masses, mesh); only the
//! change has to come from the model.
//!
//! Each candidate's change is taken against the same rotor with the zone
//! healthy (xi = 1), so the extra mesh nodes of the zone are no part of it.

use nalgebra::Complex;
use rotor_core::analysis::injection::injection_loop;
use rotor_core::controller::AXES;
use rotor_core::fault::Axis;
use rotor_core::spec::Segment;
use rotor_core::stepper::Ordering;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};
use serde::Serialize;

use crate::data::{ReadOptions, Run};
use crate::error::{Error, Result};
use crate::excitation::{measure, test_signal, Segmenting};
use crate::signature::{
    faulty_rotor, shaft_grid, Component, Suspect, CANDIDATE_XI, ORACLE_ELEMENTS,
};
use crate::training::parallel;

/// Measured FRFs of one test: per output, per line.
#[derive(Debug, Clone)]
pub struct FrfSet {
    pub run: String,
    /// Excited axis (0..3).
    pub axis: usize,
    pub outputs: Vec<String>,
    pub freq_hz: Vec<f64>,
    pub h: Vec<Vec<Complex<f64>>>,
    /// Variance `E|H1 - H|^2` of each estimate: `|H1|^2 (1 - g^2) / (n g^2)`.
    pub var: Vec<Vec<f64>>,
}

/// The responses a test uses by default: the bearing displacements, the two
/// inner discs and the bearing currents, in the excited axis' plane.
pub fn default_outputs(axis: usize) -> Vec<String> {
    let p = if AXES[axis].starts_with('y') {
        "y"
    } else {
        "z"
    };
    vec![
        format!("bearing_{p}1"),
        format!("bearing_{p}4"),
        format!("d2_{p}"),
        format!("d3_{p}"),
        format!("current_{p}1"),
        format!("current_{p}4"),
    ]
}

/// Reads the FRFs `outputs / injected` of an excitation run.
pub fn measure_set(run: &Run, read: &ReadOptions, outputs: Option<&[String]>) -> Result<FrfSet> {
    let t = test_signal(run)?.clone();
    let axis = AXES
        .iter()
        .position(|a| *a == t.axis)
        .ok_or_else(|| Error::data(&run.path, format!("test signal on unknown axis {}", t.axis)))?;
    let outputs: Vec<String> = outputs.map_or_else(|| default_outputs(axis), <[String]>::to_vec);
    let seg = Segmenting {
        segment_s: None,
        skip_s: None,
        confidence: 0.95,
    };
    let mut set = FrfSet {
        run: run.name.clone(),
        axis,
        outputs: outputs.clone(),
        freq_hz: Vec::new(),
        h: Vec::new(),
        var: Vec::new(),
    };
    for out in &outputs {
        let m = measure(run, read, &t.input_signal, out, seg)?;
        let est = &m.estimate;
        let n = est.n_averages as f64;
        set.freq_hz = m.freq_hz();
        set.h.push(m.bins.iter().map(|&k| est.h1[k]).collect());
        set.var.push(
            m.bins
                .iter()
                .map(|&k| {
                    let g = est.coherence[k].clamp(1e-12, 1.0);
                    est.h1[k].norm_sqr() * (1.0 - g) / (n * g)
                })
                .collect(),
        );
    }
    Ok(set)
}

/// The mean of healthy tests of the same signal (the baseline) and its variance.
pub fn baseline(sets: &[FrfSet]) -> Result<FrfSet> {
    let first = sets.first().ok_or_else(|| {
        Error::arg(
            "--baseline",
            "",
            "needs at least one healthy excitation run",
        )
    })?;
    for s in sets {
        if s.axis != first.axis || s.outputs != first.outputs || s.freq_hz != first.freq_hz {
            return Err(Error::arg(
                "--baseline",
                &s.run,
                format!(
                    "has another test than {} (axis, outputs or lines differ)",
                    first.run
                ),
            ));
        }
    }
    let m = sets.len() as f64;
    let mut out = first.clone();
    out.run = format!("mean of {} healthy tests", sets.len());
    for (o, row) in out.h.iter_mut().enumerate() {
        for (k, v) in row.iter_mut().enumerate() {
            *v = sets.iter().map(|s| s.h[o][k]).sum::<Complex<f64>>() / m;
            out.var[o][k] = sets.iter().map(|s| s.var[o][k]).sum::<f64>() / (m * m);
        }
    }
    Ok(out)
}

/// The model's FRFs of the excitation test for many rotors.
pub struct FrfBank {
    pub rotor: RotorSpec,
    pub axis: usize,
    pub ordering: Ordering,
    pub step_s: f64,
    pub outputs: Vec<String>,
    pub freq_hz: Vec<f64>,
    pub candidates: Vec<(Suspect, Vec<Complex<f64>>)>,
}

impl FrfBank {
    /// The responses of `rotor`, flattened output by output.
    pub fn response(&self, rotor: &RotorSpec) -> Result<Vec<Complex<f64>>> {
        let sys = RotorAmbSystem::from_spec(rotor)?;
        let plant = sys.plant(Model::Full, rotor.operation.speed_rad_s)?;
        let lp = injection_loop(
            &plant,
            &sys.controller(),
            self.ordering,
            self.step_s,
            self.axis,
            &self.outputs,
        )?;
        let r = lp.response(&self.freq_hz)?;
        Ok((0..r.nrows())
            .flat_map(|i| (0..r.ncols()).map(move |k| (i, k)))
            .map(|(i, k)| r[(i, k)])
            .collect())
    }

    /// A candidate's change at `severity` against the same rotor healthy.
    pub fn change(&self, suspect: &Suspect, severity: Option<f64>) -> Result<Vec<Complex<f64>>> {
        let faulty = self.response(&faulty_rotor(&self.rotor, suspect, severity, None))?;
        let healthy = match suspect {
            Suspect::Shaft { .. } => faulty_rotor(&self.rotor, suspect, Some(1.0), None),
            Suspect::Bearing { .. } => self.rotor.clone(),
        };
        let healthy = self.response(&healthy)?;
        Ok(faulty.iter().zip(&healthy).map(|(a, b)| a - b).collect())
    }

    /// Every shaft candidate of the correlation bank's grid and the eight
    /// bearing candidates (actuator, probe per axis).
    pub fn build(
        rotor: &RotorSpec,
        test: &FrfSet,
        ordering: Ordering,
        step_s: f64,
    ) -> Result<FrfBank> {
        let mut base = rotor.clone();
        base.fault = None;
        base.amb_fault = None;
        for e in &mut base.shaft.elements_per_segment {
            *e = (*e).max(ORACLE_ELEMENTS);
        }
        let mut suspects = Vec::new();
        for segment in Segment::ALL {
            for centre_m in shaft_grid(&base, segment) {
                suspects.push(Suspect::Shaft { segment, centre_m });
            }
        }
        for axis in Axis::ALL {
            for component in [Component::Actuator, Component::Probe] {
                suspects.push(Suspect::Bearing { axis, component });
            }
        }
        let mut bank = FrfBank {
            rotor: base,
            axis: test.axis,
            ordering,
            step_s,
            outputs: test.outputs.clone(),
            freq_hz: test.freq_hz.clone(),
            candidates: Vec::new(),
        };
        let changes: Vec<Result<Vec<Complex<f64>>>> =
            parallel(&suspects, crate::runargs::threads(), |s| {
                bank.change(s, None)
            });
        for (s, c) in suspects.into_iter().zip(changes) {
            bank.candidates.push((s, c?));
        }
        Ok(bank)
    }
}

/// What the fit of one test says.
#[derive(Debug, Clone, Serialize)]
pub struct FrfFit {
    pub run: String,
    /// `sum w |d|^2`: the measured change against no change.
    pub j0: f64,
    /// Complex values fitted (outputs x lines).
    pub n_values: usize,
    /// Best candidate's reduction of `j0` (`a^2 / b`).
    pub delta_j: f64,
    /// Detection threshold on `delta_j`: chi-square(1) at a 1e-3 false-alarm
    /// rate shared over the candidates (Bonferroni).
    pub threshold: f64,
    pub detected: bool,
    pub suspect: Suspect,
    /// xi of the zone, or the bearing's factor, refined on the model.
    pub severity: f64,
    /// The runner-up of another kind or segment and its `delta_j`.
    pub runner_up: Option<(Suspect, f64)>,
}

fn weighted(d: &[Complex<f64>], s: &[Complex<f64>], w: &[f64]) -> (f64, f64) {
    let mut a = 0.0;
    let mut b = 0.0;
    for ((d, s), w) in d.iter().zip(s).zip(w) {
        a += w * (s.conj() * d).re;
        b += w * s.norm_sqr();
    }
    (a, b)
}

fn flat(set: &FrfSet) -> (Vec<Complex<f64>>, Vec<f64>) {
    (
        set.h.iter().flatten().copied().collect(),
        set.var.iter().flatten().copied().collect(),
    )
}

/// Standard normal quantile from the t quantile at a large number of degrees of freedom.
fn normal_quantile(p: f64) -> f64 {
    crate::stats::t_quantile(p, 1e7)
}

/// Fits `test - base` by each candidate.
pub fn fit(bank: &FrfBank, base: &FrfSet, test: &FrfSet) -> Result<FrfFit> {
    if test.axis != base.axis || test.outputs != base.outputs || test.freq_hz != base.freq_hz {
        return Err(Error::arg(
            "TEST",
            &test.run,
            "its test (axis, outputs, lines) is not the baseline's",
        ));
    }
    let (ht, vt) = flat(test);
    let (hb, vb) = flat(base);
    let d: Vec<Complex<f64>> = ht.iter().zip(&hb).map(|(a, b)| a - b).collect();
    let w: Vec<f64> = vt
        .iter()
        .zip(&vb)
        .map(|(a, b)| {
            let v = a + b;
            if v > 0.0 && v.is_finite() {
                1.0 / v
            } else {
                0.0
            }
        })
        .collect();
    let j0: f64 = d.iter().zip(&w).map(|(d, w)| w * d.norm_sqr()).sum();
    let scores: Vec<(f64, f64)> = bank
        .candidates
        .iter()
        .map(|(_, s)| {
            let (a, b) = weighted(&d, s, &w);
            (
                if b > 0.0 { a * a / b } else { 0.0 },
                if b > 0.0 { a / b } else { 0.0 },
            )
        })
        .collect();
    let best = (0..scores.len())
        .max_by(|&i, &j| scores[i].0.total_cmp(&scores[j].0))
        .ok_or_else(|| Error::Diagnosis("empty candidate bank".into()))?;
    let (suspect, _) = bank.candidates[best];
    let differs = |s: &Suspect| match (s, &suspect) {
        (Suspect::Shaft { segment: a, .. }, Suspect::Shaft { segment: b, .. }) => a != b,
        (
            Suspect::Bearing {
                axis: a,
                component: c,
            },
            Suspect::Bearing {
                axis: b,
                component: e,
            },
        ) => a != b || c != e,
        _ => true,
    };
    let runner_up = (0..scores.len())
        .filter(|&i| differs(&bank.candidates[i].0))
        .max_by(|&i, &j| scores[i].0.total_cmp(&scores[j].0))
        .map(|i| (bank.candidates[i].0, scores[i].0));
    // Severity of a detected fault: the change grows like 1/xi - 1 (a zone)
    // or f - 1 (a bearing); rounds on the model bring the fitted scale to 1.
    let unit = match suspect {
        Suspect::Shaft { .. } => 1.0 / CANDIDATE_XI - 1.0,
        Suspect::Bearing { component, .. } => component.candidate_factor() - 1.0,
    };
    let n = bank.candidates.len() as f64;
    let z = normal_quantile(1.0 - 0.5e-3 / n);
    let threshold = z * z;
    let detected = scores[best].0 > threshold;
    let to_severity = |e: f64| match suspect {
        Suspect::Shaft { .. } => 1.0 / (1.0 + e.max(1e-6)),
        Suspect::Bearing { .. } => 1.0 + e,
    };
    let mut excess = unit * scores[best].1;
    let mut severity = to_severity(excess).clamp(0.05, 1.95);
    if detected {
        // A few rounds on the model; a severity the model cannot take (an
        // unstable loop) ends them at the last one it could.
        for _ in 0..8 {
            let Ok(s) = bank.change(&suspect, Some(severity)) else {
                break;
            };
            let (a, b) = weighted(&d, &s, &w);
            if b <= 0.0 || a <= 0.0 {
                break;
            }
            excess *= a / b;
            severity = to_severity(excess).clamp(0.05, 1.95);
            if (a / b - 1.0).abs() < 1e-4 {
                break;
            }
        }
    }
    Ok(FrfFit {
        run: test.run.clone(),
        j0,
        n_values: d.len(),
        delta_j: scores[best].0,
        threshold,
        detected,
        suspect,
        severity,
        runner_up,
    })
}
