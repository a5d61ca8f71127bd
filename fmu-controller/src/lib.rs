//! `AmbController`: the four-axis AMB controller of the paper as an FMU
//! (FMI 2.0 and 3.0 Co-Simulation), a thin wrapper of
//! `rotor_core::stepper::ControllerStepper` so that the FMU, the master and
//! `rotor_core::stepper::SampledLoop` do the same arithmetic bit for bit.
//!
//! Per axis, in the order of Eq. (6) (y1, y4, z1, z4), the 6th-order
//! transfer function of Eq. (4) in the controllable canonical form of
//! Eq. (5)-(8), with the sensor gain `ks` in `B` and the amplifier gain `kp`
//! in `C`, written in the normalised time `tau = w0 t`, `w0 = a0^(1/6)`
//! (`TransferFunction6::canonical_state_space`):
//!
//! ```text
//! x1' = w0 (-a~5 x1 - ... - a~0 x6 + ks y),  xk' = w0 x(k-1)  (k = 2..6)
//! i   = kp (c~5 x1 + ... + c~0 x6)           a~k = ak w0^(k-6), c~k = ck w0^(k-6)
//! ```
//!
//! so `i / y = kp ks G(s)`. The states are those of the physical-time form
//! (`x1 = w^(5)`, ..., `x6 = w`, `w = ks y / den(s)`, unit V s^k) times
//! `w0^k`: all in V. Each `doStep` is exact for any communication step: the
//! input is held over the step (zero-order hold), the state advanced with
//! the matrix exponential, cached per step size. The current is computed
//! from the state at the end of the step: no direct feedthrough.

use fmi_export::{
    export_fmi2, export_fmi3, free_at_unload, DefaultExperiment, FmuModel, Logger, ModelError,
    StaticTable, ValueReference, Variable,
};
use rotor_core::controller::{
    ControllerDesign, ControllerSpec, ControllerStateSpace, TransferFunction6,
};
use rotor_core::stepper::ControllerStepper;
use rotor_core::{RotorError, RotorSpec};

/// Controller axes in the order of Eq. (6).
pub use rotor_core::controller::AXES;

/// Value references (stable: they are part of the interface).
pub mod vr {
    use fmi_export::ValueReference;
    pub const TIME: ValueReference = 0;
    /// `a0`..`a5`: `A0 + k`.
    pub const A0: ValueReference = 1;
    /// `c0`..`c5`: `C0 + k`.
    pub const C0: ValueReference = 7;
    pub const KS: ValueReference = 13;
    pub const KP: ValueReference = 14;
    /// `bearing_<axis>` inputs: `INPUT + axis`.
    pub const INPUT: ValueReference = 100;
    /// `current_<axis>` outputs: `CURRENT + axis`.
    pub const CURRENT: ValueReference = 200;
    /// `x_<axis>_<k>` outputs: `STATE + 6 axis + (k - 1)`.
    pub const STATE: ValueReference = 300;
}

const COEF_UNITS: [&str; 6] = ["1/s6", "1/s5", "1/s4", "1/s3", "1/s2", "1/s"];

/// Default coefficients: the project's controller design
/// (`rotor_core::controller::ControllerDesign::default()`, docs/design.md#controller),
/// and the gains of the default rotor file (Table 2).
pub fn default_transfer_function() -> TransferFunction6 {
    ControllerDesign::default().transfer_function()
}

