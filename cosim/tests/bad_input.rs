//! Bad input gives exit code 2 (3 for a diverging loop) and a message that
//! says what is wrong, never a panic.

mod common;

use std::path::Path;

fn run_file(dir: &Path, text: &str, extra: &[&str]) -> (i32, String) {
    let f = dir.join("s.toml");
    std::fs::write(&f, text).unwrap();
    let out_dir = dir.join("out");
    let mut args = vec![
        "run",
        f.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = common::cosim(&args);
    let err = common::stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    (o.status.code().unwrap_or(-1), err)
}

fn expect(name: &str, text: &str, code: i32, needles: &[&str]) {
    let dir = common::scratch(&format!("bad-{name}"));
    let (rc, err) = run_file(&dir, text, &[]);
    assert_eq!(rc, code, "{name}: {err}");
    for n in needles {
        assert!(err.contains(n), "{name}: no {n:?} in\n{err}");
    }
}

#[test]
fn unknown_names_are_listed_with_the_closest_valid_ones() {
    let text = common::with_fmus(2, "name = \"a\"\nrecord = [\"d1_y\", \"bearing_y9\"]\n[plant]\nfault_xi = 0.5\n[controller]\nsensor_gain = 1.0\n");
    expect(
        "names",
        &text,
        2,
        &[
            "unknown plant parameter \"fault_xi\" (closest valid names: fault_xi_b, fault_xi_s",
            "unknown controller parameter \"sensor_gain\" (closest valid names: sensor_gain_v_m",
            "\"bearing_y9\" (closest valid names: bearing_y1, bearing_y4",
        ],
    );
}

#[test]
fn unknown_keys_and_bad_values_are_refused() {
    expect(
        "key",
        "name = \"a\"\ndurations = 1.0\n",
        2,
        &["unknown field `durations`", "duration_s"],
    );
    expect(
        "toml",
        "name = \"a\"\nduration_s = \n",
        2,
        &["TOML parse error"],
    );
    expect(
        "steps",
        "name = \"a\"\nduration_s = 0.00015\n",
        2,
        &["not a whole number of steps"],
    );
    expect("name", "name = \"a b\"\n", 2, &["must be letters, digits"]);
    let range = common::with_fmus(
        2,
        "name = \"a\"\n[plant]\nfault_xi_s = 1.5\nfault_segment = 1.5\n",
    );
    expect(
        "range",
        &range,
        2,
        &[
            "fault_xi_s: 1.5 is above its maximum 1",
            "fault_segment: 1.5 is not a valid Integer",
        ],
    );
    let output = common::with_fmus(2, "name = \"a\"\n[plant]\nd1_y = 1.0\n");
    expect(
        "causality",
        &output,
        2,
        &["\"d1_y\" is an output, not a parameter"],
    );
}

#[test]
fn missing_corrupt_and_wrong_version_fmus() {
    expect(
        "missing",
        "name = \"a\"\nplant_fmu = \"/no/such/RotorAmb.fmu\"\n",
        2,
        &[
            "plant FMU /no/such/RotorAmb.fmu: cannot open",
            "cargo xtask fmu",
        ],
    );
    let dir = common::scratch("bad-corrupt");
    std::fs::write(dir.join("broken.fmu"), b"not a zip").unwrap();
    let (rc, err) = run_file(&dir, "name = \"a\"\nplant_fmu = \"broken.fmu\"\n", &[]);
    assert_eq!(rc, 2, "{err}");
    assert!(
        err.contains("broken.fmu: not a valid FMU (zip archive)"),
        "{err}"
    );
    let fmi3 = common::fmu(3, "RotorAmb");
    expect(
        "version",
        &format!(
            "name = \"a\"\nfmi_version = 2\nplant_fmu = {:?}\n",
            fmi3.display().to_string()
        ),
        2,
        &["is FMI 3.0 but the scenario asks for fmi_version = 2"],
    );
    expect(
        "fmi4",
        "name = \"a\"\nfmi_version = 4\n",
        2,
        &["fmi_version = 4: must be 2 or 3"],
    );
}

#[test]
fn a_configuration_the_fmu_refuses_is_bad_input() {
    let text = common::with_fmus(3, "name = \"a\"\nduration_s = 0.01\n[plant]\nfault_segment = 1\nfault_position = 1\nshaft_elements_s1 = 1\n");
    expect(
        "refused",
        &text,
        2,
        &[
            "plant: fmi3ExitInitializationMode returned Error",
            "shaft_elements_s1",
        ],
    );
}

#[test]
fn a_diverging_loop_stops_with_exit_code_3() {
    // The amplifier gain with the wrong sign turns the negative-stiffness AMBs loose.
    let text = common::with_fmus(2, "name = \"a\"\nduration_s = 1.0\nformat = \"csv\"\n[controller]\namplifier_gain_a_v = 0.25\n");
    expect("diverge", &text, 3, &["the loop diverges", "abort_above"]);
    let side =
        std::fs::read_to_string(common::root().join("target/cosim-tests/bad-diverge/out/a.json"))
            .unwrap();
    assert!(
        side.contains("\"complete\": false") && side.contains("the loop diverges"),
        "{side}"
    );
}

#[test]
fn command_line_errors() {
    let dir = common::scratch("bad-cli");
    let (rc, err) = run_file(&dir, "name = \"abc\"\n", &["--shard", "0/3"]);
    assert_eq!(rc, 2, "{err}");
    assert!(err.contains("expected K/N with 1 <= K <= N"), "{err}");
    let (rc, err) = run_file(&dir, "name = \"abc\"\n", &["--only", "abd"]);
    assert_eq!(rc, 2, "{err}");
    assert!(
        err.contains("unknown scenario (--only) \"abd\" (closest valid names: abc)"),
        "{err}"
    );
    let o = common::cosim(&["run", "/no/such.toml", "--out", "/tmp"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(common::stderr(&o).contains("/no/such.toml: cannot read"));
    let o = common::cosim(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

/// A copy of `src` with each entry passed through `edit` (None drops it).
fn rewrite_fmu(src: &Path, dst: &Path, edit: impl Fn(&str, Vec<u8>) -> Option<Vec<u8>>) {
    use std::io::{Read, Write};
    let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(dst).unwrap());
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let name = f.name().unwrap().to_string();
        if f.is_dir() {
            zout.add_directory(name, opts).unwrap();
            continue;
        }
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        if let Some(b) = edit(&name, bytes) {
            zout.start_file(name, opts).unwrap();
            zout.write_all(&b).unwrap();
        }
    }
    zout.finish().unwrap();
}

#[test]
fn a_truncated_fmu_binary_is_refused_before_dlopen() {
    let dir = common::scratch("bad-truncated");
    let so = "binaries/linux64/RotorAmb.so";
    rewrite_fmu(
        &common::fmu(2, "RotorAmb"),
        &dir.join("RotorAmb.fmu"),
        |name, mut b| {
            if name == so {
                b.truncate(100_000);
            }
            Some(b)
        },
    );
    // run_file gives -1 when a signal (SIGBUS in dlopen) ended the process.
    let (rc, err) = run_file(
        &dir,
        "name = \"a\"\nduration_s = 0.01\nplant_fmu = \"RotorAmb.fmu\"\n",
        &[],
    );
    assert_eq!(rc, 2, "{err}");
    let want = format!("RotorAmb.fmu: {so} is truncated: segment ");
    assert!(
        err.contains(&want) && err.contains("file has 100000 bytes"),
        "{err}"
    );
    assert!(
        !dir.join("out").join("a.json").exists(),
        "refused before anything ran"
    );
}

#[test]
fn an_fmu_without_model_description_is_refused() {
    let dir = common::scratch("bad-no-md");
    rewrite_fmu(
        &common::fmu(2, "AmbController"),
        &dir.join("C.fmu"),
        |name, b| (name != "modelDescription.xml").then_some(b),
    );
    let (rc, err) = run_file(&dir, "name = \"a\"\ncontroller_fmu = \"C.fmu\"\n", &[]);
    assert_eq!(rc, 2, "{err}");
    assert!(
        err.contains("controller FMU") && err.contains("C.fmu: has no modelDescription.xml"),
        "{err}"
    );
}

#[test]
fn swapped_fmus_are_refused_before_simulating() {
    let (p, c) = (common::fmu(2, "RotorAmb"), common::fmu(2, "AmbController"));
    let text = format!(
        "name = \"a\"\nduration_s = 0.01\nplant_fmu = {:?}\ncontroller_fmu = {:?}\n",
        c.display().to_string(),
        p.display().to_string()
    );
    expect(
        "swapped",
        &text,
        2,
        &[
            "plant_fmu and controller_fmu look swapped",
            "plant_fmu",
            "is model AmbController",
            "is model RotorAmb",
        ],
    );
    assert!(
        !common::root()
            .join("target/cosim-tests/bad-swapped/out/a.json")
            .exists(),
        "nothing ran"
    );
}

#[test]
fn inputs_left_open_are_named() {
    // Only the sensor half of the loop: the plant's current inputs are fed by nothing.
    let conns: Vec<String> = ["y1", "y4", "z1", "z4"]
        .iter()
        .map(|a| format!("\"plant.bearing_{a} -> controller.bearing_{a}\""))
        .collect();
    let half = format!(
        "name = \"a\"\nduration_s = 0.01\nconnections = [{}]\n",
        conns.join(", ")
    );
    expect("open", &common::with_fmus(2, &half), 2, &["4 inputs are neither connected nor set by the scenario: plant.current_y1, plant.current_y4, plant.current_z1, plant.current_z4"]);
    let none = common::with_fmus(3, "name = \"a\"\nconnections = []\n");
    expect(
        "open-all",
        &none,
        2,
        &[
            "8 inputs are neither connected nor set",
            "controller.bearing_z4",
        ],
    );
    // Holding the open inputs at a value is a legitimate open-loop run...
    let held = format!("{half}format = \"csv\"\nrecord = [\"plant.current_y1\", \"current_y1\"]\n[plant]\ncurrent_y1 = 0.5\ncurrent_y4 = 0.0\ncurrent_z1 = 0.0\ncurrent_z4 = 0.0\n");
    let dir = common::scratch("bad-held");
    let (rc, err) = run_file(&dir, &common::with_fmus(2, &held), &[]);
    assert_eq!(rc, 0, "{err}");
    let (h, rows) = common::read_csv(&dir.join("out/a.csv"));
    assert_eq!(h, ["plant.current_y1", "current_y1"]);
    assert!(
        rows.iter().all(|r| r[1] == 0.5),
        "the held input keeps its value"
    );
    assert!(
        rows.last().unwrap()[2] != 0.0,
        "the controller still reacts to the plant"
    );
    // ...but a connected input cannot also be held.
    let both = common::with_fmus(2, "name = \"a\"\n[plant]\ncurrent_y1 = 0.5\n");
    expect(
        "held-connected",
        &both,
        2,
        &["plant input current_y1 is connected, so [plant] cannot also set it"],
    );
}

/// The output-error exit code, which no other test produces.
#[test]
fn output_errors_have_their_exit_code() {
    let dir = common::scratch("bad-out");
    let f = dir.join("s.toml");
    std::fs::write(
        &f,
        common::with_fmus(2, "name = \"a\"\nduration_s = 0.01\n"),
    )
    .unwrap();
    let o = common::cosim(&["run", f.to_str().unwrap(), "--out", "/proc/nope"]);
    assert_eq!(o.status.code(), Some(4), "{}", common::stderr(&o));
    assert!(
        common::stderr(&o).contains("--out /proc/nope: "),
        "{}",
        common::stderr(&o)
    );
}

/// `cosim list | head`: a reader that closed its end is not an internal error.
#[cfg(unix)]
#[test]
fn list_into_a_closed_pipe_is_not_an_error() {
    use std::os::fd::{FromRawFd, OwnedFd};
    let mut fds = [0; 2];
    // SAFETY: a fresh pipe; the read end is closed at once, the write end owned by `w`.
    let w = unsafe {
        assert_eq!(libc::pipe(fds.as_mut_ptr()), 0);
        libc::close(fds[0]);
        OwnedFd::from_raw_fd(fds[1])
    };
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["list", "scenarios/paper.toml"])
        .current_dir(common::root())
        .stdout(w)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    assert!(common::stderr(&o).is_empty(), "{}", common::stderr(&o));
}

#[test]
fn ssp_of_a_named_scenario_needs_its_campaign() {
    let dir = common::scratch("bad-ssp");
    let ssp = dir.join("s1.ssp");
    let o = common::cosim(&[
        "ssp",
        "--out",
        ssp.to_str().unwrap(),
        "--scenario",
        "paper-s1-centre",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", common::stderr(&o));
    assert!(common::stderr(&o).contains("--scenario paper-s1-centre: without --campaign there is only the built-in scenario \"default\"; pass the file that defines paper-s1-centre, e.g. --campaign scenarios/paper.toml"), "{}", common::stderr(&o));
    let o = common::cosim(&[
        "ssp",
        "--out",
        ssp.to_str().unwrap(),
        "--scenario",
        "paper-s1-centre",
        "--campaign",
        "scenarios/paper.toml",
    ]);
    assert!(
        o.status.success() && ssp.is_file(),
        "{}",
        common::stderr(&o)
    );
}

/// A rebuilt FMU keeps its GUID when only its code changed, so resuming
/// compares the archives' bytes: outputs of another build are redone.
#[test]
fn complete_cases_of_another_fmu_build_are_rerun() {
    let dir = common::scratch("stale-fmu");
    let src = common::fmu(2, "RotorAmb");
    let plant = dir.join("P.fmu");
    rewrite_fmu(&src, &plant, |_, b| Some(b));
    let text = "name = \"a\"\nduration_s = 0.01\nplant_fmu = \"P.fmu\"\n";
    let (rc, err) = run_file(&dir, text, &[]);
    assert_eq!(rc, 0, "{err}");
    let (rc, err) = run_file(&dir, text, &[]);
    assert_eq!(rc, 0, "{err}");
    assert!(
        err.contains("skip a: complete outputs exist"),
        "same build: skipped\n{err}"
    );
    // the same interface (GUID), other bytes: a comment after the root element
    rewrite_fmu(&src, &plant, |name, mut b| {
        if name == "modelDescription.xml" {
            b.extend_from_slice(b"\n<!-- rebuilt -->\n");
        }
        Some(b)
    });
    let (rc, err) = run_file(&dir, text, &[]);
    assert_eq!(rc, 0, "{err}");
    assert!(
        err.contains("rerun a: its outputs were made with another plant FMU build")
            && !err.contains("skip a"),
        "{err}"
    );
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/a.json")).unwrap()).unwrap();
    let digest = side
        .pointer("/fmus/plant/archive_fnv1a64")
        .and_then(|v| v.as_str())
        .unwrap()
        .to_string();
    assert_eq!(digest.len(), 16, "{side}");
    let (rc, err) = run_file(&dir, text, &[]);
    assert!(
        rc == 0 && err.contains("skip a: complete outputs exist"),
        "the new build's outputs are kept\n{err}"
    );
}

#[test]
fn a_test_signal_that_does_not_fit_the_run_is_refused() {
    let case = |head: &str, exc: &str| {
        common::with_fmus(
            2,
            &format!("name = \"x\"\n{head}excitation = {{ axis = \"y1\", kind = \"multisine\", {exc} }}\n"),
        )
    };
    let ok = "amplitude_a = 0.05, band_hz = [10.0, 500.0]";
    expect(
        "exc-saturates",
        &case(
            "duration_s = 3.0\n",
            "amplitude_a = 0.5, band_hz = [10.0, 500.0]",
        ),
        2,
        &[
            "`excitation_amplitude_a` = 0.5 A",
            "saturate",
            "current_limit_a = 0.307 A",
        ],
    );
    expect(
        "exc-periods",
        &case("duration_s = 5.0\n", &format!("{ok}, periods = 10")),
        2,
        &[
            "excitation.periods = 10",
            "need duration_s >= 11 s",
            "duration_s = 5 s",
        ],
    );
    expect(
        "exc-whole",
        &case("duration_s = 1.0\n", &format!("{ok}, period_s = 0.10005")),
        2,
        &["excitation.period_s = 0.10005 s is not a whole number"],
    );
    expect(
        "exc-nyquist",
        &case(
            "duration_s = 3.0\ndecimation = 4\n",
            "amplitude_a = 0.05, band_hz = [10.0, 1500.0]",
        ),
        2,
        &["upper edge 1500 Hz", "Nyquist frequency 1250 Hz"],
    );
    expect(
        "exc-short",
        &case("duration_s = 2.0\n", ok),
        2,
        &["must hold 1 settling and at least two averaged periods"],
    );
    expect(
        "exc-axis",
        &common::with_fmus(
            2,
            "name = \"x\"\nexcitation = { axis = \"x1\", kind = \"multisine\", amplitude_a = 0.05, band_hz = [10.0, 500.0] }\n",
        ),
        2,
        &["excitation.axis = \"x1\": must be one of y1, y4, z1, z4"],
    );
    for (name, axes, why) in [
        (
            "exc-axes-twice",
            "axes = [\"y1\", \"y1\"]",
            "excitation.axes names \"y1\" twice",
        ),
        (
            "exc-axes-both",
            "axis = \"y1\", axes = [\"y4\"]",
            "sets both axis and axes",
        ),
        ("exc-axes-none", "axes = []", "excitation.axes = []"),
        (
            "exc-axes-bad",
            "axes = [\"y1\", \"q2\"]",
            "excitation.axes = \"q2\"",
        ),
    ] {
        expect(
            name,
            &common::with_fmus(
                2,
                &format!("name = \"x\"\nexcitation = {{ {axes}, kind = \"multisine\", amplitude_a = 0.05, band_hz = [10.0, 500.0] }}\n"),
            ),
            2,
            &[why],
        );
    }
    expect(
        "exc-axes-prbs",
        &common::with_fmus(
            2,
            "name = \"x\"\nexcitation = { axes = [\"y1\", \"z1\"], kind = \"prbs\", amplitude_a = 0.05, band_hz = [10.0, 500.0] }\n",
        ),
        2,
        &["excitation_axes", "need a multisine"],
    );
    expect(
        "exc-twice",
        &format!(
            "{}[controller]\nexcitation_kind = 1\n",
            case("duration_s = 3.0\n", ok)
        ),
        2,
        &["[controller] excitation_kind and an excitation table both set the test signal"],
    );
    expect(
        "exc-kind",
        &common::with_fmus(
            2,
            "name = \"x\"\nexcitation = { axis = \"y1\", kind = \"chirp\", amplitude_a = 0.05, band_hz = [10.0, 500.0] }\n",
        ),
        2,
        &["chirp", "multisine"],
    );
}
