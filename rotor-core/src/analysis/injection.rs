//! The frequency responses an AMB excitation test measures (ISO 14839-3),
//! computed from the model: a current injected on one axis at the
//! controller's output, held over each communication step as the FMUs and
//! the master exchange it, and the recorded signals at the communication
//! instants.
//!
//! The sampled loop, not the continuous one, because that is what a run
//! measures: at a 10 kHz exchange the hold and the master's one-step delay
//! shift the phase by several degrees near 500 Hz, which moves the
//! sensitivity peak by more than a measurement's confidence interval. With
//! `z = [x_plant; x_ctrl]` after each full step and `e_k` the injected
//! current at `t_k`:
//!
//! ```text
//! Jacobi:        x_p' = Phi x_p + Gam (Cc x_c + e)     x_c' = Phi_c x_c + Gam_c Cs x_p
//! Gauss-Seidel:  x_p' as above                         x_c' = Phi_c x_c + Gam_c Cs x_p'
//! current_a = Cc_a x_c + e [a = excited axis]          bearing_a = Cs_a x_p
//! ```

use crate::closed_loop::{LoopSignal, Plant};
use crate::controller::{ControllerStateSpace, AXES};
use crate::discrete::{
    check_step_limit, controller_step_limit, plant_step, plant_step_limit, ControllerStep,
    NoiseSpec, Unbalance,
};
use crate::error::{Result, RotorError};
use crate::stepper::Ordering;
use nalgebra::{Complex, DMatrix};

/// The sampled loop with the injection as input: `z' = F z + G e`,
/// `y = C z + D e` for the named outputs.
pub struct InjectionLoop {
    pub f: DMatrix<f64>,
    pub g: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: Vec<f64>,
    /// Communication step [s].
    pub h: f64,
}

/// Output names of an excitation test, as the recorded columns name them:
/// `current_<axis>` (total coil control current), `injected_<axis>`,
/// `bearing_<axis>` (sensor displacement), `d<n>_<y|z|vy|vz>` (disc
/// signals) and `x_<axis>_<k>` (controller states); a `controller.` prefix
/// is accepted.
pub fn injection_loop(
    plant: &Plant,
    ctrl: &ControllerStateSpace,
    ordering: Ordering,
    h: f64,
    axis: usize,
    outputs: &[String],
) -> Result<InjectionLoop> {
    if axis >= AXES.len() {
        return Err(RotorError::invalid(
            "axis",
            axis,
            "must be 0..3 (y1, y4, z1, z4)",
        ));
    }
    let quiet = NoiseSpec {
        force_intensity_n2_s: 0.0,
        sensor_intensity_m2_s: 0.0,
        disc_intensity_m2_s: 0.0,
        disc_velocity_intensity_m2_per_s: 0.0,
    };
    let none = [Unbalance::default(); 4];
    check_step_limit(h, plant_step_limit(plant, &none, &quiet), "plant")?;
    check_step_limit(h, controller_step_limit(ctrl), "controller")?;
    let p = plant_step(plant, &none, &quiet, h)?;
    let cs = ControllerStep::new(ctrl, h)?;
    let (np, nc) = (plant.n_states(), ctrl.a.nrows());
    let n = np + nc;
    let gc_cs = &cs.gamma * &plant.c_sensor;
    let gp_cc = &p.gamma_input * &ctrl.c;
    let gp_e = p.gamma_input.column(axis).into_owned();
    let mut f = DMatrix::zeros(n, n);
    let mut g = DMatrix::zeros(n, 1);
    f.view_mut((0, 0), (np, np)).copy_from(&p.phi);
    f.view_mut((0, np), (np, nc)).copy_from(&gp_cc);
    g.view_mut((0, 0), (np, 1)).copy_from(&gp_e);
    match ordering {
        Ordering::Jacobi => {
            f.view_mut((np, 0), (nc, np)).copy_from(&gc_cs);
            f.view_mut((np, np), (nc, nc)).copy_from(&cs.phi);
        }
        Ordering::GaussSeidel => {
            f.view_mut((np, 0), (nc, np)).copy_from(&(&gc_cs * &p.phi));
            f.view_mut((np, np), (nc, nc))
                .copy_from(&(&cs.phi + &gc_cs * &gp_cc));
            g.view_mut((np, 0), (nc, 1)).copy_from(&(&gc_cs * &gp_e));
        }
    }
    let mut c = DMatrix::zeros(outputs.len(), n);
    let mut d = vec![0.0; outputs.len()];
    let axis_of = |s: &str| AXES.iter().position(|a| *a == s);
    for (i, full) in outputs.iter().enumerate() {
        let name = full.strip_prefix("controller.").unwrap_or(full);
        if let Some(a) = name.strip_prefix("current_").and_then(axis_of) {
            for j in 0..nc {
                c[(i, np + j)] = ctrl.c[(a, j)];
            }
            d[i] = (a == axis) as u8 as f64;
        } else if let Some(a) = name.strip_prefix("injected_").and_then(axis_of) {
            d[i] = (a == axis) as u8 as f64;
        } else if let Some(a) = name.strip_prefix("bearing_").and_then(axis_of) {
            for j in 0..np {
                c[(i, j)] = plant.c_sensor[(a, j)];
            }
        } else {
            match LoopSignal::parse(name) {
                Some(LoopSignal::Disc { disc, quantity }) => {
                    let row = 4 * quantity + disc - 1;
                    for j in 0..np {
                        c[(i, j)] = plant.c_disc[(row, j)];
                    }
                }
                Some(LoopSignal::Controller { axis: a, k }) => c[(i, np + 6 * a + k - 1)] = 1.0,
                None => {
                    return Err(RotorError::invalid(
                        "signal",
                        full,
                        "is not an output of the excitation test (current_<axis>, injected_<axis>, bearing_<axis>, d<1..4>_<y|z|vy|vz>, x_<axis>_<1..6>)",
                    ))
                }
            }
        }
    }
    Ok(InjectionLoop { f, g, c, d, h })
}

