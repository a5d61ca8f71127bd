//! `RotorAmb`: the flexible rotor on two active magnetic bearings (the plant)
//! as an FMU (FMI 2.0 and 3.0 Co-Simulation), a thin wrapper of the
//! `rotor_core` plant stepper (docs/core-api.md), so that the FMU, the master
//! and `rotor_core::stepper::SampledLoop` do the same arithmetic bit for bit.
//!
//! In: the four coil control currents [A] (axes y1, y4, z1, z4, held over
//! each step). Out: y, z of the four discs [m], their velocities [m/s], the
//! bearing-sensor displacements [m] (discs 1 and 4, plus sensor noise) and
//! the shaft speed [rad/s] (DESIGN-NOTES section 5).
//!
//! The parameters are the fields of the rotor file (`rotors/default.toml`,
//! `rotor_core::spec::RotorSpec`) with the same defaults: variable `a_b` is
//! field `a.b`, disc `dN` is `discs[N-1]`. `rotor_core` validates them at
//! `ExitInitializationMode`; its errors are reported with the FMU names.

use std::cell::OnceCell;

use fmi_export::{
    export_fmi2, export_fmi3, free_at_unload, DefaultExperiment, FmuModel, Logger, ModelError,
    StaticTable, Value, ValueReference, VarType, Variable,
};
use rotor_core::spec::{FaultPosition, FaultSpec, Segment};
use rotor_core::stepper::{PlantState, PlantStepper};
use rotor_core::{Model, RotorAmbSystem, RotorError, RotorSpec};

/// Controller/bearing axes in the order of Eq. (6).
pub use rotor_core::controller::AXES;

pub mod vr {
    use fmi_export::ValueReference;
    pub const TIME: ValueReference = 0;
    /// Parameters: `PARAM + i` in the order of the parameter table.
    pub const PARAM: ValueReference = 1;
    /// `current_<axis>` inputs: `CURRENT + axis`.
    pub const CURRENT: ValueReference = 100;
    /// Disc signals: `DISC + 4 (disc - 1) + k`, k = 0..3 for y, z, vy, vz.
    pub const DISC: ValueReference = 200;
    /// `bearing_<axis>` outputs: `BEARING + axis`.
    pub const BEARING: ValueReference = 220;
    pub const SHAFT_SPEED: ValueReference = 230;
    pub const KM_Z: ValueReference = 240;
    pub const KM_I: ValueReference = 241;
}

/// Everything a parameter can be written to: the rotor file, the fault
/// (kept apart: the file's fault is optional and has no defaults) and the
/// choice of model.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    pub spec: RotorSpec,
    /// 0 healthy, 1..3 segment s1..s3.
    pub fault_segment: i32,
    /// 0 by `fault_start_m`, 1 near-left, 2 centre, 3 near-right.
    pub fault_position: i32,
    pub fault_start_m: f64,
    pub fault_length_m: f64,
    pub fault_xi_s: f64,
    pub fault_xi_b: f64,
    /// 0 the finite-element model, 1 the reduced 4-disc model (Fig. 4).
    pub plant_model: i32,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            spec: RotorSpec::default(),
            fault_segment: 0,
            fault_position: 2,
            fault_start_m: 0.0,
            fault_length_m: 0.02,
            fault_xi_s: 0.7,
            fault_xi_b: 0.7,
            plant_model: 0,
        }
    }
}

impl Params {
    /// The rotor file these parameters describe.
    pub fn rotor_spec(&self) -> Result<RotorSpec, ModelError> {
        let mut spec = self.spec.clone();
        spec.fault = match self.fault_segment {
            0 => None,
            s @ 1..=3 => {
                let segment = Segment::ALL[(s - 1) as usize];
                let (segment, position, start_m) = match self.fault_position {
                    0 => (None, None, Some(self.fault_start_m)),
                    p @ 1..=3 => (
                        Some(segment),
                        Some(FaultPosition::ALL[(p - 1) as usize]),
                        None,
                    ),
                    p => {
                        return Err(ModelError::invalid(
                            "fault_position",
                            p,
                            "0 (by fault_start_m) or 1..3",
                        ))
                    }
                };
                Some(FaultSpec {
                    segment,
                    position,
                    start_m,
                    length_m: self.fault_length_m,
                    xi_s: self.fault_xi_s,
                    xi_b: self.fault_xi_b,
                })
            }
            s => {
                return Err(ModelError::invalid(
                    "fault_segment",
                    s,
                    "0 (healthy) or 1..3",
                ))
            }
        };
        Ok(spec)
    }

