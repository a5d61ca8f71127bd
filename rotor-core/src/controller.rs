//! The 6th-order SISO AMB controller of Eq. (4), one per axis, and its state
//! space Eq. (5)-(8).
//!
//! The paper gives the structure but no coefficients. [`ControllerDesign`]
//! builds them from engineering parameters (a PID with filtered derivative, a
//! phase lead and low-pass roll-off, multiplied out to 6th order), so that a
//! user can either load raw coefficients or re-tune the design.

use crate::error::{Result, RotorError};
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// `G(s) = (c5 s^5 + ... + c0) / (s^6 + a5 s^5 + ... + a0)`, Eq. (4), from
/// sensor voltage [V] to amplifier command voltage [V].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TransferFunction6 {
    /// `c0..c5` (ascending powers of s).
    pub numerator: [f64; 6],
    /// `a0..a5` (ascending powers; the s^6 coefficient is 1).
    pub denominator: [f64; 6],
}

impl TransferFunction6 {
    /// Frequency response at complex frequency `s` [rad/s].
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let num = horner(&self.numerator, s);
        let den = horner(&self.denominator, s) + s.powi(6);
        num / den
    }

    /// Frequency scale `w0 = a0^(1/6)` [rad/s] (the geometric mean of the
    /// pole magnitudes), or 1 rad/s if `a0 = 0`.
    pub fn time_scale(&self) -> f64 {
        let a0 = self.denominator[0].abs();
        if a0 > 0.0 {
            a0.powf(1.0 / 6.0)
        } else {
            1.0
        }
    }

    /// Controllable canonical form with `B = e1` as in Eq. (8), written in
    /// the normalised time `tau = w0 t` ([`Self::time_scale`]):
    /// `x1' = w0 (-a~5 x1 - ... - a~0 x6 + u)`, `x_k' = w0 x_{k-1}`,
    /// `y = c~5 x1 + ... + c~0 x6` with `a~k = a_k w0^(k-6)`,
    /// `c~k = c_k w0^(k-6)`. It is Eq. (5)-(8) for `G(w0 p)`, the same
    /// transfer function; without the scaling the coefficients reach 1e19
    /// and the matrix exponential and eigenvalues lose every digit.
    /// States: `x6 = w`, `x1 = d^5 w / d tau^5` with `w = u / den`.
    /// Eq. (8) lists `C` as `[c0 .. c5]`; with its `B = e1` the matching
    /// order is descending, which is what we use.
    pub fn canonical_state_space(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        // Eq. (5), (8)
        let w0 = self.time_scale();
        let mut a = DMatrix::zeros(6, 6);
        let mut c = DMatrix::zeros(1, 6);
        for k in 0..6 {
            let p = w0.powi(5 - k as i32 - 6);
            a[(0, k)] = -self.denominator[5 - k] * p * w0;
            c[(0, k)] = self.numerator[5 - k] * p;
        }
        for k in 1..6 {
            a[(k, k - 1)] = w0;
        }
        let mut b = DMatrix::zeros(6, 1);
        b[(0, 0)] = w0;
        (a, b, c)
    }

    /// Poles of G(s): eigenvalues of the companion matrix.
    pub fn poles(&self) -> Vec<Complex<f64>> {
        let (a, _, _) = self.canonical_state_space();
        a.complex_eigenvalues().iter().copied().collect()
    }

    /// Zeros of G(s), smallest magnitude first: the roots of the numerator,
    /// as eigenvalues of its companion matrix. Leading coefficients below
    /// `1e-14` of the largest count as zero, so that a multiplied-out design
    /// (3 zeros in a 6-coefficient numerator, [`ControllerDesign`]) does not
    /// report roots at infinity from rounding noise.
    pub fn zeros(&self) -> Vec<Complex<f64>> {
        polynomial_roots(&self.numerator)
    }

    fn validate(&self, field: &str) -> Result<()> {
        for (i, v) in self.numerator.iter().enumerate() {
            if !v.is_finite() {
                return Err(RotorError::invalid(
                    format!("{field}.numerator[{i}]"),
                    v,
                    "must be finite",
                ));
            }
        }
        for (i, v) in self.denominator.iter().enumerate() {
            if !v.is_finite() {
                return Err(RotorError::invalid(
                    format!("{field}.denominator[{i}]"),
                    v,
                    "must be finite",
                ));
            }
        }
        // Necessary for a stable monic polynomial (Routh-Hurwitz), and it
        // catches roots the eigenvalue solver cannot resolve (a0 < 0 with
        // a1 ~ 1e19 puts a root at +1e-19 rad/s).
        for (k, &a) in self.denominator.iter().enumerate() {
            if a <= 0.0 {
                return Err(RotorError::invalid(
                    format!("{field}.denominator[{k}]"),
                    a,
                    "the controller itself must be stable, and a stable denominator has every coefficient > 0 (Routh-Hurwitz)",
                ));
            }
        }
        if let Some(p) = self.poles().iter().find(|p| p.re >= 0.0 || p.re.is_nan()) {
            return Err(RotorError::invalid(
                format!("{field}.denominator"),
                format!("{:?}", self.denominator),
                format!(
                    "the controller itself must be stable, but it has the pole {:.4}{:+.4}i rad/s",
                    p.re, p.im
                ),
            ));
        }
        Ok(())
    }
}

