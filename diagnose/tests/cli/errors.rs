//! Bad rotor files and bad arguments: exit code 2, a message naming the
//! problem, never a panic.

use crate::util::{refused, rotor_file, rotor_with};

#[test]
fn bad_rotor_files_exit_2_naming_file_field_and_value() {
    use rotor_core::fault::ShaftFault;
    let fault = |start: f64, len: f64, xi_s: f64| ShaftFault {
        segment: None,
        position: None,
        start_m: Some(start),
        length_m: len,
        xi_s,
        xi_b: 0.7,
    };
    let cases: Vec<(String, Vec<&str>)> = vec![
        (rotor_with("negative-length", |s| s.shaft.length_m = -0.45), vec!["shaft.length_m", "-0.45"]),
        (rotor_with("disc-off-shaft", |s| s.discs[3].position_m = 0.5), vec!["discs[3].position_m", "0.5", "off the shaft"]),
        (rotor_with("xi-too-large", |s| s.fault = Some(fault(0.2, 0.02, 1.5))), vec!["fault.xi_s", "1.5"]),
        (rotor_with("xi-zero", |s| s.fault = Some(fault(0.2, 0.02, 0.0))), vec!["fault.xi_s", "0"]),
        (rotor_with("damage-outside", |s| s.fault = Some(fault(0.44, 0.02, 0.7))), vec!["fault.start_m", "0.44", "outside the shaft"]),
        (rotor_with("damage-on-disc", |s| s.fault = Some(fault(0.14, 0.02, 0.7))), vec!["fault.start_m", "0.14", "overlaps disc `d2`"]),
        // A controller with an unstable pole (7th roots of unity).
        (rotor_file("unstable-controller", "[controller]\nnumerator = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]\ndenominator = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n"), vec!["controller.denominator", "pole"]),
        // A stable controller that cannot stabilise the AMBs: (s + 1)^6, positive feedback.
        (rotor_file("destabilising-controller", "[controller]\nnumerator = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]\ndenominator = [1.0, 6.0, 15.0, 20.0, 15.0, 6.0]\n"), vec!["`controller`", "eigenvalue", "unstable"]),
        (rotor_file("unknown-key", "[shaft]\nlenght_m = 0.45\n"), vec!["lenght_m", "line 2"]),
    ];
    for (path, needles) in &cases {
        let mut n = needles.clone();
        n.push(path.as_str());
        for cmd in [
            &["modes", "--rotor", path.as_str()][..],
            &[
                "unbalance",
                "--speeds",
                "300:315:2",
                "--rotor",
                path.as_str(),
            ],
            &[
                "export",
                "--out",
                "/nonexistent-never-written",
                "--rotor",
                path.as_str(),
            ],
        ] {
            refused(cmd, &n);
        }
    }
    refused(
        &["modes", "--rotor", "/no/such/rotor.toml"],
        &["/no/such/rotor.toml"],
    );
}

#[test]
fn bad_arguments_exit_2() {
    for (args, needle) in [
        (&["campbell", "--speeds", "0:100"][..], "--speeds"),
        (&["campbell", "--speeds", "0:100:x"], "--speeds"),
        (&["campbell", "--speeds", "100:0:5"], "--speeds"),
        (&["campbell", "--speeds", "-5:10:3"], "--speeds"),
        (&["unbalance", "--speeds", "0:100:0"], "--speeds"),
        (&["modes", "--bearings", "linear:-1e6:0"], "--bearings"),
        (&["modes", "--bearings", "linear:1e6:-3"], "--bearings"),
        (&["modes", "--bearings", "linear:1e6"], "--bearings"),
        (&["modes", "--bearings", "magnetic"], "--bearings"),
        (&["modes", "--speed", "-1"], "--speed"),
        (&["modes", "--speed", "nan"], "--speed"),
        (&["modes", "--model", "tiny"], "--model"),
        (&["modes", "--plot", "/tmp/x.png"], "--plot"),
        (
            &["campbell", "--max-frequency-hz", "-3"],
            "--max-frequency-hz",
        ),
        (&["export"], "--out"),
        (
            &["export", "--out", "/tmp/x", "--format", "csv"],
            "--format",
        ),
        (&["no-such-command"], "no-such-command"),
    ] {
        refused(args, &[needle]);
    }
}
