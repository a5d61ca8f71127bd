//! The version-independent engine behind both shims: state machine phase,
//! the checks the variable table implies, stepping, FMU state snapshots and
//! their serialization, panic containment.

mod fast;

use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::log::{Category, Logger, Status};
use crate::model::{FmuModel, ModelError};
use crate::token::{instantiation_token, token_tag};
use crate::variable::{
    validate_table, Causality, Value, ValueReference, VarType, Variability, Variable,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

/// Where an instance is in the standards' state machines (Co-Simulation).
/// `Step` is FMI 2 "stepComplete" and FMI 3 "Step Mode".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    Initialization,
    Step,
    /// FMI 2 "stepFailed" (a step returned Discard).
    StepFailed,
    Terminated,
    /// A model computation returned Error: only reset, free, get and state
    /// functions remain.
    Error,
    /// Unusable: only free.
    Fatal,
}

pub(crate) const MAGIC_FMI2: u64 = 0x524f_544f_5246_4d32; // "ROTORFM2"
pub(crate) const MAGIC_FMI3: u64 = 0x524f_544f_5246_4d33; // "ROTORFM3"
const MAGIC_STATE: u64 = 0x524f_544f_5253_5441; // "ROTORSTA"
const SERIAL_MAGIC: &[u8; 8] = b"FMUSTATE";
const SERIAL_FORMAT: u32 = 1;

/// One FMU instance. `#[repr(C)]` with the magic first, so that a pointer
/// of the other FMI version (or garbage that is still readable) is refused.
#[repr(C)]
pub struct Instance<M: FmuModel> {
    magic: u64,
    pub(crate) version: FmiVersion,
    pub(crate) phase: Phase,
    pub(crate) time: f64,
    pub(crate) logger: Logger,
    pub(crate) model: M,
    token_tag: u64,
    /// (value reference, index into the table), sorted by value reference.
    index: Vec<(ValueReference, usize)>,
    /// Table index by value reference (`NO_VARIABLE` where there is none)
    /// when the value references are small: O(1) lookups on every get/set
    /// (the binary search was ~4 % of a plant step, fmu-rotor/examples/fmi_overhead.rs).
    dense: Vec<u32>,
    /// Float64 get/set fast path, by value reference like `dense`.
    fast: Vec<fast::FastF64>,
}

const NO_VARIABLE: u32 = u32::MAX;
/// Largest value reference for which the dense index is built.
const DENSE_LIMIT: ValueReference = 1 << 16;

/// A saved FMU state (`fmi2FMUstate` / `fmi3FMUState` points at one).
#[repr(C)]
pub struct Snapshot {
    magic: u64,
    token_tag: u64,
    time: f64,
    model: Vec<u8>,
}

impl Snapshot {
    /// # Safety
    /// `p` must be null or point at memory that is readable as a Snapshot.
    pub(crate) unsafe fn from_ptr<'a>(p: *mut std::ffi::c_void) -> Option<&'a mut Snapshot> {
        let s = (p as *mut Snapshot).as_mut()?;
        (s.magic == MAGIC_STATE).then_some(s)
    }
}

pub(crate) fn panic_message(e: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = e.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = e.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

fn phase_name(p: Phase, v: FmiVersion) -> &'static str {
    match (p, v) {
        (Phase::Instantiated, _) => "Instantiated",
        (Phase::Initialization, _) => "Initialization Mode",
        (Phase::Step, FmiVersion::Fmi2) => "stepComplete",
        (Phase::Step, FmiVersion::Fmi3) => "Step Mode",
        (Phase::StepFailed, _) => "stepFailed",
        (Phase::Terminated, _) => "Terminated",
        (Phase::Error, _) => "Error",
        (Phase::Fatal, _) => "Fatal",
    }
}

