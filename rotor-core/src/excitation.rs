//! Test signals for the AMB as an exciter (ISO 14839-3): a periodic current
//! added to one axis' control current, so that the frequency responses of the
//! running loop (its sensitivity function above all) can be measured from a
//! run instead of only computed from the model.
//!
//! Every signal is a pure function of time with period `period_s`: the
//! controller FMU holds no generator state but its parameters and its clock,
//! a state saved and restored gives the same samples bit for bit, and a
//! master that starts the run at any time sees the same signal. All three
//! kinds put their power on the harmonics of `1 / period_s`, so averaging
//! the spectra of whole periods (no window, no leakage) estimates the
//! responses on those lines.

use crate::controller::AXES;
use crate::error::{Result, RotorError};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// What the generator plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExcitationKind {
    /// No signal (the default).
    Off,
    /// Sum of sines on harmonics of `1/period` in the band, random phases
    /// (seeded), scaled to the peak amplitude: every line excited in every
    /// period, the standard signal of a frequency-response test.
    Multisine,
    /// Logarithmic sine sweep from the lower to the upper band edge once per
    /// period, peak = amplitude.
    Sweep,
    /// Maximum-length pseudo-random binary sequence of +-amplitude, clocked at
    /// least 2.5 times the upper band edge, one sequence per period.
    Prbs,
}

impl ExcitationKind {
    /// The FMU's integer code (`excitation_kind`).
    pub fn code(self) -> i32 {
        match self {
            ExcitationKind::Off => 0,
            ExcitationKind::Multisine => 1,
            ExcitationKind::Sweep => 2,
            ExcitationKind::Prbs => 3,
        }
    }

    pub fn from_code(code: i32) -> Result<ExcitationKind> {
        Ok(match code {
            0 => ExcitationKind::Off,
            1 => ExcitationKind::Multisine,
            2 => ExcitationKind::Sweep,
            3 => ExcitationKind::Prbs,
            c => {
                return Err(RotorError::invalid(
                    "excitation_kind",
                    c,
                    "must be 0 (off), 1 (multisine), 2 (logarithmic sweep) or 3 (PRBS)",
                ))
            }
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            ExcitationKind::Off => "off",
            ExcitationKind::Multisine => "multisine",
            ExcitationKind::Sweep => "sweep",
            ExcitationKind::Prbs => "prbs",
        }
    }
}

/// The generator's parameters (the controller FMU's `excitation_*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExcitationSpec {
    pub kind: ExcitationKind,
    /// Axis index in [`AXES`] order (y1, y4, z1, z4).
    pub axis: usize,
    /// Several axes at once (multisine only): bit `i` excites `AXES[i]`
    /// (1 y1, 2 y4, 4 z1, 8 z4); 0 is `axis` alone. The lines are dealt to
    /// the excited axes in turn, from the lowest up, so that each line is
    /// excited on one axis only: one test measures every column of the
    /// loop's frequency-response matrix the axes span, on interleaved
    /// lines, each axis' signal scaled to `amplitude_a` peak by itself (a
    /// coil's limit is its own).
    pub axes: u8,
    /// Peak of the injected current [A].
    pub amplitude_a: f64,
    /// Lower band edge [Hz].
    pub f_min_hz: f64,
    /// Upper band edge [Hz].
    pub f_max_hz: f64,
    /// Period of the signal [s]: its frequency resolution is `1/period_s`.
    pub period_s: f64,
    /// Multisine: at most this many lines (log-spaced harmonics when the
    /// band holds more).
    pub lines: u32,
    /// Multisine phases, PRBS start state.
    pub seed: u64,
}

impl Default for ExcitationSpec {
    fn default() -> Self {
        ExcitationSpec {
            kind: ExcitationKind::Off,
            axis: 0,
            axes: 0,
            amplitude_a: 0.02,
            f_min_hz: 5.0,
            f_max_hz: 2000.0,
            period_s: 1.0,
            lines: 200,
            seed: 1,
        }
    }
}

