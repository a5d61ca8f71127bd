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

use nalgebra::{Complex, DMatrix, DVector};
use rotor_core::analysis::injection::injection_loop;
use rotor_core::controller::AXES;
use rotor_core::fault::Axis;
use rotor_core::spec::Segment;
use rotor_core::stepper::Ordering;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};
use serde::Serialize;

use crate::data::{ReadOptions, Run};
use crate::error::{Error, Result};
use crate::excitation::{test_signal, whole_samples};
use crate::signature::{
    faulty_rotor, shaft_grid, Component, Suspect, CANDIDATE_XI, ORACLE_ELEMENTS,
};
use crate::training::parallel;

/// Measured FRFs of one test: per output, per line.
#[derive(Debug, Clone)]
pub struct FrfSet {
    pub run: String,
    /// Per line, the axis (0..3) whose injected current excited it: a test
    /// of several axes at once deals its lines to them.
    pub line_axis: Vec<usize>,
    pub outputs: Vec<String>,
    pub freq_hz: Vec<f64>,
    pub h: Vec<Vec<Complex<f64>>>,
    /// Per line, the covariance `E[(H1 - H)(H1 - H)^H]` across the outputs
    /// ([`measure_set`]).
    pub cov: Vec<DMatrix<Complex<f64>>>,
}

/// The responses a test uses by default: the bearing displacements, the two
/// inner discs and the bearing currents, in the excited axes' planes.
pub fn default_outputs(axes: &[usize]) -> Vec<String> {
    let mut out = Vec::new();
    for p in ["y", "z"] {
        if axes.iter().any(|&a| AXES[a].starts_with(p)) {
            out.extend([
                format!("bearing_{p}1"),
                format!("bearing_{p}4"),
                format!("d2_{p}"),
                format!("d3_{p}"),
                format!("current_{p}1"),
                format!("current_{p}4"),
            ]);
        }
    }
    out
}

