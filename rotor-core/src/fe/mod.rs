//! Finite-element rotor (docs/design.md#finite-elements): Timoshenko shaft elements
//! with the damage of Eq. (13)-(14), rigid discs, the mesher, and assembly
//! into `M q'' + (C + Omega G) q' + K q = f` (Eq. 9) with the DOF order of
//! Eq. (10) (`[y, z, phi, theta]` per node, docs/conventions.md).
//!
//! - [`section`]: cross-section (A, I, J, Cowper's kappa) and material.
//! - [`shaft_element`]: the 8-DOF element; one routine for healthy and damaged.
//! - [`disc`]: rigid disc.
//! - [`mesh`]: nodes at shaft ends, discs and damage-zone ends.
//! - [`assembly`]: global matrices and DOF indexing.
//! - [`rotor`]: [`Rotor`], built from a [`crate::spec::RotorSpec`].

pub mod assembly;
pub mod disc;
pub mod mesh;
pub mod rotor;
pub mod section;
pub mod shaft_element;

pub use assembly::{dof, Dof, RotorMatrices};
pub use disc::DiscElement;
pub use mesh::{Mesh, ShaftPart};
pub use rotor::{section_of, Rotor};
pub use section::{cowper_hollow_circle, equivalent_hollow_circle, Material, Section};
pub use shaft_element::{Damage, Mat4, Mat8, ShaftElement};
