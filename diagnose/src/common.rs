//! Arguments shared by the commands and the model each one analyses.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use clap::ValueEnum;
use nalgebra::{Complex, DMatrix, DVector};
use rotor_core::analysis::{mode_shape, modes, Mode, Whirl};
use rotor_core::{Model, RotorAmbSystem, RotorError, RotorSpec};
use serde::Serialize;

use crate::error::{Error, Result};

/// `--rotor` and `--json`, flattened into every command.
#[derive(Debug, Clone, clap::Args)]
pub struct RotorArgs {
    /// Rotor file (TOML). Default: the shipped rotor (rotors/default.toml).
    #[arg(long, value_name = "FILE")]
    pub rotor: Option<PathBuf>,
    /// Machine-readable JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

impl RotorArgs {
    /// Reads, validates and builds the rotor-AMB system. Errors name the
    /// file, the field and the value.
    pub fn load(&self) -> Result<RotorAmbSystem> {
        match &self.rotor {
            None => Ok(RotorAmbSystem::from_spec(&RotorSpec::default())?),
            Some(path) => {
                let spec = RotorSpec::from_file(path).map_err(|e| self.in_file(e))?;
                RotorAmbSystem::from_spec(&spec).map_err(|e| self.in_file(e))
            }
        }
    }

    /// The rotor file's contents (default: the shipped rotor), errors naming the file.
    pub fn spec(&self) -> Result<RotorSpec> {
        match &self.rotor {
            None => Ok(RotorSpec::default()),
            Some(path) => RotorSpec::from_file(path).map_err(|e| self.in_file(e)),
        }
    }

    /// Like [`Self::load`], but for `--bearings linear:K:C` the AMB loop is
    /// not built, so a rotor whose AMB loop is unstable (e.g. one without
    /// material damping) can still be analysed on linear bearings.
    pub fn load_for(&self, bearings: Bearings) -> Result<RotorAmbSystem> {
        match bearings {
            Bearings::Amb => self.load(),
            Bearings::Linear { .. } => {
                RotorAmbSystem::without_loop_check(&self.spec()?).map_err(|e| self.in_file(e))
            }
        }
    }

    fn in_file(&self, e: RotorError) -> Error {
        match (&self.rotor, e) {
            (Some(path), e @ RotorError::InvalidParameter { .. }) => Error::RotorFile {
                path: path.clone(),
                source: e,
            },
            (_, e) => Error::Rotor(e),
        }
    }

    /// Label of the rotor for reports.
    pub fn label(&self) -> String {
        self.rotor.as_ref().map_or_else(
            || "default rotor (rotors/default.toml)".to_string(),
            |p| p.display().to_string(),
        )
    }
}

/// Mechanical model, `--model full|reduced`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelArg {
    /// Finite-element model, Eq. (9)-(12).
    Full,
    /// Four rigid discs on three massless shaft elements (Fig. 4, Eq. 17-19).
    Reduced,
}

impl ModelArg {
    pub fn model(self) -> Model {
        match self {
            ModelArg::Full => Model::Full,
            ModelArg::Reduced => Model::Reduced,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ModelArg::Full => "full",
            ModelArg::Reduced => "reduced",
        }
    }
}

/// `--bearings amb | linear:K:C`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bearings {
    /// The AMBs with their controller (closed loop, Eq. 15-16).
    Amb,
    /// Isotropic linear bearings at d1 and d4 instead of the AMBs.
    Linear {
        stiffness_n_m: f64,
        damping_n_s_m: f64,
    },
}

impl FromStr for Bearings {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        if s == "amb" {
            return Ok(Bearings::Amb);
        }
        let parts: Vec<&str> = s.split(':').collect();
        match parts.as_slice() {
            ["linear", k, c] => {
                let num = |name: &str, v: &str| -> std::result::Result<f64, String> {
                    let x: f64 = v.trim().parse().map_err(|_| format!("{name} `{v}` is not a number"))?;
                    if !x.is_finite() || x < 0.0 {
                        return Err(format!("{name} = {x} must be finite and >= 0"));
                    }
                    Ok(x)
                };
                Ok(Bearings::Linear { stiffness_n_m: num("stiffness K [N/m]", k)?, damping_n_s_m: num("damping C [N s/m]", c)? })
            }
            _ => Err("expected `amb` or `linear:K:C` (K [N/m], C [N s/m], both >= 0), e.g. `linear:1e6:0`".into()),
        }
    }
}

