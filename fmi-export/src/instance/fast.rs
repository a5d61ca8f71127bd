//! Float64 get/set in one pass over the value references: what a master
//! does several times per communication step.
//!
//! The general path ([`Instance::get_values`], [`Instance::set_values`])
//! finds each variable in the table, checks its type, converts through
//! [`Value`] and, for a set, finds it a second time to store it: ~10 ns per
//! value, a tenth of a closed-loop step with 16 exchanged values. Here one
//! entry per value reference holds everything the checks need, so the happy
//! path is a load and a few compares per value. Whatever the entry does not
//! vouch for (unknown reference, other type, `time`, a value out of range
//! or not finite, the wrong state, a refusal by the model) goes to the
//! general path from the start, which then reports exactly as before; since
//! nothing has been set at that point, the all-or-nothing rule of a set
//! holds.

use super::{Instance, Phase};
use crate::log::Status;
use crate::model::FmuModel;
use crate::variable::{Causality, Value, ValueReference, VarType, Variability, Variable};

/// May be read straight from [`FmuModel::get_f64`] (Float64, not `time`).
const GET: u8 = 1;
/// May be set in Instantiated and Initialization Mode.
const SET_INIT: u8 = 2;
/// May be set in Step Mode (stepComplete in FMI 2).
const SET_STEP: u8 = 4;

/// What the fast path knows of one value reference (all zero: take the
/// general path).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct FastF64 {
    flags: u8,
    /// `min` and `max`, `-inf`/`+inf` when absent.
    lo: f64,
    hi: f64,
}

const NONE: FastF64 = FastF64 {
    flags: 0,
    lo: f64::INFINITY,
    hi: f64::NEG_INFINITY,
};

impl FastF64 {
    /// The same rules as [`Instance::settable`] and [`Instance::model_get`].
    fn of(v: &Variable) -> FastF64 {
        if v.ty != VarType::Float64 || v.causality == Causality::Independent {
            return NONE;
        }
        // The comparisons of `check_range`, with absent bounds that pass.
        let lo = v.min.map_or(f64::NEG_INFINITY, |b| b.as_f64());
        let hi = v.max.map_or(f64::INFINITY, |b| b.as_f64());
        let mut flags = GET;
        if matches!(v.causality, Causality::Parameter | Causality::Input) {
            flags |= SET_INIT;
        }
        if v.causality == Causality::Input
            || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        {
            flags |= SET_STEP;
        }
        FastF64 { flags, lo, hi }
    }
}

/// One entry per value reference below the dense index's length (empty when
/// there is no dense index: then every call takes the general path).
pub(super) fn fast_table(vars: &[Variable], dense: &[u32]) -> Vec<FastF64> {
    dense
        .iter()
        .map(|&i| vars.get(i as usize).map_or(NONE, FastF64::of))
        .collect()
}

impl<M: FmuModel> Instance<M> {
    #[inline]
    fn fast(&self, vr: ValueReference) -> FastF64 {
        self.fast.get(vr as usize).copied().unwrap_or(NONE)
    }

    /// `fmi2GetReal` / `fmi3GetFloat64`: [`Self::get_values`] for Float64.
    pub(crate) fn get_f64_values(
        &mut self,
        func: &str,
        vrs: &[ValueReference],
        out: &mut [f64],
        type_name: &str,
    ) -> Status {
        if matches!(
            self.phase,
            Phase::Initialization
                | Phase::Step
                | Phase::StepFailed
                | Phase::Terminated
                | Phase::Error
        ) && vrs.len() == out.len()
        {
            let mut done = true;
            for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
                if self.fast(vr).flags & GET == 0 {
                    done = false;
                    break;
                }
                match self.model.get_f64(vr) {
                    Ok(x) => *slot = x,
                    Err(_) => {
                        done = false;
                        break;
                    }
                }
            }
            if done {
                return Status::Ok;
            }
        }
        self.get_values(
            func,
            vrs,
            out,
            &[VarType::Float64],
            type_name,
            |_, v| match v {
                Value::F64(x) => Ok(x),
                other => Err(format!("model returned {other:?}")),
            },
        )
    }

    /// `fmi2SetReal` / `fmi3SetFloat64`: [`Self::set_values`] for Float64.
    pub(crate) fn set_f64_values(
        &mut self,
        func: &str,
        vrs: &[ValueReference],
        vals: &[f64],
        type_name: &str,
    ) -> Status {
        let need = match self.phase {
            Phase::Instantiated | Phase::Initialization => SET_INIT,
            Phase::Step => SET_STEP,
            _ => 0,
        };
        // Non-short-circuit `&`: no branch per value on the happy path.
        let all_ok = need != 0
            && vrs.len() == vals.len()
            && vrs.iter().zip(vals).all(|(&vr, &x)| {
                let e = self.fast(vr);
                (e.flags & need != 0) & x.is_finite() & (x >= e.lo) & (x <= e.hi)
            });
        if !all_ok {
            return self.set_values(func, vrs, vals, &[VarType::Float64], type_name, |_, x| {
                Ok(Value::F64(x))
            });
        }
        for (&vr, &x) in vrs.iter().zip(vals) {
            if let Err(e) = self.model.set_f64(vr, x) {
                return self.set_refused(func, vr, e);
            }
        }
        Status::Ok
    }

    /// As the general path reports a refusal by the model.
    #[cold]
    #[inline(never)]
    fn set_refused(&self, func: &str, vr: ValueReference, e: crate::model::ModelError) -> Status {
        let name = self.variable(vr).map_or("?", |v| v.name.as_str());
        self.log_error(&format!("{func}: `{name}`: {e}"));
        Status::Error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(causality: Causality, variability: Variability) -> Variable {
        let mut v = Variable::f64("x", 1);
        v.causality = causality;
        v.variability = variability;
        v
    }

    #[test]
    fn flags_follow_causality_and_variability() {
        let input = FastF64::of(&var(Causality::Input, Variability::Continuous));
        assert_eq!(input.flags, GET | SET_INIT | SET_STEP);
        assert_eq!((input.lo, input.hi), (f64::NEG_INFINITY, f64::INFINITY));
        assert_eq!(
            FastF64::of(&var(Causality::Parameter, Variability::Fixed)).flags,
            GET | SET_INIT
        );
        assert_eq!(
            FastF64::of(&var(Causality::Parameter, Variability::Tunable)).flags,
            GET | SET_INIT | SET_STEP
        );
        assert_eq!(
            FastF64::of(&var(Causality::Output, Variability::Continuous)).flags,
            GET
        );
        assert_eq!(
            FastF64::of(&var(Causality::Independent, Variability::Continuous)).flags,
            0
        );
        let mut b = Variable::f64("b", 2);
        b.ty = VarType::Boolean;
        assert_eq!(FastF64::of(&b).flags, 0);
    }

    #[test]
    fn bounds_are_kept() {
        let mut v = var(Causality::Input, Variability::Continuous);
        v.min = Some(Value::F64(-2.0));
        v.max = Some(Value::F64(3.0));
        let e = FastF64::of(&v);
        assert_eq!((e.lo, e.hi), (-2.0, 3.0));
    }
}
