use rotor_core::analysis::injection::injection_loop;
use rotor_core::fault::{FaultPosition, ShaftFault};
use rotor_core::spec::Segment;
use rotor_core::stepper::Ordering;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};
fn main() {
    let outs: Vec<String> = [
        "bearing_y1",
        "bearing_y4",
        "current_y1",
        "current_y4",
        "d1_y",
        "d2_y",
        "d3_y",
        "d4_y",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let freqs: Vec<f64> = (20..1240).map(|k| k as f64).collect();
    let resp = |mesh: Segment, seg: Option<(Segment, FaultPosition)>, xi: f64, axis: usize| {
        let mut s = RotorSpec::default();
        let _ = mesh;
        s.shaft.elements_per_segment = [3, 3, 3];
        if let Some((sg, p)) = seg {
            s.fault = Some(ShaftFault {
                segment: Some(sg),
                position: Some(p),
                start_m: None,
                length_m: 0.02,
                xi_s: xi,
                xi_b: xi,
            });
        }
        let sys = RotorAmbSystem::from_spec(&s).unwrap();
        let plant = sys.plant(Model::Full, 315.0).unwrap();
        injection_loop(
            &plant,
            &sys.controller(),
            Ordering::GaussSeidel,
            1e-4,
            axis,
            &outs,
        )
        .unwrap()
        .response(&freqs)
        .unwrap()
    };
    for axis in [0usize, 1] {
        for (name, seg) in [
            ("s1 near-left", (Segment::S1, FaultPosition::NearLeft)),
            ("s3 near-right", (Segment::S3, FaultPosition::NearRight)),
            ("s2 centre", (Segment::S2, FaultPosition::Centre)),
        ] {
            let h0 = resp(seg.0, None, 1.0, axis);
            let h = resp(seg.0, Some(seg), 0.95, axis);
            // same mesh healthy
            let mut s = RotorSpec::default();
            let _ = &mut s;
            if axis == 0 {
                for (i, o) in outs.iter().enumerate() {
                    let mut v: Vec<(f64, f64, f64)> = (0..freqs.len())
                        .map(|k| ((h[(i, k)] - h0[(i, k)]).norm(), h0[(i, k)].norm(), freqs[k]))
                        .collect();
                    v.sort_by(|a, b| (b.0 / b.1).partial_cmp(&(a.0 / a.1)).unwrap());
                    println!(
                        "  {name} {o}: top rel changes {:?}",
                        &v[..3]
                            .iter()
                            .map(|x| (x.2, (x.0 / x.1 * 1e4).round() / 1e4))
                            .collect::<Vec<_>>()
                    );
                }
            }
            print!("excite axis {axis}, {name} xi 0.95: max rel change per output:");
            for (i, o) in outs.iter().enumerate() {
                let m = (0..freqs.len())
                    .map(|k| {
                        (
                            (h[(i, k)] - h0[(i, k)]).norm() / h0[(i, k)].norm(),
                            freqs[k],
                        )
                    })
                    .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
                print!(" {o} {:.2e}@{:.0}", m.0, m.1);
            }
            println!();
        }
    }
}
