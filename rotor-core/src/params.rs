//! The rotor file as flat named parameters: the plant FMU's parameter table.
//!
//! Each [`Parameter`] is one FMU variable (`shaft_youngs_modulus_pa`), the
//! rotor-file field it stands for (`shaft.youngs_modulus_pa`), its unit,
//! range and description, and how to read and write it. The FMU builds its
//! model description from this table ([`parameters`]); a master or a
//! diagnosis that recorded the values rebuilds the plant's rotor file from
//! them ([`PlantParameters::from_json`]). Faults are encoded by
//! [`crate::fault::params`].

use serde_json::{Map, Value};

use crate::error::{Result, RotorError};
use crate::fault::FaultParameters;
use crate::spec::RotorSpec;
use crate::system::Model;

/// A parameter's value, typed as the FMU variable is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    F64(f64),
    I32(i32),
    U64(u64),
}

impl ParamValue {
    pub fn as_f64(self) -> f64 {
        match self {
            ParamValue::F64(v) => v,
            ParamValue::I32(v) => v as f64,
            ParamValue::U64(v) => v as f64,
        }
    }

    /// The same type holding the JSON number `v`, if it is one of that type.
    fn like(self, v: &Value) -> Option<ParamValue> {
        match self {
            ParamValue::F64(_) => v.as_f64().map(ParamValue::F64),
            ParamValue::I32(_) => v
                .as_i64()
                .and_then(|x| i32::try_from(x).ok())
                .map(ParamValue::I32),
            ParamValue::U64(_) => v.as_u64().map(ParamValue::U64),
        }
    }
}

type Getter = Box<dyn Fn(&PlantParameters) -> ParamValue + Send + Sync>;
type Setter = Box<dyn Fn(&mut PlantParameters, ParamValue) + Send + Sync>;

/// One parameter: its FMU variable, the rotor-file field it maps to, and
/// how to read and write it.
pub struct Parameter {
    pub name: String,
    /// The `RotorSpec` field (dotted, as in `RotorError` messages).
    pub field: String,
    pub unit: Option<&'static str>,
    pub min: Option<ParamValue>,
    pub max: Option<ParamValue>,
    pub description: String,
    pub(crate) get: Getter,
    pub(crate) set: Setter,
}

impl Parameter {
    pub fn get(&self, p: &PlantParameters) -> ParamValue {
        (self.get)(p)
    }

    /// Writes `v` if it has the parameter's type (a value of another type is ignored).
    pub fn set(&self, p: &mut PlantParameters, v: ParamValue) {
        (self.set)(p, v)
    }

    /// Whether `v` is finite and inside `[min, max]`.
    pub fn in_range(&self, v: ParamValue) -> bool {
        let x = v.as_f64();
        x.is_finite()
            && self.min.is_none_or(|lo| x >= lo.as_f64())
            && self.max.is_none_or(|hi| x <= hi.as_f64())
    }
}

/// Everything a plant parameter can be written to: the rotor file, its
/// faults in their flat encoding (kept apart: the file's faults are
/// optional and have no defaults) and the choice of model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlantParameters {
    /// The rotor file; its `fault` and `amb_fault` are ignored (see `faults`).
    pub spec: RotorSpec,
    pub faults: FaultParameters,
    /// 0 the finite-element model, 1 the reduced 4-disc model (Fig. 4).
    pub plant_model: i32,
}

impl PlantParameters {
    /// The parameters of a rotor file (its faults encoded).
    pub fn from_spec(spec: &RotorSpec) -> PlantParameters {
        let mut s = spec.clone();
        let faults = FaultParameters::encode(&s);
        s.fault = None;
        s.amb_fault = None;
        PlantParameters {
            spec: s,
            faults,
            plant_model: 0,
        }
    }

    /// The rotor file these parameters describe (faults decoded, not yet
    /// validated: that is [`crate::RotorAmbSystem`]'s job).
    pub fn rotor_spec(&self) -> Result<RotorSpec> {
        let mut spec = self.spec.clone();
        let (shaft, amb) = self.faults.decode()?;
        spec.fault = shaft;
        spec.amb_fault = amb;
        Ok(spec)
    }

    pub fn model(&self) -> Result<Model> {
        match self.plant_model {
            0 => Ok(Model::Full),
            1 => Ok(Model::Reduced),
            m => Err(RotorError::invalid(
                "plant_model",
                m,
                "0 (finite elements) or 1 (reduced)",
            )),
        }
    }

