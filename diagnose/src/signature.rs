//! Model-based location and severity: which fault, where and how bad, best
//! explains the change of a run's correlations against the healthy runs.
//!
//! Why a second path beside the networks. The paper locates a fault from
//! which pair of networks deviates most. On this rotor that rule cannot
//! work for s1 and s3: the bearing discs d1, d4 are held by the AMBs, so a
//! fault anywhere in s1 moves the correlations at d2 and d3 (A2, A3) far more
//! than at d1 (A1), the pattern of a fault in s2 near d2. What tells the
//! places apart is the *shape* of the change across all correlations and
//! lags, and that shape is what the Ljapunov oracle (Eq. 21, [`crate::oracle`])
//! predicts.
//!
//! Candidates. Shaft faults: a zone of L_d = 0.02 m and xi = 0.7 centred at
//! each of [`SHAFT_GRID`] places along each segment, from against its left
//! disc to against its right one (the paper's near-left, centre and
//! near-right are three of them). Bearing faults: each AMB axis with its
//! actuator at [`ACTUATOR_FACTOR`] of its force per ampere, or its probe at
//! [`PROBE_GAIN`]. For each the oracle gives the change `delta_c` of the
//! model vector against the healthy rotor.
//!
//! Fit. A run's change `d` is its features minus the mean of the healthy
//! training runs (the data, not the model, set the baseline; the model sets
//! the directions). Per candidate, a generalised least-squares fit
//! `d ~ s delta_c`, weighted by the inverse covariance of the feature
//! estimates (Bartlett's formula on the oracle's correlations), gives the
//! scale `s` (>= 0 for shaft damage, which only weakens; signed for a
//! bearing, whose gain may drift either way) and the misfit `J_c`. The best
//! candidate has the smallest misfit. Then the best one is refined against
//! the oracle itself: the zone's centre by a golden-section search inside
//! its grid interval, its standard error from the misfit's curvature
//! (`Delta J = 1`), the severity by re-linearising at the estimate (the
//! change is not linear in xi), and the length where the misfit can tell
//! one from another; a bearing fault's factor likewise.
//!
//! Severity: the zone's compliance scales with `1/xi - 1`, so a scale `s`
//! of the xi = 0.7 candidate is `xi = 1 / (1 + s (1/0.7 - 1))` to first
//! order; the refinement removes the first-order error.
//!
//! With the full covariance the misfits are chi-square: probabilities are
//! `p_c ~ exp(-(J_c - J_min) / 2)`, and `J_0 - J_min` is a detection
//! statistic with a known healthy distribution. What the oracle's covariance
//! misses (the unbalance's synchronous component, the sampled loop, the
//! mesh) the healthy runs measure: `kappa`, their mean leave-one-out misfit
//! per feature, scales the covariance (never below 1).

use nalgebra::DVector;
use rotor_core::fault::shaft::{nearest_position, SLIVER};
use rotor_core::fault::{AmbFault, Axis, FaultKind, FaultPosition, ShaftFault};
use rotor_core::spec::{PaperCase, Segment};
use rotor_core::stepper::Ordering;
use rotor_core::RotorSpec;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::features::{FeatureSpec, RunFeatures, Term};
use crate::oracle::{predict, Layout, Measurement, Weight};
use crate::training::parallel;

/// xi of the shaft candidates (the paper's).
pub const CANDIDATE_XI: f64 = PaperCase::XI;
/// Zone length of the shaft candidates [m] (the paper's).
pub const CANDIDATE_LENGTH_M: f64 = PaperCase::DAMAGE_LENGTH_M;
/// Shaft candidates per segment, equally spaced from against the left disc
/// to against the right one (odd, so that the centre is one of them).
pub const SHAFT_GRID: usize = 13;
/// Force per ampere of a faulty actuator's candidate (a 10 % loss).
pub const ACTUATOR_FACTOR: f64 = 0.9;
/// Gain of a drifted probe's candidate (5 % too much).
pub const PROBE_GAIN: f64 = 1.05;
/// Elements per segment of the oracle's mesh: every candidate zone is an element.
pub const ORACLE_ELEMENTS: usize = 3;
/// Alternative places within this misfit of the best are "equally" good.
const EQUAL_MISFIT: f64 = 2.0;
/// Rounds of position and severity in turn at most.
const POSITION_PASSES: usize = 4;
/// Steps of the severity re-linearisation.
const SEVERITY_ITERATIONS: usize = 4;
/// A length is told from the candidate's when its misfit is this much lower.
const LENGTH_MISFIT: f64 = 4.0;
/// Range of a refined bearing factor (beyond it the refinement stops: the
/// loop's gain margins are about +20 / -10 dB).
const FACTOR_RANGE: (f64, f64) = (0.35, 3.0);
/// Smallest refined xi.
const XI_RANGE: (f64, f64) = (0.05, 1.0);
/// Lengths [m] tried against the candidate's.
const LENGTHS_M: [f64; 2] = [0.01, 0.04];