/// Reads the FRFs `outputs / injected` of an excitation run, period by
/// period, and the covariance of their errors across the outputs; in a test
/// of several axes each line's input is the axis that played it (the others
/// put no power there, so each line is a single-input estimate).
///
/// The outputs share their noise (the same force noise moves every disc), so
/// their errors at one line are correlated; weighting them as independent
/// would count one noise event several times. Per line, with `X_p`, `Y_p`
/// the spectra of period `p` and `n` periods: `H1 = sum Y_p X_p* / sum |X_p|^2`,
/// residuals `R_p = Y_p - H1 X_p`, and
/// `Cov(H1) = sum R_p R_p^H / ((n - 1) sum |X_p|^2)` (`n - 1` complex degrees
/// of freedom, as in [`crate::frf`]'s confidence circle).
pub fn measure_set(run: &Run, read: &ReadOptions, outputs: Option<&[String]>) -> Result<FrfSet> {
    let t = test_signal(run)?.clone();
    let excited = t.excited();
    // test_signal checked the names.
    let axes: Vec<usize> = excited
        .iter()
        .filter_map(|x| AXES.iter().position(|a| *a == x.axis))
        .collect();
    let outputs: Vec<String> = outputs.map_or_else(|| default_outputs(&axes), <[String]>::to_vec);
    if outputs.is_empty() {
        return Err(Error::arg("--outputs", "", "needs at least one response"));
    }
    let n_in = excited.len();
    let mut signals: Vec<String> = excited.iter().map(|x| x.input_signal.clone()).collect();
    signals.extend(outputs.iter().cloned());
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); signals.len()];
    let axis_t = run.read(read, &signals, &mut |row| {
        for (c, v) in cols.iter_mut().zip(row.values) {
            c.push(*v);
        }
        Ok(())
    })?;
    let dt = axis_t.dt;
    let seg = whole_samples(run, "test period", t.period_s, dt)?;
    let skip = (t.settle_periods as f64 * t.period_s / dt).round() as usize;
    let periods = cols[0].len().saturating_sub(skip) / seg;
    if periods < 3 {
        return Err(Error::data(
            &run.path,
            format!(
                "{} samples hold {periods} whole periods of {seg} samples after the {skip} settling samples; 3 are needed",
                cols[0].len()
            ),
        ));
    }
    // (bin, input) per line, from the lowest.
    let mut lines: Vec<(usize, usize)> = excited
        .iter()
        .enumerate()
        .flat_map(|(i, x)| {
            x.lines_hz
                .iter()
                .map(move |f| ((f * t.period_s).round() as usize, i))
        })
        .filter(|&(k, _)| k >= 1 && k < seg / 2)
        .collect();
    lines.sort_unstable();
    let bins: Vec<usize> = lines.iter().map(|l| l.0).collect();
    if bins.is_empty() {
        return Err(Error::data(
            &run.path,
            "the test signal has no multisine line below the record's Nyquist frequency",
        ));
    }
    let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(seg);
    // spectra[signal][period][line]
    let mut spectra = vec![vec![vec![Complex::new(0.0, 0.0); bins.len()]; periods]; signals.len()];
    let mut buf = vec![Complex::new(0.0, 0.0); seg];
    for (c, col) in cols.iter().enumerate() {
        for p in 0..periods {
            let part = &col[skip + p * seg..skip + (p + 1) * seg];
            if let Some(i) = part.iter().position(|v| !v.is_finite()) {
                return Err(Error::data(
                    &run.path,
                    format!("{} sample {} is not finite", signals[c], skip + p * seg + i),
                ));
            }
            for (b, v) in buf.iter_mut().zip(part) {
                *b = Complex::new(*v, 0.0);
            }
            fft.process(&mut buf);
            for (j, &k) in bins.iter().enumerate() {
                spectra[c][p][j] = buf[k];
            }
        }
    }
    let n_out = outputs.len();
    let mut h = vec![Vec::with_capacity(bins.len()); n_out];
    let mut cov = Vec::with_capacity(bins.len());
    for (j, &(_, i)) in lines.iter().enumerate() {
        let sxx: f64 = (0..periods).map(|p| spectra[i][p][j].norm_sqr()).sum();
        let hj: Vec<Complex<f64>> = (0..n_out)
            .map(|o| {
                (0..periods)
                    .map(|p| spectra[o + n_in][p][j] * spectra[i][p][j].conj())
                    .sum::<Complex<f64>>()
                    / sxx
            })
            .collect();
        let mut c = DMatrix::<Complex<f64>>::zeros(n_out, n_out);
        for p in 0..periods {
            let x = spectra[i][p][j];
            let r: Vec<Complex<f64>> = (0..n_out)
                .map(|o| spectra[o + n_in][p][j] - hj[o] * x)
                .collect();
            for a in 0..n_out {
                for b in 0..n_out {
                    c[(a, b)] += r[a] * r[b].conj();
                }
            }
        }
        c /= Complex::new((periods as f64 - 1.0) * sxx, 0.0);
        for (o, v) in hj.into_iter().enumerate() {
            h[o].push(v);
        }
        cov.push(c);
    }
    Ok(FrfSet {
        run: run.name.clone(),
        line_axis: lines.iter().map(|&(_, i)| axes[i]).collect(),
        outputs,
        freq_hz: bins.iter().map(|&k| k as f64 / t.period_s).collect(),
        h,
        cov,
    })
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
        if s.line_axis != first.line_axis
            || s.outputs != first.outputs
            || s.freq_hz != first.freq_hz
        {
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
        }
    }
    for (k, c) in out.cov.iter_mut().enumerate() {
        *c = sets
            .iter()
            .fold(DMatrix::zeros(c.nrows(), c.ncols()), |acc, s| {
                acc + &s.cov[k]
            })
            / Complex::new(m * m, 0.0);
    }
    Ok(out)
}

