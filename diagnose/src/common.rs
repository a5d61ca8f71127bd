//! Arguments shared by the commands and the model each one analyses.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use clap::ValueEnum;
use rotor_core::analysis::{Mode, Shape, ShapeBasis, ShapeClass, Whirl};
use rotor_core::bearing::Bearings;
use rotor_core::{Model, RotorAmbSystem, RotorError, RotorSpec, StateModel};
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
        self.load_for(None)
    }

    /// The rotor file's contents (default: the shipped rotor), errors naming the file.
    pub fn spec(&self) -> Result<RotorSpec> {
        match &self.rotor {
            None => Ok(RotorSpec::default()),
            Some(path) => RotorSpec::from_file(path).map_err(|e| self.in_file(e)),
        }
    }

    /// Like [`Self::load`], with `--bearings` (if given) in place of the
    /// rotor file's `[bearings]`. On linear bearings the AMB loop is not
    /// built, so a rotor whose AMB loop is unstable (e.g. one without
    /// material damping) can still be analysed on them.
    pub fn load_for(&self, bearings: Option<Bearings>) -> Result<RotorAmbSystem> {
        let mut spec = self.spec()?;
        if let Some(b) = bearings {
            spec.bearings = b;
        }
        RotorAmbSystem::from_spec(&spec).map_err(|e| self.in_file(e))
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

/// `--bearings` and `--model`, flattened into the commands that analyse
/// the rotor on its bearings (modes, campbell, unbalance).
#[derive(Debug, Clone, clap::Args)]
pub struct SystemArgs {
    /// `amb` (closed loop with the controller) or `linear:K:C` (isotropic
    /// linear bearings at d1 and d4 instead of the AMBs, K [N/m], C [N s/m]).
    /// Default: the rotor file's `[bearings]` (`amb` if it has none).
    #[arg(long, value_name = "amb|linear:K:C")]
    pub bearings: Option<Bearings>,
    /// Mechanical model.
    #[arg(long, value_enum, default_value_t = ModelArg::Full)]
    pub model: ModelArg,
}

/// `--speeds FROM:TO:N`, flattened into the commands that sweep the speed
/// (campbell, unbalance, controller). Each command states its default in its
/// help (`mut_arg`) and passes it to [`Self::or`].
#[derive(Debug, Clone, clap::Args)]
pub struct SpeedsArg {
    /// Speed range FROM:TO:N [rad/s].
    #[arg(long, value_name = "FROM:TO:N", allow_hyphen_values = true)]
    pub speeds: Option<SpeedRange>,
}

impl SpeedsArg {
    /// The given range, else `from:to:n`.
    pub fn or(&self, from: f64, to: f64, n: usize) -> SpeedRange {
        self.speeds.clone().unwrap_or(SpeedRange { from, to, n })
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
    sm.modes()
        .into_iter()
        .map(|m| report(m, sm, basis))
        .collect()
}

/// The report of mode `m` of `sm`, classified by `basis` if a rotor mode.
pub fn report(m: Mode, sm: &StateModel, basis: &ShapeBasis) -> ModeReport {
    let class = m.is_rotor_mode().then(|| basis.classify_mode(sm, &m));
    ModeReport::new(m, class)
}

impl ModeReport {
    /// The report of `m` with its shape class (rotor modes only).
    pub fn new(m: Mode, class: Option<ShapeClass>) -> ModeReport {
        ModeReport {
            frequency_hz: m.frequency_hz,
            damped_frequency_hz: m.damped_frequency_hz,
            damping_ratio: m.damping_ratio,
            log_dec: m.log_dec.is_finite().then_some(m.log_dec),
            whirl: m.whirl,
            kind: if m.is_rotor_mode() {
                Kind::Rotor
            } else {
                Kind::Controller
            },
            shape: class.map(|c| c.shape),
            bending_share: class.map(|c| c.bending_share),
            rotor_participation: m.rotor_participation,
            eigenvalue_re: m.eigenvalue_re,
            eigenvalue_im: m.eigenvalue_im,
        }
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
