//! One pass over a record, every lag at once: FFT block correlation.
//!
//! The record is cut into blocks of `B` samples. For a block starting at
//! `s`, `sum_{t in block} a_t b_{t+k}` (`k = 0..=L`, `L = max_lag`) is the
//! circular cross-correlation of the block of `a` (zero-padded) with `b`
//! over `[s, s + B + L)`, exact when the FFT length is at least `B + L`.
//! Sums over blocks are sums of spectra (`conj(A) B`), so the spectra are
//! accumulated and inverted once at the end. Memory: signals x (B + L)
//! samples plus pairs x FFT length / 2 (real signals: half the spectrum);
//! `B` is about three times `L`. Cost per sample: one FFT per signal (both
//! factors packed in one complex transform) and about half a complex
//! multiply-add per pair.
//!
//! Mean removal without a second pass: the lagged sums of `x - c` (`c` a
//! provisional mean, that of the first block, against cancellation) are
//! corrected with the signals' totals and their first and last `L`
//! samples: `sum_{t<n-k} (a_t - m_a)(b_{t+k} - m_b) = P(k) - m_b A_k -
//! m_a B_k + (n-k) m_a m_b`, `A_k = sum_{t<n-k} a_t`, `B_k = sum_{t>=k} b_t`.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use super::{CorrOptions, Correlations, Estimator};
use crate::error::{Error, Result};

pub struct Correlator {
    options: CorrOptions,
    n_signals: usize,
    pairs: Vec<(usize, usize)>,
    /// Per signal: (leading factor of a pair, lagged factor of a pair).
    used: Vec<(bool, bool)>,
    nfft: usize,
    /// Non-negative frequency bins, `nfft / 2 + 1`: the rest are conjugates (real inputs).
    bins: usize,
    block: usize,
    fft: Arc<dyn Fft<f64>>,
    ifft: Arc<dyn Fft<f64>>,
    /// Per signal: samples not yet consumed as the leading factor, plus lookahead.
    buf: Vec<Vec<f64>>,
    /// Accumulated `conj(A) B` per pair, four times over (see `process`), bins
    /// `0..bins`, real and imaginary parts apart so that the hot loop vectorises.
    acc: Vec<Spectrum>,
    /// Provisional means (set at the first block).
    shift: Option<Vec<f64>>,
    /// Totals of the shifted signals.
    total: Vec<f64>,
    /// The first `L` shifted samples of each signal.
    head: Vec<Vec<f64>>,
    n: usize,
    /// Twice the spectra of the current block's leading and lagged factors.
    lead: Vec<Spectrum>,
    lag: Vec<Spectrum>,
    work: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

/// `s += conj(x) y`, element-wise, the hot loop (pairs x bins per block).
fn multiply_add(sr: &mut [f64], si: &mut [f64], xr: &[f64], xi: &[f64], yr: &[f64], yi: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { multiply_add_avx(sr, si, xr, xi, yr, yi) };
    }
    multiply_add_scalar(sr, si, xr, xi, yr, yi)
}

/// The same operations four wide: no FMA, so bit-identical to the SSE2 build.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn multiply_add_avx(
    sr: &mut [f64],
    si: &mut [f64],
    xr: &[f64],
    xi: &[f64],
    yr: &[f64],
    yi: &[f64],
) {
    multiply_add_scalar(sr, si, xr, xi, yr, yi)
}

#[inline(always)]
fn multiply_add_scalar(
    sr: &mut [f64],
    si: &mut [f64],
    xr: &[f64],
    xi: &[f64],
    yr: &[f64],
    yi: &[f64],
) {
    let n = sr.len();
    let (si, xr, xi, yr, yi) = (&mut si[..n], &xr[..n], &xi[..n], &yr[..n], &yi[..n]);
    for k in 0..n {
        sr[k] += xr[k] * yr[k] + xi[k] * yi[k];
        si[k] += xr[k] * yi[k] - xi[k] * yr[k];
    }
}