/// Largest PRBS register: 2^20 - 1 bits per period.
const MAX_PRBS_ORDER: u32 = 20;
/// Peak search grid of the multisine: points per cycle of its highest line.
const PEAK_GRID_PER_CYCLE: usize = 16;
const MAX_PEAK_GRID: usize = 1 << 20;
/// Most multisine lines, and the highest harmonic whose peak the grid
/// still resolves with [`PEAK_GRID_PER_CYCLE`] points per cycle: bounds on
/// the work at initialization (lines x grid sines) and on the peak's error.
const MAX_LINES: u32 = 10_000;
const MAX_HARMONIC: u64 = (MAX_PEAK_GRID / PEAK_GRID_PER_CYCLE) as u64;
/// Sine evaluations the peak search may take (about a second).
const MAX_PEAK_WORK: u64 = 200_000_000;

impl ExcitationSpec {
    /// Checks the values; `current_limit_a` is the largest current the
    /// signal may reach (a coil's bias current: beyond it one magnet's
    /// current would have to turn negative and the force law leaves its
    /// linear range).
    pub fn validate(&self, current_limit_a: f64) -> Result<()> {
        if self.kind == ExcitationKind::Off {
            return Ok(());
        }
        if self.axis >= AXES.len() {
            return Err(RotorError::invalid(
                "excitation_axis",
                self.axis,
                "must be 0 (y1), 1 (y4), 2 (z1) or 3 (z4)",
            ));
        }
        if self.axes > 15 {
            return Err(RotorError::invalid(
                "excitation_axes",
                self.axes,
                "must be 0 (excitation_axis alone) or a sum of 1 (y1), 2 (y4), 4 (z1), 8 (z4)",
            ));
        }
        let n_axes = self.excited_axes().len();
        if n_axes > 1 && self.kind != ExcitationKind::Multisine {
            return Err(RotorError::invalid(
                "excitation_axes",
                self.axes,
                format!(
                    "several axes at once need a multisine (their lines interleaved); a {} would excite every axis on the same frequencies",
                    self.kind.name()
                ),
            ));
        }
        if !(self.amplitude_a.is_finite() && self.amplitude_a >= 0.0) {
            return Err(RotorError::invalid(
                "excitation_amplitude_a",
                self.amplitude_a,
                "must be finite and >= 0 A",
            ));
        }
        if !(current_limit_a.is_finite() && current_limit_a > 0.0) {
            return Err(RotorError::invalid(
                "current_limit_a",
                current_limit_a,
                "must be finite and > 0 A",
            ));
        }
        if self.amplitude_a > current_limit_a {
            return Err(RotorError::invalid(
                "excitation_amplitude_a",
                format!("{} A", self.amplitude_a),
                format!(
                    "the test signal would saturate the bearing: its peak exceeds current_limit_a = {current_limit_a} A"
                ),
            ));
        }
        if !(self.period_s.is_finite() && self.period_s > 0.0) {
            return Err(RotorError::invalid(
                "excitation_period_s",
                self.period_s,
                "must be finite and > 0 s",
            ));
        }
        if !(self.f_min_hz.is_finite() && self.f_min_hz > 0.0) {
            return Err(RotorError::invalid(
                "excitation_f_min_hz",
                self.f_min_hz,
                "must be finite and > 0 Hz",
            ));
        }
        // A multisine of one line (f_min = f_max) is a single-tone test.
        let sweep = self.kind == ExcitationKind::Sweep;
        if !(self.f_max_hz.is_finite()
            && (self.f_max_hz > self.f_min_hz || (!sweep && self.f_max_hz == self.f_min_hz)))
        {
            return Err(RotorError::invalid(
                "excitation_f_max_hz",
                self.f_max_hz,
                format!(
                    "must be finite and {} excitation_f_min_hz = {}",
                    if sweep { "above" } else { "at least" },
                    self.f_min_hz
                ),
            ));
        }
        match self.kind {
            ExcitationKind::Multisine => {
                if self.lines == 0 || self.lines > MAX_LINES {
                    return Err(RotorError::invalid(
                        "excitation_lines",
                        self.lines,
                        format!("must be 1..={MAX_LINES}"),
                    ));
                }
                if let Some((lo, hi)) = self.harmonic_range() {
                    let lines = (hi - lo + 1).min(self.lines as u64);
                    let grid = (PEAK_GRID_PER_CYCLE as u64 * hi).clamp(1024, MAX_PEAK_GRID as u64);
                    if hi <= MAX_HARMONIC && lines * grid > MAX_PEAK_WORK {
                        return Err(RotorError::invalid(
                            "excitation_lines",
                            self.lines,
                            format!(
                                "{lines} lines up to harmonic {hi} need {} sine evaluations to find the peak (at most {MAX_PEAK_WORK:e}): fewer lines or a shorter period",
                                lines * grid
                            ),
                        ));
                    }
                    if hi > MAX_HARMONIC {
                        return Err(RotorError::invalid(
                            "excitation_period_s",
                            self.period_s,
                            format!(
                                "the band's top line is harmonic {hi} of 1/period; at most {MAX_HARMONIC} (shorten the period or lower excitation_f_max_hz = {})",
                                self.f_max_hz
                            ),
                        ));
                    }
                }
                let n_lines = self.harmonics().len();
                if n_lines > 0 && n_lines < n_axes {
                    return Err(RotorError::invalid(
                        "excitation_lines",
                        self.lines,
                        format!(
                            "the band holds {n_lines} lines for {n_axes} excited axes: each axis needs one at least"
                        ),
                    ));
                }
                if self.harmonic_range().is_none() {
                    return Err(RotorError::invalid(
                        "excitation_period_s",
                        self.period_s,
                        format!(
                            "no harmonic of 1/period = {} Hz lies in the band [{}, {}] Hz",
                            1.0 / self.period_s,
                            self.f_min_hz,
                            self.f_max_hz
                        ),
                    ));
                }
            }
            ExcitationKind::Prbs if self.prbs_order() > MAX_PRBS_ORDER => {
                return Err(RotorError::invalid(
                    "excitation_period_s",
                    self.period_s,
                    format!(
                        "a PRBS clocked at 2.5 x {} Hz needs more than 2^{MAX_PRBS_ORDER} bits per period; shorten the period",
                        self.f_max_hz
                    ),
                ));
            }
            _ => {}
        }
        Ok(())
    }

