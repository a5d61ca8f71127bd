//! Reference trajectory of the plant straight from the model core, for the
//! fmpy test of the RotorAmb FMU (tests/python/test_fmu_equivalence.py).
//!
//! Independent of this crate's FMU code: the rotor comes from a rotor file
//! (`rotor_core::RotorSpec::from_file`) with a few overrides applied to the
//! spec fields, and is stepped by `rotor_core::stepper::PlantStepper`.
//!
//! ```text
//! cargo run -q -p fmu-rotor --example plant_reference -- \
//!     --rotor rotors/default.toml --input in.txt --output out.txt \
//!     [--set noise.seed=42] [--set noise.sensor_noise_m2_s=1e-14] \
//!     [--set noise.intensity_n2_s=1e-5] [--set operation.speed_rad_s=315] \
//!     [--fault s2-centre] [--model full|reduced]
//! cargo run -q -p fmu-rotor --example plant_reference -- \
//!     --rotor rotors/default.toml --output out.txt \
//!     --loop gauss-seidel|jacobi --steps 2000 --h 1e-4 [--set ...]
//! ```
//!
//! With `--loop`, the closed loop `rotor_core::stepper::SampledLoop` (plant
//! and controller of the rotor file, `t_k = k h`) runs instead: one line per
//! step, the four bearing sensors `y1 y4 z1 z4` then the four currents.
//!
//! `in.txt`: one line per step, `t h i_y1 i_y4 i_z1 i_z4` (whitespace
//! separated). `out.txt`: one line per step after it, the four bearing
//! sensors `y1 y4 z1 z4` then the 16 disc signals in the core's order
//! (`y_d1..y_d4, z_d1..z_d4, vy_d1..vy_d4, vz_d1..vz_d4`), all `{:e}`
//! (shortest round-trip representation, exact).

use std::io::Write;

use rotor_core::fault::{FaultPosition, ShaftFault};
use rotor_core::spec::Segment;
use rotor_core::stepper::Ordering;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};

fn fail(msg: impl std::fmt::Display) -> ! {
    eprintln!("plant_reference: {msg}");
    std::process::exit(2)
}

fn main() {
    let mut rotor = None;
    let mut input = None;
    let mut output = None;
    let mut sets = Vec::new();
    let mut fault = None;
    let mut model = Model::Full;
    let mut ordering = None;
    let mut steps = 0u64;
    let mut h = 0.0;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| fail(format!("{a} needs a value")))
        };
        match a.as_str() {
            "--rotor" => rotor = Some(value()),
            "--input" => input = Some(value()),
            "--output" => output = Some(value()),
            "--set" => sets.push(value()),
            "--fault" => fault = Some(value()),
            "--loop" => {
                ordering = Some(match value().as_str() {
                    "gauss-seidel" => Ordering::GaussSeidel,
                    "jacobi" => Ordering::Jacobi,
                    o => fail(format!("unknown ordering {o}")),
                })
            }
            "--steps" => {
                steps = value()
                    .parse()
                    .unwrap_or_else(|e| fail(format!("--steps: {e}")))
            }
            "--h" => {
                h = value()
                    .parse()
                    .unwrap_or_else(|e| fail(format!("--h: {e}")))
            }
            "--model" => {
                model = match value().as_str() {
                    "full" => Model::Full,
                    "reduced" => Model::Reduced,
                    m => fail(format!("unknown model {m}")),
                }
            }
            _ => fail(format!("unknown argument {a}")),
        }
    }
    let rotor = rotor.unwrap_or_else(|| fail("--rotor is required"));
    let mut spec = RotorSpec::from_file(&rotor).unwrap_or_else(|e| fail(e));
    for s in &sets {
        let (key, v) = s
            .split_once('=')
            .unwrap_or_else(|| fail(format!("--set {s}: key=value")));
        let x = || {
            v.parse::<f64>()
                .unwrap_or_else(|e| fail(format!("{s}: {e}")))
        };
        match key {
            "noise.seed" => {
                spec.noise.seed = v.parse().unwrap_or_else(|e| fail(format!("{s}: {e}")))
            }
            "noise.intensity_n2_s" => spec.noise.intensity_n2_s = x(),
            "noise.sensor_noise_m2_s" => spec.noise.sensor_noise_m2_s = x(),
            "operation.speed_rad_s" => spec.operation.speed_rad_s = x(),
            _ => fail(format!("--set: unsupported key {key}")),
        }
    }
    if let Some(f) = fault {
        let (segment, position) = match f.as_str() {
            "s2-centre" => (Segment::S2, FaultPosition::Centre),
            _ => fail(format!("unsupported fault {f}")),
        };
        spec.fault = Some(ShaftFault {
            segment: Some(segment),
            position: Some(position),
            start_m: None,
            length_m: 0.02,
            xi_s: 0.7,
            xi_b: 0.7,
        });
    }
    let sys = RotorAmbSystem::from_spec(&spec).unwrap_or_else(|e| fail(e));
    let path = output.unwrap_or_else(|| fail("--output is required"));
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path).unwrap_or_else(|e| fail(e)));
    if let Some(ordering) = ordering {
        let mut cl = sys
            .sampled_loop(model, ordering, h)
            .unwrap_or_else(|e| fail(e));
        for _ in 0..steps {
            cl.step().unwrap_or_else(|e| fail(e));
            let row: Vec<String> = cl
                .plant
                .sensor_m()
                .iter()
                .chain(cl.controller.currents_a().iter())
                .map(|x| format!("{x:e}"))
                .collect();
            writeln!(out, "{}", row.join(" ")).unwrap_or_else(|e| fail(e));
        }
        out.flush().unwrap_or_else(|e| fail(e));
        return;
    }
    let mut plant = sys.plant_stepper(model).unwrap_or_else(|e| fail(e));

    let text = std::fs::read_to_string(input.unwrap_or_else(|| fail("--input is required")))
        .unwrap_or_else(|e| fail(e));
    for (n, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|w| {
                w.parse()
                    .unwrap_or_else(|e| fail(format!("line {}: {e}", n + 1)))
            })
            .collect();
        if v.len() != 6 {
            fail(format!("line {}: expected t h i_y1 i_y4 i_z1 i_z4", n + 1));
        }
        plant.set_currents([v[2], v[3], v[4], v[5]]);
        plant.step(v[0], v[1]).unwrap_or_else(|e| fail(e));
        let row: Vec<String> = plant
            .sensor_m()
            .iter()
            .chain(plant.disc_signals().iter())
            .map(|x| format!("{x:e}"))
            .collect();
        writeln!(out, "{}", row.join(" ")).unwrap_or_else(|e| fail(e));
    }
    out.flush().unwrap_or_else(|e| fail(e));
}
