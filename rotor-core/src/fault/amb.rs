//! Faults of the magnetic bearings themselves, per axis: the actuator
//! delivers less force per ampere than its model (a shorted turn, a weak
//! amplifier channel), or the displacement probe's gain or zero drifts.
//! These are the commonest faults of an AMB machine, and to a diagnosis that
//! only knows shaft damage they look like a damaged shaft near the bearing.

use serde::{Deserialize, Serialize};

use crate::error::{Result, RotorError};
use crate::spec::RotorSpec;

/// A controlled bearing axis, in the order of Eq. (6): y1, y4, z1, z4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    Y1,
    Y4,
    Z1,
    Z4,
}

impl Axis {
    pub const ALL: [Axis; 4] = [Axis::Y1, Axis::Y4, Axis::Z1, Axis::Z4];

    /// 0..3 in the order of Eq. (6) (`crate::controller::AXES`).
    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        crate::controller::AXES[self.index()]
    }

    pub fn from_name(name: &str) -> Option<Axis> {
        Axis::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The disc (1 or 4) this axis acts on.
    pub fn disc(self) -> usize {
        match self {
            Axis::Y1 | Axis::Z1 => 1,
            Axis::Y4 | Axis::Z4 => 4,
        }
    }
}

/// How one bearing axis deviates from its nominal gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisCondition {
    /// Force per control current relative to `km_i` (1: as designed).
    pub force_factor: f64,
    /// Probe output per displacement relative to the true displacement (1: exact).
    pub sensor_gain: f64,
    /// Probe zero error \[m\]: what it reads with the rotor centred.
    pub sensor_offset_m: f64,
}

impl AxisCondition {
    pub const NOMINAL: AxisCondition = AxisCondition {
        force_factor: 1.0,
        sensor_gain: 1.0,
        sensor_offset_m: 0.0,
    };
}

fn one() -> f64 {
    1.0
}

/// A fault of one AMB axis: actuator gain loss and/or probe gain and offset drift.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AmbFault {
    pub axis: Axis,
    /// Actuator force per current relative to nominal (0.9: a 10 % loss).
    #[serde(default = "one")]
    pub force_factor: f64,
    /// Probe gain relative to nominal (1.05: reads 5 % too much).
    #[serde(default = "one")]
    pub sensor_gain: f64,
    /// Probe offset \[m\].
    #[serde(default)]
    pub sensor_offset_m: f64,
}

impl AmbFault {
    /// An actuator of `axis` giving `force_factor` of its nominal force per
    /// current (0.9: a 10 % loss), the probe sound.
    pub fn actuator(axis: Axis, force_factor: f64) -> AmbFault {
        AmbFault {
            axis,
            force_factor,
            sensor_gain: 1.0,
            sensor_offset_m: 0.0,
        }
    }

    /// A probe of `axis` reading `sensor_gain` times the displacement
    /// (1.05: 5 % too much), the actuator sound.
    pub fn probe(axis: Axis, sensor_gain: f64) -> AmbFault {
        AmbFault {
            axis,
            force_factor: 1.0,
            sensor_gain,
            sensor_offset_m: 0.0,
        }
    }

    /// The condition of every axis, healthy but this one.
    pub fn conditions(&self) -> [AxisCondition; 4] {
        let mut c = [AxisCondition::NOMINAL; 4];
        c[self.axis.index()] = AxisCondition {
            force_factor: self.force_factor,
            sensor_gain: self.sensor_gain,
            sensor_offset_m: self.sensor_offset_m,
        };
        c
    }

    /// Whether anything differs from the nominal axis.
    pub fn is_fault(&self) -> bool {
        self.force_factor != 1.0 || self.sensor_gain != 1.0 || self.sensor_offset_m != 0.0
    }

    /// Refuses factors that are not a physical bearing (`amb_fault.*`), and
    /// an offset as large as the air gap.
    pub fn validate(&self, spec: &RotorSpec) -> Result<()> {
        for (name, v) in [
            ("amb_fault.force_factor", self.force_factor),
            ("amb_fault.sensor_gain", self.sensor_gain),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 10.0) {
                return Err(RotorError::invalid(
                    name,
                    v,
                    "must be in (0, 10] (1 = healthy)",
                ));
            }
        }
        let o = self.sensor_offset_m;
        let gap = spec.amb.air_gap_m;
        if !(o.is_finite() && o.abs() < gap) {
            return Err(RotorError::invalid(
                "amb_fault.sensor_offset_m",
                o,
                format!("must be finite and smaller in size than the air gap {gap} m"),
            ));
        }
        Ok(())
    }
}
