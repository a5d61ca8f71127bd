//! Frequency-response-function (FRF) estimation between two recorded signals.
//!
//! An AMB rotor run with an injected test signal is graded (ISO 14839-3) by
//! the sensitivity function, the FRF from the injected current to the total
//! coil current. This module estimates such an FRF from the two records by
//! averaged (Welch) auto- and cross-spectra of input x and output y:
//! H1 = G_yx / G_xx is unbiased by output noise uncorrelated with the input,
//! H2 = G_yy / G_xy by input noise; the coherence tells how much of the output
//! is linearly explained by the input, and a confidence circle bounds H1.
//!
//! Conventions: G_yx = 2 dt / (n S2) sum Y X* (one-sided, unit_y unit_x / Hz;
//! bin 0 and the Nyquist bin are not doubled), S2 = sum of squared window
//! weights, G_xy = conj(G_yx). Each segment's mean is removed before the
//! window so that a bias current does not leak into the low bins; bin 0 is
//! therefore no estimate (its H is NaN for a rectangular window).

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

/// How the record is cut into segments and tapered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    /// No taper, segments back to back. For a periodic excitation (multisine,
    /// PRBS, periodic sweep) whose period is the segment length: each segment
    /// holds whole periods, so there is no leakage and the input spectrum is
    /// the same in every segment (the case the confidence circle is exact for).
    Rectangular,
    /// Periodic Hann taper, 50 % overlap (step = segment / 2, rounded down).
    /// For random excitation: the taper limits leakage, the overlap wins back
    /// most of the averages the taper costs.
    Hann,
}

impl Window {
    fn step(self, segment: usize) -> usize {
        match self {
            Window::Rectangular => segment,
            Window::Hann => segment / 2,
        }
    }

    fn weights(self, segment: usize) -> Vec<f64> {
        match self {
            Window::Rectangular => vec![1.0; segment],
            Window::Hann => (0..segment)
                .map(|i| {
                    let phase = 2.0 * std::f64::consts::PI * i as f64 / segment as f64;
                    0.5 - 0.5 * phase.cos()
                })
                .collect(),
        }
    }
}

/// Settings of [`estimate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfOptions {
    /// Samples per segment (the FFT length); the frequency resolution is
    /// 1 / (segment_samples dt). At least 4.
    pub segment_samples: usize,
    /// Samples dropped at the start (the transient before the steady state).
    pub skip_samples: usize,
    pub window: Window,
    /// Probability of the confidence circle of H1, in (0, 1), e.g. 0.95.
    pub confidence: f64,
}

/// The estimated FRF at bins k = 0..=segment/2.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrfEstimate {
    /// k / (segment dt).
    pub freq_hz: Vec<f64>,
    /// G_yx / G_xx (output unit per input unit); NaN where G_xx = 0.
    pub h1: Vec<Complex64>,
    /// G_yy / G_xy; NaN where G_xy = 0.
    pub h2: Vec<Complex64>,
    /// |G_yx|^2 / (G_xx G_yy) in [0, 1]; 0 where an auto-spectrum is 0.
    pub coherence: Vec<f64>,
    /// Radius of the circle around H1 that holds the true H with probability
    /// `confidence`: r^2 = F_{2,2n-2;conf} / (n-1) (1-g^2)/g^2 |H1|^2 for n
    /// averages. This is Bendat & Piersol's 2/(m-2) F_{2,m-2} with m = 2n real
    /// degrees of freedom; it is exact for a periodic input and Gaussian output
    /// noise, and somewhat optimistic for overlapped Hann segments, which are
    /// not independent. NaN when n_averages < 3.
    pub ci_radius: Vec<f64>,
    /// One-sided auto-spectrum of the input, unit^2 / Hz.
    pub input_psd: Vec<f64>,
    /// One-sided auto-spectrum of the output, unit^2 / Hz.
    pub output_psd: Vec<f64>,
    /// Number of segments averaged.
    pub n_averages: usize,
}

impl FrfEstimate {
    fn h1_and_radius(&self, k: usize) -> (f64, f64) {
        match (self.h1.get(k), self.ci_radius.get(k)) {
            (Some(h), Some(&r)) => (h.norm(), r),
            _ => (f64::NAN, f64::NAN),
        }
    }

