//! A record that cannot lie: one corrupt sample (a number cut short, a
//! sensor spike of a broken recorder) poisons every correlation of its
//! signal, so a value far outside its signal's range refuses the record.
//!
//! Streaming, in bounded memory: per signal, the most extreme values seen
//! (with where they are) and an evenly thinned sample of the record (every
//! `stride`-th value, the stride doubling whenever the sample is full).
//! Once the record is read, the sample gives a robust centre and spread,
//! the median and `1.4826 x` the median absolute deviation, and an extreme
//! more than [`LIMIT_SD`] of those spreads from the centre is refused with
//! its line (or message) and signal.

/// How far from its signal's median a sample may be, in robust standard
/// deviations. A Gaussian record of 10^9 samples reaches about 6; the
/// transient of a closed loop started from rest stays within a few tens;
/// a number cut from `3.7e-7` to `3.7` is 10^7 away.
pub const LIMIT_SD: f64 = 1e3;

/// Values kept per signal for the robust statistics.
const SAMPLE: usize = 4096;

#[derive(Debug, Clone)]
struct Track {
    sample: Vec<f64>,
    min: (f64, u64, f64),
    max: (f64, u64, f64),
}

/// The per-signal extremes and thinned samples of one record.
#[derive(Debug, Clone)]
pub struct RangeGuard {
    tracks: Vec<Track>,
    /// The tracks' extremes side by side: most rows set none, and checking
    /// that over contiguous values costs a fraction of walking the tracks.
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Rows seen, and every how many rows a sample is kept.
    seen: u64,
    stride: u64,
}

impl RangeGuard {
    pub fn new(signals: usize) -> RangeGuard {
        let t = Track {
            sample: Vec::with_capacity(SAMPLE),
            min: (f64::INFINITY, 0, 0.0),
            max: (f64::NEG_INFINITY, 0, 0.0),
        };
        RangeGuard {
            tracks: vec![t; signals],
            lo: vec![f64::INFINITY; signals],
            hi: vec![f64::NEG_INFINITY; signals],
            seen: 0,
            stride: 1,
        }
    }

    pub fn push(&mut self, row: &super::Row<'_>) {
        let n = row.values.len().min(self.lo.len());
        let (v, lo, hi) = (&row.values[..n], &self.lo[..n], &self.hi[..n]);
        let mut beyond = false;
        for k in 0..n {
            beyond |= (v[k] < lo[k]) | (v[k] > hi[k]);
        }
        if beyond {
            for (j, (tr, &v)) in self.tracks.iter_mut().zip(row.values).enumerate() {
                if v < tr.min.0 {
                    tr.min = (v, row.at, row.t);
                    self.lo[j] = v;
                }
                if v > tr.max.0 {
                    tr.max = (v, row.at, row.t);
                    self.hi[j] = v;
                }
            }
        }
        if self.seen.is_multiple_of(self.stride) {
            if self
                .tracks
                .first()
                .is_some_and(|t| t.sample.len() == SAMPLE)
            {
                // Keep every other one and take half as many from now on.
                for tr in &mut self.tracks {
                    let kept: Vec<f64> = tr.sample.iter().step_by(2).copied().collect();
                    tr.sample = kept;
                }
                self.stride *= 2;
            }
            if self.seen.is_multiple_of(self.stride) {
                for (tr, &v) in self.tracks.iter_mut().zip(row.values) {
                    tr.sample.push(v);
                }
            }
        }
        self.seen += 1;
    }

    /// The first signal (in `signals` order) with a sample beyond the limit:
    /// its value, where it is (`unit` = "line" or "message") and the
    /// signal's robust range.
    pub fn check(&self, signals: &[String], unit: &str) -> std::result::Result<(), String> {
        for (tr, name) in self.tracks.iter().zip(signals) {
            let Some((centre, sd)) = robust(&tr.sample) else {
                continue;
            };
            for (v, at, t) in [tr.min, tr.max] {
                let dev = (v - centre).abs();
                if dev > LIMIT_SD * sd {
                    return Err(format!(
                        "{unit} {at} (t = {t} s), signal `{name}`: value {v:e} is {:.1e} robust standard deviations from the signal's median {centre:e} (its median absolute deviation x 1.4826 is {sd:e}; the limit is {LIMIT_SD:e}): a corrupt sample, refused rather than correlated",
                        dev / sd
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Median and `1.4826 x MAD`; `None` when the spread is zero (a constant
/// signal has no scale to measure a deviation by).
fn robust(sample: &[f64]) -> Option<(f64, f64)> {
    if sample.len() < 16 {
        return None;
    }
    let median = |v: &mut Vec<f64>| {
        let n = v.len();
        let (lo, mid, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
        let mid = *mid;
        if n % 2 == 1 {
            mid
        } else {
            let below = lo.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            0.5 * (below + mid)
        }
    };
    let mut s = sample.to_vec();
    let centre = median(&mut s);
    let mut dev: Vec<f64> = sample.iter().map(|v| (v - centre).abs()).collect();
    let sd = 1.4826 * median(&mut dev);
    (sd > 0.0 && sd.is_finite()).then_some((centre, sd))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Row;

    fn feed(values: &[f64]) -> RangeGuard {
        let mut g = RangeGuard::new(1);
        for (k, v) in values.iter().enumerate() {
            g.push(&Row {
                t: k as f64 * 1e-3,
                values: std::slice::from_ref(v),
                at: k as u64 + 2,
            });
        }
        g
    }

    fn noise(n: usize) -> Vec<f64> {
        // A deterministic, roughly Gaussian sequence (sum of 4 uniforms).
        let mut x = 12345u64;
        (0..n)
            .map(|_| {
                (0..4)
                    .map(|_| {
                        x ^= x << 13;
                        x ^= x >> 7;
                        x ^= x << 17;
                        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                    })
                    .sum::<f64>()
                    * 1e-7
            })
            .collect()
    }

    #[test]
    fn a_clean_record_passes_and_one_cut_number_is_named() {
        let signals = vec!["x_z4_3".to_string()];
        let mut v = noise(100_000);
        assert!(feed(&v).check(&signals, "line").is_ok());
        // A start from rest at 30 x the noise level is a transient, not corruption.
        v[0] = 30.0 * 2e-7;
        assert!(feed(&v).check(&signals, "line").is_ok());
        // `3.716119e-7` cut to `3.716119`, on line 70001.
        v[69_999] = 3.716119;
        let e = feed(&v).check(&signals, "line").unwrap_err();
        for needle in ["line 70001", "`x_z4_3`", "3.716119e0", "refused"] {
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }

    #[test]
    fn constant_and_short_signals_are_not_judged() {
        let signals = vec!["s".to_string()];
        let mut v = vec![0.0; 1000];
        v[500] = 1.0;
        assert!(feed(&v).check(&signals, "line").is_ok());
        assert!(feed(&[0.0, 1e9]).check(&signals, "line").is_ok());
    }

    #[test]
    fn the_thinned_sample_spans_the_record() {
        let v: Vec<f64> = (0..50_000).map(|k| k as f64).collect();
        let g = feed(&v);
        let s = &g.tracks[0].sample;
        assert!(s.len() <= SAMPLE && s.len() > SAMPLE / 2, "{}", s.len());
        assert_eq!(s[0], 0.0);
        assert!(*s.last().unwrap() > 45_000.0, "{}", s.last().unwrap());
        // evenly: one stride apart
        let stride = s[1] - s[0];
        assert!(s.windows(2).all(|w| w[1] - w[0] == stride));
    }
}