#[derive(Clone)]
struct Spectrum {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Spectrum {
    fn zeros(n: usize) -> Spectrum {
        Spectrum {
            re: vec![0.0; n],
            im: vec![0.0; n],
        }
    }
}

impl Correlator {
    /// Correlations of the ordered `pairs` of `n_signals` signals.
    pub fn new(n_signals: usize, pairs: &[(usize, usize)], options: CorrOptions) -> Correlator {
        let l = options.max_lag;
        let nfft = (4 * (l + 1)).next_power_of_two().max(1024);
        let bins = nfft / 2 + 1;
        let block = nfft - l;
        let mut planner = FftPlanner::new();
        let fft = planner.plan_fft_forward(nfft);
        let ifft = planner.plan_fft_inverse(nfft);
        let scratch = vec![
            Complex::default();
            fft.get_inplace_scratch_len()
                .max(ifft.get_inplace_scratch_len())
        ];
        let mut used = vec![(false, false); n_signals];
        for &(a, b) in pairs {
            used[a].0 = true;
            used[b].1 = true;
        }
        let spectra = |u: fn(&(bool, bool)) -> bool| {
            used.iter()
                .map(|x| Spectrum::zeros(if u(x) { bins } else { 0 }))
                .collect()
        };
        Correlator {
            options,
            n_signals,
            pairs: pairs.to_vec(),
            nfft,
            bins,
            block,
            fft,
            ifft,
            buf: (0..n_signals)
                .map(|_| Vec::with_capacity(block + l))
                .collect(),
            acc: vec![Spectrum::zeros(bins); pairs.len()],
            shift: None,
            total: vec![0.0; n_signals],
            head: vec![Vec::new(); n_signals],
            n: 0,
            lead: spectra(|u| u.0),
            lag: spectra(|u| u.1),
            used,
            work: vec![Complex::default(); nfft],
            scratch,
        }
    }

    /// Samples pushed so far.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// One sample of every signal.
    pub fn push(&mut self, values: &[f64]) {
        debug_assert_eq!(values.len(), self.n_signals);
        for (b, &v) in self.buf.iter_mut().zip(values) {
            b.push(v);
        }
        self.n += 1;
        if self.buf[0].len() == self.block + self.options.max_lag {
            self.process(self.block, self.block + self.options.max_lag);
            for b in &mut self.buf {
                b.drain(..self.block);
            }
        }
    }

    /// Leading factor over `buf[..lead]`, lagged factor over `buf[..lagged]`.
    ///
    /// Both factors of a signal are real, so one complex FFT of
    /// `z = lead + i lag` gives both: with `Z*(-k) = conj(Z(N - k))`,
    /// `2 LEAD(k) = Z(k) + Z*(-k)` and `2 LAG(k) = -i (Z(k) - Z*(-k))`.
    /// The factors 2 stay in (the accumulated products are four times the
    /// true ones; `finish` divides, exactly, by a power of two).
    fn process(&mut self, lead: usize, lagged: usize) {
        let l = self.options.max_lag;
        if self.shift.is_none() {
            self.shift = Some(
                self.buf
                    .iter()
                    .map(|b| {
                        if b.is_empty() {
                            0.0
                        } else {
                            b.iter().sum::<f64>() / b.len() as f64
                        }
                    })
                    .collect(),
            );
        }
        let shift = self.shift.as_ref().expect("set above");
        let first = self.head[0].is_empty() && self.n_signals > 0;
        let (nfft, bins) = (self.nfft, self.bins);
        for s in 0..self.n_signals {
            let x = &self.buf[s];
            let c = shift[s];
            self.total[s] += x[..lead].iter().map(|v| v - c).sum::<f64>();
            if first {
                self.head[s] = x[..l.min(x.len())].iter().map(|v| v - c).collect();
            }
            let (as_lead, as_lag) = self.used[s];
            if !(as_lead || as_lag) {
                continue;
            }
            let w = &mut self.work;
            for (t, d) in w.iter_mut().enumerate() {
                let v = if t < lagged { x[t] - c } else { 0.0 };
                *d = Complex::new(
                    if t < lead && as_lead { v } else { 0.0 },
                    if as_lag { v } else { 0.0 },
                );
            }
            self.fft.process_with_scratch(w, &mut self.scratch);
            for k in 0..bins {
                let z = w[k];
                let zc = w[(nfft - k) % nfft].conj();
                if as_lead {
                    let p = z + zc;
                    self.lead[s].re[k] = p.re;
                    self.lead[s].im[k] = p.im;
                }
                if as_lag {
                    let m = z - zc;
                    self.lag[s].re[k] = m.im;
                    self.lag[s].im[k] = -m.re;
                }
            }
        }
        for (acc, &(a, b)) in self.acc.iter_mut().zip(&self.pairs) {
            let (x, y) = (&self.lead[a], &self.lag[b]);
            let (sr, si) = (&mut acc.re[..bins], &mut acc.im[..bins]);
            multiply_add(
                sr,
                si,
                &x.re[..bins],
                &x.im[..bins],
                &y.re[..bins],
                &y.im[..bins],
            );
        }
    }

