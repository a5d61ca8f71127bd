//! Streaming CSV reader for the runs: our master (cosim), fmpy
//! (`fmpy simulate --output-file`, header `"time","d1_y",...`) and SSP
//! masters (prefixed headers, see [`super::columns`]).
//!
//! Rows are read one at a time and handed to a sink with the signals in the
//! order asked for; only those columns are parsed. Every row is checked:
//! numbers (the line and column of the first bad one), finite values, and a
//! strictly increasing, uniform time axis.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use super::{ReadOptions, Row, RowSink, TimeAxis};
use crate::error::{Error, Result};

/// Relative tolerance on a time step against the first one.
pub const DT_TOLERANCE: f64 = 1e-6;

/// Reads `path` row by row, passing `(t, values of signals)` to `sink`.
pub fn read(
    path: &Path,
    read: &ReadOptions,
    signals: &[String],
    sink: &mut RowSink<'_>,
) -> Result<TimeAxis> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_from(path, file, read, signals, sink)
}

/// The bytes read, remembering the last one: a record whose last line has
/// no line end was cut (a recorder killed mid-write).
struct Tail<R> {
    inner: R,
    last: Option<u8>,
}

impl<R: Read> Read for Tail<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n > 0 {
            self.last = Some(buf[n - 1]);
        }
        Ok(n)
    }
}

/// As [`read`], from any byte source; `path` names it in the errors.
///
/// Two things other writers do are read as meant:
/// - a first line `"sep=,"` (Excel's delimiter hint, OMSimulator writes
///   it) sets the delimiter and is skipped; fields may be padded (`", "`);
/// - a time written twice in a row (OMSimulator writes every communication
///   time before and after the exchange) keeps the second row, the values
///   after the exchange, and says so once on stderr. Only a record that
///   does it at every time after the first: a stray repeat is refused.
///   The last time may come more often (OMSimulator writes it again as it
///   ends the run, after a last sliver of a step): the second row is read.
///
/// A last line without a line end is a cut record: its row is dropped with
/// a note (refused under `strict`), whatever it parses as.
pub fn read_from(
    path: &Path,
    file: impl Read,
    read: &ReadOptions,
    signals: &[String],
    sink: &mut RowSink<'_>,
) -> Result<TimeAxis> {
    let mut buffered = BufReader::with_capacity(1 << 16, file);
    let (delimiter, line_offset) =
        excel_separator(&mut buffered).map_err(|e| Error::io(path, e))?;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .delimiter(delimiter)
        .buffer_capacity(1 << 16)
        .from_reader(Tail {
            inner: buffered,
            last: None,
        });
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| csv_error(path, e, line_offset))?
        .iter()
        .map(|h| h.trim_ascii().to_string())
        .collect();
    if headers.iter().all(String::is_empty) {
        return Err(Error::data(path, "empty file: no header line"));
    }
    let (ti, idx) = read.columns.resolve(path, &headers, signals)?;
    let parse = |rec: &csv::ByteRecord, line: u64, values: &mut [f64]| -> Result<f64> {
        // One UTF-8 check per row, not per field (it was an eighth of the
        // reading time); fields are trimmed here, not by the csv crate's
        // `Trim`, which rebuilds every record.
        let whole = std::str::from_utf8(rec.as_slice());
        let field = |i: usize| -> Result<f64> {
            let not_utf8 = || {
                Error::data(
                    path,
                    format!("line {line}, column `{}`: not UTF-8", headers[i]),
                )
            };
            let text = match (&whole, rec.range(i)) {
                (Ok(w), Some(r)) => w.get(r).ok_or_else(not_utf8)?,
                (Ok(_), None) => "",
                (Err(_), _) => {
                    std::str::from_utf8(rec.get(i).unwrap_or_default()).map_err(|_| not_utf8())?
                }
            }
            .trim_ascii();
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
        Ok(t)
    };
    // One record of lookahead (the last one is judged once the end is
    // seen), in two buffers used in turn.
    let read_into = |rdr: &mut csv::Reader<Tail<BufReader<_>>>,
                     rec: &mut csv::ByteRecord|
     -> Option<std::result::Result<(), csv::Error>> {
        match rdr.read_byte_record(rec) {
            Ok(true) => Some(Ok(())),
            Ok(false) => None,
            Err(e) => Some(Err(e)),
        }
    };
    let mut axis = TimeChecker::default();
    let mut values = vec![0.0; signals.len()];
    // The row waiting for its successor (its buffer is reused).
    let mut pending: Option<Pending> = None;
    // A time written more than twice: (t, line, count); only the last may be.
    let mut extra: Option<(f64, u64, u32)> = None;
    // Whether times are written twice, known at the second time.
    let mut twice: Option<bool> = None;
    let mut doubled: u64 = 0;
    let mut flushed: u64 = 0;
    let mut flush = |p: &Pending, axis: &mut TimeChecker| -> Result<()> {
        axis.push(p.t)
            .map_err(|m| Error::data(path, format!("line {}: {m}", p.line)))?;
        sink(Row {
            t: p.t,
            values: &p.values,
            at: p.line,
        })
    };
    let (mut rec, mut next) = (csv::ByteRecord::new(), csv::ByteRecord::new());
    let mut current = read_into(&mut rdr, &mut rec);
    while let Some(status) = current {
        let line = rec.position().map_or(0, |p| p.line()) + line_offset;
        let following = read_into(&mut rdr, &mut next);
        let cut = following.is_none() && !matches!(rdr.get_ref().last, Some(b'\n' | b'\r'));
        if cut {
            let what = match &status {
                Ok(()) => "the last line has no line end".to_string(),
                Err(e) => format!("the last line has no line end and {}", csv_what(e)),
            };
            if read.strict {
                return Err(Error::data(path, format!("line {line}: a cut record ({what}: the recorder stopped mid-write); without --strict its last row is dropped")));
            }
            eprintln!("diagnose: warning: {}: line {line}: a cut record ({what}): its last row is dropped", path.display());
            break;
        }
        if let Err(e) = status {
            return Err(csv_error(path, e, line_offset));
        }
        let t = parse(&rec, line, &mut values)?;
        pending = Some(match pending.take() {
            Some(mut p) if p.t.to_bits() == t.to_bits() => {
                match twice {
                    Some(true) => {}
                    None if flushed == 1 => twice = Some(true),
                    _ => return Err(Error::data(path, format!("line {line}: time repeats: {t} s twice (a record that writes every time after the first twice, as OMSimulator does, is read; a stray repeat is not)"))),
                }
                p.count += 1;
                if p.count == 2 {
                    // The row after the exchange.
                    doubled += 1;
                    p.values.copy_from_slice(&values);
                    p.line = line;
                } else {
                    extra = Some((t, line, p.count));
                }
                p
            }
            Some(mut p) => {
                if let Some((te, le, n)) = extra.filter(|e| e.0.to_bits() == p.t.to_bits()) {
                    return Err(Error::data(path, format!("line {le}: time repeats: {te} s written {n} times (more than twice only at the record's last time, where OMSimulator ends the run)")));
                }
                if flushed >= 1 {
                    match twice {
                        None => twice = Some(false),
                        Some(true) if p.count < 2 => return Err(Error::data(path, format!("line {}: time {} s is written once in a record that writes every other time twice", p.line, p.t))),
                        _ => {}
                    }
                }
                flush(&p, &mut axis)?;
                flushed += 1;
                p.values.copy_from_slice(&values);
                (p.t, p.line, p.count) = (t, line, 1);
                p
            }
            None => Pending {
                t,
                values: values.clone(),
                line,
                count: 1,
            },
        });
        std::mem::swap(&mut rec, &mut next);
        current = following;
    }
    if let Some(p) = pending.take() {
        flush(&p, &mut axis)?;
        flushed += 1;
    }
    if twice == Some(true) {
        let end = extra.map_or(String::new(), |(t, _, n)| {
            format!("; the last, {t} s, {n} times (the rows OMSimulator adds as it ends the run are not read)")
        });
        eprintln!("diagnose: note: {}: {doubled} of {flushed} times are written twice, before and after the exchange, as OMSimulator writes them: read the row after the exchange{end}", path.display());
    }
    axis.finish().map_err(|m| Error::data(path, m))
}