/// Roots of `c0 + c1 s + ... + cn s^n` (ascending powers) by the companion
/// matrix, sorted by magnitude; none for a constant or zero polynomial.
fn polynomial_roots(c: &[f64]) -> Vec<Complex<f64>> {
    let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let Some(deg) = c.iter().rposition(|v| v.abs() > 1e-14 * scale) else {
        return Vec::new();
    };
    if deg == 0 {
        return Vec::new();
    }
    let mut m = DMatrix::zeros(deg, deg);
    for k in 0..deg {
        m[(0, k)] = -c[deg - 1 - k] / c[deg];
    }
    for k in 1..deg {
        m[(k, k - 1)] = 1.0;
    }
    let mut r: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
    r.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    r
}

fn horner(c: &[f64; 6], s: Complex<f64>) -> Complex<f64> {
    c.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, &ck| acc * s + ck)
}

/// Multiplies polynomials given in ascending powers.
fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Engineering parameters of the default controller design:
///
/// `G(s) = -K (1 + wi/(s + eps)) (1 + s/wd)/(1 + s/(n wd)) (1 + s/wl)/(1 + s/(m wl))
///         * wf^2/(s^2 + 2 zf wf s + wf^2) * wb/(s + wb)`
///
/// i.e. a PID (leaky integrator, derivative filtered at `n wd`), a phase
/// lead around the bending modes, a 2nd-order roll-off and a 1st-order
/// bandwidth limit (sensor and amplifier): 6 poles, 3 zeros.
/// The minus sign is physics, not taste: with Table 2's negative amplifier
/// gain, `-km_i kp ks G(s)` must act as a restoring stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerDesign {
    /// Proportional gain `K` [V/V].
    pub gain: f64,
    /// Integral corner `wi` [rad/s].
    pub integral_corner_rad_s: f64,
    /// Integrator leak `eps` [rad/s], > 0: a pure integrator (0) would make
    /// the controller only marginally stable, and it is refused.
    pub integrator_leak_rad_s: f64,
    /// Derivative corner `wd` [rad/s].
    pub derivative_corner_rad_s: f64,
    /// Derivative filter ratio `n` (pole at `n wd`).
    pub derivative_filter_ratio: f64,
    /// Lead corner `wl` [rad/s].
    pub lead_corner_rad_s: f64,
    /// Lead ratio `m` (pole at `m wl`).
    pub lead_ratio: f64,
    /// Roll-off natural frequency `wf` [rad/s].
    pub rolloff_rad_s: f64,
    /// Roll-off damping ratio `zf`.
    pub rolloff_damping: f64,
    /// Bandwidth limit `wb` [rad/s].
    pub bandwidth_rad_s: f64,
}

impl Default for ControllerDesign {
    fn default() -> Self {
        ControllerDesign {
            gain: 0.2,
            integral_corner_rad_s: 4.0,
            integrator_leak_rad_s: 0.5,
            derivative_corner_rad_s: 100.0,
            derivative_filter_ratio: 12.0,
            lead_corner_rad_s: 2000.0,
            lead_ratio: 3.0,
            rolloff_rad_s: 2.0 * std::f64::consts::PI * 1500.0,
            rolloff_damping: 0.6,
            bandwidth_rad_s: 2.0 * std::f64::consts::PI * 3000.0,
        }
    }
}