    /// Recorded values by FMU name (a run's sidecar). A parameter missing
    /// from `values` keeps its default (a record made before it existed);
    /// names that are not parameters are ignored; a value of the wrong type
    /// or outside the parameter's range is an error naming it.
    pub fn from_json(values: &Map<String, Value>) -> Result<PlantParameters> {
        let mut p = PlantParameters::default();
        for par in parameters() {
            let Some(v) = values.get(&par.name) else {
                continue;
            };
            let Some(x) = par.get(&p).like(v) else {
                return Err(RotorError::invalid(
                    par.name.clone(),
                    v,
                    "is not a number of the parameter's type",
                ));
            };
            if !par.in_range(x) {
                return Err(RotorError::invalid(
                    par.name.clone(),
                    v,
                    "is outside the parameter's range",
                ));
            }
            par.set(&mut p, x);
        }
        Ok(p)
    }
}

impl PlantParameters {
    /// Every parameter's value by FMU name: what a master records beside a
    /// run, and what [`Self::from_json`] reads back.
    pub fn to_json(&self) -> Map<String, Value> {
        parameters()
            .iter()
            .map(|p| {
                let v = match p.get(self) {
                    ParamValue::F64(x) => serde_json::json!(x),
                    ParamValue::I32(x) => serde_json::json!(x),
                    ParamValue::U64(x) => serde_json::json!(x),
                };
                (p.name.clone(), v)
            })
            .collect()
    }
}

/// The FMU parameter name of a rotor-file field named in a `RotorError`
/// (a name that already is a parameter's passes through).
pub fn fmu_name(table: &[Parameter], field: &str) -> String {
    table
        .iter()
        .find(|p| p.field == field || p.name == field)
        .map(|p| p.name.clone())
        .unwrap_or_else(|| format!("rotor-file field `{field}`"))
}

/// A Float64 parameter whose getter and setter are the one place `$place`.
macro_rules! real {
    ($name:expr, $field:expr, $unit:expr, $min:expr, $desc:expr, |$p:ident| $place:expr) => {
        Parameter {
            name: $name.into(),
            field: $field.into(),
            unit: $unit,
            min: $min.map(ParamValue::F64),
            max: None,
            description: $desc.into(),
            get: Box::new(move |$p: &PlantParameters| ParamValue::F64($place)),
            set: Box::new(move |$p: &mut PlantParameters, v: ParamValue| {
                if let ParamValue::F64(x) = v {
                    $place = x
                }
            }),
        }
    };
}

pub(crate) use real;

/// An Int32 parameter in `[min, max]`.
pub(crate) fn int(
    name: &str,
    field: &str,
    min: i32,
    max: i32,
    desc: &str,
    get: impl Fn(&PlantParameters) -> i32 + Send + Sync + 'static,
    set: impl Fn(&mut PlantParameters, i32) + Send + Sync + 'static,
) -> Parameter {
    Parameter {
        name: name.into(),
        field: field.into(),
        unit: None,
        min: Some(ParamValue::I32(min)),
        max: Some(ParamValue::I32(max)),
        description: desc.into(),
        get: Box::new(move |p| ParamValue::I32(get(p))),
        set: Box::new(move |p, v| {
            if let ParamValue::I32(x) = v {
                set(p, x)
            }
        }),
    }
}

pub(crate) const NONE: Option<f64> = None;
pub(crate) const ZERO: Option<f64> = Some(0.0);