impl InjectionLoop {
    /// `H(e^{j 2 pi f h})` per output (rows) and frequency (columns), per
    /// ampere injected.
    pub fn response(&self, freq_hz: &[f64]) -> Result<DMatrix<Complex<f64>>> {
        let n = self.f.nrows();
        let fz = self.f.map(|x| Complex::new(-x, 0.0));
        let gz = self.g.map(|x| Complex::new(x, 0.0));
        let cz = self.c.map(|x| Complex::new(x, 0.0));
        let mut out = DMatrix::zeros(self.c.nrows(), freq_hz.len());
        for (k, &fr) in freq_hz.iter().enumerate() {
            let z = Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * fr * self.h);
            let mut m = fz.clone();
            for i in 0..n {
                m[(i, i)] += z;
            }
            let x = m.lu().solve(&gz).ok_or_else(|| {
                RotorError::Numerical(format!(
                    "the sampled loop has a pole on the unit circle at {fr} Hz"
                ))
            })?;
            let y = &cz * x;
            for i in 0..self.c.nrows() {
                out[(i, k)] = y[(i, 0)] + self.d[i];
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::{ExcitationKind, ExcitationSpec};
    use crate::margins::loop_response;
    use crate::stepper::{ControllerStepper, PlantStepper, SampledLoop};
    use crate::{Model, RotorAmbSystem};

    /// The sampled loop's sensitivity tends to the continuous one
    /// (`1/(1 + L)`, [`crate::margins`]) as the step shrinks.
    #[test]
    fn sensitivity_tends_to_the_continuous_loop_as_the_step_shrinks() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let plant = sys
            .plant(Model::Full, sys.spec.operation.speed_rad_s)
            .unwrap();
        let ctrl = sys.controller();
        let f = [20.0, 100.0, 300.0, 600.0];
        let w: Vec<f64> = f.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
        let l = loop_response(&plant, &ctrl, 2, &w);
        let mut last = f64::INFINITY;
        for h in [1e-4, 1e-5, 1e-6] {
            for ordering in [Ordering::Jacobi, Ordering::GaussSeidel] {
                let m =
                    injection_loop(&plant, &ctrl, ordering, h, 2, &["current_z1".into()]).unwrap();
                let s = m.response(&f).unwrap();
                let err = (0..f.len())
                    .map(|k| (s[(0, k)] - 1.0 / (1.0 + l[k])).norm() / (1.0 / (1.0 + l[k])).norm())
                    .fold(0.0, f64::max);
                eprintln!("h = {h:e} {ordering:?}: largest relative difference {err:.2e}");
                if h == 1e-4 {
                    // What docs/excitation.md states: Gauss-Seidel within
                    // 0.16 %, Jacobi (one more step of delay) 7.5 % off.
                    match ordering {
                        Ordering::GaussSeidel => assert!(err < 2e-3, "{err}"),
                        Ordering::Jacobi => assert!(err > 0.05 && err < 0.1, "{err}"),
                    }
                }
                if ordering == Ordering::GaussSeidel {
                    assert!(err < last, "h = {h}: {err} not below {last}");
                    last = err;
                }
            }
        }
        assert!(last < 1e-3, "{last}");
    }

    /// Time stepping the loop with a single sine injected gives, in steady
    /// state, the amplitude and phase of the response at that frequency.
    #[test]
    fn response_is_what_the_stepped_loop_does() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let speed = sys.spec.operation.speed_rad_s;
        let plant = sys.plant(Model::Full, speed).unwrap();
        let ctrl = sys.controller();
        let h = 1e-4;
        let spec = ExcitationSpec {
            kind: ExcitationKind::Multisine,
            axis: 1,
            axes: 0,
            amplitude_a: 0.01,
            f_min_hz: 250.0,
            f_max_hz: 250.0,
            period_s: 0.02,
            lines: 1,
            seed: 3,
        };
        let g = spec.generator(0.307).unwrap();
        let quiet = NoiseSpec {
            force_intensity_n2_s: 0.0,
            sensor_intensity_m2_s: 0.0,
            disc_intensity_m2_s: 0.0,
            disc_velocity_intensity_m2_per_s: 0.0,
        };
        for ordering in [Ordering::Jacobi, Ordering::GaussSeidel] {
            let ps = PlantStepper::new(plant.clone(), [Unbalance::default(); 4], quiet, 1);
            let mut lp = SampledLoop::new(ps, ControllerStepper::new(ctrl.clone()), ordering, h)
                .with_excitation(g.clone());
            let names = ["current_y4".to_string(), "bearing_y4".into(), "d2_y".into()];
            let m = injection_loop(&plant, &ctrl, ordering, h, 1, &names).unwrap();
            let r = m.response(&[250.0]).unwrap();
            // 3 s to settle, then one 0.02 s period of 200 samples.
            for _ in 0..30_000 {
                lp.step().unwrap();
            }
            let mut acc = [Complex::new(0.0, 0.0); 4];
            for _ in 0..200 {
                let t = lp.time();
                let rot = Complex::from_polar(1.0, -2.0 * std::f64::consts::PI * 250.0 * t);
                let y = [
                    lp.currents_a()[1],
                    lp.plant.sensor_m()[1],
                    lp.plant.disc_signals()[1],
                    lp.injected_a()[1],
                ];
                for i in 0..4 {
                    acc[i] += rot * y[i];
                }
                lp.step().unwrap();
            }
            for i in 0..3 {
                let measured = acc[i] / acc[3];
                let rel = (measured - r[(i, 0)]).norm() / r[(i, 0)].norm();
                eprintln!(
                    "{ordering:?} {}: model {:.6e}, stepped {:.6e}, rel {rel:.1e}",
                    names[i],
                    r[(i, 0)],
                    measured
                );
                assert!(rel < 1e-9, "{ordering:?} {}: {rel}", names[i]);
            }
        }
    }
}
