//! Tests of the plant FMU through its C entry points, and of the two FMUs
//! co-simulated against `rotor_core::stepper::SampledLoop`.

use std::ffi::CString;
use std::ptr::{null, null_mut};

use fmi_export::sys::fmi2::*;
use fmi_export::{FmiVersion, FmuModel, Value};
use rotor_core::stepper::Ordering;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};

use super::fmi2_exports as f2;
use super::{vr, RotorAmb, PARAMS};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERR: fmi2Status = fmi2Status_fmi2Error;

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

fn vr_of(name: &str) -> u32 {
    RotorAmb::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

#[test]
fn model_descriptions_match_the_committed_files() {
    for (v, dir) in [(FmiVersion::Fmi2, "fmi2"), (FmiVersion::Fmi3, "fmi3")] {
        let xml = fmi_export::xml::model_description::<RotorAmb>(v);
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../modelDescription/{dir}/RotorAmb.xml"));
        if let Err(e) = fmi_export::check_generated(&path, &xml, "cargo xtask model-description") {
            panic!("{e}");
        }
    }
}

#[test]
fn table_is_valid_and_km_matches_table_2() {
    assert!(fmi_export::variable::validate_table(RotorAmb::variables()).is_empty());
    let m = RotorAmb::new(&fmi_export::Logger::silent());
    let (kz, ki) = m.km();
    assert!((ki - 8.0).abs() < 0.01, "{ki}");
    assert!((kz - 2450.0).abs() < 10.0, "{kz}");
}

#[test]
fn value_references_of_released_variables_never_move() {
    // Every variable of the released FMU, by value reference. Masters,
    // SSP parameter sets and recorded sidecars address variables by these
    // numbers: new variables are appended, none of these moves (a literal
    // list on purpose: regenerating the model description cannot update it).
    let released: &[(u32, &str)] = &[
        (0, "time"),
        (1, "shaft_length_m"),
        (2, "shaft_youngs_modulus_pa"),
        (3, "shaft_poisson_ratio"),
        (4, "shaft_density_kg_m3"),
        (5, "shaft_shear_coefficient"),
        (6, "shaft_outer_diameter_m"),
        (7, "shaft_inner_diameter_m"),
        (8, "shaft_area_m2"),
        (9, "shaft_second_moment_m4"),
        (10, "shaft_elements_s1"),
        (11, "shaft_elements_s2"),
        (12, "shaft_elements_s3"),
        (13, "shaft_elements_per_overhang"),
        (14, "d1_position_m"),
        (15, "d1_mass_kg"),
        (16, "d1_diametral_inertia_kg_m2"),
        (17, "d1_polar_inertia_kg_m2"),
        (18, "d2_position_m"),
        (19, "d2_mass_kg"),
        (20, "d2_diametral_inertia_kg_m2"),
        (21, "d2_polar_inertia_kg_m2"),
        (22, "d3_position_m"),
        (23, "d3_mass_kg"),
        (24, "d3_diametral_inertia_kg_m2"),
        (25, "d3_polar_inertia_kg_m2"),
        (26, "d4_position_m"),
        (27, "d4_mass_kg"),
        (28, "d4_diametral_inertia_kg_m2"),
        (29, "d4_polar_inertia_kg_m2"),
        (30, "damping_disc_viscous_n_s_m"),
        (31, "damping_stiffness_proportional_s"),
        (32, "fault_segment"),
        (33, "fault_position"),
        (34, "fault_start_m"),
        (35, "fault_length_m"),
        (36, "fault_xi_s"),
        (37, "fault_xi_b"),
        (38, "amb_force_constant_n_m2_a2"),
        (39, "amb_bias_current_a"),
        (40, "amb_air_gap_m"),
        (41, "speed_rad_s"),
        (42, "d1_mass_eccentricity_kg_m"),
        (43, "d1_unbalance_phase_rad"),
        (44, "d2_mass_eccentricity_kg_m"),
        (45, "d2_unbalance_phase_rad"),
        (46, "d3_mass_eccentricity_kg_m"),
        (47, "d3_unbalance_phase_rad"),
        (48, "d4_mass_eccentricity_kg_m"),
        (49, "d4_unbalance_phase_rad"),
        (50, "noise_intensity_n2_s"),
        (51, "noise_seed"),
        (52, "sensor_noise_m2_s"),
        (53, "plant_model"),
        (54, "amb_fault_axis"),
        (55, "amb_fault_force_factor"),
        (56, "amb_fault_sensor_gain"),
        (57, "amb_fault_sensor_offset_m"),
        (58, "disc_noise_m2_s"),
        (59, "disc_velocity_noise_m2_per_s"),
        (100, "current_y1"),
        (101, "current_y4"),
        (102, "current_z1"),
        (103, "current_z4"),
        (200, "d1_y"),
        (201, "d1_z"),
        (202, "d1_vy"),
        (203, "d1_vz"),
        (204, "d2_y"),
        (205, "d2_z"),
        (206, "d2_vy"),
        (207, "d2_vz"),
        (208, "d3_y"),
        (209, "d3_z"),
        (210, "d3_vy"),
        (211, "d3_vz"),
        (212, "d4_y"),
        (213, "d4_z"),
        (214, "d4_vy"),
        (215, "d4_vz"),
        (220, "bearing_y1"),
        (221, "bearing_y4"),
        (222, "bearing_z1"),
        (223, "bearing_z4"),
        (230, "shaft_speed"),
        (240, "amb_km_z_n_m"),
        (241, "amb_km_i_n_a"),
    ];
    let moved = fmi_export::variable::moved_variables(RotorAmb::variables(), released);
    assert!(moved.is_empty(), "{moved:#?}");
}

#[test]
fn defaults_are_the_default_rotor_file() {
    // Setting every parameter to its table start value gives RotorSpec::default().
    let mut m = RotorAmb::new(&fmi_export::Logger::silent());
    for v in RotorAmb::variables() {
        if let (fmi_export::Causality::Parameter, Some(s)) = (v.causality, v.start) {
            m.set_param(v.vr, s).unwrap();
        }
    }
    assert_eq!(m.params.rotor_spec().unwrap(), RotorSpec::default());
    // Every parameter maps onto a distinct field.
    let mut fields: Vec<&str> = PARAMS.iter().map(|p| p.field.as_str()).collect();
    fields.sort();
    fields.dedup();
    assert_eq!(fields.len(), PARAMS.len());
}

struct Fmu(fmi2Component);

fn instantiate(
    token: &str,
    inst: unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component,
) -> fmi2Component {
    let cb = callbacks();
    let name = CString::new("x").unwrap();
    let token = CString::new(token).unwrap();
    let c = unsafe {
        inst(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            token.as_ptr(),
            null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

impl Fmu {
    fn plant() -> Fmu {
        Fmu(instantiate(
            &fmi_export::instantiation_token::<RotorAmb>(),
            f2::fmi2Instantiate,
        ))
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { f2::fmi2FreeInstance(self.0) }
    }
}

#[test]
fn invalid_parameters_are_reported_by_their_fmu_name() {
    let f = Fmu::plant();
    unsafe {
        let r = vr_of("d3_position_m");
        assert_eq!(f2::fmi2SetReal(f.0, &r, 1, &0.1), OK); // before d2 = 0.15
        assert_eq!(f2::fmi2EnterInitializationMode(f.0), OK);
        assert_eq!(f2::fmi2ExitInitializationMode(f.0), ERR);
    }
    let mut m = RotorAmb::new(&fmi_export::Logger::silent());
    m.set_param(vr_of("d3_position_m"), Value::F64(0.1))
        .unwrap();
    let e = RotorAmb::build(&m.params).err().unwrap();
    assert!(e.message().contains("`d3_position_m` = 0.1"), "{e}");
    let mut m = RotorAmb::new(&fmi_export::Logger::silent());
    m.set_param(vr_of("fault_segment"), Value::I32(2)).unwrap();
    m.set_param(vr_of("fault_length_m"), Value::F64(0.0))
        .unwrap();
    let e = RotorAmb::build(&m.params).err().unwrap();
    assert!(e.message().contains("`fault_length_m` = 0"), "{e}");
}

/// Both FMUs through their FMI 2 entry points, Gauss-Seidel as
/// `SampledLoop` does it: bit-identical to the core's loop.
#[test]
fn cosimulation_of_both_fmus_equals_the_sampled_loop() {
    use fmu_controller::fmi2_exports as c2;
    let plant = Fmu::plant();
    let ctrl = instantiate(
        &fmi_export::instantiation_token::<fmu_controller::AmbController>(),
        c2::fmi2Instantiate,
    );
    let h = 2e-4;
    unsafe {
        for (c, setup, enter, exit) in [
            (
                plant.0,
                f2::fmi2SetupExperiment as unsafe extern "C" fn(_, _, _, _, _, _) -> _,
                f2::fmi2EnterInitializationMode as unsafe extern "C" fn(_) -> _,
                f2::fmi2ExitInitializationMode as unsafe extern "C" fn(_) -> _,
            ),
            (
                ctrl,
                c2::fmi2SetupExperiment,
                c2::fmi2EnterInitializationMode,
                c2::fmi2ExitInitializationMode,
            ),
        ] {
            assert_eq!(setup(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(enter(c), OK);
            assert_eq!(exit(c), OK);
        }
    }
    let sys = RotorAmbSystem::from_spec(&RotorSpec::default()).unwrap();
    let mut reference = sys
        .sampled_loop(Model::Full, Ordering::GaussSeidel, h)
        .unwrap();
    let currents: Vec<u32> = (0..4).map(|i| fmu_controller::vr::CURRENT + i).collect();
    let plant_in: Vec<u32> = (0..4).map(|i| vr::CURRENT + i).collect();
    let sensors: Vec<u32> = (0..4).map(|i| vr::BEARING + i).collect();
    let ctrl_in: Vec<u32> = (0..4).map(|i| fmu_controller::vr::INPUT + i).collect();
    let discs: Vec<u32> = (0..16).map(|i| vr::DISC + i).collect();
    let (mut i, mut y, mut d) = ([0.0; 4], [0.0; 4], [0.0; 16]);
    for k in 0..400u64 {
        let t = k as f64 * h;
        unsafe {
            assert_eq!(
                c2::fmi2GetReal(ctrl, currents.as_ptr(), 4, i.as_mut_ptr()),
                OK
            );
            assert_eq!(
                f2::fmi2SetReal(plant.0, plant_in.as_ptr(), 4, i.as_ptr()),
                OK
            );
            assert_eq!(f2::fmi2DoStep(plant.0, t, h, 1), OK);
            assert_eq!(
                f2::fmi2GetReal(plant.0, sensors.as_ptr(), 4, y.as_mut_ptr()),
                OK
            );
            assert_eq!(c2::fmi2SetReal(ctrl, ctrl_in.as_ptr(), 4, y.as_ptr()), OK);
            assert_eq!(c2::fmi2DoStep(ctrl, t, h, 1), OK);
        }
        reference.step().unwrap();
        assert_eq!(y, reference.plant.sensor_m(), "sensors at step {k}");
    }
    unsafe {
        assert_eq!(
            f2::fmi2GetReal(plant.0, discs.as_ptr(), 16, d.as_mut_ptr()),
            OK
        )
    };
    let sig = reference.plant.disc_signals();
    for disc in 0..4 {
        for k in 0..4 {
            assert_eq!(d[4 * disc + k], sig[4 * k + disc], "disc {disc} signal {k}");
        }
    }
    unsafe {
        assert_eq!(
            c2::fmi2GetReal(ctrl, currents.as_ptr(), 4, i.as_mut_ptr()),
            OK
        )
    };
    assert_eq!(i, reference.controller.currents_a());
    assert!(
        y.iter().any(|v| *v != 0.0),
        "the unbalance and the noise move the rotor"
    );
    unsafe { c2::fmi2FreeInstance(ctrl) };
}

fn run_plant(f: &Fmu, k0: u64, n: u64, h: f64) -> Vec<u64> {
    // The bearing probes and the disc outputs (d1..d4 y, z, vy, vz).
    let sensors: Vec<u32> = (0..4)
        .map(|i| vr::BEARING + i)
        .chain((0..16).map(|k| vr::DISC + k))
        .collect();
    let inputs: Vec<u32> = (0..4).map(|a| vr::CURRENT + a).collect();
    let mut out = Vec::new();
    let mut y = [0.0; 20];
    for k in k0..k0 + n {
        let i = [1e-3 * (k as f64).sin(), 0.0, -1e-3, 2e-4];
        unsafe {
            assert_eq!(f2::fmi2SetReal(f.0, inputs.as_ptr(), 4, i.as_ptr()), OK);
            assert_eq!(f2::fmi2DoStep(f.0, k as f64 * h, h, 0), OK);
            assert_eq!(
                f2::fmi2GetReal(f.0, sensors.as_ptr(), 20, y.as_mut_ptr()),
                OK
            );
        }
        out.extend(y.iter().map(|v| v.to_bits()));
    }
    out
}

#[test]
fn plant_state_restore_is_bit_identical() {
    let f = Fmu::plant();
    let h = 1e-4;
    unsafe {
        let seed = vr_of("noise_seed");
        assert_eq!(f2::fmi2SetInteger(f.0, &seed, 1, &7), OK);
        assert_eq!(
            f2::fmi2SetInteger(f.0, &seed, 1, &-7),
            ERR,
            "UInt64 seed is >= 0 in FMI 2"
        );
        let sn = vr_of("sensor_noise_m2_s");
        assert_eq!(f2::fmi2SetReal(f.0, &sn, 1, &1e-14), OK);
        // The disc outputs' measurement noise is drawn from the same stream
        // and is part of the state too.
        let dn = vr_of("disc_noise_m2_s");
        assert_eq!(f2::fmi2SetReal(f.0, &dn, 1, &1e-15), OK);
        assert_eq!(f2::fmi2EnterInitializationMode(f.0), OK);
        assert_eq!(f2::fmi2ExitInitializationMode(f.0), OK);
    }
    run_plant(&f, 0, 50, h);
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(f2::fmi2GetFMUstate(f.0, &mut s), OK) };
    let first = run_plant(&f, 50, 30, h);
    unsafe { assert_eq!(f2::fmi2SetFMUstate(f.0, s), OK) };
    assert_eq!(run_plant(&f, 50, 30, h), first, "same noise after restore");
    let mut size = 0;
    unsafe { assert_eq!(f2::fmi2SerializedFMUstateSize(f.0, s, &mut size), OK) };
    let mut bytes = vec![0 as fmi2Byte; size];
    unsafe {
        assert_eq!(
            f2::fmi2SerializeFMUstate(f.0, s, bytes.as_mut_ptr(), size),
            OK
        )
    };
    // Into a fresh instance with default parameters: the state carries them.
    let g = Fmu::plant();
    let mut s2: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(f2::fmi2EnterInitializationMode(g.0), OK);
        assert_eq!(f2::fmi2ExitInitializationMode(g.0), OK);
        assert_eq!(
            f2::fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), size, &mut s2),
            OK
        );
        assert_eq!(f2::fmi2SetFMUstate(g.0, s2), OK);
        let mut seed = 0;
        assert_eq!(
            f2::fmi2GetInteger(g.0, &vr_of("noise_seed"), 1, &mut seed),
            OK
        );
        assert_eq!(seed, 7);
        assert_eq!(f2::fmi2FreeFMUstate(f.0, &mut s), OK);
        assert_eq!(f2::fmi2FreeFMUstate(g.0, &mut s2), OK);
    }
    assert_eq!(
        run_plant(&g, 50, 30, h),
        first,
        "restored in another instance"
    );
}
