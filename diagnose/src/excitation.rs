//! Frequency responses measured in excitation tests (ISO 14839-3): the
//! runs in which the controller injected a test current, read back, their
//! FRFs estimated ([`crate::frf`]) on the lines the test signal excited, and
//! the model's response of the same sampled loop beside them.

use nalgebra::Complex;
use rotor_core::analysis::injection::{injection_loop, InjectionLoop};
use rotor_core::closed_loop::Plant;
use rotor_core::controller::{ControllerSpec, AXES};
use rotor_core::{Model, RotorAmbSystem, RotorSpec};

use crate::data::sidecar::TestSignal;
use crate::data::{ReadOptions, Run};
use crate::error::{Error, Result};
use crate::frf::{estimate, FrfEstimate, FrfOptions, Window};

/// How a record is cut for the estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segmenting {
    /// Segment length [s]: the test signal's period for a periodic signal.
    pub segment_s: Option<f64>,
    /// Transient skipped at the start [s].
    pub skip_s: Option<f64>,
    pub confidence: f64,
}

/// One FRF measured in one run.
#[derive(Debug, Clone)]
pub struct Measured {
    pub run: String,
    pub input: String,
    pub output: String,
    pub estimate: FrfEstimate,
    /// Bins to report: the lines of the test signal (every bin with input
    /// power for a sweep or PRBS, every bin in the band for noise).
    pub bins: Vec<usize>,
    /// Sampling interval of the record [s].
    pub dt_s: f64,
    pub window: Window,
    /// The test signal, from the sidecar.
    pub test: Option<TestSignal>,
}

impl Measured {
    pub fn freq_hz(&self) -> Vec<f64> {
        self.bins
            .iter()
            .map(|&k| self.estimate.freq_hz[k])
            .collect()
    }
}

/// The test signal of a run, or an error saying the run has none or that
/// its axis and recorded signal disagree.
pub fn test_signal(run: &Run) -> Result<&TestSignal> {
    let t = run
        .sidecar
        .as_ref()
        .and_then(|s| s.excitation.as_ref())
        .ok_or_else(|| {
            Error::data(
                &run.path,
                "no test signal: the sidecar has no `excitation` (run a scenario with an excitation table, e.g. scenarios/sensitivity.toml)",
            )
        })?;
    for x in std::iter::once((&t.axis, &t.input_signal))
        .chain(t.axes.iter().map(|x| (&x.axis, &x.input_signal)))
    {
        let axis = AXES.iter().position(|a| a == x.0);
        if axis.is_none() || injected_axis(x.1) != axis {
            return Err(Error::data(
                &run.path,
                format!(
                    "sidecar `excitation`: axis \"{}\" and input_signal \"{}\" disagree (expected controller.injected_<axis> of y1, y4, z1 or z4)",
                    x.0, x.1
                ),
            ));
        }
    }
    Ok(t)
}

/// Whether the test kept the excited axis in the range where the bearing is
/// linear: a coil current (control plus test) above the bias current would
/// drive one coil of the pair below zero, which a real bearing cannot do, so
/// its force there is not the linearised one the model and a measured FRF
/// stand for. The simulated plant is linear and runs on regardless; this
/// says so. `None` when the current stayed within the bias, or when the
/// record has no `current_<axis>` or the sidecar no plant (nothing to judge).
pub fn coil_headroom(run: &Run, read: &ReadOptions) -> Option<String> {
    let t = test_signal(run).ok()?;
    let bias = run.sidecar.as_ref()?.plant.as_ref()?.amb.bias_current_a;
    let axes: Vec<String> = t.excited().into_iter().map(|a| a.axis).collect();
    let columns: Vec<String> = axes.iter().map(|a| format!("current_{a}")).collect();
    let mut peak = vec![0.0f64; axes.len()];
    run.read(read, &columns, &mut |row| {
        for (p, v) in peak.iter_mut().zip(row.values) {
            *p = p.max(v.abs());
        }
        Ok(())
    })
    .ok()?;
    let over: Vec<String> = axes
        .iter()
        .zip(&peak)
        .filter(|(_, p)| **p > bias)
        .map(|(a, p)| format!("the coil current of {a} peaked at {p:.4} A"))
        .collect();
    (!over.is_empty()).then(|| {
        format!(
            "{}: {}, beyond the bias current {bias:.4} A (test signal {:.4} A peak plus the control current): one coil of the pair would need a negative current, which a real bearing cannot give, so a real machine would not respond linearly to this test; lower amplitude_a",
            run.name,
            over.join(", "),
            t.amplitude_a
        )
    })
}

