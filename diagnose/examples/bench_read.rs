//! Read throughput of diagnose's record readers: every record of each set
//! read whole (the 28 signals of the default features, all rows) through
//! `Run::read`, as `diagnose` reads it, the sets in turns within each
//! round so that a drifting machine treats them alike.
//!
//!     cargo run --release -p diagnose --example bench_read -- --rounds 5 \
//!         csv:DIR:csv cdr:DIR2:mcap json:DIR3:mcap
//!
//! Prints, per set: bytes on disk per recorded value (time not counted) and
//! values per second (median and range over the rounds). `bench/record_formats.sh`
//! makes the three sets from one campaign.

use std::path::{Path, PathBuf};
use std::time::Instant;

use diagnose::data::{ReadOptions, Run};
use diagnose::features::FeatureSpec;

struct Set {
    label: String,
    files: Vec<PathBuf>,
    bytes: u64,
    values: u64,
    rates: Vec<f64>,
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rounds: usize = args
        .iter()
        .position(|a| a == "--rounds")
        .and_then(|i| args.get(i + 1))
        .map_or(3, |s| s.parse().expect("--rounds N"));
    let signals = FeatureSpec::default().signals();
    let mut sets: Vec<Set> = args
        .iter()
        .filter(|a| a.matches(':').count() == 2)
        .map(|a| {
            let mut p = a.split(':');
            let (label, dir, ext) = (p.next().unwrap(), p.next().unwrap(), p.next().unwrap());
            let files = files(Path::new(dir), ext);
            assert!(!files.is_empty(), "{label}: no .{ext} file in {dir}");
            let bytes = files.iter().map(|f| f.metadata().unwrap().len()).sum();
            Set {
                label: label.to_string(),
                files,
                bytes,
                values: 0,
                rates: Vec::new(),
            }
        })
        .collect();
    assert!(!sets.is_empty(), "give sets as LABEL:DIR:EXT");
    let read = ReadOptions::default();
    let mut checksum = 0.0;
    for _ in 0..rounds {
        for set in &mut sets {
            let t0 = Instant::now();
            let mut values = 0u64;
            for f in &set.files {
                let run = Run::from_file(f).unwrap_or_else(|e| panic!("{e}"));
                run.read(&read, &signals, &mut |row| {
                    values += row.values.len() as u64;
                    checksum += row.values[0];
                    Ok(())
                })
                .unwrap_or_else(|e| panic!("{e}"));
            }
            set.rates.push(values as f64 / t0.elapsed().as_secs_f64());
            set.values = values;
        }
    }
    let base = sets[0].values;
    println!(
        "{} signals per record, {rounds} rounds (checksum {checksum:e})",
        signals.len()
    );
    println!(
        "| set | files | bytes per value | values read per s (median, min-max) | vs {} |",
        sets[0].label
    );
    println!("|---|---|---|---|---|");
    let median = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    };
    let m0 = median(&sets[0].rates);
    for s in &sets {
        assert_eq!(s.values, base, "{}: the same records in every set", s.label);
        let lo = s.rates.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = s.rates.iter().copied().fold(0.0, f64::max);
        println!(
            "| {} | {} | {:.2} | {:.3e} ({:.3e}-{:.3e}) | {:.2}x |",
            s.label,
            s.files.len(),
            s.bytes as f64 / s.values as f64,
            median(&s.rates),
            lo,
            hi,
            median(&s.rates) / m0
        );
    }
}
