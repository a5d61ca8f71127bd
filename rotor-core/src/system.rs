//! The rotor-AMB system built from a rotor file: the single entry point the
//! FMUs, the master and `diagnose` use to get consistent matrices.

use crate::amb::AmbSpec;
use crate::bearing::Bearings;
use crate::closed_loop::{ClosedLoop, Mechanical, Plant};
use crate::controller::{ControllerStateSpace, TransferFunction6};
use crate::discrete::{check_step_limit, NoiseSpec, Unbalance};
use crate::error::Result;
use crate::fe::{dof, Dof, Mesh, Rotor};
use crate::spec::RotorSpec;
use crate::stepper::{ControllerStepper, Ordering, PlantStepper, SampledLoop};
use nalgebra::DMatrix;

/// Which mechanical model to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// The finite-element model of Eq. (9)-(12).
    Full,
    /// Four rigid discs on three massless shaft elements (Fig. 4, Eq. 17-19).
    Reduced,
}

/// Everything derived from one rotor file.
#[derive(Debug, Clone)]
pub struct RotorAmbSystem {
    pub spec: RotorSpec,
    pub rotor: Rotor,
    pub full: Mechanical,
    pub transfer_function: TransferFunction6,
}

impl RotorAmbSystem {
    /// Validates the file, meshes and assembles the rotor, builds the
    /// controller and, on AMBs, refuses a closed loop that is unstable at
    /// the operating speed.
    pub fn from_spec(spec: &RotorSpec) -> Result<RotorAmbSystem> {
        let system = RotorAmbSystem::without_loop_check(spec)?;
        if spec.bearings == Bearings::Amb {
            system
                .closed_loop(Model::Full, spec.operation.speed_rad_s)?
                .check_stable()?;
        }
        Ok(system)
    }

    /// Everything [`Self::from_spec`] does except the closed-loop stability
    /// check: for the plant alone (whose loop depends on another FMU's
    /// controller) or an unstable loop studied on purpose. The file is
    /// validated once and meshed once.
    pub fn without_loop_check(spec: &RotorSpec) -> Result<RotorAmbSystem> {
        spec.validate_fields()?;
        let transfer_function = spec.controller.transfer_function()?;
        let rotor = Rotor::from_mesh(spec, Mesh::build(spec)?);
        let mats = rotor.assemble();
        let discs = rotor.disc_nodes();
        let bearings = rotor.bearing_nodes();
        let full = Mechanical {
            m: mats.m,
            c: mats.c,
            g: mats.g,
            k: mats.k,
            disc_dofs: std::array::from_fn(|i| [dof(discs[i], Dof::Y), dof(discs[i], Dof::Z)]),
            bearing_dofs: [
                dof(bearings[0], Dof::Y),
                dof(bearings[1], Dof::Y),
                dof(bearings[0], Dof::Z),
                dof(bearings[1], Dof::Z),
            ],
        };
        Ok(RotorAmbSystem {
            spec: spec.clone(),
            rotor,
            full,
            transfer_function,
        })
    }

    /// The default rotor (`rotors/default.toml`).
    pub fn default_rotor() -> Result<RotorAmbSystem> {
        RotorAmbSystem::from_spec(&RotorSpec::default())
    }

    pub fn amb(&self) -> &AmbSpec {
        &self.spec.amb
    }

    /// The reduced 16-DOF model of Fig. 4: the FE stiffness statically
    /// condensed onto the disc DOFs, mass and gyroscopic matrices of the
    /// rigid discs alone (massless shaft), damping rebuilt the same way as
    /// for the full model (disc dampers + beta K*).
    pub fn reduced(&self) -> Result<Mechanical> {
        let discs = self.rotor.disc_nodes();
        let masters: Vec<usize> = discs
            .iter()
            .flat_map(|&n| (0..4).map(move |k| 4 * n + k))
            .collect();
        let k = Mechanical::condense_stiffness(&self.full.k, &masters)?;
        let mut m = DMatrix::zeros(16, 16);
        let mut g = DMatrix::zeros(16, 16);
        let mut c = &k * self.spec.damping.stiffness_proportional_s;
        for (i, d) in self.spec.discs.iter().enumerate() {
            let o = 4 * i;
            m[(o, o)] = d.mass_kg;
            m[(o + 1, o + 1)] = d.mass_kg;
            m[(o + 2, o + 2)] = d.diametral_inertia_kg_m2;
            m[(o + 3, o + 3)] = d.diametral_inertia_kg_m2;
            // Same sign convention as fe::disc (G[phi, theta] = -Ip).
            g[(o + 2, o + 3)] = -d.polar_inertia_kg_m2;
            g[(o + 3, o + 2)] = d.polar_inertia_kg_m2;
            c[(o, o)] += self.spec.damping.disc_viscous_n_s_m;
            c[(o + 1, o + 1)] += self.spec.damping.disc_viscous_n_s_m;
        }
        Ok(Mechanical {
            m,
            c,
            g,
            k,
            disc_dofs: std::array::from_fn(|i| [4 * i, 4 * i + 1]),
            bearing_dofs: [0, 12, 1, 13],
        })
    }

