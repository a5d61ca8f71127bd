//! Sample correlation functions in the paper's convention (Eq. 20):
//! `R_ab(tau) = E{a(t) b(t + tau)}`, lags `tau_k = k dt`, `k = 0..=max_lag`.
//!
//! Estimators, from `n` samples, after removing the sample means `m_a`, `m_b`
//! (or not, see [`CorrOptions::remove_mean`]):
//! - unbiased: `R_ab(k) = 1/(n-k) sum_{t=0}^{n-1-k} (a_t - m_a)(b_{t+k} - m_b)`,
//! - biased:   the same sum over `n` (positive semi-definite).
//!
//! [`stream::Correlator`] computes every lag at once by FFT over blocks
//! (overlap-add of the lagged products, accumulated in the frequency
//! domain), reading the record once with memory bounded by signals x lags.
//! [`Correlations::standard_error`] is Bartlett's (1946) approximation from
//! the estimated correlations themselves.

pub mod stream;

use serde::{Deserialize, Serialize};

pub use stream::Correlator;

/// Biased (`1/n`) or unbiased (`1/(n-k)`) normalisation of the lagged sums.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    Biased,
    Unbiased,
}

impl Estimator {
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Biased => "biased",
            Estimator::Unbiased => "unbiased",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CorrOptions {
    /// Largest lag, in samples.
    pub max_lag: usize,
    /// Subtract each signal's sample mean (over the whole record) first.
    pub remove_mean: bool,
    pub estimator: Estimator,
}

/// Estimated correlations of ordered signal pairs at lags `0..=max_lag`.
#[derive(Debug, Clone)]
pub struct Correlations {
    /// Samples used.
    pub n: usize,
    pub options: CorrOptions,
    /// Ordered pairs `(a, b)` (signal indices), one per entry of `values`.
    pub pairs: Vec<(usize, usize)>,
    /// `values[p][k]` = `R_ab(k)` for `pairs[p] = (a, b)`.
    pub values: Vec<Vec<f64>>,
}

impl Correlations {
    /// `R_ab` at lags `0..=max_lag`, if computed.
    pub fn get(&self, a: usize, b: usize) -> Option<&[f64]> {
        self.pairs
            .iter()
            .position(|&p| p == (a, b))
            .map(|i| self.values[i].as_slice())
    }

    /// `R_ab(m)` for a signed lag: `R_ab(-m) = R_ba(m)`; `Some(0)` beyond
    /// `max_lag` (the truncation of Bartlett's sum); `None` if not computed.
    pub fn at(&self, a: usize, b: usize, m: isize) -> Option<f64> {
        if m.unsigned_abs() > self.options.max_lag {
            return Some(0.0);
        }
        if m >= 0 {
            self.get(a, b).map(|r| r[m as usize])
        } else {
            self.get(b, a).map(|r| r[m.unsigned_abs()])
        }
    }

    /// Bartlett's standard error of the estimate of `R_ab(k)`, `k = 0..=max_lag`,
    /// for a stationary Gaussian process, from the estimated correlations:
    /// `var R_ab(k) = w_k sum_{|u| <= M} [R_aa(u) R_bb(u) + R_ab(u+k) R_ba(u-k)]`
    /// with `M = max_lag` (lags beyond it count as 0) and `w_k = 1/(n-k)`
    /// (unbiased) or `(n-k)/n^2` (biased). Needs `R_aa`, `R_bb`, `R_ab` and
    /// `R_ba`; `None` if one of them was not computed.
    pub fn standard_error(&self, a: usize, b: usize) -> Option<Vec<f64>> {
        let m = self.options.max_lag as isize;
        for (x, y) in [(a, a), (b, b), (a, b), (b, a)] {
            self.get(x, y)?;
        }
        let r = |x: usize, y: usize, k: isize| self.at(x, y, k).unwrap_or(0.0);
        let mut autos = 0.0;
        for u in -m..=m {
            autos += r(a, a, u) * r(b, b, u);
        }
        let n = self.n as f64;
        Some(
            (0..=m)
                .map(|k| {
                    let mut s = autos;
                    for u in -m..=m {
                        s += r(a, b, u + k) * r(b, a, u - k);
                    }
                    let nk = n - k as f64;
                    let w = match self.options.estimator {
                        Estimator::Unbiased => 1.0 / nk,
                        Estimator::Biased => nk / (n * n),
                    };
                    (w * s).max(0.0).sqrt()
                })
                .collect(),
        )
    }
}

/// The ordered pairs needed for `pairs` and their standard errors:
/// `pairs`, their reverses and the autocorrelations of every signal in them.
pub fn with_standard_error_pairs(pairs: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    let mut add = |p: (usize, usize)| {
        if !out.contains(&p) {
            out.push(p);
        }
    };
    for &(a, b) in pairs {
        add((a, b));
        add((b, a));
        add((a, a));
        add((b, b));
    }
    out
}
