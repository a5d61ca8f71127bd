//! Every fault the rotor-AMB machine can carry, defined once and used end to
//! end: the rotor file (`[fault]`, `[amb_fault]`), the plant FMU's flat
//! parameters ([`params`]), the mesher and the plant matrices, the truth
//! recorded beside each run, and the diagnosis's candidates and verdicts.
//!
//! - [`shaft`]: a damaged zone of the shaft, Eq. (13)-(14).
//! - [`amb`]: an AMB axis whose actuator or probe has drifted.
//!
//! A new fault kind is a module here, a variant of [`FaultKind`] and
//! [`TrueFault`], its parameters in [`params`], and its effect on the
//! matrices where the physics is (ARCHITECTURE.md).

pub mod amb;
pub mod params;
pub mod shaft;

use serde::{Deserialize, Serialize};

pub use amb::{AmbFault, Axis, AxisCondition};
pub use params::FaultParameters;
pub use shaft::{FaultPosition, Placement, ShaftFault, ShaftTruth};

use crate::error::Result;
use crate::spec::RotorSpec;

/// What is broken: the shaft, or a bearing (its actuator or its probe).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultKind {
    Shaft,
    Bearing,
}

impl FaultKind {
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::Shaft => "shaft",
            FaultKind::Bearing => "bearing",
        }
    }
}

/// A fault as it really is in a rotor: what a run's sidecar records and a
/// report compares a verdict with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TrueFault {
    Shaft(ShaftTruth),
    Bearing(AmbFault),
}

impl TrueFault {
    pub fn kind(&self) -> FaultKind {
        match self {
            TrueFault::Shaft(_) => FaultKind::Shaft,
            TrueFault::Bearing(_) => FaultKind::Bearing,
        }
    }

    pub fn shaft(&self) -> Option<&ShaftTruth> {
        match self {
            TrueFault::Shaft(s) => Some(s),
            TrueFault::Bearing(_) => None,
        }
    }

    pub fn bearing(&self) -> Option<&AmbFault> {
        match self {
            TrueFault::Bearing(b) => Some(b),
            TrueFault::Shaft(_) => None,
        }
    }

    /// E.g. `shaft s2 centre` or `bearing y1`.
    pub fn describe(&self) -> String {
        match self {
            TrueFault::Shaft(s) => format!(
                "shaft {} {}",
                s.segment.map_or("overhang", |s| s.name()),
                s.position.map_or("-", |p| p.name())
            ),
            TrueFault::Bearing(b) => format!("bearing {}", b.axis.name()),
        }
    }
}

impl RotorSpec {
    /// The faults this rotor really has, shaft first; a zone with xi = 1
    /// or a nominal bearing axis is no fault.
    pub fn true_faults(&self) -> Result<Vec<TrueFault>> {
        let mut out = Vec::new();
        if let Some(f) = self.fault.as_ref().filter(|f| f.is_damage()) {
            out.push(TrueFault::Shaft(f.truth(self)?));
        }
        if let Some(b) = self.amb_fault.as_ref().filter(|b| b.is_fault()) {
            out.push(TrueFault::Bearing(b.clone()));
        }
        Ok(out)
    }

    /// The condition of the four bearing axes (nominal without an AMB fault).
    pub fn axis_conditions(&self) -> [AxisCondition; 4] {
        self.amb_fault
            .as_ref()
            .map_or([AxisCondition::NOMINAL; 4], AmbFault::conditions)
    }
}