static VARIABLES: StaticTable<Vec<Variable>> = StaticTable::new(|| {
    let tf = default_transfer_function();
    let amb = RotorSpec::default().amb;
    let mut v = vec![Variable::time(vr::TIME)];
    for (k, unit) in COEF_UNITS.iter().enumerate() {
        v.push(
            Variable::f64(format!("a{k}"), vr::A0 + k as u32)
                .parameter()
                .unit(*unit)
                .start_f64(tf.denominator[k])
                .description(format!(
                    "Denominator coefficient a{k} of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable"
                )),
        );
    }
    for (k, unit) in COEF_UNITS.iter().enumerate() {
        v.push(
            Variable::f64(format!("c{k}"), vr::C0 + k as u32)
                .parameter()
                .unit(*unit)
                .start_f64(tf.numerator[k])
                .description(format!(
                    "Numerator coefficient c{k} of G(s), Eq. (4); all four axes"
                )),
        );
    }
    v.push(
        Variable::f64("sensor_gain_v_m", vr::KS)
            .parameter()
            .unit("V/m")
            .start_f64(amb.sensor_gain_v_m)
            .description("Sensor gain ks (in B of Eq. 8), Table 2; all four axes; non-zero"),
    );
    v.push(
        Variable::f64("amplifier_gain_a_v", vr::KP)
            .parameter()
            .unit("A/V")
            .start_f64(amb.amplifier_gain_a_v)
            .description("Power amplifier gain kp: control current = kp * controller voltage, Table 2; all four axes"),
    );
    for (i, axis) in AXES.iter().enumerate() {
        v.push(
            Variable::f64(format!("bearing_{axis}"), vr::INPUT + i as u32)
                .input()
                .unit("m")
                .start_f64(0.0)
                .description(format!(
                    "Measured rotor displacement at the {axis} bearing sensor (held constant over each step)"
                )),
        );
    }
    for (i, axis) in AXES.iter().enumerate() {
        v.push(
            Variable::f64(format!("current_{axis}"), vr::CURRENT + i as u32)
                .output()
                .unit("A")
                .depends_on(&[])
                .initially_depends_on(&[])
                .description(format!(
                    "Control current of the {axis} bearing coil, kp (c~5 x1 + ... + c~0 x6), from the state at the end of the step"
                )),
        );
    }
    for (i, axis) in AXES.iter().enumerate() {
        for k in 1..=6 {
            let what = if k == 1 {
                "x1' = w0 (ks y - a~5 x1 - ... - a~0 x6)".to_string()
            } else {
                format!("x{k}' = w0 x{}", k - 1)
            };
            v.push(
                Variable::f64(format!("x_{axis}_{k}"), vr::STATE + 6 * i as u32 + (k - 1) as u32)
                    .output()
                    .unit("V")
                    .depends_on(&[])
                    .initially_depends_on(&[])
                    .description(format!(
                        "Controller state {k} of axis {axis}: d^{} w / d tau^{} in normalised time tau = w0 t, w0 = a0^(1/6) ({what}; physical-time state = this / w0^{k}); starts at 0",
                        6 - k,
                        6 - k
                    )),
            );
        }
    }
    v
});

/// Bytes of a serialized state: format tag, 14 parameters, 4 inputs, 24 states.
const STATE_FORMAT: u32 = 2;
const N_SERIAL: usize = 14 + 4 + 24;

/// The controller model behind the FMU.
pub struct AmbController {
    tf: TransferFunction6,
    ks: f64,
    kp: f64,
    input_m: [f64; 4],
    /// Built at the end of initialization (and on restoring a state);
    /// before that the state is zero.
    stepper: Option<ControllerStepper>,
    /// Largest communication step the exact step can take ([`exact_step_limit`]).
    max_step_s: f64,
}

/// `||A h||` beyond which a step is refused: the exact step's matrix
/// exponential (scaling and squaring, which forms `(A h)^6`) would
/// overflow, and `rotor_core`'s `expm` then never ends (found by
/// tests/python/test_fuzz.py with `h = 1e308`).
const MAX_EXPONENT_NORM: f64 = 1e30;

/// The largest `h` for which `[A B] h` stays below [`MAX_EXPONENT_NORM`] in a
/// crude norm (dimension times largest entry); 0 if not finite.
fn exact_step_limit(ss: &ControllerStateSpace) -> f64 {
    let max_abs = ss.a.iter().chain(ss.b.iter()).fold(0.0f64, |a, &x| {
        if x.is_finite() {
            a.max(x.abs())
        } else {
            f64::INFINITY
        }
    });
    let scale = max_abs * (ss.a.nrows() + ss.b.ncols()) as f64;
    if scale.is_finite() {
        MAX_EXPONENT_NORM / scale
    } else {
        0.0
    }
}