    pub fn model(&self) -> Result<Model, ModelError> {
        match self.plant_model {
            0 => Ok(Model::Full),
            1 => Ok(Model::Reduced),
            m => Err(ModelError::invalid(
                "plant_model",
                m,
                "0 (finite elements) or 1 (reduced)",
            )),
        }
    }
}

type Getter = Box<dyn Fn(&Params) -> Value + Send + Sync>;
type Setter = Box<dyn Fn(&mut Params, Value) + Send + Sync>;

/// One parameter: its FMU variable, the rotor-file field it maps to, and
/// how to read and write it.
struct Param {
    name: String,
    /// The `RotorSpec` field (dotted, as in `RotorError` messages).
    field: String,
    unit: Option<&'static str>,
    min: Option<Value>,
    max: Option<Value>,
    description: String,
    get: Getter,
    set: Setter,
}

macro_rules! real {
    ($name:expr, $field:expr, $unit:expr, $min:expr, $desc:expr, |$p:ident| $place:expr) => {
        Param {
            name: $name.into(),
            field: $field.into(),
            unit: $unit,
            min: $min.map(Value::F64),
            max: None,
            description: $desc.into(),
            get: Box::new(move |$p: &Params| Value::F64($place)),
            set: Box::new(move |$p: &mut Params, v: Value| $place = v.as_f64()),
        }
    };
}

fn int(
    name: &str,
    field: &str,
    min: i32,
    max: i32,
    desc: &str,
    get: impl Fn(&Params) -> i32 + Send + Sync + 'static,
    set: impl Fn(&mut Params, i32) + Send + Sync + 'static,
) -> Param {
    Param {
        name: name.into(),
        field: field.into(),
        unit: None,
        min: Some(Value::I32(min)),
        max: Some(Value::I32(max)),
        description: desc.into(),
        get: Box::new(move |p| Value::I32(get(p))),
        set: Box::new(move |p, v| {
            if let Value::I32(x) = v {
                set(p, x)
            }
        }),
    }
}

const NONE: Option<f64> = None;
const ZERO: Option<f64> = Some(0.0);

