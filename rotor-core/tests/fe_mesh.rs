//! The mesher: the default 6-node mesh, the paper's nine 6-node meshes with
//! the disc nodes the paper gives per case, refinement and free positions.

use rotor_core::fault::{FaultPosition, ShaftFault};
use rotor_core::fe::{Damage, Rotor, ShaftPart};
use rotor_core::spec::{PaperCase, RotorSpec, Segment};

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
}

#[test]
fn default_mesh_is_the_paper_six_node_mesh() {
    let r = Rotor::from_spec(&RotorSpec::default()).unwrap();
    assert_eq!(r.n_nodes(), 6);
    assert_eq!(r.n_dof(), 24); // 48 plant states
    assert!(
        close(r.node_positions(), &[0.0, 0.15, 0.2, 0.25, 0.3, 0.45]),
        "{:?}",
        r.node_positions()
    );
    // Paper case 1: discs at nodes 1, 2, 5, 6 (1-based).
    assert_eq!(r.disc_nodes(), [0, 1, 4, 5]);
    assert_eq!(r.bearing_nodes(), [0, 5]);
    assert_eq!(r.elements().len(), 5);
    assert_eq!(r.damaged_element(), None);
    assert!(r.elements().iter().all(|e| e.damage == Damage::HEALTHY));
    let parts: Vec<&str> = r.element_parts().iter().map(|p| p.name()).collect();
    assert_eq!(parts, ["s1", "s2", "s2", "s2", "s3"]);
    let m = r.assemble();
    assert_eq!(m.m.nrows(), 24);
}

#[test]
fn paper_meshes_put_the_discs_where_the_paper_says() {
    // 1-based disc nodes of the paper: case 2 (s1) 1,4,5,6; case 1 (s2)
    // 1,2,5,6; case 3 (s3) 1,2,3,6. Faulted elements L1..L3, L2..L4, L3..L5.
    for case in PaperCase::all() {
        let spec = case.apply(&RotorSpec::default());
        let r = Rotor::from_spec(&spec).unwrap();
        assert_eq!(r.n_nodes(), 6, "{case}");
        let (discs, first) = match case.segment {
            Segment::S1 => ([0, 3, 4, 5], 0),
            Segment::S2 => ([0, 1, 4, 5], 1),
            Segment::S3 => ([0, 1, 2, 5], 2),
        };
        assert_eq!(r.disc_nodes(), discs, "{case}");
        let offset = match case.position {
            FaultPosition::NearLeft => 0,
            FaultPosition::Centre => 1,
            FaultPosition::NearRight => 2,
        };
        let damaged = first + offset;
        assert_eq!(r.damaged_element(), Some(damaged), "{case}");
        // Element lengths: [L_d][rest/2][rest/2], [rest/2][L_d][rest/2], [rest/2][rest/2][L_d].
        let lengths: Vec<f64> = r.elements()[first..first + 3]
            .iter()
            .map(|e| e.length_m)
            .collect();
        let (ld, rest) = (0.02, 0.13);
        let expect = match case.position {
            FaultPosition::NearLeft => [ld, rest / 2.0, rest / 2.0],
            FaultPosition::Centre => [rest / 2.0, ld, rest / 2.0],
            FaultPosition::NearRight => [rest / 2.0, rest / 2.0, ld],
        };
        assert!(close(&lengths, &expect), "{case}: {lengths:?}");
        for (e, el) in r.elements().iter().enumerate() {
            let xi = if e == damaged { 0.7 } else { 1.0 };
            assert_eq!(
                el.damage,
                Damage { xi_s: xi, xi_b: xi },
                "{case} element {e}"
            );
        }
        // The healthy reference shares the mesh exactly.
        let h = Rotor::from_spec(&case.apply_healthy(&RotorSpec::default())).unwrap();
        assert_eq!(h.node_positions(), r.node_positions());
        assert_eq!(h.damaged_element(), Some(damaged));
        assert!(h.elements().iter().all(|e| e.damage == Damage::HEALTHY));
        assert_eq!(h, r.healthy_twin());
        let (mf, mh) = (r.assemble(), h.assemble());
        assert_eq!(mf.m, mh.m);
        assert_eq!(mf.g, mh.g);
        assert_ne!(mf.k, mh.k);
        // Only the damaged element's 8x8 block differs.
        let o = 4 * damaged;
        for i in 0..24 {
            for j in 0..24 {
                if !(o..o + 8).contains(&i) || !(o..o + 8).contains(&j) {
                    assert_eq!(mf.k[(i, j)], mh.k[(i, j)]);
                }
            }
        }
        // Names round-trip.
        assert_eq!(case.to_string().parse::<PaperCase>().unwrap(), case);
    }
    assert_eq!(
        "paper-s2-center".parse::<PaperCase>().unwrap(),
        PaperCase {
            segment: Segment::S2,
            position: FaultPosition::Centre
        }
    );
    assert!("paper-s4-centre".parse::<PaperCase>().is_err());
}