/// The model's FRFs of the excitation test for many rotors.
pub struct FrfBank {
    pub rotor: RotorSpec,
    /// Per line, the excited axis.
    pub line_axis: Vec<usize>,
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
        let n_lines = self.freq_hz.len();
        let mut r = DMatrix::<Complex<f64>>::zeros(self.outputs.len(), n_lines);
        let mut axes = self.line_axis.clone();
        axes.sort_unstable();
        axes.dedup();
        for axis in axes {
            let mine: Vec<usize> = (0..n_lines)
                .filter(|&k| self.line_axis[k] == axis)
                .collect();
            let lp = injection_loop(
                &plant,
                &sys.controller(),
                self.ordering,
                self.step_s,
                axis,
                &self.outputs,
            )?;
            let f: Vec<f64> = mine.iter().map(|&k| self.freq_hz[k]).collect();
            let part = lp.response(&f)?;
            for (j, &k) in mine.iter().enumerate() {
                r.column_mut(k).copy_from(&part.column(j));
            }
        }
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
            line_axis: test.line_axis.clone(),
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
    /// `2 sum w |d|^2`: the measured change against no change
    /// (chi-square with `2 n_values` degrees of freedom when healthy).
    pub j0: f64,
    /// Complex values fitted (outputs x lines, usable ones).
    pub n_values: usize,
    /// Best candidate's reduction of `j0` (`2 a^2 / b`, chi-square(1) when healthy).
    pub delta_j: f64,
    /// Detection threshold on `delta_j`: chi-square(1) at a 1e-3 false-alarm
    /// rate shared over the candidates (Bonferroni).
    pub threshold: f64,
    pub detected: bool,
    /// The fault; a shaft zone's centre refined between the grid's candidates.
    pub suspect: Suspect,
    /// A shaft zone: the grid candidate its refinement started from [m].
    pub grid_centre_m: Option<f64>,
    /// A shaft zone: `delta J` at the refined place and severity.
    pub refined_delta_j: Option<f64>,
    /// xi of the zone, or the bearing's factor, refined on the model.
    pub severity: f64,
    /// The runner-up of another kind or segment and its `delta_j`.
    pub runner_up: Option<(Suspect, f64)>,
}

/// Per line, the Cholesky factor of the change's covariance (test plus
/// baseline): whitening with it makes the changes at one line independent
/// and of unit variance, whatever the outputs share.
struct Whitener {
    n_lines: usize,
    n_out: usize,
    lines: Vec<(usize, DMatrix<Complex<f64>>)>,
}

impl Whitener {
    fn new(test: &FrfSet, base: &FrfSet) -> Whitener {
        let lines = (0..test.freq_hz.len())
            .filter_map(|k| {
                let c = &test.cov[k] + &base.cov[k];
                if !c.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                    return None;
                }
                c.cholesky().map(|ch| (k, ch.l()))
            })
            .collect();
        Whitener {
            n_lines: test.freq_hz.len(),
            n_out: test.outputs.len(),
            lines,
        }
    }

    /// The whitened values of a flat (output-major) vector, line by line;
    /// lines with a non-finite value are left out (empty).
    fn apply(&self, v: &[Complex<f64>]) -> Vec<Vec<Complex<f64>>> {
        self.lines
            .iter()
            .map(|(k, l)| {
                let x = DVector::from_iterator(
                    self.n_out,
                    (0..self.n_out).map(|o| v[o * self.n_lines + k]),
                );
                if !x.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                    return Vec::new();
                }
                l.solve_lower_triangular(&x)
                    .map(|y| y.iter().copied().collect())
                    .unwrap_or_default()
            })
            .collect()
    }
}

/// `a = sum Re(s~* d~)`, `b = sum |s~|^2` over the lines where both whitened
/// vectors exist.
fn weighted(d: &[Vec<Complex<f64>>], s: &[Vec<Complex<f64>>]) -> (f64, f64) {
    let mut a = 0.0;
    let mut b = 0.0;
    for (d, s) in d.iter().zip(s) {
        if d.is_empty() || s.len() != d.len() {
            continue;
        }
        for (d, s) in d.iter().zip(s) {
            a += (s.conj() * d).re;
            b += s.norm_sqr();
        }
    }
    (a, b)
}

fn flat(set: &FrfSet) -> Vec<Complex<f64>> {
    set.h.iter().flatten().copied().collect()
}