/// The table, in value-reference order (append only: a parameter's place is
/// its FMU value reference).
pub fn parameters() -> Vec<Parameter> {
    let mut p = vec![
        real!("shaft_length_m", "shaft.length_m", Some("m"), ZERO, "Shaft length from x = 0 (left end, at or left of d1)", |p| p.spec.shaft.length_m),
        real!("shaft_youngs_modulus_pa", "shaft.youngs_modulus_pa", Some("Pa"), ZERO, "Young's modulus E of the shaft (steel)", |p| p.spec.shaft.youngs_modulus_pa),
        real!("shaft_poisson_ratio", "shaft.poisson_ratio", None, Some(-1.0), "Poisson ratio nu of the shaft, in (-1, 0.5]; G = E / (2 (1 + nu))", |p| p.spec.shaft.poisson_ratio),
        real!("shaft_density_kg_m3", "shaft.density_kg_m3", Some("kg/m3"), ZERO, "Density of the shaft", |p| p.spec.shaft.density_kg_m3),
        Parameter {
            name: "shaft_shear_coefficient".into(),
            field: "shaft.shear_coefficient".into(),
            unit: None,
            min: Some(ParamValue::F64(0.0)),
            max: None,
            description: "Timoshenko shear coefficient kappa; 0: Cowper's formula for the section".into(),
            get: Box::new(|p| ParamValue::F64(p.spec.shaft.shear_coefficient.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.shear_coefficient = Some(v.as_f64()).filter(|k| *k != 0.0)),
        },
        Parameter {
            name: "shaft_outer_diameter_m".into(),
            field: "shaft.section.outer_diameter_m".into(),
            unit: Some("m"),
            min: Some(ParamValue::F64(0.0)),
            max: None,
            description: "Outer diameter of the hollow circular shaft section (6 mm: A_s, I_s of Table 1); 0: use shaft_area_m2 and shaft_second_moment_m4".into(),
            get: Box::new(|p| ParamValue::F64(p.spec.shaft.section.outer_diameter_m.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.section.outer_diameter_m = Some(v.as_f64()).filter(|d| *d != 0.0)),
        },
        Parameter {
            name: "shaft_inner_diameter_m".into(),
            field: "shaft.section.inner_diameter_m".into(),
            unit: Some("m"),
            min: Some(ParamValue::F64(0.0)),
            max: None,
            description: "Inner diameter of the hollow circular shaft section (0: solid)".into(),
            get: Box::new(|p| ParamValue::F64(p.spec.shaft.section.inner_diameter_m.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.section.inner_diameter_m = Some(v.as_f64()).filter(|d| *d != 0.0)),
        },
        Parameter {
            name: "shaft_area_m2".into(),
            field: "shaft.section.area_m2".into(),
            unit: Some("m2"),
            min: Some(ParamValue::F64(0.0)),
            max: None,
            description: "Section area A_s (Table 1: 1.57e-5), used with shaft_second_moment_m4 when shaft_outer_diameter_m = 0; 0: unused".into(),
            get: Box::new(|p| ParamValue::F64(p.spec.shaft.section.area_m2.unwrap_or(0.0))),
            set: Box::new(|p, v| p.spec.shaft.section.area_m2 = Some(v.as_f64()).filter(|a| *a != 0.0)),
        },
        Parameter {
            name: "shaft_second_moment_m4".into(),
            field: "shaft.section.second_moment_m4".into(),
            unit: Some("m4"),
            min: Some(ParamValue::F64(0.0)),
            max: None,
            description: "Second moment of area I_s (Table 1: 5.10e-11), used with shaft_area_m2; 0: unused".into(),
            get: Box::new(|p| ParamValue::F64(p.spec.shaft.section.second_moment_m4.unwrap_or(0.0))),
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
            move |p: &PlantParameters| p.spec.shaft.elements_per_segment[k] as i32,
            move |p: &mut PlantParameters, x: i32| p.spec.shaft.elements_per_segment[k] = x as usize,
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
    p.extend(crate::fault::params::shaft_parameters());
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
    p.push(Parameter {
        name: "noise_seed".into(),
        field: "noise.seed".into(),
        unit: None,
        min: None,
        max: None,
        description: "Seed of the noise generator; its state is part of the FMU state".into(),
        get: Box::new(|p| ParamValue::U64(p.spec.noise.seed)),
        set: Box::new(|p, v| {
            if let ParamValue::U64(x) = v {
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
    p.extend(crate::fault::params::amb_parameters());
    p.push(real!(
        "disc_noise_m2_s",
        "noise.disc_noise_m2_s",
        Some("m2.s"),
        ZERO,
        "Two-sided intensity of white measurement noise on each disc displacement output d*_y, d*_z (a sample held over a step h has variance intensity / h; not seen by the controller); 0: none",
        |p| p.spec.noise.disc_noise_m2_s
    ));
    p.push(real!(
        "disc_velocity_noise_m2_per_s",
        "noise.disc_velocity_noise_m2_per_s",
        Some("m2/s"),
        ZERO,
        "Two-sided intensity of white measurement noise on each disc velocity output d*_vy, d*_vz (variance intensity / h per step); 0: none",
        |p| p.spec.noise.disc_velocity_noise_m2_per_s
    ));
    p
}