impl Bearings {
    pub fn describe(&self) -> String {
        match self {
            Bearings::Amb => "AMBs with controller (closed loop)".into(),
            Bearings::Linear {
                stiffness_n_m,
                damping_n_s_m,
            } => {
                format!("linear bearings K = {stiffness_n_m:e} N/m, C = {damping_n_s_m:e} N s/m at d1, d4 (no AMB, no controller)")
            }
        }
    }
}

/// `--speeds FROM:TO:N` [rad/s]: N equally spaced speeds from FROM to TO.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedRange {
    pub from: f64,
    pub to: f64,
    pub n: usize,
}

impl FromStr for SpeedRange {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let parts: Vec<&str> = s.split(':').collect();
        let [from, to, n] = parts.as_slice() else {
            return Err(format!(
                "`{s}` is not FROM:TO:N (speeds in rad/s, N points), e.g. 0:500:101"
            ));
        };
        let speed = |name: &str, v: &str| -> std::result::Result<f64, String> {
            let x: f64 = v
                .trim()
                .parse()
                .map_err(|_| format!("{name} `{v}` is not a number"))?;
            if !x.is_finite() || x < 0.0 {
                return Err(format!("{name} = {x} rad/s must be finite and >= 0"));
            }
            Ok(x)
        };
        let (from, to) = (speed("FROM", from)?, speed("TO", to)?);
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("N `{n}` is not a positive integer"))?;
        if n == 0 || n > 100_000 {
            return Err(format!("N = {n} must be in 1..=100000"));
        }
        if to < from {
            return Err(format!("TO = {to} must be >= FROM = {from}"));
        }
        if n == 1 && to != from {
            return Err(format!("N = 1 needs FROM = TO (got {from}:{to})"));
        }
        if n > 1 && to == from {
            return Err(format!("FROM = TO = {from} needs N = 1"));
        }
        Ok(SpeedRange { from, to, n })
    }
}

impl SpeedRange {
    pub fn speeds(&self) -> Vec<f64> {
        if self.n == 1 {
            return vec![self.from];
        }
        (0..self.n)
            .map(|k| self.from + (self.to - self.from) * k as f64 / (self.n - 1) as f64)
            .collect()
    }
}

/// A speed argument [rad/s]: finite and >= 0.
pub fn parse_speed(s: &str) -> std::result::Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if !x.is_finite() || x < 0.0 {
        return Err(format!("{x} rad/s must be finite and >= 0"));
    }
    Ok(x)
}

/// A state matrix and what its states are.
#[derive(Debug, Clone)]
pub struct StateModel {
    pub a: DMatrix<f64>,
    /// Leading mechanical states `[q; q']`.
    pub n_mech: usize,
    /// Displacement DOFs `q`.
    pub n_dof: usize,
    /// Spin speed [rad/s].
    pub speed: f64,
    /// Disc forces -> state derivative (8 columns, `y_d1, z_d1, ..., z_d4`).
    pub b_force: DMatrix<f64>,
    /// State -> disc displacements and velocities (16 rows).
    pub c_disc: DMatrix<f64>,
}

