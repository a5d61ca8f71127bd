//! Streaming CSV reader for the runs: our master (cosim), fmpy
//! (`fmpy simulate --output-file`, header `"time","d1_y",...`) and SSP
//! masters (prefixed headers, see [`super::columns`]).
//!
//! Rows are read one at a time and handed to a sink with the signals in the
//! order asked for; only those columns are parsed. Every row is checked:
//! numbers (the line and column of the first bad one), finite values, and a
//! strictly increasing, uniform time axis.

use std::path::Path;

use super::columns::ColumnMap;
use super::{Row, RowSink, TimeAxis};
use crate::error::{Error, Result};

/// Relative tolerance on a time step against the first one.
pub const DT_TOLERANCE: f64 = 1e-6;

/// Reads `path` row by row, passing `(t, values of signals)` to `sink`.
pub fn read(
    path: &Path,
    map: &ColumnMap,
    signals: &[String],
    sink: &mut RowSink<'_>,
) -> Result<TimeAxis> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_from(path, file, map, signals, sink)
}

/// As [`read`], from any byte source; `path` names it in the errors.
pub fn read_from(
    path: &Path,
    file: impl std::io::Read,
    map: &ColumnMap,
    signals: &[String],
    sink: &mut RowSink<'_>,
) -> Result<TimeAxis> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .buffer_capacity(1 << 16)
        .from_reader(file);
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| csv_error(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    if headers.iter().all(String::is_empty) {
        return Err(Error::data(path, "empty file: no header line"));
    }
    let (ti, idx) = map.resolve(path, &headers, signals)?;
    let mut rec = csv::ByteRecord::new();
    let mut values = vec![0.0; signals.len()];
    let mut axis = TimeChecker::default();
    loop {
        match rdr.read_byte_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, e)),
        }
        let line = rec.position().map_or(0, |p| p.line());
        let field = |i: usize| -> Result<f64> {
            let raw = rec.get(i).unwrap_or_default();
            let text = std::str::from_utf8(raw).map_err(|_| {
                Error::data(
                    path,
                    format!("line {line}, column `{}`: not UTF-8", headers[i]),
                )
            })?;
            let v: f64 = text.parse().map_err(|_| {
                Error::data(
                    path,
                    format!(
                        "line {line}, column `{}`: `{text}` is not a number",
                        headers[i]
                    ),
                )
            })?;
            if !v.is_finite() {
                return Err(Error::data(path, format!("line {line}, column `{}`: value `{text}` is not finite (NaN/Inf rows cannot be correlated)", headers[i])));
            }
            Ok(v)
        };
        let t = field(ti)?;
        for (v, &i) in values.iter_mut().zip(&idx) {
            *v = field(i)?;
        }
        axis.push(t)
            .map_err(|m| Error::data(path, format!("line {line}: {m}")))?;
        sink(Row { t, values: &values })?;
    }
    axis.finish().map_err(|m| Error::data(path, m))
}

fn csv_error(path: &Path, e: csv::Error) -> Error {
    let at = e
        .position()
        .map(|p| format!("line {}: ", p.line()))
        .unwrap_or_default();
    let what = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("{len} fields where the header has {expected_len}"),
        csv::ErrorKind::Io(io) => io.to_string(),
        _ => e.to_string(),
    };
    Error::data(path, format!("{at}{what}"))
}

/// Checks that time increases strictly with a constant step.
#[derive(Debug, Default)]
pub struct TimeChecker {
    t0: Option<f64>,
    prev: f64,
    dt: Option<f64>,
    rows: u64,
}

impl TimeChecker {
    pub fn push(&mut self, t: f64) -> std::result::Result<(), String> {
        self.rows += 1;
        let Some(_) = self.t0 else {
            self.t0 = Some(t);
            self.prev = t;
            return Ok(());
        };
        let step = t - self.prev;
        if step < 0.0 {
            return Err(format!("time decreases: {t} s after {} s", self.prev));
        }
        if step == 0.0 {
            return Err(format!("time repeats: {t} s twice"));
        }
        match self.dt {
            None => self.dt = Some(step),
            Some(dt) if (step - dt).abs() > DT_TOLERANCE * dt => {
                return Err(format!("non-uniform time step: {step:e} s from {} s to {t} s, the record started with {dt:e} s (correlations need a uniform sampling)", self.prev));
            }
            Some(_) => {}
        }
        self.prev = t;
        Ok(())
    }

    pub fn finish(&self) -> std::result::Result<TimeAxis, String> {
        match (self.t0, self.dt) {
            (Some(t0), Some(_)) => {
                // The mean step over the record: immune to the last-bit jitter of t = k h.
                let dt = (self.prev - t0) / (self.rows - 1) as f64;
                Ok(TimeAxis {
                    t0,
                    dt,
                    rows: self.rows,
                })
            }
            _ => Err(format!(
                "{} data row(s): a record needs at least two",
                self.rows
            )),
        }
    }
}