static PARAMS: StaticTable<Vec<Param>> = StaticTable::new(|| {
    let mut p = vec![
        real!("shaft_length_m", "shaft.length_m", Some("m"), ZERO, "Shaft length from x = 0 (left end, at or left of d1)", |p| p.spec.shaft.length_m),
        real!("shaft_youngs_modulus_pa", "shaft.youngs_modulus_pa", Some("Pa"), ZERO, "Young's modulus E of the shaft (steel)", |p| p.spec.shaft.youngs_modulus_pa),
        real!("shaft_poisson_ratio", "shaft.poisson_ratio", None, Some(-1.0), "Poisson ratio nu of the shaft, in (-1, 0.5]; G = E / (2 (1 + nu))", |p| p.spec.shaft.poisson_ratio),
        real!("shaft_density_kg_m3", "shaft.density_kg_m3", Some("kg/m3"), ZERO, "Density of the shaft", |p| p.spec.shaft.density_kg_m3),
        Param {
            name: "shaft_shear_coefficient".into(),
            field: "shaft.shear_coefficient".into(),
            unit: None,
            min: Some(Value::F64(0.0)),
            max: None,
            description: "Timoshenko shear coefficient kappa; 0: Cowper's formula for the section".into(),
            get: Box::new(|p| Value::F64(p.spec.shaft.shear_coefficient.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.shear_coefficient = Some(v.as_f64()).filter(|k| *k != 0.0)),
        },
        Param {
            name: "shaft_outer_diameter_m".into(),
            field: "shaft.section.outer_diameter_m".into(),
            unit: Some("m"),
            min: Some(Value::F64(0.0)),
            max: None,
            description: "Outer diameter of the hollow circular shaft section (6 mm: A_s, I_s of Table 1); 0: use shaft_area_m2 and shaft_second_moment_m4".into(),
            get: Box::new(|p| Value::F64(p.spec.shaft.section.outer_diameter_m.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.section.outer_diameter_m = Some(v.as_f64()).filter(|d| *d != 0.0)),
        },
        Param {
            name: "shaft_inner_diameter_m".into(),
            field: "shaft.section.inner_diameter_m".into(),
            unit: Some("m"),
            min: Some(Value::F64(0.0)),
            max: None,
            description: "Inner diameter of the hollow circular shaft section (0: solid)".into(),
            get: Box::new(|p| Value::F64(p.spec.shaft.section.inner_diameter_m.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.section.inner_diameter_m = Some(v.as_f64())),
        },
        Param {
            name: "shaft_area_m2".into(),
            field: "shaft.section.area_m2".into(),
            unit: Some("m2"),
            min: Some(Value::F64(0.0)),
            max: None,
            description: "Section area A_s (Table 1: 1.57e-5), used with shaft_second_moment_m4 when shaft_outer_diameter_m = 0; 0: unused".into(),
            get: Box::new(|p| Value::F64(p.spec.shaft.section.area_m2.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.section.area_m2 = Some(v.as_f64()).filter(|a| *a != 0.0)),
        },
        Param {
            name: "shaft_second_moment_m4".into(),
            field: "shaft.section.second_moment_m4".into(),
            unit: Some("m4"),
            min: Some(Value::F64(0.0)),
            max: None,
            description: "Second moment of area I_s (Table 1: 5.10e-11), used with shaft_area_m2; 0: unused".into(),
            get: Box::new(|p| Value::F64(p.spec.shaft.section.second_moment_m4.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.section.second_moment_m4 = Some(v.as_f64()).filter(|i| *i != 0.0)),
        },
    ];
    for k in 0..3 {
        let seg = ["s1 (d1-d2)", "s2 (d2-d3)", "s3 (d3-d4)"][k];
        p.push(int(
            &format!("shaft_elements_s{}", k + 1),
            &format!("shaft.elements_per_segment[{k}]"),
            1,
            1000,
            &format!("Finite elements in segment {seg}, a damage zone counting as one (a fault near a disc needs 3); [1, 3, 1] is the paper's 6-node mesh"),
            move |p: &Params| p.spec.shaft.elements_per_segment[k] as i32,
            move |p: &mut Params, x: i32| p.spec.shaft.elements_per_segment[k] = x as usize,
        ));
    }
    p.push(int(
        "shaft_elements_per_overhang",
        "shaft.elements_per_overhang",
        1,
        1000,
        "Finite elements in each overhang (shaft end to d1, d4 to shaft end), if any",
        |p| p.spec.shaft.elements_per_overhang as i32,
        |p, x| p.spec.shaft.elements_per_overhang = x as usize,
    ));
    for d in 0..4usize {
        let n = d + 1;
        p.push(real!(
            format!("d{n}_position_m"),
            format!("discs[{d}].position_m"),
            Some("m"),
            ZERO,
            format!("Axial position of disc d{n} (increasing from d1 to d4)"),
            |p| p.spec.discs[d].position_m
        ));
        p.push(real!(
            format!("d{n}_mass_kg"),
            format!("discs[{d}].mass_kg"),
            Some("kg"),
            ZERO,
            format!("Mass md of disc d{n}, Table 1"),
            |p| p.spec.discs[d].mass_kg
        ));
        p.push(real!(
            format!("d{n}_diametral_inertia_kg_m2"),
            format!("discs[{d}].diametral_inertia_kg_m2"),
            Some("kg.m2"),
            ZERO,
            format!("Diametral moment of inertia Id of disc d{n}, Table 1"),
            |p| p.spec.discs[d].diametral_inertia_kg_m2
        ));
        p.push(real!(
            format!("d{n}_polar_inertia_kg_m2"),
            format!("discs[{d}].polar_inertia_kg_m2"),
            Some("kg.m2"),
            ZERO,
            format!("Polar moment of inertia Ip of disc d{n}, Table 1"),
            |p| p.spec.discs[d].polar_inertia_kg_m2
        ));
    }
    p.push(real!(
        "damping_disc_viscous_n_s_m",
        "damping.disc_viscous_n_s_m",
        Some("N.s/m"),
        ZERO,
        "Air-resistance damping at each disc's y and z (not in the paper)",
        |p| p.spec.damping.disc_viscous_n_s_m
    ));
    p.push(real!(
        "damping_stiffness_proportional_s",
        "damping.stiffness_proportional_s",
        Some("s"),
        ZERO,
        "Stiffness-proportional damping beta, C += beta K (not in the paper)",
        |p| p.spec.damping.stiffness_proportional_s
    ));
    p.push(int(
        "fault_segment",
        "fault.segment",
        0,
        3,
        "Faulted shaft segment: 0 healthy, 1 s1 (d1-d2), 2 s2 (d2-d3), 3 s3 (d3-d4); with fault_position = 0 any non-zero value enables the fault",
        |p| p.fault_segment,
        |p, x| p.fault_segment = x,
    ));
    p.push(int(
        "fault_position",
        "fault.position",
        0,
        3,
        "Damage zone inside its segment: 1 near-left, 2 centre, 3 near-right; 0: placed by fault_start_m",
        |p| p.fault_position,
        |p, x| p.fault_position = x,
    ));
    p.push(real!(
        "fault_start_m",
        "fault.start_m",
        Some("m"),
        ZERO,
        "Axial start of the damage zone when fault_position = 0",
        |p| p.fault_start_m
    ));
    p.push(real!(
        "fault_length_m",
        "fault.length_m",
        Some("m"),
        ZERO,
        "Damage length L_d, Eq. (13)-(14) (paper: 0.02 m)",
        |p| p.fault_length_m
    ));
    let mut xi_s = real!("fault_xi_s", "fault.xi_s", None, ZERO, "Factor xi_s in (0, 1] of the shear area of the damaged element, Eq. (13)-(14) (1: healthy)", |p| p.fault_xi_s);
    xi_s.max = Some(Value::F64(1.0));
    p.push(xi_s);
    let mut xi_b = real!("fault_xi_b", "fault.xi_b", None, ZERO, "Factor xi_b in (0, 1] of the second moment of the damaged element, Eq. (13)-(14) (1: healthy)", |p| p.fault_xi_b);
    xi_b.max = Some(Value::F64(1.0));
    p.push(xi_b);
    p.push(real!(
        "amb_force_constant_n_m2_a2",
        "amb.force_constant_n_m2_a2",
        Some("N.m2/A2"),
        ZERO,
        "AMB constant Km of Eq. (1)-(2): 4 Km ib / g^2 = 8 N/A (Table 2)",
        |p| p.spec.amb.force_constant_n_m2_a2
    ));
    p.push(real!(
        "amb_bias_current_a",
        "amb.bias_current_a",
        Some("A"),
        ZERO,
        "AMB bias current ib, Table 2",
        |p| p.spec.amb.bias_current_a
    ));
    p.push(real!(
        "amb_air_gap_m",
        "amb.air_gap_m",
        Some("m"),
        ZERO,
        "AMB air gap g, Table 2",
        |p| p.spec.amb.air_gap_m
    ));
    p.push(real!(
        "speed_rad_s",
        "operation.speed_rad_s",
        Some("rad/s"),
        ZERO,
        "Constant spin speed Omega, Table 1",
        |p| p.spec.operation.speed_rad_s
    ));
    for d in 0..4usize {
        let n = d + 1;
        p.push(real!(
            format!("d{n}_mass_eccentricity_kg_m"),
            format!("unbalance.mass_eccentricity_kg_m[{d}]"),
            Some("kg.m"),
            ZERO,
            format!("Unbalance of disc d{n}: mass times eccentricity"),
            |p| p.spec.unbalance.mass_eccentricity_kg_m[d]
        ));
        p.push(real!(
            format!("d{n}_unbalance_phase_rad"),
            format!("unbalance.phase_rad[{d}]"),
            Some("rad"),
            NONE,
            format!("Angular position of the unbalance of disc d{n} at t = 0"),
            |p| p.spec.unbalance.phase_rad[d]
        ));
    }
    p.push(real!(
        "noise_intensity_n2_s",
        "noise.intensity_n2_s",
        Some("N2.s"),
        ZERO,
        "Two-sided intensity W of the white-noise forces at y, z of each disc: E[w(t) w(s)] = W delta(t - s)",
        |p| p.spec.noise.intensity_n2_s
    ));
    p.push(Param {
        name: "noise_seed".into(),
        field: "noise.seed".into(),
        unit: None,
        min: None,
        max: None,
        description: "Seed of the noise generator; its state is part of the FMU state".into(),
        get: Box::new(|p| Value::U64(p.spec.noise.seed)),
        set: Box::new(|p, v| {
            if let Value::U64(x) = v {
                p.spec.noise.seed = x
            }
        }),
    });
    p.push(real!(
        "sensor_noise_m2_s",
        "noise.sensor_noise_m2_s",
        Some("m2.s"),
        ZERO,
        "Two-sided intensity of the bearing-sensor noise; 0: none",
        |p| p.spec.noise.sensor_noise_m2_s
    ));
    p.push(int(
        "plant_model",
        "plant_model",
        0,
        1,
        "Mechanical model: 0 the finite-element model, Eq. (9)-(12); 1 the reduced 4-disc model of Fig. 4, Eq. (17)-(19)",
        |p| p.plant_model,
        |p, x| p.plant_model = x,
    ));
    p
});

static VARIABLES: StaticTable<Vec<Variable>> = StaticTable::new(|| {
    let defaults = Params::default();
    let mut v = vec![Variable::time(vr::TIME)];
    for (i, p) in PARAMS.iter().enumerate() {
        let start = (p.get)(&defaults);
        let mut var = Variable::new(p.name.clone(), vr::PARAM + i as u32, start.var_type())
            .parameter()
            .start(start)
            .description(p.description.clone());
        var.unit = p.unit.map(Into::into);
        var.min = p.min;
        var.max = p.max;
        v.push(var);
    }
    for (i, axis) in AXES.iter().enumerate() {
        v.push(
            Variable::f64(format!("current_{axis}"), vr::CURRENT + i as u32)
                .input()
                .unit("A")
                .start_f64(0.0)
                .description(format!("Control current of the {axis} bearing coil (held constant over each step), Eq. (3)")),
        );
    }
    for d in 1..=4u32 {
        for (k, (sig, unit, what)) in [
            ("y", "m", "Displacement y"),
            ("z", "m", "Displacement z"),
            ("vy", "m/s", "Velocity dy/dt"),
            ("vz", "m/s", "Velocity dz/dt"),
        ]
        .iter()
        .enumerate()
        {
            v.push(
                Variable::f64(format!("d{d}_{sig}"), vr::DISC + 4 * (d - 1) + k as u32)
                    .output()
                    .unit(*unit)
                    .depends_on(&[])
                    .description(format!("{what} of disc d{d} (no sensor noise)")),
            );
        }
    }
    for (i, axis) in AXES.iter().enumerate() {
        v.push(
            Variable::f64(format!("bearing_{axis}"), vr::BEARING + i as u32)
                .output()
                .unit("m")
                .depends_on(&[])
                .description(format!(
                    "Bearing-sensor displacement {axis}: {} of disc d{} plus sensor noise",
                    &axis[..1],
                    &axis[1..]
                )),
        );
    }
    v.push(
        Variable::f64("shaft_speed", vr::SHAFT_SPEED)
            .output()
            .unit("rad/s")
            .depends_on(&[])
            .description("Shaft spin speed (constant: speed_rad_s)"),
    );
    let vr_of = |name: &str| v.iter().find(|x| x.name == name).unwrap().vr;
    let deps = [
        vr_of("amb_force_constant_n_m2_a2"),
        vr_of("amb_bias_current_a"),
        vr_of("amb_air_gap_m"),
    ];
    v.push(
        Variable::f64("amb_km_z_n_m", vr::KM_Z)
            .calculated_parameter()
            .unit("N/m")
            .initially_depends_on(&deps)
            .description("Displacement stiffness km_z = 4 Km ib^2 / g^3 of each bearing axis, Eq. (2); the rotor sees -km_z"),
    );
    v.push(
        Variable::f64("amb_km_i_n_a", vr::KM_I)
            .calculated_parameter()
            .unit("N/A")
            .initially_depends_on(&deps)
            .description("Current stiffness km_i = 4 Km ib / g^2 of each bearing axis, Eq. (2): f = km_z x - km_i i"),
    );
    v
});

/// The plant model behind the FMU.
pub struct RotorAmb {
    params: Params,
    currents_a: [f64; 4],
    /// Built at the end of initialization; before that the state is zero.
    plant: Option<PlantStepper>,
    /// Largest communication step the exact step can take ([`exact_step_limit`]).
    max_step_s: f64,
    /// The outputs of the current state, computed on first read: a master
    /// reading the 20 outputs one value reference at a time would otherwise
    /// pay 20 matrix-vector products per step (fmu-rotor/examples/fmi_overhead.rs).
    sensors: OnceCell<[f64; 4]>,
    discs: OnceCell<[f64; 16]>,
}

/// `||M h||` beyond which a step is refused: the exact step's matrix
/// exponential (scaling and squaring, which forms `(M h)^6`) and the Van
/// Loan integral would overflow, and `rotor_core`'s `expm` then never ends
/// (found by tests/python/test_fuzz.py with `h = 1e308`). Far above any
/// meaningful step: the largest entries of `A` are ~1e9 1/s.
const MAX_EXPONENT_NORM: f64 = 1e30;

/// The largest `h` for which `M h` (state matrix, input, oscillator and
/// noise-intensity blocks of `rotor_core::discrete::ExactStep`) stays below
/// [`MAX_EXPONENT_NORM`] in a crude norm (dimension times largest entry).
/// 0 when the matrices are not finite.
fn exact_step_limit(plant: &PlantStepper, spec: &RotorSpec) -> f64 {
    let p = plant.plant();
    let max_abs = |m: &[f64]| {
        m.iter().fold(0.0f64, |a, &x| {
            if x.is_finite() {
                a.max(x.abs())
            } else {
                f64::INFINITY
            }
        })
    };
    let speed = p.speed_rad_s.abs();
    let b_force = max_abs(p.b_force.as_slice());
    let unbalance = max_abs(&spec.unbalance.mass_eccentricity_kg_m) * speed * speed;
    let entries = [
        max_abs(p.a.as_slice()),
        max_abs(p.b_current.as_slice()),
        b_force * unbalance,
        speed,
        8.0 * b_force * b_force * spec.noise.intensity_n2_s.abs(),
    ];
    let scale = entries.iter().fold(0.0f64, |a, &x| a.max(x)) * (p.a.nrows() + 6) as f64;
    if scale.is_finite() {
        MAX_EXPONENT_NORM / scale
    } else {
        0.0
    }
}

/// 2: the noise generator became xoshiro256++ (a 32-byte state; was ChaCha12).
const STATE_FORMAT: u32 = 2;

/// The FMU name of a rotor-file field named in a `RotorError`.
fn fmu_name(field: &str) -> String {
    PARAMS
        .iter()
        .find(|p| p.field == field)
        .map(|p| p.name.clone())
        .unwrap_or_else(|| format!("rotor-file field `{field}`"))
}

fn model_error(e: RotorError) -> ModelError {
    match e {
        RotorError::InvalidParameter {
            field,
            value,
            reason,
        } => ModelError::invalid(&fmu_name(&field), value, &reason),
        other => ModelError::Error(other.to_string()),
    }
}

impl RotorAmb {
    fn param_index(r: ValueReference) -> Option<usize> {
        let i = r.checked_sub(vr::PARAM)? as usize;
        (i < PARAMS.len()).then_some(i)
    }

    fn get_param(&self, r: ValueReference, ty: VarType) -> Option<Value> {
        let v = (PARAMS[Self::param_index(r)?].get)(&self.params);
        (v.var_type() == ty).then_some(v)
    }

    fn set_param(&mut self, r: ValueReference, v: Value) -> Result<(), ModelError> {
        match Self::param_index(r) {
            Some(i) if (PARAMS[i].get)(&self.params).var_type() == v.var_type() => {
                (PARAMS[i].set)(&mut self.params, v);
                Ok(())
            }
            _ => Err(ModelError::unknown_vr(r, "parameter of this type")),
        }
    }

    fn build(params: &Params) -> Result<PlantStepper, ModelError> {
        let spec = params.rotor_spec()?;
        let model = params.model()?;
        // Without the closed-loop check of `from_spec`: the loop's stability
        // depends on the controller FMU's parameters, not on the plant's (and
        // the check's eigenvalue iteration never ends for absurd parameters
        // such as shaft_density_kg_m3 = 1e-300).
        let system = RotorAmbSystem::without_loop_check(&spec).map_err(model_error)?;
        system.plant_stepper(model).map_err(model_error)
    }

    fn set_plant(&mut self, plant: Option<PlantStepper>) {
        self.sensors = OnceCell::new();
        self.discs = OnceCell::new();
        self.max_step_s = match &plant {
            Some(p) => exact_step_limit(p, &self.params.spec),
            None => 0.0,
        };
        self.plant = plant;
    }

    fn km(&self) -> (f64, f64) {
        let amb = &self.params.spec.amb;
        (amb.displacement_stiffness(), amb.current_stiffness())
    }

    fn param_bits(&self) -> Vec<u64> {
        PARAMS
            .iter()
            .map(|p| match (p.get)(&self.params) {
                Value::F64(x) => x.to_bits(),
                Value::I32(x) => x as u32 as u64,
                Value::U64(x) => x,
                Value::Bool(x) => x as u64,
            })
            .collect()
    }
}

impl FmuModel for RotorAmb {
    const MODEL_NAME: &'static str = "RotorAmb";
    const DESCRIPTION: &'static str =
        "Flexible rotor with four discs on two active magnetic bearings (Timoshenko FE, optional shaft damage, unbalance, white-noise forces): coil currents [A] in, disc and bearing-sensor displacements [m], velocities [m/s], speed out; exact step";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");

    fn variables() -> &'static [Variable] {
        &VARIABLES
    }

    fn default_experiment() -> Option<DefaultExperiment> {
        Some(DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 1e-4,
        })
    }

    fn new(_log: &Logger) -> Self {
        RotorAmb {
            params: Params::default(),
            currents_a: [0.0; 4],
            plant: None,
            max_step_s: 0.0,
            sensors: OnceCell::new(),
            discs: OnceCell::new(),
        }
    }

    fn get_f64(&self, r: ValueReference) -> Result<f64, ModelError> {
        // The outputs a master reads every step first; parameters after.
        if (vr::BEARING..vr::BEARING + 4).contains(&r) {
            let p = self.plant.as_ref();
            return Ok(self
                .sensors
                .get_or_init(|| p.map_or([0.0; 4], |p| p.sensor_m()))[(r - vr::BEARING) as usize]);
        }
        if let Some(v) = self.get_param(r, VarType::Float64) {
            return Ok(v.as_f64());
        }
        let disc = |k: usize| {
            let p = self.plant.as_ref();
            self.discs
                .get_or_init(|| p.map_or([0.0; 16], |p| p.disc_signals()))[k]
        };
        Ok(match r {
            r if (vr::CURRENT..vr::CURRENT + 4).contains(&r) => {
                self.currents_a[(r - vr::CURRENT) as usize]
            }
            r if (vr::DISC..vr::DISC + 16).contains(&r) => {
                // disc_signals: [y_d1..y_d4, z_d1..z_d4, vy_d1..vy_d4, vz_d1..vz_d4]
                let i = (r - vr::DISC) as usize;
                disc(4 * (i % 4) + i / 4)
            }
            vr::SHAFT_SPEED => self.params.spec.operation.speed_rad_s,
            vr::KM_Z => self.km().0,
            vr::KM_I => self.km().1,
            r => return Err(ModelError::unknown_vr(r, "Float64")),
        })
    }

    fn set_f64(&mut self, r: ValueReference, v: f64) -> Result<(), ModelError> {
        if (vr::CURRENT..vr::CURRENT + 4).contains(&r) {
            self.currents_a[(r - vr::CURRENT) as usize] = v;
            return Ok(());
        }
        self.set_param(r, Value::F64(v))
    }

    fn get_i32(&self, r: ValueReference) -> Result<i32, ModelError> {
        match self.get_param(r, VarType::Int32) {
            Some(Value::I32(x)) => Ok(x),
            _ => Err(ModelError::unknown_vr(r, "Int32")),
        }
    }

    fn set_i32(&mut self, r: ValueReference, v: i32) -> Result<(), ModelError> {
        self.set_param(r, Value::I32(v))
    }

    fn get_u64(&self, r: ValueReference) -> Result<u64, ModelError> {
        match self.get_param(r, VarType::UInt64) {
            Some(Value::U64(x)) => Ok(x),
            _ => Err(ModelError::unknown_vr(r, "UInt64")),
        }
    }

    fn set_u64(&mut self, r: ValueReference, v: u64) -> Result<(), ModelError> {
        self.set_param(r, Value::U64(v))
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        let plant = Self::build(&self.params)?;
        log.event(&format!(
            "plant ready: {} states, speed {} rad/s, fault {}",
            plant.plant().n_states(),
            self.params.spec.operation.speed_rad_s,
            match self.params.fault_segment {
                0 => "none".to_string(),
                s => format!("in s{s}"),
            }
        ));
        self.set_plant(Some(plant));
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Logger) -> Result<(), ModelError> {
        let plant = self
            .plant
            .as_mut()
            .ok_or_else(|| ModelError::Error("plant not initialized".into()))?;
        ModelError::check_step_size(h, self.max_step_s, "plant")?;
        plant.set_currents(self.currents_a);
        self.sensors = OnceCell::new();
        self.discs = OnceCell::new();
        plant
            .step(t, h)
            .map_err(|e| ModelError::Error(e.to_string()))
    }

    fn serialize_state(&self) -> Vec<u8> {
        let mut out = STATE_FORMAT.to_le_bytes().to_vec();
        for b in self.param_bits() {
            out.extend_from_slice(&b.to_le_bytes());
        }
        for c in self.currents_a {
            out.extend_from_slice(&c.to_le_bytes());
        }
        match &self.plant {
            Some(p) => {
                out.push(1);
                out.extend_from_slice(&p.state().to_bytes());
            }
            None => out.push(0),
        }
        out
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let n = PARAMS.len();
        let head = 4 + 8 * (n + 4) + 1;
        let bad = || {
            ModelError::Error(format!(
                "RotorAmb state: {} bytes is not a state of this FMU",
                bytes.len()
            ))
        };
        if bytes.len() < head || bytes[..4] != STATE_FORMAT.to_le_bytes() {
            return Err(bad());
        }
        let word = |i: usize| u64::from_le_bytes(bytes[4 + 8 * i..12 + 8 * i].try_into().unwrap());
        let mut params = Params::default();
        for (i, p) in PARAMS.iter().enumerate() {
            let bits = word(i);
            let v = match (p.get)(&params) {
                Value::F64(_) => Value::F64(f64::from_bits(bits)),
                Value::I32(_) => Value::I32(bits as u32 as i32),
                Value::U64(_) => Value::U64(bits),
                Value::Bool(_) => Value::Bool(bits != 0),
            };
            // What a corrupted image holds must pass the checks of a set
            // (range, finite): 2^31 shaft elements would abort on allocation.
            let x = v.as_f64();
            let finite = !matches!(v, Value::F64(f) if !f.is_finite());
            if !(finite
                && p.min.is_none_or(|lo| x >= lo.as_f64())
                && p.max.is_none_or(|hi| x <= hi.as_f64()))
            {
                return Err(ModelError::Error(format!(
                    "RotorAmb state: `{}` = {} is outside its range",
                    p.name,
                    v.xml()
                )));
            }
            (p.set)(&mut params, v);
        }
        let currents_a: [f64; 4] = std::array::from_fn(|k| f64::from_bits(word(n + k)));
        if !currents_a.iter().all(|c| c.is_finite()) {
            return Err(bad());
        }
        let plant = match bytes[head - 1] {
            0 if bytes.len() == head => None,
            1 => {
                let state = PlantState::from_bytes(&bytes[head..])
                    .map_err(|e| ModelError::Error(e.to_string()))?;
                let mut values = state
                    .x
                    .iter()
                    .chain(&state.currents_a)
                    .chain(&state.sensor_noise_m);
                if !values.all(|v| v.is_finite()) {
                    return Err(bad());
                }
                let mut plant = match &self.plant {
                    // Same parameters: reuse the stepper and its matrix cache.
                    Some(p) if self.params == params => p.clone(),
                    _ => Self::build(&params)?,
                };
                plant
                    .set_state(&state)
                    .map_err(|e| ModelError::Error(e.to_string()))?;
                Some(plant)
            }
            _ => return Err(bad()),
        };
        self.params = params;
        self.currents_a = currents_a;
        self.set_plant(plant);
        Ok(())
    }
}

free_at_unload!(PARAMS, VARIABLES);
export_fmi2!(RotorAmb);
export_fmi3!(RotorAmb);

#[cfg(test)]
mod tests;
