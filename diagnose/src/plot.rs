//! SVG plotting helpers (plotters, SVG backend only).

use std::path::Path;

use crate::error::Error;

/// Maps a plotters error to [`Error::Plot`] naming the file.
pub fn err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// `[min, max]` of finite values, widened by `pad` (fraction) on each side,
/// and never empty.
pub fn range(values: impl IntoIterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi <= lo {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    let d = (hi - lo) * pad;
    (lo - d, hi + d)
}

/// `[min, max]` of positive finite values for a log axis, widened by the factor `pad`.
pub fn log_range(values: impl IntoIterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.into_iter().filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (1e-12, 1.0);
    }
    if hi <= lo {
        return (lo / 10.0, hi * 10.0);
    }
    (lo / pad, hi * pad)
}

/// A chart with a logarithmic frequency axis [Hz] and a linear value axis.
pub type LogFreqChart<'a, 'b> = plotters::chart::ChartContext<
    'a,
    plotters::prelude::SVGBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::combinators::LogCoord<f64>,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// The ISO 14839-3 zone limits of the sensitivity peak (3, 4, 5) as
/// labelled horizontal lines over `[x0, x1]` Hz.
pub fn iso_zone_limits(
    chart: &mut LogFreqChart<'_, '_>,
    x0: f64,
    x1: f64,
    path: &Path,
) -> Result<(), Error> {
    use plotters::prelude::*;
    let pe = err(path);
    for (lim, zone) in [(3.0, "A/B"), (4.0, "B/C"), (5.0, "C/D")] {
        chart
            .draw_series(LineSeries::new([(x0, lim), (x1, lim)], BLACK.mix(0.5)))
            .map_err(&pe)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("zone {zone}"),
                (x0 * 1.2, lim + 0.08),
                ("sans-serif", 13),
            )))
            .map_err(&pe)?;
    }
    Ok(())
}