    pub fn mechanical(&self, model: Model) -> Result<Mechanical> {
        match model {
            Model::Full => Ok(self.full.clone()),
            Model::Reduced => self.reduced(),
        }
    }

    pub fn plant(&self, model: Model, speed_rad_s: f64) -> Result<Plant> {
        Plant::new(
            &self.mechanical(model)?,
            &self.spec.amb,
            &self.spec.axis_conditions(),
            speed_rad_s,
        )
    }

    pub fn controller(&self) -> ControllerStateSpace {
        ControllerStateSpace::new(
            &self.transfer_function,
            self.spec.amb.sensor_gain_v_m,
            self.spec.amb.amplifier_gain_a_v,
        )
    }

    pub fn closed_loop(&self, model: Model, speed_rad_s: f64) -> Result<ClosedLoop> {
        Ok(ClosedLoop::new(
            self.plant(model, speed_rad_s)?,
            self.controller(),
        ))
    }

    pub fn unbalance(&self) -> [Unbalance; 4] {
        let u = &self.spec.unbalance;
        std::array::from_fn(|d| Unbalance {
            mass_eccentricity_kg_m: u.mass_eccentricity_kg_m[d],
            phase_rad: u.phase_rad[d],
        })
    }

    pub fn noise(&self) -> NoiseSpec {
        NoiseSpec {
            force_intensity_n2_s: self.spec.noise.intensity_n2_s,
            sensor_intensity_m2_s: self.spec.noise.sensor_noise_m2_s,
            disc_intensity_m2_s: self.spec.noise.disc_noise_m2_s,
            disc_velocity_intensity_m2_per_s: self.spec.noise.disc_velocity_noise_m2_per_s,
        }
    }

    /// Noise intensity matrix `W` of the 8 disc forces [N^2 s].
    pub fn noise_intensity(&self) -> DMatrix<f64> {
        DMatrix::identity(8, 8) * self.spec.noise.intensity_n2_s
    }

    /// The seeded plant stepper at the operating speed (what the plant FMU runs).
    pub fn plant_stepper(&self, model: Model) -> Result<PlantStepper> {
        Ok(PlantStepper::new(
            self.plant(model, self.spec.operation.speed_rad_s)?,
            self.unbalance(),
            self.noise(),
            self.spec.noise.seed,
        ))
    }

    /// The sampled-data loop with communication step `h` [s], refused
    /// (naming the bound) when the exact steps cannot take it.
    pub fn sampled_loop(&self, model: Model, ordering: Ordering, h: f64) -> Result<SampledLoop> {
        let plant = self.plant_stepper(model)?;
        let controller = ControllerStepper::new(self.controller());
        check_step_limit(h, plant.max_step_s(), "plant")?;
        check_step_limit(h, controller.max_step_s(), "controller")?;
        Ok(SampledLoop::new(plant, controller, ordering, h))
    }

    /// The state model of the rotor at `speed` \[rad/s\] on the bearings
    /// of the rotor file ([`Bearings`]).
    pub fn state_model(&self, model: Model, speed: f64) -> Result<StateModel> {
        match self.spec.bearings {
            Bearings::Amb => {
                let cl = self.closed_loop(model, speed)?;
                let n_mech = cl.plant.n_states();
                Ok(StateModel {
                    speed,
                    n_mech,
                    n_dof: n_mech / 2,
                    b_force: cl.b_force.clone(),
                    c_disc: cl.c_disc(),
                    a: cl.a,
                })
            }
            Bearings::Linear {
                stiffness_n_m,
                damping_n_s_m,
            } => {
                let mech = self.mechanical(model)?;
                let a =
                    mech.state_matrix_with_linear_bearings(stiffness_n_m, damping_n_s_m, speed)?;
                // Same state [q; q'] as the AMB plant, so its input/output maps apply.
                let plant = self.plant(model, speed)?;
                Ok(StateModel {
                    speed,
                    n_mech: a.nrows(),
                    n_dof: mech.n_dof(),
                    b_force: plant.b_force,
                    c_disc: plant.c_disc,
                    a,
                })
            }
        }
    }
}

/// A state matrix and what its states are: the rotor on its bearings at one
/// speed, whatever the bearings are.
#[derive(Debug, Clone)]
pub struct StateModel {
    pub a: DMatrix<f64>,
    /// Leading mechanical states `[q; q']`.
    pub n_mech: usize,
    /// Displacement DOFs `q`.
    pub n_dof: usize,
    /// Spin speed \[rad/s\].
    pub speed: f64,
    /// Disc forces -> state derivative (8 columns, `y_d1, z_d1, ..., z_d4`).
    pub b_force: DMatrix<f64>,
    /// State -> disc displacements and velocities (16 rows).
    pub c_disc: DMatrix<f64>,
}