/// The state model of the rotor at `speed` on the given bearings.
pub fn state_model(
    sys: &RotorAmbSystem,
    bearings: Bearings,
    model: ModelArg,
    speed: f64,
) -> Result<StateModel> {
    match bearings {
        Bearings::Amb => {
            let cl = sys.closed_loop(model.model(), speed)?;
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
            let mech = sys.mechanical(model.model())?;
            let a = mech.state_matrix_with_linear_bearings(stiffness_n_m, damping_n_s_m, speed)?;
            // Same state [q; q'] as the AMB plant, so its input/output maps apply.
            let plant = sys.plant(model.model(), speed)?;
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

/// Shape class of a rotor mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// Mostly rigid translation on the bearings (both bearings in phase).
    RigidCylindrical,
    /// Mostly rigid tilt on the bearings (bearings in anti-phase).
    RigidConical,
    /// Mostly shaft bending: at least half of the modal stiffness is shaft strain energy.
    Bending,
}

impl Shape {
    pub fn name(self) -> &'static str {
        match self {
            Shape::RigidCylindrical => "rigid-cyl",
            Shape::RigidConical => "rigid-con",
            Shape::Bending => "bending",
        }
    }
}

/// Classifies mode shapes by where their potential energy sits.
///
/// The bending share of a mode `q` with eigenvalue `lambda` is the shaft's
/// strain energy `q^H K q` (`K`: the free-free shaft alone) over the whole
/// modal stiffness `Re(-lambda^2 q^H M q - lambda q^H (C + Omega G) q)`,
/// which by the equation of motion is the shaft's plus the bearings' part,
/// whatever the bearings are (AMB loop or linear springs): about 1 when the
/// bearings hardly move (pinned-pinned bending), about 0 for a rigid rotor
/// bouncing or rocking on its bearings. A mass-norm projection onto rigid-body shapes cannot
/// tell these apart on this rotor, whose mass sits in four discs.
/// Rigid modes are called cylindrical or conical from their best rigid
/// fit (translation at mid-span against tilt times half the span).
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
    pub fn new(sys: &RotorAmbSystem, model: ModelArg) -> Result<ShapeBasis> {
        let mech = sys.mechanical(model.model())?;
        let x: Vec<f64> = match model {
            ModelArg::Full => sys.rotor.node_positions().to_vec(),
            ModelArg::Reduced => sys.spec.discs.iter().map(|d| d.position_m).collect(),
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

    /// Bending share (see the type's doc) and the class of mode `q` with
    /// eigenvalue `lambda` at spin speed `speed` [rad/s].
    pub fn classify(
        &self,
        q: &DVector<Complex<f64>>,
        lambda: Complex<f64>,
        speed: f64,
    ) -> (f64, Shape) {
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
        (share, shape)
    }
}

/// Who owns a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Rotor,
    Controller,
}

/// A mode as the commands report it.
#[derive(Debug, Clone, Serialize)]
pub struct ModeReport {
    /// Undamped natural frequency `|lambda| / 2 pi` [Hz].
    pub frequency_hz: f64,
    /// `Im(lambda) / 2 pi` [Hz].
    pub damped_frequency_hz: f64,
    pub damping_ratio: f64,
    /// `null` when overdamped.
    pub log_dec: Option<f64>,
    pub whirl: Whirl,
    pub kind: Kind,
    /// Rotor modes only.
    pub shape: Option<Shape>,
    /// Shaft strain energy over the modal stiffness (1: pure bending, 0:
    /// rigid on the bearings), rotor modes only.
    pub bending_share: Option<f64>,
    pub rotor_participation: f64,
    pub eigenvalue_re: f64,
    pub eigenvalue_im: f64,
}

pub fn whirl_name(w: Whirl) -> &'static str {
    match w {
        Whirl::Forward => "forward",
        Whirl::Backward => "backward",
        Whirl::Mixed => "mixed",
        Whirl::None => "none",
    }
}

/// All modes of `sm`, sorted by natural frequency, rotor modes classified.
pub fn mode_reports(sm: &StateModel, basis: &ShapeBasis) -> Vec<ModeReport> {
    modes(&sm.a, sm.n_mech, sm.n_dof)
        .into_iter()
        .map(|m| report(m, sm, basis))
        .collect()
}

pub fn report(m: Mode, sm: &StateModel, basis: &ShapeBasis) -> ModeReport {
    let kind = if m.rotor_participation > 0.5 {
        Kind::Rotor
    } else {
        Kind::Controller
    };
    let (bending_share, shape) = if kind == Kind::Rotor {
        let lambda = Complex::new(m.eigenvalue_re, m.eigenvalue_im);
        let q = mode_shape(&sm.a, lambda, sm.n_dof);
        let (f, s) = basis.classify(&q, lambda, sm.speed);
        (Some(f), Some(s))
    } else {
        (None, None)
    };
    ModeReport {
        frequency_hz: m.frequency_hz,
        damped_frequency_hz: m.damped_frequency_hz,
        damping_ratio: m.damping_ratio,
        log_dec: m.log_dec.is_finite().then_some(m.log_dec),
        whirl: m.whirl,
        kind,
        shape,
        bending_share,
        rotor_participation: m.rotor_participation,
        eigenvalue_re: m.eigenvalue_re,
        eigenvalue_im: m.eigenvalue_im,
    }
}

/// Writes `text` to `out`, mapping the error to the stdout path.
pub fn emit(out: &mut dyn std::io::Write, text: &str) -> Result<()> {
    out.write_all(text.as_bytes())
        .map_err(|e| Error::io("<stdout>", e))
}

/// Pretty JSON of `value` plus a newline.
pub fn emit_json(out: &mut dyn std::io::Write, value: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Error::io("<stdout>", std::io::Error::other(e)))?;
    emit(out, &text)?;
    emit(out, "\n")
}

/// Refuses a `--plot` path that is not an .svg file.
pub fn check_svg_path(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("svg") => Ok(()),
        _ => Err(Error::arg(
            "--plot",
            path.display(),
            "must be a file name ending in .svg (only SVG output is built in)",
        )),
    }
}

pub const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
