//! `RotorAmb`: the flexible rotor on two active magnetic bearings (the plant)
//! as an FMU (FMI 2.0 and 3.0 Co-Simulation), a thin wrapper of the
//! `rotor_core` plant stepper (docs/core-api.md), so that the FMU, the master
//! and `rotor_core::stepper::SampledLoop` do the same arithmetic bit for bit.
//!
//! In: the four coil control currents [A] (axes y1, y4, z1, z4, held over
//! each step). Out: y, z of the four discs [m], their velocities [m/s], the
//! bearing-sensor displacements [m] (discs 1 and 4, plus sensor noise) and
//! the shaft speed [rad/s] (docs/design.md#fmu-signals).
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
use rotor_core::params::{fmu_name, parameters, ParamValue, Parameter, PlantParameters};
use rotor_core::stepper::{PlantState, PlantStepper};
use rotor_core::{RotorAmbSystem, RotorError};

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

/// The plant's parameters: the rotor file, its faults, the model choice
/// (`rotor_core::params`, the one table of names, units and ranges).
pub type Params = PlantParameters;

/// The parameter table, built once per library load and freed at unload.
static PARAMS: StaticTable<Vec<Parameter>> = StaticTable::new(parameters);

fn to_fmi(v: ParamValue) -> Value {
    match v {
        ParamValue::F64(x) => Value::F64(x),
        ParamValue::I32(x) => Value::I32(x),
        ParamValue::U64(x) => Value::U64(x),
    }
}

fn from_fmi(v: Value) -> Option<ParamValue> {
    match v {
        Value::F64(x) => Some(ParamValue::F64(x)),
        Value::I32(x) => Some(ParamValue::I32(x)),
        Value::U64(x) => Some(ParamValue::U64(x)),
        Value::Bool(_) => None,
    }
}

static VARIABLES: StaticTable<Vec<Variable>> = StaticTable::new(|| {
    let defaults = Params::default();
    let mut v = vec![Variable::time(vr::TIME)];
    for (i, p) in PARAMS.iter().enumerate() {
        let start = to_fmi(p.get(&defaults));
        let mut var = Variable::new(p.name.clone(), vr::PARAM + i as u32, start.var_type())
            .parameter()
            .start(start)
            .description(p.description.clone());
        var.unit = p.unit.map(Into::into);
        var.min = p.min.map(to_fmi);
        var.max = p.max.map(to_fmi);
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
                    .description(format!(
                        "{what} of disc d{d}, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)"
                    )),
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
    /// Largest communication step the exact step can take
    /// (`rotor_core::discrete::plant_step_limit`).
    max_step_s: f64,
    /// The outputs of the current state, computed on first read: a master
    /// reading the 20 outputs one value reference at a time would otherwise
    /// pay 20 matrix-vector products per step (fmu-rotor/examples/fmi_overhead.rs).
    sensors: OnceCell<[f64; 4]>,
    discs: OnceCell<[f64; 16]>,
}

/// 2: the noise generator became xoshiro256++ (a 32-byte state; was ChaCha12).
/// 3: the AMB fault and disc measurement-noise parameters, and the disc
/// noise of the current step in the plant state.
const STATE_FORMAT: u32 = 3;

fn model_error(e: RotorError) -> ModelError {
    match e {
        RotorError::InvalidParameter {
            field,
            value,
            reason,
        } => ModelError::invalid(&fmu_name(&PARAMS, &field), value, &reason),
        other => ModelError::Error(other.to_string()),
    }
}

impl RotorAmb {
    fn param_index(r: ValueReference) -> Option<usize> {
        let i = r.checked_sub(vr::PARAM)? as usize;
        (i < PARAMS.len()).then_some(i)
    }

    fn get_param(&self, r: ValueReference, ty: VarType) -> Option<Value> {
        let v = to_fmi(PARAMS[Self::param_index(r)?].get(&self.params));
        (v.var_type() == ty).then_some(v)
    }

    fn set_param(&mut self, r: ValueReference, v: Value) -> Result<(), ModelError> {
        match (Self::param_index(r), from_fmi(v)) {
            (Some(i), Some(x))
                if to_fmi(PARAMS[i].get(&self.params)).var_type() == v.var_type() =>
            {
                PARAMS[i].set(&mut self.params, x);
                Ok(())
            }
            _ => Err(ModelError::unknown_vr(r, "parameter of this type")),
        }
    }

    fn build(params: &Params) -> Result<PlantStepper, ModelError> {
        let spec = params.rotor_spec().map_err(model_error)?;
        let model = params.model().map_err(model_error)?;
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
        self.max_step_s = plant.as_ref().map_or(0.0, PlantStepper::max_step_s);
        self.plant = plant;
    }

    fn km(&self) -> (f64, f64) {
        let amb = &self.params.spec.amb;
        (amb.displacement_stiffness(), amb.current_stiffness())
    }

    fn param_bits(&self) -> Vec<u64> {
        PARAMS
            .iter()
            .map(|p| match p.get(&self.params) {
                ParamValue::F64(x) => x.to_bits(),
                ParamValue::I32(x) => x as u32 as u64,
                ParamValue::U64(x) => x,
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
        // The spec decoded and meshed without error just now.
        let faults: Vec<String> = self
            .params
            .rotor_spec()
            .and_then(|s| s.true_faults())
            .map(|f| f.iter().map(|f| f.describe()).collect())
            .unwrap_or_default();
        log.event(&format!(
            "plant ready: {} states, speed {} rad/s, fault {}",
            plant.plant().n_states(),
            self.params.spec.operation.speed_rad_s,
            if faults.is_empty() {
                "none".to_string()
            } else {
                faults.join(", ")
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
            let v = match p.get(&params) {
                ParamValue::F64(_) => ParamValue::F64(f64::from_bits(bits)),
                ParamValue::I32(_) => ParamValue::I32(bits as u32 as i32),
                ParamValue::U64(_) => ParamValue::U64(bits),
            };
            // What a corrupted image holds must pass the checks of a set
            // (range, finite): 2^31 shaft elements would abort on allocation.
            if !p.in_range(v) {
                return Err(ModelError::Error(format!(
                    "RotorAmb state: `{}` = {} is outside its range",
                    p.name,
                    to_fmi(v).xml()
                )));
            }
            p.set(&mut params, v);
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
                    .chain(&state.sensor_noise_m)
                    .chain(&state.disc_noise);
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
