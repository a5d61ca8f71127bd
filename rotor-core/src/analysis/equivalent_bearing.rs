//! The AMB axis seen as a conventional bearing: the stiffness and damping
//! coefficients a rotordynamics code would need to replace the magnet, the
//! sensor, the amplifier and the controller at one frequency.
//!
//! Sensor `ks`, controller `G(s)` (Eq. 4) and amplifier `kp` give the
//! control current `i_c = kp G(s) ks x`, and the linearised magnet (Eq. 3)
//! the force `f = km_z x - km_i i_c = -(km_i kp ks G(s) - km_z) x`: at
//! `s = i w` the bracket is `k_eq + i w c_eq`. The controller is
//! decentralised (one `G` per axis, Eq. 6), so the four axes are four such
//! bearings; a negative `c_eq` at a frequency means the loop feeds energy
//! into a mode there.

use nalgebra::Complex;
use serde::Serialize;

use crate::amb::AmbSpec;
use crate::controller::TransferFunction6;
use crate::system::RotorAmbSystem;

/// Equivalent stiffness and damping of one AMB axis at one frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EquivalentBearing {
    pub frequency_hz: f64,
    /// `Re(km_i kp ks G(i w)) - km_z` \[N/m\].
    pub stiffness_n_m: f64,
    /// `Im(km_i kp ks G(i w)) / w` \[N s/m\]; NaN at `w = 0`, where the
    /// damping coefficient is undefined.
    pub damping_n_s_m: f64,
}

/// The equivalent bearing of an axis with magnet and gains `amb` and
/// controller `g` at `frequency_hz` (see the module doc).
pub fn equivalent_bearing(
    amb: &AmbSpec,
    g: &TransferFunction6,
    frequency_hz: f64,
) -> EquivalentBearing {
    // Eq. (3)-(4)
    let w = frequency_hz * std::f64::consts::TAU;
    let loop_gain = g.eval(Complex::new(0.0, w))
        * (amb.current_stiffness() * amb.amplifier_gain_a_v * amb.sensor_gain_v_m);
    EquivalentBearing {
        frequency_hz,
        stiffness_n_m: loop_gain.re - amb.displacement_stiffness(),
        damping_n_s_m: if w > 0.0 { loop_gain.im / w } else { f64::NAN },
    }
}

impl RotorAmbSystem {
    /// The equivalent bearing of this system's AMB axes ([`equivalent_bearing`]).
    pub fn equivalent_bearing(&self, frequency_hz: f64) -> EquivalentBearing {
        equivalent_bearing(self.amb(), &self.transfer_function, frequency_hz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_stiffness_is_the_dc_loop_gain_less_the_negative_stiffness() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let (amb, g) = (sys.amb(), &sys.transfer_function);
        // G(0) = c0 / a0: the leaky integrator keeps it finite.
        let g0 = g.numerator[0] / g.denominator[0];
        let k0 = amb.current_stiffness() * amb.amplifier_gain_a_v * amb.sensor_gain_v_m * g0
            - amb.displacement_stiffness();
        let at_zero = sys.equivalent_bearing(0.0);
        assert!(
            (at_zero.stiffness_n_m - k0).abs() <= 1e-12 * k0.abs(),
            "{at_zero:?} vs {k0}"
        );
        assert!(at_zero.damping_n_s_m.is_nan());
        // w -> 0: the stiffness tends to it, the damping stays finite.
        let near = sys.equivalent_bearing(1e-6);
        assert!(
            (near.stiffness_n_m - k0).abs() <= 1e-6 * k0.abs(),
            "{near:?} vs {k0}"
        );
        assert!(near.damping_n_s_m.is_finite());
        // A restoring bearing: positive stiffness (the controller beats -km_z).
        assert!(k0 > 0.0, "{k0}");
    }

    #[test]
    fn coefficients_rebuild_the_dynamic_stiffness() {
        // k_eq + i w c_eq = km_i kp ks G(i w) - km_z at any w > 0.
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let amb = sys.amb();
        for f in [0.3, 10.0, 50.13, 300.0, 2000.0] {
            let b = sys.equivalent_bearing(f);
            let w = f * std::f64::consts::TAU;
            let want = sys.transfer_function.eval(Complex::new(0.0, w))
                * amb.current_stiffness()
                * amb.amplifier_gain_a_v
                * amb.sensor_gain_v_m
                - amb.displacement_stiffness();
            let got = Complex::new(b.stiffness_n_m, w * b.damping_n_s_m);
            assert!(
                (got - want).norm() <= 1e-12 * want.norm(),
                "{f} Hz: {got} vs {want}"
            );
        }
    }
}