/// The FMU name of a `controller.*` field of a rotor_core error.
fn fmu_name(field: &str) -> String {
    let index = |s: &str| s.trim_end_matches(']').parse::<usize>().ok();
    if let Some(i) = field.strip_prefix("controller.numerator[").and_then(index) {
        format!("c{i}")
    } else if let Some(i) = field
        .strip_prefix("controller.denominator[")
        .and_then(index)
    {
        format!("a{i}")
    } else if field == "controller.denominator" {
        "a0..a5".into()
    } else {
        field.into()
    }
}

impl AmbController {
    fn build(&self) -> Result<(ControllerStepper, f64), ModelError> {
        let spec = ControllerSpec {
            numerator: Some(self.tf.numerator),
            denominator: Some(self.tf.denominator),
            design: None,
        };
        let tf = spec.transfer_function().map_err(|e| match e {
            RotorError::InvalidParameter {
                field,
                value,
                reason,
            } => ModelError::invalid(&fmu_name(&field), value, &reason),
            other => ModelError::Error(other.to_string()),
        })?;
        if self.ks == 0.0 || !self.ks.is_finite() {
            return Err(ModelError::invalid(
                "sensor_gain_v_m",
                self.ks,
                "the sensor gain must be finite and non-zero",
            ));
        }
        let ss = ControllerStateSpace::new(&tf, self.ks, self.kp);
        let limit = exact_step_limit(&ss);
        Ok((ControllerStepper::new(ss), limit))
    }

    fn states(&self) -> [f64; 24] {
        match &self.stepper {
            Some(s) => s.states().try_into().expect("24 controller states"),
            None => [0.0; 24],
        }
    }

    fn currents(&self) -> [f64; 4] {
        self.stepper
            .as_ref()
            .map(|s| s.currents_a())
            .unwrap_or([0.0; 4])
    }
}

impl FmuModel for AmbController {
    const MODEL_NAME: &'static str = "AmbController";
    const DESCRIPTION: &'static str =
        "Four-axis 6th-order AMB controller (axes y1, y4, z1, z4): bearing displacements [m] in, coil control currents [A] and the 24 controller states out; exact zero-order-hold step";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");

