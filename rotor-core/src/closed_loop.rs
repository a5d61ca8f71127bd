//! State spaces of the plant (Eq. 11-12), of the closed loop (Eq. 15-16) and
//! of the reduced 16-DOF model (Eq. 18-19).
//!
//! Signal layout (fixed, so every consumer indexes the same way):
//! - plant inputs: 4 control currents [A], axis order y1, y4, z1, z4 (Eq. 6);
//! - disturbance inputs: 8 forces [N], `y_d1, z_d1, y_d2, z_d2, ..., z_d4`;
//! - sensor outputs: 4 bearing displacements [m], order y1, y4, z1, z4;
//! - disc outputs: 16 signals, `y_d1..y_d4, z_d1..z_d4` [m] then their
//!   velocities `vy_d1..vy_d4, vz_d1..vz_d4` [m/s].

use crate::amb::AmbSpec;
use crate::controller::ControllerStateSpace;
use crate::error::{Result, RotorError};
use crate::fault::AxisCondition;
use nalgebra::{Complex, DMatrix};

/// Second-order mechanical model `M q'' + (C + Ω G) q' + K q = f` (Eq. 9)
/// with the DOF indices the state spaces need.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanical {
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    /// Gyroscopic matrix per unit speed.
    pub g: DMatrix<f64>,
    pub k: DMatrix<f64>,
    /// `[y, z]` DOF index of discs d1..d4.
    pub disc_dofs: [[usize; 2]; 4],
    /// DOF index of the bearing axes in the order y1, y4, z1, z4.
    pub bearing_dofs: [usize; 4],
}

impl Mechanical {
    pub fn n_dof(&self) -> usize {
        self.m.nrows()
    }

    /// Disturbance DOFs in the order `y_d1, z_d1, ..., y_d4, z_d4`.
    pub fn force_dofs(&self) -> [usize; 8] {
        let d = &self.disc_dofs;
        [
            d[0][0], d[0][1], d[1][0], d[1][1], d[2][0], d[2][1], d[3][0], d[3][1],
        ]
    }

    /// Static (Guyan) condensation of a stiffness matrix onto `masters`:
    /// `K* = K_mm - K_ms K_ss^-1 K_sm`. Exact for a massless shaft loaded only
    /// at the master DOFs, which is the model of Fig. 4.
    pub fn condense_stiffness(k: &DMatrix<f64>, masters: &[usize]) -> Result<DMatrix<f64>> {
        let n = k.nrows();
        let slaves: Vec<usize> = (0..n).filter(|i| !masters.contains(i)).collect();
        let pick = |rows: &[usize], cols: &[usize]| {
            DMatrix::from_fn(rows.len(), cols.len(), |i, j| k[(rows[i], cols[j])])
        };
        let kmm = pick(masters, masters);
        if slaves.is_empty() {
            return Ok(kmm);
        }
        let kms = pick(masters, &slaves);
        let kss = pick(&slaves, &slaves);
        let chol = kss.cholesky().ok_or_else(|| {
            RotorError::Numerical(
                "static condensation: the shaft stiffness between discs is singular".into(),
            )
        })?;
        let x = chol.solve(&kms.transpose());
        let kr = kmm - kms * x;
        Ok((&kr + kr.transpose()) * 0.5)
    }

    /// State matrix of `x = [q; q']` for the rotor on isotropic linear
    /// bearings *instead of* the AMBs: stiffness `k` \[N/m\] and damping
    /// `c` \[N s/m\] added at the y and z DOFs of the two bearing discs (no
    /// negative stiffness, no controller). The rotor's own damping `C` and
    /// the gyroscopic term `Ω G` stay. For comparisons with conventional
    /// rotordynamics codes (and, with a stiff `k`, the pinned-pinned rotor).
    pub fn state_matrix_with_linear_bearings(
        &self,
        stiffness_n_m: f64,
        damping_n_s_m: f64,
        speed_rad_s: f64,
    ) -> Result<DMatrix<f64>> {
        for (name, v) in [
            ("bearings.stiffness_n_m", stiffness_n_m),
            ("bearings.damping_n_s_m", damping_n_s_m),
            ("speed_rad_s", speed_rad_s),
        ] {
            if !v.is_finite() || (name != "speed_rad_s" && v < 0.0) {
                return Err(RotorError::invalid(
                    name,
                    v,
                    "must be finite (and >= 0 for bearing coefficients)",
                ));
            }
        }
        let n = self.n_dof();
        let mut k = self.k.clone();
        let mut damp = &self.c + &self.g * speed_rad_s;
        for &d in &self.bearing_dofs {
            k[(d, d)] += stiffness_n_m;
            damp[(d, d)] += damping_n_s_m;
        }
        let minv = self
            .m
            .clone()
            .lu()
            .try_inverse()
            .ok_or_else(|| RotorError::Numerical("mass matrix is singular".into()))?;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-(&minv * &k)));
        a.view_mut((n, n), (n, n)).copy_from(&(-(&minv * &damp)));
        Ok(a)
    }
}