impl ControllerDesign {
    /// Multiplies the factors out into the coefficients of Eq. (4).
    pub fn transfer_function(&self) -> TransferFunction6 {
        let d = self;
        let k = -d.gain;
        // PID: (s + eps + wi)/(s + eps) * (1 + s/wd)/(1 + s/(n wd))
        let pid_num = poly_mul(
            &[d.integrator_leak_rad_s + d.integral_corner_rad_s, 1.0],
            &[1.0, 1.0 / d.derivative_corner_rad_s],
        );
        let pid_den = poly_mul(
            &[d.integrator_leak_rad_s, 1.0],
            &[
                1.0,
                1.0 / (d.derivative_filter_ratio * d.derivative_corner_rad_s),
            ],
        );
        let lead_num = [1.0, 1.0 / d.lead_corner_rad_s];
        let lead_den = [1.0, 1.0 / (d.lead_ratio * d.lead_corner_rad_s)];
        let wf2 = d.rolloff_rad_s * d.rolloff_rad_s;
        let lp_den = [wf2, 2.0 * d.rolloff_damping * d.rolloff_rad_s, 1.0];
        let bw_den = [d.bandwidth_rad_s, 1.0];
        let num = poly_mul(&pid_num, &lead_num);
        let den = poly_mul(&poly_mul(&poly_mul(&pid_den, &lead_den), &lp_den), &bw_den);
        // Normalise to a monic denominator; the numerator carries K wf^2.
        let lead = den[6];
        let mut tf = TransferFunction6 {
            numerator: [0.0; 6],
            denominator: [0.0; 6],
        };
        for i in 0..6 {
            tf.denominator[i] = den[i] / lead;
        }
        for (i, v) in num.iter().enumerate() {
            tf.numerator[i] = k * wf2 * d.bandwidth_rad_s * v / lead;
        }
        tf
    }
}

/// Controller coefficients as a rotor file gives them: raw Eq. (4)
/// coefficients, or a design to multiply out, or nothing (the default design).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSpec {
    /// `[c0, ..., c5]` of Eq. (4); needs `denominator` too.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub numerator: Option<[f64; 6]>,
    /// `[a0, ..., a5]` of Eq. (4); needs `numerator` too.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub denominator: Option<[f64; 6]>,
    /// Used when no raw coefficients are given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design: Option<ControllerDesign>,
}

impl ControllerSpec {
    /// The transfer function all four axes use, validated (finite, stable).
    pub fn transfer_function(&self) -> Result<TransferFunction6> {
        let tf = match (self.numerator, self.denominator) {
            (Some(numerator), Some(denominator)) => TransferFunction6 {
                numerator,
                denominator,
            },
            (None, None) => self.design.unwrap_or_default().transfer_function(),
            (Some(_), None) => {
                return Err(RotorError::invalid(
                    "controller.denominator",
                    "missing",
                    "`numerator` is given, so `denominator` [a0..a5] is needed too",
                ))
            }
            (None, Some(_)) => {
                return Err(RotorError::invalid(
                    "controller.numerator",
                    "missing",
                    "`denominator` is given, so `numerator` [c0..c5] is needed too",
                ))
            }
        };
        tf.validate("controller")?;
        Ok(tf)
    }
}

/// The four controller axes in the order of Eq. (6): y1, y4, z1, z4.
pub const AXES: [&str; 4] = ["y1", "y4", "z1", "z4"];

/// Block-diagonal controller Eq. (6)-(7) for four identical axes.
/// Input: the four bearing displacements [m] (sensor gain `ks` inside `B_c`).
/// Output: the four control currents [A] (amplifier gain `kp` inside `C_c`);
/// the force per ampere `km_i` lives in the plant, so that the controller
/// FMU outputs currents (docs/design.md#fmu-signals).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerStateSpace {
    /// 24 x 24.
    pub a: DMatrix<f64>,
    /// 24 x 4, [1/m -> V].
    pub b: DMatrix<f64>,
    /// 4 x 24, [-> A].
    pub c: DMatrix<f64>,
}

