//! `diagnose campbell`: critical speeds agree with the modes at that speed.

use crate::util::{json, mode_rows, rel};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

fn check_criticals(extra: &[&str]) -> Vec<f64> {
    let mut args = vec!["campbell", "--speeds", "0:400:41", "--json"];
    args.extend_from_slice(extra);
    let v = json(&args);
    let crit = v["critical_speeds"].as_array().expect("critical_speeds");
    assert!(
        !crit.is_empty(),
        "{extra:?}: a forward mode crosses 1X below 400 rad/s"
    );
    let mut speeds = Vec::new();
    for c in crit {
        let speed = c["speed_rad_s"].as_f64().unwrap();
        assert!(rel(c["frequency_hz"].as_f64().unwrap(), speed / TWO_PI) < 1e-12);
        assert_eq!(c["mode"]["whirl"], "forward", "{c}");
        assert!(
            rel(
                c["mode"]["damped_frequency_hz"].as_f64().unwrap() * TWO_PI,
                speed
            ) < 1e-9,
            "refined to 1X: {c}"
        );
        // `modes` at that speed has a forward rotor mode exactly at 1X.
        let s = format!("{speed}");
        let mut margs = vec!["modes", "--speed", &s, "--json"];
        margs.extend_from_slice(extra);
        let rows = mode_rows(&json(&margs));
        let best = rows
            .iter()
            .filter(|m| m.kind == "rotor" && m.whirl == "forward")
            .map(|m| rel(m.fd * TWO_PI, speed))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-8,
            "{extra:?}: modes at {speed} rad/s: nearest forward rotor mode off 1X by {best}"
        );
        speeds.push(speed);
    }
    // The grid point modes of the table are those of `modes` at that speed.
    let pt = &v["points"][10];
    let speed = pt["speed_rad_s"].as_f64().unwrap();
    let s = format!("{speed}");
    let mut margs = vec!["modes", "--speed", &s, "--json"];
    margs.extend_from_slice(extra);
    let rows: Vec<_> = mode_rows(&json(&margs))
        .into_iter()
        .filter(|m| m.kind == "rotor" && m.whirl != "none")
        .collect();
    for (i, m) in pt["modes"].as_array().unwrap().iter().enumerate() {
        assert!(
            rel(m["damped_frequency_hz"].as_f64().unwrap(), rows[i].fd) < 1e-9,
            "mode {i} at {speed} rad/s"
        );
    }
    speeds
}

#[test]
fn forward_critical_speeds_agree_with_the_modes_at_that_speed() {
    let amb = check_criticals(&[]);
    // The first bending mode of the default rotor on its AMBs meets 1X at
    // about 180 rad/s (29 Hz), well below the 315 rad/s running speed (the
    // pinned-pinned first bending mode is 29.8 Hz = 187 rad/s).
    assert!((amb[0] - 179.7).abs() < 1.0, "{amb:?}");
    let linear = check_criticals(&["--bearings", "linear:1e6:0"]);
    assert!(linear[0] > 150.0 && linear[0] < 200.0, "{linear:?}");
}

#[test]
fn running_speed_report_is_consistent() {
    let v = json(&["campbell", "--speeds", "0:400:21", "--json"]);
    let r = &v["running_speed"];
    assert_eq!(r["speed_rad_s"], 315.0);
    let fwd = r["first_bending_forward"]["damped_frequency_hz"]
        .as_f64()
        .unwrap();
    let bwd = r["first_bending_backward"]["damped_frequency_hz"]
        .as_f64()
        .unwrap();
    assert!(bwd < fwd);
    assert!(
        rel(
            r["forward_ratio_to_running"].as_f64().unwrap(),
            fwd * TWO_PI / 315.0
        ) < 1e-12
    );
    let crit = r["first_bending_critical_speed_rad_s"].as_f64().unwrap();
    assert!(
        rel(
            r["separation_margin"].as_f64().unwrap(),
            (crit - 315.0) / 315.0
        ) < 1e-12
    );
    // The human report says where the first bending mode lies.
    let out = crate::util::run(&["campbell", "--speeds", "0:400:21"]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(
        out.stdout.contains("First bending mode vs running speed"),
        "{}",
        out.stdout
    );
    assert!(out.stdout.contains("x running speed"), "{}", out.stdout);
}