/// Plant state space, Eq. (11)-(12), with the AMB negative stiffness and
/// current gain folded in. State `x = [q; q']`.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    pub a: DMatrix<f64>,
    /// Control currents -> state derivative (2n x 4).
    pub b_current: DMatrix<f64>,
    /// Disc forces -> state derivative (2n x 8).
    pub b_force: DMatrix<f64>,
    /// State -> bearing probe outputs (4 x 2n), probe gains included.
    pub c_sensor: DMatrix<f64>,
    /// State -> disc displacements and velocities (16 x 2n).
    pub c_disc: DMatrix<f64>,
    /// Probe zero errors \[m\] added to the bearing outputs (y1, y4, z1, z4).
    pub sensor_offset_m: [f64; 4],
    pub speed_rad_s: f64,
}

impl Plant {
    /// The plant of `mech` on the AMBs `amb`, each axis in the condition
    /// `axes` (its actuator's force per ampere and its probe's gain and
    /// offset; [`AxisCondition::NOMINAL`] for a healthy bearing).
    pub fn new(
        mech: &Mechanical,
        amb: &AmbSpec,
        axes: &[AxisCondition; 4],
        speed_rad_s: f64,
    ) -> Result<Plant> {
        let n = mech.n_dof();
        let kz = amb.displacement_stiffness();
        let ki = amb.current_stiffness();
        let mut k = mech.k.clone();
        for &d in &mech.bearing_dofs {
            // Eq. (3): the force +km_z z moves to the left side as -km_z.
            k[(d, d)] -= kz;
        }
        let damp = &mech.c + &mech.g * speed_rad_s;
        let m_lu = mech.m.clone().lu();
        let minv = m_lu
            .try_inverse()
            .ok_or_else(|| RotorError::Numerical("mass matrix is singular".into()))?;
        // Eq. (12)
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-(&minv * &k)));
        a.view_mut((n, n), (n, n)).copy_from(&(-(&minv * &damp)));
        let mut b_current = DMatrix::zeros(2 * n, 4);
        for (col, &d) in mech.bearing_dofs.iter().enumerate() {
            // Eq. (3): f = -km_i i_c at the bearing DOF (km_i of this axis' actuator).
            let ki = ki * axes[col].force_factor;
            for r in 0..n {
                b_current[(n + r, col)] = -ki * minv[(r, d)];
            }
        }
        let mut b_force = DMatrix::zeros(2 * n, 8);
        for (col, &d) in mech.force_dofs().iter().enumerate() {
            for r in 0..n {
                b_force[(n + r, col)] = minv[(r, d)];
            }
        }
        let mut c_sensor = DMatrix::zeros(4, 2 * n);
        for (row, &d) in mech.bearing_dofs.iter().enumerate() {
            c_sensor[(row, d)] = axes[row].sensor_gain;
        }
        let mut c_disc = DMatrix::zeros(16, 2 * n);
        for disc in 0..4 {
            for plane in 0..2 {
                let d = mech.disc_dofs[disc][plane];
                c_disc[(4 * plane + disc, d)] = 1.0;
                c_disc[(8 + 4 * plane + disc, n + d)] = 1.0;
            }
        }
        Ok(Plant {
            a,
            b_current,
            b_force,
            c_sensor,
            c_disc,
            sensor_offset_m: axes.map(|c| c.sensor_offset_m),
            speed_rad_s,
        })
    }

    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
}

/// The closed loop Eq. (15)-(16): state `[x_m; x_c]`, disturbance input the
/// 8 disc forces.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    pub plant: Plant,
    pub controller: ControllerStateSpace,
    pub a: DMatrix<f64>,
    pub b_force: DMatrix<f64>,
}

impl ClosedLoop {
    pub fn new(plant: Plant, controller: ControllerStateSpace) -> ClosedLoop {
        let np = plant.n_states();
        let nc = controller.a.nrows();
        let mut a = DMatrix::zeros(np + nc, np + nc);
        // Eq. (16)
        a.view_mut((0, 0), (np, np)).copy_from(&plant.a);
        a.view_mut((0, np), (np, nc))
            .copy_from(&(&plant.b_current * &controller.c));
        a.view_mut((np, 0), (nc, np))
            .copy_from(&(&controller.b * &plant.c_sensor));
        a.view_mut((np, np), (nc, nc)).copy_from(&controller.a);
        let mut b_force = DMatrix::zeros(np + nc, 8);
        b_force.view_mut((0, 0), (np, 8)).copy_from(&plant.b_force);
        ClosedLoop {
            plant,
            controller,
            a,
            b_force,
        }
    }

    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// The closed loop with the unbalance forces as 8 extra states (the
    /// paper's 80-state `A_f` for the 6-node mesh: 48 + 24 + 8). Each disc's
    /// force vector `(F_y, F_z)` rotates at the spin speed:
    /// `F_y' = -Ω F_z`, `F_z' = Ω F_y`, and drives the disc DOFs through
    /// `B_f`. The extra eigenvalues `±iΩ` are marginal, so the Ljapunov
    /// equation is solved on the asymptotically stable part ([`Self::a`]).
    pub fn with_unbalance_states(&self) -> DMatrix<f64> {
        let n = self.n_states();
        let w = self.plant.speed_rad_s;
        let mut a = DMatrix::zeros(n + 8, n + 8);
        a.view_mut((0, 0), (n, n)).copy_from(&self.a);
        a.view_mut((0, n), (n, 8)).copy_from(&self.b_force);
        for d in 0..4 {
            let (y, z) = (n + 2 * d, n + 2 * d + 1);
            a[(y, z)] = -w;
            a[(z, y)] = w;
        }
        a
    }

