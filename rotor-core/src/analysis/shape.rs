//! Shape classes of rotor modes: rigid cylindrical, rigid conical, or
//! bending, read off where a mode's potential energy sits.
//!
//! Whether the first modes are rigid-body modes on soft bearings or shaft
//! bending is what decides how a rotor must be balanced and run (below or
//! above its first bending critical speed), so the class is reported with
//! every rotor mode and picks the "first bending" mode of a Campbell diagram.

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::modal::{mode_shape, Mode};
use crate::error::{Result, RotorError};
use crate::system::{Model, RotorAmbSystem, StateModel};

/// Shape class of a rotor mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// Mostly rigid translation on the bearings (both bearings in phase).
    RigidCylindrical,
    /// Mostly rigid tilt on the bearings (bearings in anti-phase).
    RigidConical,
    /// Mostly shaft bending: at least half of the modal stiffness is shaft
    /// strain energy.
    Bending,
}

impl Shape {
    /// Short label for tables (`rigid-cyl`, `rigid-con`, `bending`).
    pub fn name(self) -> &'static str {
        match self {
            Shape::RigidCylindrical => "rigid-cyl",
            Shape::RigidConical => "rigid-con",
            Shape::Bending => "bending",
        }
    }
}

/// A mode's shape class and the bending share it was decided by.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShapeClass {
    pub shape: Shape,
    /// Shaft strain energy over the modal stiffness, in `[0, 1]` (1: pure
    /// bending, 0: rigid on the bearings).
    pub bending_share: f64,
}

/// Classifies mode shapes by where their potential energy sits.
///
/// The bending share of a mode `q` with eigenvalue `lambda` is the shaft's
/// strain energy `q^H K q` (`K`: the free-free shaft alone) over the whole
/// modal stiffness `Re(-lambda^2 q^H M q - lambda q^H (C + Omega G) q)`,
/// which by the equation of motion (Eq. 9) is the shaft's plus the
/// bearings' part, whatever the bearings are (AMB loop or linear springs):
/// about 1 when the bearings hardly move (pinned-pinned bending), about 0
/// for a rigid rotor bouncing or rocking on its bearings. A mass-norm
/// projection onto rigid-body shapes cannot tell these apart on this rotor,
/// whose mass sits in four discs.
/// Rigid modes are called cylindrical or conical from their best rigid
/// fit (translation at mid-span against tilt times half the span).
#[derive(Debug, Clone)]
pub struct ShapeBasis {
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    c: DMatrix<f64>,
    g: DMatrix<f64>,
    /// `n_dof x 4`: y translation, y tilt, z translation, z tilt.
    rigid: DMatrix<f64>,
    /// `(R^T M R)^-1`.
    gram_inv: DMatrix<f64>,
    centre_m: f64,
    half_span_m: f64,
}

impl ShapeBasis {
    /// The basis of the mechanical `model` of `sys`; the bearings are taken
    /// at d1 and d4, where the rotor file puts them.
    pub fn new(sys: &RotorAmbSystem, model: Model) -> Result<ShapeBasis> {
        let mech = sys.mechanical(model)?;
        let x: Vec<f64> = match model {
            Model::Full => sys.rotor.node_positions().to_vec(),
            Model::Reduced => sys.spec.discs.iter().map(|d| d.position_m).collect(),
        };
        let bearings = [sys.spec.discs[0].position_m, sys.spec.discs[3].position_m];
        let n = mech.n_dof();
        let mut rigid = DMatrix::zeros(n, 4);
        for (i, &xi) in x.iter().enumerate() {
            // y = a + b x, phi = +dy/dx = b; z = c + d x, theta = -dz/dx = -d.
            rigid[(4 * i, 0)] = 1.0;
            rigid[(4 * i, 1)] = xi;
            rigid[(4 * i + 2, 1)] = 1.0;
            rigid[(4 * i + 1, 2)] = 1.0;
            rigid[(4 * i + 1, 3)] = xi;
            rigid[(4 * i + 3, 3)] = -1.0;
        }
        let gram = rigid.transpose() * &mech.m * &rigid;
        let gram_inv = gram
            .try_inverse()
            .ok_or_else(|| RotorError::Numerical("rigid-body Gram matrix is singular".into()))?;
        Ok(ShapeBasis {
            m: mech.m,
            k: mech.k,
            c: mech.c,
            g: mech.g,
            rigid,
            gram_inv,
            centre_m: 0.5 * (bearings[0] + bearings[1]),
            half_span_m: 0.5 * (bearings[1] - bearings[0]),
        })
    }

