//! A scenario's test signal: the `excitation = { ... }` table, written the
//! way a commissioning engineer states an ISO 14839-3 test (axis by name,
//! band, periods to average), turned into the controller FMU's
//! `excitation_*` parameters and checked against the run before anything
//! starts: the signal must not saturate the bearing, its period must be a
//! whole number of recorded samples, its band must lie below the recording's
//! Nyquist frequency and the run must hold the periods asked for.

use std::collections::BTreeMap;

use rotor_core::controller::AXES;
use rotor_core::excitation::{ExcitationKind, ExcitationSpec};
use rotor_core::RotorSpec;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scenario::Case;

/// `excitation = { axis = "z1", kind = "multisine", amplitude_a = 0.02, band_hz = [5, 2000], period_s = 1, periods = 20 }`,
/// or with `axes = ["y1", "y4", "z1", "z4"]` instead of `axis` the four
/// axes at once, a multisine's lines dealt to them in turn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// `y1`, `y4`, `z1` or `z4`.
    pub axis: Option<String>,
    /// Several axes at once (a multisine only): each line on one of them.
    pub axes: Option<Vec<String>>,
    pub kind: ExcitationKind,
    /// Peak of the test current [A].
    pub amplitude_a: f64,
    /// Excited band `[f_min, f_max]` [Hz].
    pub band_hz: [f64; 2],
    /// Signal period [s]; the frequency resolution is `1/period_s`.
    #[serde(default = "default_period")]
    pub period_s: f64,
    /// Periods to average. The run holds one more, in front, for the loop to
    /// settle (`duration_s` defaults to `(periods + 1) period_s`).
    pub periods: Option<u64>,
    /// Multisine: largest number of lines.
    pub lines: Option<u32>,
    /// Multisine phases / PRBS start state (default: the scenario's seed).
    pub seed: Option<u64>,
    /// Largest accepted peak [A] (default: the plant's bias current).
    pub current_limit_a: Option<f64>,
}

fn default_period() -> f64 {
    1.0
}

/// Periods in front of the averaged ones, for the loop to settle.
pub const SETTLE_PERIODS: u64 = 1;

/// The controller parameters the test signal is made of.
const PARAMETERS: [&str; 10] = [
    "excitation_kind",
    "excitation_axis",
    "excitation_amplitude_a",
    "excitation_f_min_hz",
    "excitation_f_max_hz",
    "excitation_period_s",
    "excitation_lines",
    "excitation_seed",
    "current_limit_a",
    "excitation_axes",
];

impl Excitation {
    /// The excited axes' indices in [`AXES`], in the order given.
    pub fn axis_indices(&self) -> Result<Vec<usize>> {
        let index = |key: &str, name: &str| {
            AXES.iter().position(|a| *a == name).ok_or_else(|| {
                Error::bad_input(format!("{key} = \"{name}\": must be one of y1, y4, z1, z4"))
            })
        };
        match (&self.axis, &self.axes) {
            (Some(a), None) => Ok(vec![index("excitation.axis", a)?]),
            (None, Some(names)) => {
                let mut out: Vec<usize> = Vec::new();
                for n in names {
                    let i = index("excitation.axes", n)?;
                    if out.contains(&i) {
                        return Err(Error::bad_input(format!(
                            "excitation.axes names \"{n}\" twice"
                        )));
                    }
                    out.push(i);
                }
                if out.is_empty() {
                    return Err(Error::bad_input(
                        "excitation.axes = []: name at least one of y1, y4, z1, z4",
                    ));
                }
                Ok(out)
            }
            (Some(_), Some(_)) => Err(Error::bad_input(
                "excitation sets both axis and axes: keep one",
            )),
            (None, None) => Err(Error::bad_input(
                "excitation needs axis = \"y1\" (or y4, z1, z4), or axes = [...] for several at once",
            )),
        }
    }

    /// The excited axes' names in [`AXES`] order (the generator's: its
    /// lines go to them in that order).
    pub fn axis_names(&self) -> Result<Vec<&'static str>> {
        let mut i = self.axis_indices()?;
        i.sort_unstable();
        Ok(i.into_iter().map(|a| AXES[a]).collect())
    }

    /// The generator's settings; `seed` and the bias current fill what the
    /// table leaves out.
    pub fn spec(&self, seed: u64) -> Result<ExcitationSpec> {
        let axes = self.axis_indices()?;
        let mask = if axes.len() > 1 {
            axes.iter().fold(0u8, |m, a| m | 1 << a)
        } else {
            0
        };
        Ok(ExcitationSpec {
            kind: self.kind,
            axis: *axes.iter().min().expect("one axis at least"),
            axes: mask,
            amplitude_a: self.amplitude_a,
            f_min_hz: self.band_hz[0],
            f_max_hz: self.band_hz[1],
            period_s: self.period_s,
            lines: self.lines.unwrap_or(ExcitationSpec::default().lines),
            seed: self.seed.unwrap_or(seed),
        })
    }

    /// Recorded columns a test needs: the injected current, the coil
    /// current, the bearing displacement of each excited axis.
    pub fn record(&self) -> Result<Vec<String>> {
        Ok(self
            .axis_names()?
            .into_iter()
            .flat_map(|a| {
                [
                    format!("controller.injected_{a}"),
                    format!("current_{a}"),
                    format!("bearing_{a}"),
                ]
            })
            .collect())
    }
}

