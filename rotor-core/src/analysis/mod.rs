//! Analyses as verbs, the way a rotordynamics engineer asks for them:
//! modes at a speed and their shapes, a Campbell diagram with critical
//! speeds, the unbalance response, the AMB as an equivalent bearing, and the
//! closed loop's stability (its margins are in [`crate::margins`]), and the
//! frequency responses an excitation test measures.

pub mod critical_speed;
pub mod equivalent_bearing;
pub mod injection;
pub mod modal;
pub mod response;
pub mod rotor_modes;
pub mod shape;
pub mod stability;

pub use critical_speed::RefinedCriticalSpeed;
pub use equivalent_bearing::{equivalent_bearing, EquivalentBearing};
pub use modal::{mode_shape, modes, Mode, Whirl};
pub use response::{
    campbell, critical_speeds, frequency_response, unbalance_response, CampbellPoint, CriticalSpeed,
};
pub use rotor_modes::ROTOR_MODE_PARTICIPATION;
pub use shape::{Shape, ShapeBasis, ShapeClass};
pub use stability::LoopStability;