    /// First and last harmonic of `1/period` in the band.
    fn harmonic_range(&self) -> Option<(u64, u64)> {
        let lo = (self.f_min_hz * self.period_s - 1e-9).ceil().max(1.0);
        let hi = (self.f_max_hz * self.period_s + 1e-9).floor();
        (hi >= lo && hi < 1e12).then_some((lo as u64, hi as u64))
    }

    /// Register length of the PRBS: the shortest whose clock
    /// `(2^n - 1)/period` reaches 2.5 times the upper band edge, where the
    /// sequence's spectrum has fallen by about 1 dB only.
    fn prbs_order(&self) -> u32 {
        let bits = 2.5 * self.f_max_hz * self.period_s + 1.0;
        let n = bits.log2().ceil();
        if n.is_finite() {
            n.clamp(2.0, 64.0) as u32
        } else {
            64
        }
    }

    /// The generator, after [`Self::validate`].
    pub fn generator(&self, current_limit_a: f64) -> Result<Generator> {
        self.validate(current_limit_a)?;
        let wave = match self.kind {
            ExcitationKind::Off => Wave::Off,
            ExcitationKind::Multisine => multisine(self),
            ExcitationKind::Sweep => Wave::Sweep,
            ExcitationKind::Prbs => prbs(self),
        };
        Ok(Generator { spec: *self, wave })
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Lines {
    harmonics: Vec<u64>,
    phases: Vec<f64>,
    line_amplitude_a: f64,
}

impl Lines {
    /// The signal at `x` periods into the period.
    fn at(&self, x: f64) -> f64 {
        self.line_amplitude_a
            * self
                .harmonics
                .iter()
                .zip(&self.phases)
                .map(|(&k, &p)| (2.0 * PI * frac(k as f64 * x) + p).sin())
                .sum::<f64>()
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Wave {
    Off,
    /// Per excited axis (index in [`AXES`]): its harmonic numbers, phases
    /// [rad] and per-line amplitude [A].
    Multisine(Vec<(usize, Lines)>),
    Sweep,
    /// One period of the sequence (0/1) and its clock [Hz].
    Prbs {
        bits: Vec<u8>,
        clock_hz: f64,
    },
}

/// The test signal of an [`ExcitationSpec`].
#[derive(Debug, Clone, PartialEq)]
pub struct Generator {
    spec: ExcitationSpec,
    wave: Wave,
}

impl ExcitationSpec {
    /// The harmonics of `1/period` a multisine plays (empty for the other
    /// kinds or without a harmonic in the band).
    fn harmonics(&self) -> Vec<u64> {
        let Some((lo, hi)) = self.harmonic_range() else {
            return Vec::new();
        };
        if self.kind != ExcitationKind::Multisine {
            return Vec::new();
        }
        let count = hi - lo + 1;
        let mut harmonics: Vec<u64> = if count <= self.lines as u64 {
            (lo..=hi).collect()
        } else if self.lines == 1 {
            vec![lo]
        } else {
            // Log-spaced harmonics: equal lines per decade, as the resonances
            // of a rotor are spread over decades; rounding merges some at the
            // low end.
            let (a, b) = ((lo as f64).ln(), (hi as f64).ln());
            let n = self.lines as usize;
            (0..n)
                .map(|j| (a + (b - a) * j as f64 / (n - 1) as f64).exp().round() as u64)
                .map(|k| k.clamp(lo, hi))
                .collect()
        };
        harmonics.dedup();
        harmonics
    }

    /// The frequencies [Hz] a multisine puts power on (empty for the other
    /// kinds, whose power spreads over every harmonic of `1/period` in the
    /// band); needs no generator, so no peak search.
    pub fn lines_hz(&self) -> Vec<f64> {
        self.harmonics()
            .iter()
            .map(|&k| k as f64 / self.period_s)
            .collect()
    }

    /// The excited axes in [`AXES`] order: `axis` alone when `axes` is 0.
    pub fn excited_axes(&self) -> Vec<usize> {
        if self.axes == 0 {
            vec![self.axis]
        } else {
            (0..AXES.len())
                .filter(|i| self.axes & (1 << i) != 0)
                .collect()
        }
    }

    /// The lines [Hz] on one axis (every line with one axis excited; none
    /// on an axis the test leaves alone).
    pub fn lines_on_axis_hz(&self, axis: usize) -> Vec<f64> {
        let axes = self.excited_axes();
        let Some(rank) = axes.iter().position(|&a| a == axis) else {
            return Vec::new();
        };
        dealt(&self.lines_hz(), rank, axes.len())
    }
}

/// The share of `all` the axis of `rank` among `n` excited axes plays: the
/// lines are dealt in turn from the lowest, `rank`, `rank + n`, ...
fn dealt<T: Copy>(all: &[T], rank: usize, n: usize) -> Vec<T> {
    all.iter().skip(rank).step_by(n).copied().collect()
}

fn multisine(spec: &ExcitationSpec) -> Wave {
    let harmonics = spec.harmonics();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(spec.seed);
    // Drawn for every line in turn, whatever axis it goes to: one axis' test
    // plays the phases it played before axes could be several.
    let phases: Vec<f64> = harmonics
        .iter()
        .map(|_| 2.0 * PI * rng.random::<f64>())
        .collect();
    let axes = spec.excited_axes();
    let n = axes.len();
    let k_max = *harmonics.last().expect("at least one line") as usize;
    let m = (PEAK_GRID_PER_CYCLE * k_max).clamp(1024, MAX_PEAK_GRID);
    Wave::Multisine(
        axes.iter()
            .enumerate()
            .map(|(rank, &axis)| {
                let mut lines = Lines {
                    harmonics: dealt(&harmonics, rank, n),
                    phases: dealt(&phases, rank, n),
                    line_amplitude_a: 1.0,
                };
                // Unit lines' peak on a fine grid over one period.
                let peak = (0..m)
                    .map(|j| lines.at(j as f64 / m as f64).abs())
                    .fold(0.0f64, f64::max);
                lines.line_amplitude_a = spec.amplitude_a / peak;
                (axis, lines)
            })
            .collect(),
    )
}

/// Feedback taps (bit numbers from 1 at the least significant end) of
/// maximum-length shift registers shifting left, two or four per register.
fn prbs_taps(n: u32) -> &'static [u32] {
    match n {
        2 => &[2, 1],
        3 => &[3, 2],
        4 => &[4, 3],
        5 => &[5, 3],
        6 => &[6, 5],
        7 => &[7, 6],
        8 => &[8, 6, 5, 4],
        9 => &[9, 5],
        10 => &[10, 7],
        11 => &[11, 9],
        12 => &[12, 11, 10, 4],
        13 => &[13, 12, 11, 8],
        14 => &[14, 13, 12, 2],
        15 => &[15, 14],
        16 => &[16, 15, 13, 4],
        17 => &[17, 14],
        18 => &[18, 11],
        19 => &[19, 18, 17, 14],
        _ => &[20, 17],
    }
}

fn prbs(spec: &ExcitationSpec) -> Wave {
    let n = spec.prbs_order();
    let len = (1u64 << n) - 1;
    let taps = prbs_taps(n);
    let mask = len as u32;
    let mut state = (spec.seed % len) as u32 + 1;
    let bits = (0..len)
        .map(|_| {
            let fb = taps.iter().fold(0, |fb, &t| fb ^ ((state >> (t - 1)) & 1));
            let out = (state & 1) as u8;
            state = ((state << 1) | fb) & mask;
            out
        })
        .collect();
    Wave::Prbs {
        bits,
        clock_hz: len as f64 / spec.period_s,
    }
}

fn frac(x: f64) -> f64 {
    x - x.floor()
}

impl Generator {
    pub fn spec(&self) -> &ExcitationSpec {
        &self.spec
    }

    /// The injected current on the (first) excited axis at time `t` [s]
    /// (0 when off).
    pub fn value_a(&self, t: f64) -> f64 {
        self.on_axis_a(self.spec.excited_axes()[0], t)
    }

    /// The signal on `axis` at `t` [s]: 0 on an axis the test leaves alone.
    pub fn on_axis_a(&self, axis: usize, t: f64) -> f64 {
        let s = &self.spec;
        // Position in the period, in periods: [0, 1).
        let x = frac(t / s.period_s);
        // A period's start computed as k h can land an ulp below the
        // period's end: it is the start.
        let x = if x > 1.0 - 1e-9 { 0.0 } else { x };
        match &self.wave {
            Wave::Off => 0.0,
            Wave::Multisine(per_axis) => per_axis
                .iter()
                .find(|(a, _)| *a == axis)
                .map_or(0.0, |(_, lines)| lines.at(x)),
            _ if axis != s.axis => 0.0,
            Wave::Sweep => {
                // Eq. of a logarithmic sweep: f(tau) = f0 r^(tau/T), r = f1/f0.
                let ln_r = (s.f_max_hz / s.f_min_hz).ln();
                let phase = 2.0 * PI * s.f_min_hz * s.period_s / ln_r * ((x * ln_r).exp() - 1.0);
                s.amplitude_a * phase.sin()
            }
            Wave::Prbs { bits, clock_hz } => {
                let j = ((x * s.period_s * clock_hz) as usize).min(bits.len() - 1);
                s.amplitude_a * (2.0 * bits[j] as f64 - 1.0)
            }
        }
    }

    /// The frequencies [Hz] a multisine puts power on (empty for the other
    /// kinds, whose power spreads over every harmonic of `1/period` in the
    /// band).
    pub fn lines_hz(&self) -> Vec<f64> {
        self.spec.lines_hz()
    }

    /// Whether it plays anything.
    pub fn is_on(&self) -> bool {
        self.wave != Wave::Off && self.spec.amplitude_a > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: ExcitationKind) -> ExcitationSpec {
        ExcitationSpec {
            kind,
            amplitude_a: 0.05,
            f_min_hz: 10.0,
            f_max_hz: 1000.0,
            period_s: 0.5,
            lines: 100,
            seed: 7,
            ..Default::default()
        }
    }

    /// DFT of one period sampled at `m` points, one-sided amplitude per bin.
    fn line_amplitudes(g: &Generator, m: usize) -> Vec<f64> {
        axis_amplitudes(g, g.spec().axis, m)
    }

    #[test]
    fn multisine_has_power_on_its_lines_only_and_the_stated_peak() {
        let g = spec(ExcitationKind::Multisine).generator(0.3).unwrap();
        let lines = g.lines_hz();
        assert!(lines.len() > 80 && lines.len() <= 100, "{}", lines.len());
        assert!(lines[0] >= 10.0 && *lines.last().unwrap() <= 1000.0);
        let m = 4096;
        let amp = line_amplitudes(&g, m);
        let on: Vec<usize> = lines.iter().map(|f| (f * 0.5).round() as usize).collect();
        let level = amp[on[0]];
        for k in 1..m / 2 {
            if on.contains(&k) {
                assert!((amp[k] / level - 1.0).abs() < 1e-9, "line {k}");
            } else {
                assert!(amp[k] < 1e-12, "bin {k}: {}", amp[k]);
            }
        }
        let peak = (0..20000)
            .map(|j| g.value_a(j as f64 * 0.5 / 20000.0).abs())
            .fold(0.0, f64::max);
        assert!(peak <= 0.05 * 1.01 && peak > 0.05 * 0.99, "{peak}");
    }

    /// DFT amplitude per bin of `axis`' signal over one period.
    fn axis_amplitudes(g: &Generator, axis: usize, m: usize) -> Vec<f64> {
        let t = g.spec().period_s;
        let x: Vec<f64> = (0..m)
            .map(|j| g.on_axis_a(axis, j as f64 * t / m as f64))
            .collect();
        (0..m / 2)
            .map(|k| {
                let (mut re, mut im) = (0.0, 0.0);
                for (j, v) in x.iter().enumerate() {
                    let a = -2.0 * PI * (k * j) as f64 / m as f64;
                    re += v * a.cos();
                    im += v * a.sin();
                }
                2.0 * (re * re + im * im).sqrt() / m as f64
            })
            .collect()
    }

    #[test]
    fn several_axes_share_the_lines_each_on_one_axis_at_its_own_peak() {
        // y1, y4 and z4: lines dealt in turn from the lowest.
        let s = ExcitationSpec {
            axes: 0b1011,
            ..spec(ExcitationKind::Multisine)
        };
        let g = s.generator(0.3).unwrap();
        assert_eq!(s.excited_axes(), vec![0, 1, 3]);
        let all = s.lines_hz();
        let per: Vec<Vec<f64>> = (0..4).map(|a| s.lines_on_axis_hz(a)).collect();
        assert!(per[2].is_empty());
        assert_eq!(per[0][0], all[0]);
        assert_eq!(per[1][0], all[1]);
        assert_eq!(per[3][0], all[2]);
        assert_eq!(per.iter().map(Vec::len).sum::<usize>(), all.len());
        let m = 4096;
        for axis in 0..4 {
            let amp = axis_amplitudes(&g, axis, m);
            let on: Vec<usize> = per[axis]
                .iter()
                .map(|f| (f * 0.5).round() as usize)
                .collect();
            for (k, a) in amp.iter().enumerate().skip(1) {
                if on.contains(&k) {
                    assert!((a / amp[on[0]] - 1.0).abs() < 1e-9, "axis {axis} line {k}");
                } else {
                    assert!(*a < 1e-12, "axis {axis} bin {k}: {a}");
                }
            }
            if axis != 2 {
                let peak = (0..20000)
                    .map(|j| g.on_axis_a(axis, j as f64 * 0.5 / 20000.0).abs())
                    .fold(0.0, f64::max);
                assert!(
                    peak <= 0.05 * 1.01 && peak > 0.05 * 0.99,
                    "axis {axis}: {peak}"
                );
            }
        }
        // One axis named by the mask plays what excitation_axis plays.
        let one = ExcitationSpec {
            axes: 0b0100,
            ..spec(ExcitationKind::Multisine)
        };
        let alone = ExcitationSpec {
            axis: 2,
            ..spec(ExcitationKind::Multisine)
        };
        let (a, b) = (one.generator(0.3).unwrap(), alone.generator(0.3).unwrap());
        for j in 0..20 {
            let t = 0.0371 * j as f64;
            assert_eq!(a.on_axis_a(2, t).to_bits(), b.on_axis_a(2, t).to_bits());
        }
    }

    #[test]
    fn signals_repeat_every_period_and_are_seeded() {
        for kind in [
            ExcitationKind::Multisine,
            ExcitationKind::Sweep,
            ExcitationKind::Prbs,
        ] {
            let g = spec(kind).generator(0.3).unwrap();
            for j in 0..50 {
                let t = 0.0137 * j as f64;
                assert!((g.value_a(t) - g.value_a(t + 1.0)).abs() < 1e-9, "{kind:?}");
                assert!(g.value_a(t).abs() <= 0.05 * 1.01);
            }
            let again = spec(kind).generator(0.3).unwrap();
            assert_eq!(g.value_a(0.1234).to_bits(), again.value_a(0.1234).to_bits());
        }
        let other = ExcitationSpec {
            seed: 8,
            ..spec(ExcitationKind::Multisine)
        };
        let (a, b) = (
            spec(ExcitationKind::Multisine).generator(0.3).unwrap(),
            other.generator(0.3).unwrap(),
        );
        assert_ne!(a.value_a(0.1), b.value_a(0.1));
    }

    #[test]
    fn prbs_is_a_maximum_length_sequence() {
        for n in 2..=MAX_PRBS_ORDER.min(18) {
            // period chosen so the order is n
            let s = ExcitationSpec {
                kind: ExcitationKind::Prbs,
                f_min_hz: 0.1,
                f_max_hz: ((1u64 << n) - 1) as f64 / 2.5 * 0.999,
                period_s: 1.0,
                ..spec(ExcitationKind::Prbs)
            };
            assert_eq!(s.prbs_order(), n);
            let Wave::Prbs { bits, .. } = prbs(&s) else {
                unreachable!()
            };
            // An m-sequence of length 2^n - 1 has 2^(n-1) ones and its
            // state never repeats before the end: every n-bit window is
            // distinct (and none is all zeros).
            let ones = bits.iter().filter(|&&b| b == 1).count();
            assert_eq!(ones, 1 << (n - 1), "order {n}");
            let len = bits.len();
            let mut seen = std::collections::HashSet::new();
            for i in 0..len {
                let w: u32 = (0..n).fold(0, |a, j| (a << 1) | bits[(i + j as usize) % len] as u32);
                assert!(seen.insert(w), "order {n}: window repeats at {i}");
            }
        }
    }

    #[test]
    fn sweep_runs_logarithmically_from_the_lower_to_the_upper_edge() {
        let g = spec(ExcitationKind::Sweep).generator(0.3).unwrap();
        // Zero crossings of sin(phase) count half cycles: the log sweep's
        // phase over [0, x T] is 2 pi f0 T (r^x - 1) / ln r, r = f1/f0.
        let crossings = |x1: f64| {
            let n = 200_000;
            let mut prev = g.value_a(1e-12);
            let mut count = 0;
            for j in 1..=n {
                let v = g.value_a(0.5 * x1 * j as f64 / n as f64);
                if (v > 0.0) != (prev > 0.0) {
                    count += 1;
                }
                prev = v;
            }
            count as f64
        };
        let r = 100.0f64;
        let half_cycles = |x: f64| 2.0 * 10.0 * 0.5 * (r.powf(x) - 1.0) / r.ln();
        for x in [0.5, 0.999] {
            assert!(
                (crossings(x) - half_cycles(x)).abs() <= 1.0,
                "{x}: {}",
                crossings(x)
            );
        }
    }

    #[test]
    fn bad_values_name_the_variable() {
        let e = |s: ExcitationSpec| s.validate(0.3).unwrap_err().to_string();
        let base = spec(ExcitationKind::Multisine);
        assert!(e(ExcitationSpec {
            amplitude_a: 0.5,
            ..base
        })
        .contains("saturate"));
        assert!(e(ExcitationSpec {
            amplitude_a: 0.5,
            ..base
        })
        .contains("current_limit_a = 0.3"));
        assert!(e(ExcitationSpec { axis: 4, ..base }).contains("excitation_axis"));
        assert!(e(ExcitationSpec { axes: 16, ..base }).contains("excitation_axes"));
        assert!(e(ExcitationSpec {
            kind: ExcitationKind::Prbs,
            axes: 3,
            ..base
        })
        .contains("need a multisine"));
        assert!(e(ExcitationSpec {
            axes: 15,
            f_min_hz: 10.0,
            f_max_hz: 14.0,
            ..base
        })
        .contains("holds 3 lines for 4 excited axes"));
        assert!(e(ExcitationSpec {
            f_max_hz: 5.0,
            ..base
        })
        .contains("excitation_f_max_hz"));
        let sweep = ExcitationSpec {
            kind: ExcitationKind::Sweep,
            f_max_hz: 10.0,
            ..base
        };
        assert!(e(sweep).contains("above excitation_f_min_hz = 10"));
        assert!(e(ExcitationSpec {
            period_s: 0.0,
            ..base
        })
        .contains("excitation_period_s"));
        assert!(e(ExcitationSpec { lines: 0, ..base }).contains("excitation_lines"));
        assert!(e(ExcitationSpec {
            lines: 10_001,
            ..base
        })
        .contains("1..=10000"));
        let fine = ExcitationSpec {
            period_s: 200.0,
            f_max_hz: 1500.0,
            ..base
        };
        assert!(e(fine).contains("at most 65536"));
        let heavy = ExcitationSpec {
            period_s: 60.0,
            f_min_hz: 1.0,
            f_max_hz: 1000.0,
            lines: 10_000,
            ..base
        };
        assert!(e(heavy).contains("sine evaluations"));
        let narrow = ExcitationSpec {
            f_min_hz: 10.2,
            f_max_hz: 10.8,
            ..base
        };
        assert!(e(narrow).contains("no harmonic"));
        let long = ExcitationSpec {
            kind: ExcitationKind::Prbs,
            period_s: 1e4,
            ..base
        };
        assert!(e(long).contains("PRBS"));
        assert!(ExcitationKind::from_code(5).is_err());
        // Off: nothing checked.
        let off = ExcitationSpec {
            kind: ExcitationKind::Off,
            amplitude_a: 9.0,
            ..base
        };
        assert!(off.validate(0.3).is_ok());
        assert!(!off.generator(0.3).unwrap().is_on());
    }
}
