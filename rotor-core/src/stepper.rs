//! Seeded, exact time steppers for the plant and the controller, and the
//! sampled-data closed loop built from them.
//!
//! The FMUs wrap exactly these types, so a loop run through any FMI master
//! and [`SampledLoop`] compute the same numbers in the same order.

mod kernel;

use crate::closed_loop::Plant;
use crate::controller::ControllerStateSpace;
use crate::discrete::{
    controller_step_limit, plant_step, plant_step_limit, ControllerStep, NoiseSpec, Unbalance,
};
use crate::error::{Result, RotorError};
use kernel::{AxisOutputMatrix, AxisStepMatrix, OutputMatrix, PageBuf, StepMatrix};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::excitation::Generator;

/// Page offsets [bytes] of the steppers' state vectors ([`PageBuf`]): apart
/// from each other and from the start of the matrices (offset 0), so the
/// vector stores and the matrix loads of a step never share a cache set at
/// the start of a page.
const Z_OFFSET: usize = 1024;
const NEXT_X_OFFSET: usize = 2560;

/// Few distinct step sizes are used in practice; keep the last ones.
const CACHE_LEN: usize = 4;

/// Steps that agree to this relative tolerance share their matrices. Masters
/// that keep time in integer nanoseconds pass `h = t_{k+1} - t_k`, which is
/// one ulp off now and then; rebuilding for it would cost a factorization
/// and, worse, redraw the noise through a freshly factorized covariance
/// (a square root of a near-singular matrix moves by ~1e-6 for a 1e-16
/// change). Using the cached step is exact to 1e-12 relative in `h`.
const SAME_STEP: f64 = 1e-12;

fn cached<T>(
    cache: &mut Vec<(u64, T)>,
    h: f64,
    build: impl FnOnce() -> Result<T>,
) -> Result<usize> {
    let key = h.to_bits();
    if let Some(i) = cache
        .iter()
        .position(|(k, _)| (f64::from_bits(*k) - h).abs() <= SAME_STEP * h.abs())
    {
        return Ok(i);
    }
    let value = build()?;
    if cache.len() == CACHE_LEN {
        cache.remove(0);
    }
    cache.push((key, value));
    Ok(cache.len() - 1)
}

/// The noise generator. Why xoshiro256++ and not ChaCha: a step draws one
/// Gaussian per column of the noise factor (~38), and with ChaCha12 that
/// sampling was a fifth of a closed-loop step (5 ns per 64-bit word on the
/// 2-core Zen 1 here, against ~1.3 ns). The streams are for simulation, not
/// for secrets: xoshiro256++ (Blackman & Vigna 2021) passes BigCrush and
/// PractRand, is defined by integer operations only (the same numbers on
/// every platform), and its whole state is 32 bytes, saved and restored
/// exactly with the FMU state.
type NoiseRng = Xoshiro256PlusPlus;

/// The random generator's full state (its four 64-bit words, little-endian),
/// so that a restored stepper continues with the very same noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RngState {
    pub words: [u8; 32],
}

fn rng_state(rng: &NoiseRng) -> RngState {
    RngState { words: rng.state() }
}

fn rng_from(state: &RngState) -> NoiseRng {
    NoiseRng::from_seed(state.words)
}

/// Complete dynamic state of a [`PlantStepper`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlantState {
    pub x: Vec<f64>,
    pub currents_a: [f64; 4],
    pub sensor_noise_m: [f64; 4],
    /// Measurement noise on the 16 disc outputs (zero when there is none).
    pub disc_noise: [f64; 16],
    pub rng: RngState,
    /// The measurement-noise stream ([`PlantStepper`]).
    pub measurement_rng: RngState,
}

