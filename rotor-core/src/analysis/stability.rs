//! Stability of the AMB closed loop (Eq. 15-16) at one speed, as a
//! commissioning engineer tracks it over the speed range: how far the
//! rightmost eigenvalue is from the imaginary axis, and which rotor and
//! which controller oscillation is the least damped.

use serde::Serialize;

use super::modal::Mode;
use crate::error::Result;
use crate::system::{Model, RotorAmbSystem};

/// Damping ratio from which a mode counts as overdamped for
/// [`LoopStability`]: gyroscopic coupling splits real controller poles
/// into pairs with `zeta = 1 - 5e-7` that oscillate in name only.
const OVERDAMPED_ZETA: f64 = 0.999;

/// Smallest `Im(lambda) / (2 pi max(f_n, 1 Hz))` of an oscillating mode:
/// real eigenvalues come out of the eigensolver with rounding-noise
/// imaginary parts.
const OSCILLATING_IM: f64 = 1e-6;

/// The closed loop's stability at one speed.
#[derive(Debug, Clone, Serialize)]
pub struct LoopStability {
    pub speed_rad_s: f64,
    /// Largest real part of all closed-loop eigenvalues \[1/s\] (negative:
    /// asymptotically stable).
    pub spectral_abscissa: f64,
    /// Oscillating rotor mode with the smallest damping ratio.
    pub least_damped_rotor: Option<Mode>,
    /// Oscillating controller mode with the smallest damping ratio.
    pub least_damped_controller: Option<Mode>,
}

impl RotorAmbSystem {
    /// The stability of the AMB closed loop of `model` at `speed_rad_s`,
    /// whatever the rotor file's `[bearings]` (the controller's loop is
    /// what is judged).
    pub fn loop_stability(&self, model: Model, speed_rad_s: f64) -> Result<LoopStability> {
        let cl = self.closed_loop(model, speed_rad_s)?;
        let n_mech = cl.plant.n_states();
        let ms = super::modal::modes(&cl.a, n_mech, n_mech / 2);
        let least = |rotor: bool| {
            ms.iter()
                .filter(|m| {
                    m.is_rotor_mode() == rotor
                        && m.eigenvalue_im
                            > OSCILLATING_IM * m.frequency_hz.max(1.0) * std::f64::consts::TAU
                        && m.damping_ratio < OVERDAMPED_ZETA
                })
                .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
                .copied()
        };
        Ok(LoopStability {
            speed_rad_s,
            spectral_abscissa: ms
                .iter()
                .map(|m| m.eigenvalue_re)
                .fold(f64::NEG_INFINITY, f64::max),
            least_damped_rotor: least(true),
            least_damped_controller: least(false),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_loop_is_stable_with_damped_rotor_and_controller_modes() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        for speed in [0.0, 315.0, 472.5] {
            let s = sys.loop_stability(Model::Full, speed).unwrap();
            let cl = sys.closed_loop(Model::Full, speed).unwrap();
            let direct = cl.spectral_abscissa().unwrap();
            assert!(
                (s.spectral_abscissa - direct).abs() < 1e-6 * direct.abs(),
                "{speed}: {} vs {direct}",
                s.spectral_abscissa
            );
            assert!(s.spectral_abscissa < 0.0, "{s:?}");
            let (r, c) = (
                s.least_damped_rotor.unwrap(),
                s.least_damped_controller.unwrap(),
            );
            assert!(r.is_rotor_mode() && !c.is_rotor_mode(), "{s:?}");
            for m in [r, c] {
                assert!(
                    m.damping_ratio > 0.0 && m.damping_ratio < OVERDAMPED_ZETA,
                    "{m:?}"
                );
                assert!(m.eigenvalue_im > 0.0, "{m:?}");
            }
        }
    }
}
