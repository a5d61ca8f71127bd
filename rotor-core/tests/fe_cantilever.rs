//! Static check of the damage element: a cantilever with a damaged zone,
//! tip load P. Timoshenko elements with nodes at the zone ends are exact:
//! tip deflection = P [int (L-x)^2 / EI(x) dx + int 1 / kGA(x) dx],
//! tip rotation = P int (L-x) / EI(x) dx, with E xi_b I and xi_s kGA in the zone.

use nalgebra::{DMatrix, DVector};
use rotor_core::fault::ShaftFault;
use rotor_core::fe::{dof, Dof, Rotor};
use rotor_core::spec::{PaperCase, RotorSpec};

/// Clamped at node 0, load `p` on DOF `load` of the last node: returns the
/// full displacement vector.
fn cantilever(k: &DMatrix<f64>, load: Dof, p: f64) -> DVector<f64> {
    let n = k.nrows();
    let last = n / 4 - 1;
    let free: Vec<usize> = (4..n).collect();
    let kr = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let mut f = DVector::zeros(free.len());
    f[dof(last, load) - 4] = p;
    let u = kr.lu().solve(&f).expect("clamped K is regular");
    let mut full = DVector::zeros(n);
    full.rows_mut(4, n - 4).copy_from(&u);
    full
}

/// (deflection, rotation) at the tip of the closed form.
fn closed_form(rotor: &Rotor, zone: (f64, f64), xi_s: f64, xi_b: f64, p: f64) -> (f64, f64) {
    let e = &rotor.elements()[0];
    let l = *rotor.node_positions().last().unwrap();
    let ei = e.material.youngs_modulus_pa * e.section.second_moment_m4;
    let kga = e.section.shear_coefficient * e.material.shear_modulus_pa * e.section.area_m2;
    let (a, b) = zone;
    let m2 = ((l - a).powi(3) - (l - b).powi(3)) / 3.0; // int_a^b (L-x)^2
    let m1 = ((l - a).powi(2) - (l - b).powi(2)) / 2.0; // int_a^b (L-x)
    let bend = (l.powi(3) / 3.0 + (1.0 / xi_b - 1.0) * m2) / ei;
    let shear = (l + (1.0 / xi_s - 1.0) * (b - a)) / kga;
    let rot = (l * l / 2.0 + (1.0 / xi_b - 1.0) * m1) / ei;
    (p * (bend + shear), p * rot)
}

fn check(spec: &RotorSpec) {
    let rotor = Rotor::from_spec(spec).unwrap();
    let f = spec.fault.as_ref().unwrap();
    let zone = rotor.damage_zone().unwrap();
    let (defl, rot) = closed_form(&rotor, zone, f.xi_s, f.xi_b, 1.0);
    let k = rotor.assemble().k;
    let last = rotor.n_nodes() - 1;
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    // x-y plane: phi = +dy/dx.
    let u = cantilever(&k, Dof::Y, 1.0);
    assert!(
        rel(u[dof(last, Dof::Y)], defl) < 1e-6,
        "{:?}: y {} vs {defl}",
        zone,
        u[dof(last, Dof::Y)]
    );
    assert!(
        rel(u[dof(last, Dof::Phi)], rot) < 1e-6,
        "{:?}: phi {} vs {rot}",
        zone,
        u[dof(last, Dof::Phi)]
    );
    assert_eq!(u[dof(last, Dof::Z)], 0.0);
    // x-z plane: theta = -dz/dx.
    let u = cantilever(&k, Dof::Z, 1.0);
    assert!(rel(u[dof(last, Dof::Z)], defl) < 1e-6);
    assert!(rel(-u[dof(last, Dof::Theta)], rot) < 1e-6);
    // The healthy twin on the same mesh gives the healthy closed form, and
    // the change due to the fault matches the closed-form change (a check
    // that does not drown in the healthy flexibility, e.g. near the tip).
    let healthy = Rotor::from_spec(&spec.healthy_twin()).unwrap();
    let (h_defl, _) = closed_form(&healthy, zone, 1.0, 1.0, 1.0);
    let uh = cantilever(&healthy.assemble().k, Dof::Y, 1.0);
    assert!(rel(uh[dof(last, Dof::Y)], h_defl) < 1e-6);
    let u = cantilever(&k, Dof::Y, 1.0);
    let (fe_change, exact_change) = (u[dof(last, Dof::Y)] - uh[dof(last, Dof::Y)], defl - h_defl);
    assert!(exact_change > 0.0);
    assert!(
        rel(fe_change, exact_change) < 1e-5,
        "{zone:?}: change {fe_change} vs {exact_change}"
    );
}

#[test]
fn damaged_cantilever_is_exact() {
    // A zone anywhere (start_m), strong and unequal damage, refined mesh.
    let mut spec = RotorSpec::default();
    spec.shaft.elements_per_segment = [4, 5, 4];
    spec.fault = Some(ShaftFault {
        segment: None,
        position: None,
        start_m: Some(0.2137),
        length_m: 0.031,
        xi_s: 0.35,
        xi_b: 0.6,
    });
    check(&spec);
    // All nine paper cases (zone at the clamp, at inner discs, at the tip).
    for case in PaperCase::all() {
        check(&case.apply(&RotorSpec::default()));
    }
}

#[test]
fn shear_term_matters_for_the_damaged_zone() {
    // xi_s alone (xi_b = 1) still changes the deflection, by exactly the
    // shear term (1/xi_s - 1) L_d / kGA.
    let mut spec = RotorSpec {
        fault: Some(ShaftFault {
            segment: None,
            position: None,
            start_m: Some(0.05),
            length_m: 0.02,
            xi_s: 0.5,
            xi_b: 1.0,
        }),
        ..Default::default()
    };
    spec.shaft.elements_per_segment = [3, 3, 1];
    check(&spec);
}