    /// Bounds of |H| at bin k from the confidence circle: (max(|H1| - r, 0),
    /// |H1| + r). NaN for a bin out of range or without a radius.
    pub fn magnitude_ci(&self, k: usize) -> (f64, f64) {
        let (m, r) = self.h1_and_radius(k);
        if m.is_nan() || r.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        ((m - r).max(0.0), m + r)
    }

    /// Half-width (rad) of the phase of H at bin k from the confidence circle:
    /// asin(r / |H1|), or pi when the circle holds the origin. NaN for a bin
    /// out of range or without a radius.
    pub fn phase_ci_rad(&self, k: usize) -> f64 {
        let (m, r) = self.h1_and_radius(k);
        if r >= m {
            std::f64::consts::PI
        } else {
            (r / m).asin()
        }
    }

    /// Bins k >= 1 whose input PSD exceeds `relative` times the largest input
    /// PSD over k >= 1: the lines a multisine excites, where H is measured
    /// (between them a periodic input has no power and H1 is noise).
    pub fn excited_bins(&self, relative: f64) -> Vec<usize> {
        let psd = self.input_psd.get(1..).unwrap_or(&[]);
        let max = psd.iter().copied().fold(0.0, f64::max);
        (1..self.input_psd.len())
            .filter(|&k| self.input_psd[k] > relative * max)
            .collect()
    }
}

/// Which record a sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    Input,
    Output,
}

impl std::fmt::Display for Signal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Signal::Input => "input",
            Signal::Output => "output",
        })
    }
}

/// Why no FRF can be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfError {
    #[error(
        "input has {input} samples but output has {output}: \
         the FRF needs two signals sampled together"
    )]
    LengthMismatch { input: usize, output: usize },
    #[error(
        "{have} samples hold fewer than 2 whole {segment}-sample segments (step {step}) \
         after skipping {skip}: {need} samples are needed"
    )]
    TooFewSamples {
        have: usize,
        skip: usize,
        segment: usize,
        step: usize,
        need: usize,
    },
    #[error("segment of {segment} samples is too short: at least 4 are needed")]
    SegmentTooShort { segment: usize },
    #[error("{signal} sample {index} is {value}, not a finite number")]
    NonFinite {
        signal: Signal,
        index: usize,
        value: f64,
    },
    #[error("time step dt_s = {dt_s} s must be finite and positive")]
    InvalidTimeStep { dt_s: f64 },
    #[error("confidence {confidence} must lie strictly between 0 and 1")]
    InvalidConfidence { confidence: f64 },
}

/// Quantile of the F distribution with 2 and m degrees of freedom at
/// probability p, from its CDF 1 - (1 + 2x/m)^(-m/2).
fn f_quantile_2(m: f64, p: f64) -> f64 {
    0.5 * m * (-(2.0 / m) * (-p).ln_1p()).exp_m1()
}