/// The unique correlation terms of the networks, first-seen order, and
/// where each is found in [`RunFeatures`]: `(network, Some(input) | None = output)`.
pub fn terms(spec: &FeatureSpec) -> Vec<(Term, usize, Option<usize>)> {
    let mut out: Vec<(Term, usize, Option<usize>)> = Vec::new();
    for (n, net) in spec.networks.iter().enumerate() {
        let all = net
            .inputs
            .iter()
            .enumerate()
            .map(|(i, t)| (t, Some(i)))
            .chain(std::iter::once((&net.output, None)));
        for (t, at) in all {
            if !out.iter().any(|(u, _, _)| u.label == t.label) {
                out.push((t.clone(), n, at));
            }
        }
    }
    out
}

/// A run's plane-averaged features as one vector: term-major, lags within
/// (the first part of its model vector; the equations of `diagnose compat`
/// use it).
pub fn run_vector(spec: &FeatureSpec, run: &RunFeatures) -> Vec<f64> {
    let mut v = Vec::new();
    for (_, n, at) in terms(spec) {
        let s = &run.nets[n];
        for k in 0..spec.lags {
            v.push(match at {
                Some(i) => s.x[k][i],
                None => s.y[k],
            });
        }
    }
    v
}

/// The oracle's expectation of [`run_vector`] for a rotor sampled every `dt`
/// seconds, without measurement noise.
pub fn oracle_features(rotor: &RotorSpec, spec: &FeatureSpec, dt: f64) -> Result<Vec<f64>> {
    let mut f = predict(rotor, spec, &Measurement::clean(spec, dt), false)?.features;
    f.truncate(Layout::new(spec).n_average_features());
    Ok(f)
}

/// The part of a bearing axis a candidate blames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Component {
    /// The actuator: force per ampere (`amb_fault.force_factor`).
    Actuator,
    /// The probe: its gain (`amb_fault.sensor_gain`).
    Probe,
}

impl Component {
    pub fn name(self) -> &'static str {
        match self {
            Component::Actuator => "actuator",
            Component::Probe => "probe",
        }
    }

    /// The candidate's factor (1 = healthy).
    pub fn candidate_factor(self) -> f64 {
        match self {
            Component::Actuator => ACTUATOR_FACTOR,
            Component::Probe => PROBE_GAIN,
        }
    }
}

/// What a candidate says is broken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Suspect {
    /// A zone in `segment` centred at `centre_m` [m].
    Shaft {
        segment: Segment,
        centre_m: f64,
    },
    Bearing {
        axis: Axis,
        component: Component,
    },
}

impl Suspect {
    pub fn kind(&self) -> FaultKind {
        match self {
            Suspect::Shaft { .. } => FaultKind::Shaft,
            Suspect::Bearing { .. } => FaultKind::Bearing,
        }
    }

    /// E.g. `s2 at 0.225 m` or `bearing y1 probe`.
    pub fn describe(&self) -> String {
        match self {
            Suspect::Shaft { segment, centre_m } => {
                format!("{} at {centre_m:.3} m", segment.name())
            }
            Suspect::Bearing { axis, component } => {
                format!("bearing {} {}", axis.name(), component.name())
            }
        }
    }
}

/// One candidate fault and the change of the features it causes.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub suspect: Suspect,
    pub delta: Vec<f64>,
}

/// The oracle's predictions for a rotor, a feature set and a measurement,
/// with the feature covariance factored for generalised least squares.
#[derive(Debug, Clone)]
pub struct Bank {
    /// The rotor the candidates are built on (its mesh refined so that every
    /// candidate zone is an element, its faults removed).
    pub rotor: RotorSpec,
    pub spec: FeatureSpec,
    pub measurement: Measurement,
    pub healthy: Vec<f64>,
    pub candidates: Vec<Candidate>,
    weight: Weight,
    /// `Sigma^-1 delta_c` and `delta_c^T Sigma^-1 delta_c` per candidate.
    g: Vec<DVector<f64>>,
    b: Vec<f64>,
    /// Relative ridge added to the covariance's diagonal.
    pub ridge: f64,
}

/// `rotor` with `suspect` at `severity` (xi of a shaft zone of `length` m,
/// or the bearing's factor; `None`: the candidate's). Shared by the
/// correlation bank and the frequency-response bank (`crate::frf_locate`).
pub fn faulty_rotor(
    rotor: &RotorSpec,
    suspect: &Suspect,
    severity: Option<f64>,
    length_m: Option<f64>,
) -> RotorSpec {
    let mut s = rotor.clone();
    match *suspect {
        Suspect::Shaft { segment, centre_m } => {
            let xi = severity.unwrap_or(CANDIDATE_XI);
            let length = length_m.unwrap_or(CANDIDATE_LENGTH_M);
            let (l, r) = segment_span(&s, segment);
            // The paper's three places exactly as the paper places them.
            let paper = FaultPosition::ALL.into_iter().find(|p| {
                (p.zone_start(l, r, length) + 0.5 * length - centre_m).abs()
                    <= 1e-12 * s.shaft.length_m
            });
            s.fault = Some(match paper {
                Some(p) => ShaftFault::paper(segment, p, length, xi),
                None => ShaftFault::at_start(centre_m - 0.5 * length, length, xi),
            });
        }
        Suspect::Bearing { axis, component } => {
            let f = severity.unwrap_or(component.candidate_factor());
            s.amb_fault = Some(match component {
                Component::Actuator => AmbFault::actuator(axis, f),
                Component::Probe => AmbFault::probe(axis, f),
            });
        }
    }
    s
}