/// Reads `input` and `output` of `run` and estimates `H = output / input`.
/// With a test signal in the sidecar the segments are its periods (no
/// window), after its settling periods; otherwise `segmenting` must give
/// the segment length and the estimate uses a Hann window.
pub fn measure(
    run: &Run,
    read: &ReadOptions,
    input: &str,
    output: &str,
    segmenting: Segmenting,
) -> Result<Measured> {
    let test = run.sidecar.as_ref().and_then(|s| s.excitation.clone());
    let signals = [input.to_string(), output.to_string()];
    let (mut x, mut y) = (Vec::new(), Vec::new());
    let axis = run.read(read, &signals, &mut |row| {
        x.push(row.values[0]);
        y.push(row.values[1]);
        Ok(())
    })?;
    let dt = axis.dt;
    if let (Some(t), Some(s)) = (&test, segmenting.segment_s) {
        let periods = s / t.period_s;
        if periods.round() < 1.0 || (periods - periods.round()).abs() > 1e-6 {
            return Err(Error::arg(
                "--segment",
                s,
                format!(
                    "must be a whole number of the test signal's periods ({} s): a periodic signal is averaged over whole periods",
                    t.period_s
                ),
            ));
        }
    }
    let (segment_s, window, default_skip) = match (&test, segmenting.segment_s) {
        (_, Some(s)) => (
            s,
            if test.is_some() { Window::Rectangular } else { Window::Hann },
            test.as_ref()
                .map_or(0.0, |t| t.settle_periods as f64 * t.period_s),
        ),
        (Some(t), None) => (t.period_s, Window::Rectangular, t.settle_periods as f64 * t.period_s),
        (None, None) => {
            return Err(Error::data(
                &run.path,
                "no test signal in the sidecar: give --segment SECONDS (Welch segments, Hann window) to estimate from broadband excitation",
            ))
        }
    };
    let skip_s = segmenting.skip_s.unwrap_or(default_skip);
    let segment = whole_samples(run, "segment", segment_s, dt)?;
    let opts = FrfOptions {
        segment_samples: segment,
        skip_samples: (skip_s / dt).round() as usize,
        window,
        confidence: segmenting.confidence,
    };
    let estimate = estimate(&x, &y, dt, &opts)
        .map_err(|e| Error::data(&run.path, format!("FRF {output} / {input}: {e}")))?;
    let lines = test
        .as_ref()
        .map(|t| lines_of_input(t, input))
        .unwrap_or_default();
    let bins = match &test {
        Some(_) if !lines.is_empty() => lines
            .iter()
            .map(|f| (f * segment_s).round() as usize)
            .filter(|&k| k >= 1 && k < estimate.freq_hz.len())
            .collect(),
        Some(t) => (1..estimate.freq_hz.len())
            .filter(|&k| {
                let f = estimate.freq_hz[k];
                f >= t.band_hz[0] && f <= t.band_hz[1]
            })
            .collect(),
        None => (1..estimate.freq_hz.len()).collect(),
    };
    Ok(Measured {
        run: run.name.clone(),
        input: input.to_string(),
        output: output.to_string(),
        estimate,
        bins,
        dt_s: dt,
        window,
        test,
    })
}