#[test]
fn refined_mesh_and_absolute_fault_position() {
    let mut spec = RotorSpec::default();
    spec.shaft.elements_per_segment = [2, 5, 3];
    spec.fault = Some(ShaftFault {
        segment: Some(Segment::S2),
        position: Some(FaultPosition::Centre),
        start_m: None,
        length_m: 0.03,
        xi_s: 0.8,
        xi_b: 0.9,
    });
    let r = Rotor::from_spec(&spec).unwrap();
    // s2: 4 healthy elements over two 0.06 m parts, 2 each; zone [0.21, 0.24].
    assert!(
        close(
            r.node_positions(),
            &[0.0, 0.075, 0.15, 0.18, 0.21, 0.24, 0.27, 0.30, 0.35, 0.40, 0.45]
        ),
        "{:?}",
        r.node_positions()
    );
    assert_eq!(r.disc_nodes(), [0, 2, 7, 10]);
    assert_eq!(r.damaged_element(), Some(4));
    assert_eq!(r.elements().len(), 10);

    // Absolute start, unequal healthy parts: 3 elements go 2 + 1 (longer part first).
    spec.shaft.elements_per_segment = [1, 4, 1];
    spec.fault = Some(ShaftFault {
        segment: None,
        position: None,
        start_m: Some(0.26),
        length_m: 0.02,
        xi_s: 0.8,
        xi_b: 0.9,
    });
    let r = Rotor::from_spec(&spec).unwrap();
    assert!(
        close(
            r.node_positions(),
            &[0.0, 0.15, 0.205, 0.26, 0.28, 0.30, 0.45]
        ),
        "{:?}",
        r.node_positions()
    );
    assert_eq!(r.damage_zone(), Some((0.26, 0.28)));
    assert_eq!(r.element_parts()[3], ShaftPart::Segment(Segment::S2));

    // A zone ending at a disc to within rounding snaps onto it (no sliver).
    spec.fault = Some(ShaftFault {
        segment: None,
        position: None,
        start_m: Some(0.28 + 1e-13),
        length_m: 0.02,
        xi_s: 0.8,
        xi_b: 0.9,
    });
    let r = Rotor::from_spec(&spec).unwrap();
    assert_eq!(r.damage_zone().unwrap().1, 0.30);
    assert_eq!(r.n_nodes(), 7);
}

#[test]
fn overhangs_get_their_own_elements() {
    let mut spec = RotorSpec::default();
    spec.shaft.length_m = 0.55;
    for (d, x) in spec.discs.iter_mut().zip([0.05, 0.2, 0.35, 0.5]) {
        d.position_m = x;
    }
    spec.shaft.elements_per_overhang = 2;
    let r = Rotor::from_spec(&spec).unwrap();
    assert!(
        close(
            r.node_positions(),
            &[0.0, 0.025, 0.05, 0.2, 0.25, 0.3, 0.35, 0.5, 0.525, 0.55]
        ),
        "{:?}",
        r.node_positions()
    );
    assert_eq!(r.disc_nodes(), [2, 3, 6, 7]);
    assert_eq!(r.element_parts()[0], ShaftPart::LeftOverhang);
    assert_eq!(*r.element_parts().last().unwrap(), ShaftPart::RightOverhang);
}