/// The centres of the shaft candidates of `segment` [m].
pub fn shaft_grid(rotor: &RotorSpec, segment: Segment) -> Vec<f64> {
    let (l, r) = segment_span(rotor, segment);
    let (a, b) = (l + 0.5 * CANDIDATE_LENGTH_M, r - 0.5 * CANDIDATE_LENGTH_M);
    (0..SHAFT_GRID)
        .map(|k| a + (b - a) * k as f64 / (SHAFT_GRID - 1) as f64)
        .collect()
}

fn segment_span(rotor: &RotorSpec, segment: Segment) -> (f64, f64) {
    (
        rotor.discs[segment.index()].position_m,
        rotor.discs[segment.index() + 1].position_m,
    )
}

impl Bank {
    pub fn build(rotor: &RotorSpec, spec: &FeatureSpec, measurement: &Measurement) -> Result<Bank> {
        let mut base = rotor.clone();
        base.fault = None;
        base.amb_fault = None;
        for e in &mut base.shaft.elements_per_segment {
            *e = (*e).max(ORACLE_ELEMENTS);
        }
        let healthy = predict(&base, spec, measurement, true)?;
        let cov = healthy.covariance.expect("asked for");
        let healthy = healthy.features;
        let mut suspects = Vec::new();
        for segment in Segment::ALL {
            for centre_m in shaft_grid(&base, segment) {
                suspects.push(Suspect::Shaft { segment, centre_m });
            }
        }
        if spec.planes == crate::features::Planes::Yz {
            // One plane alone cannot tell y1 from z1: bearing candidates need both.
            for axis in Axis::ALL {
                for component in [Component::Actuator, Component::Probe] {
                    suspects.push(Suspect::Bearing { axis, component });
                }
            }
        }
        let mut bank = Bank {
            rotor: base,
            spec: spec.clone(),
            measurement: measurement.clone(),
            healthy,
            candidates: Vec::new(),
            weight: Weight::new(&cov)?,
            g: Vec::new(),
            b: Vec::new(),
            ridge: 0.0,
        };
        bank.ridge = bank.weight.ridge;
        let threads = crate::runargs::threads();
        let deltas: Vec<Result<Vec<f64>>> =
            parallel(&suspects, threads, |s| bank.delta(s, None, None));
        for (suspect, delta) in suspects.into_iter().zip(deltas) {
            bank.candidates.push(Candidate {
                suspect,
                delta: delta?,
            });
        }
        let gs: Vec<DVector<f64>> = parallel(&bank.candidates, threads, |c| {
            bank.weight.solve(&DVector::from_column_slice(&c.delta))
        });
        bank.b = bank
            .candidates
            .iter()
            .zip(&gs)
            .map(|(c, g)| DVector::from_column_slice(&c.delta).dot(g))
            .collect();
        bank.g = gs;
        Ok(bank)
    }

    pub fn n_features(&self) -> usize {
        self.healthy.len()
    }

    /// The bank's rotor with `suspect` ([`faulty_rotor`]).
    pub fn faulty_rotor(
        &self,
        suspect: &Suspect,
        severity: Option<f64>,
        length_m: Option<f64>,
    ) -> RotorSpec {
        faulty_rotor(&self.rotor, suspect, severity, length_m)
    }

    /// The oracle's change of the model vector for `suspect` (see [`Self::faulty_rotor`]).
    pub fn delta(
        &self,
        suspect: &Suspect,
        severity: Option<f64>,
        length_m: Option<f64>,
    ) -> Result<Vec<f64>> {
        let v = predict(
            &self.faulty_rotor(suspect, severity, length_m),
            &self.spec,
            &self.measurement,
            false,
        )?
        .features;
        Ok(v.iter().zip(&self.healthy).map(|(a, b)| a - b).collect())
    }

    /// `d^T Sigma1^-1 d` and `g_c^T d` for a change `d`.
    fn project(&self, d: &[f64]) -> (f64, Vec<f64>) {
        let dv = DVector::from_column_slice(d);
        let j = dv.dot(&self.weight.solve(&dv));
        (j, self.g.iter().map(|g| g.dot(&dv)).collect())
    }

    /// `L^-1 v` for `Sigma = L L^T`: a change whitened, so that `u^T Sigma^-1 v`
    /// is the dot product of the two whitened vectors.
    fn whiten(&self, v: &[f64]) -> DVector<f64> {
        self.weight.whiten(&DVector::from_column_slice(v))
    }

    /// The weighted projections of a change `delta` not in the bank onto a
    /// run's change `d`, `wd` being [`Self::whiten`] of `d`:
    /// `(delta^T Sigma^-1 d, delta^T Sigma^-1 delta)`. One triangular pass
    /// over the factor per `delta`, not the two of a full solve: refinement
    /// calls this a few hundred times per faulty run, and each pass reads the
    /// whole lower factor (77 MB for the 4400 default features).
    fn project_onto(&self, delta: &[f64], wd: &DVector<f64>) -> (f64, f64) {
        let wdelta = self.whiten(delta);
        (wdelta.dot(wd), wdelta.dot(&wdelta))
    }
}