    /// Class of the mode `q` (displacement DOFs) with eigenvalue `lambda` at
    /// spin speed `speed` \[rad/s\] (see the type's doc).
    pub fn classify(
        &self,
        q: &DVector<Complex<f64>>,
        lambda: Complex<f64>,
        speed: f64,
    ) -> ShapeClass {
        let c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
        let mq = c(&self.m) * q;
        let dq = (c(&self.c) + c(&self.g) * Complex::new(speed, 0.0)) * q;
        let total = (-(lambda * lambda) * q.dotc(&mq) - lambda * q.dotc(&dq)).re;
        let strain = q.dotc(&(c(&self.k) * q)).re;
        let share = if total > 0.0 {
            (strain / total).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let shape = if share >= 0.5 {
            Shape::Bending
        } else {
            let coef = c(&self.gram_inv) * (c(&self.rigid).adjoint() * &mq);
            let x = self.centre_m;
            let translation =
                ((coef[0] + coef[1] * x).norm_sqr() + (coef[2] + coef[3] * x).norm_sqr()).sqrt();
            let tilt = (coef[1].norm_sqr() + coef[3].norm_sqr()).sqrt() * self.half_span_m;
            if translation >= tilt {
                Shape::RigidCylindrical
            } else {
                Shape::RigidConical
            }
        };
        ShapeClass {
            shape,
            bending_share: share,
        }
    }

    /// Class of `mode`, one of the modes of `sm` (built for the same
    /// mechanical model as this basis): its shape is recomputed from `sm.a`.
    pub fn classify_mode(&self, sm: &StateModel, mode: &Mode) -> ShapeClass {
        let lambda = Complex::new(mode.eigenvalue_re, mode.eigenvalue_im);
        let q = mode_shape(&sm.a, lambda, sm.n_dof);
        self.classify(&q, lambda, sm.speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::Bearings;
    use crate::RotorSpec;

    fn on_linear_bearings(stiffness_n_m: f64) -> RotorAmbSystem {
        let spec = RotorSpec {
            bearings: Bearings::Linear {
                stiffness_n_m,
                damping_n_s_m: 0.0,
            },
            ..RotorSpec::default()
        };
        RotorAmbSystem::from_spec(&spec).unwrap()
    }

    fn first_shapes(sys: &RotorAmbSystem, model: Model) -> Vec<ShapeClass> {
        let basis = ShapeBasis::new(sys, model).unwrap();
        let sm = sys.state_model(model, 0.0).unwrap();
        sm.rotor_modes()
            .iter()
            .take(6)
            .map(|m| basis.classify_mode(&sm, m))
            .collect()
    }

    #[test]
    fn soft_bearings_give_rigid_cylindrical_then_conical_pairs() {
        // 10 N/m against a shaft of ~5e3 N/m (48 EI / L^3): the rotor is
        // rigid on its bearings; bouncing (both ends in phase) below rocking.
        for model in [Model::Full, Model::Reduced] {
            let c = first_shapes(&on_linear_bearings(10.0), model);
            let shapes: Vec<Shape> = c.iter().map(|c| c.shape).collect();
            assert_eq!(
                shapes[..4],
                [
                    Shape::RigidCylindrical,
                    Shape::RigidCylindrical,
                    Shape::RigidConical,
                    Shape::RigidConical
                ],
                "{model:?}: {c:?}"
            );
            assert!(c[..4].iter().all(|c| c.bending_share < 0.1), "{c:?}");
        }
    }

    #[test]
    fn stiff_bearings_give_bending_modes() {
        // 1e9 N/m: pinned-pinned, every mode bends the shaft.
        let c = first_shapes(&on_linear_bearings(1e9), Model::Full);
        assert!(
            c.iter()
                .all(|c| c.shape == Shape::Bending && c.bending_share > 0.99),
            "{c:?}"
        );
    }
}
