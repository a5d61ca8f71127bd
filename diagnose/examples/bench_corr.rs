//! Timing of the streaming FFT correlator ([`diagnose::corr::Correlator`]),
//! the estimator behind `diagnose correlate`, for the peer benchmark
//! `bench/diagnose_scipy.py` (numpy on the same file, the same pairs).
//!
//!     cargo run --release -p diagnose --example bench_corr -- write DATA.f64 --samples 1000000 --signals 16
//!     cargo run --release -p diagnose --example bench_corr -- run DATA.f64 --signals 16 --max-lag 200 \
//!         --pairs all --out R.f64
//!
//! Data: raw little-endian f64, row-major `samples x signals` (one row per
//! time step, the order `Correlator::push` takes them), from a seeded
//! xorshift generator driving coupled AR(2) filters (lightly damped
//! resonances like the rotor's, so the correlations decay over the lags).
//! Output: the correlations as raw f64, pair by pair, lags `0..=max_lag`.
//! Timing excludes reading the file; prints one JSON line.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use diagnose::corr::{CorrOptions, Correlator, Estimator};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Parser)]
struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Clone, Copy, ValueEnum)]
enum Pairs {
    /// Every ordered pair, `(a, b)` with `a` outer: what `diagnose correlate` does by default.
    All,
    /// The 22 pairs of Table 3 (y plane), signals 0..14 read as
    /// `d1_y..d4_y, d1_vy..d4_vy, x_y1_1..3, x_y4_1..3`.
    Table3,
}

#[derive(Subcommand)]
enum Cmd {
    /// Writes the deterministic record.
    Write {
        path: PathBuf,
        #[arg(long, default_value_t = 1_000_000)]
        samples: usize,
        #[arg(long, default_value_t = 16)]
        signals: usize,
        #[arg(long, default_value_t = 5)]
        seed: u64,
    },
    /// Times the correlator on a record.
    Run {
        path: PathBuf,
        #[arg(long, default_value_t = 16)]
        signals: usize,
        #[arg(long, default_value_t = 200)]
        max_lag: usize,
        #[arg(long, value_enum, default_value_t = Pairs::All)]
        pairs: Pairs,
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Table 3's ordered pairs (features.rs, y plane) on the indices above.
pub fn table3_pairs() -> Vec<(usize, usize)> {
    let (y, v, x1, x4) = (
        |i: usize| i - 1,
        |i: usize| 3 + i,
        |j: usize| 7 + j,
        |j: usize| 10 + j,
    );
    vec![
        (y(2), y(1)),
        (y(1), v(1)),
        (x1(1), y(1)),
        (x1(2), y(1)),
        (x1(3), y(1)),
        (y(1), y(1)),
        (y(1), y(2)),
        (y(3), y(2)),
        (y(2), v(2)),
        (v(2), v(2)),
        (y(2), y(2)),
        (y(2), y(3)),
        (y(4), y(3)),
        (y(3), v(3)),
        (v(3), v(3)),
        (y(3), y(3)),
        (y(3), y(4)),
        (y(4), v(4)),
        (x4(1), y(4)),
        (x4(2), y(4)),
        (x4(3), y(4)),
        (y(4), y(4)),
    ]
}

fn generate(samples: usize, signals: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = move || rng.random_range(-0.5..0.5);
    // Per signal an AR(2) resonance r^2 e^{±i w}, driven by its own noise
    // plus the previous signal's output (a chain, as along the shaft).
    let coef: Vec<(f64, f64)> = (0..signals)
        .map(|j| {
            let r: f64 = 0.95 + 0.002 * j as f64;
            let w = 0.05 + 0.03 * j as f64;
            (2.0 * r * w.cos(), -r * r)
        })
        .collect();
    let mut state = vec![(0.0f64, 0.0f64); signals];
    let mut out = Vec::with_capacity(samples * signals);
    for _ in 0..samples {
        let mut prev = 0.0;
        for (j, (c, st)) in coef.iter().zip(state.iter_mut()).enumerate() {
            let x = c.0 * st.0 + c.1 * st.1 + u() + 0.5 * prev;
            *st = (x, st.0);
            prev = x;
            out.push(1e-5 * x + 1e-6 * j as f64);
        }
    }
    out
}

fn main() {
    match Args::parse().cmd {
        Cmd::Write {
            path,
            samples,
            signals,
            seed,
        } => {
            let d = generate(samples, signals, seed);
            let bytes: Vec<u8> = d.iter().flat_map(|v| v.to_le_bytes()).collect();
            std::fs::write(&path, bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
        Cmd::Run {
            path,
            signals,
            max_lag,
            pairs,
            repeat,
            out,
        } => {
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let data: Vec<f64> = bytes
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect();
            assert_eq!(
                data.len() % signals,
                0,
                "record is not a whole number of rows"
            );
            let pairs: Vec<(usize, usize)> = match pairs {
                Pairs::All => (0..signals)
                    .flat_map(|a| (0..signals).map(move |b| (a, b)))
                    .collect(),
                Pairs::Table3 => table3_pairs(),
            };
            let options = CorrOptions {
                max_lag,
                remove_mean: true,
                estimator: Estimator::Unbiased,
            };
            let mut times = Vec::new();
            let mut result = None;
            for _ in 0..repeat.max(1) {
                let t0 = Instant::now();
                let mut c = Correlator::new(signals, &pairs, options);
                for row in data.chunks_exact(signals) {
                    c.push(row);
                }
                let r = c.finish().expect("record longer than the lags");
                times.push(t0.elapsed().as_secs_f64());
                result = Some(r);
            }
            let r = result.expect("one repeat");
            if let Some(out) = out {
                let bytes: Vec<u8> = r
                    .values
                    .iter()
                    .flatten()
                    .flat_map(|v| v.to_le_bytes())
                    .collect();
                std::fs::write(&out, bytes).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
            }
            let mut sorted = times.clone();
            sorted.sort_by(f64::total_cmp);
            let json = serde_json::json!({
                "samples": r.n, "signals": signals, "max_lag": max_lag, "pairs": r.pairs,
                "times_s": times, "median_s": sorted[sorted.len() / 2], "min_s": sorted[0],
            });
            println!("{json}");
        }
    }
}