impl<M: FmuModel> Instance<M> {
    pub(crate) fn new(version: FmiVersion, logger: Logger) -> Result<Box<Self>, String> {
        let vars = M::variables();
        let problems = validate_table(vars);
        if !problems.is_empty() {
            return Err(format!("invalid variable table: {}", problems.join("; ")));
        }
        let mut index: Vec<(ValueReference, usize)> =
            vars.iter().enumerate().map(|(i, v)| (v.vr, i)).collect();
        index.sort_unstable();
        let dense = match index.last() {
            Some(&(max, _)) if max < DENSE_LIMIT => {
                let mut d = vec![NO_VARIABLE; max as usize + 1];
                for &(vr, i) in &index {
                    d[vr as usize] = i as u32;
                }
                d
            }
            _ => Vec::new(),
        };
        let fast = fast::fast_table(vars, &dense);
        let model = M::new(&logger);
        let mut inst = Box::new(Instance {
            magic: match version {
                FmiVersion::Fmi2 => MAGIC_FMI2,
                FmiVersion::Fmi3 => MAGIC_FMI3,
            },
            version,
            phase: Phase::Instantiated,
            time: 0.0,
            logger,
            model,
            token_tag: token_tag(&instantiation_token::<M>()),
            index,
            dense,
            fast,
        });
        inst.apply_start_values()
            .map_err(|e| format!("applying start values: {e}"))?;
        Ok(inst)
    }

