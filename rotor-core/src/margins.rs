//! Stability margins of the AMB loop, one axis at a time.
//!
//! The loop is broken at the current input of one axis with the other three
//! closed (the usual AMB commissioning measurement, ISO 14839-3). With
//! `T(s)` the transfer from the injected current to the controller's
//! output, closing the loop means `1 - T = 0`; we report `L = -T` so that the
//! familiar negative-feedback reading (`1 + L`) holds.

use crate::analysis::response::frequency_response;
use crate::closed_loop::Plant;
use crate::controller::{ControllerStateSpace, AXES};
use crate::error::Result;
use crate::system::{Model, RotorAmbSystem};
use nalgebra::{Complex, DMatrix};
use serde::Serialize;

/// Evaluation zone of ISO 14839-3 from an axis' sensitivity peak
/// `max |1/(1 + L)|`: the peak is how much the loop amplifies a disturbance
/// at its worst frequency, the standard's measure of robustness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum IsoZone {
    /// Peak below 3 (9.5 dB): newly commissioned machines.
    A,
    /// Below 4 (12 dB): unrestricted long-term operation.
    B,
    /// Below 5 (14 dB): limited operation only.
    C,
    /// From 5 up (and a NaN peak): may damage the machine.
    D,
}

impl IsoZone {
    pub fn from_sensitivity_peak(sensitivity_peak: f64) -> IsoZone {
        if sensitivity_peak < 3.0 {
            IsoZone::A
        } else if sensitivity_peak < 4.0 {
            IsoZone::B
        } else if sensitivity_peak < 5.0 {
            IsoZone::C
        } else {
            IsoZone::D
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            IsoZone::A => "A",
            IsoZone::B => "B",
            IsoZone::C => "C",
            IsoZone::D => "D",
        }
    }
}

/// Margins of one axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AxisMargins {
    /// Axis name (y1, y4, z1, z4).
    pub axis: &'static str,
    /// Smallest phase margin over all gain crossovers [deg].
    pub phase_margin_deg: f64,
    /// Frequency of that crossover [Hz].
    pub phase_crossover_hz: f64,
    /// Allowed gain increase before instability [dB] (inf if none).
    pub gain_margin_up_db: f64,
    /// Allowed gain decrease before instability [dB] (inf if none); an
    /// open-loop-unstable AMB has one.
    pub gain_margin_down_db: f64,
    /// Peak of the sensitivity `|1/(1+L)|` (ISO 14839-3 zone A: below 3).
    pub sensitivity_peak: f64,
    /// Frequency of that peak [Hz].
    pub sensitivity_peak_hz: f64,
}

impl AxisMargins {
    /// [`Self::sensitivity_peak`] in dB, as ISO 14839-3 quotes it.
    pub fn sensitivity_peak_db(&self) -> f64 {
        20.0 * self.sensitivity_peak.log10()
    }

    /// The axis' ISO 14839-3 zone.
    pub fn iso_zone(&self) -> IsoZone {
        IsoZone::from_sensitivity_peak(self.sensitivity_peak)
    }
}

/// One axis' margins and the open loop `L(jw)` they were read from (for a
/// Bode or sensitivity plot).
#[derive(Debug, Clone)]
pub struct AxisLoop {
    pub margins: AxisMargins,
    /// `L(jw)` on the frequency grid the margins were read on.
    pub open_loop: Vec<Complex<f64>>,
}

impl RotorAmbSystem {
    /// The margins of the four axes ([`AXES`] order) of `model` at spin
    /// speed `speed_rad_s`, each loop broken in turn with the others closed
    /// ([`loop_response`]), read off `L(jw)` on the grid `w` \[rad/s\]
    /// ([`axis_margins`]). The AMB loop whatever the rotor file's
    /// `[bearings]`.
    pub fn margins(&self, model: Model, speed_rad_s: f64, w: &[f64]) -> Result<Vec<AxisLoop>> {
        let plant = self.plant(model, speed_rad_s)?;
        let ctrl = self.controller();
        Ok(AXES
            .iter()
            .enumerate()
            .map(|(axis, name)| {
                let open_loop = loop_response(&plant, &ctrl, axis, w);
                AxisLoop {
                    margins: axis_margins(name, w, &open_loop),
                    open_loop,
                }
            })
            .collect())
    }
}

/// Open-loop frequency response `L(jw)` of axis `axis` (0..4) on `w` [rad/s],
/// evaluated through one balanced Hessenberg reduction
/// ([`crate::analysis::response::frequency_response`]).
pub fn loop_response(
    plant: &Plant,
    ctrl: &ControllerStateSpace,
    axis: usize,
    w: &[f64],
) -> Vec<Complex<f64>> {
    let (a, b, c) = broken_loop(plant, ctrl, axis);
    frequency_response(&a, &b, &c, w)
        .into_iter()
        .map(|t| -t[(0, 0)])
        .collect()
}