    /// Closed-loop eigenvalues [rad/s].
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>> {
        crate::linalg::eigenvalues(&self.a)
    }

    /// Largest real part of the eigenvalues [1/s]; negative means stable.
    pub fn spectral_abscissa(&self) -> Result<f64> {
        Ok(self
            .eigenvalues()?
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max))
    }

    /// Error naming the speed and the unstable eigenvalue if the loop is not
    /// asymptotically stable.
    pub fn check_stable(&self) -> Result<()> {
        let worst = self
            .eigenvalues()?
            .into_iter()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .expect("closed loop has states");
        if worst.re >= 0.0 {
            return Err(RotorError::invalid(
                "controller",
                format!(
                    "eigenvalue {:.3}{:+.3}i rad/s at {} rad/s",
                    worst.re, worst.im, self.plant.speed_rad_s
                ),
                "the closed loop is unstable with this controller",
            ));
        }
        Ok(())
    }

    /// Output matrix of the closed-loop state onto the plant's sensor signals.
    pub fn c_sensor(&self) -> DMatrix<f64> {
        self.embed_plant_rows(&self.plant.c_sensor)
    }

    /// Output matrix onto the 16 disc displacement and velocity signals.
    pub fn c_disc(&self) -> DMatrix<f64> {
        self.embed_plant_rows(&self.plant.c_disc)
    }

    fn embed_plant_rows(&self, c: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(c.nrows(), self.n_states());
        out.view_mut((0, 0), (c.nrows(), c.ncols())).copy_from(c);
        out
    }
}

/// A named output of the closed loop, as the FMUs name it: `d2_y`, `d3_vz`
/// (disc displacement or velocity) or `x_y1_3` (controller state 3 of axis
/// y1). The one decoder of the output layout documented at the top of this
/// module.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopSignal {
    /// Disc `disc` (1..4), row `quantity` of the disc outputs: 0 y, 1 z, 2 vy, 3 vz.
    Disc { disc: usize, quantity: usize },
    /// State `k` (1..6) of the controller of `axis` (0..3: y1, y4, z1, z4).
    Controller { axis: usize, k: usize },
}

impl LoopSignal {
    const QUANTITIES: [&'static str; 4] = ["y", "z", "vy", "vz"];

    pub fn parse(name: &str) -> Option<LoopSignal> {
        if let Some(rest) = name.strip_prefix('d') {
            let (num, q) = rest.split_once('_')?;
            let disc: usize = num.parse().ok().filter(|d| (1..=4).contains(d))?;
            let quantity = Self::QUANTITIES.iter().position(|x| *x == q)?;
            return Some(LoopSignal::Disc { disc, quantity });
        }
        let (axis, k) = name.strip_prefix("x_")?.rsplit_once('_')?;
        let axis = crate::controller::AXES.iter().position(|x| *x == axis)?;
        let k: usize = k.parse().ok().filter(|k| (1..=6).contains(k))?;
        Some(LoopSignal::Controller { axis, k })
    }

    /// Whether it is a measured quantity of the rotor (a probe or recorder
    /// adds noise to it), not a controller state computed in the controller.
    pub fn is_measurement(self) -> bool {
        matches!(self, LoopSignal::Disc { .. })
    }
}

impl ClosedLoop {
    /// Rows of the closed-loop state for the named outputs ([`LoopSignal`]).
    pub fn output_matrix(&self, names: &[String]) -> Result<DMatrix<f64>> {
        let n = self.n_states();
        let np = self.plant.n_states();
        let mut c = DMatrix::zeros(names.len(), n);
        for (i, name) in names.iter().enumerate() {
            match LoopSignal::parse(name) {
                Some(LoopSignal::Disc { disc, quantity }) => {
                    // disc outputs: y_d1..y_d4, z_d1..z_d4, vy_d1.., vz_d1..
                    let row = 4 * quantity + disc - 1;
                    for j in 0..np {
                        c[(i, j)] = self.plant.c_disc[(row, j)];
                    }
                }
                Some(LoopSignal::Controller { axis, k }) => c[(i, np + 6 * axis + k - 1)] = 1.0,
                None => {
                    return Err(RotorError::invalid(
                        "signal",
                        name,
                        "is not an output of the closed loop (d<1..4>_<y|z|vy|vz> or x_<y1|y4|z1|z4>_<1..6>)",
                    ))
                }
            }
        }
        Ok(c)
    }
}