impl PlantState {
    /// Little-endian byte image (FMU state serialization): `n: u64`, `x`,
    /// currents, sensor noise, disc noise, the two RNGs' 32-byte states.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(8 * (self.x.len() + 25) + 32);
        out.extend_from_slice(&(self.x.len() as u64).to_le_bytes());
        for v in self
            .x
            .iter()
            .chain(&self.currents_a)
            .chain(&self.sensor_noise_m)
            .chain(&self.disc_noise)
        {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&self.rng.words);
        out.extend_from_slice(&self.measurement_rng.words);
        out
    }

    /// Inverse of [`Self::to_bytes`]; refuses images of the wrong length.
    pub fn from_bytes(b: &[u8]) -> Result<PlantState> {
        let bad = || {
            RotorError::invalid(
                "serialized plant state",
                format!("{} bytes", b.len()),
                "is not a plant state image",
            )
        };
        let n = u64::from_le_bytes(b.get(..8).ok_or_else(bad)?.try_into().unwrap()) as usize;
        if n > 1 << 20 || b.len() != 8 + 8 * (n + 24) + 64 {
            return Err(bad());
        }
        let f = |i: usize| f64::from_le_bytes(b[8 + 8 * i..16 + 8 * i].try_into().unwrap());
        let o = 8 + 8 * (n + 24);
        Ok(PlantState {
            x: (0..n).map(f).collect(),
            currents_a: std::array::from_fn(|k| f(n + k)),
            sensor_noise_m: std::array::from_fn(|k| f(n + 4 + k)),
            disc_noise: std::array::from_fn(|k| f(n + 8 + k)),
            rng: RngState {
                words: b[o..o + 32].try_into().unwrap(),
            },
            measurement_rng: RngState {
                words: b[o + 32..o + 64].try_into().unwrap(),
            },
        })
    }
}

/// One cached plant step: `[Phi | Gamma_i | Gamma_o | L]`, multiplied by
/// `[x; u; o(t); xi]` in one pass (Eq. (12) sampled exactly).
#[derive(Debug, Clone)]
struct PlantStep {
    fused: StepMatrix,
    /// Columns of the noise factor `L`: Gaussians drawn per step.
    noise_rank: usize,
}

/// Steps the plant exactly over any `h` with held currents, the unbalance
/// oscillator and exact white-noise forces.
#[derive(Debug, Clone)]
pub struct PlantStepper {
    plant: Plant,
    unbalance: [Unbalance; 4],
    noise: NoiseSpec,
    cache: Vec<(u64, PlantStep)>,
    /// `[x; u; o; xi]`: the state and this step's inputs, laid out as the
    /// columns of [`PlantStep::fused`].
    z: PageBuf,
    next_x: PageBuf,
    sensor: OutputMatrix,
    disc: OutputMatrix,
    /// Noise-free sensor displacements of the current state.
    sensor_clean_m: [f64; 4],
    currents_a: [f64; 4],
    sensor_noise_m: [f64; 4],
    /// Measurement noise of the 16 disc outputs, drawn only when the disc
    /// noise intensities are not zero.
    disc_noise: [f64; 16],
    rng: NoiseRng,
    /// The measurement noise's own stream: the generator of `rng` jumped
    /// 2^128 draws ahead, so the same seed gives the same run with or
    /// without measurement noise (it only adds to the record).
    measurement_rng: NoiseRng,
}

