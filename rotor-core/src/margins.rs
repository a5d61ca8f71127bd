//! Stability margins of the AMB loop, one axis at a time.
//!
//! The loop is broken at the current input of one axis with the other three
//! closed (the usual AMB commissioning measurement, ISO 14839-3). With
//! `T(s)` the transfer from the injected current to the controller's
//! output, closing the loop means `1 - T = 0`; we report `L = -T` so that the
//! familiar negative-feedback reading (`1 + L`) holds.

use crate::analysis::response::frequency_response;
use crate::closed_loop::Plant;
use crate::controller::ControllerStateSpace;
use nalgebra::{Complex, DMatrix};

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