    /// The estimates. Errors if the record is not longer than the largest lag.
    pub fn finish(mut self) -> Result<Correlations> {
        let l = self.options.max_lag;
        let n = self.n;
        if n <= l {
            return Err(Error::Diagnosis(format!(
                "{n} samples: too short for lags up to {l} samples (needs more than {l})"
            )));
        }
        let rest = self.buf[0].len();
        if rest > 0 {
            self.process(rest, rest);
        }
        let shift = self
            .shift
            .clone()
            .unwrap_or_else(|| vec![0.0; self.n_signals]);
        // Last L shifted samples of each signal (the buffer keeps at least them).
        let tail: Vec<Vec<f64>> = self
            .buf
            .iter()
            .zip(&shift)
            .map(|(b, c)| {
                b[b.len() - l.min(b.len())..]
                    .iter()
                    .map(|v| v - c)
                    .collect()
            })
            .collect();
        let centre: Vec<f64> = (0..self.n_signals)
            .map(|s| {
                if self.options.remove_mean {
                    self.total[s] / n as f64
                } else {
                    -shift[s]
                }
            })
            .collect();
        let mut values = Vec::with_capacity(self.pairs.len());
        // 1/4: the doubled spectra of `process`.
        let scale = 0.25 / self.nfft as f64;
        let nfft = self.nfft;
        for (acc, &(a, b)) in self.acc.iter().zip(&self.pairs) {
            // The spectrum of a real sequence: Hermitian.
            for (k, w) in self.work.iter_mut().enumerate() {
                *w = if k < self.bins {
                    Complex::new(acc.re[k], acc.im[k])
                } else {
                    Complex::new(acc.re[nfft - k], -acc.im[nfft - k])
                };
            }
            self.ifft
                .process_with_scratch(&mut self.work, &mut self.scratch);
            let (ma, mb) = (centre[a], centre[b]);
            let (mut tail_a, mut head_b) = (0.0, 0.0);
            let mut r = Vec::with_capacity(l + 1);
            for k in 0..=l {
                if k > 0 {
                    tail_a += tail[a][tail[a].len() - k];
                    head_b += self.head[b][k - 1];
                }
                let p = self.work[k].re * scale;
                let nk = (n - k) as f64;
                let s = p - mb * (self.total[a] - tail_a) - ma * (self.total[b] - head_b)
                    + nk * ma * mb;
                r.push(match self.options.estimator {
                    Estimator::Unbiased => s / nk,
                    Estimator::Biased => s / n as f64,
                });
            }
            values.push(r);
        }
        Ok(Correlations {
            n,
            options: self.options,
            pairs: self.pairs,
            values,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct double loop, the definition.
    fn direct(a: &[f64], b: &[f64], l: usize, remove_mean: bool, est: Estimator) -> Vec<f64> {
        let n = a.len();
        let (ma, mb) = if remove_mean {
            (
                a.iter().sum::<f64>() / n as f64,
                b.iter().sum::<f64>() / n as f64,
            )
        } else {
            (0.0, 0.0)
        };
        (0..=l)
            .map(|k| {
                let s: f64 = (0..n - k).map(|t| (a[t] - ma) * (b[t + k] - mb)).sum();
                match est {
                    Estimator::Unbiased => s / (n - k) as f64,
                    Estimator::Biased => s / n as f64,
                }
            })
            .collect()
    }

    fn signals(n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut x: u64 = 12345;
        let mut u = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let a: Vec<f64> = (0..n).map(|_| 3.0 + u()).collect();
        let mut b = vec![0.0; n];
        for t in 0..n {
            b[t] = -1.0 + u() + if t >= 3 { 0.8 * a[t - 3] } else { 0.0 };
        }
        (a, b)
    }

    #[test]
    fn equals_the_definition_across_block_boundaries() {
        for &(n, l) in &[(5000usize, 37usize), (900, 10), (12, 11), (3000, 300)] {
            let (a, b) = signals(n);
            for remove_mean in [true, false] {
                for est in [Estimator::Unbiased, Estimator::Biased] {
                    let opts = CorrOptions {
                        max_lag: l,
                        remove_mean,
                        estimator: est,
                    };
                    let pairs = [(0, 1), (1, 0), (0, 0), (1, 1)];
                    let mut c = Correlator::new(2, &pairs, opts);
                    for t in 0..n {
                        c.push(&[a[t], b[t]]);
                    }
                    let r = c.finish().unwrap();
                    let sig = [&a, &b];
                    for &(i, j) in &pairs {
                        let want = direct(sig[i], sig[j], l, remove_mean, est);
                        let got = r.get(i, j).unwrap();
                        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                        for k in 0..=l {
                            assert!(
                                (got[k] - want[k]).abs() <= 1e-12 * scale,
                                "n {n} l {l} pair {i}{j} k {k}: {} vs {}",
                                got[k],
                                want[k]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn too_short_is_an_error() {
        let mut c = Correlator::new(
            1,
            &[(0, 0)],
            CorrOptions {
                max_lag: 5,
                remove_mean: true,
                estimator: Estimator::Biased,
            },
        );
        for _ in 0..5 {
            c.push(&[1.0]);
        }
        assert!(c.finish().unwrap_err().to_string().contains("too short"));
    }
}