impl PlantStepper {
    pub fn new(
        plant: Plant,
        unbalance: [Unbalance; 4],
        noise: NoiseSpec,
        seed: u64,
    ) -> PlantStepper {
        let n = plant.n_states();
        PlantStepper {
            sensor: OutputMatrix::new(&plant.c_sensor),
            disc: OutputMatrix::new(&plant.c_disc),
            plant,
            unbalance,
            noise,
            cache: Vec::new(),
            z: PageBuf::zeros(n, Z_OFFSET),
            next_x: PageBuf::zeros(n, NEXT_X_OFFSET),
            sensor_clean_m: [0.0; 4],
            currents_a: [0.0; 4],
            sensor_noise_m: [0.0; 4],
            disc_noise: [0.0; 16],
            rng: NoiseRng::seed_from_u64(seed),
            measurement_rng: {
                let mut r = NoiseRng::seed_from_u64(seed);
                r.jump();
                r
            },
        }
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The largest step [s] this plant's exact step can take
    /// ([`crate::discrete::plant_step_limit`]; 0: none).
    pub fn max_step_s(&self) -> f64 {
        plant_step_limit(&self.plant, &self.unbalance, &self.noise)
    }

    fn n(&self) -> usize {
        self.next_x.len()
    }

    /// Control currents [A], order y1, y4, z1, z4, held over the next step.
    pub fn set_currents(&mut self, currents_a: [f64; 4]) {
        self.currents_a = currents_a;
    }

    /// Advances from `t` to `t + h`. `t` sets the unbalance phase.
    pub fn step(&mut self, t: f64, h: f64) -> Result<()> {
        let (plant, unb, noise) = (&self.plant, &self.unbalance, &self.noise);
        let i = cached(&mut self.cache, h, || {
            let s = plant_step(plant, unb, noise, h)?;
            let fused = DMatrix::from_columns(
                &s.phi
                    .column_iter()
                    .chain(s.gamma_input.column_iter())
                    .chain(s.gamma_osc.column_iter())
                    .chain(s.noise_factor.column_iter())
                    .collect::<Vec<_>>(),
            );
            Ok(PlantStep {
                fused: StepMatrix::new(&fused),
                noise_rank: s.noise_factor.ncols(),
            })
        })?;
        let s = &self.cache[i].1;
        let n = self.next_x.len();
        self.z.resize(s.fused.ncols());
        // x <- Phi x + Gamma_i u + Gamma_o o(t) + L xi
        self.z[n..n + 4].copy_from_slice(&self.currents_a);
        let (sin, cos) = (self.plant.speed_rad_s * t).sin_cos(); // discrete::oscillator
        self.z[n + 4] = cos;
        self.z[n + 5] = sin;
        for v in &mut self.z[n + 6..n + 6 + s.noise_rank] {
            *v = self.rng.sample(StandardNormal);
        }
        s.fused.mul(&self.z, &mut self.next_x);
        self.z[..n].copy_from_slice(&self.next_x);
        let sd = (self.noise.sensor_intensity_m2_s / h).sqrt();
        for v in self.sensor_noise_m.iter_mut() {
            let e: f64 = self.rng.sample(StandardNormal);
            *v = sd * e;
        }
        let (dy, dv) = (
            self.noise.disc_intensity_m2_s,
            self.noise.disc_velocity_intensity_m2_per_s,
        );
        if dy != 0.0 || dv != 0.0 {
            let (sy, sv) = ((dy / h).sqrt(), (dv / h).sqrt());
            for (k, v) in self.disc_noise.iter_mut().enumerate() {
                let e: f64 = self.measurement_rng.sample(StandardNormal);
                *v = if k < 8 { sy } else { sv } * e;
            }
        }
        self.update_outputs();
        if !self.next_x.iter().all(|v| v.is_finite()) {
            return Err(RotorError::Numerical(format!(
                "plant state became non-finite in the step from t = {t} s"
            )));
        }
        Ok(())
    }

    fn update_outputs(&mut self) {
        let n = self.n();
        self.sensor.mul(&self.z[..n], &mut self.sensor_clean_m);
    }

    /// Bearing probe outputs [m] (y1, y4, z1, z4): gain x displacement +
    /// sensor noise + offset.
    pub fn sensor_m(&self) -> [f64; 4] {
        let o = &self.plant.sensor_offset_m;
        // The offset only where there is one: a healthy probe's output is
        // the sum it always was, bit for bit.
        std::array::from_fn(|k| {
            let y = self.sensor_clean_m[k] + self.sensor_noise_m[k];
            if o[k] != 0.0 {
                y + o[k]
            } else {
                y
            }
        })
    }

    /// `y_d1..y_d4, z_d1..z_d4` [m], then their velocities [m/s], with
    /// their measurement noise if any.
    pub fn disc_signals(&self) -> [f64; 16] {
        let mut y = [0.0; 16];
        self.disc.mul(&self.z[..self.n()], &mut y);
        if self.noise.disc_intensity_m2_s != 0.0
            || self.noise.disc_velocity_intensity_m2_per_s != 0.0
        {
            for (v, e) in y.iter_mut().zip(&self.disc_noise) {
                *v += e;
            }
        }
        y
    }

    pub fn state(&self) -> PlantState {
        PlantState {
            x: self.z[..self.n()].to_vec(),
            currents_a: self.currents_a,
            sensor_noise_m: self.sensor_noise_m,
            disc_noise: self.disc_noise,
            rng: rng_state(&self.rng),
            measurement_rng: rng_state(&self.measurement_rng),
        }
    }

    pub fn set_state(&mut self, s: &PlantState) -> Result<()> {
        let n = self.n();
        if s.x.len() != n {
            return Err(RotorError::invalid(
                "plant state",
                s.x.len(),
                format!("expected {n} states"),
            ));
        }
        self.z[..n].copy_from_slice(&s.x);
        self.currents_a = s.currents_a;
        self.sensor_noise_m = s.sensor_noise_m;
        self.disc_noise = s.disc_noise;
        self.rng = rng_from(&s.rng);
        self.measurement_rng = rng_from(&s.measurement_rng);
        self.update_outputs();
        Ok(())
    }
}

/// One cached controller step: `[Phi | Gamma]` times `[x; y]`, axis by axis.
#[derive(Debug, Clone)]
struct CtrlStep {
    fused: AxisStepMatrix,
}

/// Steps the controller exactly with the measured displacements held.
#[derive(Debug, Clone)]
pub struct ControllerStepper {
    ctrl: ControllerStateSpace,
    cache: Vec<(u64, CtrlStep)>,
    /// `[x; y]`, as the columns of [`CtrlStep::fused`].
    z: PageBuf,
    next_x: PageBuf,
    output: AxisOutputMatrix,
    currents_a: [f64; 4],
}

impl ControllerStepper {
    pub fn new(ctrl: ControllerStateSpace) -> ControllerStepper {
        let n = ctrl.a.nrows();
        ControllerStepper {
            output: AxisOutputMatrix::new(&ctrl.c),
            ctrl,
            cache: Vec::new(),
            z: PageBuf::zeros(n + 4, Z_OFFSET),
            next_x: PageBuf::zeros(n, NEXT_X_OFFSET),
            currents_a: [0.0; 4],
        }
    }

