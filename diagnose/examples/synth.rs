//! Synthetic campaign from the model core (no FMUs): healthy runs with
//! seeds 1..=N, a healthy test run and fault cases with seed 100, in
//! cosim's CSV convention with sidecars.
//!
//!     cargo run --release -p diagnose --example synth -- OUT_DIR --duration 60 --healthy 5 \
//!         --fault s2-centre:0.3 --fault s1-near-left:0.7

use std::path::PathBuf;

use clap::Parser;
use diagnose::synth::Case;
use rotor_core::fault::FaultPosition;
use rotor_core::spec::Segment;

#[derive(Parser)]
struct Args {
    out: PathBuf,
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 60.0)]
    duration: f64,
    /// Healthy training runs (seeds 1..=N).
    #[arg(long, default_value_t = 5)]
    healthy: u64,
    /// SEGMENT-POSITION:XI, e.g. s2-centre:0.3 (position near-left | centre | near-right).
    #[arg(long)]
    fault: Vec<String>,
    /// Also the paper's nine cases (xi = 0.7, L_d = 0.02 m, paper meshes, seed 100,
    /// named as in scenarios/paper.toml) and the healthy twins of the s1/s3 meshes.
    #[arg(long)]
    paper: bool,
}

fn parse(s: &str) -> Result<(String, Segment, FaultPosition, f64), String> {
    let (case, xi) = s
        .split_once(':')
        .ok_or(format!("`{s}`: expected SEGMENT-POSITION:XI"))?;
    let (seg, pos) = case
        .split_once('-')
        .ok_or(format!("`{s}`: expected SEGMENT-POSITION"))?;
    let segment = *Segment::ALL
        .iter()
        .find(|x| x.name() == seg)
        .ok_or(format!("`{seg}`: s1, s2 or s3"))?;
    let position = *FaultPosition::ALL
        .iter()
        .find(|x| x.name() == pos)
        .ok_or(format!("`{pos}`: near-left, centre or near-right"))?;
    let xi: f64 = xi.parse().map_err(|_| format!("`{xi}` is not a number"))?;
    Ok((format!("fault-{case}-xi{xi}"), segment, position, xi))
}

fn main() -> std::process::ExitCode {
    let a = Args::parse();
    let mut cases: Vec<Case> = (1..=a.healthy)
        .map(|s| Case::healthy(&format!("healthy-seed{s}"), s, a.duration))
        .collect();
    cases.push(Case::healthy("healthy-test", 100, a.duration));
    if a.paper {
        for (name, seg) in [
            ("healthy-test-mesh-s1", Segment::S1),
            ("healthy-test-mesh-s3", Segment::S3),
        ] {
            let mut c = Case::healthy(name, 100, a.duration);
            c.spec = rotor_core::spec::PaperCase {
                segment: seg,
                position: FaultPosition::Centre,
            }
            .apply_healthy(&rotor_core::RotorSpec::default());
            cases.push(c);
        }
        for pc in rotor_core::spec::PaperCase::all() {
            cases.push(Case::fault(
                &pc.to_string(),
                pc.segment,
                pc.position,
                rotor_core::spec::PaperCase::XI,
                100,
                a.duration,
            ));
        }
    }
    for f in &a.fault {
        match parse(f) {
            Ok((name, seg, pos, xi)) => {
                cases.push(Case::fault(&name, seg, pos, xi, 100, a.duration))
            }
            Err(e) => {
                eprintln!("synth: --fault {e}");
                return std::process::ExitCode::from(2);
            }
        }
    }
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        eprintln!("synth: {}: {e}", a.out.display());
        return std::process::ExitCode::from(2);
    }
    // Two at a time (the machine's cores).
    let results: Vec<_> = std::thread::scope(|s| {
        let chunks: Vec<_> = cases
            .chunks(cases.len().div_ceil(2).max(1))
            .map(|c| {
                s.spawn(|| {
                    c.iter()
                        .map(|c| (c.name.clone(), c.write(&a.out)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        chunks
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    });
    let mut code = 0;
    for (name, r) in results {
        match r {
            Ok(p) => println!("{name}: {}", p.display()),
            Err(e) => {
                eprintln!("synth: {name}: {e}");
                code = 2;
            }
        }
    }
    std::process::ExitCode::from(code)
}