/// A row read, not yet handed on: its successor may repeat its time.
struct Pending {
    t: f64,
    values: Vec<f64>,
    line: u64,
    /// How many rows carried this time.
    count: u32,
}

/// A first line `sep=X` (quoted or not): the delimiter `X`, and one line
/// to add to the reader's line numbers. Otherwise `,` and 0.
fn excel_separator(r: &mut impl BufRead) -> std::io::Result<(u8, u64)> {
    let head = r.fill_buf()?;
    let body = head.strip_prefix(b"\"").unwrap_or(head);
    if let Some(rest) = body.strip_prefix(b"sep=") {
        if let Some(&d) = rest.first().filter(|d| !matches!(d, b'\n' | b'\r' | b'"')) {
            let mut line = Vec::new();
            r.read_until(b'\n', &mut line)?;
            return Ok((d, 1));
        }
    }
    Ok((b',', 0))
}

fn csv_error(path: &Path, e: csv::Error, line_offset: u64) -> Error {
    let at = e
        .position()
        .map(|p| format!("line {}: ", p.line() + line_offset))
        .unwrap_or_default();
    Error::data(path, format!("{at}{}", csv_what(&e)))
}

fn csv_what(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("{len} fields where the header has {expected_len}"),
        csv::ErrorKind::Io(io) => io.to_string(),
        _ => e.to_string(),
    }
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