    fn n(&self) -> usize {
        self.next_x.len()
    }

    /// The largest step [s] the controller's exact step can take
    /// ([`crate::discrete::controller_step_limit`]; 0: none).
    pub fn max_step_s(&self) -> f64 {
        controller_step_limit(&self.ctrl)
    }

    /// Bearing displacements [m], order y1, y4, z1, z4.
    pub fn set_input(&mut self, y_m: [f64; 4]) {
        let n = self.n();
        self.z[n..].copy_from_slice(&y_m);
    }

    pub fn step(&mut self, h: f64) -> Result<()> {
        let ctrl = &self.ctrl;
        let i = cached(&mut self.cache, h, || {
            let s = ControllerStep::new(ctrl, h)?;
            let fused = DMatrix::from_columns(
                &s.phi
                    .column_iter()
                    .chain(s.gamma.column_iter())
                    .collect::<Vec<_>>(),
            );
            Ok(CtrlStep {
                fused: AxisStepMatrix::new(&fused),
            })
        })?;
        self.cache[i].1.fused.mul(&self.z, &mut self.next_x);
        let n = self.n();
        self.z[..n].copy_from_slice(&self.next_x);
        self.update_outputs();
        Ok(())
    }

    fn update_outputs(&mut self) {
        let n = self.n();
        self.output.mul(&self.z[..n], &mut self.currents_a);
    }

    /// Control currents [A] (y1, y4, z1, z4): strictly proper, from the state.
    pub fn currents_a(&self) -> [f64; 4] {
        self.currents_a
    }

    pub fn states(&self) -> &[f64] {
        &self.z[..self.n()]
    }

    pub fn set_states(&mut self, x: &[f64]) -> Result<()> {
        let n = self.n();
        if x.len() != n {
            return Err(RotorError::invalid(
                "controller state",
                x.len(),
                format!("expected {n} states"),
            ));
        }
        self.z[..n].copy_from_slice(x);
        self.update_outputs();
        Ok(())
    }

    pub fn input_m(&self) -> [f64; 4] {
        let n = self.n();
        std::array::from_fn(|k| self.z[n + k])
    }
}

/// Order in which a master exchanges values within one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ordering {
    /// Plant steps first, the controller then sees the new displacements.
    GaussSeidel,
    /// Both step with the values of the start of the step.
    Jacobi,
}

/// The sampled-data closed loop: plant and controller exchanging values
/// every `h`, exactly as an FMI master does with the two FMUs.
#[derive(Debug, Clone)]
pub struct SampledLoop {
    pub plant: PlantStepper,
    pub controller: ControllerStepper,
    pub ordering: Ordering,
    pub h: f64,
    /// Steps taken; time is `k h`, computed that way to avoid drift.
    pub k: u64,
    /// Test current added to one axis' control current, as the controller
    /// FMU's generator adds it ([`crate::excitation`]).
    pub excitation: Option<Generator>,
}

impl SampledLoop {
    pub fn new(
        plant: PlantStepper,
        controller: ControllerStepper,
        ordering: Ordering,
        h: f64,
    ) -> SampledLoop {
        SampledLoop {
            plant,
            controller,
            ordering,
            h,
            k: 0,
            excitation: None,
        }
    }