impl ControllerStateSpace {
    pub fn new(tf: &TransferFunction6, sensor_gain_v_m: f64, amplifier_gain_a_v: f64) -> Self {
        // Eq. (6)-(8)
        let (a1, b1, c1) = tf.canonical_state_space();
        let mut a = DMatrix::zeros(24, 24);
        let mut b = DMatrix::zeros(24, 4);
        let mut c = DMatrix::zeros(4, 24);
        for ax in 0..4 {
            let o = 6 * ax;
            a.view_mut((o, o), (6, 6)).copy_from(&a1);
            b.view_mut((o, ax), (6, 1))
                .copy_from(&(&b1 * sensor_gain_v_m));
            c.view_mut((ax, o), (1, 6))
                .copy_from(&(&c1 * amplifier_gain_a_v));
        }
        ControllerStateSpace { a, b, c }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_form_reproduces_the_transfer_function() {
        let tf = ControllerDesign::default().transfer_function();
        let (a, b, c) = tf.canonical_state_space();
        for w in [1.0, 37.0, 315.0, 2000.0, 1e4] {
            let s = Complex::new(0.0, w);
            let n = a.nrows();
            let mut m = DMatrix::<Complex<f64>>::identity(n, n) * s;
            m -= a.map(|v| Complex::new(v, 0.0));
            let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
            let g = (c.map(|v| Complex::new(v, 0.0)) * x)[(0, 0)];
            let g0 = tf.eval(s);
            assert!((g - g0).norm() / g0.norm() < 1e-9, "w = {w}: {g} vs {g0}");
        }
    }

    #[test]
    fn design_factors_multiply_out_correctly() {
        let d = ControllerDesign::default();
        let tf = d.transfer_function();
        let s = Complex::new(3.0, 420.0);
        let one = Complex::new(1.0, 0.0);
        let f = -d.gain
            * (one + d.integral_corner_rad_s / (s + d.integrator_leak_rad_s))
            * (one + s / d.derivative_corner_rad_s)
            / (one + s / (d.derivative_filter_ratio * d.derivative_corner_rad_s))
            * (one + s / d.lead_corner_rad_s)
            / (one + s / (d.lead_ratio * d.lead_corner_rad_s))
            * d.rolloff_rad_s.powi(2)
            / (s * s + 2.0 * d.rolloff_damping * d.rolloff_rad_s * s + d.rolloff_rad_s.powi(2))
            * d.bandwidth_rad_s
            / (s + d.bandwidth_rad_s);
        assert!((tf.eval(s) - f).norm() / f.norm() < 1e-12);
    }

    #[test]
    fn zeros_are_the_closed_form_roots_of_the_numerator() {
        let tf = |numerator| TransferFunction6 {
            numerator,
            denominator: [1.0; 6],
        };
        let close = |got: &[Complex<f64>], want: &[Complex<f64>]| {
            assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).norm() < 1e-12 * w.norm().max(1.0),
                    "{got:?} vs {want:?}"
                );
            }
        };
        let re = |x| Complex::new(x, 0.0);
        // (s + 1)(s + 2)(s + 3) = s^3 + 6 s^2 + 11 s + 6, scaled by -4.
        let cubic = [6.0, 11.0, 6.0, 1.0, 0.0, 0.0].map(|c| -4.0 * c);
        close(&tf(cubic).zeros(), &[re(-1.0), re(-2.0), re(-3.0)]);
        // (s + 10)(s^2 + 2 s + 5): -10 and -1 +- 2i (the pair ordered by
        // nalgebra, so compare as a set on the imaginary part).
        let z = tf([50.0, 25.0, 12.0, 1.0, 0.0, 0.0]).zeros();
        assert_eq!(z.len(), 3, "{z:?}");
        for w in [Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0)] {
            assert!(z[..2].iter().any(|g| (g - w).norm() < 1e-12), "{z:?}");
        }
        assert!((z[2] - re(-10.0)).norm() < 1e-12, "{z:?}");
        // A constant and the zero polynomial have no zeros.
        assert!(tf([3.0, 0.0, 0.0, 0.0, 0.0, 0.0]).zeros().is_empty());
        assert!(tf([0.0; 6]).zeros().is_empty());
        // The default design: -(eps + wi), -wd, -wl (the numerator's s^4 and
        // s^5 terms are zero).
        let d = ControllerDesign::default();
        close(
            &d.transfer_function().zeros(),
            &[
                re(-(d.integrator_leak_rad_s + d.integral_corner_rad_s)),
                re(-d.derivative_corner_rad_s),
                re(-d.lead_corner_rad_s),
            ],
        );
    }

    #[test]
    fn unstable_controller_is_refused_with_field_name() {
        let spec = ControllerSpec {
            numerator: Some([1.0; 6]),
            denominator: Some([-1.0, 1.0, 1.0, 1.0, 1.0, 1.0]),
            design: None,
        };
        let err = spec.transfer_function().unwrap_err().to_string();
        assert!(err.contains("controller.denominator"), "{err}");
    }
}

#[cfg(test)]
mod more_tests {
    use super::*;

    #[test]
    fn negative_a0_is_an_unstable_controller() {
        let d = ControllerDesign::default().transfer_function();
        let mut den = d.denominator;
        den[0] = -1.0;
        let spec = ControllerSpec {
            numerator: Some(d.numerator),
            denominator: Some(den),
            design: None,
        };
        assert!(
            spec.transfer_function().is_err(),
            "{:?}",
            TransferFunction6 {
                numerator: d.numerator,
                denominator: den
            }
            .poles()
        );
    }
}