    fn variables() -> &'static [Variable] {
        &VARIABLES
    }

    fn default_experiment() -> Option<DefaultExperiment> {
        Some(DefaultExperiment {
            start_time: 0.0,
            stop_time: 0.1,
            step_size: 1e-4,
        })
    }

    fn new(_log: &Logger) -> Self {
        let amb = RotorSpec::default().amb;
        AmbController {
            tf: default_transfer_function(),
            ks: amb.sensor_gain_v_m,
            kp: amb.amplifier_gain_a_v,
            input_m: [0.0; 4],
            stepper: None,
            max_step_s: 0.0,
        }
    }

    fn get_f64(&self, r: ValueReference) -> Result<f64, ModelError> {
        // The outputs a master reads every step first.
        if (vr::CURRENT..vr::CURRENT + 4).contains(&r) {
            return Ok(self.currents()[(r - vr::CURRENT) as usize]);
        }
        Ok(match r {
            r if (vr::A0..vr::A0 + 6).contains(&r) => self.tf.denominator[(r - vr::A0) as usize],
            r if (vr::C0..vr::C0 + 6).contains(&r) => self.tf.numerator[(r - vr::C0) as usize],
            vr::KS => self.ks,
            vr::KP => self.kp,
            r if (vr::INPUT..vr::INPUT + 4).contains(&r) => self.input_m[(r - vr::INPUT) as usize],
            r if (vr::STATE..vr::STATE + 24).contains(&r) => {
                self.states()[(r - vr::STATE) as usize]
            }
            r => return Err(ModelError::unknown_vr(r, "Float64")),
        })
    }

    fn set_f64(&mut self, r: ValueReference, v: f64) -> Result<(), ModelError> {
        // The inputs a master sets every step first.
        if (vr::INPUT..vr::INPUT + 4).contains(&r) {
            self.input_m[(r - vr::INPUT) as usize] = v;
            if let Some(s) = &mut self.stepper {
                s.set_input(self.input_m);
            }
            return Ok(());
        }
        match r {
            r if (vr::A0..vr::A0 + 6).contains(&r) => {
                self.tf.denominator[(r - vr::A0) as usize] = v
            }
            r if (vr::C0..vr::C0 + 6).contains(&r) => self.tf.numerator[(r - vr::C0) as usize] = v,
            vr::KS => self.ks = v,
            vr::KP => self.kp = v,
            r => return Err(ModelError::unknown_vr(r, "Float64 parameter or input")),
        }
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        let (mut stepper, max_step_s) = self.build()?;
        stepper.set_input(self.input_m);
        self.stepper = Some(stepper);
        self.max_step_s = max_step_s;
        log.event(&format!(
            "controller ready: a = {:?}, c = {:?}, ks = {} V/m, kp = {} A/V, w0 = {} rad/s",
            self.tf.denominator,
            self.tf.numerator,
            self.ks,
            self.kp,
            self.tf.time_scale()
        ));
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &Logger) -> Result<(), ModelError> {
        let s = self
            .stepper
            .as_mut()
            .ok_or_else(|| ModelError::Error("controller not initialized".into()))?;
        ModelError::check_step_size(h, self.max_step_s, "controller")?;
        s.step(h).map_err(|e| ModelError::Error(e.to_string()))
    }

    fn serialize_state(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(5 + 8 * N_SERIAL);
        out.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        out.push(self.stepper.is_some() as u8);
        let gains = [self.ks, self.kp];
        let states = self.states();
        let values = self
            .tf
            .denominator
            .iter()
            .chain(self.tf.numerator.iter())
            .chain(gains.iter())
            .chain(self.input_m.iter())
            .chain(states.iter());
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        if bytes.len() != 5 + 8 * N_SERIAL
            || bytes[..4] != STATE_FORMAT.to_le_bytes()
            || bytes[4] > 1
        {
            return Err(ModelError::Error(format!(
                "controller state: expected format {STATE_FORMAT} with {} bytes, got {} bytes",
                5 + 8 * N_SERIAL,
                bytes.len()
            )));
        }
        let f: Vec<f64> = bytes[5..]
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        if !f.iter().all(|v| v.is_finite()) {
            // A set refuses non-finite values; so does a corrupted image.
            return Err(ModelError::Error(
                "controller state: non-finite value in the serialized state".into(),
            ));
        }
        let mut next = AmbController {
            tf: TransferFunction6 {
                denominator: f[0..6].try_into().unwrap(),
                numerator: f[6..12].try_into().unwrap(),
            },
            ks: f[12],
            kp: f[13],
            input_m: f[14..18].try_into().unwrap(),
            stepper: None,
            max_step_s: 0.0,
        };
        if bytes[4] == 1 {
            // Rebuilt from the saved coefficients (deterministic: the same bits).
            let mut s = match &self.stepper {
                Some(s)
                    if self.tf == next.tf
                        && self.ks.to_bits() == next.ks.to_bits()
                        && self.kp.to_bits() == next.kp.to_bits() =>
                {
                    next.max_step_s = self.max_step_s;
                    s.clone()
                }
                _ => {
                    let (s, max_step_s) = next.build()?;
                    next.max_step_s = max_step_s;
                    s
                }
            };
            s.set_input(next.input_m);
            s.set_states(&f[18..42])
                .map_err(|e| ModelError::Error(e.to_string()))?;
            next.stepper = Some(s);
        }
        *self = next;
        Ok(())
    }
}

free_at_unload!(VARIABLES);
export_fmi2!(AmbController);
export_fmi3!(AmbController);

#[cfg(test)]
mod tests;
