//! Result files of one case: CSV and/or MCAP rows streamed as the loop
//! runs, and the JSON sidecar that says whether they are complete.

pub mod csv;
pub mod mcap;
pub mod sidecar;

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::Result;
use crate::resolve::Column;
use crate::scenario::Case;

/// The open writers of a case.
pub struct Recorder {
    csv: Option<csv::Csv>,
    mcap: Option<mcap::Mcap>,
    pub rows: u64,
}

impl Recorder {
    pub fn create(
        dir: &Path,
        case: &Case,
        columns: &[Column],
        models: [&str; 2],
        metadata: BTreeMap<String, String>,
    ) -> Result<Recorder> {
        let headers: Vec<String> = columns.iter().map(|c| c.header.clone()).collect();
        let csv = case
            .format
            .csv()
            .then(|| csv::Csv::create(&dir.join(format!("{}.csv", case.name)), &headers))
            .transpose()?;
        let mcap = case
            .format
            .mcap()
            .then(|| {
                mcap::Mcap::create(
                    &dir.join(format!("{}.mcap", case.name)),
                    columns,
                    models,
                    case.mcap_compression,
                    case.mcap_encoding,
                    case.mcap_index.unwrap_or_else(|| {
                        let rows = case.duration_s / case.step_s / case.decimation as f64 + 1.0;
                        mcap::indexed_by_default(rows, columns.len() + 1)
                    }),
                    metadata,
                )
            })
            .transpose()?;
        Ok(Recorder { csv, mcap, rows: 0 })
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        if let Some(c) = &mut self.csv {
            c.row(t, values)?;
        }
        if let Some(m) = &mut self.mcap {
            m.row(t, values)?;
        }
        self.rows += 1;
        Ok(())
    }

    pub fn finish(self) -> Result<()> {
        if let Some(c) = self.csv {
            c.finish()?;
        }
        if let Some(m) = self.mcap {
            m.finish()?;
        }
        Ok(())
    }
}
