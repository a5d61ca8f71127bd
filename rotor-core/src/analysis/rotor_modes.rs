//! Which modes belong to the rotor: on AMBs the state model also holds the
//! controller's 24 states, whose modes (integrators, filters, roll-off) are
//! no rotordynamics and must not enter a Campbell diagram or a critical
//! speed.

use super::modal::{modes, Mode};
use crate::system::StateModel;

/// Smallest share of a mode owned by the mechanical states
/// ([`Mode::rotor_participation`]) for it to count as a rotor mode.
/// Participation factors of this system sit near 0 or near 1, so the
/// middle is the natural cut.
pub const ROTOR_MODE_PARTICIPATION: f64 = 0.5;

impl Mode {
    /// Whether the rotor (rather than the controller) owns this mode.
    pub fn is_rotor_mode(&self) -> bool {
        self.rotor_participation > ROTOR_MODE_PARTICIPATION
    }
}

impl StateModel {
    /// Every mode of the state model, sorted by natural frequency
    /// ([`modes`]).
    pub fn modes(&self) -> Vec<Mode> {
        modes(&self.a, self.n_mech, self.n_dof)
    }

    /// The rotor's modes ([`Mode::is_rotor_mode`]), sorted by natural
    /// frequency: on linear bearings all of them.
    pub fn rotor_modes(&self) -> Vec<Mode> {
        self.modes()
            .into_iter()
            .filter(Mode::is_rotor_mode)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use crate::bearing::Bearings;
    use crate::{Model, RotorAmbSystem, RotorSpec};

    #[test]
    fn amb_loop_has_controller_modes_linear_bearings_none() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let sm = sys.state_model(Model::Full, 315.0).unwrap();
        let (all, rotor) = (sm.modes(), sm.rotor_modes());
        assert!(rotor.len() < all.len() && !rotor.is_empty());
        assert!(rotor.iter().all(|m| m.rotor_participation > 0.5));
        let spec = RotorSpec {
            bearings: Bearings::Linear {
                stiffness_n_m: 1e6,
                damping_n_s_m: 0.0,
            },
            ..RotorSpec::default()
        };
        let sm = RotorAmbSystem::from_spec(&spec)
            .unwrap()
            .state_model(Model::Full, 315.0)
            .unwrap();
        assert_eq!(sm.rotor_modes().len(), sm.modes().len());
    }
}