/// The plant's bias current: the `[plant]` value if set, else the default
/// rotor's.
fn bias_current(plant: &BTreeMap<String, toml::Value>) -> f64 {
    plant
        .get("amb_bias_current_a")
        .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
        .unwrap_or(RotorSpec::default().amb.bias_current_a)
}

/// Fills `case.controller` and `case.record` from the table; `duration_set`
/// says whether the scenario chose its duration (else it is set here).
pub fn apply(case: &mut Case, duration_set: bool) -> Result<()> {
    let Some(x) = case.excitation.clone() else {
        return Ok(());
    };
    if let Some(p) = PARAMETERS
        .iter()
        .find(|p| case.controller.contains_key(**p))
    {
        return Err(Error::bad_input(format!(
            "[controller] {p} and an excitation table both set the test signal: keep one"
        )));
    }
    let limit = x
        .current_limit_a
        .unwrap_or_else(|| bias_current(&case.plant));
    let spec = x.spec(case.seed)?;
    spec.validate(limit)
        .map_err(|e| Error::bad_input(format!("excitation: {e}")))?;
    if let (Some(n), false) = (x.periods, duration_set) {
        case.duration_s = (n + SETTLE_PERIODS) as f64 * x.period_s;
    }
    let c = &mut case.controller;
    c.insert("excitation_kind".into(), (spec.kind.code() as i64).into());
    c.insert("excitation_axis".into(), (spec.axis as i64).into());
    if spec.axes != 0 {
        c.insert("excitation_axes".into(), (spec.axes as i64).into());
    }
    c.insert("excitation_amplitude_a".into(), spec.amplitude_a.into());
    c.insert("excitation_f_min_hz".into(), spec.f_min_hz.into());
    c.insert("excitation_f_max_hz".into(), spec.f_max_hz.into());
    c.insert("excitation_period_s".into(), spec.period_s.into());
    c.insert("excitation_lines".into(), (spec.lines as i64).into());
    let seed = i64::try_from(spec.seed).map_err(|_| {
        Error::bad_input(format!(
            "excitation.seed = {}: must be below 2^63 (a TOML integer)",
            spec.seed
        ))
    })?;
    c.insert("excitation_seed".into(), seed.into());
    c.insert("current_limit_a".into(), limit.into());
    for r in x.record()? {
        if !case.record.contains(&r) {
            case.record.push(r);
        }
    }
    Ok(())
}

/// Whether the run fits the test signal (also after command-line
/// overrides of the duration or the step).
pub fn check(case: &Case) -> Result<()> {
    let Some(x) = &case.excitation else {
        return Ok(());
    };
    if let Some(n) = x.periods {
        if n == 0 {
            return Err(Error::bad_input("excitation.periods = 0: must be >= 1"));
        }
        let need = (n + SETTLE_PERIODS) as f64 * x.period_s;
        if case.duration_s < need * (1.0 - 1e-12) {
            return Err(Error::bad_input(format!(
                "excitation.periods = {n} of period_s = {} s and {SETTLE_PERIODS} settling period need duration_s >= {need} s; the run has duration_s = {} s",
                x.period_s, case.duration_s
            )));
        }
    }
    let dt = case.step_s * case.decimation as f64;
    let samples = x.period_s / dt;
    if (samples - samples.round()).abs() > 1e-6 || samples.round() < 4.0 {
        return Err(Error::bad_input(format!(
            "excitation.period_s = {} s is not a whole number (>= 4) of recorded samples of step_s x decimation = {dt} s: whole periods are what the FRF averages",
            x.period_s
        )));
    }
    let nyquist = 0.5 / dt;
    if x.band_hz[1] >= nyquist {
        return Err(Error::bad_input(format!(
            "excitation.band_hz upper edge {} Hz is not below the recording's Nyquist frequency {nyquist} Hz (step_s x decimation = {dt} s)",
            x.band_hz[1]
        )));
    }
    if case.duration_s < (SETTLE_PERIODS + 2) as f64 * x.period_s * (1.0 - 1e-12) {
        return Err(Error::bad_input(format!(
            "excitation.period_s = {} s: the run (duration_s = {} s) must hold {SETTLE_PERIODS} settling and at least two averaged periods",
            x.period_s, case.duration_s
        )));
    }
    Ok(())
}

/// The sidecar's `excitation`: what was injected, where, and how to average it.
pub fn describe(case: &Case) -> serde_json::Value {
    let Some(x) = &case.excitation else {
        return serde_json::Value::Null;
    };
    let spec = x.spec(case.seed).ok();
    let lines: Vec<f64> = spec.map(|s| s.lines_hz()).unwrap_or_default();
    let excited = spec.map(|s| s.excited_axes()).unwrap_or_default();
    let first = excited.first().map_or("", |&i| AXES[i]);
    // Per excited axis its own lines (a single axis has them all).
    let axes: Vec<serde_json::Value> = excited
        .iter()
        .map(|&i| {
            serde_json::json!({
                "axis": AXES[i],
                "input_signal": format!("controller.injected_{}", AXES[i]),
                "lines_hz": spec.map(|s| s.lines_on_axis_hz(i)).unwrap_or_default(),
            })
        })
        .collect();
    serde_json::json!({
        "axis": first,
        "axes": axes,
        "kind": x.kind,
        "injection_point": "controller output: added to the control current",
        "input_signal": format!("controller.injected_{first}"),
        "amplitude_a": x.amplitude_a,
        "band_hz": x.band_hz,
        "period_s": x.period_s,
        "settle_periods": SETTLE_PERIODS,
        "periods": x.periods,
        "seed": spec.map(|s| s.seed),
        "lines_hz": lines,
    })
}
