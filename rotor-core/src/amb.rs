//! Active magnetic bearing force law, linearised at the bias point.
//!
//! Each bearing axis is a pair of opposite electromagnets carrying the bias
//! current `ib` plus/minus the control current `i_c`. Linearising Eq. (1)
//! about the centred rotor gives a force that *grows* with displacement (the
//! negative stiffness every AMB must be stabilised against) and a force per
//! ampere of control current.

use crate::error::{Result, RotorError};
use serde::{Deserialize, Serialize};

/// Physical data of one AMB axis (Table 2). All four axes share it by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AmbSpec {
    /// `Km` of Eq. (1)-(2) [N m^2/A^2]: depends on permeability, windings and pole area.
    /// Default: Table 2's km_i = 8 N/A solved for Km with ib = 0.307 A, g = 1 mm.
    pub force_constant_n_m2_a2: f64,
    /// Bias current `ib` [A] (Table 2).
    pub bias_current_a: f64,
    /// Nominal air gap `g` [m] (Table 2).
    pub air_gap_m: f64,
    /// Displacement sensor gain `ks` [V/m] (Table 2).
    pub sensor_gain_v_m: f64,
    /// Power amplifier gain `kp` [A/V] (Table 2; negative as printed there).
    pub amplifier_gain_a_v: f64,
}

impl Default for AmbSpec {
    fn default() -> Self {
        let ib = 0.307;
        let g = 1e-3;
        AmbSpec {
            force_constant_n_m2_a2: 8.0 * g * g / (4.0 * ib),
            bias_current_a: ib,
            air_gap_m: g,
            sensor_gain_v_m: 19000.0,
            amplifier_gain_a_v: -0.25,
        }
    }
}

impl AmbSpec {
    /// Displacement stiffness `km_z = 4 Km ib^2 / g^3` [N/m] (Eq. 2). The force
    /// on the rotor is `+km_z z`: the rotor sees the stiffness `-km_z`.
    pub fn displacement_stiffness(&self) -> f64 {
        // Eq. (2)
        4.0 * self.force_constant_n_m2_a2 * self.bias_current_a.powi(2) / self.air_gap_m.powi(3)
    }

    /// Current stiffness `km_i = 4 Km ib / g^2` [N/A] (Eq. 2).
    pub fn current_stiffness(&self) -> f64 {
        // Eq. (2)
        4.0 * self.force_constant_n_m2_a2 * self.bias_current_a / self.air_gap_m.powi(2)
    }

    /// Linearised bearing force [N] for displacement `z` [m] and control
    /// current `i_c` [A]: Eq. (3), `f = km_z z - km_i i_c`.
    pub fn force(&self, z: f64, i_c: f64) -> f64 {
        // Eq. (3)
        self.displacement_stiffness() * z - self.current_stiffness() * i_c
    }

    /// Force of one electromagnet pair from the nonlinear law Eq. (1), for
    /// checking the linearisation: `f = Km ((ib - i)/(g - z))^2 - Km ((ib + i)/(g + z))^2`.
    pub fn nonlinear_force(&self, z: f64, i_c: f64) -> f64 {
        // Eq. (1), one magnet each side; the upper one (gap g - z) pulls +z.
        let km = self.force_constant_n_m2_a2;
        let (ib, g) = (self.bias_current_a, self.air_gap_m);
        km * ((ib - i_c) / (g - z)).powi(2) - km * ((ib + i_c) / (g + z)).powi(2)
    }

    /// Refuses non-physical values, naming the field under `prefix` (e.g. `amb`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let positive = [
            ("force_constant_n_m2_a2", self.force_constant_n_m2_a2),
            ("bias_current_a", self.bias_current_a),
            ("air_gap_m", self.air_gap_m),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(RotorError::invalid(
                    format!("{prefix}.{name}"),
                    v,
                    "must be finite and > 0",
                ));
            }
        }
        for (name, v) in [
            ("sensor_gain_v_m", self.sensor_gain_v_m),
            ("amplifier_gain_a_v", self.amplifier_gain_a_v),
        ] {
            if !(v.is_finite() && v != 0.0) {
                return Err(RotorError::invalid(
                    format!("{prefix}.{name}"),
                    v,
                    "must be finite and non-zero",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_2_gains_follow_from_eq_2() {
        let amb = AmbSpec::default();
        // Table 2: km = 8 N/A exactly (Km was solved from it) and k = -2450 N/m,
        // printed to 3 significant digits: 4 Km ib^2/g^3 = 8 ib/g = 2456 N/m.
        assert!((amb.current_stiffness() - 8.0).abs() < 1e-12);
        let kz = amb.displacement_stiffness();
        assert!((kz - 2450.0).abs() / 2450.0 < 0.005, "km_z = {kz}");
    }

    #[test]
    fn linear_law_is_the_tangent_of_the_nonlinear_law() {
        let amb = AmbSpec::default();
        let dz = 1e-9;
        let di = 1e-9;
        let kz = (amb.nonlinear_force(dz, 0.0) - amb.nonlinear_force(-dz, 0.0)) / (2.0 * dz);
        let ki = (amb.nonlinear_force(0.0, di) - amb.nonlinear_force(0.0, -di)) / (2.0 * di);
        assert!(
            (kz - amb.displacement_stiffness()).abs() / kz < 1e-6,
            "{kz}"
        );
        assert!(
            (ki + amb.current_stiffness()).abs() / ki.abs() < 1e-6,
            "{ki}"
        );
    }
}