    /// With a test current on one axis (none when the generator is off).
    pub fn with_excitation(mut self, generator: Generator) -> SampledLoop {
        self.excitation = generator.is_on().then_some(generator);
        self
    }

    pub fn time(&self) -> f64 {
        self.k as f64 * self.h
    }

    /// The generator's clock as the controller FMU keeps it: the start of
    /// the last step plus `h` (which may differ from [`Self::time`] in the
    /// last bit).
    fn controller_clock(&self) -> f64 {
        if self.k == 0 {
            0.0
        } else {
            (self.k - 1) as f64 * self.h + self.h
        }
    }

    /// The injected currents now [A] (`injected_<axis>`).
    pub fn injected_a(&self) -> [f64; 4] {
        let t = self.controller_clock();
        std::array::from_fn(|axis| {
            self.excitation
                .as_ref()
                .map_or(0.0, |g| g.on_axis_a(axis, t))
        })
    }

    /// The coil control currents now [A]: the controller's plus the injected.
    pub fn currents_a(&self) -> [f64; 4] {
        let mut u = self.controller.currents_a();
        if self.excitation.is_some() {
            for (u, e) in u.iter_mut().zip(self.injected_a()) {
                *u += e;
            }
        }
        u
    }

    pub fn step(&mut self) -> Result<()> {
        let t = self.time();
        match self.ordering {
            Ordering::GaussSeidel => {
                self.plant.set_currents(self.currents_a());
                self.plant.step(t, self.h)?;
                self.controller.set_input(self.plant.sensor_m());
                self.controller.step(self.h)?;
            }
            Ordering::Jacobi => {
                let u = self.currents_a();
                let y = self.plant.sensor_m();
                self.plant.set_currents(u);
                self.controller.set_input(y);
                self.plant.step(t, self.h)?;
                self.controller.step(self.h)?;
            }
        }
        self.k += 1;
        Ok(())
    }
}

/// The sampled loop as one discrete LTI system driven by noise only:
/// `z_{k+1} = F z_k + e_k`, `E[e e^T] = Q`, with `z = [x_plant; x_ctrl]`
/// sampled after each full communication step.
pub fn sampled_loop_matrices(
    plant: &Plant,
    ctrl: &ControllerStateSpace,
    noise: &NoiseSpec,
    ordering: Ordering,
    h: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let none = [Unbalance::default(); 4];
    let p = plant_step(plant, &none, noise, h)?;
    let c = ControllerStep::new(ctrl, h)?;
    let (np, nc) = (plant.n_states(), ctrl.a.nrows());
    let n = np + nc;
    let gc_cs = &c.gamma * &plant.c_sensor; // nc x np
    let gp_cc = &p.gamma_input * &ctrl.c; // np x nc
    let v = DMatrix::<f64>::identity(4, 4) * (noise.sensor_intensity_m2_s / h);
    let mut f = DMatrix::zeros(n, n);
    let mut g = DMatrix::zeros(n, np + 4); // noise input [w; v]
    f.view_mut((0, 0), (np, np)).copy_from(&p.phi);
    f.view_mut((0, np), (np, nc)).copy_from(&gp_cc);
    g.view_mut((0, 0), (np, np)).fill_with_identity();
    match ordering {
        Ordering::Jacobi => {
            f.view_mut((np, 0), (nc, np)).copy_from(&gc_cs);
            f.view_mut((np, np), (nc, nc)).copy_from(&c.phi);
        }
        Ordering::GaussSeidel => {
            f.view_mut((np, 0), (nc, np)).copy_from(&(&gc_cs * &p.phi));
            f.view_mut((np, np), (nc, nc))
                .copy_from(&(&c.phi + &gc_cs * &gp_cc));
            g.view_mut((np, 0), (nc, np)).copy_from(&gc_cs);
        }
    }
    g.view_mut((np, np), (nc, 4)).copy_from(&c.gamma);
    let mut w = DMatrix::zeros(np + 4, np + 4);
    w.view_mut((0, 0), (np, np)).copy_from(&p.noise_cov);
    w.view_mut((np, np), (4, 4)).copy_from(&v);
    let q = &g * w * g.transpose();
    Ok((f, (&q + q.transpose()) * 0.5))
}
