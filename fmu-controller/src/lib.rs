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
//! from the state at the end of the step: no direct feedthrough from the
//! displacements.
//!
//! **The AMB as exciter (ISO 14839-3).** A test current is added to each
//! axis' control current, where the standard injects between controller and
//! power amplifier: `current = kp (c~ x) + injected`, with
//! `injected = excitation_<axis>` (an input, direct feedthrough) plus, on
//! the axis `excitation_axis` (or the axes of `excitation_axes`, a
//! multisine's lines dealt to them in turn), the built-in generator
//! (`rotor_core::excitation`: multisine, logarithmic sweep or PRBS),
//! evaluated at the end of each step. `injected_<axis>` reports it, so the
//! ratio of `current_<axis>` to `injected_<axis>` is the axis' sensitivity
//! function `1/(1 + L)` with the loop broken at the current.

use fmi_export::Value;
use fmi_export::{
    export_fmi2, export_fmi3, free_at_unload, DefaultExperiment, FmuModel, Logger, ModelError,
    StaticTable, ValueReference, Variable,
};
use rotor_core::controller::{
    ControllerDesign, ControllerSpec, ControllerStateSpace, TransferFunction6,
};
use rotor_core::excitation::{ExcitationKind, ExcitationSpec, Generator};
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
    /// The generator: kind, axis, lines (Int32), seed (UInt64), then the
    /// Float64 amplitude, band, period and the current limit; the axes'
    /// mask (Int32) came later.
    pub const EXC_KIND: ValueReference = 15;
    pub const EXC_AXIS: ValueReference = 16;
    pub const EXC_LINES: ValueReference = 17;
    pub const EXC_SEED: ValueReference = 18;
    pub const EXC_AMPLITUDE: ValueReference = 19;
    pub const EXC_F_MIN: ValueReference = 20;
    pub const EXC_F_MAX: ValueReference = 21;
    pub const EXC_PERIOD: ValueReference = 22;
    pub const CURRENT_LIMIT: ValueReference = 23;
    pub const EXC_AXES: ValueReference = 24;
    /// `bearing_<axis>` inputs: `INPUT + axis`.
    pub const INPUT: ValueReference = 100;
    /// `excitation_<axis>` inputs: `EXCITATION + axis`.
    pub const EXCITATION: ValueReference = 110;
    /// `current_<axis>` outputs: `CURRENT + axis`.
    pub const CURRENT: ValueReference = 200;
    /// `injected_<axis>` outputs: `INJECTED + axis`.
    pub const INJECTED: ValueReference = 210;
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
    let exc = ExcitationSpec::default();
    v.push(
        Variable::i32("excitation_kind", vr::EXC_KIND)
            .parameter()
            .start(Value::I32(exc.kind.code()))
            .min(Value::I32(0))
            .max(Value::I32(3))
            .description("Built-in test-signal generator (ISO 14839-3 excitation): 0 off, 1 multisine (random phases), 2 logarithmic sweep, 3 PRBS; periodic in excitation_period_s"),
    );
    v.push(
        Variable::i32("excitation_axis", vr::EXC_AXIS)
            .parameter()
            .start(Value::I32(exc.axis as i32))
            .min(Value::I32(0))
            .max(Value::I32(3))
            .description(
                "Axis the generator drives: 0 y1, 1 y4, 2 z1, 3 z4 (when excitation_axes is 0)",
            ),
    );
    v.push(
        Variable::i32("excitation_axes", vr::EXC_AXES)
            .parameter()
            .start(Value::I32(exc.axes as i32))
            .min(Value::I32(0))
            .max(Value::I32(15))
            .description("Several axes at once (multisine only): sum of 1 y1, 2 y4, 4 z1, 8 z4; the lines are dealt to them in turn from the lowest, so each line is excited on one axis, each axis' signal at excitation_amplitude_a peak; 0: excitation_axis alone [1]"),
    );
    v.push(
        Variable::i32("excitation_lines", vr::EXC_LINES)
            .parameter()
            .start(Value::I32(exc.lines as i32))
            .min(Value::I32(1))
            .description("Multisine: at most this many lines, harmonics of 1/excitation_period_s in the band (log-spaced when the band holds more) [1]"),
    );
    v.push(
        Variable::u64("excitation_seed", vr::EXC_SEED)
            .parameter()
            .start(Value::U64(exc.seed))
            .description("Seed of the multisine phases and of the PRBS start state [1]"),
    );
    for (name, r, unit, start, what) in [
        ("excitation_amplitude_a", vr::EXC_AMPLITUDE, "A", exc.amplitude_a, "Peak of the generated test current; at most current_limit_a"),
        ("excitation_f_min_hz", vr::EXC_F_MIN, "Hz", exc.f_min_hz, "Lower edge of the excited band (sweep start)"),
        ("excitation_f_max_hz", vr::EXC_F_MAX, "Hz", exc.f_max_hz, "Upper edge of the excited band (sweep end; PRBS clock >= 2.5 times it)"),
        ("excitation_period_s", vr::EXC_PERIOD, "s", exc.period_s, "Period of the test signal: lines on multiples of 1/period; a whole number of communication steps for leakage-free averaging"),
        ("current_limit_a", vr::CURRENT_LIMIT, "A", RotorSpec::default().amb.bias_current_a, "Largest test-current peak accepted: the bias current ib (Table 2), beyond which one magnet's coil current would turn negative"),
    ] {
        v.push(
            Variable::f64(name, r)
                .parameter()
                .unit(unit)
                .start_f64(start)
                .description(what),
        );
    }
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
            Variable::f64(format!("excitation_{axis}"), vr::EXCITATION + i as u32)
                .input()
                .unit("A")
                .start_f64(0.0)
                .description(format!(
                    "External test current added to the {axis} control current (ISO 14839-3 injection point: controller output); passes straight to current_{axis}"
                )),
        );
    }
    for (i, axis) in AXES.iter().enumerate() {
        let ex = vr::EXCITATION + i as u32;
        v.push(
            Variable::f64(format!("current_{axis}"), vr::CURRENT + i as u32)
                .output()
                .unit("A")
                .depends_on(&[ex])
                .initially_depends_on(&[ex])
                .description(format!(
                    "Control current of the {axis} bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_{axis}"
                )),
        );
    }
    for (i, axis) in AXES.iter().enumerate() {
        let ex = vr::EXCITATION + i as u32;
        v.push(
            Variable::f64(format!("injected_{axis}"), vr::INJECTED + i as u32)
                .output()
                .unit("A")
                .depends_on(&[ex])
                .initially_depends_on(&[ex])
                .description(format!(
                    "Test current injected on the {axis} axis: excitation_{axis} plus the built-in generator at the current time (0 when off); current_{axis} / injected_{axis} is the sensitivity function"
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

/// Serialized state: format tag, initialised flag, then [`N_SERIAL_F64`]
/// Float64 (14 parameters, 4 displacements, 24 states, 4 excitation inputs,
/// the generator's 5 reals, the clock) and the generator's 5 integers as
/// 8 bytes each.
const STATE_FORMAT: u32 = 4;
const N_SERIAL_F64: usize = 14 + 4 + 24 + 4 + 5 + 1;
const N_SERIAL_INT: usize = 5;
const SERIAL_BYTES: usize = 5 + 8 * (N_SERIAL_F64 + N_SERIAL_INT);

/// The controller model behind the FMU.
pub struct AmbController {
    tf: TransferFunction6,
    ks: f64,
    kp: f64,
    input_m: [f64; 4],
    /// `excitation_<axis>` [A].
    excitation_a: [f64; 4],
    excitation: ExcitationSpec,
    current_limit_a: f64,
    /// Time of the last communication point [s] (the generator's clock).
    time_s: f64,
    /// Built at the end of initialization (and on restoring a state);
    /// before that the state is zero.
    stepper: Option<ControllerStepper>,
    generator: Option<Generator>,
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

    /// `injected_<axis>`: the external input plus the generator now.
    fn injected(&self, axis: usize) -> f64 {
        let generated = self
            .generator
            .as_ref()
            .map_or(0.0, |g| g.on_axis_a(axis, self.time_s));
        self.excitation_a[axis] + generated
    }

    /// `current_<axis>`: the controller's current plus `injected_<axis>`
    /// (the generator is evaluated for its own axis only).
    fn current(&self, axis: usize) -> f64 {
        let control = self.stepper.as_ref().map_or(0.0, |s| s.currents_a()[axis]);
        control + self.injected(axis)
    }

    fn generator(&self) -> Result<Generator, ModelError> {
        self.excitation
            .generator(self.current_limit_a)
            .map_err(|e| match e {
                RotorError::InvalidParameter {
                    field,
                    value,
                    reason,
                } => ModelError::invalid(&field, value, &reason),
                other => ModelError::Error(other.to_string()),
            })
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
            excitation_a: [0.0; 4],
            excitation: ExcitationSpec::default(),
            current_limit_a: amb.bias_current_a,
            time_s: 0.0,
            stepper: None,
            generator: None,
            max_step_s: 0.0,
        }
    }

    fn get_f64(&self, r: ValueReference) -> Result<f64, ModelError> {
        // The outputs a master reads every step first.
        if (vr::CURRENT..vr::CURRENT + 4).contains(&r) {
            return Ok(self.current((r - vr::CURRENT) as usize));
        }
        Ok(match r {
            r if (vr::INJECTED..vr::INJECTED + 4).contains(&r) => {
                self.injected((r - vr::INJECTED) as usize)
            }
            r if (vr::EXCITATION..vr::EXCITATION + 4).contains(&r) => {
                self.excitation_a[(r - vr::EXCITATION) as usize]
            }
            vr::EXC_AMPLITUDE => self.excitation.amplitude_a,
            vr::EXC_F_MIN => self.excitation.f_min_hz,
            vr::EXC_F_MAX => self.excitation.f_max_hz,
            vr::EXC_PERIOD => self.excitation.period_s,
            vr::CURRENT_LIMIT => self.current_limit_a,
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
            r if (vr::EXCITATION..vr::EXCITATION + 4).contains(&r) => {
                self.excitation_a[(r - vr::EXCITATION) as usize] = v
            }
            vr::EXC_AMPLITUDE => self.excitation.amplitude_a = v,
            vr::EXC_F_MIN => self.excitation.f_min_hz = v,
            vr::EXC_F_MAX => self.excitation.f_max_hz = v,
            vr::EXC_PERIOD => self.excitation.period_s = v,
            vr::CURRENT_LIMIT => self.current_limit_a = v,
            r => return Err(ModelError::unknown_vr(r, "Float64 parameter or input")),
        }
        Ok(())
    }

    fn get_i32(&self, r: ValueReference) -> Result<i32, ModelError> {
        Ok(match r {
            vr::EXC_KIND => self.excitation.kind.code(),
            vr::EXC_AXIS => self.excitation.axis as i32,
            vr::EXC_AXES => self.excitation.axes as i32,
            vr::EXC_LINES => self.excitation.lines as i32,
            r => return Err(ModelError::unknown_vr(r, "Int32")),
        })
    }

    fn set_i32(&mut self, r: ValueReference, v: i32) -> Result<(), ModelError> {
        // The table's min/max keep kind and axis in range, lines >= 1.
        match r {
            vr::EXC_KIND => {
                self.excitation.kind = ExcitationKind::from_code(v)
                    .map_err(|e| ModelError::invalid("excitation_kind", v, &e.to_string()))?
            }
            vr::EXC_AXIS => self.excitation.axis = v.clamp(0, 3) as usize,
            vr::EXC_AXES => self.excitation.axes = v.clamp(0, 15) as u8,
            vr::EXC_LINES => self.excitation.lines = v.max(1) as u32,
            r => return Err(ModelError::unknown_vr(r, "Int32")),
        }
        Ok(())
    }

    fn get_u64(&self, r: ValueReference) -> Result<u64, ModelError> {
        match r {
            vr::EXC_SEED => Ok(self.excitation.seed),
            r => Err(ModelError::unknown_vr(r, "UInt64")),
        }
    }

    fn set_u64(&mut self, r: ValueReference, v: u64) -> Result<(), ModelError> {
        match r {
            vr::EXC_SEED => self.excitation.seed = v,
            r => return Err(ModelError::unknown_vr(r, "UInt64")),
        }
        Ok(())
    }

    fn enter_initialization(&mut self, start_time: f64, _log: &Logger) -> Result<(), ModelError> {
        self.time_s = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        let (mut stepper, max_step_s) = self.build()?;
        let generator = self.generator()?;
        stepper.set_input(self.input_m);
        self.stepper = Some(stepper);
        self.max_step_s = max_step_s;
        if generator.is_on() {
            let e = generator.spec();
            log.event(&format!(
                "test signal: {} on {}, {} A peak, {}-{} Hz, period {} s",
                e.kind.name(),
                e.excited_axes()
                    .iter()
                    .map(|&a| AXES[a])
                    .collect::<Vec<_>>()
                    .join(", "),
                e.amplitude_a,
                e.f_min_hz,
                e.f_max_hz,
                e.period_s
            ));
        }
        self.generator = generator.is_on().then_some(generator);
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

    fn do_step(&mut self, t: f64, h: f64, _log: &Logger) -> Result<(), ModelError> {
        let s = self
            .stepper
            .as_mut()
            .ok_or_else(|| ModelError::Error("controller not initialized".into()))?;
        ModelError::check_step_size(h, self.max_step_s, "controller")?;
        s.step(h).map_err(|e| ModelError::Error(e.to_string()))?;
        // As rotor_core::stepper::SampledLoop: t_k + h.
        self.time_s = t + h;
        Ok(())
    }

    fn serialize_state(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(SERIAL_BYTES);
        out.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        out.push(self.stepper.is_some() as u8);
        let e = &self.excitation;
        let scalars = [
            self.ks,
            self.kp,
            e.amplitude_a,
            e.f_min_hz,
            e.f_max_hz,
            e.period_s,
            self.current_limit_a,
            self.time_s,
        ];
        let states = self.states();
        let values = self
            .tf
            .denominator
            .iter()
            .chain(self.tf.numerator.iter())
            .chain(scalars[..2].iter())
            .chain(self.input_m.iter())
            .chain(states.iter())
            .chain(self.excitation_a.iter())
            .chain(scalars[2..].iter());
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for i in [
            e.kind.code() as u64,
            e.axis as u64,
            e.lines as u64,
            e.seed,
            e.axes as u64,
        ] {
            out.extend_from_slice(&i.to_le_bytes());
        }
        out
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        if bytes.len() != SERIAL_BYTES || bytes[..4] != STATE_FORMAT.to_le_bytes() || bytes[4] > 1 {
            return Err(ModelError::Error(format!(
                "controller state: expected format {STATE_FORMAT} with {SERIAL_BYTES} bytes, got {} bytes",
                bytes.len()
            )));
        }
        let words: Vec<[u8; 8]> = bytes[5..]
            .chunks_exact(8)
            .map(|b| b.try_into().unwrap())
            .collect();
        let f: Vec<f64> = words[..N_SERIAL_F64]
            .iter()
            .map(|b| f64::from_le_bytes(*b))
            .collect();
        let n: Vec<u64> = words[N_SERIAL_F64..]
            .iter()
            .map(|b| u64::from_le_bytes(*b))
            .collect();
        if !f.iter().all(|v| v.is_finite()) {
            // A set refuses non-finite values; so does a corrupted image.
            return Err(ModelError::Error(
                "controller state: non-finite value in the serialized state".into(),
            ));
        }
        let corrupt =
            || ModelError::Error("controller state: generator settings out of range".into());
        let kind = i32::try_from(n[0])
            .ok()
            .and_then(|c| ExcitationKind::from_code(c).ok())
            .ok_or_else(corrupt)?;
        if n[1] > 3 || n[2] == 0 || n[2] > i32::MAX as u64 || n[4] > 15 {
            return Err(corrupt());
        }
        let mut next = AmbController {
            tf: TransferFunction6 {
                denominator: f[0..6].try_into().unwrap(),
                numerator: f[6..12].try_into().unwrap(),
            },
            ks: f[12],
            kp: f[13],
            input_m: f[14..18].try_into().unwrap(),
            excitation_a: f[42..46].try_into().unwrap(),
            excitation: ExcitationSpec {
                kind,
                axis: n[1] as usize,
                axes: n[4] as u8,
                amplitude_a: f[46],
                f_min_hz: f[47],
                f_max_hz: f[48],
                period_s: f[49],
                lines: n[2] as u32,
                seed: n[3],
            },
            current_limit_a: f[50],
            time_s: f[51],
            stepper: None,
            generator: None,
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
            let g = match &self.generator {
                Some(g) if *g.spec() == next.excitation => g.clone(),
                _ => next.generator()?,
            };
            next.generator = g.is_on().then_some(g);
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
