//! The compatibility equations (Eq. 23-26 and their lagged forms) on
//! noise-free correlations from the Ljapunov oracle.

use diagnose::compat::{estimate, feature_spec, stiffness, Sensitivity};
use diagnose::features::Planes;
use diagnose::signature::oracle_features;
use rotor_core::spec::PaperCase;
use rotor_core::RotorSpec;

const DT: f64 = 4e-4;
const LAGS: usize = 60;

#[test]
fn healthy_correlations_satisfy_the_equations_and_the_rotor_is_mirror_symmetric() {
    let fs = feature_spec(LAGS, Planes::Yz, 1.0);
    let mut rotor = RotorSpec::default();
    rotor.shaft.elements_per_segment = [3, 3, 3];
    let eqs = estimate(&oracle_features(&rotor, &fs, DT).unwrap(), LAGS, DT).unwrap();
    assert_eq!(
        eqs.iter().map(|e| e.equation).collect::<Vec<_>>(),
        [23, 24, 25, 26]
    );
    for e in &eqs {
        // The equations hold exactly for the full model; what is left is the
        // unmeasured rotations and the central difference at 0.4 ms.
        assert!(
            e.residual < 0.05,
            "Eq. ({}): residual {}",
            e.equation,
            e.residual
        );
        // A stiffness term on the diagonal is a restoring one.
        assert!(
            e.values[e.disc - 1] < 0.0,
            "Eq. ({}): k_ii = {}",
            e.equation,
            e.values[e.disc - 1]
        );
    }
    // The rotor is symmetric about its middle: Eq. (24) mirrors Eq. (25).
    let k = stiffness(&eqs);
    let (k22, k33, k21, k34) = (k[5], k[10], k[4], k[11]);
    assert!(
        ((k22 - k33) / k22).abs() < 1e-6 && ((k21 - k34) / k21).abs() < 1e-6,
        "k22 {k22} k33 {k33} k21 {k21} k34 {k34}"
    );
    let s = Sensitivity::build(&RotorSpec::default(), &fs, LAGS, DT).unwrap();
    // A softer s1 relaxes disc 2's equation more than disc 3's; s3 mirrored.
    assert!(
        s.per_segment[0][5] > s.per_segment[0][10] && s.per_segment[0][5] > 0.0,
        "{:?}",
        s.per_segment[0]
    );
    let mirror = ((s.per_segment[0][5] - s.per_segment[2][10]) / s.per_segment[0][5]).abs();
    assert!(mirror < 1e-6, "mirror {mirror:e}");
}

#[test]
fn noise_free_centre_faults_are_attributed_to_their_segment() {
    let fs = feature_spec(LAGS, Planes::Yz, 1.0);
    let rotor = RotorSpec::default();
    let s = Sensitivity::build(&rotor, &fs, LAGS, DT).unwrap();
    let sd = vec![1.0; 16];
    for name in ["paper-s1-centre", "paper-s2-centre", "paper-s3-centre"] {
        let case: PaperCase = name.parse().unwrap();
        let change = Sensitivity::fault_change(&rotor, case.fault(), &fs, LAGS, DT).unwrap();
        let (loss, _) = s.fit(&change, &sd);
        let best = (0..3).max_by(|&a, &b| loss[a].total_cmp(&loss[b])).unwrap();
        assert_eq!(best, case.segment.index(), "{name}: losses {loss:?}");
        assert!(
            loss[best] > 0.0 && loss[best] < 0.3,
            "{name}: losses {loss:?}"
        );
    }
}
