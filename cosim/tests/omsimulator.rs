//! cosim's Jacobi loop against OpenModelica's OMSimulator: the fixture
//! `diagnose/tests/data/omsimulator/paper_s2_centre_res.csv` is what
//! `OMSimulator --stopTime=0.02` wrote from the archive `cosim ssp` makes of
//! `scenario.toml` there (version and commands in its README). Its
//! trajectories must be cosim's to the 12 digits it prints.
//!
//! Needs the real FMUs: `cargo xtask fmu`.

mod common;

use common::{cosim, root, scratch, stderr};

/// Rows of a CSV as (header, rows of numbers); `", "` separators allowed.
fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.trim().trim_matches('"').to_string())
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn omsimulator_runs_the_archive_as_cosim_runs_it() {
    let dir = root().join("diagnose/tests/data/omsimulator");
    let (oh, orows) = table(&std::fs::read_to_string(dir.join("paper_s2_centre_res.csv")).unwrap());
    let out = scratch("omsimulator");
    let o = cosim(&[
        "run",
        dir.join("scenario.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (ch, crows) = table(&std::fs::read_to_string(out.join("paper-s2-centre.csv")).unwrap());
    // OMSimulator names a column MODEL.SYSTEM.COMPONENT.variable; cosim
    // `variable` for the plant's, `controller.variable` for the controller's.
    assert_eq!(oh[0], "time");
    let column = |c: &str| {
        let want = if c.contains('.') {
            format!("paper_s2_centre.rotor_amb.{c}")
        } else {
            format!("paper_s2_centre.rotor_amb.plant.{c}")
        };
        oh.iter()
            .position(|h| *h == want)
            .unwrap_or_else(|| panic!("no column {want} in OMSimulator's result: {oh:?}"))
    };
    let idx: Vec<usize> = ch[1..].iter().map(|c| column(c)).collect();
    assert_eq!(
        oh.len(),
        ch.len(),
        "the signal filter: the scenario's record"
    );
    // Each time after the first twice, before and after the exchange (the
    // last more often): the second row of each.
    let mut after: Vec<&Vec<f64>> = Vec::new();
    let mut k = 0;
    while k < orows.len() {
        let t = orows[k][0];
        let n = orows[k..].iter().take_while(|r| r[0] == t).count();
        assert!(
            n == 2 || (k == 0 && n == 1) || k + n == orows.len(),
            "t = {t} s written {n} times"
        );
        after.push(&orows[k + n.min(2) - 1]);
        k += n;
    }
    assert_eq!(after.len(), crows.len(), "one row per communication point");
    assert_eq!(crows.len(), 201);
    for (j, c) in ch.iter().enumerate().skip(1) {
        let scale = crows.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        assert!(scale > 0.0, "{c} moves");
        for (o_row, c_row) in after.iter().zip(&crows) {
            let (a, b) = (o_row[idx[j - 1]], c_row[j]);
            assert!(
                (o_row[0] - c_row[0]).abs() < 1e-12,
                "time {} vs {}",
                o_row[0],
                c_row[0]
            );
            // %.12g: half a unit of the 12th digit, and rounding of the
            // loop itself (1e-14 of the signal) where a value crosses zero.
            let tol = 5e-12 * b.abs() + 1e-14 * scale;
            assert!(
                (a - b).abs() <= tol,
                "{c} at t = {} s: OMSimulator {a:e}, cosim {b:e} (tolerance {tol:e})",
                c_row[0]
            );
        }
    }
}