/// Estimates the FRF from `input` to `output`, both sampled every `dt_s`
/// seconds. Only the samples of whole segments after `skip_samples` are used
/// (and checked for finiteness).
pub fn estimate(
    input: &[f64],
    output: &[f64],
    dt_s: f64,
    opts: &FrfOptions,
) -> Result<FrfEstimate, FrfError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(FrfError::InvalidTimeStep { dt_s });
    }
    let confidence = opts.confidence;
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(FrfError::InvalidConfidence { confidence });
    }
    let (segment, skip) = (opts.segment_samples, opts.skip_samples);
    if segment < 4 {
        return Err(FrfError::SegmentTooShort { segment });
    }
    if input.len() != output.len() {
        return Err(FrfError::LengthMismatch {
            input: input.len(),
            output: output.len(),
        });
    }
    let step = opts.window.step(segment);
    let have = input.len();
    let need = skip.saturating_add(segment).saturating_add(step);
    if have < need {
        return Err(FrfError::TooFewSamples {
            have,
            skip,
            segment,
            step,
            need,
        });
    }
    let n_averages = (have - skip - segment) / step + 1;
    let end = skip + (n_averages - 1) * step + segment;
    for (signal, data) in [(Signal::Input, input), (Signal::Output, output)] {
        if let Some(i) = data[skip..end].iter().position(|v| !v.is_finite()) {
            let index = skip + i;
            return Err(FrfError::NonFinite {
                signal,
                index,
                value: data[index],
            });
        }
    }

    let weights = opts.window.weights(segment);
    let s2: f64 = weights.iter().map(|w| w * w).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(segment);
    let mut bx = vec![Complex64::default(); segment];
    let mut by = vec![Complex64::default(); segment];
    let mut scratch = vec![Complex64::default(); fft.get_inplace_scratch_len()];
    let bins = segment / 2 + 1;
    let mut sxx = vec![0.0; bins];
    let mut syy = vec![0.0; bins];
    let mut syx = vec![Complex64::default(); bins];
    let load = |buf: &mut [Complex64], data: &[f64]| {
        let mean = data.iter().sum::<f64>() / data.len() as f64;
        for ((b, &v), &w) in buf.iter_mut().zip(data).zip(&weights) {
            *b = Complex64::new((v - mean) * w, 0.0);
        }
    };
    for s in 0..n_averages {
        let start = skip + s * step;
        load(&mut bx, &input[start..start + segment]);
        load(&mut by, &output[start..start + segment]);
        fft.process_with_scratch(&mut bx, &mut scratch);
        fft.process_with_scratch(&mut by, &mut scratch);
        for k in 0..bins {
            sxx[k] += bx[k].norm_sqr();
            syy[k] += by[k].norm_sqr();
            syx[k] += by[k] * bx[k].conj();
        }
    }

    // F_{2,2n-2;conf} / (n-1): r^2 is this times (1 - g^2) / g^2 |H1|^2.
    let m = 2.0 * (n_averages as f64 - 1.0);
    let radius_scale = match n_averages >= 3 {
        true => 2.0 * f_quantile_2(m, confidence) / m,
        false => f64::NAN,
    };
    let nan = Complex64::new(f64::NAN, f64::NAN);
    let mut est = FrfEstimate {
        n_averages,
        ..FrfEstimate::default()
    };
    for k in 0..bins {
        // One-sided: bin 0 and the Nyquist bin have no mirror image.
        let one_sided = if k == 0 || 2 * k == segment { 1.0 } else { 2.0 };
        let scale = one_sided * dt_s / (n_averages as f64 * s2);
        let (gxx, gyy, gyx) = (sxx[k] * scale, syy[k] * scale, syx[k] * scale);
        let h1 = if gxx > 0.0 { gyx / gxx } else { nan };
        let h2 = if gyx.norm_sqr() > 0.0 {
            gyy / gyx.conj()
        } else {
            nan
        };
        let coherence = match gxx > 0.0 && gyy > 0.0 {
            true => (gyx.norm_sqr() / (gxx * gyy)).clamp(0.0, 1.0),
            false => 0.0,
        };
        let radius = match (
            radius_scale.is_finite() && h1.norm().is_finite(),
            coherence > 0.0,
        ) {
            (false, _) => f64::NAN,
            (true, false) => f64::INFINITY,
            (true, true) => (radius_scale * (1.0 - coherence) / coherence).sqrt() * h1.norm(),
        };
        est.freq_hz.push(k as f64 / (segment as f64 * dt_s));
        est.h1.push(h1);
        est.h2.push(h2);
        est.coherence.push(coherence);
        est.ci_radius.push(radius);
        est.input_psd.push(gxx);
        est.output_psd.push(gyy);
    }
    Ok(est)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};
    use std::f64::consts::PI;

    const DT: f64 = 1e-3;
    const F_RES_HZ: f64 = 100.0;
    const B: [f64; 3] = [0.15, 0.1, 0.12];

    /// Denominator 1 + a1 z^-1 + a2 z^-2 with poles 0.98 exp(+-j 2 pi 100 Hz dt):
    /// a resonance at 100 Hz with about 3 % damping.
    fn a() -> [f64; 2] {
        let (rho, theta) = (0.98, 2.0 * PI * F_RES_HZ * DT);
        [-2.0 * rho * theta.cos(), rho * rho]
    }

    /// y[n] = b0 x[n] + b1 x[n-1] + b2 x[n-2] - a1 y[n-1] - a2 y[n-2], from rest.
    fn filter(x: &[f64]) -> Vec<f64> {
        let ([b0, b1, b2], [a1, a2]) = (B, a());
        let at = |v: &[f64], n: usize, d: usize| n.checked_sub(d).map_or(0.0, |i| v[i]);
        let mut y = vec![0.0; x.len()];
        for n in 0..x.len() {
            let fir = b0 * x[n] + b1 * at(x, n, 1) + b2 * at(x, n, 2);
            y[n] = fir - a1 * at(&y, n, 1) - a2 * at(&y, n, 2);
        }
        y
    }

    /// H(e^{j w dt}) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
    fn response(f_hz: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -2.0 * PI * f_hz * DT);
        let [a1, a2] = a();
        (B[0] + z1 * B[1] + z1 * z1 * B[2]) / (1.0 + z1 * a1 + z1 * z1 * a2)
    }

    fn plus_noise(y: &[f64], rng: &mut ChaCha8Rng, sd: f64) -> Vec<f64> {
        let e = |rng: &mut ChaCha8Rng| Distribution::<f64>::sample(&StandardNormal, rng);
        y.iter().map(|v| v + sd * e(rng)).collect()
    }

    fn opts(segment_samples: usize, skip_samples: usize, window: Window) -> FrfOptions {
        let confidence = 0.95;
        FrfOptions {
            segment_samples,
            skip_samples,
            window,
            confidence,
        }
    }

    #[test]
    fn f_quantile_matches_tables() {
        // F tables (e.g. NIST/SEMATECH handbook 1.3.6.7.3), 2 numerator dof.
        for (m, p, table) in [
            (10.0, 0.95, 4.103),
            (20.0, 0.95, 3.493),
            (10.0, 0.99, 7.559),
        ] {
            let q = f_quantile_2(m, p);
            assert!((q - table).abs() < 1e-3, "F(2,{m};{p}) = {q}, not {table}");
        }
        // m -> infinity: 2 F -> chi^2_2, whose quantile is -2 ln(1 - p).
        assert!((f_quantile_2(1e9, 0.95) + 0.05f64.ln()).abs() < 1e-6);
    }

    #[test]
    fn multisine_h1_is_the_closed_form_within_its_circle() {
        const N: usize = 1024;
        const LINES: usize = 460;
        let (periods, skip_periods) = (24, 3);
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
        let phases: Vec<f64> = (0..LINES)
            .map(|_| rng.random_range(0.0..2.0 * PI))
            .collect();
        let line =
            |k: usize, n: usize| (2.0 * PI * (k * n) as f64 / N as f64 + phases[k - 1]).cos();
        let period: Vec<f64> = (0..N)
            .map(|n| (1..=LINES).map(|k| 0.1 * line(k, n)).sum())
            .collect();
        let x: Vec<f64> = (0..N * periods).map(|n| period[n % N]).collect();
        let y = filter(&x);
        let opts = opts(N, skip_periods * N, Window::Rectangular);

        // No noise: H1 (and H2) are the closed form at every excited line.
        let clean = estimate(&x, &y, DT, &opts).unwrap();
        assert_eq!(clean.n_averages, periods - skip_periods);
        let lines = clean.excited_bins(1e-3);
        assert_eq!(lines, (1..=LINES).collect::<Vec<_>>());
        let rel = |h: Complex64, k: usize| {
            let exact = response(clean.freq_hz[k]);
            (h - exact).norm() / exact.norm()
        };
        let worst = lines
            .iter()
            .map(|&k| rel(clean.h1[k], k).max(rel(clean.h2[k], k)));
        let worst = worst.fold(0.0, f64::max);
        eprintln!("noise-free multisine: worst relative error of H1, H2 {worst:.2e}");
        assert!(worst < 1e-9, "worst relative error {worst:e}");

        // White output noise: the closed form lies inside the 95 % circle at
        // about 95 % of the lines (each line's noise is independent).
        let est = estimate(&x, &plus_noise(&y, &mut rng, 0.5), DT, &opts).unwrap();
        let n = est.n_averages as f64;
        let (mut inside, mut inside_brief) = (0, 0);
        for &k in &lines {
            let h = response(est.freq_hz[k]);
            let (dist, r) = ((est.h1[k] - h).norm(), est.ci_radius[k]);
            // 2/(n-2) F_{2,2n-2} with n = averages doubles r^2; only reported.
            inside_brief += usize::from(dist <= r * (2.0 * (n - 1.0) / (n - 2.0)).sqrt());
            if dist <= r {
                inside += 1;
                // Inside the circle implies inside the magnitude and phase bounds.
                let (lo, hi) = est.magnitude_ci(k);
                assert!(lo <= h.norm() && h.norm() <= hi, "bin {k}");
                let dphase = (h / est.h1[k]).arg().abs();
                assert!(dphase <= est.phase_ci_rad(k) + 1e-12, "bin {k}");
            }
        }
        let frac = inside as f64 / lines.len() as f64;
        let coh = lines.iter().map(|&k| est.coherence[k]).sum::<f64>() / lines.len() as f64;
        eprintln!(
            "coverage of the 95 % circle: {inside}/{} = {frac:.4} (2/(n-2) F_(2,2n-2): {:.4}); \
             n = {n}, mean coherence {coh:.3}",
            lines.len(),
            inside_brief as f64 / lines.len() as f64,
        );
        assert!((0.88..=0.99).contains(&frac), "coverage {frac}");
        assert!(est.magnitude_ci(usize::MAX).0.is_nan() && est.phase_ci_rad(N).is_nan());
    }

    /// Unit white-noise input through the system, output noise of `noise_sd`.
    fn random_run(noise_sd: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x = plus_noise(&vec![0.0; 2048 * 101], &mut rng, 1.0);
        let y = plus_noise(&filter(&x), &mut rng, noise_sd);
        (x, y)
    }

    #[test]
    fn random_input_hann_h1_unbiased_h2_biased_high_by_output_noise() {
        let opts = opts(2048, 2048, Window::Hann);
        let (x, y) = random_run(0.0, 7);
        let clean = estimate(&x, &y, DT, &opts).unwrap();
        assert_eq!(clean.n_averages, 199);
        // Away from DC, Nyquist and the resonance, where leakage is small.
        let away = |f: f64| (5.0..=490.0).contains(&f) && (f - F_RES_HZ).abs() > 25.0;
        let bins: Vec<usize> = (0..clean.freq_hz.len())
            .filter(|&k| away(clean.freq_hz[k]))
            .collect();
        let mean =
            |f: &dyn Fn(usize) -> f64| bins.iter().map(|&k| f(k)).sum::<f64>() / bins.len() as f64;
        let h = |k: usize| response(clean.freq_hz[k]);
        let rel = bins
            .iter()
            .map(|&k| (clean.h1[k] - h(k)).norm() / h(k).norm());
        let worst = rel.fold(0.0, f64::max);
        let clean_coh = mean(&|k| clean.coherence[k]);
        // Unit white input: one-sided PSD 2 dt.
        let psd_ratio = mean(&|k| clean.input_psd[k] / (2.0 * DT));
        eprintln!(
            "Hann, no noise: worst |H1-H|/|H| {worst:.4}, mean coherence {clean_coh:.5}, \
             mean Gxx/(2 dt) {psd_ratio:.4}"
        );
        assert!(worst < 0.03 && clean_coh > 0.99, "{worst}, {clean_coh}");
        assert!(
            (psd_ratio - 1.0).abs() < 0.02,
            "input PSD / 2 dt = {psd_ratio}"
        );

        // White output noise of variance s^2: G_nn / G_xx = s^2, so
        // H2 = H (1 + s^2 / |H|^2) and g^2 = |H|^2 / (|H|^2 + s^2); H1 = H.
        let s = 0.05;
        let (x, y) = random_run(s, 8);
        let est = estimate(&x, &y, DT, &opts).unwrap();
        let h2 = |k: usize| h(k).norm_sqr();
        // Re(H_est / H): the estimator's random error averages out, a bias does not.
        let h1_ratio = mean(&|k| (est.h1[k] / h(k)).re);
        let h2_ratio = mean(&|k| (est.h2[k] / h(k)).re);
        let h2_theory = mean(&|k| 1.0 + s * s / h2(k));
        let coh = mean(&|k| est.coherence[k]);
        let coh_theory = mean(&|k| h2(k) / (h2(k) + s * s));
        eprintln!(
            "Hann, output noise {s}: mean Re(H1/H) {h1_ratio:.4}, Re(H2/H) {h2_ratio:.4} \
             (theory {h2_theory:.4}), coherence {coh:.4} (theory {coh_theory:.4})"
        );
        assert!((h1_ratio - 1.0).abs() < 0.02, "H1 biased: {h1_ratio}");
        assert!(
            h2_ratio > 1.2 && (h2_ratio / h2_theory - 1.0).abs() < 0.05,
            "H2 {h2_ratio}"
        );
        assert!(
            coh < 0.9 && (coh - coh_theory).abs() < 0.03,
            "coherence {coh}"
        );
    }

    #[test]
    fn errors_name_the_problem() {
        let ok = vec![0.0; 64];
        let (hann, rect) = (opts(16, 8, Window::Hann), opts(16, 8, Window::Rectangular));
        let conf = |confidence: f64| FrfOptions { confidence, ..hann };
        let (mut nan, mut inf) = (ok.clone(), ok.clone());
        (nan[20], inf[9]) = (f64::NAN, f64::NEG_INFINITY);
        let huge = opts(usize::MAX, usize::MAX, Window::Hann);
        // Hann: skip 8 + segment 16 + step 8 = 32 samples needed; rectangular: 8 + 2 x 16.
        type Case<'a> = (&'a [f64], &'a [f64], f64, FrfOptions, &'a str);
        #[rustfmt::skip]
        let cases: [Case; 17] = [
            (&ok, &ok[..63], DT, hann, "input has 64 samples but output has 63"),
            (&ok[..31], &ok[..31], DT, hann, "31 samples hold fewer than 2 whole 16-sample"),
            (&ok[..31], &ok[..31], DT, hann, "(step 8) after skipping 8: 32 samples are"),
            (&ok[..39], &ok[..39], DT, rect, "39 samples hold fewer than 2 whole 16-sample"),
            (&ok[..39], &ok[..39], DT, rect, "(step 16) after skipping 8: 40 samples are"),
            (&[], &[], DT, hann, "0 samples hold fewer than 2"),
            (&ok, &ok, DT, huge, "64 samples hold fewer than 2"),
            (&ok, &ok, DT, opts(3, 8, Window::Hann), "segment of 3 samples is too short"),
            (&ok, &nan, DT, hann, "output sample 20 is NaN, not a finite number"),
            (&inf, &ok, DT, hann, "input sample 9 is -inf, not a finite number"),
            (&ok, &ok, -1e-3, hann, "time step dt_s = -0.001 s must be finite and positive"),
            (&ok, &ok, 0.0, hann, "time step dt_s = 0 s must"),
            (&ok, &ok, f64::NAN, hann, "time step dt_s = NaN s must"),
            (&ok, &ok, f64::INFINITY, hann, "time step dt_s = inf s must"),
            (&ok, &ok, DT, conf(1.0), "confidence 1 must lie strictly between 0 and 1"),
            (&ok, &ok, DT, conf(0.0), "confidence 0 must"),
            (&ok, &ok, DT, conf(f64::NAN), "confidence NaN must"),
        ];
        for (x, y, dt, o, expected) in cases {
            let e = estimate(x, y, dt, &o).unwrap_err().to_string();
            assert!(e.contains(expected), "{e:?} does not say {expected:?}");
        }
        // A non-finite sample in the skipped transient is not used: no error.
        let mut early = ok[..40].to_vec();
        early[3] = f64::INFINITY;
        assert_eq!(
            estimate(&early, &ok[..40], DT, &rect).unwrap().n_averages,
            2
        );
        // Two averages: no radius; all-zero signals: no H, zero coherence, no panic.
        let two = estimate(&ok[..32], &ok[..32], DT, &hann).unwrap();
        assert_eq!(two.n_averages, 2);
        assert!(two.ci_radius.iter().all(|r| r.is_nan()) && two.h1[3].re.is_nan());
        assert!(two.coherence.iter().all(|&c| c == 0.0) && two.excited_bins(0.1).is_empty());
        assert!(two.magnitude_ci(3).0.is_nan() && two.phase_ci_rad(3).is_nan());
    }

    #[test]
    fn same_inputs_give_bit_identical_output() {
        let (x, y) = random_run(0.2, 9);
        let opts = opts(500, 2048, Window::Hann);
        let bits = |e: &FrfEstimate| {
            let c = e.h1.iter().chain(&e.h2).flat_map(|c| [c.re, c.im]);
            let r = e.freq_hz.iter().chain(&e.coherence).chain(&e.ci_radius);
            let r = r.chain(&e.input_psd).chain(&e.output_psd).copied();
            c.chain(r).map(f64::to_bits).collect::<Vec<u64>>()
        };
        let (a, b) = (
            estimate(&x, &y, DT, &opts).unwrap(),
            estimate(&x, &y, DT, &opts).unwrap(),
        );
        assert_eq!((a.n_averages, bits(&a).len()), (b.n_averages, 9 * 251));
        assert_eq!(bits(&a), bits(&b));
    }
}
