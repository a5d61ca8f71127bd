//! Critical speeds refined onto 1X, the way a Campbell diagram is read: a
//! grid crossing of a rotor mode with the 1X line ([`critical_speeds`]) is
//! only as good as the grid, so each one is refined until the spin speed
//! equals the mode's damped natural frequency at that very speed.

use std::f64::consts::TAU;

use serde::Serialize;

use super::modal::{Mode, Whirl};
use super::response::{critical_speeds, CampbellPoint};
use super::shape::{ShapeBasis, ShapeClass};
use crate::error::Result;
use crate::system::{Model, RotorAmbSystem};

/// Iterations of the fixed point before the last iterate is taken as it is.
const MAX_ITERATIONS: usize = 40;

/// Relative change of the speed at which the fixed point counts as converged.
const TOLERANCE: f64 = 1e-11;

/// A critical speed: the spin speed at which the damped natural frequency
/// of a rotor mode that is not backward-whirling (forward, or mixed where
/// y and z decouple) equals 1X.
#[derive(Debug, Clone, Serialize)]
pub struct RefinedCriticalSpeed {
    /// `2 pi f_d` of [`Self::mode`] \[rad/s\].
    pub speed_rad_s: f64,
    /// The mode at (to the tolerance of the refinement) that speed.
    pub mode: Mode,
    /// Its shape class: a bending critical speed is the one that matters
    /// for the separation margin.
    pub shape: ShapeClass,
    /// Index of the crossing mode among the rotor modes (frequency order)
    /// of the Campbell grid.
    pub mode_index: usize,
}

impl RotorAmbSystem {
    /// The critical speeds of the Campbell diagram `points` (the rotor
    /// modes, [`crate::StateModel::rotor_modes`], of this system's `model` on
    /// its bearings): every grid crossing ([`critical_speeds`]) up to
    /// `max_frequency_hz` refined onto 1X, the same one found from two grid
    /// intervals kept once, sorted by speed. A crossing whose refinement
    /// finds no candidate mode is dropped.
    pub fn refined_critical_speeds(
        &self,
        model: Model,
        points: &[CampbellPoint],
        max_frequency_hz: f64,
    ) -> Result<Vec<RefinedCriticalSpeed>> {
        let basis = ShapeBasis::new(self, model)?;
        let mut out: Vec<RefinedCriticalSpeed> = Vec::new();
        for c in critical_speeds(points)
            .into_iter()
            .filter(|c| c.frequency_hz <= max_frequency_hz)
        {
            let Some((mode, shape)) =
                self.refine_critical_speed(model, &basis, c.speed_rad_s, max_frequency_hz)?
            else {
                continue;
            };
            let speed = mode.damped_frequency_hz * TAU;
            let duplicate = out
                .iter()
                .any(|k| (k.speed_rad_s - speed).abs() < 1e-6 * speed.max(1.0));
            if !duplicate {
                out.push(RefinedCriticalSpeed {
                    speed_rad_s: speed,
                    mode,
                    shape,
                    mode_index: c.mode_index,
                });
            }
        }
        out.sort_by(|a, b| a.speed_rad_s.total_cmp(&b.speed_rad_s));
        Ok(out)
    }

    /// The fixed point `speed = 2 pi f_d(speed)` from `guess` \[rad/s\], with
    /// `f_d` the damped frequency of the oscillating, non-backward rotor
    /// mode nearest to 1X: a contraction, since `f_d` changes slowly with
    /// speed. Unbalance excites forward whirl, so backward modes are no
    /// critical speeds of it; overdamped modes have no orbit to excite. The
    /// frequency limit grows to twice 1X so that the iterate never cuts off
    /// the mode it is following. The mode is the one found at the last
    /// iterate, with its shape class.
    fn refine_critical_speed(
        &self,
        model: Model,
        basis: &ShapeBasis,
        guess: f64,
        max_frequency_hz: f64,
    ) -> Result<Option<(Mode, ShapeClass)>> {
        let mut speed = guess;
        let mut found = None;
        for _ in 0..MAX_ITERATIONS {
            let sm = self.state_model(model, speed)?;
            let fmax = max_frequency_hz.max(speed / TAU * 2.0);
            let off_1x = |m: &Mode| (m.damped_frequency_hz * TAU - speed).abs();
            let Some(m) = sm
                .rotor_modes()
                .into_iter()
                .filter(|m| {
                    m.frequency_hz <= fmax && m.whirl != Whirl::None && m.whirl != Whirl::Backward
                })
                .min_by(|a, b| off_1x(a).total_cmp(&off_1x(b)))
            else {
                return Ok(None);
            };
            let next = m.damped_frequency_hz * TAU;
            let done = (next - speed).abs() <= TOLERANCE * speed.max(1.0);
            found = Some((m, basis.classify_mode(&sm, &m)));
            speed = next;
            if done {
                break;
            }
        }
        Ok(found)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Shape;
    use crate::bearing::Bearings;
    use crate::RotorSpec;

    fn campbell(sys: &RotorAmbSystem, speeds: &[f64]) -> Vec<CampbellPoint> {
        speeds
            .iter()
            .map(|&s| CampbellPoint {
                speed_rad_s: s,
                modes: sys.state_model(Model::Full, s).unwrap().rotor_modes(),
            })
            .collect()
    }

    #[test]
    fn refined_critical_speeds_sit_on_1x_with_a_forward_mode_there() {
        let spec = RotorSpec {
            bearings: Bearings::Linear {
                stiffness_n_m: 1e6,
                damping_n_s_m: 0.0,
            },
            ..RotorSpec::default()
        };
        for sys in [
            RotorAmbSystem::default_rotor().unwrap(),
            RotorAmbSystem::from_spec(&spec).unwrap(),
        ] {
            let speeds: Vec<f64> = (0..=20).map(|k| 20.0 * k as f64).collect();
            let points = campbell(&sys, &speeds);
            let crit = sys
                .refined_critical_speeds(Model::Full, &points, 100.0)
                .unwrap();
            assert!(!crit.is_empty(), "a mode crosses 1X below 400 rad/s");
            assert!(crit.windows(2).all(|w| w[0].speed_rad_s < w[1].speed_rad_s));
            for c in &crit {
                assert_eq!(c.mode.whirl, Whirl::Forward, "{c:?}");
                // The mode at the critical speed, computed afresh, is at 1X.
                let again = sys
                    .state_model(Model::Full, c.speed_rad_s)
                    .unwrap()
                    .rotor_modes();
                let off = again
                    .iter()
                    .filter(|m| m.whirl == Whirl::Forward)
                    .map(|m| (m.damped_frequency_hz * TAU / c.speed_rad_s - 1.0).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(off < 1e-9, "{c:?}: nearest forward mode off 1X by {off}");
            }
            // The first one is the first bending mode, below the pinned-pinned
            // 29.8 Hz = 187 rad/s.
            assert_eq!(crit[0].shape.shape, Shape::Bending, "{:?}", crit[0]);
            assert!(crit[0].speed_rad_s > 150.0 && crit[0].speed_rad_s < 200.0);
        }
    }
}