/// What the training runs contribute: the baseline and the inflation `kappa`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// The rotor the oracle is built from: the calibrated one, or the file's
    /// (`--no-calibrate`), at the training runs' speed.
    pub rotor: RotorSpec,
    /// Variance of the white measurement noise on each signal of
    /// [`FeatureSpec::signals`] (per sample), as calibrated (0: none).
    #[serde(default)]
    pub noise_var: Vec<f64>,
    /// The training runs' communication step and ordering (`None`: the
    /// continuous loop).
    #[serde(default)]
    pub step_s: Option<f64>,
    #[serde(default = "gauss_seidel")]
    pub ordering: Ordering,
    /// Mean model vector of the healthy training runs.
    pub mean: Vec<f64>,
    pub runs: usize,
    /// Leave-one-out misfit `J_0` of each healthy run against the others.
    pub j0: Vec<f64>,
    pub kappa: f64,
}

impl Baseline {
    /// The mean of the healthy runs, and `kappa`: the mean leave-one-out
    /// `J_0` per feature (1 if the oracle's covariance is the truth).
    pub fn from_runs(bank: &Bank, runs: &[RunFeatures]) -> Baseline {
        let (mean, j0) = leave_one_out(&bank.weight, runs);
        let nf = bank.n_features();
        let kappa = (j0.iter().sum::<f64>() / runs.len() as f64 / nf as f64).max(1.0);
        Baseline {
            rotor: bank.rotor.clone(),
            noise_var: bank.measurement.noise_var.clone(),
            step_s: bank.measurement.step_s,
            ordering: bank.measurement.ordering,
            mean,
            runs: runs.len(),
            j0,
            kappa,
        }
    }

    /// The measurement the bank of this baseline is built for.
    pub fn measurement(&self, spec: &FeatureSpec, dt: f64) -> Measurement {
        let noise_var = if self.noise_var.len() == spec.signals().len() {
            self.noise_var.clone()
        } else {
            vec![0.0; spec.signals().len()]
        };
        Measurement {
            dt,
            noise_var,
            step_s: self.step_s,
            ordering: self.ordering,
        }
    }
}

fn gauss_seidel() -> Ordering {
    Ordering::GaussSeidel
}

/// The mean model vector of `runs` and each run's leave-one-out misfit
/// against the others' mean (chi-square units for the oracle's covariance).
pub fn leave_one_out(weight: &Weight, runs: &[RunFeatures]) -> (Vec<f64>, Vec<f64>) {
    let m = runs.len();
    let nf = runs[0].model.len();
    let mean: Vec<f64> = (0..nf)
        .map(|f| runs.iter().map(|r| r.model[f]).sum::<f64>() / m as f64)
        .collect();
    let j0 = (0..m)
        .map(|i| {
            let d: Vec<f64> = (0..nf)
                .map(|f| {
                    runs[i].model[f] - (mean[f] * m as f64 - runs[i].model[f]) / (m - 1) as f64
                })
                .collect();
            let w = runs[i].n as f64 / (1.0 + 1.0 / (m - 1) as f64);
            let dv = DVector::from_column_slice(&d);
            w * dv.dot(&weight.solve(&dv))
        })
        .collect();
    (mean, j0)
}

/// One explanation of a run's change.
#[derive(Debug, Clone, Serialize)]
pub struct Hypothesis {
    pub suspect: Suspect,
    /// For a shaft suspect: the paper place nearest to its zone.
    pub paper_position: Option<FaultPosition>,
    /// Fitted multiple of the candidate's change (1 = the candidate itself).
    pub scale: f64,
    /// Generalised least-squares misfit (chi-square units after `kappa`).
    pub misfit: f64,
    pub probability: f64,
}

impl Hypothesis {
    /// First-order severity: the equivalent xi_s = xi_b of a 0.02 m zone
    /// (compliance scaling), or the bearing's factor.
    pub fn severity(&self) -> f64 {
        match self.suspect {
            Suspect::Shaft { .. } => 1.0 / (1.0 + self.scale * (1.0 / CANDIDATE_XI - 1.0)),
            Suspect::Bearing { component, .. } => {
                1.0 + self.scale * (component.candidate_factor() - 1.0)
            }
        }
    }
}

/// The refined shaft fault.
#[derive(Debug, Clone, Serialize)]
pub struct ShaftEstimate {
    pub segment: Segment,
    /// The nearest of the paper's three places (report key `position`).
    pub position: FaultPosition,
    /// Axial position of the zone's centre [m], and its standard error
    /// (infinite, JSON `null`, where the misfit's curvature cannot give one:
    /// not positive, or a severity at its bound).
    pub position_m: f64,
    pub position_sd_m: f64,
    /// xi_s = xi_b of a zone of `length_m` (the candidate's 0.02 m when the
    /// data cannot tell the length).
    pub xi: f64,
    /// Standard error of `xi`, the place free: the severity's own (the
    /// fitted scale's variance is `1 / (w b)`) plus its trade-off with the
    /// place (the profile's slope `d xi / d x` times the place's standard
    /// error). Infinite (JSON `null`) where the place's is, and for a
    /// severity at its bound (xi = 1: no change fits there).
    pub xi_sd: f64,
    pub length_m: f64,
    /// Whether the misfit tells this length from the others tried.
    pub length_resolved: bool,
    pub misfit: f64,
}

