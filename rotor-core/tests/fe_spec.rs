//! The rotor file: the shipped default, round trips, and every kind of bad
//! input refused with the dotted field and its value.

use rotor_core::fault::{FaultPosition, ShaftFault};
use rotor_core::spec::{RotorSpec, Segment};
use rotor_core::RotorError;

fn default_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../rotors/default.toml")
}

fn default_text() -> String {
    std::fs::read_to_string(default_path()).unwrap()
}

#[test]
fn shipped_default_is_the_default() {
    let spec = RotorSpec::from_file(default_path()).unwrap();
    assert_eq!(spec, RotorSpec::default());
    assert_eq!(spec.shaft.elements_per_segment, [1, 3, 1]);
    assert_eq!(spec.operation.speed_rad_s, 315.0);
    // Km solved from Table 2: 4 Km ib / g^2 = 8 N/A exactly.
    assert_eq!(spec.amb.current_stiffness(), 8.0);
    assert_eq!(spec.controller.numerator, None);
    assert!(spec.fault.is_none());
}

#[test]
fn round_trip_and_partial_files() {
    let mut spec = RotorSpec {
        fault: Some(ShaftFault {
            segment: Some(Segment::S3),
            position: Some(FaultPosition::NearRight),
            start_m: None,
            length_m: 0.02,
            xi_s: 0.7,
            xi_b: 0.7,
        }),
        ..Default::default()
    };
    spec.shaft.elements_per_segment = [1, 1, 3];
    spec.controller.numerator = Some([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    let text = spec.to_toml_string();
    assert_eq!(RotorSpec::from_toml_str(&text, "mem").unwrap(), spec);
    // A file may give only what differs from the default.
    let partial = "[operation]\nspeed_rad_s = 200.0\n[fault]\nsegment = \"s2\"\nposition = \"center\"\nlength_m = 0.02\nxi_s = 0.7\nxi_b = 0.7\n";
    let p = RotorSpec::from_toml_str(partial, "partial.toml").unwrap();
    assert_eq!(p.operation.speed_rad_s, 200.0);
    assert_eq!(p.fault.unwrap().position, Some(FaultPosition::Centre));
    assert_eq!(p.shaft, RotorSpec::default().shaft);
    // Section as A and I (Table 1).
    let ai = "[shaft.section]\narea_m2 = 1.57e-5\nsecond_moment_m4 = 5.10e-11\n";
    assert_eq!(
        RotorSpec::from_toml_str(ai, "ai.toml")
            .unwrap()
            .shaft
            .section
            .area_m2,
        Some(1.57e-5)
    );
}

fn file_error(text: &str) -> String {
    match RotorSpec::from_toml_str(text, "bad.toml") {
        Err(RotorError::File { path, message }) => {
            assert_eq!(path, "bad.toml");
            message
        }
        other => panic!("expected a File error, got {other:?}"),
    }
}

#[test]
fn syntax_and_schema_errors_carry_the_line() {
    let text = default_text().replacen("length_m = 0.45", "length_m = = 0.45", 1);
    let line = text.lines().position(|l| l.contains("= = 0.45")).unwrap() + 1;
    assert!(
        file_error(&text).starts_with(&format!("line {line},")),
        "{}",
        file_error(&text)
    );
    let text = default_text().replacen(
        "poisson_ratio = 0.3",
        "poisson_ratio = 0.3\nlenght_m = 1.0",
        1,
    );
    let line = text
        .lines()
        .position(|l| l.starts_with("lenght_m"))
        .unwrap()
        + 1;
    let msg = file_error(&text);
    assert!(
        msg.starts_with(&format!("line {line},")) && msg.contains("lenght_m"),
        "{msg}"
    );
    let msg = file_error("[fault]\nsegment = \"s2\"\nposition = \"middle\"\nlength_m = 0.02\nxi_s = 0.7\nxi_b = 0.7\n");
    assert!(
        msg.starts_with("line 3,") && msg.contains("middle"),
        "{msg}"
    );
    let msg = file_error("[fault]\nsegment = \"s2\"\nposition = \"centre\"\n");
    assert!(msg.contains("length_m"), "{msg}");
    match RotorSpec::from_file("/nonexistent/rotor.toml") {
        Err(RotorError::File { path, .. }) => assert_eq!(path, "/nonexistent/rotor.toml"),
        other => panic!("{other:?}"),
    }
}

fn expect_invalid(spec: &RotorSpec, field: &str, value: &str) {
    match spec.validate() {
        Err(RotorError::InvalidParameter {
            field: f,
            value: v,
            reason,
        }) => {
            assert_eq!((f.as_str(), v.as_str()), (field, value), "reason: {reason}");
        }
        other => panic!("expected InvalidParameter for {field}, got {other:?}"),
    }
}

fn with(f: impl FnOnce(&mut RotorSpec)) -> RotorSpec {
    let mut s = RotorSpec::default();
    f(&mut s);
    s
}

fn fault_at(start_m: f64, length_m: f64) -> Option<ShaftFault> {
    Some(ShaftFault {
        segment: None,
        position: None,
        start_m: Some(start_m),
        length_m,
        xi_s: 0.7,
        xi_b: 0.7,
    })
}

#[test]
fn bad_inputs_name_field_and_value() {
    expect_invalid(&with(|s| s.shaft.length_m = 0.0), "shaft.length_m", "0");
    expect_invalid(
        &with(|s| s.shaft.length_m = -0.45),
        "shaft.length_m",
        "-0.45",
    );
    expect_invalid(
        &with(|s| s.shaft.youngs_modulus_pa = f64::NAN),
        "shaft.youngs_modulus_pa",
        "NaN",
    );
    expect_invalid(
        &with(|s| s.shaft.density_kg_m3 = f64::INFINITY),
        "shaft.density_kg_m3",
        "inf",
    );
    expect_invalid(
        &with(|s| s.shaft.poisson_ratio = 0.6),
        "shaft.poisson_ratio",
        "0.6",
    );
    expect_invalid(
        &with(|s| s.shaft.shear_coefficient = Some(0.0)),
        "shaft.shear_coefficient",
        "0",
    );
    expect_invalid(
        &with(|s| s.shaft.elements_per_segment[1] = 0),
        "shaft.elements_per_segment[1]",
        "0",
    );
    expect_invalid(
        &with(|s| s.shaft.section.inner_diameter_m = Some(0.006)),
        "shaft.section.inner_diameter_m",
        "0.006",
    );
    expect_invalid(
        &with(|s| s.shaft.section.inner_diameter_m = Some(0.007)),
        "shaft.section.inner_diameter_m",
        "0.007",
    );
    expect_invalid(
        &with(|s| s.shaft.section.outer_diameter_m = Some(-0.006)),
        "shaft.section.outer_diameter_m",
        "-0.006",
    );
    expect_invalid(
        &with(|s| s.shaft.section.area_m2 = Some(1.57e-5)),
        "shaft.section",
        "(diameters and area/moment)",
    );
    expect_invalid(
        &with(|s| {
            s.shaft.section = Default::default();
            s.shaft.section.area_m2 = Some(1.57e-5);
        }),
        "shaft.section.second_moment_m4",
        "(missing)",
    );
    // Discs.
    expect_invalid(
        &with(|s| s.discs[3].position_m = 0.5),
        "discs[3].position_m",
        "0.5",
    );
    expect_invalid(
        &with(|s| s.discs[0].position_m = -0.01),
        "discs[0].position_m",
        "-0.01",
    );
    expect_invalid(
        &with(|s| s.discs[2].position_m = 0.1),
        "discs[2].position_m",
        "0.1",
    );
    expect_invalid(
        &with(|s| s.discs[2].position_m = 0.15),
        "discs[2].position_m",
        "0.15",
    );
    expect_invalid(
        &with(|s| s.discs[1].mass_kg = -0.088),
        "discs[1].mass_kg",
        "-0.088",
    );
    expect_invalid(
        &with(|s| s.discs[2].diametral_inertia_kg_m2 = -1e-5),
        "discs[2].diametral_inertia_kg_m2",
        "-0.00001",
    );
    expect_invalid(
        &with(|s| s.discs[3].polar_inertia_kg_m2 = f64::NAN),
        "discs[3].polar_inertia_kg_m2",
        "NaN",
    );
    expect_invalid(&with(|s| s.discs.truncate(3)), "discs", "3");
    // Damping and run.
    expect_invalid(
        &with(|s| s.damping.disc_viscous_n_s_m = -0.5),
        "damping.disc_viscous_n_s_m",
        "-0.5",
    );
    expect_invalid(
        &with(|s| s.damping.stiffness_proportional_s = f64::NAN),
        "damping.stiffness_proportional_s",
        "NaN",
    );
    expect_invalid(
        &with(|s| s.noise.intensity_n2_s = -1.0),
        "noise.intensity_n2_s",
        "-1",
    );
    expect_invalid(
        &with(|s| s.operation.speed_rad_s = f64::INFINITY),
        "operation.speed_rad_s",
        "inf",
    );
    // Fault.
    let paper = |s: &mut RotorSpec| {
        s.fault = rotor_core::spec::PaperCase::all()[4]
            .apply(&RotorSpec::default())
            .fault
    };
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().xi_s = 0.0
        }),
        "fault.xi_s",
        "0",
    );
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().xi_s = 1.2
        }),
        "fault.xi_s",
        "1.2",
    );
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().xi_b = -0.3
        }),
        "fault.xi_b",
        "-0.3",
    );
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().length_m = 0.0
        }),
        "fault.length_m",
        "0",
    );
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().length_m = -0.02
        }),
        "fault.length_m",
        "-0.02",
    );
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().length_m = 0.15
        }),
        "fault.length_m",
        "0.15",
    );
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().position = None
        }),
        "fault.position",
        "(missing)",
    );
    expect_invalid(
        &with(|s| {
            paper(s);
            s.fault.as_mut().unwrap().start_m = Some(0.2)
        }),
        "fault.start_m",
        "0.2",
    );
    expect_invalid(
        &with(|s| s.fault = fault_at(0.44, 0.02)),
        "fault.start_m",
        "0.44",
    );
    expect_invalid(
        &with(|s| s.fault = fault_at(-0.01, 0.02)),
        "fault.start_m",
        "-0.01",
    );
    expect_invalid(
        &with(|s| s.fault = fault_at(0.14, 0.02)),
        "fault.start_m",
        "0.14",
    );
    expect_invalid(
        &with(|s| s.fault = fault_at(f64::NAN, 0.02)),
        "fault.start_m",
        "NaN",
    );
    // A fault in s1 needs room: the default [1, 3, 1] has one element there.
    expect_invalid(
        &with(|s| {
            s.fault = Some(ShaftFault {
                segment: Some(Segment::S1),
                position: Some(FaultPosition::Centre),
                start_m: None,
                length_m: 0.02,
                xi_s: 0.7,
                xi_b: 0.7,
            })
        }),
        "shaft.elements_per_segment[0]",
        "1",
    );
    // Near-left needs 2 (one healthy part), centre 3.
    let near_left = |n: usize| {
        with(|s| {
            s.shaft.elements_per_segment[0] = n;
            s.fault = Some(ShaftFault {
                segment: Some(Segment::S1),
                position: Some(FaultPosition::NearLeft),
                start_m: None,
                length_m: 0.02,
                xi_s: 0.7,
                xi_b: 0.7,
            });
        })
    };
    assert!(near_left(2).validate().is_ok());
    expect_invalid(&near_left(1), "shaft.elements_per_segment[0]", "1");
    // The same through the file path: field and value in the message.
    let text = default_text().replacen("position_m = 0.30", "position_m = 0.50", 1);
    match RotorSpec::from_toml_str(&text, "x.toml") {
        Err(e @ RotorError::InvalidParameter { .. }) => {
            assert!(e.to_string().contains("`discs[2].position_m` = 0.5"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    assert!(RotorSpec::default().validate().is_ok());
}