/// `seconds` as a whole number (>= 4) of samples of `dt`, or an error naming
/// `what` (a segment, the test period) and the values.
pub fn whole_samples(run: &Run, what: &str, seconds: f64, dt: f64) -> Result<usize> {
    let samples = seconds / dt;
    let whole = samples.round();
    if !(whole >= 4.0 && (samples - whole).abs() < 1e-6) {
        return Err(Error::data(
            &run.path,
            format!("{what} {seconds} s is not a whole number (>= 4) of samples of dt = {dt:e} s"),
        ));
    }
    Ok(whole as usize)
}

/// The lines of the axis whose injected current is `input` (all the lines
/// when `input` is none of the test's injected currents).
fn lines_of_input(t: &TestSignal, input: &str) -> Vec<f64> {
    let axis = injected_axis(input);
    t.excited()
        .into_iter()
        .find(|x| axis.is_some() && injected_axis(&x.input_signal) == axis)
        .map_or_else(|| t.lines_hz.clone(), |x| x.lines_hz)
}

/// The axis an injected-current signal name belongs to (`injected_<axis>`,
/// with any prefix).
pub fn injected_axis(name: &str) -> Option<usize> {
    let bare = name.rsplit('.').next().unwrap_or(name);
    let axis = bare.strip_prefix("injected_")?;
    AXES.iter().position(|a| *a == axis)
}

/// The rotor and controller that ran: the sidecar's plant (its faults too)
/// and its controller coefficients and gains.
pub fn system_of(run: &Run) -> Result<RotorAmbSystem> {
    let side = run
        .sidecar
        .as_ref()
        .ok_or_else(|| Error::data(&run.path, "no sidecar: the model of the run is unknown"))?;
    let mut spec: RotorSpec = side.plant.clone().ok_or_else(|| {
        Error::data(
            &run.path,
            "the sidecar has no `parameters.plant`: the model of the run is unknown",
        )
    })?;
    if let Some(c) = side.controller {
        spec.controller = ControllerSpec {
            numerator: Some(c.numerator),
            denominator: Some(c.denominator),
            design: None,
        };
        spec.amb.sensor_gain_v_m = c.sensor_gain_v_m;
        spec.amb.amplifier_gain_a_v = c.amplifier_gain_a_v;
    }
    RotorAmbSystem::from_spec(&spec)
        .map_err(|e| Error::data(&run.path, format!("the run's model: {e}")))
}

/// The model's `output / injected` of the run's sampled loop at `freq_hz`,
/// for an input that is an injected current (else `None`).
pub fn model_response(
    run: &Run,
    sys: &RotorAmbSystem,
    m: &Measured,
    freq_hz: &[f64],
) -> Result<Option<Vec<Complex<f64>>>> {
    let Some((_, lp)) = model_loop(run, sys, m)? else {
        return Ok(None);
    };
    let r = lp.response(freq_hz)?;
    Ok(Some(r.row(0).iter().copied().collect()))
}

/// The run's sampled loop with `m`'s input as the injection and its output
/// as the one output, with the plant it was built from (`None` when the
/// input is not an injected current).
pub fn model_loop(
    run: &Run,
    sys: &RotorAmbSystem,
    m: &Measured,
) -> Result<Option<(Plant, InjectionLoop)>> {
    let Some(axis) = injected_axis(&m.input) else {
        return Ok(None);
    };
    let side = run.sidecar.as_ref().expect("system_of needs the sidecar");
    let h = side.step_s.ok_or_else(|| {
        Error::data(
            &run.path,
            "the sidecar has no `scenario.step_s`: the sampled loop is unknown",
        )
    })?;
    let plant = sys.plant(Model::Full, sys.spec.operation.speed_rad_s)?;
    let out = m.output.rsplit('.').next().unwrap_or(&m.output).to_string();
    let lp = injection_loop(&plant, &sys.controller(), side.ordering, h, axis, &[out])
        .map_err(|e| Error::data(&run.path, format!("model of {}: {e}", m.output)))?;
    Ok(Some((plant, lp)))
}