/// The refined bearing fault.
#[derive(Debug, Clone, Serialize)]
pub struct BearingEstimate {
    pub axis: Axis,
    pub component: Component,
    /// Force factor or probe gain (1 = healthy), and its standard error.
    pub factor: f64,
    pub factor_sd: f64,
    pub misfit: f64,
}

/// Another place nearly as good as the best.
#[derive(Debug, Clone, Serialize)]
pub struct Alternative {
    pub suspect: Suspect,
    /// Misfit above the best's.
    pub misfit_excess: f64,
    /// Within [`EQUAL_MISFIT`]: the data cannot tell the two apart.
    pub equal: bool,
}

/// The result of the model-based fit, best hypothesis first.
#[derive(Debug, Clone, Serialize)]
pub struct ModelFit {
    /// Misfit of "no change" (the healthy hypothesis).
    pub misfit_healthy: f64,
    /// Detection statistic: `misfit_healthy - best misfit`.
    pub statistic: f64,
    /// `P(statistic >= observed)` for a healthy run: each shaft candidate's
    /// reduction is a half chi-square(1) (damage only weakens), each bearing
    /// candidate's a chi-square(1), summed over the candidates (Bonferroni).
    pub p_value: f64,
    pub kappa: f64,
    pub features: usize,
    pub kind: FaultKind,
    /// The best hypotheses (at most 12).
    pub hypotheses: Vec<Hypothesis>,
    /// Probability of a shaft fault against a bearing fault among the candidates.
    pub shaft_probability: f64,
    /// Refined estimates (see [`refine`]); `None` until refined.
    pub shaft: Option<ShaftEstimate>,
    pub bearing: Option<BearingEstimate>,
    pub alternative: Option<Alternative>,
}

impl ModelFit {
    /// xi of the refined shaft estimate, else the best shaft hypothesis's first-order one.
    pub fn xi(&self) -> Option<f64> {
        self.shaft.as_ref().map(|s| s.xi).or_else(|| {
            self.hypotheses
                .iter()
                .find(|h| h.suspect.kind() == FaultKind::Shaft)
                .filter(|_| self.kind == FaultKind::Shaft)
                .map(Hypothesis::severity)
        })
    }

    /// Standard error of [`Self::xi`]: the refined estimate's (`None` for
    /// the first-order one, and where it is infinite).
    pub fn xi_sd(&self) -> Option<f64> {
        self.shaft
            .as_ref()
            .map(|s| s.xi_sd)
            .filter(|sd| sd.is_finite())
    }
}

/// The weight of one run's change in chi-square units: `d = x - mean` has
/// covariance `Sigma1 (1 + 1/m) kappa / n`.
fn weight_of(base: &Baseline, n: usize) -> f64 {
    n as f64 / ((1.0 + 1.0 / base.runs.max(1) as f64) * base.kappa)
}

/// Misfit of `d ~ s delta` for weighted projections `a = w g^T d`, `b = w delta^T Sigma^-1 delta`.
fn scaled(misfit_healthy: f64, a: f64, b: f64, signed: bool) -> (f64, f64) {
    let s = if b > 0.0 {
        if signed {
            a / b
        } else {
            (a / b).max(0.0)
        }
    } else {
        0.0
    };
    (s, misfit_healthy - s * (2.0 * a - s * b))
}

pub fn fit(bank: &Bank, base: &Baseline, run: &RunFeatures) -> Result<ModelFit> {
    fit_vector(bank, base, &run.model, run.n)
}

/// [`fit`] on a model vector estimated from `n` samples.
pub fn fit_vector(bank: &Bank, base: &Baseline, x: &[f64], n: usize) -> Result<ModelFit> {
    if x.len() != base.mean.len() || x.len() != bank.n_features() {
        return Err(Error::Diagnosis(format!(
            "model-based location: {} features in the run, {} in the model",
            x.len(),
            base.mean.len()
        )));
    }
    let w = weight_of(base, n);
    let d: Vec<f64> = x.iter().zip(&base.mean).map(|(a, b)| a - b).collect();
    let (jd, gd) = bank.project(&d);
    let misfit_healthy = w * jd;
    let mut hyps: Vec<Hypothesis> = bank
        .candidates
        .iter()
        .zip(gd.iter().zip(&bank.b))
        .map(|(c, (&gd, &b))| {
            let signed = c.suspect.kind() == FaultKind::Bearing;
            let (scale, misfit) = scaled(misfit_healthy, w * gd, w * b, signed);
            Hypothesis {
                suspect: c.suspect,
                paper_position: match c.suspect {
                    Suspect::Shaft { segment, centre_m } => Some(nearest_position(
                        &bank.rotor,
                        segment,
                        centre_m,
                        CANDIDATE_LENGTH_M,
                    )),
                    Suspect::Bearing { .. } => None,
                },
                scale,
                misfit,
                probability: 0.0,
            }
        })
        .collect();
    hyps.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
    let jmin = hyps[0].misfit;
    let z: f64 = hyps.iter().map(|h| (-(h.misfit - jmin) / 2.0).exp()).sum();
    for h in &mut hyps {
        h.probability = (-(h.misfit - jmin) / 2.0).exp() / z;
    }
    let shaft_probability = hyps
        .iter()
        .filter(|h| h.suspect.kind() == FaultKind::Shaft)
        .map(|h| h.probability)
        .sum();
    let statistic = (misfit_healthy - jmin).max(0.0);
    let half = crate::stats::t_sf(statistic.sqrt(), 1e12);
    let tails: f64 = bank
        .candidates
        .iter()
        .map(|c| {
            if c.suspect.kind() == FaultKind::Shaft {
                half
            } else {
                2.0 * half
            }
        })
        .sum();
    let kind = hyps[0].suspect.kind();
    hyps.truncate(12);
    Ok(ModelFit {
        misfit_healthy,
        statistic,
        p_value: tails.min(1.0),
        kappa: base.kappa,
        features: x.len(),
        kind,
        hypotheses: hyps,
        shaft_probability,
        shaft: None,
        bearing: None,
        alternative: None,
    })
}