/// State space of the loop broken at the current input of `axis`: the
/// closed loop with that connection removed, input the injected current,
/// output the controller's current for that axis.
pub fn broken_loop(
    plant: &Plant,
    ctrl: &ControllerStateSpace,
    axis: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let np = plant.n_states();
    let nc = ctrl.a.nrows();
    let n = np + nc;
    let mut c_closed = ctrl.c.clone();
    c_closed.row_mut(axis).fill(0.0);
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (np, np)).copy_from(&plant.a);
    a.view_mut((0, np), (np, nc))
        .copy_from(&(&plant.b_current * &c_closed));
    a.view_mut((np, 0), (nc, np))
        .copy_from(&(&ctrl.b * &plant.c_sensor));
    a.view_mut((np, np), (nc, nc)).copy_from(&ctrl.a);
    let mut b = DMatrix::zeros(n, 1);
    b.view_mut((0, 0), (np, 1))
        .copy_from(&plant.b_current.column(axis));
    let mut c = DMatrix::zeros(1, n);
    c.view_mut((0, np), (1, nc)).copy_from(&ctrl.c.row(axis));
    (a, b, c)
}

/// Log-spaced frequency grid [rad/s].
pub fn log_grid(w_min: f64, w_max: f64, n: usize) -> Vec<f64> {
    let (a, b) = (w_min.ln(), w_max.ln());
    (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

/// Margins read off `L(jw)` on a dense grid, crossings refined linearly.
pub fn axis_margins(axis: &'static str, w: &[f64], l: &[Complex<f64>]) -> AxisMargins {
    let mut pm = f64::INFINITY;
    let mut pm_w = f64::NAN;
    let mut gm_up = f64::INFINITY;
    let mut gm_down = f64::INFINITY;
    let mut s_peak = 0.0;
    let mut s_peak_w = f64::NAN;
    for k in 0..w.len() {
        let s = 1.0 / (Complex::new(1.0, 0.0) + l[k]).norm();
        if s > s_peak {
            s_peak = s;
            s_peak_w = w[k];
        }
        if k == 0 {
            continue;
        }
        let (l0, l1) = (l[k - 1], l[k]);
        // Gain crossover |L| = 1.
        let (m0, m1) = (l0.norm().ln(), l1.norm().ln());
        if m0.signum() != m1.signum() {
            let f = m0 / (m0 - m1);
            let lc = l0 + (l1 - l0) * f;
            let margin = 180.0 - (lc.arg().to_degrees()).abs();
            if margin < pm {
                pm = margin;
                pm_w = w[k - 1] + (w[k] - w[k - 1]) * f;
            }
        }
        // Phase crossover: L crosses the negative real axis.
        if l0.im.signum() != l1.im.signum() {
            let f = l0.im / (l0.im - l1.im);
            let re = l0.re + (l1.re - l0.re) * f;
            if re < 0.0 {
                let g = -20.0 * (-re).log10();
                if g > 0.0 {
                    gm_up = gm_up.min(g);
                } else {
                    gm_down = gm_down.min(-g);
                }
            }
        }
    }
    AxisMargins {
        axis,
        phase_margin_deg: pm,
        phase_crossover_hz: pm_w / (2.0 * std::f64::consts::PI),
        gain_margin_up_db: gm_up,
        gain_margin_down_db: gm_down,
        sensitivity_peak: s_peak,
        sensitivity_peak_hz: s_peak_w / (2.0 * std::f64::consts::PI),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_zones_change_at_3_4_and_5() {
        let zones = [1.3, 2.99, 3.0, 3.99, 4.0, 4.99, 5.0, 9.0, f64::NAN]
            .map(|s| IsoZone::from_sensitivity_peak(s).name());
        assert_eq!(zones, ["A", "A", "B", "B", "C", "C", "D", "D", "D"]);
        assert!(IsoZone::A < IsoZone::D);
        assert_eq!(serde_json::to_value(IsoZone::B).unwrap(), "B");
    }

    #[test]
    fn system_margins_are_the_loop_responses_per_axis() {
        let sys = RotorAmbSystem::default_rotor().unwrap();
        let w = log_grid(1.0, 2e5, 500);
        let axes = sys.margins(Model::Full, 315.0, &w).unwrap();
        let plant = sys.plant(Model::Full, 315.0).unwrap();
        assert_eq!(axes.len(), 4);
        for (axis, a) in axes.iter().enumerate() {
            assert_eq!(a.margins.axis, AXES[axis]);
            let l = loop_response(&plant, &sys.controller(), axis, &w);
            assert_eq!(a.open_loop, l);
            assert_eq!(a.margins, axis_margins(AXES[axis], &w, &l));
            assert_eq!(a.margins.iso_zone(), IsoZone::A);
            assert_eq!(
                a.margins.sensitivity_peak_db(),
                20.0 * a.margins.sensitivity_peak.log10()
            );
        }
    }
}