    /// # Safety
    /// `p` must be null or point at memory readable as an `Instance<M>`
    /// (what `fmi*Instantiate` returned, not yet freed).
    pub(crate) unsafe fn from_ptr<'a>(
        p: *mut std::ffi::c_void,
        version: FmiVersion,
    ) -> Option<&'a mut Self> {
        let inst = (p as *mut Self).as_mut()?;
        let want = match version {
            FmiVersion::Fmi2 => MAGIC_FMI2,
            FmiVersion::Fmi3 => MAGIC_FMI3,
        };
        (inst.magic == want).then_some(inst)
    }

    /// Clears the magic before the memory is released.
    pub(crate) fn invalidate(&mut self) {
        self.magic = 0;
    }

    fn apply_start_values(&mut self) -> Result<(), ModelError> {
        for v in M::variables() {
            if !matches!(v.causality, Causality::Parameter | Causality::Input) {
                continue;
            }
            if let Some(s) = v.start {
                self.model_set(v, s)?;
            }
        }
        Ok(())
    }

    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    pub(crate) fn log_error(&self, text: &str) {
        self.logger.log(Status::Error, Category::StatusError, text);
    }

    /// Runs one FMI call: traces it, refuses it in `Fatal`, contains panics.
    pub(crate) fn guard(&mut self, func: &str, body: impl FnOnce(&mut Self) -> Status) -> Status {
        if self.logger.enabled(Category::Calls) {
            self.logger.log(Status::Ok, Category::Calls, func);
        }
        if self.phase == Phase::Fatal {
            self.log_error(&format!(
                "{func}: the instance is in the Fatal state; only FreeInstance is possible"
            ));
            return Status::Error;
        }
        match catch_unwind(AssertUnwindSafe(|| body(self))) {
            Ok(s) => s,
            Err(e) => {
                self.phase = Phase::Fatal;
                self.logger.log(
                    Status::Fatal,
                    Category::StatusFatal,
                    &format!("{func}: internal error (panic): {}", panic_message(&*e)),
                );
                Status::Fatal
            }
        }
    }

    /// Refuses a call outside the allowed phases.
    pub(crate) fn allow(&self, func: &str, allowed: &[Phase]) -> Result<(), Status> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            self.log_error(&format!(
                "{func}: not allowed in state {}",
                phase_name(self.phase, self.version)
            ));
            Err(Status::Error)
        }
    }

    /// Reports a model failure; `Error` and `Fatal` move the state machine.
    pub(crate) fn model_failed(
        &mut self,
        func: &str,
        e: ModelError,
        discard_phase: Option<Phase>,
    ) -> Status {
        match e {
            ModelError::Error(m) => {
                self.log_error(&format!("{func}: {m}"));
                self.phase = Phase::Error;
                Status::Error
            }
            ModelError::Discard(m) => {
                self.logger.log(
                    Status::Discard,
                    Category::StatusDiscard,
                    &format!("{func}: {m}"),
                );
                if let Some(p) = discard_phase {
                    self.phase = p;
                }
                Status::Discard
            }
            ModelError::Fatal(m) => {
                self.logger.log(
                    Status::Fatal,
                    Category::StatusFatal,
                    &format!("{func}: {m}"),
                );
                self.phase = Phase::Fatal;
                Status::Fatal
            }
        }
    }

    #[inline]
    pub(crate) fn variable(&self, vr: ValueReference) -> Option<&'static Variable> {
        let vars = M::variables();
        if !self.dense.is_empty() {
            return match self.dense.get(vr as usize) {
                Some(&i) if i != NO_VARIABLE => Some(&vars[i as usize]),
                _ => None,
            };
        }
        self.index
            .binary_search_by_key(&vr, |(v, _)| *v)
            .ok()
            .map(|i| &vars[self.index[i].1])
    }

    /// The table entry for `vr` if it is of one of the `accepted` types.
    #[inline]
    fn lookup(
        &self,
        func: &str,
        vr: ValueReference,
        accepted: &[VarType],
        type_name: &str,
    ) -> Result<&'static Variable, Status> {
        match self.variable(vr) {
            Some(v) if accepted.contains(&v.ty) => Ok(v),
            other => Err(self.lookup_failed(func, vr, other, type_name)),
        }
    }

    /// The error path of [`Self::lookup`], out of line (the hot path is a
    /// few instructions per value).
    #[cold]
    #[inline(never)]
    fn lookup_failed(
        &self,
        func: &str,
        vr: ValueReference,
        found: Option<&'static Variable>,
        type_name: &str,
    ) -> Status {
        match found {
            Some(v) => self.log_error(&format!(
                "{func}: value reference {vr} (`{}`) is not of type {type_name}",
                v.name
            )),
            None => self.log_error(&format!("{func}: unknown value reference {vr}")),
        }
        Status::Error
    }

    #[inline]
    fn model_get(&self, v: &Variable) -> Result<Value, ModelError> {
        if v.causality == Causality::Independent {
            return Ok(Value::F64(self.time));
        }
        Ok(match v.ty {
            VarType::Float64 => Value::F64(self.model.get_f64(v.vr)?),
            VarType::Int32 => Value::I32(self.model.get_i32(v.vr)?),
            VarType::UInt64 => Value::U64(self.model.get_u64(v.vr)?),
            VarType::Boolean => Value::Bool(self.model.get_bool(v.vr)?),
        })
    }

    fn model_set(&mut self, v: &Variable, value: Value) -> Result<(), ModelError> {
        match value {
            Value::F64(x) => self.model.set_f64(v.vr, x),
            Value::I32(x) => self.model.set_i32(v.vr, x),
            Value::U64(x) => self.model.set_u64(v.vr, x),
            Value::Bool(x) => self.model.set_bool(v.vr, x),
        }
    }

    /// Reads the variables `vrs` into `out` (same length, checked by caller),
    /// converting each value with `convert`.
    pub(crate) fn get_values<T>(
        &mut self,
        func: &str,
        vrs: &[ValueReference],
        out: &mut [T],
        accepted: &[VarType],
        type_name: &str,
        convert: impl Fn(&Variable, Value) -> Result<T, String>,
    ) -> Status {
        if let Err(s) = self.allow(
            func,
            &[
                Phase::Initialization,
                Phase::Step,
                Phase::StepFailed,
                Phase::Terminated,
                Phase::Error,
            ],
        ) {
            return s;
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let v = match self.lookup(func, *vr, accepted, type_name) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let value = match self.model_get(v) {
                Ok(x) => x,
                Err(e) => {
                    self.log_error(&format!("{func}: `{}`: {e}", v.name));
                    return Status::Error;
                }
            };
            match convert(v, value) {
                Ok(x) => *slot = x,
                Err(m) => {
                    self.log_error(&format!("{func}: `{}`: {m}", v.name));
                    return Status::Error;
                }
            }
        }
        Status::Ok
    }

    /// Whether `v` may be set now (causality/variability vs. phase).
    #[inline]
    fn settable(&self, v: &Variable) -> Result<(), String> {
        let ok = match self.phase {
            Phase::Instantiated | Phase::Initialization => {
                matches!(v.causality, Causality::Parameter | Causality::Input)
            }
            Phase::Step => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter
                        && v.variability == Variability::Tunable)
            }
            _ => false,
        };
        if ok {
            return Ok(());
        }
        Err(self.not_settable(v))
    }

    #[cold]
    #[inline(never)]
    fn not_settable(&self, v: &Variable) -> String {
        match (v.causality, v.variability, self.phase) {
            (Causality::Parameter, Variability::Fixed, _) => {
                format!(
                    "`{}` is a fixed parameter: set it before initialization ends",
                    v.name
                )
            }
            (Causality::Parameter | Causality::Input, _, p) => {
                format!(
                    "`{}` cannot be set in state {}",
                    v.name,
                    phase_name(p, self.version)
                )
            }
            (c, _, _) => format!(
                "`{}` has causality {} and cannot be set",
                v.name,
                c.as_str()
            ),
        }
    }

    #[inline]
    fn check_range(v: &Variable, value: Value) -> Result<(), String> {
        if let Value::F64(x) = value {
            if !x.is_finite() {
                return Err(format!("`{}` = {x}: must be finite", v.name));
            }
        }
        let x = value.as_f64();
        if let Some(lo) = v.min {
            if x < lo.as_f64() {
                return Err(format!(
                    "`{}` = {}: below min = {}",
                    v.name,
                    value.xml(),
                    lo.xml()
                ));
            }
        }
        if let Some(hi) = v.max {
            if x > hi.as_f64() {
                return Err(format!(
                    "`{}` = {}: above max = {}",
                    v.name,
                    value.xml(),
                    hi.xml()
                ));
            }
        }
        Ok(())
    }

    /// Sets the variables `vrs` to `vals` after checking all of them (type,
    /// causality/variability in this phase, range); nothing is set when one
    /// check fails.
    pub(crate) fn set_values<T: Copy>(
        &mut self,
        func: &str,
        vrs: &[ValueReference],
        vals: &[T],
        accepted: &[VarType],
        type_name: &str,
        convert: impl Fn(&Variable, T) -> Result<Value, String>,
    ) -> Status {
        if let Err(s) = self.allow(
            func,
            &[Phase::Instantiated, Phase::Initialization, Phase::Step],
        ) {
            return s;
        }
        // Check all first, then set: no allocation per call (two cheap lookups).
        for (vr, x) in vrs.iter().zip(vals.iter()) {
            let v = match self.lookup(func, *vr, accepted, type_name) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(m) = convert(v, *x)
                .and_then(|value| self.settable(v).map(|_| value))
                .and_then(|value| Self::check_range(v, value))
            {
                self.log_error(&format!("{func}: {m}"));
                return Status::Error;
            }
        }
        for (vr, x) in vrs.iter().zip(vals.iter()) {
            // Both were checked above; a failure here cannot happen.
            let Some(v) = self.variable(*vr) else {
                return Status::Error;
            };
            let Ok(value) = convert(v, *x) else {
                return Status::Error;
            };
            if let Err(e) = self.model_set(v, value) {
                // A refusal by the model is a bad argument, not a broken instance.
                self.log_error(&format!("{func}: `{}`: {e}", v.name));
                return Status::Error;
            }
        }
        Status::Ok
    }

    pub(crate) fn enter_initialization(&mut self, func: &str, start_time: f64) -> Status {
        if let Err(s) = self.allow(func, &[Phase::Instantiated]) {
            return s;
        }
        if !start_time.is_finite() {
            self.log_error(&format!("{func}: startTime = {start_time} must be finite"));
            return Status::Error;
        }
        self.time = start_time;
        if let Err(e) = self.model.enter_initialization(start_time, &self.logger) {
            return self.model_failed(func, e, None);
        }
        self.phase = Phase::Initialization;
        Status::Ok
    }

    pub(crate) fn exit_initialization(&mut self, func: &str) -> Status {
        if let Err(s) = self.allow(func, &[Phase::Initialization]) {
            return s;
        }
        if let Err(e) = self.model.exit_initialization(&self.logger) {
            return self.model_failed(func, e, None);
        }
        self.phase = Phase::Step;
        self.logger
            .event(&format!("{func}: initialization done at t = {}", self.time));
        Status::Ok
    }

    /// One communication step from `t` to `t + h`.
    pub(crate) fn do_step(&mut self, func: &str, t: f64, h: f64) -> Status {
        if let Err(s) = self.allow(func, &[Phase::Step]) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            self.log_error(&format!(
                "{func}: communicationStepSize = {h} must be finite and > 0"
            ));
            return Status::Error;
        }
        // Relative to the time, not to h: with h = 1e308 any t would pass
        // (tests/python/test_fuzz.py).
        let tol = 1e-9 * t.abs().max(self.time.abs()).max(1e-3);
        if !t.is_finite() || (t - self.time).abs() > tol {
            self.log_error(&format!(
                "{func}: currentCommunicationPoint = {t} differs from the FMU's time {} (restore a state with SetFMUstate to go back)",
                self.time
            ));
            return Status::Error;
        }
        let discard_phase = match self.version {
            FmiVersion::Fmi2 => Some(Phase::StepFailed),
            FmiVersion::Fmi3 => None,
        };
        match self.model.do_step(t, h, &self.logger) {
            Ok(()) => {
                self.time = t + h;
                Status::Ok
            }
            Err(e) => self.model_failed(func, e, discard_phase),
        }
    }

    pub(crate) fn terminate(&mut self, func: &str, allowed: &[Phase]) -> Status {
        if let Err(s) = self.allow(func, allowed) {
            return s;
        }
        if let Err(e) = self.model.terminate(&self.logger) {
            return self.model_failed(func, e, None);
        }
        self.phase = Phase::Terminated;
        Status::Ok
    }

    pub(crate) fn reset(&mut self, func: &str) -> Status {
        // Every phase but Fatal (refused by `guard`).
        self.model.reset(&self.logger);
        self.time = 0.0;
        self.phase = Phase::Instantiated;
        if let Err(e) = self.apply_start_values() {
            return self.model_failed(
                func,
                ModelError::Fatal(format!("applying start values: {e}")),
                None,
            );
        }
        self.logger.event(&format!("{func}: instance reset"));
        Status::Ok
    }

    pub(crate) const STATE_PHASES: [Phase; 6] = [
        Phase::Instantiated,
        Phase::Initialization,
        Phase::Step,
        Phase::StepFailed,
        Phase::Terminated,
        Phase::Error,
    ];

    /// A new snapshot, or `into` overwritten.
    pub(crate) fn save_state(&self, into: Option<&mut Snapshot>) -> Option<Box<Snapshot>> {
        let bytes = self.model.serialize_state();
        match into {
            Some(s) => {
                s.token_tag = self.token_tag;
                s.time = self.time;
                s.model = bytes;
                None
            }
            None => Some(Box::new(Snapshot {
                magic: MAGIC_STATE,
                token_tag: self.token_tag,
                time: self.time,
                model: bytes,
            })),
        }
    }

    pub(crate) fn restore_state(&mut self, func: &str, s: &Snapshot) -> Status {
        if s.token_tag != self.token_tag {
            self.log_error(&format!(
                "{func}: the FMU state belongs to a different model"
            ));
            return Status::Error;
        }
        if let Err(e) = self.model.deserialize_state(&s.model) {
            self.log_error(&format!("{func}: {e}"));
            return Status::Error;
        }
        self.time = s.time;
        if self.phase == Phase::StepFailed {
            self.phase = Phase::Step;
        }
        Status::Ok
    }

    pub(crate) fn serialize(s: &Snapshot) -> Vec<u8> {
        let mut out = Vec::with_capacity(36 + s.model.len());
        out.extend_from_slice(SERIAL_MAGIC);
        out.extend_from_slice(&SERIAL_FORMAT.to_le_bytes());
        out.extend_from_slice(&s.token_tag.to_le_bytes());
        out.extend_from_slice(&s.time.to_le_bytes());
        out.extend_from_slice(&(s.model.len() as u64).to_le_bytes());
        out.extend_from_slice(&s.model);
        out
    }

    pub(crate) fn deserialize(&self, bytes: &[u8]) -> Result<Box<Snapshot>, String> {
        let head = 8 + 4 + 8 + 8 + 8;
        if bytes.len() < head || &bytes[..8] != SERIAL_MAGIC {
            return Err("not a serialized FMU state of this FMU".into());
        }
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
        let format = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if format != SERIAL_FORMAT {
            return Err(format!(
                "serialized FMU state has format {format}, expected {SERIAL_FORMAT}"
            ));
        }
        if u64_at(12) != self.token_tag {
            return Err("the serialized FMU state belongs to a different model or version".into());
        }
        let time = f64::from_bits(u64_at(20));
        let len = u64_at(28) as usize;
        if bytes.len() - head != len {
            return Err(format!(
                "serialized FMU state has {} payload bytes, header says {len}",
                bytes.len() - head
            ));
        }
        Ok(Box::new(Snapshot {
            magic: MAGIC_STATE,
            token_tag: self.token_tag,
            time,
            model: bytes[head..].to_vec(),
        }))
    }
}

impl Snapshot {
    pub(crate) fn invalidate(&mut self) {
        self.magic = 0;
    }
}
