//! Reading runs: a run is one case's record (CSV or MCAP, by extension)
//! and, beside it, the cosim sidecar `<case>.json` holding the true fault.
//!
//! Records are streamed: a reader hands one [`Row`] at a time to a sink, so
//! memory does not grow with the record length.

pub mod cdr;
pub mod columns;
pub mod csv;
mod flat_json;
pub mod guard;
pub mod mcap;
pub mod sidecar;

use std::path::{Path, PathBuf};

pub use columns::ColumnMap;
pub use rotor_core::fault::TrueFault;
pub use sidecar::Sidecar;

use crate::error::{Error, Result};

/// One sample of the requested signals.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    pub t: f64,
    pub values: &'a [f64],
    /// Where it is in the file, for errors: the CSV line, the MCAP message number.
    pub at: u64,
}

/// How records are read: which column holds which signal, and whether a
/// record cut short (a recorder killed mid-write) is refused instead of
/// read without its cut last row.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    pub columns: ColumnMap,
    pub strict: bool,
}

pub type RowSink<'a> = dyn FnMut(Row<'_>) -> Result<()> + 'a;

/// What a reader saw of the time axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeAxis {
    pub t0: f64,
    /// Mean sampling interval [s].
    pub dt: f64,
    pub rows: u64,
}

/// One case: its record and optional sidecar.
#[derive(Debug, Clone)]
pub struct Run {
    /// Case name: the file stem.
    pub name: String,
    pub path: PathBuf,
    pub sidecar: Option<Sidecar>,
}

impl Run {
    /// A record file and its sidecar `<stem>.json` if present.
    pub fn from_file(path: &Path) -> Result<Run> {
        if !path.is_file() {
            return Err(Error::data(
                path,
                "no such file (a run is a .csv or .mcap record or a directory of them)",
            ));
        }
        if Format::of(path).is_none() {
            return Err(Error::data(path, "not a .csv or .mcap record"));
        }
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("run")
            .to_string();
        let side = path.with_extension("json");
        let sidecar = if side.is_file() {
            Some(Sidecar::read(&side)?)
        } else {
            None
        };
        if let Some(s) = &sidecar {
            if s.complete == Some(false) {
                return Err(Error::data(
                    &side,
                    "the case is incomplete (`complete: false`: the run was interrupted); rerun it",
                ));
            }
        }
        Ok(Run {
            name,
            path: path.to_path_buf(),
            sidecar,
        })
    }

    /// The true fault from the sidecar; `None` when healthy or without a sidecar.
    pub fn true_fault(&self) -> Option<&TrueFault> {
        self.sidecar.as_ref().and_then(Sidecar::fault)
    }

    /// Whether the sidecar says healthy (no sidecar: unknown).
    pub fn known_healthy(&self) -> Option<bool> {
        self.sidecar.as_ref().map(|s| s.faults.is_empty())
    }

    /// Streams the record's `signals` into `sink`; a sample far outside its
    /// signal's range ([`guard`]) refuses the record once it is read.
    pub fn read(
        &self,
        read: &ReadOptions,
        signals: &[String],
        sink: &mut RowSink<'_>,
    ) -> Result<TimeAxis> {
        let mut range = guard::RangeGuard::new(signals.len());
        let mut guarded = |row: Row<'_>| {
            range.push(&row);
            sink(row)
        };
        let axis = match Format::of(&self.path) {
            Some(Format::Mcap) => mcap::read(&self.path, &read.columns, signals, &mut guarded)?,
            _ => csv::read(&self.path, read, signals, &mut guarded)?,
        };
        let unit = match Format::of(&self.path) {
            Some(Format::Mcap) => "message",
            _ => "line",
        };
        range
            .check(signals, unit)
            .map_err(|m| Error::data(&self.path, m))?;
        Ok(axis)
    }
}

/// Record formats, by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Mcap,
}

impl Format {
    pub fn of(path: &Path) -> Option<Format> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("csv") => Some(Format::Csv),
            Some(e) if e.eq_ignore_ascii_case("mcap") => Some(Format::Mcap),
            _ => None,
        }
    }
}

/// The runs a path stands for: a record file, or every record in a
/// directory (sorted by name). A case recorded in both formats
/// (`format = "both"`) is one run: its CSV.
pub fn runs_at(path: &Path) -> Result<Vec<Run>> {
    if path.is_dir() {
        let records: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|e| Error::io(path, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && Format::of(p).is_some())
            .collect();
        let mut files: Vec<PathBuf> = records
            .iter()
            .filter(|p| {
                Format::of(p) == Some(Format::Csv)
                    || !records.iter().any(|q| {
                        Format::of(q) == Some(Format::Csv) && q.file_stem() == p.file_stem()
                    })
            })
            .cloned()
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(Error::data(path, "directory holds no .csv or .mcap record"));
        }
        files.iter().map(|p| Run::from_file(p)).collect()
    } else {
        Ok(vec![Run::from_file(path)?])
    }
}