/// Refines the best hypothesis of `fit` against the oracle (module doc):
/// the zone's centre, its standard error, severity and length, or the
/// bearing's factor; and names an alternative place nearly as good.
pub fn refine(bank: &Bank, base: &Baseline, fit: &mut ModelFit, run: &RunFeatures) -> Result<()> {
    let w = weight_of(base, run.n);
    let d: Vec<f64> = run
        .model
        .iter()
        .zip(&base.mean)
        .map(|(a, b)| a - b)
        .collect();
    let j0 = fit.misfit_healthy;
    let best = fit.hypotheses[0].clone();
    let wd = bank.whiten(&d);
    // Misfit of a change, scale fitted.
    let misfit_of = |delta: &[f64], signed: bool| -> (f64, f64, f64) {
        let (gd, b) = bank.project_onto(delta, &wd);
        let (s, j) = scaled(j0, w * gd, w * b, signed);
        (s, j, w * b)
    };
    match best.suspect {
        Suspect::Shaft { segment, centre_m } => {
            let grid = shaft_grid(&bank.rotor, segment);
            let step = grid[1] - grid[0];
            let (l, r) = segment_span(&bank.rotor, segment);
            let (xmin, xmax) = (l + 0.5 * CANDIDATE_LENGTH_M, r - 0.5 * CANDIDATE_LENGTH_M);
            // Misfit of the zone at `x` with xi = `xi`, scale fitted.
            let at_xi = |x: f64, xi: f64| -> Result<(f64, f64)> {
                let delta = bank.delta(
                    &Suspect::Shaft {
                        segment,
                        centre_m: x,
                    },
                    Some(xi),
                    None,
                )?;
                let (s, j, _) = misfit_of(&delta, false);
                Ok((s, j))
            };
            // Severity at `x`: re-linearise at the estimate (the change is not
            // linear in xi); (xi, misfit).
            let severity = |x: f64, mut xi: f64, mut j: f64| -> (f64, f64) {
                for _ in 0..SEVERITY_ITERATIONS {
                    if !(xi > XI_RANGE.0 && xi < 1.0) {
                        break;
                    }
                    let Ok((s, jx)) = at_xi(x, xi) else {
                        break;
                    };
                    let next = 1.0 / (1.0 + s * (1.0 / xi - 1.0));
                    j = jx;
                    let done = (next - xi).abs() < 1e-4;
                    xi = next.clamp(XI_RANGE.0, 1.0);
                    if done {
                        break;
                    }
                }
                (xi, j)
            };
            // Position at severity `xi`: golden section on [lo, hi].
            let position = |lo: f64, hi: f64, xi: f64, x0: f64, j0: f64| -> Result<(f64, f64)> {
                let phi = 0.5 * (5f64.sqrt() - 1.0);
                let (mut a, mut b) = (lo, hi);
                let mut c = b - phi * (b - a);
                let mut e = a + phi * (b - a);
                let (mut fc, mut fe) = (at_xi(c, xi)?.1, at_xi(e, xi)?.1);
                for _ in 0..10 {
                    if fc < fe {
                        b = e;
                        e = c;
                        fe = fc;
                        c = b - phi * (b - a);
                        fc = at_xi(c, xi)?.1;
                    } else {
                        a = c;
                        c = e;
                        fc = fe;
                        e = a + phi * (b - a);
                        fe = at_xi(e, xi)?.1;
                    }
                }
                let (mut x, mut j) = if fc < fe { (c, fc) } else { (e, fe) };
                // A zone against a disc is a minimum at the bracket's end,
                // and the short gaps beside it make the misfit there rough:
                // try the end itself.
                for end in [lo, hi] {
                    if end <= xmin + 1e-12 || end >= xmax - 1e-12 {
                        let je = at_xi(end, xi)?.1;
                        if je < j {
                            (x, j) = (end, je);
                        }
                    }
                }
                Ok(if j0 <= j { (x0, j0) } else { (x, j) })
            };
            // Position and severity in turn: the candidates' xi = 0.7 shape
            // is not the shape of a milder fault next to a bearing, so the
            // place found with it moves once the severity is known.
            let mut x = centre_m;
            let mut jx = best.misfit;
            let mut xi = best.severity().clamp(XI_RANGE.0, 1.0);
            // A zone inside the sliver band next to a disc is the zone against
            // it (`ShaftFault::zone`): report it there.
            let band = SLIVER * bank.rotor.shaft.length_m + 1e-4;
            let snap = |x: f64| {
                if x < xmin + band {
                    xmin
                } else if x > xmax - band {
                    xmax
                } else {
                    x
                }
            };
            for pass in 0..POSITION_PASSES {
                let (xi1, j1) = severity(x, xi, jx);
                xi = xi1;
                jx = j1;
                let reach = if pass == 0 { 1.0 } else { 1.5 };
                let (lo, hi) = ((x - reach * step).max(xmin), (x + reach * step).min(xmax));
                let (x1, j1) = position(lo, hi, xi, x, jx)?;
                let x1 = snap(x1);
                let moved = (x1 - x).abs();
                x = x1;
                jx = j1;
                if moved < 2e-4 && pass > 0 {
                    break;
                }
            }
            // Place and severity trade off along a narrow valley next to a
            // disc, where turn-by-turn descent stalls: finish on the profile
            // misfit (severity re-solved at each place), whose curvature is
            // also the place's standard error with the severity free.
            let profile = |p: f64, xi0: f64| -> (f64, f64) { severity(p, xi0, f64::INFINITY) };
            let (mut xi1, mut j1) = severity(x, xi, jx);
            {
                let phi = 0.5 * (5f64.sqrt() - 1.0);
                let (lo, hi) = ((x - step).max(xmin), (x + step).min(xmax));
                let (mut a, mut b) = (lo, hi);
                let mut c = b - phi * (b - a);
                let mut e = a + phi * (b - a);
                let (mut pc, mut pe) = (profile(c, xi1), profile(e, xi1));
                for _ in 0..10 {
                    if pc.1 < pe.1 {
                        (b, e, pe) = (e, c, pc);
                        c = b - phi * (b - a);
                        pc = profile(c, pe.0);
                    } else {
                        (a, c, pc) = (c, e, pe);
                        e = a + phi * (b - a);
                        pe = profile(e, pc.0);
                    }
                }
                let mut tried = vec![(c, pc), (e, pe)];
                for end in [lo, hi] {
                    if end <= xmin + 1e-12 || end >= xmax - 1e-12 {
                        tried.push((end, profile(end, xi1)));
                    }
                }
                for (p, (xp, jp)) in tried {
                    if jp < j1 {
                        (x, xi1, j1) = (snap(p), xp, jp);
                    }
                }
                if x == xmin || x == xmax {
                    (xi1, j1) = severity(x, xi1, f64::INFINITY);
                }
            }
            xi = xi1;
            let jbest = j1;
            jx = j1;
            let at = |p: f64| -> Result<(f64, f64)> { Ok(profile(p, xi)) };
            // Standard error from the curvature: Delta J = 1 at one sd.
            // Zones closer to a disc than the sliver band are moved against
            // it (`ShaftFault::zone`), so probe points avoid the band.
            let h = 2e-3_f64.min(0.5 * (xmax - xmin));
            let at_left = x <= xmin + 1e-12;
            let at_right = x >= xmax - 1e-12;
            let inside = |p: f64| p.clamp(xmin + band, xmax - band);
            let (pl, pr) = if at_left {
                (None, Some(xmin + band.max(h)))
            } else if at_right {
                (Some(xmax - band.max(h)), None)
            } else {
                let (a, b) = (inside(x - h), inside(x + h));
                (Some(a).filter(|&a| a < x), Some(b).filter(|&b| b > x))
            };
            let jl = pl.map(&at).transpose()?;
            let jr = pr.map(&at).transpose()?;
            // Inside: the parabola through the three points. At an end (or
            // with one side missing): from the one side, as if quadratic
            // (conservative when the misfit rises faster than that).
            // A severity at its bound (no change fits here, or the deepest
            // allowed) has no misfit to probe: the profile is infinite there,
            // and so is what it could say of the place and the severity.
            let bounded = !(xi > XI_RANGE.0 && xi < 1.0 && jx.is_finite());
            let probed = [jl, jr].iter().flatten().all(|v| v.1.is_finite());
            let sd = match (pl.zip(jl.map(|v| v.1)), pr.zip(jr.map(|v| v.1))) {
                _ if bounded || !probed => f64::INFINITY,
                (Some((xl, jl)), Some((xr, jr))) => {
                    let curvature = 2.0 * ((jr - jx) / (xr - x) - (jx - jl) / (x - xl)) / (xr - xl);
                    if curvature > 0.0 {
                        (2.0 / curvature).sqrt()
                    } else {
                        f64::INFINITY
                    }
                }
                (Some((p, j)), None) | (None, Some((p, j))) if j > jx => {
                    (p - x).abs() / (j - jx).sqrt()
                }
                _ => f64::INFINITY,
            };
            let here = Suspect::Shaft {
                segment,
                centre_m: x,
            };
            // Severity's standard error. At the place: the scale `s` of the
            // change linearised at xi has variance `1 / (w b)`, and
            // `xi(s) = 1 / (1 + s (1/xi - 1))` gives `d xi / d s = -(1/xi - 1) xi^2`
            // at s = 1. With the place free (block inverse of the misfit's
            // Hessian in place and scale) the place's variance adds through
            // the slope of the profile's severity, `d xi* / d x`.
            let xi_sd = {
                // A change the oracle cannot give here leaves the error unknown.
                let wb = bank
                    .delta(&here, Some(xi), None)
                    .map_or(0.0, |delta| misfit_of(&delta, false).2);
                let at_place = if wb > 0.0 {
                    (1.0 / xi - 1.0) * xi * xi / wb.sqrt()
                } else {
                    f64::INFINITY
                };
                let slope = match (pl.zip(jl), pr.zip(jr)) {
                    (Some((xl, (xil, _))), Some((xr, (xir, _)))) => (xir - xil) / (xr - xl),
                    (Some((p, (xip, _))), None) | (None, Some((p, (xip, _)))) => {
                        (xip - xi) / (p - x)
                    }
                    (None, None) => f64::INFINITY,
                };
                if sd.is_finite() && slope.is_finite() {
                    (at_place * at_place + (slope * sd).powi(2)).sqrt()
                } else {
                    f64::INFINITY
                }
            };
            // Length: the same compliance (L (1/xi - 1)) over another length.
            let compliance = CANDIDATE_LENGTH_M * (1.0 / xi - 1.0);
            let mut length = (CANDIDATE_LENGTH_M, xi, jbest);
            for lt in LENGTHS_M {
                // Nothing to compare a length with at a bounded severity.
                if bounded || x - 0.5 * lt < l - 1e-12 || x + 0.5 * lt > r + 1e-12 || lt >= r - l {
                    continue;
                }
                let xi_l = 1.0 / (1.0 + compliance / lt);
                let Ok(delta) = bank.delta(&here, Some(xi_l), Some(lt)) else {
                    continue;
                };
                let (s, j, _) = misfit_of(&delta, false);
                if j < length.2 - LENGTH_MISFIT {
                    length = (lt, 1.0 / (1.0 + s * (1.0 / xi_l - 1.0)), j);
                }
            }
            let resolved = length.0 != CANDIDATE_LENGTH_M;
            // What the data fix is the compliance `L (1/xi - 1)`: its standard
            // error carried over to the length taken.
            let xi_taken = if resolved { length.1 } else { xi };
            let xi_sd = xi_sd / (xi * xi) * CANDIDATE_LENGTH_M / length.0 * xi_taken * xi_taken;
            fit.shaft = Some(ShaftEstimate {
                segment,
                position: nearest_position(&bank.rotor, segment, x, CANDIDATE_LENGTH_M),
                position_m: x,
                position_sd_m: sd,
                xi: xi_taken,
                xi_sd,
                length_m: length.0,
                length_resolved: resolved,
                misfit: length.2,
            });
            // Another place: the best candidate of another segment, or far in this one.
            fit.alternative = fit
                .hypotheses
                .iter()
                .skip(1)
                .find(|h| match h.suspect {
                    Suspect::Shaft {
                        segment: s2,
                        centre_m: c2,
                    } => s2 != segment || (c2 - x).abs() > 3.0 * (grid[1] - grid[0]),
                    Suspect::Bearing { .. } => true,
                })
                .filter(|h| h.probability >= 0.1 * fit.hypotheses[0].probability)
                .map(|h| Alternative {
                    suspect: h.suspect,
                    misfit_excess: h.misfit - best.misfit,
                    equal: h.misfit - best.misfit <= EQUAL_MISFIT,
                });
        }
        Suspect::Bearing { axis, component } => {
            let suspect = best.suspect;
            let mut factor = best.severity();
            let mut sd = f64::INFINITY;
            let mut jbest = best.misfit;
            for _ in 0..SEVERITY_ITERATIONS {
                if !(factor > FACTOR_RANGE.0 && factor < FACTOR_RANGE.1) || factor == 1.0 {
                    break;
                }
                // A factor the loop cannot take (unstable) ends the refinement there.
                let Ok(delta) = bank.delta(&suspect, Some(factor), None) else {
                    break;
                };
                let (s, j, b) = misfit_of(&delta, true);
                let next = 1.0 + s * (factor - 1.0);
                sd = (factor - 1.0).abs() / b.sqrt();
                jbest = j;
                let done = (next - factor).abs() < 1e-5;
                factor = next.clamp(FACTOR_RANGE.0, FACTOR_RANGE.1);
                if done {
                    break;
                }
            }
            fit.bearing = Some(BearingEstimate {
                axis,
                component,
                factor,
                factor_sd: sd,
                misfit: jbest,
            });
            fit.alternative = fit
                .hypotheses
                .iter()
                .skip(1)
                .find(|h| h.suspect != suspect)
                .filter(|h| h.probability >= 0.1 * fit.hypotheses[0].probability)
                .map(|h| Alternative {
                    suspect: h.suspect,
                    misfit_excess: h.misfit - best.misfit,
                    equal: h.misfit - best.misfit <= EQUAL_MISFIT,
                });
        }
    }
    Ok(())
}
