//! Analyses as verbs, the way a rotordynamics engineer asks for them:
//! modes at a speed, a Campbell diagram with critical speeds, the unbalance
//! response, and the controller's margins.

pub mod modal;
pub mod response;

pub use modal::{mode_shape, modes, Mode, Whirl};
pub use response::{
    campbell, critical_speeds, frequency_response, unbalance_response, CampbellPoint, CriticalSpeed,
};