/// Standard normal quantile from the t quantile at a large number of degrees of freedom.
fn normal_quantile(p: f64) -> f64 {
    crate::stats::t_quantile(p, 1e7)
}

/// Fits `test - base` by each candidate.
pub fn fit(bank: &FrfBank, base: &FrfSet, test: &FrfSet) -> Result<FrfFit> {
    if test.line_axis != base.line_axis
        || test.outputs != base.outputs
        || test.freq_hz != base.freq_hz
    {
        return Err(Error::arg(
            "TEST",
            &test.run,
            "its test (axis, outputs, lines) is not the baseline's",
        ));
    }
    let d: Vec<Complex<f64>> = flat(test)
        .iter()
        .zip(&flat(base))
        .map(|(a, b)| a - b)
        .collect();
    let white = Whitener::new(test, base);
    let dw = white.apply(&d);
    let usable: usize = dw.iter().map(Vec::len).sum();
    if usable == 0 {
        return Err(Error::Diagnosis(format!(
            "{}: no usable line: every FRF value or its covariance is missing (is the test signal in the record?)",
            test.run
        )));
    }
    // Whitened, each complex value has E|d~|^2 = 1: twice the sum of squares
    // is chi-square with 2 degrees of freedom per value when nothing changed,
    // and 2 a^2 / b chi-square(1) for a candidate.
    let j0: f64 = 2.0 * dw.iter().flatten().map(|z| z.norm_sqr()).sum::<f64>();
    let scores: Vec<(f64, f64)> = bank
        .candidates
        .iter()
        .map(|(c, s)| {
            let (a, b) = weighted(&dw, &white.apply(s));
            // A shaft zone only loses stiffness: a change of the other sign
            // is no such fault.
            let wrong_sign = matches!(c, Suspect::Shaft { .. }) && a <= 0.0;
            if b > 0.0 && !wrong_sign {
                (2.0 * a * a / b, a / b)
            } else {
                (0.0, 0.0)
            }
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
    // The measured change's weighted projections on a candidate's.
    let project = |suspect: &Suspect, severity: f64| -> Option<(f64, f64)> {
        let s = bank.change(suspect, Some(severity)).ok()?;
        Some(weighted(&dw, &white.apply(&s)))
    };
    // Severity of `suspect` from `severity`: a few rounds on the model; a
    // severity the model cannot take (an unstable loop) ends them at the
    // last one it could.
    let severity_of = |suspect: &Suspect, mut severity: f64, mut excess: f64| -> f64 {
        for _ in 0..8 {
            let Some((a, b)) = project(suspect, severity) else {
                break;
            };
            if b <= 0.0 || a <= 0.0 {
                break;
            }
            excess *= a / b;
            severity = to_severity(excess).clamp(0.05, 1.95);
            if (a / b - 1.0).abs() < 1e-4 {
                break;
            }
        }
        severity
    };
    let excess = unit * scores[best].1;
    let mut severity = to_severity(excess).clamp(0.05, 1.95);
    let mut suspect = suspect;
    let mut grid_centre_m = None;
    let mut refined_delta_j = None;
    if detected {
        if let Suspect::Shaft { .. } = suspect {
            // The zone's centre between the grid's candidates, at its own
            // estimated severity: a xi = 0.95 zone does not change the
            // responses as a scaled-down xi = 0.7 one (the bank's) does, so
            // the grid's best can be a deeper zone elsewhere. Refined from
            // each of the few best local maxima of the grid's delta J, the
            // place that then explains most is kept.
            let mut best_refined: Option<(f64, f64, f64, Suspect)> = None;
            for start in refinement_starts(bank, &scores, best) {
                let Suspect::Shaft { segment, centre_m } = bank.candidates[start].0 else {
                    continue;
                };
                let at = |x: f64| Suspect::Shaft {
                    segment,
                    centre_m: x,
                };
                let excess = unit * scores[start].1;
                let mut xi =
                    severity_of(&at(centre_m), to_severity(excess).clamp(0.05, 1.95), excess);
                let grid = shaft_grid(&bank.rotor, segment);
                let step = grid[1] - grid[0];
                let (lo_m, hi_m) = (grid[0], grid[grid.len() - 1]);
                // delta J of the zone at `x` with xi, its scale fitted (0: no such fault there).
                let score = |x: f64, xi: f64| match project(&at(x), xi) {
                    Some((a, b)) if a > 0.0 && b > 0.0 => 2.0 * a * a / b,
                    _ => 0.0,
                };
                let mut x = centre_m;
                for _ in 0..REFINE_PASSES {
                    x = golden_max(
                        &|x| score(x, xi),
                        (x - step).max(lo_m),
                        (x + step).min(hi_m),
                        x,
                    );
                    xi = severity_of(&at(x), xi, unit_of(xi));
                }
                let dj = score(x, xi);
                if best_refined.as_ref().is_none_or(|b| dj > b.0) {
                    best_refined = Some((dj, xi, centre_m, at(x)));
                }
            }
            if let Some((dj, xi, start_m, place)) = best_refined {
                refined_delta_j = Some(dj);
                severity = xi;
                grid_centre_m = Some(start_m);
                suspect = place;
            }
        } else {
            severity = severity_of(&suspect, severity, excess);
        }
    }
    Ok(FrfFit {
        run: test.run.clone(),
        j0,
        n_values: usable,
        delta_j: scores[best].0,
        threshold,
        detected,
        suspect,
        grid_centre_m,
        refined_delta_j,
        severity,
        runner_up,
    })
}

/// Shaft candidates the refinement starts from: the best, and the other
/// local maxima of the grid's `delta J` within a segment (a candidate at
/// least as good as its neighbours) above half the best's, at most
/// [`REFINE_STARTS`] in all, best first.
fn refinement_starts(bank: &FrfBank, scores: &[(f64, f64)], best: usize) -> Vec<usize> {
    let shaft = |i: usize| match bank.candidates[i].0 {
        Suspect::Shaft { segment, .. } => Some(segment),
        Suspect::Bearing { .. } => None,
    };
    let mut starts: Vec<usize> = (0..bank.candidates.len())
        .filter(|&i| {
            let Some(seg) = shaft(i) else {
                return false;
            };
            let neighbour_ok = |j: Option<usize>| {
                j.filter(|&j| j < bank.candidates.len() && shaft(j) == Some(seg))
                    .is_none_or(|j| scores[i].0 >= scores[j].0)
            };
            i == best
                || (scores[i].0 > 0.5 * scores[best].0
                    && neighbour_ok(i.checked_sub(1))
                    && neighbour_ok(Some(i + 1)))
        })
        .collect();
    // The best first (`false` sorts before `true`), then by delta J.
    starts.sort_by(|&a, &b| {
        (a != best)
            .cmp(&(b != best))
            .then(scores[b].0.total_cmp(&scores[a].0))
    });
    starts.truncate(REFINE_STARTS);
    starts
}

/// Passes of position then severity in the refinement of a shaft zone.
const REFINE_PASSES: usize = 2;

/// Grid maxima a shaft zone's refinement starts from.
const REFINE_STARTS: usize = 3;

/// `1/xi - 1` of a shaft zone's severity: what its change grows with.
fn unit_of(xi: f64) -> f64 {
    1.0 / xi - 1.0
}

/// The maximum of `f` on `[lo, hi]` by golden section (the bracket's ends
/// tried too: a zone against a disc or a shaft end is a maximum there),
/// never worse than `x0`.
fn golden_max(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64, x0: f64) -> f64 {
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut c = b - phi * (b - a);
    let mut e = a + phi * (b - a);
    let (mut fc, mut fe) = (f(c), f(e));
    for _ in 0..12 {
        if fc > fe {
            b = e;
            e = c;
            fe = fc;
            c = b - phi * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = e;
            fc = fe;
            e = a + phi * (b - a);
            fe = f(e);
        }
    }
    let mut best = if fc > fe { (c, fc) } else { (e, fe) };
    for x in [lo, hi, x0] {
        let v = f(x);
        if v > best.1 {
            best = (x, v);
        }
    }
    best.0
}
