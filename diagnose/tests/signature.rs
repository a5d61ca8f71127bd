//! The model-based location (`diagnose::signature`) on noise-free
//! correlations: the Ljapunov oracle of each paper fault, on the paper's own
//! 6-node mesh (not the bank's 3-elements-per-segment mesh) and at another
//! severity than the bank's candidates, must be placed in the right segment
//! and position with the right severity. An independent check of the fit
//! and of the compliance scaling of the severity (`xi_est`).

use diagnose::corr::Estimator;
use diagnose::features::{table3, FeatureSpec, Planes};
use diagnose::signature::{fit_vector, oracle_features, Bank, Baseline};
use rotor_core::fault::ShaftFault;
use rotor_core::spec::PaperCase;
use rotor_core::RotorSpec;

const DT: f64 = 4e-4;

fn spec() -> FeatureSpec {
    FeatureSpec {
        lags: 40,
        decimate: 4,
        skip_s: 1.0,
        remove_mean: true,
        estimator: Estimator::Unbiased,
        planes: Planes::Yz,
        networks: table3(Planes::Yz),
    }
}

/// (case, xi, xi estimate, misfit, healthy misfit) of every paper case at
/// xi = 0.8 and 0.9, on the paper's meshes (`paper_mesh`) or on the bank's.
fn located(paper_mesh: bool) -> Vec<(PaperCase, f64, f64, f64, f64)> {
    let fs = spec();
    let rotor = RotorSpec::default();
    let bank = Bank::build(&rotor, &fs, DT).unwrap();
    let mut fine = rotor.clone();
    fine.shaft.elements_per_segment = [3, 3, 3];
    let mean = oracle_features(&fine, &fs, DT).unwrap();
    let base = Baseline {
        rotor: rotor.clone(),
        mean: mean.clone(),
        runs: 5,
        j0: vec![],
        kappa: 1.0,
    };
    // 100 s at 2.5 kHz.
    let n = 250_000;
    assert_eq!(
        fit_vector(&bank, &base, &mean, n).unwrap().misfit_healthy,
        0.0
    );
    let mut out = Vec::new();
    for xi in [0.8, 0.9] {
        for case in PaperCase::all() {
            let (mut s, twin) = if paper_mesh {
                (case.apply(&rotor), case.apply_healthy(&rotor))
            } else {
                (fine.clone(), fine.clone())
            };
            s.fault = Some(ShaftFault {
                xi_s: xi,
                xi_b: xi,
                ..case.fault()
            });
            // The healthy twin on the fault's mesh is the baseline of this case.
            let b = Baseline {
                mean: oracle_features(&twin, &fs, DT).unwrap(),
                ..base.clone()
            };
            let f = fit_vector(&bank, &b, &oracle_features(&s, &fs, DT).unwrap(), n).unwrap();
            let best = &f.hypotheses[0];
            assert_eq!(
                (best.segment, best.position),
                (case.segment, case.position),
                "{case} at xi {xi} (paper mesh: {paper_mesh}): best {best:?}"
            );
            out.push((case, xi, best.xi, best.misfit, f.misfit_healthy));
        }
    }
    out
}

fn near_bearing(case: PaperCase) -> bool {
    matches!(
        case.to_string().as_str(),
        "paper-s1-near-left" | "paper-s3-near-right"
    )
}

#[test]
fn oracle_faults_on_the_banks_mesh_are_located_with_their_severity() {
    for (case, xi, est, misfit, healthy) in located(false) {
        // Compliance scaling (1/xi - 1) from the bank's xi = 0.7, and the
        // share of the change the candidate leaves unexplained. Next to a
        // bearing the fault acts through a shift of the high bending modes,
        // which is not linear in the severity: looser bounds there (measured:
        // 10 % unexplained at xi = 0.8, 28 % at 0.9; xi off by 0.005, 0.014;
        // elsewhere at most 2.4 % unexplained, xi off by at most 0.002).
        let (tol_xi, tol_share) = if near_bearing(case) {
            (0.02, 0.3)
        } else {
            (0.01, 0.05)
        };
        assert!(
            (est - xi).abs() < tol_xi,
            "{case} at xi {xi}: estimated xi {est}"
        );
        assert!(
            misfit < tol_share * healthy,
            "{case} at xi {xi}: misfit {misfit} of {healthy}"
        );
    }
}

#[test]
fn oracle_faults_on_the_paper_meshes_are_located() {
    // The simulated plant uses the paper's 6-node meshes, the bank three
    // elements per segment: a model error the fit must survive. Next to a
    // bearing the fault's information sits in the nearly deterministic
    // high-frequency directions, where the mesh matters most (xi off by 0.02).
    for (case, xi, est, _, _) in located(true) {
        let tol = if near_bearing(case) { 0.03 } else { 0.01 };
        assert!(
            (est - xi).abs() < tol,
            "{case} at xi {xi}: estimated xi {est}"
        );
    }
}

#[test]
fn probabilities_sum_to_one_and_scale_is_never_negative() {
    let fs = spec();
    let rotor = RotorSpec::default();
    let bank = Bank::build(&rotor, &fs, DT).unwrap();
    let mean = oracle_features(&rotor, &fs, DT).unwrap();
    let base = Baseline {
        rotor: rotor.clone(),
        mean: mean.clone(),
        runs: 5,
        j0: vec![],
        kappa: 3.0,
    };
    // A change opposite to every candidate's (a stiffer shaft): no fault explains it.
    let mut stiff = rotor.clone();
    stiff.shaft.youngs_modulus_pa *= 1.02;
    let x = oracle_features(&stiff, &fs, DT).unwrap();
    let f = fit_vector(&bank, &base, &x, 250_000).unwrap();
    let total: f64 = f.hypotheses.iter().map(|h| h.probability).sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
    for h in &f.hypotheses {
        assert!(
            h.scale >= 0.0 && h.xi <= 1.0 && h.misfit <= f.misfit_healthy * (1.0 + 1e-12),
            "{h:?}"
        );
    }
    // A feature count mismatch is an error, not a panic.
    assert!(fit_vector(&bank, &base, &x[1..], 250_000).is_err());
}
